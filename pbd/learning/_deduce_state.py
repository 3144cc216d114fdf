"""World states of recorded demonstrations for the deduction of the preliminary model (§4.2.3).

The constraints of a strategy graph read a :class:`pbd.constraints.WorldState`. This module turns
one derived demonstration (DESIGN §4.2, :class:`pbd.io.DerivedStreams`) into an
:class:`pbd.constraints.ArrayWorldState` over its whole clock, holding the coordinate frames
``F`` of §4.2.3:

* **hand frames** ``<side>/wrist`` (magnetic tracker) and, with a data glove,
  ``<side>/<finger>.tip`` (hand forward kinematics of ingest) and the 20 finger joints named as
  :attr:`pbd.world.HumanHand.joint_names` (``<side>_<finger>_<joint>``);
* **force frames** ``<side>/<finger>.force`` (glove and tactile sensors both needed): the
  tactile sensor measures a magnitude only, so the force vector is taken along the fingertip's
  pad normal. The tip frame has x along the distal phalanx and z out of the nail (the hand
  model's convention), so the pad normal — the direction in which the finger pushes — is the
  tip frame's ``-z``;
* **object frames**: every scene instance ``<inst>`` (vision-tracked pose, or the scene pose of
  an untracked static object) and its database frames ``<inst>/<frame>`` through
  :class:`pbd.world.FrameTree`; ``world`` (identity);
* **contact frames** (§4.2.2): fixed poses in their parent object;
* **start frames** ``start@<node>/<frame>`` (§4.2.3): the pose of a frame at the time its node
  is first reached (``t_min`` of that segmentation point), fixed for the rest of the demo;
* **contact queries** (Eq. 3.21–3.22) from the derived contact pairs: the distance vector
  ``p2 - p1`` and the normal ``n2`` on the second body; NaN where the pair was not within Δx
  (no measurement). Hand links are renamed to hand frames (:func:`hand_body_frame`);
* **grasp qualities** (Ferrari–Canny ε of :func:`pbd.world.grasp_quality`) of a hand on an
  object, from the contacts between that hand's links and the object, on requested steps
  (NaN elsewhere).

Each frame also gets a *rigid body* (:attr:`DemoWorld.body_of`) so that constraints whose frames
all sit on one body — always obeyed — can be dropped.
"""

from __future__ import annotations

import tempfile
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter1d

from pbd._errors import PbdError
from pbd.constraints import ArrayWorldState, ContactQuery
from pbd.io import FINGERS, HAND_JOINT_NAMES, DerivedStreams
from pbd.spatial import transform_from_pose, transform_from_pq
from pbd.world import (
    WORLD,
    CollisionWorld,
    Contact,
    FrameTree,
    HumanHand,
    Scene,
    Shape,
    grasp_quality,
    load_objects,
    load_scene,
    max_radius,
)

__all__ = [
    "ContactFrameSpec",
    "DemoWorld",
    "build_demo_world",
    "demo_scene",
    "hand_body_frame",
    "hand_body_side_finger",
    "hand_model",
    "is_hand_body",
    "object_shapes",
    "start_frame_id",
]


@dataclass(frozen=True)
class ContactFrameSpec:
    """A contact frame (§4.2.2) as the deduction uses it.

    Attributes
    ----------
    id : str
        Frame id, e.g. ``contact/right.index@box``.
    parent : str
        The object instance (o2) the frame is fixed to.
    T_parent_frame : ndarray, shape (4, 4)
        Pose in the parent's object frame.
    features : mapping
        Local features for mapping to new objects (copied to the model).
    o1 : str
        The touching body (hand link or object), "" if unknown.
    """

    id: str
    parent: str
    T_parent_frame: NDArray[np.float64]
    features: Mapping[str, Any] = field(default_factory=dict)
    o1: str = ""

    @classmethod
    def from_pose(
        cls,
        id: str,
        parent: str,
        pose: Sequence[float],
        features: Mapping[str, Any] | None = None,
        o1: str = "",
    ) -> ContactFrameSpec:
        """Build from a pose vector ``[x, y, z, rx, ry, rz]`` (m, rotation vector)."""
        T = transform_from_pose(np.asarray(pose, dtype=np.float64))
        return cls(id, parent, T, dict(features or {}), o1)


