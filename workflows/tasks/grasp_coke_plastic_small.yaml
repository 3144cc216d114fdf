# Task grasp_coke_plastic_small (schemas/task.schema.json). Right-hand side grasp, palm toward +y.
# Grasp 8° pitched down (about the grip point at the com): adero's forearm (iiwa links 5-7) clears the table (pbd issue 6).
format: pbd.task/1
task: grasp_coke_plastic_small
description: 'Grasping CokePlasticsSmall (§5.2.1, Tables 5.1-5.4): reach with a preshape, grasp, lift; two nodes and one arc.'
scene: grasp_coke_plastic_small
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 5, seed: 12, mistakes: 0.1, scene: grasp_coke_plastic_small_teach}}
  second: {synthesize: {script: second_script, n: 3, seed: 112}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: coke_plastic_small/com, orient: world, offset: [-0.0495, -0.0520, 0.0070, 1.5680, 0.1096, -0.1096], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: coke_plastic_small/com, orient: world, offset: [-0.0723, -0.1530, 0.0606, 1.5680, 0.1096, -0.1096]}]}
  - {kind: grasp, name: grasp, hand: right, object: coke_plastic_small, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: coke_plastic_small, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: coke_plastic_small/com, orient: world, offset: [-0.0495, -0.0520, 0.0070, 1.5680, 0.1096, -0.1096], yaw: [-0.6, 0.6], jitter: 0.002},
     via: [{frame: coke_plastic_small/com, orient: world, offset: [-0.0723, -0.1530, 0.0606, 1.5680, 0.1096, -0.1096]}]}
  - {kind: grasp, name: grasp, hand: right, object: coke_plastic_small, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: coke_plastic_small, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.18, 0, 0, 0], jitter: 0.003}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
