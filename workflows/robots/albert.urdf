<?xml version="1.0"?>
<robot name="albert">
  <material name="pbd_grey"><color rgba="0.7 0.7 0.75 1"/></material>
  <link name="base_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="50"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
    <visual><origin xyz="0 0 0.35" rpy="0 0 0"/><geometry><box size="0.5 0.5 0.7"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0 0 0.35" rpy="0 0 0"/><geometry><box size="0.5 0.5 0.7"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_0">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
    <visual><origin xyz="-0.01387 1e-05 0.078749" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.14445" length="0.03107"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="-0.01387 1e-05 0.078749" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.14445" length="0.03107"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_1">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="4"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/></inertial>
    <visual><origin xyz="2.7e-05 -0.015039 0.096949" rpy="0 0 0"/><geometry><capsule radius="0.10071" length="0.18307"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="2.7e-05 -0.015039 0.096949" rpy="0 0 0"/><geometry><capsule radius="0.10071" length="0.18307"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="4"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/></inertial>
    <visual><origin xyz="0.000234 0.098846 0.031962" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.10032" length="0.20126"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.000234 0.098846 0.031962" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.10032" length="0.20126"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_3">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="3"/><inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/></inertial>
    <visual><origin xyz="2e-06 0.023315 0.103946" rpy="0 0 0"/><geometry><capsule radius="0.09149" length="0.19743"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="2e-06 0.023315 0.103946" rpy="0 0 0"/><geometry><capsule radius="0.09149" length="0.19743"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_4">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="2.7"/><inertia ixx="0.00027" ixy="0" ixz="0" iyy="0.00027" iyz="0" izz="0.00027"/></inertial>
    <visual><origin xyz="-1.1e-05 0.095427 0.023213" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.09145" length="0.16802"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="-1.1e-05 0.095427 0.023213" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.09145" length="0.16802"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_5">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.7"/><inertia ixx="0.00017" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="0.00017"/></inertial>
    <visual><origin xyz="0.000121 0.015457 0.107754" rpy="0 0 0"/><geometry><capsule radius="0.08386" length="0.20186"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.000121 0.015457 0.107754" rpy="0 0 0"/><geometry><capsule radius="0.08386" length="0.20186"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_6">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/></inertial>
    <visual><origin xyz="9.5e-05 0.002624 -0.001858" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.07816" length="0.04345"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="9.5e-05 0.002624 -0.001858" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.07816" length="0.04345"/></geometry></collision>
  </link>
  <link name="right_iiwa_link_7">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="3e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="3e-05"/></inertial>
    <visual><origin xyz="-3e-05 0.000152 0.005209" rpy="0 0 0"/><geometry><capsule radius="0.05241" length="0.00346"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="-3e-05 0.000152 0.005209" rpy="0 0 0"/><geometry><capsule radius="0.05241" length="0.00346"/></geometry></collision>
  </link>
  <link name="right_wrist">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.4"/><inertia ixx="4e-05" ixy="0" ixz="0" iyy="4e-05" iyz="0" izz="4e-05"/></inertial>
    <visual><origin xyz="0.04 0 0" rpy="0 0 0"/><geometry><box size="0.08 0.09 0.08"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.04 0 0" rpy="0 0 0"/><geometry><box size="0.08 0.09 0.08"/></geometry></collision>
  </link>
  <link name="right_palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="right_index_spread_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="right_index_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.035 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.011" length="0.07"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.011" length="0.07"/></geometry></collision>
  </link>
  <link name="right_index_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.02405 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0099" length="0.0481"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.02405 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0099" length="0.0481"/></geometry></collision>
  </link>
  <link name="right_index_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="right_middle_spread_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="right_middle_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.035 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.011" length="0.07"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.011" length="0.07"/></geometry></collision>
  </link>
  <link name="right_middle_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.02405 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0099" length="0.0481"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.02405 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0099" length="0.0481"/></geometry></collision>
  </link>
  <link name="right_middle_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="right_thumb_spread_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="right_thumb_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.035 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.011" length="0.07"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.011" length="0.07"/></geometry></collision>
  </link>
  <link name="right_thumb_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.02405 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0099" length="0.0481"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.02405 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0099" length="0.0481"/></geometry></collision>
  </link>
  <link name="right_thumb_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <joint name="right_mount" type="fixed">
    <parent link="base_link"/><child link="right_iiwa_link_0"/>
    <origin xyz="0.1 0 0.7" rpy="0 0 0"/>
  </joint>
  <joint name="right_iiwa_joint_1" type="revolute">
    <parent link="right_iiwa_link_0"/><child link="right_iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="2"/>
  </joint>
  <joint name="right_iiwa_joint_2" type="revolute">
    <parent link="right_iiwa_link_1"/><child link="right_iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.57079632679 0 -3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="2"/>
  </joint>
  <joint name="right_iiwa_joint_3" type="revolute">
    <parent link="right_iiwa_link_2"/><child link="right_iiwa_link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.57079632679 0 -3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="2"/>
  </joint>
  <joint name="right_iiwa_joint_4" type="revolute">
    <parent link="right_iiwa_link_3"/><child link="right_iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="2"/>
  </joint>
  <joint name="right_iiwa_joint_5" type="revolute">
    <parent link="right_iiwa_link_4"/><child link="right_iiwa_link_5"/>
    <origin xyz="0 0.1845 0" rpy="1.5707963268 -2.0694557179e-13 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="2"/>
  </joint>
  <joint name="right_iiwa_joint_6" type="revolute">
    <parent link="right_iiwa_link_5"/><child link="right_iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="2"/>
  </joint>
  <joint name="right_iiwa_joint_7" type="revolute">
    <parent link="right_iiwa_link_6"/><child link="right_iiwa_link_7"/>
    <origin xyz="0 0.081 0" rpy="1.5707963268 -2.0694557179e-13 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" effort="300" velocity="2"/>
  </joint>
  <joint name="right_flange" type="fixed">
    <parent link="right_iiwa_link_7"/><child link="right_wrist"/>
    <origin xyz="0 0 0.045" rpy="3.14159265359 -1.57079632679 0"/>
  </joint>
  <joint name="right_palm_joint" type="fixed">
    <parent link="right_wrist"/><child link="right_palm"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_index_spread" type="revolute">
    <parent link="right_wrist"/><child link="right_index_spread_link"/>
    <origin xyz="0.08 0.025 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="3.14" effort="100" velocity="2"/>
  </joint>
  <joint name="right_index_proximal_flex" type="revolute">
    <parent link="right_index_spread_link"/><child link="right_index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.44" effort="100" velocity="2"/>
  </joint>
  <joint name="right_index_distal_flex" type="revolute">
    <parent link="right_index_proximal"/><child link="right_index_distal"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="100" velocity="2"/>
  </joint>
  <joint name="right_index_tip_joint" type="fixed">
    <parent link="right_index_distal"/><child link="right_index_tip"/>
    <origin xyz="0.058 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_middle_spread" type="revolute">
    <parent link="right_wrist"/><child link="right_middle_spread_link"/>
    <origin xyz="0.08 -0.025 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="0" effort="100" velocity="2"/>
  </joint>
  <joint name="right_middle_proximal_flex" type="revolute">
    <parent link="right_middle_spread_link"/><child link="right_middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.44" effort="100" velocity="2"/>
  </joint>
  <joint name="right_middle_distal_flex" type="revolute">
    <parent link="right_middle_proximal"/><child link="right_middle_distal"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="100" velocity="2"/>
  </joint>
  <joint name="right_middle_tip_joint" type="fixed">
    <parent link="right_middle_distal"/><child link="right_middle_tip"/>
    <origin xyz="0.058 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_thumb_spread" type="revolute">
    <parent link="right_wrist"/><child link="right_thumb_spread_link"/>
    <origin xyz="0.08 0 -0.025" rpy="3.14159265359 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="2"/>
  </joint>
  <joint name="right_thumb_proximal_flex" type="revolute">
    <parent link="right_thumb_spread_link"/><child link="right_thumb_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.44" effort="100" velocity="2"/>
  </joint>
  <joint name="right_thumb_distal_flex" type="revolute">
    <parent link="right_thumb_proximal"/><child link="right_thumb_distal"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="100" velocity="2"/>
  </joint>
  <joint name="right_thumb_tip_joint" type="fixed">
    <parent link="right_thumb_distal"/><child link="right_thumb_tip"/>
    <origin xyz="0.058 0 0" rpy="0 0 0"/>
  </joint>
</robot>
