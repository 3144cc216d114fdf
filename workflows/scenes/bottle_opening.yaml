# Scene bottle_opening (schemas/scene.schema.json).
format: pbd.scene/1
name: bottle_opening
description: 'Opening a bottle (§5.3.2, §5.5.1): the CokePlasticsLarge bottle with its cap on a revolute
  joint; the goal turns the cap 35°-65° counter-clockwise.'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  bottle:
    model: coke_plastic_large
    'on': table/top
    pose: [-0.2, -0.2, 0, 0, 0, 0.0]
obstacles: {}
joints: {bottle/cap: 0.0}
randomize:
  bottle:
    x: [-0.05, 0.05]
    y: [-0.05, 0.05]
    yaw: [-3.14159265, 3.14159265]
