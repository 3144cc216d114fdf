"""Writing pbd recordings: JSON messages with jsonschema schemas in a chunked, zstd MCAP.

Files are written atomically: everything goes to a temporary file in the destination directory
which replaces the destination only when the writer closes without an exception (DESIGN §8).

Timestamps: a sample at ``t`` seconds gets the message ``timestamp`` ``{sec, nsec}`` and the MCAP
log/publish time ``round(t * 1e9) + time_origin_ns`` ns.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from mcap.writer import CompressionType, Writer
from numpy.typing import ArrayLike, NDArray

from pbd.io._records import FINGERS, HAND_JOINT_NAMES, SIDES
from pbd.io._schemas import schema_text
from pbd.spatial import check_points

#: Channels of a demonstration recording (DESIGN §4.1): topic -> schema name.
DEMO_CHANNELS: dict[str, str] = {
    "/tracker/left/wrist": "foxglove.PoseInFrame",
    "/tracker/right/wrist": "foxglove.PoseInFrame",
    "/glove/left/joints": "pbd.JointAngles",
    "/glove/right/joints": "pbd.JointAngles",
    "/tactile/left/forces": "pbd.FingertipForces",
    "/tactile/right/forces": "pbd.FingertipForces",
    "/vision/objects": "foxglove.FrameTransforms",
}

DEMO_SETS: tuple[str, ...] = ("initial", "second", "tests")


def ns_from_seconds(times: ArrayLike, time_origin_ns: int = 0) -> NDArray[np.int64]:
    """Absolute integer nanoseconds of sample times in seconds, shape (n,)."""
    t = np.asarray(times, dtype=np.float64)
    return np.rint(t * 1e9).astype(np.int64) + np.int64(time_origin_ns)


def stamps(ns: NDArray[np.int64]) -> list[dict[str, int]]:
    """Message timestamps ``{sec, nsec}`` of absolute times ``ns`` (n,)."""
    sec, nsec = np.divmod(ns, 1_000_000_000)
    return [{"sec": s, "nsec": n} for s, n in zip(sec.tolist(), nsec.tolist(), strict=True)]


def _check_times(times: ArrayLike, what: str) -> NDArray[np.float64]:
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1:
        raise ValueError(f"{what}: times must have shape (n,), got {t.shape}")
    return t


def _check_side(side: str) -> None:
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")


def encode_metadata(values: Mapping[str, Any]) -> dict[str, str]:
    """JSON-encode every value (MCAP metadata is string to string)."""
    return {str(k): json.dumps(v, sort_keys=True) for k, v in values.items()}


class JsonMcapWriter:
    """Atomic writer of JSON-encoded MCAP channels with jsonschema schemas.

    Parameters
    ----------
    path : str or Path
        Destination; created only on a successful :meth:`close`.
    time_origin_ns : int
        Absolute time of ``t = 0`` for every ``times`` argument, ns.
    allow_nan : bool
        Write non-finite floats as the JSON extension ``NaN`` (only to build faulty test files);
        by default they raise ``ValueError``.
    chunk_size : int
        MCAP chunk size, bytes.

    Notes
    -----
    Use as a context manager; an exception inside the ``with`` block deletes the temporary file
    and leaves the destination untouched.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        time_origin_ns: int = 0,
        allow_nan: bool = False,
        chunk_size: int = 1024 * 1024,
    ) -> None:
        self.path = Path(path)
        self.time_origin_ns = int(time_origin_ns)
        self._allow_nan = allow_nan
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent
        )
        self._tmp = Path(tmp)
        self._stream = os.fdopen(fd, "wb")
        self._writer = Writer(self._stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="pbd.io")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._closed = False

    def __enter__(self) -> JsonMcapWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def add_channel(self, topic: str, schema_name: str) -> int:
        """Register ``topic`` with message schema ``schema_name`` (once per topic)."""
        if topic in self._channels:
            raise ValueError(f"channel {topic} is already registered")
        if schema_name not in self._schemas:
            self._schemas[schema_name] = self._writer.register_schema(
                name=schema_name, encoding="jsonschema", data=schema_text(schema_name)
            )
        cid = self._writer.register_channel(
            topic=topic, message_encoding="json", schema_id=self._schemas[schema_name]
        )
        self._channels[topic] = cid
        return cid

    def write_messages(
        self, topic: str, schema_name: str, log_ns: NDArray[np.int64], messages: Sequence[Any]
    ) -> None:
        """Write ``messages`` (JSON-serialisable dicts) on ``topic`` at ``log_ns`` (n,) ns.

        The channel is registered on first use.
        """
        if topic not in self._channels:
            self.add_channel(topic, schema_name)
        cid = self._channels[topic]
        if len(messages) != len(log_ns):
            raise ValueError(f"{topic}: {len(messages)} messages but {len(log_ns)} times")
        dumps = json.JSONEncoder(allow_nan=self._allow_nan, separators=(",", ":")).encode
        add = self._writer.add_message
        for t, msg in zip(log_ns.tolist(), messages, strict=True):
            try:
                data = dumps(msg).encode()
            except ValueError as exc:
                raise ValueError(f"{topic}: message at {t} ns: {exc}") from exc
            add(channel_id=cid, log_time=t, publish_time=t, data=data)

    def write_joint_states(
        self, topic: str, times: ArrayLike, names: Sequence[str], positions: ArrayLike
    ) -> None:
        """Write ``pbd.JointState`` messages (plans, DESIGN §4.5).

        Parameters
        ----------
        topic : str
            E.g. ``/plan/joint_states``.
        times : array_like, shape (n,)
            Times along the plan, s.
        names : sequence of k str
        positions : array_like, shape (n, k)
            Joint positions, rad (m for prismatic joints).
        """
        t = _check_times(times, topic)
        q = _rows(positions, len(names), t, topic, "positions")
        ns = ns_from_seconds(t, self.time_origin_ns)
        names_l = list(names)
        msgs = [
            {"timestamp": ts, "names": names_l, "positions": row}
            for ts, row in zip(stamps(ns), q.tolist(), strict=True)
        ]
        self.write_messages(topic, "pbd.JointState", ns, msgs)

    def add_metadata(self, name: str, values: Mapping[str, Any]) -> None:
        """Add a metadata record; values are JSON-encoded."""
        self._writer.add_metadata(name, encode_metadata(values))

    def add_attachment(self, name: str, data: bytes | str, media_type: str) -> None:
        """Add an attachment (log time = time origin)."""
        raw = data.encode() if isinstance(data, str) else bytes(data)
        self._writer.add_attachment(
            create_time=0, log_time=self.time_origin_ns, name=name, media_type=media_type, data=raw
        )

    def close(self) -> None:
        """Finish the MCAP and move it to ``path``."""
        if self._closed:
            return
        try:
            self._writer.finish()
            self._stream.flush()
            os.fsync(self._stream.fileno())
            self._stream.close()
            # mkstemp creates 0600; a recording is an ordinary shared data file.
            os.chmod(self._tmp, 0o644)
            os.replace(self._tmp, self.path)
        except BaseException:
            self.abort()
            raise
        self._closed = True

    def abort(self) -> None:
        """Discard everything written; the destination is left as it was."""
        if self._closed:
            return
        self._closed = True
        self._stream.close()
        self._tmp.unlink(missing_ok=True)


