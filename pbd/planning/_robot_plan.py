"""Plan a strategy graph for a robot in a scene and check the plan (thesis §3.4, §5.2; DESIGN §6).

:func:`plan_in_scene` is the work of the ``plan`` stage:

1. :func:`~pbd.planning.map_to_robot` splits the model into planned and deferred constraints
   and finds the grasps (Pick / Place goals).
2. A :class:`FrameResolver` over the scene's frame tree and the robot base pose, a
   :class:`~pbd.world.CollisionWorld` with the robot links and the scene instances, and a
   :class:`GraphPlanner` over the arms whose hands the model constrains. Attached objects
   follow their hand frame in the collision world (``CollisionWorld.attach``); contacts between
   a grasping hand and its object, and between a grasped object and what it stands on at the
   start (its support), are allowed.
3. The path is timed (each segment at most ``joint_speed`` rad/s on its largest joint motion,
   at least ``min_segment_time`` s), turned into a :class:`pbd.io.Plan` with the object poses,
   the grasp :class:`~pbd.io.Attachment` intervals and the regions of the planned position
   constraints, and densified to 1 cm / 1° (:func:`pbd.io.densify`).
4. The constraints are re-checked on the dense plan (:func:`pbd.simulation.check_constraints`
   on the planned states: node constraints at the time the node is reached, arc constraints
   over the whole segment), collisions are re-checked at every dense sample, and the grasp
   quality of every Pick goal is evaluated by closing the robot hand on the object
   (:func:`robot_grasp_quality`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from pbd._threads import with_single_blas_thread
from pbd.constraints import PositionConstraint
from pbd.graph import StrategyGraph
from pbd.io import Attachment, Plan, PlanRegion, densify
from pbd.planning._contact import PlacementSettler
from pbd.planning._graph import GraphPlanner, PlanContext, PlanResult
from pbd.planning._mapping import GraspEvent, RobotMapping, map_to_robot
from pbd.planning._state import FrameResolver
from pbd.spatial import invert_transform
from pbd.world import CollisionWorld, Robot, Scene, Shape, close_hand, grasp_quality

__all__ = [
    "SceneCollision",
    "ScenePlan",
    "free_start",
    "plan_in_scene",
    "robot_grasp_quality",
    "timed_path",
]

FINGERS = ("thumb", "index", "middle", "ring", "little")

#: Planner tolerance (m, rad): half the plan stage's path check (1e-3; the dense plan between
#: planned states deviates a little more). Learned regions are fitted to *tracked* object poses
#: (vision noise up to 5 mm / 2 deg) and hold in the true scene only up to that noise; in the
#: demonstrated scenes their intersections come within a few 1e-4 of feasible, not 1e-4.
PLAN_TOL = 5e-4


def _hand_links(robot: Robot, side: str) -> list[str]:
    """Links of ``side``'s hand with geometry (wrist, palm and fingers)."""
    keys = ("wrist", "palm", *FINGERS)
    return [
        ln
        for ln in robot.link_names
        if ln.startswith(f"{side}_") and robot.link_shapes.get(ln) and any(k in ln for k in keys)
    ]


#: Name, extent and thickness (m) of the floor body of :class:`SceneCollision`.
FLOOR = "floor"
FLOOR_SIZE = 20.0
FLOOR_THICKNESS = 0.1


def _fixed_links(robot: Robot, resolver: FrameResolver, links: Sequence[str]) -> list[str]:
    """The links among ``links`` whose pose no joint changes (same at two configurations)."""
    rng = np.random.default_rng(0)
    Q = rng.uniform(robot.lower, robot.upper, size=(2, robot.dof))
    P = resolver.poses(list(links), Q)
    return [n for k, n in enumerate(links) if np.allclose(P[0, k], P[1, k], atol=1e-9)]


