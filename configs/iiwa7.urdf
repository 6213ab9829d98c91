<?xml version="1.0"?>
<!-- KUKA LBR iiwa 7 R800 with the Schunk SDH2 on its flange (DESIGN section 5).
     Joints 1-7 at 0.1525, 0.34, 0.5525, 0.74, 0.9525, 1.14 and 1.221 m above the base at the
     zero configuration (the arm straight up): 0.34 m base to joint 2, 0.40 m joint 2 to 4,
     0.40 m joint 4 to 6, 0.126 m joint 6 to the flange. Axes z, y, z, -y, z, y, z; limits
     +-170, +-120, +-170, +-120, +-170, +-120, +-175 deg. Efforts are the iiwa 7's maximum
     torques (176, 176, 110, 110, 110, 40, 40 N m) and velocities its maximum speeds (98, 98,
     100, 130, 140, 180, 180 deg/s), from KUKA's data sheet; masses and centres of mass as
     published for the iiwa 7 models. Collision cylinders wrap each link.

     The "placement" joint puts the arm's base in the world: beside the table, 0.6 m from the
     object's place at the origin, facing it. "sdh2_mount" is the adapter between the flange
     and the hand: the hand's palm frame (configs/sdh2.urdf, z out of the palm) sits 75 mm out
     of the flange, so the palm's 70 mm body and a 5 mm plate lie between them. -->
<robot name="iiwa7_sdh2">
  <link name="world"/>
  <joint name="placement" type="fixed"><parent link="world"/><child link="iiwa_link_0"/><origin xyz="0 -0.6 0" rpy="0 0 1.5707963267948966"/></joint>
  <link name="iiwa_link_0">
    <inertial><origin xyz="-0.013 0 0.07"/><mass value="3.863"/><inertia ixx="0.0141" ixy="0" ixz="0" iyy="0.0171" iyz="0" izz="0.0178"/></inertial>
    <collision><origin xyz="0 0 0.075"/><geometry><cylinder radius="0.07" length="0.15"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_1" type="revolute"><parent link="iiwa_link_0"/><child link="iiwa_link_1"/><origin xyz="0 0 0.1525"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="176" velocity="1.7104"/></joint>
  <link name="iiwa_link_1">
    <inertial><origin xyz="0 -0.0187 0.1016"/><mass value="2.7025"/><inertia ixx="0.0171" ixy="0" ixz="0" iyy="0.0163" iyz="0" izz="0.006"/></inertial>
    <collision><origin xyz="0 0 0.09375"/><geometry><cylinder radius="0.065" length="0.1875"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_2" type="revolute"><parent link="iiwa_link_1"/><child link="iiwa_link_2"/><origin xyz="0 0 0.1875"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="176" velocity="1.7104"/></joint>
  <link name="iiwa_link_2">
    <inertial><origin xyz="-0.0002 0.014 0.0825"/><mass value="2.7258"/><inertia ixx="0.0170" ixy="0" ixz="0" iyy="0.0162" iyz="0" izz="0.006"/></inertial>
    <collision><origin xyz="0 0 0.10625"/><geometry><cylinder radius="0.065" length="0.2125"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_3" type="revolute"><parent link="iiwa_link_2"/><child link="iiwa_link_3"/><origin xyz="0 0 0.2125"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="110" velocity="1.7453"/></joint>
  <link name="iiwa_link_3">
    <inertial><origin xyz="-0.0002 0.0195 0.0984"/><mass value="3.175"/><inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/></inertial>
    <collision><origin xyz="0 0 0.09375"/><geometry><cylinder radius="0.06" length="0.1875"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_4" type="revolute"><parent link="iiwa_link_3"/><child link="iiwa_link_4"/><origin xyz="0 0 0.1875"/><axis xyz="0 -1 0"/><limit lower="-2.0944" upper="2.0944" effort="110" velocity="2.2689"/></joint>
  <link name="iiwa_link_4">
    <inertial><origin xyz="-0.0002 -0.0091 0.086"/><mass value="2.73"/><inertia ixx="0.017" ixy="0" ixz="0" iyy="0.0164" iyz="0" izz="0.006"/></inertial>
    <collision><origin xyz="0 0 0.10625"/><geometry><cylinder radius="0.06" length="0.2125"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_5" type="revolute"><parent link="iiwa_link_4"/><child link="iiwa_link_5"/><origin xyz="0 0 0.2125"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="110" velocity="2.4435"/></joint>
  <link name="iiwa_link_5">
    <inertial><origin xyz="0 -0.0135 0.0665"/><mass value="1.69"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/></inertial>
    <collision><origin xyz="0 0 0.09375"/><geometry><cylinder radius="0.055" length="0.1875"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_6" type="revolute"><parent link="iiwa_link_5"/><child link="iiwa_link_6"/><origin xyz="0 0 0.1875"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="40" velocity="3.1416"/></joint>
  <link name="iiwa_link_6">
    <inertial><origin xyz="-0.0003 -0.0196 0.0171"/><mass value="1.8"/><inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/></inertial>
    <collision><origin xyz="0 0 0.0405"/><geometry><cylinder radius="0.055" length="0.081"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_7" type="revolute"><parent link="iiwa_link_6"/><child link="iiwa_link_7"/><origin xyz="0 0 0.081"/><axis xyz="0 0 1"/><limit lower="-3.0543" upper="3.0543" effort="40" velocity="3.1416"/></joint>
  <link name="iiwa_link_7">
    <inertial><origin xyz="0 0 0.0096"/><mass value="0.4"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0005"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.045" length="0.045"/></geometry></collision>
  </link>
  <joint name="sdh2_mount" type="fixed"><parent link="iiwa_link_7"/><child link="palm"/><origin xyz="0 0 0.12"/></joint>
  <link name="palm"/>
</robot>
