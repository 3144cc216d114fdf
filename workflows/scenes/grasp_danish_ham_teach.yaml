# Scene grasp_danish_ham_teach (schemas/scene.schema.json). World frame on the floor below the robot base.
format: pbd.scene/1
name: grasp_danish_ham_teach
description: 'Grasping danish_ham, the teaching scene (§5.2.1): the teacher demonstrates at the
  fixed pose with small placement variation (±3 cm, ±10° yaw); the trials use the task scene
  grasp_danish_ham (±0.30 m, ±45°).'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  danish_ham:
    model: danish_ham
    'on': table/top
    pose: [-0.05, -0.4, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  danish_ham:
    x: [-0.03, 0.03]
    y: [-0.03, 0.03]
    yaw: [-0.174533, 0.174533]
