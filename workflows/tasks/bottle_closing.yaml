# Task bottle_closing (schemas/task.schema.json). Bimanual.
format: pbd.task/1
task: bottle_closing
description: 'Closing a bottle (§5.3.1): grasp the bottle with the right hand, lift it, pinch the cap with the left and turn it clockwise, put the bottle back.'
scene: bottle_closing
robot: adero
constraint_set: 2
hands: [left, right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 39, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 139}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.05, -0.0560, 0.0, 1.5708, 0, 0], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.08, -0.1570, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: bottle, duration: [0.6, 1.0], pause: [0.15, 0.4], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
  - {kind: reach, name: cap_pregrasp, hand: left, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/cap, orient: world, offset: [0.0712, 0.0192, 0.1072, 0, 1.4, 0], jitter: 0.0005}}
  - {kind: grasp, name: cap_grasp, hand: left, object: bottle/cap, fingers: [thumb, index], posture: precision_pinch, force: [1.0, 2.5], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: rotate, name: turned, hand: left, frame: bottle/cap, axis: [0, 0, 1], angle: [-1.3, -0.8], joint: bottle/cap, duration: [0.8, 1.2], pause: [0.2, 0.4]}
  - {kind: release, name: released_left, hand: left, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat_left, hand: left, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.08, 0, 0, 0]}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4], target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.12, 0, 0, 0]}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.05, -0.0560, 0.0, 1.5708, 0, 0], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.08, -0.1570, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: bottle, duration: [0.6, 1.0], pause: [0.15, 0.4], target: {frame: current, offset: [0, 0, 0.16, 0, 0, 0], jitter: 0.003}}
  - {kind: reach, name: cap_pregrasp, hand: left, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/cap, orient: world, offset: [0.0712, 0.0192, 0.1072, 0, 1.4, 0], jitter: 0.0005}}
  - {kind: grasp, name: cap_grasp, hand: left, object: bottle/cap, fingers: [thumb, index], posture: precision_pinch, force: [1.0, 2.5], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: rotate, name: turned, hand: left, frame: bottle/cap, axis: [0, 0, 1], angle: [-1.3, -0.8], joint: bottle/cap, duration: [0.8, 1.2], pause: [0.2, 0.4]}
  - {kind: release, name: released_left, hand: left, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat_left, hand: left, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.08, 0, 0, 0]}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4], target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.12, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