def start_frame_id(node: str, frame: str) -> str:
    """Id of the start frame of ``frame`` at ``node``: ``start@<node>/<frame>``."""
    return f"start@{node}/{frame}"


def hand_body_frame(link: str) -> str:
    """Hand-frame id of a hand-model link name (contact bodies, §4.1.2), others unchanged.

    ``<side>_wrist`` -> ``<side>/wrist`` (the palm box is fixed to the wrist link),
    ``<side>_palm`` -> ``<side>/palm``, ``<side>_<finger>_distal`` -> ``<side>/<finger>.tip``,
    ``<side>_<finger>_<segment>`` -> ``<side>/<finger>.<segment>``.
    """
    side, _, rest = link.partition("_")
    if side not in ("left", "right") or not rest:
        return link
    if rest in ("wrist", "palm"):
        return f"{side}/{rest}"
    finger, _, seg = rest.partition("_")
    if finger not in FINGERS or not seg:
        return link
    return f"{side}/{finger}.tip" if seg == "distal" else f"{side}/{finger}.{seg}"


def _hand_link_side_finger(body: str) -> tuple[str, str | None] | None:
    """``(side, finger or None)`` of a hand body frame id, None for other bodies."""
    side, sep, rest = body.partition("/")
    if not sep or side not in ("left", "right"):
        return None
    finger = rest.partition(".")[0]
    return side, finger if finger in FINGERS else None


def demo_scene(derived: DerivedStreams, fallback: str | Path | None = None) -> Scene:
    """The scene of a demonstration: its ``scene.yaml`` attachment, else ``fallback``."""
    data = derived.synced.attachments.get("scene.yaml")
    if data is not None:
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "scene.yaml"
            p.write_bytes(data)
            try:
                return load_scene(p, database=load_objects())
            except PbdError as exc:
                where = f"{exc.where}: " if exc.where else ""
                raise PbdError(
                    f"attachment scene.yaml: {where}{exc.message}", file=derived.synced.path
                ) from exc
    if fallback is None:
        raise PbdError(
            "demonstration has no scene.yaml attachment and no task scene was given",
            file=derived.synced.path,
        )
    return load_scene(fallback)


def object_shapes(scene: Scene, name: str) -> tuple[Shape, ...]:
    """Geometry of a scene instance in its object frame (links at the scene's joint values)."""
    model = scene.models[name]
    if not model.articulated:
        return tuple(model.shapes)
    joints = {
        k.split("/", 1)[1]: v for k, v in scene.joint_values.items() if k.startswith(f"{name}/")
    }
    T_links = model.link_transforms(joints)
    return tuple(
        replace(s, T_body_shape=T_links[link.name][0] @ s.T_body_shape)
        for link in model.links
        for s in link.shapes
    )


def _glove_angles(derived: DerivedStreams, side: str) -> NDArray[np.float64]:
    s = derived.synced.gloves[side]
    names = [n.removeprefix(f"{side}_") for n in s.names]
    if sorted(names) == sorted(HAND_JOINT_NAMES):
        return np.asarray(s.positions)[:, [names.index(n) for n in HAND_JOINT_NAMES]]
    return np.asarray(s.positions)


