# Task press_key (schemas/task.schema.json). Fingertip targets (tip: index).
format: pbd.task/1
task: press_key
description: 'Pressing a key (§5.3.2): move the index fingertip above key_k (the 27th key), press it, retreat.'
scene: press_key
robot: adero
constraint_set: 2
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 36, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 136}}
script:
  - {kind: reach, name: above_key, hand: right, duration: [0.9, 1.3], posture: relaxed, pause: [0.15, 0.4],
     target: {frame: keyboard/key_k, orient: world, offset: [0, 0, 0.03, 0, 0.5, 0], tip: index, jitter: 0.001}}
  - {kind: press, name: pressed, hand: right, object: keyboard, fingers: [index], force: [1.5, 3.0], depth: 0.003, duration: [0.5, 0.8], pause: [0.2, 0.4],
     target: {frame: keyboard/key_k, orient: world, offset: [0, 0, 0.0005, 0, 0.5, 0], tip: index}}
  - {kind: retreat, name: retreat, hand: right, duration: [0.7, 1.0], target: {frame: current, offset: [-0.05, 0, 0.08, 0, 0, 0]}}
second_script:
  - {kind: reach, name: above_key, hand: right, duration: [0.9, 1.3], posture: relaxed, pause: [0.15, 0.4],
     target: {frame: keyboard/key_k, orient: world, offset: [0, 0, 0.06, 0, 0.5, 0], tip: index, jitter: 0.001}}
  - {kind: press, name: pressed, hand: right, object: keyboard, fingers: [index], force: [1.5, 3.0], depth: 0.003, duration: [0.5, 0.8], pause: [0.2, 0.4],
     target: {frame: keyboard/key_k, orient: world, offset: [0, 0, 0.0005, 0, 0.5, 0], tip: index}}
  - {kind: retreat, name: retreat, hand: right, duration: [0.7, 1.0], target: {frame: current, offset: [-0.05, 0, 0.08, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
