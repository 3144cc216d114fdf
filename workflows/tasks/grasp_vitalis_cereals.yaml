# Task grasp_vitalis_cereals (schemas/task.schema.json). Right-hand side grasp, palm toward +y.
# Fingers wrap the box's far vertical edge (MCPs 2 cm past it) for a power grasp; forearm yawed 25° away from the box face so adero's forearm (iiwa links 5-7) clears the box at the pregrasp (pbd issue 6).
format: pbd.task/1
task: grasp_vitalis_cereals
description: 'Grasping VitalisCereals (§5.2.1, Tables 5.1-5.4): reach with a preshape, grasp, lift; two nodes and one arc.'
scene: grasp_vitalis_cereals
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 5, seed: 18, mistakes: 0.1, scene: grasp_vitalis_cereals_teach}}
  second: {synthesize: {script: second_script, n: 3, seed: 118}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: vitalis_cereals/com, orient: frame, offset: [0.0499, -0.0862, 0.0000, 1.5431, 0.3451, 0.3451], yaw: [-0.15, 0.15], jitter: 0.002},
     via: [{frame: vitalis_cereals/com, orient: frame, offset: [0.0199, -0.1872, 0.0500, 1.5431, 0.3451, 0.3451]}]}
  - {kind: grasp, name: grasp, hand: right, object: vitalis_cereals, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: vitalis_cereals, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: vitalis_cereals/com, orient: frame, offset: [0.0499, -0.0862, 0.0000, 1.5431, 0.3451, 0.3451], yaw: [-0.25, 0.25], jitter: 0.002},
     via: [{frame: vitalis_cereals/com, orient: frame, offset: [0.0199, -0.1872, 0.0500, 1.5431, 0.3451, 0.3451]}]}
  - {kind: grasp, name: grasp, hand: right, object: vitalis_cereals, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: vitalis_cereals, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.18, 0, 0, 0], jitter: 0.003}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
