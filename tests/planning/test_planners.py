"""CBiRRT (Algorithm 9) and the OMPL backend on the same constrained problems."""

from __future__ import annotations

import numpy as np
import pytest

from pbd.planning import (
    CBiRRT,
    ConstrainedProblem,
    Tree,
    arm_height_problem,
    densify,
    solve_ompl,
    sphere_function,
    sphere_problem,
    torus_function,
    torus_problem,
)


def _check_surface_path(problem, result, f):
    assert result.success, result.reason
    P = result.path
    np.testing.assert_allclose(P[0], problem.start, atol=2e-3)
    assert np.min(np.linalg.norm(problem.goals - P[-1], axis=1)) < 2e-3
    # Every stored point and every midpoint between neighbours (the interpolated path).
    mids = 0.5 * (P[1:] + P[:-1])
    for x in np.concatenate([P, mids]):
        assert abs(f(x)[0]) <= problem.tolerance
    # Collisions are checked at the path resolution (the stored samples).
    assert all(problem.collision_free(x) for x in P)
    assert np.linalg.norm(np.diff(P, axis=0), axis=1).max() <= problem.resolution + 1e-12


@pytest.mark.parametrize(
    "make,f", [(sphere_problem, sphere_function), (torus_problem, torus_function)]
)
def test_cbirrt_on_surfaces(make, f):
    problem = make()
    result = CBiRRT(problem, epsilon=0.05).solve(time_limit=30.0, rng=0)
    _check_surface_path(problem, result, f)
    assert result.backend == "cbirrt" and result.tree_sizes[0] >= 1


@pytest.mark.parametrize(
    "make,f", [(sphere_problem, sphere_function), (torus_problem, torus_function)]
)
def test_ompl_on_surfaces(make, f):
    problem = make()
    result = solve_ompl(problem, time_limit=30.0, seed=0)
    _check_surface_path(problem, result, f)
    assert result.backend == "ompl"


def _arm_path_checks(arm, result):
    assert result.success, result.reason
    p = arm.problem
    Q = np.stack([p.full(x) for x in result.path])
    # Constraints hold at every sample and at every midpoint; samples are ≤ 1 cm / 1° apart.
    mids = 0.5 * (Q[1:] + Q[:-1])
    assert arm.constraints.satisfied(np.concatenate([Q, mids]), p.tolerance).all()
    frames = ["right/tcp", *[n for n in arm.robot.link_shapes if n.startswith("right_iiwa")]]
    P = arm.resolver.poses(frames, Q)
    dp = np.linalg.norm(np.diff(P[:, :, :3, 3], axis=0), axis=2)
    R = np.swapaxes(P[:-1, :, :3, :3], -1, -2) @ P[1:, :, :3, :3]
    ang = np.arccos(np.clip((np.trace(R, axis1=-2, axis2=-1) - 1) / 2, -1, 1))
    assert dp.max() <= 0.01 + 1e-9
    assert ang.max() <= np.deg2rad(1.0) + 1e-9
    assert all(arm.collision_free(q) for q in Q)
    tcp_z = P[:, 0, 2, 3]
    assert np.all(np.abs(tcp_z - arm.height) <= 0.005 + p.tolerance)


def test_cbirrt_arm_keeps_tcp_height_and_orientation():
    arm = arm_height_problem()
    result = CBiRRT(arm.problem, epsilon=0.1).solve(time_limit=30.0, rng=0)
    _arm_path_checks(arm, result)


def test_ompl_arm_keeps_tcp_height_and_orientation():
    arm = arm_height_problem()
    result = solve_ompl(arm.problem, time_limit=30.0, seed=0, planner_range=0.3)
    _arm_path_checks(arm, result)


def test_failures_are_results():
    problem = sphere_problem()
    blocked = ConstrainedProblem(
        lower=problem.lower,
        upper=problem.upper,
        start=problem.start,
        goals=problem.goals,
        function=sphere_function,
        tolerance=problem.tolerance,
        # An equator wall without a gap: no path exists.
        collision_free=lambda x: not (-0.1 < x[2] < 0.1),
        resolution=problem.resolution,
    )
    result = CBiRRT(blocked, epsilon=0.05).solve(time_limit=0.5, rng=0)
    assert not result.success and result.reason == "timeout" and result.path.shape == (0, 3)
    bad_start = ConstrainedProblem(
        lower=problem.lower,
        upper=problem.upper,
        start=[0, 0, 0.5],
        goals=problem.goals,
        function=sphere_function,
    )
    assert CBiRRT(bad_start).solve(1.0).reason == "invalid_start"
    assert solve_ompl(bad_start, 1.0).reason == "invalid_start"


