"""ConeGroup (vectorised cone sectors, §3.1.3 Eq. 3.32–3.35) against the Cone region class."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pbd.constraints import ConstraintSet, OrientationConstraint, PositionConstraint
from pbd.planning import CompiledConstraints, RobotWorldState
from pbd.planning._regions import _GROUPS, ConeGroup, GenericGroup, region_group
from pbd.regions import Cone

_NEAR_RIGHT = math.pi / 2 - 1e-6


def _cones(rng: np.random.Generator, m: int = 96) -> list[Cone]:
    """Random cone sectors cycling through every degenerate parameter case.

    Heights: ``h0 = 0``, ``h0 > 0``, ``h0 = h1``; polar: ``p0 = 0``, ``p0 = p1``, ``p1`` near
    ``pi / 2``; azimuth: width 0, below and above pi, the full circle, ``a0`` outside
    ``[-pi, pi]``; rotation: identity (exact local coordinates) and random.
    """
    out = []
    for j in range(m):
        h0 = (0.0, rng.uniform(0.01, 0.3), rng.uniform(0.01, 0.3))[j % 3]
        h1 = h0 if j % 3 == 2 and j % 2 == 0 else h0 + rng.uniform(0.05, 0.5)
        p0 = (0.0, rng.uniform(0.01, 1.0))[(j // 2) % 2]
        p1 = (p0, min(p0 + rng.uniform(0.05, 0.6), _NEAR_RIGHT), _NEAR_RIGHT)[(j // 4) % 3]
        p1 = max(p1, p0)
        a0 = rng.uniform(-2 * math.pi, 2 * math.pi)
        width = (0.0, rng.uniform(0.1, 3.0), rng.uniform(3.2, 6.2), 2 * math.pi)[(j // 3) % 4]
        rv = np.zeros(3) if j % 5 == 0 else rng.normal(size=3)
        out.append(Cone(rng.normal(size=3) * 0.3, rv, (h0, h1), (a0, a0 + width), (p0, p1)))
    return out


def _values(rng: np.random.Generator, cones: list[Cone], k: int) -> np.ndarray:
    """Values ``(8 k + 1, m, 3)``: inside samples, 1 cm and 1e-6 m off them, far, on the axis in
    front of and behind the apex, near the axis, and the apex itself."""
    blocks = []
    for c in cones:
        S = c.sample(k, rng)
        z = np.concatenate([rng.uniform(0.0, 0.8, k), rng.uniform(-0.8, 0.0, k)])
        axis = c.frame.world(np.column_stack([np.zeros(2 * k), np.zeros(2 * k), z]))
        near_axis = c.frame.world(np.column_stack([rng.normal(size=(k, 2)) * 1e-3, z[:k]]))
        blocks.append(
            np.concatenate(
                [
                    S,
                    S + rng.normal(size=S.shape) * 0.01,
                    S + rng.normal(size=S.shape) * 1e-6,
                    c.center + rng.normal(size=(k, 3)) * 0.6,
                    axis,
                    near_axis,
                    c.center + rng.normal(size=(k, 3)) * 0.05,
                    c.center[None],
                ]
            )
        )
    return np.stack(blocks, axis=1)


@pytest.fixture(scope="module")
def setup():
    rng = np.random.default_rng(31)
    cones = _cones(rng)
    return cones, _values(rng, cones, 40)


def test_cones_map_to_cone_group():
    assert _GROUPS[Cone] is ConeGroup
    rng = np.random.default_rng(0)
    g = region_group(_cones(rng, 4))
    assert isinstance(g, ConeGroup)
    assert g.projectable.shape == (4,) and g.projectable.all()


def test_group_matches_region_class(setup):
    cones, V = setup
    g = ConeGroup(cones)
    D, C, P = g.distance(V), g.contains(V), g.project(V)
    assert D.shape == C.shape == V.shape[:2] and P.shape == V.shape
    for j, c in enumerate(cones):
        d, inside = c.distance(V[:, j]), c.contains(V[:, j])
        np.testing.assert_allclose(D[:, j], d, rtol=0, atol=1e-9, err_msg=repr(c))
        np.testing.assert_array_equal(C[:, j], inside, err_msg=repr(c))
        # inside: the value itself (the region's meridian round trip leaves ~1e-16)
        np.testing.assert_array_equal(P[inside, j], V[inside, j])
        np.testing.assert_allclose(P[:, j], c.project(V[:, j]), rtol=0, atol=1e-9, err_msg=repr(c))
    # the value blocks reach every case: inside and outside, on the axis, behind the apex
    assert C.any() and (~C).any() and (D > 0.1).any()


def test_edge_cases_are_covered(setup):
    cones, _ = setup
    h0 = np.array([c.height[0] for c in cones])
    h1 = np.array([c.height[1] for c in cones])
    p0 = np.array([c.polar[0] for c in cones])
    p1 = np.array([c.polar[1] for c in cones])
    w = np.array([c.angle[1] - c.angle[0] for c in cones])
    assert (h0 == 0).any() and (h0 == h1).any() and (p0 == 0).any() and (p0 == p1).any()
    assert (p1 == _NEAR_RIGHT).any() and (w == 0).any() and (w >= 2 * math.pi).any()
    assert ((w > math.pi) & (w < 2 * math.pi)).any()
    assert any(np.all(c.rotation == 0) for c in cones)


def test_exact_axis_and_apex_values():
    """Identity frames: values exactly on the axis (rho = 0), on both sides of the apex."""
    cones = [
        Cone([0.1, -0.2, 0.3], [0, 0, 0], (0.0, 0.4), (1.0, 1.5), (0.0, 0.5)),
        Cone([0.1, -0.2, 0.3], [0, 0, 0], (0.1, 0.4), (1.0, 1.5), (0.2, 0.5)),
        Cone([0.1, -0.2, 0.3], [0, 0, 0], (0.1, 0.4), (-4.0, 4.0 - 2 * math.pi), (0.0, 0.5)),
        Cone([0.1, -0.2, 0.3], [0, 0, 0], (0.0, 0.0), (0.0, 0.0), (0.3, 0.3)),  # the apex
    ]
    z = np.array([-0.5, -1e-9, 0.0, 0.05, 0.1, 0.25, 0.4, 0.7])
    V = np.tile((np.array([0.1, -0.2, 0.3]) + np.outer(z, [0, 0, 1]))[:, None], (1, 4, 1))
    g = ConeGroup(cones)
    D, C, P = g.distance(V), g.contains(V), g.project(V)
    for j, c in enumerate(cones):
        np.testing.assert_allclose(D[:, j], c.distance(V[:, j]), rtol=0, atol=1e-12)
        np.testing.assert_array_equal(C[:, j], c.contains(V[:, j]))
        np.testing.assert_allclose(P[:, j], c.project(V[:, j]), rtol=0, atol=1e-12)
    # apex inside iff h0 = 0; axis inside only when p0 = 0; behind the apex always outside
    np.testing.assert_array_equal(C[:, 0], (z >= 0) & (z <= 0.4))
    assert not C[:, 1].any()
    np.testing.assert_array_equal(C[:, 2], (z >= 0.1) & (z <= 0.4))
    np.testing.assert_array_equal(C[:, 3], z == 0)
    np.testing.assert_allclose(D[0, 3], 0.5, atol=1e-12)


def test_group_and_generic_agree_for_few_values(setup):
    cones, V = setup
    a, b = ConeGroup(cones[:8]), GenericGroup(cones[:8])
    for n in (1, 2, 16):
        W = V[-n:, :8]
        np.testing.assert_allclose(a.distance(W), b.distance(W), rtol=0, atol=1e-9)
        np.testing.assert_array_equal(a.contains(W), b.contains(W))
        np.testing.assert_allclose(a.project(W), b.project(W), rtol=0, atol=1e-9)
    single = ConeGroup(cones[:1])
    np.testing.assert_allclose(single.distance(V[:, :1])[:, 0], cones[0].distance(V[:, 0]))
    assert single.project(V[:0, :1]).shape == (0, 1, 3)


@pytest.mark.parametrize("tol", [1e-4, 0.02])
def test_within_matches_the_distance(setup, tol):
    cones, V = setup
    g = ConeGroup(cones)
    W = g.within(V, tol)
    ref = np.stack([c.distance(V[:, j]) for j, c in enumerate(cones)], axis=1)
    clear = np.abs(ref - tol) > 1e-12  # at the threshold either answer is rounding
    np.testing.assert_array_equal(W[clear], (ref <= tol)[clear])
    assert W.any() and (~W).any()


def test_projection_is_in_the_region_and_at_the_distance(setup):
    cones, V = setup
    g = ConeGroup(cones)
    P, D = g.project(V), g.distance(V)
    for j, c in enumerate(cones):
        assert np.all(c.distance(P[:, j]) <= 1e-9)
        np.testing.assert_allclose(np.linalg.norm(P[:, j] - V[:, j], axis=1), D[:, j], atol=1e-9)


def test_compiled_cone_constraints_match_constraint_set(albert, scene_resolver):
    robot, _ = albert
    rng = np.random.default_rng(8)
    cs = []
    for j in range(6):
        a0 = rng.uniform(-3, 3)
        cone = Cone(
            rng.normal(size=3) * 0.3,
            rng.normal(size=3),
            (rng.uniform(0, 0.2), 0.8),
            (a0, a0 + rng.uniform(1.0, 6.3)),
            (rng.uniform(0, 0.3), 0.9),
        )
        kind = PositionConstraint if j % 2 == 0 else OrientationConstraint
        cs.append(kind(id=f"c{j}", frames=("right/tcp", "world", "world"), region=cone))
    cset = ConstraintSet(tuple(cs))
    cc = CompiledConstraints(cset, scene_resolver, robot.joint_names)
    Q = rng.uniform(robot.lower, robot.upper, size=(12, robot.dof))
    ref = RobotWorldState(robot, scene_resolver, Q)
    np.testing.assert_allclose(cc.distances(Q), cset.distance(ref), rtol=0, atol=1e-9)
    np.testing.assert_array_equal(cc.violations(Q), cset.violations(ref))
    assert (cc.distances(Q) > 0).any()
