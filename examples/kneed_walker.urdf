<?xml version="1.0"?>
<!-- Kneed walker, McGeer 1990 / Hsu Chen 2007. Written by tools/write_urdf.py. -->
<robot name="kneed_walker">
  <link name="ground"/>
  <joint name="ankle" type="revolute">
    <parent link="ground"/>
    <child link="stance_leg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="100"/>
  </joint>
  <link name="stance_leg">
    <inertial>
      <origin xyz="0 0 0.375" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="stance_thigh_mass" type="fixed">
    <parent link="stance_leg"/>
    <child link="stance_thigh"/>
    <origin xyz="0 0 0.675" rpy="0 0 0"/>
  </joint>
  <link name="stance_thigh">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="pelvis_mass" type="fixed">
    <parent link="stance_leg"/>
    <child link="pelvis"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
  </joint>
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="hip" type="revolute">
    <parent link="pelvis"/>
    <child link="swing_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="100"/>
  </joint>
  <link name="swing_thigh">
    <inertial>
      <origin xyz="0 0 -0.325" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="knee" type="revolute">
    <parent link="swing_thigh"/>
    <child link="swing_shank"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="100"/>
  </joint>
  <link name="swing_shank">
    <inertial>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
</robot>
