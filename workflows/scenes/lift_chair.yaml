# Scene lift_chair (schemas/scene.schema.json).
format: pbd.scene/1
name: lift_chair
description: 'Lifting a chair (§5.3.2): the chair stands on the floor in front of the robot, backrest
  towards it; robot tests vary the chair pose.'
robot:
  name: albert
  base_pose: [0.22, 0, 0, 0, 0, 0.0]
objects:
  chair:
    model: chair
    pose: [0.8, 0.0, 0, 0, 0, 0.0]
  table:
    model: table_small
    pose: [0.7, -0.9, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  chair:
    x: [-0.1, 0.1]
    y: [-0.1, 0.1]
    yaw: [-0.5, 0.5]
