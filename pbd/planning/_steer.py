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

:func:`task_space_track` is the same track ending at the goal's tip poses rather than at the
goal configuration; without the null-space pull it keeps the start's arm branch (goals
re-solved on it, :meth:`~pbd.planning.GoalSampler.aligned`). :func:`null_space_walk` moves a
redundant arm along its self-motion with the tips in place (an elbow out of a collision).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd.planning._state import FrameResolver

SteerFn = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]


def _rotvec(R: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vectors ``(k, 3)`` of rotation matrices ``(k, 3, 3)``."""
    return Rotation.from_matrix(R).as_rotvec()


def task_space_track(
    resolver: FrameResolver,
    tips: Sequence[str],
    joints: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    linear_step: float = 0.02,
    angular_step: float = np.deg2rad(4.0),
    iterations: int = 3,
    final_iterations: int = 10,
    damping: float = 1e-4,
    null_gain: float = 0.5,
    max_step: float = 0.2,
) -> SteerFn:
    """``track(qa, qb) -> W (k, dof)``: configurations moving ``tips`` straight from their
    poses at qa to those at qb, the last one tracked onto qb's tip poses.

    Damped least squares follows the interpolated tip poses (positions linearly, orientations
    along the geodesic); its null space pulls the arm towards the straight joint-space
    interpolation from qa to qb (``null_gain`` 0: the least joint motion, which keeps qa's
    arm branch, e.g. its elbow side). The last waypoint gets ``final_iterations`` more
    iterations: it has the tips at qb's poses within the tracking error, in general at other
    joints than qb (another branch of the same tip poses, when qb's is not qa's).

    Parameters
    ----------
    resolver : FrameResolver
        World poses and Jacobians of the tips.
    tips : sequence of str
        Frames to move along straight lines, e.g. the wrists or TCPs of the moving arms.
    joints : array_like of int
        The joints the tracking moves (the others keep ``qa``'s values).
    lower, upper : array_like, shape (dof,)
        Joint limits.
    linear_step, angular_step : float
        Largest tip motion between waypoints (m, rad); the number of waypoints follows from
        the longest tip motion.
    iterations, final_iterations : int
        Damped least squares iterations per waypoint, and more at the last one.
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
        ``track(qa (dof,), qb (dof,))`` -> waypoints ``(k, dof)`` after ``qa``. Waypoints are
        not checked against constraints or collisions. ``qb`` may also be the tips' target
        poses ``(len(tips), 4, 4)`` (world frame, m); there is no null-space pull then.
    """
    tips = tuple(tips)
    idx = np.asarray(joints, dtype=np.intp)
    lo = np.asarray(lower, dtype=np.float64)[idx]
    hi = np.asarray(upper, dtype=np.float64)[idx]
    T = len(tips)

    def track(qa: NDArray[np.float64], qb: NDArray[np.float64]) -> NDArray[np.float64]:
        qa = np.asarray(qa, dtype=np.float64)
        qb = np.asarray(qb, dtype=np.float64)
        if qb.ndim == 3:
            # Tip poses (T, 4, 4) to go to: no configuration to pull towards.
            if qb.shape != (T, 4, 4):
                raise ValueError(f"target poses must have shape ({T}, 4, 4), got {qb.shape}")
            P = np.stack([resolver.poses(tips, qa[None])[0], qb])
            qb = qa
        else:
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
        for j in range(1, k + 1):
            s = j / k
            p_t = p0 + s * (p1 - p0)
            R_t = Rotation.from_rotvec(s * r01).as_matrix() @ R0
            q_lin = qa[idx] + s * (qb[idx] - qa[idx])
            for _ in range(iterations + (final_iterations if j == k else 0)):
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
                if null_gain:
                    z = null_gain * (q_lin - q[idx])
                    dq += z - Jc.T @ np.linalg.solve(A, Jc @ z)
                big = float(np.abs(dq).max(initial=0.0))
                if big > max_step:
                    dq *= max_step / big
                q[idx] = np.clip(q[idx] + dq, lo, hi)
            out.append(q.copy())
        return np.stack(out)

    return track


def task_space_steer(
    resolver: FrameResolver,
    tips: Sequence[str],
    joints: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    detour: bool = False,
    **kwargs,
) -> SteerFn:
    """``steer(qa, qb) -> W (k, dof)``: :func:`task_space_track` waypoints ending with
    ``qb`` itself (in place of the last tracked one, which has the tips at ``qb``'s poses
    within the tracking error).

    With ``detour``, ``steer`` returns an iterator of waypoint arrays to try in order, each
    made only when asked for (a caller that stops at the first that works pays for no more):
    the straight line and, when a tip moves at least 3 cm vertically and 3 mm level, a dog-leg
    that moves the tips level first and vertically last when ``qb`` is lower (over the goal,
    then down: into a crate pocket whose rim the straight line clips) or vertically first
    when it is higher (out, then over), the orientation turning on the first leg.

    Parameters are those of :func:`task_space_track` (``final_iterations`` is unused: the
    last tracked waypoint is replaced). Waypoints are not checked against constraints or
    collisions: the caller's Extend projects and checks them.
    """
    kwargs["final_iterations"] = 0
    track = task_space_track(resolver, tips, joints, lower, upper, **kwargs)
    tips = tuple(tips)

    def straight(qa: NDArray[np.float64], qb: NDArray[np.float64]) -> NDArray[np.float64]:
        W = track(qa, qb)
        W[-1] = np.asarray(qb, dtype=np.float64)
        return W

    if not detour:
        return straight

    def steer(qa: NDArray[np.float64], qb: NDArray[np.float64]) -> Iterator[NDArray[np.float64]]:
        yield straight(qa, qb)
        P = resolver.poses(tips, np.stack([qa, qb]))  # (2, T, 4, 4)
        d = P[1, :, :3, 3] - P[0, :, :3, 3]
        if not np.any((np.abs(d[:, 2]) > 0.03) & (np.linalg.norm(d[:, :2], axis=1) > 0.003)):
            # No tip moves both 3 cm vertically and 3 mm level: the dog-leg is the line.
            return
        via = P[1].copy()
        down = P[1, :, 2, 3] < P[0, :, 2, 3]
        # Lower goal: level at the start's height first; higher: straight up first.
        via[:, 2, 3] = np.where(down, P[0, :, 2, 3], P[1, :, 2, 3])
        via[~down, :2, 3] = P[0, ~down, :2, 3]
        W1 = track(qa, via)
        yield np.vstack([W1, straight(W1[-1], qb)])

    return steer


def null_space_walk(
    resolver: FrameResolver,
    tips: Sequence[str],
    joints: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    q: ArrayLike,
    accept: Callable[[NDArray[np.float64]], bool],
    rng: np.random.Generator,
    *,
    step: float = 0.1,
    max_steps: int = 30,
    walks: int = 2,
    corrections: int = 2,
    damping: float = 1e-6,
) -> NDArray[np.float64] | None:
    """A configuration with ``q``'s tip poses that ``accept`` takes, found by self-motion.

    A redundant arm (7 joints for a 6-DOF tip pose) reaches a tip pose along a family of
    configurations (its elbow circle). Where the configuration one branch gives collides (the
    elbow in a crate wall or in the robot's torso), walking along the null space of the tips'
    Jacobian swings the elbow while the tips stay (damped least squares corrections undo the
    first-order drift after each step).

    Parameters
    ----------
    resolver : FrameResolver
    tips : sequence of str
    joints : array_like of int
        The joints that move.
    lower, upper : array_like, shape (dof,)
    q : array_like, shape (dof,)
    accept : callable ``(dof,) -> bool``
        Tested after every step (e.g. collision-free and the constraints hold).
    rng : numpy.random.Generator
        Initial walk directions in the null space.
    step : float
        Joint-space length of a step, rad.
    max_steps, walks : int
        Steps per walk; walks (alternately opposite initial directions).
    corrections, damping : int, float
        Tip-pose corrections per step and their damping.

    Returns
    -------
    ndarray, shape (dof,), or None
    """
    tips = tuple(tips)
    idx = np.asarray(joints, dtype=np.intp)
    lo = np.asarray(lower, dtype=np.float64)[idx]
    hi = np.asarray(upper, dtype=np.float64)[idx]
    q = np.asarray(q, dtype=np.float64)
    T = len(tips)
    target = resolver.poses(tips, q[None])[0]

    def basis(x: NDArray[np.float64]) -> NDArray[np.float64]:
        # Orthonormal null space (n, n - rank) of the tips' Jacobian on ``idx``.
        Jc = resolver.jacobians(tips, x)[1].reshape(6 * T, -1)[:, idx]
        _, s, Vt = np.linalg.svd(Jc)
        rank = int(np.count_nonzero(s > 1e-6 * max(s[0], 1e-12)))
        return Vt[rank:].T

    z0 = None
    for w in range(walks):
        x = q.copy()
        N = basis(x)
        if N.shape[1] == 0:
            return None
        if w % 2 == 0 or z0 is None:
            z0 = N @ rng.normal(size=N.shape[1])
            d = z0
        else:
            d = -z0
        for _ in range(max_steps):
            d = N @ (N.T @ d)
            nd = float(np.linalg.norm(d))
            if nd < 1e-9:
                break
            d = d / nd
            before = x[idx].copy()
            x[idx] = np.clip(x[idx] + step * d, lo, hi)
            if np.linalg.norm(x[idx] - before) < 0.25 * step:
                break  # a joint limit blocks the self-motion this way
            for _ in range(corrections):
                P, J = resolver.jacobians(tips, x)
                e = np.concatenate(
                    [
                        target[:, :3, 3] - P[:, :3, 3],
                        _rotvec(target[:, :3, :3] @ np.swapaxes(P[:, :3, :3], -1, -2)),
                    ],
                    axis=1,
                ).reshape(-1)
                Jc = J.reshape(6 * T, -1)[:, idx]
                A = Jc @ Jc.T
                A[np.diag_indices_from(A)] += damping
                x[idx] = np.clip(x[idx] + Jc.T @ np.linalg.solve(A, e), lo, hi)
            if accept(x):
                return x
            N = basis(x)
    return None
