<robot name="v12" version="1.2">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><origin xyz="0 0 0" quat_xyzw="0 0 0.7071068 0.7071068"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="1 0 0" quat_xyzw="0 0 0 1"/>
    <limit lower="-3.14" upper="3.14" acceleration="10" jerk="100"/>
  </joint>
</robot>
