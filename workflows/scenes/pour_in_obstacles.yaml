# Scene pour_in_obstacles (schemas/scene.schema.json).
format: pbd.scene/1
name: pour_in_obstacles
description: 'Pour-in (§5.2.2, setting 3): cup and bottle left and right of the 3x3 grid, a large and
  a small obstacle on two different grid positions.'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  bottle:
    model: coke_plastic_small
    'on': table/top
    pose: [-0.2, 0.45, 0, 0, 0, 0.0]
  cup:
    model: cup
    'on': table/top
    pose: [-0.2, -0.45, 0, 0, 0, 1.570796]
obstacles:
  obstacle_large:
    model: obstacle_box_large
    'on': table/top
    pose: [-0.2, 0.0, 0, 0, 0, 0.0]
  obstacle_small:
    model: obstacle_box_small
    'on': table/top
    pose: [-0.05, 0.25, 0, 0, 0, 0.0]
randomize:
  obstacle_large:
    positions:
    - [-0.35, -0.25]
    - [-0.35, 0.0]
    - [-0.35, 0.25]
    - [-0.2, -0.25]
    - [-0.2, 0.0]
    - [-0.2, 0.25]
    - [-0.05, -0.25]
    - [-0.05, 0.0]
    - [-0.05, 0.25]
  obstacle_small:
    positions:
    - [-0.35, -0.25]
    - [-0.35, 0.0]
    - [-0.35, 0.25]
    - [-0.2, -0.25]
    - [-0.2, 0.0]
    - [-0.2, 0.25]
    - [-0.05, -0.25]
    - [-0.05, 0.0]
    - [-0.05, 0.25]
