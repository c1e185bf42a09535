<?xml version="1.0"?>
<!--
  The demo's planar SCARA (coordspace/data/two_scara.yaml) as a URDF: two revolute joints
  about z, links along x in the xy plane, so that with the base at the origin and gravity 0
  it reproduces coordspace.robots.arm.PlanarArm (FK, Jacobian, M, C, torques; tested to 1e-9).

  Link 1: length 0.5 m, mass 4 kg, centre of mass 0.22 m along the link, inertia about the
  centre of mass about the joint (z) axis 0.09 kg m^2.
  Link 2: length 0.4 m, mass 2 kg, centre of mass 0.2 m, inertia m l^2 / 12 = 2 * 0.4^2 / 12
  = 0.02666... kg m^2 (PlanarArm's uniform-rod default).
  Only izz enters the dynamics of z-axis joints; ixx (m r^2 / 2 with the capsule radius) and
  iyy (= izz) just make the tensors physical.
  Limits as in two_scara.yaml: torque 25 and 7 N m, speed 6 and 8 rad/s, positions
  +-2.6 and +-2.7 rad. The tool point (tool0) is at the end of link 2.
-->
<robot name="scara">
  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="25" velocity="6"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.22 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.09"/>
    </inertial>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7" upper="2.7" effort="7" velocity="8"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.000625" ixy="0" ixz="0" iyy="0.026666666666666668" iyz="0"
               izz="0.026666666666666668"/>
    </inertial>
  </link>

  <joint name="link2-tool0_fixed_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool0"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
