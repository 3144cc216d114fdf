"""Reading ROS 2 MCAP recordings into the same :class:`Recording` as pbd files (DESIGN §4.1).

Messages are CDR-decoded with ``mcap_ros2.decoder.DecoderFactory``; sample times are the message
header stamps. A *topics table* (the ``topics:`` entry of a task file) maps each ROS topic to one
role, or to a list of roles when one topic carries several (e.g. ``/tf`` with wrists and objects):

=========  ========================================  =========================================
role       message types                             keys (besides ``role``)
=========  ========================================  =========================================
wrist      ``geometry_msgs/msg/PoseStamped``,        ``side`` (left/right, required);
           ``tf2_msgs/msg/TFMessage``                ``child_frame`` (required for TFMessage:
                                                     the wrist's TF child frame id)
glove      ``sensor_msgs/msg/JointState``            ``side`` (required); ``joints`` (optional
                                                     list of joint names to keep, in order;
                                                     default all, as published)
forces     ``geometry_msgs/msg/WrenchStamped``       ``side``, ``finger`` (thumb, index, middle,
                                                     ring, little; required). The fingertip
                                                     force is the norm of ``wrench.force``.
objects    ``tf2_msgs/msg/TFMessage``,               TFMessage: ``frames`` (optional list of
           ``geometry_msgs/msg/PoseStamped``         child frame ids = object ids; default all
                                                     child frames not used as wrists).
                                                     PoseStamped: ``object`` (required id)
=========  ========================================  =========================================

Example::

    topics:
      /vrpn/right_hand/pose: {role: wrist, side: right}
      /glove/left/joint_states: {role: glove, side: left}
      /ft/right/index: {role: forces, side: right, finger: index}
      /tf: [{role: objects, frames: [bottle, cup]}, {role: wrist, side: left, child_frame: l_wrist}]

Tactile channels of one hand (one WrenchStamped topic per finger) are merged into one
:class:`ForceStream` on the union of their sample times (linear interpolation inside their
common span); its ``fingers`` are the mapped fingers only.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from mcap_ros2.decoder import DecoderFactory

from pbd.io._assemble import RawStream, build_recording, check_time_order, time_origin
from pbd.io._errors import RecordingError
from pbd.io._mcapfile import CORRUPT_ERRORS, corrupt, open_mcap, read_attachments, read_metadata
from pbd.io._records import FINGERS, SIDES, Recording

ROLES: dict[str, tuple[str, ...]] = {
    "wrist": ("geometry_msgs/msg/PoseStamped", "tf2_msgs/msg/TFMessage"),
    "glove": ("sensor_msgs/msg/JointState",),
    "forces": ("geometry_msgs/msg/WrenchStamped",),
    "objects": ("tf2_msgs/msg/TFMessage", "geometry_msgs/msg/PoseStamped"),
}
_KEYS: dict[str, dict[str, bool]] = {  # key -> required
    "wrist": {"role": True, "side": True, "child_frame": False},
    "glove": {"role": True, "side": True, "joints": False},
    "forces": {"role": True, "side": True, "finger": True},
    "objects": {"role": True, "frames": False, "object": False},
}


def _norm_type(name: str) -> str:
    """``geometry_msgs/PoseStamped`` (ROS 1 style) -> ``geometry_msgs/msg/PoseStamped``."""
    parts = name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name


def validate_topics(topics: Mapping[str, Any], file: str | None = None) -> dict[str, list[dict]]:
    """Check a topics table and return it as topic -> list of role dicts.

    Raises
    ------
    RecordingError
        Naming the offending entry as ``topics["/x"].key`` (unknown role or key, missing or bad
        value, a role/side/finger assigned twice).
    """
    if not isinstance(topics, Mapping) or not topics:
        raise RecordingError("topics must be a non-empty mapping topic -> role entry", file=file)
    out: dict[str, list[dict]] = {}
    seen: dict[tuple, str] = {}
    for topic, entry in topics.items():
        entries = list(entry) if isinstance(entry, list | tuple) else [entry]
        out[topic] = []
        for j, e in enumerate(entries):
            where = f"topics[{topic!r}]" + (f"[{j}]" if len(entries) > 1 else "")
            if not isinstance(e, Mapping):
                raise RecordingError(
                    "entry must be a mapping with a 'role'", file=file, where=where
                )
            role = e.get("role")
            if role not in ROLES:
                raise RecordingError(
                    f"role {role!r} is not one of {sorted(ROLES)}", file=file, where=f"{where}.role"
                )
            spec = _KEYS[role]
            for k in e:
                if k not in spec:
                    raise RecordingError(
                        f"unknown key for role {role} (allowed: {', '.join(spec)})",
                        file=file,
                        where=f"{where}.{k}",
                    )
            for k, req in spec.items():
                if req and k not in e:
                    raise RecordingError(f"role {role} needs '{k}'", file=file, where=where)
            if "side" in e and e["side"] not in SIDES:
                raise RecordingError(
                    f"side {e['side']!r} is not one of {SIDES}", file=file, where=f"{where}.side"
                )
            if "finger" in e and e["finger"] not in FINGERS:
                raise RecordingError(
                    f"finger {e['finger']!r} is not one of {FINGERS}",
                    file=file,
                    where=f"{where}.finger",
                )
            for k in ("joints", "frames"):
                if k in e and (
                    not isinstance(e[k], list | tuple) or not all(isinstance(x, str) for x in e[k])
                ):
                    raise RecordingError("must be a list of names", file=file, where=f"{where}.{k}")
            for k in ("child_frame", "object"):
                if k in e and not (isinstance(e[k], str) and e[k]):
                    raise RecordingError(
                        "must be a non-empty name", file=file, where=f"{where}.{k}"
                    )
            if role == "wrist":
                ident: tuple = ("wrist", e["side"])
            elif role == "glove":
                ident = ("glove", e["side"])
            elif role == "forces":
                ident = ("forces", e["side"], e["finger"])
            else:
                ident = ("objects", topic, e.get("object"))
            if ident in seen:
                raise RecordingError(
                    f"{'/'.join(map(str, ident))} is already mapped by topics[{seen[ident]!r}]",
                    file=file,
                    where=where,
                )
            seen[ident] = topic
            out[topic].append(dict(e))
    return out


def read_ros2_recording(
    path: str | os.PathLike[str],
    topics: Mapping[str, Any],
    *,
    require: Sequence[str] | None = None,
    gap_threshold: float | None = None,
) -> Recording:
    """Read a ROS 2 MCAP through a topics table (see the module docstring).

    Parameters
    ----------
    path : str or Path
    topics : mapping
        ROS topic -> role entry (or list of role entries).
    require : sequence of str, optional
        Mapped topics that must be in the file; by default any subset will do as long as at
        least one mapped topic is present.
    gap_threshold : float, optional
        As in :func:`pbd.io.read_recording`.

    Returns
    -------
    Recording
        ``source == "ros2"``; ``missing_modalities`` lists what the mapped topics do not provide.
    """
    p = os.fspath(path)
    table = validate_topics(topics, file=p)
    with open_mcap(p, decoder_factories=(DecoderFactory(),)) as (reader, summary, _profile):
        have = {}
        for ch in summary.channels.values():
            schema = summary.schemas.get(ch.schema_id)
            have[ch.topic] = schema.name if schema is not None else "<none>"
        present = [t for t in table if t in have]
        listing = ", ".join(f"{t} ({s})" for t, s in sorted(have.items()))
        if not present:
            raise RecordingError(
                f"none of the mapped topics ({', '.join(table)}) is in the file; it has: {listing}",
                file=p,
            )
        missing = [t for t in (require or ()) if t not in have]
        if missing:
            raise RecordingError(
                f"missing topic(s) {', '.join(missing)}; the file has: {listing}", file=p
            )
        for t in present:
            typ = _norm_type(have[t])
            for e in table[t]:
                if typ not in ROLES[e["role"]]:
                    raise RecordingError(
                        f"message type {have[t]!r} cannot carry role {e['role']} "
                        f"(expected {' or '.join(ROLES[e['role']])})",
                        file=p,
                        where=f"channel {t}",
                    )
                if (
                    typ == "tf2_msgs/msg/TFMessage"
                    and e["role"] == "wrist"
                    and "child_frame" not in e
                ):
                    raise RecordingError(
                        "a wrist on a TFMessage topic needs 'child_frame'",
                        file=p,
                        where=f"topics[{t!r}]",
                    )
                if (
                    typ == "geometry_msgs/msg/PoseStamped"
                    and e["role"] == "objects"
                    and "object" not in e
                ):
                    raise RecordingError(
                        "objects on a PoseStamped topic need 'object' (the object id)",
                        file=p,
                        where=f"topics[{t!r}]",
                    )
        msgs: dict[str, list[Any]] = {t: [] for t in present}
        try:
            for _s, ch, _m, dec in reader.iter_decoded_messages(
                topics=present, log_time_order=False
            ):
                msgs[ch.topic].append(dec)
        except CORRUPT_ERRORS as exc:
            raise corrupt(p, exc) from exc
        metadata = read_metadata(reader, p)
        attachments = read_attachments(reader, p)
    raws: list[RawStream] = []
    forces: dict[str, list[tuple[str, RawStream]]] = {}
    for t in present:
        typ = _norm_type(have[t])
        for e in table[t]:
            try:
                got = _extract(t, typ, e, msgs[t], table[t])
            except (AttributeError, TypeError, ValueError) as exc:
                raise RecordingError(
                    f"cannot read {have[t]} as {e['role']} ({exc})", file=p, where=f"channel {t}"
                ) from exc
            if e["role"] == "forces":
                forces.setdefault(e["side"], []).append((e["finger"], got[0]))
            else:
                raws.extend(got)
    raws.extend(_merge_forces(side, parts, p) for side, parts in forces.items())
    return build_recording(
        p,
        raws,
        metadata=metadata,
        attachments=attachments,
        gap_threshold=gap_threshold,
        source="ros2",
    )


def _ns_of(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _extract(
    topic: str, typ: str, e: dict, msgs: list[Any], entries: list[dict]
) -> list[RawStream]:
    role = e["role"]
    if typ == "geometry_msgs/msg/PoseStamped":
        ns = np.array([_ns_of(m.header.stamp) for m in msgs], dtype=np.int64)
        pos = np.array([(m.pose.position.x, m.pose.position.y, m.pose.position.z) for m in msgs])
        o = [m.pose.orientation for m in msgs]
        quat = np.array([(q.x, q.y, q.z, q.w) for q in o])
        frame = msgs[0].header.frame_id if msgs else "world"
        key = f"wrist/{e['side']}" if role == "wrist" else f"object/{e['object']}"
        vals = {"positions": pos.reshape(-1, 3), "quats": quat.reshape(-1, 4)}
        return [RawStream(key, topic, ns, vals, (), frame)]
    if typ == "sensor_msgs/msg/JointState":
        names = tuple(msgs[0].name) if msgs else ()
        want = tuple(e.get("joints", names))
        idx = []
        for n in want:
            if n not in names:
                raise ValueError(f"joint {n!r} not published (published: {', '.join(names)})")
            idx.append(names.index(n))
        for m in msgs:
            if tuple(m.name) != names:
                raise ValueError(f"joint names change at stamp {_ns_of(m.header.stamp)} ns")
        ns = np.array([_ns_of(m.header.stamp) for m in msgs], dtype=np.int64)
        pos = np.array([m.position for m in msgs], dtype=np.float64).reshape(len(msgs), -1)
        return [RawStream(f"glove/{e['side']}", topic, ns, {"positions": pos[:, idx]}, want)]
    if typ == "geometry_msgs/msg/WrenchStamped":
        ns = np.array([_ns_of(m.header.stamp) for m in msgs], dtype=np.int64)
        f = np.array([(m.wrench.force.x, m.wrench.force.y, m.wrench.force.z) for m in msgs])
        mag = np.linalg.norm(f.reshape(-1, 3), axis=1)[:, None]
        return [RawStream(f"forces/{e['side']}", topic, ns, {"forces": mag}, (e["finger"],))]
    # tf2_msgs/msg/TFMessage
    tfs = [tf for m in msgs for tf in m.transforms]
    child = np.array([tf.child_frame_id for tf in tfs], dtype=object)
    if role == "wrist":
        frames = [e["child_frame"]]
        keys = [f"wrist/{e['side']}"]
    else:
        wrists = {x["child_frame"] for x in entries if x["role"] == "wrist"}
        frames = list(e["frames"]) if "frames" in e else sorted(set(child.tolist()) - wrists)
        keys = [f"object/{f}" for f in frames]
    out = []
    for frame, key in zip(frames, keys, strict=True):
        sel = [tfs[i] for i in np.flatnonzero(child == frame)]
        ns = np.array([_ns_of(tf.header.stamp) for tf in sel], dtype=np.int64)
        tr = np.array(
            [
                (x.transform.translation.x, x.transform.translation.y, x.transform.translation.z)
                for x in sel
            ]
        ).reshape(-1, 3)
        rot = np.array(
            [
                (
                    x.transform.rotation.x,
                    x.transform.rotation.y,
                    x.transform.rotation.z,
                    x.transform.rotation.w,
                )
                for x in sel
            ]
        ).reshape(-1, 4)
        parents = {x.header.frame_id for x in sel}
        if len(parents) > 1:
            raise ValueError(f"frame {frame} has several parents {sorted(parents)}")
        parent = parents.pop() if parents else "world"
        out.append(
            RawStream(key, f"{topic}[{frame}]", ns, {"positions": tr, "quats": rot}, (), parent)
        )
    return out


def _merge_forces(side: str, parts: list[tuple[str, RawStream]], path: str) -> RawStream:
    """One force stream per hand from per-finger topics (union of times within their overlap)."""
    parts = sorted(parts, key=lambda fr: FINGERS.index(fr[0]))
    channel = ",".join(r.channel for _, r in parts)
    origin = time_origin([r for _, r in parts])
    for _, r in parts:
        check_time_order(r, origin, path)
    nonempty = [r for _, r in parts if r.ns.size]
    if len(nonempty) < len(parts):
        ns = np.zeros(0, dtype=np.int64)
        return RawStream(
            f"forces/{side}",
            channel,
            ns,
            {"forces": np.zeros((0, len(parts)))},
            tuple(f for f, _ in parts),
        )
    if all(np.array_equal(r.ns, nonempty[0].ns) for r in nonempty):
        ns = nonempty[0].ns
        f = np.hstack([r.values["forces"] for r in nonempty])
    else:
        lo = max(int(r.ns[0]) for r in nonempty)
        hi = min(int(r.ns[-1]) for r in nonempty)
        ns = np.unique(np.concatenate([r.ns for r in nonempty]))
        ns = ns[(ns >= lo) & (ns <= hi)]
        tq = (ns - origin) * 1e-9
        f = np.column_stack(
            [np.interp(tq, (r.ns - origin) * 1e-9, r.values["forces"][:, 0]) for r in nonempty]
        )
    return RawStream(f"forces/{side}", channel, ns, {"forces": f}, tuple(fr for fr, _ in parts))
