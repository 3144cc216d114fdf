"""Convex hull of points, optionally dilated by a margin (thesis §3.1.3, Eq. 3.40–3.42)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull as _QHull
from scipy.spatial import Delaunay, HalfspaceIntersection, QhullError

from pbd._errors import ValidationError
from pbd.regions._base import Region
from pbd.regions._common import (
    MC_SAMPLES,
    MC_SEED,
    as_matrix,
    as_scalar,
    check_eps,
    check_keys,
    check_n,
    fit_tol,
    floats,
)
from pbd.spatial import check_points

#: Decimals of the points in the dict form (1 µm, 1 µrad; see :meth:`ConvexHull.to_dict`).
DICT_DECIMALS = 6
_RANK_RTOL = 1e-9
_CHUNK = 4096


def _segments_closest(X: NDArray, A: NDArray, B: NDArray, stable: bool) -> tuple[NDArray, NDArray]:
    """Squared distance ``(n,)`` of each point ``X`` ``(n, r)`` to the nearest segment
    ``A_j B_j`` and that nearest point ``(n, r)``.

    ``stable=False`` expands ``|x - a - t d|^2`` into matrix products (fast, but it loses about
    sqrt(machine eps) of absolute precision at distances near zero); ``stable=True`` forms the
    differences explicitly ``(n, segments, r)``. The nearest point ``a + t d`` of the winning
    segment is accurate either way. Callers pass chunks of points.
    """
    D = B - A
    DD = np.einsum("ij,ij->i", D, D)
    DD = np.where(DD > 0, DD, 1.0)
    if stable:
        XA = X[:, None, :] - A[None, :, :]
        t = np.clip(np.einsum("nsr,sr->ns", XA, D) / DD, 0.0, 1.0)
        R = XA - t[:, :, None] * D[None, :, :]
        d2 = np.einsum("nsr,nsr->ns", R, R)
    else:
        XD = X @ D.T - np.einsum("ij,ij->i", A, D)
        t = np.clip(XD / DD, 0.0, 1.0)
        XX = np.einsum("ij,ij->i", X, X)[:, None]
        d2 = XX - 2 * (X @ A.T) + np.einsum("ij,ij->i", A, A) - 2 * t * XD + t * t * DD
    rows = np.arange(X.shape[0])
    j = np.argmin(d2, axis=1)
    P = A[j] + t[rows, j, None] * D[j]
    return np.maximum(d2[rows, j], 0.0), P


class _Facets3:
    """Triangulated boundary in R^3: exact point–surface distance and nearest point.

    The nearest surface point is the orthogonal projection onto a facet plane where it falls in
    that facet's triangle, else the nearest point of an edge (end points included).
    """

    def __init__(self, V: NDArray, simplices: NDArray, normals: NDArray, offsets: NDArray):
        self.N, self.b = normals, offsets
        A, B, C = V[simplices[:, 0]], V[simplices[:, 1]], V[simplices[:, 2]]
        self.T = np.stack([A, B, C], axis=1)  # (F, 3, 3) triangles, rows = vertices
        # inside-triangle test of the projection: sign of (n x e_j) . (x - v_j) per edge
        self.Q = [np.cross(normals, B - A), np.cross(normals, C - B), np.cross(normals, A - C)]
        self.q = [np.einsum("ij,ij->i", Q, P) for Q, P in zip(self.Q, (A, B, C), strict=True)]
        e = np.sort(
            np.vstack([simplices[:, [0, 1]], simplices[:, [1, 2]], simplices[:, [2, 0]]]), 1
        )
        e = np.unique(e, axis=0)
        self.EA, self.EB = V[e[:, 0]], V[e[:, 1]]

    def closest(self, X: NDArray, stable: bool) -> tuple[NDArray, NDArray]:
        """Squared distance ``(n,)`` of points ``X`` ``(n, 3)`` to the surface and the nearest
        surface point ``(n, 3)``."""
        plane = X @ self.N.T + self.b
        s = [X @ Q.T - q for Q, q in zip(self.Q, self.q, strict=True)]
        inside = ((s[0] >= 0) & (s[1] >= 0) & (s[2] >= 0)) | (
            (s[0] <= 0) & (s[1] <= 0) & (s[2] <= 0)
        )
        face = np.where(inside, plane * plane, np.inf)
        rows = np.arange(X.shape[0])
        f = np.argmin(face, axis=1)
        fd2, fh = face[rows, f], plane[rows, f]
        ed2, P = _segments_closest(X, self.EA, self.EB, stable)
        on_face = fd2 < ed2
        P[on_face] = X[on_face] - fh[on_face, None] * self.N[f[on_face]]
        return np.minimum(fd2, ed2), P


def _simplices(V: NDArray) -> tuple[NDArray, NDArray]:
    """Delaunay simplices of ``V`` ``(s, k + 1, k)`` and their selection probabilities ``(s,)``."""
    S = V[Delaunay(V).simplices]
    vol = np.abs(np.linalg.det(S[:, 1:] - S[:, :1]))
    return S, vol / vol.sum()


def _simplex_sample(
    V: NDArray, n: int, rng: np.random.Generator, table: tuple[NDArray, NDArray] | None = None
) -> NDArray:
    """Uniform points in the hull of ``V`` ``(m, k)``: a Delaunay simplex drawn with probability
    proportional to its volume, then Dirichlet(1, ..., 1) barycentric weights inside it."""
    S, p = table if table is not None else _simplices(V)
    j = rng.choice(len(S), size=n, p=p)
    w = rng.dirichlet(np.ones(V.shape[1] + 1), size=n)
    return np.einsum("nj,njk->nk", w, S[j])


def _greedy_vertices(
    V: NDArray, U: NDArray, mu: NDArray, max_vertices: int | None, tol: float | None
) -> tuple[list[int], float]:
    """Rows of ``V`` ``(m, k)`` (hull vertices, affine rank 2 or 3 with basis ``U`` ``(k, r)``
    about ``mu``) chosen by farthest-point insertion, and the largest distance ``delta`` of
    ``V`` to their hull (see :meth:`ConvexHull.simplified`).

    Lazy greedy: the hull only grows, so a vertex's distance only shrinks and its last value is
    an upper bound. Each round measures the vertices in decreasing order of their bounds, in
    doubling batches, until the farthest one measured is at least the largest bound left; a
    vertex found inside is dropped for good.
    """
    a = (V - mu) @ U[:, 0]
    sel = [int(np.argmin(a)), int(np.argmax(a))]
    out = np.setdiff1d(np.arange(V.shape[0]), sel)
    ub = np.full(out.size, np.inf)
    bound = V.shape[0] if max_vertices is None else max_vertices
    stop = 0.0 if tol is None else tol
    delta = 0.0
    while out.size:
        # margin 1 only admits a degenerate subset (segment, triangle); distances ignore it
        core = ConvexHull(V[sel], 1.0)
        order = np.argsort(-ub, kind="stable")
        best, at, i0, step = -1.0, -1, 0, 32
        while i0 < order.size:
            idx = order[i0 : i0 + step]
            d = core._core_distance(V[out[idx]])
            ub[idx] = d
            j = int(np.argmax(d))
            if d[j] > best:
                best, at = float(d[j]), int(idx[j])
            i0, step = i0 + step, 2 * step
            if i0 < order.size and best >= ub[order[i0]]:
                break
        delta = max(best, 0.0)
        if delta <= stop or len(sel) >= bound:
            break
        sel.append(int(out[at]))
        keep = ub > 0
        keep[at] = False
        out, ub = out[keep], ub[keep]
        delta = 0.0
    return sorted(sel), delta


class ConvexHull(Region):
    """Convex hull of points dilated by ``margin`` (Eq. 3.40–3.42; Qhull via scipy).

    The region is every point within ``margin >= 0`` of the hull of ``points``. Only the extreme
    points are stored. A degenerate hull (points on a plane, a line or one point; rank found by
    SVD) is allowed when ``margin > 0``: it is handled in its affine subspace.

    Parameters
    ----------
    points : array_like, shape (m, k)
        Points whose hull is taken (m).
    margin : float
        Dilation radius (m).

    Notes
    -----
    ``distance`` is exact when the hull's affine dimension ``r <= 3`` (any ambient ``k``): the
    component orthogonal to the affine subspace plus the in-subspace distance to the nearest
    facet triangle, edge or end point, minus the margin. For ``r >= 4`` it is the Eq. 3.41
    half-space bound ``max(0, max_i(n_i . x + b_i) - margin)``, a lower bound, and ``contains``
    then tests the facet-offset polytope (a superset of the dilation when ``margin > 0``).
    ``sample`` is uniform: with ``margin = 0`` a Delaunay simplex is drawn with probability
    proportional to its volume and a point inside it from Dirichlet(1, ..., 1) barycentric
    weights (the thesis's Eq. 3.42 weights over all extreme points are not uniform); with
    ``margin > 0`` by rejection: full-rank hulls propose from the hull scaled about an interior
    point (which holds the dilation; acceptance near 1 for small margins), degenerate ones from
    the margin-padded bounding box in the principal frame. A margin above half the hull's
    inradius (a tight fit enlarged by measurement noise) makes that proposal hopeless: such
    hulls are sampled as a hull point plus a uniform offset in the margin ball (inside, but
    not uniform).
    ``volume`` / ``surface_area``: Qhull for ``margin = 0``; the Steiner formula
    ``V + 2 V2 m + pi V1 m^2 + 4/3 pi m^3`` (and its derivative) for ``k <= 3``, exact for any
    margin and rank; otherwise the volume is a Monte Carlo estimate with a fixed seed and the
    surface the undilated Qhull area (a lower bound; twice the facet volume if degenerate).
    """

    kind: ClassVar[str] = "convex_hull"

    def __init__(self, points: ArrayLike, margin: float = 0.0):
        P = check_points(points)
        if P.shape[0] == 0:
            raise ValueError("convex hull needs at least one point")
        self.margin = float(margin)
        if not self.margin >= 0:
            raise ValueError(f"margin must be >= 0, got {margin}")
        self._k = P.shape[1]
        self._table: tuple[NDArray, NDArray] | None = None  # Delaunay cache for sampling
        self._mu = P.mean(axis=0)
        Q = P - self._mu
        _, s, Vt = np.linalg.svd(Q, full_matrices=Q.shape[0] < Q.shape[1])  # no n x n U
        smax = float(s[0]) if s.size else 0.0
        r = int(np.sum(s > _RANK_RTOL * max(smax, 1e-300))) if smax > 0 else 0
        self._frame = Vt  # rows: principal directions of the points
        self._scale = float(np.abs(P).max()) + 1.0
        self._setup(P, Q, Vt, r)
        if self.rank < self._k and self.margin == 0:
            raise ValueError(
                f"degenerate convex hull (affine dimension {self.rank} < {self._k}) "
                "needs margin > 0"
            )

    def _setup(self, P: NDArray, Q: NDArray, Vt: NDArray, r: int) -> None:
        while True:
            U = Vt[:r].T  # (k, r) basis of the affine hull
            A = Q @ U
            if r >= 2:
                try:
                    h = _QHull(A)
                except QhullError:  # nearly degenerate: drop the weakest direction
                    r -= 1
                    continue
                verts = np.sort(h.vertices)
                self._h = h
                self._eq = h.equations  # (F, r + 1), unit outward normals
                self._vol_r, self._area_r = float(h.volume), float(h.area)
            elif r == 1:
                verts = np.unique([int(np.argmin(A[:, 0])), int(np.argmax(A[:, 0]))])
                self._iv = (float(A[:, 0].min()), float(A[:, 0].max()))
                self._vol_r, self._area_r = self._iv[1] - self._iv[0], 2.0
            else:
                verts = np.array([0])
                self._vol_r, self._area_r = 0.0, 0.0
            break
        self.rank = r
        self._U = U
        self.points = np.ascontiguousarray(P[verts])
        if r == 2:
            V = self._h.points
            self._segA, self._segB = V[self._h.simplices[:, 0]], V[self._h.simplices[:, 1]]
        elif r == 3:
            self._facets = _Facets3(
                self._h.points, self._h.simplices, self._eq[:, :3], self._eq[:, 3]
            )

    @property
    def dim(self) -> int:
        return self._k

    # ----------------------------------------------------------------------------- geometry
    def _worst(self, A: NDArray) -> NDArray:
        """Largest facet violation ``max_i(n_i . a + b_i)`` ``(n,)``, in chunks bounding memory."""
        N, b = self._eq[:, :-1], self._eq[:, -1]
        step = max(1, 4_000_000 // N.shape[0])
        if A.shape[0] <= step:
            return (A @ N.T + b).max(axis=1)
        out = np.empty(A.shape[0])
        for i in range(0, A.shape[0], step):
            out[i : i + step] = (A[i : i + step] @ N.T + b).max(axis=1)
        return out

    def _core(self, X: NDArray, point: bool) -> tuple[NDArray, NDArray | None]:
        """Distance to the undilated hull ``(n,)`` (exact for rank <= 3, else Eq. 3.41) and,
        if ``point``, the offset ``X - c`` ``(n, k)`` from the nearest hull point ``c``.

        The offset is the orthogonal part (off the affine hull) plus the in-subspace offset from
        the nearest facet triangle, edge or end point; only rank <= 3 has it.
        """
        r = self.rank
        if point and r >= 4:
            raise NotImplementedError(f"nearest point of a rank-{r} convex hull")
        Q = X - self._mu
        A = Q @ self._U
        n = X.shape[0]
        if r < self._k:
            W = Q - A @ self._U.T
            w2 = np.einsum("ij,ij->i", W, W)
        else:
            W, w2 = None, np.zeros(n)
        R = np.zeros((n, r)) if point else None  # in-subspace offset from the nearest point
        if r == 0:
            d = np.sqrt(w2)
        elif r == 1:
            lo, hi = self._iv
            below, above = np.maximum(lo - A[:, 0], 0.0), np.maximum(A[:, 0] - hi, 0.0)
            if R is not None:
                R[:, 0] = above - below
            d = np.sqrt(w2 + (below + above) ** 2)
        else:
            worst = self._worst(A)
            if r >= 4:
                return np.sqrt(w2 + np.maximum(worst, 0.0) ** 2), None
            d2 = np.zeros(n)
            # The fast expanded formulas are accurate once the distance exceeds ``near`` (it is
            # at least ``worst``); points closer to the surface take the stable path.
            near = 1e-6 * self._scale
            for stable, sel in ((True, (worst > 0) & (worst <= near)), (False, worst > near)):
                out = np.flatnonzero(sel)
                step = 256 if stable else _CHUNK
                for i in range(0, out.size, step):  # chunks of outside points bound the memory
                    idx = out[i : i + step]
                    if r == 2:
                        d2[idx], P = _segments_closest(A[idx], self._segA, self._segB, stable)
                    else:
                        d2[idx], P = self._facets.closest(A[idx], stable)
                    if R is not None:
                        R[idx] = A[idx] - P
            d = np.sqrt(w2 + d2)
        if R is None:
            return d, None
        D = R @ self._U.T
        return d, D if W is None else D + W

    def _core_distance(self, X: NDArray) -> NDArray:
        """Distance to the undilated hull ``(n,)`` (exact for rank <= 3, else Eq. 3.41)."""
        return self._core(X, False)[0]

    def project(self, X: ArrayLike) -> NDArray[np.float64]:
        """Nearest point of the dilated hull ``(n, k)`` for points ``X`` ``(n, k)`` (§3.4.1).

        Exact for affine rank ``<= 3``: with ``c`` the nearest point of the undilated hull and
        ``d = |x - c|``, the nearest point of the dilation is ``x`` if ``d <= margin``, else
        ``c + margin (x - c) / d``. Points inside are returned unchanged.

        Raises
        ------
        NotImplementedError
            For hulls of affine rank ``>= 4`` (no exact nearest point here).
        """
        X = check_points(X, self._k)
        d, D = self._core(X, True)
        assert D is not None
        move = d > self.margin
        out = X.copy()
        if np.any(move):
            f = 1.0 - self.margin / d[move]
            out[move] = X[move] - f[:, None] * D[move]
        return out

    @property
    def projectable(self) -> bool:
        """Whether :meth:`project` is available (affine rank ``<= 3``)."""
        return self.rank <= 3

    def contains(self, X: ArrayLike, *, exact: bool = True, **kw: Any) -> NDArray[np.bool_]:
        """Inclusion ``(n,)`` of points ``X`` ``(n, k)``.

        ``exact=False`` tests the facet-offset polytope ``max_i(n_i . x + b_i) <= margin`` of a
        full-rank hull only: a superset of the dilated hull (it differs near the corners, within
        the margin), one matrix product instead of exact distances in the margin band — for
        ranking many candidates, not for deciding.
        """
        X = check_points(X, self._k)
        if self.rank == self._k and self._k >= 2:
            A = (X - self._mu) @ self._U
            worst = self._worst(A)
            inside = worst <= self.margin
            if self.margin == 0 or self.rank >= 4 or not exact:
                return inside
            # only points in the margin band need the exact distance
            band = np.flatnonzero(inside & (worst > 0))
            if band.size:
                inside[band] = self._core_distance(X[band]) <= self.margin
            return inside
        return self._core_distance(X) <= self.margin

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        X = check_points(X, self._k)
        return np.maximum(self._core_distance(X) - self.margin, 0.0)

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        n = check_n(n)
        if self.margin == 0 and self.rank == self._k and self._k >= 2:
            if self._table is None:
                self._table = _simplices(self.points)
            return _simplex_sample(self.points, n, rng, self._table)
        if self.rank == self._k and self._k >= 2:
            if self.margin > 0.5 * self._inradius():
                return self._minkowski_sample(n, rng)
            return self._scaled_rejection(n, rng)[0]
        if self.margin == 0:  # k == 1 full rank: an interval
            lo, hi = self._iv
            return self._mu + rng.uniform(lo, hi, (n, 1)) * self._U.T
        return self._rejection(n, rng)

    def _inradius(self) -> float:
        """Least facet distance ``rho`` of the vertex mean (full-rank hulls)."""
        c = self.points.mean(axis=0)
        A = ((c - self._mu) @ self._U)[None]
        return float(-(A @ self._eq[:, :-1].T + self._eq[:, -1]).max())

    def _minkowski_sample(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """A hull point plus a uniform offset in the margin ball: always inside, not uniform.

        Used when the margin dwarfs the hull (e.g. a tight fit enlarged by measurement noise):
        the scaled-hull proposal of :meth:`_scaled_rejection` would then accept almost nothing.
        """
        if self._table is None:
            self._table = _simplices(self.points)
        X = _simplex_sample(self.points, n, rng, self._table)
        d = rng.normal(size=(n, self._k))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        r = self.margin * rng.uniform(0.0, 1.0, (n, 1)) ** (1.0 / self._k)
        return X + d * r

    def _scaled_rejection(self, n: int, rng: np.random.Generator) -> tuple[NDArray, float]:
        """Uniform samples of a full-rank dilated hull and the acceptance rate.

        Proposal: the hull scaled about its vertex mean ``c`` by ``s = 1 + margin / rho``
        (``rho`` the least facet distance of ``c``), which holds the facet-offset polytope and
        hence the dilation; the samples that fall in the region are uniform in it.
        """
        c = self.points.mean(axis=0)
        A = ((c - self._mu) @ self._U)[None]
        rho = float(-(A @ self._eq[:, :-1].T + self._eq[:, -1]).max())
        s = 1.0 + self.margin / rho
        if self._table is None:
            self._table = _simplices(self.points)
        out, have, tried, batch = [], 0, 0, max(1024, 2 * n)
        while have < n:
            X = c + s * (_simplex_sample(self.points, batch, rng, self._table) - c)
            X = X[self.contains(X)]
            out.append(X)
            have += X.shape[0]
            tried += batch
            rate = max(have, 1) / tried
            batch = int(min(200_000, max(1024, 1.2 * (n - have) / rate)))
        return np.vstack(out)[:n], have / tried

    def _box(self) -> tuple[NDArray, NDArray]:
        Y = (self.points - self._mu) @ self._frame.T
        return Y.min(axis=0) - self.margin, Y.max(axis=0) + self.margin

    def _rejection(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        lo, hi = self._box()
        out, have, batch = [], 0, max(1024, 2 * n)
        while have < n:
            X = rng.uniform(lo, hi, (batch, self._k)) @ self._frame + self._mu
            X = X[self.contains(X)]
            out.append(X)
            have += X.shape[0]
            rate = max(have, 1) / (batch * len(out))
            batch = int(min(200_000, max(1024, 1.2 * (n - have) / rate)))
        return np.vstack(out)[:n]

    @classmethod
    def fit(
        cls,
        points: ArrayLike,
        *,
        margin: float | None = None,
        max_vertices: int | None = None,
        tol: float | None = None,
        method: str = "dilate",
        **opts: Any,
    ) -> ConvexHull:
        """Convex hull of ``points`` ``(n, k)`` (Qhull): the least-area convex set holding them.

        ``margin`` defaults to a relative 1e-9 of the coordinates, so rounding cannot put a
        training point outside and coplanar data give a valid (thin) region. With
        ``max_vertices`` or ``tol`` the hull is replaced by its outer approximation
        :meth:`simplified` (``method``; fewer facets, a slightly larger region). None by
        default here; the deduce stage sets its own default.
        """
        P = check_points(points)
        if margin is None:
            margin = fit_tol(P)
        hull = cls(P, margin)
        if max_vertices is None and tol is None:
            return hull
        return hull.simplified(max_vertices=max_vertices, tol=tol, method=method)

    def simplified(
        self, max_vertices: int | None = None, tol: float | None = None, method: str = "dilate"
    ) -> ConvexHull:
        """Vertex-bounded outer approximation from a subset ``V'`` of the vertices ``V``.

        Greedy farthest-point insertion picks ``V'``: start from the two extremes along the
        first principal axis, then add the vertex farthest from the current ``conv(V')`` until
        ``V'`` has ``max_vertices`` vertices or the largest distance ``delta`` of ``V`` to
        ``conv(V')`` is ``<= tol`` (units of the points), whichever comes first. Then

        - ``method="dilate"``: ``conv(V')`` dilated by ``margin + delta`` (Eq. 3.40–3.42 with a
          larger margin). ``delta`` bounds the distance of every point the hull holds (the
          distance to a convex set is convex), so the result holds this region. At most
          ``max_vertices`` vertices, ``2 v - 4`` facets in R^3.
        - ``method="shift"``: every facet plane of ``conv(V')`` moved out to support ``V``
          (``n . x <= max_V n . v``, a shift of at most ``delta``), the planes intersected
          (Qhull), dilated by ``margin``. Holds ``conv(V)`` exactly, so values inside the
          exact hull stay off the margin band (no exact distances when checked) and the volume
          grows less, but the polytope has up to twice as many vertices as ``V'`` (at most
          ``2 max_vertices - 4`` planes). Falls back to ``"dilate"`` where the intersection
          fails or gains nothing.

        Any rounding that leaves a vertex of ``V`` outside the result is added to its margin.
        The check cost of a region group falls with the facets (``benchmarks/hull_simplify.py``).

        Parameters
        ----------
        max_vertices : int, optional
            Upper bound of ``len(V')`` (>= 2); None: no bound.
        tol : float, optional
            Stop once ``delta <= tol`` (>= 0); None: only ``max_vertices`` stops.
        method : {"dilate", "shift"}

        Returns
        -------
        ConvexHull
            ``self`` unchanged when both are None, when nothing is dropped, or for affine rank
            ``>= 4`` (where :meth:`distance` is only a lower bound, so ``delta`` would not be
            safe) or ``<= 1`` (at most two vertices).
        """
        if max_vertices is not None:
            if isinstance(max_vertices, bool) or int(max_vertices) != max_vertices:
                raise ValueError(f"max_vertices must be an integer, got {max_vertices!r}")
            max_vertices = int(max_vertices)
            if max_vertices < 2:
                raise ValueError(f"max_vertices must be >= 2, got {max_vertices}")
        if tol is not None:
            tol = float(tol)
            if not tol >= 0:
                raise ValueError(f"tol must be >= 0, got {tol}")
        if method not in ("dilate", "shift"):
            raise ValueError(f"method must be 'dilate' or 'shift', got {method!r}")
        V = self.points
        if (max_vertices is None and tol is None) or not 2 <= self.rank <= 3:
            return self
        if max_vertices is not None and V.shape[0] <= max_vertices and tol is None:
            return self
        sel = _greedy_vertices(V, self._U, self._mu, max_vertices, tol)[0]
        if len(sel) == V.shape[0]:
            return self
        if method == "shift":
            out = self._shifted(sel)
            if out is not None:
                return out
        # delta measured on the hull as built (its rank and facets), over every vertex; the
        # distances are exact up to rounding, which the relative 1e-9 covers
        core = ConvexHull(V[sel], 1.0)
        delta = float(core._core_distance(V).max())
        return ConvexHull(core.points, self.margin + delta * (1 + 1e-9))

    def _shifted(self, sel: list[int]) -> ConvexHull | None:
        """The support-shifted facets of ``conv(V[sel])`` intersected (``method="shift"`` of
        :meth:`simplified`), in the hull's affine subspace; None where that fails or has no
        fewer facets than this hull."""
        A = (self.points - self._mu) @ self._U  # (m, r) subspace coordinates
        try:
            h = _QHull(A[sel])
            N = np.unique(np.round(h.equations[:, :-1], 12), axis=0)  # coplanar triangles merged
            N /= np.linalg.norm(N, axis=1, keepdims=True)
            b = (A @ N.T).max(axis=0)  # support of every vertex of V
            W = HalfspaceIntersection(np.c_[N, -b], A.mean(axis=0)).intersections
            out = ConvexHull(self._mu + W @ self._U.T, self.margin)
        except (QhullError, ValueError):
            return None
        if out.rank != self.rank or out._eq.shape[0] >= self._eq.shape[0]:
            return None
        miss = float(out._core_distance(self.points).max())  # rounding of the intersections
        if miss > 1e-9 * self._scale:
            return None
        return out.enlarge(miss * (1 + 1e-9)) if miss > 0 else out

    def enlarge(self, eps: float) -> ConvexHull:
        """The same hull with ``margin + eps``: exactly the union of eps-balls (Minkowski sum)."""
        eps = check_eps(eps)
        return ConvexHull(self.points, self.margin + eps)

    # ---------------------------------------------------------------------------- measures
    def _intrinsic3(self) -> tuple[float, float, float]:
        """Intrinsic volumes ``(V3, V2, V1)`` of the undilated hull in R^3."""
        r = self.rank
        if r == 3:
            h = self._h
            S, nb = h.simplices, h.neighbors
            N = self._eq[:, :3]
            theta, length = [], []
            for m in range(3):  # edge opposite vertex m is shared with neighbour nb[:, m]
                a, b = h.points[S[:, (m + 1) % 3]], h.points[S[:, (m + 2) % 3]]
                cosang = np.einsum("ij,ij->i", N, N[nb[:, m]])
                theta.append(np.arccos(np.clip(cosang, -1.0, 1.0)))
                length.append(np.linalg.norm(a - b, axis=1))
            mean_curv = 0.5 * float(np.sum(np.concatenate(theta) * np.concatenate(length)))
            return self._vol_r, 0.5 * self._area_r, mean_curv / (2 * math.pi)
        if r == 2:
            return 0.0, self._vol_r, 0.5 * self._area_r
        if r == 1:
            return 0.0, 0.0, self._vol_r
        return 0.0, 0.0, 0.0

    def volume(self) -> float:
        m, k = self.margin, self._k
        if k == 3:
            V3, V2, V1 = self._intrinsic3()
            return V3 + 2 * V2 * m + math.pi * V1 * m * m + 4.0 / 3.0 * math.pi * m**3
        if k == 2:
            A, L = (self._vol_r, self._area_r) if self.rank == 2 else (0.0, 2 * self._vol_r)
            return A + L * m + math.pi * m * m
        if k == 1:
            return self._vol_r + 2 * m
        if m == 0:
            return self._vol_r
        if self.rank == k:
            s = self._scaled_rejection(MC_SAMPLES // 10, np.random.default_rng(MC_SEED))[1]
            grow = 1.0 + m / float(
                -self._worst(((self.points.mean(0) - self._mu) @ self._U)[None])[0]
            )
            return self._vol_r * grow**k * s
        lo, hi = self._box()
        rng = np.random.default_rng(MC_SEED)
        X = rng.uniform(lo, hi, (MC_SAMPLES, k)) @ self._frame + self._mu
        return float(np.prod(hi - lo) * self.contains(X).mean())

    def surface_area(self) -> float:
        m, k = self.margin, self._k
        if k == 3:
            _, V2, V1 = self._intrinsic3()
            return 2 * V2 + 2 * math.pi * V1 * m + 4 * math.pi * m * m
        if k == 2:
            L = self._area_r if self.rank == 2 else 2 * self._vol_r
            return L + 2 * math.pi * m
        if k == 1:
            return 2.0
        if self.rank == k:
            return self._area_r
        return 2 * self._vol_r if self.rank == k - 1 else 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain form with the points rounded to :data:`DICT_DECIMALS` decimals.

        Learned hulls have ~100 vertices, and a model has a thousand hulls: 17 significant digits
        would double the file for nothing. Where rounding moves a point, the margin grows by the
        largest move, so the written region holds the exact one; rounding rounded points moves
        nothing, so load/save round trips are byte-stable.
        """
        P = np.asarray(self.points, dtype=np.float64)
        R = np.round(P, DICT_DECIMALS)
        shift = float(np.max(np.linalg.norm(R - P, axis=1))) if P.size else 0.0
        margin = self.margin
        if shift > 1e-12:  # re-rounding rounded points moves them by ~1e-17 at most
            margin += shift * (1 + 1e-9)
        # Rounding can turn a vertex into an interior or coplanar point, and Qhull may call a
        # vertex of a nearly flat cap coplanar once the points around it are gone; a reload
        # keeps only the vertices it finds: write the fixpoint, so round trips are stable.
        for _ in range(5):
            try:
                V = ConvexHull(R, margin).points
            except ValueError:  # degenerate without margin: nothing to reduce
                break
            if V.shape[0] == R.shape[0]:
                break
            R = V
        return {"type": self.kind, "points": floats(R), "margin": float(margin)}

    @classmethod
    def _from_dict(cls, d: dict[str, Any], path: str) -> ConvexHull:
        check_keys(d, ("points", "margin"), path)
        P = as_matrix(d["points"], f"{path}.points")
        margin = as_scalar(d["margin"], f"{path}.margin", minimum=0.0)
        try:
            return cls(P, margin)
        except ValueError as exc:
            raise ValidationError(str(exc), where=f"{path}.points") from None

    def __repr__(self) -> str:
        return f"ConvexHull(dim={self._k}, vertices={len(self.points)}, margin={self.margin:g})"
