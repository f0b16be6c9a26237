<?xml version="1.0"?>
<!--
  Cassie (Agility Robotics) as an open-loop tree for a Drake MultibodyPlant,
  pelvis as the floating base, no meshes.
  Written by models/build_models.py from the physical facts of the
  UMich-BipedLab cassie_description kinematics (joint origins, axes, limits)
  and its link masses and centres of mass.
  INERTIAS: the source URDF's six numbers are really inertias about the link
  frame origin with flipped product signs; the values below are the
  COM-CORRECTED inertia tensors about each link's centre of mass (checked
  against the independent cassie-mujoco-sim model to < 1 %). Total 31.884 kg.
  Closed-loop parts (achilles rod, springs, plantar rod) are omitted as in the
  source; the tarsus (ankle_joint) is coupled to the knee in the system files.
  JOINT RANGES: the source's limits; the passive knee_to_shin and ankle_joint,
  which the source bounds only by +-100 rad placeholders, get the range of the
  same joint in the MuJoCo model (tarsus 0.8727 to 2.9671 rad).
-->
<robot name="cassie" xmlns:drake="http://drake.mit.edu">
  <link name="vectorNav">
  </link>
  <link name="pelvis">
    <inertial>
      <origin xyz="0.0507 0 0.0284" rpy="0 0 0"/>
      <mass value="10.33"/>
      <inertia ixx="0.0858682352" ixy="-0.000169" ixz="-0.0001260396" iyy="0.0491150735" iyz="-0.000516" izz="0.0864468383"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.015775 0 -0.03998" rpy="3.14159 0.375819 3.14159"/>
      <geometry><cylinder radius="0.012" length="0.0859593"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.0105 0.0675 0" rpy="-1.5708 0.154319 -0.154319"/>
      <geometry><cylinder radius="0.012" length="0.136624"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.0105 -0.0675 0" rpy="1.5708 0.154319 0.154319"/>
      <geometry><cylinder radius="0.012" length="0.136624"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.03 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.2 0.16 0.12"/></geometry>
    </collision>
  </link>
  <link name="left_pelvis_abduction">
    <visual>
      <origin xyz="0 0 -0.035" rpy="3.14159 -0 0"/>
      <geometry><cylinder radius="0.012" length="0.07"/></geometry>
    </visual>
  </link>
  <link name="left_pelvis_rotation">
    <inertial>
      <origin xyz="0.0257 0.0001 0.0179" rpy="0 0 0"/>
      <mass value="1.82"/>
      <inertia ixx="0.0021368356" ixy="3.9744e-06" ixz="0.0008357246" iyy="0.003804762" iyz="6.478e-07" izz="0.00343789"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0 0 -0.045" rpy="3.14159 -0 0"/>
      <geometry><cylinder radius="0.012" length="0.09"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="3.14159265359 -0 0"/>
      <geometry><capsule radius="0.035" length="0.09"/></geometry>
    </collision>
  </link>
  <link name="left_hip">
    <inertial>
      <origin xyz="-0.0557 0 0" rpy="0 0 0"/>
      <mass value="1.17"/>
      <inertia ixx="0.000842" ixy="-2.46e-07" ixz="6.25e-07" iyy="0.0024500867" iyz="4e-08" izz="0.0028100867"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0.0598 0.0001 -0.0358" rpy="0 0 0"/>
      <mass value="5.52"/>
      <inertia ixx="0.010925292" ixy="-0.0002509904" ixz="-0.0001174368" iyy="0.0294856064" iyz="-4.616e-07" izz="0.030060204"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.06 0 0.00225" rpy="0 1.53331 0"/>
      <geometry><cylinder radius="0.012" length="0.120084"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.06 0 0.00225" rpy="0 1.5333138901 0"/>
      <geometry><capsule radius="0.035" length="0.120084345358"/></geometry>
    </collision>
  </link>
  <link name="left_knee">
    <inertial>
      <origin xyz="0.023 0.0321 -0.0022" rpy="0 0 0"/>
      <mass value="0.758"/>
      <inertia ixx="0.0013752805" ixy="-0.0003963686" ixz="-4.11948e-05" iyy="0.00103534928" iyz="-5.426896e-05" izz="0.00215796722"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.03035 0.0237 0" rpy="-1.5708 0.907817 -0.907817"/>
      <geometry><cylinder radius="0.012" length="0.0770146"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.03035 0.0237 0" rpy="-1.57079632679 0.907817162185 -0.907817162185"/>
      <geometry><capsule radius="0.025" length="0.0770146090037"/></geometry>
    </collision>
  </link>
  <link name="left_shin">
    <inertial>
      <origin xyz="0.1834 0.0012 0.0002" rpy="0 0 0"/>
      <mass value="0.577"/>
      <inertia ixx="0.00035914604" ixy="-0.00020701384" ixz="2.135836e-05" iyy="0.0146922588" iyz="-1.2652e-07" izz="0.014691451"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.2174 0.01 0" rpy="-1.5708 1.52483 -1.52483"/>
      <geometry><cylinder radius="0.012" length="0.43526"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.2174 0.01 0" rpy="-1.57079632679 1.52483056704 -1.52483056704"/>
      <geometry><capsule radius="0.025" length="0.435259738547"/></geometry>
    </collision>
  </link>
  <link name="left_tarsus">
    <inertial>
      <origin xyz="0.1105 -0.0306 -0.0013" rpy="0 0 0"/>
      <mass value="0.782"/>
      <inertia ixx="0.0003964449" ixy="0.0002358234" ixz="-4.90343e-05" iyy="0.0135502629" iyz="-5.09204e-06" izz="0.013619351"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.204 -0.02 0" rpy="1.5708 1.47307 1.47307"/>
      <geometry><cylinder radius="0.012" length="0.409956"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.204 -0.02 0" rpy="1.57079632679 1.47306941944 1.47306941944"/>
      <geometry><capsule radius="0.02" length="0.40995609521"/></geometry>
    </collision>
  </link>
  <link name="left_toe">
    <inertial>
      <origin xyz="0.0047 0.0275 -0.0001" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.000173561" ixy="0.0001179875" ixz="1.3895e-06" iyy="0.000167685" iyz="-5.845e-07" izz="0.000332249"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0 0.03 0" rpy="-1.5708 0 0"/>
      <geometry><cylinder radius="0.012" length="0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.02 0" rpy="-1.57079632679 0 0"/>
      <geometry><capsule radius="0.015" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="right_pelvis_abduction">
    <visual>
      <origin xyz="0 0 -0.035" rpy="3.14159 -0 0"/>
      <geometry><cylinder radius="0.012" length="0.07"/></geometry>
    </visual>
  </link>
  <link name="right_pelvis_rotation">
    <inertial>
      <origin xyz="0.0257 -0.0001 0.0179" rpy="0 0 0"/>
      <mass value="1.82"/>
      <inertia ixx="0.0021368356" ixy="-3.9744e-06" ixz="0.0008357246" iyy="0.003804762" iyz="-6.478e-07" izz="0.00343789"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0 0 -0.045" rpy="3.14159 -0 0"/>
      <geometry><cylinder radius="0.012" length="0.09"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="3.14159265359 -0 0"/>
      <geometry><capsule radius="0.035" length="0.09"/></geometry>
    </collision>
  </link>
  <link name="right_hip">
    <inertial>
      <origin xyz="-0.0557 0 0" rpy="0 0 0"/>
      <mass value="1.17"/>
      <inertia ixx="0.000842" ixy="-2.46e-07" ixz="6.25e-07" iyy="0.0024500867" iyz="4e-08" izz="0.0028100867"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0.0598 0.0001 0.0358" rpy="0 0 0"/>
      <mass value="5.52"/>
      <inertia ixx="0.010925292" ixy="-0.0002509904" ixz="0.0001174368" iyy="0.0294856064" iyz="4.616e-07" izz="0.030060204"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.06 0 -0.00225" rpy="3.14159 1.53331 3.14159"/>
      <geometry><cylinder radius="0.012" length="0.120084"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.06 0 -0.00225" rpy="3.14159265359 1.5333138901 3.14159265359"/>
      <geometry><capsule radius="0.035" length="0.120084345358"/></geometry>
    </collision>
  </link>
  <link name="right_knee">
    <inertial>
      <origin xyz="0.023 0.0321 0.0022" rpy="0 0 0"/>
      <mass value="0.758"/>
      <inertia ixx="0.0013752805" ixy="-0.0003963686" ixz="4.11948e-05" iyy="0.00103534928" iyz="5.426896e-05" izz="0.00215796722"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.03035 0.0237 0" rpy="-1.5708 0.907817 -0.907817"/>
      <geometry><cylinder radius="0.012" length="0.0770146"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.03035 0.0237 0" rpy="-1.57079632679 0.907817162185 -0.907817162185"/>
      <geometry><capsule radius="0.025" length="0.0770146090037"/></geometry>
    </collision>
  </link>
  <link name="right_shin">
    <inertial>
      <origin xyz="0.1834 0.0012 -0.0002" rpy="0 0 0"/>
      <mass value="0.577"/>
      <inertia ixx="0.00035914604" ixy="-0.00020701384" ixz="-2.135836e-05" iyy="0.0146922588" iyz="1.2652e-07" izz="0.014691451"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.2174 0.01 0" rpy="-1.5708 1.52483 -1.52483"/>
      <geometry><cylinder radius="0.012" length="0.43526"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.2174 0.01 0" rpy="-1.57079632679 1.52483056704 -1.52483056704"/>
      <geometry><capsule radius="0.025" length="0.435259738547"/></geometry>
    </collision>
  </link>
  <link name="right_tarsus">
    <inertial>
      <origin xyz="0.1105 -0.0306 0.0013" rpy="0 0 0"/>
      <mass value="0.782"/>
      <inertia ixx="0.0003964449" ixy="0.0002358234" ixz="4.90343e-05" iyy="0.0135502629" iyz="5.09204e-06" izz="0.013619351"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0.204 -0.02 0" rpy="1.5708 1.47307 1.47307"/>
      <geometry><cylinder radius="0.012" length="0.409956"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.204 -0.02 0" rpy="1.57079632679 1.47306941944 1.47306941944"/>
      <geometry><capsule radius="0.02" length="0.40995609521"/></geometry>
    </collision>
  </link>
  <link name="right_toe">
    <inertial>
      <origin xyz="0.0047 0.0275 0.0001" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.000173561" ixy="0.0001179875" ixz="-1.3895e-06" iyy="0.000167685" iyz="5.845e-07" izz="0.000332249"/>
    </inertial>
    <visual><geometry><sphere radius="0.025"/></geometry></visual>
    <visual>
      <origin xyz="0 0.03 0" rpy="-1.5708 0 0"/>
      <geometry><cylinder radius="0.012" length="0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.02 0" rpy="-1.57079632679 0 0"/>
      <geometry><capsule radius="0.015" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="fixed_pelvis_to_vectorNav" type="fixed">
    <parent link="pelvis"/>
    <child link="vectorNav"/>
    <origin xyz="0.03155 0 -0.07996" rpy="0 0 0"/>
  </joint>
  <joint name="fixed_left" type="fixed">
    <parent link="pelvis"/>
    <child link="left_pelvis_abduction"/>
    <origin xyz="0.021 0.135 0" rpy="0 1.57079632679 0"/>
  </joint>
  <joint name="hip_abduction_left" type="revolute">
    <parent link="left_pelvis_abduction"/>
    <child link="left_pelvis_rotation"/>
    <origin xyz="0 0 -0.07" rpy="0 -1.57079632679 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2618" upper="0.3927" effort="112.5" velocity="12.1475"/>
  </joint>
  <joint name="hip_rotation_left" type="revolute">
    <parent link="left_pelvis_rotation"/>
    <child link="left_hip"/>
    <origin xyz="0 0 -0.09" rpy="0 1.57079632679 -1.57079632679"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.3927" upper="0.3927" effort="112.5" velocity="12.1475"/>
  </joint>
  <joint name="hip_flexion_left" type="revolute">
    <parent link="left_hip"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8727" upper="1.3963" effort="195.2" velocity="8.5085"/>
  </joint>
  <joint name="knee_joint_left" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_knee"/>
    <origin xyz="0.12 0 0.0045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8623" upper="-0.6458" effort="195.2" velocity="8.5085"/>
  </joint>
  <joint name="knee_to_shin_left" type="revolute">
    <parent link="left_knee"/>
    <child link="left_shin"/>
    <origin xyz="0.0607 0.0474 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.349066" upper="0.349066" effort="0" velocity="100.0"/>
  </joint>
  <joint name="ankle_joint_left" type="revolute">
    <parent link="left_shin"/>
    <child link="left_tarsus"/>
    <origin xyz="0.4348 0.02 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.872665" upper="2.96706" effort="0" velocity="100.0"/>
  </joint>
  <joint name="toe_joint_left" type="revolute">
    <parent link="left_tarsus"/>
    <child link="left_toe"/>
    <origin xyz="0.408 -0.04 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4435" upper="-0.5236" effort="45" velocity="11.5192"/>
  </joint>
  <joint name="fixed_right" type="fixed">
    <parent link="pelvis"/>
    <child link="right_pelvis_abduction"/>
    <origin xyz="0.021 -0.135 0" rpy="0 1.57079632679 0"/>
  </joint>
  <joint name="hip_abduction_right" type="revolute">
    <parent link="right_pelvis_abduction"/>
    <child link="right_pelvis_rotation"/>
    <origin xyz="0 0 -0.07" rpy="0 -1.57079632679 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3927" upper="0.2618" effort="112.5" velocity="12.1475"/>
  </joint>
  <joint name="hip_rotation_right" type="revolute">
    <parent link="right_pelvis_rotation"/>
    <child link="right_hip"/>
    <origin xyz="0 0 -0.09" rpy="0 1.57079632679 -1.57079632679"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.3927" upper="0.3927" effort="112.5" velocity="12.1475"/>
  </joint>
  <joint name="hip_flexion_right" type="revolute">
    <parent link="right_hip"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8727" upper="1.3963" effort="195.2" velocity="8.5085"/>
  </joint>
  <joint name="knee_joint_right" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_knee"/>
    <origin xyz="0.12 0 -0.0045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8623" upper="-0.6458" effort="195.2" velocity="8.5085"/>
  </joint>
  <joint name="knee_to_shin_right" type="revolute">
    <parent link="right_knee"/>
    <child link="right_shin"/>
    <origin xyz="0.0607 0.0474 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.349066" upper="0.349066" effort="0" velocity="100.0"/>
  </joint>
  <joint name="ankle_joint_right" type="revolute">
    <parent link="right_shin"/>
    <child link="right_tarsus"/>
    <origin xyz="0.4348 0.02 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.872665" upper="2.96706" effort="0" velocity="100.0"/>
  </joint>
  <joint name="toe_joint_right" type="revolute">
    <parent link="right_tarsus"/>
    <child link="right_toe"/>
    <origin xyz="0.408 -0.04 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4435" upper="-0.5236" effort="45" velocity="11.5192"/>
  </joint>
  <transmission name="hip_abduction_left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_abduction_left"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_abduction_left_motor"><drake:rotor_inertia value="6.1e-05"/><drake:gear_ratio value="25"/></actuator>
  </transmission>
  <transmission name="hip_rotation_left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_rotation_left"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_rotation_left_motor"><drake:rotor_inertia value="6.1e-05"/><drake:gear_ratio value="25"/></actuator>
  </transmission>
  <transmission name="hip_flexion_left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_flexion_left"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_flexion_left_motor"><drake:rotor_inertia value="0.000365"/><drake:gear_ratio value="16"/></actuator>
  </transmission>
  <transmission name="knee_joint_left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="knee_joint_left"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="knee_joint_left_motor"><drake:rotor_inertia value="0.000365"/><drake:gear_ratio value="16"/></actuator>
  </transmission>
  <transmission name="toe_joint_left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="toe_joint_left"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="toe_joint_left_motor"><drake:rotor_inertia value="4.9e-06"/><drake:gear_ratio value="50"/></actuator>
  </transmission>
  <transmission name="hip_abduction_right_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_abduction_right"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_abduction_right_motor"><drake:rotor_inertia value="6.1e-05"/><drake:gear_ratio value="25"/></actuator>
  </transmission>
  <transmission name="hip_rotation_right_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_rotation_right"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_rotation_right_motor"><drake:rotor_inertia value="6.1e-05"/><drake:gear_ratio value="25"/></actuator>
  </transmission>
  <transmission name="hip_flexion_right_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_flexion_right"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_flexion_right_motor"><drake:rotor_inertia value="0.000365"/><drake:gear_ratio value="16"/></actuator>
  </transmission>
  <transmission name="knee_joint_right_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="knee_joint_right"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="knee_joint_right_motor"><drake:rotor_inertia value="0.000365"/><drake:gear_ratio value="16"/></actuator>
  </transmission>
  <transmission name="toe_joint_right_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="toe_joint_right"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="toe_joint_right_motor"><drake:rotor_inertia value="4.9e-06"/><drake:gear_ratio value="50"/></actuator>
  </transmission>
  <drake:collision_filter_group name="left_hip">
    <drake:member link="pelvis"/>
    <drake:member link="left_pelvis_rotation"/>
    <drake:member link="left_hip"/>
    <drake:member link="left_thigh"/>
    <drake:ignored_collision_filter_group name="left_hip"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="left_knee">
    <drake:member link="left_thigh"/>
    <drake:member link="left_knee"/>
    <drake:member link="left_shin"/>
    <drake:ignored_collision_filter_group name="left_knee"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="left_ankle">
    <drake:member link="left_shin"/>
    <drake:member link="left_tarsus"/>
    <drake:member link="left_toe"/>
    <drake:ignored_collision_filter_group name="left_ankle"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="right_hip">
    <drake:member link="pelvis"/>
    <drake:member link="right_pelvis_rotation"/>
    <drake:member link="right_hip"/>
    <drake:member link="right_thigh"/>
    <drake:ignored_collision_filter_group name="right_hip"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="right_knee">
    <drake:member link="right_thigh"/>
    <drake:member link="right_knee"/>
    <drake:member link="right_shin"/>
    <drake:ignored_collision_filter_group name="right_knee"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="right_ankle">
    <drake:member link="right_shin"/>
    <drake:member link="right_tarsus"/>
    <drake:member link="right_toe"/>
    <drake:ignored_collision_filter_group name="right_ankle"/>
  </drake:collision_filter_group>
</robot>
