"""Put every stream of a recording on one clock (DESIGN §4.2) and derive velocities.

Choices (the thesis resamples its sensor streams but gives no details, §4.1.2):

* The clock is uniform at ``rate`` over the span of the wrist streams (earliest wrist sample to
  latest): the hand trackers define the demonstration, so an object that vision sees late or
  loses early does not cut the demonstration short. Without wrist streams the clock spans the
  union of all streams. Its first tick is snapped up to a multiple of ``1 / rate`` so clocks of
  demonstrations agree.
* A stream holds its first / last value at ticks before it starts / after it ends. Like a gap
  between samples (below), such a stretch longer than the stream's ``max_gap`` makes those
  ticks not valid and is listed as a gap with reason ``"outside stream"``; a shorter one (a
  15 Hz stream whose last sample is a few ms before the wrists' last) is bridged silently.
* Positions, joint angles and forces are interpolated linearly, orientations by slerp.
* A clock tick between two raw samples further apart than the stream's ``max_gap`` is *not
  valid*: the value there is still interpolated across the gap (so downstream arrays have no
  holes) but ``valid[key]`` is False and the gap is listed. Default ``max_gap``: 0.3 s for
  vision (objects), 0.05 s for the 100 Hz wrist/glove/tactile streams; a sensor dropout up to
  that length is bridged silently.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from pbd.io._errors import RecordingError
from pbd.io._records import (
    ForceStream,
    Gap,
    JointStream,
    PoseStream,
    Recording,
    SyncedStreams,
)
from pbd.spatial import slerp

#: Default longest bridged gap per stream kind (prefix of the stream key), s.
DEFAULT_MAX_GAP: dict[str, float] = {"object": 0.3, "wrist": 0.05, "glove": 0.05, "forces": 0.05}


def _max_gap_for(key: str, max_gap: float | Mapping[str, float] | None) -> float:
    if max_gap is None:
        return DEFAULT_MAX_GAP[key.split("/", 1)[0]]
    if isinstance(max_gap, Mapping):
        if key in max_gap:
            return float(max_gap[key])
        kind = key.split("/", 1)[0]
        return float(max_gap.get(kind, DEFAULT_MAX_GAP[kind]))
    return float(max_gap)


def _brackets(t: NDArray[np.float64], tq: NDArray[np.float64]):
    """Indices ``i0, i1`` (m,) of the raw samples around each query and the weight of ``i1``."""
    if t.size == 1:
        z = np.zeros(tq.shape, dtype=np.int64)
        return z, z, np.zeros(tq.shape)
    i1 = np.clip(np.searchsorted(t, tq, side="right"), 1, t.size - 1)
    i0 = i1 - 1
    w = np.clip((tq - t[i0]) / (t[i1] - t[i0]), 0.0, 1.0)
    return i0, i1, w


def _lerp(v: NDArray[np.float64], i0, i1, w) -> NDArray[np.float64]:
    return v[i0] * (1.0 - w)[:, None] + v[i1] * w[:, None]


def resample(
    recording: Recording,
    rate: float = 100.0,
    *,
    max_gap: float | Mapping[str, float] | None = None,
) -> SyncedStreams:
    """Resample all streams of ``recording`` to one uniform clock.

    Parameters
    ----------
    recording : Recording
    rate : float
        Clock rate, Hz.
    max_gap : float or mapping, optional
        Longest interval between raw samples that is bridged without flagging, s: one value for
        all streams, or a mapping by stream key (``"object/bottle"``) or kind (``"object"``,
        ``"wrist"``, ``"glove"``, ``"forces"``); missing entries use :data:`DEFAULT_MAX_GAP`.

    Returns
    -------
    SyncedStreams

    Raises
    ------
    RecordingError
        If the clock span (see the module docstring) holds no tick of the clock.
    """
    if not rate > 0:
        raise ValueError(f"rate must be positive, got {rate}")
    streams = recording.streams()
    if not streams:
        raise RecordingError("recording has no streams to resample", file=recording.path)
    # The wrists define the demonstration (module docstring); without them, every stream does.
    span = [s for k, s in streams.items() if k.startswith("wrist/")] or list(streams.values())
    lo = min(float(s.times[0]) for s in span)
    hi = max(float(s.times[-1]) for s in span)
    # Snap to the grid k / rate; the tolerance keeps ticks that float rounding put a hair off.
    k0 = int(np.ceil(lo * rate - 1e-6))
    k1 = int(np.floor(hi * rate + 1e-6))
    if k1 < k0:
        spans = ", ".join(
            f"{k} [{s.times[0]:.3f}, {s.times[-1]:.3f}] s" for k, s in streams.items()
        )
        raise RecordingError(
            f"streams span no tick of the {rate:g} Hz clock: {spans}", file=recording.path
        )
    tq = np.arange(k0, k1 + 1, dtype=np.float64) / rate
    tq[0], tq[-1] = max(tq[0], lo), min(tq[-1], hi)
    out: dict[str, dict] = {"wrist": {}, "glove": {}, "forces": {}, "object": {}}
    valid: dict[str, NDArray[np.bool_]] = {}
    gaps: list[Gap] = []
    for key, s in streams.items():
        i0, i1, w = _brackets(s.times, tq)
        dt = s.times[i1] - s.times[i0]
        on_sample = (w <= 1e-9) | (w >= 1.0 - 1e-9)
        mg = _max_gap_for(key, max_gap)
        before, after = tq < s.times[0] - 1e-9, tq > s.times[-1] + 1e-9
        # An open-ended stretch is flagged as a whole, like a gap between samples.
        before &= float(s.times[0]) - float(tq[0]) > mg + 1e-9
        after &= float(tq[-1]) - float(s.times[-1]) > mg + 1e-9
        inside = ~(before | after)
        bridged = (dt <= mg + 1e-9) | on_sample
        ok = bridged & inside
        ok.setflags(write=False)
        valid[key] = ok
        kind, name = key.split("/", 1)
        if before.any():
            gaps.append(Gap(s.channel, float(tq[0]), float(s.times[0]), "outside stream"))
        for a, b in _false_runs(bridged | ~inside):
            g0, g1 = float(s.times[i0[a]]), float(s.times[i1[b - 1]])
            reason = "nan" if _has_nan_gap(recording, s.channel, g0, g1) else "dropout"
            gaps.append(Gap(s.channel, g0, g1, reason))
        if after.any():
            gaps.append(Gap(s.channel, float(s.times[-1]), float(tq[-1]), "outside stream"))
        if isinstance(s, PoseStream):
            new: object = PoseStream(
                tq,
                _lerp(s.positions, i0, i1, w),
                slerp(s.times, s.quats, tq),
                s.frame_id,
                s.channel,
            )
        elif isinstance(s, JointStream):
            new = JointStream(tq, _lerp(s.positions, i0, i1, w), s.names, s.channel)
        else:
            assert isinstance(s, ForceStream)
            new = ForceStream(tq, _lerp(s.forces, i0, i1, w), s.fingers, s.channel)
        out[kind][name] = new
    tq.setflags(write=False)
    return SyncedStreams(
        times=tq,
        rate=float(rate),
        time_origin_ns=recording.time_origin_ns,
        wrists=out["wrist"],
        gloves=out["glove"],
        forces=out["forces"],
        objects=out["object"],
        valid=valid,
        gaps=tuple(gaps),
        metadata=recording.metadata,
        attachments=recording.attachments,
        missing_modalities=recording.missing_modalities,
        source=recording.source,
        path=recording.path,
    )


def _has_nan_gap(rec: Recording, channel: str, t0: float, t1: float) -> bool:
    return any(
        g.channel == channel and g.reason == "nan" and g.t_start < t1 and g.t_end > t0
        for g in rec.gaps
    )


def _false_runs(ok: NDArray[np.bool_]) -> NDArray[np.int64]:
    m = np.concatenate([[0], (~ok).astype(np.int8), [0]])
    return np.flatnonzero(np.diff(m)).reshape(-1, 2)


def stream_velocities(synced: SyncedStreams) -> dict[str, NDArray[np.float64]]:
    """Time derivatives of every synchronized stream (central differences, one-sided at ends).

    Returns
    -------
    dict of str to ndarray
        By stream key: ``wrist/<side>`` and ``object/<id>`` (m, 6) linear velocity (m/s) then
        angular velocity in the world frame (rad/s); ``glove/<side>`` (m, k) rad/s;
        ``forces/<side>`` (m, k) N/s. These feed the pause test of §4.1.3, Eq. 4.1.
    """
    t = synced.times
    out: dict[str, NDArray[np.float64]] = {}
    for key, s in synced.streams().items():
        if isinstance(s, PoseStream):
            out[key] = np.hstack([_gradient(s.positions, t), _angular_velocity(s.quats, t)])
        elif isinstance(s, JointStream):
            out[key] = _gradient(s.positions, t)
        else:
            out[key] = _gradient(s.forces, t)
    return out


def _gradient(v: NDArray[np.float64], t: NDArray[np.float64]) -> NDArray[np.float64]:
    if t.size < 2:
        return np.zeros_like(v)
    return np.gradient(v, t, axis=0)


def _angular_velocity(q: NDArray[np.float64], t: NDArray[np.float64]) -> NDArray[np.float64]:
    if t.size < 2:
        return np.zeros((t.size, 3))
    r = Rotation.from_quat(q)
    lo = np.r_[0, np.arange(t.size - 2), t.size - 2]
    hi = np.r_[1, np.arange(2, t.size), t.size - 1]
    # World-frame angular velocity: rotation vector of R(hi) R(lo)^-1 over the time between them.
    dr = (r[hi] * r[lo].inv()).as_rotvec()
    return dr / (t[hi] - t[lo])[:, None]
