"""Reading pbd demonstration recordings (JSON messages, jsonschema schemas; DESIGN §4.1).

Validation strategy (fast enough for a 20 s demo in well under a second): every message is
decoded with ``json.loads`` and its fields are gathered into numpy arrays, which checks presence
and shape of every field in every message; the first and last message of each channel (and any
message whose fields cannot be gathered) are also validated against the channel's JSON Schema,
so an error names the offending field. Per-sample ``jsonschema`` validation would be ~100x slower.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from pbd.io._assemble import RawStream, build_recording, fmt_time
from pbd.io._errors import RecordingError
from pbd.io._mcapfile import CORRUPT_ERRORS, corrupt, open_mcap, read_attachments, read_metadata
from pbd.io._records import FINGERS, Recording
from pbd.io._schemas import SCHEMA_NAMES, validate_message
from pbd.io._writer import DEMO_CHANNELS

#: Stream key of each demonstration channel (the vision channel fans out to ``object/<id>``).
_KEY_OF = {
    "/tracker/left/wrist": "wrist/left",
    "/tracker/right/wrist": "wrist/right",
    "/glove/left/joints": "glove/left",
    "/glove/right/joints": "glove/right",
    "/tactile/left/forces": "forces/left",
    "/tactile/right/forces": "forces/right",
}


def read_recording(
    path: str | os.PathLike[str],
    *,
    require: Sequence[str] | None = None,
    topics: Sequence[str] | Mapping[str, Any] | None = None,
    gap_threshold: float | None = None,
) -> Recording:
    """Read and check a demonstration recording (pbd JSON MCAP or ROS 2 MCAP).

    Parameters
    ----------
    path : str or Path
    require : sequence of str, optional
        pbd files: topics that must be present; default all seven channels of DESIGN §4.1
        (:data:`DEMO_CHANNELS`). Pass ``()`` to accept any subset. ROS 2 files: mapped topics
        that must be present (default none beyond "at least one").
    topics : sequence of str or mapping, optional
        pbd files: read only these demonstration topics (default: all present). ROS 2 files: the
        topic-to-role table, required (see :func:`pbd.io.read_ros2_recording`).
    gap_threshold : float, optional
        Intervals without samples longer than this (s) are recorded as gaps; default 3 times the
        median sampling interval of each stream.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        Corrupt or truncated file, missing required channel (the message lists the channels the
        file has), unknown schema, schema-invalid message, time going backwards, all-NaN stream.
    """
    p = os.fspath(path)
    with open_mcap(p) as (reader, summary, profile):
        encodings = {ch.message_encoding for ch in summary.channels.values()}
        is_ros2 = profile == "ros2" or "cdr" in encodings
    if is_ros2:
        from pbd.io._ros2 import read_ros2_recording

        if not isinstance(topics, Mapping):
            raise RecordingError(
                "ROS 2 recording: pass a topics mapping (topic -> {role, side, ...})", file=p
            )
        return read_ros2_recording(p, topics, require=require, gap_threshold=gap_threshold)
    if isinstance(topics, Mapping):
        raise RecordingError(
            "topics mapping given but the file is a pbd JSON recording, not ROS 2", file=p
        )
    return _read_pbd(p, require, topics, gap_threshold)


def _read_pbd(
    path: str,
    require: Sequence[str] | None,
    topics: Sequence[str] | None,
    gap_threshold: float | None,
) -> Recording:
    with open_mcap(path) as (reader, summary, _profile):
        have: dict[str, str] = {}
        for ch in summary.channels.values():
            schema = summary.schemas.get(ch.schema_id)
            name = schema.name if schema is not None else "<none>"
            if name not in SCHEMA_NAMES or schema is None or schema.encoding != "jsonschema":
                enc = "" if schema is None else f" (encoding {schema.encoding!r})"
                raise RecordingError(
                    f"unknown schema {name!r}{enc}; known: {', '.join(SCHEMA_NAMES)}",
                    file=path,
                    where=f"channel {ch.topic}",
                )
            if ch.topic in DEMO_CHANNELS and name != DEMO_CHANNELS[ch.topic]:
                raise RecordingError(
                    f"schema {name!r}, expected {DEMO_CHANNELS[ch.topic]!r}",
                    file=path,
                    where=f"channel {ch.topic}",
                )
            if ch.message_encoding != "json":
                raise RecordingError(
                    f"message encoding {ch.message_encoding!r}, expected 'json'",
                    file=path,
                    where=f"channel {ch.topic}",
                )
            have[ch.topic] = name
        req = tuple(DEMO_CHANNELS) if require is None else tuple(require)
        missing = [t for t in req if t not in have]
        if missing:
            listing = ", ".join(f"{t} ({s})" for t, s in sorted(have.items())) or "none"
            raise RecordingError(
                f"missing channel(s) {', '.join(missing)}; the file has: {listing}", file=path
            )
        if topics is None:
            selected = [t for t in DEMO_CHANNELS if t in have]
        else:
            unknown = [t for t in topics if t not in DEMO_CHANNELS]
            if unknown:
                raise RecordingError(
                    f"not demonstration topics: {', '.join(unknown)} "
                    f"(known: {', '.join(DEMO_CHANNELS)})",
                    file=path,
                )
            selected = [t for t in DEMO_CHANNELS if t in have and (t in topics or t in req)]
        data: dict[str, list[bytes]] = {t: [] for t in selected}
        try:
            for _schema, ch, msg in reader.iter_messages(topics=selected, log_time_order=False):
                data[ch.topic].append(msg.data)
        except CORRUPT_ERRORS as exc:
            raise corrupt(path, exc) from exc
        metadata = read_metadata(reader, path)
        attachments = read_attachments(reader, path)
    raws: list[RawStream] = []
    for topic in selected:
        if not data[topic]:
            if topic in req:
                raise RecordingError(
                    "required channel has no messages", file=path, where=f"channel {topic}"
                )
            continue
        raws.extend(_decode_channel(path, topic, have[topic], data[topic]))
    return build_recording(
        path,
        raws,
        metadata=metadata,
        attachments=attachments,
        gap_threshold=gap_threshold,
        source="pbd",
    )


def _decode_channel(path: str, topic: str, schema: str, blobs: list[bytes]) -> list[RawStream]:
    where = f"channel {topic}"
    msgs: list[Any] = []
    for i, b in enumerate(blobs):
        try:
            msgs.append(json.loads(b))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise RecordingError(
                f"message {i} is not JSON ({exc})", file=path, where=where
            ) from exc
    for i in {0, len(msgs) - 1}:
        _validate(path, topic, schema, msgs, i)
    gather = _GATHER[schema]
    try:
        return gather(topic, msgs)
    except (KeyError, TypeError, ValueError, IndexError):
        pass
    # Locate the first message that cannot be gathered and report it precisely.
    for i in range(len(msgs)):
        _validate(path, topic, schema, msgs, i)
        try:
            gather(topic, [msgs[0], msgs[i]] if i else [msgs[0]])
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise RecordingError(
                f"message {i} is malformed ({type(exc).__name__}: {exc})",
                file=path,
                where=f"{where} at {_stamp_text(msgs[i])}",
            ) from exc
    raise RecordingError(
        "messages disagree in shape (names/fingers change)", file=path, where=where
    )


def _stamp_text(msg: Any) -> str:
    try:
        ts = msg["timestamp"]
        return fmt_time(ts["sec"] + ts["nsec"] * 1e-9)
    except (KeyError, TypeError):
        return "unknown time"


def _validate(path: str, topic: str, schema: str, msgs: list[Any], i: int) -> None:
    err = validate_message(schema, msgs[i])
    if err is not None:
        raise RecordingError(
            f"message {i} does not match schema {schema}: {err}",
            file=path,
            where=f"channel {topic} at {_stamp_text(msgs[i])}",
        )


def _ns(stamps: list[dict[str, int]]) -> np.ndarray:
    sec = np.array([s["sec"] for s in stamps], dtype=np.int64)
    nsec = np.array([s["nsec"] for s in stamps], dtype=np.int64)
    return sec * 1_000_000_000 + nsec


def _xyz(v: dict[str, float]) -> tuple[float, float, float]:
    return (v["x"], v["y"], v["z"])


def _xyzw(v: dict[str, float]) -> tuple[float, float, float, float]:
    return (v["x"], v["y"], v["z"], v["w"])


def _float_rows(rows: list[Any], k: int) -> np.ndarray:
    # None (JSON null) becomes NaN and is dropped as a NaN sample later.
    a = np.array(rows, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != k:
        raise ValueError(f"expected rows of {k} values, got array of shape {a.shape}")
    return a


def _gather_pose(topic: str, msgs: list[Any]) -> list[RawStream]:
    frame = msgs[0]["frame_id"]
    if any(m["frame_id"] != frame for m in msgs):
        raise ValueError("frame_id changes within the channel")
    pos = _float_rows([_xyz(m["pose"]["position"]) for m in msgs], 3)
    quat = _float_rows([_xyzw(m["pose"]["orientation"]) for m in msgs], 4)
    ns = _ns([m["timestamp"] for m in msgs])
    return [RawStream(_KEY_OF[topic], topic, ns, {"positions": pos, "quats": quat}, (), frame)]


def _gather_joints(topic: str, msgs: list[Any]) -> list[RawStream]:
    names = tuple(msgs[0]["names"])
    if any(tuple(m["names"]) != names for m in msgs):
        raise ValueError("joint names change within the channel")
    pos = _float_rows([m["positions"] for m in msgs], len(names))
    ns = _ns([m["timestamp"] for m in msgs])
    return [RawStream(_KEY_OF[topic], topic, ns, {"positions": pos}, names)]


def _gather_forces(topic: str, msgs: list[Any]) -> list[RawStream]:
    fingers = tuple(msgs[0]["fingers"])
    if fingers != tuple(f for f in FINGERS if f in fingers):
        raise ValueError(f"fingers {list(fingers)} are not a subset of {list(FINGERS)} in order")
    if any(tuple(m["fingers"]) != fingers for m in msgs):
        raise ValueError("fingers change within the channel")
    f = _float_rows([m["forces"] for m in msgs], len(fingers))
    ns = _ns([m["timestamp"] for m in msgs])
    return [RawStream(_KEY_OF[topic], topic, ns, {"forces": f}, fingers)]


def _gather_transforms(topic: str, msgs: list[Any]) -> list[RawStream]:
    tfs = [tf for m in msgs for tf in m["transforms"]]
    child = np.array([tf["child_frame_id"] for tf in tfs], dtype=object)
    parent = [tf["parent_frame_id"] for tf in tfs]
    ns = _ns([tf["timestamp"] for tf in tfs])
    pos = _float_rows([_xyz(tf["translation"]) for tf in tfs], 3)
    quat = _float_rows([_xyzw(tf["rotation"]) for tf in tfs], 4)
    out = []
    for oid in sorted(set(child.tolist())):
        idx = np.flatnonzero(child == oid)
        parents = {parent[i] for i in idx}
        if len(parents) != 1:
            raise ValueError(f"object {oid} has several parent frames {sorted(parents)}")
        out.append(
            RawStream(
                f"object/{oid}",
                f"{topic}[{oid}]",
                ns[idx],
                {"positions": pos[idx], "quats": quat[idx]},
                (),
                parents.pop(),
            )
        )
    return out


_GATHER: dict[str, Callable[[str, list[Any]], list[RawStream]]] = {
    "foxglove.PoseInFrame": _gather_pose,
    "pbd.JointAngles": _gather_joints,
    "pbd.FingertipForces": _gather_forces,
    "foxglove.FrameTransforms": _gather_transforms,
}
