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
    task_space_steer,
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
