"""Shared machinery of the region types: parameter checks, frames, angles, 2-D distances, fitting,
and the private bases of the local-frame regions (box) and the sectors (sphere, cone, cylinder).

Nothing here is public; the region classes re-use it so each closed form is written once.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize
from scipy.spatial import ConvexHull as _QHull
from scipy.spatial import QhullError

from pbd._errors import ValidationError
from pbd.regions._base import Region
from pbd.spatial import check_points, matrix_from_rotvec, rotvec_from_matrix

TWO_PI = 2.0 * math.pi
#: Fits keep the centre / axis / apex within this many data extents of the centroid: farther
#: away a sector degenerates into a numerically poor stand-in for a box or a cylinder.
MAX_REACH = 10.0

#: Relative tolerance by which fitted parameters are widened so that the training points are
#: contained despite floating-point rounding in the local-frame transform.
FIT_RTOL = 1e-9

#: Angular margin (rad) by which fitted arcs and polar ranges are widened, for the same reason.
ANGLE_TOL = 1e-9


# --------------------------------------------------------------------------------------------
# dict parsing (pbd.regions.from_dict): explicit keys, floats only, errors name the key path
# --------------------------------------------------------------------------------------------


def check_keys(d: Mapping[str, Any], required: Iterable[str], path: str, optional=()) -> None:
    """Raise :class:`ValidationError` for missing or unknown keys of a region dict."""
    if not isinstance(d, Mapping):
        raise ValidationError(f"expected a mapping, got {type(d).__name__}", where=path)
    req = set(required) | {"type"}
    allowed = req | set(optional)
    for key in sorted(req - set(d)):
        raise ValidationError("missing key", where=f"{path}.{key}")
    for key in sorted(set(d) - allowed, key=str):
        raise ValidationError("unknown key", where=f"{path}.{key}")


def as_vector(value: Any, path: str, length: int | None = None) -> NDArray[np.float64]:
    """A list of finite floats of the given length, or a :class:`ValidationError` at ``path``."""
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
        raise ValidationError(f"expected a list of numbers, got {type(value).__name__}", where=path)
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValidationError("expected a list of numbers", where=path) from None
    if a.ndim != 1 or (length is not None and a.shape[0] != length):
        want = f"{length} numbers" if length is not None else "a flat list"
        raise ValidationError(f"expected {want}, got shape {list(a.shape)}", where=path)
    if not np.all(np.isfinite(a)):
        raise ValidationError("values must be finite", where=path)
    return a


def as_matrix(value: Any, path: str, cols: int | None = None) -> NDArray[np.float64]:
    """A list of equal-length lists of finite floats ``(m, cols)``."""
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
        raise ValidationError(f"expected a list of lists, got {type(value).__name__}", where=path)
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValidationError(
            "expected a list of equal-length lists of numbers", where=path
        ) from None
    if a.ndim != 2 or a.shape[0] == 0 or (cols is not None and a.shape[1] != cols):
        want = f"(m, {cols})" if cols is not None else "(m, k)"
        raise ValidationError(f"expected shape {want}, got {list(a.shape)}", where=path)
    if not np.all(np.isfinite(a)):
        raise ValidationError("values must be finite", where=path)
    return a


def as_scalar(value: Any, path: str, minimum: float | None = None) -> float:
    """A finite float (bool rejected), optionally ``>= minimum``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ValidationError(f"expected a number, got {type(value).__name__}", where=path)
    v = float(value)
    if not math.isfinite(v):
        raise ValidationError("value must be finite", where=path)
    if minimum is not None and v < minimum:
        raise ValidationError(f"must be >= {minimum}", where=path)
    return v


def as_range(value: Any, path: str, names: tuple[str, str]) -> tuple[float, float]:
    """A ``[lo, hi]`` pair with ``lo <= hi``."""
    a = as_vector(value, path, 2)
    if a[0] > a[1]:
        raise ValidationError(f"{names[0]} must be <= {names[1]}", where=path)
    return float(a[0]), float(a[1])


def as_nonneg_range(value: Any, path: str, names: tuple[str, str]) -> tuple[float, float]:
    """A ``[lo, hi]`` pair with ``0 <= lo <= hi``."""
    lo, hi = as_range(value, path, names)
    if lo < 0:
        raise ValidationError(f"{names[0]} must be >= 0", where=path)
    return lo, hi


