<?xml version="1.0"?>
<!-- continuous, prismatic, fixed, mimic, ignored elements -->
<robot name="mixed" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <inertial><origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/><mass value="5"/>
      <inertia ixx="0.2" ixy="0.01" ixz="0" iyy="0.3" iyz="0" izz="0.4"/></inertial>
    <visual><geometry><mesh filename="package://robot/base.dae" scale="1 1 1"/></geometry><material name="grey"/></visual>
    <collision><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
  </link>
  <link name="wheel"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
  <link name="slider"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="tool"/>
  <link name="finger"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="a_wheel" type="continuous">
    <parent link="base"/><child link="wheel"/><origin xyz="0.2 0 0"/><axis xyz="0 0 2"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="b_slider" type="prismatic">
    <parent link="base"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" effort="100" velocity="0.5"/>
    <safety_controller soft_lower_limit="0" soft_upper_limit="0.3" k_velocity="1"/>
  </joint>
  <joint name="c_tool" type="fixed"><parent link="slider"/><child link="tool"/><origin xyz="0 0 0.05" rpy="3.14159 0 0"/></joint>
  <joint name="d_finger" type="revolute">
    <parent link="tool"/><child link="finger"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="b_slider" multiplier="2" offset="0"/>
  </joint>
  <transmission name="t"><type>transmission_interface/SimpleTransmission</type></transmission>
  <gazebo reference="base"><material>Gazebo/Grey</material></gazebo>
</robot>
