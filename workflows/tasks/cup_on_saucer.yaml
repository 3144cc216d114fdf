# Task cup_on_saucer (schemas/task.schema.json). Top grasp.
format: pbd.task/1
task: cup_on_saucer
description: 'Cup on saucer (§5.3.2): grasp the cup from above, place it upright on the saucer.'
scene: cup_on_saucer
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 35, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 135}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: cup/opening, orient: world, offset: [-0.05, 0, 0.02, 0, 0, 0], jitter: 0.002},
     via: [{frame: cup/opening, orient: world, offset: [-0.06, 0, 0.1, 0, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: cup, posture: spherical, force: [1.5, 3.0], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: lifted, hand: right, moving: cup, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: cup/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: saucer/center, orient: keep, offset: [0, 0, 0.08, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: cup/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: saucer/center, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.12, 0, 0, 0]}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: cup/opening, orient: world, offset: [-0.05, 0, 0.02, 0, 0, 0], jitter: 0.002},
     via: [{frame: cup/opening, orient: world, offset: [-0.06, 0, 0.1, 0, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: cup, posture: spherical, force: [1.5, 3.0], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: lifted, hand: right, moving: cup, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.18, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: cup/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: saucer/center, orient: keep, offset: [0, 0, 0.08, 0, 0, 0], jitter: 0.004}}
  - {kind: place, name: placed, hand: right, moving: cup/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: saucer/center, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.12, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
