"""Sphere sector in R^3 (thesis §3.1.3, Eq. 3.28–3.31)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd._errors import ValidationError
from pbd.regions._common import (
    ANGLE_TOL,
    MAX_REACH,
    TWO_PI,
    SectorRegion,
    annular_sector_nearest,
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
    revolved_nearest,
    widen_arc,
    widen_fitted_arc,
)


def _sphere_area(r0, r1, width, p0, p1):
    """Boundary area of a sphere sector (broadcasts over parameter arrays)."""
    w = np.minimum(width, TWO_PI)
    dr2 = r1 * r1 - r0 * r0
    shells = w * (np.cos(p0) - np.cos(p1)) * (r1 * r1 + r0 * r0)
    cones = 0.5 * w * (np.sin(p0) + np.sin(p1)) * dr2
    sides = np.where(width >= TWO_PI, 0.0, (p1 - p0) * dr2)
    return shells + cones + sides


def _polar_azimuth(Y: NDArray[np.float64]):
    r = np.sqrt(np.einsum("ij,ij->i", Y, Y))
    rho = np.hypot(Y[:, 0], Y[:, 1])
    return r, rho, np.arctan2(rho, Y[:, 2]), np.arctan2(Y[:, 1], Y[:, 0])


def _tight(Y: NDArray[np.float64]):
    """Least-area ``(r0, r1, a0, width, p0, p1, area)`` around local points ``Y``.

    Radii and polar angles are the extreme values or their trivial alternatives (``r0 = 0``,
    ``p0 = 0``, ``p1 = pi``, full azimuth), whichever combination has the least area.
    """
    r, rho, theta, phi = _polar_azimuth(Y)
    r1 = float(r.max())
    pos = r > 0
    rmin = float(r.min())
    tmin = float(theta[pos].min()) if pos.any() else 0.0
    tmax = float(theta[pos].max()) if pos.any() else 0.0
    a0, width = covering_arc(phi[rho > 0])
    R0 = np.array([0.0, rmin])[:, None, None, None]
    P0 = np.array([0.0, tmin])[None, :, None, None]
    P1 = np.array([math.pi, tmax])[None, None, :, None]
    W = np.array([TWO_PI, width])[None, None, None, :]
    A = _sphere_area(R0, r1, W, P0, P1)
    i, j, k, m = np.unravel_index(int(np.argmin(A)), A.shape)
    aa = (-math.pi, a0)[m]
    return (
        float(R0.flat[i]),
        r1,
        aa,
        float(W.flat[m]),
        float(P0.flat[j]),
        float(P1.flat[k]),
        float(A.min()),
    )


class Sphere(SectorRegion):
    """Sphere sector with radius, azimuth and polar ranges (Eq. 3.28–3.31).

    With ``y = R^T (x - center)``, ``r = |y|``, azimuth ``phi = atan2(y1, y0)`` and polar
    angle ``theta = acos(y2 / r)`` (from local +z), a point is inside iff ``r0 <= r <= r1``,
    ``p0 <= theta <= p1`` and ``phi`` is on the arc ``[a0, a1]`` (mod 2 pi; ``a1 - a0 = 2 pi``
    is the full circle). Points on the local z axis count as on every azimuth arc, the centre
    (``r = 0``) is inside iff ``r0 = 0``.

    Parameters
    ----------
    center : array_like, shape (3,)
        Centre of the sphere (m).
    rotation : array_like, shape (3,)
        Rotation vector of the local frame (z: polar axis, x: azimuth 0).
    radius : (r0, r1)
        ``0 <= r0 <= r1`` (m).
    angle : (a0, a1)
        Azimuth range (rad), ``0 <= a1 - a0 <= 2 pi``.
    polar : (p0, p1)
        Polar range (rad), ``0 <= p0 <= p1 <= pi``.

    Notes
    -----
    ``distance`` / ``project`` are exact. The region is a planar annular sector (in the
    ``(z, rho)`` meridian half-plane) swept over the azimuth arc; the nearest point lies in the
    point's own meridian when its azimuth is on the arc, otherwise in the meridian of the
    circularly nearer arc end, where the planar closed form applies.
    """

    kind: ClassVar[str] = "sphere"
    ranges: ClassVar[tuple[str, str, str]] = ("radius", "angle", "polar")

    def __init__(
        self,
        center: ArrayLike,
        rotation: ArrayLike,
        radius: ArrayLike,
        angle: ArrayLike = (-math.pi, math.pi),
        polar: ArrayLike = (0.0, math.pi),
    ):
        self._set_frame(center, rotation)
        self.radius = pair(radius)
        self.polar = pair(polar)
        if not 0 <= self.radius[0] <= self.radius[1]:
            raise ValueError(f"sphere radius needs 0 <= r0 <= r1, got {self.radius}")
        if not 0 <= self.polar[0] <= self.polar[1] <= math.pi:
            raise ValueError(f"sphere polar needs 0 <= p0 <= p1 <= pi, got {self.polar}")
        self._set_angle(angle)

    def _inside(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        r0, r1 = self.radius
        p0, p1 = self.polar
        r2 = np.einsum("ij,ij->i", Y, Y)
        ok = (r2 >= r0 * r0) & (r2 <= r1 * r1)
        if p0 > 0 or p1 < math.pi:
            rho = np.hypot(Y[:, 0], Y[:, 1])
            theta = np.arctan2(rho, Y[:, 2])
            ok &= ((theta >= p0) & (theta <= p1)) | (r2 == 0)
        if not self._full:
            phi = np.arctan2(Y[:, 1], Y[:, 0])
            ok &= in_arc(phi, self.angle[0], self._width) | ((Y[:, 0] == 0) & (Y[:, 1] == 0))
        return ok

    def _nearest_local(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        r0, r1 = self.radius
        p0, p1 = self.polar

        def meridian(s, z):
            # in the (z, s) plane the angle from +z towards +s is the polar angle
            nz, ns = annular_sector_nearest(z, s, r0, r1, p0, p1 - p0)
            return ns, nz

        return revolved_nearest(Y, self.angle[0], self._width, meridian)

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        """Uniform in volume: ``r = cbrt(U(r0^3, r1^3))``, ``cos theta`` and ``phi`` uniform."""
        n = check_n(n)
        r0, r1 = self.radius
        r = np.cbrt(rng.uniform(r0**3, r1**3, n))
        cz = rng.uniform(math.cos(self.polar[1]), math.cos(self.polar[0]), n)
        sz = np.sqrt(np.clip(1.0 - cz * cz, 0.0, None))
        phi = self.angle[0] + rng.uniform(0.0, self._width, n)
        Y = np.column_stack([sz * np.cos(phi), sz * np.sin(phi), cz]) * r[:, None]
        return self.frame.world(Y)

    @classmethod
    def fit(
        cls,
        points: ArrayLike,
        *,
        max_points: int = 1000,
        n_random_starts: int = 6,
        random_state: int = 0,
        **opts: Any,
    ) -> Sphere:
        """Minimal-surface-area sphere sector holding ``points`` ``(n, 3)`` (§3.1.3, §4.2.4).

        Optimises the orientation (absolute rotation vector) and the centre, 6 parameters,
        with screened multistart Nelder–Mead then Powell. Starts: the three principal frames
        about the centroid; the algebraic least-squares sphere centre and points backed off
        along each principal axis, each with the polar axis pointing into the points; and
        ``n_random_starts`` random orientations (seeded by ``random_state``). This is a local
        search: for thick, narrow sectors it may end above the global minimum. The centre stays
        within ``MAX_REACH`` (10) data extents of the centroid. The objective
        uses at most ``max_points`` points; the final parameters are tight around all points.
        Option ``search`` sets the optimiser's effort (see
        :func:`~pbd.regions._common.multistart_minimize`).
        """
        P, mu, S, scale = fit_sample(points, max_points, random_state)
        starts = [np.concatenate([canonical_rotvec(R0), np.zeros(3)]) for R0 in pca_frames(S)]
        # Sector centres usually lie behind the point mass: try the algebraic least-squares
        # sphere centre and points backed off along each principal axis, each with the polar
        # axis pointing from the centre into the points.
        A = np.column_stack([2 * S, np.ones(len(S))])
        sol, *_ = np.linalg.lstsq(A, np.einsum("ij,ij->i", S, S), rcond=None)
        centers = []
        if np.all(np.isfinite(sol)) and np.linalg.norm(sol[:3]) < MAX_REACH * scale:
            centers.append(sol[:3])
        for R0 in pca_frames(S):
            centers += [1.5 * scale * R0[:, 2], -1.5 * scale * R0[:, 2]]
        for c in centers:
            n = float(np.linalg.norm(c))
            if n > 1e-9 * scale:
                R0 = frame_towards(-c / n)
                starts.append(np.concatenate([canonical_rotvec(R0), c / scale]))

        rng = np.random.default_rng(random_state)
        for rv in Rotation.random(n_random_starts, random_state=rng).as_rotvec():
            for c in [np.zeros(3), *centers[:1]]:
                starts.append(np.concatenate([rv, c / scale]))

        frame = fit_origin_frame(_tight, S, mu, scale, starts, opts.get("search"))
        r0, r1, a0, w, p0, p1, _ = _tight(frame.local(P))
        tol = fit_tol(P)
        a0, w = widen_fitted_arc(a0, w)
        return cls(
            frame.center,
            frame.rotvec,
            (max(r0 - tol, 0.0), r1 + tol),
            (a0, a0 + w),
            (max(p0 - ANGLE_TOL, 0.0), min(p1 + ANGLE_TOL, math.pi)),
        )

    def enlarge(self, eps: float) -> Sphere:
        """A sphere sector holding every ``eps``-ball centred in this one.

        ``r1 + eps`` and ``r0 - eps`` (clipped at 0). If ``r0 > eps`` a ball around a region
        point subtends at most ``delta = asin(eps / r0)`` from the centre, so the polar range
        widens by ``delta`` (clipped to ``[0, pi]``) and a partial azimuth arc by
        ``asin(sin(delta) / min(sin p0, sin p1))`` per end (full circle if that minimum is not
        above ``sin(delta)``, i.e. the sector reaches a pole). If ``r0 <= eps`` the result is
        the full ball of radius ``r1 + eps``.
        """
        eps = check_eps(eps)
        r0, r1 = self.radius
        p0, p1 = self.polar
        a0, a1 = self.angle
        if eps == 0:
            return Sphere(self.center, self.rotation, self.radius, self.angle, self.polar)
        if r0 <= eps:
            return Sphere(
                self.center, self.rotation, (0.0, r1 + eps), (-math.pi, math.pi), (0.0, math.pi)
            )
        delta = math.asin(eps / r0)
        if not self._full:
            smin = min(math.sin(p0), math.sin(p1))
            da = math.asin(math.sin(delta) / smin) if smin > math.sin(delta) else None
            a0, a1 = widen_arc(a0, a1, da)
        return Sphere(
            self.center,
            self.rotation,
            (r0 - eps, r1 + eps),
            (a0, a1),
            (max(p0 - delta, 0.0), min(p1 + delta, math.pi)),
        )

    def surface_area(self) -> float:
        return float(_sphere_area(*self.radius, self._width, *self.polar))

    def volume(self) -> float:
        r0, r1 = self.radius
        p0, p1 = self.polar
        return self._width * (math.cos(p0) - math.cos(p1)) * (r1**3 - r0**3) / 3.0

    @classmethod
    def _parse_ranges(cls, d: dict[str, Any], path: str) -> tuple[tuple[float, float], ...]:
        radius = as_nonneg_range(d["radius"], f"{path}.radius", ("r0", "r1"))
        angle = as_angle_range(d["angle"], f"{path}.angle")
        polar = as_range(d["polar"], f"{path}.polar", ("p0", "p1"))
        if polar[0] < 0 or polar[1] > math.pi:
            raise ValidationError("polar range must lie in [0, pi]", where=f"{path}.polar")
        return radius, angle, polar
