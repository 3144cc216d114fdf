# Task pour_in (schemas/task.schema.json): bimanual pour-in, thesis §4.2.1 (Fig. 4.7), §5.2.2.
# The left hand holds the cup on the table, the right hand grasps the bottle, carries it above
# the cup, pours (tilt 90-120°), turns it upright, puts it back where it stood and lets go.
# The poses are chosen so that adero (scene pour_in) can take every subgoal wrist pose with its
# <side>/human_wrist frame without collisions (pbd issue 6, benchmarks/reachability.py); its
# 1.5x hands are open and flat in that check and its wrists (iiwa links 5-7, 8 cm radius) must
# stay above the table:
# - Left (cup, handle turned away to world -y by the scene): fingers forward and 23° to the left
#   (forearm from the robot's left shoulder, not across the torso), hand 20° rolled toward the
#   top of the cup and 11° pitched down, grasp 2 cm above the centre of mass. A thumb-up side
#   grasp puts the robot palm (10.5 cm wide) into the table; more roll puts the robot's thumb
#   over the cup opening, in the way of the bottle.
# - Right (bottle): fingers forward and 20-50° to the left (the direction from the right
#   shoulder to the bottle), 13° pitched down, 4.6 cm above the centre of mass, so that the
#   forearm clears the table. The bottle comes over the cup from its right (opening 3 cm from
#   the cup axis, in the direction 56° right of forward, 21 cm above the rim: the bottle bottom
#   clears the rim and the left fingers), so that the pour toward the cup is a pronation about
#   the forearm: the hand ends on top of the bottle with the forearm still pointing forward, not
#   across the robot's torso. Turning the wrist the other way (supination, bottle on the cup's
#   left) would put the right hand where the left one holds the cup.
# Second set (§4.4): the bottle comes from the cup's far side (35° right of forward), the
# grasp is turned 6° further left and the approach passes 36 cm above the cup opening.
# With the cup on the far grid position and the bottle on the near one the right wrist would be
# 1.05 m from the right shoulder over the cup (adero reaches about 1.0 m): the scene's cup column
# ends 10 cm nearer than the bottle's.
# Retreats: both hands lift 10 cm off their released object (left 4 cm forward, right 4 cm to the
# right). Pulling them back toward the torso, as before, folded adero's elbows into iiwa links
# 3/5 and 2/4 in 3 of 10 left and 2 of 10 right retreats (benchmarks/reachability.py).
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
     target: {frame: cup/com, orient: world, offset: [-0.0610, 0.0310, 0.0486, -1.2311, -0.1235, 0.5227], yaw: [-0.1, 0.1], jitter: 0.002},
     via: [{frame: cup/com, orient: world, offset: [-0.1357, 0.0537, 0.1086, -1.2311, -0.1235, 0.5227]}]}
  - {kind: grasp, name: left_grasp, hand: left, object: cup, posture: power_cylindrical, force: [1.5, 3.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: reach, name: right_pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.0488, -0.052, 0.0459, 1.5639, 0.1727, -0.1727], yaw: [0.35, 0.85], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.026, -0.139, 0.11, 1.4477, 0.6292, 0.2981]}]}
  - {kind: grasp, name: right_grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: above_cup, hand: right, moving: bottle/opening, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: cup/opening, orient: keep, offset: [0.025, 0.017, 0.21, 0, 0, 0], jitter: 0.005},
     via: [{frame: cup/opening, orient: keep, offset: [0.082, 0.057, 0.26, 0, 0, 0]}]}
  - {kind: pour, name: poured, hand: right, moving: bottle/opening, toward: cup/opening, angle: [1.57, 2.1],
     duration: [0.8, 1.2], pause: [0.3, 0.5]}
  - {kind: upright, name: upright, hand: right, moving: bottle/opening, duration: [0.7, 1.0], pause: [0.15, 0.4]}
  - {kind: transport, name: back_above_start, hand: right, moving: bottle/bottom, duration: [1.0, 1.5],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.06, 0, 0, 0], jitter: 0.003}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.5, 0.8], pause: [0.15, 0.4],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: right_released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: right_retreat, hand: right, duration: [0.8, 1.2],
     target: {frame: current, offset: [0.0, -0.04, 0.10, 0, 0, 0]}}
  - {kind: release, name: left_released, hand: left, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: left_retreat, hand: left, duration: [0.8, 1.2],
     target: {frame: current, offset: [0.04, 0.0, 0.10, 0, 0, 0]}}
second_script:
  - {kind: reach, name: left_pregrasp, hand: left, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: cup/com, orient: world, offset: [-0.0610, 0.0310, 0.0486, -1.2311, -0.1235, 0.5227], yaw: [-0.1, 0.1], jitter: 0.002},
     via: [{frame: cup/com, orient: world, offset: [-0.1357, 0.0537, 0.1086, -1.2311, -0.1235, 0.5227]}]}
  - {kind: grasp, name: left_grasp, hand: left, object: cup, posture: power_cylindrical, force: [1.5, 3.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: reach, name: right_pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/com, orient: world, offset: [-0.0488, -0.052, 0.0459, 1.5639, 0.1727, -0.1727], yaw: [0.45, 0.95], jitter: 0.002},
     via: [{frame: bottle/com, orient: world, offset: [-0.026, -0.139, 0.11, 1.4477, 0.6292, 0.2981]}]}
  - {kind: grasp, name: right_grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0],
     duration: [0.5, 0.8], pause: [0.15, 0.4]}
  - {kind: transport, name: above_cup, hand: right, moving: bottle/opening, duration: [1.4, 2.0], pause: [0.15, 0.4],
     target: {frame: cup/opening, orient: keep, offset: [0.0172,0.0246,0.23,0,0,0], jitter: 0.008},
     via: [{frame: cup/opening, orient: keep, offset: [0.0574,0.0819,0.36,0,0,0]}]}
  - {kind: pour, name: poured, hand: right, moving: bottle/opening, toward: cup/opening, angle: [1.57, 2.1],
     duration: [0.8, 1.2], pause: [0.3, 0.5]}
  - {kind: upright, name: upright, hand: right, moving: bottle/opening, duration: [0.7, 1.0], pause: [0.15, 0.4]}
  - {kind: transport, name: back_above_start, hand: right, moving: bottle/bottom, duration: [1.0, 1.5],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.06, 0, 0, 0], jitter: 0.003}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.5, 0.8], pause: [0.15, 0.4],
     target: {frame: bottle/bottom@start, orient: keep, offset: [0, 0, 0.002, 0, 0, 0]}}
  - {kind: release, name: right_released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: right_retreat, hand: right, duration: [0.8, 1.2],
     target: {frame: current, offset: [0.0, -0.04, 0.10, 0, 0, 0]}}
  - {kind: release, name: left_released, hand: left, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4]}
  - {kind: retreat, name: left_retreat, hand: left, duration: [0.8, 1.2],
     target: {frame: current, offset: [0.04, 0.0, 0.10, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
