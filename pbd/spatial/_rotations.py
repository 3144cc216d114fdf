"""Rotation conversions, vectorised over leading dimensions, backed by ``scipy.spatial.transform``.

The rotation vector is the thesis's SORA representation (Eq. 3.6): ``axis * angle`` with the angle
in ``[0, pi]``; it is continuous and every 3-vector maps back to a rotation, which is why regions
over orientations can be fitted and sampled like regions over positions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation, Slerp

from pbd.spatial._checks import check_matrix, check_quat, check_rotvec


def _flat(a: NDArray[np.float64], trailing: int) -> tuple[NDArray[np.float64], tuple[int, ...]]:
    lead = a.shape[: a.ndim - trailing]
    return a.reshape((-1, *a.shape[a.ndim - trailing :])), lead


def matrix_from_rotvec(r: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices from rotation vectors.

    Parameters
    ----------
    r : array_like, shape (..., 3)
        Rotation vectors, radians.

    Returns
    -------
    R : ndarray, shape (..., 3, 3)
    """
    a, lead = _flat(check_rotvec(r), 1)
    return Rotation.from_rotvec(a).as_matrix().reshape((*lead, 3, 3))


def rotvec_from_matrix(R: ArrayLike) -> NDArray[np.float64]:
    """Rotation vectors ``(..., 3)`` (angle in [0, pi]) from rotation matrices ``(..., 3, 3)``."""
    a, lead = _flat(check_matrix(R, tol=1e-5), 2)
    return Rotation.from_matrix(a).as_rotvec().reshape((*lead, 3))


def quat_from_rotvec(r: ArrayLike) -> NDArray[np.float64]:
    """Quaternions ``(..., 4)`` as ``(x, y, z, w)`` with ``w >= 0`` from rotation vectors."""
    a, lead = _flat(check_rotvec(r), 1)
    return Rotation.from_rotvec(a).as_quat(canonical=True).reshape((*lead, 4))


def rotvec_from_quat(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation vectors ``(..., 3)`` from quaternions ``(..., 4)`` in ``(x, y, z, w)`` order."""
    a, lead = _flat(check_quat(q), 1)
    return Rotation.from_quat(a).as_rotvec().reshape((*lead, 3))


def matrix_from_quat(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices ``(..., 3, 3)`` from quaternions ``(x, y, z, w)``."""
    a, lead = _flat(check_quat(q), 1)
    return Rotation.from_quat(a).as_matrix().reshape((*lead, 3, 3))


def quat_from_matrix(R: ArrayLike) -> NDArray[np.float64]:
    """Quaternions ``(x, y, z, w)`` with ``w >= 0`` from rotation matrices ``(..., 3, 3)``."""
    a, lead = _flat(check_matrix(R, tol=1e-5), 2)
    return Rotation.from_matrix(a).as_quat(canonical=True).reshape((*lead, 4))


def direction_from_matrix(R: ArrayLike, axis: ArrayLike = (0.0, 0.0, 1.0)) -> NDArray[np.float64]:
    """The image of a body-fixed ``axis`` (default z, as the direction constraint, Eq. 3.9).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
    axis : array_like, shape (3,)

    Returns
    -------
    d : ndarray, shape (..., 3)
    """
    a = np.asarray(R, dtype=np.float64)
    if a.shape[-2:] != (3, 3):
        raise ValueError(f"rotation matrix must have shape (..., 3, 3), got {a.shape}")
    return a @ np.asarray(axis, dtype=np.float64)


def angle_between(R1: ArrayLike, R2: ArrayLike) -> NDArray[np.float64]:
    """Geodesic angle (rad, in [0, pi]) between rotation matrices ``(..., 3, 3)``."""
    a = np.asarray(R1, dtype=np.float64)
    b = np.asarray(R2, dtype=np.float64)
    trace = np.einsum("...ji,...ji->...", a, b)  # trace(a^T b)
    return np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))


def matrix_closest_about_axis(
    R: ArrayLike, R_ref: ArrayLike, axis: ArrayLike
) -> NDArray[np.float64]:
    """``R`` turned about its own ``axis`` to be nearest ``R_ref``: ``R @ A(theta)``.

    For a body of revolution about ``axis`` (body frame) the two orientations are the same
    body; the one returned differs from ``R_ref`` by the part of the rotation that can be seen
    (the axis' tilt). ``theta`` maximises ``trace(R_ref^T R A(theta))`` (closed form).

    Parameters
    ----------
    R, R_ref : array_like, shape (..., 3, 3)
    axis : array_like, shape (3,)
        Symmetry axis in the body frame (normalised here).

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    R = np.asarray(R, dtype=np.float64)
    R_ref = np.asarray(R_ref, dtype=np.float64)
    a = np.asarray(axis, dtype=np.float64)
    if a.shape != (3,) or not np.linalg.norm(a) > 0:
        raise ValueError(f"axis must be a non-zero 3-vector, got shape {a.shape}")
    a = a / np.linalg.norm(a)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    M = np.swapaxes(R_ref, -1, -2) @ R
    # trace(M A) = cos(t) (tr M - a^T M a) + sin(t) tr(M K) + a^T M a
    aMa = np.einsum("i,...ij,j->...", a, M, a)
    c = np.trace(M, axis1=-2, axis2=-1) - aMa
    s = np.einsum("...ij,ji->...", M, K)
    t = np.arctan2(s, c)
    A = (
        np.cos(t)[..., None, None] * np.eye(3)
        + np.sin(t)[..., None, None] * K
        + (1.0 - np.cos(t))[..., None, None] * np.outer(a, a)
    )
    return R @ A


def slerp(times: ArrayLike, quats: ArrayLike, query: ArrayLike) -> NDArray[np.float64]:
    """Spherical linear interpolation of a quaternion stream.

    Parameters
    ----------
    times : array_like, shape (n,)
        Strictly increasing sample times, s.
    quats : array_like, shape (n, 4)
        Quaternions ``(x, y, z, w)`` at ``times``.
    query : array_like, shape (m,)
        Times to interpolate at; clipped to ``[times[0], times[-1]]``.

    Returns
    -------
    q : ndarray, shape (m, 4)
    """
    t = np.asarray(times, dtype=np.float64)
    q = check_quat(quats)
    if t.ndim != 1 or q.shape != (t.shape[0], 4):
        raise ValueError(f"times (n,) and quats (n, 4) must agree, got {t.shape} and {q.shape}")
    tq = np.clip(np.asarray(query, dtype=np.float64), t[0], t[-1])
    if t.shape[0] == 1:
        return np.repeat(q, tq.shape[0], axis=0)
    return Slerp(t, Rotation.from_quat(q))(tq).as_quat(canonical=True)
