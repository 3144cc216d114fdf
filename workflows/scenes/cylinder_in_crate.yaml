# Scene cylinder_in_crate (schemas/scene.schema.json).
format: pbd.scene/1
name: cylinder_in_crate
description: 'Task A (§5.4.1): place the cylinder in the crate; A1 uses the nominal poses, A2 the randomization
  (cylinder ±0.10 m, crate ±0.10 m and ±45°).'
robot:
  name: albert
  base_pose: [0.22, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  crate:
    model: crate
    'on': table/top
    pose: [-0.05, 0.2, 0, 0, 0, 0.0]
  cylinder:
    model: cylinder
    'on': table/top
    pose: [-0.15, -0.3, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  cylinder:
    x: [-0.1, 0.1]
    y: [-0.1, 0.1]
  crate:
    x: [-0.1, 0.1]
    y: [-0.1, 0.1]
    yaw: [-0.785398, 0.785398]
