"""Records of a read recording: per-stream numpy arrays, gaps, metadata (frozen dataclasses).

Times are float64 seconds relative to ``time_origin_ns`` (an integer nanosecond timestamp, the
earliest sample time floored to a whole second) so that absolute ROS clocks (~1.7e9 s) keep
nanosecond resolution in float64.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Finger order of force vectors and of the joint-angle blocks (thumb first).
FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "little")

#: Default names of the 20 glove joint angles (4 per finger, proximal to distal, §4.1.1).
HAND_JOINT_NAMES: tuple[str, ...] = tuple(
    f"{finger}_{joint}"
    for finger in FINGERS
    for joint in (
        ("cmc_abd", "cmc_flex", "mcp", "ip")
        if finger == "thumb"
        else ("mcp_abd", "mcp_flex", "pip", "dip")
    )
)

SIDES: tuple[str, ...] = ("left", "right")

#: Sensor modalities of a demonstration (§4.1.2), as reported by ``missing_modalities``.
MODALITIES: tuple[str, ...] = ("wrist", "glove", "tactile", "objects")


def _frozen(a: NDArray[Any]) -> NDArray[Any]:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Gap:
    """An interval without usable samples on one channel.

    Attributes
    ----------
    channel : str
        Source channel (MCAP topic; ``/vision/objects[bottle]`` for one object of a multi-object
        channel).
    t_start, t_end : float
        Last good sample before and first good sample after the gap, s (relative to the
        recording's ``time_origin_ns``); the recording's first/last sample time where the gap is
        open-ended.
    reason : str
        ``"dropout"`` (no samples for longer than the threshold), ``"nan"`` (samples dropped
        because they held NaN) or, in :class:`SyncedStreams`, ``"outside stream"`` (clock ticks
        before the stream's first or after its last sample).
    """

    channel: str
    t_start: float
    t_end: float
    reason: str = "dropout"

    @property
    def duration(self) -> float:
        """Length of the gap, s."""
        return self.t_end - self.t_start


@dataclass(frozen=True)
class PoseStream:
    """A stream of 6D poses (wrist tracker or one tracked object).

    Attributes
    ----------
    times : ndarray, shape (n,)
        Strictly increasing sample times, s.
    positions : ndarray, shape (n, 3)
        Positions, m.
    quats : ndarray, shape (n, 4)
        Orientations as quaternions ``(x, y, z, w)``.
    frame_id : str
        Frame the poses are expressed in.
    channel : str
        Source channel.
    """

    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    quats: NDArray[np.float64]
    frame_id: str = "world"
    channel: str = ""

    def __post_init__(self) -> None:
        n = _check_times(self.times, self.channel)
        _check_shape(self.positions, (n, 3), "positions", self.channel)
        _check_shape(self.quats, (n, 4), "quats", self.channel)
        for name in ("times", "positions", "quats"):
            object.__setattr__(self, name, _frozen(np.asarray(getattr(self, name), np.float64)))


#: An object pose stream from vision is a pose stream whose frame is the parent frame.
ObjectPosesStream = PoseStream


@dataclass(frozen=True)
class JointStream:
    """A stream of joint angles (data glove, or robot joints of a plan).

    Attributes
    ----------
    times : ndarray, shape (n,)
    positions : ndarray, shape (n, k)
        Joint angles, rad.
    names : tuple of str, length k
    channel : str
    """

    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    names: tuple[str, ...] = HAND_JOINT_NAMES
    channel: str = ""

    def __post_init__(self) -> None:
        n = _check_times(self.times, self.channel)
        _check_shape(self.positions, (n, len(self.names)), "positions", self.channel)
        object.__setattr__(self, "names", tuple(self.names))
        for name in ("times", "positions"):
            object.__setattr__(self, name, _frozen(np.asarray(getattr(self, name), np.float64)))


@dataclass(frozen=True)
class ForceStream:
    """A stream of fingertip force magnitudes.

    Attributes
    ----------
    times : ndarray, shape (n,)
    forces : ndarray, shape (n, k)
        Force magnitudes, N.
    fingers : tuple of str, length k
        Finger of each column (all of :data:`FINGERS` for pbd recordings; the mapped fingers
        for ROS 2 recordings).
    channel : str
    """

    times: NDArray[np.float64]
    forces: NDArray[np.float64]
    fingers: tuple[str, ...] = FINGERS
    channel: str = ""

    def __post_init__(self) -> None:
        n = _check_times(self.times, self.channel)
        _check_shape(self.forces, (n, len(self.fingers)), "forces", self.channel)
        object.__setattr__(self, "fingers", tuple(self.fingers))
        for name in ("times", "forces"):
            object.__setattr__(self, name, _frozen(np.asarray(getattr(self, name), np.float64)))


def _check_times(t: Any, channel: str) -> int:
    a = np.asarray(t, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{channel}: times must have shape (n,), got {a.shape}")
    return a.shape[0]


def _check_shape(a: Any, shape: tuple[int, ...], name: str, channel: str) -> None:
    got = np.shape(a)
    if got != shape:
        raise ValueError(f"{channel}: {name} must have shape {shape}, got {got}")


@dataclass(frozen=True)
class Recording:
    """One demonstration as read from MCAP (pbd JSON format or ROS 2).

    Attributes
    ----------
    path : str
        The file read.
    time_origin_ns : int
        Absolute time of ``t = 0``, ns.
    wrists : dict of str to PoseStream
        Wrist poses by hand side (``"left"``, ``"right"``).
    gloves : dict of str to JointStream
        Finger joint angles by side.
    forces : dict of str to ForceStream
        Fingertip forces by side.
    objects : dict of str to PoseStream
        Object poses by object id (vision).
    metadata : dict of str to dict
        MCAP metadata records by name, values JSON-decoded (``pbd.demo``, ``pbd.ground_truth``).
    attachments : dict of str to bytes
        Attachments by name (``scene.yaml``).
    gaps : tuple of Gap
        Dropouts longer than the threshold and dropped NaN samples, sorted by channel and time.
    missing_modalities : tuple of str
        Modalities of :data:`MODALITIES` with no stream in the file.
    source : str
        ``"pbd"`` (JSON/jsonschema recording) or ``"ros2"``.
    """

    path: str
    time_origin_ns: int
    wrists: dict[str, PoseStream] = field(default_factory=dict)
    gloves: dict[str, JointStream] = field(default_factory=dict)
    forces: dict[str, ForceStream] = field(default_factory=dict)
    objects: dict[str, PoseStream] = field(default_factory=dict)
    metadata: dict[str, dict[str, Any]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    gaps: tuple[Gap, ...] = ()
    missing_modalities: tuple[str, ...] = ()
    source: str = "pbd"

    def streams(self) -> dict[str, PoseStream | JointStream | ForceStream]:
        """All streams by stream key: ``wrist/<side>``, ``glove/<side>``, ``forces/<side>``,
        ``object/<id>``."""
        out: dict[str, PoseStream | JointStream | ForceStream] = {}
        out.update({f"wrist/{s}": v for s, v in self.wrists.items()})
        out.update({f"glove/{s}": v for s, v in self.gloves.items()})
        out.update({f"forces/{s}": v for s, v in self.forces.items()})
        out.update({f"object/{o}": v for o, v in self.objects.items()})
        return out


@dataclass(frozen=True)
class SyncedStreams:
    """All streams of a recording resampled to one clock (DESIGN §4.2).

    Attributes
    ----------
    times : ndarray, shape (m,)
        The common clock, s relative to ``time_origin_ns``; uniform at ``rate``.
    rate : float
        Sampling rate, Hz.
    time_origin_ns : int
    wrists, gloves, forces, objects : dict
        As in :class:`Recording`, every stream sampled at ``times``.
    valid : dict of str to ndarray of bool, shape (m,)
        Per stream key (see :meth:`Recording.streams`): False inside a gap longer than that
        stream's ``max_gap`` (the values there are interpolated across the gap but not measured)
        and outside the stream's own time range (the values there hold its first / last sample).
    gaps : tuple of Gap
        The flagged gaps (within the clock's span).
    metadata, attachments, missing_modalities, source, path
        Carried over from the recording.
    """

    times: NDArray[np.float64]
    rate: float
    time_origin_ns: int
    wrists: dict[str, PoseStream]
    gloves: dict[str, JointStream]
    forces: dict[str, ForceStream]
    objects: dict[str, PoseStream]
    valid: dict[str, NDArray[np.bool_]]
    gaps: tuple[Gap, ...] = ()
    metadata: dict[str, dict[str, Any]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    missing_modalities: tuple[str, ...] = ()
    source: str = "pbd"
    path: str = ""

    def streams(self) -> dict[str, PoseStream | JointStream | ForceStream]:
        """All streams by stream key, as :meth:`Recording.streams`."""
        return Recording.streams(self)  # type: ignore[arg-type]
