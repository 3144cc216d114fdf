# Scene lift_spoon (schemas/scene.schema.json).
format: pbd.scene/1
name: lift_spoon
description: 'Lifting a spoon (§5.5.2): push the spoon bowl down with one finger so the handle rises,
  then grasp the handle with the other hand.'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  spoon:
    model: spoon
    'on': table/top
    pose: [-0.25, -0.15, 0, 0, 0, 1.570796]
obstacles: {}
randomize:
  spoon:
    x: [-0.03, 0.03]
    y: [-0.03, 0.03]
    yaw: [-0.2, 0.2]