class SceneCollision:
    """Collision checks of robot configurations in a scene with grasped objects.

    Parameters
    ----------
    robot : Robot
    scene : Scene
    resolver : FrameResolver
        The base resolver (robot link poses).
    grasps : sequence of GraspEvent
        Hands and objects that touch by design.
    support_margin : float
        Instances closer than this to a grasped object at the start are its support (their
        contacts with it are allowed), m.
    contact_depth : float
        How deep a carried object may penetrate another instance from above, m: placing it on
        (or sliding it along) a support is contact; deeper, or sideways, is passing through (a
        bottle through a crate wall, see :meth:`_support_contact`). Default: the 5 mm contact
        threshold of §4.1.2. Contacts between instances that are not carried are the scene's
        own (objects resting on each other) and never count.
    clearance : float
        How close robot links may come to an object the robot will grasp while the hand may
        not touch it (and to its other links always), m. Physics tracking puts the arm a few
        millimetres off the plan: with zero clearance 4 of 100 learned pringles grasps grazed
        the object in the replay (0.1-3.7 mm).
    carry_clearance : float
        How close a carried object may come to another instance beside it, m (support contacts
        exempt, :meth:`_carry_clear`). The replayed bottle runs 1-3 mm and up to 1° off the
        plan: without a clearance 4 of 24 learned bottle-in-crate plans caught the bottle on a
        pocket rim (13 mm clearance each side) in the replay, with 3 mm none did, but the
        descents into the pocket timed out twice as often (planned 10 of 24 instead of 16; 1.5
        mm: no better). Default 1 mm: with the task-space straight tries (``GraphPlanner``
        ``steer``) descents ran along a pocket wall 0.2 mm off it, and the plan's samples
        between two path points went 0.45 mm into the wall (a path-check collision, 2 of 24
        runs); with 1 mm none did, and 7 of 12 runs succeeded (6 of 12 without).
    """

    #: Overlap left after the support lift that still counts as resolved (touching; fcl's
    #: contact depth of shapes that just touch is ~0), m.
    LIFT_TOL = 1e-6

    def __init__(
        self,
        robot: Robot,
        scene: Scene,
        resolver: FrameResolver,
        grasps: Sequence[GraspEvent] = (),
        support_margin: float = 0.005,
        contact_depth: float = 0.005,
        clearance: float = 0.002,
        carry_clearance: float = 0.001,
    ):
        self.robot = robot
        self.contact_depth = float(contact_depth)
        self.resolver = resolver
        self.links = [n for n, s in robot.link_shapes.items() if s]
        self.world = CollisionWorld()
        self.world.add_robot({n: robot.link_shapes[n] for n in self.links}, robot.adjacent_pairs)
        self.rest = scene.object_poses()
        models = scene.models
        self.instances = [i for i in scene.names if models[i].shapes]
        for inst in self.instances:
            self.world.add_body(inst, models[inst].shapes, self.rest[inst], group="scene")
        self.world.allow(
            [(a, b) for k, a in enumerate(self.instances) for b in self.instances[k + 1 :]]
        )
        # The floor (z <= 0, as the physics replay's plane): without it a planned arm may swing
        # below the table through the floor. Robot links that no joint moves (base, torso) and
        # the scene's instances stand on it.
        T_floor = np.eye(4)
        T_floor[2, 3] = -FLOOR_THICKNESS / 2
        self.world.add_body(
            FLOOR, [Shape("box", (FLOOR_SIZE, FLOOR_SIZE, FLOOR_THICKNESS))], T_floor, group="scene"
        )
        fixed = _fixed_links(robot, resolver, self.links)
        self.world.allow([(FLOOR, b) for b in [*self.instances, *fixed]])
        allowed = []
        self.hand_pairs: dict[str, list[tuple[str, str]]] = {}
        for g in grasps:
            if g.object not in self.world:
                continue
            self.hand_pairs.setdefault(g.object, []).extend(
                (g.object, ln) for ln in _hand_links(robot, g.side)
            )
            allowed += [
                (g.object, o)
                for o in self.instances
                if o != g.object and self.world.distance(g.object, o).distance < support_margin
            ]
        # Carried objects are checked against the other instances (depth rule, _free_pairs);
        # pairs of resting instances stay allowed.
        self.carried = sorted({g.object for g in grasps if g.object in self.world})
        self.world.disallow([(c, o) for c in self.carried for o in self.instances if o != c])
        self.clearance = float(clearance)
        self.carry_clearance = float(carry_clearance)
        self._clear_pairs = [(ln, c) for c in self.carried for ln in self.links]
        self.world.allow(allowed)
        self.frame_links = {f.name: (f.link, f.T_link_frame) for f in robot.frames.values()}
        self._ctx: PlanContext | None = None

    def _configure(self, ctx: PlanContext) -> None:
        if ctx is self._ctx:
            return
        self._touch(ctx.touching)
        for obj in list(self.world.attached()):
            self.world.detach(obj)
        poses = {i: ctx.object_poses.get(i, self.rest[i]) for i in self.instances}
        self.world.set_poses(poses)
        for inst, (frame, T_frame_inst) in ctx.attachments.items():
            if inst not in self.world:
                continue
            link, T_link_frame = self._body_of(frame)
            self.world.attach(inst, link, T_link_frame @ T_frame_inst)
        self._ctx = ctx

    def _touch(self, objects: frozenset[str] | set[str]) -> None:
        """Allow hand contacts with ``objects`` only (grasps in progress)."""
        for obj, pairs in self.hand_pairs.items():
            if obj in objects:
                self.world.allow(pairs)
            else:
                self.world.disallow(pairs)

    def _body_of(self, frame: str) -> tuple[str, NDArray[np.float64]]:
        """The collision body a robot frame is rigid with and ``T_body_frame``: the frame's
        link or its nearest ancestor with geometry (the palm link has none)."""
        link, T = self.frame_links.get(frame, (frame, np.eye(4)))
        body = link
        while body not in self.world and self.robot.link_parents.get(body):
            body = self.robot.link_parents[body]
        if body == link:
            return body, T
        q = self.robot.home[None]
        P = self.resolver.poses([body, link], q)[0]
        return body, invert_transform(P[0]) @ P[1] @ T

    def _unexpected(
        self, pairs: Sequence[tuple[str, str]], attached: Collection[str]
    ) -> list[tuple[str, str]]:
        """The colliding ``pairs`` that count: any with a robot link or the floor, and those
        of a carried (``attached``) object with another instance that are no support contact
        (:meth:`_support_contact`)."""
        inst = set(self.instances)
        out = []
        for a, b in pairs:
            if a in inst and b in inst:
                if not (a in attached or b in attached):
                    continue
                if self._support_contact(a, b, attached):
                    continue
            out.append((a, b))
        return out

    def _support_contact(self, a: str, b: str, attached: Collection[str]) -> bool:
        """Whether the overlap of instances ``a`` and ``b`` (at least one carried) is a support
        contact: at most :attr:`contact_depth` deep and gone when the carried one is lifted by
        :attr:`contact_depth` along world +z. A bottle on a pocket floor passes, one grazing a
        pocket wall does not (lifting leaves it in the wall), though floor and walls are one
        instance; the planner let descents graze the walls of a 4 mm pocket clearance by up to
        5 mm, and in the physics replay the bottle stuck there. Two carried objects keep the
        depth rule alone (neither can be moved apart here: attached poses follow their link).
        """
        if self.world.distance(a, b).distance < -self.contact_depth:
            return False
        if a in attached and b in attached:
            return True
        return self._lifted_distance(a, b, attached, self.contact_depth) > -self.LIFT_TOL

    def _lifted_distance(self, a: str, b: str, attached: Collection[str], dz: float) -> float:
        """Signed distance of instances ``a`` and ``b`` (one of them carried) with the carried
        one lifted by ``dz`` (m, world +z); the poses are restored."""
        # Lift the carried object relative to the other by lowering the other (an attached
        # object's pose follows its link).
        low = b if a in attached else a
        T = self.world.pose(low)
        T_low = T.copy()
        T_low[2, 3] -= dz
        self.world.set_poses({low: T_low})
        try:
            return self.world.distance(a, b).distance
        finally:
            self.world.set_poses({low: T})

    def _carry_clear(self, attached: Collection[str]) -> bool:
        """Whether every carried (``attached``) object keeps :attr:`carry_clearance` from the
        other instances (pairs not allowed), measured with it lifted by :attr:`contact_depth` +
        :attr:`carry_clearance`: a floor it stands on (a support contact) is then that far away,
        a wall beside it as near as without the lift. Two carried objects are exempt."""
        if self.carry_clearance <= 0 or not attached:
            return True
        inst = set(self.instances)
        carried = [c for c in attached if c in inst]
        pairs = [(c, o) for c in carried for o in inst if o not in attached]
        lift = self.contact_depth + self.carry_clearance
        for a, b in self.world.candidate_pairs(pairs, margin=self.carry_clearance):
            if self.world.distance(a, b).distance >= self.carry_clearance:
                continue
            if self._lifted_distance(a, b, attached, lift) < self.carry_clearance - self.LIFT_TOL:
                return False
        return True

    def plan_collisions(
        self, plan: Plan, touch_from: Mapping[str, float] | None = None
    ) -> list[tuple[float, str, str]]:
        """Unexpected contacts ``(time, body, body)`` at every sample of ``plan`` (objects at
        the plan's poses; supports allowed, hand contacts with an object from
        ``touch_from[object]`` s on)."""
        for obj in list(self.world.attached()):
            self.world.detach(obj)
        self._ctx = None
        touch_from = dict(touch_from or {})
        P = self.resolver.poses(self.links, plan.positions)
        out = []
        for i, t in enumerate(plan.times.tolist()):
            self._touch({o for o, t0 in touch_from.items() if t >= t0 - 1e-9})
            poses = {n: P[i, k] for k, n in enumerate(self.links)}
            poses |= {o: T[i] for o, T in plan.object_poses.items() if o in self.world}
            self.world.set_poses(poses)
            attached = {a.object for a in plan.attachments if a.start - 1e-9 <= t <= a.end + 1e-9}
            out += [(t, a, b) for a, b in self._unexpected(self.world.colliding_pairs(), attached)]
        return out

    def checker(self, ctx: PlanContext):  # noqa: ANN201 - a closure q -> bool
        """``q (dof,) -> bool``: collision-free with the attachments and poses of ``ctx``."""

        def free(q: NDArray[np.float64]) -> bool:
            self._configure(ctx)
            P = self.resolver.poses(self.links, np.asarray(q, dtype=np.float64)[None])[0]
            self.world.set_poses({n: P[k] for k, n in enumerate(self.links)})
            if self.world.in_collision() and self._unexpected(
                self.world.colliding_pairs(), ctx.attachments
            ):
                return False
            return self._clear(ctx.attachments) and self._carry_clear(ctx.attachments)

        return free

    def _clear(self, attached: Collection[str]) -> bool:
        """Whether every robot link keeps :attr:`clearance` from the objects to be grasped
        (exempt: pairs allowed at the moment, such as a hand touching its object, and objects
        already attached, which move with the hand)."""
        if self.clearance <= 0 or not self._clear_pairs:
            return True
        for a, b in self.world.candidate_pairs(self._clear_pairs, margin=2 * self.clearance):
            if a in attached or b in attached:
                continue
            if self.world.distance(a, b).distance < self.clearance:
                return False
        return True


