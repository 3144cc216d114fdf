# Scene grasp_smacks (schemas/scene.schema.json). World frame on the floor below the robot base.
format: pbd.scene/1
name: grasp_smacks
description: 'Grasp Smacks (§5.2.1): fixed pose (0.90, -0.40, 0.72) m, yaw 0; random trials ±0.30 m in
  x/y and ±45° yaw (Tables 5.1-5.4).'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  smacks:
    model: smacks
    'on': table/top
    pose: [-0.05, -0.4, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  smacks:
    x: [-0.3, 0.3]
    y: [-0.3, 0.3]
    yaw: [-0.785398, 0.785398]