def pose_messages(
    ns: NDArray[np.int64], positions: NDArray[np.float64], quats: NDArray[np.float64], frame_id: str
) -> list[dict[str, Any]]:
    """``foxglove.PoseInFrame`` messages, one per row."""
    return [
        {
            "timestamp": ts,
            "frame_id": frame_id,
            "pose": {
                "position": {"x": p[0], "y": p[1], "z": p[2]},
                "orientation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
            },
        }
        for ts, p, q in zip(stamps(ns), positions.tolist(), quats.tolist(), strict=True)
    ]


def joint_angle_messages(
    ns: NDArray[np.int64],
    side: str,
    names: Sequence[str],
    angles: NDArray[np.float64],
    frame_id: str,
) -> list[dict[str, Any]]:
    """``pbd.JointAngles`` messages, one per row of ``angles`` (n, 20)."""
    names_l = list(names)
    return [
        {"timestamp": ts, "frame_id": frame_id, "side": side, "names": names_l, "positions": row}
        for ts, row in zip(stamps(ns), angles.tolist(), strict=True)
    ]


def force_messages(
    ns: NDArray[np.int64], side: str, fingers: Sequence[str], forces: NDArray[np.float64]
) -> list[dict[str, Any]]:
    """``pbd.FingertipForces`` messages, one per row of ``forces`` (n, k)."""
    fingers_l = list(fingers)
    return [
        {"timestamp": ts, "side": side, "fingers": fingers_l, "forces": row}
        for ts, row in zip(stamps(ns), forces.tolist(), strict=True)
    ]


