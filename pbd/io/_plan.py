"""Plans as MCAP files (DESIGN §4.5): the :class:`Plan` record, densification, writing, reading.

A plan file holds everything needed to watch a planned motion in Foxglove and to check it with
any tool:

=========================  ===========================  ============================================
topic                      schema                       content
=========================  ===========================  ============================================
``/plan/joint_states``     ``pbd.JointState``           joint positions (rad / m) at every sample
``/plan/objects``          ``foxglove.FrameTransforms`` world pose of every object at every sample
``/plan/robot_links``      ``foxglove.FrameTransforms`` URDF tree transforms (``world`` -> root
                                                        link, parent link -> child link) so the 3D
                                                        panel places the robot's links
``/plan/region_frames``    ``foxglove.FrameTransforms`` world pose of each region reference
                                                        frame (e23, thesis §3.1.2): every sample
                                                        when it moves, once when fixed
``/plan/regions``          ``foxglove.SceneUpdate``     the active constraint regions as
                                                        primitives in their reference frame, one
                                                        entity per region, ``lifetime`` = its time
                                                        window; the region dict, constraint id and
                                                        window are kept in the entity metadata
``/robot_description``     ``std_msgs/msg/String``      the URDF text (one message at t = 0)
=========================  ===========================  ============================================

plus metadata ``pbd.plan`` (:data:`PLAN_METADATA_KEYS`: model path and sha256, scene, robot,
seed, success, progress, planning time, per-constraint success/failure counts), metadata
``pbd.plan.layout`` (robot base pose, grasp attachments, region frame motion) and the
attachments ``robot.urdf`` and ``scene.yaml``.

Regions are drawn as Foxglove primitives where one fits exactly (oriented box and axis-aligned
3-D hypercube as cubes, full spheres and ellipsoids as spheres, full cylinders and full cones as
cylinders with a bottom scale) and as triangle lists otherwise: sectors of spheres, cylinders
and cones are meshed in their (radius, azimuth, height/polar) parameter box, convex hulls by
their hull facets (a margin is approximated by the hull of the points dilated by an icosphere).
Unions are drawn as their parts; intersections and regions of dimension other than 3 have no
spatial picture and are not drawn (their dict is still stored).

Densification (:func:`densify`) inserts linearly interpolated joint samples (and slerped object
poses; attached objects are re-derived from the link they hang on, so they stay rigid with it)
until no named robot frame and no object moves more than 1 cm or 1 degree between consecutive
samples, and verifies the result with batch forward kinematics.

The record and the writer depend only on numpy and :mod:`pbd.spatial`; link poses for
``/plan/robot_links`` and forward kinematics for :func:`densify` are passed in by the caller
(see :func:`pbd.simulation.robot_link_poses`), so :mod:`pbd.io` stays below :mod:`pbd.world`.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation, Slerp

from pbd.io._errors import RecordingError
from pbd.io._mcapfile import CORRUPT_ERRORS, corrupt, open_mcap, read_attachments, read_metadata
from pbd.io._schemas import validate_message
from pbd.io._writer import JsonMcapWriter, ns_from_seconds, stamps, transform_dict
from pbd.spatial import (
    angle_between,
    invert_transform,
    matrix_from_rotvec,
    pose_from_transform,
    pq_from_transform,
    transform_e23,
    transform_from_pose,
    transform_from_pq,
)

#: Channels of a plan file: topic -> schema name (the first four are required when reading).
PLAN_CHANNELS: dict[str, str] = {
    "/plan/joint_states": "pbd.JointState",
    "/plan/objects": "foxglove.FrameTransforms",
    "/plan/regions": "foxglove.SceneUpdate",
    "/robot_description": "std_msgs/msg/String",
    "/plan/robot_links": "foxglove.FrameTransforms",
    "/plan/region_frames": "foxglove.FrameTransforms",
}
_REQUIRED = ("/plan/joint_states", "/plan/objects", "/plan/regions", "/robot_description")

#: Keys of the ``pbd.plan`` metadata record (DESIGN §4.5).
PLAN_METADATA_KEYS: tuple[str, ...] = (
    "model",
    "model_sha256",
    "scene",
    "robot",
    "seed",
    "success",
    "progress",
    "planning_time",
    "constraint_stats",
)

#: JSON Schema of ``/robot_description`` messages (the shape of ROS ``std_msgs/msg/String``).
ROBOT_DESCRIPTION_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "std_msgs/msg/String",
    "description": "The robot's URDF as one string (DESIGN 4.5).",
    "type": "object",
    "properties": {"data": {"type": "string"}},
    "required": ["data"],
}

#: Default densification limits: 1 cm and 1 degree between consecutive samples (DESIGN §4.5).
MAX_STEP = 0.01
MAX_ANGLE = math.radians(1.0)

_PALETTE = (
    (0.10, 0.70, 0.30),
    (0.20, 0.45, 0.90),
    (0.90, 0.50, 0.10),
    (0.75, 0.20, 0.75),
    (0.10, 0.70, 0.75),
    (0.85, 0.20, 0.20),
)
_ALPHA = 0.35


# --- records ---------------------------------------------------------------------------------


def _frozen(a: ArrayLike) -> NDArray[np.float64]:
    out = np.array(a, dtype=np.float64)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Attachment:
    """A grasp: ``object`` moves rigidly with robot frame ``link`` during ``[start, end]`` s.

    ``link`` is a URDF link or a named robot frame (``right/tcp``).
    """

    object: str
    link: str
    start: float
    end: float

    def __post_init__(self) -> None:
        if not self.end >= self.start:
            raise ValueError(f"attachment of {self.object!r}: end {self.end} < start {self.start}")

    def active(self, t: ArrayLike) -> NDArray[np.bool_]:
        """Whether the attachment holds at times ``t`` ``(n,)`` (closed interval)."""
        t = np.asarray(t, dtype=np.float64)
        return (t >= self.start) & (t <= self.end)


@dataclass(frozen=True, eq=False)
class PlanRegion:
    """An active constraint region shown with the plan.

    Attributes
    ----------
    constraint_id : str
    frame_id : str
        Name of the region's reference frame (e23 of the constraint, §3.1.2).
    T_world_frame : ndarray, shape (4, 4) or (n, 4, 4)
        Pose of the reference frame: fixed, or one per plan sample.
    region : Mapping
        The region dict (``Region.to_dict()``), in the reference frame.
    interval : tuple of float
        ``(start, end)`` time window in which the constraint is active, s.
    """

    constraint_id: str
    frame_id: str
    T_world_frame: NDArray[np.float64]
    region: Mapping[str, Any]
    interval: tuple[float, float]

    def __post_init__(self) -> None:
        T = _frozen(self.T_world_frame)
        if T.shape[-2:] != (4, 4) or T.ndim not in (2, 3):
            raise ValueError(
                f"region {self.constraint_id!r}: T_world_frame must have shape (4, 4) or "
                f"(n, 4, 4), got {T.shape}"
            )
        object.__setattr__(self, "T_world_frame", T)
        a, b = (float(v) for v in self.interval)
        if not b >= a:
            raise ValueError(f"region {self.constraint_id!r}: interval end {b} < start {a}")
        object.__setattr__(self, "interval", (a, b))
        if not isinstance(self.region, Mapping) or "type" not in self.region:
            raise ValueError(f"region {self.constraint_id!r}: region must be a dict with 'type'")
        object.__setattr__(self, "region", MappingProxyType(dict(self.region)))

    @property
    def moving(self) -> bool:
        """Whether the reference frame has one pose per plan sample."""
        return self.T_world_frame.ndim == 3

    @classmethod
    def for_constraint(
        cls,
        constraint: Any,
        T_world_e2: ArrayLike,
        T_world_e3: ArrayLike,
        interval: tuple[float, float],
    ) -> PlanRegion:
        """The region of a position constraint ``(e1, e2, e3)`` in its frame e23 (§3.1.2).

        Parameters
        ----------
        constraint : pbd.constraints.PositionConstraint
            Anything with ``id``, ``frames`` (e1, e2, e3) and ``region.to_dict()``. Only
            position constraints have a spatial region; the caller picks which to show.
        T_world_e2, T_world_e3 : array_like, shape (4, 4) or (n, 4, 4)
            Poses of e2 and e3: fixed or one per plan sample.
        interval : (start, end)
            Time window of the constraint, s.

        The frame id is ``e2`` when e2 = e3, else ``e23/<e2>|<e3>``.
        """
        _e1, e2, e3 = constraint.frames
        T = transform_e23(T_world_e2, T_world_e3)
        frame = e2 if e2 == e3 else f"e23/{e2}|{e3}"
        return cls(constraint.id, frame, T, constraint.region.to_dict(), interval)


@dataclass(frozen=True, eq=False)
class Plan:
    """A planned motion: robot joints and object poses over time, grasps, regions, metadata.

    Attributes
    ----------
    times : ndarray, shape (n,)
        Strictly increasing sample times, s, ``times[0] >= 0``.
    joint_names : tuple of str
        Robot joints in configuration order.
    positions : ndarray, shape (n, dof)
        Joint positions, rad (m for prismatic joints).
    object_poses : Mapping[str, ndarray (n, 4, 4)]
        World pose of every object at every sample.
    attachments : tuple of Attachment
        Which object hangs on which robot frame when.
    regions : tuple of PlanRegion
    metadata : Mapping
        The ``pbd.plan`` record; :func:`write_plan` requires :data:`PLAN_METADATA_KEYS`.
    T_world_base : ndarray, shape (4, 4)
        Robot base pose in the world.
    """

    times: NDArray[np.float64]
    joint_names: tuple[str, ...]
    positions: NDArray[np.float64]
    object_poses: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    attachments: tuple[Attachment, ...] = ()
    regions: tuple[PlanRegion, ...] = ()
    metadata: Mapping[str, Any] = field(default_factory=dict)
    T_world_base: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        t = _frozen(self.times)
        if t.ndim != 1 or t.size == 0:
            raise ValueError(f"plan times must have shape (n,) with n >= 1, got {t.shape}")
        if not np.all(np.isfinite(t)) or t[0] < 0 or np.any(np.diff(t) <= 0):
            raise ValueError("plan times must be finite, >= 0 and strictly increasing")
        names = tuple(str(j) for j in self.joint_names)
        q = _frozen(self.positions)
        if q.shape != (t.size, len(names)):
            raise ValueError(
                f"plan positions must have shape ({t.size}, {len(names)}), got {q.shape}"
            )
        if not np.all(np.isfinite(q)):
            raise ValueError("plan positions must be finite")
        poses = {}
        for name, T in self.object_poses.items():
            a = _frozen(T)
            if a.shape != (t.size, 4, 4):
                raise ValueError(
                    f"pose of object {name!r} must have shape ({t.size}, 4, 4), got {a.shape}"
                )
            poses[str(name)] = a
        for r in self.regions:
            if r.moving and r.T_world_frame.shape[0] != t.size:
                raise ValueError(
                    f"region {r.constraint_id!r}: moving frame needs {t.size} poses, "
                    f"got {r.T_world_frame.shape[0]}"
                )
        for a in self.attachments:
            if a.object not in poses:
                raise ValueError(f"attachment names unknown object {a.object!r}")
        base = _frozen(self.T_world_base)
        if base.shape != (4, 4):
            raise ValueError(f"T_world_base must have shape (4, 4), got {base.shape}")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "positions", q)
        object.__setattr__(self, "object_poses", MappingProxyType(poses))
        object.__setattr__(self, "attachments", tuple(self.attachments))
        object.__setattr__(self, "regions", tuple(self.regions))
        object.__setattr__(self, "metadata", MappingProxyType(dict(self.metadata)))
        object.__setattr__(self, "T_world_base", base)

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.times.size)

    @property
    def duration(self) -> float:
        """``times[-1] - times[0]``, s."""
        return float(self.times[-1] - self.times[0])

    def attached_to(self, t: float) -> dict[str, str]:
        """Object -> robot frame for the attachments holding at time ``t``."""
        return {a.object: a.link for a in self.attachments if a.start <= t <= a.end}

    def segment_boundaries(self) -> NDArray[np.float64]:
        """Sorted distinct times where attachments or region windows start or end, clipped to
        the plan, shape ``(m,)``."""
        ts = [a.start for a in self.attachments] + [a.end for a in self.attachments]
        ts += [v for r in self.regions for v in r.interval]
        t = np.clip(np.asarray(ts, dtype=np.float64), self.times[0], self.times[-1])
        return np.unique(t)


class FrameKinematics(Protocol):
    """What :func:`densify` needs of a kinematics object (:class:`pbd.world.Kinematics`)."""

    joint_names: tuple[str, ...]

    def batch_fk(
        self, Q: ArrayLike, frames: Sequence[str] | None = None, T_w_root: ArrayLike | None = None
    ) -> dict[str, NDArray[np.float64]]: ...


def plan_metadata(
    *,
    model: str,
    model_sha256: str,
    scene: str,
    robot: str,
    seed: int | None,
    success: bool,
    progress: int,
    planning_time: float,
    constraint_stats: Mapping[str, Mapping[str, int]] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """The ``pbd.plan`` metadata dict with every required key.

    ``constraint_stats`` maps constraint id to ``{"success": int, "failure": int}`` (the
    inconsistency statistics of §4.5.2); ``progress`` is the index of the last reached subgoal.
    """
    return {
        "model": str(model),
        "model_sha256": str(model_sha256),
        "scene": str(scene),
        "robot": str(robot),
        "seed": seed,
        "success": bool(success),
        "progress": int(progress),
        "planning_time": float(planning_time),
        "constraint_stats": {
            str(k): {"success": int(v.get("success", 0)), "failure": int(v.get("failure", 0))}
            for k, v in (constraint_stats or {}).items()
        },
        **extra,
    }


# --- interpolation and densification ----------------------------------------------------------


def interpolate_poses(
    times: NDArray[np.float64], T: NDArray[np.float64], query: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Poses ``(m, 4, 4)`` at ``query`` from ``T`` ``(n, 4, 4)`` at ``times``: linear
    positions, slerped rotations (clipped to the time range)."""
    p, q = pq_from_transform(T)
    tq = np.clip(query, times[0], times[-1])
    if times.size == 1:
        return np.repeat(T, tq.size, axis=0)
    pos = np.stack([np.interp(tq, times, p[:, i]) for i in range(3)], axis=1)
    rot = Slerp(times, Rotation.from_quat(q))(tq).as_quat()
    return transform_from_pq(pos, rot)


