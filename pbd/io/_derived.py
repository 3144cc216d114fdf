"""Derived demonstration streams (DESIGN §4.2): synchronized streams plus what ingest adds.

``results/<task>/ingest/<demo>.mcap``, format ``pbd.derived/2``, all on the common clock of
:func:`resample` (``m`` steps at ``rate``):

====================================  ============================  ==========================
topic                                 schema                        content
====================================  ============================  ==========================
``/tf``                               ``foxglove.FrameTransforms``  wrist, object and fingertip
                                                                    poses for viewing, <=30 Hz
``/synced/clock``                     ``pbd.ArrayBlock``            ``t`` (n,) s
``/synced/valid``                     ``pbd.ArrayBlock``            gap mask (n,) per stream key
``/synced/wrist/<side>``              ``pbd.ArrayBlock``            ``positions`` (n, 3),
``/synced/object/<id>``                                             ``quats`` (n, 4)
``/synced/glove/<side>``              ``pbd.ArrayBlock``            ``positions`` (n, k) rad
``/synced/forces/<side>``             ``pbd.ArrayBlock``            ``forces`` (n, k) N
``/derived/fingertips``               ``pbd.ArrayBlock``            ``T_w_f`` top rows (n, 3, 4)
                                                                    per frame
``/derived/contacts``                 ``pbd.ArrayBlock``            the block's contact pairs
``/derived/grasp``                    ``pbd.ArrayBlock``            class codes (n,) per side
``/derived/velocity``                 ``pbd.ArrayBlock``            (n, k) per stream key
====================================  ============================  ==========================

plus metadata ``pbd.derived`` (``format``, rate, time origin, steps, source file, gaps, stream
channels, frames and column labels, ingest parameters) and the source's metadata (``pbd.demo``,
``pbd.ground_truth``) and attachments (``scene.yaml``).

Why blocks: format ``pbd.derived/1`` wrote one small JSON message per stream and tick (~40,000
for a 20 s demonstration), and printing and parsing the decimal floats made writing and reading
take most of ingest's 2 s budget (DESIGN §4.2). A ``pbd.ArrayBlock`` message holds
:data:`BLOCK_SECONDS` of one stream (``start``, ``count`` steps) as named arrays, each the
base64 text of its little-endian C-order bytes with ``dtype`` and ``shape`` in the JSON: exact
(no decimal round trip), and encoded and decoded at memory speed. Labels travel as ``int32``
category codes with the ``categories`` list; contact arrays run over the pairs whose ``step``
lies in the block. Only ``/tf`` stays a per-tick Foxglove message, decimated to at most
:data:`VIEW_RATE` so a person can watch the demonstration in Foxglove's 3D panel; it is written
for viewing and never read back. Files of format ``pbd.derived/1`` are refused with a request to
re-run ingest.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.io._errors import RecordingError
from pbd.io._mcapfile import CORRUPT_ERRORS, corrupt, open_mcap, read_attachments, read_metadata
from pbd.io._records import ForceStream, Gap, JointStream, PoseStream, SyncedStreams
from pbd.io._schemas import validate_message
from pbd.io._writer import JsonMcapWriter, ns_from_seconds
from pbd.spatial import check_transform, pq_from_transform

#: Format tag in the ``pbd.derived`` metadata record.
DERIVED_FORMAT = "pbd.derived/2"

#: Clock time covered by one ``pbd.ArrayBlock`` message, s.
BLOCK_SECONDS = 1.0

#: Highest rate of the per-tick ``/tf`` viewing channel, Hz.
VIEW_RATE = 30.0

_BLOCK = "pbd.ArrayBlock"
_INFO_KEYS = (
    "rate",
    "time_origin_ns",
    "steps",
    "source_path",
    "source",
    "missing_modalities",
    "gaps",
    "channels",
    "frames",
    "labels",
)
_DTYPES = {"<f8": np.float64, "<i8": np.int64, "<i4": np.int32, "|b1": np.bool_}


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
        From :func:`pbd.io.resample`, at least one clock step.
    fingertips : mapping of str to array_like, shape (m, 4, 4), optional
        World pose of each fingertip frame per step.
    contacts : Contacts, optional
    grasp_classes : mapping of str to sequence of str (length m), optional
        By hand side.
    velocities : mapping of str to array_like, shape (m, k), optional
        By stream key, e.g. from :func:`pbd.io.stream_velocities`.
    metadata : mapping, optional
        Extra entries for the ``pbd.derived`` metadata record (parameters of ingest).

    Raises
    ------
    ValueError
        Arrays of the wrong shape, non-finite values, contact steps off the clock.
    """
    m = synced.times.shape[0]
    if m == 0:
        raise ValueError("synced streams have no clock steps")
    ns = ns_from_seconds(synced.times, synced.time_origin_ns)
    tips = {k: check_transform(v) for k, v in (fingertips or {}).items()}
    for k, v in tips.items():
        if v.shape != (m, 4, 4):
            raise ValueError(f"fingertips[{k!r}] must have shape ({m}, 4, 4), got {v.shape}")
    vels = {k: np.asarray(v, dtype=np.float64) for k, v in (velocities or {}).items()}
    for k, v in vels.items():
        if v.ndim != 2 or v.shape[0] != m:
            raise ValueError(f"velocities[{k!r}] must have shape ({m}, k), got {v.shape}")
    grasps = {s: [str(c) for c in g] for s, g in (grasp_classes or {}).items()}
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
    streams = synced.streams()
    info = {
        "rate": synced.rate,
        "time_origin_ns": synced.time_origin_ns,
        "steps": m,
        "source_path": synced.path,
        "source": synced.source,
        "missing_modalities": list(synced.missing_modalities),
        "gaps": [[g.channel, g.t_start, g.t_end, g.reason] for g in synced.gaps],
        "channels": {k: s.channel for k, s in streams.items()},
        "frames": {k: s.frame_id for k, s in streams.items() if isinstance(s, PoseStream)},
        "labels": {
            k: list(s.names) if isinstance(s, JointStream) else list(s.fingers)
            for k, s in streams.items()
            if not isinstance(s, PoseStream)
        },
        **dict(metadata or {}),
        # After the caller's entries: the format tag is the writer's, never overridden.
        "format": DERIVED_FORMAT,
        "block_seconds": BLOCK_SECONDS,
    }
    step = max(1, int(round(BLOCK_SECONDS * synced.rate)))
    bounds = [*range(0, m, step), m]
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
        _write_view(w, synced, tips, ns)
        blocks = _Blocks(w, ns, bounds)
        blocks.write("/synced/clock", {"t": synced.times})
        blocks.write("/synced/valid", {k: synced.valid[k] for k in synced.valid})
        for key, s in streams.items():
            if isinstance(s, PoseStream):
                arrays: dict[str, Any] = {"positions": s.positions, "quats": s.quats}
            elif isinstance(s, JointStream):
                arrays = {"positions": (s.positions, {"columns": list(s.names)})}
            else:
                assert isinstance(s, ForceStream)
                arrays = {"forces": (s.forces, {"columns": list(s.fingers)})}
            blocks.write(f"/synced/{key}", arrays)
        if tips:
            # The bottom row of a homogeneous transform is always (0, 0, 0, 1): not stored.
            blocks.write("/derived/fingertips", {k: v[:, :3, :] for k, v in tips.items()})
        if contacts is not None:
            blocks.write_contacts(contacts)
        if grasps:
            blocks.write("/derived/grasp", {s: _categorical(g) for s, g in grasps.items()})
        if vels:
            blocks.write("/derived/velocity", vels)


