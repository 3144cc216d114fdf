"""from_dict validation, fit dispatch, composites and the ellipsoid sequence's time handling."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pbd
import pbd.regions as R


def _cyl(**over):
    d = {
        "type": "cylinder",
        "center": [0.0, 0.0, 0.0],
        "rotation": [0.0, 0.0, 0.0],
        "radius": [0.0, 0.1],
        "angle": [0.0, 6.283185307179586],
        "height": [0.0, 0.2],
    }
    d.update(over)
    return d


BAD = [
    ({"center": [0, 0, 0]}, "region.type", "missing"),
    ({"type": "blob"}, "region.type", "unknown region type"),
    ({"type": "eval('1')"}, "region.type", "unknown region type"),
    (_cyl(radius=[0.2, 0.1]), "region.radius", "r0 must be <= r1"),
    (_cyl(radius=[-0.1, 0.1]), "region.radius", "r0 must be >= 0"),
    (_cyl(angle=[0.0, 7.0]), "region.angle", "2*pi"),
    (_cyl(height=[1.0, 0.0]), "region.height", "h0 must be <= h1"),
    (_cyl(center=[0, 0]), "region.center", "3 numbers"),
    (_cyl(center="abc"), "region.center", "list of numbers"),
    (_cyl(rotation=[0, float("nan"), 0]), "region.rotation", "finite"),
    (_cyl(extra=1), "region.extra", "unknown key"),
    ({k: v for k, v in _cyl().items() if k != "height"}, "region.height", "missing"),
    (
        {"type": "hypercube", "center": [0, 0], "lower": [0, 1], "upper": [1, 0]},
        "region",
        "lower[1] must be <= upper[1]",
    ),
    (
        {"type": "hypercube", "center": [0, 0], "lower": [0], "upper": [1, 1]},
        "region.lower",
        "2 numbers",
    ),
    (
        {
            "type": "sphere",
            "center": [0, 0, 0],
            "rotation": [0, 0, 0],
            "radius": [0, 1],
            "angle": [0, 1],
            "polar": [0, 4],
        },
        "region.polar",
        "[0, pi]",
    ),
    (
        {
            "type": "cone",
            "center": [0, 0, 0],
            "rotation": [0, 0, 0],
            "height": [0, 1],
            "angle": [0, 1],
            "polar": [0, 1.6],
        },
        "region.polar",
        "pi/2",
    ),
    (
        {"type": "convex_hull", "points": [[0, 0, 0], [1, 0, 0]], "margin": 0.0},
        "region.points",
        "needs margin > 0",
    ),
    (
        {"type": "convex_hull", "points": [[0, 0, 0], [1, 0, 0]], "margin": -1.0},
        "region.margin",
        ">= 0",
    ),
    (
        {"type": "convex_hull", "points": [[0, 0, 0], [1, 0]], "margin": 0.1},
        "region.points",
        "equal-length",
    ),
    (
        {
            "type": "ellipsoid_sequence",
            "times": [0.0, 1.0],
            "centers": [[0, 0, 0], [1, 0, 0]],
            "covariances": [np.eye(3).tolist(), (-np.eye(3)).tolist()],
            "n_std": 3.0,
            "margin": 0.0,
        },
        "region.covariances[1]",
        "positive definite",
    ),
    (
        {
            "type": "ellipsoid_sequence",
            "times": [0.5, 0.2],
            "centers": [[0, 0, 0], [1, 0, 0]],
            "covariances": [np.eye(3).tolist()] * 2,
            "n_std": 3.0,
            "margin": 0.0,
        },
        "region.times",
        "increasing",
    ),
    ({"type": "union", "regions": []}, "region.regions", "non-empty"),
    (
        {"type": "union", "regions": [_cyl(), _cyl(radius=[0.3, 0.1])]},
        "region.regions[1].radius",
        "r0 must be <= r1",
    ),
    (
        {
            "type": "intersection",
            "regions": [_cyl(), {"type": "hypercube", "center": [0], "lower": [0], "upper": [1]}],
        },
        "region.regions",
        "equal dimension",
    ),
]


@pytest.mark.parametrize(("d", "where", "msg"), BAD, ids=[f"{i}" for i in range(len(BAD))])
def test_bad_dicts_raise_validation_error_naming_the_key(d, where, msg):
    with pytest.raises(pbd.ValidationError) as info:
        R.from_dict(d)
    assert info.value.where == where
    assert msg in info.value.message
    assert str(info.value).startswith(f"{where}: ")


def test_from_dict_path_prefix_and_good_dicts():
    with pytest.raises(pbd.ValidationError, match=r"^nodes\[0\]\.region\.radius: "):
        R.from_dict(_cyl(radius=[1, 0]), path="nodes[0].region")
    c = R.from_dict(_cyl())
    assert isinstance(c, R.Cylinder) and c.contains([[0.05, 0, 0.1]])[0]
    assert R.KINDS == (
        "hypercube",
        "box",
        "sphere",
        "cone",
        "cylinder",
        "convex_hull",
        "ellipsoid_sequence",
        "union",
        "intersection",
    )
    with pytest.raises(ValueError, match="unknown region kind"):
        R.fit("blob", np.zeros((3, 3)))


def test_cylinder_dict_semantics():
    # inside iff r0 <= hypot(y0, y1) <= r1, phi on [a0, a1] (wrapping), h0 <= y2 <= h1
    c = R.from_dict(
        _cyl(
            radius=[0.1, 0.2],
            angle=[3.0, 3.0 + 1.0],
            height=[-0.1, 0.1],
            rotation=[0.0, 0.0, math.pi / 2],
            center=[1.0, 0.0, 0.0],
        )
    )
    # local azimuth 3.3 rad, radius 0.15, height 0 -> world: rotate by +90 deg about z
    y = np.array([0.15 * math.cos(3.3), 0.15 * math.sin(3.3), 0.0])
    x = np.array([-y[1], y[0], y[2]]) + [1, 0, 0]
    assert c.contains(x)[0]
    y2 = np.array([0.15 * math.cos(2.9), 0.15 * math.sin(2.9), 0.0])
    assert not c.contains(np.array([-y2[1], y2[0], 0.0]) + [1, 0, 0])[0]
    full = R.from_dict(_cyl(angle=[-1.0, -1.0 + 2 * math.pi]))
    assert full.contains([[-0.05, -0.001, 0.1]])[0]


def test_sphere_and_cone_dict_semantics():
    s = R.Sphere([0, 0, 0], [0, 0, 0], (0.5, 1.0), (0.0, 1.0), (0.2, 0.6))
    th, ph, r = 0.4, 0.5, 0.7
    x = r * np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
    assert s.contains(x)[0] and not s.contains(x * [1, 1, -1])[0]
    k = R.Cone([0, 0, 0], [0, 0, 0], (0.5, 1.0), (-math.pi, math.pi), (0.1, 0.3))
    assert k.contains([[0.7 * math.tan(0.2), 0, 0.7]])[0]
    assert not k.contains([[0.7 * math.tan(0.05), 0, 0.7]])[0]
    assert not k.contains([[0.0, 0.0, 0.0]])[0]
    apex = R.Cone([0, 0, 0], [0, 0, 0], (0.0, 1.0), (0.0, 0.5), (0.1, 0.3))
    assert apex.contains([[0.0, 0.0, 0.0]])[0]


def test_union_and_intersection():
    a = R.Box([0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 1, 1])
    b = R.Sphere([2, 0.5, 0.5], [0, 0, 0], (0, 0.5))
    u = R.Union([a, b])
    X = np.random.default_rng(0).uniform(-1, 3, (2000, 3))
    np.testing.assert_array_equal(u.contains(X), a.contains(X) | b.contains(X))
    np.testing.assert_allclose(u.distance(X), np.minimum(a.distance(X), b.distance(X)))
    P = u.project(X)
    np.testing.assert_allclose(np.linalg.norm(P - X, axis=1), u.distance(X), atol=1e-12)
    assert u.volume() == pytest.approx(1 + 4 / 3 * math.pi * 0.125, rel=0.01)
    i = R.Intersection([a, R.Sphere([1, 1, 1], [0, 0, 0], (0, 1.0))])
    S = i.sample(2000, np.random.default_rng(1))
    assert i.contains(S).all()
    assert i.volume() == pytest.approx(math.pi / 6, rel=0.02)  # one octant of the unit ball
    assert np.all(i.distance(X) >= np.maximum(a.distance(X), 0))
    with pytest.raises(pbd.PbdError, match="empty"):
        R.Intersection([a, R.Sphere([5, 5, 5], [0, 0, 0], (0, 0.5))]).sample(
            10, np.random.default_rng(2)
        )
    with pytest.raises(ValueError, match="same dimension"):
        R.Union([a, R.Hypercube([0], [0], [1])])
    P = 0.3 * np.random.default_rng(3).normal(size=(200, 3)) + np.repeat(
        [[0, 0, 0], [4, 0, 0]], 100, 0
    )
    f = R.Union.fit(P, kind="box", n_parts=2)
    assert f.contains(P).all() and len(f.regions) == 2
    assert f.volume() < R.Box.fit(P).volume() / 2
    g = R.Intersection.fit(P[:100], kinds=("box", "sphere"))
    assert g.contains(P[:100]).all()


def _helix(n, rng):
    t = np.sort(rng.uniform(0, 1, n))
    X = np.column_stack([0.3 * np.cos(4 * t), 0.3 * np.sin(4 * t), 0.5 * t])
    return t, X + 0.01 * rng.normal(size=X.shape)


def test_ellipsoid_sequence_fit_follows_the_trajectory():
    rng = np.random.default_rng(4)
    t, X = _helix(400, rng)
    e = R.EllipsoidSequence.fit(X, t=t, n_components=6, n_times=40, random_state=0)
    assert e.contains(X, t=t).all()
    assert e.n_std == 3.0 and len(e.times) == 40
    truth = np.column_stack([0.3 * np.cos(4 * e.times), 0.3 * np.sin(4 * e.times), 0.5 * e.times])
    # GMR mean close to the trajectory (6 components over a 4-rad helix arc)
    assert np.median(np.linalg.norm(e.centers - truth, axis=1)) < 0.03
    # time-indexed: a training point is usually outside the ellipsoid of a distant time
    far = e.contains(X, t=np.mod(t + 0.5, 1.0))
    assert far.mean() < 0.2
    # same seed, same model
    e2 = R.EllipsoidSequence.fit(X, t=t, n_components=6, n_times=40, random_state=0)
    assert e2.to_dict() == e.to_dict()
    assert R.from_dict(e.to_dict()).to_dict() == e.to_dict()


def test_ellipsoid_sequence_time_index_and_union():
    ts = np.linspace(0, 1, 5)
    C = np.stack([np.eye(3) * 0.01] * 5)
    e = R.EllipsoidSequence(ts, np.column_stack([ts, 0 * ts, 0 * ts]), C)
    np.testing.assert_array_equal(
        e.index([0.0, 0.12, 0.13, 0.5, 0.99, 1.0, 2.0]), [0, 0, 1, 2, 4, 4, 4]
    )
    x = np.array([[0.5, 0.0, 0.0]])
    assert e.contains(x, t=0.5)[0] and not e.contains(x, t=0.0)[0] and e.contains(x)[0]
    d = e.distance(x, t=0.0)[0]
    assert d == pytest.approx(0.5 - 0.3, abs=1e-12)  # radius 3 sigma = 0.3
    X = np.random.default_rng(5).uniform(-0.5, 1.5, (300, 3))
    np.testing.assert_allclose(
        e.distance(X), np.min([e.distance(X, t=t) for t in ts], axis=0), atol=1e-12
    )
    with pytest.raises(ValueError, match="t must"):
        e.contains(X, t=np.zeros(7))
    with pytest.raises(ValueError, match="normalised"):
        R.EllipsoidSequence.fit(X, t=np.linspace(0, 2, 300))
