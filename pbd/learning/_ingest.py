"""Ingest: from a raw demonstration MCAP to the derived streams of DESIGN §4.2 (thesis §4.1.2).

Steps (:func:`ingest`), each timed in :attr:`IngestReport.timings`:

1. **read** the recording (pbd JSON format, or ROS 2 through a ``topics`` table) and check it
   (:func:`pbd.io.read_recording`: corrupt/truncated files, unknown schemas, time running
   backwards, NaN samples and dropouts are found there). At least one wrist must be tracked; a
   pbd file without any demonstration channel fails listing the channels it has.
2. **resample** every stream to one clock (:func:`pbd.io.resample`: linear / slerp, gaps up to
   ``max_gap`` bridged silently, longer ones flagged in the valid masks and the gap list). The
   clock spans the wrist streams; a stream that starts late or ends early (an object vision
   loses) holds its first / last value there, flagged ``"outside stream"``.
3. **fk**: fingertip poses ``<side>/<finger>.tip`` by forward kinematics of
   :class:`pbd.world.HumanHand` from the wrist pose and the 20 glove angles (§4.1.2), at the
   teacher's hand length when ``pbd.demo`` gives one (``hand_length``, or ``hand_length=`` in
   ``hand_model``). Skipped for a hand without glove.
4. **contacts** ``(o1, p1, n1, o2, p2, n2, Δx)`` with Δx < 5 mm (§4.1.2) between hand links
   (the palm box and the 15 phalanx capsules, named by their :class:`~pbd.world.HumanHand`
   link names, e.g. ``right_index_distal``) and objects, and between tracked objects and every
   other object. Without a glove the palm box alone stands in for the hand (it is rigid in the
   wrist frame, so its pose is measured; the fingers are not). Object geometry comes from the
   scene attached to the recording (``scene.yaml``; else the task's scene) and the object
   database; objects the scene has but vision does not track stay at their scene pose, and pairs
   of two such static objects, or of two links of one articulated object, are never tested.
   Links of articulated objects are bodies ``<instance>/<link>`` (tracked when vision publishes
   them, as the teacher does for a turning cap). A vectorised broad phase over the whole
   demonstration (world AABBs of every shape at every step, grown by Δx) selects the
   (step, shape pair) candidates; only those reach python-fcl's distance / contact queries, the
   ones :class:`pbd.world.CollisionWorld` uses (meshes are convex hulls per shape there too, so a
   finger inside a cup's hull counts as penetrating). See :func:`compute_contacts`.
5. **grasp**: grasp class per hand and step by :class:`pbd.learning.GraspClassifier`; skipped
   for a hand without glove.
6. **velocities** of every synchronized stream (:func:`pbd.io.stream_velocities`).
7. **write** the derived MCAP atomically (:func:`pbd.io.write_derived`), with the ingest report
   under ``pbd.derived`` / ``ingest`` (missing modalities, skipped steps, parameters).

Missing modalities are reported, never guessed: later stages learn only what the data supports.
"""

from __future__ import annotations

import logging
import os
import re
import tempfile
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import fcl
import numpy as np
from mcap.reader import make_reader
from numpy.typing import NDArray

from pbd._errors import PbdError, ValidationError
from pbd.io import (
    HAND_JOINT_NAMES,
    Contacts,
    Gap,
    RecordingError,
    SyncedStreams,
    read_recording,
    resample,
    stream_velocities,
    write_derived,
)
from pbd.learning._grasp_classifier import GraspClassifier, synthesize_postures
from pbd.spatial import transform_from_pq
from pbd.tasks import load_task, task_path
from pbd.world import (
    CONTACT_THRESHOLD,
    HAND_LENGTH,
    CollisionWorld,
    HumanHand,
    Shape,
    fcl_geometry,
    load_objects,
    load_scene,
)
from pbd.world import scene_path as task_scene_path

__all__ = [
    "ContactBody",
    "IngestReport",
    "compute_contacts",
    "default_grasp_classifier",
    "hand_fk",
    "ingest",
    "resolve_task",
    "run_ingest",
    "task_params",
]

log = logging.getLogger("pbd.ingest")

_DEMO_TOPICS = (
    "/tracker/left/wrist",
    "/tracker/right/wrist",
    "/glove/left/joints",
    "/glove/right/joints",
    "/tactile/left/forces",
    "/tactile/right/forces",
    "/vision/objects",
)


