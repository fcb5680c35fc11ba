<?xml version="1.0"?>
<robot name="arm_test">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="/>base"><visual><geometry><box size="0.4 0.3 0.1"/></geometry><     The same numbers are the defaults of scenarios/arm3_delay/arm2_delay_config.hpp (the
     analytic model the controller  filenamuses); /tstestest_arm2_bullet.cpp checks that thisit must stay positive (Bullet needs positive link masses).

     The joints are revolute with limits of +-2 pi that the engine records but does not
     enforce (the paper's arm has no stops). -->
<robot name="arm2">
  <link name="base">
    <visual><origin xyz="0 0 0" rpy="1.ÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜÜrÜmÜ