<?xml version="1.0"?>
<robot name="paper_robot">
  <link name="robot">
    <inertial>
      <origin xyz="1 1.5 0.25" rpy="0 0 0"/>
      <mass value="3000"/>
      <inertia ixx="2312.5" ixy="0" ixz="0" iyy="1062.5" iyz="0" izz="3250"/>
    </inertial>
    <visual>
      <origin xyz="1 1.5 0.25" rpy="0 0 0"/>
      <geometry><box size="2 3 0.5"/></geometry>
    </visual>
    <collision>
      <origin xyz="1 1.5 0.25" rpy="0 0 0"/>
      <geometry><box size="2 3 0.5"/></geometry>
    </collision>
  </link>
  <link name="arm1">
    <inertial>
      <origin xyz="0 0 2.5" rpy="0 0 0"/>
      <mass value="1413.7166941154067"/>
      <inertia ixx="2977.051738358027" ixy="0" ixz="0" iyy="2977.051738358027" iyz="0" izz="63.617251235193294"/>
    </inertial>
    <visual>
      <origin xyz="0 0 2.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="5"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 2.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="5"/></geometry>
    </collision>
  </link>
  <link name="arm2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="565.4866776461627"/>
      <inertia ixx="201.21900946242621" ixy="0" ixz="0" iyy="201.21900946242621" iyz="0" izz="25.44690049407732"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="2"/></geometry>
    </collision>
  </link>
  <link name="arm3">
    <inertial>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <mass value="2500"/>
      <inertia ixx="5260.416666666667" ixy="0" ixz="0" iyy="260.4166666666667" iyz="0" izz="5416.666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <geometry><box size="1 5 0.5"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <geometry><box size="1 5 0.5"/></geometry>
    </collision>
  </link>
  <link name="arm4">
    <inertial>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <mass value="2500"/>
      <inertia ixx="5260.416666666667" ixy="0" ixz="0" iyy="260.4166666666667" iyz="0" izz="5416.666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <geometry><box size="1 5 0.5"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.5 2.5 0.25" rpy="0 0 0"/>
      <geometry><box size="1 5 0.5"/></geometry>
    </collision>
  </link>
  <joint name="arm1" type="revolute">
    <parent link="robot"/>
    <child link="arm1"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="2"/>
  </joint>
  <joint name="arm2" type="revolute">
    <parent link="arm1"/>
    <child link="arm2"/>
    <origin xyz="0 0 4" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="2"/>
  </joint>
  <joint name="arm3" type="revolute">
    <parent link="arm2"/>
    <child link="arm3"/>
    <origin xyz="0 0 -1.5" rpy="0 0 0.7853981633974483"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="2"/>
  </joint>
  <joint name="arm4" type="revolute">
    <parent link="arm3"/>
    <child link="arm4"/>
    <origin xyz="0 4 -0.5" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="2"/>
  </joint>
</robot>
