"""Cone sector in R^3 (thesis §3.1.3, Eq. 3.32–3.35)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd._errors import ValidationError
from pbd.regions._base import Region
from pbd.regions._common import (
    FIT_RTOL,
    MAX_REACH,
    TWO_PI,
    Frame,
    as_angle_range,
    as_range,
    as_vector,
    canonical_rotvec,
    check_keys,
    check_n,
    covering_arc,
    floats,
    frame_towards,
    in_arc,
    multistart_minimize,
    pca_frames,
    polygon_nearest,
)
from pbd.regions._sphere import nearest_azimuth
from pbd.spatial import check_points, matrix_from_rotvec

_ANGLE_TOL = 1e-9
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


class Cone(Region):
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

    def __init__(
        self,
        center: ArrayLike,
        rotation: ArrayLike,
        height: ArrayLike,
        angle: ArrayLike = (-math.pi, math.pi),
        polar: ArrayLike = (0.0, math.pi / 4),
    ):
        self.frame = Frame(center, rotation)
        self.height = tuple(float(v) for v in np.reshape(height, 2))
        self.angle = tuple(float(v) for v in np.reshape(angle, 2))
        self.polar = tuple(float(v) for v in np.reshape(polar, 2))
        if not 0 <= self.height[0] <= self.height[1]:
            raise ValueError(f"cone height needs 0 <= h0 <= h1, got {self.height}")
        if not 0 <= self.polar[0] <= self.polar[1] < math.pi / 2:
            raise ValueError(f"cone polar needs 0 <= p0 <= p1 < pi/2, got {self.polar}")
        w = self.angle[1] - self.angle[0]
        if not 0 <= w <= TWO_PI * (1 + 1e-12):
            raise ValueError(f"cone angle needs 0 <= a1 - a0 <= 2 pi, got {self.angle}")
        self._width = min(w, TWO_PI)
        self._full = self._width >= TWO_PI
        self._cR = self.frame.center @ self.frame.R
        h0, h1 = self.height
        t0, t1 = (math.tan(p) for p in self.polar)
        self._t2 = (t0 * t0, t1 * t1)
        # meridian quadrilateral in (s, z), counter-clockwise
        self._quad = np.array([[h0 * t0, h0], [h0 * t1, h0], [h1 * t1, h1], [h1 * t0, h1]])

    @property
    def center(self) -> NDArray[np.float64]:
        return self.frame.center

    @property
    def rotation(self) -> NDArray[np.float64]:
        return self.frame.rotvec

    @property
    def dim(self) -> int:
        return 3

    def _local(self, X: ArrayLike) -> NDArray[np.float64]:
        Y = check_points(X, 3) @ self.frame.R
        Y -= self._cR
        return Y

    def contains(self, X: ArrayLike, **kw: Any) -> NDArray[np.bool_]:
        return self._inside(self._local(X))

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
        rho = np.hypot(Y[:, 0], Y[:, 1])
        phi = np.arctan2(Y[:, 1], Y[:, 0])
        astar = nearest_azimuth(phi, self.angle[0], self._width)
        s = rho * np.cos(phi - astar)
        ns, nz, _ = polygon_nearest(s, Y[:, 2], self._quad)
        return np.column_stack([ns * np.cos(astar), ns * np.sin(astar), nz])

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        Y = self._local(X)
        D = self._nearest_local(Y) - Y
        # exact zeros inside (the meridian round trip leaves ~1e-17)
        return np.where(self._inside(Y), 0.0, np.sqrt(np.einsum("ij,ij->i", D, D)))

    def project(self, X: ArrayLike) -> NDArray[np.float64]:
        """Nearest point of the region ``(n, 3)`` (exact)."""
        return self.frame.world(self._nearest_local(self._local(X)))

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
        """
        P = check_points(points, 3)
        if P.shape[0] == 0:
            raise ValueError("fit needs at least one point")
        mu = P.mean(axis=0)
        S = P - mu
        if S.shape[0] > max_points:
            S = S[np.random.default_rng(random_state).choice(S.shape[0], max_points, replace=False)]
        scale = float(np.abs(S).max()) or 1.0
        rng = np.random.default_rng(random_state)
        dirs = [sign * R0[:, 2] for R0 in pca_frames(S) for sign in (1.0, -1.0)]
        dirs += list(Rotation.random(n_random_starts, random_state=rng).apply([0.0, 0.0, 1.0]))
        starts = []
        for d in dirs:
            reach = float(np.max(-(S @ d))) + 1e-3 * scale  # the apex must lie behind every point
            for k in (1.0, 3.0):  # both well inside MAX_REACH
                apex = -d * (reach + k * scale)
                starts.append(np.concatenate([canonical_rotvec(frame_towards(d)), apex / scale]))

        def objective(x):
            reach = float(np.linalg.norm(x[3:]))
            if reach > MAX_REACH:  # keep the centre near the data (see MAX_REACH)
                return 1e12 * (1.0 + reach)
            return _tight((S - x[3:] * scale) @ matrix_from_rotvec(x[:3]))[-1]

        x = multistart_minimize(objective, starts, 0.1, keep=3)
        rotvec = canonical_rotvec(matrix_from_rotvec(x[:3]))
        frame = Frame(mu + x[3:] * scale, rotvec)
        h0, h1, a0, w, p0, p1, area = _tight(frame.local(P))
        if area >= 1e12:  # the subset optimum misses some point: back off along the axis
            axis = frame.R[:, 2]
            back = float(np.max(-(P - frame.center) @ axis)) + 1e-3 * scale
            frame = Frame(frame.center - axis * (back + scale), rotvec)
            h0, h1, a0, w, p0, p1, area = _tight(frame.local(P))
        tol = FIT_RTOL * (1.0 + np.abs(P).max())
        if w < TWO_PI:
            a0, w = a0 - _ANGLE_TOL, w + 2 * _ANGLE_TOL
            if w >= TWO_PI:
                a0, w = -math.pi, TWO_PI
        return cls(
            frame.center,
            rotvec,
            (max(h0 - tol, 0.0), h1 + tol),
            (a0, a0 + w),
            (max(p0 - _ANGLE_TOL, 0.0), min(p1 + _ANGLE_TOL, _MAX_POLAR)),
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
        eps = float(eps)
        if eps < 0:
            raise ValueError(f"eps must be >= 0, got {eps}")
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
            if rmin > eps:
                da = math.asin(eps / rmin)
                a0, a1 = a0 - da, a1 + da
                if a1 - a0 >= TWO_PI:
                    a0, a1 = -math.pi, math.pi
            else:
                a0, a1 = -math.pi, math.pi
        apex = self.center - d * self.frame.R[:, 2]
        return Cone(apex, self.rotation, (h0 - eps + d, h1 + eps + d), (a0, a1), (p0n, p1n))

    def surface_area(self) -> float:
        return float(_cone_area(*self.height, self._width, *self.polar))

    def volume(self) -> float:
        h0, h1 = self.height
        return self._width / 6.0 * (self._t2[1] - self._t2[0]) * (h1**3 - h0**3)

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": self.kind,
            "center": floats(self.center),
            "rotation": floats(self.rotation),
            "height": list(self.height),
            "angle": list(self.angle),
            "polar": list(self.polar),
        }

    @classmethod
    def _from_dict(cls, d: dict[str, Any], path: str) -> Cone:
        check_keys(d, ("center", "rotation", "height", "angle", "polar"), path)
        c = as_vector(d["center"], f"{path}.center", 3)
        r = as_vector(d["rotation"], f"{path}.rotation", 3)
        height = as_range(d["height"], f"{path}.height", ("h0", "h1"))
        if height[0] < 0:
            raise ValidationError("h0 must be >= 0", where=f"{path}.height")
        angle = as_angle_range(d["angle"], f"{path}.angle")
        polar = as_range(d["polar"], f"{path}.polar", ("p0", "p1"))
        if polar[0] < 0 or polar[1] >= math.pi / 2:
            raise ValidationError("polar range must lie in [0, pi/2)", where=f"{path}.polar")
        return cls(c, r, height, angle, polar)

    def __repr__(self) -> str:
        return f"Cone(height={self.height}, angle={self.angle}, polar={self.polar})"