@dataclass(frozen=True, eq=False)
class DemoWorld:
    """One demonstration prepared for deduction.

    Attributes
    ----------
    demo_id : str
    state : ArrayWorldState
        Every frame, joint, force, contact query and grasp quality over the whole clock.
    times : ndarray, shape (n,)
        The clock, s (the derived streams' clock).
    scene : Scene
        The demonstration's scene (geometry for distance queries).
    sides : tuple of str
        Tracked hands.
    glove, tactile : frozenset of str
        Hands with finger joints (and fingertip frames) / with fingertip forces.
    body_of : mapping of str to str
        Rigid body of every frame and contact body.
    moving : frozenset of str
        Instances whose pose changes by more than the motion threshold.
    contact_steps : mapping of (str, str) to ndarray of bool, shape (n,)
        Steps with a measured contact pair (hand links renamed to hand frames).
    """

    demo_id: str
    state: ArrayWorldState
    times: NDArray[np.float64]
    scene: Scene
    sides: tuple[str, ...]
    glove: frozenset[str]
    tactile: frozenset[str]
    body_of: Mapping[str, str]
    moving: frozenset[str]
    contact_steps: Mapping[tuple[str, str], NDArray[np.bool_]]
    _derived: DerivedStreams = field(repr=False)

    @property
    def n(self) -> int:
        """Number of clock steps."""
        return int(self.times.shape[0])

    def steps(self, t_lo: float, t_hi: float) -> NDArray[np.int64]:
        """Indices of the clock steps with ``t_lo <= t <= t_hi`` (at least the nearest one)."""
        idx = np.flatnonzero((self.times >= t_lo - 1e-9) & (self.times <= t_hi + 1e-9))
        if idx.size == 0:
            idx = np.array([int(np.argmin(np.abs(self.times - 0.5 * (t_lo + t_hi))))])
        return idx

    def step_at(self, t: float) -> int:
        """The clock step nearest to ``t``."""
        return int(np.argmin(np.abs(self.times - t)))

    def window(self, t_lo: float, t_hi: float) -> ArrayWorldState:
        """The world state restricted to ``t_lo <= t <= t_hi`` (see :meth:`steps`)."""
        return self.subset(self.steps(t_lo, t_hi))

    def subset(self, idx: NDArray[np.int64]) -> ArrayWorldState:
        """The world state at clock steps ``idx``."""
        return self.state.subset(idx)

    def with_start_frames(
        self, start_times: Mapping[str, float], frames: Sequence[str]
    ) -> DemoWorld:
        """A copy with start frames ``start@<node>/<frame>`` (§4.2.3).

        Parameters
        ----------
        start_times : mapping of str to float
            Node id -> time (s, derived clock) at which the node is reached; the frame's pose at
            the nearest clock step is frozen.
        frames : sequence of str
            Frames to freeze (the caller passes the frames of moving objects: a start frame of
            a static object equals the object frame).
        """
        poses = dict(self.state.poses)
        body_of = dict(self.body_of)
        for node, t in start_times.items():
            k = self.step_at(t)
            for f in frames:
                T = self.state.frame_poses(f)[k]
                sid = start_frame_id(node, f)
                poses[sid] = np.array(T)
                body_of[sid] = sid
        return replace(
            self, state=replace(self.state, poses=poses), body_of=MappingProxyType(body_of)
        )

    def moves(
        self, inst: str, idx: NDArray[np.int64], min_motion: float, min_rotation: float
    ) -> bool:
        """Whether instance ``inst`` moves on the clock steps ``idx`` (see :func:`pose_change`)."""
        T = self.state.poses[inst]
        if T.ndim == 2:
            return False
        dp, dr = pose_change(T[idx], smoothing_width(self.times))
        return dp > min_motion or dr > min_rotation

    # --- distances and grasps ------------------------------------------------------------------

    def hand_object_distances(self, side: str, step: int) -> dict[str, float]:
        """Minimum distance (m) of the hand's links to every scene object at one step.

        With a glove all links with geometry (palm box and phalanges) take part, without one
        the palm box alone (it is rigid in the wrist frame).
        """
        hand = hand_model(side)
        T_w = self.state.frame_poses(f"{side}/wrist")[step]
        if side in self.glove:
            q = np.array([self.state.joints[j][step] for j in hand.joint_names])[None]
            links = [n for n in hand.link_names if hand.link_shapes[n]]
            poses = hand.frame_poses(q, T_w, links)
            link_poses = {k: v[0] for k, v in poses.items()}
        else:
            link_poses = {f"{side}_wrist": T_w}
        world = CollisionWorld()
        for name, T in link_poses.items():
            world.add_body(name, hand.link_shapes[name], T)
        out: dict[str, float] = {}
        for inst in self.scene.names:
            shapes = object_shapes(self.scene, inst)
            if not shapes:
                continue
            world.add_body(inst, shapes, self.state.frame_poses(inst)[step])
            out[inst] = min(world.distance(link, inst).distance for link in link_poses)
        return out

    def with_grasp_qualities(
        self, requests: Iterable[tuple[str, str, NDArray[np.int64]]]
    ) -> DemoWorld:
        """A copy with grasp qualities of ``(object, side)`` computed on the given steps.

        The quality at a step uses the contacts of that hand's links with the object measured
        at that step; the centre of mass is the object's ``com`` frame (else its origin) and
        the characteristic length its maximum radius about it. Steps not requested are NaN.
        """
        quals = dict(self.state.grasp_qualities)
        c = self._derived.contacts
        for obj, side, steps in requests:
            key = (obj, side)
            arr = np.array(quals[key]) if key in quals else np.full(self.n, np.nan)
            model = self.scene.models[obj]
            com_id = f"{obj}/com"
            T_w_com = (
                self.state.frame_poses(com_id)
                if com_id in self.state.poses
                else self.state.frame_poses(obj)
            )
            com_local = (
                model.frames[f"{model.name}/com"][:3, 3]
                if f"{model.name}/com" in model.frames
                else np.zeros(3)
            )
            length = max_radius(object_shapes(self.scene, obj), com_local)
            for k in np.unique(steps):
                lo, hi = np.searchsorted(c.step, [k, k + 1])
                rows = [
                    Contact(c.o1[r], c.p1[r], c.n1[r], c.o2[r], c.p2[r], c.n2[r], float(c.dx[r]))
                    for r in range(lo, hi)
                    if c.o2[r] == obj and c.o1[r].startswith(f"{side}_")
                ]
                arr[k] = (
                    grasp_quality(rows, T_w_com[k][:3, 3], object_name=obj, length=length)
                    if rows
                    else 0.0
                )
            quals[key] = arr
        return replace(self, state=replace(self.state, grasp_qualities=quals))


