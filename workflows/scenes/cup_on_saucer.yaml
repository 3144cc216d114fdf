# Scene cup_on_saucer (schemas/scene.schema.json).
format: pbd.scene/1
name: cup_on_saucer
description: 'Cup on saucer (§5.3.2): place the cup upright on the saucer; robot tests use arbitrary cup
  orientations and distant saucer positions.'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  cup:
    model: cup
    'on': table/top
    pose: [-0.15, -0.35, 0, 0, 0, 0.0]
  saucer:
    model: saucer
    'on': table/top
    pose: [-0.15, 0.05, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  cup:
    x: [-0.05, 0.05]
    y: [-0.05, 0.05]
    yaw: [-3.14159265, 3.14159265]
  saucer:
    x: [-0.05, 0.05]
    y: [-0.1, 0.1]
