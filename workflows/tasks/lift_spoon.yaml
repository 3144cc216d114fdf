# Task lift_spoon (schemas/task.schema.json). Dexterous, bimanual.
format: pbd.task/1
task: lift_spoon
description: 'Lifting a spoon (§5.5.2): push the spoon tip down with the right index so the handle rises, pinch the handle with the left hand and lift it.'
scene: lift_spoon
robot: adero
constraint_set: 2
hands: [left, right]
demonstrations:
  initial: {synthesize: {script: script, n: 7, seed: 41, mistakes: 0.1}}
script:
  - {kind: reach, name: above_tip, hand: right, duration: [0.9, 1.3], posture: pointing, pause: [0.15, 0.4],
     target: {frame: spoon/tip, orient: world, offset: [0, 0, 0.03, 0, 0.6, 0], tip: index, jitter: 0.001}}
  - {kind: press, name: pressed, hand: right, object: spoon, fingers: [index], force: [1.0, 2.5], duration: [0.6, 0.9], pause: [0.2, 0.4],
     tilt: true, frame: spoon/bowl, axis: [0, 1, 0], angle: [-0.35, -0.25],
     target: {frame: spoon/tip, orient: world, offset: [0, 0, 0.0005, 0, 0.6, 0], tip: index}}
  # 6 mm lower than the pinch's nominal height: with the handle's rise (press angle) and the
  # spoon's yaw varying, the closing thumb otherwise passed over the handle in some demos and the
  # grasp touched nothing.
  - {kind: reach, name: handle_pregrasp, hand: left, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: spoon/handle_end, orient: world, offset: [-0.0273, 0.0192, 0.1197, 0, 0.6, 0], jitter: 0.0005}}
  - {kind: grasp, name: handle_grasp, hand: left, object: spoon, fingers: [thumb, index], posture: precision_pinch, force: [0.5, 1.5], duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: retreat, name: right_retreat, hand: right, duration: [0.6, 0.9], target: {frame: current, offset: [-0.05, 0, 0.06, 0, 0, 0]}}
  # The last phase has no pause: the teacher's final rest follows it and marks its subgoal (the
  # sink, §4.1.3); a pause there would only lengthen that rest.
  - {kind: transport, name: lifted, hand: left, moving: spoon, duration: [0.7, 1.0], target: {frame: current, offset: [0, 0, 0.1, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
