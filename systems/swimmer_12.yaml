name: swimmer_12
description: 12-link low-Reynolds-number swimmer, total length 1, drag ratio k = 2
urdf: package://drake_geomp/swimmer_12.urdf
group: SE2
body_frame:
  body: link_6
  xyz: [0.08333333333333333, 0.0, 0.0]
  rotation_from_shape: [0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0]
constraint_frames:
- name: link_1
  body: link_1
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_2
  body: link_2
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_3
  body: link_3
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_4
  body: link_4
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_5
  body: link_5
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_6
  body: link_6
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_7
  body: link_7
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_8
  body: link_8
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_9
  body: link_9
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_10
  body: link_10
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_11
  body: link_11
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
- name: link_12
  body: link_12
  xyz: [0.041666666666666664, 0.0, 0.0]
  metric: drag
  length: 0.08333333333333333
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
- name: alpha_6
  joints:
    joint_6: 1.0
- name: alpha_7
  joints:
    joint_7: 1.0
- name: alpha_8
  joints:
    joint_8: 1.0
- name: alpha_9
  joints:
    joint_9: 1.0
- name: alpha_10
  joints:
    joint_10: 1.0
- name: alpha_11
  joints:
    joint_11: 1.0
cost_metric: power
direction: x
reference_gait:
  pattern: serpenoid
  amplitude: 0.375
