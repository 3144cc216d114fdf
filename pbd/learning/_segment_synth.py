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

import os
from collections.abc import Mapping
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


def teacher_task_segmentation(
    task_file: str | os.PathLike[str],
    work_dir: str | os.PathLike[str],
    *,
    n: int | None = None,
    set_name: str = "initial",
    forced: Mapping[int, str | None] | None = None,
    classifier: Any = None,
    segment_params: Mapping[str, Any] | None = None,
    full_ingest: bool = True,
) -> dict[str, Any]:
    """Synthesize, ingest and segment one task's demonstration set and score it (§4.1.3).

    The teacher plays the set's demonstrations as :func:`pbd.teacher.synthesize` does
    (:func:`pbd.teacher.synthesize_set_demo`: the set's seed and mistake rate, demo 0 careful);
    :func:`pbd.learning.ingest` derives the streams; :class:`Segmenter` with the task's
    ``segment:`` parameters segments them; :func:`segmentation_scores` compares the pauses with
    the ``pbd.ground_truth`` of the recordings.

    Parameters
    ----------
    task_file : path
        ``workflows/tasks/<task>.yaml``.
    work_dir : path
        Where the raw and derived MCAPs go (``raw/``, ``derived/``).
    n : int, optional
        Number of demonstrations (default the set's ``n``).
    set_name : str
        A synthesized set of the task.
    forced : mapping of int to {"missing", "extra", None}, optional
        Demo index to a forced teacher mistake (None: none); the other demos draw theirs at the
        set's ``mistakes`` rate.
    classifier : GraspClassifier, optional
        Passed to ingest (default: fitted on the spot once per call).
    segment_params : mapping, optional
        Overrides the task's ``segment:`` parameters.
    full_ingest : bool
        Run the whole ingest (fingertips, contacts, grasp classes; written and read back as a
        derived MCAP). False stops after its read and resample steps
        (:func:`pbd.io.read_recording`, :func:`pbd.io.resample`, at the task's ``ingest.rate``):
        the streams Eq. 4.1 reads are the same, at a fraction of the cost (for tests).

    Returns
    -------
    dict
        ``task``, ``demos``, ``mistake_demos`` (count), the :func:`segmentation_scores` keys,
        ``result`` (the :class:`SegmentationResult`), ``ground_truth`` (by demo id) and
        ``seconds`` (synthesize, ingest, segment wall times, s).
    """
    import time
    from pathlib import Path

    from pbd.io import read_derived, read_recording, resample
    from pbd.learning._grasp_classifier import GraspClassifier
    from pbd.learning._ingest import default_grasp_classifier, ingest
    from pbd.learning._segment import Segmenter, segmentation_scores
    from pbd.tasks import load_task
    from pbd.teacher import synthesize_set_demo, write_demo
    from pbd.world import load_scene, scene_path

    task = load_task(task_file)
    src = task.demonstrations[set_name]
    count = src.n if n is None else int(n)
    raw_dir, der_dir = Path(work_dir, "raw"), Path(work_dir, "derived")
    raw_dir.mkdir(parents=True, exist_ok=True)
    der_dir.mkdir(parents=True, exist_ok=True)
    rate = float(task.ingest.get("rate", 100.0))
    clf = classifier
    if full_ingest and not isinstance(clf, GraspClassifier):
        clf = default_grasp_classifier()
    scene = load_scene(scene_path(task.scene_of(set_name)))
    seconds = {"synthesize": 0.0, "ingest": 0.0, "segment": 0.0}
    demos, ids, gts = [], [], {}
    for i, demo_id in enumerate(task.demo_ids(set_name, count)):
        t0 = time.perf_counter()
        kw: dict[str, Any] = {}
        if forced is not None and i in forced:
            kw = {"mistake": forced[i], "careful": forced[i] is None}
        demo = synthesize_set_demo(task, set_name, i, scene=scene, demo_id=demo_id, **kw)
        raw = write_demo(demo, raw_dir / f"{demo_id}.mcap")
        t1 = time.perf_counter()
        if full_ingest:
            ingest(raw, der_dir / f"{demo_id}.mcap", classifier=clf, rate=rate)
            demos.append(read_derived(der_dir / f"{demo_id}.mcap"))
        else:
            demos.append(resample(read_recording(raw, require=()), rate))
        t2 = time.perf_counter()
        ids.append(demo_id)
        gts[demo_id] = dict(demo.ground_truth)
        seconds["synthesize"] += t1 - t0
        seconds["ingest"] += t2 - t1
    t0 = time.perf_counter()
    params = {**dict(task.segment), **dict(segment_params or {})}
    result = Segmenter(**params).fit(demos, ids=ids).result_
    seconds["segment"] = time.perf_counter() - t0
    scores = segmentation_scores(result, gts)
    return {
        "task": task.name,
        "demos": count,
        **scores,
        "n_mistakes": len(scores["mistake_demos"]),
        "result": result,
        "ground_truth": gts,
        "seconds": seconds,
    }
