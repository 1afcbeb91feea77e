<?xml version="1.0"?>
<!-- Exercise 14's articulated (RRR) arm, as ftsolver.articulated.ArticulatedArm models it:
     joint 1 about the vertical Z axis, the shoulder (joint 2) at height d1 = 1 m about a
     horizontal axis, the elbow (joint 3) parallel to it, d2 = 0; links 2 and 3 thin uniform
     bars (m l^2 / 12 about their centres, none about their own axis), link 1 a thin vertical
     bar on Z.  q2 is the elevation of link 2 above the horizontal (rotation about -y), q3 the
     angle of link 3 relative to link 2.  Efforts: |Q1| <= 180, |Q2| <= 100, |Q3| <= 50 N m. -->
<robot name="articulated_arm">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <mass value="25"/>
      <inertia ixx="2.0833333333333335" ixy="0" ixz="0" iyy="2.0833333333333335" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="1.0"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.6666666666666666" iyz="0" izz="0.6666666666666666"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="180" velocity="100"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="100"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="50" velocity="100"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
</robot>
