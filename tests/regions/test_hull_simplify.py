"""ConvexHull.simplified / fit(max_vertices, tol): vertex-bounded outer approximation."""

from __future__ import annotations

import numpy as np
import pytest
from regions_oracles import hull_brute_distance

import pbd.regions as R
from pbd.learning import DeduceParams
from pbd.learning._deduce import HULL_FIT_OPTIONS


def _clouds():
    rng = np.random.default_rng(31)
    sphere = rng.normal(size=(600, 3))
    sphere /= np.linalg.norm(sphere, axis=1, keepdims=True)
    t = np.linspace(0.0, 4 * np.pi, 400)
    helix = np.c_[0.1 * np.cos(t), 0.1 * np.sin(t), 0.02 * t] + rng.normal(size=(400, 3)) * 1e-3
    return {
        "sphere": sphere * [0.05, 0.03, 0.02] + [0.4, -0.1, 0.9],  # every point a vertex
        "helix": helix,  # a swept trajectory, as learned position values
        "gauss": rng.normal(size=(2000, 3)) * [0.3, 0.1, 0.05],
        "flat": np.c_[rng.normal(size=(300, 2)), np.zeros(300)] @ _rotation(rng),
        "square": rng.uniform(-1, 1, (300, 2)) + rng.normal(size=(300, 2)) * 0.1,
    }


