"""Region groups: distance and nearest point for m regions of one kind in one vectorised call.

A planner checks a configuration against many constraints whose regions differ only in their
parameters. Stacking the parameters of m regions of one kind into arrays evaluates all of them
for n values ``(n, m, 3)`` with a handful of numpy calls instead of m Python calls. The formulas
are those of :mod:`pbd.regions` (box Eq. 3.27, sphere sector Eq. 3.28–3.31, cone sector
Eq. 3.32–3.35, cylinder sector Eq. 3.36–3.39, hypercube Eq. 3.23–3.24), written with per-region
parameter arrays; the tests check them against the region classes.

Convex hulls (Eq. 3.40–3.42) use :class:`HullGroup`: the facets of all full-rank 3-D hulls in
one batched product, the exact part only for the values outside; single-point hulls (rank 0)
are a distance each, in the same call. Regions of other kinds (ellipsoid sequences, composites)
use :class:`GenericGroup`, one call of the region's own methods per region.

At the planner's sizes (one configuration, tens of regions) numpy costs per call, and an
elementwise call on an ``(n, m, 3)`` array's components (inner loop of length 3) several
times more than on contiguous ``(n, m)`` components. :class:`~pbd.planning.CompiledConstraints`
therefore passes values component-major, ``(n, 3, m)``, to the ``*_cm`` methods, and tests the
inclusion of boxes, hypercubes and sphere, cylinder and cone sectors of any mix at once with
:class:`FramedInclusion` (one feature stack, one pair of comparisons).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from pbd.regions import Box, Cone, ConvexHull, Cylinder, Hypercube, Region, Sphere

TWO_PI = 2.0 * math.pi


def _in_arc(phi: NDArray, a0: NDArray, width: NDArray) -> NDArray[np.bool_]:
    return (np.mod(phi - a0, TWO_PI) <= width) | (width >= TWO_PI)


def _nearest_azimuth(phi: NDArray, a0: NDArray, width: NDArray) -> NDArray:
    d = np.mod(phi - a0, TWO_PI)
    inside = (d <= width) | (width >= TWO_PI)
    to_end = d - width
    to_start = TWO_PI - d
    return np.where(inside, phi, np.where(to_end < to_start, a0 + width, a0))


def _ray_nearest(u: NDArray, v: NDArray, a: NDArray, r0: NDArray, r1: NDArray):
    ca, sa = np.cos(a), np.sin(a)
    s = np.clip(u * ca + v * sa, r0, r1)
    return s * ca, s * sa


def _sector_nearest(u, v, r0, r1, a0, width):
    """Nearest point of planar annular sectors, parameters broadcast against ``(n, m)``."""
    rho = np.hypot(u, v)
    phi = np.arctan2(v, u)
    ok = _in_arc(phi, a0, width)
    rc = np.clip(rho, r0, r1)
    safe = np.where(rho > 0, rho, 1.0)
    scale = np.where(rho > 0, rc / safe, 0.0)
    zero = rho == 0
    nu = np.where(zero, r0 * np.cos(a0), u * scale)
    nv = np.where(zero, r0 * np.sin(a0), v * scale)
    if ok.all():
        return nu, nv
    pu, pv = _ray_nearest(u, v, a0, r0, r1)
    qu, qv = _ray_nearest(u, v, a0 + width, r0, r1)
    take_p = (pu - u) ** 2 + (pv - v) ** 2 <= (qu - u) ** 2 + (qv - v) ** 2
    su = np.where(take_p, pu, qu)
    sv = np.where(take_p, pv, qv)
    return np.where(ok, nu, su), np.where(ok, nv, sv)


class RegionGroup(ABC):
    """m regions of one kind; values ``V`` are ``(n, m, k)``."""

    @abstractmethod
    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distances ``(n, m)``; 0 inside."""

    @abstractmethod
    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Nearest region points ``(n, m, k)``."""

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Inclusion ``(n, m)`` (cheaper than the distance for most kinds)."""
        return self.distance(V) <= 0.0

    def within(self, V: NDArray[np.float64], tol: float) -> NDArray[np.bool_]:
        """``(n, m)``: distance at most ``tol`` (m or rad)."""
        return self.distance(V) <= tol

    # Component-major forms: values ``(n, k, m)`` (value j of region r at ``[:, :, r]``), as
    # :class:`~pbd.planning.CompiledConstraints` stacks them. On the planner's small arrays numpy
    # costs per call and per inner-loop run, and an inner axis of length k = 3 makes every
    # elementwise call several times slower than on contiguous ``(n, m)`` components.

    def contains_cm(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        """:meth:`contains` of component-major values ``(n, k, m)`` -> ``(n, m)``."""
        return self.contains(V.transpose(0, 2, 1))

    def within_cm(self, V: NDArray[np.float64], tol: float) -> NDArray[np.bool_]:
        """:meth:`within` of component-major values ``(n, k, m)`` -> ``(n, m)``."""
        return self.within(V.transpose(0, 2, 1), tol)

    def distance_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`distance` of component-major values ``(n, k, m)`` -> ``(n, m)``."""
        return self.distance(V.transpose(0, 2, 1))


class _FramedGroup(RegionGroup):
    """Regions in local frames ``y = R^T (x - c)``, computed as the regions do: ``x R - c R``.

    The component-major local values are three multiply-adds of ``(n, m)`` components with
    ``(3, 1, m)`` columns of R (``_Rc[i][j, 0, r] = R_r[i, j]``), ``(3, n, m)`` out.
    """

    def __init__(self, regions: Sequence[Box | Sphere | Cylinder]):
        self.R = np.stack([r.frame.R for r in regions])  # (m, 3, 3)
        self.cR = np.stack([r.frame.center @ r.frame.R for r in regions])  # (m, 3)
        self._Rc = tuple(np.ascontiguousarray(self.R[:, i, :].T)[:, None, :] for i in range(3))
        self._cRc = np.ascontiguousarray(self.cR.T)[:, None, :]

    def _rot_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """``x R`` of component-major values ``(n, 3, m)``, ``(3, n, m)``."""
        Y = V[:, 0] * self._Rc[0]
        Y += V[:, 1] * self._Rc[1]
        Y += V[:, 2] * self._Rc[2]
        return Y

    def _local_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Local values ``(3, n, m)`` of component-major values ``(n, 3, m)``."""
        Y = self._rot_cm(V)
        Y -= self._cRc
        return Y

    def _local(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Local values ``(n, m, 3)`` of values ``(n, m, 3)`` (the same numbers as _local_cm)."""
        return np.moveaxis(self._local_cm(V.transpose(0, 2, 1)), 0, -1)

    def _world(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.einsum("nmj,mij->nmi", Y + self.cR, self.R)

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self.contains_cm(V.transpose(0, 2, 1))

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.distance_cm(V.transpose(0, 2, 1))


class BoxGroup(_FramedGroup):
    """Oriented boxes (Eq. 3.27), tested as :class:`pbd.regions.Box`: ``x R`` against the
    bounds shifted by ``c R``."""

    def __init__(self, regions: Sequence[Box]):
        super().__init__(regions)
        self.lo = np.stack([r.lower for r in regions])
        self.hi = np.stack([r.upper for r in regions])
        self._loc = np.ascontiguousarray(np.stack([r._lo for r in regions]).T)[:, None, :]
        self._hic = np.ascontiguousarray(np.stack([r._hi for r in regions]).T)[:, None, :]

    def contains_cm(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        Y = self._rot_cm(V)
        ok = Y >= self._loc
        ok &= Y <= self._hic
        return np.logical_and.reduce(ok, axis=0)

    def distance_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._rot_cm(V)
        d = np.maximum(self._loc - Y, 0.0)
        d += np.maximum(Y - self._hic, 0.0)
        d *= d
        return np.sqrt(d[0] + d[1] + d[2])

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = np.clip(self._rot_cm(V.transpose(0, 2, 1)), self._loc, self._hic)
        return np.einsum("jnm,mij->nmi", Y, self.R)


class HypercubeGroup(RegionGroup):
    """Axis-aligned boxes of one dimension k (Eq. 3.23–3.24)."""

    def __init__(self, regions: Sequence[Hypercube]):
        self.lo = np.stack([r.center + r.lower for r in regions])
        self.hi = np.stack([r.center + r.upper for r in regions])
        self._loc, self._hic = np.ascontiguousarray(self.lo.T), np.ascontiguousarray(self.hi.T)

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return np.all((V >= self.lo) & (V <= self.hi), axis=-1)

    def contains_cm(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        ok = V >= self._loc
        ok &= V <= self._hic
        return np.logical_and.reduce(ok, axis=1)

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        d = np.maximum(self.lo - V, 0.0) + np.maximum(V - self.hi, 0.0)
        return np.sqrt(np.einsum("nmi,nmi->nm", d, d))

    def distance_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        d = np.maximum(self._loc - V, 0.0)
        d += np.maximum(V - self._hic, 0.0)
        return np.sqrt(np.einsum("nkm,nkm->nm", d, d))

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.clip(V, self.lo, self.hi)


class _SectorGroup(_FramedGroup):
    """Sphere or cylinder sectors: an azimuth arc plus two ranges in the local frame."""

    def _set_arc(self, regions: Sequence[Sphere | Cylinder]) -> None:
        self.r0 = np.array([r.radius[0] for r in regions])
        self.r1 = np.array([r.radius[1] for r in regions])
        self.a0 = np.array([r.angle[0] for r in regions])
        self.w = np.array([r._width for r in regions])
        self._r0s, self._r1s = self.r0 * self.r0, self.r1 * self.r1
        self._full = bool(np.all(self.w >= TWO_PI))
        # an infinite width makes the on-arc test true for full circles without a second mask
        self._warc = np.where(self.w >= TWO_PI, np.inf, self.w)

    def _on_arc(self, y0: NDArray, y1: NDArray, axis: NDArray) -> NDArray[np.bool_]:
        """Azimuth on the arc, or on the axis (``axis``: mask of ``y0 = y1 = 0``)."""
        on = np.mod(np.arctan2(y1, y0) - self.a0, TWO_PI) <= self._warc
        on |= axis
        return on

    @abstractmethod
    def _inside_cm(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Inclusion ``(n, m)`` of local values ``(3, n, m)``."""

    @abstractmethod
    def _nearest(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        """Nearest local region points ``(n, m, 3)`` of local values ``(n, m, 3)``."""

    def contains_cm(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._inside_cm(self._local_cm(V))

    def distance_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Yc = self._local_cm(V)
        Y = np.moveaxis(Yc, 0, -1)
        D = self._nearest(Y) - Y
        return np.where(self._inside_cm(Yc), 0.0, np.sqrt(np.einsum("nmi,nmi->nm", D, D)))

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Yc = self._local_cm(V.transpose(0, 2, 1))
        inside = self._inside_cm(Yc)
        return np.where(inside[..., None], V, self._world(self._nearest(np.moveaxis(Yc, 0, -1))))


class SphereGroup(_SectorGroup):
    """Sphere sectors (Eq. 3.28–3.31)."""

    def __init__(self, regions: Sequence[Sphere]):
        super().__init__(regions)
        self._set_arc(regions)
        self.p0 = np.array([r.polar[0] for r in regions])
        self.p1 = np.array([r.polar[1] for r in regions])
        self._polar = bool(np.any((self.p0 > 0) | (self.p1 < math.pi)))

    def _nearest(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        rho = np.hypot(Y[..., 0], Y[..., 1])
        phi = np.arctan2(Y[..., 1], Y[..., 0])
        astar = _nearest_azimuth(phi, self.a0, self.w)
        s = rho * np.cos(phi - astar)
        nz, ns = _sector_nearest(Y[..., 2], s, self.r0, self.r1, self.p0, self.p1 - self.p0)
        return np.stack([ns * np.cos(astar), ns * np.sin(astar), nz], axis=-1)

    def _inside_cm(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        y0, y1, z = Y
        r2 = np.einsum("inm,inm->nm", Y, Y)
        ok = r2 >= self._r0s
        ok &= r2 <= self._r1s
        if not (self._polar or not self._full):
            return ok
        rho = np.hypot(y0, y1)
        if self._polar:
            theta = np.arctan2(rho, z)
            pol = theta >= self.p0
            pol &= theta <= self.p1
            pol |= r2 == 0
            ok &= pol
        if not self._full:
            ok &= self._on_arc(y0, y1, rho == 0)
        return ok


class CylinderGroup(_SectorGroup):
    """Cylinder sectors (Eq. 3.36–3.39)."""

    def __init__(self, regions: Sequence[Cylinder]):
        super().__init__(regions)
        self._set_arc(regions)
        self.h0 = np.array([r.height[0] for r in regions])
        self.h1 = np.array([r.height[1] for r in regions])

    def _nearest(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        nu, nv = _sector_nearest(Y[..., 0], Y[..., 1], self.r0, self.r1, self.a0, self.w)
        return np.stack([nu, nv, np.clip(Y[..., 2], self.h0, self.h1)], axis=-1)

    def _inside_cm(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        y0, y1, z = Y
        rho2 = y0 * y0
        rho2 += y1 * y1
        ok = rho2 <= self._r1s
        ok &= rho2 >= self._r0s
        ok &= z >= self.h0
        ok &= z <= self.h1
        if not self._full:
            ok &= self._on_arc(y0, y1, rho2 == 0)
        return ok


class ConeGroup(_FramedGroup):
    """Cone sectors (Eq. 3.32–3.35), with the nearest point of :class:`pbd.regions.Cone`.

    The nearest point lies in the value's own meridian half-plane when its azimuth is on the arc,
    else in that of the circularly nearer arc end; there it is the nearest point of the region's
    meridian quadrilateral in ``(s, z)`` (a triangle if ``h0 = 0``, a segment or point when
    degenerate), ``s`` the signed distance from the axis. Every quadrilateral has four edges, so
    the edges of all m regions are ``(4, m, 1)`` parameter arrays and the 2-D part is the four
    clipped segment projections over ``(4, m, n)`` at once, with the inside and degeneracy tests
    of :func:`pbd.regions._common.polygon_nearest`.

    The local frames are one stacked ``matmul`` per call, which rounds as the regions' own
    ``X @ R`` does: a value on an axis (every azimuth equally near) then picks the same meridian
    as :meth:`pbd.regions.Cone.project`, and a value on the boundary is in or out alike.
    """

    def __init__(self, regions: Sequence[Cone]):
        super().__init__(regions)
        self.c = np.stack([r.frame.center for r in regions])[:, None, :]  # (m, 1, 3)
        self.cRm = self.cR[:, None, :]
        self.RT = np.ascontiguousarray(self.R.transpose(0, 2, 1))

        def col(values: Sequence[float]) -> NDArray[np.float64]:
            return np.array(values, dtype=np.float64).reshape(-1, 1)

        self.h0 = col([r.height[0] for r in regions])
        self.h1 = col([r.height[1] for r in regions])
        self.t0s = col([r._t2[0] for r in regions])  # tan^2 p0
        self.t1s = col([r._t2[1] for r in regions])  # tan^2 p1
        self.a0 = col([r.angle[0] for r in regions])
        self.w = col([r._width for r in regions])
        self.a1 = self.a0 + self.w
        # an infinite width makes the on-arc test true for full circles without a second mask
        self._warc = np.where(self.w >= TWO_PI, np.inf, self.w)
        Q = np.stack([r._quad for r in regions]).reshape(len(regions), 4, 2)  # (m, 4, 2) ccw
        x, y = Q[..., 0], Q[..., 1]
        ex, ey = np.roll(x, -1, axis=1) - x, np.roll(y, -1, axis=1) - y
        L2 = ex * ex + ey * ey
        area2 = np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
        extent = np.abs(Q).max(axis=(1, 2), initial=0.0)
        # degenerate (segment or point) sections have no interior, as in polygon_nearest
        self._solid = (area2 > 1e-14 * np.maximum(extent * extent, 1e-300)).reshape(-1, 1)
        tol = -1e-15 * np.maximum(L2, 1e-300)
        # zero-length edges have ex = ey = 0, so t = 0 / 1 = 0 (their start vertex)
        Ls = np.where(L2 > 0, L2, 1.0)
        # (4, m, 1): edge k of region j at [k, j], so one array op covers all four edges
        self._x0, self._y0, self._ex, self._ey, self._Ls, self._tol = (
            np.ascontiguousarray(a.T)[:, :, None] for a in (x, y, ex, ey, Ls, tol)
        )

    @property
    def projectable(self) -> NDArray[np.bool_]:
        """Every cone sector has a nearest point."""
        return np.ones(self.h0.shape[0], dtype=bool)

    def _local(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Local values ``(m, n, 3)`` of values ``(n, m, 3)``."""
        Y = np.matmul(np.asarray(V, dtype=np.float64).transpose(1, 0, 2), self.R)
        Y -= self.cRm
        return Y

    def _world(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        """World values ``(n, m, 3)`` of local values ``(m, n, 3)``."""
        return (np.matmul(Y, self.RT) + self.c).transpose(1, 0, 2)

    def _eval(self, y0: NDArray, y1: NDArray, z: NDArray, nearest: bool):
        """Inclusion ``(m, n)`` of local values ``(y0, y1, z)`` (each ``(m, n)``) and, if
        ``nearest``, their nearest region points ``(m, n, 3)`` in the local frames (else None).
        """
        rho2 = y0 * y0 + y1 * y1
        z2 = z * z
        phi = np.arctan2(y1, y0)
        off = np.mod(phi - self.a0, TWO_PI)
        on = off <= self._warc
        # tan form of p0 <= theta <= p1 as in Cone._inside (z >= h0 >= 0); p0 = 0 gives 0 <= rho2
        inside = (z >= self.h0) & (z <= self.h1) & (rho2 <= z2 * self.t1s)
        inside &= rho2 >= z2 * self.t0s
        inside &= on | (rho2 == 0)
        if not nearest:
            return inside, None
        # meridian of the nearer arc end when off the arc (ties go to a0, as nearest_azimuth)
        astar = np.where(on, phi, np.where(off - self.w < TWO_PI - off, self.a1, self.a0))
        s = np.hypot(y0, y1) * np.cos(phi - astar)
        # all four edges at once, (4, m, n): inside test and clipped projection per edge
        du, dv = s - self._x0, z - self._y0
        ex, ey = self._ex, self._ey
        poly = np.logical_and.reduce(ex * dv - ey * du >= self._tol, axis=0) & self._solid
        # minimum / maximum: np.clip's dispatch costs more than the arithmetic here
        t = np.minimum(np.maximum((du * ex + dv * ey) / self._Ls, 0.0), 1.0)
        cu, cv = self._x0 + t * ex, self._y0 + t * ey
        # argmin takes the first of equally near edges, as polygon_nearest's strict update
        k = np.argmin((cu - s) ** 2 + (cv - z) ** 2, axis=0)
        nu, nv = np.choose(k, cu), np.choose(k, cv)
        ns = np.where(poly, s, nu)
        nz = np.where(poly, z, nv)
        return inside, np.stack([ns * np.cos(astar), ns * np.sin(astar), nz], axis=-1)

    def _local_parts(self, V: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Local values ``(m, n, 3)`` of values ``(n, m, 3)`` and their contiguous components
        ``(3, m, n)`` (the elementwise tests run several times faster on those)."""
        Y = self._local(V)
        return Y, np.ascontiguousarray(np.moveaxis(Y, -1, 0))

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._eval(*self._local_parts(V)[1], False)[0].T

    def contains_cm(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        # the (m, n, 3) copy keeps the local frames' rounding that of the public methods
        return self.contains(np.ascontiguousarray(V.transpose(0, 2, 1)))

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y, y = self._local_parts(V)
        inside, N = self._eval(*y, True)
        D = N - Y
        return np.where(inside, 0.0, np.sqrt(np.einsum("mni,mni->mn", D, D))).T

    def distance_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.distance(np.ascontiguousarray(V.transpose(0, 2, 1)))

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y, y = self._local_parts(V)
        inside, N = self._eval(*y, True)
        return np.where(inside.T[..., None], V, self._world(N))


class GenericGroup(RegionGroup):
    """Any regions: one call of each region's own ``distance`` / ``project``."""

    def __init__(self, regions: Sequence[Region]):
        self.regions = tuple(regions)

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return np.stack([r.contains(V[:, j]) for j, r in enumerate(self.regions)], axis=1)

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.stack([r.distance(V[:, j]) for j, r in enumerate(self.regions)], axis=1)

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        out = []
        for j, r in enumerate(self.regions):
            proj = getattr(r, "project", None)
            if proj is None:
                raise TypeError(f"a {r.kind} region has no project()")
            out.append(proj(V[:, j]))
        return np.stack(out, axis=1)

    @property
    def projectable(self) -> NDArray[np.bool_]:
        """Which regions offer ``project`` (and do not disclaim it, see ConvexHull)."""
        return np.array(
            [hasattr(r, "project") and bool(getattr(r, "projectable", True)) for r in self.regions],
            dtype=bool,
        )


class FramedInclusion:
    """Inclusion of boxes, hypercubes in R^3 and sphere, cylinder and cone sectors, mixed, at once.

    Every one of these tests ranges of a few features of the local value ``y = x R - c R``
    (``c = 0`` for boxes, which test ``x R`` against bounds shifted by ``c R`` as
    :class:`pbd.regions.Box` does; ``R = I`` for hypercubes): the coordinates ``y_j`` (box,
    hypercube; cylinder and cone height), ``rho^2 = y0^2 + y1^2`` (cylinder radius),
    ``r^2 = rho^2 + y2^2`` and the polar angle ``atan2(rho, y2)`` (sphere), ``rho^2 - y2^2 tan^2
    p1 <= 0 <= rho^2 - y2^2 tan^2 p0`` (cone: the sign of a difference is exactly the order of
    the operands) and the azimuth offset ``mod(atan2(y1, y0) - a0, 2 pi) <= width``. So the
    features of all regions are one ``(K, n, m)`` stack and one pair of comparisons with
    per-region bounds (infinite where a kind does not test a feature): about 25 numpy calls
    for any number of regions and kinds instead of 10 to 25 per kind. A value on the axis
    (``rho^2 = 0``) passes the azimuth test and one at the centre (``r^2 = 0``) the polar
    test, as in the region classes (which compare ``y0 = y1 = 0`` for spheres: they differ
    only for values within 1e-154 of the axis, where ``rho^2`` underflows).

    The formulas are those of the region classes except the local frame, three multiply-adds
    instead of a matrix product (the two differ by rounding, ~1e-16, at region boundaries).
    Used by :class:`~pbd.planning.CompiledConstraints` for inclusion only; distances and
    nearest points come from the single-kind groups.
    """

    KINDS = (Box, Hypercube, Sphere, Cylinder, Cone)

    def __init__(self, regions: Sequence[Region]):
        m = len(regions)
        if any(type(r) not in self.KINDS or r.dim != 3 for r in regions):
            raise TypeError("FramedInclusion takes boxes, hypercubes in R^3 and sectors")
        R = np.tile(np.eye(3), (m, 1, 1))
        cR = np.zeros((m, 3))
        kinds = {type(r) for r in regions}
        feats = ["y0", "y1", "y2"]
        if kinds & {Sphere, Cylinder, Cone}:
            feats.append("rho2")
        if Sphere in kinds:
            feats += ["r2", "theta"]
        if Cone in kinds:
            feats += ["cone1", "cone0"]
        arcs = [r for r in regions if isinstance(r, (Sphere, Cylinder, Cone)) and not r._full]
        if arcs:
            feats.append("arc")
        self._feats = {f: k for k, f in enumerate(feats)}
        lo = np.full((len(feats), m), -np.inf)
        hi = np.full((len(feats), m), np.inf)
        self._a0 = np.zeros(m)
        self._t0s, self._t1s = np.zeros(m), np.zeros(m)
        ix = self._feats
        for j, r in enumerate(regions):
            if isinstance(r, Hypercube):
                lo[:3, j], hi[:3, j] = r._lo, r._hi
                continue
            R[j] = r.frame.R
            if isinstance(r, Box):
                lo[:3, j], hi[:3, j] = r._lo, r._hi
                continue
            cR[j] = r._cR
            if not r._full:
                self._a0[j] = r.angle[0]
                hi[ix["arc"], j] = r._width
            if isinstance(r, Sphere):
                r0, r1 = r.radius
                lo[ix["r2"], j], hi[ix["r2"], j] = r0 * r0, r1 * r1
                lo[ix["theta"], j], hi[ix["theta"], j] = r.polar
            elif isinstance(r, Cylinder):
                r0, r1 = r.radius
                lo[ix["rho2"], j], hi[ix["rho2"], j] = r0 * r0, r1 * r1
                lo[2, j], hi[2, j] = r.height
            else:
                lo[2, j], hi[2, j] = r.height
                self._t1s[j], self._t0s[j] = r._t2[1], r._t2[0]
                hi[ix["cone1"], j] = 0.0
                lo[ix["cone0"], j] = 0.0
        self._Rc = tuple(np.ascontiguousarray(R[:, i, :].T)[:, None, :] for i in range(3))
        self._cRc = np.ascontiguousarray(cR.T)[:, None, :]
        self._lo, self._hi = lo[:, None, :], hi[:, None, :]
        # the polar test passes at the centre: the lower bound as the angle there
        self._theta_fill = lo[ix["theta"]] if "theta" in ix else None

    def contains_cm(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Inclusion ``(n, m)`` of component-major values ``(n, 3, m)``."""
        ix = self._feats
        F = np.empty((len(ix), V.shape[0], V.shape[2]))
        Y = F[:3]
        np.multiply(V[:, 0], self._Rc[0], out=Y)
        Y += V[:, 1] * self._Rc[1]
        Y += V[:, 2] * self._Rc[2]
        Y -= self._cRc
        y0, y1, z = Y
        if "rho2" in ix:
            rho2 = np.multiply(y0, y0, out=F[ix["rho2"]])
            rho2 += y1 * y1
            z2 = z * z
        if "r2" in ix:
            r2 = np.add(rho2, z2, out=F[ix["r2"]])
            theta = np.arctan2(np.hypot(y0, y1), z, out=F[ix["theta"]])
            np.copyto(theta, self._theta_fill, where=r2 == 0)
        if "cone1" in ix:
            c = np.multiply(z2, self._t1s, out=F[ix["cone1"]])
            np.subtract(rho2, c, out=c)
            c = np.multiply(z2, self._t0s, out=F[ix["cone0"]])
            np.subtract(rho2, c, out=c)
        if "arc" in ix:
            off = np.arctan2(y1, y0, out=F[ix["arc"]])
            off -= self._a0
            np.mod(off, TWO_PI, out=off)
            np.copyto(off, 0.0, where=rho2 == 0)
        ok = F >= self._lo
        ok &= F <= self._hi
        return np.logical_and.reduce(ok, axis=0)


def _run(idx: NDArray[np.intp]) -> NDArray[np.intp] | slice:
    """``idx`` as a slice when it is a run ``a, a + 1, ..., b`` (else itself)."""
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0]) + idx.size)
    return idx


def hull_order(regions: Sequence[Region]) -> list[int]:
    """An order of ``regions`` for :func:`region_group` that puts the convex hulls that
    :class:`HullGroup` stacks first (full rank in R^3), then single points, then the rest
    (stable): each kind is then a slice of the values. The identity for other kinds."""

    def key(j: int) -> int:
        r = regions[j]
        if not isinstance(r, ConvexHull) or r.dim != 3:
            return 2
        return {3: 0, 0: 1}.get(r.rank, 2)

    return sorted(range(len(regions)), key=key)


#: Budget of (hull, value, facet) plane values per chunk of values in :class:`HullGroup`.
_HULL_CHUNK = 400_000
#: Up to this many values the fast hulls are evaluated together; for more, the rows of the exact
#: part (values x visible facets) outgrow the hulls' own BLAS path, so each hull is called on its
#: own. Measured on the 80 hulls of the learned pour-in node n6 (simplified hulls, values 3 cm
#: around them): n = 16 8.3 ms together vs 10.7 ms per hull, n = 32 31.7 vs 11.4 ms. 16 is the
#: RGD batch of the projection.
_HULL_VECTOR_MAX = 16


class HullGroup(RegionGroup):
    """Convex hulls dilated by a margin (Eq. 3.40–3.42): exact distance and nearest point.

    The facets of all full-rank hulls in R^3 are stacked per hull (padded to the largest facet
    count with planes that are never violated), so the facet violations ``n_i . a + b_i``
    (Eq. 3.41) of every value against its hull, in the hull's centred principal frame
    ``a = U^T (v - mu)``, are one batched product and their maxima one reduction. A value outside
    its hull (largest violation > 0) takes the exact part: its nearest hull point lies on a
    *visible* facet (violation > 0), either the projection onto that facet's plane when it falls
    in the triangle or the nearest point of one of the facet's three edges (the offset to the
    nearest point is a non-negative combination of the normals of the facets there, so one of
    them is visible). Only those (value, facet) rows are formed, with explicit differences (no
    cancellation), and reduced per value with ``np.minimum.reduceat``. With ``c`` the nearest
    hull point and ``d = |v - c|``, the distance is ``max(0, d - margin)`` and the nearest region
    point ``c + margin (v - c) / d`` when ``d > margin`` (else ``v``). ``contains`` needs the
    exact part only in the margin band ``0 < max violation <= margin``, as
    :meth:`pbd.regions.ConvexHull.contains` does.

    Other hulls (degenerate, ``k != 3``) use their own methods, one call each; hulls of rank
    ``>= 4`` have no nearest point (:attr:`projectable` is False for them).
    """

    def __init__(self, regions: Sequence[ConvexHull]):
        self.regions = tuple(regions)
        fast = [j for j, r in enumerate(self.regions) if r.dim == 3 and r.rank == 3]
        self._fast = np.array(fast, dtype=np.intp)
        # single points dilated by a margin (a constant relation): a distance to the vertex mean
        point = [j for j, r in enumerate(self.regions) if r.dim == 3 and r.rank == 0]
        self._point = np.array(point, dtype=np.intp)
        self._point_mu = np.array([self.regions[j]._mu for j in point]).reshape(len(point), 3)
        self._point_mu_cm = np.ascontiguousarray(self._point_mu.T)
        self._point_margin = np.array([self.regions[j].margin for j in point])
        self._slow = [j for j in range(len(self.regions)) if j not in set(fast) | set(point)]
        # slices where the kinds are runs (hull_order): views instead of gathers and scatters
        self._fast_ix, self._point_ix = _run(self._fast), _run(self._point)
        fs = [self.regions[j]._facets for j in fast]
        mf = len(fs)
        self._mu = np.array([self.regions[j]._mu for j in fast]).reshape(mf, 3)
        self._mu_cm = np.ascontiguousarray(self._mu.T)  # (3, mf)
        self._U = np.array([self.regions[j]._U for j in fast]).reshape(mf, 3, 3)
        self._margin = np.array([self.regions[j].margin for j in fast])
        self._count = [f.N.shape[0] for f in fs]

        # All hulls' facets in one unpadded stack (row s belongs to hull _hull_of[s]): facet
        # counts differ by 10x and more (long arcs give hulls of
        # thousands of facets), so padding to the largest would multiply the work.
        def cat(parts: list[NDArray], shape: tuple[int, ...]) -> NDArray[np.float64]:
            return np.concatenate(parts) if parts else np.zeros((0, *shape))

        self._N = cat([f.N for f in fs], (3,))
        self._Nc = np.ascontiguousarray(self._N.T)  # (3, S): columns for _planes
        self._cnt = np.array(self._count, dtype=np.intp)
        self._bf = cat([f.b for f in fs], ())
        self._Q = cat([np.stack(f.Q, axis=1) for f in fs], (3, 3))  # edge-plane normals, rows j
        self._q = cat([np.stack(f.q, axis=1) for f in fs], (3,))
        self._T = cat([f.T for f in fs], (3, 3))  # triangle vertices, rows j
        self._hull_of = np.repeat(np.arange(mf), self._count).astype(np.intp)
        self._offsets = np.concatenate([[0], np.cumsum(self._count)[:-1]]).astype(np.intp)
        # The facets in world coordinates, n . U^T (v - mu) + b = (U n) . v + b - (U n) . mu:
        # inclusion needs no principal-frame values unless a value is outside its hull.
        Nw = np.einsum("sij,sj->si", self._U[self._hull_of], self._N)
        self._Nwc = np.ascontiguousarray(Nw.T)
        self._bw = self._bf - np.einsum("si,si->s", Nw, self._mu[self._hull_of])
        self._E = np.roll(self._T, -1, axis=1) - self._T  # edges v_{j+1} - v_j
        EE = np.einsum("sji,sji->sj", self._E, self._E)
        self._EE = np.where(EE > 0, EE, 1.0)

    @property
    def projectable(self) -> NDArray[np.bool_]:
        """Which hulls offer ``project`` (affine rank <= 3)."""
        return np.array([r.rank <= 3 for r in self.regions], dtype=bool)

    # ------------------------------------------------------------------ full-rank 3-D hulls
    def _planes(self, A: NDArray[np.float64]) -> NDArray[np.float64]:
        """Facet violations ``(S, n)`` of principal-frame values ``A`` ``(mf, n, 3)``: row ``s``
        is a facet of hull ``_hull_of[s]`` (all hulls' facets, unpadded)."""
        # Column by column: a (S, 3) row-wise einsum is several times slower than one repeat
        # of the components (3, S, n) and multiply-adds of (S, n) arrays.
        C = np.repeat(A.transpose(2, 0, 1), self._cnt, axis=1)
        C *= self._Nc[:, :, None]
        P = C[0] + self._bf[:, None]
        P += C[1]
        P += C[2]
        return P

    def _world_planes(self, Vc: NDArray[np.float64], cm: bool) -> NDArray[np.float64]:
        """:meth:`_planes` from world values ``(nc, mf, 3)`` (``(nc, 3, mf)`` if ``cm``) with
        the world-frame facets (equal to ~1e-16)."""
        C = np.repeat(Vc.transpose(1, 2, 0) if cm else Vc.transpose(2, 1, 0), self._cnt, axis=1)
        C *= self._Nwc[:, :, None]
        P = C[0] + self._bw[:, None]
        P += C[1]
        P += C[2]
        return P

    def _principal(self, Vc: NDArray[np.float64], cm: bool) -> NDArray[np.float64]:
        """Principal-frame values ``(mf, nc, 3)`` of world values as in :meth:`_world_planes`."""
        if cm:
            return np.einsum("nim,mij->mnj", Vc - self._mu_cm, self._U)
        return np.einsum("nmi,mij->mnj", Vc - self._mu, self._U)

    def _nearest(
        self, A: NDArray, planes: NDArray, sel: NDArray, worst: NDArray
    ) -> tuple[NDArray, ...]:
        """Exact part for the selected (hull, value) pairs ``sel`` ``(mf, n)``.

        Returns the pairs' hull and value indices ``(p,)``, the distance to the undilated hull
        ``(p,)`` and the offset from its nearest point ``(p, 3)`` (principal frame).

        A pair whose value projects into its most violated facet (``worst`` ``(mf, n)``, the
        largest plane value) is settled by that facet alone: every plane value is a lower
        bound of the distance, and that projection is a hull point at the largest of them.
        Only the other pairs need all their visible facets and edges. Near a hull, as in the
        last Newton steps of a projection, most pairs are of the first kind.
        """
        ti, ts, th = self._rows((planes == worst[self._hull_of]) & sel[self._hull_of])
        first = self._pair_starts(th, ti)
        ti, ts, th = ti[first], ts[first], th[first]
        face = self._in_facet(A[th, ti], ts)
        fh, fi, fs = th[face], ti[face], ts[face]
        fd = planes[fs, fi]
        foff = fd[:, None] * self._N[fs]
        if face.all():
            return fh, fi, fd, foff
        sel = sel.copy()
        sel[fh, fi] = False
        hj, ii, d, off = self._nearest_all(A, planes, sel)
        return (
            np.concatenate([fh, hj]),
            np.concatenate([fi, ii]),
            np.concatenate([fd, d]),
            np.concatenate([foff, off]),
        )

    def _rows(self, mask: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Value, facet and hull indices of the true entries of a facet mask ``(S, n)``, sorted
        by value, then facet (nonzero on the ``(n, S)`` view), i.e. grouped by (value, hull)."""
        ii, sf = np.nonzero(mask.T)
        return ii, sf, self._hull_of[sf]

    @staticmethod
    def _pair_starts(hj: NDArray, ii: NDArray) -> NDArray[np.bool_]:
        """Whether each row starts a new (value, hull) pair of :meth:`_rows`' order."""
        new = np.ones(hj.size, dtype=bool)
        new[1:] = (hj[1:] != hj[:-1]) | (ii[1:] != ii[:-1])
        return new

    def _in_facet(self, x: NDArray, sf: NDArray) -> NDArray[np.bool_]:
        """Whether principal-frame values ``x`` ``(t, 3)`` project into the triangles of
        facets ``sf`` ``(t,)`` (the same side of all three edge planes)."""
        s = np.einsum("tji,ti->tj", self._Q[sf], x) - self._q[sf]
        return np.all(s >= 0, axis=1) | np.all(s <= 0, axis=1)

    def _nearest_all(self, A: NDArray, planes: NDArray, sel: NDArray) -> tuple[NDArray, ...]:
        """:meth:`_nearest` over every visible facet and its edges."""
        ii, sf, hj = self._rows((planes > 0) & sel[self._hull_of])
        new = self._pair_starts(hj, ii)
        starts = np.flatnonzero(new)
        grp = np.cumsum(new) - 1  # pair of each row
        h = planes[sf, ii]
        x = A[hj, ii]  # (t, 3)
        inside = self._in_facet(x, sf)
        XA = x[:, None, :] - self._T[sf]  # (t, 3 edges, 3)
        E = self._E[sf]
        tt = np.clip(np.einsum("tji,tji->tj", XA, E) / self._EE[sf], 0.0, 1.0)
        R = XA - tt[:, :, None] * E  # offsets from the edges' nearest points
        cand = np.concatenate(
            [np.where(inside, h * h, np.inf)[:, None], np.einsum("tji,tji->tj", R, R)], axis=1
        )
        k = np.argmin(cand, axis=1)
        rows = np.arange(k.size)
        d2 = cand[rows, k]
        best = np.minimum.reduceat(d2, starts)
        first = np.minimum.reduceat(np.where(d2 == best[grp], rows, k.size), starts)
        kf = k[first]
        face = h[first, None] * self._N[sf[first]]
        off = np.where((kf == 0)[:, None], face, R[first, np.maximum(kf - 1, 0)])
        return hj[starts], ii[starts], np.sqrt(best), off

    def _fast_eval(
        self, V: NDArray[np.float64], what: str, tol: float = 0.0, cm: bool = False
    ) -> NDArray:
        """``what`` in distance / contains / project for the fast hulls: ``(n, mf[, 3])``.

        ``V`` holds the values of all hulls, ``(n, m, 3)``, or component-major ``(n, 3, m)``
        when ``cm`` (not for ``project``).
        """
        n, mf = V.shape[0], self._fast.size
        Vf = V[:, :, self._fast_ix] if cm else V[:, self._fast_ix]
        if what == "project":
            out = Vf.copy()
        else:
            out = np.zeros((n, mf), dtype=bool if what == "contains" else np.float64)
        step = max(1, _HULL_CHUNK // max(1, self._N.shape[0]))
        # "contains" with tol > 0 is "within tol": inclusion in the hull dilated by margin + tol.
        wide = self._margin + tol
        marg = wide[:, None]
        for i0 in range(0, n, step):
            Vc = Vf[i0 : i0 + step]
            if what == "contains":
                planes = self._world_planes(Vc, cm)  # (S, nc)
            else:
                A = self._principal(Vc, cm)  # (mf, nc, 3)
                planes = self._planes(A)
            worst = np.maximum.reduceat(planes, self._offsets, axis=0)  # (mf, nc)
            # no exact part when every value is on or in its undilated hull (NaN: take it)
            outside = not worst.max() <= 0
            if what == "contains":
                ok = worst <= marg
                if outside:
                    sel = ok & (worst > 0) & (marg > 0)
                    outside = bool(sel.any())
                    if outside:
                        A = self._principal(Vc, cm)
            else:
                sel = worst > 0
            if outside:
                jj, ii, d, off = self._nearest(A, planes, sel, worst)
            if what == "contains":
                if outside:
                    ok[jj, ii] = d <= wide[jj]
                out[i0 : i0 + step] = ok.T
            elif not outside:
                continue
            elif what == "distance":
                out[i0 + ii, jj] = np.maximum(d - self._margin[jj], 0.0)
            else:
                mv = d > self._margin[jj]
                jj, ii, d, off = jj[mv], ii[mv], d[mv], off[mv]
                f = 1.0 - self._margin[jj] / d
                D = np.einsum("pj,pij->pi", off, self._U[jj])  # back to the world frame
                out[i0 + ii, jj] = Vc[ii, jj] - f[:, None] * D
        return out

    def _point_eval(self, V: NDArray[np.float64], what: str, tol: float, cm: bool) -> NDArray:
        """Distance / contains ``(n, mp)`` of the point hulls, as ConvexHull computes them:
        ``d = |v - mu|``, inside if ``d <= margin``."""
        if cm:
            D = V[:, :, self._point_ix] - self._point_mu_cm
            d = np.sqrt(np.einsum("nim,nim->nm", D, D))
        else:
            D = V[:, self._point_ix] - self._point_mu
            d = np.sqrt(np.einsum("nmi,nmi->nm", D, D))
        if what == "contains":
            return d <= self._point_margin + tol
        return np.maximum(d - self._point_margin, 0.0)

    def _eval(self, V: NDArray[np.float64], what: str, tol: float = 0.0, cm: bool = False):
        V = np.asarray(V, dtype=np.float64)
        n = V.shape[0]
        m, k = len(self.regions), V.shape[1 if cm else 2]
        shape: tuple[int, ...] = (n, m, k) if what == "project" else (n, m)
        out = np.empty(shape, dtype=bool if what == "contains" else np.float64)
        slow: Sequence[int] = self._slow
        if n <= _HULL_VECTOR_MAX:
            if self._fast.size:
                out[:, self._fast_ix] = self._fast_eval(V, what, tol, cm)
            if self._point.size:
                if what == "project":
                    slow = sorted([*slow, *self._point.tolist()])
                else:
                    out[:, self._point_ix] = self._point_eval(V, what, tol, cm)
        else:
            slow = range(m)
        for j in slow:
            x = V[:, :, j] if cm else V[:, j]
            if what == "contains" and tol > 0.0:
                out[:, j] = self.regions[j].distance(x) <= tol
            else:
                out[:, j] = getattr(self.regions[j], what)(x)
        return out

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._eval(V, "contains")

    def contains_cm(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._eval(V, "contains", cm=True)

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._eval(V, "distance")

    def distance_cm(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._eval(V, "distance", cm=True)

    def within(self, V: NDArray[np.float64], tol: float) -> NDArray[np.bool_]:
        return self._eval(V, "contains", max(float(tol), 0.0))

    def within_cm(self, V: NDArray[np.float64], tol: float) -> NDArray[np.bool_]:
        return self._eval(V, "contains", max(float(tol), 0.0), cm=True)

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._eval(V, "project")


_GROUPS: dict[type[Region], type[RegionGroup]] = {
    Box: BoxGroup,
    Hypercube: HypercubeGroup,
    Sphere: SphereGroup,
    Cone: ConeGroup,
    Cylinder: CylinderGroup,
    ConvexHull: HullGroup,
}


def region_group(regions: Sequence[Region]) -> RegionGroup:
    """The vectorised group for regions of one class (generic for unknown classes)."""
    kinds = {type(r) for r in regions}
    if len(kinds) == 1:
        cls = kinds.pop()
        if cls in _GROUPS:
            return _GROUPS[cls](regions)  # type: ignore[arg-type]
    return GenericGroup(regions)
