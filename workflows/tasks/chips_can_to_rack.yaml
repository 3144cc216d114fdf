# Task chips_can_to_rack (schemas/task.schema.json). 
format: pbd.task/1
task: chips_can_to_rack
description: 'Task C (§5.4.3): grasp the chips can and place it in the box on the rack.'
scene: chips_can_to_rack
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 33, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 133}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: chips_can/com, orient: world, offset: [-0.05, -0.0565, 0.0, 1.5708, 0, 0], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: chips_can/com, orient: world, offset: [-0.08, -0.1575, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: chips_can, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: chips_can, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.15, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: chips_can/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: storage_box/inside, orient: keep, offset: [0.04, 0, 0.14, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: chips_can/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: storage_box/inside, orient: keep, offset: [0.04, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], via: [{frame: current, offset: [0, 0, 0.06, 0, 0, 0]}],
     target: {frame: current, offset: [-0.3, 0, 0.07, 0, 0, 0]}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: chips_can/com, orient: world, offset: [-0.05, -0.0565, 0.0, 1.5708, 0, 0], yaw: [-0.5, 0.5], jitter: 0.002},
     via: [{frame: chips_can/com, orient: world, offset: [-0.08, -0.1575, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: chips_can, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: chips_can, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.16, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: chips_can/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     via: [{frame: storage_box/inside, orient: keep, offset: [0.04, 0, 0.16, 0, 0, 0]}],
     target: {frame: storage_box/inside, orient: keep, offset: [0.04, 0, 0.15, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: chips_can/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: storage_box/inside, orient: keep, offset: [0.04, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], via: [{frame: current, offset: [0, 0, 0.06, 0, 0, 0]}],
     target: {frame: current, offset: [-0.32, 0, 0.07, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
