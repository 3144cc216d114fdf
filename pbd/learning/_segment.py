"""Segmentation of demonstrations at the teacher's pauses (thesis §4.1.3, Eq. 4.1; §4.2.1).

The teacher marks subgoals by holding still for about 100 ms (DESIGN §11: synthesized pauses are
0.1–0.5 s). :class:`Segmenter` finds them in the derived streams (DESIGN §4.2):

1. **Velocities** of every wrist (linear m/s and angular rad/s), every finger (the 4 joint
   angles of a finger, rad/s) and every fingertip force (N/s) by a Savitzky–Golay derivative
   (local polynomial of order ``polyorder`` over ``window`` seconds) of the synchronized
   positions, quaternions, joint angles and forces. The ingest's central-difference velocities
   are not used: they amplify sensor noise by ``1 / (sqrt(2) dt)`` per sample.
2. **Candidates** (Eq. 4.1): the steps where *all* ``||v_Hand_i|| < delta_hand``, all
   ``||v_Finger_ij|| < delta_finger`` and all ``|v_Force_ij| < delta_force``. The thesis's
   condition is on the hand *pose* ("hand pose, finger joints and forces do not change"), so we
   also require the wrist angular speed below ``delta_hand_rot`` — otherwise pouring, a rotation
   about a point near the wrist, could look like a pause.
3. **Noise rejection**: runs of candidate steps shorter than ``min_still`` (80 ms) are dropped;
   a min-jerk motion through zero velocity stays below the thresholds for a few tens of ms only.
4. **Clustering** (§4.1.3): single-linkage agglomerative clustering of the candidate times with
   distance ``delta_time`` (0.5 s); per cluster ``t_min``, ``t_max`` and ``t_avg`` (mean of its
   candidate times). In one dimension single linkage cut at distance ``d`` is exactly "split the
   sorted times where consecutive times are more than ``d`` apart" (the minimum spanning tree of
   points on a line joins neighbours), which is what :func:`cluster_times` computes in O(n);
   the tests check it against ``scipy.cluster.hierarchy.linkage`` / ``fcluster``.
5. **Source and sink** (Definition 3: ``t_0 = 0``, ``t_n = 1``): the first and the last cluster
   are the source and sink when they touch the start or end of the demonstration (within
   ``delta_time``); otherwise a point at the first (last) clock tick is inserted, marked
   ``detected: false``. Points in between are the teacher's pauses (``kind: pause``).
6. **Reference and rejection** (§4.2.1): the first demonstration is the reference (or, with
   ``reference="majority"``, the first one with the most common number of points). Every other
   demonstration with a different number of points is rejected, and the reason says which pause
   is extra or missing: the wrist trajectories (positions and velocities) are aligned with
   dynamic time warping (:func:`dtw_path`) to map the demo's pause times onto the reference
   clock, and the two point sequences are aligned order-preserving (edit distance leaving
   exactly ``|n - m|`` points unmatched) with a cost on a descriptor of each pause (the wrist
   displacement just before and after it, finger posture and forces during it) and, weakly,
   on the warped time. The unmatched points are
   the extra or missing pauses; a missing one is located in the demo by interpolating between
   the matched points around it. Accepted demonstrations are matched to the reference by order
   (same count).

Default thresholds from the sensor noise (DESIGN §11; :func:`noise_thresholds`)
--------------------------------------------------------------------------------
The Savitzky–Golay derivative is a linear filter ``c`` (``scipy.signal.savgol_coeffs`` with
``deriv=1``); white noise of standard deviation ``sigma`` per axis gives a velocity noise of
``sigma * ||c||_2`` per axis. At 100 Hz with the default 0.15 s window (15 samples) and
polyorder 2, ``||c|| = 1 / (dt * sqrt(sum k^2)) = 5.98 /s``. The norm of ``d`` such
components is chi-distributed with ``d`` degrees of freedom; the threshold is ``margin`` times its
``1 - false_alarm`` quantile, so that a pause of pure sensor noise breaks with probability
``false_alarm`` per step and norm. Nominal noise (:data:`NOMINAL_NOISE`; §4.1.1, DESIGN §7):
tracker 0.18 mm RMS position and 0.5° RMS orientation (3-D RMS, i.e. ``/sqrt(3)`` per axis),
glove 1° per joint, tactile 0.05 N per fingertip. With the defaults (``false_alarm = 1e-6``,
``margin = 1``) this gives ``delta_hand`` ≈ 3.4 mm/s, ``delta_hand_rot`` ≈ 0.17 rad/s,
``delta_finger`` ≈ 0.60 rad/s and ``delta_force`` ≈ 1.5 N/s (computed, not hard-coded: they
follow the clock rate and the window). A moving wrist is far faster (a 0.2 m min-jerk reach in
1 s peaks at 0.375 m/s); the finger and force thresholds are looser because those sensors are
noisier, and the AND of Eq. 4.1 lets the wrist carry most of the decision. On the synthetic
teacher's pour-in demonstrations (with tremor) the still pauses stay below these thresholds,
while ``margin = 2`` let the moment between fingers closing and the grip force building up
pass as an 80 ms pause that chained two subgoal pauses into one cluster. The 0.15 s window is
the longest that keeps the still run of a 0.1 s pause at least 0.1 s long: a longer window
lowers the thresholds but lets the motion on both sides leak into the pause and shortens its
run below ``min_still``.

By default the noise figures are also estimated from the demonstrations (:func:`estimate_noise`:
robust deviation of the residual of a short cubic smoothing, median over the demonstrations)
and the larger of estimate and spec is used: on synthetic demonstrations with 2-3x the spec
noise the spec's thresholds miss most pauses while the estimated ones find all
(``benchmarks/segment.py``). Thresholds below the spec's are not used by default (see
``noise_floor``): on the teacher's pour-in recordings the resampled glove and force streams are
far quieter than the spec (0.2x and 0.06x), and thresholds from those figures found pauses
more sharply but lost 0.1 s pauses of synthetic demonstrations.

Invalid samples (``SyncedStreams.valid`` False inside a long sensor dropout) are used as the
ingest interpolated them: a linear bridge through a pause stays still, one through a motion
moves.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment
from scipy.signal import savgol_coeffs, savgol_filter
from scipy.spatial.distance import cdist
from scipy.stats import chi2

from pbd._errors import PbdError
from pbd.io import DerivedStreams, SyncedStreams

__all__ = [
    "NOMINAL_NOISE",
    "DemoSegmentation",
    "SegmentationPoint",
    "SegmentationResult",
    "Segmenter",
    "cluster_times",
    "dtw_path",
    "estimate_noise",
    "noise_thresholds",
    "segmentation_scores",
]

#: Sensor noise (standard deviation) of §4.1.1 / DESIGN §7 by modality: wrist position (3-D
#: RMS, m), wrist orientation (3-D RMS, rad), finger joint (rad), fingertip force (N).
NOMINAL_NOISE: Mapping[str, float] = {
    "hand": 0.18e-3,
    "hand_rot": math.radians(0.5),
    "finger": math.radians(1.0),
    "force": 0.05,
}

#: Dimension of the norm each threshold is applied to (Eq. 4.1): wrist 3-D, finger 4 joints.
_NORM_DIM = {"hand": 3, "hand_rot": 3, "finger": 4, "force": 1}
#: Whether the noise figure is a 3-D RMS (divide by sqrt(3) for the per-axis sigma).
_RMS_3D = {"hand": True, "hand_rot": True, "finger": False, "force": False}

PointKind = Literal["source", "pause", "sink"]


def _window_samples(window: float, rate: float, polyorder: int) -> int:
    n = int(round(window * rate))
    n += 1 - n % 2  # odd
    return max(n, polyorder + 2 + (polyorder + 1) % 2)


def noise_thresholds(
    rate: float,
    *,
    window: float = 0.15,
    polyorder: int = 2,
    noise: Mapping[str, float] | None = None,
    false_alarm: float = 1e-6,
    margin: float = 1.0,
) -> dict[str, float]:
    """Eq. 4.1 thresholds from the sensor noise (see the module docstring for the derivation).

    Parameters
    ----------
    rate : float
        Clock rate of the derived streams, Hz.
    window : float
        Savitzky–Golay window, s.
    polyorder : int
        Savitzky–Golay polynomial order.
    noise : mapping, optional
        Noise figures overriding :data:`NOMINAL_NOISE` (same keys and units).
    false_alarm : float
        Probability that pure noise exceeds a threshold at one step.
    margin : float
        Factor on the noise quantile.

    Returns
    -------
    dict
        ``hand`` (m/s), ``hand_rot`` (rad/s), ``finger`` (rad/s), ``force`` (N/s).
    """
    if not rate > 0:
        raise ValueError(f"rate must be positive, got {rate}")
    sig = {**NOMINAL_NOISE, **dict(noise or {})}
    n = _window_samples(window, rate, polyorder)
    gain = float(np.linalg.norm(savgol_coeffs(n, polyorder, deriv=1, delta=1.0 / rate)))
    out = {}
    for key, dim in _NORM_DIM.items():
        per_axis = sig[key] / math.sqrt(3.0) if _RMS_3D[key] else sig[key]
        quantile = math.sqrt(float(chi2.ppf(1.0 - false_alarm, dim)))
        out[key] = margin * per_axis * gain * quantile
    return out


def estimate_noise(demo: DerivedStreams | SyncedStreams) -> dict[str, float]:
    """Sensor noise of one demonstration, in the units of :data:`NOMINAL_NOISE`.

    The residual of a short Savitzky–Golay smoothing (7 samples, cubic) holds the white noise
    and almost none of the motion (a cubic fits 70 ms of human motion to well below the
    noise); for white noise of deviation ``sigma`` the residual at the centre has deviation
    ``sigma * sqrt(1 - h)`` with ``h`` the filter's centre weight. ``sigma`` is taken robustly
    as ``1.4826 * median |residual| / sqrt(1 - h)`` over all samples and channels of a modality.
    Wrist orientation noise is read off the quaternion's vector part (half the rotation angle).
    A modality without samples, or whose residual vanishes (forces clipped at zero while out of
    contact), reports its nominal value.

    Returns
    -------
    dict
        ``hand`` (3-D RMS, m), ``hand_rot`` (3-D RMS, rad), ``finger`` (rad), ``force`` (N).
    """
    s = _synced(demo)
    n = 7
    if s.times.shape[0] < n:
        return dict(NOMINAL_NOISE)
    h = float(savgol_coeffs(n, 3)[n // 2])

    def sigma(x: NDArray[np.float64]) -> float:
        if x.size == 0:
            return 0.0
        r = x - savgol_filter(x, n, 3, axis=0)
        r = r[n // 2 : -(n // 2)]
        return float(1.4826 * np.median(np.abs(r)) / math.sqrt(1.0 - h))

    wr = [s.wrists[k] for k in sorted(s.wrists)]
    parts = {
        "hand": np.hstack([w.positions for w in wr]) if wr else np.zeros((0, 0)),
        "hand_rot": np.hstack([_continuous_quats(w.quats)[:, :3] for w in wr])
        if wr
        else np.zeros((0, 0)),
        "finger": np.hstack([s.gloves[k].positions for k in sorted(s.gloves)])
        if s.gloves
        else np.zeros((0, 0)),
        "force": np.hstack([s.forces[k].forces for k in sorted(s.forces)])
        if s.forces
        else np.zeros((0, 0)),
    }
    out = {}
    for key, x in parts.items():
        v = sigma(x)
        if key == "hand_rot":
            v *= 2.0  # quaternion vector part moves by half the rotation angle
        if _RMS_3D[key]:
            v *= math.sqrt(3.0)
        out[key] = v if v > 0.0 else float(NOMINAL_NOISE[key])
    return out


def cluster_times(times: ArrayLike, delta: float) -> NDArray[np.int64]:
    """Single-linkage clusters of sorted 1-D times cut at distance ``delta`` (§4.1.3).

    Parameters
    ----------
    times : array_like, shape (n,)
        Non-decreasing times, s.
    delta : float
        ``delta_Time``, s: times closer than or equal to ``delta`` to a cluster member join it.

    Returns
    -------
    ndarray of int, shape (n,)
        Cluster label per time, 0, 1, ... in time order.
    """
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if t.size and np.any(np.diff(t) < 0):
        raise ValueError("times must be non-decreasing")
    return np.concatenate([[0], np.cumsum(np.diff(t) > delta)]).astype(np.int64)[: t.size]


def dtw_path(a: ArrayLike, b: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64], float]:
    """Dynamic time warping of two sequences (Euclidean local cost, steps (1,0), (0,1), (1,1)).

    The accumulated-cost recursion is evaluated one anti-diagonal at a time (vectorised over
    the diagonal), then the path is traced back.

    Parameters
    ----------
    a : array_like, shape (n, d)
    b : array_like, shape (m, d)

    Returns
    -------
    ia, ib : ndarray of int, shape (k,)
        Aligned index pairs from ``(0, 0)`` to ``(n - 1, m - 1)``.
    cost : float
        Accumulated cost of the path.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if b.ndim == 1:
        b = b[:, None]
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1] or not (len(a) and len(b)):
        raise ValueError(f"dtw_path needs (n, d) and (m, d) arrays, got {a.shape} and {b.shape}")
    n, m = len(a), len(b)
    c = cdist(a, b)
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for s in range(2, n + m + 1):  # i + j = s over the padded matrix
        i = np.arange(max(1, s - m), min(n, s - 1) + 1)
        j = s - i
        best = np.minimum(np.minimum(acc[i - 1, j - 1], acc[i - 1, j]), acc[i, j - 1])
        acc[i, j] = c[i - 1, j - 1] + best
    i, j = n, m
    path = [(i - 1, j - 1)]
    while (i, j) != (1, 1):
        steps = ((i - 1, j - 1), (i - 1, j), (i, j - 1))
        i, j = min(steps, key=lambda p: acc[p])
        path.append((i - 1, j - 1))
    ia, ib = np.array(path[::-1], dtype=np.int64).T
    return ia, ib, float(acc[n, m])


