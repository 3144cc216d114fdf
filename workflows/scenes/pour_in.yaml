# Scene pour_in (schemas/scene.schema.json).
format: pbd.scene/1
name: pour_in
description: 'Pour-in (§5.2.2, setting 1): the cup (held by the left hand) stands on one of the three
  positions of the left column of a 3x3 grid of table positions, the bottle (grasped and poured by
  the right hand) on one of the three of the middle column: the teacher never crosses the arms.
  The robot stands 30 cm higher than the table scenes'' default (shoulders 37 cm above the table
  top instead of 7 cm, so the elbows stay above it) and 15 cm further back (the nearest cup is
  then not too close to the left shoulder); the cup''s handle points to the right (world -y), away
  from the left hand, which grasps it from the left. Every demonstrated subgoal wrist pose is
  then one the robot''s arms take without collisions (benchmarks/reachability.py, pbd issue 6).
  The cup column is 10 cm shorter at the far end than the bottle''s (x -0.35..-0.15, not
  -0.35..-0.05): from the far corner the right wrist, pouring from the cup''s right, would be
  1.05 m from the right shoulder, out of adero''s reach (about 1.0 m).'
robot:
  name: adero
  base_pose: [0.15, 0, 0.3, 0, 0, 0.0]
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
    pose: [-0.2, 0.25, 0, 0, 0, -1.570796]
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
    - [-0.25, 0.25]
    - [-0.15, 0.25]
