"""Type-specific checks: oracles (trimesh, scipy Qhull), uniformity, exactness, fits."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats
from scipy.spatial import ConvexHull as QHull
from scipy.spatial.transform import Rotation

import pbd.regions as R

ALPHA = 1e-3  # seeded, so a pass is deterministic; loose so only real bias fails
ROT = Rotation.from_rotvec([0.3, -0.4, 0.2])


def _local(region, X):
    return region.frame.local(X)


# ------------------------------------------------------------------------------ uniformity
def test_box_samples_uniform_in_local_frame():
    b = R.Box([1, 2, 3], [0.3, -0.5, 0.2], [-0.4, -0.1, -0.2], [0.5, 0.3, 0.1])
    Y = _local(b, b.sample(5000, np.random.default_rng(0)))
    for i in range(3):
        u = (Y[:, i] - b.lower[i]) / (b.upper[i] - b.lower[i])
        assert stats.kstest(u, "uniform").pvalue > ALPHA


def test_cylinder_samples_uniform():
    c = R.Cylinder([0.1, 0.2, 0.3], [0.3, 0.2, 0.1], (0.3, 0.6), (5.5, 7.5), (-0.2, 0.4))
    Y = _local(c, c.sample(5000, np.random.default_rng(1)))
    rho2 = (Y[:, 0] ** 2 + Y[:, 1] ** 2 - 0.09) / (0.36 - 0.09)
    phi = np.mod(np.arctan2(Y[:, 1], Y[:, 0]) - 5.5, 2 * math.pi) / 2.0
    z = (Y[:, 2] + 0.2) / 0.6
    for u in (rho2, phi, z):
        assert stats.kstest(u, "uniform").pvalue > ALPHA
    # the naive radius ~ U(r0, r1) would be rejected by the same test
    naive = (np.random.default_rng(2).uniform(0.3, 0.6, 5000) ** 2 - 0.09) / 0.27
    assert stats.kstest(naive, "uniform").pvalue < ALPHA


def test_sphere_samples_uniform():
    s = R.Sphere([0, 0, 0], [0.1, 0.2, 0.3], (0.2, 0.6), (0.0, 2.0), (0.3, 1.4))
    Y = _local(s, s.sample(5000, np.random.default_rng(3)))
    r = np.linalg.norm(Y, axis=1)
    cz = Y[:, 2] / r
    u_r = (r**3 - 0.2**3) / (0.6**3 - 0.2**3)
    u_c = (cz - math.cos(1.4)) / (math.cos(0.3) - math.cos(1.4))
    for u in (u_r, u_c):
        assert stats.kstest(u, "uniform").pvalue > ALPHA


def test_cone_samples_uniform():
    c = R.Cone([0, 0, 0], [0.1, 0.2, 0.3], (0.2, 0.8), (0.0, 2.0), (0.2, 0.6))
    Y = _local(c, c.sample(5000, np.random.default_rng(4)))
    z = Y[:, 2]
    tan2 = (Y[:, 0] ** 2 + Y[:, 1] ** 2) / z**2
    t0, t1 = math.tan(0.2) ** 2, math.tan(0.6) ** 2
    for u in ((z**3 - 0.2**3) / (0.8**3 - 0.2**3), (tan2 - t0) / (t1 - t0)):
        assert stats.kstest(u, "uniform").pvalue > ALPHA


def test_hull_samples_uniform():
    cube = np.array([[i, j, k] for i in (0, 1) for j in (0, 2) for k in (0, 3)], float)
    h = R.ConvexHull(cube)
    X = h.sample(4000, np.random.default_rng(5))
    for i, w in enumerate((1, 2, 3)):
        assert stats.kstest(X[:, i] / w, "uniform").pvalue > ALPHA
    # an irregular hull: compare with rejection sampling from its bounding box
    P = np.random.default_rng(6).normal(size=(30, 3))
    h = R.ConvexHull(P)
    rng = np.random.default_rng(7)
    B = rng.uniform(P.min(0), P.max(0), (60000, 3))
    ref = B[h.contains(B)]
    ours = h.sample(4000, rng)
    for i in range(3):
        assert stats.ks_2samp(ours[:, i], ref[:, i]).pvalue > ALPHA
    # the thesis's Eq. 3.42 (weights uniform on the simplex over all extreme points) is biased
    w = rng.dirichlet(np.ones(len(h.points)), 4000)
    biased = w @ h.points
    assert stats.ks_2samp(biased[:, 0], ref[:, 0]).pvalue < ALPHA


def test_dilated_hull_samples_uniform():
    P = np.random.default_rng(8).normal(size=(20, 3))
    h = R.ConvexHull(P, 0.4)
    rng = np.random.default_rng(9)
    lo, hi = P.min(0) - 0.4, P.max(0) + 0.4
    B = rng.uniform(lo, hi, (80000, 3))
    ref = B[h.contains(B)]
    ours = h.sample(4000, rng)
    assert h.contains(ours).all()
    for i in range(3):
        assert stats.ks_2samp(ours[:, i], ref[:, i]).pvalue > ALPHA


def test_ellipsoid_samples_uniform_and_union_weighting():
    ts = np.array([0.0, 1.0])
    C = np.stack([np.diag([0.04, 0.01, 0.02]), np.diag([0.01, 0.04, 0.02])])
    e = R.EllipsoidSequence(ts, [[0, 0, 0], [0.2, 0, 0]], C, n_std=3.0)
    rng = np.random.default_rng(10)
    X = e.sample(5000, rng, t=0.2)  # active: the first ellipsoid
    m = np.einsum("ij,jk,ik->i", X, np.linalg.inv(C[0]), X) / 9.0
    assert stats.kstest(m**1.5, "uniform").pvalue > ALPHA  # (r^2)^(k/2) with k = 3
    # uniform on the union: the share inside both matches a box Monte Carlo estimate
    U = e.sample(6000, rng)
    both = e.contains(U, t=0.0) & e.contains(U, t=1.0)
    B = rng.uniform([-0.8, -0.8, -0.5], [1.0, 0.8, 0.5], (400000, 3))
    inb = e.contains(B)
    ref = (e.contains(B[inb], t=0.0) & e.contains(B[inb], t=1.0)).mean()
    se = math.sqrt(ref * (1 - ref) / len(U))
    assert abs(both.mean() - ref) < 4 * se


def test_union_samples_uniform():
    a = R.Box([0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 1, 1])
    b = R.Box([0.5, 0, 0], [0, 0, 0], [0, 0, 0], [1, 1, 1])
    u = R.Union([a, b])
    X = u.sample(6000, np.random.default_rng(11))
    # x is uniform on [0, 1.5] for the union (the overlap must not be over-weighted)
    assert stats.kstest(X[:, 0] / 1.5, "uniform").pvalue > ALPHA
    assert u.volume() == pytest.approx(1.5, rel=0.01)
    assert u.surface_area() == pytest.approx(12.0)  # documented upper bound: sum of parts


# ------------------------------------------------------------------------------ exactness
angles = st.floats(-4.0, 4.0)


@st.composite
def cylinders(draw):
    r0 = draw(st.floats(0.0, 0.5))
    w = draw(st.floats(0.0, 2 * math.pi))
    a0 = draw(angles)
    h0 = draw(st.floats(-0.5, 0.5))
    return R.Cylinder(
        [0.1, -0.2, 0.3],
        [draw(angles) / 4, draw(angles) / 4, draw(angles) / 4],
        (r0, r0 + draw(st.floats(0.05, 0.6))),
        (a0, a0 + w),
        (h0, h0 + draw(st.floats(0.0, 0.6))),
    )


@st.composite
def spheres(draw):
    r0 = draw(st.floats(0.0, 0.5))
    p0 = draw(st.floats(0.0, math.pi))
    p1 = draw(st.floats(p0, math.pi))
    a0 = draw(angles)
    return R.Sphere(
        [0.0, 0.1, 0.0],
        [draw(angles) / 4, draw(angles) / 4, 0.2],
        (r0, r0 + draw(st.floats(0.05, 0.6))),
        (a0, a0 + draw(st.floats(0.0, 2 * math.pi))),
        (p0, p1),
    )


@st.composite
def cones(draw):
    h0 = draw(st.floats(0.0, 0.5))
    p0 = draw(st.floats(0.0, 1.2))
    p1 = draw(st.floats(p0, 1.4))
    a0 = draw(angles)
    return R.Cone(
        [0.0, 0.1, 0.0],
        [draw(angles) / 4, 0.1, draw(angles) / 4],
        (h0, h0 + draw(st.floats(0.0, 0.6))),
        (a0, a0 + draw(st.floats(0.0, 2 * math.pi))),
        (p0, p1),
    )


def _check_exact_projection(region, seed):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1.5, 1.5, (400, 3))
    d = region.distance(X)
    P = region.project(X)
    np.testing.assert_allclose(np.linalg.norm(P - X, axis=1), d, atol=1e-9)
    assert np.all(region.distance(P) < 1e-9)
    assert np.all(d[region.contains(X)] == 0)
    # no region point is closer than the reported distance
    S = region.sample(4000, rng)
    closest = np.sqrt(((X[:, None, :] - S[None, :, :]) ** 2).sum(-1)).min(axis=1)
    assert np.all(closest >= d - 1e-9)


@settings(max_examples=15, deadline=None)
@given(cylinders(), st.integers(0, 1000))
def test_cylinder_distance_projection_exact(c, seed):
    _check_exact_projection(c, seed)


@settings(max_examples=15, deadline=None)
@given(spheres(), st.integers(0, 1000))
def test_sphere_distance_projection_exact(s, seed):
    _check_exact_projection(s, seed)


@settings(max_examples=15, deadline=None)
@given(cones(), st.integers(0, 1000))
def test_cone_distance_projection_exact(c, seed):
    _check_exact_projection(c, seed)


@settings(max_examples=10, deadline=None)
@given(cylinders(), st.floats(0.001, 0.3), st.integers(0, 1000))
def test_cylinder_enlarge_holds_eps_balls(c, eps, seed):
    rng = np.random.default_rng(seed)
    S = np.vstack([c.sample(500, rng), c.project(rng.uniform(-1.5, 1.5, (500, 3)))])
    g = rng.normal(size=S.shape)
    Z = S + eps * (1 - 1e-9) * g / np.linalg.norm(g, axis=1, keepdims=True)
    assert c.enlarge(eps).contains(Z).all()


@settings(max_examples=10, deadline=None)
@given(cones(), st.floats(0.001, 0.3), st.integers(0, 1000))
def test_cone_enlarge_holds_eps_balls(c, eps, seed):
    rng = np.random.default_rng(seed)
    S = np.vstack([c.sample(500, rng), c.project(rng.uniform(-1.5, 1.5, (500, 3)))])
    g = rng.normal(size=S.shape)
    Z = S + eps * (1 - 1e-9) * g / np.linalg.norm(g, axis=1, keepdims=True)
    assert c.enlarge(eps).contains(Z).all()


def test_enlarge_documented_cases():
    c = R.Cylinder([0, 0, 0], [0, 0, 0], (0.05, 0.5), (0.0, 1.0), (0.0, 0.2))
    e = c.enlarge(0.1)  # r0 <= eps: full circle, r0 clipped at 0
    assert e.radius == (0.0, 0.6) and e.angle[1] - e.angle[0] == pytest.approx(2 * math.pi)
    e = c.enlarge(0.01)
    assert e.angle == pytest.approx((-math.asin(0.2), 1.0 + math.asin(0.2)))
    s = R.Sphere([0, 0, 0], [0, 0, 0], (0.05, 0.5), (0.0, 1.0), (0.5, 1.0))
    assert s.enlarge(0.1).polar == (0.0, math.pi)
    h = R.ConvexHull(np.vstack([np.zeros(3), np.eye(3) * [1, 2, 3]]), 0.0).enlarge(0.2)
    assert h.margin == 0.2
    k = R.Cone([0, 0, 0], [0, 0, 0], (0.0, 1.0), (-math.pi, math.pi), (0.0, 0.5)).enlarge(0.1)
    np.testing.assert_allclose(k.center, [0, 0, -0.1 / math.sin(0.5)])


# ------------------------------------------------------------------------------ oracles
@settings(max_examples=6, deadline=None)
@given(st.integers(0, 10_000))
def test_box_fit_not_worse_than_trimesh_oriented_bounds(seed):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(80, 3)) * rng.uniform(0.1, 1.0, 3)
    P = Rotation.random(random_state=rng).apply(P)
    b = R.Box.fit(P)
    assert b.contains(P).all()
    _, ext = trimesh.bounds.oriented_bounds(P)
    ref = 2 * (ext[0] * ext[1] + ext[1] * ext[2] + ext[0] * ext[2])
    assert b.surface_area() <= ref * 1.001
    # and never worse than the axis-aligned box
    assert b.surface_area() <= R.Hypercube.fit(P).surface_area() * (1 + 1e-9)


def test_hull_volume_area_agree_with_qhull():
    P = np.random.default_rng(12).normal(size=(200, 3))
    h = R.ConvexHull(P)
    q = QHull(P)
    assert h.volume() == pytest.approx(q.volume, rel=1e-12)
    assert h.surface_area() == pytest.approx(q.area, rel=1e-12)
    assert len(h.points) == len(q.vertices)
    # Steiner formula of the dilation against Monte Carlo
    d = h.enlarge(0.3)
    rng = np.random.default_rng(13)
    lo, hi = P.min(0) - 0.3, P.max(0) + 0.3
    B = rng.uniform(lo, hi, (400000, 3))
    mc = d.contains(B).mean() * np.prod(hi - lo)
    assert d.volume() == pytest.approx(mc, rel=0.01)
    fit = R.ConvexHull.fit(P)
    assert fit.volume() == pytest.approx(q.volume, rel=1e-6)


def test_hull_in_higher_dimension():
    P = np.random.default_rng(14).normal(size=(40, 5))
    h = R.ConvexHull.fit(P)
    assert h.contains(P).all()
    S = h.sample(300, np.random.default_rng(15))
    assert h.contains(S).all()
    assert h.volume() == pytest.approx(QHull(P).volume, rel=1e-3)


def test_flat_inputs():
    rng = np.random.default_rng(16)
    P = np.column_stack([rng.uniform(size=(50, 2)), np.zeros(50)])
    h = R.ConvexHull.fit(P)
    assert h.rank == 2 and h.contains(P).all()
    assert h.surface_area() == pytest.approx(2 * QHull(P[:, :2]).volume, rel=1e-6)
    b = R.Box.fit(P)
    assert b.contains(P).all() and b.volume() < 1e-6
    with pytest.raises(ValueError, match="margin"):
        R.ConvexHull(P, 0.0)


# ------------------------------------------------------------------------------ fits
@pytest.mark.parametrize(
    "truth",
    [
        R.Cylinder([0.2, 0, 0], [0.4, 0.1, 0], (0.0, 0.5), (-math.pi, math.pi), (0.0, 1.0)),
        R.Cylinder([0.2, 0, 0], [0.4, 0.1, 0], (0.3, 0.5), (0.0, 2.0), (0.0, 1.0)),
        R.Sphere([0, 0, 1], [0, 0, 0], (0.0, 0.5)),
        R.Cone([0, 0, 0], [0.5, 0, 0], (0.5, 1.0), (-math.pi, math.pi), (0.0, 0.4)),
    ],
    ids=["cylinder", "cylinder_sector", "sphere", "cone"],
)
def test_fit_recovers_generating_area(truth):
    P = truth.sample(400, np.random.default_rng(17))
    f = type(truth).fit(P)
    assert f.contains(P).all()
    # tight: at most the generating region's area (samples lie strictly inside it), and close
    assert f.surface_area() <= truth.surface_area() * 1.01
    assert f.surface_area() >= truth.surface_area() * 0.9


def test_hypercube_fit_is_bounding_box():
    P = np.random.default_rng(18).uniform(-1, 2, (100, 4))
    h = R.Hypercube.fit(P)
    np.testing.assert_allclose(h.center + h.lower, P.min(0), atol=1e-8)
    np.testing.assert_allclose(h.center + h.upper, P.max(0), atol=1e-8)
    assert h.contains(P).all()


def test_fit_best_bag_of_algorithms():
    rng = np.random.default_rng(19)
    shell = R.Cylinder([0, 0, 0], [0.3, 0, 0], (0.9, 1.0), (-math.pi, math.pi), (0.0, 0.2))
    P = shell.sample(400, rng)
    best = R.fit_best(P)
    assert isinstance(best, R.Cylinder)
    areas = {k: R.fit(k, P).surface_area() for k in ("box", "convex_hull")}
    assert all(best.surface_area() < a for a in areas.values())
    # box-like data among the parametric shapes: the box wins
    Q = R.Box([0, 0, 0], [0.2, 0.3, 0.0], [0, 0, 0], [1.0, 0.2, 0.05]).sample(300, rng)
    assert isinstance(R.fit_best(Q, kinds=("box", "sphere", "cylinder")), R.Box)
    # 5-D: only the kinds that exist in any dimension
    assert R.fit_best(rng.normal(size=(60, 5))).kind in ("hypercube", "convex_hull")
