"""Task-space steering (straight tip lines) and CBiRRT's straight tries along it."""

from __future__ import annotations

import numpy as np
import pytest

from pbd.constraints import ConstraintSet, OrientationConstraint, PositionConstraint
from pbd.planning import (
    CBiRRT,
    CompiledConstraints,
    ConstrainedProblem,
    FrameResolver,
    GoalSampler,
    null_space_walk,
    task_space_steer,
    task_space_track,
)
from pbd.regions import Box


@pytest.fixture(scope="module")
def carry(albert):
    """albert's right TCP 30 cm sideways at one orientation: start, goal, a 1 cm tube."""
    robot, kin = albert
    resolver = FrameResolver(kin)
    tcp = robot.arm_tips["right"]
    arm = np.array(robot.arms["right"], dtype=np.intp)
    T = np.eye(4)
    T[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # approach along world +x
    ends = []
    for y in (-0.15, 0.15):
        T[:3, 3] = [0.8, y, 1.0]
        seed = robot.home if not ends else ends[0]
        res = kin.ik("right", tcp, T, q_seed=seed, rng=0)
        assert res.success
        ends.append(res.q)
    tube = ConstraintSet(
        (
            PositionConstraint(
                id="tcp.tube",
                frames=(tcp, "world", "world"),
                region=Box([0.8, 0.0, 1.0], [0, 0, 0], [-0.01, -0.16, -0.01], [0.01, 0.16, 0.01]),
            ),
            OrientationConstraint(
                id="tcp.orientation",
                frames=(tcp, "world", "world"),
                region=Box([0.0, np.pi / 2, 0.0], [0, 0, 0], [-0.05] * 3, [0.05] * 3),
            ),
        )
    )
    cc = CompiledConstraints(tube, resolver, robot.joint_names)
    return robot, resolver, tcp, arm, ends[0], ends[1], cc


def test_waypoints_move_the_tip_along_the_straight_line(carry):
    robot, resolver, tcp, arm, qa, qb, _ = carry
    steer = task_space_steer(resolver, [tcp], arm, robot.lower, robot.upper, linear_step=0.02)
    W = steer(qa, qb)
    assert W.shape == (15, robot.dof)  # 30 cm in 2 cm steps
    np.testing.assert_array_equal(W[-1], qb)
    # Only the arm moves.
    others = np.setdiff1d(np.arange(robot.dof), arm)
    np.testing.assert_array_equal(W[:, others], np.repeat(qa[None, others], len(W), 0))
    p = resolver.poses([tcp], np.vstack([qa, W]))[:, 0, :3, 3]
    p0, p1 = p[0], p[-1]
    u = (p1 - p0) / np.linalg.norm(p1 - p0)
    off = (p - p0) - np.outer((p - p0) @ u, u)
    assert np.linalg.norm(off, axis=1).max() < 2e-3  # on the line within 2 mm
    assert np.linalg.norm(np.diff(p, axis=0), axis=1).max() < 0.025  # 2 cm steps (+tracking)


def test_cbirrt_follows_the_waypoints_through_a_tube(carry):
    robot, resolver, tcp, arm, qa, qb, cc = carry
    assert cc.satisfied(np.stack([qa, qb]), 1e-4).all()
    steer = task_space_steer(resolver, [tcp], arm, robot.lower, robot.upper)
    problem = ConstrainedProblem.from_constraints(
        cc, robot.lower, robot.upper, qa, qb[None], joints=arm, steer=steer
    )
    res = CBiRRT(problem, smoothing_iterations=0).solve(10.0, rng=0)
    assert res.success and res.iterations == 0  # the straight try along the waypoints
    full = np.repeat(qa[None], len(res.path), 0)
    full[:, arm] = res.path
    assert cc.satisfied(full, 1e-4).all()
    p = resolver.poses([tcp], full)[:, 0, :3, 3]
    assert np.abs(p[:, 0] - 0.8).max() <= 0.01 + 1e-4 and np.abs(p[:, 2] - 1.0).max() <= 0.0101


def _other_branch(kin, tcp, arm, q, rng_seed=0, far=1.0):
    """An IK solution with ``q``'s TCP pose at least ``far`` rad (largest joint) from ``q``."""
    T = FrameResolver(kin).poses([tcp], q[None])[0, 0]
    rng = np.random.default_rng(rng_seed)
    for _ in range(200):
        seed = q.copy()
        seed[arm] = rng.uniform(kin.lower[arm], kin.upper[arm])
        res = kin.ik("right", tcp, T, q_seed=seed, rng=int(rng.integers(2**31)), restarts=0)
        if res.success and np.abs(res.q - q).max() > far:
            return res.q
    raise AssertionError("no other branch found")


def test_track_reaches_the_goal_pose_on_the_start_branch(carry):
    robot, resolver, tcp, arm, qa, qb, _ = carry
    kin = resolver.kin
    qb_far = _other_branch(kin, tcp, arm, qb)
    track = task_space_track(resolver, [tcp], arm, robot.lower, robot.upper, null_gain=0.0)
    W = track(qa, qb_far)
    assert W.shape == (15, robot.dof)
    P = resolver.poses([tcp], np.stack([W[-1], qb_far]))[:, 0]
    assert np.linalg.norm(P[0, :3, 3] - P[1, :3, 3]) < 1e-3
    cos = (np.trace(P[0, :3, :3].T @ P[1, :3, :3]) - 1.0) / 2.0
    assert np.arccos(np.clip(cos, -1.0, 1.0)) < np.deg2rad(0.5)
    # The least joint motion keeps qa's branch: the end is near qb (same branch as qa), not
    # near the goal on the other branch.
    assert np.abs(W[-1] - qb).max() < 0.1
    assert np.abs(W[-1] - qb_far).max() > 0.9


def test_aligned_goals_are_resolved_on_the_start_branch(carry):
    robot, resolver, tcp, arm, qa, qb, cc = carry
    kin = resolver.kin
    p_goal = resolver.poses([tcp], qb[None])[0, 0, :3, 3]
    node = CompiledConstraints(
        ConstraintSet(
            (
                PositionConstraint(
                    id="tcp.goal",
                    frames=(tcp, "world", "world"),
                    region=Box(p_goal, [0, 0, 0], [-0.005] * 3, [0.005] * 3),
                ),
            )
        ),
        resolver,
        robot.joint_names,
    )
    sampler = GoalSampler(node, [cc], kin, "right", tcp, robot.lower, robot.upper)
    qb_far = _other_branch(kin, tcp, arm, qb)
    assert node.satisfied(qb_far[None], 1e-4)[0]
    rng = np.random.default_rng(0)
    out = sampler.aligned(qa, np.stack([qb_far, qb]), rng)
    # One re-solved goal for the far one; qb is on qa's branch already (none for it).
    assert out.shape == (1, robot.dof)
    assert node.satisfied(out, 1e-4).all() and cc.satisfied(out, 1e-4).all()
    assert np.abs(out[0] - qb).max() < 0.1
    # Joints outside the arm keep the start's values.
    others = np.setdiff1d(np.arange(robot.dof), arm)
    np.testing.assert_array_equal(out[0, others], qa[others])
    assert sampler.aligned(qa, qb_far[None], rng, limit=0).shape == (0, robot.dof)


def test_null_space_walk_swings_the_arm_with_the_tip_in_place(carry):
    robot, resolver, tcp, arm, _, qb, _ = carry
    rng = np.random.default_rng(3)

    def moved(x):
        return float(np.abs(x[arm] - qb[arm]).max()) > 0.4

    q = null_space_walk(resolver, [tcp], arm, robot.lower, robot.upper, qb, moved, rng)
    assert q is not None and moved(q)
    P = resolver.poses([tcp], np.stack([q, qb]))[:, 0]
    assert np.linalg.norm(P[0, :3, 3] - P[1, :3, 3]) < 1e-3
    cos = (np.trace(P[0, :3, :3].T @ P[1, :3, :3]) - 1.0) / 2.0
    assert np.arccos(np.clip(cos, -1.0, 1.0)) < np.deg2rad(0.5)
    others = np.setdiff1d(np.arange(robot.dof), arm)
    np.testing.assert_array_equal(q[others], qb[others])
    # Nothing acceptable: None after the walks.
    never = null_space_walk(
        resolver, [tcp], arm, robot.lower, robot.upper, qb, lambda x: False, rng, max_steps=5
    )
    assert never is None


def test_track_goes_to_target_poses(carry):
    # ``track(qa, poses)``: the tip tracked straight to given world poses (no configuration
    # to pull towards), the same end as tracking to a configuration with those tip poses.
    robot, resolver, tcp, arm, qa, qb, _ = carry
    track = task_space_track(resolver, [tcp], arm, robot.lower, robot.upper, null_gain=0.0)
    target = resolver.poses([tcp], qb[None])[0]  # (1, 4, 4)
    W = track(qa, target)
    np.testing.assert_allclose(W, track(qa, qb), atol=1e-9)
    end = resolver.poses([tcp], W[-1:])[0, 0]
    assert np.linalg.norm(end[:3, 3] - target[0, :3, 3]) < 1e-3
    with pytest.raises(ValueError, match="target poses"):
        track(qa, np.repeat(target, 2, axis=0))


@pytest.mark.parametrize("down", [True, False])
def test_detour_goes_level_then_down_or_up_then_level(albert, down):
    # task_space_steer(detour=True) offers the straight line and then a dog-leg: over the goal
    # at the start's height, then straight down (a lower goal: into a pocket whose rim the
    # straight line clips); or straight up first, then over (a higher goal).
    robot, kin = albert
    resolver = FrameResolver(kin)
    tcp = robot.arm_tips["right"]
    arm = np.array(robot.arms["right"], dtype=np.intp)
    T = np.eye(4)
    T[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]
    ends = []
    for p in ([0.8, -0.1, 1.0], [0.8, 0.1, 0.85]) if down else ([0.8, 0.1, 0.85], [0.8, -0.1, 1.0]):
        T[:3, 3] = p
        res = kin.ik("right", tcp, T, q_seed=robot.home if not ends else ends[0], rng=0)
        assert res.success
        ends.append(res.q)
    qa, qb = ends
    ways = task_space_steer(resolver, [tcp], arm, robot.lower, robot.upper, detour=True)(qa, qb)
    ways = list(ways)
    assert len(ways) == 2
    straight, dog = ways
    np.testing.assert_array_equal(straight[-1], qb)
    np.testing.assert_array_equal(dog[-1], qb)
    p = resolver.poses([tcp], np.vstack([qa, dog]))[:, 0, :3, 3]
    pa, pb = p[0], p[-1]
    # The corner: the goal's x, y at the start's height (down) or the start's x, y at the
    # goal's height (up); every point lies on one of the two legs within 3 mm.
    corner = np.array([pb[0], pb[1], pa[2]]) if down else np.array([pa[0], pa[1], pb[2]])

    def off(x, a, b):
        u = (b - a) / np.linalg.norm(b - a)
        t = np.clip((x - a) @ u, 0, np.linalg.norm(b - a))
        return np.linalg.norm(x - (a + np.outer(t, u)), axis=1)

    assert np.minimum(off(p, pa, corner), off(p, corner, pb)).max() < 3e-3
    assert np.linalg.norm(p - corner, axis=1).min() < 3e-3  # it does turn the corner


def test_no_detour_for_a_level_move(carry):
    # The carry is level (no 3 cm up or down): the dog-leg would be the line, so only the
    # straight line is offered.
    robot, resolver, tcp, arm, qa, qb, _ = carry
    ways = task_space_steer(resolver, [tcp], arm, robot.lower, robot.upper, detour=True)(qa, qb)
    ways = list(ways)
    assert len(ways) == 1
    np.testing.assert_array_equal(ways[0][-1], qb)


def test_cbirrt_asks_for_the_next_way_only_when_one_fails(carry):
    # A steer's ways are made lazily: when the first (here the tracked line through the
    # tube) works, the second is never computed.
    robot, resolver, tcp, arm, qa, qb, cc = carry
    line = task_space_steer(resolver, [tcp], arm, robot.lower, robot.upper)
    pulled = []

    def ways(a, b, first_bad):
        pulled.append("first")
        W = line(a, b)
        yield np.repeat(W[:1] + 0.5, len(W), 0) if first_bad else W  # far off the tube
        pulled.append("second")
        yield W

    for first_bad, expect in ((False, ["first"]), (True, ["first", "second"])):
        pulled.clear()
        problem = ConstrainedProblem.from_constraints(
            cc,
            robot.lower,
            robot.upper,
            qa,
            qb[None],
            joints=arm,
            steer=lambda a, b, bad=first_bad: ways(a, b, bad),
        )
        res = CBiRRT(problem, smoothing_iterations=0).solve(10.0, rng=0)
        assert res.success and res.iterations == 0
        assert pulled == expect
