"""Region groups: distance and nearest point for m regions of one kind in one vectorised call.

A planner checks a configuration against many constraints whose regions differ only in their
parameters. Stacking the parameters of m regions of one kind into arrays evaluates all of them
for n values ``(n, m, 3)`` with a handful of numpy calls instead of m Python calls. The formulas
are those of :mod:`pbd.regions` (box Eq. 3.27, sphere sector Eq. 3.28–3.31, cone sector
Eq. 3.32–3.35, cylinder sector Eq. 3.36–3.39, hypercube Eq. 3.23–3.24), written with per-region
parameter arrays; the tests check them against the region classes.

Convex hulls (Eq. 3.40–3.42) use :class:`HullGroup`: the facets of all full-rank 3-D hulls in
one batched product, the exact part only for the values outside. Regions of other kinds
(ellipsoid sequences, composites) use :class:`GenericGroup`, one call of the region's own methods
per region.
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


class _FramedGroup(RegionGroup):
    def __init__(self, regions: Sequence[Box | Sphere | Cylinder]):
        self.R = np.stack([r.frame.R for r in regions])  # (m, 3, 3)
        self.cR = np.stack([r.frame.center @ r.frame.R for r in regions])  # (m, 3)

    def _local(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        # Row form of R^T (x - c): x R - c R.
        return np.einsum("nmi,mij->nmj", V, self.R) - self.cR

    def _world(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.einsum("nmj,mij->nmi", Y + self.cR, self.R)


class BoxGroup(_FramedGroup):
    """Oriented boxes (Eq. 3.27)."""

    def __init__(self, regions: Sequence[Box]):
        super().__init__(regions)
        self.lo = np.stack([r.lower for r in regions])
        self.hi = np.stack([r.upper for r in regions])

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        Y = self._local(V)
        return np.all((Y >= self.lo) & (Y <= self.hi), axis=-1)

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._local(V)
        d = np.maximum(self.lo - Y, 0.0) + np.maximum(Y - self.hi, 0.0)
        return np.sqrt(np.einsum("nmi,nmi->nm", d, d))

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._world(np.clip(self._local(V), self.lo, self.hi))


class HypercubeGroup(RegionGroup):
    """Axis-aligned boxes of one dimension k (Eq. 3.23–3.24)."""

    def __init__(self, regions: Sequence[Hypercube]):
        self.lo = np.stack([r.center + r.lower for r in regions])
        self.hi = np.stack([r.center + r.upper for r in regions])

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return np.all((V >= self.lo) & (V <= self.hi), axis=-1)

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        d = np.maximum(self.lo - V, 0.0) + np.maximum(V - self.hi, 0.0)
        return np.sqrt(np.einsum("nmi,nmi->nm", d, d))

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.clip(V, self.lo, self.hi)


class SphereGroup(_FramedGroup):
    """Sphere sectors (Eq. 3.28–3.31)."""

    def __init__(self, regions: Sequence[Sphere]):
        super().__init__(regions)
        self.r0 = np.array([r.radius[0] for r in regions])
        self.r1 = np.array([r.radius[1] for r in regions])
        self.a0 = np.array([r.angle[0] for r in regions])
        self.w = np.array([r._width for r in regions])
        self.p0 = np.array([r.polar[0] for r in regions])
        self.p1 = np.array([r.polar[1] for r in regions])

    def _nearest(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        rho = np.hypot(Y[..., 0], Y[..., 1])
        phi = np.arctan2(Y[..., 1], Y[..., 0])
        astar = _nearest_azimuth(phi, self.a0, self.w)
        s = rho * np.cos(phi - astar)
        nz, ns = _sector_nearest(Y[..., 2], s, self.r0, self.r1, self.p0, self.p1 - self.p0)
        return np.stack([ns * np.cos(astar), ns * np.sin(astar), nz], axis=-1)

    def _inside(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        r2 = np.einsum("nmi,nmi->nm", Y, Y)
        ok = (r2 >= self.r0**2) & (r2 <= self.r1**2)
        rho = np.hypot(Y[..., 0], Y[..., 1])
        theta = np.arctan2(rho, Y[..., 2])
        ok &= ((theta >= self.p0) & (theta <= self.p1)) | (r2 == 0)
        phi = np.arctan2(Y[..., 1], Y[..., 0])
        ok &= _in_arc(phi, self.a0, self.w) | (rho == 0)
        return ok

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._inside(self._local(V))

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._local(V)
        D = self._nearest(Y) - Y
        return np.where(self._inside(Y), 0.0, np.sqrt(np.einsum("nmi,nmi->nm", D, D)))

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._local(V)
        return np.where(self._inside(Y)[..., None], V, self._world(self._nearest(Y)))


class CylinderGroup(_FramedGroup):
    """Cylinder sectors (Eq. 3.36–3.39)."""

    def __init__(self, regions: Sequence[Cylinder]):
        super().__init__(regions)
        self.r0 = np.array([r.radius[0] for r in regions])
        self.r1 = np.array([r.radius[1] for r in regions])
        self.a0 = np.array([r.angle[0] for r in regions])
        self.w = np.array([r._width for r in regions])
        self.h0 = np.array([r.height[0] for r in regions])
        self.h1 = np.array([r.height[1] for r in regions])

    def _nearest(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        nu, nv = _sector_nearest(Y[..., 0], Y[..., 1], self.r0, self.r1, self.a0, self.w)
        return np.stack([nu, nv, np.clip(Y[..., 2], self.h0, self.h1)], axis=-1)

    def _inside(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        rho2 = Y[..., 0] ** 2 + Y[..., 1] ** 2
        z = Y[..., 2]
        ok = (rho2 <= self.r1**2) & (rho2 >= self.r0**2) & (z >= self.h0) & (z <= self.h1)
        phi = np.arctan2(Y[..., 1], Y[..., 0])
        return ok & (_in_arc(phi, self.a0, self.w) | (rho2 == 0))

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._inside(self._local(V))

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._local(V)
        D = self._nearest(Y) - Y
        return np.where(self._inside(Y), 0.0, np.sqrt(np.einsum("nmi,nmi->nm", D, D)))

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._local(V)
        return np.where(self._inside(Y)[..., None], V, self._world(self._nearest(Y)))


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

    def _eval(self, Y: NDArray[np.float64], nearest: bool):
        """Inclusion ``(m, n)`` of local values ``Y`` ``(m, n, 3)`` and, if ``nearest``, their
        nearest region points ``(m, n, 3)`` in the local frames (else None)."""
        y0, y1, z = Y[..., 0], Y[..., 1], Y[..., 2]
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

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._eval(self._local(V), False)[0].T

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._local(V)
        inside, N = self._eval(Y, True)
        D = N - Y
        return np.where(inside, 0.0, np.sqrt(np.einsum("mni,mni->mn", D, D))).T

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = self._local(V)
        inside, N = self._eval(Y, True)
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
        self._slow = [j for j, r in enumerate(self.regions) if not (r.dim == 3 and r.rank == 3)]
        fs = [self.regions[j]._facets for j in fast]
        mf = len(fs)
        self._mu = np.array([self.regions[j]._mu for j in fast]).reshape(mf, 3)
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
        # Column by column: a (S, 3) row-wise einsum is several times slower than three
        # repeats and multiply-adds of (S, n) arrays.
        P = self._bf[:, None] + self._Nc[0][:, None] * np.repeat(A[:, :, 0], self._cnt, axis=0)
        P += self._Nc[1][:, None] * np.repeat(A[:, :, 1], self._cnt, axis=0)
        P += self._Nc[2][:, None] * np.repeat(A[:, :, 2], self._cnt, axis=0)
        return P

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

    def _fast_eval(self, V: NDArray[np.float64], what: str, tol: float = 0.0) -> NDArray:
        """``what`` in distance / contains / project for the fast hulls: ``(n, mf[, 3])``."""
        n, mf = V.shape[0], self._fast.size
        if what == "project":
            out = V[:, self._fast].copy()
        else:
            out = np.zeros((n, mf), dtype=bool if what == "contains" else np.float64)
        step = max(1, _HULL_CHUNK // max(1, self._N.shape[0]))
        # "contains" with tol > 0 is "within tol": inclusion in the hull dilated by margin + tol.
        wide = self._margin + tol
        marg = wide[:, None]
        for i0 in range(0, n, step):
            Vc = V[i0 : i0 + step, self._fast]
            A = np.einsum("nmi,mij->mnj", Vc - self._mu, self._U)  # (mf, nc, 3)
            planes = self._planes(A)  # (S, nc)
            worst = np.maximum.reduceat(planes, self._offsets, axis=0)  # (mf, nc)
            if what == "contains":
                ok = worst <= marg
                sel = ok & (worst > 0) & (marg > 0)
            else:
                sel = worst > 0
            if sel.any():
                jj, ii, d, off = self._nearest(A, planes, sel, worst)
            if what == "contains":
                if sel.any():
                    ok[jj, ii] = d <= wide[jj]
                out[i0 : i0 + step] = ok.T
            elif not sel.any():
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

    def _eval(self, V: NDArray[np.float64], what: str, tol: float = 0.0) -> NDArray:
        V = np.asarray(V, dtype=np.float64)
        n, m = V.shape[0], len(self.regions)
        shape: tuple[int, ...] = (n, m, V.shape[2]) if what == "project" else (n, m)
        out = np.empty(shape, dtype=bool if what == "contains" else np.float64)
        slow = self._slow
        if self._fast.size and n <= _HULL_VECTOR_MAX:
            out[:, self._fast] = self._fast_eval(V, what, tol)
        else:
            slow = range(m)
        for j in slow:
            if what == "contains" and tol > 0.0:
                out[:, j] = self.regions[j].distance(V[:, j]) <= tol
            else:
                out[:, j] = getattr(self.regions[j], what)(V[:, j])
        return out

    def contains(self, V: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._eval(V, "contains")

    def distance(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._eval(V, "distance")

    def within(self, V: NDArray[np.float64], tol: float) -> NDArray[np.bool_]:
        return self._eval(V, "contains", max(float(tol), 0.0))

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
