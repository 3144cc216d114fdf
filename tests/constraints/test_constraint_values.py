"""Constraint functions (Eq. 3.7–3.10, 3.21–3.22), distances (Eq. 3.1) and inverses (Eq. 3.11)."""

from __future__ import annotations

import numpy as np
import pytest
from _cst_helpers import cube, pose, rng, rot
from scipy.spatial.transform import Rotation

from pbd import PbdError, ValidationError
from pbd.constraints import (
    ArrayWorldState,
    CollisionConstraint,
    ConfigurationConstraint,
    ContactDirectionConstraint,
    ContactDistanceConstraint,
    ContactQuery,
    DirectionConstraint,
    ForceConstraint,
    GraspQualityConstraint,
    MomentConstraint,
    OrientationConstraint,
    PositionConstraint,
    TemporalConstraint,
    rotation_aligning,
)
from pbd.regions import Cylinder, EllipsoidSequence, Hypercube, Union
from pbd.spatial import random_transform, transform_from_rt

TOL = 1e-12


def _pos(frames, region=None):
    return PositionConstraint(id="p", frames=frames, region=region or cube())


# -- position


def test_position_is_relative_to_e2_position_and_e3_orientation():
    # e1 is 0.1 m above e2 (world z); e3 is turned 90 deg about x at another place.
    s = ArrayWorldState(
        poses={
            "e1": pose(t=(1.0, 2.0, 3.1)),
            "e2": pose(rot("z", 30.0), t=(1.0, 2.0, 3.0)),
            "e3": pose(rot("x", 90.0), t=(-5.0, 0.0, 0.0)),
        }
    )
    # R_x(90)^T (0, 0, 0.1) = (0, 0.1, 0): e2's own rotation and e3's position do not matter.
    np.testing.assert_allclose(_pos(("e1", "e2", "e3")).value(s), [[0.0, 0.1, 0.0]], atol=TOL)
    # Swapped: origin at e3 (-5, 0, 0), axes of e2 (30 deg about z).
    d = np.array([6.0, 2.0, 3.1])
    expected = rot("z", 30.0).T @ d
    np.testing.assert_allclose(_pos(("e1", "e3", "e2")).value(s), [expected], atol=TOL)
    # Same frame for e2 and e3 is the ordinary relative position T_e2_e1.
    np.testing.assert_allclose(
        _pos(("e1", "e2", "e2")).value(s), [rot("z", 30.0).T @ [0.0, 0.0, 0.1]], atol=TOL
    )


def test_position_distance_and_satisfied_follow_the_region():
    s = ArrayWorldState(
        poses={"a": np.stack([pose(t=(0.0, 0.0, z))[0] for z in (0.05, 0.1, 0.3)]), "b": np.eye(4)}
    )
    region = Hypercube([0.0, 0.0, 0.1], [-0.01, -0.01, -0.02], [0.01, 0.01, 0.02])
    c = _pos(("a", "b", "b"), region)
    np.testing.assert_allclose(c.distance(s), [0.03, 0.0, 0.18], atol=TOL)
    np.testing.assert_array_equal(c.satisfied(s), [False, True, False])
    np.testing.assert_array_equal(c.satisfied(s, tol=0.05), [True, True, False])
    with pytest.raises(ValueError, match="tol"):
        c.satisfied(s, tol=-1.0)


# -- orientation / direction


def test_orientation_value_is_rotvec_of_relative_rotation():
    s = ArrayWorldState(
        poses={
            "e1": pose(rot("z", 90.0) @ rot("x", 30.0), t=(1.0, 1.0, 1.0)),
            "e2": pose(rot("y", 70.0), t=(4.0, 0.0, 0.0)),
            "e3": pose(rot("z", 90.0)),
        }
    )
    c = OrientationConstraint(id="o", frames=("e1", "e2", "e3"), region=cube())
    np.testing.assert_allclose(c.value(s), [[np.pi / 6, 0.0, 0.0]], atol=TOL)
    # Random poses against scipy directly.
    g = rng(1)
    T1, T3 = random_transform(g, 50), random_transform(g, 50)
    s = ArrayWorldState(poses={"e1": T1, "e2": random_transform(g, 50), "e3": T3})
    R = np.einsum("nji,njk->nik", T3[:, :3, :3], T1[:, :3, :3])
    np.testing.assert_allclose(c.value(s), Rotation.from_matrix(R).as_rotvec(), atol=1e-10)