# --- records ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SegmentationPoint:
    """One segmentation point: a cluster of still times (§4.1.3).

    Attributes
    ----------
    index : int
        Position in the demonstration's point sequence (0 = source).
    kind : {"source", "pause", "sink"}
    t_min, t_max, t_avg : float
        Earliest, latest and mean candidate time of the cluster, s on the recording's clock.
    detected : bool
        False for a source or sink inserted at the clock's end because the demonstration does
        not start or end still.
    """

    index: int
    kind: PointKind
    t_min: float
    t_max: float
    t_avg: float
    detected: bool = True

    def to_dict(self, t_start: float, t_end: float) -> dict[str, Any]:
        """YAML form, with times normalised to ``[0, 1]`` over ``[t_start, t_end]``."""
        span = max(t_end - t_start, 1e-12)
        norm = [(v - t_start) / span for v in (self.t_min, self.t_max, self.t_avg)]
        return {
            "index": self.index,
            "kind": self.kind,
            "detected": self.detected,
            "t_min": round(self.t_min, 6),
            "t_max": round(self.t_max, 6),
            "t_avg": round(self.t_avg, 6),
            "normalized": {
                k: round(v, 6) for k, v in zip(("t_min", "t_max", "t_avg"), norm, strict=True)
            },
        }


@dataclass(frozen=True)
class DemoSegmentation:
    """The segmentation of one demonstration.

    Attributes
    ----------
    demo_id : str
    file : str
        Where the demonstration was read from ("" for in-memory streams).
    t_start, t_end : float
        First and last clock tick, s.
    points : tuple of SegmentationPoint
        Source, pauses, sink in time order.
    accepted : bool
    reason : str or None
        Why the demonstration was rejected, for the teacher.
    """

    demo_id: str
    file: str
    t_start: float
    t_end: float
    points: tuple[SegmentationPoint, ...]
    accepted: bool = True
    reason: str | None = None

    @property
    def pauses(self) -> tuple[SegmentationPoint, ...]:
        """The interior points (the teacher's pauses)."""
        return tuple(p for p in self.points if p.kind == "pause")

    def segments(self) -> list[tuple[float, float]]:
        """Segment ``k`` spans ``(t_min of point k, t_max of point k + 1)`` (§4.2.2), s."""
        return [(a.t_min, b.t_max) for a, b in zip(self.points[:-1], self.points[1:], strict=True)]

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        return {
            "id": self.demo_id,
            "file": self.file,
            "accepted": self.accepted,
            "reason": self.reason,
            "t_start": round(self.t_start, 6),
            "t_end": round(self.t_end, 6),
            "n_pauses": len(self.pauses),
            "points": [p.to_dict(self.t_start, self.t_end) for p in self.points],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DemoSegmentation:
        """Inverse of :meth:`to_dict` (normalised times are recomputed, not read)."""
        pts = tuple(
            SegmentationPoint(
                int(p["index"]),
                p["kind"],
                float(p["t_min"]),
                float(p["t_max"]),
                float(p["t_avg"]),
                bool(p.get("detected", True)),
            )
            for p in d["points"]
        )
        return cls(
            str(d["id"]),
            str(d.get("file", "")),
            float(d["t_start"]),
            float(d["t_end"]),
            pts,
            bool(d["accepted"]),
            d.get("reason"),
        )


@dataclass(frozen=True)
class SegmentationResult:
    """Segmentations of a demonstration set with the reference and the rejections (§4.2.1).

    Attributes
    ----------
    demos : tuple of DemoSegmentation
        In input order.
    reference : str
        Id of the reference demonstration.
    thresholds : dict
        Effective Eq. 4.1 thresholds (``hand`` m/s, ``hand_rot`` rad/s, ``finger`` rad/s,
        ``force`` N/s).
    params : dict
        The :class:`Segmenter` parameters.
    noise : dict or None
        The sensor noise the thresholds were derived from (units of :data:`NOMINAL_NOISE`).
    """

    demos: tuple[DemoSegmentation, ...]
    reference: str
    thresholds: dict[str, float] = field(default_factory=dict)
    params: dict[str, Any] = field(default_factory=dict)
    noise: dict[str, float] | None = None

    @property
    def accepted(self) -> tuple[DemoSegmentation, ...]:
        """The accepted demonstrations (the reference first among them in input order)."""
        return tuple(d for d in self.demos if d.accepted)

    def demo(self, demo_id: str) -> DemoSegmentation:
        """The segmentation of ``demo_id``."""
        for d in self.demos:
            if d.demo_id == demo_id:
                return d
        raise KeyError(demo_id)

    def subgoal_stats(self) -> list[dict[str, Any]]:
        """Per point index over the accepted demonstrations: times (s and normalised) and the
        still duration ``t_max - t_min``: mean, std, min, max."""
        acc = self.accepted
        if not acc:
            return []
        n = len(acc[0].points)
        t = np.array([[p.t_avg for p in d.points] for d in acc])  # (demos, n)
        span = np.array([max(d.t_end - d.t_start, 1e-12) for d in acc])
        tn = (t - np.array([d.t_start for d in acc])[:, None]) / span[:, None]
        dur = np.array([[p.t_max - p.t_min for p in d.points] for d in acc])

        def stats(v: NDArray[np.float64]) -> dict[str, float]:
            return {
                "mean": round(float(v.mean()), 6),
                "std": round(float(v.std()), 6),
                "min": round(float(v.min()), 6),
                "max": round(float(v.max()), 6),
            }

        return [
            {
                "index": k,
                "kind": acc[0].points[k].kind,
                "t_avg": stats(t[:, k]),
                "normalized_t_avg": stats(tn[:, k]),
                "duration": stats(dur[:, k]),
            }
            for k in range(n)
        ]

    def to_dict(self) -> dict[str, Any]:
        """The ``segmentation.yaml`` document (``schemas/segmentation.schema.json``)."""
        return {
            "format": "pbd.segmentation/1",
            "reference": self.reference,
            "params": dict(self.params),
            "thresholds": {k: float(v) for k, v in self.thresholds.items()},
            "noise": None if self.noise is None else {k: float(v) for k, v in self.noise.items()},
            "n_points": len(self.demo(self.reference).points),
            "n_accepted": len(self.accepted),
            "demos": [d.to_dict() for d in self.demos],
            "subgoals": self.subgoal_stats(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SegmentationResult:
        """Inverse of :meth:`to_dict`."""
        return cls(
            tuple(DemoSegmentation.from_dict(x) for x in d["demos"]),
            str(d["reference"]),
            {k: float(v) for k, v in d.get("thresholds", {}).items()},
            dict(d.get("params", {})),
            None if d.get("noise") is None else {k: float(v) for k, v in d["noise"].items()},
        )


# --- the segmenter ------------------------------------------------------------------------------


def _synced(demo: DerivedStreams | SyncedStreams) -> SyncedStreams:
    return demo.synced if isinstance(demo, DerivedStreams) else demo


def _demo_id(demo: DerivedStreams | SyncedStreams, fallback: str) -> str:
    meta = _synced(demo).metadata.get("pbd.demo", {})
    return str(meta.get("demo_id", fallback)) if isinstance(meta, Mapping) else fallback


def _continuous_quats(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip quaternion signs so that consecutive samples lie in the same hemisphere."""
    if len(q) < 2:
        return q
    flip = np.sum(q[1:] * q[:-1], axis=1) < 0
    sign = np.concatenate([[1.0], np.where(np.cumsum(flip) % 2 == 1, -1.0, 1.0)])
    return q * sign[:, None]


def _runs(mask: NDArray[np.bool_]) -> NDArray[np.int64]:
    """``(k, 2)`` start (inclusive) and end (exclusive) indices of the True runs of ``mask``."""
    m = np.concatenate([[0], mask.astype(np.int8), [0]])
    return np.flatnonzero(np.diff(m)).reshape(-1, 2)


class Segmenter:
    """Pause-based segmentation of demonstrations (§4.1.3, Eq. 4.1) and rejection (§4.2.1).

    Parameters
    ----------
    delta_hand : float, optional
        Wrist speed threshold, m/s. Default: from the sensor noise (:func:`noise_thresholds`,
        with the noise estimated from the demonstrations, see ``noise``).
    delta_hand_rot : float, optional
        Wrist angular speed threshold, rad/s. Default: from the noise.
    delta_finger : float, optional
        Threshold on the norm of a finger's 4 joint velocities, rad/s. Default: from the noise.
    delta_force : float, optional
        Fingertip force rate threshold, N/s. Default: from the noise.
    delta_time : float
        Single-linkage distance of candidate times, s (§4.1.3: 0.5 s).
    window : float
        Savitzky–Golay window, s.
    polyorder : int
        Savitzky–Golay polynomial order.
    min_still : float
        Shortest run of candidate steps that counts, s.
    noise : mapping, "estimate" or None
        Sensor noise for the default thresholds: ``"estimate"`` (default) takes the median
        over the demonstrations given to :meth:`fit` (or the one given to :meth:`segment`) of
        :func:`estimate_noise`, never below ``noise_floor`` times :data:`NOMINAL_NOISE`; a
        mapping overrides entries of :data:`NOMINAL_NOISE`; None uses the nominal noise.
    noise_floor : float
        Lower bound of an estimated noise figure, as a fraction of the nominal one. The
        default 1 only ever loosens the thresholds for sensors noisier than their spec:
        thresholds tighter than the spec's shorten the still run of a 0.1 s pause (the motion
        around it leaks into the smoothing window) below ``min_still``.
    false_alarm, margin : float
        See :func:`noise_thresholds`.
    reference : {"first", "majority"}
        Which demonstration is the reference: the first (thesis), or the first one with the
        most common number of points.
    dtw_rate : float
        Rate the wrist trajectories are resampled to for the DTW that explains a rejection, Hz.

    Attributes
    ----------
    thresholds_ : dict
        Effective thresholds used by the last :meth:`fit` (``hand``, ``hand_rot``, ``finger``,
        ``force``).
    noise_ : dict or None
        The estimated noise (``noise="estimate"``), else None.
    result_ : SegmentationResult
        Segmentations, reference and rejections of the demonstrations given to :meth:`fit`.
    """

    def __init__(
        self,
        delta_hand: float | None = None,
        delta_hand_rot: float | None = None,
        delta_finger: float | None = None,
        delta_force: float | None = None,
        delta_time: float = 0.5,
        window: float = 0.15,
        polyorder: int = 2,
        min_still: float = 0.08,
        noise: Mapping[str, float] | Literal["estimate"] | None = "estimate",
        noise_floor: float = 1.0,
        false_alarm: float = 1e-6,
        margin: float = 1.0,
        reference: Literal["first", "majority"] = "first",
        dtw_rate: float = 10.0,
    ) -> None:
        self.delta_hand = delta_hand
        self.delta_hand_rot = delta_hand_rot
        self.delta_finger = delta_finger
        self.delta_force = delta_force
        self.delta_time = delta_time
        self.window = window
        self.polyorder = polyorder
        self.min_still = min_still
        self.noise = noise
        self.noise_floor = noise_floor
        self.false_alarm = false_alarm
        self.margin = margin
        self.reference = reference
        self.dtw_rate = dtw_rate

    def get_params(self) -> dict[str, Any]:
        """The constructor parameters (plain values, for provenance)."""
        return {
            "delta_hand": self.delta_hand,
            "delta_hand_rot": self.delta_hand_rot,
            "delta_finger": self.delta_finger,
            "delta_force": self.delta_force,
            "delta_time": self.delta_time,
            "window": self.window,
            "polyorder": self.polyorder,
            "min_still": self.min_still,
            "noise": self.noise if self.noise in (None, "estimate") else dict(self.noise),
            "noise_floor": self.noise_floor,
            "false_alarm": self.false_alarm,
            "margin": self.margin,
            "reference": self.reference,
            "dtw_rate": self.dtw_rate,
        }

    # --- per demonstration ----------------------------------------------------------------

    def thresholds(self, rate: float, noise: Mapping[str, float] | None = None) -> dict[str, float]:
        """Effective thresholds at clock ``rate``: the given ones, else from the noise
        (``noise``, else the ``noise`` parameter when it is a mapping, else nominal)."""
        if noise is None and isinstance(self.noise, Mapping):
            noise = self.noise
        auto = noise_thresholds(
            rate,
            window=self.window,
            polyorder=self.polyorder,
            noise=noise,
            false_alarm=self.false_alarm,
            margin=self.margin,
        )
        given = {
            "hand": self.delta_hand,
            "hand_rot": self.delta_hand_rot,
            "finger": self.delta_finger,
            "force": self.delta_force,
        }
        return {k: float(auto[k] if v is None else v) for k, v in given.items()}

    def _noise_for(
        self, demos: Sequence[DerivedStreams | SyncedStreams]
    ) -> dict[str, float] | None:
        """The estimated noise (median over ``demos``, floored) or None when not estimating."""
        if self.noise is None or isinstance(self.noise, Mapping):
            return None
        if self.noise != "estimate":
            raise ValueError(f"noise must be a mapping, 'estimate' or None, got {self.noise!r}")
        est = [estimate_noise(d) for d in demos]
        return {
            k: max(float(np.median([e[k] for e in est])), self.noise_floor * v)
            for k, v in NOMINAL_NOISE.items()
        }

    def speeds(self, demo: DerivedStreams | SyncedStreams) -> dict[str, NDArray[np.float64]]:
        """The norms of Eq. 4.1 per step.

        Returns
        -------
        dict
            ``hand`` (m, h) wrist speeds m/s, ``hand_rot`` (m, h) rad/s, ``finger`` (m, f)
            finger joint speed norms rad/s, ``force`` (m, k) force rates N/s; columns over the
            hands / fingers / fingertips present.
        """
        s = _synced(demo)
        m = s.times.shape[0]
        n = _window_samples(self.window, s.rate, self.polyorder)
        if m < n:
            raise PbdError(
                f"demonstration has {m} steps, fewer than the {n}-step smoothing window",
                file=s.path or None,
            )
        dt = 1.0 / s.rate

        def deriv(x: NDArray[np.float64]) -> NDArray[np.float64]:
            return savgol_filter(x, n, self.polyorder, deriv=1, delta=dt, axis=0)

        hand, rot, finger, force = [], [], [], []
        for side in sorted(s.wrists):
            w = s.wrists[side]
            hand.append(np.linalg.norm(deriv(w.positions), axis=1))
            # |omega| = 2 |dq/dt| for unit quaternions (dq/dt is orthogonal to q).
            rot.append(2.0 * np.linalg.norm(deriv(_continuous_quats(w.quats)), axis=1))
        for side in sorted(s.gloves):
            g = s.gloves[side]
            v = deriv(g.positions)
            k = v.shape[1] // 4
            finger.append(np.linalg.norm(v[:, : 4 * k].reshape(m, k, 4), axis=2))
        for side in sorted(s.forces):
            force.append(np.abs(deriv(s.forces[side].forces)))

        def stack(parts: list[NDArray[np.float64]]) -> NDArray[np.float64]:
            return np.column_stack(parts) if parts else np.zeros((m, 0))

        return {
            "hand": stack(hand),
            "hand_rot": stack(rot),
            "finger": stack(finger),
            "force": stack(force),
        }

    def candidates(
        self, demo: DerivedStreams | SyncedStreams, thresholds: Mapping[str, float] | None = None
    ) -> NDArray[np.bool_]:
        """Steps that satisfy Eq. 4.1 and lie in a still run of at least ``min_still``.

        Returns
        -------
        ndarray of bool, shape (m,)
        """
        s = _synced(demo)
        if thresholds is None:
            thresholds = self.thresholds(s.rate, self._noise_for([demo]))
        thr = dict(thresholds)
        sp = self.speeds(demo)
        if not s.wrists:
            raise PbdError("demonstration has no wrist stream to segment", file=s.path or None)
        still = np.ones(s.times.shape[0], dtype=bool)
        for key, v in sp.items():
            still &= np.all(v < thr[key], axis=1)
        runs = _runs(still)
        min_steps = int(math.ceil(self.min_still * s.rate - 1e-9))
        short = runs[(runs[:, 1] - runs[:, 0]) < min_steps]
        for a, b in short:
            still[a:b] = False
        return still

    def segment(
        self,
        demo: DerivedStreams | SyncedStreams,
        demo_id: str = "demo",
        file: str = "",
        thresholds: Mapping[str, float] | None = None,
    ) -> DemoSegmentation:
        """Segmentation points of one demonstration (not checked against a reference).

        Parameters
        ----------
        demo : DerivedStreams or SyncedStreams
        demo_id : str
            Used when the streams carry no ``pbd.demo`` metadata.
        file : str
        thresholds : mapping, optional
            Overrides :meth:`thresholds` (e.g. ``thresholds_`` of a fitted segmenter).
        """
        s = _synced(demo)
        t = s.times
        still = self.candidates(demo, thresholds)
        tc = t[still]
        labels = cluster_times(tc, self.delta_time)
        k = int(labels[-1]) + 1 if tc.size else 0
        if k:
            t_min = np.full(k, np.inf)
            t_max = np.full(k, -np.inf)
            np.minimum.at(t_min, labels, tc)
            np.maximum.at(t_max, labels, tc)
            t_avg = np.bincount(labels, weights=tc) / np.bincount(labels)
        else:
            t_min = t_max = t_avg = np.zeros(0)
        rows = [
            [float(a), float(b), float(c), True]
            for a, b, c in zip(t_min, t_max, t_avg, strict=True)
        ]
        t0, t1 = float(t[0]), float(t[-1])
        if not rows or rows[0][0] > t0 + self.delta_time:
            rows.insert(0, [t0, t0, t0, False])
        if len(rows) < 2 or rows[-1][1] < t1 - self.delta_time:
            rows.append([t1, t1, t1, False])
        n = len(rows)
        pts = tuple(
            SegmentationPoint(
                i,
                "source" if i == 0 else "sink" if i == n - 1 else "pause",
                r[0],
                r[1],
                r[2],
                bool(r[3]),
            )
            for i, r in enumerate(rows)
        )
        return DemoSegmentation(_demo_id(demo, demo_id), file or s.path, t0, t1, pts)

    # --- a set of demonstrations ----------------------------------------------------------

    def fit(
        self,
        demos: Sequence[DerivedStreams | SyncedStreams],
        ids: Sequence[str] | None = None,
        files: Sequence[str] | None = None,
    ) -> Segmenter:
        """Segment ``demos``, choose the reference and reject inconsistent ones (§4.2.1).

        Parameters
        ----------
        demos : sequence of DerivedStreams or SyncedStreams
        ids : sequence of str, optional
            Demonstration ids (default: ``pbd.demo`` metadata, else ``demo_000``...).
        files : sequence of str, optional
            Source files, for the output.

        Returns
        -------
        Segmenter
            ``self``, with ``thresholds_`` and ``result_``.
        """
        if not len(demos):
            raise PbdError("no demonstrations to segment")
        rates = {float(_synced(d).rate) for d in demos}
        if len(rates) != 1:
            raise PbdError(f"demonstrations have different clock rates: {sorted(rates)} Hz")
        if self.reference not in ("first", "majority"):
            raise ValueError(f"reference must be 'first' or 'majority', got {self.reference!r}")
        noise = self._noise_for(demos)
        thr = self.thresholds(rates.pop(), noise)
        self.noise_ = dict(noise) if noise is not None else None
        segs = []
        for i, d in enumerate(demos):
            did = ids[i] if ids is not None else _demo_id(d, f"demo_{i:03d}")
            f = files[i] if files is not None else ""
            try:
                seg = self.segment(d, did, f, thr)
            except PbdError as exc:
                raise PbdError(
                    f"{did}: {exc.message}", file=f or exc.file, where=exc.where
                ) from exc
            if ids is not None:
                seg = DemoSegmentation(did, seg.file, seg.t_start, seg.t_end, seg.points)
            segs.append(seg)
        counts = [len(s.points) for s in segs]
        if self.reference == "first":
            ref = 0
        else:
            values, freq = np.unique(counts, return_counts=True)
            best = values[freq == freq.max()]
            ref = next(i for i, c in enumerate(counts) if c in best)
        out = []
        r = segs[ref]
        for i, s in enumerate(segs):
            if i == ref or len(s.points) == len(r.points):
                out.append(s)
                continue
            reason = self._explain(demos[ref], r, demos[i], s)
            out.append(
                DemoSegmentation(s.demo_id, s.file, s.t_start, s.t_end, s.points, False, reason)
            )
        self.thresholds_ = thr
        used = noise if noise is not None else {**NOMINAL_NOISE, **dict(self.noise or {})}
        self.result_ = SegmentationResult(
            tuple(out), r.demo_id, thr, self.get_params(), {k: float(v) for k, v in used.items()}
        )
        return self

    def _explain(
        self,
        ref_demo: DerivedStreams | SyncedStreams,
        ref: DemoSegmentation,
        demo: DerivedStreams | SyncedStreams,
        seg: DemoSegmentation,
    ) -> str:
        """Teacher-readable reason for a rejection: which pauses are extra or missing."""
        head = (
            f"{seg.demo_id}: {len(seg.pauses)} pauses, reference {ref.demo_id} has "
            f"{len(ref.pauses)}"
        )
        sr, sd = _synced(ref_demo), _synced(demo)
        to_ref, to_demo = _time_maps(sr, sd, self.dtw_rate)
        tr = np.array([p.t_avg for p in ref.points])
        td = np.array([p.t_avg for p in seg.points])
        cost = _ALIGN_TIME_WEIGHT / self.delta_time * np.abs(tr[:, None] - to_ref(td)[None, :])
        xr, xd = _pause_descriptors(sr, ref), _pause_descriptors(sd, seg)
        if xr.shape[1] == xd.shape[1]:
            cost = cost + cdist(xr, xd) / _ALIGN_POSITION_SCALE
        # A gap dearer than all matches together: exactly |n - m| points stay unmatched, the
        # ones whose absence costs least (the teacher made one kind of mistake per point).
        pairs = _align(cost, float(cost.sum() + 1.0))
        matched_r = {i for i, _ in pairs}
        matched_d = {j for _, j in pairs}
        notes = []
        for j, p in enumerate(seg.points):
            if j not in matched_d and p.kind == "pause":
                notes.append((p.t_avg, f"extra pause at {p.t_avg:.2f} s"))
        if pairs:
            # Where the missing pause should have been: interpolate the demo's clock between
            # the matched points around it (the DTW map is kept for an unmatched end).
            ri, di = np.array(pairs).T
            expected = np.interp(tr, tr[ri], td[di], left=np.nan, right=np.nan)
        else:
            expected = np.full(tr.shape, np.nan)
        for i, p in enumerate(ref.points):
            if i not in matched_r and p.kind == "pause":
                t = float(expected[i])
                if not np.isfinite(t):
                    t = float(to_demo(np.array([p.t_avg]))[0])
                notes.append(
                    (t, f"missing pause near {t:.2f} s ({ref.demo_id} pauses at {p.t_avg:.2f} s)")
                )
        notes.sort()
        return f"{head}: " + "; ".join(n for _, n in notes) if notes else head


#: Time constant weighting wrist velocity against position in the DTW features, s: with it a
#: pause aligns with a pause rather than with a nearby point of a motion (a 0.3 m/s motion
#: costs 0.15 m, more than a subgoal's placement variation between demonstrations).
_DTW_VELOCITY_WEIGHT = 0.5
#: Pause alignment cost: difference of the pause descriptors (:func:`_pause_descriptors`:
#: approach, departure, posture, forces) over this scale (m), plus
#: the time difference on the DTW-warped clock over ``delta_time`` times a small weight: the
#: warped time is biased around a skipped subgoal and only breaks ties. (Tuned on synthetic
#: demonstrations: 80 of 80 mistakes located, and on the teacher's pour-in.)
_ALIGN_POSITION_SCALE = 0.05
_ALIGN_TIME_WEIGHT = 0.2
#: Window before and after a pause over which the approach and departure are measured, s.
_APPROACH_TIME = 0.3
#: Finger joint angle (rad) and fingertip force (N) to metres in the pause descriptors.
_POSTURE_SCALE = 0.03
_FORCE_SCALE = 0.01
#: Whether the absolute wrist position enters the pause descriptors.
_ALIGN_USE_POSITION = False


def _wrist_features(s: SyncedStreams, rate: float) -> tuple[NDArray[np.float64], NDArray]:
    """Wrist positions and weighted velocities of all hands (sorted sides) at ``rate``:
    times (k,) and features (k, 6h)."""
    step = max(1, int(round(s.rate / rate)))
    idx = np.arange(0, s.times.shape[0], step)
    t = s.times[idx]
    x = np.column_stack([s.wrists[side].positions[idx] for side in sorted(s.wrists)])
    v = np.gradient(x, t, axis=0) if t.size > 1 else np.zeros_like(x)
    return t, np.hstack([x, _DTW_VELOCITY_WEIGHT * v])


def _pause_descriptors(
    s: SyncedStreams, seg: DemoSegmentation, use_position: bool = _ALIGN_USE_POSITION
) -> NDArray[np.float64]:
    """Per point (rows): the wrist displacement over :data:`_APPROACH_TIME` before and after
    it, the mean finger posture and fingertip forces over it (scaled to metres by
    :data:`_POSTURE_SCALE`, :data:`_FORCE_SCALE`) and optionally the mean wrist position; all
    hands, (n, k).

    Where the hand comes from and goes to tells an unplanned pause in the middle of a motion
    (it comes and goes along the same line) from the subgoal pause next to it; posture and
    force tell a pregrasp pause from the grasp pause at the same wrist pose. The absolute
    position is left out by default: object placement varies between demonstrations by as much
    as subgoals lie apart.
    """
    t = s.times
    sides = sorted(s.wrists)
    x = np.column_stack([s.wrists[side].positions for side in sides])

    def at(tq: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.column_stack([np.interp(tq, t, x[:, c]) for c in range(x.shape[1])])

    t_min = np.array([p.t_min for p in seg.points])
    t_max = np.array([p.t_max for p in seg.points])
    parts = [at(t_min) - at(t_min - _APPROACH_TIME), at(t_max + _APPROACH_TIME) - at(t_max)]
    extra = []
    for side in sorted(s.gloves):
        extra.append(_POSTURE_SCALE * s.gloves[side].positions)
    for side in sorted(s.forces):
        extra.append(_FORCE_SCALE * s.forces[side].forces)
    if use_position:
        extra.append(x)
    if extra:
        y = np.hstack(extra)
        rows = []
        for p in seg.points:
            sel = (t >= p.t_min - 1e-9) & (t <= p.t_max + 1e-9)
            rows.append(y[sel].mean(axis=0) if sel.any() else y[np.argmin(np.abs(t - p.t_avg))])
        parts.append(np.array(rows))
    return np.hstack(parts)


def _time_maps(ref: SyncedStreams, demo: SyncedStreams, rate: float):
    """Monotone time maps demo -> reference and reference -> demo from DTW of the wrists."""
    tr, xr = _wrist_features(ref, rate)
    td, xd = _wrist_features(demo, rate)
    if xr.shape[1] != xd.shape[1]:  # different hands tracked: fall back to normalised time

        def lin(a0: float, a1: float, b0: float, b1: float):
            return lambda t: b0 + (np.asarray(t) - a0) * (b1 - b0) / max(a1 - a0, 1e-12)

        return lin(td[0], td[-1], tr[0], tr[-1]), lin(tr[0], tr[-1], td[0], td[-1])
    ia, ib, _ = dtw_path(xr, xd)

    def mapping(src_idx, dst_idx, src_t, dst_t):
        # Mean destination time per source sample: monotone because the path is.
        cnt = np.bincount(src_idx, minlength=src_t.size)
        mean = np.bincount(src_idx, weights=dst_t[dst_idx], minlength=src_t.size) / cnt
        return lambda t: np.interp(t, src_t, mean)

    return mapping(ib, ia, td, tr), mapping(ia, ib, tr, td)


def _align(cost: NDArray[np.float64], gap: float) -> list[tuple[int, int]]:
    """Order-preserving alignment of two sequences (edit distance): minimise the sum of
    ``cost[i, j]`` (n, m) over matched pairs plus ``gap`` per unmatched entry."""
    n, m = cost.shape
    d = np.zeros((n + 1, m + 1))
    d[:, 0] = gap * np.arange(n + 1)
    d[0, :] = gap * np.arange(m + 1)
    for i in range(1, n + 1):  # n, m are numbers of pauses (a handful)
        for j in range(1, m + 1):
            d[i, j] = min(
                d[i - 1, j - 1] + cost[i - 1, j - 1], d[i - 1, j] + gap, d[i, j - 1] + gap
            )
    pairs = []
    i, j = n, m
    while i > 0 and j > 0:
        if np.isclose(d[i, j], d[i - 1, j - 1] + cost[i - 1, j - 1]):
            pairs.append((i - 1, j - 1))
            i, j = i - 1, j - 1
        elif np.isclose(d[i, j], d[i - 1, j] + gap):
            i -= 1
        else:
            j -= 1
    return pairs[::-1]


# --- evaluation against ground truth ------------------------------------------------------------


def _true_pauses(gt: Mapping[str, Any]) -> NDArray[np.float64]:
    """Centres (s) of the true pauses of a ``pbd.ground_truth`` record.

    Accepted forms of ``pauses`` (or ``pause_times``): a list of times, of ``[t_start, t_end]``
    pairs, or of mappings with ``t_start``/``t_end`` (or ``start``/``end``) or ``time``/``t``.
    """
    raw = gt.get("pauses", gt.get("pause_times", []))
    out = []
    for p in raw or []:
        if isinstance(p, Mapping):
            if "time" in p or "t" in p:
                out.append(float(p.get("time", p.get("t"))))
            else:
                a = p.get("t_start", p.get("start"))
                b = p.get("t_end", p.get("end"))
                out.append(0.5 * (float(a) + float(b)))
        elif isinstance(p, (list, tuple)):
            out.append(0.5 * (float(p[0]) + float(p[-1])))
        else:
            out.append(float(p))
    return np.sort(np.asarray(out, dtype=np.float64))


def _is_mistake(gt: Mapping[str, Any]) -> bool:
    m = gt.get("mistake", gt.get("mistakes"))
    return bool(m) and m not in ("none", "None")


def segmentation_scores(
    result: SegmentationResult,
    ground_truth: Mapping[str, Mapping[str, Any]],
    tolerance: float = 0.25,
) -> dict[str, Any]:
    """Detected pauses against the true ones (``pbd.ground_truth`` of synthetic demos).

    A detected point matches a true pause when its ``t_avg`` is within ``tolerance`` of the
    pause's centre (one-to-one, minimum total error by ``linear_sum_assignment``). Detected
    sources and sinks count only when they match a true pause (a teacher's rest at the start or
    end is a demonstration boundary, not a false pause); inserted ones never count.

    Parameters
    ----------
    result : SegmentationResult
    ground_truth : mapping of demo id to mapping
        ``pauses`` (see :func:`_true_pauses` for the accepted forms) and ``mistake`` (truthy for
        demos with a missing or extra pause).
    tolerance : float
        Match distance, s.

    Returns
    -------
    dict
        ``precision``, ``recall``, ``median_timing_error`` (s), ``n_true``, ``n_detected``,
        ``n_matched``, ``mistake_demos`` (ids), ``mistakes_rejected`` (fraction of mistake demos
        rejected), ``false_rejections`` (ids of rejected demos without a mistake), ``per_demo``.
    """
    n_true = n_det = n_match = 0
    errors: list[float] = []
    per_demo = {}
    mistake_ids, false_rej = [], []
    for d in result.demos:
        if d.demo_id not in ground_truth:
            continue
        gt = ground_truth[d.demo_id]
        truth = _true_pauses(gt)
        det = [p for p in d.points if p.detected]
        td = np.array([p.t_avg for p in det])
        matched: list[tuple[int, int]] = []
        if truth.size and td.size:
            cost = np.abs(td[:, None] - truth[None, :])
            # Pairs beyond the tolerance all cost the same large amount, so the assignment
            # maximises the number of matches first and minimises their error second.
            r, c = linear_sum_assignment(np.where(cost <= tolerance, cost, 1e6))
            matched = [(i, j) for i, j in zip(r, c, strict=True) if cost[i, j] <= tolerance]
        hit = {i for i, _ in matched}
        counted = sum(1 for i, p in enumerate(det) if p.kind == "pause" or i in hit)
        err = [abs(td[i] - truth[j]) for i, j in matched]
        n_true += truth.size
        n_det += counted
        n_match += len(matched)
        errors += err
        per_demo[d.demo_id] = {
            "n_true": int(truth.size),
            "n_detected": int(counted),
            "n_matched": len(matched),
            "accepted": d.accepted,
        }
        if _is_mistake(gt):
            mistake_ids.append(d.demo_id)
        elif not d.accepted:
            false_rej.append(d.demo_id)
    rejected = [i for i in mistake_ids if not result.demo(i).accepted]
    return {
        "precision": n_match / n_det if n_det else 1.0,
        "recall": n_match / n_true if n_true else 1.0,
        "median_timing_error": float(np.median(errors)) if errors else 0.0,
        "n_true": int(n_true),
        "n_detected": int(n_det),
        "n_matched": int(n_match),
        "mistake_demos": mistake_ids,
        "mistakes_rejected": len(rejected) / len(mistake_ids) if mistake_ids else 1.0,
        "false_rejections": false_rej,
        "per_demo": per_demo,
    }
