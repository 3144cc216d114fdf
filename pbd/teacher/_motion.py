"""Minimum-jerk submovements composed into wrist, object, finger, force and joint trajectories.

Every motion of the teacher is a sequence of *submovements* (Flash & Hogan 1985): a rigid
world-frame increment ``D`` played out with the minimum-jerk time profile

    s(τ) = 10 τ³ − 15 τ⁴ + 6 τ⁵,   τ = (t − t0) / T ∈ [0, 1].

An increment is a rotation ``ω`` (rotation vector, world axes) about a reference point ``p_ref``
plus a translation ``Δ`` of that point, so at progress ``s`` the reference point has moved by
``s Δ`` on a straight line while the orientation turns by ``s ω`` (a slerp with minimum-jerk
timing)::

    D(s) = [R(s ω) | p_ref + s Δ − R(s ω) p_ref]

A body's pose is ``T(t) = D_K(s_K(t)) ⋯ D_1(s_1(t)) T_0``. The reference point is the point that
should travel straight: the wrist for a reach, the grasped object's frame for a transport, the
pivot of a pour (``Δ = 0``, an arc about the opening). Keyframes are exact because each
increment was computed from the pose the previous ones end at; when the teacher does not pause,
the next submovement starts before the previous one ends and their superposition keeps the
hand moving (no spurious stop). A grasped object receives exactly the increments of the hand
that holds it, so ``T_wrist⁻¹ T_object`` stays constant while it is held.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation


def min_jerk(tau: ArrayLike) -> NDArray[np.float64]:
    """Minimum-jerk progress ``s(τ)`` for ``τ`` clipped to [0, 1], same shape as ``tau``."""
    t = np.clip(np.asarray(tau, dtype=np.float64), 0.0, 1.0)
    return t**3 * (10.0 + t * (-15.0 + 6.0 * t))


@dataclass(frozen=True, eq=False)
class Increment:
    """A rigid world-frame submovement.

    Attributes
    ----------
    t0, duration : float
        Start time and length, s.
    omega : ndarray, shape (3,)
        Total rotation (rotation vector, world axes), rad.
    p_ref : ndarray, shape (3,)
        Reference point at the start, world, m.
    delta : ndarray, shape (3,)
        Total translation of the reference point, m.
    """

    t0: float
    duration: float
    omega: NDArray[np.float64]
    p_ref: NDArray[np.float64]
    delta: NDArray[np.float64]

    @property
    def t1(self) -> float:
        """End time, s."""
        return self.t0 + self.duration

    def at(self, s: ArrayLike) -> NDArray[np.float64]:
        """``D(s)`` for progress values ``s`` (n,), shape (n, 4, 4)."""
        s = np.atleast_1d(np.asarray(s, dtype=np.float64))
        R = Rotation.from_rotvec(s[:, None] * self.omega[None]).as_matrix()
        D = np.broadcast_to(np.eye(4), (s.shape[0], 4, 4)).copy()
        D[:, :3, :3] = R
        D[:, :3, 3] = self.p_ref + s[:, None] * self.delta - R @ self.p_ref
        return D

    def total(self) -> NDArray[np.float64]:
        """``D(1)``, shape (4, 4)."""
        return self.at([1.0])[0]

    def split(self) -> tuple[Increment, Increment]:
        """Two halves with the second starting at the end of the first (durations halved)."""
        h = 0.5 * self.duration
        a = Increment(self.t0, h, 0.5 * self.omega, self.p_ref, 0.5 * self.delta)
        b = Increment(
            self.t0 + h, h, 0.5 * self.omega, self.p_ref + 0.5 * self.delta, 0.5 * self.delta
        )
        return a, b

    def shifted(self, dt: float) -> Increment:
        """The same increment starting ``dt`` later."""
        return Increment(self.t0 + dt, self.duration, self.omega, self.p_ref, self.delta)


def increment_between(
    T_from: NDArray[np.float64], T_to: NDArray[np.float64], t0: float, duration: float
) -> Increment:
    """The increment that takes a frame from ``T_from`` to ``T_to`` (both (4, 4)), straight."""
    R = T_to[:3, :3] @ T_from[:3, :3].T
    omega = Rotation.from_matrix(R).as_rotvec()
    return Increment(t0, duration, omega, T_from[:3, 3].copy(), T_to[:3, 3] - T_from[:3, 3])


def rotation_about(
    p_pivot: NDArray[np.float64], omega: NDArray[np.float64], t0: float, duration: float
) -> Increment:
    """A pure rotation ``omega`` (3,) about the pivot point (3,)."""
    return Increment(
        t0, duration, np.asarray(omega, float), np.asarray(p_pivot, float), np.zeros(3)
    )


def compose_poses(
    T0: NDArray[np.float64], increments: list[Increment], times: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Poses ``(n, 4, 4)`` of a body starting at ``T0`` (4, 4) under ``increments`` in order."""
    T = np.broadcast_to(T0, (times.shape[0], 4, 4)).copy()
    for inc in increments:
        s = min_jerk((times - inc.t0) / inc.duration)
        T = inc.at(s) @ T
    return T


@dataclass(frozen=True, eq=False)
class Ramp:
    """A minimum-jerk change of a vector signal (finger angles, forces, a joint value).

    Attributes
    ----------
    t0, duration : float
        s.
    delta : ndarray, shape (k,)
        Total change.
    """

    t0: float
    duration: float
    delta: NDArray[np.float64]

    @property
    def t1(self) -> float:
        """End time, s."""
        return self.t0 + self.duration


def compose_signal(
    x0: ArrayLike, ramps: list[Ramp], times: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Signal ``(n, k)`` starting at ``x0`` (k,) plus every ramp's minimum-jerk change."""
    x0 = np.asarray(x0, dtype=np.float64)
    out = np.broadcast_to(x0, (times.shape[0], x0.shape[0])).copy()
    for r in ramps:
        out += min_jerk((times - r.t0) / r.duration)[:, None] * r.delta[None]
    return out
