<?xml version="1.0"?>
<!-- A link mesh exported in millimetres and written without scale="0.001 0.001 0.001":
     200 m tall beside 0.3 m links (check says so; the file imports as it is). -->
<robot name="mm_mesh">
  <link name="base"><visual><geometry><box size="0.3 0.3 0.1"/></geometry></visual>
    <inertial><mass value="3"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.05"/></inertial></link>
  <link name="arm"><visual><geometry><mesh filename="package://corpus_pkg/meshes/link_mm.stl"/></geometry></visual>
    <inertial><mass value="1"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial></link>
  <link name="hand"><visual><geometry><mesh filename="package://corpus_pkg/meshes/link.stl"/></geometry></visual>
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="5" velocity="2"/></joint>
</robot>
