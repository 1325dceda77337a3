<?xml version="1.0"?>
<!-- A base with continuous wheels (one with a <limit> of effort and velocity only, one
     without), a prismatic lift and a rotated joint origin. -->
<robot name="wheels">
  <link name="chassis"><visual><geometry><box size="0.5 0.3 0.1"/></geometry></visual>
    <inertial><mass value="10"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial></link>
  <link name="left_wheel"><visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.03"/></geometry></visual>
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0016"/></inertial></link>
  <link name="right_wheel"><visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.03"/></geometry></visual>
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0016"/></inertial></link>
  <link name="mast"><visual><origin xyz="0 0 0.25"/><geometry><box size="0.05 0.05 0.5"/></geometry></visual>
    <inertial><origin xyz="0 0 0.25"/><mass value="1"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.0005"/></inertial></link>
  <joint name="left_wheel_joint" type="continuous"><parent link="chassis"/><child link="left_wheel"/><origin xyz="0 0.17 -0.02"/><axis xyz="0 1 0"/><limit effort="10" velocity="15"/></joint>
  <joint name="right_wheel_joint" type="continuous"><parent link="chassis"/><child link="right_wheel"/><origin xyz="0 -0.17 -0.02" rpy="0 0 3.141592653589793"/><axis xyz="0 -1 0"/></joint>
  <joint name="lift" type="prismatic"><parent link="chassis"/><child link="mast"/><origin xyz="0.1 0 0.05" rpy="0.01 -0.02 0.3"/><axis xyz="0 0 1"/><limit lower="0" upper="0.4" effort="100" velocity="0.2"/></joint>
</robot>
