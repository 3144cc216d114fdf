# Task grasp_mildessa (schemas/task.schema.json). Right-hand side grasp, palm toward +y.
# Grasp 1.5 cm above the com, 15° pitched down, 20° rolled over the top: adero's forearm (iiwa links 5-7) and 1.5x palm clear the table (pbd issue 6). Wrist 2 cm forward (toward +x) so the fingers wrap around the object's far side for a power grasp.
format: pbd.task/1
task: grasp_mildessa
description: 'Grasping Mildessa (§5.2.1, Tables 5.1-5.4): reach with a preshape, grasp, lift; two nodes and one arc.'
scene: grasp_mildessa
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 5, seed: 14, mistakes: 0.1, scene: grasp_mildessa_teach}}
  second: {synthesize: {script: second_script, n: 3, seed: 114}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: mildessa/com, orient: world, offset: [-0.0221, -0.0662, 0.0512, 1.2144, 0.2283, -0.1599], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: mildessa/com, orient: world, offset: [-0.0299, -0.1441, 0.1377, 1.2144, 0.2283, -0.1599]}]}
  - {kind: grasp, name: grasp, hand: right, object: mildessa, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: mildessa, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: mildessa/com, orient: world, offset: [-0.0221, -0.0662, 0.0512, 1.2144, 0.2283, -0.1599], yaw: [-0.6, 0.6], jitter: 0.002},
     via: [{frame: mildessa/com, orient: world, offset: [-0.0299, -0.1441, 0.1377, 1.2144, 0.2283, -0.1599]}]}
  - {kind: grasp, name: grasp, hand: right, object: mildessa, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: mildessa, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.18, 0, 0, 0], jitter: 0.003}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
