# Scene bottle_in_fridge_obstacle (schemas/scene.schema.json).
format: pbd.scene/1
name: bottle_in_fridge_obstacle
description: 'Task B2 (§5.4.2): as bottle_in_fridge with a second bottle at a random place in the door
  bin.'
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
obstacles:
  bottle_2:
    model: coke_plastic_small
    'on': fridge/door_shelf_2
    pose: [0, 0.1, 0, 0, 0, 0.0]
joints: {fridge/door: 1.4}
randomize:
  bottle_2:
    y: [-0.3, 0.1]
