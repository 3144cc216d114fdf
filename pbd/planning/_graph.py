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

Failures are results, never exceptions: ``reason`` is ``"solved"``, ``"timeout"``,
``"empty_goal_set"`` (no goal found for a node), ``"inconsistent_constraints"`` (a node or arc
constraint never held in any goal-sampling attempt), ``"segment_failed"`` (goals exist but no
path reached them), ``"invalid_start"``, ``"non_linear_graph"`` (linearization failed) or
``"unsupported_constraints"`` (active constraints that need a simulator state and no
``state_factory``). The reason is that of the deepest node tried.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.constraints import ConstraintSet
from pbd.graph import StrategyGraph, linearize
from pbd.planning._cbirrt import CBiRRT, PlannerResult
from pbd.planning._compiled import CompiledConstraints, StateFactory
from pbd.planning._goals import ConstraintStats, GoalSampler, GoalSet
from pbd.planning._ompl import solve_ompl
from pbd.planning._problem import ConstrainedProblem, task_space_resolution
from pbd.planning._state import FrameResolver


@dataclass(frozen=True, eq=False)
class Segment:
    """The planned path into one node."""

    from_node: str | None
    to_node: str
    path: NDArray[np.float64]
    planning_time: float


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
    """

    success: bool
    progress: int
    reason: str
    path: NDArray[np.float64]
    segments: tuple[Segment, ...]
    statistics: Mapping[str, ConstraintStats] = field(default_factory=dict)
    planning_time: float = 0.0
    order: tuple[str, ...] = ()


class GraphPlanner:
    """Plan a linear strategy graph node by node with backtracking.

    Parameters
    ----------
    resolver : FrameResolver
    joint_names : sequence of str
        Robot joints in configuration order.
    chain, tip : str
        IK chain and its tip frame for goal sampling (e.g. ``"right"``, ``"right/tcp"``).
    lower, upper : array_like, shape (dof,)
        Joint limits.
    collision_free : callable ``q -> bool``, optional
    backend : {"cbirrt", "ompl"}
    tol : float
        Constraint tolerance.
    max_goals, goal_time : int, float
        Goal sampling budget per node (thesis: 100 goals, 2 s).
    segment_time : float
        Planning time per segment attempt, s.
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
    """

    def __init__(
        self,
        resolver: FrameResolver,
        joint_names: Sequence[str],
        chain: str,
        tip: str,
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
    ):
        if backend not in ("cbirrt", "ompl"):
            raise ValueError(f"backend must be 'cbirrt' or 'ompl', got {backend!r}")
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
        self.chain_idx = np.array(resolver.kin.chains[chain], dtype=np.intp)
        self.too_far = too_far or task_space_resolution(resolver, [tip])
        self.state_factory = state_factory

    def _compile(self, constraints: Sequence) -> CompiledConstraints:
        active = ConstraintSet(tuple(c for c in constraints if c.active))
        return CompiledConstraints(active, self.resolver, self.joint_names, self.state_factory)

    def _segment(
        self,
        arc: CompiledConstraints,
        q0: NDArray[np.float64],
        goals: NDArray[np.float64],
        time_limit: float,
        rng: np.random.Generator,
    ) -> PlannerResult:
        free = self.collision_free or (lambda q: True)
        problem = ConstrainedProblem.from_constraints(
            arc,
            self.lower,
            self.upper,
            q0,
            goals,
            tolerance=self.tol,
            collision_free=free,
            too_far=self.too_far,
            joints=self.chain_idx,
            q_fixed=q0,
            rng=rng,
            name="segment",
        )
        if self.backend == "ompl" and problem.codim > 0:
            return solve_ompl(problem, time_limit, seed=int(rng.integers(2**31)))
        return CBiRRT(problem, epsilon=self.epsilon).solve(time_limit, rng=rng)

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
        if self.collision_free is not None and not self.collision_free(q_start):
            return PlanResult(False, -1, "invalid_start", q_start[None], (), order=tuple(order))
        nodes = [g.node(n) for n in order]
        arcs_in = [None] + [
            next(a for a in g.arcs if a.from_node == order[i - 1] and a.to_node == order[i])
            for i in range(1, len(order))
        ]
        try:
            node_cc = [self._compile(n.constraints) for n in nodes]
            arc_cc = [self._compile(a.constraints if a is not None else ()) for a in arcs_in]
        except PbdError:
            return PlanResult(
                False, -1, "unsupported_constraints", q_start[None], (), order=tuple(order)
            )
        stats: dict[str, list[int]] = {}

        def add_stats(gs: GoalSet) -> None:
            for cid, st in gs.statistics.items():
                s = stats.setdefault(cid, [0, 0])
                s[0] += st.success
                s[1] += st.failure

        n = len(nodes)
        # Depth-first search over goal choices: per level the goals not tried yet, and the
        # (configuration, segment) reached there on the current chain.
        remaining: list[NDArray[np.float64] | None] = [None] * n
        reached: list[tuple[NDArray[np.float64], Segment] | None] = [None] * n
        attempts = [0] * n
        best: tuple[Segment, ...] = ()
        level = 0
        progress = -1
        reason = "timeout"
        # The failure at the deepest node tried explains the result (backtracking may fail
        # shallower nodes afterwards only because of it).
        deep = (-1, "timeout")

        def fail(at: int, why: str) -> None:
            nonlocal deep
            if at >= deep[0]:
                deep = (at, why)

        timed_out = False
        while 0 <= level < n:
            if time.perf_counter() - t0 > self.time_limit:
                timed_out = True
                break
            q0 = q_start if level == 0 else reached[level - 1][0]  # type: ignore[index]
            if remaining[level] is None:
                arcs = [arc_cc[level]] + ([arc_cc[level + 1]] if level + 1 < n else [])
                sampler = GoalSampler(
                    node_cc[level],
                    arcs,
                    self.resolver.kin,
                    self.chain,
                    self.tip,
                    self.lower,
                    self.upper,
                    collision_free=self.collision_free,
                    tol=self.tol,
                )
                budget = min(self.goal_time, self.time_limit - (time.perf_counter() - t0))
                gs = sampler.sample(q0, rng, max_goals=self.max_goals, time_limit=budget)
                add_stats(gs)
                if gs.empty:
                    never = [c for c, st in gs.statistics.items() if st.success == 0 < st.failure]
                    fail(level, "inconsistent_constraints" if never else "empty_goal_set")
                    # Backtrack: another goal of the previous node may make this one feasible.
                    level -= 1
                    continue
                remaining[level] = gs.goals
                attempts[level] = 0
            goals = remaining[level]
            assert goals is not None
            if goals.shape[0] == 0 or attempts[level] >= self.max_segment_attempts:
                fail(level, "segment_failed")
                remaining[level] = None
                level -= 1
                continue
            attempts[level] += 1
            budget = min(self.segment_time, self.time_limit - (time.perf_counter() - t0))
            res = self._segment(arc_cc[level], q0, goals, max(budget, 0.0), rng)
            if not res.success:
                continue
            gi = res.goal_index if res.goal_index >= 0 else 0
            full = np.stack([_full(q0, self.chain_idx, x) for x in res.path])
            seg = Segment(
                nodes[level - 1].id if level else None, nodes[level].id, full, res.planning_time
            )
            reached[level] = (full[-1], seg)
            remaining[level] = np.delete(goals, gi, axis=0)
            # The next node samples its goals from this new configuration.
            if level + 1 < n:
                remaining[level + 1] = None
            if level > progress:
                progress = level
                best = tuple(r[1] for r in reached[: level + 1] if r is not None)
            level += 1
        success = level == n
        reason = "timeout" if timed_out else deep[1]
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
        )


def _full(q0: NDArray[np.float64], idx: NDArray[np.intp], x: NDArray[np.float64]):
    q = q0.copy()
    q[idx] = x
    return q
