<?xml version="1.0"?>
<!-- An arm whose visuals are package:// and relative meshes (in corpus_pkg/), scaled
     and mirrored, with inertials of its own (so no mesh needs reading to import). -->
<robot name="arm_meshes">
  <link name="base">
    <visual><geometry><mesh filename="package://corpus_pkg/meshes/link.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://corpus_pkg/meshes/link.stl" scale="1.5 1.5 1"/></geometry></collision>
    <inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="upper">
    <visual><origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/><geometry><mesh filename="corpus_pkg/meshes/link.stl" scale="1 -1 1"/></geometry></visual>
    <inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="fore">
    <visual><geometry><mesh filename="package://corpus_pkg/meshes/finger.obj" scale="2 2 2"/></geometry></visual>
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="2"/><dynamics damping="0.3" friction="0.1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0 0 0.2" rpy="0.1 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="20" velocity="3"/></joint>
</robot>
