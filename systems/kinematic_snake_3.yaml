name: kinematic_snake_3
description: 3-link kinematic snake with nonslip wheels at the link midpoints
urdf: package://drake_geomp/kinematic_snake_3.urdf
group: SE2
body_frame:
  body: link_2
  xyz: [0.16666666666666666, 0.0, 0.0]
constraint_frames:
- name: wheel_1
  body: link_1
  xyz: [0.16666666666666666, 0.0, 0.0]
  metric: nonslip
- name: wheel_2
  body: link_2
  xyz: [0.16666666666666666, 0.0, 0.0]
  metric: nonslip
- name: wheel_3
  body: link_3
  xyz: [0.16666666666666666, 0.0, 0.0]
  metric: nonslip
shape:
- name: alpha_1
  joints:
    joint_1: 1.0
- name: alpha_2
  joints:
    joint_2: 1.0
cost_metric: euclidean
direction: x
reference_gait:
  pattern: serpenoid
  amplitude: 0.5
  center:
    alpha_1: 0.9
    alpha_2: -0.6