def _interp_rows(
    times: NDArray[np.float64], X: NDArray[np.float64], query: NDArray[np.float64]
) -> NDArray[np.float64]:
    i = np.clip(np.searchsorted(times, query, side="right") - 1, 0, max(times.size - 2, 0))
    if times.size == 1:
        return np.repeat(X, query.size, axis=0)
    f = ((query - times[i]) / (times[i + 1] - times[i]))[:, None]
    return X[i] + f * (X[i + 1] - X[i])


def step_sizes(
    plan: Plan, kin: FrameKinematics, frames: Sequence[str] | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Largest motion of any robot frame or object between consecutive samples.

    Parameters
    ----------
    plan : Plan
    kin : Kinematics
        Forward kinematics of the plan's robot (joint order must match ``plan.joint_names``).
    frames : sequence of str, optional
        Robot frames to check; default every frame ``kin`` knows.

    Returns
    -------
    translation : ndarray, shape (n - 1,)
        Largest frame displacement per interval, m.
    rotation : ndarray, shape (n - 1,)
        Largest frame rotation angle per interval, rad.
    """
    Ts = _all_frame_poses(plan, kin, frames)
    if plan.n < 2 or not Ts:
        return np.zeros(max(plan.n - 1, 0)), np.zeros(max(plan.n - 1, 0))
    T = np.stack(Ts, axis=0)  # (f, n, 4, 4)
    d = np.linalg.norm(np.diff(T[..., :3, 3], axis=1), axis=-1)
    a = angle_between(T[:, :-1, :3, :3], T[:, 1:, :3, :3])
    return d.max(axis=0), a.max(axis=0)


def _all_frame_poses(
    plan: Plan, kin: FrameKinematics, frames: Sequence[str] | None
) -> list[NDArray[np.float64]]:
    if tuple(kin.joint_names) != plan.joint_names:
        raise ValueError("kinematics joint names differ from the plan's joint names")
    fk = kin.batch_fk(plan.positions, frames, T_w_root=plan.T_world_base)
    return [*fk.values(), *plan.object_poses.values()]


def _rigid_attachments(
    plan: Plan, kin: FrameKinematics, times: NDArray[np.float64], Q: NDArray[np.float64]
) -> dict[str, NDArray[np.float64]]:
    """Object poses at ``times`` by interpolation, with attached objects re-derived from FK."""
    poses = {name: interpolate_poses(plan.times, T, times) for name, T in plan.object_poses.items()}
    for a in plan.attachments:
        inside = np.flatnonzero(a.active(plan.times))
        mask = a.active(times)
        if inside.size == 0 or not mask.any():
            continue
        # The grasp transform is taken at the first plan sample of the attachment: the planner
        # placed object and link there, every later pose follows the link.
        i0 = int(inside[0])
        T_w_l0 = kin.batch_fk(plan.positions[i0 : i0 + 1], [a.link], plan.T_world_base)[a.link][0]
        T_l_o = invert_transform(T_w_l0) @ plan.object_poses[a.object][i0]
        T_w_l = kin.batch_fk(Q[mask], [a.link], plan.T_world_base)[a.link]
        poses[a.object][mask] = T_w_l @ T_l_o
    return poses


def densify(
    plan: Plan,
    kin: FrameKinematics,
    frames: Sequence[str] | None = None,
    *,
    max_step: float = MAX_STEP,
    max_angle: float = MAX_ANGLE,
    max_rounds: int = 20,
) -> Plan:
    """Insert samples until no frame moves more than ``max_step`` / ``max_angle`` per step.

    Joint positions (and times) are interpolated linearly between the original samples, object
    and moving region-frame poses are slerped, and objects inside an attachment follow their
    link by forward kinematics. Each round subdivides every interval by the ratio of its worst
    step to the limit; the loop ends when :func:`step_sizes` verifies the limits.

    Parameters
    ----------
    plan : Plan
    kin : Kinematics
        Forward kinematics of the plan's robot (``batch_fk``).
    frames : sequence of str, optional
        Robot frames to check (default all links and named frames of ``kin``).
    max_step : float
        Metres (DESIGN §4.5: 0.01).
    max_angle : float
        Radians (DESIGN §4.5: 1 degree).
    max_rounds : int

    Returns
    -------
    Plan
        The original samples plus the inserted ones (regions and attachments unchanged).

    Raises
    ------
    ValueError
        If the limits are not reached within ``max_rounds`` (a discontinuous plan).
    """
    if not (max_step > 0 and max_angle > 0):
        raise ValueError(f"max_step and max_angle must be > 0, got {max_step}, {max_angle}")
    src = plan
    times = plan.times
    for _ in range(max_rounds):
        d, a = step_sizes(plan, kin, frames)
        k = np.maximum(np.ceil(np.maximum(d / max_step, a / max_angle) - 1e-12), 1).astype(int)
        if np.all(k <= 1):
            return plan
        # The subdivision is computed on the current samples but interpolated from the
        # original plan, so every inserted sample lies on the original piecewise-linear path.
        frac = [np.arange(kk) / kk for kk in k]
        new_t = np.concatenate(
            [times[i] + f * (times[i + 1] - times[i]) for i, f in enumerate(frac)] + [times[-1:]]
        )
        Q = _interp_rows(src.times, src.positions, new_t)
        poses = _rigid_attachments(src, kin, new_t, Q)
        regions = tuple(
            replace(r, T_world_frame=interpolate_poses(src.times, r.T_world_frame, new_t))
            if r.moving
            else r
            for r in src.regions
        )
        plan = replace(plan, times=new_t, positions=Q, object_poses=poses, regions=regions)
        times = new_t
    d, a = step_sizes(plan, kin, frames)
    if d.size and (d.max() > max_step or a.max() > max_angle):
        raise ValueError(
            f"densify: still {d.max():.4f} m / {math.degrees(a.max()):.3f} deg per step after "
            f"{max_rounds} rounds (is the plan discontinuous?)"
        )
    return plan


# --- region geometry --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class RegionShape:
    """One drawable piece of a region, in the region's reference frame.

    Attributes
    ----------
    kind : {"cube", "sphere", "cylinder", "mesh"}
    T_frame_shape : ndarray, shape (4, 4)
        Pose of the primitive (centre; cylinder axis along z).
    size : ndarray, shape (3,)
        Primitive extents (full widths / diameters / height), m.
    bottom_scale, top_scale : float
        Cylinder end diameters relative to ``size`` (a cone has one of them < 1).
    vertices : ndarray, shape (v, 3) or None
        Mesh vertices in the reference frame (``kind == "mesh"``).
    faces : ndarray, shape (f, 3) or None
        Vertex indices of the mesh triangles.
    """

    kind: str
    T_frame_shape: NDArray[np.float64]
    size: NDArray[np.float64]
    bottom_scale: float = 1.0
    top_scale: float = 1.0
    vertices: NDArray[np.float64] | None = None
    faces: NDArray[np.int64] | None = None

    def mesh(self) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """A triangle mesh ``(vertices (v, 3), faces (f, 3))`` in the reference frame."""
        if self.kind == "mesh":
            assert self.vertices is not None and self.faces is not None
            return self.vertices, self.faces
        # trimesh is imported here only: reading and writing plans does not need it.
        import trimesh

        if self.kind == "cube":
            m = trimesh.creation.box(extents=self.size)
            V, F = np.asarray(m.vertices), np.asarray(m.faces)
        elif self.kind == "sphere":
            m = trimesh.creation.icosphere(subdivisions=2)
            V, F = np.asarray(m.vertices) * (self.size / 2), np.asarray(m.faces)
        else:
            r, h = self.size[0] / 2, self.size[2]

            def fr(u, v, w):
                rho = u * r * (self.bottom_scale + (self.top_scale - self.bottom_scale) * w)
                return np.stack([rho * np.cos(v), rho * np.sin(v), (w - 0.5) * h], axis=-1)

            V, F = _param_box_mesh(
                fr,
                (0.0, 1.0),
                (0.0, 2 * math.pi),
                (0.0, 1.0),
                (1, 32, 1),
                skip={(0, 0), (1, 0), (1, 1)},
            )
        V = V @ self.T_frame_shape[:3, :3].T + self.T_frame_shape[:3, 3]
        return V, F.astype(np.int64)


def _param_box_mesh(
    fn: Any,
    ur: tuple[float, float],
    vr: tuple[float, float],
    wr: tuple[float, float],
    segs: tuple[int, int, int],
    skip: set[tuple[int, int]] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Surface of the parameter box ``ur x vr x wr`` mapped by ``fn(u, v, w) -> (..., 3)``.

    Each of the six faces is a grid with ``segs`` segments along its two free axes; faces in
    ``skip`` (``(axis, 0 or 1)``) are left out (degenerate or coinciding faces).
    """
    ranges = (ur, vr, wr)
    verts, faces = [], []
    offset = 0
    for axis in range(3):
        a, b = [i for i in range(3) if i != axis]
        for side in (0, 1):
            if skip and (axis, side) in skip:
                continue
            ga = np.linspace(*ranges[a], segs[a] + 1)
            gb = np.linspace(*ranges[b], segs[b] + 1)
            A, B = np.meshgrid(ga, gb, indexing="ij")
            P = np.empty((*A.shape, 3))
            P[..., axis] = ranges[axis][side]
            P[..., a], P[..., b] = A, B
            V = fn(P[..., 0], P[..., 1], P[..., 2]).reshape(-1, 3)
            na, nb = A.shape
            idx = np.arange(na * nb).reshape(na, nb)
            c00, c01 = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
            c10, c11 = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
            F = np.concatenate([np.stack([c00, c10, c11], 1), np.stack([c00, c11, c01], 1)])
            verts.append(V)
            faces.append(F + offset)
            offset += V.shape[0]
    return np.concatenate(verts), np.concatenate(faces).astype(np.int64)


def _frame(d: Mapping[str, Any]) -> NDArray[np.float64]:
    T = np.eye(4)
    T[:3, :3] = matrix_from_rotvec(np.asarray(d.get("rotation", [0.0, 0.0, 0.0]), dtype=float))
    T[:3, 3] = np.asarray(d["center"], dtype=float)
    return T


def _at(T: NDArray[np.float64], local: ArrayLike) -> NDArray[np.float64]:
    out = T.copy()
    out[:3, 3] = T[:3, :3] @ np.asarray(local, dtype=float) + T[:3, 3]
    return out


def _mesh_shape(T: NDArray[np.float64], V: NDArray, F: NDArray) -> RegionShape:
    Vw = V @ T[:3, :3].T + T[:3, 3]
    return RegionShape("mesh", np.eye(4), np.zeros(3), vertices=Vw, faces=F.astype(np.int64))


def region_shapes(region: Mapping[str, Any]) -> list[RegionShape]:
    """Drawable pieces of a region dict (``Region.to_dict()``) in its reference frame.

    Returns an empty list for regions without a 3-D picture (dimension other than 3,
    intersections). Unknown keys or types raise ``ValueError``.
    """
    kind = region.get("type")
    full = 2 * math.pi - 1e-9
    if kind == "union":
        return [s for r in region["regions"] for s in region_shapes(r)]
    if kind == "intersection":
        return []
    if kind == "hypercube":
        c = np.asarray(region["center"], dtype=float)
        if c.size != 3:
            return []
        lo, hi = np.asarray(region["lower"], dtype=float), np.asarray(region["upper"], dtype=float)
        T = np.eye(4)
        T[:3, 3] = c + (lo + hi) / 2
        return [RegionShape("cube", T, hi - lo)]
    if kind == "box":
        lo, hi = np.asarray(region["lower"], dtype=float), np.asarray(region["upper"], dtype=float)
        return [RegionShape("cube", _at(_frame(region), (lo + hi) / 2), hi - lo)]
    if kind == "sphere":
        T = _frame(region)
        (r0, r1), (a0, a1), (p0, p1) = region["radius"], region["angle"], region["polar"]
        if r0 <= 0 and a1 - a0 >= full and p0 <= 0 and p1 >= math.pi - 1e-9:
            return [RegionShape("sphere", T, np.full(3, 2 * r1))]

        def fs(r, phi, th):
            return np.stack(
                [r * np.sin(th) * np.cos(phi), r * np.sin(th) * np.sin(phi), r * np.cos(th)], -1
            )

        skip = _sector_skip(r0 <= 0, a1 - a0 >= full)
        if p0 <= 0:
            skip.add((2, 0))
        if p1 >= math.pi - 1e-9:
            skip.add((2, 1))
        V, F = _param_box_mesh(fs, (r0, r1), (a0, a1), (p0, p1), (1, _arc_segs(a1 - a0), 16), skip)
        return [_mesh_shape(T, V, F)]
    if kind == "cylinder":
        T = _frame(region)
        (r0, r1), (a0, a1), (h0, h1) = region["radius"], region["angle"], region["height"]
        if r0 <= 0 and a1 - a0 >= full:
            return [RegionShape("cylinder", _at(T, (0, 0, (h0 + h1) / 2)), _sz(2 * r1, h1 - h0))]

        def fc(rho, phi, z):
            return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], -1)

        skip = _sector_skip(r0 <= 0, a1 - a0 >= full)
        V, F = _param_box_mesh(fc, (r0, r1), (a0, a1), (h0, h1), (1, _arc_segs(a1 - a0), 1), skip)
        return [_mesh_shape(T, V, F)]
    if kind == "cone":
        T = _frame(region)
        (h0, h1), (a0, a1), (p0, p1) = region["height"], region["angle"], region["polar"]
        if p0 <= 0 and a1 - a0 >= full and h1 > 0:
            return [
                RegionShape(
                    "cylinder",
                    _at(T, (0, 0, (h0 + h1) / 2)),
                    _sz(2 * h1 * math.tan(p1), h1 - h0),
                    bottom_scale=h0 / h1,
                    top_scale=1.0,
                )
            ]

        def fk(h, phi, th):
            rho = h * np.tan(th)
            return np.stack([rho * np.cos(phi), rho * np.sin(phi), h], -1)

        skip = _sector_skip(False, a1 - a0 >= full)
        if h0 <= 0:
            skip.add((0, 0))
        if p0 <= 0:
            skip.add((2, 0))
        V, F = _param_box_mesh(fk, (h0, h1), (a0, a1), (p0, p1), (1, _arc_segs(a1 - a0), 2), skip)
        return [_mesh_shape(T, V, F)]
    if kind == "convex_hull":
        P = np.asarray(region["points"], dtype=float)
        if P.ndim != 2 or P.shape[1] != 3:
            return []
        import trimesh

        margin = float(region.get("margin", 0.0))
        if margin > 0:
            ico = np.asarray(trimesh.creation.icosphere(subdivisions=1).vertices)
            P = (P[:, None, :] + margin * ico[None]).reshape(-1, 3)
        try:
            hull = trimesh.convex.convex_hull(P)
        except Exception:  # noqa: BLE001 - Qhull raises its own error types on flat input
            return []
        return [_mesh_shape(np.eye(4), np.asarray(hull.vertices), np.asarray(hull.faces))]
    if kind == "ellipsoid_sequence":
        C = np.asarray(region["centers"], dtype=float)
        if C.ndim != 2 or C.shape[1] != 3:
            return []
        S = np.asarray(region["covariances"], dtype=float)
        lam, Q = np.linalg.eigh(0.5 * (S + np.swapaxes(S, 1, 2)))
        Q = Q * np.where(np.linalg.det(Q) < 0, -1.0, 1.0)[:, None, None]
        a = float(region.get("n_std", 3.0)) * np.sqrt(np.maximum(lam, 0))
        a = a + float(region.get("margin", 0.0))
        out = []
        for c, R, ax in zip(C, Q, a, strict=True):
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, c
            out.append(RegionShape("sphere", T, 2 * ax))
        return out
    raise ValueError(f"unknown region type {kind!r}")