@dataclass(frozen=True)
class IngestReport:
    """What :func:`ingest` did.

    Attributes
    ----------
    input, output : str
        Files read and written.
    source : str
        ``"pbd"`` or ``"ros2"``.
    steps : int
        Clock ticks.
    rate : float
        Hz.
    duration : float
        Length of the clock, s.
    missing_modalities : tuple of str
        Of ``wrist``, ``glove``, ``tactile``, ``objects``, plus ``glove/<side>`` for a tracked
        hand without glove and ``wrist/<side>`` for a glove without wrist tracker.
    skipped : tuple of str
        Steps not done and why (``"fk/left: no glove"``, ``"contacts: no scene"``).
    gaps : tuple of Gap
        Flagged gaps (longer than ``max_gap``).
    fingertips : tuple of str
        Fingertip frames written.
    contact_bodies : tuple of str
        Bodies that took part in the contact query.
    n_contacts : int
        Contact pairs written (over all steps).
    grasp_counts : dict of str to dict of str to int
        Per side, steps per grasp class.
    timings : dict of str to float
        Wall-clock seconds per phase (read, resample, fk, contacts, grasp, velocities, write).
    cpu_timings : dict of str to float
        CPU seconds of this process per phase (the fair measure on a shared machine).
    """

    input: str
    output: str
    source: str
    steps: int
    rate: float
    duration: float
    missing_modalities: tuple[str, ...]
    skipped: tuple[str, ...]
    gaps: tuple[Gap, ...]
    fingertips: tuple[str, ...]
    contact_bodies: tuple[str, ...]
    n_contacts: int
    grasp_counts: dict[str, dict[str, int]] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    cpu_timings: dict[str, float] = field(default_factory=dict)

    def summary(self) -> str:
        """A few lines for logs."""
        lines = [
            f"ingest {self.input} -> {self.output}: {self.steps} steps at {self.rate:g} Hz "
            f"({self.duration:.2f} s, {self.source})",
            f"  missing modalities: {', '.join(self.missing_modalities) or 'none'}",
            f"  skipped: {'; '.join(self.skipped) or 'nothing'}",
            f"  flagged gaps: {len(self.gaps)}"
            + "".join(
                f"\n    {g.channel} [{g.t_start:.3f}, {g.t_end:.3f}] s ({g.reason})"
                for g in self.gaps
            ),
            f"  contacts: {self.n_contacts} pairs over {len(self.contact_bodies)} bodies",
            "  timings: " + ", ".join(f"{k} {v:.3f} s" for k, v in self.timings.items()),
            f"  total {sum(self.timings.values()):.3f} s wall, "
            f"{sum(self.cpu_timings.values()):.3f} s CPU",
        ]
        return "\n".join(lines)


def default_grasp_classifier(seed: int = 0, n_per_class: int = 100) -> GraspClassifier:
    """A classifier fitted on synthetic postures (used when ingest is given none)."""
    X, y = synthesize_postures(n_per_class, np.random.default_rng(seed))
    return GraspClassifier(random_state=seed).fit(X, y)


def _glove_angles(synced: SyncedStreams, side: str) -> NDArray[np.float64]:
    """The 20 glove angles of ``side`` in :data:`pbd.io.HAND_JOINT_NAMES` order (m, 20).

    Joint names may carry a ``<side>_`` prefix; 20 joints with other names are taken in
    published order (the order of a ROS topics table's ``joints`` list).
    """
    s = synced.gloves[side]
    names = [n.removeprefix(f"{side}_") for n in s.names]
    if sorted(names) == sorted(HAND_JOINT_NAMES):
        return s.positions[:, [names.index(n) for n in HAND_JOINT_NAMES]]
    if len(names) == 20:
        return np.asarray(s.positions)
    raise RecordingError(
        f"glove has {len(names)} joints, the hand model needs 20 (select them with the topics "
        "table's 'joints' list)",
        file=synced.path,
        where=f"channel {s.channel}",
    )


def _wrist_transforms(synced: SyncedStreams, side: str) -> NDArray[np.float64]:
    w = synced.wrists[side]
    return transform_from_pq(w.positions, w.quats)