class HeldClearance:
    """Keeps a carried object off the instances it stood on at the start.

    :class:`SceneCollision` lets a carried object touch its start support (the cup the left
    hand holds on the table while the right hand pours, pour-in). The learned regions of such
    an object reach a few millimetres into the table (vision noise of the demonstrations), and
    a plan that presses a welded object into the table makes the physics replay push it back:
    the held cup then tilted 1-3° against the hand, beyond the tight orientation regions of
    the pour. The planner therefore keeps carried objects ``gap`` off their start supports
    (the scene puts resting objects 1 mm over what they stand on; physics holds them there).

    Parameters
    ----------
    world : CollisionWorld
        The scene's instances as bodies (e.g. a :class:`PlacementSettler`'s world; each check
        moves the carried object and its supports to their poses).
    rest_poses : mapping str -> ndarray (4, 4)
        Instance poses at the start (supports not moved by the plan stay there).
    supports : mapping str -> sequence of str
        Carried object -> the instances it stood on.
    gap : float
        Smallest distance of a carried object to its start supports, m (less than the
        scene's 1 mm, so that an object lifted from rest is clear).
    """

    def __init__(
        self,
        world: CollisionWorld,
        rest_poses: Mapping[str, NDArray[np.float64]],
        supports: Mapping[str, Sequence[str]],
        gap: float = 8e-4,
    ):
        self.world = world
        self.rest_poses = dict(rest_poses)
        self.supports = {o: tuple(b for b in s if b in world) for o, s in supports.items()}
        self.supports = {o: s for o, s in self.supports.items() if s}
        self.gap = float(gap)

    def checker(self, ctx: PlanContext):  # noqa: ANN201 - a closure q -> bool, or None
        """``q (dof,) -> bool`` for the objects ``ctx`` attaches (None: none has a support)."""
        items = [
            (o, frame, np.asarray(T_f_o, dtype=np.float64), self.supports[o])
            for o, (frame, T_f_o) in ctx.attachments.items()
            if o in self.supports and o in self.world
        ]
        if not items:
            return None
        frames = [f for _, f, _, _ in items]
        pairs = [[(o, s) for s in sup] for o, _, _, sup in items]
        at = {
            s: np.asarray(ctx.object_poses.get(s, self.rest_poses[s]), dtype=np.float64)
            for *_, sup in items
            for s in sup
        }

        # Lowered by the gap, a carried object must not overlap its supports: a boolean
        # overlap test on the few shape pairs whose boxes meet, not a distance over all of
        # them (the cup's 57 convex pieces made that 0.2 ms per check).
        down = np.eye(4)
        down[2, 3] = -self.gap
        every = [p for prs in pairs for p in prs]

        def clear(q: NDArray[np.float64]) -> bool:
            P = ctx.resolver.poses(frames, np.asarray(q, dtype=np.float64)[None])[0]
            low = {o: down @ P[k] @ T_f_o for k, (o, _, T_f_o, _) in enumerate(items)}
            self.world.set_poses(at | low)
            return not self.world.in_collision(every)

        return clear


