<?xml version="1.0"?>
<robot name="test_arm_4">
  <material name="steel"><color rgba="0.6 0.62 0.66 1"/></material>
  <link name="base"><visual><origin xyz="0 0 0.15"/><geometry><box size="0.25 0.25 0.3"/></geometry><material name="grey"><color rgba="0.3 0.3 0.3 1"/></material></visual></link>
  <joint name="joint1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8" upper="2.8" effort="100" velocity="2"/></joint>
  <link name="link1"><visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.04" length="0.1"/></geometry><material name="steel"/></visual><inertial><origin xyz="0 0 0.05"/><mass value="4.0"/><inertia ixx="0.004933333333333334" ixy="0" ixz="0" iyy="0.004933333333333334" iyz="0" izz="0.0032"/></inertial></link>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="2.0" effort="100" velocity="2"/></joint>
  <link name="link2"><visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry><material name="orange"><color rgba="0.9 0.45 0.1 1"/></material></visual><inertial><origin xyz="0 0 0.2"/><mass value="3.3"/><inertia ixx="0.045320000000000006" ixy="0" ixz="0" iyy="0.045320000000000006" iyz="0" izz="0.00264"/></inertial></link>
  <joint name="joint3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.2" upper="2.6" effort="100" velocity="2"/></joint>
  <link name="link3"><visual><origin xyz="0 0 0.175"/><geometry><cylinder radius="0.04" length="0.35"/></geometry><material name="steel"/></visual><inertial><origin xyz="0 0 0.175"/><mass value="2.6"/><inertia ixx="0.027581666666666668" ixy="0" ixz="0" iyy="0.027581666666666668" iyz="0" izz="0.0020800000000000003"/></inertial></link>
  <joint name="joint4" type="revolute"><parent link="link3"/><child link="link4"/><origin xyz="0 0 0.35" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.8" upper="2.6" effort="100" velocity="2"/></joint>
  <link name="link4"><visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.04" length="0.1"/></geometry><material name="orange"><color rgba="0.9 0.45 0.1 1"/></material></visual><inertial><origin xyz="0 0 0.05"/><mass value="1.9000000000000004"/><inertia ixx="0.002343333333333334" ixy="0" ixz="0" iyy="0.002343333333333334" iyz="0" izz="0.0015200000000000003"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link="link4"/><child link="tool"/><origin xyz="0 0 0.05"/></joint>
  <link name="tool"><visual><geometry><sphere radius="0.03"/></geometry><material name="steel"/></visual></link>
</robot>
