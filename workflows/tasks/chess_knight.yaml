# Task chess_knight (schemas/task.schema.json). Pinch grasp.
format: pbd.task/1
task: chess_knight
description: 'Chess knight move (§5.3.1): pinch the knight, lift it, move it two squares ahead and one right (b1 -> c3) and put it down; the second set rotates the knight on the way and lifts it 0.2 m.'
scene: chess_knight
robot: albert
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 37, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 137}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: knight/com, orient: world, offset: [-0.0273, -0.0192, 0.1257, 0, 0.6, 0], jitter: 0.001}}
  - {kind: grasp, name: grasp, hand: right, object: knight, fingers: [thumb, index], posture: precision_pinch, force: [0.5, 1.5], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: lifted, hand: right, moving: knight/bottom, duration: [0.5, 0.8], target: {frame: current, offset: [0, 0, 0.05, 0, 0, 0]}}
  - {kind: transport, name: above_c3, hand: right, moving: knight/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     via: [{frame: chessboard/b3, orient: keep, offset: [0, 0, 0.05, 0, 0, 0], jitter: 0.003}],
     target: {frame: chessboard/c3, orient: keep, offset: [0, 0, 0.05, 0, 0, 0], jitter: 0.002}}
  - {kind: place, name: placed, hand: right, moving: knight/bottom, duration: [0.5, 0.9], pause: [0.15, 0.4], target: {frame: chessboard/c3, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.1, 0, 0, 0]}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: knight/com, orient: world, offset: [-0.0273, -0.0192, 0.1257, 0, 0.6, 0], jitter: 0.001}}
  - {kind: grasp, name: grasp, hand: right, object: knight, fingers: [thumb, index], posture: precision_pinch, force: [0.5, 1.5], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: lifted, hand: right, moving: knight/bottom, duration: [0.5, 0.8], target: {frame: current, offset: [0, 0, 0.2, 0, 0, 0]}}
  - {kind: transport, name: above_c3, hand: right, moving: knight/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     via: [{frame: chessboard/b3, orient: keep, offset: [0, 0, 0.2, 0, 0, 0], jitter: 0.003}],
     target: {frame: chessboard/c3, orient: world, offset: [0, 0, 0.2, 0, 0, 0], jitter: 0.002}}
  - {kind: place, name: placed, hand: right, moving: knight/bottom, duration: [0.5, 0.9], pause: [0.15, 0.4], target: {frame: chessboard/c3, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.1, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