def hand_fk(
    synced: SyncedStreams, hands: Mapping[str, HumanHand]
) -> tuple[dict[str, NDArray[np.float64]], dict[str, NDArray[np.float64]]]:
    """Fingertip and link world poses of every hand that has both wrist and glove.

    Returns
    -------
    tips : dict of str to ndarray, shape (m, 4, 4)
        ``<side>/<finger>.tip``.
    links : dict of str to ndarray, shape (m, 4, 4)
        Poses of the hand links with geometry, by link name.
    """
    tips: dict[str, NDArray[np.float64]] = {}
    links: dict[str, NDArray[np.float64]] = {}
    for side, hand in hands.items():
        if side not in synced.wrists or side not in synced.gloves:
            continue
        q = _glove_angles(synced, side)
        T = _wrist_transforms(synced, side)
        geo = [n for n in hand.link_names if hand.link_shapes[n]]
        poses = hand.frame_poses(q, T, (*hand.tip_frames, *geo))
        tips.update({k: poses[k] for k in hand.tip_frames})
        links.update({k: poses[k] for k in geo})
    return tips, links


@dataclass(frozen=True, eq=False)
class ContactBody:
    """A body of the contact query.

    Attributes
    ----------
    name : str
    shapes : tuple of Shape
        Geometry in the body frame.
    poses : ndarray, shape (m, 4, 4) or (1, 4, 4)
        World pose per step (moving) or once (static).
    kind : {"hand", "object", "static"}
        Hand link, tracked object, or object that stays at its scene pose.
    group : str
        Bodies of one group (the links of one articulated object) are never paired.
    """

    name: str
    shapes: tuple[Shape, ...]
    poses: NDArray[np.float64]  # (m, 4, 4) moving or (1, 4, 4) static
    kind: str  # "hand", "object" (tracked) or "static"
    group: str = ""


def _shape_box(shape: Shape) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centre and half extents (3,) of a shape's bounding box in its own frame."""
    if shape.kind == "mesh":
        assert shape.mesh is not None
        lo, hi = np.asarray(shape.mesh.bounds, dtype=np.float64)
        return 0.5 * (lo + hi), 0.5 * (hi - lo)
    z = np.zeros(3)
    if shape.kind == "box":
        return z, 0.5 * np.asarray(shape.size, dtype=np.float64)
    if shape.kind == "sphere":
        return z, np.full(3, shape.size[0])
    r, h = shape.size  # cylinder / capsule along z
    return z, np.array([r, r, 0.5 * h + (r if shape.kind == "capsule" else 0.0)])


def _local_corners(shapes: Sequence[Shape]) -> NDArray[np.float64]:
    """Corners (8, 3) of a box in the body frame that holds every shape."""
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, 8).T
    pts = []
    for s in shapes:
        c, h = _shape_box(s)
        T = s.T_body_shape
        pts.append((c + signs * h) @ T[:3, :3].T + T[:3, 3])
    p = np.concatenate(pts)
    lo, hi = p.min(axis=0), p.max(axis=0)
    return np.array(np.meshgrid(*zip(lo, hi, strict=True), indexing="ij")).reshape(3, 8).T


def _world_aabbs(corners: NDArray[np.float64], T: NDArray[np.float64]):
    """World AABBs ``(lo, hi)``, each (n, 3), of body-frame ``corners`` (8, 3) at (n, 4, 4)."""
    w = np.einsum("nij,kj->nki", T[:, :3, :3], corners) + T[:, None, :3, 3]
    return w.min(axis=1), w.max(axis=1)


