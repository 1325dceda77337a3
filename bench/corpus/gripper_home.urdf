<?xml version="1.0"?>
<!-- An Interbotix-like gripper: prismatic fingers whose limits exclude 0, the right one
     a mimic of the left (multiplier -1), vendor elements (transmission, gazebo),
     <dynamics> on a fixed joint and a <safety_controller>. -->
<robot name="gripper_home">
  <link name="base"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><box size="0.1 0.04 0.02"/></geometry></visual></link>
  <link name="palm"><inertial><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <link name="left_finger"><inertial><mass value="0.02"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></visual></link>
  <link name="right_finger"><inertial><mass value="0.02"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></visual></link>
  <joint name="palm_joint" type="fixed"><parent link="base"/><child link="palm"/><origin xyz="0 0 0.01"/><dynamics damping="0.1"/></joint>
  <joint name="left_finger" type="prismatic"><parent link="palm"/><child link="left_finger"/><axis xyz="1 0 0"/>
    <limit lower="0.015" upper="0.037" effort="5" velocity="1"/><safety_controller soft_lower_limit="0.016" soft_upper_limit="0.036" k_position="100" k_velocity="10"/></joint>
  <joint name="right_finger" type="prismatic"><parent link="palm"/><child link="right_finger"/><axis xyz="1 0 0"/>
    <limit lower="-0.037" upper="-0.015" effort="5" velocity="1"/><mimic joint="left_finger" multiplier="-1" offset="0"/></joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type></transmission>
  <gazebo reference="base"><material>Gazebo/Grey</material></gazebo>
</robot>
