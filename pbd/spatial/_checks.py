"""Input checks: convert to float64 arrays or raise ``ValueError`` naming the shape."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _as_float(x: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(x).__name__}") from exc
    return a


def check_points(X: ArrayLike, k: int | None = None, name: str = "points") -> NDArray[np.float64]:
    """Return ``X`` as a float64 ``(n, k)`` array; a single point ``(k,)`` becomes ``(1, k)``.

    Parameters
    ----------
    X : array_like, shape (n, k) or (k,)
    k : int, optional
        Required dimension of each point.
    """
    a = _as_float(X, name)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or (k is not None and a.shape[1] != k):
        want = f"(n, {k})" if k is not None else "(n, k)"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    return a


def _check_trailing(x: ArrayLike, trailing: tuple[int, ...], name: str) -> NDArray[np.float64]:
    a = _as_float(x, name)
    if a.shape[a.ndim - len(trailing) :] != trailing or a.ndim < len(trailing):
        want = "(..., " + ", ".join(map(str, trailing)) + ")"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    return a


def check_rotvec(r: ArrayLike, name: str = "rotation vector") -> NDArray[np.float64]:
    """Rotation vector(s), shape ``(..., 3)``."""
    return _check_trailing(r, (3,), name)


def check_quat(q: ArrayLike, name: str = "quaternion") -> NDArray[np.float64]:
    """Quaternion(s) ``(x, y, z, w)``, shape ``(..., 4)``, normalised; zero norm raises."""
    a = _check_trailing(q, (4,), name)
    norm = np.linalg.norm(a, axis=-1, keepdims=True)
    if np.any(norm < 1e-12) or not np.all(np.isfinite(norm)):
        raise ValueError(f"{name} must be finite with non-zero norm")
    return a / norm


def check_matrix(R: ArrayLike, name: str = "rotation matrix", tol: float = 1e-6):
    """Rotation matrix/matrices, shape ``(..., 3, 3)``, orthonormal with det +1 within ``tol``."""
    a = _check_trailing(R, (3, 3), name)
    eye = np.einsum("...ij,...kj->...ik", a, a)
    if not np.allclose(eye, np.eye(3), atol=tol) or np.any(np.linalg.det(a) < 0):
        raise ValueError(f"{name} is not a proper rotation (orthonormal, det +1)")
    return a


def check_transform(T: ArrayLike, name: str = "transform", tol: float = 1e-6):
    """Homogeneous transform(s), shape ``(..., 4, 4)``, rotation part proper, last row [0 0 0 1]."""
    a = _check_trailing(T, (4, 4), name)
    if not np.allclose(a[..., 3, :], [0.0, 0.0, 0.0, 1.0], atol=tol):
        raise ValueError(f"{name} must have last row [0, 0, 0, 1]")
    check_matrix(a[..., :3, :3], name=f"rotation of {name}", tol=tol)
    return a


def check_pose(x: ArrayLike, name: str = "pose") -> NDArray[np.float64]:
    """Pose vector(s) ``[x, y, z, rx, ry, rz]``, shape ``(..., 6)``."""
    return _check_trailing(x, (6,), name)
