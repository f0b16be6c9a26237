name: diff_drive_3wheel
description: 'differential-drive car with three wheels on one axle (overconstrained: the middle wheel
  must roll at the mean rate)'
urdf: package://drake_geomp/diff_drive_3wheel.urdf
group: SE2
body_frame:
  body: chassis
constraint_frames:
- name: contact_left
  body: wheel_left
  attached_to: chassis
  xyz: [0.0, 0.2, -0.05]
  metric: nonslip_nonslide
- name: contact_middle
  body: wheel_middle
  attached_to: chassis
  xyz: [0.0, 0.0, -0.05]
  metric: nonslip_nonslide
- name: contact_right
  body: wheel_right
  attached_to: chassis
  xyz: [0.0, -0.2, -0.05]
  metric: nonslip_nonslide
shape:
- name: phi_left
  joints:
    spin_left: 1.0
  limits: [-6.283185307179586, 6.283185307179586]
- name: phi_middle
  joints:
    spin_middle: 1.0
  limits: [-6.283185307179586, 6.283185307179586]
- name: phi_right
  joints:
    spin_right: 1.0
  limits: [-6.283185307179586, 6.283185307179586]
cost_metric: euclidean
direction: y
reference_gait:
  pattern: harmonics
  cos:
    phi_left: 1.0
    phi_middle: 0.5
  sin:
    phi_middle: 0.5
    phi_right: 1.0