def check_bounds(lo: NDArray[np.float64], hi: NDArray[np.float64], path: str) -> None:
    """Raise :class:`ValidationError` unless ``lo <= hi`` elementwise (box-like regions)."""
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        raise ValidationError(f"lower[{bad[0]}] must be <= upper[{bad[0]}]", where=path)


def as_angle_range(value: Any, path: str) -> tuple[float, float]:
    """An azimuth range ``[a0, a1]`` with ``0 <= a1 - a0 <= 2 pi`` (tiny overshoot clipped)."""
    a0, a1 = as_range(value, path, ("a0", "a1"))
    if a1 - a0 > TWO_PI * (1 + 1e-12):
        raise ValidationError("a1 - a0 must be <= 2*pi", where=path)
    return a0, a1


def floats(a: ArrayLike) -> list:
    """Nested plain-float lists for YAML."""
    return np.asarray(a, dtype=np.float64).tolist()


def pair(value: ArrayLike) -> tuple[float, float]:
    """A ``(lo, hi)`` tuple of plain floats from anything with two numbers."""
    lo, hi = np.reshape(value, 2)
    return float(lo), float(hi)


def check_eps(eps: float) -> float:
    """The enlargement margin as a float, ``ValueError`` if negative."""
    eps = float(eps)
    if eps < 0:
        raise ValueError(f"eps must be >= 0, got {eps}")
    return eps


def fit_tol(P: NDArray[np.float64]) -> float:
    """Absolute widening of fitted parameters for points ``P`` (see :data:`FIT_RTOL`)."""
    return FIT_RTOL * (1.0 + float(np.abs(P).max()))


# --------------------------------------------------------------------------------------------
# frames
# --------------------------------------------------------------------------------------------