def compute_contacts(
    bodies: Sequence[ContactBody], m: int, threshold: float = CONTACT_THRESHOLD
) -> Contacts:
    """Contact pairs at every step (see the module docstring, step 4).

    Parameters
    ----------
    bodies : sequence of ContactBody
        Hand links, tracked objects and static objects with their poses.
    m : int
        Number of steps.
    threshold : float
        Δx, m.

    Notes
    -----
    Broad phase on shapes, not bodies (a table's legs never reach the narrow phase when a bottle
    stands on its top). Narrow phase: python-fcl's distance between the candidate shapes; a
    separated pair gives ``dx``, the witness points and the normal along them directly, exactly
    as :meth:`pbd.world.CollisionWorld.distance` would; an overlapping pair gets depth and normal
    from fcl's contact query as there, and as witness points the contact point moved half the
    depth either way along the normal (CollisionWorld runs EPA for them, ~400 µs on a 150-vertex
    hull against ~5 µs). Pairs that touch without a usable normal go to
    :meth:`~pbd.world.CollisionWorld.distance`.
    """
    hands = [b for b in bodies if b.kind == "hand"]
    tracked = [b for b in bodies if b.kind == "object"]
    static = [b for b in bodies if b.kind == "static"]
    pairs = [(h, o) for h in hands for o in (*tracked, *static)]
    pairs += [
        (a, b)
        for i, a in enumerate(tracked)
        for b in (*tracked[i + 1 :], *static)
        if not (a.group and a.group == b.group)
    ]
    if not pairs:
        return Contacts.empty()
    # Per shape: world AABB at every step (static bodies: once, broadcast).
    boxes = {id(b): [_world_aabbs(_local_corners([s]), b.poses) for s in b.shapes] for b in bodies}
    cand: list[tuple[NDArray[np.int64], int, int, int]] = []  # (steps, pair, shape a, shape b)
    for k, (a, b) in enumerate(pairs):
        for i, (la, ha) in enumerate(boxes[id(a)]):
            for j, (lb, hb) in enumerate(boxes[id(b)]):
                near = np.all((la - threshold <= hb) & (lb - threshold <= ha), axis=1)
                idx = np.flatnonzero(np.broadcast_to(near, (m,)))
                if idx.size:
                    cand.append((idx, k, i, j))
    if not cand:
        return Contacts.empty()
    steps = np.concatenate([c[0] for c in cand])
    meta = np.repeat(np.array([c[1:] for c in cand]), [c[0].size for c in cand], axis=0)
    order = np.lexsort((meta[:, 0], steps))
    steps, meta = steps[order], meta[order]
    used = {id(p): p for ab in pairs for p in ab}
    # One fcl object per shape (global shape index g), its world rotation and translation at
    # every step (static shapes: once), and the step it was last placed at.
    gid: dict[tuple[int, int], int] = {}
    objs: list[fcl.CollisionObject] = []
    rots: list[NDArray[np.float64]] = []
    trans: list[NDArray[np.float64]] = []
    for b in used.values():
        for i, s in enumerate(b.shapes):
            gid[(id(b), i)] = len(objs)
            objs.append(fcl.CollisionObject(fcl_geometry(s), fcl.Transform()))
            T = b.poses @ s.T_body_shape
            rots.append(T[:, :3, :3].copy())
            trans.append(T[:, :3, 3].copy())
    moving = [r.shape[0] > 1 for r in rots]
    placed = [-1] * len(objs)
    ga = np.array([gid[(id(pairs[k][0]), i)] for k, i, _ in meta.tolist()], dtype=np.intp)
    gb = np.array([gid[(id(pairs[k][1]), j)] for k, _, j in meta.tolist()], dtype=np.intp)

    def place(g: int, t: int) -> fcl.CollisionObject:
        ti = t if moving[g] else 0
        obj = objs[g]
        if placed[g] != ti:  # a shape in several pairs of one step is placed once
            obj.setRotation(rots[g][ti])
            obj.setTranslation(trans[g][ti])
            placed[g] = ti
        return obj

    world: CollisionWorld | None = None
    rows: list[tuple] = []
    # Runs of equal (step, pair): the pair's distance is the minimum over its candidate shapes.
    keys = steps * len(pairs) + meta[:, 0]
    starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    ends = np.r_[starts[1:], keys.size]
    steps_l = steps.tolist()
    pair_l = meta[:, 0].tolist()
    ga_l, gb_l = ga.tolist(), gb.tolist()
    for s0, s1 in zip(starts.tolist(), ends.tolist(), strict=True):
        t = steps_l[s0]
        a, b = pairs[pair_l[s0]]
        best: tuple | None = None
        penetrating = False
        for g_a, g_b in zip(ga_l[s0:s1], gb_l[s0:s1], strict=True):
            r = _shape_distance(place(g_a, t), place(g_b, t))
            if r is None:
                penetrating = True
                break
            if best is None or r[0] < best[0]:
                best = r
        if penetrating:
            # Overlap without a usable contact normal: CollisionWorld's full treatment.
            if world is None:
                world = _world_of(used.values())
            for n in (a, b):
                if n.poses.shape[0] > 1:
                    world.set_pose(n.name, n.poses[t])
            res = world.distance(a.name, b.name)
            dx, pa, pb, normal = res.distance, res.point_a, res.point_b, res.normal
        else:
            assert best is not None
            dx, pa, pb, normal = best
        if dx < threshold:
            rows.append((t, a.name, pa, normal, b.name, pb, -normal, dx))
    if not rows:
        return Contacts.empty()
    cols = list(zip(*rows, strict=True))
    return Contacts(
        np.array(cols[0], dtype=np.int64),
        cols[1],
        np.array(cols[2]),
        np.array(cols[3]),
        cols[4],
        np.array(cols[5]),
        np.array(cols[6]),
        np.array(cols[7], dtype=np.float64),
    )


