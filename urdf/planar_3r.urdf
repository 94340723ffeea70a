<?xml version="1.0"?>
<!--
  A three-link planar arm (not from the paper): an example for the planar pose
  task (cartesian_smc.tasks.PlanarPoseTask), the position of the tool in the
  x-y plane and its angle about z, m = n = 3.

    l1 = 0.4 m, l2 = 0.3 m, tool 0.1 m beyond joint 3,
    m1 = 3 kg, m2 = 2 kg, m3 = 0.5 kg, centres of mass at 0.2, 0.15 and
    0.05 m along each link, I_zz = 0.04, 0.02 and 0.002 kg m^2 about them
    (slender bars along x; ixx small, iyy = izz).

  All joints rotate about z.  Limits: +/- 3 rad, 5 rad/s; effort 100, 60 and
  30 N m.  The URDF says nothing about gravity: by default the toolkit puts it
  along -z, normal to the plane (a horizontal arm, g(q) = 0); gravity="in_plane"
  makes the arm vertical.
-->
<robot name="planar_3r">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link1_blue"><color rgba="0.12 0.47 0.71 1"/></material>
  <material name="link2_orange"><color rgba="1.0 0.50 0.05 1"/></material>
  <material name="link3_green"><color rgba="0.17 0.63 0.17 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.04"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="5"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.05 0.03"/></geometry>
      <material name="link1_blue"/>
    </visual>
    <visual>
      <geometry><cylinder radius="0.035" length="0.05"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="60" velocity="5"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.3 0.04 0.03"/></geometry>
      <material name="link2_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="30" velocity="5"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.1 0.03 0.02"/></geometry>
      <material name="link3_green"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.04"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
