# Task bottle_in_fridge (schemas/task.schema.json). 
format: pbd.task/1
task: bottle_in_fridge
description: 'Task B (§5.4.2): grasp the bottle on the side table and place it in the fridge door bin.'
scene: bottle_in_fridge
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 34, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 134}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.05, -0.0520, 0.0, 1.5708, 0, 0], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.08, -0.1530, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: bottle, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.12, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: bottle/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: fridge/door_shelf_2, orient: keep, offset: [0, 0, 0.12, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: fridge/door_shelf_2, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.12, 0, 0, 0]}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.05, -0.0520, 0.0, 1.5708, 0, 0], yaw: [-0.5, 0.5], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.08, -0.1530, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: bottle, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.2, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: bottle/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     via: [{frame: fridge/door_shelf_2, orient: keep, offset: [0, 0, 0.16999999999999998, 0, 0, 0]}],
     target: {frame: fridge/door_shelf_2, orient: keep, offset: [0, 0, 0.16999999999999998, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: fridge/door_shelf_2, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.2, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
