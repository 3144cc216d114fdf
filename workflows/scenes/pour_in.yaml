# Scene pour_in (schemas/scene.schema.json).
format: pbd.scene/1
name: pour_in
description: 'Pour-in (§5.2.2, setting 1): the cup (held by the left hand) stands on one of the three
  positions of the left column of a 3x3 grid of table positions, the bottle (grasped and poured by
  the right hand) on one of the six of the middle and right columns: the teacher never crosses the
  arms, and every demonstrated wrist pose is one the robot''s arm reaches (pbd.teacher.reachability).'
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
    pose: [-0.2, 0.0, 0, 0, 0, 0.0]
  cup:
    model: cup
    'on': table/top
    pose: [-0.2, 0.25, 0, 0, 0, 1.570796]
obstacles: {}
randomize:
  bottle:
    positions:
    - [-0.35, 0.0]
    - [-0.2, 0.0]
    - [-0.05, 0.0]
  cup:
    positions:
    - [-0.35, 0.25]
    - [-0.2, 0.25]
    - [-0.05, 0.25]