# The fcl queries of pbd.world.CollisionWorld (see its module docstring) on the shapes the broad
# phase picked: unsigned distance with witness points (analytic for primitives, GJK otherwise;
# -1 on overlap), and for overlaps the contact query for depth, normal and contact point.
_DIST_REQUEST = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=False)
_CONTACT_REQUEST = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
_NARROW_TOL = 1e-6  # below this the witness points no longer give a direction


def _shape_distance(oa: fcl.CollisionObject, ob: fcl.CollisionObject):
    """``(dx, p_a, p_b, n)`` of two placed shapes, n the unit normal from a to b; None when
    they overlap or touch without a contact normal (left to CollisionWorld.distance)."""
    res = fcl.DistanceResult()
    d = float(fcl.distance(oa, ob, _DIST_REQUEST, res))
    if d > _NARROW_TOL:
        pa, pb = res.nearest_points  # float64 arrays (3,)
        v = pb - pa
        nv = float(np.sqrt(v @ v))
        return (d, pa, pb, v / nv) if nv > _NARROW_TOL else None
    cres = fcl.CollisionResult()
    if fcl.collide(oa, ob, _CONTACT_REQUEST, cres) and cres.contacts:
        c = cres.contacts[0]
        n = np.asarray(c.normal, dtype=np.float64)
        nn = float(np.sqrt(n @ n))
        if nn > 0:
            # Deepest points of each shape inside the other, half the depth either side of the
            # contact point along the normal (EPA witness points cost ~100x more on hulls).
            n = n / nn
            depth = float(c.penetration_depth)
            pos = np.asarray(c.pos, dtype=np.float64)
            return -depth, pos + 0.5 * depth * n, pos - 0.5 * depth * n, n
    return None


def _world_of(bodies: Iterable[ContactBody]) -> CollisionWorld:
    world = CollisionWorld()
    for b in bodies:
        world.add_body(b.name, b.shapes, b.poses[0])
    return world


def _scene_from(synced: SyncedStreams, scene_path: str | os.PathLike[str] | None):
    """The scene attached to the recording, else ``scene_path``; ``(scene, origin)`` or None."""
    data = synced.attachments.get("scene.yaml")
    if data is not None:
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "scene.yaml"
            p.write_bytes(data)
            try:
                return load_scene(p, database=load_objects()), "attachment scene.yaml"
            except PbdError as exc:
                raise RecordingError(
                    f"attachment scene.yaml: {exc.where + ': ' if exc.where else ''}{exc.message}",
                    file=synced.path,
                ) from exc
    if scene_path is not None:
        return load_scene(scene_path), str(scene_path)
    return None


def _object_bodies(scene: Any, name: str, synced: SyncedStreams) -> list[ContactBody]:
    """Contact bodies of scene instance ``name``: one per link with geometry.

    The base link is the body ``name``, other links of articulated objects ``name/<link>``
    (the vision id the teacher publishes for moving links). A body is tracked when vision has
    it; a link that vision does not track follows its tracked object at the scene's joint
    values; an untracked object stays at its scene pose (static).
    """
    model = scene.models[name]
    joints = {
        k.split("/", 1)[1]: v for k, v in scene.joint_values.items() if k.startswith(f"{name}/")
    }
    T_obj_link = model.link_transforms(joints) if model.articulated else {"base": np.eye(4)[None]}
    obj = synced.objects.get(name)
    T_w_obj = (
        transform_from_pq(obj.positions, obj.quats)
        if obj is not None
        else scene.object_poses()[name][None]
    )
    out = []
    for k, link in enumerate(model.links):
        if not link.shapes:
            continue
        body = name if k == 0 else f"{name}/{link.name}"
        if body in synced.objects:
            s = synced.objects[body]
            poses, kind = transform_from_pq(s.positions, s.quats), "object"
        else:
            poses = T_w_obj @ T_obj_link[link.name][0]
            kind = "object" if obj is not None else "static"
        out.append(ContactBody(body, tuple(link.shapes), poses, kind, group=name))
    return out


