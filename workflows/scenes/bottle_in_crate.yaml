# Scene bottle_in_crate (schemas/scene.schema.json).
format: pbd.scene/1
name: bottle_in_crate
description: 'Bottle in crate (§5.3.2): grasp the bottle and place it in a crate pocket; bottle ±0.10
  m, crate ±0.10 m and ±45° as task A2. Laid out for adero''s right arm (pbd issue 6): the bottle
  is grasped from above and carried with its bottom 0.27 m over the pocket floor, so the wrist
  rises to ~1.34 m, which that arm reaches without self-collision only on its own side (y <= -0.35
  m) and at most ~0.5 m in front of the robot base. So the crate stands right of the robot, the
  bottle further right (the two meet in ~8 % of the draws, which the sampler rejects), and the
  robot stands 0.1 m closer to the table (base x 0.32 m, torso front 3 cm from the table edge).'
robot:
  name: adero
  base_pose: [0.32, 0.0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  crate:
    model: crate
    'on': table/top
    pose: [-0.1, -0.45, 0, 0, 0, 0.0]
  bottle:
    model: coke_plastic_large
    'on': table/top
    pose: [-0.2, -0.75, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  bottle:
    x: [-0.1, 0.1]
    y: [-0.1, 0.1]
  crate:
    x: [-0.1, 0.1]
    y: [-0.1, 0.1]
    yaw: [-0.785398, 0.785398]
