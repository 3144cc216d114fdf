# Task bottle_opening (schemas/task.schema.json). Dexterous: constraint set 2.
format: pbd.task/1
task: bottle_opening
description: 'Opening a bottle (§5.3.2, §5.5.1): pinch the cap with thumb and index and turn it 35-65° counter-clockwise, let go.'
scene: bottle_opening
robot: adero
constraint_set: 2
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 38, mistakes: 0.1}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/cap, orient: world, offset: [0.0712, -0.0192, 0.1072, 0, 1.4, 0], jitter: 0.0005}}
  - {kind: grasp, name: cap_grasp, hand: right, object: bottle/cap, fingers: [thumb, index], posture: precision_pinch, force: [1.0, 2.5], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: rotate, name: turned, hand: right, frame: bottle/cap, axis: [0, 0, 1], angle: [0.61, 1.13], joint: bottle/cap, duration: [0.8, 1.2], pause: [0.2, 0.4]}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.08, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