_HANDS: dict[str, HumanHand] = {}


def hand_model(side: str) -> HumanHand:
    # One hand model per side: building the URDF and Pinocchio model takes a few ms.
    if side not in _HANDS:
        _HANDS[side] = HumanHand(side)
    return _HANDS[side]


#: Window of the moving average that separates object motion from tracker noise, s.
MOTION_SMOOTHING = 0.5


def smoothing_width(times: NDArray[np.float64], window: float = MOTION_SMOOTHING) -> int:
    """Number of clock steps in ``window`` seconds (at least 1)."""
    t = np.asarray(times, dtype=np.float64)
    if t.size < 2:
        return 1
    dt = float(np.median(np.diff(t)))
    return max(1, int(round(window / dt))) if dt > 0 else 1


def pose_change(T: NDArray[np.float64], width: int = 1) -> tuple[float, float]:
    """Largest displacement (m) and rotation (rad) of a pose track from its first pose.

    Positions and angles are averaged over ``width`` steps first: the maximum of raw tracker
    noise over a few thousand samples reaches several mm (σ ≈ 1.5 mm in §4.1.1), which would
    make a table "move".

    Parameters
    ----------
    T : ndarray, shape (n, 4, 4) or (4, 4)
        A static pose (4, 4) never moves.
    width : int
        Moving-average width, steps.
    """
    T = np.asarray(T, dtype=np.float64)
    if T.ndim == 2 or T.shape[0] < 2:
        return 0.0, 0.0
    w = int(min(max(width, 1), T.shape[0]))
    # Average the matrices, not the angles: an angle is never negative, so noise would not
    # average out of it.
    S = uniform_filter1d(T[:, :3, :], size=w, axis=0, mode="nearest")
    dp = float(np.linalg.norm(S[:, :, 3] - S[:1, :, 3], axis=1).max())
    U, _, Vt = np.linalg.svd(S[:, :, :3])
    R = U @ Vt  # nearest rotations
    cosang = (np.einsum("nij,nij->n", R, R[:1]) - 1.0) / 2.0
    return dp, float(np.arccos(np.clip(cosang, -1.0, 1.0)).max())


