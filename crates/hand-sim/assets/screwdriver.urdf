<?xml version="1.0"?>
<!-- Screwdriver of shared/REFERENCE.md, written by assets/tools/generate_urdfs.py. The root link is the tip on the table; roll (x), pitch (y) and yaw (z) turn about the tip; the cap turns freely about the handle axis. -->
<robot name="screwdriver">
  <link name="screwdriver_base">
  </link>
  <joint name="screwdriver_roll" type="revolute">
    <parent link="screwdriver_base"/>
    <child link="roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.57" upper="1.57" effort="100" velocity="10"/>
    <dynamics damping="2.5" friction="0"/>
  </joint>
  <link name="roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1.000000e-09" ixy="0" ixz="0" iyy="1.000000e-09" iyz="0" izz="1.000000e-09"/>
    </inertial>
  </link>
  <joint name="screwdriver_pitch" type="revolute">
    <parent link="roll_link"/>
    <child link="pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="1.57" effort="100" velocity="10"/>
    <dynamics damping="2.5" friction="0"/>
  </joint>
  <link name="pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1.000000e-09" ixy="0" ixz="0" iyy="1.000000e-09" iyz="0" izz="1.000000e-09"/>
    </inertial>
  </link>
  <joint name="screwdriver_yaw" type="continuous">
    <parent link="pitch_link"/>
    <child link="screwdriver_body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0" effort="100" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="screwdriver_body">
    <inertial>
      <origin xyz="0 0 0.1347222222" rpy="0 0 0"/>
      <mass value="0.36"/>
      <inertia ixx="7.630764e-04" ixy="0" ixz="0" iyy="7.713472e-04" iyz="0" izz="6.902083e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.1"/></geometry>
    </visual>
    <collision name="shaft">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.1"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
    </visual>
    <collision name="handle">
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.005" length="0.1"/></geometry>
    </visual>
    <collision name="nub">
      <origin xyz="0 0 0.1" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.005" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="screwdriver_cap" type="continuous">
    <parent link="screwdriver_body"/>
    <child link="cap_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0" effort="100" velocity="10"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="cap_link">
    <inertial>
      <origin xyz="0 0 0.0005" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="5.004167e-07" ixy="0" ixz="0" iyy="5.004167e-07" iyz="0" izz="1.000000e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.001"/></geometry>
    </visual>
    <collision name="cap">
      <origin xyz="0 0 0.0005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.001"/></geometry>
    </collision>
  </link>
</robot>