def _encode(a: ArrayLike, dtype: str, **extra: Any) -> dict[str, Any]:
    """One ``pbd.ArrayBlock`` array: little-endian C-order bytes as base64 text."""
    b = np.ascontiguousarray(a, dtype=np.dtype(dtype))
    return {
        "dtype": dtype,
        "shape": list(b.shape),
        "data": base64.b64encode(b.tobytes()).decode("ascii"),
        **extra,
    }


def _dtype_of(a: NDArray[Any]) -> str:
    if a.dtype == np.bool_:
        return "|b1"
    if a.dtype == np.int32:
        return "<i4"
    if np.issubdtype(a.dtype, np.integer):
        return "<i8"
    return "<f8"


def _categorical(labels: Sequence[str]) -> tuple[NDArray[np.int32], dict[str, Any]]:
    """Labels as int32 codes (n,) and the ``categories`` entry that names them."""
    cats, codes = np.unique(np.asarray(labels, dtype=object), return_inverse=True)
    return codes.astype(np.int32), {"categories": [str(c) for c in cats]}


class _Blocks:
    """Writes ``pbd.ArrayBlock`` messages of one file, the clock cut at ``bounds``."""

    def __init__(self, w: JsonMcapWriter, ns: NDArray[np.int64], bounds: list[int]) -> None:
        self._w, self._ns, self._bounds = w, ns, bounds
        self._log_ns = ns[bounds[:-1]]
        sec, nsec = np.divmod(self._log_ns, 1_000_000_000)
        self._stamps = [
            {"sec": a, "nsec": b} for a, b in zip(sec.tolist(), nsec.tolist(), strict=True)
        ]

    def _spans(self) -> list[tuple[int, int]]:
        return list(zip(self._bounds[:-1], self._bounds[1:], strict=True))

    def write(self, topic: str, arrays: Mapping[str, Any]) -> None:
        """``arrays``: name to an (m, ...) array, or to ``(array, extra descriptor entries)``."""
        items = []
        for name, v in arrays.items():
            a, extra = v if isinstance(v, tuple) else (v, {})
            a = np.asarray(a)
            items.append((name, a, _dtype_of(a), extra))
        msgs = [
            {
                "timestamp": st,
                "start": i0,
                "count": i1 - i0,
                "arrays": {n: _encode(a[i0:i1], dt, **ex) for n, a, dt, ex in items},
            }
            for st, (i0, i1) in zip(self._stamps, self._spans(), strict=True)
        ]
        self._w.write_messages(topic, _BLOCK, self._log_ns, msgs)

    def write_contacts(self, c: Contacts) -> None:
        """``/derived/contacts``: each block holds the pairs of its steps (arrays over pairs)."""
        cut = np.searchsorted(c.step, self._bounds).tolist()
        o1, o2 = np.asarray(c.o1, dtype=object), np.asarray(c.o2, dtype=object)
        msgs = []
        for st, (i0, i1), lo, hi in zip(
            self._stamps, self._spans(), cut[:-1], cut[1:], strict=True
        ):
            arrays = {"step": _encode(c.step[lo:hi], "<i8")}
            for name, labels in (("o1", o1[lo:hi]), ("o2", o2[lo:hi])):
                codes, extra = _categorical(labels.tolist())
                arrays[name] = _encode(codes, "<i4", **extra)
            for name in ("p1", "n1", "p2", "n2", "dx"):
                arrays[name] = _encode(getattr(c, name)[lo:hi], "<f8")
            msgs.append({"timestamp": st, "start": i0, "count": i1 - i0, "arrays": arrays})
        self._w.write_messages("/derived/contacts", _BLOCK, self._log_ns, msgs)