def test_direction_maps_body_z_and_custom_axis():
    s = ArrayWorldState(
        poses={"e1": pose(rot("x", 90.0)), "w": np.eye(4), "e3": pose(rot("z", 90))}
    )
    dz = DirectionConstraint(id="d", frames=("e1", "w", "w"), region=cube())
    np.testing.assert_allclose(dz.value(s), [[0.0, -1.0, 0.0]], atol=TOL)  # R_x(90) z = -y
    # e3 is turned 90 deg about z, so its x axis is world y: world -y is e3's -x.
    d3 = DirectionConstraint(id="d", frames=("e1", "w", "e3"), region=cube())
    np.testing.assert_allclose(d3.value(s), [[-1.0, 0.0, 0.0]], atol=TOL)
    # A non-unit axis is normalised; body y under R_x(90) is world z.
    dy = DirectionConstraint(id="d", frames=("e1", "w", "w"), region=cube(), axis=(0.0, 2.0, 0.0))
    assert dy.axis == (0.0, 1.0, 0.0)
    np.testing.assert_allclose(dy.value(s), [[0.0, 0.0, 1.0]], atol=TOL)
    np.testing.assert_allclose(np.linalg.norm(dz.value(s), axis=1), 1.0, atol=TOL)


# -- force / moment


def test_force_and_moment_rotate_into_e3_keeping_magnitude():
    g = rng(2)
    n = 40
    F, M = g.normal(size=(n, 3)), g.normal(size=(n, 3))
    T3 = random_transform(g, n)
    s = ArrayWorldState(
        poses={"e2": random_transform(g, n), "e3": T3}, forces={"tip": F}, moments={"tip": M}
    )
    f = ForceConstraint(id="f", frames=("tip", "e2", "e3"), region=cube(half=10.0)).value(s)
    m = MomentConstraint(id="m", frames=("tip", "e2", "e3"), region=cube(half=10.0)).value(s)
    np.testing.assert_allclose(np.linalg.norm(f, axis=1), np.linalg.norm(F, axis=1), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(m, axis=1), np.linalg.norm(M, axis=1), atol=1e-12)
    np.testing.assert_allclose(f, np.einsum("nji,nj->ni", T3[:, :3, :3], F), atol=1e-12)
    # Gravity on an upside-down frame points along its +z.
    s1 = ArrayWorldState(poses={"e": pose(rot("x", 180.0))}, forces={"tip": [[0.0, 0.0, -9.81]]})
    c = ForceConstraint(id="f", frames=("tip", "e", "e"), region=cube(half=10.0))
    np.testing.assert_allclose(c.value(s1), [[0.0, 0.0, 9.81]], atol=1e-12)


# -- contact


def test_contact_distance_and_direction_in_e2_orientation():
    d_w = np.array([[0.0, 0.0, -0.01], [np.nan] * 3])
    n_w = np.array([[0.0, 0.0, 1.0], [np.nan] * 3])
    s = ArrayWorldState(
        poses={"cap": np.stack([pose(rot("y", 90.0), t=(0.3, 0.0, 0.8))[0]] * 2)},
        contacts={("finger", "cap"): ContactQuery(d_w, n_w)},
    )
    cd = ContactDistanceConstraint(id="cd", frames=("finger", "cap"), region=cube(half=0.02))
    cn = ContactDirectionConstraint(id="cn", frames=("finger", "cap"), region=cube(half=1.5))
    # R_y(90)^T (0, 0, -0.01) = (0.01, 0, 0); R_y(90)^T (0, 0, 1) = (-1, 0, 0).
    np.testing.assert_allclose(cd.value(s)[0], [0.01, 0.0, 0.0], atol=TOL)
    np.testing.assert_allclose(cn.value(s)[0], [-1.0, 0.0, 0.0], atol=TOL)
    # No contact information: never satisfied, infinitely far.
    for c in (cd, cn):
        np.testing.assert_array_equal(c.satisfied(s), [True, False])
        assert c.distance(s)[0] == 0.0 and np.isinf(c.distance(s)[1])
        assert not c.satisfied(s, tol=1e6)[1]


# -- configuration, temporal, collision, grasp quality


