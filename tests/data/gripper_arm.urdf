<?xml version="1.0"?>
<robot name="gripper_arm">
  <!-- A 5-axis arm with a linkage finger (r3kin tests): inner_finger_joint mimics
       finger_joint, pad_joint (prismatic) mimics inner_finger_joint (a chain of mimics,
       revolute to prismatic); other_knuckle_joint mimics finger_joint off the fingertip chain. -->
  <link name="base_link"/>
  <link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/>
  <link name="palm"/><link name="knuckle"/><link name="outer_finger"/><link name="inner_finger"/>
  <link name="finger_pad"/><link name="fingertip"/><link name="other_knuckle"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.05 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0.02" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.25 0 0" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j5" type="continuous"><parent link="l4"/><child link="l5"/>
    <origin xyz="0.05 0 0" rpy="0 0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="palm_joint" type="fixed"><parent link="l5"/><child link="palm"/>
    <origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/></joint>
  <joint name="finger_joint" type="revolute"><parent link="palm"/><child link="knuckle"/>
    <origin xyz="0.03 0.01 0.05" rpy="0 0 0.1"/><axis xyz="1 0 0"/><limit lower="0" upper="0.8" effort="1" velocity="1"/></joint>
  <joint name="other_knuckle_joint" type="revolute"><parent link="palm"/><child link="other_knuckle"/>
    <origin xyz="-0.03 0.01 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0" effort="1" velocity="1"/>
    <mimic joint="finger_joint" multiplier="-1" offset="0"/></joint>
  <joint name="outer_joint" type="fixed"><parent link="knuckle"/><child link="outer_finger"/>
    <origin xyz="0 0.03 0.04" rpy="0 0 0"/></joint>
  <joint name="inner_finger_joint" type="revolute"><parent link="outer_finger"/><child link="inner_finger"/>
    <origin xyz="0 0.01 0.03" rpy="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0" effort="1" velocity="1"/>
    <mimic joint="finger_joint" multiplier="-1.2" offset="0.05"/></joint>
  <joint name="pad_joint" type="prismatic"><parent link="inner_finger"/><child link="finger_pad"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.01" upper="0.01" effort="1" velocity="1"/>
    <mimic joint="inner_finger_joint" multiplier="0.01" offset="0.002"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="finger_pad"/><child link="fingertip"/>
    <origin xyz="0 0.005 0.015" rpy="0 0 0"/></joint>
</robot>
