# Task grasp_orange_marmelade (schemas/task.schema.json). Right-hand side grasp, palm toward +y.
# Grasp 1.5 cm above the com, 15° pitched down, 20° rolled over the top: adero's forearm (iiwa links 5-7) and 1.5x palm clear the table (pbd issue 6).
format: pbd.task/1
task: grasp_orange_marmelade
description: 'Grasping OrangeMarmelade (§5.2.1, Tables 5.1-5.4): reach with a preshape, grasp, lift; two nodes and one arc.'
scene: grasp_orange_marmelade
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 5, seed: 15, mistakes: 0.1, scene: grasp_orange_marmelade_teach}}
  second: {synthesize: {script: second_script, n: 3, seed: 115}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: orange_marmelade/com, orient: world, offset: [-0.0434, -0.0517, 0.0461, 1.2144, 0.2283, -0.1599], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: orange_marmelade/com, orient: world, offset: [-0.0513, -0.1295, 0.1326, 1.2144, 0.2283, -0.1599]}]}
  - {kind: grasp, name: grasp, hand: right, object: orange_marmelade, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: orange_marmelade, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0], jitter: 0.003}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: orange_marmelade/com, orient: world, offset: [-0.0434, -0.0517, 0.0461, 1.2144, 0.2283, -0.1599], yaw: [-0.6, 0.6], jitter: 0.002},
     via: [{frame: orange_marmelade/com, orient: world, offset: [-0.0513, -0.1295, 0.1326, 1.2144, 0.2283, -0.1599]}]}
  - {kind: grasp, name: grasp, hand: right, object: orange_marmelade, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: orange_marmelade, duration: [0.6, 1.0], target: {frame: current, offset: [0, 0, 0.18, 0, 0, 0], jitter: 0.003}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
