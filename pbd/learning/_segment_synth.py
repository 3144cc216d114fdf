"""Small synthetic demonstrations with known pauses, for testing and benchmarking segmentation.

Not the teacher synthesizer (:mod:`pbd.teacher` plays whole tasks on the hand model); this
generator only produces the streams Eq. 4.1 looks at, with exact ground truth:

* a wrist moving by minimum-jerk segments between random waypoints (position and orientation
  interpolated with the same min-jerk profile), resting at the start and end and pausing
  ``pause`` seconds between segments;
* 20 finger joints and 5 fingertip forces that change only while the wrist moves;
* sensor-like white noise (tracker 0.18 mm / 0.5° RMS, glove 1°, forces 0.05 N, scaled by
  ``noise_scale``) at 100 Hz;
* optional teacher mistakes: ``"extra"`` splits one motion segment by an unplanned pause,
  ``"missing"`` moves through one subgoal without stopping (one min-jerk move over two
  segments).

The ground truth follows the ``pbd.ground_truth`` convention read by
:func:`pbd.learning.segmentation_scores`: ``pauses`` as ``[t_start, t_end]`` of every pause the
teacher made (an extra pause included), ``mistake`` (``None``, ``"extra_pause"`` or
``"missing_pause"``), ``mistake_time`` (s: the centre of the extra pause, or when the wrist
passed the skipped subgoal) and ``mistake_index`` (the 1-based planned pause that was skipped,
or the 0-based motion that was split).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from pbd.io import FINGERS, HAND_JOINT_NAMES, ForceStream, JointStream, PoseStream, SyncedStreams


def min_jerk(tau: NDArray[np.float64]) -> NDArray[np.float64]:
    """Minimum-jerk profile ``10 t^3 - 15 t^4 + 6 t^5`` on ``[0, 1]`` (clipped outside)."""
    t = np.clip(tau, 0.0, 1.0)
    return t**3 * (10.0 - 15.0 * t + 6.0 * t**2)


def synthetic_pause_demo(
    rng: np.random.Generator,
    n_pauses: int = 4,
    *,
    rate: float = 100.0,
    noise_scale: float = 1.0,
    mistake: Literal["extra", "missing"] | None = None,
    demo_id: str = "demo",
    pause_range: tuple[float, float] = (0.1, 0.5),
    move_range: tuple[float, float] = (0.8, 1.6),
    rest: float = 0.6,
    task_seed: int = 0,
    variation: float = 0.02,
) -> tuple[SyncedStreams, dict[str, Any]]:
    """One right-hand demonstration on a uniform clock and its ground truth.

    Parameters
    ----------
    rng : numpy.random.Generator
    n_pauses : int
        Planned interior pauses (subgoals); ``n_pauses + 1`` motion segments.
    rate : float
        Clock rate, Hz.
    noise_scale : float
        Factor on the nominal sensor noise.
    mistake : {"extra", "missing"}, optional
    demo_id : str
    pause_range, move_range : tuple of float
        Ranges of pause and motion durations, s.
    rest : float
        Still time at the start and at the end, s.
    task_seed : int
        Seed of the task's waypoints (shared by the demonstrations of one task).
    variation : float
        Per-demonstration standard deviation of the waypoints, m (orientation: 5x, rad).

    Returns
    -------
    SyncedStreams, dict
        The streams (``pbd.demo`` and ``pbd.ground_truth`` in ``metadata``) and the ground truth.
    """
    n_moves = n_pauses + 1
    # The task: waypoints shared by all demonstrations of one task_seed, varied per demo.
    task = np.random.default_rng(task_seed)
    way = np.cumsum(np.vstack([[0.4, -0.2, 0.9], task.uniform(-0.25, 0.25, (n_moves, 3))]), axis=0)
    way = way + rng.normal(0.0, variation, way.shape)
    rots = [Rotation.identity()]
    for _ in range(n_moves):
        turn = task.uniform(-0.5, 0.5, 3) + rng.normal(0.0, 5.0 * variation, 3)
        rots.append(Rotation.from_rotvec(turn) * rots[-1])
    joints = task.uniform(0.0, 1.0, (n_moves + 1, 20)) + rng.normal(0.0, 0.05, (n_moves + 1, 20))
    forces = np.clip(task.uniform(-2.0, 4.0, (n_moves + 1, 5)), 0.0, None)
    moves = rng.uniform(*move_range, n_moves)
    pauses = rng.uniform(*pause_range, n_pauses)
    # A plan of still/move phases: (duration, from waypoint, to waypoint, fraction range).
    phases: list[tuple[float, int, int, float, float]] = [(rest, 0, 0, 0.0, 0.0)]
    skip = int(rng.integers(1, n_pauses + 1)) if mistake == "missing" else -1
    split = int(rng.integers(0, n_moves)) if mistake == "extra" else -1
    k = 0
    while k < n_moves:
        if k + 1 == skip:  # move through subgoal k + 1 without stopping
            phases.append((moves[k] + moves[k + 1], k, k + 2, 0.0, 1.0))
            k += 2
        elif k == split:
            # Each half stays longer than delta_time (0.5 s) so the extra pause does not
            # merge with its neighbours in the single-linkage clustering.
            half = max(0.5 * moves[k], 0.7)
            phases.append((half, k, k + 1, 0.0, 0.5))
            phases.append((float(rng.uniform(*pause_range)), k, k + 1, 0.5, 0.5))
            phases.append((half, k, k + 1, 0.5, 1.0))
            k += 1
        else:
            phases.append((moves[k], k, k + 1, 0.0, 1.0))
            k += 1
        if k < n_moves:
            phases.append((pauses[k - 1], k, k, 0.0, 0.0))
    phases.append((rest, n_moves, n_moves, 0.0, 0.0))
    ends = np.cumsum([p[0] for p in phases])
    t_end = float(ends[-1])
    times = np.arange(int(np.floor(t_end * rate)) + 1) / rate
    pos = np.zeros((times.size, 3))
    quat = np.zeros((times.size, 4))
    ang = np.zeros((times.size, 20))
    frc = np.zeros((times.size, 5))
    truth: list[list[float]] = []
    mistake_time = None
    starts = ends - np.array([p[0] for p in phases])
    for (dur, a, b, f0, f1), t0, t1 in zip(phases, starts, ends, strict=True):
        sel = (times >= t0) & (times <= t1)
        if a == b or f0 == f1:  # still
            if 0.0 < t0 and t1 < t_end:
                truth.append([float(t0), float(t1)])
                if f0 == f1 and a != b:
                    mistake_time = 0.5 * float(t0 + t1)
            s = np.full(sel.sum(), f0 if a != b else 0.0)
        else:
            s = f0 + (f1 - f0) * min_jerk((times[sel] - t0) / dur)
        if b - a == 2:
            mistake_time = float(t0 + moves[a] / (moves[a] + moves[a + 1]) * dur)
        pos[sel] = way[a] + s[:, None] * (way[b] - way[a])
        rel = (rots[b] * rots[a].inv()).as_rotvec()
        quat[sel] = (Rotation.from_rotvec(s[:, None] * rel) * rots[a]).as_quat()
        ang[sel] = joints[a] + s[:, None] * (joints[b] - joints[a])
        frc[sel] = forces[a] + s[:, None] * (forces[b] - forces[a])
    ns = noise_scale
    pos += rng.normal(0.0, ns * 0.18e-3 / np.sqrt(3.0), pos.shape)
    dq = Rotation.from_rotvec(rng.normal(0.0, ns * np.radians(0.5) / np.sqrt(3.0), (times.size, 3)))
    quat = (dq * Rotation.from_quat(quat)).as_quat()
    ang += rng.normal(0.0, ns * np.radians(1.0), ang.shape)
    frc = np.clip(frc + rng.normal(0.0, ns * 0.05, frc.shape), 0.0, None)
    gt = {
        "pauses": truth,
        "mistake": {"extra": "extra_pause", "missing": "missing_pause"}.get(mistake or ""),
        "mistake_time": mistake_time,
        # Missing: the planned pause (1-based) that was skipped; extra: the motion it split.
        "mistake_index": skip if mistake == "missing" else split if mistake == "extra" else None,
    }
    meta = {
        "pbd.demo": {"task": "synthetic", "demo_id": demo_id, "set": "initial"},
        "pbd.ground_truth": gt,
    }
    synced = SyncedStreams(
        times=times,
        rate=float(rate),
        time_origin_ns=0,
        wrists={"right": PoseStream(times, pos, quat, "world", "/tracker/right/wrist")},
        gloves={"right": JointStream(times, ang, HAND_JOINT_NAMES, "/glove/right/joints")},
        forces={"right": ForceStream(times, frc, FINGERS, "/tactile/right/forces")},
        objects={},
        valid={
            "wrist/right": np.ones(times.size, bool),
            "glove/right": np.ones(times.size, bool),
            "forces/right": np.ones(times.size, bool),
        },
        metadata=meta,
    )
    return synced, gt
