name: swimmer_6
description: 6-link low-Reynolds-number swimmer, total length 1, drag ratio k = 2
urdf: package://drake_geomp/swimmer_6.urdf
group: SE2
body_frame:
  body: link_3
  xyz: [0.16666666666666666, 0.0, 0.0]
  rotation_from_shape: [0.0, 0.0, 0.5, 0.0, 0.0]
constraint_frames:
- name: link_1
  body: link_1
  xyz: [0.08333333333333333, 0.0, 0.0]
  metric: drag
  length: 0.16666666666666666
- name: link_2
  body: link_2
  xyz: [0.08333333333333333, 0.0, 0.0]
  metric: drag
  length: 0.16666666666666666
- name: link_3
  body: link_3
  xyz: [0.08333333333333333, 0.0, 0.0]
  metric: drag
  length: 0.16666666666666666
- name: link_4
  body: link_4
  xyz: [0.08333333333333333, 0.0, 0.0]
  metric: drag
  length: 0.16666666666666666
- name: link_5
  body: link_5
  xyz: [0.08333333333333333, 0.0, 0.0]
  metric: drag
  length: 0.16666666666666666
- name: link_6
  body: link_6
  xyz: [0.08333333333333333, 0.0, 0.0]
  metric: drag
  length: 0.16666666666666666
shape:
- name: alpha_1
  joints:
    joint_1: 1.0
- name: alpha_2
  joints:
    joint_2: 1.0
- name: alpha_3
  joints:
    joint_3: 1.0
- name: alpha_4
  joints:
    joint_4: 1.0
- name: alpha_5
  joints:
    joint_5: 1.0
cost_metric: power
direction: x
reference_gait:
  pattern: serpenoid
  amplitude: 0.75
