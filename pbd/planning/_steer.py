"""Task-space steering: waypoints that move robot frames along straight lines.

A learned arc's regions are convex hulls (and boxes, sectors) of the values the teacher's
transitions took: the hand or a held object relative to the scene's frames along roughly
straight carries (§4.2.4). A straight line between two configurations in *joint* space moves
the hand on a curve that leaves such a tube (learned pour-in, the carry n4 -> n5: goals 2-6 rad
away, the straight try failed and random search rarely connected in 10 s). A straight line in
*task* space keeps every position value relative to a fixed frame inside its hull (a convex
set contains the segment between two of its points), and orientations change along one
geodesic. :func:`task_space_steer` gives such waypoints for the planner's Extend to follow
(:class:`~pbd.planning.CBiRRT` ``connect_first``): differential IK (damped least squares)
tracks the interpolated tip poses, and its null space pulls the arm towards the straight
joint-space interpolation so that the track ends on the goal's IK branch.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd.planning._state import FrameResolver

SteerFn = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]


def _rotvec(R: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vectors ``(k, 3)`` of rotation matrices ``(k, 3, 3)``."""
    return Rotation.from_matrix(R).as_rotvec()


def task_space_steer(
    resolver: FrameResolver,
    tips: Sequence[str],
    joints: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    linear_step: float = 0.02,
    angular_step: float = np.deg2rad(4.0),
    iterations: int = 3,
    damping: float = 1e-4,
    null_gain: float = 0.5,
    max_step: float = 0.2,
) -> SteerFn:
    """``steer(qa, qb) -> W (k, dof)``: configurations moving ``tips`` straight from qa to qb.

    Parameters
    ----------
    resolver : FrameResolver
        World poses and Jacobians of the tips.
    tips : sequence of str
        Frames to move along straight lines (position linearly, orientation along the
        geodesic), e.g. the wrists or TCPs of the moving arms.
    joints : array_like of int
        The joints the steering moves (the others keep ``qa``'s values).
    lower, upper : array_like, shape (dof,)
        Joint limits.
    linear_step, angular_step : float
        Largest tip motion between waypoints (m, rad); the number of waypoints follows from
        the longest tip motion.
    iterations : int
        Damped least squares iterations per waypoint.
    damping : float
        Damping of ``J J^T`` (m², rad²).
    null_gain : float
        Fraction of the offset to the straight joint-space interpolation removed per
        iteration in the null space of the tips' Jacobian.
    max_step : float
        Largest joint change per iteration (rad or m).

    Returns
    -------
    callable
        ``steer(qa (dof,), qb (dof,))`` -> waypoints ``(k, dof)`` after ``qa``, ending with
        ``qb`` itself (the tracked configuration before it has the tips at ``qb``'s poses
        within the tracking error). Waypoints are not checked against constraints or
        collisions: the caller's Extend projects and checks them.
    """
    tips = tuple(tips)
    idx = np.asarray(joints, dtype=np.intp)
    lo = np.asarray(lower, dtype=np.float64)[idx]
    hi = np.asarray(upper, dtype=np.float64)[idx]
    T = len(tips)

    def steer(qa: NDArray[np.float64], qb: NDArray[np.float64]) -> NDArray[np.float64]:
        qa = np.asarray(qa, dtype=np.float64)
        qb = np.asarray(qb, dtype=np.float64)
        P = resolver.poses(tips, np.stack([qa, qb]))  # (2, T, 4, 4)
        p0, p1 = P[0, :, :3, 3], P[1, :, :3, 3]
        R0, R1 = P[0, :, :3, :3], P[1, :, :3, :3]
        r01 = _rotvec(R1 @ np.swapaxes(R0, -1, -2))  # world-frame rotation R1 R0^T
        k = int(
            np.ceil(
                max(
                    np.linalg.norm(p1 - p0, axis=1).max(initial=0.0) / linear_step,
                    np.linalg.norm(r01, axis=1).max(initial=0.0) / angular_step,
                    1.0,
                )
            )
        )
        q = qa.copy()
        out = []
        for j in range(1, k):
            s = j / k
            p_t = p0 + s * (p1 - p0)
            R_t = Rotation.from_rotvec(s * r01).as_matrix() @ R0
            q_lin = qa[idx] + s * (qb[idx] - qa[idx])
            for _ in range(iterations):
                Pc, J = resolver.jacobians(tips, q)
                e = np.concatenate(
                    [
                        p_t - Pc[:, :3, 3],
                        _rotvec(R_t @ np.swapaxes(Pc[:, :3, :3], -1, -2)),
                    ],
                    axis=1,
                ).reshape(-1)  # (T, 6): [dp, dr] per tip
                Jc = J.reshape(6 * T, -1)[:, idx]  # rows [v; omega] per tip, as e
                A = Jc @ Jc.T
                A[np.diag_indices_from(A)] += damping
                dq = Jc.T @ np.linalg.solve(A, e)
                z = null_gain * (q_lin - q[idx])
                dq += z - Jc.T @ np.linalg.solve(A, Jc @ z)
                big = float(np.abs(dq).max(initial=0.0))
                if big > max_step:
                    dq *= max_step / big
                q[idx] = np.clip(q[idx] + dq, lo, hi)
            out.append(q.copy())
        out.append(qb.copy())
        return np.stack(out)

    return steer
