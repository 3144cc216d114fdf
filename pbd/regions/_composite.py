"""Unions and intersections of regions (needed for constraint tightening, thesis §4.7)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.regions._base import Region
from pbd.regions._common import MC_SAMPLES, MC_SEED, check_n
from pbd.regions._kinds import LEAF_KINDS
from pbd.spatial import check_points

_MAX_EMPTY_ROUNDS = 50


def _check_parts(regions: Sequence[Region], name: str) -> tuple[Region, ...]:
    parts = tuple(regions)
    if not parts:
        raise ValueError(f"{name} needs at least one region")
    if not all(isinstance(r, Region) for r in parts):
        raise TypeError(f"{name} parts must be Region instances")
    dims = {r.dim for r in parts}
    if len(dims) != 1:
        raise ValueError(f"{name} parts must have the same dimension, got {sorted(dims)}")
    return parts


class Union(Region):
    """Union of regions of equal dimension.

    ``contains`` / ``distance`` / ``project`` are exact (any / min / nearest part's projection,
    where every part has ``project``). ``sample`` is uniform on the union: a part is drawn with
    probability proportional to its volume, a point uniformly in it, and the point kept with
    probability ``1 / (number of parts holding it)``. ``volume`` is the Monte Carlo estimate
    ``sum_i V_i E_{x ~ U(R_i)}[1 / c(x)]`` with a fixed seed; ``surface_area`` is the sum of the
    parts' areas, an upper bound (exact when the parts' boundaries do not overlap others).
    Keyword arguments (e.g. ``t`` for ellipsoid sequences) are passed to every part.
    """

    kind: ClassVar[str] = "union"

    def __init__(self, regions: Sequence[Region]):
        self.regions = _check_parts(regions, "union")

    @property
    def dim(self) -> int:
        return self.regions[0].dim

    def contains(self, X: ArrayLike, **kw: Any) -> NDArray[np.bool_]:
        X = check_points(X, self.dim)
        out = np.zeros(X.shape[0], dtype=bool)
        for r in self.regions:
            out |= r.contains(X, **kw)
        return out

    def _coverage(self, X: NDArray, **kw: Any) -> NDArray[np.float64]:
        c = np.zeros(X.shape[0])
        for r in self.regions:
            c += r.contains(X, **kw)
        return c

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        X = check_points(X, self.dim)
        return np.min([r.distance(X, **kw) for r in self.regions], axis=0)

    def project(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        """Projection onto the nearest part ``(n, k)`` (exact if the parts' projections are)."""
        X = check_points(X, self.dim)
        D = np.array([r.distance(X, **kw) for r in self.regions])
        best = np.argmin(D, axis=0)
        out = X.copy()
        for i, r in enumerate(self.regions):
            sel = best == i
            if np.any(sel):
                out[sel] = r.project(X[sel], **kw)
        return out

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        n = check_n(n)
        vols = np.array([r.volume() for r in self.regions])
        if not vols.sum() > 0:
            raise PbdError("cannot sample a union of zero volume")
        p = vols / vols.sum()
        out, have = [], 0
        while have < n:
            b = max(64, 2 * (n - have))
            counts = rng.multinomial(b, p)
            X = np.vstack(
                [r.sample(c, rng, **kw) for r, c in zip(self.regions, counts, strict=True)]
            )
            X = X[rng.uniform(size=X.shape[0]) * self._coverage(X, **kw) <= 1.0]
            out.append(X)
            have += X.shape[0]
        X = np.vstack(out)
        return X[rng.permutation(X.shape[0])[:n]]

    @classmethod
    def fit(
        cls,
        points: ArrayLike,
        *,
        kind: str = "box",
        n_parts: int = 2,
        random_state: int = 0,
        **opts: Any,
    ) -> Union:
        """``n_parts`` regions of ``kind``, one per k-means cluster of ``points`` ``(n, k)``."""
        from sklearn.cluster import KMeans

        P = check_points(points)
        if kind not in LEAF_KINDS or kind == "ellipsoid_sequence":
            raise ValueError(f"union parts must be a time-independent leaf kind, got {kind!r}")
        n_parts = max(1, min(int(n_parts), P.shape[0]))
        labels = KMeans(n_parts, n_init=4, random_state=random_state).fit_predict(P)
        parts = [LEAF_KINDS[kind].fit(P[labels == j], **opts) for j in np.unique(labels)]
        return cls(parts)

    def enlarge(self, eps: float) -> Union:
        """Union of the enlarged parts (the dilation distributes over the union)."""
        return Union([r.enlarge(eps) for r in self.regions])

    def volume(self) -> float:
        rng = np.random.default_rng(MC_SEED)
        m = max(1000, MC_SAMPLES // len(self.regions))
        total = 0.0
        for r in self.regions:
            v = r.volume()
            if v > 0:
                total += v * float(np.mean(1.0 / self._coverage(r.sample(m, rng))))
        return total

    def surface_area(self) -> float:
        return float(sum(r.surface_area() for r in self.regions))

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.kind, "regions": [r.to_dict() for r in self.regions]}

    def __repr__(self) -> str:
        return f"Union({list(self.regions)})"


class Intersection(Region):
    """Intersection of regions of equal dimension.

    ``contains`` is exact. ``distance`` is the maximum of the parts' distances: 0 exactly
    inside, positive outside, continuous, but only a lower bound of the true distance (the
    exact one needs a projection onto the intersection). ``sample`` draws from the part of
    least volume and rejects points outside the others (uniform); ``volume`` is that part's
    volume times the accepted fraction of a fixed-seed Monte Carlo run; ``surface_area`` is the
    least part area, an upper bound when the parts are convex.
    """

    kind: ClassVar[str] = "intersection"

    def __init__(self, regions: Sequence[Region]):
        self.regions = _check_parts(regions, "intersection")

    @property
    def dim(self) -> int:
        return self.regions[0].dim

    def contains(self, X: ArrayLike, **kw: Any) -> NDArray[np.bool_]:
        X = check_points(X, self.dim)
        out = np.ones(X.shape[0], dtype=bool)
        for r in self.regions:
            out &= r.contains(X, **kw)
        return out

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        X = check_points(X, self.dim)
        return np.max([r.distance(X, **kw) for r in self.regions], axis=0)

    def _smallest(self) -> int:
        return int(np.argmin([r.volume() for r in self.regions]))

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        n = check_n(n)
        base = self.regions[self._smallest()]
        out, have, empty, b = [], 0, 0, max(256, 2 * n)
        while have < n:
            X = base.sample(b, rng, **kw)
            X = X[self.contains(X, **kw)]
            if X.shape[0] == 0:
                empty += 1
                if empty >= _MAX_EMPTY_ROUNDS:
                    raise PbdError(f"intersection looks empty: no sample in {empty * b} tries")
            out.append(X)
            have += X.shape[0]
        return np.vstack(out)[:n]

    @classmethod
    def fit(
        cls, points: ArrayLike, *, kinds: Sequence[str] = ("box", "cylinder", "sphere"), **opts: Any
    ) -> Intersection:
        """Intersection of the fits of ``kinds``: every part holds all points, so does it."""
        P = check_points(points)
        return cls([LEAF_KINDS[k].fit(P, **opts) for k in kinds])

    def enlarge(self, eps: float) -> Intersection:
        """Intersection of the enlarged parts, a superset of the dilated intersection."""
        return Intersection([r.enlarge(eps) for r in self.regions])

    def volume(self) -> float:
        i = self._smallest()
        base = self.regions[i]
        v = base.volume()
        if v == 0:
            return 0.0
        X = base.sample(MC_SAMPLES, np.random.default_rng(MC_SEED))
        return v * float(np.mean(self.contains(X)))

    def surface_area(self) -> float:
        return float(min(r.surface_area() for r in self.regions))

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.kind, "regions": [r.to_dict() for r in self.regions]}

    def __repr__(self) -> str:
        return f"Intersection({list(self.regions)})"
