"""From raw per-channel samples to a checked :class:`Recording` (shared by both file formats).

Checks (DESIGN §8), in order, per stream:

1. time must strictly increase (a repeated or decreasing timestamp is an error naming the
   channel and the timestamp);
2. samples holding NaN/inf are dropped and recorded as ``Gap(..., reason="nan")``;
3. intervals between consecutive samples longer than the gap threshold (default: 3 times the
   stream's median sampling interval) are recorded as ``Gap(..., reason="dropout")``, and so are
   late starts / early ends relative to the whole recording (e.g. an object first seen after 1 s).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pbd.io._errors import RecordingError
from pbd.io._records import (
    MODALITIES,
    ForceStream,
    Gap,
    JointStream,
    PoseStream,
    Recording,
)

#: Role of a stream key prefix -> modality reported in ``missing_modalities``.
_MODALITY_OF = {"wrist": "wrist", "glove": "glove", "forces": "tactile", "object": "objects"}


@dataclass
class RawStream:
    """Samples of one stream before checking (times as absolute integer ns)."""

    key: str
    channel: str
    ns: NDArray[np.int64]
    values: dict[str, NDArray[np.float64]]
    labels: tuple[str, ...] = ()
    frame_id: str = "world"
    extra: dict[str, Any] = field(default_factory=dict)


def time_origin(streams: list[RawStream]) -> int:
    """Earliest sample time floored to a whole second, ns."""
    firsts = [int(s.ns.min()) for s in streams if s.ns.size]
    if not firsts:
        return 0
    return (min(firsts) // 1_000_000_000) * 1_000_000_000


def fmt_time(t: float) -> str:
    """``t=1.25 s``: a sample time for error messages (ns resolution, no trailing zeros)."""
    digits = f"{t:.9f}".rstrip("0")
    return f"t={digits}0 s" if digits.endswith(".") else f"t={digits} s"


def check_time_order(s: RawStream, origin: int, path: str) -> None:
    """Raise a RecordingError at the first non-increasing timestamp of ``s``."""
    d = np.diff(s.ns)
    bad = np.flatnonzero(d <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        t, t_prev = (s.ns[i] - origin) * 1e-9, (s.ns[i - 1] - origin) * 1e-9
        what = "repeated timestamp" if d[i - 1] == 0 else "time goes backwards"
        raise RecordingError(
            f"{what} (previous sample at {fmt_time(t_prev)}, sample {i})",
            file=path,
            where=f"channel {s.channel} at {fmt_time(t)}",
        )


def _runs(mask: NDArray[np.bool_]) -> NDArray[np.int64]:
    """Start/stop index pairs (k, 2) of the runs of True in ``mask`` (stop exclusive)."""
    m = np.concatenate([[False], mask, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(m))
    return edges.reshape(-1, 2)


def clean_stream(
    s: RawStream,
    origin: int,
    path: str,
    threshold: float | None,
    span: tuple[float, float],
) -> tuple[NDArray[np.float64], dict[str, NDArray[np.float64]], list[Gap]]:
    """Check one stream; return (times s, values without NaN rows, gaps)."""
    t_all = (s.ns - origin).astype(np.float64) * 1e-9
    finite = np.ones(t_all.shape[0], dtype=bool)
    for v in s.values.values():
        finite &= np.isfinite(v).reshape(v.shape[0], -1).all(axis=1)
    gaps: list[Gap] = []
    if not finite.all():
        if not finite.any():
            raise RecordingError(
                f"all {finite.size} samples are NaN", file=path, where=f"channel {s.channel}"
            )
        for a, b in _runs(~finite):
            t0 = t_all[a - 1] if a > 0 else t_all[a]
            t1 = t_all[b] if b < t_all.size else t_all[b - 1]
            gaps.append(Gap(s.channel, float(t0), float(t1), "nan"))
    t = t_all[finite]
    values = {k: v[finite] for k, v in s.values.items()}
    if "quats" in values:
        values["quats"] = _unit_quats(values["quats"], t, s.channel, path)
    if t.size > 1:
        dt = np.diff(t)
        thr = 3.0 * float(np.median(dt)) if threshold is None else threshold
        nan_spans = {(g.t_start, g.t_end) for g in gaps}
        for i in np.flatnonzero(dt > thr):
            g = (float(t[i]), float(t[i + 1]))
            if g not in nan_spans:
                gaps.append(Gap(s.channel, *g, "dropout"))
        if t[0] - span[0] > thr:
            gaps.append(Gap(s.channel, span[0], float(t[0]), "dropout"))
        if span[1] - t[-1] > thr:
            gaps.append(Gap(s.channel, float(t[-1]), span[1], "dropout"))
    return t, values, gaps


def _unit_quats(q: NDArray[np.float64], t: NDArray[np.float64], channel: str, path: str):
    n = np.linalg.norm(q, axis=1)
    bad = np.flatnonzero(np.abs(n - 1.0) > 1e-3)
    if bad.size:
        i = int(bad[0])
        raise RecordingError(
            f"orientation is not a unit quaternion (norm {n[i]:.6g})",
            file=path,
            where=f"channel {channel} at {fmt_time(float(t[i]))}",
        )
    return q / n[:, None]


def build_recording(
    path: str,
    raws: list[RawStream],
    *,
    metadata: dict[str, dict[str, Any]],
    attachments: dict[str, bytes],
    gap_threshold: float | None,
    source: str,
) -> Recording:
    """Check every raw stream and assemble the :class:`Recording`."""
    origin = time_origin(raws)
    for s in raws:
        check_time_order(s, origin, path)
    nonempty = [s for s in raws if s.ns.size]
    if not nonempty:
        raise RecordingError("no samples on any stream channel", file=path)
    span = (
        min(float(s.ns[0] - origin) * 1e-9 for s in nonempty),
        max(float(s.ns[-1] - origin) * 1e-9 for s in nonempty),
    )
    parts: dict[str, dict[str, Any]] = {"wrist": {}, "glove": {}, "forces": {}, "object": {}}
    gaps: list[Gap] = []
    for s in raws:
        if not s.ns.size:
            continue
        t, v, g = clean_stream(s, origin, path, gap_threshold, span)
        gaps.extend(g)
        kind, name = s.key.split("/", 1)
        if kind in ("wrist", "object"):
            stream: Any = PoseStream(t, v["positions"], v["quats"], s.frame_id, s.channel)
        elif kind == "glove":
            stream = JointStream(t, v["positions"], s.labels, s.channel)
        else:
            stream = ForceStream(t, v["forces"], s.labels, s.channel)
        parts[kind][name] = stream
    present = {_MODALITY_OF[k] for k, d in parts.items() if d}
    return Recording(
        path=path,
        time_origin_ns=origin,
        wrists=parts["wrist"],
        gloves=parts["glove"],
        forces=parts["forces"],
        objects=dict(sorted(parts["object"].items())),
        metadata=metadata,
        attachments=attachments,
        gaps=tuple(sorted(gaps, key=lambda g: (g.channel, g.t_start))),
        missing_modalities=tuple(m for m in MODALITIES if m not in present),
        source=source,
    )
