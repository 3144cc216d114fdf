# Task bottle_in_crate (schemas/task.schema.json): bottle in crate, thesis §5.3.2. The right hand
# grasps the 0.7 l bottle, lifts it, carries it over the crate, puts it into pocket 2, lets go and
# withdraws (pbd issue 6: the robot must be able to take every subgoal wrist pose).
# The bottle (scene file): the 0.1 m pockets leave the 1.5 l bottle (radius 46 mm) 4 mm each side,
# less than the bottom of a bottle held at the neck swings with a 1.5 deg tilt (8 mm): every
# planned descent ended on a pocket wall in the physics replay (100-235 mm TCP tracking error).
# The 0.7 l bottle (radius 37 mm) leaves 13 mm; the 0.5 l one (17 mm) would stand wholly inside
# the 0.26 m deep crate, its opening 49 mm under the wall top, where no hand can hold its neck from
# above (adero's wrist is 0.105 m wide). The thesis's robot tests use bottles of several sizes.
# Grasp from above: the crate is 0.26 m deep and the bottle 0.29 m tall, so only the neck and cap
# stick out when it stands in a pocket. A side grasp at the centre of mass would put the hand
# inside the crate walls (no human, and no robot, can place it that way). Instead the hand is held
# palm down over the cap (wrist 75 mm above the opening, 66 mm behind and 30 mm to the right of the
# bottle axis before the yaw) and the power grasp closes thumb, index and middle finger around the
# neck; in the pocket, and while the fingers open, the hand stays off the crate
# (tests/teacher/test_clearance.py: with the wrist 40 mm above the opening, right for the 1.5 l
# bottle, the opening fingers of the 2 cm shorter 0.7 l bottle's grasp swung 27-31 mm into the
# crate walls; 55 mm: 14-17 mm, 70 mm: 0-1.7 mm, 75 mm: none).
# Yaw -0.6..0 rad (fingers pointing forward-right, the wrist right behind the bottle), not
# -0.3..0.3: for adero's right arm a palm-down wrist at both the grasp / placed height (1.07 m with
# the 1.5 l bottle, 1.06 m with this one) and the carry height (~1.40 m, now ~1.39 m) is
# collision-free only in a narrow band about 0.45-0.8 m in front of the robot base, and this yaw
# (with the scene layout, see its description) puts the bottle and pocket 2 in that band; -0.3..0.3
# gives a narrower one (measured with the 1.5 l bottle; with this one benchmarks/reachability.py
# finds 35 of the 36 subgoal wrist poses of the 6 demonstrations free, one lifted pose out of
# reach).
# Carry height (pbd issue 6: the learned carry region must leave a wide passage over the walls):
# the bottle bottom is lifted 0.33 m and carried 0.32 m above the pocket floor, 7 cm over the
# 0.26 m walls (was 0.28 / 0.27 m, 2 cm: the learned convex hulls let the bottle dip into the
# walls and the planner's carry and goal sampling mostly collided). The wrist is then ~1.39 m up
# (~1.40 m with the 1.5 l bottle; an older layout's ~1.34 m limit came from the crate 0.85 m and
# pocket 2 up to 0.9 m in front of the robot; checked with benchmarks/reachability.py and a
# palm-down IK map of the right arm).
# The hand pauses when the bottle is lifted (a subgoal): without it lift and carry were one arc
# whose convex hulls spanned the L-shaped way, so the planner could cut the corner through the
# crate wall (in the replay the bottle dragged the crate 0.2-0.3 m); now the lift is a column
# beside the crate and the carry a slab 7 cm over the walls. The bottle is lined up over the
# pocket within 1.5 mm (jitter, was 4 mm), so the descent into the pocket (13 mm clearance each
# side) is a narrow column on the pocket axis.
# The second set varies the way like the first: wider yaw (-0.8..0.2), 0.35 m lift, 0.34 m carry
# with a via point.
format: pbd.task/1
task: bottle_in_crate
description: 'Bottle in crate (§5.3.2): grasp the bottle from above by its neck, carry it over the
  crate and place it in a crate pocket.'
scene: bottle_in_crate
robot: adero
constraint_set: 1
hands: [right]
demonstrations:
  initial: {synthesize: {script: script, n: 6, seed: 32, mistakes: 0.1}}
  second: {synthesize: {script: second_script, n: 3, seed: 132}}
script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/opening, orient: world, offset: [-0.066, -0.03, 0.075, 0, 0, 0], yaw: [-0.6, 0.0], jitter: 0.002},
     via: [{frame: bottle/opening, orient: world, offset: [-0.12, -0.04, 0.10, 0, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: bottle, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: current, offset: [0, 0, 0.33, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: bottle/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.32, 0, 0, 0], jitter: 0.0015}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.12, 0, 0, 0]}}
second_script:
  - {kind: reach, name: pregrasp, hand: right, duration: [0.9, 1.3], posture: open, pause: [0.15, 0.4],
     target: {frame: bottle/opening, orient: world, offset: [-0.066, -0.03, 0.075, 0, 0, 0], yaw: [-0.8, 0.2], jitter: 0.002},
     via: [{frame: bottle/opening, orient: world, offset: [-0.12, -0.04, 0.10, 0, 0, 0]}]}
  - {kind: grasp, name: grasp, hand: right, object: bottle, posture: power_cylindrical, force: [2.0, 4.0], duration: [0.5, 0.8], pause: [0.15, 0.4],}
  - {kind: transport, name: lifted, hand: right, moving: bottle, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: current, offset: [0, 0, 0.35, 0, 0, 0], jitter: 0.003}}
  - {kind: transport, name: above_goal, hand: right, moving: bottle/bottom, duration: [1.2, 1.8], pause: [0.15, 0.4],
     via: [{frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.34, 0, 0, 0]}],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.34, 0, 0, 0], jitter: 0.0015}}
  - {kind: place, name: placed, hand: right, moving: bottle/bottom, duration: [0.6, 1.0], pause: [0.15, 0.4],
     target: {frame: crate/pocket_2, orient: keep, offset: [0, 0, 0.003, 0, 0, 0]}}
  - {kind: release, name: released, hand: right, posture: open, duration: [0.4, 0.7], pause: [0.15, 0.4],}
  - {kind: retreat, name: retreat, hand: right, duration: [0.8, 1.2], target: {frame: current, offset: [-0.1, 0, 0.2, 0, 0, 0]}}
ingest: {rate: 100, contact_threshold: 0.005}
segment: {delta_time: 0.5, window: 0.15, min_still: 0.08}
params: {}