def free_start(
    robot: Robot,
    q_home: NDArray[np.float64],
    free,  # noqa: ANN001 - q -> bool
    seed: int = 0,
    samples: int = 100,
    scales: Sequence[float] = (0.3, 0.6, 1.0),
    drop: float = 0.05,
) -> NDArray[np.float64]:
    """``q_home`` if collision-free, else the closest collision-free random perturbation of the
    arm joints (Gaussian, growing ``scales`` rad; ``samples`` per scale). The adero home pose
    reaches into the table of the tabletop scenes. Perturbations that lower an arm tip by more
    than ``drop`` m below its home height are taken only when no other is free: a start with
    the hand under the table makes every reach a long detour around the table edge. Returns
    ``q_home`` when nothing is free (the planner then reports ``invalid_start``)."""
    if free(q_home):
        return q_home
    rng = np.random.default_rng(seed)
    kin = robot.kinematics()
    tips = list(robot.arm_tips.values())

    def heights(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([kin.frame_pose(q, t)[2, 3] for t in tips])

    z_home = heights(q_home)
    arms = np.unique(np.concatenate([np.asarray(v, dtype=np.intp) for v in robot.arms.values()]))
    low: NDArray[np.float64] | None = None
    for sc in scales:
        Q = np.repeat(q_home[None], samples, axis=0)
        Q[:, arms] += rng.normal(0.0, sc, (samples, arms.size))
        Q = np.clip(Q, robot.lower, robot.upper)
        d = np.linalg.norm(Q - q_home, axis=1)
        for i in np.argsort(d):
            if not free(Q[i]):
                continue
            if np.all(heights(Q[i]) >= z_home - drop):
                return Q[i]
            if low is None:
                low = Q[i]
    return q_home if low is None else low


def timed_path(
    segments: Sequence[NDArray[np.float64]],
    joint_speed: float = 0.5,
    min_segment_time: float = 0.5,
    pause: float = 0.2,
    sample_time: float = 0.05,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]:
    """Concatenate segment paths and time them, coming to rest at every segment end.

    Returns ``(times (n,), Q (n, dof), ends (s,))``: ``ends[k]`` is the sample index at which
    segment ``k`` ends. Each segment follows its path (piecewise linear in joint space, every
    path sample kept) with a sinusoidal time scaling, ``s(τ) = (1 - cos πτ) / 2`` of the path
    length (largest joint step), so it starts and ends at rest; its largest joint speed is
    ``joint_speed`` (rad/s), i.e. it lasts ``max(min_segment_time, π/2 length / joint_speed)``
    s, sampled at least every ``sample_time`` s. It then holds its end for ``pause`` s, and the
    segment ends there: the demonstrations pause at every subgoal (§4.1.3), and a hand that
    lets go or closes while it moves hands the object its velocity (a bottle released at
    constant joint speed spun 18° about its axis on the table in the physics replay).
    Single-sample segments stand still for ``min_segment_time``.
    """
    segs = [np.asarray(P, dtype=np.float64) for P in segments]
    if not segs:
        raise ValueError("timed_path needs at least one segment")
    times: list[NDArray[np.float64]] = [np.zeros(1)]
    Qs: list[NDArray[np.float64]] = [segs[0][:1]]
    ends = []
    t = 0.0
    n = 1
    for k, P in enumerate(segs):
        if k == 0 and len(P) == 1:
            ends.append(0)  # the start
            continue
        P = np.concatenate([Qs[-1][-1:], P])  # the segment starts where the last ended
        steps = np.max(np.abs(np.diff(P, axis=0)), axis=1)
        length = float(steps.sum())
        if length == 0.0:
            ts = np.array([t + max(min_segment_time, pause)])  # standing still
            Qk = P[-1:]
        else:
            dur = max(min_segment_time, 0.5 * np.pi * length / joint_speed)
            frac = np.concatenate([[0.0], np.cumsum(steps) / length])
            tau = np.linspace(0.0, 1.0, max(2, int(np.ceil(dur / sample_time)) + 1))
            F = np.union1d(frac, 0.5 * (1.0 - np.cos(np.pi * tau)))
            # Path samples at the fractions F (linear between the planned samples), times
            # from the inverse scaling; the first is the previous end.
            seg = np.clip(np.searchsorted(frac, F, side="right") - 1, 0, len(P) - 2)
            width = np.where(steps[seg] > 0, steps[seg], length) / length
            w = np.clip((F - frac[seg]) / width, 0.0, 1.0)[:, None]
            Qk = ((1.0 - w) * P[seg] + w * P[seg + 1])[1:]
            ts = (t + dur * np.arccos(np.clip(1.0 - 2.0 * F, -1.0, 1.0)) / np.pi)[1:]
            Qk[-1] = P[-1]
            if pause > 0:
                ts = np.concatenate([ts, [ts[-1] + pause]])
                Qk = np.concatenate([Qk, P[-1:]])
        times.append(ts)
        Qs.append(Qk)
        n += len(Qk)
        ends.append(n - 1)
        t = float(ts[-1])
    T = np.concatenate(times)
    Q = np.concatenate(Qs)
    keep = np.concatenate([[True], np.diff(T) > 1e-9])
    idx = np.cumsum(keep) - 1
    return T[keep], Q[keep], idx[np.asarray(ends)].astype(np.intp)


@dataclass(frozen=True, eq=False)
class ScenePlan:
    """Outcome of :func:`plan_in_scene`.

    Attributes
    ----------
    result : PlanResult
    mapping : RobotMapping
    plan : Plan
        The dense plan up to the last reached node (the start alone if none was reached).
    node_times : mapping str -> float
        Plan time at which each reached node is reached, s.
    segment_windows : tuple of (str, (float, float))
        Arc id (``a->b``) and its time window.
    start_poses : mapping str -> ndarray (4, 4)
        Frozen start frames.
    grasp_qualities : mapping str -> float
        Grasp-quality constraint id -> ε of the robot hand closed on the object at the Pick goal.
    resolver : FrameResolver
    collision : SceneCollision
    touch_from : mapping str -> float
        Grasped object -> time from which the hand may touch it (start of the approach into
        the Pick node), s.
    """

    result: PlanResult
    mapping: RobotMapping
    plan: Plan
    node_times: Mapping[str, float] = field(default_factory=dict)
    segment_windows: tuple[tuple[str, tuple[float, float]], ...] = ()
    start_poses: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    grasp_qualities: Mapping[str, float] = field(default_factory=dict)
    resolver: FrameResolver | None = None
    collision: SceneCollision | None = None
    touch_from: Mapping[str, float] = field(default_factory=dict)


def robot_grasp_quality(
    robot: Robot,
    scene_collision: SceneCollision,
    q: NDArray[np.float64],
    grasp: GraspEvent,
    object_pose: NDArray[np.float64],
    com: NDArray[np.float64],
) -> tuple[float, NDArray[np.float64]]:
    """ε of the robot hand of ``grasp.side`` closed on ``grasp.object`` at configuration ``q``.

    The hand closes from ``q`` towards the joint upper limits (flexion) finger by finger until
    each finger touches (:func:`pbd.world.close_hand`); ε is the Ferrari–Canny measure of the
    contacts (:func:`pbd.world.grasp_quality`, §5.2.1). Returns ``(epsilon, q_closed (dof,))``.
    """
    hand = np.array(robot.hands[grasp.side], dtype=np.intp)
    names = [robot.joint_names[i] for i in hand]
    fingers = {
        f: [int(i) for i, nm in zip(hand, names, strict=True) if f"_{f}_" in nm] for f in FINGERS
    }
    fingers = {f: j for f, j in fingers.items() if j}
    links = _hand_links(robot, grasp.side)
    hand_links = {f: [ln for ln in links if f"_{f}_" in ln] for f in fingers}
    world = CollisionWorld()
    world.add_body(grasp.object, scene_collision.world.shapes(grasp.object), object_pose)
    for ln in links:
        world.add_body(ln, robot.link_shapes[ln])
    resolver = scene_collision.resolver
    palm = [ln for ln in links if not any(ln in v for v in hand_links.values())]

    def fk(qq: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
        P = resolver.poses(links, qq[None])[0]
        return {ln: P[k] for k, ln in enumerate(links)}

    q_closed = q.copy()
    # Close the flexion joints; abduction (the first joint of a finger) stays.
    for js in fingers.values():
        for j in js[1:] if len(js) > 1 else js:
            q_closed[j] = robot.upper[j]
    res = close_hand(
        fk,
        q,
        q_closed,
        world,
        hand_links,
        grasp.object,
        finger_joints=fingers,
        palm_links=palm,
        steps=16,
    )
    eps = grasp_quality(res.contacts, com, object_name=grasp.object) if res.contacts else 0.0
    return float(eps), res.q


def start_supports(
    world: CollisionWorld, grasps: Sequence[GraspEvent], margin: float = 0.005
) -> dict[str, list[str]]:
    """Grasped object -> the bodies of ``world`` (at their current, resting poses) within
    ``margin`` (m) of it: what it stands on."""
    out: dict[str, list[str]] = {}
    for g in grasps:
        if g.object in world and g.object not in out:
            out[g.object] = [
                b
                for b in world.bodies
                if b != g.object and world.distance(g.object, b).distance < margin
            ]
    return out


def placement_settler(scene: Scene) -> PlacementSettler:
    """A :class:`PlacementSettler` over ``scene``'s instances and the floor (the replay's
    plane), for where the objects the robot puts down come to rest."""
    world = CollisionWorld()
    models = scene.models
    rest = scene.object_poses()
    for inst in scene.names:
        if models[inst].shapes:
            world.add_body(inst, models[inst].shapes, rest[inst], group="scene")
    T_floor = np.eye(4)
    T_floor[2, 3] = -FLOOR_THICKNESS / 2
    world.add_body(
        FLOOR, [Shape("box", (FLOOR_SIZE, FLOOR_SIZE, FLOOR_THICKNESS))], T_floor, group="scene"
    )
    return PlacementSettler(world, rest)


@with_single_blas_thread
def plan_in_scene(
    graph: StrategyGraph,
    scene: Scene,
    robot: Robot,
    *,
    seed: int = 0,
    time_limit: float = 30.0,
    goal_time: float = 2.0,
    segment_time: float = 5.0,
    max_segment_attempts: int = 1,
    max_goals: int = 10,
    backend: str = "cbirrt",
    joint_speed: float = 0.5,
    goal_rounds: int = 3,
    tol: float = PLAN_TOL,
    min_goals: int | None = 4,
    held_gap: float | None = None,
    min_goals_after: float = 0.5,
    steer: bool = True,
    grasp_invariants: bool = True,
    branch_radius: float = 0.5,
    branch_lookahead: int = 4,
    quick_goals: int = 0,
    detour: bool = True,
    carry_clearance: float = 0.001,
) -> ScenePlan:
    """Plan ``graph`` for ``robot`` in ``scene`` (module docstring); failures are results.

    Parameters
    ----------
    graph : StrategyGraph
    scene : Scene
        Already sampled (the poses to plan in).
    robot : Robot
    seed : int
    time_limit : float
        Overall planning limit, s (thesis: 30 s).
    goal_time, segment_time, max_segment_attempts, max_goals
        Goal-sampling and segment budgets (:class:`GraphPlanner`). One 5 s attempt per
        segment, then backtracking: a repeated attempt at the same goals never succeeded
        (0 of 32 on learned pour-in and bottle-in-crate), and successful random searches took
        at most 4.9 s (49 of them). Ten goals per round (the thesis: up to 100 in 2 s): on
        learned pour-in the segment planner nearly always connects to one of the first goals,
        and with twenty the goal rounds took 13-19 s of a run; seeds 25-49 of its
        demonstrated scenes planned 25 of 25 with ten against 21 of 25 with twenty.
    backend : {"cbirrt", "ompl"}
    joint_speed : float
        Largest joint speed of the timed plan, rad/s.
    goal_rounds : int
        Goal-sampling rounds at a node with an empty goal set before backtracking.
    tol : float
        Constraint tolerance of the planner (m, rad; :data:`PLAN_TOL`).
    min_goals : int, optional
        Goal sampling at a node stops after half of ``goal_time`` once this many goals were
        found (None: at ``max_goals`` or ``goal_time`` only). On learned pour-in the pour nodes
        (about 240 constraints) found 2-8 goals in their full 2 s while the segment planner
        connected to the first goal it tried.
    min_goals_after : float
        The fraction of ``goal_time`` after which ``min_goals`` goals suffice.
    steer : bool
        Straight tries along straight tip lines first (:class:`GraphPlanner` ``steer``).
    grasp_invariants : bool
        Later constraints on a grasp required at its pick goal (:class:`GraphPlanner`
        ``grasp_invariants``): learned pour-in in ``make demo``'s fresh scene (seed 0) planned
        all 11 subgoals in 21.5 s with them and found no goal at n10 without; in its
        demonstrated scenes (seeds 0-39) 37 of 40 either way.
    branch_radius, branch_lookahead, quick_goals
        Arm-branch handling and quick goal rounds (:class:`GraphPlanner`): on learned
        bottle-in-crate (12 demonstrated-scene runs) the radius and the lookahead at the
        pre-grasp took success from 7 to 9; quick rounds of 4 goals cut pour-in's median
        from 21.7 s to 13.6 s but succeeded in 17 of 20 runs against 19, so they are off.
    detour : bool
        A second straight try per goal, level first and vertically last going down (and the
        reverse going up) (:class:`GraphPlanner` ``detour``): on learned bottle-in-crate the
        steps above a crate pocket were up to 22 mm off its axis (the learned region there
        also holds the end of the carry) and the straight line into the pocket clipped its
        rim; with it, 39 of 48 demonstrated-scene runs succeeded against 25 of 48.
    carry_clearance : float
        How close a carried object may come to an instance beside it, m
        (:class:`SceneCollision`).
    held_gap : float, optional
        Keep carried objects this far (m) off what they stood on at the start
        (:class:`HeldClearance`); None (default) lets them touch it, as
        :class:`SceneCollision` does. Put-down objects settle onto their support
        (:class:`~pbd.planning.PlacementSettler`) in the planner's context and in the plan.
    """
    mapping = map_to_robot(graph, robot)
    kin = robot.kinematics()
    resolver = FrameResolver(kin, scene.frame_tree(), T_w_root=scene.robot.T_world_base)
    sides = mapping.sides or tuple(robot.arms)[:1]
    coll = SceneCollision(robot, scene, resolver, mapping.grasps, carry_clearance=carry_clearance)
    settler = placement_settler(scene)
    held = (
        HeldClearance(
            settler.world,
            settler.rest_poses,
            start_supports(settler.world, mapping.grasps),
            gap=held_gap,
        )
        if held_gap is not None
        else None
    )

    def collision_factory(ctx: PlanContext):  # noqa: ANN202 - q -> bool
        free = coll.checker(ctx)
        clear = held.checker(ctx) if held is not None else None
        if clear is None:
            return free
        return lambda q: free(q) and clear(q)

    q_start = robot.home.copy()
    jidx = {j: i for i, j in enumerate(robot.joint_names)}
    for j, v in scene.robot.configuration.items():
        if j in jidx:
            q_start[jidx[j]] = v
    q_start = free_start(robot, q_start, coll.checker(PlanContext(resolver, {}, {})), seed)
    planner = GraphPlanner(
        resolver,
        robot.joint_names,
        list(sides),
        [robot.arm_tips[s] for s in sides],
        robot.lower,
        robot.upper,
        backend=backend,
        max_goals=max_goals,
        goal_time=goal_time,
        segment_time=segment_time,
        max_segment_attempts=max_segment_attempts,
        time_limit=time_limit,
        grasps=mapping.grasps,
        start_frames=mapping.start_frames,
        collision_factory=collision_factory,
        goal_rounds=goal_rounds,
        min_goals_after=min_goals_after,
        tol=tol,
        min_goals=min_goals,
        settle=settler,
        steer=steer,
        grasp_invariants=grasp_invariants,
        branch_radius=branch_radius,
        branch_lookahead=branch_lookahead,
        quick_goals=quick_goals,
        detour=detour,
    )
    res = planner.plan(mapping.graph, q_start, rng=seed)
    paths = [sg.path for sg in res.segments] or [q_start[None]]
    times, Q, ends = timed_path(paths, joint_speed)
    node_times = {sg.to_node: float(times[e]) for sg, e in zip(res.segments, ends, strict=False)}
    windows = tuple(
        (f"{s.from_node}->{s.to_node}", (node_times[s.from_node], node_times[s.to_node]))
        for s in res.segments
        if s.from_node is not None
    )
    # Object poses: at rest, following their hand frame while attached, and where they settle
    # once put down (as the planner assumed). Earlier placements first: a later one may rest
    # on them.
    rest = scene.object_poses()
    attachments = []
    obj_poses = {o: np.repeat(T[None], times.size, axis=0) for o, T in rest.items()}
    spans = {
        g.object: (
            node_times[g.pick],
            node_times.get(g.place, float(times[-1])) if g.place else float(times[-1]),
        )
        for g in mapping.grasps
        if g.pick in node_times and g.object in rest
    }
    for g in sorted(mapping.grasps, key=lambda g: spans.get(g.object, (0.0, np.inf))[1]):
        if g.object not in spans:
            continue
        t0, t1 = spans[g.object]
        i0 = int(np.searchsorted(times, t0))
        i1 = int(np.searchsorted(times, t1))
        F = resolver.poses([g.frame], Q)[:, 0]
        T_f_o = invert_transform(F[i0]) @ obj_poses[g.object][i0]
        obj_poses[g.object][i0 : i1 + 1] = F[i0 : i1 + 1] @ T_f_o
        T_put = obj_poses[g.object][i1]
        if g.place in node_times:
            held = {o for o, (a, b) in spans.items() if o != g.object and a <= t1 < b}
            moved = {o: T[i1] for o, T in obj_poses.items() if o != g.object and o not in held}
            T_put = settler(g.object, T_put, moved, held)
        obj_poses[g.object][i1 + 1 :] = T_put
        attachments.append(Attachment(g.object, g.frame, t0, t1))
    # Regions of the planned position constraints with fixed reference frames.
    regions = []
    windows_of = {nid: (t, t) for nid, t in node_times.items()} | dict(windows)
    for owner, cs in [(n.id, n.constraints) for n in mapping.graph.nodes] + [
        (a.id, a.constraints) for a in mapping.graph.arcs
    ]:
        if owner not in windows_of:
            continue
        for c in cs:
            if not (isinstance(c, PositionConstraint) and c.active):
                continue
            e2, e3 = c.frames[1], c.frames[2]
            if any(f.startswith("start@") or resolver.depends_on_q(f) for f in (e2, e3)):
                continue
            if any(f.split("/", 1)[0] in {a.object for a in attachments} for f in (e2, e3)):
                continue
            P = resolver.poses([e2, e3], Q[:1])[0]
            regions.append(PlanRegion.for_constraint(c, P[0], P[1], windows_of[owner]))
    plan = Plan(
        times=times,
        joint_names=robot.joint_names,
        positions=Q,
        object_poses=obj_poses,
        attachments=tuple(attachments),
        regions=tuple(regions),
        metadata={},
        T_world_base=scene.robot.T_world_base,
    )
    plan = densify(plan, kin)
    node_times_d = dict(node_times)
    starts = {}
    for sid, (nid, of) in mapping.start_frames.items():
        if nid in node_times_d:
            i = int(np.argmin(np.abs(plan.times - node_times_d[nid])))
            starts[sid] = _frame_pose(resolver, scene, plan, of, i)
    qualities = {}
    for g in mapping.grasps:
        if g.pick not in node_times_d or g.object not in coll.world:
            continue
        i = int(np.argmin(np.abs(plan.times - node_times_d[g.pick])))
        com_f = f"{g.object}/com"
        T_obj = plan.object_poses[g.object][i]
        # The centre of mass frame if the object model has one, else the instance origin.
        has_com = com_f in scene.frame_tree().frame_ids
        com = _frame_pose(resolver, scene, plan, com_f, i)[:3, 3] if has_com else T_obj[:3, 3]
        eps, _ = robot_grasp_quality(robot, coll, plan.positions[i], g, T_obj, com)
        qualities[g.quality.id] = eps
    prev = {b: a for a, b in zip(res.order, res.order[1:], strict=False)}
    touch = {
        g.object: node_times_d.get(prev.get(g.pick, g.pick), 0.0)
        for g in mapping.grasps
        if g.pick in node_times_d
    }
    return ScenePlan(
        res, mapping, plan, node_times_d, windows, starts, qualities, resolver, coll, touch
    )


def _frame_pose(
    resolver: FrameResolver, scene: Scene, plan: Plan, frame: str, i: int
) -> NDArray[np.float64]:
    """World pose of a robot or scene frame at plan sample ``i`` (objects where the plan has
    them)."""
    if resolver.depends_on_q(frame) and frame in resolver.kin.frame_names:
        return resolver.poses([frame], plan.positions[i : i + 1])[0, 0]
    if frame == "world":
        return np.eye(4)
    objects = {o: T[i] for o, T in plan.object_poses.items()}
    return scene.frame_tree().world_poses(frame, objects)[0]
