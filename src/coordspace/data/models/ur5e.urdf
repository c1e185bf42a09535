<?xml version="1.0"?>
<!--
  Universal Robots UR5e, kinematics and dynamics only (no meshes: loads offline).

  Kinematics: Universal Robots, "DH parameters for calculations of kinematics and dynamics"
  (universal-robots.com, support article), UR5e, standard DH convention
  T(i-1, i) = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i):
      d     = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996]   [m]
      a     = [0, -0.425, -0.3922, 0, 0, 0]             [m]
      alpha = [pi/2, 0, 0, pi/2, -pi/2, 0]              [rad]
  Frames of this file: the frame of link i (the child of joint i) is DH frame i-1 turned by
  theta_i about its z axis (the joint axis); joint i+1's origin is then Tz(d_i) Tx(a_i)
  Rx(alpha_i), i.e. xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0). tool0 (the flange) is DH
  frame 6, so the forward kinematics of tool0 equals the DH product exactly (tested).
  The UR's physical shoulder/elbow offsets (0.138 m, -0.131 m along the joint axes) cancel
  in the DH model and are absent here; they appear only in the centres of mass below.

  Dynamics, same UR page: masses [3.761, 8.058, 2.846, 1.37, 1.3, 0.365] kg and the centres
  of mass in DH frame i:
      link 1 [0, -0.02561, 0.00193]   link 2 [0.2125, 0, 0.11336]   link 3 [0.15, 0, 0.0265]
      link 4 [0, -0.0018, 0.01634]    link 5 [0, 0.0018, 0.01634]   link 6 [0, 0, -0.001159]
  Each <inertial> origin below is DH frame i's pose in link frame i composed with that
  centre of mass: xyz = (a_i, 0, d_i) + Rx(alpha_i) com_i, rpy = (alpha_i, 0, 0), so the
  inertia tensor is expressed along DH frame i's axes.
  Inertia tensors: NOT published by UR on that page. We use those of Universal Robots' ROS 2
  description (github.com/UniversalRobots/Universal_Robots_ROS2_Description,
  config/ur5e/physical_parameters.yaml, "tensor"), about the centre of mass, along the axes
  of its inertial frames (rpy = (alpha_i, 0, 0), as here). That description's link frames
  differ from this file's by translations along the joint axes only (its centres of mass
  are this file's shifted by d_i), so its tensors apply here unchanged. They are CAD-derived
  values, not identified ones.

  Limits, as in the same description's config/ur5e/joint_limits.yaml, whose sources are
  Universal Robots, "e-Series User Manual, UR5e" (version 5.8) and UR's support article
  "Max. joint torques": torque 150 N m for joints 1-3 (size-3 joints) and 28 N m for joints
  4-6 (size-1 joints); speed 180 deg/s = pi rad/s for EVERY joint (the UR5e data sheet's
  joint speeds; the 360 deg/s wrists of the CB3 UR5 do not apply to the e-Series); ranges
  +-360 deg = +-2 pi rad (the description halves the elbow's to +-pi for MoveIt; we keep the
  data sheet's +-2 pi).
-->
<robot name="ur5e">
  <link name="base_link"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 0.13689" rpy="1.5707963267948966 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.00700210" ixy="0.00000073" ixz="-0.00001053" iyy="0.00648091" iyz="0.00049994" izz="0.00657286"/>
    </inertial>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.01505885" ixy="-0.00005400" ixz="0.00000563" iyy="0.33388086" iyz="-0.00000181" izz="0.33247207"/>
    </inertial>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2422 0 0.0265" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.00399632" ixy="-0.00001365" ixz="0.00137272" iyy="0.07879254" iyz="-0.00000660" izz="0.07848510"/>
    </inertial>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 0.1315" rpy="1.5707963267948966 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00165491" ixy="-0.00000282" ixz="-0.00000438" iyy="0.00135962" iyz="0.00010157" izz="0.00126279"/>
    </inertial>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 0.0979" rpy="-1.5707963267948966 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00135617" ixy="-0.00000274" ixz="0.00000444" iyy="0.00127827" iyz="-0.00005048" izz="0.00096614"/>
    </inertial>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.098441" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.00018694" ixy="0.00000006" ixz="-0.00000017" iyy="0.00018908" iyz="-0.00000092" izz="0.00025756"/>
    </inertial>
  </link>

  <!-- the flange: DH frame 6 -->
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