def test_configuration_picks_joints_in_order():
    s = ArrayWorldState(joints={"a": [0.1, 0.2], "b": [1.0, 2.0], "c": [-1.0, -2.0]})
    region = Hypercube([0.0, 0.0], [-1.5, -0.5], [1.5, 0.5])
    c = ConfigurationConstraint(id="q", frames=("robot",), joints=("c", "a"), region=region)
    np.testing.assert_array_equal(c.value(s), [[-1.0, 0.1], [-2.0, 0.2]])
    np.testing.assert_allclose(c.distance(s), [0.0, 0.5], atol=TOL)
    np.testing.assert_array_equal(c.inverse(c.value(s)), c.value(s))


def test_temporal_on_time():
    s = ArrayWorldState(times=[0.5, 1.0, 1.5, 2.5])
    c = TemporalConstraint.from_interval("n1.time", [1.0, 2.0])
    assert c.frames == () and c.interval == (1.0, 2.0)
    np.testing.assert_array_equal(c.value(s)[:, 0], [0.5, 1.0, 1.5, 2.5])
    np.testing.assert_allclose(c.distance(s), [0.5, 0.0, 0.0, 0.5], atol=TOL)
    np.testing.assert_array_equal(c.satisfied(s), [False, True, True, False])
    with pytest.raises(ValidationError, match="lo <= hi"):
        TemporalConstraint.from_interval("t", [2.0, 1.0], where="nodes[0].time")
    with pytest.raises(ValidationError, match=r"\[lo, hi\]"):
        TemporalConstraint.from_interval("t", [1.0], where="arcs[0].duration")
    union = Union([Hypercube([0.0], [0.0], [1.0]), Hypercube([0.0], [2.0], [3.0])])
    u = TemporalConstraint(id="u", region=union)
    np.testing.assert_array_equal(u.satisfied(s), [True, True, False, True])
    with pytest.raises(PbdError, match="union"):
        _ = u.interval


def test_collision_value_is_infinite_on_collision():
    s = ArrayWorldState(
        collisions={("arm", "table"): [True, False, False], ("arm", "cup"): [False, False, True]}
    )
    c = CollisionConstraint(id="c", frames=("arm", "table"), region=Hypercube([0], [0], [0]))
    np.testing.assert_array_equal(c.value(s)[:, 0], [np.inf, 0.0, 0.0])
    np.testing.assert_array_equal(c.satisfied(s), [False, True, True])
    np.testing.assert_array_equal(c.distance(s), [np.inf, 0.0, 0.0])
    with pytest.raises(PbdError, match=r"\(cup, table\)"):
        CollisionConstraint(id="c", frames=("arm", "cup", "table"), region=cube(1)).value(s)


def test_grasp_quality_minimum():
    s = ArrayWorldState(grasp_qualities={("cup", "right"): [0.2, 0.6, 5.0]})
    c = GraspQualityConstraint(
        id="g", frames=("cup",), hand="right", region=Hypercube([0.0], [0.5], [1e9])
    )
    np.testing.assert_array_equal(c.satisfied(s), [False, True, True])
    np.testing.assert_allclose(c.distance(s), [0.3, 0.0, 0.0], atol=TOL)


def test_missing_frame_names_it():
    s = ArrayWorldState(poses={"a": np.eye(4)}, n=1)
    with pytest.raises(PbdError, match="cup/opening"):
        _pos(("a", "cup/opening", "a")).distance(s)


# -- region consistency (Eq. 3.1)


def test_distance_is_region_distance_of_value_and_satisfied_matches_contains():
    g = rng(4)
    n = 200
    s = ArrayWorldState(
        poses={f"f{i}": random_transform(g, n, scale=0.3) for i in range(3)},
        forces={"f0": g.normal(size=(n, 3))},
    )
    region = Hypercube([0.05, -0.1, 0.0], [-0.2, -0.1, -0.3], [0.1, 0.25, 0.2])
    frames = ("f0", "f1", "f2")
    for cls in (PositionConstraint, OrientationConstraint, DirectionConstraint, ForceConstraint):
        c = cls(id="c", frames=frames, region=region)
        v = c.value(s)
        np.testing.assert_allclose(c.distance(s), region.distance(v), atol=0.0)
        np.testing.assert_array_equal(c.satisfied(s), region.contains(v))
        if cls in (PositionConstraint, ForceConstraint):  # both outcomes occur for these
            assert 0 < c.satisfied(s).sum() < n


