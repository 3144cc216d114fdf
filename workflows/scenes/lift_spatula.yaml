# Scene lift_spatula (schemas/scene.schema.json).
format: pbd.scene/1
name: lift_spatula
description: 'Robot test of the spoon task (§5.5.2): a large spatula at a fixed pose in front of the robot.'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  spatula:
    model: spatula
    'on': table/top
    pose: [-0.25, -0.15, 0, 0, 0, 1.570796]
obstacles: {}
randomize: {}
