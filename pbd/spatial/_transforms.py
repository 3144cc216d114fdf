"""Homogeneous transforms ``T_a_b`` (pose of *b* in *a*), vectorised over leading dimensions."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd.spatial._checks import check_points, check_pose, check_quat, check_transform
from pbd.spatial._rotations import matrix_from_quat, matrix_from_rotvec, rotvec_from_matrix


def transform_from_rt(R: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
    """Transforms ``(..., 4, 4)`` from rotations ``(..., 3, 3)`` and translations ``(..., 3)``."""
    R = np.asarray(R, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    if R.shape[-2:] != (3, 3) or t.shape[-1:] != (3,):
        raise ValueError(f"need R (..., 3, 3) and t (..., 3), got {R.shape} and {t.shape}")
    lead = np.broadcast_shapes(R.shape[:-2], t.shape[:-1])
    T = np.zeros((*lead, 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def transform_from_pose(x: ArrayLike) -> NDArray[np.float64]:
    """Transforms ``(..., 4, 4)`` from pose vectors ``[x, y, z, rx, ry, rz]`` ``(..., 6)``."""
    x = check_pose(x)
    return transform_from_rt(matrix_from_rotvec(x[..., 3:]), x[..., :3])


def pose_from_transform(T: ArrayLike) -> NDArray[np.float64]:
    """Pose vectors ``[x, y, z, rx, ry, rz]`` ``(..., 6)`` from transforms ``(..., 4, 4)``."""
    T = check_transform(T, tol=1e-5)
    return np.concatenate([T[..., :3, 3], rotvec_from_matrix(T[..., :3, :3])], axis=-1)


def transform_from_pq(p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Transforms from positions ``(..., 3)`` and quaternions ``(..., 4)`` ``(x, y, z, w)``."""
    return transform_from_rt(matrix_from_quat(check_quat(q)), p)


def pq_from_transform(T: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions ``(..., 3)`` and quaternions ``(x, y, z, w)`` ``(..., 4)`` from transforms."""
    T = check_transform(T, tol=1e-5)
    lead = T.shape[:-2]
    q = Rotation.from_matrix(T[..., :3, :3].reshape(-1, 3, 3)).as_quat(canonical=True)
    return T[..., :3, 3].copy(), q.reshape((*lead, 4))


def invert_transform(T: ArrayLike) -> NDArray[np.float64]:
    """Inverse of rigid transforms ``(..., 4, 4)``: ``T_b_a`` from ``T_a_b``."""
    T = np.asarray(T, dtype=np.float64)
    if T.shape[-2:] != (4, 4):
        raise ValueError(f"transform must have shape (..., 4, 4), got {T.shape}")
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return transform_from_rt(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def concat(*Ts: ArrayLike) -> NDArray[np.float64]:
    """Compose transforms left to right: ``concat(T_a_b, T_b_c) = T_a_c`` (broadcasting)."""
    if not Ts:
        raise ValueError("concat needs at least one transform")
    out = np.asarray(Ts[0], dtype=np.float64)
    for T in Ts[1:]:
        out = out @ np.asarray(T, dtype=np.float64)
    return out


def relative_transform(T_w_a: ArrayLike, T_w_b: ArrayLike) -> NDArray[np.float64]:
    """``T_a_b = inv(T_w_a) @ T_w_b``: pose of *b* relative to *a*, ``(..., 4, 4)``."""
    return invert_transform(T_w_a) @ np.asarray(T_w_b, dtype=np.float64)


def transform_e23(T_w_e2: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """The composite reference frame e23: position of e2, orientation of e3 (thesis §3.1.2).

    Parameters
    ----------
    T_w_e2, T_w_e3 : array_like, shape (..., 4, 4)
        World poses of e2 and e3 (broadcast).

    Returns
    -------
    T_w_e23 : ndarray, shape (..., 4, 4)
    """
    a = np.asarray(T_w_e2, dtype=np.float64)
    b = np.asarray(T_w_e3, dtype=np.float64)
    return transform_from_rt(b[..., :3, :3], a[..., :3, 3])


def transform_points(T: ArrayLike, P: ArrayLike) -> NDArray[np.float64]:
    """Apply ``T_a_b`` ``(4, 4)`` or ``(n, 4, 4)`` to points in *b*, ``(n, 3)``: points in *a*."""
    T = np.asarray(T, dtype=np.float64)
    P = check_points(P, 3)
    if T.ndim == 2:
        return P @ T[:3, :3].T + T[:3, 3]
    return np.einsum("nij,nj->ni", T[..., :3, :3], P) + T[..., :3, 3]


def transform_directions(T: ArrayLike, D: ArrayLike) -> NDArray[np.float64]:
    """Rotate directions ``(n, 3)`` by the rotation part of ``T`` ``(4, 4)`` or ``(n, 4, 4)``."""
    T = np.asarray(T, dtype=np.float64)
    D = check_points(D, 3, name="directions")
    if T.ndim == 2:
        return D @ T[:3, :3].T
    return np.einsum("nij,nj->ni", T[..., :3, :3], D)


def random_transform(rng: np.random.Generator, n: int, scale: float = 1.0) -> NDArray[np.float64]:
    """``n`` random transforms ``(n, 4, 4)``: uniform rotations, translations in ``[-s, s]^3``."""
    R = Rotation.random(n, random_state=rng).as_matrix()
    return transform_from_rt(R, rng.uniform(-scale, scale, size=(n, 3)))
