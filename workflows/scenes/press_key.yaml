# Scene press_key (schemas/scene.schema.json).
format: pbd.scene/1
name: press_key
description: 'Pressing a key (§5.3.2): a 45-key keyboard on the table; the demonstrations press the 27th
  key (keyboard/key_k).'
robot:
  name: adero
  base_pose: [0.3, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  keyboard:
    model: keyboard
    'on': table/top
    pose: [-0.2, -0.15, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  keyboard:
    x: [-0.05, 0.05]
    y: [-0.1, 0.1]
    yaw: [-0.3, 0.3]