def ingest(
    in_path: str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    *,
    topics: Mapping[str, Any] | None = None,
    classifier: GraspClassifier | None = None,
    rate: float = 100.0,
    max_gap: float | Mapping[str, float] | None = None,
    contact_threshold: float = CONTACT_THRESHOLD,
    scene_path: str | os.PathLike[str] | None = None,
    extra_metadata: Mapping[str, Any] | None = None,
) -> IngestReport:
    """Ingest one demonstration (see the module docstring).

    Parameters
    ----------
    in_path : str or Path
        Raw MCAP (pbd format, or ROS 2 with ``topics``).
    out_path : str or Path
        Derived MCAP, written atomically (nothing is written when an error is raised).
    topics : mapping, optional
        ROS 2 topics table (``topics:`` of the task file).
    classifier : GraspClassifier, optional
        Default: :func:`default_grasp_classifier`.
    rate : float
        Clock rate, Hz.
    max_gap : float or mapping, optional
        Longest bridged gap, s (see :func:`pbd.io.resample`).
    contact_threshold : float
        Δx, m (§4.1.2: 5 mm).
    scene_path : str or Path, optional
        Scene used when the recording has no ``scene.yaml`` attachment.
    extra_metadata : mapping, optional
        Stored under ``pbd.derived`` / ``ingest``.

    Raises
    ------
    PbdError
        One-line errors naming the file and the channel / timestamp.
    """
    try:
        return _ingest(
            in_path,
            out_path,
            topics=topics,
            classifier=classifier,
            rate=rate,
            max_gap=max_gap,
            contact_threshold=contact_threshold,
            scene_path=scene_path,
            extra_metadata=extra_metadata,
        )
    except ValueError as exc:
        # Shape and value checks deep in the libraries: still one line naming the file.
        raise RecordingError(str(exc).splitlines()[0], file=os.fspath(in_path)) from exc


