"""Strategy-graph metrics (thesis App. B.1, Eq. B.1–B.2).

* :func:`hausdorff_distance` / :func:`constraint_distance` — Eq. B.1. The Hausdorff distance
  ``max(sup_{r1 in R1} d(r1, R2), sup_{r2 in R2} d(r2, R1))`` is **estimated** from ``n`` uniform
  samples of each region, using each region's own ``distance``. The sample maximum approaches the
  supremum from below as ``n`` grows (for a region whose farthest points are corners, slowly:
  the gap shrinks roughly like ``n^(-1/k)``), so the estimate is a lower bound up to the accuracy
  of the region distances.
* :func:`path_model_distance` — Eq. B.2, the largest constraint distance of a sampled path to the
  model for a given planning-model-consistent segmentation (node time points), ∞ when the
  segmentation does not fit the model (Definition 5).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pbd.constraints import Constraint, WorldState
from pbd.graph._model import StrategyGraph
from pbd.regions import Region

__all__ = ["constraint_distance", "hausdorff_distance", "path_model_distance"]

# Type-specific dict keys that belong to the constraint's entities/function (B.1: "f_1 != f_2").
_FUNCTION_KEYS = ("type", "frames", "axis", "joints", "hand")


def hausdorff_distance(
    r1: Region, r2: Region, n: int = 2000, rng: np.random.Generator | None = None, **kw: Any
) -> float:
    """Sample estimate of the Hausdorff distance between two regions (Eq. B.1).

    Parameters
    ----------
    r1, r2 : Region
        Regions of the same dimension k.
    n : int
        Samples drawn from each region.
    rng : numpy.random.Generator, optional
        Source of randomness (default: ``default_rng(0)``, so the call is deterministic).
    **kw
        Passed to ``sample`` and ``distance`` (e.g. ``t`` for ellipsoid sequences).

    Returns
    -------
    float
        The estimate (same unit as the region coordinates); ``inf`` if the dimensions differ.
    """
    if r1.dim != r2.dim:
        return float("inf")
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    rng = np.random.default_rng(0) if rng is None else rng
    x1 = r1.sample(n, rng, **kw)
    x2 = r2.sample(n, rng, **kw)
    d12 = np.max(r2.distance(x1, **kw), initial=0.0)
    d21 = np.max(r1.distance(x2, **kw), initial=0.0)
    return float(max(d12, d21))


def constraint_distance(
    c1: Constraint,
    c2: Constraint,
    n: int = 2000,
    rng: np.random.Generator | None = None,
    **kw: Any,
) -> float:
    """Distance of two constraints (App. B.1, Eq. B.1).

    ``inf`` if the constraint functions differ (type, entity frames, axis, joints or hand);
    otherwise the Hausdorff distance of the regions, estimated by :func:`hausdorff_distance`.
    """
    d1, d2 = c1.to_dict(), c2.to_dict()
    if any(d1.get(k) != d2.get(k) for k in _FUNCTION_KEYS):
        return float("inf")
    return hausdorff_distance(c1.region, c2.region, n=n, rng=rng, **kw)


def _region_kw(c: Constraint, t_norm: np.ndarray) -> dict[str, Any]:
    # Ellipsoid sequences (Eq. 3.43) are indexed by the time normalised to the segment.
    return {"t": t_norm} if c.region.kind == "ellipsoid_sequence" else {}


def path_model_distance(
    states: WorldState,
    graph: StrategyGraph,
    node_times: Mapping[str, float],
    *,
    include_inactive: bool = False,
    atol: float = 1e-9,
) -> float:
    """Distance of a sampled path to a strategy graph (App. B.1, Eq. B.2).

    Parameters
    ----------
    states : WorldState
        The path sampled at ``n`` states; ``states.time`` ``(n,)`` (s) orders them.
    graph : StrategyGraph
        The model.
    node_times : mapping str -> float
        The segmentation: the time point t_i (s) of every node.
    include_inactive : bool
        Also measure constraints with ``active`` unset.
    atol : float
        Tolerance (s) of the temporal checks and of the arc time windows.

    Returns
    -------
    float
        ``max`` over node constraints at the state nearest to t_i and over arc constraints at
        every state with ``t_i <= t <= t_j``; ``inf`` if the segmentation has not one time per
        node or violates a node time interval (Eq. 3.49) or arc duration (Eq. 3.51); 0 for a
        model without (active) domain constraints.
    """
    if set(node_times) != {n.id for n in graph.nodes}:
        return float("inf")
    ti = {k: float(v) for k, v in node_times.items()}
    for nd in graph.nodes:
        if not nd.time[0] - atol <= ti[nd.id] <= nd.time[1] + atol:
            return float("inf")
    for a in graph.arcs:
        dt = ti[a.to_node] - ti[a.from_node]
        if not a.duration[0] - atol <= dt <= a.duration[1] + atol:
            return float("inf")
    t = np.asarray(states.time, dtype=np.float64)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"states.time must have shape (n,) with n >= 1, got {t.shape}")
    worst = 0.0

    def keep(c: Constraint) -> bool:
        return include_inactive or c.active

    for nd in graph.nodes:
        idx = int(np.argmin(np.abs(t - ti[nd.id])))
        for c in filter(keep, nd.constraints):
            d = c.distance(states, **_region_kw(c, np.zeros_like(t)))
            worst = max(worst, float(d[idx]))
    for a in graph.arcs:
        t0, t1 = ti[a.from_node], ti[a.to_node]
        mask = (t >= t0 - atol) & (t <= t1 + atol)
        if not mask.any():
            continue
        t_norm = np.clip((t - t0) / (t1 - t0), 0.0, 1.0) if t1 > t0 else np.zeros_like(t)
        for c in filter(keep, a.constraints):
            d = c.distance(states, **_region_kw(c, t_norm))
            worst = max(worst, float(np.max(d[mask])))
    return worst
