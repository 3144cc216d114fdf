# Task lift_chair (schemas/task.schema.json). Bimanual, both hands move together.
format: pbd.task/1
task: lift_chair
description: 'Lifting a chair (§5.3.2): both hands grasp the backrest posts, lift the chair 0.15 m and put it down.'
scene: lift_chair
robot: adero
constraint_set: 1
hands: [left, right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 40, mistakes: 0.1}}
script:
  - {kind: reach, name: pregrasp, hand: both, duration: [1.0, 1.4], posture: open, pause: [0.15, 0.4],
     target: {left: {frame: chair/backrest_left, orient: frame, offset: [-0.05, 0.034, 0, -1.5708, 0, 0], jitter: 0.002},
              right: {frame: chair/backrest_right, orient: frame, offset: [-0.05, -0.034, 0, 1.5708, 0, 0], jitter: 0.002}}}
  - {kind: grasp, name: grasp, hand: both, object: chair, posture: power_cylindrical, force: [3.0, 6.0], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: lifted, hand: both, moving: chair, duration: [0.8, 1.2], pause: [0.2, 0.4], target: {frame: current, offset: [0, 0, 0.15, 0, 0, 0], jitter: 0.005}}
  - {kind: place, name: placed, hand: both, moving: chair, duration: [0.8, 1.2], pause: [0.15, 0.4], target: {frame: chair@start, orient: keep, offset: [0, 0, 0.001, 0, 0, 0]}}
  - {kind: release, name: released, hand: both, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: retreat, hand: both, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.1, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
