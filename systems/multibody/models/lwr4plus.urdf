<?xml version="1.0"?>
<!--
  KUKA LWR 4+ (7 DOF), written for dac from the public figures below.

  Conventions
  - World z up; gravity is NOT part of URDF: load with gravity (0, 0, -9.81) (dac's default).
  - The root link `base` is the world (fixed base). Joint frames coincide with the child link
    frames; axes as in the public ROS-style chain: z, -y, z, y, z, -y, z.
  - Joints carry KUKA's names A1 A2 E1 A3 A4 A5 A6 (DH joints 1..7).
  - Inertias are about each link's centre of mass, in link-frame axes (URDF <inertial>).

  Sources
  - S1 "DH": standard DH table of robotics toolboxes, d = [0.31, 0, 0.40, 0, 0.39, 0, 0] m,
    alpha = [pi/2, -pi/2, -pi/2, pi/2, pi/2, -pi/2, 0], flange 0.078 m past joint 7.
  - S2 "ROS chain": public ROS descriptions: base->A1 0.11, ->A2 0.2005, ->E1 0.20, ->A3 0.20,
    ->A4 0.20, ->A5 0.19, ->A6 0.078 m; limits; the usual torque figures.
  - S3 "CAD": CAD-derived public description: masses, centres of mass, inertias.

  Kinematic choice: S2's A1->A2 offset of 0.2005 m makes A2 sit 0.5 mm above S1's 0.31 m.
  This file uses 0.11 + 0.20 = 0.31 m so that the model equals the DH table exactly (tested:
  forward kinematics against S1 for random q). Every other offset is S2's, and they sum to S1.
  With S2's chain, A6's frame (link_7) is at the flange, 0.078 m past the wrist centre where
  A6 meets A5 (S1's joint-7 origin); the `tool` frame is therefore at link_7's origin. To model
  a tool, move the origin of joint `tool_joint`.

  Limits: position +-170 deg on A1 E1 A4 A6 and +-120 deg on A2 A3 A5 (S2); torque: the usual
  figures 176/176/100/100/100/38/38 N m (S2; another source gives 200/200/100/100/100/30/30);
  velocity 110/110/128/128/204/184/184 deg/s (S2), written here in rad/s.
  No joint damping is given by any source (left at 0: set it as a plant parameter).
-->
<robot name="lwr4plus">
  <!-- Visual geometry, for viewers only (no effect on the model): each link a cylinder of about
       the real arm's radius (~0.06 m) from its joint to the next, and a sphere at its joint.
       Cylinders lie along the link frame's z, as in URDF. -->
  <material name="kuka_orange"><color rgba="1.0 0.45 0.0 1.0"/></material>
  <material name="kuka_grey"><color rgba="0.55 0.55 0.58 1.0"/></material>
  <material name="flange_grey"><color rgba="0.25 0.25 0.27 1.0"/></material>
  <material name="tool_red"><color rgba="0.85 0.1 0.1 1.0"/></material>
  <!-- Base: S3 figures. Fixed to the world, so its inertia has no dynamic effect. -->
  <link name="base">
    <inertial>
      <origin xyz="-0.0006 0 0.0482" rpy="0 0 0"/>            <!-- S3 -->
      <mass value="1.210"/>                                   <!-- S3 -->
      <inertia ixx="0.02626" ixy="0" ixz="0" iyy="0.02807" iyz="0" izz="0.03070"/>  <!-- S3 -->
    </inertial>
    <visual>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.11"/></geometry>
      <material name="kuka_grey"/>
    </visual>
  </link>

  <joint name="A1" type="revolute">
    <parent link="base"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>                      <!-- S2 -->
    <axis xyz="0 0 1"/>
    <!-- +-170 deg; 176 N m; 110 deg/s (S2) -->
    <limit lower="-2.96706" upper="2.96706" effort="176" velocity="1.91986"/>
  </joint>

  <!-- Link 1: mass and CoM S3. Inertia ESTIMATE: S3's (0.156, 0.1535, 0.0441) is about 10x that
       of link 3, its mirror image, so link 3's moments are used, with the sign of Iyz flipped for
       the mirror (y -> -y). -->
  <link name="link_1">
    <inertial>
      <origin xyz="0 0.0233 0.1181" rpy="0 0 0"/>             <!-- S3 -->
      <mass value="2.303"/>                                   <!-- S3 -->
      <inertia ixx="0.01561" ixy="0" ixz="0" iyy="0.01535" iyz="0.00319" izz="0.00441"/>  <!-- estimate: link 3 mirrored -->
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <joint name="A2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>                      <!-- S1 (S2: 0.2005), see header -->
    <axis xyz="0 -1 0"/>
    <!-- +-120 deg; 176 N m; 110 deg/s (S2) -->
    <limit lower="-2.0944" upper="2.0944" effort="176" velocity="1.91986"/>
  </joint>

  <link name="link_2">
    <inertial>
      <origin xyz="0 -0.0327 0.0737" rpy="0 0 0"/>            <!-- S3 -->
      <mass value="2.303"/>                                   <!-- S3 -->
      <inertia ixx="0.01423" ixy="0" ixz="0" iyy="0.01413" iyz="0.00228" izz="0.00425"/>  <!-- S3 -->
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <joint name="E1" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>                      <!-- S2 -->
    <axis xyz="0 0 1"/>
    <!-- +-170 deg; 100 N m; 128 deg/s (S2) -->
    <limit lower="-2.96706" upper="2.96706" effort="100" velocity="2.23402"/>
  </joint>

  <link name="link_3">
    <inertial>
      <origin xyz="0 -0.0233 0.1182" rpy="0 0 0"/>            <!-- S3 -->
      <mass value="2.303"/>                                   <!-- S3 -->
      <inertia ixx="0.01561" ixy="0" ixz="0" iyy="0.01535" iyz="-0.00319" izz="0.00441"/>  <!-- S3 -->
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <joint name="A3" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>                      <!-- S2 -->
    <axis xyz="0 1 0"/>
    <!-- +-120 deg; 100 N m; 128 deg/s (S2) -->
    <limit lower="-2.0944" upper="2.0944" effort="100" velocity="2.23402"/>
  </joint>

  <link name="link_4">
    <inertial>
      <origin xyz="0 0.0327 0.0737" rpy="0 0 0"/>             <!-- S3 -->
      <mass value="2.303"/>                                   <!-- S3 -->
      <inertia ixx="0.01423" ixy="0" ixz="0" iyy="0.01413" iyz="-0.00228" izz="0.00425"/>  <!-- S3 -->
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <joint name="A4" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>                      <!-- S2 -->
    <axis xyz="0 0 1"/>
    <!-- +-170 deg; 100 N m; 204 deg/s (S2) -->
    <limit lower="-2.96706" upper="2.96706" effort="100" velocity="3.56047"/>
  </joint>

  <link name="link_5">
    <inertial>
      <origin xyz="0 0.0208 0.0862" rpy="0 0 0"/>             <!-- S3 -->
      <mass value="1.601"/>                                   <!-- S3 -->
      <inertia ixx="0.00881" ixy="0" ixz="0" iyy="0.00814" iyz="0.00261" izz="0.00360"/>  <!-- S3 -->
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
      <material name="kuka_orange"/>
    </visual>
  </link>

  <joint name="A5" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>                      <!-- S2 -->
    <axis xyz="0 -1 0"/>
    <!-- +-120 deg; 38 N m; 184 deg/s (S2) -->
    <limit lower="-2.0944" upper="2.0944" effort="38" velocity="3.21141"/>
  </joint>

  <!-- Link 6 (wrist): mass and CoM S3. Inertia ESTIMATE: S3's figure implies a 0.15 m radius of
       gyration, implausible; recomputed as a solid cylinder r = 0.06 m, h = 0.12 m about the A5
       (y) axis: Iyy = m r^2/2 = 0.0026874, Ixx = Izz = m (3 r^2 + h^2)/12 = 0.0031353. -->
  <link name="link_6">
    <inertial>
      <origin xyz="0 -0.0045 -0.0030" rpy="0 0 0"/>           <!-- S3 -->
      <mass value="1.493"/>                                   <!-- S3 -->
      <inertia ixx="0.0031353" ixy="0" ixz="0" iyy="0.0026874" iyz="0" izz="0.0031353"/>  <!-- estimate: cylinder -->
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.039" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.078"/></geometry>
      <material name="kuka_grey"/>
    </visual>
  </link>

  <joint name="A6" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>                     <!-- S2 (= S1's flange offset) -->
    <axis xyz="0 0 1"/>
    <!-- +-170 deg; 38 N m; 184 deg/s (S2) -->
    <limit lower="-2.96706" upper="2.96706" effort="38" velocity="3.21141"/>
  </joint>

  <!-- Link 7 (flange): mass and CoM S3. Inertia ESTIMATE: S3's figure implies a 0.6 m radius of
       gyration, implausible; recomputed as a solid disc r = 0.04 m, h = 0.0316 m (twice the CoM
       depth) about z: Izz = m r^2/2 = 8.72e-5, Ixx = Iyy = m (3 r^2 + h^2)/12 = 5.267e-5. -->
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 -0.0158" rpy="0 0 0"/>                 <!-- S3 -->
      <mass value="0.109"/>                                   <!-- S3 -->
      <inertia ixx="5.267e-5" ixy="0" ixz="0" iyy="5.267e-5" iyz="0" izz="8.72e-5"/>  <!-- estimate: disc -->
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.02"/></geometry>
      <material name="flange_grey"/>
    </visual>
  </link>

  <!-- The tool (flange) frame: 0.078 m past the wrist centre (S1), which is link_7's origin. -->
  <joint name="tool_joint" type="fixed">
    <parent link="link_7"/>
    <child link="tool"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="tool_red"/>
    </visual>
  </link>
</robot>
