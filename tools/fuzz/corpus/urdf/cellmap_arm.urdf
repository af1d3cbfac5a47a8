<?xml version="1.0"?>
<!-- cellmap_arm: a 6-axis spherical-wrist industrial arm written for cellmap from the published
     dimensions of the KUKA KR 16-2 (its data sheet's dimension drawing: A2 675 mm above the floor
     and 260 mm ahead of A1, upper arm A2-A3 680 mm, forearm A3-wrist 670 mm with the wrist 35 mm
     off the A3 line, wrist centre to flange 158 mm; axis ranges A1 +-185, A2 -155..+35,
     A3 -130..+154, A4 +-350, A5 +-130, A6 +-350 deg in KUKA's zero). Not KUKA's model: every
     axis turns about a positive x, y or z, the zero pose has the upper arm vertical and the
     forearm horizontal (so A2 and A3 ranges are shifted by 90 deg), and the collision shapes are
     primitives sized by eye from the drawing (boxes, a sphere, and cylinders, which cellmap
     takes as the prisms that contain them).
     Frames: base_link on the floor, z up along A1, x ahead; tool0 at the flange, z out of it. -->
<robot name="cellmap_arm">
  <link name="base_link">
    <collision>  <!-- the foot -->
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.5 0.5 0.2"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision>  <!-- the turntable -->
      <origin xyz="0.02 0 0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.23" length="0.24"/></geometry>
    </collision>
    <collision>  <!-- the shoulder housing around A2 -->
      <origin xyz="0.26 -0.1 0.475" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.13" length="0.34"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <collision>  <!-- the upper arm, beside the forearm (-y) so that the elbow folds past it -->
      <origin xyz="0 -0.17 0.34" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.68"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <collision>  <!-- the elbow with the A4 motor behind it -->
      <origin xyz="0.02 0 -0.035" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.1" length="0.4"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <collision>  <!-- the forearm tube, up to the fork that holds the wrist -->
      <origin xyz="0.12 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <collision>  <!-- the wrist -->
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <collision>  <!-- the flange -->
      <origin xyz="0.03 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.056"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" effort="0" velocity="2.72"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.26 0 0.475" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.1344640137963142" upper="2.1816615649929116" effort="0" velocity="2.72"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0 0 0.68" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.839724354387525" upper="1.117010721276371" effort="0" velocity="2.72"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.25 0 -0.035" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="0" velocity="5.76"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0.42 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2689280275926285" upper="2.2689280275926285" effort="0" velocity="5.76"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="0" velocity="10.73"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <origin xyz="0.058 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
</robot>