# The viewing messages are produced from text templates (``%d`` integers, ``%r`` floats, ``%s``
# pre-encoded JSON strings) instead of ``json.dumps`` of dicts: ``repr`` of a Python float is
# exactly what ``json`` writes (the shortest round-trip form), so the bytes are the same JSON,
# produced several times faster.
_TS = '"timestamp":{"sec":%d,"nsec":%d}'
_XYZ = '{"x":%r,"y":%r,"z":%r}'
_XYZW = '{"x":%r,"y":%r,"z":%r,"w":%r}'


def _js(v: Any) -> str:
    """A constant as JSON text, with any ``%`` escaped for use inside a template."""
    return json.dumps(v, separators=(",", ":")).replace("%", "%%")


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


def _view_steps(m: int, rate: float) -> NDArray[np.int64]:
    """Clock steps (k,) of the ``/tf`` viewing channel: every j-th, at most :data:`VIEW_RATE`."""
    j = max(1, math.ceil(rate / VIEW_RATE - 1e-9))
    return np.arange(0, m, j, dtype=np.int64)


def _write_view(
    w: JsonMcapWriter,
    synced: SyncedStreams,
    tips: Mapping[str, NDArray[np.float64]],
    ns: NDArray[np.int64],
) -> None:
    """``/tf`` (``foxglove.FrameTransforms``): wrists ``<side>/wrist``, objects, fingertips."""
    idx = _view_steps(ns.size, synced.rate)
    frames = [
        *(
            (s.frame_id, f"{side}/wrist", s.positions[idx], s.quats[idx])
            for side, s in synced.wrists.items()
        ),
        *((s.frame_id, oid, s.positions[idx], s.quats[idx]) for oid, s in synced.objects.items()),
        *(("world", k, *pq_from_transform(v[idx])) for k, v in tips.items()),
    ]
    if not frames:
        return
    sec, nsec = np.divmod(ns[idx], 1_000_000_000)
    stamp_cols = [sec.tolist(), nsec.tolist()]
    blocks, cols = [], []
    for parent, child, p, q in frames:
        blocks.append(
            f'{{{_TS},"parent_frame_id":{_js(parent)},"child_frame_id":{_js(child)},'
            f'"translation":{_XYZ},"rotation":{_XYZW}}}'
        )
        cols += [*stamp_cols, *_cols(p), *_cols(q)]
    tpl = '{"transforms":[' + ",".join(blocks) + "]}"
    cid = w.add_channel("/tf", "foxglove.FrameTransforms")
    add = w._writer.add_message  # pre-encoded text bypasses JsonMcapWriter.write_messages
    for t, row in zip(ns[idx].tolist(), zip(*cols, strict=True), strict=True):
        add(channel_id=cid, log_time=t, publish_time=t, data=(tpl % row).encode())


