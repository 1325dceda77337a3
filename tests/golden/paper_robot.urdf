<?xml version="1.0"?>
<robot name="paper_robot">
  <link name="robot">
    <visual>
      <origin xyz="1 1.5 0.25" rpy="0 0 0"/>
      <geometry><box size="2 3 0.5"/></geometry>
    </visual>
  </link>
  <link name="arm1">
    <visual>
      <origin xyz="0 0 2.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="5"/></geometry>
    </visual>
  </link>
  <link name="arm2">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="2"/></geometry>
    </visual>
  </link>
  <link name="arm3">
    <visual>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <geometry><box size="1 5 0.5"/></geometry>
    </visual>
  </link>
  <link name="arm4">
    <visual>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <geometry><box size="1 5 0.5"/></geometry>
    </visual>
  </link>
  <joint name="arm1" type="revolute">
    <parent link="robot"/>
    <child link="arm1"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="100" velocity="2"/>
  </joint>
  <joint name="arm2" type="revolute">
    <parent link="arm1"/>
    <child link="arm2"/>
    <origin xyz="0 0 4" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="100" velocity="2"/>
  </joint>
  <joint name="arm3" type="revolute">
    <parent link="arm2"/>
    <child link="arm3"/>
    <origin xyz="0 0 -1.5" rpy="0 0 0.785398163397448"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="100" velocity="2"/>
  </joint>
  <joint name="arm4" type="revolute">
    <parent link="arm3"/>
    <child link="arm4"/>
    <origin xyz="0 4 -0.5" rpy="0 0 1.5707963267949"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="100" velocity="2"/>
  </joint>
</robot>
