# Scene cylinder_in_crate_obstacles (schemas/scene.schema.json).
format: pbd.scene/1
name: cylinder_in_crate_obstacles
description: 'Task A3 (§5.4.1, Fig. 5.23): task A1 with four obstacles in the crate pockets.'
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
obstacles:
  obstacle_1: {model: obstacle_cylinder_small, 'on': crate/pocket_1}
  obstacle_2: {model: obstacle_cylinder_small, 'on': crate/pocket_3}
  obstacle_3: {model: obstacle_cylinder_small, 'on': crate/pocket_5}
  obstacle_4: {model: obstacle_cylinder_small, 'on': crate/pocket_6}
randomize: {}