def _rotation(rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q


def _hull(name, P):
    # fit's default margin (relative 1e-9) keeps rounding from putting boundary points outside
    return R.ConvexHull(P, 0.01) if name == "flat" else R.ConvexHull.fit(P)


CLOUDS = sorted(_clouds())


@pytest.mark.parametrize("name", CLOUDS)
@pytest.mark.parametrize("mv", [3, 4, 8, 16, 32])
def test_holds_every_point_and_bounds_vertices(name, mv):
    P = _clouds()[name]
    h = _hull(name, P)
    s = h.simplified(max_vertices=mv)
    assert len(s.points) <= mv
    assert s.margin >= h.margin
    assert np.all(s.contains(P))
    assert np.all(s.distance(P) == 0.0)
    # V' is a subset of the hull's vertices
    d = np.linalg.norm(s.points[:, None] - h.points[None], axis=2).min(axis=1)
    np.testing.assert_allclose(d, 0.0, atol=1e-15)


@pytest.mark.parametrize("name", ["sphere", "helix", "gauss", "square"])
def test_delta_is_the_largest_distance_to_the_subset_hull(name):
    P = _clouds()[name]
    h = _hull(name, P)
    s = h.simplified(max_vertices=10)
    delta = s.margin - h.margin
    true = hull_brute_distance(s.points, h.points).max()  # QP oracle
    assert delta >= true - 1e-9
    assert delta <= true * (1 + 1e-6) + 1e-9
    assert delta > 0  # 10 vertices cannot hold these clouds exactly


@pytest.mark.parametrize("name", CLOUDS)
@pytest.mark.parametrize("tol", [0.0, 1e-3, 1e-2, 0.1])
def test_tol_bounds_the_dilation(name, tol):
    P = _clouds()[name]
    h = _hull(name, P)
    s = h.simplified(tol=tol)
    assert s.margin - h.margin <= tol * (1 + 1e-9) + 1e-15
    assert np.all(s.contains(P))
    if tol == 0.0:
        assert len(s.points) == len(h.points)


def test_max_vertices_or_tol_stops_first():
    P = _clouds()["sphere"]
    h = R.ConvexHull.fit(P)
    loose = h.simplified(max_vertices=200, tol=0.01)  # tol stops first
    tight = h.simplified(max_vertices=12, tol=1e-6)  # the bound stops first
    assert loose.margin - h.margin <= 0.01 * (1 + 1e-9)
    assert len(loose.points) < 200
    assert len(tight.points) == 12
    assert tight.margin - h.margin > 1e-6


def test_greedy_is_nested_and_delta_shrinks():
    """Farthest-point insertion: a larger bound extends the smaller bound's vertex set."""
    P = _clouds()["sphere"]
    h = R.ConvexHull(P)
    prev, prev_delta = None, np.inf
    for mv in (6, 12, 24, 48):
        s = h.simplified(max_vertices=mv)
        rows = {tuple(p) for p in s.points}
        if prev is not None:
            assert prev <= rows
        delta = s.margin - h.margin
        assert delta <= prev_delta + 1e-15
        prev, prev_delta = rows, delta
    assert prev_delta < 0.2 * (h.simplified(max_vertices=6).margin - h.margin)


@pytest.mark.parametrize("name", CLOUDS)
def test_round_trip(name):
    P = _clouds()[name]
    s = _hull(name, P).simplified(max_vertices=12)
    d = s.to_dict()
    back = R.from_dict(d)
    assert isinstance(back, R.ConvexHull)
    assert back.to_dict() == d
    assert len(back.points) <= 12
    assert back.margin >= s.margin
    assert np.all(back.contains(P))


def test_fit_options():
    P = _clouds()["helix"]
    exact = R.ConvexHull.fit(P)
    s = R.ConvexHull.fit(P, max_vertices=16)
    assert len(exact.points) > 16 and len(s.points) <= 16
    assert np.all(s.contains(P))
    assert s.margin > exact.margin
    via_registry = R.fit_best(P, kinds=("convex_hull",), options={"convex_hull": {"tol": 1e-3}})
    assert via_registry.margin - exact.margin <= 1e-3 * (1 + 1e-9)
    assert len(via_registry.points) < len(exact.points)
    assert np.all(via_registry.contains(P))


def test_unchanged_cases():
    rng = np.random.default_rng(32)
    P = rng.normal(size=(50, 3))
    h = R.ConvexHull(P)
    assert h.simplified() is h  # no option
    assert h.simplified(max_vertices=len(h.points)) is h  # already within the bound
    line = R.ConvexHull(np.outer(np.linspace(-1, 1, 9), [0.3, 0.2, 0.1]), 0.01)
    assert line.simplified(max_vertices=2) is line  # rank 1: two vertices
    point = R.ConvexHull(np.ones((3, 3)), 0.01)
    assert point.simplified(max_vertices=2, tol=0.0) is point
    six = R.ConvexHull(rng.normal(size=(80, 6)))  # rank 6: distances only bound from below
    assert six.simplified(max_vertices=8) is six
    few = R.ConvexHull(rng.normal(size=(5, 3)))  # a few points, all vertices
    assert few.simplified(max_vertices=10) is few


def test_degenerate_subsets_are_dilated():
    """A bound below dim + 1 gives a flat V', still holding every point through the margin."""
    P = _clouds()["gauss"]
    h = R.ConvexHull(P)
    for mv in (2, 3):
        s = h.simplified(max_vertices=mv)
        assert s.rank == mv - 1
        assert np.all(s.contains(P))


@pytest.mark.parametrize(
    "kw", [{"max_vertices": 1}, {"max_vertices": 2.5}, {"max_vertices": True}, {"tol": -1.0}]
)
def test_bad_options(kw):
    with pytest.raises(ValueError):
        R.ConvexHull(np.eye(3) + 0.1 * np.arange(3)[:, None], 0.1).simplified(**kw)


def test_seeded_and_deterministic():
    P = _clouds()["helix"]
    a = R.ConvexHull.fit(P, max_vertices=20).to_dict()
    b = R.ConvexHull.fit(P, max_vertices=20).to_dict()
    assert a == b


def test_deduce_default_and_override():
    assert DeduceParams().fit_options["convex_hull"] == dict(HULL_FIT_OPTIONS)
    p = DeduceParams.from_mapping({"fit_options": {"convex_hull": {"max_vertices": None}}})
    assert p.fit_options["convex_hull"]["max_vertices"] is None
    q = DeduceParams.from_mapping({"fit_options": {"cylinder": {"max_points": 50}}})
    assert q.fit_options["cylinder"] == {"max_points": 50}
    assert q.fit_options["convex_hull"] == dict(HULL_FIT_OPTIONS)


# ------------------------------------------------------------------------ method="shift"


@pytest.mark.parametrize("name", CLOUDS)
@pytest.mark.parametrize("mv", [4, 8, 16])
def test_shift_holds_the_exact_hull(name, mv):
    P = _clouds()[name]
    h = _hull(name, P)
    s = h.simplified(max_vertices=mv, method="shift")
    assert np.all(s.contains(P))
    assert s.volume() >= h.volume() * (1 - 1e-9)
    if len(h.points) <= mv:
        assert s is h
        return
    if s.margin > h.margin * (1 + 1e-6) + 1e-12:  # no gain in facets: the dilate result
        assert s.to_dict() == h.simplified(max_vertices=mv).to_dict()
        assert s._eq.shape[0] <= h._eq.shape[0]
        return
    # the facet planes come from a hull of mv vertices: at most 2 mv - 4 distinct planes
    planes = np.unique(np.round(s._eq, 9), axis=0)
    assert len(planes) <= max(2 * mv - 4, mv)
    assert s._eq.shape[0] < h._eq.shape[0]


@pytest.mark.parametrize("name", ["sphere", "helix", "gauss"])
def test_shift_grows_less_than_dilate(name):
    P = _clouds()[name]
    h = _hull(name, P)
    d = h.simplified(max_vertices=12)
    s = h.simplified(max_vertices=12, method="shift")
    assert s is not h
    assert s.volume() < d.volume()
    # every facet plane supports V (touches a vertex, none beyond) and lies at most delta, the
    # dilate method's margin growth, beyond the plane of conv(V') it came from
    delta = d.margin - h.margin
    A = (h.points - s._mu) @ s._U
    viol = (A @ s._eq[:, :-1].T + s._eq[:, -1]).max(axis=0)
    np.testing.assert_allclose(viol, 0.0, atol=1e-12)
    core = R.ConvexHull(d.points, d.margin)
    Ac = (core.points - s._mu) @ s._U
    gap = -(Ac @ s._eq[:, :-1].T + s._eq[:, -1]).max(axis=0)
    assert np.all(gap <= delta * (1 + 1e-6) + 1e-12)


@pytest.mark.parametrize("name", CLOUDS)
def test_shift_round_trip(name):
    P = _clouds()[name]
    s = _hull(name, P).simplified(max_vertices=10, method="shift")
    d = s.to_dict()
    back = R.from_dict(d)
    assert back.to_dict() == d
    assert np.all(back.contains(P))


def test_bad_method():
    with pytest.raises(ValueError, match="method"):
        R.ConvexHull(np.random.default_rng(3).normal(size=(30, 3))).simplified(8, method="x")
