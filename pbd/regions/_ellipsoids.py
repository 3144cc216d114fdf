"""Time-indexed sequence of ellipsoids learned by GMM/GMR (thesis §3.1.3, Eq. 3.43–3.47)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import elliprg, gamma

from pbd._errors import ValidationError
from pbd.regions._base import Region
from pbd.regions._common import (
    MC_SAMPLES,
    MC_SEED,
    as_matrix,
    as_scalar,
    as_vector,
    check_eps,
    check_keys,
    check_n,
    fit_tol,
    floats,
)
from pbd.spatial import check_points

_NEWTON_ITERS = 60


def _unit_ball_volume(k: int) -> float:
    return math.pi ** (k / 2) / gamma(k / 2 + 1)


def _sphere_directions(k: int, n: int) -> NDArray[np.float64]:
    """Fixed-seed unit vectors for the quadratures of ellipsoid areas and mean widths."""
    g = np.random.default_rng(MC_SEED).normal(size=(n, k))
    return g / np.linalg.norm(g, axis=1, keepdims=True)


def ellipsoid_area(a: NDArray[np.float64]) -> float:
    """Surface measure of an ellipsoid with semi-axes ``a`` ``(k,)``.

    Closed forms for k = 1, 2 (complete elliptic integral) and 3 (Carlson's ``R_G``:
    ``S = 4 pi abc R_G(a^-2, b^-2, c^-2)``); for k >= 4 the surface integral
    ``prod(a) |S^{k-1}| E_u |u / a|`` with 100 000 fixed-seed directions.
    """
    a = np.asarray(a, dtype=np.float64)
    k = a.size
    if k == 1:
        return 2.0
    if k == 2:
        from scipy.special import ellipe

        hi, lo = float(a.max()), float(a.min())
        return 4.0 * hi * float(ellipe(1.0 - (lo / hi) ** 2)) if hi > 0 else 0.0
    if np.any(a <= 0):
        return 0.0
    if k == 3:
        return float(4 * math.pi * np.prod(a) * elliprg(*(1.0 / a**2)))
    u = _sphere_directions(k, 100_000)
    sphere = k * _unit_ball_volume(k)
    return float(np.prod(a) * sphere * np.mean(np.linalg.norm(u / a, axis=1)))


def _nearest_core(P: NDArray[np.float64], A: NDArray[np.float64]) -> NDArray[np.float64]:
    """Nearest points on axis-aligned ellipsoids with semi-axes ``A`` ``(n, k)`` to points ``P``
    ``(n, k)`` outside them.

    Solves ``sum_j (a_j p_j / (s + a_j^2))^2 = 1`` for the Lagrange multiplier ``s >= 0`` by
    Newton's method: the left side is convex and decreasing, so iterates started left of the
    root (at the lower bound ``a_min |p| - a_max^2``) increase monotonically to it. The nearest
    point is ``q_j = a_j^2 p_j / (s + a_j^2)``.
    """
    A2 = A * A
    ap2 = (A * P) ** 2
    s = np.maximum(A.min(axis=1) * np.linalg.norm(P, axis=1) - A2.max(axis=1), 0.0)
    for _ in range(_NEWTON_ITERS):  # fixed count of vectorised Newton steps
        d = s[:, None] + A2
        f = np.sum(ap2 / (d * d), axis=1) - 1.0
        fp = -2.0 * np.sum(ap2 / (d * d * d), axis=1)
        step = np.where(fp < 0, -f / fp, 0.0)
        s = np.maximum(s + step, 0.0)
        if np.all(np.abs(step) <= 1e-15 * (1.0 + s)):
            break
    return A2 * P / (s[:, None] + A2)


def ellipsoid_distance(P: NDArray[np.float64], A: NDArray[np.float64]) -> NDArray[np.float64]:
    """Exact Euclidean distance of points ``P`` ``(n, k)`` (principal-frame coordinates) to
    axis-aligned ellipsoids with semi-axes ``A`` (``(n, k)``, one per point, or ``(k,)``).

    (The thesis's Eq. 3.45 maps the unit-sphere projection back, which is not the Euclidean
    distance; the exact one is cheap, see :func:`_nearest_core`.)
    """
    A = np.broadcast_to(A, P.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        R = P / A
    out = np.zeros(P.shape[0])
    idx = np.flatnonzero(~(np.einsum("ij,ij->i", R, R) <= 1.0))
    if idx.size:
        p = P[idx]
        out[idx] = np.linalg.norm(p - _nearest_core(p, A[idx]), axis=1)
    return out


class EllipsoidSequence(Region):
    """Sequence of ellipsoids indexed by normalised time (Eq. 3.43–3.47).

    At normalised time ``t`` the active ellipsoid is the nearest stored time sample,
    ``i = clip(floor(t (m - 1) + 0.5), 0, m - 1)`` (stored ``times`` are normally the uniform grid
    ``linspace(0, 1, m)``); it is ``(x - h_i)^T H_i (x - h_i) <= 1`` with
    ``H_i = inv(Sigma_i) / n_std^2`` (``n_std = 3``: the thesis's ``H = 9 Sigma^-1``), dilated by
    ``margin``. Methods take the time as keyword ``t`` (scalar or ``(n,)``); without it the
    region is the union over all stored times.

    Parameters
    ----------
    times : array_like, shape (m,)
        Increasing normalised times in [0, 1].
    centers : array_like, shape (m, k)
    covariances : array_like, shape (m, k, k)
        Symmetric positive definite.
    n_std : float
        Ellipsoid size in standard deviations.
    margin : float
        Dilation radius (same unit as the points).

    Notes
    -----
    ``distance`` is exact (see :func:`ellipsoid_distance`) minus the margin. ``sample`` is
    uniform in the ball image (not the thesis's cube, Eq. 3.47), with rejection for
    ``margin > 0``; without ``t`` it is uniform on the union. ``volume`` and ``surface_area``
    are time averages over the stored samples of the active ellipsoid's measure (closed form;
    for ``margin > 0`` the Steiner formula with a fixed quadrature of the mean width when
    k = 3, otherwise a fixed-seed Monte Carlo volume and the area of the ellipsoid with
    semi-axes ``a + margin``, an approximation).
    """

    kind: ClassVar[str] = "ellipsoid_sequence"

    def __init__(
        self,
        times: ArrayLike,
        centers: ArrayLike,
        covariances: ArrayLike,
        n_std: float = 3.0,
        margin: float = 0.0,
    ):
        self.times = np.array(times, dtype=np.float64).reshape(-1)
        self.centers = np.array(centers, dtype=np.float64)
        self.covariances = np.array(covariances, dtype=np.float64)
        m = self.times.size
        if self.centers.ndim != 2 or self.centers.shape[0] != m or m == 0:
            raise ValueError(f"centers must have shape ({m}, k), got {self.centers.shape}")
        k = self.centers.shape[1]
        if self.covariances.shape != (m, k, k):
            raise ValueError(
                f"covariances must have shape ({m}, {k}, {k}), got {self.covariances.shape}"
            )
        if np.any(np.diff(self.times) <= 0) or self.times[0] < 0 or self.times[-1] > 1:
            raise ValueError("times must be increasing within [0, 1]")
        self.n_std = float(n_std)
        self.margin = float(margin)
        if not self.n_std > 0 or not self.margin >= 0:
            raise ValueError(f"need n_std > 0 and margin >= 0, got {n_std}, {margin}")
        sym = 0.5 * (self.covariances + np.swapaxes(self.covariances, 1, 2))
        lam, Q = np.linalg.eigh(sym)
        if np.any(lam <= 0) or not np.allclose(sym, self.covariances, rtol=1e-9, atol=1e-15):
            bad = int(
                np.flatnonzero(
                    (lam <= 0).any(axis=1)
                    | ~np.all(np.isclose(sym, self.covariances, rtol=1e-9, atol=1e-15), axis=(1, 2))
                )[0]
            )
            raise ValueError(f"covariances[{bad}] is not symmetric positive definite")
        self._Q = Q  # (m, k, k): columns are principal axes
        self._a = self.n_std * np.sqrt(lam)  # (m, k) semi-axes

    @property
    def dim(self) -> int:
        return int(self.centers.shape[1])

    def index(self, t: ArrayLike) -> NDArray[np.intp]:
        """Active ellipsoid per time: nearest time sample of the uniform grid ``(n,)``."""
        t = np.asarray(t, dtype=np.float64)
        m = self.times.size
        return np.clip(np.floor(t * (m - 1) + 0.5), 0, m - 1).astype(np.intp).reshape(-1)

    def _idx(self, n: int, t: ArrayLike) -> NDArray[np.intp]:
        i = self.index(t)
        if i.size == 1:
            return np.full(n, i[0])
        if i.size != n:
            raise ValueError(f"t must be a scalar or have shape ({n},), got {np.shape(t)}")
        return i

    def _core(self, X: NDArray, i: NDArray | int) -> NDArray:
        """Distance to the undilated ellipsoid(s) ``i`` (an index per point or one index)."""
        if np.ndim(i) == 0:
            P = (X - self.centers[i]) @ self._Q[i]
            return ellipsoid_distance(P, self._a[i])
        P = np.einsum("nk,nkj->nj", X - self.centers[i], self._Q[i])
        return ellipsoid_distance(P, self._a[i])

    def _scaled_norms(self, X: NDArray) -> NDArray:
        """``rho[n, i] = |Q_i^T (x_n - h_i) / a_i|`` ``(n, m)``: 1 on ellipsoid i's surface."""
        D = X[:, None, :] - self.centers[None, :, :]
        Y = np.einsum("nmk,mkj->nmj", D, self._Q) / self._a[None, :, :]
        return np.sqrt(np.einsum("nmj,nmj->nm", Y, Y))

    def _union_core(self, X: NDArray) -> NDArray:
        """Distance to the union of the undilated ellipsoids, exact, with pruning.

        ``(rho_i - 1) a_min_i`` bounds the distance to ellipsoid ``i`` from below (scaling by
        ``1 / a`` shrinks lengths by at most ``1 / a_min``) and the radial point
        ``h_i + (x - h_i) / rho_i`` lies on it, bounding it from above; only ellipsoids whose
        lower bound beats the best upper bound are solved exactly.
        """
        n, m = X.shape[0], self.times.size
        out = np.empty(n)
        amin = self._a.min(axis=1)
        step = max(1, 2_000_000 // (m * self.dim))
        for s0 in range(0, n, step):  # chunks bound the (n, m, k) temporaries
            Xc = X[s0 : s0 + step]
            rho = self._scaled_norms(Xc)
            lower = np.maximum(rho - 1.0, 0.0) * amin
            dist_c = np.linalg.norm(Xc[:, None, :] - self.centers[None], axis=2)
            with np.errstate(divide="ignore", invalid="ignore"):
                upper = np.where(rho > 1, dist_c * (1.0 - 1.0 / rho), 0.0)
            best = upper.min(axis=1)
            # exact distance to the most promising ellipsoid first tightens the bound
            first = np.argmin(np.where(rho > 1, lower, np.inf), axis=1)
            out_pts = np.flatnonzero(best > 0)
            d = best.copy()
            if out_pts.size:
                c1 = first[out_pts]
                P = np.einsum("pk,pkj->pj", Xc[out_pts] - self.centers[c1], self._Q[c1])
                d[out_pts] = np.minimum(d[out_pts], ellipsoid_distance(P, self._a[c1]))
            cand = (lower < d[:, None]) & (rho > 1)
            cand[np.arange(len(Xc)), first] = False
            rows, cols = np.nonzero(cand)
            if rows.size:
                P = np.einsum("pk,pkj->pj", Xc[rows] - self.centers[cols], self._Q[cols])
                exact = ellipsoid_distance(P, self._a[cols])
                np.minimum.at(d, rows, exact)
            out[s0 : s0 + step] = d
        return out

    def distance(self, X: ArrayLike, t: ArrayLike | None = None, **kw: Any) -> NDArray[np.float64]:
        X = check_points(X, self.dim)
        if t is None:
            d = self._union_core(X)
        else:
            d = self._core(X, self._idx(X.shape[0], t))
        return np.maximum(d - self.margin, 0.0)

    def contains(self, X: ArrayLike, t: ArrayLike | None = None, **kw: Any) -> NDArray[np.bool_]:
        X = check_points(X, self.dim)
        if t is None:
            reach = 1.0 + self.margin / self._a.min(axis=1)
            inside = np.zeros(X.shape[0], dtype=bool)
            maybe = np.zeros(X.shape[0], dtype=bool)
            for i in range(0, X.shape[0], 20_000):  # chunks bound the (n, m, k) temporaries
                rho = self._scaled_norms(X[i : i + 20_000])
                inside[i : i + 20_000] = (rho <= 1.0).any(axis=1)
                # beyond 1 + margin / a_min (scaled) a point is outside the dilation too
                maybe[i : i + 20_000] = (rho <= reach).any(axis=1)
            if self.margin == 0:
                return inside
            maybe &= ~inside
        else:
            idx = self._idx(X.shape[0], t)
            P = np.einsum("nk,nkj->nj", X - self.centers[idx], self._Q[idx]) / self._a[idx]
            rho = np.sqrt(np.einsum("nj,nj->n", P, P))
            inside = rho <= 1.0
            if self.margin == 0:
                return inside
            maybe = ~inside & (rho <= 1.0 + self.margin / self._a[idx].min(axis=1))
        j = np.flatnonzero(maybe)
        if j.size:
            core = self._union_core(X[j]) if t is None else self._core(X[j], idx[j])
            inside[j] = core <= self.margin
        return inside

    def project(self, X: ArrayLike, t: ArrayLike | None = None) -> NDArray[np.float64]:
        """Nearest point of the region at ``t`` ``(n, k)`` (exact; without ``t``: of the union)."""
        X = check_points(X, self.dim)
        if t is None:
            best = np.full(X.shape[0], np.inf)
            idx = np.zeros(X.shape[0], dtype=np.intp)
            for i in range(self.times.size):
                d = self._core(X, i)
                idx = np.where(d < best, i, idx)
                best = np.minimum(best, d)
        else:
            idx = self._idx(X.shape[0], t)
        D = X - self.centers[idx]
        P = np.einsum("nk,nkj->nj", D, self._Q[idx])
        a = self._a[idx]
        d = ellipsoid_distance(P, a)
        # the nearest point of the dilated ellipsoid lies on the segment to the core's nearest
        Q = P.copy()
        out = d > self.margin
        if np.any(out):
            Q[out] = _nearest_core(P[out], a[out])
            Q[out] += (P[out] - Q[out]) * (self.margin / d[out])[:, None]
        return np.einsum("nj,nkj->nk", Q, self._Q[idx]) + self.centers[idx]

    def _sample_at(self, idx: NDArray[np.intp], rng: np.random.Generator) -> NDArray[np.float64]:
        n, k = idx.size, self.dim
        out = np.empty((n, k))
        todo = np.arange(n)
        while todo.size:  # rejection rounds (one round when margin = 0)
            j = idx[todo]
            if self.margin == 0:
                g = rng.normal(size=(todo.size, k))
                g /= np.linalg.norm(g, axis=1, keepdims=True)
                u = g * rng.uniform(size=(todo.size, 1)) ** (1.0 / k) * self._a[j]
                keep = np.ones(todo.size, dtype=bool)
            else:
                half = self._a[j] + self.margin
                u = rng.uniform(-half, half)
                keep = ellipsoid_distance(u, self._a[j]) <= self.margin
            X = np.einsum("nj,nkj->nk", u, self._Q[j]) + self.centers[j]
            out[todo[keep]] = X[keep]
            todo = todo[~keep]
        return out

    def sample(
        self, n: int, rng: np.random.Generator, t: ArrayLike | None = None, **kw: Any
    ) -> NDArray[np.float64]:
        n = check_n(n)
        if t is not None:
            return self._sample_at(self._idx(n, t), rng)
        # uniform on the union: part ~ its volume, then keep with probability 1 / coverage
        vols = np.array([self._volume_i(i) for i in range(self.times.size)])
        out, have = [], 0
        while have < n:
            b = max(64, 2 * (n - have))
            j = rng.choice(self.times.size, size=b, p=vols / vols.sum())
            X = self._sample_at(j, rng)
            cover = np.zeros(b)
            for i in range(self.times.size):
                cover += self._core(X, i) <= self.margin
            X = X[rng.uniform(size=b) * np.maximum(cover, 1) <= 1.0]
            out.append(X)
            have += X.shape[0]
        return np.vstack(out)[:n]

    @classmethod
    def fit(
        cls,
        points: ArrayLike,
        *,
        t: ArrayLike | None = None,
        n_components: int = 3,
        n_times: int = 50,
        n_std: float = 3.0,
        reg_covar: float = 1e-6,
        random_state: int | None = 0,
        **opts: Any,
    ) -> EllipsoidSequence:
        """GMM over ``(t, x)`` and Gaussian mixture regression ``p(x | t)`` (§3.1.3).

        A scikit-learn ``GaussianMixture`` (full covariances, ``reg_covar`` on the diagonal) is
        fitted to ``[t, x]``; ``gmr`` conditions it on each of ``n_times`` uniform times and
        moment-matches the conditional mixture to ``N(mu_t, Sigma_t)`` (``h = mu_t``,
        ``H = inv(Sigma_t) / n_std^2``). The thesis's ellipsoids need not contain every
        training point, the fit must: ``margin`` is set to the largest distance of a training
        point to its active ellipsoid (0 if all are inside) plus a relative 1e-9.

        Parameters
        ----------
        points : array_like, shape (n, k)
        t : array_like, shape (n,), optional
            Normalised times in [0, 1]; default ``linspace(0, 1, n)`` (points in time order).
        """
        from gmr import GMM
        from sklearn.mixture import GaussianMixture

        X = check_points(points)
        n = X.shape[0]
        tt = np.linspace(0.0, 1.0, n) if t is None else np.asarray(t, dtype=np.float64).reshape(-1)
        if tt.size != n:
            raise ValueError(f"t must have shape ({n},), got {np.shape(t)}")
        if np.any(tt < 0) or np.any(tt > 1):
            raise ValueError("t must be normalised to [0, 1]")
        n_components = max(1, min(int(n_components), n))
        Z = np.column_stack([tt, X])
        gm = GaussianMixture(
            n_components, covariance_type="full", reg_covar=reg_covar, random_state=random_state
        ).fit(Z)
        gmm = GMM(
            n_components,
            priors=gm.weights_,
            means=gm.means_,
            covariances=gm.covariances_,
            random_state=random_state,
        )
        times = np.linspace(0.0, 1.0, int(n_times))
        k = X.shape[1]
        centers = np.empty((times.size, k))
        covs = np.empty((times.size, k, k))
        for j, tau in enumerate(times):  # one regression per stored time sample
            mvn = gmm.condition([0], np.array([tau])).to_mvn()
            centers[j] = mvn.mean
            c = 0.5 * (mvn.covariance + mvn.covariance.T)
            lam, Q = np.linalg.eigh(c)
            covs[j] = (Q * np.maximum(lam, reg_covar)) @ Q.T
        covs = 0.5 * (covs + np.swapaxes(covs, 1, 2))
        seq = cls(times, centers, covs, n_std=n_std, margin=0.0)
        d = seq.distance(X, t=tt)
        margin = float(d.max()) + fit_tol(X)
        return cls(times, centers, covs, n_std=n_std, margin=margin)

    def enlarge(self, eps: float) -> EllipsoidSequence:
        """The same ellipsoids with ``margin + eps`` (exactly the union of eps-balls)."""
        eps = check_eps(eps)
        return EllipsoidSequence(
            self.times, self.centers, self.covariances, self.n_std, self.margin + eps
        )

    # measures: averages over the stored time samples
    def _volume_i(self, i: int) -> float:
        a, m, k = self._a[i], self.margin, self.dim
        v = _unit_ball_volume(k) * float(np.prod(a))
        if m == 0:
            return v
        if k == 3:
            S = ellipsoid_area(a)
            M = 2 * math.pi * self._mean_width(a)
            return v + S * m + M * m * m + 4.0 / 3.0 * math.pi * m**3
        half = a + m
        rng = np.random.default_rng(MC_SEED)
        u = rng.uniform(-half, half, (MC_SAMPLES // 4, k))
        return float(np.prod(2 * half) * np.mean(ellipsoid_distance(u, a) <= m))

    @staticmethod
    def _mean_width(a: NDArray[np.float64]) -> float:
        u = _sphere_directions(a.size, 20_000)
        return float(2.0 * np.mean(np.sqrt((u * u) @ (a * a))))

    def _area_i(self, i: int) -> float:
        a, m = self._a[i], self.margin
        if m == 0:
            return ellipsoid_area(a)
        if self.dim == 3:
            return ellipsoid_area(a) + 4 * math.pi * self._mean_width(a) * m + 4 * math.pi * m * m
        return ellipsoid_area(a + m)

    def volume(self) -> float:
        return float(np.mean([self._volume_i(i) for i in range(self.times.size)]))

    def surface_area(self) -> float:
        return float(np.mean([self._area_i(i) for i in range(self.times.size)]))

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": self.kind,
            "times": floats(self.times),
            "centers": floats(self.centers),
            "covariances": floats(self.covariances),
            "n_std": float(self.n_std),
            "margin": float(self.margin),
        }

    @classmethod
    def _from_dict(cls, d: dict[str, Any], path: str) -> EllipsoidSequence:
        check_keys(d, ("times", "centers", "covariances", "n_std", "margin"), path)
        times = as_vector(d["times"], f"{path}.times")
        if times.size == 0:
            raise ValidationError("needs at least one time", where=f"{path}.times")
        if np.any(np.diff(times) <= 0) or times[0] < 0 or times[-1] > 1:
            raise ValidationError("times must be increasing within [0, 1]", where=f"{path}.times")
        centers = as_matrix(d["centers"], f"{path}.centers")
        if centers.shape[0] != times.size:
            raise ValidationError(
                f"expected {times.size} centers, got {centers.shape[0]}", where=f"{path}.centers"
            )
        k = centers.shape[1]
        covs = d["covariances"]
        if not isinstance(covs, list | tuple) or len(covs) != times.size:
            raise ValidationError(
                f"expected {times.size} covariance matrices", where=f"{path}.covariances"
            )
        C = np.stack([as_matrix(c, f"{path}.covariances[{i}]", k) for i, c in enumerate(covs)])
        for i in range(C.shape[0]):
            if C[i].shape != (k, k):
                raise ValidationError(
                    f"expected a {k}x{k} matrix", where=f"{path}.covariances[{i}]"
                )
            if (
                not np.allclose(C[i], C[i].T, rtol=1e-9, atol=1e-15)
                or np.linalg.eigvalsh(0.5 * (C[i] + C[i].T)).min() <= 0
            ):
                raise ValidationError(
                    "not symmetric positive definite", where=f"{path}.covariances[{i}]"
                )
        n_std = as_scalar(d["n_std"], f"{path}.n_std")
        if n_std <= 0:
            raise ValidationError("must be > 0", where=f"{path}.n_std")
        margin = as_scalar(d["margin"], f"{path}.margin", minimum=0.0)
        return cls(times, centers, C, n_std, margin)

    def __repr__(self) -> str:
        return f"EllipsoidSequence(m={self.times.size}, dim={self.dim}, margin={self.margin:g})"
