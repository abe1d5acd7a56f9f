<?xml version="1.0"?>
<!--
  Planar 2-link arm for dac's closed-form tests (not from the paper: figures chosen).
  Joints about z, links along x at q = 0, motion in the x-y plane. Load with gravity
  (0, -9.81, 0): gravity along -y (URDF has no gravity element).
  Links are solid cylinders along x, centre of mass at mid-length:
    link_1: l1 = 0.5 m, m1 = 1.5 kg, r = 0.025 m: Izz = Iyy = m (3 r^2 + l^2)/12 = 0.031484375,
            Ixx = m r^2/2 = 0.00046875
    link_2: l2 = 0.4 m, m2 = 1.0 kg, r = 0.025 m: Izz = Iyy = 0.0134895833, Ixx = 0.0003125
  The end_effector frame is at the tip of link_2.
-->
<robot name="planar2">
  <!-- Visual geometry, for viewers only (no effect on the model): each link a cylinder along
       its x axis (r = 0.025 m; URDF cylinders lie along z, hence the pitch of pi/2), a sphere
       at its joint; the base a box. -->
  <material name="link_blue"><color rgba="0.2 0.45 0.8 1.0"/></material>
  <material name="joint_grey"><color rgba="0.35 0.35 0.38 1.0"/></material>
  <material name="tool_red"><color rgba="0.85 0.1 0.1 1.0"/></material>
  <link name="base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.05"/></geometry>
      <material name="joint_grey"/>
    </visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="5"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00046875" ixy="0" ixz="0" iyy="0.031484375" iyz="0" izz="0.031484375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="joint_grey"/>
    </visual>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.5"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="5"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0003125" ixy="0" ixz="0" iyy="0.0134895833" iyz="0" izz="0.0134895833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="joint_grey"/>
    </visual>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link_2"/>
    <child link="end_effector"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
  <link name="end_effector">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="tool_red"/>
    </visual>
  </link>
</robot>