def read_derived(path: str | os.PathLike[str]) -> DerivedStreams:
    """Read a file written by :func:`write_derived` (format ``pbd.derived/2``).

    Raises
    ------
    RecordingError
        Corrupt/truncated file, missing ``pbd.derived`` metadata or ``/synced/clock`` channel,
        a file of an older format (re-run ingest), schema-invalid first message of a channel,
        blocks that do not tile the clock, undecodable or mis-shaped arrays.
    """
    p = os.fspath(path)
    with open_mcap(p) as (reader, summary, _profile):
        metadata = read_metadata(reader, p)
        info = metadata.get("pbd.derived")
        if info is None:
            raise RecordingError(
                "not a derived recording: missing metadata record pbd.derived", file=p
            )
        fmt = info.get("format", "pbd.derived/1")
        if fmt != DERIVED_FORMAT:
            raise RecordingError(
                f"derived file of format {fmt}, this version reads {DERIVED_FORMAT}: re-run ingest",
                file=p,
            )
        lacking = [k for k in _INFO_KEYS if k not in info]
        if lacking:
            raise RecordingError(f"metadata record pbd.derived lacks {', '.join(lacking)}", file=p)
        schemas = {ch.topic: summary.schemas[ch.schema_id].name for ch in summary.channels.values()}
        topics = sorted(t for t, s in schemas.items() if s == _BLOCK)
        if "/synced/clock" not in topics:
            raise RecordingError(
                f"not a derived recording: no /synced/clock channel; the file "
                f"has: {', '.join(sorted(schemas))}",
                file=p,
            )
        data: dict[str, list[bytes]] = {t: [] for t in topics}
        try:
            for _s, ch, msg in reader.iter_messages(topics=topics, log_time_order=False):
                data[ch.topic].append(msg.data)
        except CORRUPT_ERRORS as exc:
            raise corrupt(p, exc) from exc
        attachments = read_attachments(reader, p)
    m = int(info["steps"])
    blocks = {t: _read_blocks(v, p, t, m) for t, v in data.items()}
    times = blocks.pop("/synced/clock")["t"][0]
    valid = {k: a.astype(bool) for k, (a, _) in blocks.pop("/synced/valid", {}).items()}
    chans, frames, labels = info["channels"], info["frames"], info["labels"]
    wrists, gloves, forces, objects = {}, {}, {}, {}
    for topic in [t for t in blocks if t.startswith("/synced/")]:
        arr = blocks.pop(topic)
        key = topic[len("/synced/") :]
        kind, _, name = key.partition("/")
        try:
            if kind in ("wrist", "object"):
                s: Any = PoseStream(
                    times,
                    arr["positions"][0],
                    arr["quats"][0],
                    frames.get(key, "world"),
                    chans.get(key, ""),
                )
                (wrists if kind == "wrist" else objects)[name] = s
            elif kind == "glove":
                a, d = arr["positions"]
                cols = tuple(d.get("columns", labels.get(key, ())))
                gloves[name] = JointStream(times, a, cols, chans.get(key, ""))
            elif kind == "forces":
                a, d = arr["forces"]
                cols = tuple(d.get("columns", labels.get(key, ())))
                forces[name] = ForceStream(times, a, cols, chans.get(key, ""))
            else:
                raise KeyError(f"unknown stream kind {kind!r}")
        except (KeyError, ValueError) as exc:
            raise RecordingError(
                f"bad synchronized stream ({exc})", file=p, where=f"channel {topic}"
            ) from exc
    tips: dict[str, NDArray[np.float64]] = {}
    for k, (a, _) in blocks.pop("/derived/fingertips", {}).items():
        if a.shape[1:] != (3, 4):
            raise RecordingError(
                f"fingertip {k!r} must have shape (m, 3, 4), got {a.shape}",
                file=p,
                where="channel /derived/fingertips",
            )
        tips[k] = np.concatenate([a, np.broadcast_to([[[0.0, 0.0, 0.0, 1.0]]], (m, 1, 4))], 1)
    contacts = _contacts_from(blocks.pop("/derived/contacts", None), p, m)
    grasps = {
        side: tuple(_labels(a, d, p, "/derived/grasp", side).tolist())
        for side, (a, d) in blocks.pop("/derived/grasp", {}).items()
    }
    vel = {k: a for k, (a, _) in blocks.pop("/derived/velocity", {}).items()}
    synced = SyncedStreams(
        times=times,
        rate=float(info["rate"]),
        time_origin_ns=int(info["time_origin_ns"]),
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


def _read_blocks(
    blobs: list[bytes], path: str, topic: str, m: int
) -> dict[str, tuple[NDArray[Any], dict[str, Any]]]:
    """Decode, check and join the blocks of one channel.

    Returns
    -------
    dict of str to (ndarray, dict)
        Per array name: the blocks' arrays concatenated along the first axis, and the first
        block's descriptor (for ``columns`` / ``categories``; codes are re-based onto it).
    """
    where = f"channel {topic}"
    msgs = _decode_all(blobs, path, topic)
    if not msgs:
        raise RecordingError("channel has no blocks", file=path, where=where)
    err = validate_message(_BLOCK, msgs[0])
    if err is not None:
        raise RecordingError(
            f"message 0 does not match schema {_BLOCK}: {err}", file=path, where=where
        )
    msgs.sort(key=lambda b: b.get("start", -1) if isinstance(b, dict) else -1)
    try:
        starts = np.array([b["start"] for b in msgs], dtype=np.int64)
        counts = np.array([b["count"] for b in msgs], dtype=np.int64)
        names = list(msgs[0]["arrays"])
    except (KeyError, TypeError, ValueError) as exc:
        raise RecordingError(f"malformed block ({exc!r})", file=path, where=where) from exc
    expect = np.r_[0, np.cumsum(counts)[:-1]]
    if not np.array_equal(starts, expect) or int(counts.sum()) != m:
        raise RecordingError(
            f"blocks do not tile the clock of {m} steps (starts {starts.tolist()[:5]}..., "
            f"{int(counts.sum())} steps)",
            file=path,
            where=where,
        )
    out: dict[str, tuple[NDArray[Any], dict[str, Any]]] = {}
    per_pair = topic == "/derived/contacts"
    for name in names:
        parts = []
        first: dict[str, Any] = {}
        for b in msgs:
            d = b["arrays"].get(name)
            at = f"{where}, block at step {b['start']}, array {name!r}"
            if not isinstance(d, dict):
                raise RecordingError("array missing from block", file=path, where=at)
            a = _decode_array(d, path, at)
            if not per_pair and a.shape[0] != b["count"]:
                raise RecordingError(
                    f"array has {a.shape[0]} rows for {b['count']} steps", file=path, where=at
                )
            if "categories" in d:  # labels, not numbers: decode per block (lists may differ)
                a = _labels(a, d, path, topic, name)
            if parts and a.shape[1:] != parts[0].shape[1:]:
                raise RecordingError(
                    f"shape {a.shape} differs from earlier blocks' {parts[0].shape}",
                    file=path,
                    where=at,
                )
            parts.append(a)
            first = first or d
        out[name] = (np.concatenate(parts), {k: v for k, v in first.items() if k != "data"})
    return out


def _decode_array(d: dict[str, Any], path: str, where: str) -> NDArray[Any]:
    try:
        dtype = np.dtype(d["dtype"])
        if d["dtype"] not in _DTYPES:
            raise ValueError(f"unsupported dtype {d['dtype']!r}")
        raw = base64.b64decode(d["data"], validate=True)
        return (
            np.frombuffer(raw, dtype=dtype).reshape(tuple(d["shape"])).astype(_DTYPES[d["dtype"]])
        )
    except (KeyError, TypeError, ValueError, binascii.Error) as exc:
        raise RecordingError(f"bad array ({exc})", file=path, where=where) from exc


def _labels(
    a: NDArray[Any], d: Mapping[str, Any], path: str, topic: str, name: str
) -> NDArray[Any]:
    """Category codes to labels (object array of str); labels pass through."""
    if a.dtype == object:
        return a
    cats = np.asarray(list(d.get("categories", [])) + [""], dtype=object)[:-1]
    if a.size and (a.min() < 0 or a.max() >= cats.size):
        raise RecordingError(
            f"category code out of range [0, {cats.size})",
            file=path,
            where=f"channel {topic}, array {name!r}",
        )
    return cats[a]


def _decode_all(blobs: list[bytes], path: str, topic: str) -> list[Any]:
    """JSON-decode the messages of one channel (as one array: one parser call)."""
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


def _contacts_from(
    arrays: Mapping[str, tuple[NDArray[Any], dict[str, Any]]] | None, path: str, m: int
) -> Contacts:
    if arrays is None:
        return Contacts.empty()
    try:
        c = Contacts(
            arrays["step"][0],
            tuple(arrays["o1"][0].tolist()),
            arrays["p1"][0],
            arrays["n1"][0],
            tuple(arrays["o2"][0].tolist()),
            arrays["p2"][0],
            arrays["n2"][0],
            arrays["dx"][0],
        )
    except (KeyError, ValueError) as exc:
        raise RecordingError(
            f"bad contacts ({exc})", file=path, where="channel /derived/contacts"
        ) from exc
    if c.step.size and (c.step[0] < 0 or c.step[-1] >= m):
        raise RecordingError(
            f"contact steps [{c.step[0]}, {c.step[-1]}] lie outside the clock of {m} steps",
            file=path,
            where="channel /derived/contacts",
        )
    return c