def build_demo_world(
    derived: DerivedStreams,
    *,
    demo_id: str,
    scene: Scene,
    sides: Sequence[str],
    contact_frames: Sequence[ContactFrameSpec] = (),
    use_glove: bool | Collection[str] = True,
    use_tactile: bool | Collection[str] = True,
    min_motion: float = 0.005,
    min_rotation: float = 0.06,
) -> DemoWorld:
    """Build the world state of one derived demonstration (module docstring).

    Parameters
    ----------
    derived : DerivedStreams
    demo_id : str
    scene : Scene
        The demonstration's scene (:func:`demo_scene`).
    sides : sequence of str
        Hands of the task; hands without a tracked wrist raise :class:`PbdError`.
    contact_frames : sequence of ContactFrameSpec
    use_glove, use_tactile : bool or collection of str
        Whether (or for which hands) to use finger joints / fingertip forces when present (a
        caller turns them off when some demonstration lacks them, so every constraint can be
        evaluated on all demonstrations).
    min_motion, min_rotation : float
        An instance moves when its position changes by more than ``min_motion`` (m) or its
        orientation by more than ``min_rotation`` (rad) over the demonstration.
    """
    syn = derived.synced
    times = np.asarray(syn.times, dtype=np.float64)
    n = times.shape[0]
    poses: dict[str, NDArray[np.float64]] = {}
    joints: dict[str, NDArray[np.float64]] = {}
    forces: dict[str, NDArray[np.float64]] = {}
    body_of: dict[str, str] = {}
    glove: set[str] = set()
    tactile: set[str] = set()
    for side in sides:
        if side not in syn.wrists:
            raise PbdError(
                f"demonstration {demo_id!r} has no wrist tracker for the {side} hand",
                file=syn.path,
            )
        w = syn.wrists[side]
        wid = f"{side}/wrist"
        poses[wid] = transform_from_pq(w.positions, w.quats)
        body_of[wid] = wid
        hand = hand_model(side)
        glove_ok = use_glove if isinstance(use_glove, bool) else side in use_glove
        tactile_ok = use_tactile if isinstance(use_tactile, bool) else side in use_tactile
        if glove_ok and side in syn.gloves:
            q = _glove_angles(derived, side)
            for i, name in enumerate(hand.joint_names):
                joints[name] = q[:, i]
            tips = {k: derived.fingertips[k] for k in hand.tip_frames if k in derived.fingertips}
            if len(tips) != len(hand.tip_frames):
                tips = hand.fingertip_poses(q, poses[wid])
            for k, T in tips.items():
                poses[k] = np.asarray(T, dtype=np.float64)
                body_of[k] = k
            glove.add(side)
            if tactile_ok and side in syn.forces:
                fs = syn.forces[side]
                for finger in FINGERS:
                    if finger not in fs.fingers:
                        continue
                    mag = np.asarray(fs.forces)[:, fs.fingers.index(finger)]
                    tip = poses[f"{side}/{finger}.tip"]
                    fid = f"{side}/{finger}.force"
                    forces[fid] = -tip[:, :3, 2] * mag[:, None]
                    body_of[fid] = f"{side}/{finger}.tip"
                tactile.add(side)

    models = scene.models
    scene_poses = scene.object_poses()
    tree = FrameTree(models, scene_poses, scene.joint_values)
    moving: set[str] = set()
    inst_poses: dict[str, NDArray[np.float64]] = {}
    width = smoothing_width(times)
    for inst in scene.names:
        if inst in syn.objects:
            s = syn.objects[inst]
            T = transform_from_pq(s.positions, s.quats)
            dp, dr = pose_change(T, width)
            if dp > min_motion or dr > min_rotation:
                moving.add(inst)
        else:
            T = scene_poses[inst]
        inst_poses[inst] = T
    for inst in scene.names:
        model = models[inst]
        T = inst_poses[inst]
        poses[inst] = T
        body_of[inst] = f"{inst}:{model.links[0].name}"
        for fid in model.frames:
            local = fid.split("/", 1)[1]
            key = f"{inst}/{local}"
            Tk = tree.world_poses(key, object_poses={inst: T})
            poses[key] = Tk if T.ndim == 3 else Tk[0]
            body_of[key] = f"{inst}:{model.frame_links[fid]}"
    poses[WORLD] = np.eye(4)
    body_of[WORLD] = WORLD
    for cf in contact_frames:
        if cf.parent not in poses:
            raise PbdError(
                f"contact frame {cf.id!r}: parent {cf.parent!r} is not in the scene of demo "
                f"{demo_id!r}"
            )
        Tp = poses[cf.parent]
        poses[cf.id] = Tp @ cf.T_parent_frame
        body_of[cf.id] = body_of[cf.parent]

    contacts, contact_steps = _contact_queries(derived, n, body_of)
    for a, b in contacts:
        body_of.setdefault(a, a)
        body_of.setdefault(b, b)
    state = ArrayWorldState(
        poses=poses, joints=joints, forces=forces, contacts=contacts, times=times, n=n
    )
    return DemoWorld(
        demo_id=demo_id,
        state=state,
        times=times,
        scene=scene,
        sides=tuple(sides),
        glove=frozenset(glove),
        tactile=frozenset(tactile),
        body_of=MappingProxyType(body_of),
        moving=frozenset(moving),
        contact_steps=MappingProxyType(contact_steps),
        _derived=derived,
    )


