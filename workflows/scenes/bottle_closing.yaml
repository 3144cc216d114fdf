# Scene bottle_closing (schemas/scene.schema.json).
format: pbd.scene/1
name: bottle_closing
description: 'Closing a bottle (§5.3.1): grasp the bottle with the right hand, lift it and turn the loosened
  cap clockwise with the left.'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  bottle:
    model: sprudelflasche
    'on': table/top
    pose: [-0.2, -0.2, 0, 0, 0, 0.0]
obstacles: {}
joints: {bottle/cap: 1.5}
randomize:
  bottle:
    x: [-0.05, 0.05]
    y: [-0.05, 0.05]
