# Albert II (thesis §5.1.1): single-arm robot with a Barrett hand. Here a 7-DOF arm (pybullet_data's
# KUKA iiwa) on a platform box and a three-finger Barrett-like hand (3 DOF per finger).
# albert.urdf is generated from the generator block: pbd.world.regenerate_urdf("albert").
format: pbd.robot/1
name: albert
description: single 7-DOF arm on a platform with a three-finger Barrett-like hand (9 DOF)
urdf: {source: generated, file: albert.urdf}
generator:
  kind: arms_on_base
  base_link: base_link
  base_shapes:
    - {kind: box, size: [0.50, 0.50, 0.70], pose: [0.0, 0.0, 0.35, 0, 0, 0]}
  flange_offset: 0.045
  arms:
    right: {model: kuka_iiwa, mount: [0.1, 0.0, 0.70, 0, 0, 0]}
  hand: {kind: barrett}
arms:
  right: {root: base_link, tip: right/tcp}
hands:
  right: {root: right_wrist}
frames:
  # tcp: 60 mm above the palm between the fingers, z = approach
  right/tcp: {link: right_palm, pose: [0.06, 0.0, 0.0, 2.221441469079183, 0.0, 2.221441469079183]}
  right/wrist: {link: right_wrist}
  right/palm: {link: right_palm}
  right/thumb.tip: {link: right_thumb_tip}
  right/index.tip: {link: right_index_tip}
  right/middle.tip: {link: right_middle_tip}
home:
  right_iiwa_joint_2: 0.6
  right_iiwa_joint_4: -1.2
  right_iiwa_joint_6: 0.8
