# Task grasp_danish_ham (schemas/task.schema.json). Right-hand side grasp, palm toward +y.
# Grasp 1.5 cm above the com, 20° pitched down, 30° rolled over the top: adero's forearm (iiwa links 5-7) and 1.5x palm clear the table (pbd issue 6).
format: pbd.task/1
task: grasp_danish_ham
description: 'Grasping DanishHam (§5.2.1, Tables 5.1-5.4): reach with a preshape, grasp, lift; two nodes and one arc.'
scene: grasp_danish_ham
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 5, seed: 13, mistakes: 0.1, scene: grasp_danish_ham_teach}}
  second: {synthesize: {script: second_script, n: 3, seed: 113}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: danish_ham/com, orient: frame, offset: [-0.0360, -0.0559, 0.0624, 1.0361, 0.3164, -0.1827], yaw: [-0.15, 0.15], jitter: 0.002},
     via: [{frame: danish_ham/com, orient: frame, offset: [-0.0321, -0.1183, 0.1608, 1.0361, 0.3164, -0.1827]}]}
  - {kind: grasp, name: grasp, hand: right, object: danish_ham, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: danish_ham, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: danish_ham/com, orient: frame, offset: [-0.0360, -0.0559, 0.0624, 1.0361, 0.3164, -0.1827], yaw: [-0.25, 0.25], jitter: 0.002},
     via: [{frame: danish_ham/com, orient: frame, offset: [-0.0321, -0.1183, 0.1608, 1.0361, 0.3164, -0.1827]}]}
  - {kind: grasp, name: grasp, hand: right, object: danish_ham, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: danish_ham, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.18, 0, 0, 0], jitter: 0.003}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
