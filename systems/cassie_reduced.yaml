# Cassie in free fall, reduced model: hip flexion and knee of each leg; the
# other joints locked at home (hip abduction and rotation 0 for left/right
# symmetry, toe -1.5968). The tarsus follows the knee as in cassie_full.
name: cassie_reduced
description: Cassie in free fall, 4 shape variables (hip flexion and knee per leg)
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
- name: hip_flexion_left
  joints: {hip_flexion_left: 1.0}
- name: knee_left
  joints: {knee_joint_left: 1.0, ankle_joint_left: -0.988873}
- name: hip_flexion_right
  joints: {hip_flexion_right: 1.0}
- name: knee_right
  joints: {knee_joint_right: 1.0, ankle_joint_right: -0.988873}
nominal_joint_positions:
  ankle_joint_left: 0.235772
  ankle_joint_right: 0.235772
  toe_joint_left: -1.5968
  toe_joint_right: -1.5968
cost_metric: inertia
direction: pitch
# The right leg is the left leg half a period later (hip flexion and knee
# turn about axes normal to the sagittal plane, so the mirror keeps their sign).
symmetry:
- {leader: hip_flexion_left, follower: hip_flexion_right, shift: 0.5, sign: 1}
- {leader: knee_left, follower: knee_right, shift: 0.5, sign: 1}
# Starting gait: the left hip flexion and knee trace an ellipse over 0.6 of
# their half ranges about mid-range; the right leg follows by the symmetry.
reference_gait:
  pattern: ellipse
  variables: [hip_flexion_left, knee_left]
  amplitude: 0.6
