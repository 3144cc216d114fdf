# Task pour_in (schemas/task.schema.json): bimanual pour-in, thesis §4.2.1 (Fig. 4.7), §5.2.2.
# The left hand holds the cup on the table, the right hand grasps the bottle, carries it above
# the cup, pours (tilt 90-120°), turns it upright, puts it back where it stood and lets go.
# The bottle is carried high enough that its bottom clears the cup rim and the left fingers
# around the cup when it tilts (the teacher's hand must not pass through the scene).
format: pbd.task/1
task: pour_in
description: Bimanual pour-in (§4.2.1, Fig. 4.7; §5.2.2); second set (§4.4, Fig. 4.17) pours from the other side of the cup with a higher approach.
scene: pour_in
robot: adero
constraint_set: 1
hands: [left, right]
demonstrations:
  initial: {synthesize: {script: script, n: 10, seed: 1, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 5, seed: 2, mistakes: 0.0}}
script:
  - {kind: reach, name: left_pregrasp, hand: left, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: cup/com, orient: world, offset: [-0.059, -0.036, 0.0, -1.2092, -1.2092, 1.2092], jitter: 0.002},
     via: [{frame: cup/com, orient: world, offset: [-0.14, -0.036, 0.06, -1.2092, -1.2092, 1.2092]}]}
  - {kind: grasp, name: left_grasp, hand: left, object: cup, posture: power_cylindrical, force: [1.5, 3.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: reach, name: right_pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.05, -0.052, 0.0, 1.5708, 0, 0], yaw: [-0.3, 0.3], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.08, -0.15, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: right_grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: above_cup, hand: right, moving: bottle/opening, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: cup/opening, orient: keep, offset: [0.0, -0.07, 0.1, 0, 0, 0], jitter: 0.005}}
  - {kind: pour, name: poured, hand: right, moving: bottle/opening, toward: cup/opening, angle: [1.57, 2.1],
     duration: [0.8, 1.2], pause: [0.3, 0.5]}
  - {kind: upright, name: upright, hand: right, moving: bottle/opening, duration: [0.7, 1.0], pause: [0.15, 0.4]}
  - {kind: transport, name: back_above_start, hand: right, moving: bottle/bottom, duration: [1.0, 1.5],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.06, 0, 0, 0], jitter: 0.003}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.5, 0.8], pause: [0.15, 0.4],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: right_released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: right_retreat, hand: right, duration: [0.8, 1.2],
     target: {frame: current, offset: [-0.12, -0.05, 0.1, 0, 0, 0]}}
  - {kind: release, name: left_released, hand: left, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: left_retreat, hand: left, duration: [0.8, 1.2],
     target: {frame: current, offset: [-0.12, 0.05, 0.1, 0, 0, 0]}}
second_script:
  - {kind: reach, name: left_pregrasp, hand: left, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: cup/com, orient: world, offset: [-0.059, -0.036, 0.0, -1.2092, -1.2092, 1.2092], jitter: 0.002},
     via: [{frame: cup/com, orient: world, offset: [-0.14, -0.036, 0.06, -1.2092, -1.2092, 1.2092]}]}
  - {kind: grasp, name: left_grasp, hand: left, object: cup, posture: power_cylindrical, force: [1.5, 3.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: reach, name: right_pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.05, -0.052, 0.0, 1.5708, 0, 0], yaw: [-0.5, 0.5], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.08, -0.15, 0.05, 1.5708, 0, 0]}]}
  - {kind: grasp, name: right_grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: above_cup, hand: right, moving: bottle/opening, duration: [1.4, 2.0], pause: [0.15, 0.4],
     target: {frame: cup/opening, orient: keep, offset: [0.07, 0.0, 0.21, 0, 0, 0], jitter: 0.008},
     via: [{frame: cup/opening, orient: keep, offset: [0.02, 0.0, 0.3, 0, 0, 0]}]}
  - {kind: pour, name: poured, hand: right, moving: bottle/opening, toward: cup/opening, angle: [1.57, 2.1],
     duration: [0.8, 1.2], pause: [0.3, 0.5]}
  - {kind: upright, name: upright, hand: right, moving: bottle/opening, duration: [0.7, 1.0], pause: [0.15, 0.4]}
  - {kind: transport, name: back_above_start, hand: right, moving: bottle/bottom, duration: [1.0, 1.5],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.06, 0, 0, 0], jitter: 0.003}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.5, 0.8], pause: [0.15, 0.4],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: right_released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: right_retreat, hand: right, duration: [0.8, 1.2],
     target: {frame: current, offset: [-0.12, -0.05, 0.1, 0, 0, 0]}}
  - {kind: release, name: left_released, hand: left, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: left_retreat, hand: left, duration: [0.8, 1.2],
     target: {frame: current, offset: [-0.12, 0.05, 0.1, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
