"""Oriented box in R^3 (the thesis's "cube", §3.1.3, Eq. 3.27)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd.regions._common import (
    Bounded,
    Frame,
    FrameRegion,
    as_vector,
    canonical_rotvec,
    check_bounds,
    check_eps,
    check_keys,
    check_n,
    fit_tol,
    floats,
    hull_vertices,
    multistart_minimize,
    pca_frames,
    rotate_small,
    within,
)
from pbd.spatial import check_points


def _box_area(ext: NDArray[np.float64]) -> NDArray[np.float64]:
    a, b, c = ext[..., 0], ext[..., 1], ext[..., 2]
    return 2.0 * (a * b + b * c + a * c)


class Box(Bounded, FrameRegion):
    """Oriented box: ``y = R^T (x - center)``, inside iff ``lower <= y <= upper`` (Eq. 3.27).

    Parameters
    ----------
    center : array_like, shape (3,)
        Origin of the local frame (m).
    rotation : array_like, shape (3,)
        Rotation vector of the local frame in the world (the columns of ``R`` are the box axes).
    lower, upper : array_like, shape (3,)
        Extent along each local axis, ``lower <= upper``.

    Notes
    -----
    ``distance`` and ``project`` are exact (clip in the local frame; the rotation preserves
    lengths). ``fit`` minimises the surface area over the orientation (see :meth:`fit`).
    """

    kind: ClassVar[str] = "box"

    def __init__(self, center: ArrayLike, rotation: ArrayLike, lower: ArrayLike, upper: ArrayLike):
        self._set_frame(center, rotation)
        self.lower = np.array(lower, dtype=np.float64).reshape(3)
        self.upper = np.array(upper, dtype=np.float64).reshape(3)
        if np.any(self.lower > self.upper):
            raise ValueError("box lower must be <= upper elementwise")
        # Precomputed for the hot paths: y - lo >= 0 and hi - y >= 0 with y = X R - c R.
        self._lo = self.lower + self._cR
        self._hi = self.upper + self._cR

    def _rot(self, X: ArrayLike) -> NDArray[np.float64]:
        # X R equals R^T (x - c) + c R: one matmul, the centre folded into the bounds.
        return check_points(X, 3) @ self.frame.R

    def contains(self, X: ArrayLike, **kw: Any) -> NDArray[np.bool_]:
        Y = self._rot(X)
        return within(Y, self._lo, self._hi)

    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        Y = self._rot(X)
        d = np.maximum(self._lo - Y, 0.0)
        d += np.maximum(Y - self._hi, 0.0)
        return np.sqrt(np.einsum("ij,ij->i", d, d))

    def project(self, X: ArrayLike) -> NDArray[np.float64]:
        """Nearest point of the box ``(n, 3)`` (exact)."""
        Y = np.clip(self._rot(X), self._lo, self._hi)
        return Y @ self.frame.R.T

    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        n = check_n(n)
        return self.frame.world(rng.uniform(self.lower, self.upper, size=(n, 3)))

    @classmethod
    def fit(
        cls, points: ArrayLike, *, n_random_starts: int = 4, random_state: int = 0, **opts: Any
    ) -> Box:
        """Minimal-surface-area oriented box holding ``points`` ``(n, 3)`` (§3.1.3, §4.2.4).

        The orientation (3 parameters, a rotation vector relative to each start frame) is
        optimised with Nelder–Mead then Powell (the thesis uses Rosenbrock) on the hull
        vertices. Starts: the world axes, the PCA frame, the volume-optimal box of
        ``trimesh.bounds.oriented_bounds`` (a search over hull facet orientations) and a few
        random rotations. The box is then tight around the points in the optimal frame,
        widened by a relative 1e-9 so rounding cannot push a training point outside.
        """
        P = check_points(points, 3)
        if P.shape[0] == 0:
            raise ValueError("fit needs at least one point")
        H = hull_vertices(P)
        mu = H.mean(axis=0)
        Hc = H - mu
        rng = np.random.default_rng(random_state)
        frames = [np.eye(3), pca_frames(Hc)[0]]
        try:
            with np.errstate(invalid="ignore", divide="ignore"):  # flat clouds: trimesh warns
                T, _ = trimesh.bounds.oriented_bounds(Hc)
            frames.append(np.asarray(T[:3, :3]).T)
        except Exception:  # noqa: BLE001 - trimesh fails on degenerate clouds; other starts remain
            pass
        frames += list(Rotation.random(n_random_starts, random_state=rng).as_matrix())

        def area(R: NDArray[np.float64]) -> float:
            Y = Hc @ R
            return float(_box_area(Y.max(axis=0) - Y.min(axis=0)))

        best_R, best_a = None, np.inf
        for R0 in frames:
            r = multistart_minimize(lambda r, R0=R0: area(rotate_small(R0, r)), [np.zeros(3)], 0.3)
            R = rotate_small(R0, r)
            a = area(R)
            if a < best_a:
                best_R, best_a = R, a
        rotvec = canonical_rotvec(best_R)
        frame = Frame(mu, rotvec)
        Y = frame.local(P)
        lo, hi = Y.min(axis=0), Y.max(axis=0)
        c_local = 0.5 * (lo + hi)
        center = frame.world(c_local[None])[0]
        frame = Frame(center, rotvec)
        Y = frame.local(P)
        tol = fit_tol(P)
        return cls(center, rotvec, Y.min(axis=0) - tol, Y.max(axis=0) + tol)

    def enlarge(self, eps: float) -> Box:
        """Every face moved out by ``eps``: the smallest box holding all eps-balls."""
        eps = check_eps(eps)
        return Box(self.center, self.rotation, self.lower - eps, self.upper + eps)

    def surface_area(self) -> float:
        return float(_box_area(self.widths()))

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": self.kind,
            "center": floats(self.center),
            "rotation": floats(self.rotation),
            "lower": floats(self.lower),
            "upper": floats(self.upper),
        }

    @classmethod
    def _from_dict(cls, d: dict[str, Any], path: str) -> Box:
        check_keys(d, ("center", "rotation", "lower", "upper"), path)
        c = as_vector(d["center"], f"{path}.center", 3)
        r = as_vector(d["rotation"], f"{path}.rotation", 3)
        lo = as_vector(d["lower"], f"{path}.lower", 3)
        hi = as_vector(d["upper"], f"{path}.upper", 3)
        check_bounds(lo, hi, path)
        return cls(c, r, lo, hi)

    def __repr__(self) -> str:
        return f"Box(widths={np.round(self.widths(), 6).tolist()})"