def _contact_queries(
    derived: DerivedStreams, n: int, body_of: Mapping[str, str]
) -> tuple[dict[tuple[str, str], ContactQuery], dict[tuple[str, str], NDArray[np.bool_]]]:
    c = derived.contacts
    if c.step.size == 0:
        return {}, {}
    a = np.array([hand_body_frame(x) for x in c.o1], dtype=object)
    b = np.array([hand_body_frame(x) for x in c.o2], dtype=object)
    keys = sorted(set(zip(a.tolist(), b.tolist(), strict=True)))
    out: dict[tuple[str, str], ContactQuery] = {}
    steps: dict[tuple[str, str], NDArray[np.bool_]] = {}
    for ka, kb in keys:
        rows = np.flatnonzero((a == ka) & (b == kb))
        d = np.full((n, 3), np.nan)
        nrm = np.full((n, 3), np.nan)
        # One pair per step and body pair in the derived streams; keep the closest if repeated.
        order = rows[np.lexsort((c.dx[rows], c.step[rows]))]
        st = c.step[order]
        first = np.concatenate([[True], st[1:] != st[:-1]])
        order, st = order[first], st[first]
        d[st] = c.p2[order] - c.p1[order]
        nrm[st] = c.n2[order]
        out[(ka, kb)] = ContactQuery(d, nrm)
        mask = np.zeros(n, dtype=bool)
        mask[st] = True
        steps[(ka, kb)] = mask
    return out, steps


def is_hand_body(body: str) -> bool:
    """Whether a contact body is a hand link (a hand frame id)."""
    return _hand_link_side_finger(body) is not None


def hand_body_side_finger(body: str) -> tuple[str, str | None] | None:
    """``(side, finger or None)`` of a hand body frame id; None for object bodies."""
    return _hand_link_side_finger(body)
