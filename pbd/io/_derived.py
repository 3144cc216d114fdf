"""Derived demonstration streams (DESIGN §4.2): synchronized streams plus what ingest adds.

``results/<task>/ingest/<demo>.mcap`` holds, all on the common clock of :func:`resample`:

=================================  ===========================  ===============================
topic                              schema                       content
=================================  ===========================  ===============================
``/synced/<side>/wrist``           ``foxglove.PoseInFrame``     resampled wrist pose
``/synced/<side>/joints``          ``pbd.JointAngles``          resampled 20 finger joints
``/synced/<side>/forces``          ``pbd.FingertipForces``      resampled fingertip forces
``/synced/objects``                ``foxglove.FrameTransforms`` resampled object poses
``/synced/valid``                  ``pbd.StreamValidity``       gap masks per stream key
``/derived/fingertips``            ``foxglove.FrameTransforms`` fingertip poses (hand FK)
``/derived/contacts``              ``pbd.Contacts``             contact pairs per step (§4.1.2)
``/derived/<side>/grasp``          ``pbd.GraspClass``           grasp class per hand per step
``/derived/velocity/<stream key>`` ``pbd.Velocity``             velocity of each stream
=================================  ===========================  ===============================

plus metadata ``pbd.derived`` (rate, time origin, source file, gaps, stream channels and frames)
and the source's metadata (``pbd.demo``, ``pbd.ground_truth``) and attachments (``scene.yaml``).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.io._errors import RecordingError
from pbd.io._mcapfile import CORRUPT_ERRORS, corrupt, open_mcap, read_attachments, read_metadata
from pbd.io._reader import _float_rows, _ns, _xyz, _xyzw
from pbd.io._records import ForceStream, Gap, JointStream, PoseStream, SyncedStreams
from pbd.io._schemas import validate_message
from pbd.io._writer import (
    JsonMcapWriter,
    ns_from_seconds,
)
from pbd.spatial import check_transform, pq_from_transform, transform_from_pq


@dataclass(frozen=True)
class Contacts:
    """Contact pairs ``(o1, p1, n1, o2, p2, n2, dx)`` of a derived stream (§4.1.2), flat.

    Attributes
    ----------
    step : ndarray of int, shape (k,)
        Index into the clock of each pair (non-decreasing).
    o1, o2 : tuple of str, length k
        The two bodies (object ids, fingertip or hand link frames).
    p1, n1, p2, n2 : ndarray, shape (k, 3)
        Closest points (m) and unit normals on o1 and o2, world frame.
    dx : ndarray, shape (k,)
        Distance between p1 and p2, m.
    """

    step: NDArray[np.int64]
    o1: tuple[str, ...]
    p1: NDArray[np.float64]
    n1: NDArray[np.float64]
    o2: tuple[str, ...]
    p2: NDArray[np.float64]
    n2: NDArray[np.float64]
    dx: NDArray[np.float64]

    def __post_init__(self) -> None:
        step = np.asarray(self.step, dtype=np.int64).reshape(-1)
        k = step.shape[0]
        object.__setattr__(self, "step", step)
        for name in ("o1", "o2"):
            v = tuple(getattr(self, name))
            if len(v) != k:
                raise ValueError(f"contacts: {name} must have {k} entries, got {len(v)}")
            object.__setattr__(self, name, v)
        for name in ("p1", "n1", "p2", "n2"):
            a = np.asarray(getattr(self, name), dtype=np.float64).reshape(-1, 3)
            if a.shape != (k, 3):
                raise ValueError(f"contacts: {name} must have shape ({k}, 3), got {a.shape}")
            object.__setattr__(self, name, a)
        dx = np.asarray(self.dx, dtype=np.float64).reshape(-1)
        if dx.shape != (k,):
            raise ValueError(f"contacts: dx must have shape ({k},), got {dx.shape}")
        object.__setattr__(self, "dx", dx)
        if k and np.any(np.diff(step) < 0):
            raise ValueError("contacts: step must be non-decreasing")

    @classmethod
    def empty(cls) -> Contacts:
        """No contacts."""
        z = np.zeros((0, 3))
        return cls(np.zeros(0, dtype=np.int64), (), z, z, (), z, z, np.zeros(0))

    def at(self, step: int) -> Contacts:
        """The pairs of one clock step."""
        lo, hi = np.searchsorted(self.step, [step, step + 1])
        return Contacts(
            self.step[lo:hi],
            self.o1[lo:hi],
            self.p1[lo:hi],
            self.n1[lo:hi],
            self.o2[lo:hi],
            self.p2[lo:hi],
            self.n2[lo:hi],
            self.dx[lo:hi],
        )


@dataclass(frozen=True)
class DerivedStreams:
    """A derived demonstration as read by :func:`read_derived`.

    Attributes
    ----------
    synced : SyncedStreams
    fingertips : dict of str to ndarray, shape (m, 4, 4)
        World pose ``T_w_f`` of each fingertip (or other FK) frame per step.
    contacts : Contacts
    grasp_classes : dict of str to tuple of str, length m
        Grasp class label per hand side per step.
    velocities : dict of str to ndarray, shape (m, k)
        By stream key (see :func:`pbd.io.stream_velocities`).
    metadata : dict
        All metadata records (``pbd.derived`` included).
    """

    synced: SyncedStreams
    fingertips: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    contacts: Contacts = field(default_factory=Contacts.empty)
    grasp_classes: dict[str, tuple[str, ...]] = field(default_factory=dict)
    velocities: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    metadata: dict[str, dict[str, Any]] = field(default_factory=dict)


def write_derived(
    path: str | os.PathLike[str],
    synced: SyncedStreams,
    *,
    fingertips: Mapping[str, ArrayLike] | None = None,
    contacts: Contacts | None = None,
    grasp_classes: Mapping[str, Sequence[str]] | None = None,
    velocities: Mapping[str, ArrayLike] | None = None,
    metadata: Mapping[str, Any] | None = None,
) -> None:
    """Write a derived demonstration atomically (see the module docstring for the layout).

    Parameters
    ----------
    path : str or Path
    synced : SyncedStreams
        From :func:`pbd.io.resample`; gloves must have 20 joints (``pbd.JointAngles``).
    fingertips : mapping of str to array_like, shape (m, 4, 4), optional
        World pose of each fingertip frame per step.
    contacts : Contacts, optional
    grasp_classes : mapping of str to sequence of str (length m), optional
        By hand side.
    velocities : mapping of str to array_like, shape (m, k), optional
        By stream key, e.g. from :func:`pbd.io.stream_velocities`.
    metadata : mapping, optional
        Extra entries for the ``pbd.derived`` metadata record (parameters of ingest).
    """
    m = synced.times.shape[0]
    ns = ns_from_seconds(synced.times, synced.time_origin_ns)
    tips = {k: check_transform(v) for k, v in (fingertips or {}).items()}
    for k, v in tips.items():
        if v.shape != (m, 4, 4):
            raise ValueError(f"fingertips[{k!r}] must have shape ({m}, 4, 4), got {v.shape}")
    vels = {k: np.asarray(v, dtype=np.float64) for k, v in (velocities or {}).items()}
    for k, v in vels.items():
        if v.ndim != 2 or v.shape[0] != m:
            raise ValueError(f"velocities[{k!r}] must have shape ({m}, k), got {v.shape}")
    grasps = {s: list(g) for s, g in (grasp_classes or {}).items()}
    for s, g in grasps.items():
        if len(g) != m:
            raise ValueError(f"grasp_classes[{s!r}] must have {m} labels, got {len(g)}")
    if (
        contacts is not None
        and contacts.step.size
        and (contacts.step[0] < 0 or contacts.step[-1] >= m)
    ):
        raise ValueError(
            f"contacts.step must lie in [0, {m}), got [{contacts.step[0]}, {contacts.step[-1]}]"
        )
    keys = list(synced.valid)
    info = {
        "rate": synced.rate,
        "time_origin_ns": synced.time_origin_ns,
        "steps": m,
        "source_path": synced.path,
        "source": synced.source,
        "missing_modalities": list(synced.missing_modalities),
        "gaps": [[g.channel, g.t_start, g.t_end, g.reason] for g in synced.gaps],
        "channels": {k: s.channel for k, s in synced.streams().items()},
        "frames": {k: s.frame_id for k, s in synced.streams().items() if isinstance(s, PoseStream)},
        "labels": {
            k: list(s.names) if isinstance(s, JointStream) else list(s.fingers)
            for k, s in synced.streams().items()
            if not isinstance(s, PoseStream)
        },
        **dict(metadata or {}),
    }
    for what, arr in (
        *((f"fingertips[{k!r}]", v) for k, v in tips.items()),
        *((f"velocities[{k!r}]", v) for k, v in vels.items()),
        *(
            ()
            if contacts is None
            else (("contacts", np.c_[contacts.p1, contacts.n1, contacts.p2, contacts.n2]),)
        ),
        *((("contacts.dx", contacts.dx[:, None]),) if contacts is not None else ()),
    ):
        _check_finite(arr, what)
    sec, nsec = np.divmod(ns, 1_000_000_000)
    stamp_cols = [sec.tolist(), nsec.tolist()]
    with JsonMcapWriter(path, time_origin_ns=synced.time_origin_ns) as w:
        w.add_metadata("pbd.derived", info)
        for name, rec in synced.metadata.items():
            if name != "pbd.derived":
                w.add_metadata(name, rec)
        for name, data in synced.attachments.items():
            w.add_attachment(
                name,
                data,
                "application/yaml" if name.endswith(".yaml") else "application/octet-stream",
            )
        for side, s in synced.wrists.items():
            tpl = (
                f'{{{_TS},"frame_id":{_js(s.frame_id)},"pose":{{"position":{_XYZ},'
                f'"orientation":{_XYZW}}}}}'
            )
            cols = [*stamp_cols, *_cols(s.positions), *_cols(s.quats)]
            _write_text(w, f"/synced/{side}/wrist", "foxglove.PoseInFrame", ns, tpl, cols)
        for side, s in synced.gloves.items():
            if len(s.names) != 20:
                raise ValueError(
                    f"glove/{side}: pbd.JointAngles needs 20 joints, got "
                    f"{len(s.names)} (select 20 with the topics table 'joints')"
                )
            tpl = (
                f'{{{_TS},"frame_id":{_js(f"{side}_hand")},"side":{_js(side)},'
                f'"names":{_js(list(s.names))},"positions":{_arr(20)}}}'
            )
            cols = [*stamp_cols, *_cols(s.positions)]
            _write_text(w, f"/synced/{side}/joints", "pbd.JointAngles", ns, tpl, cols)
        for side, s in synced.forces.items():
            tpl = (
                f'{{{_TS},"side":{_js(side)},"fingers":{_js(list(s.fingers))},'
                f'"forces":{_arr(len(s.fingers))}}}'
            )
            cols = [*stamp_cols, *_cols(s.forces)]
            _write_text(w, f"/synced/{side}/forces", "pbd.FingertipForces", ns, tpl, cols)
        if synced.objects:
            frames = [(s.frame_id, oid, s.positions, s.quats) for oid, s in synced.objects.items()]
            _write_transforms(w, "/synced/objects", ns, stamp_cols, frames)
        masks = [np.where(synced.valid[k], "true", "false").tolist() for k in keys]
        tpl = f'{{{_TS},"streams":{_js(keys)},"valid":[{",".join(["%s"] * len(keys))}]}}'
        _write_text(w, "/synced/valid", "pbd.StreamValidity", ns, tpl, [*stamp_cols, *masks])
        if tips:
            frames = [("world", k, *pq_from_transform(v)) for k, v in tips.items()]
            _write_transforms(w, "/derived/fingertips", ns, stamp_cols, frames)
        if contacts is not None:
            _write_contacts(w, contacts, ns, stamp_cols)
        for side, g in grasps.items():
            labels = {c: _js(str(c)) for c in set(g)}
            tpl = f'{{{_TS},"side":{_js(side)},"grasp":%s}}'
            cols = [*stamp_cols, [labels[c] for c in g]]
            _write_text(w, f"/derived/{side}/grasp", "pbd.GraspClass", ns, tpl, cols)
        for k, v in vels.items():
            tpl = f'{{{_TS},"stream":{_js(k)},"values":{_arr(v.shape[1])}}}'
            cols = [*stamp_cols, *_cols(v)]
            _write_text(w, f"/derived/velocity/{k}", "pbd.Velocity", ns, tpl, cols)


# Messages are produced from text templates (``%d`` integers, ``%r`` floats, ``%s`` pre-encoded
# JSON strings) instead of ``json.dumps`` of dicts: ``repr`` of a Python float is exactly what
# ``json`` writes (the shortest round-trip form), so the bytes are the same JSON, produced
# several times faster (DESIGN §4.2: ingest of a 20 s demonstration within 2 s).
_TS = '"timestamp":{"sec":%d,"nsec":%d}'
_XYZ = '{"x":%r,"y":%r,"z":%r}'
_XYZW = '{"x":%r,"y":%r,"z":%r,"w":%r}'


def _js(v: Any) -> str:
    """A constant as JSON text, with any ``%`` escaped for use inside a template."""
    return json.dumps(v, separators=(",", ":")).replace("%", "%%")


def _arr(k: int) -> str:
    return "[" + ",".join(["%r"] * k) + "]"


def _cols(a: ArrayLike) -> list[list[float]]:
    """Columns of an (m, k) array as lists of Python floats."""
    return np.asarray(a, dtype=np.float64).T.tolist()


def _check_finite(a: ArrayLike, what: str) -> None:
    a = np.asarray(a, dtype=np.float64)
    if a.size == 0:
        return
    bad = ~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1)
    if bad.any():
        raise ValueError(f"{what}: non-finite value at row {int(np.flatnonzero(bad)[0])}")


def _write_text(
    w: JsonMcapWriter,
    topic: str,
    schema: str,
    ns: NDArray[np.int64],
    template: str,
    columns: Sequence[Sequence[Any]],
) -> None:
    """One message per clock tick: ``template % row`` over the rows of ``columns``."""
    _add_raw(w, topic, schema, ns, [template % row for row in zip(*columns, strict=True)])


def _add_raw(
    w: JsonMcapWriter, topic: str, schema: str, ns: NDArray[np.int64], texts: Sequence[str]
) -> None:
    cid = w.add_channel(topic, schema)
    add = w._writer.add_message  # the encoded messages bypass JsonMcapWriter.write_messages
    for t, text in zip(ns.tolist(), texts, strict=True):
        add(channel_id=cid, log_time=t, publish_time=t, data=text.encode())


def _write_transforms(
    w: JsonMcapWriter,
    topic: str,
    ns: NDArray[np.int64],
    stamp_cols: list[list[int]],
    frames: Sequence[tuple[str, str, NDArray[np.float64], NDArray[np.float64]]],
) -> None:
    """``foxglove.FrameTransforms``: each frame ``(parent, child, p (m, 3), q (m, 4))`` per tick."""
    blocks, cols = [], []
    for parent, child, p, q in frames:
        blocks.append(
            f'{{{_TS},"parent_frame_id":{_js(parent)},"child_frame_id":{_js(child)},'
            f'"translation":{_XYZ},"rotation":{_XYZW}}}'
        )
        cols += [*stamp_cols, *_cols(p), *_cols(q)]
    tpl = '{"transforms":[' + ",".join(blocks) + "]}"
    _write_text(w, topic, "foxglove.FrameTransforms", ns, tpl, cols)


def _write_contacts(
    w: JsonMcapWriter, c: Contacts, ns: NDArray[np.int64], stamp_cols: list[list[int]]
) -> None:
    """``pbd.Contacts``: the pairs of each tick (possibly none)."""
    names = {n: json.dumps(n) for n in {*c.o1, *c.o2}}
    tpl = f'{{"o1":%s,"p1":{_XYZ},"n1":{_XYZ},"o2":%s,"p2":{_XYZ},"n2":{_XYZ},"dx":%r}}'
    cols = [
        [names[n] for n in c.o1],
        *_cols(c.p1),
        *_cols(c.n1),
        [names[n] for n in c.o2],
        *_cols(c.p2),
        *_cols(c.n2),
        c.dx.tolist(),
    ]
    items = [tpl % row for row in zip(*cols, strict=True)]
    bounds = np.searchsorted(c.step, np.arange(ns.size + 1)).tolist()
    head = "{" + _TS + ',"frame_id":"world","contacts":['
    texts = [
        head % st + ",".join(items[bounds[i] : bounds[i + 1]]) + "]}"
        for i, st in enumerate(zip(*stamp_cols, strict=True))
    ]
    _add_raw(w, "/derived/contacts", "pbd.Contacts", ns, texts)


def read_derived(path: str | os.PathLike[str]) -> DerivedStreams:
    """Read a file written by :func:`write_derived`.

    Raises
    ------
    RecordingError
        Corrupt/truncated file, missing ``pbd.derived`` metadata or ``/synced/valid`` channel,
        schema-invalid first message, clocks of channels that disagree.
    """
    p = os.fspath(path)
    with open_mcap(p) as (reader, summary, _profile):
        schemas = {ch.topic: summary.schemas[ch.schema_id].name for ch in summary.channels.values()}
        if "/synced/valid" not in schemas:
            raise RecordingError(
                f"not a derived recording: no /synced/valid channel; the file "
                f"has: {', '.join(sorted(schemas))}",
                file=p,
            )
        data: dict[str, list[Any]] = {t: [] for t in schemas}
        try:
            for _s, ch, msg in reader.iter_messages(log_time_order=False):
                data[ch.topic].append(msg.data)
        except CORRUPT_ERRORS as exc:
            raise corrupt(p, exc) from exc
        metadata = read_metadata(reader, p)
        attachments = read_attachments(reader, p)
    if "pbd.derived" not in metadata:
        raise RecordingError("missing metadata record pbd.derived", file=p)
    info = metadata["pbd.derived"]
    msgs = {t: _decode_all(v, p, t) for t, v in data.items()}
    for t, v in msgs.items():
        if v:
            err = validate_message(schemas[t], v[0])
            if err is not None:
                raise RecordingError(
                    f"message 0 does not match schema {schemas[t]}: {err}",
                    file=p,
                    where=f"channel {t}",
                )
    origin = int(info["time_origin_ns"])
    clock_ns = _ns([m["timestamp"] for m in msgs["/synced/valid"]])
    times = (clock_ns - origin) * 1e-9

    def on_clock(topic: str, ns: NDArray[np.int64]) -> None:
        if not np.array_equal(ns, clock_ns):
            raise RecordingError(
                "timestamps differ from the /synced/valid clock", file=p, where=f"channel {topic}"
            )

    chans = info["channels"]
    wrists, gloves, forces, objects = {}, {}, {}, {}
    vel: dict[str, NDArray[np.float64]] = {}
    grasps: dict[str, tuple[str, ...]] = {}
    tips: dict[str, NDArray[np.float64]] = {}
    contacts = Contacts.empty()
    for topic, v in msgs.items():
        parts = topic.strip("/").split("/")
        if topic == "/synced/valid":
            continue
        if schemas[topic] != "foxglove.FrameTransforms":  # those carry per-frame stamps
            on_clock(topic, _ns([m["timestamp"] for m in v]))
        if parts[0] == "synced" and parts[-1] == "wrist":
            key = f"wrist/{parts[1]}"
            wrists[parts[1]] = PoseStream(
                times,
                _float_rows([_xyz(m["pose"]["position"]) for m in v], 3),
                _float_rows([_xyzw(m["pose"]["orientation"]) for m in v], 4),
                v[0]["frame_id"],
                chans.get(key, ""),
            )
        elif parts[0] == "synced" and parts[-1] == "joints":
            key = f"glove/{parts[1]}"
            gloves[parts[1]] = JointStream(
                times,
                _float_rows([m["positions"] for m in v], 20),
                tuple(v[0]["names"]),
                chans.get(key, ""),
            )
        elif parts[0] == "synced" and parts[-1] == "forces":
            key = f"forces/{parts[1]}"
            fingers = tuple(v[0]["fingers"])
            forces[parts[1]] = ForceStream(
                times,
                _float_rows([m["forces"] for m in v], len(fingers)),
                fingers,
                chans.get(key, ""),
            )
        elif topic in ("/synced/objects", "/derived/fingertips"):
            tf = _transforms(v, topic, clock_ns, p)
            for k, (pos, quat, parent) in tf.items():
                if topic == "/synced/objects":
                    objects[k] = PoseStream(times, pos, quat, parent, chans.get(f"object/{k}", ""))
                else:
                    tips[k] = transform_from_pq(pos, quat)
        elif topic == "/derived/contacts":
            contacts = _contacts_from(v)
        elif parts[0] == "derived" and parts[-1] == "grasp":
            grasps[parts[1]] = tuple(m["grasp"] for m in v)
        elif topic.startswith("/derived/velocity/"):
            vel[topic[len("/derived/velocity/") :]] = np.array(
                [m["values"] for m in v], dtype=np.float64
            )
    valid_msgs = msgs["/synced/valid"]
    keys = list(valid_msgs[0]["streams"]) if valid_msgs else []
    vmat = np.array([m["valid"] for m in valid_msgs], dtype=bool).reshape(len(valid_msgs), -1)
    valid = {k: vmat[:, i].copy() for i, k in enumerate(keys)}
    synced = SyncedStreams(
        times=times,
        rate=float(info["rate"]),
        time_origin_ns=origin,
        wrists=wrists,
        gloves=gloves,
        forces=forces,
        objects=dict(sorted(objects.items())),
        valid=valid,
        gaps=tuple(Gap(c, float(a), float(b), r) for c, a, b, r in info["gaps"]),
        metadata={k: d for k, d in metadata.items() if k != "pbd.derived"},
        attachments=attachments,
        missing_modalities=tuple(info["missing_modalities"]),
        source=info["source"],
        path=info["source_path"],
    )
    return DerivedStreams(synced, tips, contacts, grasps, vel, metadata)


def _decode_all(blobs: list[bytes], path: str, topic: str) -> list[Any]:
    """JSON-decode the messages of one channel (as one array: one parser call, not thousands)."""
    try:
        out = json.loads(b"[" + b",".join(blobs) + b"]")
        if len(out) == len(blobs):
            return out
    except (json.JSONDecodeError, UnicodeDecodeError):
        pass
    for i, b in enumerate(blobs):  # find the culprit (or a blob holding several values)
        try:
            json.loads(b)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise RecordingError(
                f"message {i} is not JSON ({exc})", file=path, where=f"channel {topic}"
            ) from exc
    raise RecordingError(
        "messages are not one JSON value each", file=path, where=f"channel {topic}"
    )


def _transforms(v: list[Any], topic: str, clock_ns: NDArray[np.int64], path: str):
    tfs = [tf for m in v for tf in m["transforms"]]
    child = np.array([tf["child_frame_id"] for tf in tfs], dtype=object)
    ns = _ns([tf["timestamp"] for tf in tfs])
    pos = _float_rows([_xyz(tf["translation"]) for tf in tfs], 3)
    quat = _float_rows([_xyzw(tf["rotation"]) for tf in tfs], 4)
    out = {}
    for k in sorted(set(child.tolist())):
        idx = np.flatnonzero(child == k)
        if not np.array_equal(ns[idx], clock_ns):
            raise RecordingError(
                "frame is not on the /synced/valid clock", file=path, where=f"channel {topic}[{k}]"
            )
        out[k] = (pos[idx], quat[idx], tfs[idx[0]]["parent_frame_id"])
    return out


def _contacts_from(v: list[Any]) -> Contacts:
    rows = [(i, c) for i, m in enumerate(v) for c in m["contacts"]]
    if not rows:
        return Contacts.empty()
    return Contacts(
        step=np.array([i for i, _ in rows], dtype=np.int64),
        o1=tuple(c["o1"] for _, c in rows),
        p1=np.array([_xyz(c["p1"]) for _, c in rows]),
        n1=np.array([_xyz(c["n1"]) for _, c in rows]),
        o2=tuple(c["o2"] for _, c in rows),
        p2=np.array([_xyz(c["p2"]) for _, c in rows]),
        n2=np.array([_xyz(c["n2"]) for _, c in rows]),
        dx=np.array([c["dx"] for _, c in rows], dtype=np.float64),
    )
