"""CompiledConstraints and RobotWorldState against the reference ConstraintSet evaluation."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import random_constraint_set, random_region
from scipy.spatial.transform import Rotation

from pbd._errors import PbdError
from pbd.constraints import (
    ConfigurationConstraint,
    ConstraintSet,
    DirectionConstraint,
    ForceConstraint,
    OrientationConstraint,
    PositionConstraint,
)
from pbd.planning import CompiledConstraints, FrameResolver, RobotWorldState
from pbd.planning._compiled import _near_pi_rotvec
from pbd.planning._examples import EXAMPLE_ROBOT_FRAMES
from pbd.planning._regions import FramedInclusion, region_group
from pbd.regions import Box, Cone, Cylinder, Hypercube, Sphere
from pbd.spatial import transform_from_pose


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
        # the component-major forms CompiledConstraints calls
        Vc = np.ascontiguousarray(V.transpose(0, 2, 1))
        np.testing.assert_array_equal(group.contains_cm(Vc), C)
        np.testing.assert_allclose(group.distance_cm(Vc), D, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(group.within_cm(Vc, 0.05), group.distance(V) <= 0.05)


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
    for n in (1, 16, 40):  # one configuration, a Pinocchio batch, the batched FK
        Q = rng.uniform(robot.lower, robot.upper, size=(n, len(robot.lower)))
        state = RobotWorldState(robot, scene_resolver, Q)
        reference = cs.violations(state)
        np.testing.assert_array_equal(cc.violations(Q), reference)
        np.testing.assert_array_equal(cc.satisfied(Q), ~reference.any(axis=1))
        np.testing.assert_array_equal(cc.satisfied(Q, 0.01), cs.satisfied(state, 0.01))
        np.testing.assert_array_equal(cc.violations(Q, 0.01), cs.violations(state, 0.01))
        np.testing.assert_allclose(cc.distances(Q), cs.distance(state), rtol=0, atol=1e-10)
        for v, ref in zip(cc.values(Q), cs.values(state), strict=True):
            np.testing.assert_allclose(v, ref, rtol=0, atol=1e-10)
    for q in Q[:3]:  # one by one, as the planner checks
        one = RobotWorldState(robot, scene_resolver, q)
        np.testing.assert_array_equal(cc.violations(q), cs.violations(one))


def _hand_frames_at_pi(resolver, Q) -> list[tuple[str, str]]:
    """Pairs (e1, e3) of hand frames turned by pi (within 1e-6) against each other at all
    configurations ``Q`` (frames of one rigid body)."""
    frames = list(EXAMPLE_ROBOT_FRAMES)
    P = resolver.poses(frames, Q)[..., :3, :3]  # (n, F, 3, 3)
    out = []
    for a, e1 in enumerate(frames):
        for b, e3 in enumerate(frames):
            R = np.swapaxes(P[:, b], -1, -2) @ P[:, a]
            cos = (np.trace(R, axis1=-2, axis2=-1) - 1) / 2
            if np.all(np.arccos(np.clip(cos, -1, 1)) > math.pi - 1e-6):
                out.append((e1, e3))
    return out


def test_orientations_near_pi_match_reference(albert, scene_resolver):
    """Frames of one rigid body turned by pi against each other (palm and TCP of the albert
    hand): the rotation vector takes scipy's quaternion form and sign there."""
    robot, _ = albert
    rng = np.random.default_rng(9)
    Q = rng.uniform(robot.lower, robot.upper, size=(30, robot.dof))
    pairs = _hand_frames_at_pi(scene_resolver, Q)
    assert pairs  # the example hand has such frames
    cs = []
    for k, (e1, e3) in enumerate(pairs):
        # regions around +pi and -pi along each axis: in or out depends on the sign
        c = np.zeros(3)
        c[k % 3] = (-1) ** k * math.pi
        box = Box(c, [0, 0, 0], [-0.3] * 3, [0.3] * 3)
        cs.append(OrientationConstraint(id=f"o{k}", frames=(e1, "world", e3), region=box))
    cset = ConstraintSet(tuple(cs))
    cc = CompiledConstraints(cset, scene_resolver, robot.joint_names)
    state = RobotWorldState(robot, scene_resolver, Q)
    for v, ref in zip(cc.values(Q), cset.values(state), strict=True):
        np.testing.assert_allclose(np.linalg.norm(ref, axis=1), math.pi, atol=1e-6)
        np.testing.assert_allclose(v, ref, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(cc.violations(Q), cset.violations(state))
    np.testing.assert_allclose(cc.distances(Q), cset.distance(state), rtol=0, atol=1e-10)


def test_near_pi_rotation_vector_matches_scipy():
    rng = np.random.default_rng(12)
    axes = [rng.normal(size=3) for _ in range(300)]
    # ties of the diagonal and a zero scalar part: scipy's canonical sign decides
    axes += [np.array(a, dtype=float) for a in ((1, 1, 0), (-0.6, 0.8, 0), (0, -1, 1), (1, 0, 0))]
    for k, a in enumerate(axes):
        a = a / np.linalg.norm(a)
        angle = math.pi - (0.0 if k % 3 == 0 else rng.uniform(0, 1e-4))
        R = Rotation.from_rotvec(angle * a).as_matrix()
        if k % 2:  # rounding noise of a product
            A = Rotation.random(random_state=k).as_matrix()
            R = A.T @ (A @ R)
        ref = Rotation.from_matrix(R[None], assume_valid=True).as_rotvec()[0]
        # the entries in the kernel's order: skew part (+, -), then the diagonal
        e = [R[2, 1], R[0, 2], R[1, 0], R[1, 2], R[2, 0], R[0, 1], R[0, 0], R[1, 1], R[2, 2]]
        np.testing.assert_allclose(_near_pi_rotvec(*e), ref, rtol=0, atol=1e-12)


def test_non_finite_configurations_count_as_violated(albert, scene_resolver):
    robot, _ = albert
    rng = np.random.default_rng(13)
    cs = random_constraint_set(rng, 40)
    # constraints among scene frames only hold or fail whatever the robot does
    static = [
        PositionConstraint(id="s0", frames=("table", "cup", "world"), region=random_region(rng, 0)),
        DirectionConstraint(
            id="s1", frames=("cup", "world", "table"), region=random_region(rng, 1), axis=(0, 0, 1)
        ),
    ]
    cset = ConstraintSet((*cs, *static))
    cc = CompiledConstraints(cset, scene_resolver, robot.joint_names)
    Q = rng.uniform(robot.lower, robot.upper, size=(3, robot.dof))
    Q[1] = np.nan
    state = RobotWorldState(robot, scene_resolver, Q)

    def read(c):  # the frames a value reads (directions and orientations ignore e2)
        return c.frames if isinstance(c, PositionConstraint) else (c.frames[0], c.frames[2])

    moving = np.array([any(map(scene_resolver.depends_on_q, read(c))) for c in cset])
    assert moving.any() and (~moving).any()
    bad = cc.violations(Q)
    np.testing.assert_array_equal(bad, cset.violations(state))
    assert bad[1, moving].all()
    D, ref = cc.distances(Q), cset.distance(state)
    np.testing.assert_array_equal(np.isinf(D), np.isinf(ref))
    np.testing.assert_array_equal(np.isinf(D[1]), moving)
    np.testing.assert_allclose(D[np.isfinite(D)], ref[np.isfinite(ref)], rtol=0, atol=1e-10)
    assert not cc.satisfied(Q)[1]


def _framed_regions(rng: np.random.Generator) -> list:
    """Boxes, hypercubes and sphere, cylinder and cone sectors with their degenerate ranges
    (zero inner radius, full circles, polar from 0 or to pi), some with identity frames."""
    out = []
    for j in range(40):
        c = rng.normal(size=3) * 0.3
        rv = np.zeros(3) if j % 7 == 0 else rng.normal(size=3)
        a0 = rng.uniform(-2 * math.pi, 2 * math.pi)
        a1 = a0 + (2 * math.pi if j % 4 == 0 else rng.uniform(0.0, 6.2))
        r0 = 0.0 if j % 3 == 0 else rng.uniform(0.0, 0.2)
        kind = j % 5
        if kind == 0:
            out.append(Box(c, rv, -rng.uniform(0.05, 0.3, 3), rng.uniform(0.05, 0.3, 3)))
        elif kind == 1:
            out.append(Hypercube(c, -rng.uniform(0.05, 0.3, 3), rng.uniform(0.05, 0.3, 3)))
        elif kind == 2:
            p0 = 0.0 if j % 2 else rng.uniform(0.0, 1.0)
            p1 = math.pi if j % 3 == 1 else rng.uniform(p0, math.pi)
            out.append(Sphere(c, rv, (r0, r0 + 0.4), (a0, a1), (p0, p1)))
        elif kind == 3:
            out.append(Cylinder(c, rv, (r0, r0 + 0.3), (a0, a1), (-0.2, 0.3)))
        else:
            p0 = 0.0 if j % 2 else rng.uniform(0.0, 0.5)
            out.append(Cone(c, rv, (r0, r0 + 0.6), (a0, a1), (p0, p0 + rng.uniform(0, 0.9))))
    return out


def test_framed_inclusion_matches_region_classes():
    rng = np.random.default_rng(14)
    regions = _framed_regions(rng)
    for subset in (regions, regions[2::5], regions[3::5] + regions[4::5], regions[:2]):
        V = rng.normal(size=(300, len(subset), 3)) * 0.4
        for j, r in enumerate(subset):
            V[:20, j] = r.sample(20, rng)  # inside
            if np.all(r.frame.R == np.eye(3)) if hasattr(r, "frame") else True:
                # exactly at the centre and on the axis: the azimuth and polar exceptions
                V[20:30, j] = r.center + np.outer(np.linspace(-0.5, 0.5, 10), [0, 0, 1])
        got = FramedInclusion(subset).contains_cm(np.ascontiguousarray(V.transpose(0, 2, 1)))
        for j, r in enumerate(subset):
            np.testing.assert_array_equal(got[:, j], r.contains(V[:, j]), err_msg=repr(r))
        assert got.any() and (~got).any()


def _pour_in_sets():
    """Geometric constraint sets of the arcs of the pour-in preliminary model on adero, as
    benchmarks/planning.py compiles them, with a resolver of the scene at rest and one with the
    bottle held by the right hand; None when the model has not been learned."""
    from pbd.graph import load_graph
    from pbd.planning import map_to_robot
    from pbd.tasks import load_task
    from pbd.world import load_robot, load_scene, scene_path

    model = Path("models/pour_in/preliminary.yaml")
    if not model.exists():
        return None
    spec = load_task(Path("workflows/tasks/pour_in.yaml"))
    robot = load_robot(spec.robot)
    graph = map_to_robot(load_graph(model), robot).graph
    scene = load_scene(scene_path(spec.scene_of("initial")))
    kinds = (
        PositionConstraint,
        OrientationConstraint,
        DirectionConstraint,
        ConfigurationConstraint,
    )
    sets = []
    for arc in graph.arcs:
        cs = [
            c
            for c in arc.constraints
            if c.active
            and isinstance(c, kinds)
            and not any(f.startswith("start@") for f in getattr(c, "frames", ()))
        ]
        sets.append(ConstraintSet(tuple(cs)))
    kin = robot.kinematics()
    at_rest = FrameResolver(kin, scene.frame_tree(), T_w_root=scene.robot.T_world_base)
    held = FrameResolver(
        kin,
        scene.frame_tree(),
        attachments={"bottle": ("right/palm", transform_from_pose([0, 0.05, -0.04, 0, 0, 0]))},
        T_w_root=scene.robot.T_world_base,
    )
    return robot, sets, (at_rest, held)


def test_pour_in_model_arc_sets_match_reference():
    data = _pour_in_sets()
    if data is None:
        pytest.skip("models/pour_in/preliminary.yaml has not been learned")
    robot, sets, resolvers = data
    rng = np.random.default_rng(15)
    checked, held = 0, np.zeros(2, dtype=int)  # constraints checked; (held, violated)
    for resolver in resolvers:
        for cs in sets:
            cc = CompiledConstraints(cs, resolver, robot.joint_names)
            Q = rng.uniform(robot.lower, robot.upper, size=(6, robot.dof))
            state = RobotWorldState(robot, resolver, Q)
            bad = cc.violations(Q)
            np.testing.assert_array_equal(bad, cs.violations(state))
            held += [(~bad).sum(), bad.sum()]
            np.testing.assert_array_equal(cc.violations(Q, 0.01), cs.violations(state, 0.01))
            np.testing.assert_allclose(cc.distances(Q), cs.distance(state), rtol=0, atol=1e-9)
            for q in Q[:2]:  # one by one, as the planner checks
                one = RobotWorldState(robot, resolver, q)
                np.testing.assert_array_equal(cc.satisfied(q), cs.satisfied(one))
            checked += len(cs)
    assert checked > 500 and held.min() > 100