class Frame:
    """A local frame ``y = R^T (x - center)`` with the rotation stored as a rotation vector.

    The rotation vector given is kept verbatim (``to_dict`` round-trips bit for bit); ``R`` is
    derived from it once.
    """

    __slots__ = ("R", "center", "rotvec")

    def __init__(self, center: ArrayLike, rotation: ArrayLike):
        self.center = np.array(center, dtype=np.float64).reshape(3)
        self.rotvec = np.array(rotation, dtype=np.float64).reshape(3)
        self.R = np.ascontiguousarray(matrix_from_rotvec(self.rotvec))

    def local(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(n, 3)`` world points -> ``(n, 3)`` local coordinates (row form of ``R^T (x - c)``)."""
        return (X - self.center) @ self.R

    def world(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(n, 3)`` local points -> world."""
        return Y @ self.R.T + self.center


def canonical_rotvec(R: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vector of a proper rotation matrix (det fixed to +1 by flipping the last axis)."""
    R = np.array(R, dtype=np.float64)
    if np.linalg.det(R) < 0:
        R[:, 2] = -R[:, 2]
    return rotvec_from_matrix(R)


def pca_frames(P: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """Rotation matrices whose z axis is each principal axis of ``P`` in turn (right-handed)."""
    Q = P - P.mean(axis=0)
    _, _, Vt = np.linalg.svd(Q, full_matrices=Q.shape[0] < Q.shape[1])  # no n x n U
    axes = Vt  # rows: principal directions, largest variance first
    out = []
    for i in range(3):
        z = axes[i]
        x = axes[(i + 1) % 3]
        y = np.cross(z, x)
        out.append(np.column_stack([x, y, z]))
    return out


def frame_towards(z: NDArray[np.float64]) -> NDArray[np.float64]:
    """A right-handed rotation matrix whose third column is the unit vector ``z``."""
    z = np.asarray(z, dtype=np.float64) / np.linalg.norm(z)
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def multistart_minimize(
    fun: Callable[[NDArray[np.float64]], float],
    starts: Sequence[NDArray[np.float64]],
    scale: float,
    maxiter: int = 600,
    screen_iter: int = 120,
    keep: int = 2,
    polish: bool = True,
    prescreen: int | None = None,
) -> NDArray[np.float64]:
    """Best local minimum of ``fun`` from several starts (derivative-free).

    Every start gets a short Nelder–Mead run (``screen_iter`` iterations); the ``keep`` best
    are refined by a full Nelder–Mead run (``maxiter``) and the winner by Powell (unless
    ``polish`` is false: a cheap screening fit). With ``prescreen``, only that many starts with
    the lowest objective value get the short run. The thesis optimises the
    orientation with Rosenbrock's method [86]; Nelder–Mead and Powell are equally
    derivative-free and ship with scipy. ``scale`` sets the initial simplex size.
    """

    def nm(x0, iters):
        x0 = np.asarray(x0, dtype=np.float64)
        simplex = np.vstack([x0, x0 + scale * np.eye(x0.size)])
        opts = {"initial_simplex": simplex, "maxiter": iters, "xatol": 1e-7, "fatol": 1e-12}
        return minimize(fun, x0, method="Nelder-Mead", options=opts)

    if prescreen is not None and len(starts) > prescreen:
        starts = sorted(starts, key=lambda x0: float(fun(np.asarray(x0))))[: max(prescreen, 1)]
    screened = sorted((nm(x0, screen_iter) for x0 in starts), key=lambda r: r.fun)
    best_x, best_f = screened[0].x, float(screened[0].fun)
    for r in screened[:keep]:
        res = nm(r.x, maxiter)
        if res.fun < best_f:
            best_x, best_f = res.x, float(res.fun)
    if polish:
        res = minimize(fun, best_x, method="Powell", options={"maxiter": maxiter, "xtol": 1e-6})
        if res.fun < best_f:
            best_x = res.x
    return np.asarray(best_x, dtype=np.float64)


def _rodrigues(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrix of one rotation vector (Rodrigues' formula).

    The fits' objectives call this thousands of times per fit; scipy's ``Rotation`` costs
    ~30 µs per call there, this ~3 µs.
    """
    x, y, z = float(r[0]), float(r[1]), float(r[2])
    t = math.sqrt(x * x + y * y + z * z)
    if t < 1e-8:  # second-order series: exact to rounding for tiny angles
        K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        return np.eye(3) + K + 0.5 * (K @ K)
    x, y, z = x / t, y / t, z / t
    c, s_, v = math.cos(t), math.sin(t), 1.0 - math.cos(t)
    return np.array(
        [
            [c + x * x * v, x * y * v - z * s_, x * z * v + y * s_],
            [y * x * v + z * s_, c + y * y * v, y * z * v - x * s_],
            [z * x * v - y * s_, z * y * v + x * s_, c + z * z * v],
        ]
    )


def rotate_small(R0: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float64]:
    """``R(r) @ R0``: the optimisation variable is a rotation vector relative to a start frame."""
    return _rodrigues(r) @ R0


def hull_vertices(P: NDArray[np.float64]) -> NDArray[np.float64]:
    """The extreme points of ``P`` ``(n, 3)`` (all points when the hull is degenerate)."""
    if P.shape[0] < 5:
        return P
    try:
        return P[_QHull(P).vertices]
    except QhullError:
        return P


def fit_sample(
    points: ArrayLike, max_points: int, random_state: int, hull_first: bool = False
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]:
    """The points a frame fit works on: ``(P, mu, S, scale)``.

    ``P`` ``(n, 3)`` are the checked points, ``mu`` their centroid, ``S`` the centred points the
    objective uses (at most ``max_points`` drawn at random, seeded by ``random_state``, preceded
    by up to ``max_points`` centred hull vertices if ``hull_first``) and ``scale`` their
    largest absolute coordinate (1 for a single point).
    """
    P = check_points(points, 3)
    if P.shape[0] == 0:
        raise ValueError("fit needs at least one point")
    mu = P.mean(axis=0)
    S = P - mu
    if S.shape[0] > max_points:
        pick = np.random.default_rng(random_state).choice(S.shape[0], max_points, replace=False)
        if hull_first:
            H = hull_vertices(P) - mu
            S = np.vstack([H[:max_points], S[pick]])
        else:
            S = S[pick]
    scale = float(np.abs(S).max()) or 1.0
    return P, mu, S, scale


def fit_origin_frame(
    tight: Callable[[NDArray[np.float64]], tuple[float, ...]],
    S: NDArray[np.float64],
    mu: NDArray[np.float64],
    scale: float,
    starts: Sequence[NDArray[np.float64]],
    search: Mapping[str, Any] | None = None,
) -> Frame:
    """Frame minimising the area ``tight(Y)[-1]`` of a region whose origin is free.

    ``search`` overrides the :func:`multistart_minimize` effort (``screen_iter``, ``maxiter``,
    ``keep``, ``polish``).

    The 6 variables are the absolute rotation vector and the origin offset from the centroid
    ``mu`` in units of ``scale``; the origin stays within ``MAX_REACH`` data extents of ``mu``.
    ``S`` are the centred points, ``starts`` the initial variables (screened multistart).
    """

    def objective(x):
        reach = float(np.linalg.norm(x[3:]))
        if reach > MAX_REACH:  # keep the origin near the data (see MAX_REACH)
            return 1e12 * (1.0 + reach)
        return tight((S - x[3:] * scale) @ _rodrigues(x[:3]))[-1]

    x = multistart_minimize(objective, starts, 0.1, **{"keep": 3, **dict(search or {})})
    return Frame(mu + x[3:] * scale, canonical_rotvec(matrix_from_rotvec(x[:3])))


# --------------------------------------------------------------------------------------------
# angles
# --------------------------------------------------------------------------------------------


def within(Y: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64]):
    """``lo <= Y <= hi`` on every column, ``(n, k) -> (n,)``.

    Column by column: numpy's ``all(axis=1)`` over a few columns is ~5x slower.
    """
    ok = Y[:, 0] >= lo[0]
    ok &= Y[:, 0] <= hi[0]
    for j in range(1, Y.shape[1]):  # loop over the k coordinates, not the points
        ok &= Y[:, j] >= lo[j]
        ok &= Y[:, j] <= hi[j]
    return ok


def in_arc(phi: NDArray[np.float64], a0: float, width: float) -> NDArray[np.bool_]:
    """``phi`` lies on the arc ``[a0, a0 + width]`` (mod 2 pi); ``width >= 2 pi`` is everything."""
    if width >= TWO_PI:
        return np.ones(phi.shape, dtype=bool)
    return np.mod(phi - a0, TWO_PI) <= width


def widen_arc(a0: float, a1: float, da: float | None) -> tuple[float, float]:
    """The arc ``[a0, a1]`` widened by ``da`` per end; the full circle ``[-pi, pi]`` when ``da``
    is None or the widened arc reaches 2 pi."""
    if da is not None:
        a0, a1 = a0 - da, a1 + da
        if a1 - a0 < TWO_PI:
            return a0, a1
    return -math.pi, math.pi


def widen_fitted_arc(a0: float, width: float) -> tuple[float, float]:
    """A fitted arc ``(a0, width)`` widened by :data:`ANGLE_TOL` per end (full stays full)."""
    if width < TWO_PI:
        a0, width = a0 - ANGLE_TOL, width + 2 * ANGLE_TOL
        if width >= TWO_PI:
            a0, width = -math.pi, TWO_PI
    return a0, width


def covering_arc(phi: NDArray[np.float64]) -> tuple[float, float]:
    """Smallest arc ``(a0, width)`` holding all angles ``phi`` (opposite the largest gap)."""
    if phi.size == 0:
        return 0.0, 0.0
    s = np.sort(np.mod(phi, TWO_PI))
    gaps = np.diff(np.concatenate([s, [s[0] + TWO_PI]]))
    j = int(np.argmax(gaps))
    a0 = s[(j + 1) % s.size]
    width = TWO_PI - gaps[j]
    return float(a0), float(max(width, 0.0))


# --------------------------------------------------------------------------------------------
# 2-D distances (used by cylinder, sphere and cone through their rotational symmetry)
# --------------------------------------------------------------------------------------------


def ray_segment_nearest(
    u: NDArray[np.float64], v: NDArray[np.float64], a: float, r0: float, r1: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Nearest point to ``(u, v)`` on the segment ``{s (cos a, sin a): r0 <= s <= r1}``."""
    ca, sa = math.cos(a), math.sin(a)
    s = np.clip(u * ca + v * sa, r0, r1)
    return s * ca, s * sa


def annular_sector_nearest(
    u: NDArray[np.float64],
    v: NDArray[np.float64],
    r0: float,
    r1: float,
    a0: float,
    width: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact nearest point of the planar annular sector ``r0 <= |p| <= r1``, angle in the arc.

    If the point's angle lies on the arc the nearest point is on the same ray (radius clipped);
    otherwise it lies on one of the two bounding radial segments, because the arcs' nearest
    points are then their end points.
    """
    rho = np.hypot(u, v)
    phi = np.arctan2(v, u)
    ok = in_arc(phi, a0, width)
    rc = np.clip(rho, r0, r1)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(rho > 0, rc / np.where(rho > 0, rho, 1.0), 0.0)
    nu, nv = u * scale, v * scale
    # rho == 0 on the arc: any direction on the arc is nearest; take a0.
    zero = rho == 0
    if np.any(zero):
        nu = np.where(zero, r0 * math.cos(a0), nu)
        nv = np.where(zero, r0 * math.sin(a0), nv)
    if width >= TWO_PI or np.all(ok):
        return nu, nv
    pu, pv = ray_segment_nearest(u, v, a0, r0, r1)
    qu, qv = ray_segment_nearest(u, v, a0 + width, r0, r1)
    take_p = (pu - u) ** 2 + (pv - v) ** 2 <= (qu - u) ** 2 + (qv - v) ** 2
    su = np.where(take_p, pu, qu)
    sv = np.where(take_p, pv, qv)
    return np.where(ok, nu, su), np.where(ok, nv, sv)


def nearest_azimuth(phi: NDArray[np.float64], a0: float, width: float) -> NDArray[np.float64]:
    """Azimuth of the region's nearest meridian half-plane: ``phi`` itself if on the arc, else
    the circularly nearer arc end (distance decreases monotonically towards it)."""
    if width >= TWO_PI:
        return phi
    off = np.mod(phi - a0, TWO_PI)
    on = off <= width
    to_start = TWO_PI - off
    to_end = off - width
    end = np.where(to_start <= to_end, a0, a0 + width)
    return np.where(on, phi, end)


def revolved_nearest(
    Y: NDArray[np.float64],
    a0: float,
    width: float,
    nearest_2d: Callable[
        [NDArray[np.float64], NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]
    ],
) -> NDArray[np.float64]:
    """Nearest point ``(n, 3)`` of a planar region revolved about local z over an azimuth arc.

    ``nearest_2d(s, z) -> (ns, nz)`` is the nearest point of the planar region in a meridian
    half-plane (``s`` from the axis, ``z`` along it). The nearest point lies in the point's own
    meridian when its azimuth is on the arc, otherwise in that of the circularly nearer arc end
    (sphere and cone sectors), where ``s`` is the signed distance from the axis.
    """
    rho = np.hypot(Y[:, 0], Y[:, 1])
    phi = np.arctan2(Y[:, 1], Y[:, 0])
    astar = nearest_azimuth(phi, a0, width)
    ns, nz = nearest_2d(rho * np.cos(phi - astar), Y[:, 2])
    return np.column_stack([ns * np.cos(astar), ns * np.sin(astar), nz])


def polygon_nearest(
    u: NDArray[np.float64], v: NDArray[np.float64], V: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Nearest point of a convex polygon with counter-clockwise vertices ``V`` ``(m, 2)``.

    Returns the nearest point and whether ``(u, v)`` is inside (then it is its own nearest).
    """
    m = V.shape[0]
    x, y = V[:, 0], V[:, 1]
    area2 = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    extent = float(np.abs(V).max()) if V.size else 0.0
    # a degenerate (segment or point) polygon has no interior: only edge distances count
    inside = np.full(u.shape, area2 > 1e-14 * max(extent * extent, 1e-300))
    best = np.full(u.shape, np.inf)
    bu = np.array(u, dtype=np.float64, copy=True)
    bv = np.array(v, dtype=np.float64, copy=True)
    nu, nv = bu.copy(), bv.copy()
    for i in range(m):  # loop over the (four) edges, vectorised over points
        (x0, y0), (x1, y1) = V[i], V[(i + 1) % m]
        ex, ey = x1 - x0, y1 - y0
        L2 = ex * ex + ey * ey
        cross = ex * (v - y0) - ey * (u - x0)
        inside &= cross >= -1e-15 * max(L2, 1e-300)
        t = np.clip(((u - x0) * ex + (v - y0) * ey) / L2, 0.0, 1.0) if L2 > 0 else 0.0
        cu, cv = x0 + t * ex, y0 + t * ey
        d2 = (cu - u) ** 2 + (cv - v) ** 2
        closer = d2 < best
        best = np.where(closer, d2, best)
        nu = np.where(closer, cu, nu)
        nv = np.where(closer, cv, nv)
    nu = np.where(inside, bu, nu)
    nv = np.where(inside, bv, nv)
    return nu, nv, inside


# --------------------------------------------------------------------------------------------
# Monte Carlo
# --------------------------------------------------------------------------------------------

#: Seed of every Monte Carlo estimate in pbd.regions (volumes and areas without closed form),
#: so the same region always reports the same number.
MC_SEED = 20130101
MC_SAMPLES = 200_000


def rng_from(rng: np.random.Generator | int | None) -> np.random.Generator:
    """A Generator from a Generator, a seed or None (fresh entropy)."""
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(rng)


def check_n(n: int) -> int:
    """Sample count as a non-negative int."""
    n = int(n)
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    return n


# --------------------------------------------------------------------------------------------
# region bases: a rotated local frame, and sectors (ranges in that frame, one of them azimuth)
# --------------------------------------------------------------------------------------------


class Bounded:
    """Mixin for regions given by per-axis offsets ``lower <= upper`` (box, hypercube)."""

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]

    def widths(self) -> NDArray[np.float64]:
        """Edge lengths ``upper - lower`` along the (local) axes ``(k,)``."""
        return self.upper - self.lower

    def volume(self) -> float:
        return float(np.prod(self.widths()))


class FrameRegion(Region):
    """A region in R^3 defined in a local frame ``y = R^T (x - center)`` (box and sectors).

    Subclasses call :meth:`_set_frame` first in ``__init__``.
    """

    frame: Frame

    def _set_frame(self, center: ArrayLike, rotation: ArrayLike) -> None:
        self.frame = Frame(center, rotation)
        # X R - c R equals R^T (x - c): the hot paths use one matmul and one subtraction
        self._cR = self.frame.center @ self.frame.R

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


class SectorRegion(FrameRegion):
    """A sphere, cone or cylinder sector: three ranges in the local frame, one the azimuth.

    ``ranges`` names the three range attributes in constructor (and dict) order; subclasses
    implement ``_inside(Y)`` and ``_nearest_local(Y)`` on local points ``(n, 3)`` and
    ``_parse_ranges(d, path)``, which checks the three ranges of a dict form.
    """

    ranges: ClassVar[tuple[str, str, str]]
    angle: tuple[float, float]

    def _set_angle(self, angle: ArrayLike) -> None:
        self.angle = pair(angle)
        w = self.angle[1] - self.angle[0]
        if not 0 <= w <= TWO_PI * (1 + 1e-12):
            raise ValueError(f"{self.kind} angle needs 0 <= a1 - a0 <= 2 pi, got {self.angle}")
        self._width = min(w, TWO_PI)
        self._full = self._width >= TWO_PI

    @abstractmethod
    def _inside(self, Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Inclusion of local points ``Y`` ``(n, 3)``."""

    @abstractmethod
    def _nearest_local(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        """Nearest region point ``(n, 3)`` of local points ``Y``, in local coordinates."""

    def contains(self, X: ArrayLike, **kw: Any) -> NDArray[np.bool_]:
        return self._inside(self._local(X))

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        Y = self._local(X)
        D = self._nearest_local(Y) - Y
        # exact zeros inside (the meridian round trip leaves ~1e-17)
        return np.where(self._inside(Y), 0.0, np.sqrt(np.einsum("ij,ij->i", D, D)))

    def project(self, X: ArrayLike) -> NDArray[np.float64]:
        """Nearest point of the region ``(n, 3)`` (exact)."""
        return self.frame.world(self._nearest_local(self._local(X)))

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "type": self.kind,
            "center": floats(self.center),
            "rotation": floats(self.rotation),
        }
        d.update((name, list(getattr(self, name))) for name in self.ranges)
        return d

    @classmethod
    @abstractmethod
    def _parse_ranges(cls, d: Mapping[str, Any], path: str) -> tuple[tuple[float, float], ...]:
        """The three checked ranges of dict form ``d`` (errors name ``path``), in order."""

    @classmethod
    def _from_dict(cls, d: dict[str, Any], path: str) -> SectorRegion:
        check_keys(d, ("center", "rotation", *cls.ranges), path)
        c = as_vector(d["center"], f"{path}.center", 3)
        r = as_vector(d["rotation"], f"{path}.rotation", 3)
        return cls(c, r, *cls._parse_ranges(d, path))

    def __repr__(self) -> str:
        inner = ", ".join(f"{name}={getattr(self, name)}" for name in self.ranges)
        return f"{type(self).__name__}({inner})"
