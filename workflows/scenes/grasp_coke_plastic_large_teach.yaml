# Scene grasp_coke_plastic_large_teach (schemas/scene.schema.json). World frame on the floor below the robot base.
format: pbd.scene/1
name: grasp_coke_plastic_large_teach
description: 'Grasping coke_plastic_large, the teaching scene (§5.2.1): the teacher demonstrates at the
  fixed pose with small placement variation (±3 cm, ±10° yaw); the trials use the task scene
  grasp_coke_plastic_large (±0.30 m, ±45°).'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  coke_plastic_large:
    model: coke_plastic_large
    'on': table/top
    pose: [-0.05, -0.4, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  coke_plastic_large:
    x: [-0.03, 0.03]
    y: [-0.03, 0.03]
    yaw: [-0.174533, 0.174533]
