# Cassie in free fall, full model: the five motor joints of each leg, with the
# motors' rotors (rotor_inertia: true; drake_geomp/mechanics/rotors.py): each
# rotor spins at its gear ratio times its joint's rate, a gyrostat, with the rotor
# inertia and gear ratio of the URDF's transmissions. Otherwise cassie_full.
# Zero total momentum (free fall from rest), position group SO(3).
# The tarsus (ankle_joint) follows the knee through the achilles four-bar;
# here by the linear fit ankle = -0.988873 * knee + 0.235772 (max error 0.005 rad
# over the knee range), so each knee variable drives both joints.
name: cassie_full_rotors
description: Cassie in free fall with its motors' rotors, 10 shape variables (hip abduction, rotation, flexion, knee, toe per leg)
urdf: package://drake_geomp/cassie.urdf
group: SO3
# The pelvis frame: x forward, y left, z up.
body_frame: {body: pelvis}
constraint_frames:
- {name: pelvis, body: pelvis, metric: momentum}
- {name: left_pelvis_rotation, body: left_pelvis_rotation, metric: momentum}
- {name: left_hip, body: left_hip, metric: momentum}
- {name: left_thigh, body: left_thigh, metric: momentum}
- {name: left_knee, body: left_knee, metric: momentum}
- {name: left_shin, body: left_shin, metric: momentum}
- {name: left_tarsus, body: left_tarsus, metric: momentum}
- {name: left_toe, body: left_toe, metric: momentum}
- {name: right_pelvis_rotation, body: right_pelvis_rotation, metric: momentum}
- {name: right_hip, body: right_hip, metric: momentum}
- {name: right_thigh, body: right_thigh, metric: momentum}
- {name: right_knee, body: right_knee, metric: momentum}
- {name: right_shin, body: right_shin, metric: momentum}
- {name: right_tarsus, body: right_tarsus, metric: momentum}
- {name: right_toe, body: right_toe, metric: momentum}
shape:
- name: hip_abduction_left
  joints: {hip_abduction_left: 1.0}
- name: hip_rotation_left
  joints: {hip_rotation_left: 1.0}
- name: hip_flexion_left
  joints: {hip_flexion_left: 1.0}
- name: knee_left
  joints: {knee_joint_left: 1.0, ankle_joint_left: -0.988873}
- name: toe_left
  joints: {toe_joint_left: 1.0}
- name: hip_abduction_right
  joints: {hip_abduction_right: 1.0}
- name: hip_rotation_right
  joints: {hip_rotation_right: 1.0}
- name: hip_flexion_right
  joints: {hip_flexion_right: 1.0}
- name: knee_right
  joints: {knee_joint_right: 1.0, ankle_joint_right: -0.988873}
- name: toe_right
  joints: {toe_joint_right: 1.0}
# q = q_nominal + S r: the tarsus offset of the coupling; knee_to_shin locked at 0.
nominal_joint_positions: {ankle_joint_left: 0.235772, ankle_joint_right: 0.235772}
cost_metric: inertia
rotor_inertia: true
direction: pitch
# The right leg is the left leg half a period later, mirrored in the sagittal
# plane. Hip abduction and hip rotation turn about axes that keep their
# direction from the left side to the right (their limits are mirrored), so
# the mirror image of a left-leg angle is the negative right-leg angle; hip
# flexion, knee and toe turn about axes normal to the sagittal plane and keep
# their sign. tests/test_cassie.py checks each sign against the plant.
symmetry:
- {leader: hip_abduction_left, follower: hip_abduction_right, shift: 0.5, sign: -1}
- {leader: hip_rotation_left, follower: hip_rotation_right, shift: 0.5, sign: -1}
- {leader: hip_flexion_left, follower: hip_flexion_right, shift: 0.5, sign: 1}
- {leader: knee_left, follower: knee_right, shift: 0.5, sign: 1}
- {leader: toe_left, follower: toe_right, shift: 0.5, sign: 1}
# Starting gait: the left hip flexion and knee trace an ellipse over 0.6 of
# their half ranges about mid-range; the other joints sit at the reduced
# model's home (hip abduction and rotation 0, toe -1.5968); the right leg
# follows by the symmetry above.
reference_gait:
  pattern: ellipse
  variables: [hip_flexion_left, knee_left]
  amplitude: 0.6
  center: {hip_abduction_left: 0.0, hip_rotation_left: 0.0, toe_left: -1.5968,
           hip_abduction_right: 0.0, hip_rotation_right: 0.0, toe_right: -1.5968}
