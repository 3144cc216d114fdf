# Adero (thesis §5.1.1): bimanual anthropomorphic robot. Two 7-DOF arms (pybullet_data's KUKA
# iiwa standing in for the KUKA LWR) on a fixed torso, each with a four-finger anthropomorphic
# hand 1.5x human size (SAH-like: thumb, index, middle, ring; 4 DOF per finger).
# adero.urdf is generated from the generator block: pbd.world.regenerate_urdf("adero").
format: pbd.robot/1
name: adero
description: bimanual anthropomorphic robot, two 7-DOF arms, two 16-DOF four-finger hands
urdf: {source: generated, file: adero.urdf}
generator:
  kind: arms_on_base
  base_link: base_link
  base_shapes:
    - {kind: box, size: [0.30, 0.36, 1.00], pose: [0.0, 0.0, 0.50, 0, 0, 0]}
    - {kind: sphere, size: [0.12], pose: [0.0, 0.0, 1.30, 0, 0, 0]}
  flange_offset: 0.045
  # arm bases point sideways, 45 deg down and 20 deg forward (Rz(20 deg) Rx(-135 deg) on the left;
  # the right mount is its mirror image), which reaches most of a table in front of the torso
  arms:
    left: {model: kuka_iiwa, mount: [0.0, 0.19, 1.05, -2.326765974643, -0.410271619124, 0.169940068898]}
    right: {model: kuka_iiwa, mount: [0.0, -0.19, 1.05, 2.326765974643, -0.410271619124, -0.169940068898]}
  hand: {kind: anthropomorphic, scale: 1.5, fingers: [thumb, index, middle, ring]}
arms:
  left: {root: base_link, tip: left/tcp}
  right: {root: base_link, tip: right/tcp}
hands:
  left: {root: left_wrist}
  right: {root: right_wrist}
frames:
  # tcp: 35 mm in front of the palmar surface, z = approach (into the palm), x = along the fingers
  left/tcp: {link: left_palm, pose: [0.0, 0.0, -0.035, 3.141592653589793, 0, 0]}
  right/tcp: {link: right_palm, pose: [0.0, 0.0, -0.035, 3.141592653589793, 0, 0]}
  left/wrist: {link: left_wrist}
  right/wrist: {link: right_wrist}
  left/palm: {link: left_palm}
  right/palm: {link: right_palm}
  left/thumb.tip: {link: left_thumb_tip}
  left/index.tip: {link: left_index_tip}
  left/middle.tip: {link: left_middle_tip}
  left/ring.tip: {link: left_ring_tip}
  right/thumb.tip: {link: right_thumb_tip}
  right/index.tip: {link: right_index_tip}
  right/middle.tip: {link: right_middle_tip}
  right/ring.tip: {link: right_ring_tip}
home:
  # hands in front of the torso at about (0.63, +-0.26, 0.92) m, approaching forward; the right
  # arm mirrors the left (alternating signs)
  left_iiwa_joint_1: 0.3
  left_iiwa_joint_2: 1.2
  left_iiwa_joint_4: -1.4
  left_iiwa_joint_6: 0.6
  right_iiwa_joint_1: -0.3
  right_iiwa_joint_2: 1.2
  right_iiwa_joint_4: -1.4
  right_iiwa_joint_6: 0.6
