"""HullGroup (vectorised convex hulls, Eq. 3.40–3.42) against the ConvexHull region class."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from pbd.constraints import ConstraintSet, PositionConstraint
from pbd.planning import CompiledConstraints, _regions
from pbd.planning._regions import GenericGroup, HullGroup, region_group
from pbd.regions import ConvexHull


def _hulls(rng: np.random.Generator) -> list[ConvexHull]:
    """Full-rank hulls (margin 0 and > 0, 4 to 170 vertices) and flat ones (rank 2, margin)."""
    out = []
    for j in range(14):
        nv = (4, 8, 30, 170)[j % 4]
        P = rng.normal(size=(nv, 3)) * rng.uniform(0.03, 0.2, 3) + rng.normal(size=3) * 0.2
        margin = (0.0, 0.001, 0.02)[j % 3]
        if j % 5 == 4:  # a plane through the points: rank 2, needs a margin
            P[:, 2] = 0.05
            margin = 0.01
        out.append(ConvexHull(P, margin))
    return out


def _values(rng: np.random.Generator, hulls: list[ConvexHull], n: int) -> np.ndarray:
    """Values ``(n, m, 3)``: far, near the surface (1 cm and 0.1 mm noise) and inside."""
    S = np.stack([h.sample(n, rng) for h in hulls], axis=1)
    far = rng.normal(size=S.shape) * 0.3
    near = S + rng.normal(size=S.shape) * 0.01
    tight = S + rng.normal(size=S.shape) * 1e-4
    return np.concatenate([far, near, tight, S])


@pytest.fixture(scope="module")
def setup():
    rng = np.random.default_rng(11)
    hulls = _hulls(rng)
    assert {h.rank for h in hulls} == {2, 3}
    return hulls, _values(rng, hulls, 60)


@pytest.fixture
def vectorised(monkeypatch):
    """Exercise the vectorised path for every n (it is used for n <= 8 by default)."""
    monkeypatch.setattr(_regions, "_HULL_VECTOR_MAX", 10**9)


def test_group_matches_region_class(setup, vectorised):
    hulls, V = setup
    g = region_group(hulls)
    assert isinstance(g, HullGroup)
    D, C, P = g.distance(V), g.contains(V), g.project(V)
    assert D.shape == C.shape == V.shape[:2] and P.shape == V.shape
    for j, h in enumerate(hulls):
        np.testing.assert_allclose(D[:, j], h.distance(V[:, j]), rtol=0, atol=1e-9)
        np.testing.assert_array_equal(C[:, j], h.contains(V[:, j]))
        np.testing.assert_allclose(P[:, j], h.project(V[:, j]), rtol=0, atol=1e-9)
    assert g.projectable.all()
    # chunks, the batched (n <= 4) and per-hull plane paths agree
    for n in (1, 3, 7):
        np.testing.assert_allclose(g.distance(V[:n]), D[:n], rtol=0, atol=1e-12)
        np.testing.assert_allclose(g.project(V[:n]), P[:n], rtol=0, atol=1e-12)


def test_projection_is_inside_and_nearest(setup, vectorised):
    hulls, V = setup
    g = HullGroup(hulls)
    P = g.project(V)
    D = g.distance(V)
    for j, h in enumerate(hulls):
        assert np.all(h.distance(P[:, j]) <= 1e-9)
        np.testing.assert_allclose(np.linalg.norm(P[:, j] - V[:, j], axis=1), D[:, j], atol=1e-9)
    inside = D == 0
    np.testing.assert_array_equal(P[inside], V[inside])
    # nearest: no region point is closer (scipy on the dilation, a few far values)
    rng = np.random.default_rng(3)
    for j in rng.choice(len(hulls), 4, replace=False):
        h = hulls[j]
        for x in V[:3, j]:
            best = np.inf
            for x0 in (h.points.mean(0), *h.points[:3]):
                res = minimize(
                    lambda y, x=x: np.sum((y - x) ** 2),
                    x0,
                    constraints=[
                        {"type": "ineq", "fun": lambda y, h=h: 1e-12 - h.distance(y[None])[0]}
                    ],
                    method="SLSQP",
                    options={"ftol": 1e-14, "maxiter": 300},
                )
                best = min(best, float(np.sqrt(res.fun)))
            assert (
                np.linalg.norm(g.project(np.tile(x, (1, len(hulls), 1)))[0, j] - x) <= best + 1e-6
            )


def test_group_and_generic_agree_on_dense_points(vectorised):
    rng = np.random.default_rng(5)
    P = rng.normal(size=(60, 3))
    P /= np.linalg.norm(P, axis=1, keepdims=True)
    hulls = [ConvexHull(P * 0.05, 0.001), ConvexHull(P[:20] * 0.1 + 0.3, 0.0)]
    V = rng.normal(size=(500, 2, 3)) * 0.15
    a, b = HullGroup(hulls), GenericGroup(hulls)
    np.testing.assert_allclose(a.distance(V), b.distance(V), rtol=0, atol=1e-9)
    np.testing.assert_array_equal(a.contains(V), b.contains(V))
    np.testing.assert_allclose(a.project(V), b.project(V), rtol=0, atol=1e-9)


def test_rank4_hull_is_not_projectable():
    rng = np.random.default_rng(6)
    h4 = ConvexHull(rng.normal(size=(30, 4)), 0.01)
    g = region_group([h4, h4])
    assert isinstance(g, HullGroup)
    assert not g.projectable.any()
    V = rng.normal(size=(5, 2, 4))
    np.testing.assert_allclose(g.distance(V)[:, 0], h4.distance(V[:, 0]), atol=0)
    with pytest.raises(NotImplementedError):
        g.project(V)
    assert not GenericGroup([h4]).projectable.any()


def test_compiled_position_constraint_with_hull_has_gradient(albert, scene_resolver):
    robot, _ = albert
    rng = np.random.default_rng(7)
    hull = ConvexHull(rng.normal(size=(40, 3)) * 0.1 + [0.5, 0.0, 0.8], 0.002)
    c = PositionConstraint(id="p", frames=("right/tcp", "world", "world"), region=hull)
    cc = CompiledConstraints(ConstraintSet((c,)), scene_resolver, robot.joint_names)
    np.testing.assert_array_equal(cc.gradient_columns, [0])
    assert not cc.has_gradient_free
    q = robot.home.copy()
    r, J = cc.residual(q)
    assert r.shape == (3,) and J.shape == (3, robot.dof)
    np.testing.assert_allclose(np.linalg.norm(r), cc.distances(q[None])[0, 0], atol=1e-10)


@pytest.mark.parametrize("tol", [1e-4, 5e-3])
def test_within_tolerance_matches_the_distance(setup, vectorised, tol):
    hulls, V = setup
    g = region_group(hulls)
    D = g.distance(V)
    W = g.within(V, tol)
    # Values whose distance is within 1e-12 of tol may fall either way (rounding).
    clear = np.abs(D - tol) > 1e-12
    np.testing.assert_array_equal(W[clear], (D <= tol)[clear])
    assert (~W).any() and W.any()


def test_compiled_violations_with_tolerance_match_distances(albert, scene_resolver):
    robot, _ = albert
    rng = np.random.default_rng(5)
    cs = []
    for j in range(6):
        P = rng.normal(size=(40, 3)) * 0.05 + [0.4, -0.2 + 0.08 * j, 0.9]
        cs.append(
            PositionConstraint(
                id=f"p{j}", frames=("right/tcp", "world", "world"), region=ConvexHull(P, 0.002)
            )
        )
    cc = CompiledConstraints(ConstraintSet(tuple(cs)), scene_resolver, robot.joint_names)
    Q = rng.uniform(robot.lower, robot.upper, size=(40, robot.dof))
    for tol in (1e-3, 0.05, 0.3):
        np.testing.assert_array_equal(cc.violations(Q, tol), cc.distances(Q) > tol)
        for q in Q[:10]:  # one configuration at a time: the planner's (vectorised) case
            np.testing.assert_array_equal(cc.violations(q[None], tol), cc.distances(q[None]) > tol)


def test_point_hulls_and_component_major_forms(setup, vectorised):
    """Single-point hulls (rank 0: a relation held constant while demonstrated) are evaluated
    with the full-rank ones in one call; the component-major forms used by CompiledConstraints
    give the public methods' results."""
    hulls, _ = setup
    rng = np.random.default_rng(17)
    points = [ConvexHull(np.tile(rng.normal(size=3) * 0.2, (5, 1)), m) for m in (0.01, 0.03)]
    assert {h.rank for h in points} == {0}
    mixed = [hulls[0], points[0], hulls[1], hulls[4], points[1]]
    g = HullGroup(mixed)
    assert g._point.tolist() == [1, 4] and g._slow == [3]
    V = _values(rng, mixed, 40)
    V[:, 1] = points[0]._mu + rng.normal(size=(V.shape[0], 3)) * 0.01  # around the points too
    V[:, 4] = points[1]._mu + rng.normal(size=(V.shape[0], 3)) * 0.03
    for n in (1, 5, V.shape[0]):
        W = V[:n]
        Wc = np.ascontiguousarray(W.transpose(0, 2, 1))
        D, C = g.distance(W), g.contains(W)
        np.testing.assert_array_equal(g.contains_cm(Wc), C)
        np.testing.assert_allclose(g.distance_cm(Wc), D, rtol=0, atol=1e-12)
        for tol in (0.0, 0.005):
            np.testing.assert_array_equal(g.within_cm(Wc, tol), g.within(W, tol))
        for j, h in enumerate(mixed):
            np.testing.assert_allclose(D[:, j], h.distance(W[:, j]), rtol=0, atol=1e-9)
            np.testing.assert_array_equal(C[:, j], h.contains(W[:, j]))
            np.testing.assert_array_equal(g.within(W, 0.005)[:, j], h.distance(W[:, j]) <= 0.005)
    C = g.contains(V)
    assert C[:, 1].any() and (~C[:, 1]).any() and C[:, 4].any() and (~C[:, 4]).any()
