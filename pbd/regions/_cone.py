"""Cone sector in R^3 (thesis §3.1.3, Eq. 3.32–3.35)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd._errors import ValidationError
from pbd.regions._common import (
    ANGLE_TOL,
    TWO_PI,
    Frame,
    SectorRegion,
    as_angle_range,
    as_nonneg_range,
    as_range,
    canonical_rotvec,
    check_eps,
    check_n,
    covering_arc,
    fit_origin_frame,
    fit_sample,
    fit_tol,
    frame_towards,
    in_arc,
    pair,
    pca_frames,
    polygon_nearest,
    revolved_nearest,
    widen_arc,
    widen_fitted_arc,
)

_MAX_POLAR = math.pi / 2 - 1e-9


def _cone_area(h0, h1, width, p0, p1):
    """Boundary area of a cone sector (broadcasts over parameter arrays)."""
    w = np.minimum(width, TWO_PI)
    t0, t1 = np.tan(p0), np.tan(p1)
    dh2 = h1 * h1 - h0 * h0
    caps = 0.5 * w * (t1 * t1 - t0 * t0) * (h1 * h1 + h0 * h0)
    mantles = 0.5 * w * dh2 * (t0 / np.cos(p0) + t1 / np.cos(p1))
    sides = np.where(width >= TWO_PI, 0.0, (t1 - t0) * dh2)
    return caps + mantles + sides


def _tight(Y: NDArray[np.float64]):
    """Least-area ``(h0, h1, a0, width, p0, p1, area)`` around local points, or ``area = inf``
    when a point is not strictly in front of the apex."""
    z = Y[:, 2]
    rho = np.hypot(Y[:, 0], Y[:, 1])
    zmin = float(z.min())
    theta = np.arctan2(rho, z)
    tmax = float(theta.max())
    if zmin <= 0 or tmax >= _MAX_POLAR:
        # Infeasible frame: a large value growing with the violation keeps the simplex away.
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e12 * (1 + max(-zmin, 0) + max(tmax, 0)))
    h1 = float(z.max())
    tmin = float(theta.min())
    a0, width = covering_arc(np.arctan2(Y[rho > 0, 1], Y[rho > 0, 0]))
    H0 = np.array([0.0, zmin])[:, None, None]
    P0 = np.array([0.0, tmin])[None, :, None]
    W = np.array([TWO_PI, width])[None, None, :]
    A = _cone_area(H0, h1, W, P0, tmax)
    i, j, m = np.unravel_index(int(np.argmin(A)), A.shape)
    aa = (-math.pi, a0)[m]
    return (float(H0.flat[i]), h1, aa, float(W.flat[m]), float(P0.flat[j]), tmax, float(A.min()))


class Cone(SectorRegion):
    """Cone sector with height, azimuth and polar ranges, apex at ``center`` (Eq. 3.32–3.35).

    With ``y = R^T (x - center)``, ``rho = hypot(y0, y1)``, azimuth ``phi = atan2(y1, y0)`` and the
    angle from the axis ``theta = atan2(rho, y2)``, a point is inside iff ``h0 <= y2 <= h1``,
    ``p0 <= theta <= p1`` and ``phi`` is on the arc ``[a0, a1]`` (mod 2 pi). Points on the axis
    count as on every arc; the apex is inside iff ``h0 = 0``.

    Parameters
    ----------
    center : array_like, shape (3,)
        Apex (m).
    rotation : array_like, shape (3,)
        Rotation vector of the local frame; local +z is the cone axis, local x azimuth 0.
    height : (h0, h1)
        Along the axis from the apex, ``0 <= h0 <= h1`` (m).
    angle : (a0, a1)
        Azimuth range (rad), ``0 <= a1 - a0 <= 2 pi``.
    polar : (p0, p1)
        Angle from the axis (rad), ``0 <= p0 <= p1 < pi / 2``.

    Notes
    -----
    ``distance`` / ``project`` are exact: in a meridian half-plane the region is a convex
    quadrilateral (a triangle if ``h0 = 0``), and as for the sphere sector the nearest point
    lies in the point's own meridian (azimuth on the arc) or in that of the nearer arc end.
    """

    kind: ClassVar[str] = "cone"
    ranges: ClassVar[tuple[str, str, str]] = ("height", "angle", "polar")

    def __init__(
        self,
        center: ArrayLike,
        rotation: ArrayLike,
        height: ArrayLike,
        angle: ArrayLike = (-math.pi, math.pi),
        polar: ArrayLike = (0.0, math.pi / 4),
    ):
        self._set_frame(center, rotation)
        self.height = pair(height)
        self.polar = pair(polar)
        if not 0 <= self.height[0] <= self.height[1]:
            raise ValueError(f"cone height needs 0 <= h0 <= h1, got {self.height}")
        if not 0 <= self.polar[0] <= self.polar[1] < math.pi / 2:
            raise ValueError(f"cone polar needs 0 <= p0 <= p1 < pi/2, got {self.polar}")
        self._set_angle(angle)
        h0, h1 = self.height
        t0, t1 = (math.tan(p) for p in self.polar)
        self._t2 = (t0 * t0, t1 * t1)
        # meridian quadrilateral in (s, z), counter-clockwise
        self._quad = np.array([[h0 * t0, h0], [h0 * t1, h0], [h1 * t1, h1], [h1 * t0, h1]])

    def _inside(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        h0, h1 = self.height
        z = Y[:, 2]
        rho2 = Y[:, 0] * Y[:, 0] + Y[:, 1] * Y[:, 1]
        z2 = z * z
        # tan form of p0 <= theta <= p1 (z >= h0 >= 0): no trigonometry on the hot path
        ok = (z >= h0) & (z <= h1) & (rho2 <= z2 * self._t2[1])
        if self.polar[0] > 0:
            ok &= rho2 >= z2 * self._t2[0]
        if not self._full:
            phi = np.arctan2(Y[:, 1], Y[:, 0])
            ok &= in_arc(phi, self.angle[0], self._width) | (rho2 == 0)
        return ok

    def _nearest_local(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        def meridian(s, z):
            return polygon_nearest(s, z, self._quad)[:2]

        return revolved_nearest(Y, self.angle[0], self._width, meridian)

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        """Uniform in volume: the cross-section grows with ``z^2`` so ``z = cbrt(U(h0^3, h1^3))``;
        at height ``z`` the radius is ``sqrt(U((z tan p0)^2, (z tan p1)^2))``; azimuth uniform."""
        n = check_n(n)
        h0, h1 = self.height
        z = np.cbrt(rng.uniform(h0**3, h1**3, n))
        t0s, t1s = self._t2
        rho = z * np.sqrt(rng.uniform(t0s, t1s, n))
        phi = self.angle[0] + rng.uniform(0.0, self._width, n)
        return self.frame.world(np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z]))

    @classmethod
    def fit(
        cls,
        points: ArrayLike,
        *,
        max_points: int = 1000,
        n_random_starts: int = 4,
        random_state: int = 0,
        **opts: Any,
    ) -> Cone:
        """Minimal-surface-area cone sector holding ``points`` ``(n, 3)`` (§3.1.3, §4.2.4).

        Optimises the orientation (absolute rotation vector) and the apex, 6 parameters, with
        screened multistart Nelder–Mead then Powell. Starts: apexes backed off from the
        centroid along each principal axis (both signs, two distances) with the axis pointing
        into the points, plus random axis directions (``n_random_starts``, seeded by
        ``random_state``). Frames in which a point is not strictly in front of the apex, or at
        a polar angle >= pi/2, are infeasible, and the apex stays within ``MAX_REACH`` (10) data
        extents of the centroid. The final parameters are tight around all
        points (a local search, like the other fits).
        Option ``search`` sets the optimiser's effort (see
        :func:`~pbd.regions._common.multistart_minimize`).
        """
        P, mu, S, scale = fit_sample(points, max_points, random_state)
        rng = np.random.default_rng(random_state)
        dirs = [sign * R0[:, 2] for R0 in pca_frames(S) for sign in (1.0, -1.0)]
        dirs += list(Rotation.random(n_random_starts, random_state=rng).apply([0.0, 0.0, 1.0]))
        starts = []
        for d in dirs:
            reach = float(np.max(-(S @ d))) + 1e-3 * scale  # the apex must lie behind every point
            for k in (1.0, 3.0):  # both well inside MAX_REACH
                apex = -d * (reach + k * scale)
                starts.append(np.concatenate([canonical_rotvec(frame_towards(d)), apex / scale]))

        frame = fit_origin_frame(_tight, S, mu, scale, starts, opts.get("search"))
        rotvec = frame.rotvec
        h0, h1, a0, w, p0, p1, area = _tight(frame.local(P))
        if area >= 1e12:  # the subset optimum misses some point: back off along the axis
            axis = frame.R[:, 2]
            back = float(np.max(-(P - frame.center) @ axis)) + 1e-3 * scale
            frame = Frame(frame.center - axis * (back + scale), rotvec)
            h0, h1, a0, w, p0, p1, area = _tight(frame.local(P))
        tol = fit_tol(P)
        a0, w = widen_fitted_arc(a0, w)
        return cls(
            frame.center,
            rotvec,
            (max(h0 - tol, 0.0), h1 + tol),
            (a0, a0 + w),
            (max(p0 - ANGLE_TOL, 0.0), min(p1 + ANGLE_TOL, _MAX_POLAR)),
        )

    def enlarge(self, eps: float) -> Cone:
        """A cone sector holding every ``eps``-ball centred in this one (conservative).

        The apex moves back along the axis by ``d``: ``d = max(eps / sin p1, eps - h0)``, since a
        convex cone of half-angle ``p1`` dilated by eps lies in the same cone with its apex
        ``eps / sin p1`` further back (for ``p1 < 1e-3`` rad, ``d = max(eps - h0, 0) + eps`` and
        ``p1`` grows to ``atan((h1 tan p1 + eps) / (h0 + d - eps))``). Heights become
        ``h0 - eps + d`` and ``h1 + eps + d``. A positive ``p0`` shrinks to
        ``atan(h0 tan p0 / (h0 + d)) - asin(eps / (h0 + d))`` (clipped at 0) and a partial arc
        widens by ``asin(eps / (h0 tan p0))`` per end, or becomes the full circle when
        ``h0 tan p0 <= eps``.
        """
        eps = check_eps(eps)
        if eps == 0:
            return Cone(self.center, self.rotation, self.height, self.angle, self.polar)
        h0, h1 = self.height
        p0, p1 = self.polar
        a0, a1 = self.angle
        if p1 >= 1e-3:
            d = max(eps / math.sin(p1), eps - h0)
            p1n = p1
        else:
            d = max(eps - h0, 0.0) + eps
            p1n = math.atan((h1 * math.tan(p1) + eps) / (h0 + d - eps))
        p1n = min(p1n, _MAX_POLAR)
        p0n = 0.0
        if p0 > 0 and h0 + d > eps:
            p0n = max(math.atan(h0 * math.tan(p0) / (h0 + d)) - math.asin(eps / (h0 + d)), 0.0)
        if not self._full:
            rmin = h0 * math.tan(p0)
            a0, a1 = widen_arc(a0, a1, math.asin(eps / rmin) if rmin > eps else None)
        apex = self.center - d * self.frame.R[:, 2]
        return Cone(apex, self.rotation, (h0 - eps + d, h1 + eps + d), (a0, a1), (p0n, p1n))

    def surface_area(self) -> float:
        return float(_cone_area(*self.height, self._width, *self.polar))

    def volume(self) -> float:
        h0, h1 = self.height
        return self._width / 6.0 * (self._t2[1] - self._t2[0]) * (h1**3 - h0**3)

    @classmethod
    def _parse_ranges(cls, d: dict[str, Any], path: str) -> tuple[tuple[float, float], ...]:
        height = as_nonneg_range(d["height"], f"{path}.height", ("h0", "h1"))
        angle = as_angle_range(d["angle"], f"{path}.angle")
        polar = as_range(d["polar"], f"{path}.polar", ("p0", "p1"))
        if polar[0] < 0 or polar[1] >= math.pi / 2:
            raise ValidationError("polar range must lie in [0, pi/2)", where=f"{path}.polar")
        return height, angle, polar
