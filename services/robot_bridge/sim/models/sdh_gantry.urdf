<?xml version="1.0"?>
<!-- Schunk SDH on an x-y-z gantry, written from the geometry in DESIGN.md section 3
     (ipa320/schunk_modular_robotics sdh.urdf.xacro; GraspIt Schunk.xml). Simple collision
     shapes: a cylinder palm and box finger links. Joint angles in radians, lengths in metres.
     Palm frame: z out of the palm along the fingers; the gantry turns it to face down.
     Proximal and distal joints bend about their link's y axis, positive towards the centre.
     "f2_knuckle" mirrors "knuckle" through a gear constraint made by the simulator. -->
<robot name="schunk_sdh_gantry">
  <material name="grey"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.25 1"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <link name="world"/>
  <link name="gantry_x_link">
    <inertial><origin xyz="0 0 0.00000"/><mass value="0.5"/><inertia ixx="8.333e-06" ixy="0" ixz="0" iyy="8.333e-06" iyz="0" izz="8.333e-06"/></inertial>
  </link>
  <link name="gantry_y_link">
    <inertial><origin xyz="0 0 0.00000"/><mass value="0.5"/><inertia ixx="8.333e-06" ixy="0" ixz="0" iyy="8.333e-06" iyz="0" izz="8.333e-06"/></inertial>
  </link>
  <joint name="gantry_x" type="prismatic">
    <parent link="world"/><child link="gantry_x_link"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.000000" upper="1.000000" effort="500" velocity="0.5"/>
  </joint>
  <joint name="gantry_y" type="prismatic">
    <parent link="gantry_x_link"/><child link="gantry_y_link"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.000000" upper="1.000000" effort="500" velocity="0.5"/>
  </joint>
  <link name="wrist">
    <inertial><origin xyz="0 0 0.00000"/><mass value="0.5"/><inertia ixx="2.083e-04" ixy="0" ixz="0" iyy="2.083e-04" iyz="0" izz="2.083e-04"/></inertial>
  </link>
  <joint name="gantry_z" type="prismatic">
    <parent link="gantry_y_link"/><child link="wrist"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.000000" upper="2.000000" effort="500" velocity="0.5"/>
  </joint>
  <link name="palm">
    <inertial><origin xyz="0 0 0.03725"/><mass value="0.8"/><inertia ixx="9.844e-04" ixy="0" ixz="0" iyy="9.844e-04" iyz="0" izz="1.229e-03"/></inertial>
    <visual><origin xyz="0 0 0.03725"/><geometry><cylinder radius="0.048" length="0.0745"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 0.03725"/><geometry><cylinder radius="0.048" length="0.0745"/></geometry></collision>
  </link>
  <joint name="wrist_to_palm" type="fixed">
    <parent link="wrist"/><child link="palm"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="3.141593 0.000000 0.000000"/>
  </joint>
  <link name="f1_base">
    <inertial><origin xyz="0 0 0.00825"/><mass value="0.05"/><inertia ixx="4.884e-06" ixy="0" ixz="0" iyy="4.884e-06" iyz="0" izz="7.500e-06"/></inertial>
    <visual><origin xyz="0 0 0.00825"/><geometry><box size="0.03 0.03 0.0165"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.00825"/><geometry><box size="0.03 0.03 0.0165"/></geometry></collision>
  </link>
  <joint name="knuckle" type="revolute">
    <parent link="palm"/><child link="f1_base"/>
    <origin xyz="0.01905 0.03300 0.07450" rpy="0.000000 0.000000 3.141593"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.000000" upper="1.570796" effort="5.0" velocity="1.0"/>
  </joint>
  <link name="f1_proximal">
    <inertial><origin xyz="0 0 0.04325"/><mass value="0.06"/><inertia ixx="4.029e-05" ixy="0" ixz="0" iyy="3.941e-05" iyz="0" izz="4.880e-06"/></inertial>
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.02 0.024 0.0865"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.04325"/><geometry><box size="0.02 0.024 0.0865"/></geometry></collision>
  </link>
  <joint name="f1_prox" type="revolute">
    <parent link="f1_base"/><child link="f1_proximal"/>
    <origin xyz="0.00000 0.00000 0.01650" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.570796" upper="0.174533" effort="2.1" velocity="1.0"/>
  </joint>
  <link name="f1_distal">
    <inertial><origin xyz="0 0 0.03425"/><mass value="0.04"/><inertia ixx="1.725e-05" ixy="0" ixz="0" iyy="1.672e-05" iyz="0" izz="2.693e-06"/></inertial>
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.018 0.022 0.0685"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.03425"/><geometry><box size="0.018 0.022 0.0685"/></geometry></collision>
  </link>
  <joint name="f1_dist" type="revolute">
    <parent link="f1_proximal"/><child link="f1_distal"/>
    <origin xyz="0.00000 0.00000 0.08650" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.000000" upper="1.570796" effort="1.4" velocity="1.0"/>
  </joint>
  <link name="f2_base">
    <inertial><origin xyz="0 0 0.00825"/><mass value="0.05"/><inertia ixx="4.884e-06" ixy="0" ixz="0" iyy="4.884e-06" iyz="0" izz="7.500e-06"/></inertial>
    <visual><origin xyz="0 0 0.00825"/><geometry><box size="0.03 0.03 0.0165"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.00825"/><geometry><box size="0.03 0.03 0.0165"/></geometry></collision>
  </link>
  <joint name="f2_knuckle" type="revolute">
    <parent link="palm"/><child link="f2_base"/>
    <origin xyz="0.01905 -0.03300 0.07450" rpy="0.000000 0.000000 3.141593"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.000000" upper="1.570796" effort="5.0" velocity="1.0"/>
  </joint>
  <link name="f2_proximal">
    <inertial><origin xyz="0 0 0.04325"/><mass value="0.06"/><inertia ixx="4.029e-05" ixy="0" ixz="0" iyy="3.941e-05" iyz="0" izz="4.880e-06"/></inertial>
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.02 0.024 0.0865"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.04325"/><geometry><box size="0.02 0.024 0.0865"/></geometry></collision>
  </link>
  <joint name="f2_prox" type="revolute">
    <parent link="f2_base"/><child link="f2_proximal"/>
    <origin xyz="0.00000 0.00000 0.01650" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.570796" upper="0.174533" effort="2.1" velocity="1.0"/>
  </joint>
  <link name="f2_distal">
    <inertial><origin xyz="0 0 0.03425"/><mass value="0.04"/><inertia ixx="1.725e-05" ixy="0" ixz="0" iyy="1.672e-05" iyz="0" izz="2.693e-06"/></inertial>
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.018 0.022 0.0685"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.03425"/><geometry><box size="0.018 0.022 0.0685"/></geometry></collision>
  </link>
  <joint name="f2_dist" type="revolute">
    <parent link="f2_proximal"/><child link="f2_distal"/>
    <origin xyz="0.00000 0.00000 0.08650" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.000000" upper="1.570796" effort="1.4" velocity="1.0"/>
  </joint>
  <link name="thumb_base">
    <inertial><origin xyz="0 0 0.00825"/><mass value="0.05"/><inertia ixx="4.884e-06" ixy="0" ixz="0" iyy="4.884e-06" iyz="0" izz="7.500e-06"/></inertial>
    <visual><origin xyz="0 0 0.00825"/><geometry><box size="0.03 0.03 0.0165"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.00825"/><geometry><box size="0.03 0.03 0.0165"/></geometry></collision>
  </link>
  <joint name="thumb_mount" type="fixed">
    <parent link="palm"/><child link="thumb_base"/>
    <origin xyz="-0.03811 0.00000 0.07450" rpy="0.000000 0.000000 0.000000"/>
  </joint>
  <link name="thumb_proximal">
    <inertial><origin xyz="0 0 0.04325"/><mass value="0.06"/><inertia ixx="4.029e-05" ixy="0" ixz="0" iyy="3.941e-05" iyz="0" izz="4.880e-06"/></inertial>
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.02 0.024 0.0865"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.04325"/><geometry><box size="0.02 0.024 0.0865"/></geometry></collision>
  </link>
  <joint name="thumb_prox" type="revolute">
    <parent link="thumb_base"/><child link="thumb_proximal"/>
    <origin xyz="0.00000 0.00000 0.01650" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.570796" upper="0.174533" effort="2.1" velocity="1.0"/>
  </joint>
  <link name="thumb_distal">
    <inertial><origin xyz="0 0 0.03425"/><mass value="0.04"/><inertia ixx="1.725e-05" ixy="0" ixz="0" iyy="1.672e-05" iyz="0" izz="2.693e-06"/></inertial>
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.018 0.022 0.0685"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.03425"/><geometry><box size="0.018 0.022 0.0685"/></geometry></collision>
  </link>
  <joint name="thumb_dist" type="revolute">
    <parent link="thumb_proximal"/><child link="thumb_distal"/>
    <origin xyz="0.00000 0.00000 0.08650" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.000000" upper="1.570796" effort="1.4" velocity="1.0"/>
  </joint>
</robot>
