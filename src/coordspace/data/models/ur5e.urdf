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
  Inertia tensors: NOT published by UR on that page. APPROXIMATION (ours): each link a uniform
  solid cylinder about its centre of mass, of the link's mass, axis along a DH-frame axis:
      link 1: axis y1 (vertical), r 0.06 m, length 0.15 m
      link 2: axis x2 (along the upper arm), r 0.06 m, length 0.425 m
      link 3: axis x3 (along the forearm), r 0.05 m, length 0.3922 m
      link 4, 5: axis z, r 0.045 m, length 0.12 m;   link 6: axis z, r 0.0375 m, length 0.0345 m
  (I_axis = m r^2 / 2, I_transverse = m (3 r^2 + L^2) / 12), in the spirit of the cylinder
  approximation of ROS-Industrial's legacy ur_description; good for planning, not for
  identification-grade torque prediction.

  Limits. Torque: 150 N m for joints 1-3 (UR size-3 joints) and 28 N m for joints 4-6
  (size-1 joints), the UR5e values of Universal Robots' ur_description joint_limits.yaml.
  Speed: the UR5e data sheet (Universal Robots, "UR5e technical specifications") gives
  180 deg/s for every joint (base, shoulder, elbow, wrists 1-3) = pi rad/s; the 360 deg/s
  wrists of the CB3 UR5 do not apply to the e-Series. Joint ranges: +-360 deg = +-2 pi rad.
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
      <inertia ixx="0.010436775" ixy="0" ixz="0" iyy="0.0067698" iyz="0" izz="0.010436775"/>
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
      <inertia ixx="0.0145044" ixy="0" ixz="0" iyy="0.1285418875" iyz="0" izz="0.1285418875"/>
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
      <inertia ixx="0.0035575" ixy="0" ixz="0" iyy="0.03825992589" iyz="0" izz="0.03825992589"/>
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
      <inertia ixx="0.0023375625" ixy="0" ixz="0" iyy="0.0023375625" iyz="0" izz="0.001387125"/>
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
      <inertia ixx="0.002218125" ixy="0" ixz="0" iyy="0.002218125" iyz="0" izz="0.00131625"/>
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
      <inertia ixx="0.00016452375" ixy="0" ixz="0" iyy="0.00016452375" iyz="0" izz="0.000256640625"/>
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
