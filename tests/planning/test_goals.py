"""Goal sampling from constraint sampling sets (§3.4.2)."""

from __future__ import annotations

import numpy as np

from pbd.constraints import ConstraintSet, DirectionConstraint, PositionConstraint
from pbd.planning import CompiledConstraints, FrameResolver, GoalSampler, sampling_pairs
from pbd.planning._examples import _arm_free
from pbd.regions import Box, Cylinder, Sphere
from pbd.spatial import transform_from_pose
from pbd.world import CollisionWorld


def _grasp_node(albert, extra=()):
    robot, kin = albert
    bottle = transform_from_pose([0.85, -0.1, 0.8, 0, 0, 0])
    resolver = FrameResolver(kin, {"bottle": bottle})
    node = ConstraintSet(
        (
            # TCP on a ring around the bottle, 3-5 cm thick band in height (grasp approach).
            PositionConstraint(
                id="tcp.pos",
                frames=("right/tcp", "bottle", "bottle"),
                region=Cylinder([0, 0, 0], [0, 0, 0], [0.05, 0.08], [2.4, 3.9], [0.08, 0.1]),
            ),
            # Approach axis within 0.3 rad of the bottle frame's +x.
            DirectionConstraint(
                id="tcp.dir",
                frames=("right/tcp", "bottle", "bottle"),
                region=Sphere([0, 0, 0], [0, np.pi / 2, 0], [0.99, 1.01], polar=[0.0, 0.3]),
            ),
            *extra,
        )
    )
    return robot, kin, resolver, CompiledConstraints(node, resolver, robot.joint_names)


def test_sampling_pairs_per_body(albert):
    _, _, _, cc = _grasp_node(albert)
    pairs = sampling_pairs(cc.constraints)
    assert list(pairs) == ["right/tcp"]
    assert pairs["right/tcp"][0].position.id == "tcp.pos"


def test_goals_satisfy_node_and_arc_constraints(albert):
    robot, kin, resolver, node = _grasp_node(albert)
    arc = CompiledConstraints(
        ConstraintSet(
            (
                PositionConstraint(
                    id="arc.above_table",
                    frames=("right/tcp", "world", "world"),
                    region=Box([0, 0, 0.5], [0, 0, 0], [-2, -2, 0], [2, 2, 1.5]),
                ),
            )
        ),
        resolver,
        robot.joint_names,
    )
    world = CollisionWorld()
    world.add_robot({n: s for n, s in robot.link_shapes.items() if s}, robot.adjacent_pairs)
    sampler = GoalSampler(
        node,
        [arc],
        kin,
        "right",
        "right/tcp",
        robot.lower,
        robot.upper,
        collision_free=lambda q: _arm_free(robot, resolver, world, q),
    )
    gs = sampler.sample(robot.home, rng=0, max_goals=5, time_limit=10.0)
    assert gs.goals.shape[0] == 5 and gs.reason == "max_goals"
    assert node.satisfied(gs.goals, 1e-4).all()
    assert arc.satisfied(gs.goals, 1e-4).all()
    # Joints outside the arm chain keep their seed values.
    hand = np.array(robot.hands["right"])
    np.testing.assert_array_equal(
        gs.goals[:, hand], np.broadcast_to(robot.home[hand], (5, hand.size))
    )
    for cid in ("tcp.pos", "tcp.dir", "arc.above_table"):
        st = gs.statistics[cid]
        assert st.success + st.failure == gs.attempts and st.success >= 5


def test_inconsistent_constraints_give_empty_set_and_statistics(albert):
    # A second TCP position constraint far from the first: no configuration can obey both.
    far = PositionConstraint(
        id="tcp.far",
        frames=("right/tcp", "world", "world"),
        region=Box([0.0, 0.9, 1.6], [0, 0, 0], [-0.02] * 3, [0.02] * 3),
    )
    robot, kin, _, node = _grasp_node(albert, extra=(far,))
    sampler = GoalSampler(node, [], kin, "right", "right/tcp", robot.lower, robot.upper)
    gs = sampler.sample(robot.home, rng=1, max_goals=3, time_limit=1.0, max_attempts=6)
    assert gs.empty and gs.reason == "empty_goal_set"
    assert gs.attempts == 6
    # Every attempt violates at least one of the two incompatible constraints.
    total_fail = gs.statistics["tcp.pos"].failure + gs.statistics["tcp.far"].failure
    assert total_fail >= gs.attempts


