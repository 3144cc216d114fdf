<?xml version="1.0"?>
<robot name="adero">
  <material name="pbd_grey"><color rgba="0.7 0.7 0.75 1"/></material>
  <link name="base_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="50"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
    <visual><origin xyz="0 0 0.5" rpy="0 0 0"/><geometry><box size="0.3 0.36 1"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0 0 0.5" rpy="0 0 0"/><geometry><box size="0.3 0.36 1"/></geometry></collision>
    <visual><origin xyz="0 0 1.3" rpy="0 0 0"/><geometry><sphere radius="0.12"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0 0 1.3" rpy="0 0 0"/><geometry><sphere radius="0.12"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_0">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
    <visual><origin xyz="-0.01387 1e-05 0.078749" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.14445" length="0.03107"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="-0.01387 1e-05 0.078749" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.14445" length="0.03107"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_1">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="4"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/></inertial>
    <visual><origin xyz="2.7e-05 -0.015039 0.096949" rpy="0 0 0"/><geometry><capsule radius="0.10071" length="0.18307"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="2.7e-05 -0.015039 0.096949" rpy="0 0 0"/><geometry><capsule radius="0.10071" length="0.18307"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="4"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/></inertial>
    <visual><origin xyz="0.000234 0.098846 0.031962" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.10032" length="0.20126"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.000234 0.098846 0.031962" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.10032" length="0.20126"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_3">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="3"/><inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/></inertial>
    <visual><origin xyz="2e-06 0.023315 0.103946" rpy="0 0 0"/><geometry><capsule radius="0.09149" length="0.19743"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="2e-06 0.023315 0.103946" rpy="0 0 0"/><geometry><capsule radius="0.09149" length="0.19743"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_4">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="2.7"/><inertia ixx="0.00027" ixy="0" ixz="0" iyy="0.00027" iyz="0" izz="0.00027"/></inertial>
    <visual><origin xyz="-1.1e-05 0.095427 0.023213" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.09145" length="0.16802"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="-1.1e-05 0.095427 0.023213" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.09145" length="0.16802"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_5">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.7"/><inertia ixx="0.00017" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="0.00017"/></inertial>
    <visual><origin xyz="0.000121 0.015457 0.107754" rpy="0 0 0"/><geometry><capsule radius="0.08386" length="0.20186"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.000121 0.015457 0.107754" rpy="0 0 0"/><geometry><capsule radius="0.08386" length="0.20186"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_6">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/></inertial>
    <visual><origin xyz="9.5e-05 0.002624 -0.001858" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.07816" length="0.04345"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="9.5e-05 0.002624 -0.001858" rpy="-1.57079632679 0 0"/><geometry><capsule radius="0.07816" length="0.04345"/></geometry></collision>
  </link>
  <link name="left_iiwa_link_7">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="3e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="3e-05"/></inertial>
    <visual><origin xyz="-3e-05 0.000152 0.005209" rpy="0 0 0"/><geometry><capsule radius="0.05241" length="0.00346"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="-3e-05 0.000152 0.005209" rpy="0 0 0"/><geometry><capsule radius="0.05241" length="0.00346"/></geometry></collision>
  </link>
  <link name="left_wrist">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.4"/><inertia ixx="4e-05" ixy="0" ixz="0" iyy="4e-05" iyz="0" izz="4e-05"/></inertial>
    <visual><origin xyz="0.054 -0.003 0" rpy="0 0 0"/><geometry><box size="0.108 0.105 0.042"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.054 -0.003 0" rpy="0 0 0"/><geometry><box size="0.108 0.105 0.042"/></geometry></collision>
  </link>
  <link name="left_palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="left_thumb_cmc_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="left_thumb_metacarpal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0357675 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0165" length="0.071535"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0357675 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0165" length="0.071535"/></geometry></collision>
  </link>
  <link name="left_thumb_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.02793 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.015" length="0.05586"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.02793 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.015" length="0.05586"/></geometry></collision>
  </link>
  <link name="left_thumb_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.015765 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0135" length="0.03153"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.015765 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0135" length="0.03153"/></geometry></collision>
  </link>
  <link name="left_thumb_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="left_index_mcp_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="left_index_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0377625 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0135" length="0.075525"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0377625 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0135" length="0.075525"/></geometry></collision>
  </link>
  <link name="left_index_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0203775 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.012" length="0.040755"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0203775 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.012" length="0.040755"/></geometry></collision>
  </link>
  <link name="left_index_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0084225 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0108" length="0.016845"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0084225 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0108" length="0.016845"/></geometry></collision>
  </link>
  <link name="left_index_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="left_middle_mcp_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="left_middle_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0394725 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0138" length="0.078945"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0394725 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0138" length="0.078945"/></geometry></collision>
  </link>
  <link name="left_middle_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.024225 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0123" length="0.04845"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.024225 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0123" length="0.04845"/></geometry></collision>
  </link>
  <link name="left_middle_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.00984 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0111" length="0.01968"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.00984 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0111" length="0.01968"/></geometry></collision>
  </link>
  <link name="left_middle_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="left_ring_mcp_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="left_ring_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0369075 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.01275" length="0.073815"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0369075 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.01275" length="0.073815"/></geometry></collision>
  </link>
  <link name="left_ring_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0235125 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.01155" length="0.047025"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0235125 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.01155" length="0.047025"/></geometry></collision>
  </link>
  <link name="left_ring_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0099975 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0105" length="0.019995"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0099975 0 0" rpy="-1.57079632679 0 -1.57079632679"/><geometry><capsule radius="0.0105" length="0.019995"/></geometry></collision>
  </link>
  <link name="left_ring_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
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
    <visual><origin xyz="0.054 0.003 0" rpy="0 0 0"/><geometry><box size="0.108 0.105 0.042"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.054 0.003 0" rpy="0 0 0"/><geometry><box size="0.108 0.105 0.042"/></geometry></collision>
  </link>
  <link name="right_palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="right_thumb_cmc_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="right_thumb_metacarpal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0357675 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0165" length="0.071535"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0357675 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0165" length="0.071535"/></geometry></collision>
  </link>
  <link name="right_thumb_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.02793 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.015" length="0.05586"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.02793 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.015" length="0.05586"/></geometry></collision>
  </link>
  <link name="right_thumb_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.015765 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0135" length="0.03153"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.015765 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0135" length="0.03153"/></geometry></collision>
  </link>
  <link name="right_thumb_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="right_index_mcp_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="right_index_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0377625 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0135" length="0.075525"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0377625 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0135" length="0.075525"/></geometry></collision>
  </link>
  <link name="right_index_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0203775 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.012" length="0.040755"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0203775 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.012" length="0.040755"/></geometry></collision>
  </link>
  <link name="right_index_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0084225 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0108" length="0.016845"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0084225 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0108" length="0.016845"/></geometry></collision>
  </link>
  <link name="right_index_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="right_middle_mcp_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="right_middle_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0394725 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0138" length="0.078945"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0394725 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0138" length="0.078945"/></geometry></collision>
  </link>
  <link name="right_middle_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.024225 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0123" length="0.04845"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.024225 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0123" length="0.04845"/></geometry></collision>
  </link>
  <link name="right_middle_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.00984 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0111" length="0.01968"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.00984 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0111" length="0.01968"/></geometry></collision>
  </link>
  <link name="right_middle_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="right_ring_mcp_abd_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="5e-07" ixy="0" ixz="0" iyy="5e-07" iyz="0" izz="5e-07"/></inertial>
  </link>
  <link name="right_ring_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0369075 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.01275" length="0.073815"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0369075 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.01275" length="0.073815"/></geometry></collision>
  </link>
  <link name="right_ring_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0235125 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.01155" length="0.047025"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0235125 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.01155" length="0.047025"/></geometry></collision>
  </link>
  <link name="right_ring_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0.0099975 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0105" length="0.019995"/></geometry><material name="pbd_grey"/></visual>
    <collision><origin xyz="0.0099975 0 0" rpy="1.57079632679 0 1.57079632679"/><geometry><capsule radius="0.0105" length="0.019995"/></geometry></collision>
  </link>
  <link name="right_ring_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <joint name="left_mount" type="fixed">
    <parent link="base_link"/><child link="left_iiwa_link_0"/>
    <origin xyz="0 0.19 1.05" rpy="-2.35619449019 -9.7699626167e-15 0.349065850399"/>
  </joint>
  <joint name="left_iiwa_joint_1" type="revolute">
    <parent link="left_iiwa_link_0"/><child link="left_iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="2"/>
  </joint>
  <joint name="left_iiwa_joint_2" type="revolute">
    <parent link="left_iiwa_link_1"/><child link="left_iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.57079632679 0 -3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="2"/>
  </joint>
  <joint name="left_iiwa_joint_3" type="revolute">
    <parent link="left_iiwa_link_2"/><child link="left_iiwa_link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.57079632679 0 -3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="2"/>
  </joint>
  <joint name="left_iiwa_joint_4" type="revolute">
    <parent link="left_iiwa_link_3"/><child link="left_iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="2"/>
  </joint>
  <joint name="left_iiwa_joint_5" type="revolute">
    <parent link="left_iiwa_link_4"/><child link="left_iiwa_link_5"/>
    <origin xyz="0 0.1845 0" rpy="1.5707963268 -2.0694557179e-13 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="2"/>
  </joint>
  <joint name="left_iiwa_joint_6" type="revolute">
    <parent link="left_iiwa_link_5"/><child link="left_iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="2"/>
  </joint>
  <joint name="left_iiwa_joint_7" type="revolute">
    <parent link="left_iiwa_link_6"/><child link="left_iiwa_link_7"/>
    <origin xyz="0 0.081 0" rpy="1.5707963268 -2.0694557179e-13 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" effort="300" velocity="2"/>
  </joint>
  <joint name="left_flange" type="fixed">
    <parent link="left_iiwa_link_7"/><child link="left_wrist"/>
    <origin xyz="0 0 0.045" rpy="3.14159265359 -1.57079632679 0"/>
  </joint>
  <joint name="left_palm_joint" type="fixed">
    <parent link="left_wrist"/><child link="left_palm"/>
    <origin xyz="0.054 -0.003 -0.021" rpy="0 0 0"/>
  </joint>
  <joint name="left_thumb_cmc_abd" type="revolute">
    <parent link="left_wrist"/><child link="left_thumb_cmc_abd_link"/>
    <origin xyz="0.018 -0.033 -0.018" rpy="1.0471975512 0 -0.698131700798"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_thumb_cmc_flex" type="revolute">
    <parent link="left_thumb_cmc_abd_link"/><child link="left_thumb_metacarpal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.2" effort="100" velocity="2"/>
  </joint>
  <joint name="left_thumb_mcp" type="revolute">
    <parent link="left_thumb_metacarpal"/><child link="left_thumb_proximal"/>
    <origin xyz="0.071535 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="100" velocity="2"/>
  </joint>
  <joint name="left_thumb_ip" type="revolute">
    <parent link="left_thumb_proximal"/><child link="left_thumb_distal"/>
    <origin xyz="0.05586 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="100" velocity="2"/>
  </joint>
  <joint name="left_thumb_tip_joint" type="fixed">
    <parent link="left_thumb_distal"/><child link="left_thumb_tip"/>
    <origin xyz="0.04503 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="left_index_mcp_abd" type="revolute">
    <parent link="left_wrist"/><child link="left_index_mcp_abd_link"/>
    <origin xyz="0.10659 -0.045 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.26" upper="0.26" effort="100" velocity="2"/>
  </joint>
  <joint name="left_index_mcp_flex" type="revolute">
    <parent link="left_index_mcp_abd_link"/><child link="left_index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_index_pip" type="revolute">
    <parent link="left_index_proximal"/><child link="left_index_middle"/>
    <origin xyz="0.075525 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_index_dip" type="revolute">
    <parent link="left_index_middle"/><child link="left_index_distal"/>
    <origin xyz="0.040755 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_index_tip_joint" type="fixed">
    <parent link="left_index_distal"/><child link="left_index_tip"/>
    <origin xyz="0.027645 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="left_middle_mcp_abd" type="revolute">
    <parent link="left_wrist"/><child link="left_middle_mcp_abd_link"/>
    <origin xyz="0.106305 -0.0135 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.26" upper="0.26" effort="100" velocity="2"/>
  </joint>
  <joint name="left_middle_mcp_flex" type="revolute">
    <parent link="left_middle_mcp_abd_link"/><child link="left_middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_middle_pip" type="revolute">
    <parent link="left_middle_proximal"/><child link="left_middle_middle"/>
    <origin xyz="0.078945 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_middle_dip" type="revolute">
    <parent link="left_middle_middle"/><child link="left_middle_distal"/>
    <origin xyz="0.04845 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_middle_tip_joint" type="fixed">
    <parent link="left_middle_distal"/><child link="left_middle_tip"/>
    <origin xyz="0.03078 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="left_ring_mcp_abd" type="revolute">
    <parent link="left_wrist"/><child link="left_ring_mcp_abd_link"/>
    <origin xyz="0.09576 0.018 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.26" upper="0.26" effort="100" velocity="2"/>
  </joint>
  <joint name="left_ring_mcp_flex" type="revolute">
    <parent link="left_ring_mcp_abd_link"/><child link="left_ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_ring_pip" type="revolute">
    <parent link="left_ring_proximal"/><child link="left_ring_middle"/>
    <origin xyz="0.073815 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_ring_dip" type="revolute">
    <parent link="left_ring_middle"/><child link="left_ring_distal"/>
    <origin xyz="0.047025 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="left_ring_tip_joint" type="fixed">
    <parent link="left_ring_distal"/><child link="left_ring_tip"/>
    <origin xyz="0.030495 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_mount" type="fixed">
    <parent link="base_link"/><child link="right_iiwa_link_0"/>
    <origin xyz="0 -0.19 1.05" rpy="2.35619449019 -9.7699626167e-15 -0.349065850399"/>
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
    <origin xyz="0.054 0.003 -0.021" rpy="0 0 0"/>
  </joint>
  <joint name="right_thumb_cmc_abd" type="revolute">
    <parent link="right_wrist"/><child link="right_thumb_cmc_abd_link"/>
    <origin xyz="0.018 0.033 -0.018" rpy="-1.0471975512 0 0.698131700798"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_thumb_cmc_flex" type="revolute">
    <parent link="right_thumb_cmc_abd_link"/><child link="right_thumb_metacarpal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.2" effort="100" velocity="2"/>
  </joint>
  <joint name="right_thumb_mcp" type="revolute">
    <parent link="right_thumb_metacarpal"/><child link="right_thumb_proximal"/>
    <origin xyz="0.071535 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="100" velocity="2"/>
  </joint>
  <joint name="right_thumb_ip" type="revolute">
    <parent link="right_thumb_proximal"/><child link="right_thumb_distal"/>
    <origin xyz="0.05586 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="100" velocity="2"/>
  </joint>
  <joint name="right_thumb_tip_joint" type="fixed">
    <parent link="right_thumb_distal"/><child link="right_thumb_tip"/>
    <origin xyz="0.04503 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_index_mcp_abd" type="revolute">
    <parent link="right_wrist"/><child link="right_index_mcp_abd_link"/>
    <origin xyz="0.10659 0.045 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.26" upper="0.26" effort="100" velocity="2"/>
  </joint>
  <joint name="right_index_mcp_flex" type="revolute">
    <parent link="right_index_mcp_abd_link"/><child link="right_index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_index_pip" type="revolute">
    <parent link="right_index_proximal"/><child link="right_index_middle"/>
    <origin xyz="0.075525 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_index_dip" type="revolute">
    <parent link="right_index_middle"/><child link="right_index_distal"/>
    <origin xyz="0.040755 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_index_tip_joint" type="fixed">
    <parent link="right_index_distal"/><child link="right_index_tip"/>
    <origin xyz="0.027645 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_middle_mcp_abd" type="revolute">
    <parent link="right_wrist"/><child link="right_middle_mcp_abd_link"/>
    <origin xyz="0.106305 0.0135 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.26" upper="0.26" effort="100" velocity="2"/>
  </joint>
  <joint name="right_middle_mcp_flex" type="revolute">
    <parent link="right_middle_mcp_abd_link"/><child link="right_middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_middle_pip" type="revolute">
    <parent link="right_middle_proximal"/><child link="right_middle_middle"/>
    <origin xyz="0.078945 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_middle_dip" type="revolute">
    <parent link="right_middle_middle"/><child link="right_middle_distal"/>
    <origin xyz="0.04845 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_middle_tip_joint" type="fixed">
    <parent link="right_middle_distal"/><child link="right_middle_tip"/>
    <origin xyz="0.03078 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_ring_mcp_abd" type="revolute">
    <parent link="right_wrist"/><child link="right_ring_mcp_abd_link"/>
    <origin xyz="0.09576 -0.018 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.26" upper="0.26" effort="100" velocity="2"/>
  </joint>
  <joint name="right_ring_mcp_flex" type="revolute">
    <parent link="right_ring_mcp_abd_link"/><child link="right_ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_ring_pip" type="revolute">
    <parent link="right_ring_proximal"/><child link="right_ring_middle"/>
    <origin xyz="0.073815 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_ring_dip" type="revolute">
    <parent link="right_ring_middle"/><child link="right_ring_distal"/>
    <origin xyz="0.047025 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="100" velocity="2"/>
  </joint>
  <joint name="right_ring_tip_joint" type="fixed">
    <parent link="right_ring_distal"/><child link="right_ring_tip"/>
    <origin xyz="0.030495 0 0" rpy="0 0 0"/>
  </joint>
</robot>
