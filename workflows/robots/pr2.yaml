# PR2 (Willow Garage; thesis §5.7) from the example-robot-data wheel. Continuous joints (forearm
# and wrist roll) become revolute joints with limits +-pi. Fingers: the gripper's left finger
# is "index", its right finger "thumb".
format: pbd.robot/1
name: pr2
description: PR2 from example-robot-data (fixed base, torso, head, two 7-DOF arms, grippers)
urdf:
  source: example-robot-data
  path: robots/pr2_description/urdf/pr2.urdf
  srdf: robots/pr2_description/srdf/pr2.srdf
  continuous_limit: 3.141592653589793
arms:
  left: {root: torso_lift_link, tip: left/tcp}
  right: {root: torso_lift_link, tip: right/tcp}
hands:
  left: {root: l_gripper_palm_link}
  right: {root: r_gripper_palm_link}
frames:
  # tcp: the gripper tool frame turned so that z = approach (the tool frame's x)
  left/tcp: {link: l_gripper_tool_frame, pose: [0, 0, 0, 2.221441469079183, 0.0, 2.221441469079183]}
  right/tcp: {link: r_gripper_tool_frame, pose: [0, 0, 0, 2.221441469079183, 0.0, 2.221441469079183]}
  left/wrist: {link: l_wrist_roll_link}
  right/wrist: {link: r_wrist_roll_link}
  left/palm: {link: l_gripper_palm_link}
  right/palm: {link: r_gripper_palm_link}
  # tips: 20 mm out along the finger pad (the pad mesh spans x -0.026..0.031 m in the link frame)
  left/index.tip: {link: l_gripper_l_finger_tip_link, pose: [0.02, 0, 0, 0, 0, 0]}
  left/thumb.tip: {link: l_gripper_r_finger_tip_link, pose: [0.02, 0, 0, 0, 0, 0]}
  right/index.tip: {link: r_gripper_l_finger_tip_link, pose: [0.02, 0, 0, 0, 0, 0]}
  right/thumb.tip: {link: r_gripper_r_finger_tip_link, pose: [0.02, 0, 0, 0, 0, 0]}
home:
  torso_lift_joint: 0.1
  l_elbow_flex_joint: -0.6
  r_elbow_flex_joint: -0.6
  l_wrist_flex_joint: -0.5
  r_wrist_flex_joint: -0.5
