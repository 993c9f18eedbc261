<?xml version="1.0"?>
<!-- Schunk-SDH-style three-finger hand written for graspbench (not Schunk's model).
     Palm frame: origin at the wrist flange, z along the palm normal (the approach direction).
     Fingers 1 and 3 stand side by side opposite the thumb (finger 2); the preshape joint turns
     fingers 1 and 3 about the palm normal in opposite senses: 0 = parallel, 60 deg = ball (three
     fingers at 120 deg), 90 deg = fingers 1 and 3 facing each other. Flexion joints turn about the
     finger's local y; positive closes. Each proximal/distal link carries a tactile pad on its +x face
     (see graspbench.hand.sdh_hand for the pad geometry): 6x14 / 6x13 texels of 3.4 mm. -->
<robot name="graspbench_sdh">
  <material name="grey"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.3 1"/></material>
  <material name="pad"><color rgba="0.1 0.45 0.8 1"/></material>
  <link name="palm">
    <inertial><origin xyz="0 0 0.02"/><mass value="1.2"/><inertia ixx="1.160e-03" iyy="1.160e-03" izz="2.000e-03" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.1 0.1 0.04"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.02"/><geometry><box size="0.1 0.1 0.04"/></geometry></collision>
  </link>

  <link name="finger1_knuckle">
    <inertial><origin xyz="0 0 0.005"/><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.013" length="0.01"/></geometry><material name="dark"/></visual>
  </link>

  <joint name="preshape" type="revolute">
    <parent link="palm"/><child link="finger1_knuckle"/><origin xyz="0.019 0.033 0.04" rpy="0 0 3.141593"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="1.5708" effort="5" velocity="2"/><dynamics damping="0.1"/>
  </joint>

  <joint name="finger1_proximal" type="revolute">
    <parent link="finger1_knuckle"/><child link="finger1_proximal"/><origin xyz="0 0 0.01"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="1.6" effort="5" velocity="3"/><dynamics damping="0.02"/>
  </joint>

  <link name="finger1_proximal">
    <inertial><origin xyz="0 0 0.04325"/><mass value="0.12"/><inertia ixx="7.966e-05" iyy="7.843e-05" izz="8.450e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.019 0.022 0.0865"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.04325"/><geometry><box size="0.019 0.022 0.0865"/></geometry></collision>
    <visual><origin xyz="0.0095 0 0.04325"/><geometry><box size="0.001 0.0204 0.0476"/></geometry><material name="pad"/></visual>
  </link>

  <joint name="finger1_distal" type="revolute">
    <parent link="finger1_proximal"/><child link="finger1_distal"/><origin xyz="0 0 0.0865"/>
    <axis xyz="0 1 0"/><limit lower="-0.6" upper="1.6" effort="5" velocity="3"/><dynamics damping="0.02"/>
  </joint>

  <link name="finger1_distal">
    <inertial><origin xyz="0 0 0.03425"/><mass value="0.08"/><inertia ixx="3.451e-05" iyy="3.369e-05" izz="5.633e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.019 0.022 0.0685"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.03425"/><geometry><box size="0.019 0.022 0.0685"/></geometry></collision>
    <visual><origin xyz="0.0095 0 0.03425"/><geometry><box size="0.001 0.0204 0.0442"/></geometry><material name="pad"/></visual>
  </link>

  <link name="finger2_knuckle">
    <inertial><origin xyz="0 0 0.005"/><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.013" length="0.01"/></geometry><material name="dark"/></visual>
  </link>

  <joint name="finger2_knuckle_fixed" type="fixed">
    <parent link="palm"/><child link="finger2_knuckle"/><origin xyz="-0.038 0.0 0.04" rpy="0 0 0.000000"/>
  </joint>

  <joint name="finger2_proximal" type="revolute">
    <parent link="finger2_knuckle"/><child link="finger2_proximal"/><origin xyz="0 0 0.01"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="1.6" effort="5" velocity="3"/><dynamics damping="0.02"/>
  </joint>

  <link name="finger2_proximal">
    <inertial><origin xyz="0 0 0.04325"/><mass value="0.12"/><inertia ixx="7.966e-05" iyy="7.843e-05" izz="8.450e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.019 0.022 0.0865"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.04325"/><geometry><box size="0.019 0.022 0.0865"/></geometry></collision>
    <visual><origin xyz="0.0095 0 0.04325"/><geometry><box size="0.001 0.0204 0.0476"/></geometry><material name="pad"/></visual>
  </link>

  <joint name="finger2_distal" type="revolute">
    <parent link="finger2_proximal"/><child link="finger2_distal"/><origin xyz="0 0 0.0865"/>
    <axis xyz="0 1 0"/><limit lower="-0.6" upper="1.6" effort="5" velocity="3"/><dynamics damping="0.02"/>
  </joint>

  <link name="finger2_distal">
    <inertial><origin xyz="0 0 0.03425"/><mass value="0.08"/><inertia ixx="3.451e-05" iyy="3.369e-05" izz="5.633e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.019 0.022 0.0685"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.03425"/><geometry><box size="0.019 0.022 0.0685"/></geometry></collision>
    <visual><origin xyz="0.0095 0 0.03425"/><geometry><box size="0.001 0.0204 0.0442"/></geometry><material name="pad"/></visual>
  </link>

  <link name="finger3_knuckle">
    <inertial><origin xyz="0 0 0.005"/><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.013" length="0.01"/></geometry><material name="dark"/></visual>
  </link>

  <!-- PyBullet ignores <mimic>: the rig drives this joint to the preshape angle itself. -->
  <joint name="preshape_mimic" type="revolute">
    <parent link="palm"/><child link="finger3_knuckle"/><origin xyz="0.019 -0.033 0.04" rpy="0 0 3.141593"/>
    <axis xyz="0 0 -1"/><limit lower="0" upper="1.5708" effort="5" velocity="2"/><dynamics damping="0.1"/>
    <mimic joint="preshape" multiplier="1" offset="0"/>
  </joint>

  <joint name="finger3_proximal" type="revolute">
    <parent link="finger3_knuckle"/><child link="finger3_proximal"/><origin xyz="0 0 0.01"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="1.6" effort="5" velocity="3"/><dynamics damping="0.02"/>
  </joint>

  <link name="finger3_proximal">
    <inertial><origin xyz="0 0 0.04325"/><mass value="0.12"/><inertia ixx="7.966e-05" iyy="7.843e-05" izz="8.450e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.019 0.022 0.0865"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.04325"/><geometry><box size="0.019 0.022 0.0865"/></geometry></collision>
    <visual><origin xyz="0.0095 0 0.04325"/><geometry><box size="0.001 0.0204 0.0476"/></geometry><material name="pad"/></visual>
  </link>

  <joint name="finger3_distal" type="revolute">
    <parent link="finger3_proximal"/><child link="finger3_distal"/><origin xyz="0 0 0.0865"/>
    <axis xyz="0 1 0"/><limit lower="-0.6" upper="1.6" effort="5" velocity="3"/><dynamics damping="0.02"/>
  </joint>

  <link name="finger3_distal">
    <inertial><origin xyz="0 0 0.03425"/><mass value="0.08"/><inertia ixx="3.451e-05" iyy="3.369e-05" izz="5.633e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.019 0.022 0.0685"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.03425"/><geometry><box size="0.019 0.022 0.0685"/></geometry></collision>
    <visual><origin xyz="0.0095 0 0.03425"/><geometry><box size="0.001 0.0204 0.0442"/></geometry><material name="pad"/></visual>
  </link>

</robot>
