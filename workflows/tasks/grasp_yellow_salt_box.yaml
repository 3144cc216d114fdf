# Task grasp_yellow_salt_box (schemas/task.schema.json). Right-hand side grasp, palm toward +y.
# Grasp 3 cm above the com, 15° pitched down, 20° rolled over the top: adero's forearm (iiwa links 5-7) and 1.5x palm clear the table (pbd issue 6). Wrist 2.5 cm forward so the fingers wrap the box's far edge for a power grasp.
format: pbd.task/1
task: grasp_yellow_salt_box
description: 'Grasping YellowSaltBox (§5.2.1, Tables 5.1-5.4): reach with a preshape, grasp, lift; two nodes and one arc.'
scene: grasp_yellow_salt_box
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 5, seed: 19, mistakes: 0.1, scene: grasp_yellow_salt_box_teach}}
  second: {synthesize: {script: second_script, n: 3, seed: 119}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: yellow_salt_box/com, orient: frame, offset: [-0.0192, -0.0437, 0.0583, 1.2144, 0.2283, -0.1599], yaw: [-0.15, 0.15], jitter: 0.002},
     via: [{frame: yellow_salt_box/com, orient: frame, offset: [-0.0271, -0.1215, 0.1448, 1.2144, 0.2283, -0.1599]}]}
  - {kind: grasp, name: grasp, hand: right, object: yellow_salt_box, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: yellow_salt_box, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: yellow_salt_box/com, orient: frame, offset: [-0.0192, -0.0437, 0.0583, 1.2144, 0.2283, -0.1599], yaw: [-0.25, 0.25], jitter: 0.002},
     via: [{frame: yellow_salt_box/com, orient: frame, offset: [-0.0271, -0.1215, 0.1448, 1.2144, 0.2283, -0.1599]}]}
  - {kind: grasp, name: grasp, hand: right, object: yellow_salt_box, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: yellow_salt_box, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.18, 0, 0, 0], jitter: 0.003}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