def _ingest(
    in_path: str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    *,
    topics: Mapping[str, Any] | None = None,
    classifier: GraspClassifier | None = None,
    rate: float = 100.0,
    max_gap: float | Mapping[str, float] | None = None,
    contact_threshold: float = CONTACT_THRESHOLD,
    scene_path: str | os.PathLike[str] | None = None,
    extra_metadata: Mapping[str, Any] | None = None,
) -> IngestReport:
    src, dst = os.fspath(in_path), os.fspath(out_path)
    if not (isinstance(rate, int | float) and rate > 0):
        raise PbdError(f"rate must be a positive number of Hz, got {rate!r}", file=src)
    if not contact_threshold > 0:
        raise PbdError(f"contact threshold must be positive, got {contact_threshold!r}", file=src)
    timings: dict[str, float] = {}
    cpu: dict[str, float] = {}
    t0, c0 = time.perf_counter(), time.process_time()
    peek = _peek_channels(src)
    if peek is not None:
        have, ros2 = peek
        listing = ", ".join(f"{t} ({s})" for t, s in sorted(have.items())) or "none"
        if ros2 and topics is None:
            raise RecordingError(
                f"ROS 2 recording but no topics table (the task file's 'topics:'); the file "
                f"has: {listing}",
                file=src,
            )
        if not ros2:
            # A topics table maps ROS 2 topics only; pbd recordings name their channels.
            topics = None
            if not any(t in _DEMO_TOPICS for t in have):
                raise RecordingError(
                    f"no demonstration channels ({', '.join(_DEMO_TOPICS)}); the file has: "
                    f"{listing}",
                    file=src,
                )
    rec = read_recording(src, require=(), topics=topics)
    if not rec.wrists:
        have = ", ".join(sorted(_channels(rec))) or "none"
        raise RecordingError(
            f"missing channel: no wrist tracker (/tracker/left/wrist or /tracker/right/wrist, "
            f"or a ROS topic with role wrist); the file has: {have}",
            file=src,
        )
    timings["read"] = time.perf_counter() - t0
    cpu["read"] = time.process_time() - c0

    t0, c0 = time.perf_counter(), time.process_time()
    synced = resample(rec, rate, max_gap=max_gap)
    m = synced.times.size
    timings["resample"] = time.perf_counter() - t0
    cpu["resample"] = time.process_time() - c0

    missing = list(synced.missing_modalities)
    skipped: list[str] = []
    hand_length = _hand_length(synced)
    hands = {side: HumanHand(side, hand_length) for side in synced.wrists}
    for side in synced.wrists:
        if side not in synced.gloves:
            if "glove" not in missing:
                missing.append(f"glove/{side}")
            skipped += [f"fk/{side}: no glove", f"grasp/{side}: no glove"]
    for side in synced.gloves:
        if side not in synced.wrists:
            missing.append(f"wrist/{side}")
            skipped += [f"fk/{side}: glove but no wrist tracker"]

    t0, c0 = time.perf_counter(), time.process_time()
    tips, links = hand_fk(synced, hands)
    timings["fk"] = time.perf_counter() - t0
    cpu["fk"] = time.process_time() - c0

    t0, c0 = time.perf_counter(), time.process_time()
    bodies: list[ContactBody] = []
    scene_info = _scene_from(synced, scene_path)
    if scene_info is None:
        skipped.append("contacts: no scene (no scene.yaml attachment and no task scene)")
    else:
        scene, scene_src = scene_info
        for side, hand in hands.items():
            if side in synced.gloves:
                for name, T in links.items():
                    if name.startswith(f"{side}_"):
                        bodies.append(ContactBody(name, tuple(hand.link_shapes[name]), T, "hand"))
            else:
                palm = f"{side}_wrist"  # the palm box, rigid in the wrist frame
                bodies.append(
                    ContactBody(
                        palm, tuple(hand.link_shapes[palm]), _wrist_transforms(synced, side), "hand"
                    )
                )
        for name in scene.names:
            bodies += _object_bodies(scene, name, synced)
        known = {b.name for b in bodies}
        untracked = [o for o in synced.objects if o not in known]
        if untracked:
            skipped.append(f"contacts of {', '.join(untracked)}: not in the scene")
    contacts = compute_contacts(bodies, m, contact_threshold)
    timings["contacts"] = time.perf_counter() - t0
    cpu["contacts"] = time.process_time() - c0

    t0, c0 = time.perf_counter(), time.process_time()
    grasps: dict[str, list[str]] = {}
    if synced.gloves:
        # The grasp class needs the finger joints only (a hand without wrist tracker too).
        clf = classifier if classifier is not None else default_grasp_classifier()
        for side in synced.gloves:
            grasps[side] = clf.predict(_glove_angles(synced, side)).tolist()
    timings["grasp"] = time.perf_counter() - t0
    cpu["grasp"] = time.process_time() - c0

    t0, c0 = time.perf_counter(), time.process_time()
    velocities = stream_velocities(synced)
    timings["velocities"] = time.perf_counter() - t0
    cpu["velocities"] = time.process_time() - c0

    for what in missing:
        log.warning("%s: modality %s missing", src, what)
    for what in skipped:
        log.warning("%s: skipped %s", src, what)
    info = {
        "missing": missing,
        "skipped": skipped,
        "rate": rate,
        "max_gap": max_gap if not isinstance(max_gap, Mapping) else dict(max_gap),
        "contact_threshold": contact_threshold,
        "contact_bodies": [b.name for b in bodies],
        "scene": None if scene_info is None else scene_info[1],
        "fingertips": list(tips),
        "hand_length": hand_length,
        **dict(extra_metadata or {}),
    }
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        write_derived(
            dst,
            synced,
            fingertips=tips,
            contacts=contacts,
            grasp_classes=grasps,
            velocities=velocities,
            metadata={"contact_threshold": contact_threshold, "ingest": info},
        )
    except ValueError as exc:
        raise RecordingError(f"cannot write derived streams ({exc})", file=src) from exc
    timings["write"] = time.perf_counter() - t0
    cpu["write"] = time.process_time() - c0
    counts = {
        side: {c: int(n) for c, n in zip(*np.unique(g, return_counts=True), strict=True)}
        for side, g in grasps.items()
    }
    return IngestReport(
        input=src,
        output=dst,
        source=synced.source,
        steps=m,
        rate=float(rate),
        duration=float(synced.times[-1] - synced.times[0]) if m else 0.0,
        missing_modalities=tuple(missing),
        skipped=tuple(skipped),
        gaps=synced.gaps,
        fingertips=tuple(tips),
        contact_bodies=tuple(b.name for b in bodies),
        n_contacts=int(contacts.step.size),
        grasp_counts=counts,
        timings=timings,
        cpu_timings=cpu,
    )


#: Keys of a task file's ``ingest:`` section that ingest uses (the schema allows others).
INGEST_KEYS = ("rate", "max_gap", "contact_threshold", "classifier")


def resolve_task(task: str | os.PathLike[str]) -> Path:
    """A task file from a path or a task name (``workflows/tasks/<task>.yaml``)."""
    p = Path(task)
    if p.suffix in (".yaml", ".yml") or p.exists():
        if not p.exists():
            raise PbdError("task file not found", file=str(p))
        return p
    cand = task_path(str(task))
    if not cand.exists():
        raise PbdError(f"no task file {str(task)!r} and no {cand}")
    return cand


