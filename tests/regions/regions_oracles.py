"""Independent oracles for the region tests: parametric brute-force distances, examples."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize, nnls
from scipy.spatial import cKDTree

import pbd.regions as R


def examples() -> dict[str, R.Region]:
    """One non-trivial instance per region kind (k = 3 unless noted)."""
    box_a = R.Box([0.1, -0.2, 0.3], [0.3, -0.5, 0.2], [-0.4, -0.1, -0.2], [0.5, 0.3, 0.1])
    box_b = R.Box([0.4, 0.0, 0.3], [0.0, 0.0, 0.7], [-0.3, -0.3, -0.3], [0.3, 0.3, 0.3])
    rng = np.random.default_rng(5)
    pts = rng.normal(size=(40, 3)) * [0.5, 0.3, 0.2]
    ts = np.linspace(0, 1, 5)
    centers = np.column_stack([ts, np.sin(2 * ts), 0.2 * ts])
    covs = np.stack([np.diag([0.01, 0.004, 0.002]) * (1 + t) for t in ts])
    return {
        "hypercube": R.Hypercube([0.1, 0.2, -0.3], [-0.5, -0.1, 0.0], [0.2, 0.4, 0.3]),
        "hypercube5": R.Hypercube(np.zeros(5), -np.arange(1, 6) / 5, np.ones(5) / 3),
        "box": box_a,
        "cylinder": R.Cylinder(
            [0.1, 0.2, 0.3], [0.3, 0.2, 0.1], (0.3, 0.6), (0.5, 2.5), (-0.2, 0.4)
        ),
        "cylinder_full": R.Cylinder(
            [0, 0, 0.1], [1.0, 0.0, 0.0], (0.0, 0.4), (-math.pi, math.pi), (0.0, 0.3)
        ),
        "cylinder_wrap": R.Cylinder([0, 0, 0], [0, 0, 1.0], (0.1, 0.5), (5.5, 5.5 + 4.0), (0, 0.2)),
        "sphere": R.Sphere([0.1, 0.2, 0.3], [0.3, 0.2, 0.1], (0.3, 0.7), (0.3, 2.0), (0.4, 1.9)),
        "sphere_cap": R.Sphere(
            [0, 0, 0], [0.0, 0.5, 0.0], (0.0, 0.5), (-math.pi, math.pi), (0.0, 0.8)
        ),
        "cone": R.Cone([0.1, 0.2, 0.3], [0.3, 0.2, 0.1], (0.2, 0.7), (0.3, 2.0), (0.2, 0.6)),
        "cone_full": R.Cone(
            [0, 0, 0], [0.2, 0.0, 0.0], (0.0, 0.5), (-math.pi, math.pi), (0.0, 0.5)
        ),
        "convex_hull": R.ConvexHull(pts),
        "convex_hull_margin": R.ConvexHull(pts[:12], 0.05),
        "convex_hull_flat": R.ConvexHull(pts[:10] * [1, 1, 0], 0.03),
        "ellipsoid_sequence": R.EllipsoidSequence(ts, centers, covs, 3.0, 0.0),
        "ellipsoid_margin": R.EllipsoidSequence(ts, centers, covs, 2.0, 0.05),
        "union": R.Union([box_a, box_b]),
        "intersection": R.Intersection([box_a, R.Sphere([0.1, 0, 0.2], [0, 0, 0], (0, 0.45))]),
    }


# ------------------------------------------------------------------------ parametric maps
def _frame_map(region, f):
    def world(u):
        return region.frame.world(f(np.atleast_2d(u)))

    return world


def param_map(region, t=None):
    """``(map, bounds)``: the region as the image of a parameter box (for refinement)."""
    if isinstance(region, R.EllipsoidSequence):  # the core ellipsoid active at t
        i = int(region.index(t)[0])
        h, Qm, a = region.centers[i], region._Q[i], region._a[i]

        def f(u):
            u = np.atleast_2d(u)
            r, th, ph = u[:, 0], u[:, 1], u[:, 2]
            y = np.column_stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])
            return (y * r[:, None] * a) @ Qm.T + h

        return f, [(0.0, 1.0), (0.0, math.pi), (-math.pi, math.pi)]
    if isinstance(region, R.Box):
        b = list(zip(region.lower, region.upper, strict=True))
        return _frame_map(region, lambda u: u), b
    if isinstance(region, R.Cylinder):

        def f(u):
            return np.column_stack([u[:, 0] * np.cos(u[:, 1]), u[:, 0] * np.sin(u[:, 1]), u[:, 2]])

        return _frame_map(region, f), [region.radius, region.angle, region.height]
    if isinstance(region, R.Sphere):

        def f(u):
            r, th, ph = u[:, 0], u[:, 1], u[:, 2]
            return np.column_stack(
                [r * np.sin(th) * np.cos(ph), r * np.sin(th) * np.sin(ph), r * np.cos(th)]
            )

        return _frame_map(region, f), [region.radius, region.polar, region.angle]
    if isinstance(region, R.Cone):

        def f(u):
            z, th, ph = u[:, 0], u[:, 1], u[:, 2]
            rho = z * np.tan(th)
            return np.column_stack([rho * np.cos(ph), rho * np.sin(ph), z])

        return _frame_map(region, f), [region.height, region.polar, region.angle]
    if isinstance(region, R.Hypercube):
        return (lambda u: region.center + np.atleast_2d(u)), list(
            zip(region.lower, region.upper, strict=True)
        )
    raise TypeError(type(region))


def brute_distance(region, Q, n_seed=20_000, seed=0, t=None):
    """Distance by dense uniform samples, refined by bounded L-BFGS-B over the region's
    parameters where it has a parametric form (then exact up to the optimiser tolerance).

    For an ellipsoid sequence at time ``t`` this is the distance to the core ellipsoid.
    """
    kw = {} if t is None else {"t": t}
    S = region.sample(n_seed, np.random.default_rng(seed), **kw)
    d0 = cKDTree(S).query(Q)[0]
    try:
        fmap, bounds = param_map(region, t)
    except TypeError:
        return d0
    rng = np.random.default_rng(seed + 1)
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    U = rng.uniform(lo, hi, (3000, lo.size))
    tree = cKDTree(fmap(U))
    out = np.empty(len(Q))
    for i, q in enumerate(Q):
        _, js = tree.query(q, k=3)
        best = d0[i] if not isinstance(region, R.EllipsoidSequence) else np.inf
        for jj in np.atleast_1d(js):
            res = minimize(
                lambda u, q=q: float(np.sum((fmap(u)[0] - q) ** 2)),
                U[jj],
                method="L-BFGS-B",
                bounds=bounds,
            )
            best = min(best, math.sqrt(max(res.fun, 0.0)))
        out[i] = best
    return out


def hull_brute_distance(vertices, Q):
    """Distance to the hull of ``vertices`` as a non-negative least-squares problem:
    ``min |V^T w - q|`` with ``w >= 0`` and ``sum w = 1`` (the sum enforced by a heavy row)."""
    V = np.asarray(vertices, dtype=np.float64)
    heavy = 1e4
    A = np.vstack([V.T, heavy * np.ones(V.shape[0])])
    out = np.empty(len(Q))
    for i, q in enumerate(Q):
        w, _ = nnls(A, np.concatenate([q, [heavy]]), maxiter=10_000)
        out[i] = np.linalg.norm(w @ V - q)
    return out


def outside_points(region, n, rng, spread=0.6):
    """Random points around the region that it does not contain."""
    S = region.sample(max(4 * n, 200), rng)
    lo, hi = S.min(axis=0) - spread, S.max(axis=0) + spread
    X = rng.uniform(lo, hi, (20 * n, region.dim))
    X = X[~region.contains(X)]
    return X[:n]


def ball_offsets(n, k, eps, rng):
    """Random vectors of norm exactly eps (the hardest case) ``(n, k)``."""
    g = rng.normal(size=(n, k))
    return eps * g / np.linalg.norm(g, axis=1, keepdims=True)
