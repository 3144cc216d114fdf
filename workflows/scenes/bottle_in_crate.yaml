# Scene bottle_in_crate (schemas/scene.schema.json).
format: pbd.scene/1
name: bottle_in_crate
description: 'Bottle in crate (§5.3.2): grasp the 0.7 l bottle and place it in a crate pocket (13 mm
  clearance each side; the 1.5 l bottle had 4 mm and stuck on the pocket walls in the physics
  replay, see the task file); bottle ±0.07 m, crate ±0.07 m and ±45° (task A2 of §5.4.1 has ±0.10
  m). Laid out for adero''s right arm (pbd issue 6): the bottle is grasped from above and carried
  with its bottom 0.32 m over the pocket floor (7 cm over the walls), so the palm-down wrist goes
  from ~1.06 m (grasp, placed) to ~1.39 m (carry). The right arm takes both heights without
  collision only in a narrow band from about (0.45, -0.8) to (0.8, -0.45) m (wrist, robot base at x
  0.32 m; nearer and higher the elbow folds, farther the wrist leaves the reach at the carry height;
  measured with the 1.5 l bottle, whose wrist was ~1 cm higher). So the crate stands right of the
  robot with its near edge 0.13-0.16 m behind the table edge (table/top x -0.12 m, y -0.55 m; 3 cm
  farther than for the 1.5 l bottle: the lower placing arm then clears the crate, reachability.py
  finds no arm-crate contact while placing, was 5 samples, and the learned model planned 16 of 24
  demonstrated scenes, was 9), the bottle 0.1 m nearer and 0.29 m further right (x -0.22 m, y -0.84
  m: the two meet in ~1 % of the draws, which the sampler rejects, and stand less than 2 cm apart in
  ~2 %, ~2 % and ~3 % with the 1.5 l bottle; with that bottle at y -0.8 m 10 % and 8 %, and a bottle
  grasped 0.4 mm from the crate dragged it in the replay), and the ranges shrink from ±0.10 to ±0.07
  m to stay in that band; the robot stands 0.1 m closer to the table (base x 0.32 m, torso front 3
  cm from the table edge).'
robot:
  name: adero
  base_pose: [0.32, 0.0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  crate:
    model: crate
    'on': table/top
    pose: [-0.12, -0.55, 0, 0, 0, 0.0]
  bottle:
    model: sprudelflasche
    'on': table/top
    pose: [-0.22, -0.84, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  bottle:
    x: [-0.07, 0.07]
    y: [-0.07, 0.07]
  crate:
    x: [-0.07, 0.07]
    y: [-0.07, 0.07]
    yaw: [-0.785398, 0.785398]