def task_params(task_file: str | os.PathLike[str]) -> dict[str, Any]:
    """What ingest takes from a task file (read and checked by :func:`pbd.tasks.load_task`).

    Returns
    -------
    dict
        ``task`` (name), ``topics`` (mapping or None), ``scene`` (path of the task's scene file,
        or None when there is none) and ``ingest`` (the ``ingest:`` parameters).

    Raises
    ------
    PbdError
        Schema violations and bad values, naming the file and the YAML path.
    """
    path = resolve_task(task_file)
    task = load_task(path)
    params = dict(task.ingest)
    file = str(path)
    for k in ("rate", "contact_threshold"):
        v = params.get(k)
        if v is not None and not (isinstance(v, int | float) and v > 0):
            raise ValidationError("must be a positive number", file=file, where=f"ingest.{k}")
    clf = params.get("classifier")
    if clf is not None and not isinstance(clf, str):
        raise ValidationError("must be a model path", file=file, where="ingest.classifier")
    scene = task_scene_path(task.scene)
    return {
        "task": task.name,
        "topics": None if task.topics is None else dict(task.topics),
        "scene": scene if scene.exists() else None,
        "ingest": params,
    }


def run_ingest(
    in_mcap: str | os.PathLike[str],
    out_mcap: str | os.PathLike[str],
    task_file: str | os.PathLike[str] | None = None,
    topics: Mapping[str, Any] | None = None,
    classifier: GraspClassifier | str | os.PathLike[str] | None = None,
    rate: float | None = None,
    *,
    scene: str | os.PathLike[str] | None = None,
) -> IngestReport:
    """Ingest one demonstration.

    Parameters
    ----------
    in_mcap, out_mcap : str or Path
        Raw recording and derived file (written atomically; nothing on error).
    task_file : str or Path, optional
        Task file or task name; supplies ``topics``, the scene and ``ingest`` parameters.
    topics : mapping, optional
        ROS 2 topics table; overrides the task file's.
    classifier : GraspClassifier or path, optional
        Grasp classifier or its model file; default the task's ``ingest.classifier``, else one
        fitted on the spot on synthetic postures.
    rate : float, optional
        Clock rate, Hz; default the task's ``ingest.rate``, else 100 Hz.
    scene : str or Path, optional
        Scene file for recordings without a ``scene.yaml`` attachment; default the task's scene.

    Returns
    -------
    IngestReport
    """
    params: dict[str, Any] = {"topics": None, "scene": None, "ingest": {}, "task": None}
    if task_file is not None:
        params = task_params(task_file)
    ing = params["ingest"]
    clf = classifier if classifier is not None else ing.get("classifier")
    if clf is not None and not isinstance(clf, GraspClassifier):
        clf = GraspClassifier.load(clf)
    kw: dict[str, Any] = {}
    if "contact_threshold" in ing:
        kw["contact_threshold"] = float(ing["contact_threshold"])
    return ingest(
        in_mcap,
        out_mcap,
        topics=topics if topics is not None else params["topics"],
        classifier=clf,
        rate=float(rate if rate is not None else ing.get("rate", 100.0)),
        max_gap=ing.get("max_gap"),
        scene_path=scene if scene is not None else params["scene"],
        extra_metadata={"task": params["task"]},
        **kw,
    )


def _hand_length(synced: SyncedStreams) -> float:
    """The teacher's hand length (m) from ``pbd.demo`` (``hand_length``, or the ``hand_length=``
    of its ``hand_model`` text: the user-dependent hand model of §4.1.1); else the default."""
    demo = synced.metadata.get("pbd.demo", {})
    value = demo.get("hand_length")
    if value is None:
        m = re.search(r"hand_length=([0-9]*\.?[0-9]+)", str(demo.get("hand_model", "")))
        value = m.group(1) if m else HAND_LENGTH
    try:
        length = float(value)
    except (TypeError, ValueError):
        length = float("nan")
    if not 0.1 <= length <= 0.3:
        raise RecordingError(
            f"hand length {value!r} is not a human hand length in m (0.1-0.3)",
            file=synced.path,
            where="metadata pbd.demo",
        )
    return length


def _peek_channels(path: str) -> tuple[dict[str, str], bool] | None:
    """Topic -> schema name and whether the file is ROS 2 (CDR), from the summary; None when
    the file cannot be read this way (then :func:`pbd.io.read_recording` reports why)."""
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            profile = reader.get_header().profile
            summary = reader.get_summary()
    except Exception:  # noqa: BLE001 - any failure is reported by read_recording below
        return None
    if summary is None:
        return None
    chans = {
        ch.topic: (summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas else "")
        for ch in summary.channels.values()
    }
    ros2 = profile == "ros2" or any(
        ch.message_encoding == "cdr" for ch in summary.channels.values()
    )
    return chans, ros2


def _channels(rec: Any) -> list[str]:
    return sorted({s.channel for s in rec.streams().values()})