def _sz(diameter: float, height: float) -> NDArray[np.float64]:
    return np.array([diameter, diameter, height], dtype=float)


def _arc_segs(width: float) -> int:
    return max(2, int(math.ceil(32 * min(width, 2 * math.pi) / (2 * math.pi))))


def _sector_skip(inner_zero: bool, full_circle: bool) -> set[tuple[int, int]]:
    skip: set[tuple[int, int]] = set()
    if inner_zero:
        skip.add((0, 0))
    if full_circle:
        skip |= {(1, 0), (1, 1)}
    return skip


# --- Foxglove messages ------------------------------------------------------------------------


def _vec3(v: ArrayLike) -> dict[str, float]:
    x, y, z = (float(c) for c in np.asarray(v).reshape(3))
    return {"x": x, "y": y, "z": z}


def _pose(T: NDArray[np.float64]) -> dict[str, Any]:
    p, q = pq_from_transform(T)
    return {"position": _vec3(p), "orientation": dict(zip("xyzw", q.tolist(), strict=True))}


def scene_entity(
    region: PlanRegion, entity_id: str, color: tuple[float, float, float], origin_ns: int = 0
) -> dict[str, Any]:
    """One ``foxglove.SceneEntity`` dict drawing ``region`` in its reference frame."""
    rgba = {"r": color[0], "g": color[1], "b": color[2], "a": _ALPHA}
    ent: dict[str, Any] = {
        "timestamp": stamps(ns_from_seconds([region.interval[0]], origin_ns))[0],
        "frame_id": region.frame_id,
        "id": entity_id,
        "lifetime": _duration(region.interval[1] - region.interval[0]),
        "frame_locked": True,
        "metadata": [
            {"key": "constraint_id", "value": region.constraint_id},
            {"key": "region", "value": json.dumps(dict(region.region), sort_keys=True)},
            {"key": "interval", "value": json.dumps(list(region.interval))},
            {"key": "frame_motion", "value": "moving" if region.moving else "fixed"},
        ],
        "cubes": [],
        "spheres": [],
        "cylinders": [],
        "triangles": [],
    }
    for s in region_shapes(region.region):
        if s.kind == "cube":
            ent["cubes"].append(
                {"pose": _pose(s.T_frame_shape), "size": _vec3(s.size), "color": rgba}
            )
        elif s.kind == "sphere":
            ent["spheres"].append(
                {"pose": _pose(s.T_frame_shape), "size": _vec3(s.size), "color": rgba}
            )
        elif s.kind == "cylinder":
            ent["cylinders"].append(
                {
                    "pose": _pose(s.T_frame_shape),
                    "size": _vec3(s.size),
                    "bottom_scale": float(s.bottom_scale),
                    "top_scale": float(s.top_scale),
                    "color": rgba,
                }
            )
        else:
            V, F = s.mesh()
            pts = V[F.reshape(-1)]
            ent["triangles"].append(
                {
                    "pose": _pose(np.eye(4)),
                    "points": [{"x": x, "y": y, "z": z} for x, y, z in pts.tolist()],
                    "color": rgba,
                    "colors": [],
                    "indices": [],
                }
            )
    return ent


