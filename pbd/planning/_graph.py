"""Sequential planning of a linear strategy graph with backtracking (thesis §3.2.3, §3.4).

A linear graph ``x_1 -> x_2 -> ... -> x_n`` (non-linear graphs are linearized first,
:func:`pbd.graph.linearize`, App. B.3) is planned subgoal by subgoal: for node ``i`` goal
configurations are sampled (§3.4.2) that obey the node's constraints and those of its incoming
and outgoing arcs; then a path from the configuration reached at node ``i - 1`` to one of them is
planned on the manifold of the incoming arc's constraints (CBiRRT, Algorithm 9, or the OMPL
backend). The robot starts at ``q_start``, which precedes the first node (the first segment has
no arc constraints).

Backtracking (§3.2.3: "replan a previous segment recursively"): when node ``i + 1`` cannot be
reached from the goal chosen at node ``i``, that goal is discarded and segment ``i`` is planned
again to the remaining goals of node ``i``; when they run out, the search returns to node
``i - 1``. ``progress`` is the index of the last node reached (``-1``: none).

Arm branches (additions to §3.2.3 for redundant arms): most segments after the first
constrained node are straight moves that keep the arm branch (elbow side, wrist turn) of the
goal before them, so a goal that led nowhere has neighbours in joint space that lead nowhere
for the same reason; with ``branch_radius`` they are not tried again. A branch that reaches a
joint limit three nodes later is chosen at the first constrained node (learned
bottle-in-crate: the last wrist joint at its limit at the grasp, the carry turns it further);
with ``branch_lookahead`` its goals are handed best first by how far their branch tracks the
later nodes' poses (:meth:`GraphPlanner._branch_scores`).

Failures are results, never exceptions: ``reason`` is ``"solved"``, ``"timeout"``,
``"empty_goal_set"`` (no goal found for a node: some node or arc constraint was never reached
in any goal-sampling attempt, neither at the sampled configuration nor after projection — a
region out of reach — or every goal collided), ``"inconsistent_constraints"`` (every
constraint was reached in some attempt, never all together),
``"segment_failed"`` (goals exist but no
path reached them), ``"invalid_start"``, ``"non_linear_graph"`` (linearization failed) or
``"unsupported_constraints"`` (active constraints that need a simulator state and no
``state_factory``). The reason is that of the deepest node tried.

Several arms (``chain``/``tip`` sequences) are planned together: goal sampling places each body
with the chain that moves it and segments are planned in the union of the joints of the chains
that move a frame of the level's constraints (node, incoming and outgoing arc); the other arms
hold their configuration through the level (a model that does not constrain a hand there does
not ask it to move). A level whose constraints involve no arm plans with all of them.

The first constrained node has no earlier goal to backtrack to: its goals are sampled again
until the time limit. A goal-sampling round cut short by the overall time limit that found
nothing reports ``"timeout"`` (not ``"empty_goal_set"``: it is no evidence about the node).

Each node's goals go to the segment planner nearest first (joint distance from the segment's
start), with goals re-solved on the start's arm branch in front (``align_goals``,
:meth:`~pbd.planning.GoalSampler.aligned`).

Grasps (§5.2.1): ``grasps`` lists objects picked at a node (attached, from the configuration
reached there, rigidly to a robot frame for the following segments) and placed at a later node
(detached there; the object then rests where it was put). Start frames ``start@<node>/<frame>``
(§4.2.3) are frozen to the frame's pose when ``<node>`` is reached. Both make the frame
resolution depend on the goals chosen earlier, so each level gets its own resolver (a
:class:`PlanContext`) built from the configurations reached before it; constraints on start
frames of nodes not reached yet are left out at that level.

Grasp invariants (an addition to §3.4.2): while an object is attached, the hand's pose relative
to it is the one the pick goal gave it, so every later constraint (nodes and arcs up to the
place node) relating only the object's frames and frames rigid with the grasping hand frame
holds at the pick's goal or never; with ``grasp_invariants`` those constraints are required at
the pick's goal (:meth:`GraphPlanner._grasp_invariants`). A preliminary model has many (the
wrist relative to the cup at every node of pour-in's pour), learned from the same grasps with
vision noise.

Lookahead at placements (an addition to §3.2.3 for preliminary models): where an object is put
down fixes the references of the next node's hand constraints relative to it. A preliminary
model constrains the next hand pose relative to that object *and* to the world and the other
objects (irrelevant constraints, §4.4), so most placements inside the placing node's regions
leave the next node without a goal, and backtracking to find a placement that does costs a
goal-sampling round per try. The goals of a placing node are therefore scored first by whether
the next node's hand regions with fixed references intersect after them
(:meth:`~pbd.planning.GoalSampler.pose_feasibility`, value checks only, no IK).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd._threads import with_single_blas_thread
from pbd.constraints import (
    ConstraintSet,
    DirectionConstraint,
    OrientationConstraint,
    PositionConstraint,
)
from pbd.graph import StrategyGraph, linearize
from pbd.planning._cbirrt import CBiRRT, PlannerResult
from pbd.planning._compiled import CompiledConstraints, StateFactory
from pbd.planning._goals import ConstraintStats, GoalSampler, GoalSet
from pbd.planning._ompl import solve_ompl
from pbd.planning._problem import ConstrainedProblem, task_space_resolution
from pbd.planning._state import FrameResolver
from pbd.planning._steer import task_space_steer, task_space_track
from pbd.spatial import invert_transform


@dataclass(frozen=True, eq=False)
class Segment:
    """The planned path into one node."""

    from_node: str | None
    to_node: str
    path: NDArray[np.float64]
    planning_time: float


@dataclass(frozen=True)
class PlanEvent:
    """One step of the graph search, for the planning trace (:attr:`PlanResult.events`).

    Attributes
    ----------
    time : float
        When it ended, s since planning started.
    node : str
        The node (level) it concerns.
    kind : str
        ``goals`` (a goal sampling round: ``sampled`` goals, ``count`` handed to the segment
        planner after filtering and re-solving on the start's arm branch), ``segment``
        (a segment attempt into ``node``: ``detail`` is ``solved`` or the planner's reason) or
        ``backtrack`` (from ``node`` to the node before it).
    duration : float
        Seconds the step took.
    count : int
        Goals handed on after a sampling round (-1 for other kinds).
    sampled : int
        Goals sampled in the round (-1 for other kinds).
    detail : str
    """

    time: float
    node: str
    kind: str
    duration: float = 0.0
    count: int = -1
    sampled: int = -1
    detail: str = ""

    def as_dict(self) -> dict[str, object]:
        """Plain values for a YAML summary."""
        return {
            "time": round(self.time, 3),
            "node": self.node,
            "kind": self.kind,
            "duration": round(self.duration, 3),
            "count": self.count,
            "sampled": self.sampled,
            "detail": self.detail,
        }


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Outcome of planning a strategy graph.

    Attributes
    ----------
    success : bool
    progress : int
        Index (in planning order) of the last node reached; -1 if none.
    reason : str
        See the module docstring.
    path : ndarray, shape (k, dof)
        The concatenated path up to the last reached node.
    segments : tuple of Segment
        One per reached node.
    statistics : mapping str -> ConstraintStats
        Per-constraint counts over all goal sampling (the inconsistency statistics, §4.5.2).
    planning_time : float
        Seconds.
    order : tuple of str
        The node order planned.
    relaxed : tuple of str
        Constraints of the first arc left out of the first segment because the start violates
        them (a robot start outside the demonstrated start region).
    events : tuple of PlanEvent
        The search's trace: goal rounds, segment attempts and backtracks, in order.
    """

    success: bool
    progress: int
    reason: str
    path: NDArray[np.float64]
    segments: tuple[Segment, ...]
    statistics: Mapping[str, ConstraintStats] = field(default_factory=dict)
    planning_time: float = 0.0
    order: tuple[str, ...] = ()
    relaxed: tuple[str, ...] = ()
    events: tuple[PlanEvent, ...] = ()


@dataclass(frozen=True, eq=False)
class PlanContext:
    """Frame resolution at one level of the search.

    Attributes
    ----------
    resolver : FrameResolver
        With the attachments holding during the segment into the level's node and the start
        frames of the nodes reached before it.
    attachments : mapping str -> (str, ndarray (4, 4))
        Instance -> (robot frame, ``T_frame_instance``).
    object_poses : mapping str -> ndarray (4, 4)
        World poses of instances that are not attached (moved ones where they were put).
    touching : frozenset of str
        Instances the hands may touch in this level's segment: the attached ones and the one
        picked at the level's node (the approach ends in contact).
    """

    resolver: FrameResolver
    attachments: Mapping[str, tuple[str, NDArray[np.float64]]]
    object_poses: Mapping[str, NDArray[np.float64]]
    touching: frozenset[str] = frozenset()


CollisionFactory = Callable[[PlanContext], Callable[[NDArray[np.float64]], bool]]
Settle = Callable[
    [str, NDArray[np.float64], Mapping[str, NDArray[np.float64]], set[str]], NDArray[np.float64]
]


class GraphPlanner:
    """Plan a linear strategy graph node by node with backtracking.

    Parameters
    ----------
    resolver : FrameResolver
    joint_names : sequence of str
        Robot joints in configuration order.
    chain, tip : str or sequence of str
        IK chain(s) and tip frame(s) for goal sampling (e.g. ``"right"``, ``"right/tcp"``).
    lower, upper : array_like, shape (dof,)
        Joint limits.
    collision_free : callable ``q -> bool``, optional
    backend : {"cbirrt", "ompl"}
    tol : float
        Constraint tolerance.
    max_goals, goal_time : int, float
        Goal sampling budget per node (thesis: 100 goals, 2 s).
    min_goals : int, optional
        Stop goal sampling at a node once the fraction ``min_goals_after`` (in [0, 1]) of
        ``goal_time`` is spent and this many goals were found (:meth:`GoalSampler.sample`).
    segment_time : float
        Planning time per segment attempt, s.
    nearest_goals_first : bool
        Hand a node's goals to the segment planner nearest first (joint-space distance from
        the segment's start) instead of in the order they were sampled.
    hold_still : bool
        Plan a segment over the arms that move only: an arm at the same joints in the
        segment's start and in all of its goals (goal sampling holds an arm whose
        constraints hold at the start, :meth:`GoalSampler.sample`) keeps them along the
        path. Bimanual pour-in: the hand holding the cup on the table stays still while the
        other pours, and the pour's segments search 7 instead of 14 joints.
    steer : bool
        CBiRRT's straight tries first follow the moving arms' tips along straight lines in
        task space (:func:`~pbd.planning.task_space_steer`), then the joint-space line.
    detour : bool
        With ``steer``, a second straight try per goal: level first and vertically last
        when the goal is lower, vertically first when it is higher
        (:func:`~pbd.planning.task_space_steer` ``detour``).
    align_goals : int
        With ``steer``: the nearest this many goals of a node are also re-solved on the
        start's arm branch (their tip poses tracked straight from the start,
        :meth:`GoalSampler.aligned`) and those re-solved goals are tried first.
    grasp_invariants : bool
        Require at a pick node's goals the later constraints on the grasp itself
        (:meth:`_grasp_invariants`). Off by default: on learned pour-in (seeds 0-39) it
        turned the empty goal sets at the cup's release n10 into time-outs (37 of 40 either
        way, median 22.2 s against 21.2 s: the bottle's pick n4 gets 70 more constraints) and
        bottle-in-crate succeeded in 5 of 12 runs (7 of 12 without).
    branch_radius : float
        When the search backtracks from a node, the goals of the node before it within this
        joint distance (rad, largest joint difference) of the goal it abandons there are
        dropped, and so are such goals sampled there later while its start stays the same:
        neighbours on the same arm branch fail the same way (0: off).
    branch_lookahead : int
        At the first constrained node, goals are handed best first by how many of the next
        this many nodes their arm branch reaches straight (:meth:`_branch_scores`), then by
        joint-limit margin (0: off).
    quick_goals, quick_time : int, float
        With ``quick_goals`` > 0, a node's goal sampling first stops at that many goals and
        its segment gets ``quick_time`` s; only when that fails are the full ``max_goals`` /
        ``goal_time`` sampled and ``segment_time`` spent (most segments of a learned model
        end at the first goal they try: 132 of 144 on pour-in).
    time_limit : float
        Overall limit, s (thesis: 30 s).
    max_segment_attempts : int
        Attempts per node before backtracking further.
    epsilon : float
        CBiRRT step.
    too_far : callable ``(qa, qb) -> bool``, optional
        Path resolution on full configurations (default: the tip frame moves at most 1 cm /
        1°, :func:`~pbd.planning.task_space_resolution`).
    state_factory : callable, optional
        World states for constraint types beyond frames and joints (force, contact, ...);
        without it a graph holding such active constraints gives ``"unsupported_constraints"``.
    grasps : sequence, optional
        Items with ``object``, ``frame`` (robot frame), ``pick`` (node id) and ``place`` (node
        id or None), e.g. :class:`~pbd.planning.GraspEvent`.
    start_frames : mapping str -> (node, frame), optional
        Start frame id -> the node at which it is frozen and the frame it copies.
    collision_factory : callable ``PlanContext -> (q -> bool)``, optional
        Collision checks that follow the attachments of a level; replaces ``collision_free``.
    goal_rounds : int
        Goal-sampling rounds (``goal_time`` each) at a node whose goal set came out empty
        before backtracking (1: backtrack at once; the thesis samples once).
    lookahead_keep : int
        At a node where an object is placed, goals are scored by whether the next node's
        hand regions relative to the placed object and to the rest of the scene intersect
        (:meth:`GoalSampler.pose_feasibility`); the first ``lookahead_keep`` goals that pass
        are kept (else those with the lowest score). 0 disables the lookahead.
    settle : callable ``(object, T_w_o, moved, held) -> T_w_o``, optional
        Where an object released at ``T_w_o`` ``(4, 4)`` comes to rest, given the poses of
        the objects put down earlier (``moved``, a mapping) and the objects still carried
        (``held``, a set); e.g. :class:`~pbd.planning.PlacementSettler`. Default: where the
        hand lets go.
    """

    def __init__(
        self,
        resolver: FrameResolver,
        joint_names: Sequence[str],
        chain: str | Sequence[str],
        tip: str | Sequence[str],
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        collision_free: Callable[[NDArray[np.float64]], bool] | None = None,
        backend: str = "cbirrt",
        tol: float = 1e-4,
        max_goals: int = 100,
        goal_time: float = 2.0,
        segment_time: float = 10.0,
        time_limit: float = 30.0,
        max_segment_attempts: int = 3,
        epsilon: float = 0.1,
        too_far: Callable[[NDArray[np.float64], NDArray[np.float64]], bool] | None = None,
        state_factory: StateFactory | None = None,
        grasps: Sequence = (),
        start_frames: Mapping[str, tuple[str, str]] | None = None,
        collision_factory: CollisionFactory | None = None,
        goal_rounds: int = 1,
        lookahead_keep: int = 3,
        min_goals: int | None = None,
        settle: Settle | None = None,
        min_goals_after: float = 0.5,
        nearest_goals_first: bool = True,
        hold_still: bool = True,
        steer: bool = True,
        align_goals: int = 4,
        grasp_invariants: bool = False,
        branch_radius: float = 0.0,
        branch_lookahead: int = 0,
        quick_goals: int = 0,
        quick_time: float = 1.0,
        detour: bool = False,
    ):
        if backend not in ("cbirrt", "ompl"):
            raise ValueError(f"backend must be 'cbirrt' or 'ompl', got {backend!r}")
        if not 0.0 <= min_goals_after <= 1.0:
            raise ValueError(f"min_goals_after must be in [0, 1], got {min_goals_after!r}")
        self.resolver = resolver
        self.joint_names = tuple(joint_names)
        self.chain = chain
        self.tip = tip
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.collision_free = collision_free
        self.backend = backend
        self.tol = float(tol)
        self.max_goals = int(max_goals)
        self.goal_time = float(goal_time)
        self.segment_time = float(segment_time)
        self.time_limit = float(time_limit)
        self.max_segment_attempts = int(max_segment_attempts)
        self.epsilon = float(epsilon)
        self.chains = (chain,) if isinstance(chain, str) else tuple(chain)
        self.tips = (tip,) if isinstance(tip, str) else tuple(tip)
        self.chain_idx = np.unique(
            np.concatenate([np.array(resolver.kin.chains[c], dtype=np.intp) for c in self.chains])
        )
        self._too_far = too_far
        self.too_far = too_far or task_space_resolution(resolver, list(self.tips))
        self.state_factory = state_factory
        self.grasps = tuple(grasps)
        self.start_frames = dict(start_frames or {})
        self.collision_factory = collision_factory
        self.goal_rounds = int(goal_rounds)
        self.lookahead_keep = int(lookahead_keep)
        self.min_goals = min_goals
        self.settle = settle
        self.min_goals_after = float(min_goals_after)
        self.nearest_goals_first = bool(nearest_goals_first)
        self.hold_still = bool(hold_still)
        self.steer = bool(steer)
        self.align_goals = int(align_goals)
        self.grasp_invariants = bool(grasp_invariants)
        self.branch_radius = float(branch_radius)
        self.branch_lookahead = int(branch_lookahead)
        self.quick_goals = int(quick_goals)
        self.quick_time = float(quick_time)
        self.detour = bool(detour)

    def _compile(
        self, constraints: Sequence, resolver: FrameResolver | None = None, skip=frozenset()
    ) -> CompiledConstraints:
        active = ConstraintSet(
            tuple(c for c in constraints if c.active and not (set(c.frames) & skip))
        )
        return CompiledConstraints(
            active, resolver or self.resolver, self.joint_names, self.state_factory
        )

    def _context(
        self, order: Sequence[str], level: int, reached: Sequence, base: PlanContext
    ) -> PlanContext:
        """The frame resolution for ``level`` given the configurations reached before it."""
        if not self.grasps and not self.start_frames:
            return base
        picked_here = frozenset(g.object for g in self.grasps if g.pick == order[level])
        kin, T_root = self.resolver.kin, self.resolver.T_w_root
        poses = dict(base.object_poses)
        att: dict[str, tuple[str, NDArray[np.float64]]] = {}
        starts: dict[str, NDArray[np.float64]] = {}
        ctx = base
        for j in range(level):
            q = reached[j][0]
            nid = order[j]
            for sid, (node, of) in self.start_frames.items():
                if node == nid:
                    try:
                        starts[sid] = ctx.resolver.poses([of], q[None])[0, 0]
                    except PbdError:
                        continue
            changed = False
            for g in self.grasps:
                if g.pick == nid and g.object not in att and g.object in poses:
                    T_w_f = ctx.resolver.poses([g.frame], q[None])[0, 0]
                    att[g.object] = (g.frame, invert_transform(T_w_f) @ poses.pop(g.object))
                    changed = True
                elif g.place == nid and g.object in att:
                    frame, T_f_o = att.pop(g.object)
                    T_w_o = ctx.resolver.poses([frame], q[None])[0, 0] @ T_f_o
                    if self.settle is not None:
                        T_w_o = self.settle(g.object, T_w_o, poses, set(att))
                    poses[g.object] = T_w_o
                    changed = True
            if changed or j == level - 1:
                ctx = PlanContext(
                    FrameResolver(
                        kin,
                        _MovedStatic(self.resolver, base.object_poses, poses, dict(starts)),
                        att,
                        T_root,
                    ),
                    dict(att),
                    dict(poses),
                )
        return replace(ctx, touching=frozenset(att) | picked_here)

    def _segment(
        self,
        arc: CompiledConstraints,
        q0: NDArray[np.float64],
        goals: NDArray[np.float64],
        time_limit: float,
        rng: np.random.Generator,
        collision_free: Callable[[NDArray[np.float64]], bool] | None = None,
        too_far: Callable | None = None,
        joints: NDArray[np.intp] | None = None,
    ) -> PlannerResult:
        idx = self.chain_idx if joints is None else joints
        same = np.flatnonzero(np.all(np.abs(goals - q0[None]) <= 1e-9, axis=1))
        if same.size:
            # The goal is where the robot stands (a node without constraints).
            return PlannerResult(
                True, q0[idx][None], 0.0, "solved", "none", goal_index=int(same[0])
            )
        free = collision_free or (lambda q: True)
        steer = None
        if self.steer:
            tips = self._tips_moved(idx)
            if tips:
                steer = task_space_steer(
                    arc.resolver, tips, idx, self.lower, self.upper, detour=self.detour
                )
        problem = ConstrainedProblem.from_constraints(
            arc,
            self.lower,
            self.upper,
            q0,
            goals,
            tolerance=self.tol,
            collision_free=free,
            too_far=too_far or self.too_far,
            joints=idx,
            q_fixed=q0,
            rng=rng,
            name="segment",
            steer=steer,
        )
        if self.backend == "ompl" and problem.codim > 0:
            return solve_ompl(problem, time_limit, seed=int(rng.integers(2**31)))
        return CBiRRT(problem, epsilon=self.epsilon).solve(time_limit, rng=rng)

    @with_single_blas_thread
    def plan(
        self, graph: StrategyGraph, q_start: ArrayLike, rng: np.random.Generator | int | None = 0
    ) -> PlanResult:
        """Plan ``graph`` from ``q_start`` ``(dof,)``; failures are returned, never raised."""
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        t0 = time.perf_counter()
        q_start = np.asarray(q_start, dtype=np.float64)
        try:
            g = graph if graph.is_linear() else linearize(graph)
            order = g.topological_order()
        except PbdError:
            return PlanResult(False, -1, "non_linear_graph", np.zeros((0, q_start.size)), ())
        nodes = [g.node(n) for n in order]
        arcs_in = [None] + [
            next(a for a in g.arcs if a.from_node == order[i - 1] and a.to_node == order[i])
            for i in range(1, len(order))
        ]
        level_of = {nid: i for i, nid in enumerate(order)}
        # Nodes before the first constrained one offer no other goal to backtrack to.
        lead = next((i for i, nd in enumerate(nodes) if any(c.active for c in nd.constraints)), 0)
        base = PlanContext(self.resolver, {}, self._instance_poses(g))
        first = frozenset(gr.object for gr in self.grasps if gr.pick == order[0])
        n = len(nodes)

        held_cs = self._grasp_invariants(order, nodes, arcs_in) if self.grasp_invariants else {}

        def compile_level(level: int, ctx: PlanContext) -> tuple:
            # Start frames of nodes not reached yet cannot be resolved at this level.
            skip = frozenset(
                sid for sid, (nd, _) in self.start_frames.items() if level_of.get(nd, n) >= level
            )
            r = ctx.resolver
            node = self._compile(nodes[level].constraints, r, skip)
            arc = self._compile(arcs_in[level].constraints if arcs_in[level] else (), r, skip)
            # The outgoing arc's start frames of this node are frozen at the goal chosen here:
            # at the goal they are the live frames. Leaving their constraints out would accept
            # goals that the next level's segment rejects as its start (seen on pour-in
            # n5 -> n6: "invalid_start" three times in a row).
            here = {sid: f for sid, (nd, f) in self.start_frames.items() if nd == order[level]}
            out_cs = arcs_in[level + 1].constraints if level + 1 < n else ()
            if here:
                out_cs = [
                    replace(c, frames=tuple(here.get(f, f) for f in c.frames))
                    if set(c.frames) & here.keys()
                    else c
                    for c in out_cs
                ]
            # The hand's pose relative to an object picked here stays as it is at the goal until
            # the object is put down: the later constraints on that relative pose hold at the
            # goal or nowhere.
            out = self._compile([*out_cs, *held_cs.get(level, ())], r, skip)
            if self.collision_factory is not None:
                free = self.collision_factory(ctx)
            else:
                free = self.collision_free
            far = self._too_far or task_space_resolution(r, list(self.tips))
            return node, arc, out, free, far, self._level_chains(r, (node, arc, out), q_start)

        try:
            compiled: list[tuple | None] = [None] * n
            compiled[0] = compile_level(0, replace(base, touching=first))
            # Unsupported types and unknown frames fail here, before any planning.
            every_start = frozenset(self.start_frames)
            for nd, a in zip(nodes, arcs_in, strict=True):
                self._compile(nd.constraints, self.resolver, every_start)
                self._compile(a.constraints if a else (), self.resolver, every_start)
        except PbdError:
            return PlanResult(
                False, -1, "unsupported_constraints", q_start[None], (), order=tuple(order)
            )
        free0 = compiled[0][3]
        if free0 is not None and not free0(q_start):
            return PlanResult(False, -1, "invalid_start", q_start[None], (), order=tuple(order))
        stats: dict[str, list[int]] = {}

        def lookahead(level: int, goals: NDArray[np.float64]) -> NDArray[np.float64]:
            # Where node ``level`` puts an object down decides whether the next node's hand
            # regions relative to it and to the rest of the scene intersect at all (learned
            # pour-in: the left hand's retreat after putting the cup down, relative to the cup
            # and to the world). Keep the goals after which they do
            # (GoalSampler.pose_feasibility): the first ``lookahead_keep`` that score 0, else
            # all with the lowest score. Scoring a goal compiles the next level for it.
            nid = order[level]
            placed = {gr.object for gr in self.grasps if gr.place == nid}
            if not placed or level + 1 >= n or goals.shape[0] < 2 or self.lookahead_keep < 1:
                return goals

            def refs(f: str) -> bool:
                return f.split("/", 1)[0] in placed

            skip = frozenset(
                sid
                for sid, (nd, _) in self.start_frames.items()
                if level_of.get(nd, n) >= level + 1
            )
            arc_next = arcs_in[level + 1].constraints if arcs_in[level + 1] else ()
            scores = np.full(goals.shape[0], np.inf)
            for k, q in enumerate(goals):
                if time.perf_counter() - t0 > self.time_limit:
                    break
                after = list(reached)
                after[level] = (q, None)
                r = self._context(order, level + 1, after, base).resolver
                node_cc = self._compile(nodes[level + 1].constraints, r, skip)
                if node_cc.m == 0:
                    return goals
                sampler = GoalSampler(
                    node_cc,
                    [self._compile(arc_next, r, skip)],
                    r.kin,
                    self.chains,
                    self.tips,
                    self.lower,
                    self.upper,
                    tol=self.tol,
                )
                scores[k] = sampler.pose_feasibility(q, rng, refs)
                if np.count_nonzero(scores == 0) >= self.lookahead_keep:
                    break
            if not np.isfinite(scores.min()):
                return goals
            return goals[scores == scores.min()]

        def add_stats(gs: GoalSet) -> None:
            for cid, st in gs.statistics.items():
                s = stats.setdefault(cid, [0, 0])
                s[0] += st.success
                s[1] += st.failure

        # Depth-first search over goal choices: per level the goals not tried yet, and the
        # (configuration, segment) reached there on the current chain.
        remaining: list[NDArray[np.float64] | None] = [None] * n
        reached: list[tuple[NDArray[np.float64], Segment] | None] = [None] * n
        attempts = [0] * n
        rounds = [0] * n
        relaxed: set[str] = set()
        best: tuple[Segment, ...] = ()
        level = 0
        progress = -1
        # The failure at the deepest node tried explains the result (backtracking may fail
        # shallower nodes afterwards only because of it).
        deep = (-1, "timeout")

        def fail(at: int, why: str) -> None:
            nonlocal deep
            if at >= deep[0]:
                deep = (at, why)

        # Per level, the goals reached there that led nowhere (since its start last changed).
        abandoned: list[list[NDArray[np.float64]]] = [[] for _ in range(n)]
        # Per level: a quick round was sampled from its current start; its goals are those.
        quick_spent = [False] * n
        quick = [False] * n

        def unlike(level: int, goals: NDArray[np.float64]) -> NDArray[np.float64]:
            # Neighbours in joint space of a goal that led nowhere (the same arm branch, the
            # same tip poses within the regions) fail the same way: on learned
            # bottle-in-crate, retried, they did every time.
            if self.branch_radius <= 0 or not abandoned[level] or goals.shape[0] == 0:
                return goals
            A = np.stack(abandoned[level])
            d = np.abs(goals[:, None, :] - A[None]).max(axis=2).min(axis=1)
            return goals[d > self.branch_radius]

        events: list[PlanEvent] = []

        def event(level: int, kind: str, since: float, **kw: Any) -> None:
            now = time.perf_counter()
            events.append(PlanEvent(now - t0, nodes[level].id, kind, now - since, **kw))

        def back(at: int) -> int:
            # Backtrack from ``at``: the goal reached at ``at - 1`` is abandoned.
            event(at, "backtrack", time.perf_counter())
            prev = at - 1
            if prev >= 0 and reached[prev] is not None:
                abandoned[prev].append(reached[prev][0])  # type: ignore[index]
                if remaining[prev] is not None:
                    remaining[prev] = unlike(prev, remaining[prev])  # type: ignore[arg-type]
            return prev

        timed_out = False
        unsupported = False
        while 0 <= level < n:
            if time.perf_counter() - t0 > self.time_limit:
                timed_out = True
                break
            q0 = q_start if level == 0 else reached[level - 1][0]  # type: ignore[index]
            if remaining[level] is None:
                if level > 0:
                    try:
                        compiled[level] = compile_level(
                            level, self._context(order, level, reached, base)
                        )
                    except PbdError:
                        unsupported = True
                        fail(level, "unsupported_constraints")
                        break
                node_cc, arc_cc, out_cc, free, _, sel = compiled[level]  # type: ignore[misc]
                if node_cc.m == 0:
                    # Nothing to reach (the source node of a learned model): stay.
                    ok = all(not c.violations(q0[None], self.tol)[0].any() for c in (arc_cc,))
                    remaining[level] = q0[None] if ok else np.zeros((0, q0.size))
                    attempts[level] = 0
                else:
                    sampler = GoalSampler(
                        node_cc,
                        [arc_cc, out_cc],
                        node_cc.resolver.kin,
                        [self.chains[k] for k in sel],
                        [self.tips[k] for k in sel],
                        self.lower,
                        self.upper,
                        collision_free=free,
                        tol=self.tol,
                    )
                    t_goals = time.perf_counter()
                    left = self.time_limit - (t_goals - t0)
                    budget = min(self.goal_time, left)
                    first_try = self.quick_goals > 0 and not quick_spent[level]
                    gs = sampler.sample(
                        q0,
                        rng,
                        max_goals=self.quick_goals if first_try else self.max_goals,
                        time_limit=budget,
                        min_goals=None if first_try else self.min_goals,
                        min_goals_after=self.min_goals_after,
                    )
                    quick_spent[level] = first_try
                    # (a quick round that ran the whole goal time was a full one)
                    quick[level] = first_try and gs.goals.shape[0] >= self.quick_goals
                    add_stats(gs)
                    if gs.empty:
                        event(level, "goals", t_goals, count=0, sampled=0, detail="empty")
                    if gs.empty and budget < self.goal_time:
                        # Cut short by the overall limit: no evidence about the node (a
                        # time-out, unless an earlier full round found the set empty).
                        timed_out = True
                        break
                    if gs.empty:
                        # A constraint never reached (not at the sampled configuration, not
                        # after projection): its region is out of reach; all reached
                        # sometimes but never together: they contradict each other.
                        never = [
                            c for c, st in gs.statistics.items() if st.success == 0 < st.failure
                        ]
                        unreached = [c for c in never if gs.reached.get(c, 0) == 0]
                        jointly = gs.satisfied == 0 and gs.attempts > 0 and not unreached
                        fail(level, "inconsistent_constraints" if jointly else "empty_goal_set")
                        rounds[level] += 1
                        again = rounds[level] < self.goal_rounds and not (
                            unreached and gs.attempts >= 20
                        )
                        if again or level <= lead:
                            # Goal sampling is random: sample again before backtracking
                            # (unless a region was never reached in a fair number of tries);
                            # the first constrained node has nothing to backtrack to, so it
                            # is sampled until the time limit.
                            continue
                        rounds[level] = 0
                        # Backtrack: another goal of the previous node may make this one
                        # feasible.
                        level = back(level)
                        continue
                    kept = lookahead(level, unlike(level, gs.goals))
                    if self.nearest_goals_first and kept.shape[0] > 1:
                        # The segment planner tries the first goals straight: the nearest
                        # are the likeliest on the start's IK branch (goal sampling seeds
                        # every fourth IK from a random configuration).
                        d = np.linalg.norm(kept - q0[None], axis=1)
                        kept = kept[np.argsort(d, kind="stable")]
                    if self.steer and self.align_goals > 0:
                        # Goals on the start's arm branch first: the same tip poses reached
                        # straight from here (GoalSampler.aligned), which the segment's
                        # straight try follows.
                        al = unlike(level, sampler.aligned(q0, kept, rng, limit=self.align_goals))
                        kept = np.concatenate([al, kept])
                    if level == lead and self.branch_lookahead > 0 and kept.shape[0] > 1:
                        # The arm branch chosen here is kept by the straight moves after it.
                        score = self._branch_scores(
                            order, nodes, level, reached, base, kept, sel, rng
                        )
                        kept = kept[np.argsort(-score, kind="stable")]
                    remaining[level] = kept
                    attempts[level] = 0
                    event(
                        level,
                        "goals",
                        t_goals,
                        count=int(kept.shape[0]),
                        sampled=int(gs.goals.shape[0]),
                        detail="quick" if quick[level] else "",
                    )
            goals = remaining[level]
            assert goals is not None
            if goals.shape[0] == 0 or attempts[level] >= self.max_segment_attempts:
                fail(level, "segment_failed")
                remaining[level] = None
                if level <= lead and nodes[level].constraints:
                    # Nothing to backtrack to: new goals for the first constrained node.
                    continue
                level = back(level)
                continue
            attempts[level] += 1
            _, arc_cc, _, free, far, sel = compiled[level]  # type: ignore[misc]
            idx = self._joints_of(self._moving(sel, q0, goals) if self.hold_still else sel)
            bad = arc_cc.violations(q0[None], self.tol)[0] if arc_cc.m else np.zeros(0, bool)
            if bad.any() and np.array_equal(q0, q_start):
                # The robot's start is not a demonstrated one: the constraints of the first
                # arc out of it (after a source node without constraints) that do not hold
                # there cannot hold along the path from it; they are left out of this segment
                # (and reported as relaxed).
                keep = [c for c, b in zip(arc_cc.constraints, bad, strict=True) if not b]
                relaxed.update(c.id for c, b in zip(arc_cc.constraints, bad, strict=True) if b)
                arc_cc = CompiledConstraints(
                    keep, arc_cc.resolver, self.joint_names, self.state_factory
                )
            budget = self.quick_time if quick[level] else self.segment_time
            budget = min(budget, self.time_limit - (time.perf_counter() - t0))
            t_seg = time.perf_counter()
            res = self._segment(arc_cc, q0, goals, max(budget, 0.0), rng, free, far, idx)
            event(level, "segment", t_seg, detail="solved" if res.success else res.reason)
            if not res.success:
                if quick[level]:
                    # The quick round's goals were not reached at once: a full round.
                    quick[level] = False
                    remaining[level] = None
                continue
            gi = res.goal_index if res.goal_index >= 0 else 0
            full = np.stack([_full(q0, idx, x) for x in res.path])
            seg = Segment(
                nodes[level - 1].id if level else None, nodes[level].id, full, res.planning_time
            )
            reached[level] = (full[-1], seg)
            remaining[level] = np.delete(goals, gi, axis=0)
            # The next node samples its goals from this new configuration.
            if level + 1 < n:
                remaining[level + 1] = None
                abandoned[level + 1] = []
                quick_spent[level + 1] = False
            if level > progress:
                progress = level
                best = tuple(r[1] for r in reached[: level + 1] if r is not None)
            level += 1
        success = level == n and not unsupported
        # A failure beyond the last reached node explains a time-out too (e.g. the time ran
        # out while goals were resampled for a node with an empty goal set).
        reason = deep[1] if (not timed_out or deep[0] > progress) else "timeout"
        segs = tuple(r[1] for r in reached if r is not None) if success else best
        path = (
            np.concatenate([sg.path if k == 0 else sg.path[1:] for k, sg in enumerate(segs)])
            if segs
            else np.zeros((0, q_start.size))
        )
        statistics = MappingProxyType({c: ConstraintStats(v[0], v[1]) for c, v in stats.items()})
        return PlanResult(
            success,
            progress,
            "solved" if success else reason,
            path,
            segs,
            statistics,
            time.perf_counter() - t0,
            tuple(order),
            tuple(sorted(relaxed)),
            tuple(events),
        )

    def _branch_scores(
        self,
        order: Sequence[str],
        nodes: Sequence,
        level: int,
        reached: Sequence,
        base: PlanContext,
        goals: NDArray[np.float64],
        sel: Sequence[int],
        rng: np.random.Generator,
    ) -> NDArray[np.float64]:
        """How many of the next ``branch_lookahead`` nodes each goal's arm branch reaches.

        The straight moves after the first constrained node keep the arm branch of its goal
        (task-space steer, goals re-solved on the start's branch), and a branch that meets a
        joint limit on the way fails every later segment there (learned bottle-in-crate:
        ``right_iiwa_joint_7`` near its limit at the grasp; the carry turns it further).
        For each later node one pose of the level's tips is sampled, from the node's
        constraints on frames no earlier goal moves except through the hand (the robot's, an
        object held then, the scene's: not a start frame, not an object put down) with the
        first goal taken as every earlier node's; for another goal, the pose of a tip whose
        arm holds an object there is corrected by the goal's different grasp (the object stays
        rigid with the tip). From each goal the tips are then tracked straight through those
        poses with the least joint motion (:func:`~pbd.planning.task_space_track`) until
        one is missed by more than 5 mm / 3 deg. Returns per goal ``(n,)`` the number reached
        plus a quarter of the smallest joint-limit margin (rad, at most 3) along the tracked
        way when it reached one: more nodes first, then the wider margin.
        """
        n = len(order)
        level_of = {nid: i for i, nid in enumerate(order)}
        grasped = {gr.object for gr in self.grasps}
        chains = [self.chains[k] for k in sel]
        tips = [self.tips[k] for k in sel]
        idx = self._joints_of(sel)
        after = list(reached)
        for k in range(level, n):
            after[k] = (goals[0], None)
        reps = []  # (level, tip poses (T, 4, 4) at the first goal's grasp)
        for k in range(level + 1, min(n, level + 1 + self.branch_lookahead)):
            try:
                r = self._context(order, k, after, base).resolver

                def fixed(f: str, r: FrameResolver = r) -> bool:
                    if f in self.start_frames:
                        return False
                    return r.depends_on_q(f) or f.split("/", 1)[0] not in grasped

                cs = [
                    c
                    for c in nodes[k].constraints
                    if c.active
                    and all(fixed(f) for f in c.frames)
                    and any(r.depends_on_q(f) for f in c.frames)
                ]
                if not cs:
                    continue
                cc = self._compile(cs, r)
            except PbdError:
                continue
            sampler = GoalSampler(cc, [], r.kin, chains, tips, self.lower, self.upper, tol=self.tol)
            gs = sampler.sample(goals[0], rng, max_goals=1, time_limit=0.3)
            if gs.goals.shape[0]:
                reps.append((k, r.poses(tips, gs.goals[:1])[0]))
        score = np.zeros(goals.shape[0], dtype=np.float64)
        if not reps:
            return score
        lo, hi = self.lower[idx], self.upper[idx]
        r0 = self.resolver
        # Per level, whether each tip's arm holds an object (rigid with the tip) there: the
        # grasp frame moves with the arm's joints.
        kin = r0.kin
        J = {
            gr.frame: np.abs(r0.jacobians([gr.frame], goals[0])[1][0])
            for gr in self.grasps
            if r0.depends_on_q(gr.frame)
        }
        holds = np.array(
            [
                [
                    any(
                        level_of.get(gr.pick, n) < k <= level_of.get(gr.place, n)
                        and gr.frame in J
                        and J[gr.frame][:, np.asarray(kin.chains[c], dtype=np.intp)].max() > 1e-12
                        for gr in self.grasps
                    )
                    for c in chains
                ]
                for k, _ in reps
            ],
            dtype=bool,
        ).reshape(len(reps), len(chains))
        P = r0.poses(tips, goals)  # (n, T, 4, 4)
        inv0 = np.stack([invert_transform(T) for T in P[0]])
        track = task_space_track(r0, tips, idx, self.lower, self.upper, null_gain=0.0)
        for i, q in enumerate(goals):
            cur = q
            margin = np.inf
            for j, (_, T_rep) in enumerate(reps):
                target = np.where(holds[j][:, None, None], T_rep @ inv0 @ P[i], T_rep)
                W = track(cur, target)
                Pc = r0.poses(tips, W[-1:])[0]
                dp = np.linalg.norm(Pc[:, :3, 3] - target[:, :3, 3], axis=1).max()
                c = (np.einsum("tij,tij->t", Pc[:, :3, :3], target[:, :3, :3]) - 1.0) / 2.0
                if dp > 5e-3 or np.arccos(np.clip(c, -1.0, 1.0)).max() > np.deg2rad(3.0):
                    break
                score[i] += 1
                cur = W[-1]
                X = np.vstack([q[idx], W[:, idx]])
                margin = min(margin, float(np.minimum(X - lo, hi - X).min()))
            if score[i] > 0:
                # Among branches that reach as far, the one furthest from its joint limits.
                score[i] += min(margin, 3.0) / 4.0
        return score

    def _grasp_invariants(
        self, order: Sequence[str], nodes: Sequence, arcs_in: Sequence
    ) -> dict[int, list]:
        """Per pick level, the later constraints (nodes and arcs up to the place node) that
        relate only the grasped object's frames and frames rigid with the grasping hand frame.

        While the object is attached their values do not change, so they hold at the pick's
        goal or never (learned pour-in: the left wrist relative to the cup at the release n10,
        a 17 x 10 x 8 mm hull in the cup's axes, was out of reach in every attempt after a
        grasp at the edge of the grasp node's hulls).
        """
        if not self.grasps:
            return {}
        level_of = {nid: i for i, nid in enumerate(order)}
        rng = np.random.default_rng(0)
        Q = rng.uniform(self.lower, self.upper, size=(2, self.lower.size))
        rigid: dict[tuple[str, str], bool] = {}

        def rigid_with(f: str, hand: str) -> bool:
            key = (f, hand)
            if key not in rigid:
                try:
                    P = self.resolver.poses([hand, f], Q)
                except (PbdError, KeyError, ValueError):
                    rigid[key] = False
                else:
                    rel = [invert_transform(P[k, 0]) @ P[k, 1] for k in range(2)]
                    rigid[key] = bool(
                        self.resolver.depends_on_q(f) and np.allclose(rel[0], rel[1], atol=1e-9)
                    )
            return rigid[key]

        out: dict[int, list] = {}
        for gr in self.grasps:
            at = level_of.get(gr.pick)
            if at is None:
                continue
            end = level_of.get(gr.place, len(order) - 1) if gr.place else len(order) - 1

            def ok(f: str, obj: str = gr.object, hand: str = gr.frame) -> bool:
                return f == obj or f.startswith(f"{obj}/") or rigid_with(f, hand)

            for j in range(at + 1, end + 1):
                # (the arc out of the pick node is the goal's outgoing arc already)
                arc = arcs_in[j].constraints if arcs_in[j] and j > at + 1 else ()
                cs = [*nodes[j].constraints, *arc]
                for c in cs:
                    if not c.active or not isinstance(
                        c, PositionConstraint | OrientationConstraint | DirectionConstraint
                    ):
                        continue
                    fs = set(c.frames)
                    if all(ok(f) for f in fs) and any(f.split("/", 1)[0] == gr.object for f in fs):
                        out.setdefault(at, []).append(c)
        return out

    def _tips_moved(self, idx: NDArray[np.intp]) -> list[str]:
        """The tips of the chains whose joints are all among ``idx``."""
        moved = set(idx.tolist())
        kin = self.resolver.kin
        return [
            t for c, t in zip(self.chains, self.tips, strict=True) if moved >= set(kin.chains[c])
        ]

    def _moving(
        self, sel: Sequence[int], q0: NDArray[np.float64], goals: NDArray[np.float64]
    ) -> tuple[int, ...]:
        """The chains of ``sel`` whose joints differ between ``q0`` and some goal (``sel``
        itself when none does)."""
        moving = tuple(
            k
            for k in sel
            if np.abs(goals[:, self._joints_of([k])] - q0[self._joints_of([k])]).max(initial=0.0)
            > 1e-12
        )
        return moving or tuple(sel)

    def _joints_of(self, sel: Sequence[int]) -> NDArray[np.intp]:
        """The joint indices of the chains ``sel`` (indices into ``self.chains``)."""
        cols = [np.array(self.resolver.kin.chains[self.chains[k]], dtype=np.intp) for k in sel]
        return np.unique(np.concatenate(cols))

    def _level_chains(
        self,
        resolver: FrameResolver,
        compiled: Sequence[CompiledConstraints],
        q: NDArray[np.float64],
    ) -> tuple[int, ...]:
        """The chains that move a frame of the level's constraints (all chains if none does).

        The other arms hold their configuration through the level: a model that does not
        constrain a hand at a node does not ask it to move (e.g. a hand at rest, see
        :func:`pbd.planning.map_to_robot`).
        """
        if len(self.chains) == 1:
            return (0,)
        frames = sorted(
            {f for cc in compiled for c in cc.constraints for f in c.frames}
            - {f for f in self.start_frames}
        )
        moving = [f for f in frames if resolver.depends_on_q(f)]
        if not moving:
            return tuple(range(len(self.chains)))
        J = resolver.jacobians(moving, q)[1]
        sel = tuple(
            k
            for k, c in enumerate(self.chains)
            if np.abs(J[:, :, np.array(resolver.kin.chains[c], dtype=np.intp)]).max() > 1e-12
        )
        return sel or tuple(range(len(self.chains)))

    def _instance_poses(self, g: StrategyGraph) -> dict[str, NDArray[np.float64]]:
        """World poses of the graph's grasped instances at rest (for attaching them)."""
        out = {}
        for gr in self.grasps:
            try:
                out[gr.object] = self.resolver.poses(
                    [gr.object], np.zeros((1, self.resolver.kin.dof))
                )[0, 0]
            except PbdError:
                continue
        return out


class _MovedStatic:
    """Static frame poses with moved instances and frozen start frames (a callable source)."""

    def __init__(
        self,
        base: FrameResolver,
        rest: Mapping[str, NDArray[np.float64]],
        moved: Mapping[str, NDArray[np.float64]],
        starts: Mapping[str, NDArray[np.float64]],
    ):
        self.base = base
        self.rest = rest
        self.moved = moved
        self.starts = starts

    def __call__(self, frame_id: str) -> NDArray[np.float64]:
        if frame_id in self.starts:
            return self.starts[frame_id]
        inst = frame_id.split("/", 1)[0]
        T = self.base.spec(frame_id).T
        if inst in self.moved and inst in self.rest:
            # The frame keeps its pose relative to its instance.
            return self.moved[inst] @ invert_transform(self.rest[inst]) @ T
        return T


def _full(q0: NDArray[np.float64], idx: NDArray[np.intp], x: NDArray[np.float64]):
    q = q0.copy()
    q[idx] = x
    return q
