<?xml version="1.0"?>
<!-- Schunk SDH2 hand (DESIGN section 5): palm frame z out of the palm, fingers along +z.
     Joint order of the 7 actuated joints: knuckle, thumb_proximal, thumb_distal,
     finger1_proximal, finger1_distal, finger3_proximal, finger3_distal.
     finger3_knuckle mimics knuckle with the opposite sense; a positive knuckle turns fingers 1
     and 3 towards each other (60 degrees: the tripod, 90 degrees: fingers 1 and 3 face each
     other), as on the real hand. Each finger frame has y toward
     the opposing finger(s); positive flexion bends the finger towards +y. -->
<robot name="sdh2">
  <link name="palm">
    <inertial><origin xyz="0 0 -0.03"/><mass value="1.03"/><inertia ixx="1.2e-3" ixy="0" ixz="0" iyy="1.2e-3" iyz="0" izz="1.5e-3"/></inertial>
    <collision><origin xyz="0 0 -0.035"/><geometry><cylinder radius="0.048" length="0.07"/></geometry></collision>
  </link>
  <link name="thumb_base"><inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <joint name="thumb_mount" type="fixed"><parent link="palm"/><child link="thumb_base"/><origin xyz="0.0 -0.0381 0.017" rpy="0 0 0.0"/></joint>
  <link name="thumb_proximal"><inertial><origin xyz="0 0 0.04325"/><mass value="0.167"/><inertia ixx="1.150e-04" ixy="0" ixz="0" iyy="1.158e-04" iyz="0" izz="2.261e-05"/></inertial><collision><origin xyz="0 0 0.04325"/><geometry><cylinder radius="0.014" length="0.0865"/></geometry></collision></link>
  <joint name="thumb_proximal" type="revolute"><parent link="thumb_base"/><child link="thumb_proximal"/><origin xyz="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-1.5708" upper="1.5708" effort="2.1" velocity="1.745"/></joint>
  <link name="thumb_distal"><inertial><origin xyz="0 0 0.03425"/><mass value="0.093"/><inertia ixx="4.244e-05" ixy="0" ixz="0" iyy="4.288e-05" iyz="0" izz="1.259e-05"/></inertial><collision><origin xyz="0 0 0.03425"/><geometry><cylinder radius="0.014" length="0.0685"/></geometry></collision></link>
  <joint name="thumb_distal" type="revolute"><parent link="thumb_proximal"/><child link="thumb_distal"/><origin xyz="0 0 0.0865"/><axis xyz="-1 0 0"/><limit lower="-1.5708" upper="1.5708" effort="1.4" velocity="1.745"/></joint>
  <link name="thumb_tip"/>
  <joint name="thumb_tip" type="fixed"><parent link="thumb_distal"/><child link="thumb_tip"/><origin xyz="0 0 0.0685"/></joint>
  <link name="finger1_base"><inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <joint name="knuckle" type="revolute"><parent link="palm"/><child link="finger1_base"/><origin xyz="0.033 0.01905 0.017" rpy="0 0 3.14159265358979"/><axis xyz="0 0 -1"/><limit lower="0" upper="1.5708" effort="2.1" velocity="1.745"/></joint>
  <link name="finger1_proximal"><inertial><origin xyz="0 0 0.04325"/><mass value="0.167"/><inertia ixx="1.150e-04" ixy="0" ixz="0" iyy="1.158e-04" iyz="0" izz="2.261e-05"/></inertial><collision><origin xyz="0 0 0.04325"/><geometry><cylinder radius="0.014" length="0.0865"/></geometry></collision></link>
  <joint name="finger1_proximal" type="revolute"><parent link="finger1_base"/><child link="finger1_proximal"/><origin xyz="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-1.5708" upper="1.5708" effort="2.1" velocity="1.745"/></joint>
  <link name="finger1_distal"><inertial><origin xyz="0 0 0.03425"/><mass value="0.093"/><inertia ixx="4.244e-05" ixy="0" ixz="0" iyy="4.288e-05" iyz="0" izz="1.259e-05"/></inertial><collision><origin xyz="0 0 0.03425"/><geometry><cylinder radius="0.014" length="0.0685"/></geometry></collision></link>
  <joint name="finger1_distal" type="revolute"><parent link="finger1_proximal"/><child link="finger1_distal"/><origin xyz="0 0 0.0865"/><axis xyz="-1 0 0"/><limit lower="-1.5708" upper="1.5708" effort="1.4" velocity="1.745"/></joint>
  <link name="finger1_tip"/>
  <joint name="finger1_tip" type="fixed"><parent link="finger1_distal"/><child link="finger1_tip"/><origin xyz="0 0 0.0685"/></joint>
  <link name="finger3_base"><inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <joint name="finger3_knuckle" type="revolute"><parent link="palm"/><child link="finger3_base"/><origin xyz="-0.033 0.01905 0.017" rpy="0 0 3.14159265358979"/><axis xyz="0 0 -1"/><limit lower="-1.5708" upper="0" effort="2.1" velocity="1.745"/><mimic joint="knuckle" multiplier="-1" offset="0"/></joint>
  <link name="finger3_proximal"><inertial><origin xyz="0 0 0.04325"/><mass value="0.167"/><inertia ixx="1.150e-04" ixy="0" ixz="0" iyy="1.158e-04" iyz="0" izz="2.261e-05"/></inertial><collision><origin xyz="0 0 0.04325"/><geometry><cylinder radius="0.014" length="0.0865"/></geometry></collision></link>
  <joint name="finger3_proximal" type="revolute"><parent link="finger3_base"/><child link="finger3_proximal"/><origin xyz="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-1.5708" upper="1.5708" effort="2.1" velocity="1.745"/></joint>
  <link name="finger3_distal"><inertial><origin xyz="0 0 0.03425"/><mass value="0.093"/><inertia ixx="4.244e-05" ixy="0" ixz="0" iyy="4.288e-05" iyz="0" izz="1.259e-05"/></inertial><collision><origin xyz="0 0 0.03425"/><geometry><cylinder radius="0.014" length="0.0685"/></geometry></collision></link>
  <joint name="finger3_distal" type="revolute"><parent link="finger3_proximal"/><child link="finger3_distal"/><origin xyz="0 0 0.0865"/><axis xyz="-1 0 0"/><limit lower="-1.5708" upper="1.5708" effort="1.4" velocity="1.745"/></joint>
  <link name="finger3_tip"/>
  <joint name="finger3_tip" type="fixed"><parent link="finger3_distal"/><child link="finger3_tip"/><origin xyz="0 0 0.0685"/></joint>
</robot>
