<?xml version="1.0"?>
<robot name="arm_test">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base"><visual><geometry><box size="0.4 0.3 0.1"/></geometry><material name="blue"/></visual></link>
  <link name="arm"><inertial><origin xyz="0 0 -0.25"/><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.04" length="0.5"/></geometry></visual>
    <visual><geometry><sphere radius="0.06"/></geometry><material name="red"><color rgba="1 0 0 0.5"/></material></visual>
    <collision><geometry><mesh filename="package://robot/meshes/arm.stl" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint><joint name="back" type="fixed"><parent link="arm"/><child link="base"/></joint>
</robot>
