# Task cylinder_in_crate (schemas/task.schema.json). 
format: pbd.task/1
task: cylinder_in_crate
description: 'Task A (§5.4.1): grasp the cylinder, carry it over the crate and place it in a pocket.'
scene: cylinder_in_crate
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 31, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 131}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: cylinder/com, orient: world, offset: [-0.05, -0.0490, 0.0, 1.5708, 0, 0], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: cylinder/com, orient: world, offset: [-0.08, -0.1500, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: cylinder, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: cylinder, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.32, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: cylinder/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.3, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: cylinder/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.12, 0, 0, 0]}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: cylinder/com, orient: world, offset: [-0.05, -0.0490, 0.0, 1.5708, 0, 0], yaw: [-0.5, 0.5], jitter: 0.002},
     via: [{frame: cylinder/com, orient: world, offset: [-0.08, -0.1500, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: cylinder, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: cylinder, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.4, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: cylinder/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     via: [{frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.35, 0, 0, 0]}],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.35, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: cylinder/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.2, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