def test_sample_values_come_from_region():
    region = Hypercube([0.0, 0.0, 0.1], [-0.01] * 3, [0.01] * 3)
    c = _pos(("a", "b", "c"), region)
    X = c.sample_values(100, rng(5))
    assert X.shape == (100, 3) and np.all(region.contains(X))


# -- inverses (Eq. 3.11, 3.18–3.20)


def test_inverse_identity_on_random_poses():
    g = rng(6)
    n = 100
    T2, T3, T_other = random_transform(g, n), random_transform(g, n), random_transform(g, n)
    frames = ("e1", "e2", "e3")
    big = cube(half=10.0)

    def state(T1=None, F=None):
        poses = {"e1": T_other if T1 is None else T1, "e2": T2, "e3": T3}
        return ArrayWorldState(poses=poses, forces={"e1": F if F is not None else np.zeros((n, 3))})

    r = g.uniform(-0.5, 0.5, size=(n, 3))
    p = PositionConstraint(id="p", frames=frames, region=big)
    T1 = T_other.copy()
    T1[:, :3, 3] = p.inverse(r, T2, T3)
    np.testing.assert_allclose(p.value(state(T1)), r, atol=1e-9)

    r = Rotation.random(n, random_state=g).as_rotvec()  # angle in [0, pi)
    o = OrientationConstraint(id="o", frames=frames, region=big)
    R1 = o.inverse(r, T2, T3)
    np.testing.assert_allclose(o.value(state(transform_from_rt(R1, np.zeros(3)))), r, atol=1e-9)

    u = g.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    for axis in ((0.0, 0.0, 1.0), (1.0, -1.0, 0.5)):
        d = DirectionConstraint(id="d", frames=frames, region=big, axis=axis)
        R1 = d.inverse_rotation(3.0 * u, T2, T3, twist=g.uniform(-np.pi, np.pi, n))
        np.testing.assert_allclose(d.value(state(transform_from_rt(R1, np.zeros(3)))), u, atol=1e-9)
        np.testing.assert_allclose(d.inverse(u, T2, T3), R1 @ np.asarray(d.axis), atol=1e-9)

    T2s, T3s = p.reference_poses(state())
    np.testing.assert_array_equal(T2s, T2)
    np.testing.assert_array_equal(T3s, T3)

    f = ForceConstraint(id="f", frames=frames, region=big)
    np.testing.assert_allclose(f.value(state(F=f.inverse(r, T2, T3))), r, atol=1e-9)


def test_rotation_aligning_handles_parallel_and_antiparallel():
    a = np.array([0.0, 0.0, 1.0])
    d = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    R = rotation_aligning(a, d)
    np.testing.assert_allclose(R @ a, d, atol=1e-12)
    np.testing.assert_allclose(R[0], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    # The twist turns about the target direction and leaves it fixed.
    Rt = rotation_aligning(a, d, twist=np.pi / 2)
    np.testing.assert_allclose(Rt @ a, d, atol=1e-12)
    np.testing.assert_allclose(Rt[0] @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-12)


def test_sector_region_and_time_indexed_region():
    g = rng(8)
    n = 300
    s = ArrayWorldState(
        poses={"bottle": random_transform(g, n, scale=0.1), "cup": np.eye(4)},
    )
    cyl = Cylinder([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], radius=[0.0, 0.08], height=[0.0, 0.1])
    c = PositionConstraint(id="p", frames=("bottle", "cup", "cup"), region=cyl)
    v = c.value(s)
    np.testing.assert_allclose(c.distance(s), cyl.distance(v), atol=0.0)
    np.testing.assert_array_equal(c.satisfied(s), cyl.contains(v))
    assert 0 < c.satisfied(s).sum() < n
    # Ellipsoid sequences take the normalised time as keyword `t`, passed through per state.
    seq = EllipsoidSequence(
        [0.0, 1.0], [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]], np.stack([np.eye(3) * 1e-4] * 2)
    )
    e = PositionConstraint(id="e", frames=("bottle", "cup", "cup"), region=seq)
    at_start = np.zeros(n)
    np.testing.assert_allclose(e.distance(s, t=at_start), seq.distance(v, t=at_start), atol=0.0)
    assert np.all(e.distance(s, t=np.ones(n)) > 0.5)  # the late ellipsoid is 1 m away
