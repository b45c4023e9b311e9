<?xml version="1.0"?>
<robot name="human_male_1.750m_70.00kg">
  <link name="Pelvis">
    <inertial>
      <origin xyz="0.0 0.0 0.01994806385813923" rpy="0 0 0"/>
      <mass value="3.9095"/>
      <inertia ixx="0.02560543405357541" ixy="0.0" ixz="0.0" iyy="0.019553395378101475" iyz="0.0" izz="0.027944694928835"/>
    </inertial>
  </link>
  <link name="L5_f1"/>
  <link name="L5_f2"/>
  <link name="L5">
    <inertial>
      <origin xyz="0.0 0.0 0.01994806385813923" rpy="0 0 0"/>
      <mass value="3.9095"/>
      <inertia ixx="0.02560543405357541" ixy="0.0" ixz="0.0" iyy="0.019553395378101475" iyz="0.0" izz="0.027944694928835"/>
    </inertial>
  </link>
  <link name="L3_f1"/>
  <link name="L3_f2"/>
  <link name="L3">
    <inertial>
      <origin xyz="0.0 0.0 0.06386608985261813" rpy="0 0 0"/>
      <mass value="5.7155"/>
      <inertia ixx="0.04404845633864185" ixy="0.0" ixz="0.0" iyy="0.02183669852726302" iyz="0.0" izz="0.05680980957411609"/>
    </inertial>
  </link>
  <link name="T12_f1"/>
  <link name="T12_f2"/>
  <link name="T12">
    <inertial>
      <origin xyz="0.0 0.0 0.06386608985261816" rpy="0 0 0"/>
      <mass value="5.7155"/>
      <inertia ixx="0.04404845633864185" ixy="0.0" ixz="0.0" iyy="0.02183669852726302" iyz="0.0" izz="0.05680980957411609"/>
    </inertial>
  </link>
  <link name="T8_f1"/>
  <link name="T8_f2"/>
  <link name="T8">
    <inertial>
      <origin xyz="0.0 0.0 0.11260432747989652" rpy="0 0 0"/>
      <mass value="9.31"/>
      <inertia ixx="0.11727074955078641" ixy="0.0" ixz="0.0" iyy="0.05320674128259428" iyz="0.0" izz="0.09797802458757422"/>
    </inertial>
  </link>
  <link name="Neck_f1"/>
  <link name="Neck_f2"/>
  <link name="Neck">
    <inertial>
      <origin xyz="0.0 0.0 0.011957717312160332" rpy="0 0 0"/>
      <mass value="0.48580000000000007"/>
      <inertia ixx="0.0019412658837131306" ixy="0.0" ixz="0.0" iyy="0.0021489795687124327" iyz="0.0" izz="0.0019079913613588744"/>
    </inertial>
  </link>
  <link name="Head_f1"/>
  <link name="Head_f2"/>
  <link name="Head">
    <inertial>
      <origin xyz="0.0 0.0 0.09286919045878694" rpy="0 0 0"/>
      <mass value="4.3722"/>
      <inertia ixx="0.017471392953418173" ixy="0.0" ixz="0.0" iyy="0.01934081611841189" iyz="0.0" izz="0.017171922252229868"/>
    </inertial>
  </link>
  <link name="RightShoulder_f1"/>
  <link name="RightShoulder_f2"/>
  <link name="RightShoulder">
    <inertial>
      <origin xyz="0.0 -0.07809374999999999 -0.0070576618224755805" rpy="0 0 0"/>
      <mass value="0.931"/>
      <inertia ixx="0.01172707495507864" ixy="0.0" ixz="0.0" iyy="0.005320674128259428" iyz="0.0" izz="0.009797802458757422"/>
    </inertial>
  </link>
  <link name="RightUpperArm_f1"/>
  <link name="RightUpperArm_f2"/>
  <link name="RightUpperArm">
    <inertial>
      <origin xyz="0.0 -0.16073283100764332 0.0" rpy="0 0 0"/>
      <mass value="1.8969999999999998"/>
      <inertia ixx="0.011948505674906995" ixy="0.0" ixz="0.0" iyy="0.003672299115646392" iyz="0.0" izz="0.010644577644099045"/>
    </inertial>
  </link>
  <link name="RightForeArm_f1"/>
  <link name="RightForeArm_f2"/>
  <link name="RightForeArm">
    <inertial>
      <origin xyz="0.0 -0.12158454871182778 0.0" rpy="0 0 0"/>
      <mass value="1.1340000000000001"/>
      <inertia ixx="0.005626900766226464" ixy="0.0" ixz="0.0" iyy="0.0011731356941021237" iyz="0.0" izz="0.006103735034077139"/>
    </inertial>
  </link>
  <link name="RightHand_f1"/>
  <link name="RightHand_f2"/>
  <link name="RightHand">
    <inertial>
      <origin xyz="0.0 -0.0673141542756337 0.0" rpy="0 0 0"/>
      <mass value="0.42699999999999994"/>
      <inertia ixx="0.0008135795225965909" ixy="0.0" ixz="0.0" iyy="0.0004987695485202387" iyz="0.0" izz="0.0012219382511951412"/>
    </inertial>
  </link>
  <link name="LeftShoulder_f1"/>
  <link name="LeftShoulder_f2"/>
  <link name="LeftShoulder">
    <inertial>
      <origin xyz="0.0 0.07809374999999999 -0.0070576618224755805" rpy="0 0 0"/>
      <mass value="0.931"/>
      <inertia ixx="0.01172707495507864" ixy="0.0" ixz="0.0" iyy="0.005320674128259428" iyz="0.0" izz="0.009797802458757422"/>
    </inertial>
  </link>
  <link name="LeftUpperArm_f1"/>
  <link name="LeftUpperArm_f2"/>
  <link name="LeftUpperArm">
    <inertial>
      <origin xyz="0.0 0.16073283100764332 0.0" rpy="0 0 0"/>
      <mass value="1.8969999999999998"/>
      <inertia ixx="0.011948505674906995" ixy="0.0" ixz="0.0" iyy="0.003672299115646392" iyz="0.0" izz="0.010644577644099045"/>
    </inertial>
  </link>
  <link name="LeftForeArm_f1"/>
  <link name="LeftForeArm_f2"/>
  <link name="LeftForeArm">
    <inertial>
      <origin xyz="0.0 0.12158454871182778 0.0" rpy="0 0 0"/>
      <mass value="1.1340000000000001"/>
      <inertia ixx="0.005626900766226464" ixy="0.0" ixz="0.0" iyy="0.0011731356941021237" iyz="0.0" izz="0.006103735034077139"/>
    </inertial>
  </link>
  <link name="LeftHand_f1"/>
  <link name="LeftHand_f2"/>
  <link name="LeftHand">
    <inertial>
      <origin xyz="0.0 0.0673141542756337 0.0" rpy="0 0 0"/>
      <mass value="0.42699999999999994"/>
      <inertia ixx="0.0008135795225965909" ixy="0.0" ixz="0.0" iyy="0.0004987695485202387" iyz="0.0" izz="0.0012219382511951412"/>
    </inertial>
  </link>
  <link name="RightUpperLeg_f1"/>
  <link name="RightUpperLeg_f2"/>
  <link name="RightUpperLeg">
    <inertial>
      <origin xyz="0.0 0.0 -0.1709084595314125" rpy="0 0 0"/>
      <mass value="9.912"/>
      <inertia ixx="0.18688411854882284" ixy="0.0" ixz="0.0" iyy="0.18688411854882284" iyz="0.0" izz="0.03833126371617425"/>
    </inertial>
  </link>
  <link name="RightLowerLeg_f1"/>
  <link name="RightLowerLeg_f2"/>
  <link name="RightLowerLeg">
    <inertial>
      <origin xyz="0.0 0.0 -0.19130161063187634" rpy="0 0 0"/>
      <mass value="3.031"/>
      <inertia ixx="0.036276769501442055" ixy="0.0" ixz="0.0" iyy="0.03458971143189402" iyz="0.0" izz="0.005918650482749694"/>
    </inertial>
  </link>
  <link name="RightFoot_f1"/>
  <link name="RightFoot_f2"/>
  <link name="RightFoot">
    <inertial>
      <origin xyz="0.02138927990883649 0.0 -0.036916242679908784" rpy="0 0 0"/>
      <mass value="0.7672000000000001"/>
      <inertia ixx="0.0007679108835779808" ixy="0.0" ixz="0.0" iyy="0.0029977790574120897" iyz="0.0" izz="0.003298630719916887"/>
    </inertial>
  </link>
  <link name="RightToe_f1"/>
  <link name="RightToe_f2"/>
  <link name="RightToe">
    <inertial>
      <origin xyz="0.03627247666448813 0.0 -0.011746077216334694" rpy="0 0 0"/>
      <mass value="0.19180000000000003"/>
      <inertia ixx="0.0001919777208944952" ixy="0.0" ixz="0.0" iyy="0.0007494447643530224" iyz="0.0" izz="0.0008246576799792217"/>
    </inertial>
  </link>
  <link name="LeftUpperLeg_f1"/>
  <link name="LeftUpperLeg_f2"/>
  <link name="LeftUpperLeg">
    <inertial>
      <origin xyz="0.0 0.0 -0.1709084595314125" rpy="0 0 0"/>
      <mass value="9.912"/>
      <inertia ixx="0.18688411854882284" ixy="0.0" ixz="0.0" iyy="0.18688411854882284" iyz="0.0" izz="0.03833126371617425"/>
    </inertial>
  </link>
  <link name="LeftLowerLeg_f1"/>
  <link name="LeftLowerLeg_f2"/>
  <link name="LeftLowerLeg">
    <inertial>
      <origin xyz="0.0 0.0 -0.19130161063187634" rpy="0 0 0"/>
      <mass value="3.031"/>
      <inertia ixx="0.036276769501442055" ixy="0.0" ixz="0.0" iyy="0.03458971143189402" iyz="0.0" izz="0.005918650482749694"/>
    </inertial>
  </link>
  <link name="LeftFoot_f1"/>
  <link name="LeftFoot_f2"/>
  <link name="LeftFoot">
    <inertial>
      <origin xyz="0.02138927990883649 0.0 -0.036916242679908784" rpy="0 0 0"/>
      <mass value="0.7672000000000001"/>
      <inertia ixx="0.0007679108835779808" ixy="0.0" ixz="0.0" iyy="0.0029977790574120897" iyz="0.0" izz="0.003298630719916887"/>
    </inertial>
  </link>
  <link name="LeftToe_f1"/>
  <link name="LeftToe_f2"/>
  <link name="LeftToe">
    <inertial>
      <origin xyz="0.03627247666448813 0.0 -0.011746077216334694" rpy="0 0 0"/>
      <mass value="0.19180000000000003"/>
      <inertia ixx="0.0001919777208944952" ixy="0.0" ixz="0.0" iyy="0.0007494447643530224" iyz="0.0" izz="0.0008246576799792217"/>
    </inertial>
  </link>
  <link name="RightSole"/>
  <link name="LeftSole"/>
  <link name="RightPalm"/>
  <link name="LeftPalm"/>
  <joint name="jC1Head_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="Head_f1"/>
    <child link="Head_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jC1Head_roty" type="revolute">
    <origin xyz="0.0 0.0 0.0391459295859061" rpy="0.0 -0.0 0.0"/>
    <parent link="Neck"/>
    <child link="Head_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jC1Head_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="Head_f2"/>
    <child link="Head"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.3962634015954636" upper="1.3962634015954636" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL1T12_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="T12_f1"/>
    <child link="T12_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL1T12_roty" type="revolute">
    <origin xyz="0.0 0.0 0.10651449274952988" rpy="0.0 -0.0 0.0"/>
    <parent link="L3"/>
    <child link="T12_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.7853981633974483" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL1T12_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="T12_f2"/>
    <child link="T12"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL4L3_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="L3_f1"/>
    <child link="L3_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL4L3_roty" type="revolute">
    <origin xyz="0.0 0.0 0.07201467096801162" rpy="0.0 -0.0 0.0"/>
    <parent link="L5"/>
    <child link="L3_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.7853981633974483" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL4L3_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="L3_f2"/>
    <child link="L3"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL5S1_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="L5_f1"/>
    <child link="L5_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL5S1_roty" type="revolute">
    <origin xyz="0.0 0.0 0.07201467096801162" rpy="0.0 -0.0 0.0"/>
    <parent link="Pelvis"/>
    <child link="L5_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.7853981633974483" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jL5S1_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="L5_f2"/>
    <child link="L5"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftAnkle_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftFoot_f1"/>
    <child link="LeftFoot_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.6108652381980153" upper="0.4363323129985824" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftAnkle_roty" type="revolute">
    <origin xyz="0.0 0.0 -0.42902357172432454" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftLowerLeg"/>
    <child link="LeftFoot_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.3490658503988659" upper="0.7853981633974483" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftAnkle_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftFoot_f2"/>
    <child link="LeftFoot"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftBallFoot_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftToe_f1"/>
    <child link="LeftToe_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftBallFoot_roty" type="revolute">
    <origin xyz="0.12246744758936204 0.0 -0.04362828680352867" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftFoot"/>
    <child link="LeftToe_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.3962634015954636" upper="0.5235987755982988" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftBallFoot_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftToe_f2"/>
    <child link="LeftToe"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftElbow_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftForeArm_f1"/>
    <child link="LeftForeArm_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jLeftElbow_roty" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftForeArm_f2"/>
    <child link="LeftForeArm"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.141592653589793" upper="0.08726646259971647" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jLeftElbow_rotz" type="revolute">
    <origin xyz="0.0 0.27846990819065026 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftUpperArm"/>
    <child link="LeftForeArm_f1"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.530727415391778" upper="0.08726646259971647" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jLeftHip_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftUpperLeg_f1"/>
    <child link="LeftUpperLeg_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.4363323129985824" upper="0.7853981633974483" effort="466.6666666666667" velocity="20.0"/>
  </joint>
  <joint name="jLeftHip_roty" type="revolute">
    <origin xyz="0.0 0.091875 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="Pelvis"/>
    <child link="LeftUpperLeg_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.181661564992912" upper="0.5235987755982988" effort="466.6666666666667" velocity="20.0"/>
  </joint>
  <joint name="jLeftHip_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftUpperLeg_f2"/>
    <child link="LeftUpperLeg"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.6981317007977318" upper="1.0471975511965976" effort="466.6666666666667" velocity="20.0"/>
  </joint>
  <joint name="jLeftKnee_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftLowerLeg_f1"/>
    <child link="LeftLowerLeg_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftKnee_roty" type="revolute">
    <origin xyz="0.0 0.0 -0.41735887553458484" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftUpperLeg"/>
    <child link="LeftLowerLeg_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.08726646259971647" upper="2.443460952792061" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftKnee_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftLowerLeg_f2"/>
    <child link="LeftLowerLeg"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="0.6981317007977318" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jLeftShoulder_rotx" type="revolute">
    <origin xyz="0.0 0.1561875 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftShoulder"/>
    <child link="LeftUpperArm_f1"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-2.0943951023931953" upper="1.5707963267948966" effort="186.66666666666666" velocity="20.0"/>
  </joint>
  <joint name="jLeftShoulder_roty" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftUpperArm_f1"/>
    <child link="LeftUpperArm_f2"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="186.66666666666666" velocity="20.0"/>
  </joint>
  <joint name="jLeftShoulder_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftUpperArm_f2"/>
    <child link="LeftUpperArm"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.356194490192345" upper="0.8726646259971648" effort="186.66666666666666" velocity="20.0"/>
  </joint>
  <joint name="jLeftT4Shoulder_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftShoulder_f1"/>
    <child link="LeftShoulder_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.17453292519943295" upper="0.6981317007977318" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jLeftT4Shoulder_roty" type="revolute">
    <origin xyz="0.0 0.0275625 0.15253073068447756" rpy="0.0 -0.0 0.0"/>
    <parent link="T8"/>
    <child link="LeftShoulder_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jLeftT4Shoulder_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftShoulder_f2"/>
    <child link="LeftShoulder"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jLeftWrist_rotx" type="revolute">
    <origin xyz="0.0 0.2658166784255089 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftForeArm"/>
    <child link="LeftHand_f1"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-1.3962634015954636" upper="1.2217304763960306" effort="46.666666666666664" velocity="20.0"/>
  </joint>
  <joint name="jLeftWrist_roty" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftHand_f2"/>
    <child link="LeftHand"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="46.666666666666664" velocity="20.0"/>
  </joint>
  <joint name="jLeftWrist_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftHand_f1"/>
    <child link="LeftHand_f2"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.3490658503988659" upper="0.7853981633974483" effort="46.666666666666664" velocity="20.0"/>
  </joint>
  <joint name="jRightAnkle_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightFoot_f1"/>
    <child link="RightFoot_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.4363323129985824" upper="0.6108652381980153" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightAnkle_roty" type="revolute">
    <origin xyz="0.0 0.0 -0.42902357172432454" rpy="0.0 -0.0 0.0"/>
    <parent link="RightLowerLeg"/>
    <child link="RightFoot_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.3490658503988659" upper="0.7853981633974483" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightAnkle_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightFoot_f2"/>
    <child link="RightFoot"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightBallFoot_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightToe_f1"/>
    <child link="RightToe_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightBallFoot_roty" type="revolute">
    <origin xyz="0.12246744758936204 0.0 -0.04362828680352867" rpy="0.0 -0.0 0.0"/>
    <parent link="RightFoot"/>
    <child link="RightToe_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.3962634015954636" upper="0.5235987755982988" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightBallFoot_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightToe_f2"/>
    <child link="RightToe"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightElbow_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightForeArm_f1"/>
    <child link="RightForeArm_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jRightElbow_roty" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightForeArm_f2"/>
    <child link="RightForeArm"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.141592653589793" upper="0.08726646259971647" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jRightElbow_rotz" type="revolute">
    <origin xyz="0.0 -0.27846990819065026 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightUpperArm"/>
    <child link="RightForeArm_f1"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.08726646259971647" upper="2.530727415391778" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jRightHip_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightUpperLeg_f1"/>
    <child link="RightUpperLeg_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.7853981633974483" upper="0.4363323129985824" effort="466.6666666666667" velocity="20.0"/>
  </joint>
  <joint name="jRightHip_roty" type="revolute">
    <origin xyz="0.0 -0.091875 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="Pelvis"/>
    <child link="RightUpperLeg_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.181661564992912" upper="0.5235987755982988" effort="466.6666666666667" velocity="20.0"/>
  </joint>
  <joint name="jRightHip_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightUpperLeg_f2"/>
    <child link="RightUpperLeg"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.0471975511965976" upper="0.6981317007977318" effort="466.6666666666667" velocity="20.0"/>
  </joint>
  <joint name="jRightKnee_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightLowerLeg_f1"/>
    <child link="RightLowerLeg_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.17453292519943295" upper="0.17453292519943295" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightKnee_roty" type="revolute">
    <origin xyz="0.0 0.0 -0.41735887553458484" rpy="0.0 -0.0 0.0"/>
    <parent link="RightUpperLeg"/>
    <child link="RightLowerLeg_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.08726646259971647" upper="2.443460952792061" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightKnee_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightLowerLeg_f2"/>
    <child link="RightLowerLeg"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.6981317007977318" upper="0.5235987755982988" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jRightShoulder_rotx" type="revolute">
    <origin xyz="0.0 -0.1561875 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightShoulder"/>
    <child link="RightUpperArm_f1"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-1.5707963267948966" upper="2.0943951023931953" effort="186.66666666666666" velocity="20.0"/>
  </joint>
  <joint name="jRightShoulder_roty" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightUpperArm_f1"/>
    <child link="RightUpperArm_f2"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="186.66666666666666" velocity="20.0"/>
  </joint>
  <joint name="jRightShoulder_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightUpperArm_f2"/>
    <child link="RightUpperArm"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.8726646259971648" upper="2.356194490192345" effort="186.66666666666666" velocity="20.0"/>
  </joint>
  <joint name="jRightT4Shoulder_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightShoulder_f1"/>
    <child link="RightShoulder_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.6981317007977318" upper="0.17453292519943295" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jRightT4Shoulder_roty" type="revolute">
    <origin xyz="0.0 -0.0275625 0.15253073068447756" rpy="0.0 -0.0 0.0"/>
    <parent link="T8"/>
    <child link="RightShoulder_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jRightT4Shoulder_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightShoulder_f2"/>
    <child link="RightShoulder"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="140.0" velocity="20.0"/>
  </joint>
  <joint name="jRightWrist_rotx" type="revolute">
    <origin xyz="0.0 -0.2658166784255089 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightForeArm"/>
    <child link="RightHand_f1"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-1.2217304763960306" upper="1.3962634015954636" effort="46.666666666666664" velocity="20.0"/>
  </joint>
  <joint name="jRightWrist_roty" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightHand_f2"/>
    <child link="RightHand"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988" effort="46.666666666666664" velocity="20.0"/>
  </joint>
  <joint name="jRightWrist_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="RightHand_f1"/>
    <child link="RightHand_f2"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.7853981633974483" upper="0.3490658503988659" effort="46.666666666666664" velocity="20.0"/>
  </joint>
  <joint name="jT1C7_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="Neck_f1"/>
    <child link="Neck_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jT1C7_roty" type="revolute">
    <origin xyz="0.0 0.0 0.23932397860474416" rpy="0.0 -0.0 0.0"/>
    <parent link="T8"/>
    <child link="Neck_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jT1C7_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="Neck_f2"/>
    <child link="Neck"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.3962634015954636" upper="1.3962634015954636" effort="93.33333333333333" velocity="20.0"/>
  </joint>
  <joint name="jT9T8_rotx" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="T8_f1"/>
    <child link="T8_f2"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jT9T8_roty" type="revolute">
    <origin xyz="0.0 0.0 0.10651449274952988" rpy="0.0 -0.0 0.0"/>
    <parent link="T12"/>
    <child link="T8_f1"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.7853981633974483" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="jT9T8_rotz" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="T8_f2"/>
    <child link="T8"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="373.3333333333333" velocity="20.0"/>
  </joint>
  <joint name="RightSole" type="fixed">
    <origin xyz="0.029341159318284654 0.0 -0.06712044123619795" rpy="0.0 -0.0 0.0"/>
    <parent link="RightFoot"/>
    <child link="RightSole"/>
  </joint>
  <joint name="LeftSole" type="fixed">
    <origin xyz="0.029341159318284654 0.0 -0.06712044123619795" rpy="0.0 -0.0 0.0"/>
    <parent link="LeftFoot"/>
    <child link="LeftSole"/>
  </joint>
  <joint name="RightPalm" type="fixed">
    <origin xyz="0.0 -0.04260579709981195 -0.013791600317234549" rpy="-0.0 -0.0 -1.5707963267948966"/>
    <parent link="RightHand"/>
    <child link="RightPalm"/>
  </joint>
  <joint name="LeftPalm" type="fixed">
    <origin xyz="0.0 0.04260579709981195 -0.013791600317234549" rpy="0.0 -0.0 1.5707963267948966"/>
    <parent link="LeftHand"/>
    <child link="LeftPalm"/>
  </joint>
</robot>
