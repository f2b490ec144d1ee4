<?xml version="1.0"?>
<robot name="test_arm_5">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="100" velocity="2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.004933333333333334" ixy="0" ixz="0" iyy="0.004933333333333334" iyz="0" izz="0.0032"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.045320000000000006" ixy="0" ixz="0" iyy="0.045320000000000006" iyz="0" izz="0.00264"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.2" upper="2.6" effort="100" velocity="2"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.027581666666666668" ixy="0" ixz="0" iyy="0.027581666666666668" iyz="0" izz="0.0020800000000000003"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.8" upper="2.6" effort="100" velocity="2"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.9000000000000004"/>
      <inertia ixx="0.002343333333333334" ixy="0" ixz="0" iyy="0.002343333333333334" iyz="0" izz="0.0015200000000000003"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="2.6" effort="100" velocity="2"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.2000000000000002"/>
      <inertia ixx="0.0014800000000000004" ixy="0" ixz="0" iyy="0.0014800000000000004" iyz="0" izz="0.0009600000000000001"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link5"/>
    <child link="tool"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
