"""ConvexHull.project: nearest point of the dilated hull (§3.4.1), every rank up to 3."""

from __future__ import annotations

import numpy as np
import pytest
from regions_oracles import hull_brute_distance

import pbd.regions as R


def _cases():
    rng = np.random.default_rng(21)
    P = rng.normal(size=(40, 3)) * [0.5, 0.3, 0.2]
    return {
        "full": R.ConvexHull(P),
        "full_margin": R.ConvexHull(P[:12], 0.05),
        "flat": R.ConvexHull(P[:10] * [1, 1, 0], 0.03),
        "line": R.ConvexHull(np.outer(np.linspace(-1, 1, 5), [0.3, 0.2, 0.1]), 0.02),
        "point": R.ConvexHull(np.ones((1, 3)), 0.1),
        "square": R.ConvexHull(rng.normal(size=(12, 2)), 0.0),
    }


@pytest.mark.parametrize("name", sorted(_cases()))
def test_project_is_nearest_region_point(name):
    h = _cases()[name]
    rng = np.random.default_rng(22)
    X = np.vstack([rng.normal(size=(200, h.dim)), h.sample(50, rng)])
    Y = h.project(X)
    d = h.distance(X)
    assert Y.shape == X.shape
    assert np.all(h.distance(Y) <= 1e-9)
    np.testing.assert_allclose(np.linalg.norm(Y - X, axis=1), d, rtol=0, atol=1e-9)
    inside = h.contains(X)
    np.testing.assert_array_equal(Y[inside], X[inside])
    # the exact distance to the dilation (QP oracle) is the distance moved
    true = np.maximum(hull_brute_distance(h.points, X[:40]) - h.margin, 0.0)
    np.testing.assert_allclose(np.linalg.norm(Y[:40] - X[:40], axis=1), true, atol=1e-6)


def test_project_cube_faces_edges_vertices():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    h = R.ConvexHull(cube, 0.1)
    X = np.array([[0.5, 0.5, 2.0], [2.0, 2.0, 0.5], [2.0, -1.0, 3.0], [0.5, 0.5, 0.5]])
    s = 0.1 / np.sqrt(2)
    t = 0.1 / np.sqrt(6)  # vertex (1, 0, 1), direction (1, -1, 2)
    want = np.array([[0.5, 0.5, 1.1], [1 + s, 1 + s, 0.5], [1 + t, -t, 1 + 2 * t], [0.5, 0.5, 0.5]])
    np.testing.assert_allclose(h.project(X), want, atol=1e-12)


def test_project_rank4_not_implemented():
    h = R.ConvexHull(np.random.default_rng(23).normal(size=(30, 4)), 0.01)
    assert not h.projectable
    with pytest.raises(NotImplementedError):
        h.project(np.zeros((1, 4)))
