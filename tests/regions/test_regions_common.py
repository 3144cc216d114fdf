"""Properties every region type must have (thesis §3.1.3 characteristics and §4.3.2)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from regions_oracles import (
    ball_offsets,
    brute_distance,
    examples,
    hull_brute_distance,
    outside_points,
)

import pbd.regions as R

EXAMPLES = examples()
NAMES = sorted(EXAMPLES)


@pytest.fixture(params=NAMES)
def named(request):
    return request.param, EXAMPLES[request.param]


def test_samples_are_inside_and_distance_zero(named):
    _, r = named
    rng = np.random.default_rng(1)
    S = r.sample(3000, rng)
    assert S.shape == (3000, r.dim)
    assert r.contains(S).all()
    assert np.all(r.distance(S) == 0.0)


def test_distance_positive_outside_and_matches_brute_force(named):
    name, r = named
    rng = np.random.default_rng(2)
    Q = outside_points(r, 25, rng)
    assert Q.shape[0] >= 20
    d = r.distance(Q)
    assert np.all(d > 0)
    if isinstance(r, R.Intersection):
        # documented lower bound: max of the parts' distances
        assert np.all(d <= brute_distance(r, Q, n_seed=100_000) + 1e-9)
        return
    if isinstance(r, R.Union):
        true = np.min([brute_distance(p, Q) for p in r.regions], axis=0)
    elif isinstance(r, R.ConvexHull):
        # distance to the dilated hull = distance to the hull minus the margin (exact QP)
        true = np.maximum(hull_brute_distance(r.points, Q) - r.margin, 0.0)
    elif isinstance(r, R.EllipsoidSequence):
        t = 0.6
        Q = outside_points(r, 25, rng)  # outside the union, hence outside at t
        d = r.distance(Q, t=t)
        true = np.maximum(brute_distance(r, Q, t=t) - r.margin, 0.0)
    else:
        true = brute_distance(r, Q)
    np.testing.assert_allclose(d, true, rtol=0.01, atol=1e-6)


def test_enlarge_contains_eps_balls(named):
    _, r = named
    rng = np.random.default_rng(3)
    eps = 0.07
    big = r.enlarge(eps)
    S = r.sample(2000, rng)
    if hasattr(r, "project"):  # boundary points are the hardest centres
        S = np.vstack([S, r.project(outside_points(r, 500, rng))])
    Z = S + ball_offsets(S.shape[0], r.dim, eps * (1 - 1e-9), rng)
    assert big.contains(Z).all()
    assert big.volume() >= r.volume()


def test_dict_round_trip(named):
    _, r = named
    d = r.to_dict()
    d2 = yaml.safe_load(yaml.safe_dump(d))
    assert d2 == d
    r2 = R.from_dict(d2)
    assert type(r2) is type(r)
    assert r2.to_dict() == d
    X = np.random.default_rng(4).uniform(-1.5, 1.5, (4000, r.dim))
    np.testing.assert_array_equal(r2.contains(X), r.contains(X))


def test_volume_matches_monte_carlo(named):
    name, r = named
    rng = np.random.default_rng(6)
    S = r.sample(2000, rng)
    lo, hi = S.min(axis=0) - 0.1, S.max(axis=0) + 0.1
    n = 400_000
    X = rng.uniform(lo, hi, (n, r.dim))
    if isinstance(r, R.EllipsoidSequence):
        # documented: the time average of the active ellipsoid's volume
        ps = [r.contains(X[i::5], t=t).mean() for i, t in enumerate(r.times)]
        p = float(np.mean(ps))
        n = n // 5
    else:
        p = r.contains(X).mean()
    mc = p * np.prod(hi - lo)
    se = np.prod(hi - lo) * np.sqrt(p * (1 - p) / n)
    assert abs(r.volume() - mc) <= 5 * se + 1e-3 * mc, (name, r.volume(), mc)


def test_fit_contains_training_points(named):
    name, r = named
    if name.startswith("hypercube5"):
        P = r.sample(300, np.random.default_rng(7))
        f = R.fit("hypercube", P)
    elif isinstance(r, R.EllipsoidSequence):
        rng = np.random.default_rng(7)
        t = np.sort(rng.uniform(0, 1, 300))
        P = r.sample(300, rng, t=t)
        f = R.EllipsoidSequence.fit(P, t=t, n_components=3, random_state=0)
        assert f.contains(P, t=t).all()
        return
    else:
        P = r.sample(300, np.random.default_rng(7))
        f = type(r).fit(P)
    assert f.contains(P).all()
    assert f.surface_area() > 0


def test_inputs_are_vectorised_and_checked(named):
    _, r = named
    x = r.sample(1, np.random.default_rng(8))[0]
    assert r.contains(x).shape == (1,)
    assert r.distance(x[None].repeat(3, 0)).shape == (3,)
    with pytest.raises(ValueError, match="shape"):
        r.contains(np.zeros((4, r.dim + 1)))