def _duration(seconds: float) -> dict[str, int]:
    ns = int(round(seconds * 1e9))
    # Zero lifetime means "forever" in Foxglove: an instantaneous window lasts one nanosecond.
    ns = max(ns, 1)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _transforms(
    ns: NDArray[np.int64], frames: Sequence[tuple[str, str, NDArray[np.float64]]]
) -> list[dict[str, Any]]:
    """``FrameTransforms`` messages, one per time: ``frames`` = (parent, child, T (n, 4, 4))."""
    cols = []
    for parent, child, T in frames:
        p, q = pq_from_transform(T)
        cols.append((parent, child, p.tolist(), q.tolist()))
    return [
        {"transforms": [transform_dict(ts, par, ch, p[i], q[i]) for par, ch, p, q in cols]}
        for i, ts in enumerate(stamps(ns))
    ]


class _PlanWriter(JsonMcapWriter):
    """A JSON MCAP writer that can also register the inline ``/robot_description`` schema."""

    def add_inline_channel(self, topic: str, schema_name: str, schema: Mapping[str, Any]) -> None:
        sid = self._writer.register_schema(
            name=schema_name, encoding="jsonschema", data=json.dumps(schema).encode()
        )
        self._schemas[schema_name] = sid
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding="json", schema_id=sid
        )


