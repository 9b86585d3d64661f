<?xml version="1.0"?>
<!-- Allegro right hand, written from published dimensions (shared/REFERENCE.md) by assets/tools/generate_urdfs.py. Joint order 0-3 index, 4-7 middle, 8-11 ring, 12-15 thumb. Each fingertip carries a sphere on its contact frame *_ee. -->
<robot name="allegro_right">
  <link name="palm_link">
    <inertial>
      <origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/>
      <mass value="0.415"/>
      <inertia ixx="7.537092e-04" ixy="0" ixz="0" iyy="3.696834e-04" iyz="0" izz="4.991634e-04"/>
    </inertial>
    <visual>
      <origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/>
      <geometry><box size="0.0408 0.113 0.095"/></geometry>
    </visual>
    <collision name="palm_collision">
      <origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/>
      <geometry><box size="0.0408 0.113 0.095"/></geometry>
    </collision>
  </link>
  <joint name="joint_0.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_0.0"/>
    <origin xyz="0 0.0435 -0.001542" rpy="-0.0873 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_0.0">
    <inertial>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <mass value="0.0127"/>
      <inertia ixx="1.085014e-06" ixy="0" ixz="0" iyy="6.912187e-07" iyz="0" izz="1.206934e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </visual>
    <collision name="link_0.0_collision">
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </collision>
  </link>
  <joint name="joint_1.0" type="revolute">
    <parent link="link_0.0"/>
    <child link="link_1.0"/>
    <origin xyz="0 0 0.0204" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_1.0">
    <inertial>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <mass value="0.065"/>
      <inertia ixx="1.989135e-05" ixy="0" ixz="0" iyy="1.787587e-05" iyz="0" izz="6.177221e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </visual>
    <collision name="link_1.0_collision">
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </collision>
  </link>
  <joint name="joint_2.0" type="revolute">
    <parent link="link_1.0"/>
    <child link="link_2.0"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_2.0">
    <inertial>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <mass value="0.0447"/>
      <inertia ixx="8.309767e-06" ixy="0" ixz="0" iyy="6.923732e-06" iyz="0" izz="4.248027e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </visual>
    <collision name="link_2.0_collision">
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </collision>
  </link>
  <joint name="joint_3.0" type="revolute">
    <parent link="link_2.0"/>
    <child link="link_3.0"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_3.0">
    <inertial>
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <mass value="0.0404"/>
      <inertia ixx="3.407908e-06" ixy="0" ixz="0" iyy="2.155205e-06" iyz="0" izz="3.839380e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.016"/></geometry>
    </visual>
    <collision name="link_3.0_collision">
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.016"/></geometry>
    </collision>
  </link>
  <joint name="index_tip_joint" type="fixed">
    <parent link="link_3.0"/>
    <child link="index_tip"/>
    <origin xyz="-0.013 0 0.016" rpy="1.570796327 0 1.570796327"/>
  </joint>
  <link name="index_tip">
  </link>
  <joint name="index_ee_joint" type="fixed">
    <parent link="index_tip"/>
    <child link="index_ee"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/>
  </joint>
  <link name="index_ee">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0404"/>
      <inertia ixx="3.033070e-06" ixy="0" ixz="0" iyy="3.033070e-06" iyz="0" izz="3.033070e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </visual>
    <collision name="index_ee_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </collision>
  </link>
  <joint name="joint_4.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_4.0"/>
    <origin xyz="0 0 0.0007" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_4.0">
    <inertial>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <mass value="0.0127"/>
      <inertia ixx="1.085014e-06" ixy="0" ixz="0" iyy="6.912187e-07" iyz="0" izz="1.206934e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </visual>
    <collision name="link_4.0_collision">
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </collision>
  </link>
  <joint name="joint_5.0" type="revolute">
    <parent link="link_4.0"/>
    <child link="link_5.0"/>
    <origin xyz="0 0 0.0204" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_5.0">
    <inertial>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <mass value="0.065"/>
      <inertia ixx="1.989135e-05" ixy="0" ixz="0" iyy="1.787587e-05" iyz="0" izz="6.177221e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </visual>
    <collision name="link_5.0_collision">
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </collision>
  </link>
  <joint name="joint_6.0" type="revolute">
    <parent link="link_5.0"/>
    <child link="link_6.0"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_6.0">
    <inertial>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <mass value="0.0447"/>
      <inertia ixx="8.309767e-06" ixy="0" ixz="0" iyy="6.923732e-06" iyz="0" izz="4.248027e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </visual>
    <collision name="link_6.0_collision">
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </collision>
  </link>
  <joint name="joint_7.0" type="revolute">
    <parent link="link_6.0"/>
    <child link="link_7.0"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_7.0">
    <inertial>
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <mass value="0.0404"/>
      <inertia ixx="3.407908e-06" ixy="0" ixz="0" iyy="2.155205e-06" iyz="0" izz="3.839380e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.016"/></geometry>
    </visual>
    <collision name="link_7.0_collision">
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.016"/></geometry>
    </collision>
  </link>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="link_7.0"/>
    <child link="middle_tip"/>
    <origin xyz="-0.013 0 0.016" rpy="1.570796327 0 1.570796327"/>
  </joint>
  <link name="middle_tip">
  </link>
  <joint name="middle_ee_joint" type="fixed">
    <parent link="middle_tip"/>
    <child link="middle_ee"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/>
  </joint>
  <link name="middle_ee">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0404"/>
      <inertia ixx="3.033070e-06" ixy="0" ixz="0" iyy="3.033070e-06" iyz="0" izz="3.033070e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </visual>
    <collision name="middle_ee_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </collision>
  </link>
  <joint name="joint_8.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_8.0"/>
    <origin xyz="0 -0.0435 -0.001542" rpy="0.0873 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_8.0">
    <inertial>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <mass value="0.0127"/>
      <inertia ixx="1.085014e-06" ixy="0" ixz="0" iyy="6.912187e-07" iyz="0" izz="1.206934e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </visual>
    <collision name="link_8.0_collision">
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </collision>
  </link>
  <joint name="joint_9.0" type="revolute">
    <parent link="link_8.0"/>
    <child link="link_9.0"/>
    <origin xyz="0 0 0.0204" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_9.0">
    <inertial>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <mass value="0.065"/>
      <inertia ixx="1.989135e-05" ixy="0" ixz="0" iyy="1.787587e-05" iyz="0" izz="6.177221e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </visual>
    <collision name="link_9.0_collision">
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </collision>
  </link>
  <joint name="joint_10.0" type="revolute">
    <parent link="link_9.0"/>
    <child link="link_10.0"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_10.0">
    <inertial>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <mass value="0.0447"/>
      <inertia ixx="8.309767e-06" ixy="0" ixz="0" iyy="6.923732e-06" iyz="0" izz="4.248027e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </visual>
    <collision name="link_10.0_collision">
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </collision>
  </link>
  <joint name="joint_11.0" type="revolute">
    <parent link="link_10.0"/>
    <child link="link_11.0"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_11.0">
    <inertial>
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <mass value="0.0404"/>
      <inertia ixx="3.407908e-06" ixy="0" ixz="0" iyy="2.155205e-06" iyz="0" izz="3.839380e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.016"/></geometry>
    </visual>
    <collision name="link_11.0_collision">
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.016"/></geometry>
    </collision>
  </link>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="link_11.0"/>
    <child link="ring_tip"/>
    <origin xyz="-0.013 0 0.016" rpy="1.570796327 0 1.570796327"/>
  </joint>
  <link name="ring_tip">
  </link>
  <joint name="ring_ee_joint" type="fixed">
    <parent link="ring_tip"/>
    <child link="ring_ee"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/>
  </joint>
  <link name="ring_ee">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0404"/>
      <inertia ixx="3.033070e-06" ixy="0" ixz="0" iyy="3.033070e-06" iyz="0" izz="3.033070e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </visual>
    <collision name="ring_ee_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </collision>
  </link>
  <joint name="joint_12.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_12.0"/>
    <origin xyz="-0.0182 0.019333 -0.045987" rpy="0 -1.6581 -1.5708"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.263" upper="1.5" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_12.0">
    <inertial>
      <origin xyz="0 0 0.00895" rpy="0 0 0"/>
      <mass value="0.0176"/>
      <inertia ixx="1.579101e-06" ixy="0" ixz="0" iyy="1.033369e-06" iyz="0" izz="1.672601e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.00895" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0179"/></geometry>
    </visual>
    <collision name="link_12.0_collision">
      <origin xyz="0 0 0.00895" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0179"/></geometry>
    </collision>
  </link>
  <joint name="joint_13.0" type="revolute">
    <parent link="link_12.0"/>
    <child link="link_13.0"/>
    <origin xyz="-0.027 0.005 0.0399" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.105" upper="1.163" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_13.0">
    <inertial>
      <origin xyz="0 0 0.00885" rpy="0 0 0"/>
      <mass value="0.0119"/>
      <inertia ixx="1.060627e-06" ixy="0" ixz="0" iyy="6.916379e-07" iyz="0" izz="1.130907e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.00885" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0177"/></geometry>
    </visual>
    <collision name="link_13.0_collision">
      <origin xyz="0 0 0.00885" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0177"/></geometry>
    </collision>
  </link>
  <joint name="joint_14.0" type="revolute">
    <parent link="link_13.0"/>
    <child link="link_14.0"/>
    <origin xyz="0 0 0.0177" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.189" upper="1.644" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_14.0">
    <inertial>
      <origin xyz="0 0 0.0257" rpy="0 0 0"/>
      <mass value="0.038"/>
      <inertia ixx="1.076100e-05" ixy="0" ixz="0" iyy="9.582713e-06" iyz="0" izz="3.611298e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0257" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0514"/></geometry>
    </visual>
    <collision name="link_14.0_collision">
      <origin xyz="0 0 0.0257" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0514"/></geometry>
    </collision>
  </link>
  <joint name="joint_15.0" type="revolute">
    <parent link="link_14.0"/>
    <child link="link_15.0"/>
    <origin xyz="0 0 0.0514" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.162" upper="1.719" effort="10" velocity="0.5"/>
  </joint>
  <link name="link_15.0">
    <inertial>
      <origin xyz="0 0 0.02115" rpy="0 0 0"/>
      <mass value="0.0388"/>
      <inertia ixx="8.230579e-06" ixy="0" ixz="0" iyy="7.027488e-06" iyz="0" izz="3.687326e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02115" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0423"/></geometry>
    </visual>
    <collision name="link_15.0_collision">
      <origin xyz="0 0 0.02115" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0423"/></geometry>
    </collision>
  </link>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="link_15.0"/>
    <child link="thumb_tip"/>
    <origin xyz="-0.013 0 0.0315" rpy="1.570796327 0 1.570796327"/>
  </joint>
  <link name="thumb_tip">
  </link>
  <joint name="thumb_ee_joint" type="fixed">
    <parent link="thumb_tip"/>
    <child link="thumb_ee"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/>
  </joint>
  <link name="thumb_ee">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0404"/>
      <inertia ixx="3.033070e-06" ixy="0" ixz="0" iyy="3.033070e-06" iyz="0" izz="3.033070e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </visual>
    <collision name="thumb_ee_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0137"/></geometry>
    </collision>
  </link>
</robot>
