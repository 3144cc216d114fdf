# Scene bottle_in_fridge (schemas/scene.schema.json).
format: pbd.scene/1
name: bottle_in_fridge
description: 'Task B (§5.4.2): grasp the bottle on the side table and place it in the open fridge door;
  robot tests vary the door angle (§5.3.2).'
robot:
  name: albert
  base_pose: [0.22, 0, 0, 0, 0, 0.0]
objects:
  fridge:
    model: fridge
    pose: [1.24, 0.15, 0, 0, 0, 3.141593]
    description: front faces the robot; the open door's bins face the robot's right
  table:
    model: table_small
    pose: [0.8, -0.62, 0, 0, 0, 0.0]
  bottle:
    model: coke_plastic_small
    'on': table/top
    pose: [0.0, 0.3, 0, 0, 0, 0.0]
obstacles: {}
joints: {fridge/door: 1.4}
randomize: {}
randomize_joints:
  fridge/door: [1.2, 1.7]