def transform_dict(ts: dict[str, int], parent: str, child: str, p: list[float], q: list[float]):
    """One ``foxglove.FrameTransform`` as a dict."""
    return {
        "timestamp": ts,
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": {"x": p[0], "y": p[1], "z": p[2]},
        "rotation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
    }


def transforms_messages(
    ns: NDArray[np.int64],
    poses: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]],
    parent: str,
    visible: Mapping[str, NDArray[np.bool_]] | None = None,
) -> tuple[NDArray[np.int64], list[dict[str, Any]]]:
    """``foxglove.FrameTransforms`` messages: at each time, the visible frames of ``poses``.

    Time steps where no frame is visible produce no message (a vision dropout).
    """
    ts_list = stamps(ns)
    cols = {
        oid: (p.tolist(), q.tolist(), None if visible is None else visible.get(oid))
        for oid, (p, q) in poses.items()
    }
    keep: list[int] = []
    msgs: list[dict[str, Any]] = []
    for i, ts in enumerate(ts_list):
        tfs = [
            transform_dict(ts, parent, oid, p[i], q[i])
            for oid, (p, q, vis) in cols.items()
            if vis is None or vis[i]
        ]
        if tfs:
            keep.append(i)
            msgs.append({"transforms": tfs})
    return ns[np.asarray(keep, dtype=np.int64)], msgs