def _two_arm_node(left_box):
    """adero: the right TCP on a ring around a bottle; the left TCP in ``left_box`` (world)."""
    from pbd.world import load_robot

    robot = load_robot("adero")
    kin = robot.kinematics()
    bottle = transform_from_pose([0.75, -0.25, 0.8, 0, 0, 0])
    resolver = FrameResolver(kin, {"bottle": bottle})
    node = ConstraintSet(
        (
            PositionConstraint(
                id="right.pos",
                frames=("right/tcp", "bottle", "bottle"),
                region=Cylinder([0, 0, 0], [0, 0, 0], [0.05, 0.08], [2.4, 3.9], [0.08, 0.1]),
            ),
            PositionConstraint(
                id="left.pos", frames=("left/tcp", "world", "world"), region=left_box
            ),
        )
    )
    cc = CompiledConstraints(node, resolver, robot.joint_names)
    sampler = GoalSampler(
        cc, [], kin, ("left", "right"), ("left/tcp", "right/tcp"), robot.lower, robot.upper
    )
    return robot, resolver, cc, sampler


def test_an_arm_whose_constraints_hold_keeps_its_configuration():
    from pbd.world import load_robot

    robot = load_robot("adero")
    p_left = FrameResolver(robot.kinematics(), {}).poses(["left/tcp"], robot.home[None])[0, 0]
    # A 2 cm box around the left TCP at home: obeyed at the seed, so the left arm is held.
    box = Box(p_left[:3, 3], [0, 0, 0], [-0.02] * 3, [0.02] * 3)
    robot, _, cc, sampler = _two_arm_node(box)
    gs = sampler.sample(robot.home, rng=3, max_goals=3, time_limit=20.0)
    assert sampler._held == frozenset({0})
    assert gs.goals.shape[0] == 3
    assert cc.satisfied(gs.goals, 1e-4).all()
    left = np.array(robot.arms["left"])
    right = np.array(robot.arms["right"])
    # Projection moves the other arm only: the held one stays where it was.
    assert np.array_equal(gs.goals[:, left], np.repeat(robot.home[left][None], 3, axis=0))
    assert np.abs(gs.goals[:, right] - robot.home[right]).max() > 0.1


def _relative(robot, first, second, offset):
    """A 2 cm box for ``first`` relative to ``second`` (world axes), ``offset`` m from home."""
    P = FrameResolver(robot.kinematics(), {}).poses([first, second], robot.home[None])[0]
    d = P[0, :3, 3] - P[1, :3, 3] + np.asarray(offset)
    return PositionConstraint(
        id=f"{first}.{second}",
        frames=(first, second, "world"),
        region=Box(d, [0, 0, 0], [-0.02] * 3, [0.02] * 3),
    )


def test_a_violated_constraint_between_the_hands_is_left_to_the_arm_that_moves_anyway():
    from pbd.world import load_robot

    robot = load_robot("adero")
    p_left = FrameResolver(robot.kinematics(), {}).poses(["left/tcp"], robot.home[None])[0, 0]
    box = Box(p_left[:3, 3], [0, 0, 0], [-0.02] * 3, [0.02] * 3)
    _, resolver, cc, _ = _two_arm_node(box)
    # The right TCP's ring is violated at home (the right arm moves); the left TCP relative to
    # the right one is violated too (pour-in: the cup in the left hand relative to the bottle
    # in the right): moving the right arm can fix it, so the left arm is still held.
    rel = _relative(robot, "left/tcp", "right/tcp", [0.0, 0.0, 0.1])
    node = CompiledConstraints(ConstraintSet((*cc.constraints, rel)), resolver, robot.joint_names)
    sampler = GoalSampler(
        node,
        [],
        robot.kinematics(),
        ("left", "right"),
        ("left/tcp", "right/tcp"),
        robot.lower,
        robot.upper,
    )
    assert node.violations(robot.home[None], 1e-4)[0].tolist() == [True, False, True]
    assert sampler._held_chains(robot.home) == frozenset({0})
    # Alone, the constraint between the hands moves its first frame's arm (the right is held).
    only = CompiledConstraints(ConstraintSet((rel,)), resolver, robot.joint_names)
    sampler = GoalSampler(
        only,
        [],
        robot.kinematics(),
        ("left", "right"),
        ("left/tcp", "right/tcp"),
        robot.lower,
        robot.upper,
    )
    assert sampler._held_chains(robot.home) == frozenset({1})


def test_no_arm_is_held_when_its_constraint_is_violated():
    from pbd.world import load_robot

    robot = load_robot("adero")
    p_left = FrameResolver(robot.kinematics(), {}).poses(["left/tcp"], robot.home[None])[0, 0]
    # 20 cm away from the left TCP at home: the left arm must move too.
    box = Box(p_left[:3, 3] + [0.0, 0.0, 0.2], [0, 0, 0], [-0.03] * 3, [0.03] * 3)
    robot, _, cc, sampler = _two_arm_node(box)
    gs = sampler.sample(robot.home, rng=3, max_goals=2, time_limit=20.0)
    assert sampler._held == frozenset()
    assert gs.goals.shape[0] >= 1
    assert cc.satisfied(gs.goals, 1e-4).all()


