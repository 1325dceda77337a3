<?xml version="1.0"?>
<!-- Links with several visuals of several colours (one without a material), named
     visuals and collisions, a robot-level material and a texture. -->
<robot name="colours_names">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <material name="skin"><texture filename="skin.png"/></material>
  <link name="base">
    <visual name="body"><origin xyz="0 0 0.1"/><geometry><box size="0.2 0.2 0.2"/></geometry><material name="red"/></visual>
    <visual name="lamp"><origin xyz="0 0 0.3" rpy="0 0.5 0"/><geometry><sphere radius="0.05"/></geometry><material name="blue"><color rgba="0 0 1 0.5"/></material></visual>
    <visual><geometry><cylinder radius="0.02" length="0.5"/></geometry></visual>
    <collision name="body_hull"><origin xyz="0 0 0.1"/><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="head">
    <visual name="face"><geometry><sphere radius="0.08"/></geometry><material name="skin"/></visual>
    <visual name="eye"><origin xyz="0.07 0 0.02"/><geometry><sphere radius="0.01"/></geometry><material name="blue"/></visual>
    <collision name="head_ball"><geometry><sphere radius="0.08"/></geometry></collision>
    <inertial><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="neck" type="revolute"><parent link="base"/><child link="head"/><origin xyz="0 0 0.45"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="2" velocity="1"/></joint>
</robot>
