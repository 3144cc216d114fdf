"""Records of a task file: the task, its demonstration sources and the teacher script.

A teacher script (DESIGN.md §7) is a list of phases in time order. Every phase names its hand, a
duration range and, where the teacher makes an explicit subgoal pause (§4.1.3), a pause range.
Targets are relative to scene frames (``bottle/opening``), to a frame's pose at the start of the
demonstration (``bottle/bottom@start``) or to the moving frame's current pose (``current``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Phase kinds the teacher understands.
PHASE_KINDS: tuple[str, ...] = (
    "reach",
    "preshape",
    "grasp",
    "transport",
    "place",
    "pour",
    "upright",
    "rotate",
    "press",
    "release",
    "retreat",
)

#: Phase kinds that move the wrist to a target.
TARGET_KINDS: tuple[str, ...] = ("reach", "transport", "place", "retreat", "press")

#: Demonstration set names of a task file (DESIGN.md §4.1).
SETS: tuple[str, ...] = ("initial", "second")


def _frozen(a: Any) -> NDArray[np.float64]:
    arr = np.array(a, dtype=np.float64)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Target:
    """Goal of a moving frame.

    Attributes
    ----------
    frame : str
        ``<instance>[/<frame>]``, ``world``, ``<frame>@start`` or ``current``.
    offset : ndarray, shape (6,)
        Pose ``[x, y, z, rx, ry, rz]`` of the goal in ``frame`` (m, rad).
    orient : {"frame", "world", "keep"}
        How the goal orientation is formed (see ``schemas/task.schema.json``).
    yaw : tuple of float or None
        Per-demo random rotation range of the offset about the frame's z axis, rad.
    jitter : float
        Per-demo position noise (standard deviation per axis), m.
    tip : str or None
        Fingertip that goes to the goal position instead of the wrist.
    """

    frame: str
    offset: NDArray[np.float64] = field(default_factory=lambda: _frozen(np.zeros(6)))
    orient: str = "frame"
    yaw: tuple[float, float] | None = None
    jitter: float = 0.0
    tip: str | None = None

    @property
    def at_start(self) -> bool:
        """Whether the frame is taken at the start of the demonstration."""
        return self.frame.endswith("@start")

    @property
    def frame_id(self) -> str:
        """The frame id without ``@start``."""
        return self.frame.removesuffix("@start")


@dataclass(frozen=True, eq=False)
class Phase:
    """One phase of a teacher script (fields as in ``schemas/task.schema.json``).

    Attributes
    ----------
    kind : str
        One of :data:`PHASE_KINDS`.
    hand : {"left", "right", "both"}
    duration : tuple of float
        Duration range, s.
    pause : tuple of float or None
        Subgoal pause range after the phase, s; ``None`` = no pause.
    targets : Mapping[str, Target]
        Target per acting side (both sides for ``hand: both``).
    via : tuple of Target
        Intermediate targets passed without stopping.
    name : str
        Subgoal label.
    posture, object, moving, toward, frame, joint : str or None
    fingers : tuple of str or None
    force : tuple of float or None
        Force range, N.
    angle : tuple of float or None
        Rotation range, rad.
    axis : ndarray, shape (3,)
    depth : float
        Press depth, m.
    tilt : bool
    index : int
        Position in the script (for error messages and ground truth).
    """

    kind: str
    hand: str
    duration: tuple[float, float]
    pause: tuple[float, float] | None = None
    targets: Mapping[str, Target] = field(default_factory=lambda: MappingProxyType({}))
    via: tuple[Target, ...] = ()
    name: str = ""
    posture: str | None = None
    object: str | None = None
    moving: str | None = None
    fingers: tuple[str, ...] | None = None
    force: tuple[float, float] | None = None
    toward: str | None = None
    angle: tuple[float, float] | None = None
    frame: str | None = None
    axis: NDArray[np.float64] = field(default_factory=lambda: _frozen([0.0, 0.0, 1.0]))
    joint: str | None = None
    depth: float = 0.0
    tilt: bool = False
    index: int = 0

    @property
    def sides(self) -> tuple[str, ...]:
        """The acting sides."""
        return ("left", "right") if self.hand == "both" else (self.hand,)


@dataclass(frozen=True)
class Synthesize:
    """A demonstration set made by the teacher.

    Attributes
    ----------
    script : str
        ``script`` or ``second_script``.
    n : int
    seed : int
    mistakes : float
        Share of demonstrations with a teacher mistake (0-1).
    scene : str or None
        Scene name if the set uses another scene than the task.
    duration_scale : float
    """

    script: str
    n: int
    seed: int
    mistakes: float = 0.0
    scene: str | None = None
    duration_scale: float = 1.0


@dataclass(frozen=True)
class Recorded:
    """A demonstration set of recorded files.

    Attributes
    ----------
    paths : tuple of str
    """

    paths: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class Task:
    """A loaded task file (``workflows/tasks/<task>.yaml``).

    Attributes
    ----------
    name, scene, robot, description : str
    constraint_set : int
        1 or 2 (§4.2.3).
    hands : tuple of str
    demonstrations : Mapping[str, Synthesize | Recorded]
        By set name (``initial``, ``second``).
    scripts : Mapping[str, tuple of Phase]
        ``script`` and ``second_script`` where present.
    topics : Mapping or None
        ROS 2 topic roles (validated by :func:`pbd.io.validate_topics`).
    ingest, segment, params : Mapping
        Stage parameters.
    file : str or None
    """

    name: str
    scene: str
    robot: str
    constraint_set: int
    hands: tuple[str, ...]
    demonstrations: Mapping[str, Synthesize | Recorded]
    scripts: Mapping[str, tuple[Phase, ...]]
    topics: Mapping[str, Any] | None = None
    ingest: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    segment: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    params: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    description: str = ""
    file: str | None = None

    @property
    def sets(self) -> tuple[str, ...]:
        """Names of the demonstration sets, in :data:`SETS` order."""
        return tuple(s for s in SETS if s in self.demonstrations)

    def source(self, set_name: str) -> Synthesize | Recorded:
        """The source of one demonstration set.

        Raises
        ------
        KeyError
            If the task has no such set (the caller turns it into a :class:`PbdError`).
        """
        return self.demonstrations[set_name]

    def demo_ids(self, set_name: str, n: int | None = None) -> list[str]:
        """Demonstration ids of a set: ``demo_000``, ``demo_001``, ...

        For a recorded set the ids are the file stems; ``n`` overrides a synthesized set's size.
        """
        src = self.demonstrations[set_name]
        if isinstance(src, Recorded):
            return [p.rsplit("/", 1)[-1].rsplit(".", 1)[0] for p in src.paths]
        count = src.n if n is None else int(n)
        return [f"demo_{i:03d}" for i in range(count)]

    def scene_of(self, set_name: str) -> str:
        """Scene name used by a set (the task scene unless the set overrides it)."""
        src = self.demonstrations.get(set_name)
        if isinstance(src, Synthesize) and src.scene:
            return src.scene
        return self.scene
