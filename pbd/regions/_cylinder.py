"""Cylinder sector in R^3 (thesis §3.1.3, Eq. 3.36–3.39)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.regions._common import (
    MAX_REACH,
    TWO_PI,
    Frame,
    SectorRegion,
    annular_sector_nearest,
    as_angle_range,
    as_nonneg_range,
    as_range,
    canonical_rotvec,
    check_eps,
    check_n,
    covering_arc,
    fit_sample,
    fit_tol,
    in_arc,
    multistart_minimize,
    pair,
    pca_frames,
    rotate_small,
    widen_arc,
    widen_fitted_arc,
)


def _sector_area(r0, r1, width, H):
    """Boundary area of a cylinder sector (vectorised over parameter arrays)."""
    full = width >= TWO_PI
    w = np.minimum(width, TWO_PI)
    caps = w * (r1 * r1 - r0 * r0)
    mantles = w * (r1 + r0) * H
    sides = np.where(full, 0.0, 2.0 * (r1 - r0) * H)
    return caps + mantles + sides


def _tight(Y: NDArray[np.float64]) -> tuple[float, float, float, float, float, float, float]:
    """Least-area ``(r0, r1, a0, width, h0, h1, area)`` around local points ``Y`` ``(n, 3)``.

    Radii and heights are the extreme values; the inner radius is either the smallest radius
    or 0 and the angle either the smallest covering arc or the full circle, whichever gives the
    smaller area (the area is concave in ``r0``, so an end point of ``[0, min rho]`` wins).
    """
    rho = np.hypot(Y[:, 0], Y[:, 1])
    h0, h1 = float(Y[:, 2].min()), float(Y[:, 2].max())
    H = h1 - h0
    r1 = float(rho.max())
    rmin = float(rho.min())
    pos = rho > 0
    a0, width = covering_arc(np.arctan2(Y[pos, 1], Y[pos, 0]))
    best = None
    for r0 in (0.0, rmin):
        for aa, ww in ((-math.pi, TWO_PI), (a0, width)):
            area = float(_sector_area(r0, r1, ww, H))
            if best is None or area < best[-1]:
                best = (r0, r1, aa, ww, h0, h1, area)
    return best


class Cylinder(SectorRegion):
    """Cylinder sector with radius, angle and height ranges (Eq. 3.36–3.39).

    With local coordinates ``y = R^T (x - center)``, ``rho = hypot(y0, y1)`` and the azimuth
    ``phi = atan2(y1, y0)``, a point is inside iff ``r0 <= rho <= r1``, ``h0 <= y2 <= h1`` and
    ``phi`` lies on the arc from ``a0`` to ``a1`` (counter-clockwise, taken modulo 2 pi; points on
    the axis, ``rho = 0``, count as on every arc). The arc width ``a1 - a0`` is in ``[0, 2 pi]``
    and ``2 pi`` is the full circle.

    Parameters
    ----------
    center : array_like, shape (3,)
        A point on the axis (m); heights are measured from it along local +z.
    rotation : array_like, shape (3,)
        Rotation vector of the local frame; local z is the axis, local x is azimuth 0.
    radius : (r0, r1)
        ``0 <= r0 <= r1`` (m).
    angle : (a0, a1)
        Azimuth range (rad), ``0 <= a1 - a0 <= 2 pi``; ``a0`` may be any real.
    height : (h0, h1)
        ``h0 <= h1`` (m).

    Notes
    -----
    ``distance`` and ``project`` are exact: the region is the product of a planar annular
    sector and an interval, so the squared distance is the sum of the two squared distances,
    and the planar one has a closed form (radial clip on the arc, else the nearer radial edge).
    """

    kind: ClassVar[str] = "cylinder"
    ranges: ClassVar[tuple[str, str, str]] = ("radius", "angle", "height")

    def __init__(
        self,
        center: ArrayLike,
        rotation: ArrayLike,
        radius: ArrayLike,
        angle: ArrayLike = (-math.pi, math.pi),
        height: ArrayLike = (0.0, 0.0),
    ):
        self._set_frame(center, rotation)
        self.radius = pair(radius)
        self.height = pair(height)
        if not 0 <= self.radius[0] <= self.radius[1]:
            raise ValueError(f"cylinder radius needs 0 <= r0 <= r1, got {self.radius}")
        if self.height[0] > self.height[1]:
            raise ValueError(f"cylinder height needs h0 <= h1, got {self.height}")
        self._set_angle(angle)

    def _inside(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        r0, r1 = self.radius
        h0, h1 = self.height
        rho2 = Y[:, 0] * Y[:, 0] + Y[:, 1] * Y[:, 1]
        z = Y[:, 2]
        ok = (rho2 <= r1 * r1) & (z >= h0) & (z <= h1)
        if r0 > 0:
            ok &= rho2 >= r0 * r0
        if not self._full:
            phi = np.arctan2(Y[:, 1], Y[:, 0])
            ok &= in_arc(phi, self.angle[0], self._width) | (rho2 == 0)
        return ok

    def _nearest_local(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        r0, r1 = self.radius
        nu, nv = annular_sector_nearest(Y[:, 0], Y[:, 1], r0, r1, self.angle[0], self._width)
        return np.column_stack([nu, nv, np.clip(Y[:, 2], *self.height)])

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        Y = self._local(X)
        h0, h1 = self.height
        dz = np.maximum(h0 - Y[:, 2], 0.0) + np.maximum(Y[:, 2] - h1, 0.0)
        if self._full:
            r0, r1 = self.radius
            rho = np.hypot(Y[:, 0], Y[:, 1])
            dr = np.maximum(r0 - rho, 0.0) + np.maximum(rho - r1, 0.0)
            return np.hypot(dr, dz)
        r0, r1 = self.radius
        nu, nv = annular_sector_nearest(Y[:, 0], Y[:, 1], r0, r1, self.angle[0], self._width)
        d = np.sqrt((nu - Y[:, 0]) ** 2 + (nv - Y[:, 1]) ** 2 + dz * dz)
        return np.where(self._inside(Y), 0.0, d)

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        """Uniform in volume: ``rho = sqrt(U(r0^2, r1^2))``, ``phi``, ``z`` uniform."""
        n = check_n(n)
        r0, r1 = self.radius
        rho = np.sqrt(rng.uniform(r0 * r0, r1 * r1, n))
        phi = self.angle[0] + rng.uniform(0.0, self._width, n)
        z = rng.uniform(*self.height, n)
        return self.frame.world(np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z]))

    @classmethod
    def fit(
        cls, points: ArrayLike, *, max_points: int = 1000, random_state: int = 0, **opts: Any
    ) -> Cylinder:
        """Minimal-surface-area cylinder sector holding ``points`` ``(n, 3)`` (§3.1.3, §4.2.4).

        Optimised over the axis orientation (a rotation vector relative to the start frame)
        and the axis position (2 offsets across the axis), 5 parameters, with Nelder–Mead then
        Powell. Starts: each principal axis of the points as the cylinder axis, through the
        centroid and through the algebraic (Kasa) circle fit of the projected points. The axis
        stays within ``MAX_REACH`` (10) data extents of the centroid, so nearly flat data give a
        box-like sector of bounded radius rather than a degenerate huge one. The objective uses
        at most ``max_points`` points (hull vertices first); the final parameters are tight
        around all points, widened by a relative 1e-9. Option ``search`` sets the optimiser's
        effort (see :func:`~pbd.regions._common.multistart_minimize`).
        """
        P, mu, S, scale = fit_sample(points, max_points, random_state, hull_first=True)

        def frame_of(x, R0):
            R = rotate_small(R0, x[:3])
            return R, R[:, 0] * x[3] + R[:, 1] * x[4]

        def objective(x, R0):
            reach = math.hypot(x[3], x[4]) / scale
            if reach > MAX_REACH:  # keep the axis near the data (see MAX_REACH)
                return 1e12 * (1.0 + reach)
            R, c = frame_of(x, R0)
            return _tight((S - c) @ R)[-1]

        best = None
        for R0 in pca_frames(S):
            Y = S @ R0
            A = np.column_stack([2 * Y[:, 0], 2 * Y[:, 1], np.ones(len(Y))])
            sol, *_ = np.linalg.lstsq(A, Y[:, 0] ** 2 + Y[:, 1] ** 2, rcond=None)
            starts = [np.zeros(5), np.array([0, 0, 0, sol[0], sol[1]])]
            if not np.all(np.isfinite(starts[1])) or np.hypot(*sol[:2]) > MAX_REACH * scale:
                starts = starts[:1]
            x = multistart_minimize(
                lambda x, R0=R0: objective(x, R0), starts, 0.1, **dict(opts.get("search") or {})
            )
            f = objective(x, R0)
            if best is None or f < best[0]:
                best = (f, x, R0)
        R, c = frame_of(best[1], best[2])
        rotvec = canonical_rotvec(R)
        frame = Frame(mu + c, rotvec)
        r0, r1, a0, w, h0, h1, _ = _tight(frame.local(P))
        tol = fit_tol(P)
        a0, w = widen_fitted_arc(a0, w)
        return cls(
            frame.center, rotvec, (max(r0 - tol, 0.0), r1 + tol), (a0, a0 + w), (h0 - tol, h1 + tol)
        )

    def enlarge(self, eps: float) -> Cylinder:
        """A cylinder sector holding every ``eps``-ball centred in this one.

        ``r1 + eps``, ``h0 - eps``, ``h1 + eps``, ``r0 - eps`` clipped at 0; a partial arc widens
        by ``asin(eps / r0)`` on both ends (a point within eps of a region point at radius
        ``>= r0`` deviates by at most that angle) and becomes the full circle when
        ``r0 <= eps`` (then eps-balls around points near the axis reach every azimuth) or when
        the widened arc exceeds 2 pi.
        """
        eps = check_eps(eps)
        r0, r1 = self.radius
        a0, a1 = self.angle
        if not self._full and eps > 0:
            a0, a1 = widen_arc(a0, a1, math.asin(eps / r0) if r0 > eps else None)
        return Cylinder(
            self.center,
            self.rotation,
            (max(r0 - eps, 0.0), r1 + eps),
            (a0, a1),
            (self.height[0] - eps, self.height[1] + eps),
        )

    def surface_area(self) -> float:
        r0, r1 = self.radius
        return float(_sector_area(r0, r1, self._width, self.height[1] - self.height[0]))

    def volume(self) -> float:
        r0, r1 = self.radius
        return 0.5 * self._width * (r1 * r1 - r0 * r0) * (self.height[1] - self.height[0])

    @classmethod
    def _parse_ranges(cls, d: dict[str, Any], path: str) -> tuple[tuple[float, float], ...]:
        return (
            as_nonneg_range(d["radius"], f"{path}.radius", ("r0", "r1")),
            as_angle_range(d["angle"], f"{path}.angle"),
            as_range(d["height"], f"{path}.height", ("h0", "h1")),
        )