def _entity_ids(regions: Sequence[PlanRegion]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for r in regions:
        k = seen.get(r.constraint_id, 0)
        seen[r.constraint_id] = k + 1
        out.append(r.constraint_id if k == 0 else f"{r.constraint_id}#{k}")
    return out


def write_plan(
    path: str | os.PathLike[str],
    plan: Plan,
    urdf_text: str,
    scene_yaml: str,
    *,
    link_poses: Mapping[str, ArrayLike] | None = None,
    link_parents: Mapping[str, str | None] | None = None,
) -> None:
    """Write ``plan`` as an MCAP file (DESIGN §4.5), atomically.

    Parameters
    ----------
    path : path-like
    plan : Plan
        ``plan.metadata`` must hold :data:`PLAN_METADATA_KEYS` (see :func:`plan_metadata`).
    urdf_text : str
        The robot URDF (``/robot_description`` and attachment ``robot.urdf``).
    scene_yaml : str
        The scene of the plan (attachment ``scene.yaml``).
    link_poses : mapping of str to array (n, 4, 4), optional
        World poses of the robot links at every sample; with ``link_parents`` (link -> parent
        link, ``None`` for the root) they become ``/plan/robot_links``
        (:func:`pbd.simulation.robot_link_poses` computes both).

    Raises
    ------
    ValueError
        Missing metadata keys, link poses of the wrong shape, non-finite values.
    """
    missing = [k for k in PLAN_METADATA_KEYS if k not in plan.metadata]
    if missing:
        raise ValueError(f"plan metadata lacks {', '.join(missing)}")
    if (link_poses is None) != (link_parents is None):
        raise ValueError("give link_poses and link_parents together")
    links: list[tuple[str, str, NDArray[np.float64]]] = []
    if link_poses is not None and link_parents is not None:
        L = {k: np.asarray(v, dtype=np.float64) for k, v in link_poses.items()}
        for name, T in L.items():
            if T.shape != (plan.n, 4, 4):
                raise ValueError(
                    f"link {name!r}: poses must have shape ({plan.n}, 4, 4), got {T.shape}"
                )
            parent = link_parents.get(name)
            if parent is None or parent not in L:
                links.append(("world", name, T))
            else:
                links.append((parent, name, invert_transform(L[parent]) @ T))
    ns = ns_from_seconds(plan.times)
    ids = _entity_ids(plan.regions)
    layout = {
        "base_pose": pose_from_transform(plan.T_world_base).tolist(),
        "attachments": [
            {"object": a.object, "link": a.link, "start": a.start, "end": a.end}
            for a in plan.attachments
        ],
        "regions": [
            {"entity": e, "constraint_id": r.constraint_id, "frame_id": r.frame_id}
            for e, r in zip(ids, plan.regions, strict=True)
        ],
    }
    with _PlanWriter(path) as w:
        w.add_metadata("pbd.plan", dict(plan.metadata))
        w.add_metadata("pbd.plan.layout", layout)
        w.add_attachment("robot.urdf", urdf_text, "application/xml")
        w.add_attachment("scene.yaml", scene_yaml, "application/yaml")
        w.add_inline_channel(
            "/robot_description", PLAN_CHANNELS["/robot_description"], ROBOT_DESCRIPTION_SCHEMA
        )
        w.write_messages("/robot_description", "", ns[:1], [{"data": urdf_text}])
        w.write_joint_states("/plan/joint_states", plan.times, plan.joint_names, plan.positions)
        objs = [("world", name, T) for name, T in plan.object_poses.items()]
        obj_msgs = _transforms(ns, objs) if objs else [{"transforms": []} for _ in range(plan.n)]
        w.write_messages("/plan/objects", PLAN_CHANNELS["/plan/objects"], ns, obj_msgs)
        if links:
            w.write_messages(
                "/plan/robot_links", PLAN_CHANNELS["/plan/robot_links"], ns, _transforms(ns, links)
            )
        _write_regions(w, plan, ns, ids, {name for _p, name, _T in links})


def _write_regions(
    w: JsonMcapWriter, plan: Plan, ns: NDArray[np.int64], ids: list[str], link_names: set[str]
) -> None:
    w.add_channel("/plan/regions", PLAN_CHANNELS["/plan/regions"])
    fixed: dict[str, NDArray[np.float64]] = {}
    moving: dict[str, NDArray[np.float64]] = {}
    # A reference frame named like an object or a robot link is already in the transform tree:
    # a second parent would make Foxglove's tree ambiguous.
    published = {"world", *plan.object_poses, *link_names}
    for r in plan.regions:
        if r.frame_id in published or r.frame_id in fixed or r.frame_id in moving:
            continue
        if r.moving:
            moving[r.frame_id] = r.T_world_frame
        else:
            fixed[r.frame_id] = r.T_world_frame
    if fixed or moving:
        frames = [("world", f, np.repeat(T[None], plan.n, 0)) for f, T in fixed.items()]
        frames += [("world", f, T) for f, T in moving.items()]
        msgs = _transforms(ns, frames)
        if not moving:
            # Fixed frames need one transform only; Foxglove keeps the latest one.
            msgs, sel = msgs[:1], ns[:1]
        else:
            sel = ns
        w.write_messages("/plan/region_frames", PLAN_CHANNELS["/plan/region_frames"], sel, msgs)
    starts: dict[float, list[dict[str, Any]]] = {}
    for k, (r, eid) in enumerate(zip(plan.regions, ids, strict=True)):
        ent = scene_entity(r, eid, _PALETTE[k % len(_PALETTE)])
        starts.setdefault(r.interval[0], []).append(ent)
    if starts:
        keys = sorted(starts)
        w.write_messages(
            "/plan/regions",
            PLAN_CHANNELS["/plan/regions"],
            ns_from_seconds(keys),
            [{"deletions": [], "entities": starts[t]} for t in keys],
        )


# --- reading ----------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PlanFile:
    """Everything in a plan file.

    Attributes
    ----------
    plan : Plan
    urdf_text : str
    scene_yaml : str
    link_poses : Mapping[str, ndarray (n, 4, 4)]
        World poses of the robot links from ``/plan/robot_links`` (empty when absent).
    """

    plan: Plan
    urdf_text: str
    scene_yaml: str
    link_poses: Mapping[str, NDArray[np.float64]]


def read_plan(path: str | os.PathLike[str]) -> Plan:
    """Read a plan file written by :func:`write_plan`.

    Raises
    ------
    RecordingError
        One line naming the file and the channel / timestamp: not an MCAP, truncated, a missing
        channel, metadata or attachment, a schema-invalid message, inconsistent samples.
    """
    return read_plan_file(path).plan


def _ts_seconds(msg: Any) -> float:
    ts = msg["timestamp"]
    return ts["sec"] + ts["nsec"] * 1e-9


def read_plan_file(path: str | os.PathLike[str]) -> PlanFile:
    """Read a plan file with its URDF, scene and robot link poses (see :func:`read_plan`)."""
    p = os.fspath(path)
    with open_mcap(p) as (reader, summary, _profile):
        have: dict[str, str] = {}
        for ch in summary.channels.values():
            schema = summary.schemas.get(ch.schema_id)
            have[ch.topic] = schema.name if schema is not None else "<none>"
            if ch.topic in PLAN_CHANNELS and ch.message_encoding != "json":
                raise RecordingError(
                    f"message encoding {ch.message_encoding!r}, expected 'json'",
                    file=p,
                    where=f"channel {ch.topic}",
                )
        missing = [t for t in _REQUIRED if t not in have]
        if missing:
            listing = ", ".join(sorted(have)) or "none"
            raise RecordingError(
                f"not a plan file: missing channel(s) {', '.join(missing)}; the file has: "
                f"{listing}",
                file=p,
            )
        for t, s in have.items():
            if t in PLAN_CHANNELS and s != PLAN_CHANNELS[t]:
                raise RecordingError(
                    f"schema {s!r}, expected {PLAN_CHANNELS[t]!r}", file=p, where=f"channel {t}"
                )
        # Other channels (a user's annotations) are left alone.
        known = [t for t in have if t in PLAN_CHANNELS]
        data: dict[str, list[tuple[int, bytes]]] = {t: [] for t in known}
        try:
            for _s, ch, msg in reader.iter_messages(topics=known, log_time_order=True):
                data[ch.topic].append((msg.log_time, msg.data))
        except CORRUPT_ERRORS as exc:
            raise corrupt(p, exc) from exc
        metadata = read_metadata(reader, p)
        attachments = read_attachments(reader, p)
    for name in ("pbd.plan", "pbd.plan.layout"):
        if name not in metadata:
            raise RecordingError(f"metadata record {name!r} missing", file=p)
    for name in ("robot.urdf", "scene.yaml"):
        if name not in attachments:
            raise RecordingError(f"attachment {name!r} missing", file=p)
    msgs = {t: _decode(p, t, have[t], blobs) for t, blobs in data.items()}

    js = msgs["/plan/joint_states"]
    if not js:
        raise RecordingError("no messages", file=p, where="channel /plan/joint_states")
    names = tuple(js[0]["names"])
    try:
        times = np.array([_ts_seconds(m) for m in js], dtype=np.float64)
        ns = np.array([m["timestamp"]["sec"] * 1_000_000_000 + m["timestamp"]["nsec"] for m in js])
        rows = [m["positions"] for m in js]
        for i, m in enumerate(js):
            if tuple(m["names"]) != names or len(rows[i]) != len(names):
                raise RecordingError(
                    "joint names or count change",
                    file=p,
                    where=f"channel /plan/joint_states at t={times[i]:.9g} s",
                )
        Q = np.array(rows, dtype=np.float64)
    except (KeyError, TypeError, ValueError) as exc:
        raise RecordingError(
            f"malformed message ({exc})", file=p, where="channel /plan/joint_states"
        ) from exc
    bad = np.flatnonzero(np.diff(ns) <= 0)
    if bad.size:
        raise RecordingError(
            "time does not increase",
            file=p,
            where=f"channel /plan/joint_states at t={times[bad[0] + 1]:.9g} s",
        )
    if not np.all(np.isfinite(Q)):
        i = int(np.flatnonzero(~np.all(np.isfinite(Q), axis=1))[0])
        raise RecordingError(
            "non-finite joint position",
            file=p,
            where=f"channel /plan/joint_states at t={times[i]:.9g} s",
        )
    objects = _gather_frames(p, "/plan/objects", msgs["/plan/objects"], ns, times)
    links = (
        _gather_frames(p, "/plan/robot_links", msgs["/plan/robot_links"], ns, times)
        if "/plan/robot_links" in msgs
        else {}
    )
    link_world = _chain_links(links)
    layout = metadata["pbd.plan.layout"]
    try:
        base = transform_from_pose(np.asarray(layout["base_pose"], dtype=float))
        atts = tuple(
            Attachment(a["object"], a["link"], float(a["start"]), float(a["end"]))
            for a in layout["attachments"]
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise RecordingError(
            f"malformed layout ({exc})", file=p, where="metadata pbd.plan.layout"
        ) from exc
    frames_world: dict[str, NDArray[np.float64]] = {}
    moving_frames: set[str] = set()
    if "/plan/region_frames" in msgs:
        rf = msgs["/plan/region_frames"]
        if len(rf) == len(ns):
            frames_world = dict(_gather_frames(p, "/plan/region_frames", rf, ns, times))
            moving_frames = set(frames_world)
        else:
            frames_world = {
                k: v[0]
                for k, v in _gather_frames(
                    p, "/plan/region_frames", rf[:1], ns[:1], times[:1]
                ).items()
            }
    for name, T in [*objects.items(), *link_world.items()]:
        if name not in frames_world:
            frames_world[name] = T
            moving_frames.add(name)
    by_entity = _read_regions(p, msgs["/plan/regions"], frames_world, moving_frames)
    # Entities are written grouped by window start; the layout keeps the plan's order.
    order = [r.get("entity") for r in layout.get("regions", []) if isinstance(r, dict)]
    regions = tuple(by_entity[e] for e in order if e in by_entity)
    regions += tuple(r for e, r in by_entity.items() if e not in order)
    for a in atts:
        if a.object not in objects:
            raise RecordingError(
                f"attachment names object {a.object!r} without poses on /plan/objects",
                file=p,
                where="metadata pbd.plan.layout",
            )
    try:
        plan = Plan(
            times=times,
            joint_names=names,
            positions=Q,
            object_poses=objects,
            attachments=atts,
            regions=regions,
            metadata=metadata["pbd.plan"],
            T_world_base=base,
        )
    except ValueError as exc:
        raise RecordingError(f"inconsistent plan ({exc})", file=p) from exc
    return PlanFile(
        plan=plan,
        urdf_text=attachments["robot.urdf"].decode("utf-8", errors="replace"),
        scene_yaml=attachments["scene.yaml"].decode("utf-8", errors="replace"),
        link_poses=MappingProxyType(link_world),
    )


def _decode(path: str, topic: str, schema: str, blobs: list[tuple[int, bytes]]) -> list[Any]:
    out = []
    for i, (_t, b) in enumerate(blobs):
        try:
            out.append(json.loads(b))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise RecordingError(
                f"message {i} is not JSON ({exc})", file=path, where=f"channel {topic}"
            ) from exc
    if schema.startswith("foxglove.") or schema.startswith("pbd."):
        for i in sorted({0, len(out) - 1}) if out else []:
            try:
                err = validate_message(schema, out[i])
            except KeyError:
                err = None
            if err is not None:
                raise RecordingError(
                    f"message {i} does not match schema {schema}: {err}",
                    file=path,
                    where=f"channel {topic}",
                )
    return out


def _gather_frames(
    path: str, topic: str, msgs: list[Any], ns: NDArray[np.int64], times: NDArray[np.float64]
) -> _WithParents:
    """Child frame -> poses ``(n, 4, 4)`` (relative to their parent) at the joint-state times."""
    if len(msgs) != len(ns):
        raise RecordingError(
            f"{len(msgs)} messages but {len(ns)} joint states", file=path, where=f"channel {topic}"
        )
    out: dict[str, list[Any]] = {}
    parents: dict[str, str] = {}
    try:
        for i, m in enumerate(msgs):
            for tf in m["transforms"]:
                t_ns = tf["timestamp"]["sec"] * 1_000_000_000 + tf["timestamp"]["nsec"]
                if t_ns != ns[i]:
                    raise RecordingError(
                        f"transform of {tf['child_frame_id']!r} is not at a joint-state time",
                        file=path,
                        where=f"channel {topic} at t={t_ns * 1e-9:.9g} s",
                    )
                c = tf["child_frame_id"]
                parents.setdefault(c, tf["parent_frame_id"])
                tr, ro = tf["translation"], tf["rotation"]
                out.setdefault(c, []).append(
                    (i, tr["x"], tr["y"], tr["z"], ro["x"], ro["y"], ro["z"], ro["w"])
                )
    except (KeyError, TypeError) as exc:
        raise RecordingError(
            f"malformed transform ({exc})", file=path, where=f"channel {topic}"
        ) from exc
    res = {}
    for c, rows in out.items():
        a = np.array(rows, dtype=np.float64)
        if a.shape[0] != len(ns) or np.any(a[:, 0] != np.arange(len(ns))):
            raise RecordingError(
                f"frame {c!r} is missing at some samples", file=path, where=f"channel {topic}"
            )
        q = a[:, 4:]
        norm = np.linalg.norm(q, axis=1)
        if np.any(~np.isfinite(a)) or np.any(np.abs(norm - 1) > 1e-3):
            i = int(np.flatnonzero(~np.isfinite(a).all(1) | (np.abs(norm - 1) > 1e-3))[0])
            raise RecordingError(
                f"invalid pose of {c!r}", file=path, where=f"channel {topic} at t={times[i]:.9g} s"
            )
        T = transform_from_pq(a[:, 1:4], q / norm[:, None])
        res[c] = T
    return _WithParents(res, {c: parents[c] for c in res})


class _WithParents(dict):  # type: ignore[type-arg]
    """A frame dict that also remembers each frame's parent (for chaining link transforms)."""

    def __init__(self, frames: dict[str, NDArray[np.float64]], parents: dict[str, str]):
        super().__init__(frames)
        self.parents = parents


def _chain_links(links: Mapping[str, NDArray[np.float64]]) -> dict[str, NDArray[np.float64]]:
    """World poses of tree transforms (parent -> child) by composing from ``world``."""
    parents = getattr(links, "parents", {})
    world: dict[str, NDArray[np.float64]] = {}

    def resolve(c: str, depth: int = 0) -> NDArray[np.float64]:
        if c in world:
            return world[c]
        par = parents.get(c, "world")
        if par == "world" or par not in links or depth > 1000:
            world[c] = links[c]
        else:
            world[c] = resolve(par, depth + 1) @ links[c]
        return world[c]

    for c in links:
        resolve(c)
    return world


def _read_regions(
    path: str,
    msgs: list[Any],
    frames_world: Mapping[str, NDArray[np.float64]],
    moving: set[str],
) -> dict[str, PlanRegion]:
    out: dict[str, PlanRegion] = {}
    for m in msgs:
        for ent in m.get("entities", []):
            where = f"channel /plan/regions entity {ent.get('id', '?')!r}"
            try:
                meta = {kv["key"]: kv["value"] for kv in ent.get("metadata", [])}
                cid = meta["constraint_id"]
                region = json.loads(meta["region"])
                interval = tuple(float(v) for v in json.loads(meta["interval"]))
                frame = ent["frame_id"]
            except (KeyError, TypeError, ValueError) as exc:
                raise RecordingError(
                    f"region entity lacks pbd metadata ({exc})", file=path, where=where
                ) from exc
            if frame == "world":
                T = np.eye(4)
            elif frame in frames_world:
                T = frames_world[frame]
            else:
                raise RecordingError(
                    f"reference frame {frame!r} has no pose on /plan/region_frames",
                    file=path,
                    where=where,
                )
            if meta.get("frame_motion") == "moving" and frame not in moving and frame != "world":
                raise RecordingError(
                    f"moving frame {frame!r} has a single pose", file=path, where=where
                )
            if meta.get("frame_motion") != "moving" and T.ndim == 3:
                T = T[0]
            try:
                out[str(ent.get("id", cid))] = PlanRegion(cid, frame, T, region, interval)  # type: ignore[arg-type]
            except ValueError as exc:
                raise RecordingError(str(exc), file=path, where=where) from exc
    return out