def _world_box(center, half):
    return PositionConstraint(
        id="tcp.world",
        frames=("right/tcp", "world", "world"),
        region=Box(list(center), [0, 0, 0], [-half] * 3, [half] * 3),
    )


def test_pose_feasibility_tells_where_an_object_leaves_room_for_the_hand(albert):
    # The TCP must be on a ring around the bottle and in a world box: a lookahead score of 0
    # when the bottle stands where the two intersect, >= 1 when it stands far from the box.
    def bottle_frame(f):
        return f == "bottle" or f.startswith("bottle/")

    near = _world_box([0.85, -0.1, 0.8], 0.15)
    robot, kin, _, node = _grasp_node(albert, extra=(near,))
    sampler = GoalSampler(node, [], kin, "right", "right/tcp", robot.lower, robot.upper)
    rng = np.random.default_rng(0)
    assert sampler.pose_feasibility(robot.home, rng, bottle_frame) == 0
    far = _world_box([0.85, 0.9, 0.8], 0.1)
    robot, kin, _, node = _grasp_node(albert, extra=(far,))
    sampler = GoalSampler(node, [], kin, "right", "right/tcp", robot.lower, robot.upper)
    assert sampler.pose_feasibility(robot.home, rng, bottle_frame) >= 1
    # Bodies without a constraint on the referenced frames are not scored.
    assert sampler.pose_feasibility(robot.home, rng, lambda f: f == "cup") == 0


def test_sampling_stops_with_enough_goals_after_half_the_budget(albert):
    robot, kin, _, node = _grasp_node(albert)
    sampler = GoalSampler(node, [], kin, "right", "right/tcp", robot.lower, robot.upper)
    gs = sampler.sample(robot.home, rng=0, max_goals=10_000, time_limit=4.0, min_goals=2)
    # Not at max_goals, not at the time limit: at half of it with at least two goals.
    assert gs.reason == "ok" and 2 <= gs.goals.shape[0] < 10_000
    assert node.satisfied(gs.goals, 1e-4).all()


def test_an_arm_a_little_outside_its_region_is_nudged_by_projection():
    from pbd.world import load_robot

    robot = load_robot("adero")
    p_left = FrameResolver(robot.kinematics(), {}).poses(["left/tcp"], robot.home[None])[0, 0]
    # 5 mm outside a 2 cm box: the left arm must move, but only a little (pour-in n5: the cup
    # in the left hand 0.3° outside its learned orientation region).
    box = Box(p_left[:3, 3] + [0.025, 0.0, 0.0], [0, 0, 0], [-0.02] * 3, [0.02] * 3)
    robot, _, cc, sampler = _two_arm_node(box)
    assert sampler._chain_roles(robot.home) == (frozenset(), frozenset({0}))
    gs = sampler.sample(robot.home, rng=3, max_goals=4, time_limit=20.0)
    assert gs.goals.shape[0] == 4
    assert cc.satisfied(gs.goals, 1e-4).all()
    left = np.array(robot.arms["left"])
    # Attempts that leave the left arm to projection end next to the start.
    moved = np.abs(gs.goals[:, left] - robot.home[left]).max(axis=1)
    assert moved.min() < 0.05
    # Farther out than ``nudge``: sampled like any moving arm.
    far = Box(p_left[:3, 3] + [0.05, 0.0, 0.0], [0, 0, 0], [-0.02] * 3, [0.02] * 3)
    assert _two_arm_node(far)[3]._chain_roles(robot.home) == (frozenset(), frozenset())


def test_the_first_attempt_projects_the_seed(albert):
    robot, kin, resolver, _ = _grasp_node(albert)
    p = resolver.poses(["right/tcp"], robot.home[None])[0, 0, :3, 3]
    # 1 cm outside a box at the TCP: the seed's projection is a goal next to it.
    node = CompiledConstraints(
        ConstraintSet((_world_box(p + [0.03, 0.0, 0.0], 0.02),)), resolver, robot.joint_names
    )
    for project_seed in (True, False):
        sampler = GoalSampler(
            node,
            [],
            kin,
            "right",
            "right/tcp",
            robot.lower,
            robot.upper,
            project_seed=project_seed,
        )
        gs = sampler.sample(robot.home, rng=0, max_goals=1, time_limit=10.0)
        assert gs.goals.shape[0] == 1 and node.satisfied(gs.goals, 1e-4).all()
        step = np.abs(gs.goals[0] - robot.home).max()
        if project_seed:
            assert step < 0.05
        else:
            assert step > 0.05  # a region sample: anywhere in the 4 cm box
