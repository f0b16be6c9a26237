name: inertial_swimmer_3
description: 3-link swimmer of ellipses (a = 0.166667, b = 0.0333333) in an ideal fluid of density 1
urdf: package://drake_geomp/inertial_swimmer_3.urdf
group: SE2
body_frame:
  body: link_2
  xyz: [0.16666666666666666, 0.0, 0.0]
constraint_frames:
- name: link_1
  body: link_1
  xyz: [0.16666666666666666, 0.0, 0.0]
  metric: fluid_added_momentum
  semi_major: 0.16666666666666666
  semi_minor: 0.03333333333333333
- name: link_2
  body: link_2
  xyz: [0.16666666666666666, 0.0, 0.0]
  metric: fluid_added_momentum
  semi_major: 0.16666666666666666
  semi_minor: 0.03333333333333333
- name: link_3
  body: link_3
  xyz: [0.16666666666666666, 0.0, 0.0]
  metric: fluid_added_momentum
  semi_major: 0.16666666666666666
  semi_minor: 0.03333333333333333
shape:
- name: alpha_1
  joints:
    joint_1: 1.0
- name: alpha_2
  joints:
    joint_2: 1.0
cost_metric: inertia
direction: x
reference_gait:
  pattern: serpenoid
  amplitude: 1.5
