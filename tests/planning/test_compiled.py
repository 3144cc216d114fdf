"""CompiledConstraints and RobotWorldState against the reference ConstraintSet evaluation."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_constraint_set, random_region

from pbd._errors import PbdError
from pbd.constraints import ConfigurationConstraint, ConstraintSet, ForceConstraint
from pbd.planning import CompiledConstraints, FrameResolver, RobotWorldState
from pbd.planning._regions import region_group
from pbd.regions import Box, Hypercube


def test_region_groups_match_region_classes():
    rng = np.random.default_rng(1)
    for kind in range(4):
        regions = [random_region(rng, kind + 4 * j) for j in range(5)]
        group = region_group(regions)
        V = rng.normal(size=(200, 5, 3)) * 0.5
        D = group.distance(V)
        C = group.contains(V)
        P = group.project(V)
        for j, reg in enumerate(regions):
            np.testing.assert_allclose(D[:, j], reg.distance(V[:, j]), atol=1e-12)
            np.testing.assert_array_equal(C[:, j], reg.contains(V[:, j]))
            np.testing.assert_allclose(P[:, j], reg.project(V[:, j]), atol=1e-12)


def test_distances_match_constraint_set(albert, scene_resolver):
    robot, _ = albert
    rng = np.random.default_rng(2)
    cs = random_constraint_set(rng, 60)
    cc = CompiledConstraints(cs, scene_resolver, robot.joint_names)
    for n in (1, 7, 40):  # Pinocchio path and batched numpy path
        Q = rng.uniform(robot.lower, robot.upper, size=(n, robot.dof))
        ref_state = RobotWorldState(robot, scene_resolver, Q)
        np.testing.assert_allclose(cc.distances(Q), cs.distance(ref_state), atol=1e-10)
        np.testing.assert_array_equal(cc.violations(Q), cs.violations(ref_state))
        np.testing.assert_array_equal(cc.satisfied(Q, 0.01), cs.satisfied(ref_state, 0.01))
        vals = cc.values(Q)
        for v, ref in zip(vals, cs.values(ref_state), strict=True):
            np.testing.assert_allclose(v, ref, atol=1e-10)


def test_attached_frames_follow_the_link(albert, scene_resolver):
    robot, kin = albert
    q = robot.home.copy()
    P = scene_resolver.poses(["right/tcp", "bottle", "bottle/opening"], q[None])[0]
    T_link_bottle = scene_resolver.attachments["bottle"][1]
    np.testing.assert_allclose(P[1], P[0] @ T_link_bottle, atol=1e-12)
    # The opening keeps its static pose relative to the bottle.
    static_rel = np.linalg.solve(
        scene_resolver._static_pose("bottle"), scene_resolver._static_pose("bottle/opening")
    )
    np.testing.assert_allclose(np.linalg.solve(P[1], P[2]), static_rel, atol=1e-10)
    # The base pose applies to robot frames.
    T_root = kin.fk(q, ["right/tcp"])["right/tcp"]
    np.testing.assert_allclose(P[0], scene_resolver.T_w_root @ T_root, atol=1e-12)


def test_residual_jacobian_matches_finite_differences(albert, scene_resolver):
    robot, _ = albert
    rng = np.random.default_rng(3)
    cs = random_constraint_set(rng, 30)
    cc = CompiledConstraints(cs, scene_resolver, robot.joint_names)
    q = rng.uniform(robot.lower, robot.upper) * 0.5
    _, J = cc.residual(q)

    def vals(x):
        v = cc.values(x[None])
        return np.concatenate([v[j][0] for j in cc.gradient_columns])

    h = 1e-6
    E = np.eye(robot.dof) * h
    Jfd = np.stack([(vals(q + e) - vals(q - e)) / (2 * h) for e in E], axis=1)
    assert J.shape == (3 * len(cs), robot.dof)
    r, _ = cc.residual(q)
    # The violated constraints' rows are the value Jacobian; obeyed ones' rows are zero (a
    # projection step does not use them).
    hot = np.repeat(np.any(r.reshape(-1, 3) != 0.0, axis=1), 3)
    assert 3 <= hot.sum() <= hot.size - 3  # both kinds are tested
    np.testing.assert_allclose(J[hot], Jfd[hot], atol=1e-6)
    assert np.all(J[~hot] == 0.0)
    # Residuals are value minus nearest region point: their norms are the distances.
    d = cc.distances(q[None])[0][cc.gradient_columns]
    np.testing.assert_allclose(np.linalg.norm(r.reshape(-1, 3), axis=1), d, atol=1e-10)


def test_configuration_constraints_and_errors(albert, scene_resolver):
    robot, _ = albert
    names = robot.joint_names[:2]
    c = ConfigurationConstraint(
        id="cfg",
        frames=("robot",),
        joints=names,
        region=Hypercube([0, 0], [-0.1, -0.1], [0.1, 0.1]),
    )
    cc = CompiledConstraints(ConstraintSet((c,)), scene_resolver, robot.joint_names)
    Q = np.zeros((2, robot.dof))
    Q[1, 0] = 0.5
    np.testing.assert_allclose(cc.distances(Q)[:, 0], [0.0, 0.4], atol=1e-12)
    force = ForceConstraint(
        id="f",
        frames=("right/tcp", "world", "world"),
        region=Box([0] * 3, [0] * 3, [-1] * 3, [1] * 3),
    )
    with pytest.raises(PbdError, match="state_factory"):
        CompiledConstraints(ConstraintSet((force,)), scene_resolver, robot.joint_names)
    state = RobotWorldState(robot, scene_resolver, Q)
    with pytest.raises(PbdError, match="force"):
        force.value(state)
    with pytest.raises(PbdError, match="unknown frame"):
        FrameResolver(scene_resolver.kin).spec("nowhere/frame")


def test_check_of_170_constraints_matches_reference(albert, scene_resolver):
    # Speed of this check is measured by benchmarks/planning.py (check_170), not asserted here.
    robot, _ = albert
    rng = np.random.default_rng(4)
    cs = random_constraint_set(rng, 170)
    cc = CompiledConstraints(cs, scene_resolver, robot.joint_names)
    Q = rng.uniform(robot.lower, robot.upper, size=(16, len(robot.lower)))
    reference = cs.violations(RobotWorldState(robot, scene_resolver, Q))
    np.testing.assert_array_equal(cc.satisfied(Q), ~reference.any(axis=1))
