"""Cartesian constraint functions and their inverses (thesis §3.1.2, Eq. 3.7–3.11, 3.18–3.20).

All functions broadcast over leading dimensions, so one call evaluates a single constraint over n
states ``(n, ...)`` or a group of m constraints of one type ``(m, n, ...)``.

The reference frame e23 has the position of e2 and the orientation of e3 (``transform_e23``).
Position constraints therefore depend on e2's position and e3's orientation; orientation,
direction, force and moment constraints depend on e3's orientation only.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd.spatial import matrix_from_rotvec, transform_e23


def _rot(T: ArrayLike) -> NDArray[np.float64]:
    return np.asarray(T, dtype=np.float64)[..., :3, :3]


def _rT_v(R: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    # R^T v over leading dimensions.
    return np.einsum("...ji,...j->...i", R, v)


def _r_v(R: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.einsum("...ij,...j->...i", R, v)


def f_position(T_w_e1: ArrayLike, T_w_e2: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """Eq. 3.7: position of e1 in e23, ``R_w_e3^T (t_w_e1 - t_w_e2)``, shape ``(..., 3)``, m."""
    T23 = transform_e23(T_w_e2, T_w_e3)
    t1 = np.asarray(T_w_e1, dtype=np.float64)[..., :3, 3]
    return _rT_v(T23[..., :3, :3], t1 - T23[..., :3, 3])


def f_orientation(T_w_e1: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """Eq. 3.8: rotation vector (SORA) of ``R_e23_e1 = R_w_e3^T R_w_e1``, ``(..., 3)``, rad."""
    R = np.swapaxes(_rot(T_w_e3), -1, -2) @ _rot(T_w_e1)
    lead = R.shape[:-2]
    # The product of two proper rotations is one: skip the per-call orthonormality check (a
    # batched determinant that would dominate the cost); world states validate poses once.
    r = Rotation.from_matrix(R.reshape(-1, 3, 3), assume_valid=True).as_rotvec()
    return r.reshape((*lead, 3))


def f_direction(T_w_e1: ArrayLike, T_w_e3: ArrayLike, axis: ArrayLike) -> NDArray[np.float64]:
    """Eq. 3.9: body axis of e1 (unit, ``(3,)`` or broadcastable) in e23, shape ``(..., 3)``."""
    d_w = _r_v(_rot(T_w_e1), np.asarray(axis, dtype=np.float64))
    return _rT_v(_rot(T_w_e3), d_w)


def f_vector(v_w: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """Eq. 3.10 (force, moment): world vector rotated into e23, ``R_w_e3^T v``, ``(..., 3)``."""
    return _rT_v(_rot(T_w_e3), np.asarray(v_w, dtype=np.float64))


def inverse_position(r: ArrayLike, T_w_e2: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """Eq. 3.11/3.19: world position of e1 with ``f_position = r``, shape ``(..., 3)``, m."""
    T23 = transform_e23(T_w_e2, T_w_e3)
    return T23[..., :3, 3] + _r_v(T23[..., :3, :3], np.asarray(r, dtype=np.float64))


def inverse_orientation(r: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """Eq. 3.20: world rotation ``R_w_e1 = R_w_e3 R(r)`` with ``f_orientation = r``.

    ``f_orientation`` returns the rotation vector with angle in ``[0, pi]``; for ``|r| > pi`` the
    identity holds up to that equivalent vector.
    """
    return _rot(T_w_e3) @ matrix_from_rotvec(r)


def _unit(r: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(r, dtype=np.float64)
    norm = np.linalg.norm(a, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("direction values must be non-zero vectors")
    return a / norm


def inverse_direction(r: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """World direction of e1's axis with ``f_direction = r / |r|``, shape ``(..., 3)``.

    Region samples need not be unit vectors; they are normalised, since direction values are.
    """
    return _r_v(_rot(T_w_e3), _unit(r))


def rotation_aligning(axis: ArrayLike, d: ArrayLike, twist: ArrayLike = 0.0) -> NDArray[np.float64]:
    """Rotations ``R`` with ``R @ axis = d``, turned by ``twist`` about ``d``, ``(..., 3, 3)``.

    Turns a sampled direction into a full rotation (Eq. 3.20): the shortest-arc rotation from the
    unit ``axis`` ``(3,)`` to the unit directions ``d`` ``(..., 3)``, then a rotation by ``twist``
    (rad, scalar or ``(...)``) about ``d`` — the free degree of freedom about a symmetry axis.
    """
    a = _unit(axis)
    d = _unit(d)
    cross = np.cross(np.broadcast_to(a, d.shape), d)
    s = np.linalg.norm(cross, axis=-1, keepdims=True)
    c = np.sum(a * d, axis=-1, keepdims=True)
    angle = np.arctan2(s, c)
    # Antiparallel: any axis perpendicular to `a` works; pick the one from the least-aligned basis.
    perp = np.cross(a, np.eye(3)[np.argmin(np.abs(a))])
    perp /= np.linalg.norm(perp)
    unit_axis = np.where(s > 1e-12, cross / np.maximum(s, 1e-300), perp)
    R_align = matrix_from_rotvec(unit_axis * angle)
    tw = np.asarray(twist, dtype=np.float64)[..., None]
    return matrix_from_rotvec(d * tw) @ R_align


def inverse_vector(r: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
    """Inverse of Eq. 3.10: world force/moment vector ``R_w_e3 r`` with ``f_vector = r``."""
    return _r_v(_rot(T_w_e3), np.asarray(r, dtype=np.float64))
