# Scene chips_can_to_rack (schemas/scene.schema.json).
format: pbd.scene/1
name: chips_can_to_rack
description: 'Task C (§5.4.3): grasp the chips can and place it in the box on the rack''s middle shelf;
  C1 keeps the box near the rack side, C2 moves it along the shelf.'
robot:
  name: albert
  base_pose: [0.22, 0, 0, 0, 0, 0.0]
objects:
  rack:
    model: rack
    pose: [0.85, 0.55, 0, 0, 0, 3.141593]
  table:
    model: table_small
    pose: [0.8, -0.62, 0, 0, 0, 0.0]
  storage_box:
    model: storage_box
    'on': rack/shelf_2
    pose: [0, 0.2, 0, 0, 0, 0.0]
  chips_can:
    model: chips_can
    'on': table/top
    pose: [0.0, 0.27, 0, 0, 0, 0.0]
obstacles: {}
randomize:
  storage_box:
    y: [-0.42, 0.0]
