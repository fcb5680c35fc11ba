<?xml version="1.0"?>
<!-- Planar two-link arm with a tip payload in the VERTICAL plane: Ren, Sun & Fu (2014),
     section 5, Figure 1. World z is up (gravity -z); the arm moves in the world x-z plane,
     both joint axes are -y so that a positive angle turns the link from +x towards +z:
     q1 is link 1's angle from the horizontal, q2 link 2's angle relative to link 1.

     Physical parameters. The paper takes them from Ge & Harris (1998) [7] without printing
     them; these are chosen: uniform slender rods, the upper arm longer and heavier than the
     forearm (so lc1 != lc2 and the paper's lc2-for-lc1 misprint in m4bar and G0 matters):
       m1 = 2 kg, l1 = 1 m, lc1 = 0.5 m, I1 = m1 l1^2/12 = 1/6 kg m^2,
       m2 = 1 kg, l2 = 0.8 m, lc2 = 0.4 m, I2 = m2 l2^2/12 = 0.64/12 kg m^2,
     inertias about the centre of mass, normal to the plane (iyy); payload m_p = 0.5 kg, a
     point mass at the tip of link 2 (unknown to the controller).
     The same numbers are the defaults of scenarios/arm2_delay/arm2_delay_config.hpp (the
     analytic model the controller uses); tests/test_arm2_bullet.cpp checks that this file
     and those defaults agree, and the scenario refuses a config that disagrees with it.
     ixx (about the rod's own axis) and izz do not enter planar motion: ixx = 1e-3 kg m^2
     (a rod of about 4 cm diameter), izz = iyy so the triangle inequality holds.

     The payload is its own link on a fixed joint at the tip. A point mass has zero inertia,
     but Bullet and the URDF loader need a positive definite inertia: it gets an isotropic
     1e-12 kg m^2, which changes M by 1e-12 kg m^2 (2e-12 relative to M22 ~ 0.85 kg m^2)
     and is neglected by the analytic model. The scenario may replace the payload mass
     (plant.payload_mass); it must stay positive (Bullet needs positive link masses).

     The joints are revolute with limits of +-2 pi that the engine records but does not
     enforce (the paper's arm has no stops). -->
<robot name="arm2">
  <link name="base">
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0" velocity="0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.16666666666666666" iyz="0" izz="0.16666666666666666"/>
    </inertial>
    <visual><origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
      <material name="link1"><color rgba="0.8 0.3 0.2 1"/></material></visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0" velocity="0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.053333333333333344" iyz="0" izz="0.053333333333333344"/>
    </inertial>
    <visual><origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.04 0.04"/></geometry>
      <material name="link2"><color rgba="0.2 0.6 0.8 1"/></material></visual>
  </link>

  <joint name="payload_joint" type="fixed">
    <parent link="link2"/><child link="payload"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
  </joint>
  <link name="payload">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="payload"><color rgba="0.9 0.8 0.1 1"/></material></visual>
  </link>
</robot>
