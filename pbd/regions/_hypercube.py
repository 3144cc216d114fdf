"""Axis-aligned hypercube in R^k (thesis §3.1.3, Eq. 3.23–3.26)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import ValidationError
from pbd.regions._base import Region
from pbd.regions._common import (
    Bounded,
    as_vector,
    check_bounds,
    check_eps,
    check_keys,
    check_n,
    fit_tol,
    floats,
    within,
)
from pbd.spatial import check_points


class Hypercube(Bounded, Region):
    """Axis-aligned box ``lower_i <= x_i - center_i <= upper_i`` in R^k (Eq. 3.23).

    Parameters
    ----------
    center, lower, upper : array_like, shape (k,)
        Reference point and per-axis offsets from it, ``lower <= upper`` elementwise (zero
        width is allowed: a flat or point-like region).

    Notes
    -----
    ``distance`` is exact (Eq. 3.24, clip then norm); ``project`` returns the clipped point.
    ``fit`` is Eq. 3.26 with the sign of the thesis's ``l_i`` corrected (``lower = min - c``).
    ``surface_area`` is the (k-1)-measure of the boundary, ``sum_i 2 prod_{j != i} w_j``.
    """

    kind: ClassVar[str] = "hypercube"

    def __init__(self, center: ArrayLike, lower: ArrayLike, upper: ArrayLike):
        self.center = np.array(center, dtype=np.float64).reshape(-1)
        self.lower = np.array(lower, dtype=np.float64).reshape(-1)
        self.upper = np.array(upper, dtype=np.float64).reshape(-1)
        k = self.center.size
        if self.lower.size != k or self.upper.size != k:
            raise ValueError(
                f"center, lower, upper must have equal length, got {k}, "
                f"{self.lower.size}, {self.upper.size}"
            )
        if np.any(self.lower > self.upper):
            raise ValueError("hypercube lower must be <= upper elementwise")
        self._lo = self.center + self.lower
        self._hi = self.center + self.upper

    @property
    def dim(self) -> int:
        return int(self.center.size)

    def contains(self, X: ArrayLike, **kw: Any) -> NDArray[np.bool_]:
        X = check_points(X, self.dim)
        return within(X, self._lo, self._hi)

    def project(self, X: ArrayLike) -> NDArray[np.float64]:
        """Nearest point of the region ``(n, k)`` (exact)."""
        X = check_points(X, self.dim)
        return np.clip(X, self._lo, self._hi)

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        X = check_points(X, self.dim)
        d = np.maximum(self._lo - X, 0.0)
        d += np.maximum(X - self._hi, 0.0)
        return np.sqrt(np.einsum("ij,ij->i", d, d))

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        n = check_n(n)
        return rng.uniform(self._lo, self._hi, size=(n, self.dim))

    @classmethod
    def fit(cls, points: ArrayLike, **opts: Any) -> Hypercube:
        """Axis-aligned bounding box of ``points`` ``(n, k)`` (Eq. 3.26), centred on its middle."""
        P = check_points(points)
        if P.shape[0] == 0:
            raise ValueError("fit needs at least one point")
        lo, hi = P.min(axis=0), P.max(axis=0)
        c = 0.5 * (lo + hi)
        tol = fit_tol(P)
        return cls(c, lo - c - tol, hi - c + tol)

    def enlarge(self, eps: float) -> Hypercube:
        """Offsets widened by ``eps`` per side: the least hypercube holding all eps-balls."""
        eps = check_eps(eps)
        return Hypercube(self.center, self.lower - eps, self.upper + eps)

    def surface_area(self) -> float:
        w = self.widths()
        k = w.size
        total = 0.0
        for i in range(k):
            total += 2.0 * float(np.prod(np.delete(w, i)))
        return total

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": self.kind,
            "center": floats(self.center),
            "lower": floats(self.lower),
            "upper": floats(self.upper),
        }

    @classmethod
    def _from_dict(cls, d: dict[str, Any], path: str) -> Hypercube:
        check_keys(d, ("center", "lower", "upper"), path)
        c = as_vector(d["center"], f"{path}.center")
        if c.size == 0:
            raise ValidationError("needs at least one dimension", where=f"{path}.center")
        lo = as_vector(d["lower"], f"{path}.lower", c.size)
        hi = as_vector(d["upper"], f"{path}.upper", c.size)
        check_bounds(lo, hi, path)
        return cls(c, lo, hi)

    def __repr__(self) -> str:
        return f"Hypercube(dim={self.dim}, widths={np.round(self.widths(), 6).tolist()})"