def test_tree_payloads_and_custom_step():
    # A step callable that carries a counter as the payload (a stand-in for simulator state).
    problem = sphere_problem()

    def step(q, target, payload):
        d = target - q
        n = np.linalg.norm(d)
        x = q + d * min(1.0, 0.05 / n)
        x = x / np.linalg.norm(x)
        return (x, payload + 1) if problem.collision_free(x) else None

    planner = CBiRRT(problem, step=step, smoothing_iterations=0)
    tree = Tree(problem.start[None], payloads=[0])
    i, _ = planner.extend(tree, 0, np.array([1.0, 0.0, 0.0]))
    assert tree.payload[i] == len(tree.branch(i)) - 1 > 0
    assert abs(np.linalg.norm(tree.Q[i]) - 1) < 1e-12


def test_densify_rejects_paths_through_obstacles():
    problem = sphere_problem()
    # Straight over the equator wall at x ≈ 0.7 (the gap is at |x| < 0.05).
    a = np.array([0.7, 0.0, -0.3])
    b = np.array([0.7, 0.0, 0.3])
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    assert densify(problem, np.stack([a, b])) is None


def test_cbirrt_searches_on_when_a_connection_fails_densification():
    # 2-D, no constraints: a 4 mm wall at x = 0 for |y| < 0.5, thinner than the coarse motion
    # check (0.05) but not the path resolution (0.002). The straight connection jumps the wall
    # in the search and fails densification; the planner must find the way round.
    def free(x):
        return not (abs(x[0]) < 0.002 and abs(x[1]) < 0.5)

    problem = ConstrainedProblem(
        lower=[-1.0, -1.0],
        upper=[1.0, 1.0],
        start=[-0.6, 0.0],
        goals=[[0.6, 0.0]],
        function=lambda x: np.zeros(0),
        jacobian=lambda x: np.zeros((0, 2)),
        collision_free=free,
        resolution=0.002,
    )
    res = CBiRRT(problem, epsilon=0.1, smoothing_iterations=0).solve(20.0, rng=0)
    assert res.success, res.reason
    P = res.path
    assert all(free(x) for x in P)
    assert np.linalg.norm(np.diff(P, axis=0), axis=1).max() <= 0.002 + 1e-12
    # Round the wall's end, not through it.
    crossing = np.flatnonzero(np.diff(np.sign(P[:, 0])) != 0)
    assert crossing.size and np.all(np.abs(P[crossing, 1]) >= 0.5 - 0.01)


def test_the_time_spent_smoothing_does_not_shift_the_callers_random_stream():
    # Smoothing is bounded by the clock, so it draws a machine-dependent number of random
    # numbers; the caller's generator must end in the same state whatever it drew.
    states = []
    for smoothing in (0.0, 0.5):
        rng = np.random.default_rng(4)
        res = CBiRRT(
            sphere_problem(), epsilon=0.05, smoothing_time=smoothing, smoothing_min=smoothing
        ).solve(time_limit=30.0, rng=rng)
        assert res.success
        states.append(rng.integers(2**63, size=4))
    np.testing.assert_array_equal(states[0], states[1])


def _plane_problem(free=lambda x: True):
    return ConstrainedProblem(
        lower=[-1.0, -1.0],
        upper=[1.0, 1.0],
        start=[-0.6, 0.0],
        goals=[[0.6, 0.3], [0.6, -0.3]],
        function=lambda x: np.zeros(0),
        jacobian=lambda x: np.zeros((0, 2)),
        collision_free=free,
        resolution=0.01,
    )


def test_cbirrt_tries_the_straight_way_to_the_goals_first():
    # Nothing in the way: the first Extend from the start reaches the first goal, before any
    # random sample (iteration 0); the path is the straight line.
    res = CBiRRT(_plane_problem(), epsilon=0.1, smoothing_iterations=0).solve(5.0, rng=0)
    assert res.success and res.iterations == 0 and res.goal_index == 0
    d = res.path - res.path[0]
    u = np.array([1.2, 0.3]) / np.linalg.norm([1.2, 0.3])
    assert np.abs(d[:, 0] * u[1] - d[:, 1] * u[0]).max() < 1e-9
    # Algorithm 9 as published samples from the first iteration on.
    res0 = CBiRRT(_plane_problem(), epsilon=0.1, smoothing_iterations=0, connect_first=0).solve(
        5.0, rng=0
    )
    assert res0.success and res0.iterations >= 1
    # A wall across the first goal's line (not the second's): the straight try stops at the
    # wall, the second goal is reached straight.
    wall = _plane_problem(lambda x: not (abs(x[0]) < 0.05 and 0.05 < x[1] < 1.0))
    res = CBiRRT(wall, epsilon=0.1, smoothing_iterations=0).solve(5.0, rng=0)
    assert res.success and res.iterations == 0 and res.goal_index == 1


def test_the_straight_try_goes_farther_than_one_extend():
    # 1.24 units at ε = 0.02 is 62 steps, more than max_extend_steps (20) of an Extend towards
    # a random sample: the straight try still reaches the goal without a random iteration.
    res = CBiRRT(_plane_problem(), epsilon=0.02, smoothing_iterations=0).solve(5.0, rng=0)
    assert res.success and res.iterations == 0 and res.goal_index == 0
    assert res.tree_sizes[0] >= 62
