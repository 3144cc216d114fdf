"""Region groups: distance and nearest point for m regions of one kind in one vectorised call.

A planner checks a configuration against many constraints whose regions differ only in their
parameters. Stacking the parameters of m regions of one kind into arrays evaluates all of them
for n values ``(n, m, 3)`` with a handful of numpy calls instead of m Python calls. The formulas
are those of :mod:`pbd.regions` (box Eq. 3.27, sphere sector Eq. 3.28–3.31, cylinder sector
Eq. 3.36–3.39, hypercube Eq. 3.23–3.24), written with per-region parameter arrays; the tests check
them against the region classes.

Regions of other kinds (cone, convex hull, ellipsoid sequences, composites) use
:class:`GenericGroup`, one call of the region's own methods per region.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from pbd.regions import Box, Cylinder, Hypercube, Region, Sphere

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
        """Which regions offer ``project``."""
        return np.array([hasattr(r, "project") for r in self.regions], dtype=bool)


_GROUPS: dict[type[Region], type[RegionGroup]] = {
    Box: BoxGroup,
    Hypercube: HypercubeGroup,
    Sphere: SphereGroup,
    Cylinder: CylinderGroup,
}


def region_group(regions: Sequence[Region]) -> RegionGroup:
    """The vectorised group for regions of one class (generic for unknown classes)."""
    kinds = {type(r) for r in regions}
    if len(kinds) == 1:
        cls = kinds.pop()
        if cls in _GROUPS:
            return _GROUPS[cls](regions)  # type: ignore[arg-type]
    return GenericGroup(regions)
