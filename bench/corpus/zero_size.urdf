<?xml version="1.0"?>
<!-- Shapes of size 0 (Pinocchio loads them; they draw nothing), as public files have
     for sensor frames. -->
<robot name="zero_size">
  <link name="base">
    <visual><geometry><box size="0.3 0.3 0.1"/></geometry></visual>
    <inertial><mass value="3"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.05"/></inertial>
  </link>
  <link name="camera">
    <visual><geometry><box size="0 0 0"/></geometry></visual>
    <collision><geometry><sphere radius="0"/></geometry></collision>
  </link>
  <link name="wheel">
    <visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.02"/></geometry></visual>
    <inertial><mass value="0.2"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0002"/></inertial>
  </link>
  <joint name="camera_joint" type="fixed"><parent link="base"/><child link="camera"/><origin xyz="0.15 0 0.05"/></joint>
  <joint name="wheel_joint" type="continuous"><parent link="base"/><child link="wheel"/><origin xyz="0 0.17 0"/><axis xyz="0 1 0"/></joint>
</robot>
