"""Newton (damped least squares) and randomized gradient descent projection (§3.4.1)."""

from __future__ import annotations

import numpy as np

from pbd.planning import (
    CompiledConstraints,
    ConstraintProjector,
    arm_height_problem,
    project_newton,
    project_rgd,
)


def test_newton_projects_arm_onto_height_and_orientation():
    arm = arm_height_problem()
    robot, cc = arm.robot, arm.constraints
    rng = np.random.default_rng(0)
    proj = ConstraintProjector(cc, robot.lower, robot.upper, tol=1e-4, rng=0)
    q0 = arm.problem.full(arm.problem.start)
    successes = 0
    for _ in range(10):
        q = q0 + rng.normal(scale=0.1, size=robot.dof)
        res = proj(q)
        if res.success:
            successes += 1
            d = cc.distances(res.q[None])[0]
            assert d.max() <= 1e-4
            assert res.max_distance == d.max() or abs(res.max_distance - d.max()) < 1e-9
    assert successes >= 9


def test_projector_keeps_fixed_joints():
    arm = arm_height_problem()
    robot, cc = arm.robot, arm.constraints
    active = np.array(robot.arms["right"])
    proj = ConstraintProjector(cc, robot.lower, robot.upper, active=active)
    q = arm.problem.full(arm.problem.start) + 0.05
    res = proj(q)
    assert res.success
    fixed = np.setdiff1d(np.arange(robot.dof), active)
    np.testing.assert_array_equal(res.q[fixed], q[fixed])


def test_rgd_uses_distance_only():
    # Distance to the unit sphere, no gradient given: RGD must still reach it.
    def distances(Q):
        return np.abs(np.linalg.norm(Q, axis=1) - 1.0)[:, None]

    rng = np.random.default_rng(1)
    for _ in range(5):
        x0 = rng.uniform(-1.5, 1.5, 3)
        res = project_rgd(
            x0, distances, -2 * np.ones(3), 2 * np.ones(3), rng, tol=1e-3, step=0.2, max_iter=500
        )
        assert res.success
        assert abs(np.linalg.norm(res.q) - 1.0) <= 1e-3


def test_newton_on_plain_residual_and_limits():
    def residual(x):
        return np.array([x[0] + x[1] - 1.0]), np.array([[1.0, 1.0]])

    res = project_newton([0.0, 0.0], residual, [-1, -1], [1, 1], tol=1e-9)
    assert res.success and abs(res.q.sum() - 1.0) < 1e-9
    # Unreachable inside the limits: reported as a failure, not raised.
    res = project_newton([0.0, 0.0], residual, [-1, -1], [0.2, 0.2], tol=1e-9)
    assert not res.success and res.max_distance > 0.5


def test_projector_uses_rgd_for_gradient_free_constraints(albert, scene_resolver):
    from pbd.constraints import ConstraintSet, OrientationConstraint
    from pbd.regions import Box, ConvexHull, Intersection

    robot, _ = albert
    pts = np.random.default_rng(2).normal(size=(20, 3)) * 0.3 + [0.0, 1.5, 0.0]
    big = Box(np.zeros(3), np.zeros(3), [-9.0] * 3, [9.0] * 3)
    region = Intersection([ConvexHull.fit(pts), big])
    c = OrientationConstraint(id="o", frames=("right/tcp", "world", "world"), region=region)
    cc = CompiledConstraints(ConstraintSet((c,)), scene_resolver, robot.joint_names)
    proj = ConstraintProjector(cc, robot.lower, robot.upper, tol=1e-3, rgd_iter=400, rng=3)
    # An intersection has no nearest-point map: the constraint has no residual Jacobian.
    assert cc.gradient_columns.size == 0
    res = proj(robot.home.copy())
    assert res.success, res
    assert cc.distances(res.q[None])[0, 0] <= 1e-3


def test_contact_projection_drops_a_box_onto_a_table_and_backs_out():
    from pbd.planning import project_contact
    from pbd.world import CollisionWorld, Shape

    world = CollisionWorld()
    world.add_body("table", [Shape("box", (1.0, 1.0, 0.1))], np.eye(4))  # top at z = 0.05
    world.add_body("box", [Shape("box", (0.1, 0.1, 0.1))], np.eye(4))

    def sd(T):
        world.set_pose("box", T)
        return world.distance("box", "table").distance

    for z0 in (0.6, 0.07, 0.02):  # above, nearly touching, penetrating
        T0 = np.eye(4)
        T0[:3, 3] = [0.1, -0.2, z0]
        res = project_contact(T0, sd)
        assert res.success
        assert 0.0 <= res.distance <= 0.005
        # The bottom face (z - 0.05) rests on the top (0.05) within the threshold.
        assert 0.1 <= res.T[2, 3] <= 0.105 + 1e-9
        np.testing.assert_allclose(res.T[:2, 3], [0.1, -0.2])
    # Nothing below: gives up after max_travel, reported as a failure.
    T0 = np.eye(4)
    T0[:3, 3] = [3.0, 0.0, 0.5]
    res = project_contact(T0, sd, max_travel=0.5)
    assert not res.success


def test_random_extend_targets_get_a_newton_only_projection(albert):
    # A TCP box out of the arm's reach: Newton fails; the full projection then tries a random
    # descent, the cheap one for CBiRRT's random samples does not.
    from pbd.constraints import ConstraintSet, PositionConstraint
    from pbd.planning import CompiledConstraints, ConstrainedProblem, FrameResolver
    from pbd.regions import Box

    robot, kin = albert
    resolver = FrameResolver(kin, {})
    cc = CompiledConstraints(
        ConstraintSet(
            (
                PositionConstraint(
                    id="far",
                    frames=("right/tcp", "world", "world"),
                    region=Box([3.0, 0.0, 1.0], [0, 0, 0], [-0.01] * 3, [0.01] * 3),
                ),
            )
        ),
        resolver,
        robot.joint_names,
    )
    idx = np.array(robot.arms["right"])
    p = ConstrainedProblem.from_constraints(
        cc, robot.lower, robot.upper, robot.home, robot.home[None], joints=idx, rng=0
    )
    x = robot.home[idx]
    quick, full = p.do_project_sample(x), p.do_project(x)
    assert not quick.success and not full.success
    assert quick.iterations <= 30 < full.iterations
