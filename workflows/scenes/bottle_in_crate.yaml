# Scene bottle_in_crate (schemas/scene.schema.json).
format: pbd.scene/1
name: bottle_in_crate
description: 'Bottle in crate (§5.3.2): grasp the bottle and place it in a crate pocket; bottle ±0.10
  m, crate ±0.10 m and ±45° as task A2. The crate stands near the table edge (0.2 m from it): the
  bottle is carried 0.32 m above the pocket, which adero''s right arm reaches only close to its
  torso.'
robot:
  name: adero
  base_pose: [0.22, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  crate:
    model: crate
    'on': table/top
    pose: [-0.2, 0.15, 0, 0, 0, 0.0]
  bottle:
    model: coke_plastic_large
    'on': table/top
    pose: [-0.15, -0.3, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  bottle:
    x: [-0.1, 0.1]
    y: [-0.1, 0.1]
  crate:
    x: [-0.1, 0.1]
    y: [-0.1, 0.1]
    yaw: [-0.785398, 0.785398]
