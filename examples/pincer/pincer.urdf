<?xml version="1.0" ?>
<!-- An example user hand for docs/hands.md: a two-finger pincer hanging from a palm block.
     Each finger has a proximal and a distal joint about y (flexing in the x-z plane) and ends in a
     10 mm fingertip sphere whose centre is the fixed link <finger>_tip. -->
<robot name="pincer">
  <link name="palm">
    <visual>
      <geometry><mesh filename="package://pincer/meshes/palm.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="package://pincer/meshes/palm.obj"/></geometry>
    </collision>
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="4e-5" ixy="0" ixz="0" iyy="1.8e-4" iyz="0" izz="2e-4"/>
    </inertial>
  </link>

  <link name="left_proximal">
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.015 0.015 0.06"/></geometry></visual>
    <collision><origin xyz="0 0 -0.03"/><geometry><box size="0.015 0.015 0.06"/></geometry></collision>
    <inertial><origin xyz="0 0 -0.03"/><mass value="0.03"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="1.1e-6"/></inertial>
  </link>
  <joint name="left_proximal_joint" type="revolute">
    <parent link="palm"/>
    <child link="left_proximal"/>
    <origin xyz="-0.04 0 -0.015"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.5" effort="2.0" velocity="3"/>
  </joint>
  <link name="left_distal">
    <visual><origin xyz="0 0 -0.025"/><geometry><box size="0.012 0.012 0.05"/></geometry></visual>
    <collision><origin xyz="0 0 -0.025"/><geometry><box size="0.012 0.012 0.05"/></geometry></collision>
    <inertial><origin xyz="0 0 -0.025"/><mass value="0.02"/>
      <inertia ixx="4.4e-6" ixy="0" ixz="0" iyy="4.4e-6" iyz="0" izz="5e-7"/></inertial>
  </link>
  <joint name="left_distal_joint" type="revolute">
    <parent link="left_proximal"/>
    <child link="left_distal"/>
    <origin xyz="0 0 -0.06"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.3" effort="1.0" velocity="3"/>
  </joint>
  <link name="left_tip">
    <visual><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
    <inertial><mass value="0.005"/><inertia ixx="2e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/></inertial>
  </link>
  <joint name="left_tip_joint" type="fixed">
    <parent link="left_distal"/>
    <child link="left_tip"/>
    <origin xyz="0 0 -0.05"/>
  </joint>

  <link name="right_proximal">
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.015 0.015 0.06"/></geometry></visual>
    <collision><origin xyz="0 0 -0.03"/><geometry><box size="0.015 0.015 0.06"/></geometry></collision>
    <inertial><origin xyz="0 0 -0.03"/><mass value="0.03"/>
      <inertia ixx="9.6e-6" ixy="0" ixz="0" iyy="9.6e-6" iyz="0" izz="1.1e-6"/></inertial>
  </link>
  <joint name="right_proximal_joint" type="revolute">
    <parent link="palm"/>
    <child link="right_proximal"/>
    <origin xyz="0.04 0 -0.015"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="0.5" effort="2.0" velocity="3"/>
  </joint>
  <link name="right_distal">
    <visual><origin xyz="0 0 -0.025"/><geometry><box size="0.012 0.012 0.05"/></geometry></visual>
    <collision><origin xyz="0 0 -0.025"/><geometry><box size="0.012 0.012 0.05"/></geometry></collision>
    <inertial><origin xyz="0 0 -0.025"/><mass value="0.02"/>
      <inertia ixx="4.4e-6" ixy="0" ixz="0" iyy="4.4e-6" iyz="0" izz="5e-7"/></inertial>
  </link>
  <joint name="right_distal_joint" type="revolute">
    <parent link="right_proximal"/>
    <child link="right_distal"/>
    <origin xyz="0 0 -0.06"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="0.3" effort="1.0" velocity="3"/>
  </joint>
  <link name="right_tip">
    <visual><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
    <inertial><mass value="0.005"/><inertia ixx="2e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/></inertial>
  </link>
  <joint name="right_tip_joint" type="fixed">
    <parent link="right_distal"/>
    <child link="right_tip"/>
    <origin xyz="0 0 -0.05"/>
  </joint>
</robot>
