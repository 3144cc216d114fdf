"""World states of robot configurations (thesis §3.1.1: the outputs θ seen by constraints).

:class:`FrameResolver` turns frame ids into world poses for a batch of robot configurations:

* robot frames (``right/tcp``, URDF links) through the robot's kinematics, placed by
  ``T_w_root`` (the robot base pose in the scene);
* scene frames (``bottle/opening``) from fixed world poses (a mapping or a scene
  :class:`~pbd.world.FrameTree`);
* frames of an instance *attached* to a robot frame (a grasped bottle): ``T_w_link(q) @
  T_link_frame``, where ``T_link_frame`` follows from the attachment pose of the instance and the
  static pose of the frame relative to its instance;
* ``world`` (the identity).

Single configurations go through Pinocchio: the joint placements, then only the frames asked
for (``framesForwardKinematics`` would place all 52 frames of albert, 138 of adero); batches
larger than ``PIN_MAX_BATCH`` use the vectorised :meth:`~pbd.world.Kinematics.batch_fk`, which
has a fixed per-call overhead of a few hundred microseconds (measured on the albert robot). The
layout of each frame sequence (static poses, which rows are robot frames, their links and
offsets) is kept, so a call costs the FK and a handful of numpy calls: 17 µs for the 11 frames
of ``benchmarks/planning.py``'s ``check_170`` (8 on the hand) against 50 µs before (same
process, 2 shared cores with a planning benchmark on the other; Pinocchio itself about 5 µs).

:class:`RobotWorldState` implements :class:`~pbd.constraints.WorldState` over such a resolver and
``Q (n, dof)``: frame poses, joint values and time. Forces, contacts, collisions and grasp
qualities need a simulator and raise :class:`~pbd.PbdError` naming the query.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.constraints import ContactQuery
from pbd.spatial import invert_transform
from pbd.world import FrameTree, Kinematics, Robot

#: Batches up to this size are evaluated with one Pinocchio FK per configuration.
PIN_MAX_BATCH = 32

WORLD_FRAME = "world"

#: Frame sequences whose pose layout :meth:`FrameResolver.poses` keeps.
_MAX_PLANS = 4096

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class FrameSpec:
    """How one frame's world pose is computed.

    Attributes
    ----------
    kind : {"robot", "static", "world"}
        ``robot``: ``T_w_root @ FK(q)[robot_frame] @ T_link_frame``; ``static``: ``T_fixed``.
    robot_frame : str or None
        Kinematics frame the pose follows (for ``robot``).
    T : ndarray, shape (4, 4)
        ``T_link_frame`` for ``robot`` kinds (identity for the robot's own frames), the fixed
        world pose for ``static``.
    """

    kind: str
    robot_frame: str | None
    T: NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class _PosePlan:
    """Precomputed layout of :meth:`FrameResolver.poses` for one frame sequence."""

    template: NDArray[np.float64]  # (F, 4, 4): static and world poses (robot rows unused)
    cols: NDArray[np.intp]  # rows of the robot frames
    prefix: bool  # whether they are the first rows
    links: tuple[str, ...]  # distinct kinematics frames they follow
    ids: tuple[int, ...]  # their Pinocchio frame ids
    link_list: tuple[int, ...]  # (len(cols),) index into links
    offsets: NDArray[np.float64]  # (len(cols), 4, 4) T_link_frame


StaticSource = Mapping[str, ArrayLike] | FrameTree | Callable[[str], ArrayLike]


class FrameResolver:
    """Resolve frame ids to world poses for configurations of one robot in a scene.

    Parameters
    ----------
    kinematics : Kinematics
        The robot's kinematics (``Robot.kinematics()``).
    static : mapping str -> (4, 4), FrameTree or callable, optional
        World poses of scene frames (objects at rest).
    attachments : mapping str -> (str, ndarray (4, 4)), optional
        Instance name -> (robot frame or link, ``T_link_instance``): the instance and all of its
        frames ``<instance>/<frame>`` move rigidly with that robot frame.
    T_w_root : ndarray, shape (4, 4), optional
        World pose of the robot root (the scene's ``robot.T_world_base``).
    """

    def __init__(
        self,
        kinematics: Kinematics,
        static: StaticSource | None = None,
        attachments: Mapping[str, tuple[str, ArrayLike]] | None = None,
        T_w_root: ArrayLike | None = None,
    ):
        self.kin = kinematics
        self._static = static if static is not None else {}
        self.attachments = {
            k: (link, np.asarray(T, dtype=np.float64))
            for k, (link, T) in (attachments or {}).items()
        }
        for inst, (link, T) in self.attachments.items():
            self.kin.frame_id(link)
            if T.shape != (4, 4):
                raise ValueError(f"attachment pose of {inst!r} must have shape (4, 4)")
        self.T_w_root = np.eye(4) if T_w_root is None else np.asarray(T_w_root, dtype=np.float64)
        self._robot_frames = set(kinematics.frame_names)
        self._specs: dict[str, FrameSpec] = {}
        self._plans: dict[tuple[str, ...], _PosePlan] = {}

    def _static_pose(self, frame_id: str) -> NDArray[np.float64]:
        src = self._static
        try:
            if isinstance(src, FrameTree):
                T = src.world_poses(frame_id)[0]
            elif isinstance(src, Mapping):
                T = src[frame_id]
            else:
                T = src(frame_id)
        except (KeyError, PbdError):
            raise PbdError(
                f"unknown frame {frame_id!r}: not a robot frame, a scene frame or 'world'"
            ) from None
        T = np.asarray(T, dtype=np.float64)
        if T.shape != (4, 4):
            raise ValueError(f"static pose of {frame_id!r} must have shape (4, 4), got {T.shape}")
        return T

    def spec(self, frame_id: str) -> FrameSpec:
        """The :class:`FrameSpec` of a frame (cached)."""
        if frame_id in self._specs:
            return self._specs[frame_id]
        if frame_id == WORLD_FRAME:
            s = FrameSpec("world", None, np.eye(4))
        elif frame_id in self._robot_frames:
            s = FrameSpec("robot", frame_id, np.eye(4))
        else:
            inst = frame_id.split("/", 1)[0]
            if inst in self.attachments:
                link, T_link_inst = self.attachments[inst]
                # Rigid attachment: the frame keeps its pose relative to its instance.
                T_inst_frame = (
                    np.eye(4)
                    if frame_id == inst
                    else invert_transform(self._static_pose(inst)) @ self._static_pose(frame_id)
                )
                s = FrameSpec("robot", link, T_link_inst @ T_inst_frame)
            else:
                s = FrameSpec("static", None, self._static_pose(frame_id))
        self._specs[frame_id] = s
        return s

    def depends_on_q(self, frame_id: str) -> bool:
        """Whether the frame moves with the robot configuration."""
        return self.spec(frame_id).kind == "robot"

    def _plan(self, frames: Sequence[str]) -> _PosePlan:
        """The cached :class:`_PosePlan` of a frame sequence."""
        key = tuple(frames)
        plan = self._plans.get(key)
        if plan is None:
            specs = [self.spec(f) for f in key]
            template = np.empty((len(key), 4, 4))
            for k, s in enumerate(specs):
                template[k] = s.T if s.kind != "robot" else np.eye(4)
            cols = [k for k, s in enumerate(specs) if s.kind == "robot"]
            rf = [specs[k].robot_frame for k in cols]
            links = list(dict.fromkeys(rf))
            plan = _PosePlan(
                template,
                np.array(cols, dtype=np.intp),
                cols == list(range(len(cols))),
                tuple(links),  # type: ignore[arg-type]
                tuple(self.kin.frame_id(f) for f in links),  # type: ignore[arg-type]
                tuple(links.index(f) for f in rf),
                np.stack([specs[k].T for k in cols]) if cols else np.zeros((0, 4, 4)),
            )
            if len(self._plans) >= _MAX_PLANS:  # callers asking for ever new frame lists
                self._plans.clear()
            self._plans[key] = plan
        return plan

    def poses(self, frames: Sequence[str], Q: ArrayLike) -> NDArray[np.float64]:
        """World poses ``(n, F, 4, 4)`` of ``frames`` for configurations ``Q`` ``(n, dof)``."""
        Q = np.asarray(Q, dtype=np.float64)
        if Q.ndim != 2 or Q.shape[1] != self.kin.dof:
            raise ValueError(f"configurations must have shape (n, {self.kin.dof}), got {Q.shape}")
        plan = self._plan(frames)
        n = Q.shape[0]
        out = np.empty((n, *plan.template.shape))
        out[:] = plan.template
        k = plan.cols.size
        if not k:
            return out
        if n <= PIN_MAX_BATCH:
            # Joint placements, then only the frames needed (framesForwardKinematics would
            # place every frame of the model); the same products, so the same poses.
            m, data = self.kin.model, self.kin.data
            fk, place = pin.forwardKinematics, pin.updateFramePlacement
            L = np.empty((n, k, 4, 4))
            for i in range(n):
                fk(m, data, Q[i])
                T = [place(m, data, fid).homogeneous for fid in plan.ids]
                L[i] = [T[j] for j in plan.link_list]
        else:
            T = self.kin.batch_fk(Q, list(plan.links))
            L = np.stack([T[plan.links[j]] for j in plan.link_list], axis=1)
        L = self.T_w_root @ L
        if plan.prefix:  # robot frames first (as CompiledConstraints orders them): no scatter
            np.matmul(L, plan.offsets, out=out[:, :k])
        else:
            out[:, plan.cols] = L @ plan.offsets
        return out

    def jacobians(
        self, frames: Sequence[str], q: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World poses ``(F, 4, 4)`` and Jacobians ``(F, 6, dof)`` of ``frames`` at one ``q``.

        Jacobian rows are ``[v; omega]`` of the frame origin in world axes; frames that do not
        move with the robot have zero Jacobians.
        """
        q = np.asarray(q, dtype=np.float64)
        specs = [self.spec(f) for f in frames]
        F, dof = len(frames), self.kin.dof
        P = np.empty((F, 4, 4))
        J = np.zeros((F, 6, dof))
        m, data = self.kin.model, self.kin.data
        pin.computeJointJacobians(m, data, q)
        R0 = self.T_w_root[:3, :3]
        for k, s in enumerate(specs):
            if s.kind != "robot":
                P[k] = s.T
                continue
            fid = self.kin.frame_id(s.robot_frame)  # type: ignore[arg-type]
            T_root_link = pin.updateFramePlacement(m, data, fid).homogeneous
            Jl = pin.getFrameJacobian(m, data, fid, _LWA)
            T = self.T_w_root @ T_root_link @ s.T
            P[k] = T
            jv = R0 @ Jl[:3]
            jw = R0 @ Jl[3:]
            # Offset frame: v_f = v_link + omega x (p_f - p_link).
            r = T[:3, 3] - (self.T_w_root @ T_root_link)[:3, 3]
            J[k, :3] = jv - _skew(r) @ jw
            J[k, 3:] = jw
        return P, J


def _skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class RobotWorldState:
    """A :class:`~pbd.constraints.WorldState` of ``n`` robot configurations in a scene.

    Parameters
    ----------
    robot : Robot
        The robot (joint names).
    resolver : FrameResolver
        Frame resolution (kinematics, scene poses, attachments, base pose).
    Q : array_like, shape (n, dof)
        Configurations (rad or m).
    times : array_like, shape (n,), optional
        Time of each state, s.
    """

    def __init__(
        self,
        robot: Robot,
        resolver: FrameResolver,
        Q: ArrayLike,
        times: ArrayLike | None = None,
    ):
        Q = np.asarray(Q, dtype=np.float64)
        if Q.ndim == 1:
            Q = Q[None]
        if Q.ndim != 2 or Q.shape[1] != robot.dof:
            raise ValueError(f"Q must have shape (n, {robot.dof}), got {Q.shape}")
        self.robot = robot
        self.resolver = resolver
        self.Q = Q
        self._times = None if times is None else np.asarray(times, dtype=np.float64)
        self._cache: dict[str, NDArray[np.float64]] = {}
        self._jindex = {name: i for i, name in enumerate(robot.joint_names)}

    @property
    def n(self) -> int:
        """Number of states."""
        return int(self.Q.shape[0])

    @property
    def time(self) -> NDArray[np.float64]:
        """Time of each state, ``(n,)``."""
        if self._times is None:
            raise PbdError("robot world state has no time")
        return self._times

    def frame_poses(self, frame_id: str) -> NDArray[np.float64]:
        """World poses ``(n, 4, 4)`` of a frame."""
        if frame_id not in self._cache:
            self._cache[frame_id] = self.resolver.poses([frame_id], self.Q)[:, 0]
        return self._cache[frame_id]

    def joint_values(self, names: Sequence[str]) -> NDArray[np.float64]:
        """Joint values ``(n, len(names))`` by robot joint name."""
        missing = [j for j in names if j not in self._jindex]
        if missing:
            raise PbdError(f"robot {self.robot.name!r} has no joint(s) {', '.join(missing)}")
        return self.Q[:, [self._jindex[j] for j in names]]

    def force(self, frame_id: str) -> NDArray[np.float64]:
        """Not available without a simulator."""
        raise PbdError(f"robot world state has no force at frame '{frame_id}' (needs dynamics)")

    def moment(self, frame_id: str) -> NDArray[np.float64]:
        """Not available without a simulator."""
        raise PbdError(f"robot world state has no moment at frame '{frame_id}' (needs dynamics)")

    def contact(self, body1: str, body2: str) -> ContactQuery:
        """Not available without a collision world."""
        raise PbdError(f"robot world state has no contact information for ({body1}, {body2})")

    def collision(self, bodies: Sequence[str]) -> NDArray[np.bool_]:
        """Not available without a collision world."""
        raise PbdError(f"robot world state has no collision information for {tuple(bodies)}")

    def grasp_quality(self, object_id: str, hand: str) -> NDArray[np.float64]:
        """Not available without a grasp model."""
        raise PbdError(f"robot world state has no grasp quality for ({object_id}, {hand})")