class RecordingWriter(JsonMcapWriter):
    """Write one demonstration recording (DESIGN §4.1) stream by stream.

    Parameters
    ----------
    path : str or Path
        ``raw_demos/<task>/<set>/<demo>.mcap``; written atomically.
    demo : mapping
        The ``pbd.demo`` metadata: ``task``, ``demo_id``, ``set`` (``initial``, ``second`` or
        ``tests``) are required; ``hand_model``, ``sensors`` (sensor specs), ``seed`` and any
        other keys are optional. Values are JSON-encoded.
    scene_yaml : str, optional
        Text of the scene at recording time, stored as attachment ``scene.yaml``.
    ground_truth : mapping, optional
        ``pbd.ground_truth`` metadata of synthetic recordings (true pause times, relevant
        constraints); only evaluation may read it.
    time_origin_ns : int
        Absolute time of ``t = 0``, ns.
    allow_nan : bool
        See :class:`JsonMcapWriter`.

    Examples
    --------
    >>> demo = {"task": "pour_in", "demo_id": "d01", "set": "initial", "seed": 3}
    >>> with RecordingWriter(path, demo) as w:  # doctest: +SKIP
    ...     w.write_wrist("right", t, p, q)
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        demo: Mapping[str, Any],
        *,
        scene_yaml: str | None = None,
        ground_truth: Mapping[str, Any] | None = None,
        time_origin_ns: int = 0,
        allow_nan: bool = False,
    ) -> None:
        missing = [k for k in ("task", "demo_id", "set") if k not in demo]
        if missing:
            raise ValueError(f"demo metadata lacks {', '.join(missing)}")
        if demo["set"] not in DEMO_SETS:
            raise ValueError(f"demo set must be one of {DEMO_SETS}, got {demo['set']!r}")
        super().__init__(path, time_origin_ns=time_origin_ns, allow_nan=allow_nan)
        try:
            self.add_metadata("pbd.demo", demo)
            if ground_truth is not None:
                self.add_metadata("pbd.ground_truth", ground_truth)
            if scene_yaml is not None:
                self.add_attachment("scene.yaml", scene_yaml, "application/yaml")
        except BaseException:
            self.abort()
            raise

    def _ns(self, times: NDArray[np.float64]) -> NDArray[np.int64]:
        return ns_from_seconds(times, self.time_origin_ns)

    def _side_rows(
        self, template: str, side: str, times: ArrayLike, **arrays: tuple[ArrayLike, int]
    ) -> tuple[str, NDArray[np.float64], list[NDArray[np.float64]]]:
        """Checked inputs of a per-hand channel: its topic (``template`` with ``{side}``), the
        times ``(n,)`` and each of ``arrays`` (``name=(values, k)``) as ``(n, k)`` rows."""
        _check_side(side)
        topic = template.format(side=side)
        t = _check_times(times, topic)
        return topic, t, [_rows(x, k, t, topic, name) for name, (x, k) in arrays.items()]

    def write_wrist(
        self,
        side: str,
        times: ArrayLike,
        positions: ArrayLike,
        quats: ArrayLike,
        frame_id: str = "world",
    ) -> None:
        """Write ``/tracker/<side>/wrist``.

        Parameters
        ----------
        side : {"left", "right"}
        times : array_like, shape (n,)
            Sample times, s.
        positions : array_like, shape (n, 3)
            Wrist positions, m.
        quats : array_like, shape (n, 4)
            Wrist orientations ``(x, y, z, w)``.
        frame_id : str
            Frame of the poses.
        """
        topic, t, (p, q) = self._side_rows(
            "/tracker/{side}/wrist", side, times, positions=(positions, 3), quats=(quats, 4)
        )
        ns = self._ns(t)
        self.write_messages(topic, DEMO_CHANNELS[topic], ns, pose_messages(ns, p, q, frame_id))

    def write_glove(
        self,
        side: str,
        times: ArrayLike,
        angles: ArrayLike,
        names: Sequence[str] = HAND_JOINT_NAMES,
        frame_id: str | None = None,
    ) -> None:
        """Write ``/glove/<side>/joints``.

        Parameters
        ----------
        side : {"left", "right"}
        times : array_like, shape (n,)
            Sample times, s.
        angles : array_like, shape (n, 20)
            Finger joint angles, rad, in the order of ``names``.
        names : sequence of 20 str
        frame_id : str, optional
            Hand frame; default ``<side>_hand``.
        """
        topic, t, (a,) = self._side_rows("/glove/{side}/joints", side, times, angles=(angles, 20))
        if len(names) != 20:
            raise ValueError(f"{topic}: names must have 20 entries, got {len(names)}")
        ns = self._ns(t)
        msgs = joint_angle_messages(ns, side, names, a, frame_id or f"{side}_hand")
        self.write_messages(topic, DEMO_CHANNELS[topic], ns, msgs)

    def write_forces(self, side: str, times: ArrayLike, forces: ArrayLike) -> None:
        """Write ``/tactile/<side>/forces``.

        Parameters
        ----------
        side : {"left", "right"}
        times : array_like, shape (n,)
            Sample times, s.
        forces : array_like, shape (n, 5)
            Fingertip force magnitudes, N, in :data:`FINGERS` order.
        """
        topic, t, (f,) = self._side_rows("/tactile/{side}/forces", side, times, forces=(forces, 5))
        ns = self._ns(t)
        self.write_messages(topic, DEMO_CHANNELS[topic], ns, force_messages(ns, side, FINGERS, f))

    def write_objects(
        self,
        times: ArrayLike,
        poses: Mapping[str, tuple[ArrayLike, ArrayLike]],
        *,
        visible: Mapping[str, ArrayLike] | None = None,
        parent_frame: str = "world",
    ) -> None:
        """Write ``/vision/objects``: one ``FrameTransforms`` per vision frame.

        Parameters
        ----------
        times : array_like, shape (n,)
            Vision frame times, s.
        poses : mapping of str to (positions (n, 3), quats (n, 4))
            Pose of each object (child frame id = object id) in ``parent_frame``.
        visible : mapping of str to array_like of bool, shape (n,), optional
            Whether each object was detected in each frame (dropouts); frames where nothing is
            detected are not written.
        parent_frame : str
        """
        topic = "/vision/objects"
        t = _check_times(times, topic)
        arr = {
            oid: (
                _rows(p, 3, t, f"{topic}[{oid}]", "positions"),
                _rows(q, 4, t, f"{topic}[{oid}]", "quats"),
            )
            for oid, (p, q) in poses.items()
        }
        vis = None
        if visible is not None:
            vis = {oid: np.asarray(v, dtype=bool).reshape(-1) for oid, v in visible.items()}
            for oid, v in vis.items():
                if v.shape != t.shape:
                    raise ValueError(
                        f"{topic}[{oid}]: visible must have shape {t.shape}, got {v.shape}"
                    )
        ns, msgs = transforms_messages(self._ns(t), arr, parent_frame, vis)
        self.write_messages(topic, DEMO_CHANNELS[topic], ns, msgs)


def _rows(
    x: ArrayLike, k: int, t: NDArray[np.float64], where: str, name: str
) -> NDArray[np.float64]:
    a = check_points(x, k, name=f"{where}: {name}")
    if a.shape[0] != t.shape[0]:
        raise ValueError(f"{where}: {name} must have shape ({t.shape[0]}, {k}), got {a.shape}")
    return a
