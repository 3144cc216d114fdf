"""CBiRRT (thesis §3.4.3, Algorithm 9, after Berenson et al.) and path post-processing.

One tree grows from the start, one from all goal configurations; each iteration extends tree A
towards a uniform random configuration and tree B towards the configuration A reached, then the
trees swap. ``Extend`` takes ε-steps (Eq. 3.55) and projects after every step (§3.4.1); a step is
kept when the projection succeeds, the configuration is collision-free, the projection did not
jump (at most ``2 ε`` from the previous node) and the step made progress towards the target.
Tree nodes carry an optional ``payload`` (a simulator state for dynamics mode, §3.4.4).

The extracted path is smoothed by shortcuts (Fig. 3.19): a constrained straight line between two
random path points replaces the stretch between them when it is valid and shorter. Finally
:func:`densify` subdivides every segment by bisection until it passes ``problem.too_far`` (the
1 cm / 1° resolution), projecting and checking every inserted point, so the returned path holds
the constraints and is collision-free at that resolution.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pbd._threads import with_single_blas_thread
from pbd.planning._problem import ConstrainedProblem

Vector = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PlannerResult:
    """Outcome of one planning query.

    Attributes
    ----------
    success : bool
    path : ndarray, shape (k, d)
        Start to goal, densified to the problem's resolution (empty on failure).
    planning_time : float
        Wall-clock seconds including smoothing and densification.
    reason : str
        ``"solved"``, ``"timeout"``, ``"invalid_start"``, ``"invalid_goal"`` or
        ``"densify_failed"``.
    backend : str
        ``"cbirrt"`` or ``"ompl"``.
    iterations : int
        Planner iterations.
    tree_sizes : tuple of int
        Nodes in the start and goal trees (CBiRRT; OMPL reports vertex counts when available).
    goal_index : int
        Which goal the path ends at (-1 when unknown or on failure).
    payloads : list
        Payloads of the raw path nodes (CBiRRT, before smoothing).
    """

    success: bool
    path: NDArray[np.float64]
    planning_time: float
    reason: str
    backend: str
    iterations: int = 0
    tree_sizes: tuple[int, int] = (0, 0)
    goal_index: int = -1
    payloads: list[Any] = field(default_factory=list)


class Tree:
    """An RRT with linear nearest-neighbour search over a growing array (§3.4.3)."""

    def __init__(self, roots: NDArray[np.float64], payloads: list[Any] | None = None):
        roots = np.atleast_2d(roots)
        n, d = roots.shape
        self._Q = np.empty((max(64, 2 * n), d))
        self._Q[:n] = roots
        self.n = n
        self.parent: list[int] = [-1] * n
        self.root: list[int] = list(range(n))
        self.payload: list[Any] = list(payloads) if payloads is not None else [None] * n

    @property
    def Q(self) -> NDArray[np.float64]:
        """Node configurations ``(n, d)``."""
        return self._Q[: self.n]

    def add(self, q: Vector, parent: int, payload: Any = None) -> int:
        """Append a node; returns its index."""
        if self.n == self._Q.shape[0]:
            self._Q = np.concatenate([self._Q, np.empty_like(self._Q)])
        self._Q[self.n] = q
        self.parent.append(parent)
        self.root.append(self.root[parent])
        self.payload.append(payload)
        self.n += 1
        return self.n - 1

    def nearest(self, q: Vector) -> int:
        """Index of the nearest node (Euclidean)."""
        d = self.Q - q
        return int(np.argmin(np.einsum("ij,ij->i", d, d)))

    def branch(self, i: int) -> list[int]:
        """Node indices from the root to ``i``."""
        out = []
        while i >= 0:
            out.append(i)
            i = self.parent[i]
        return out[::-1]


ExtendFn = Callable[[Vector, Vector, Any], tuple[Vector, Any] | None]


class CBiRRT:
    """Constrained bidirectional RRT (Algorithm 9) with injectable building blocks.

    Parameters
    ----------
    problem : ConstrainedProblem
        Bounds, start, goals, projection, constraint and collision tests, resolution.
    epsilon : float
        Extend step ε (Eq. 3.55), in configuration-space units.
    max_extend_steps : int
        Steps per Extend call.
    smoothing_iterations : int
        Shortcut attempts (0 disables smoothing).
    smoothing_time : float, optional
        Seconds smoothing may take at most. Within that it gets as long as the search took, but
        at least ``smoothing_min`` (a planner with a time limit spends it on finding paths, not
        on polishing one); None: until the time limit. With half as long, 5 of 50 physics
        replays of the learned grasp-pringles model tilted the can past its lift orientation
        region; with as long, 1 of 100.
    smoothing_min : float
        Least smoothing time, s (a fast search's path still gets its obvious shortcuts).
    sample : callable ``rng -> (d,)``, optional
        Random configuration (default uniform in the bounds).
    distance : callable ``(Q (n, d), q) -> (n,)``, optional
        Metric for nearest neighbours (default Euclidean).
    step : callable ``(q_from, q_to, payload) -> (q_new, payload) | None``, optional
        Replaces the ε-step + projection + checks of Extend; return None to stop. Lets a
        caller run a simulator and carry its state as the payload (§3.4.4).
    motion_resolution : float, optional
        Configuration-space spacing of the intermediate checks of each Extend step
        (default ε / 2); the final path is checked at the problem's own resolution.
    project_samples : bool
        Project uniform random samples onto the constraints before extending towards them
        (as OMPL's projected state sampler does); Berenson's original extends towards the raw
        sample.
    connect_first : int
        Before the random search, Extend the start tree straight towards each of the first
        ``connect_first`` goals, all the way (not cut at ``max_extend_steps``; 0: Algorithm 9
        as published); with a problem ``steer``, first through its waypoints to the goal,
        then along the joint-space line.
    """

    def __init__(
        self,
        problem: ConstrainedProblem,
        *,
        epsilon: float = 0.1,
        max_extend_steps: int = 20,
        smoothing_iterations: int = 50,
        smoothing_time: float | None = 1.0,
        smoothing_min: float = 0.25,
        sample: Callable[[np.random.Generator], Vector] | None = None,
        distance: Callable[[NDArray[np.float64], Vector], NDArray[np.float64]] | None = None,
        step: ExtendFn | None = None,
        project_samples: bool = True,
        motion_resolution: float | None = None,
        connect_first: int = 3,
    ):
        self.problem = problem
        self.epsilon = float(epsilon)
        self.max_extend_steps = int(max_extend_steps)
        self.smoothing_iterations = int(smoothing_iterations)
        self.smoothing_time = None if smoothing_time is None else float(smoothing_time)
        self.smoothing_min = float(smoothing_min)
        self._sample = sample
        self._distance = distance
        self._step = step
        self.project_samples = bool(project_samples)
        self.motion_resolution = (
            0.5 * self.epsilon if motion_resolution is None else float(motion_resolution)
        )
        self.connect_first = int(connect_first)

    # ------------------------------------------------------------------ building blocks

    def sample(self, rng: np.random.Generator) -> Vector:
        """RandConfig: uniform in the bounds unless injected."""
        if self._sample is not None:
            return np.asarray(self._sample(rng), dtype=np.float64)
        q = rng.uniform(self.problem.lower, self.problem.upper)
        if self.project_samples:
            # Targets on the manifold keep Extend from stalling where it curves away.
            res = self.problem.do_project_sample(q)
            if res.success:
                return res.q
        return q

    def _nearest(self, tree: Tree, q: Vector) -> int:
        if self._distance is None:
            return tree.nearest(q)
        return int(np.argmin(self._distance(tree.Q, q)))

    def step(self, q: Vector, target: Vector, payload: Any) -> tuple[Vector, Any] | None:
        """One ε-step towards ``target`` with projection and checks (Eq. 3.55, §3.4.1)."""
        if self._step is not None:
            return self._step(q, target, payload)
        d = target - q
        dist = float(np.linalg.norm(d))
        x = target.copy() if dist <= self.epsilon else q + d * (self.epsilon / dist)
        res = self.problem.do_project(x)
        if not res.success:
            return None
        qn = res.q
        if np.linalg.norm(qn - q) > 2.0 * self.epsilon:
            return None
        if np.linalg.norm(target - qn) >= dist - 1e-9:
            return None  # no progress (the manifold turns away from the target)
        if not self.problem.collision_free(qn):
            return None
        # Coarse motion check in configuration space (thin obstacles between two nodes); the
        # final path is densified and checked at the problem's resolution.
        if not self._motion_ok(q, qn):
            return None
        return qn, payload

    def _motion_ok(self, qa: Vector, qb: Vector) -> bool:
        n = int(np.ceil(np.linalg.norm(qb - qa) / self.motion_resolution))
        for t in np.arange(1, n) / n:
            x = qa + t * (qb - qa)
            res = self.problem.do_project(x)
            if not res.success or not self.problem.valid(res.q):
                return False
        return True

    def extend(
        self, tree: Tree, i: int, target: Vector, max_steps: int | None = None
    ) -> tuple[int, bool]:
        """Extend from node ``i`` towards ``target``; returns (last node, target reached).

        At most ``max_steps`` ε-steps (default ``max_extend_steps``).
        """
        tol = 1e-6 + 0.5 * self.problem.tolerance
        for _ in range(self.max_extend_steps if max_steps is None else max_steps):
            q = tree.Q[i]
            if np.linalg.norm(target - q) <= tol:
                return i, True
            out = self.step(q, target, tree.payload[i])
            if out is None:
                return i, False
            qn, pay = out
            i = tree.add(qn, i, pay)
        return i, bool(np.linalg.norm(target - tree.Q[i]) <= tol)

    def _follow(self, tree: Tree, waypoints: NDArray[np.float64], max_steps: int) -> int | None:
        """Extend from the root through ``waypoints`` ``(k, d)`` (the last is the target);
        the node that reached the last one, or None when Extend stops short of one (more
        than ε away from it) or reaches the last one not exactly."""
        i = 0
        for k, w in enumerate(waypoints):
            i, reached = self.extend(tree, i, w, max_steps=max_steps)
            if k == len(waypoints) - 1:
                return i if reached else None
            if not reached and np.linalg.norm(w - tree.Q[i]) > self.epsilon:
                return None
        return None

    # ------------------------------------------------------------------ planning

    @with_single_blas_thread
    def solve(
        self, time_limit: float = 10.0, rng: np.random.Generator | int | None = 0
    ) -> PlannerResult:
        """Run Algorithm 9 until the trees connect or ``time_limit`` seconds pass."""
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        p = self.problem
        t0 = time.perf_counter()
        if p.reseed is not None:
            p.reseed(int(rng.integers(2**63)))
        # Smoothing runs against the clock: its own stream keeps the number of draws it makes
        # from shifting every later draw of ``rng`` (the goals of the following nodes).
        smooth_rng = np.random.default_rng(int(rng.integers(2**63)))
        if not p.valid(p.start):
            return PlannerResult(False, np.zeros((0, p.dim)), 0.0, "invalid_start", "cbirrt")
        goal_ok = [p.valid(g) for g in p.goals]
        if not any(goal_ok):
            return PlannerResult(
                False, np.zeros((0, p.dim)), time.perf_counter() - t0, "invalid_goal", "cbirrt"
            )
        ta = Tree(p.start[None])
        tb = Tree(p.goals[np.array(goal_ok)])
        goal_ids = np.flatnonzero(goal_ok)
        start_tree = ta
        it = 0
        densify_failures = 0

        def finish(tr_s: Tree, is_: int, tr_g: Tree, ig: int) -> PlannerResult | None:
            """Smooth and densify the path through a connection; None if it fails."""
            nonlocal densify_failures
            nodes_s = tr_s.branch(is_)
            nodes_g = tr_g.branch(ig)[::-1]
            raw = np.concatenate([tr_s.Q[nodes_s], tr_g.Q[nodes_g[1:]]])
            payloads = [tr_s.payload[k] for k in nodes_s] + [tr_g.payload[k] for k in nodes_g[1:]]
            goal_index = int(goal_ids[tr_g.root[ig]])
            deadline = t0 + time_limit
            if self.smoothing_time is not None:
                now = time.perf_counter()
                budget = min(self.smoothing_time, max(self.smoothing_min, now - t0))
                deadline = min(deadline, now + budget)
            path = self.smooth(raw, smooth_rng, deadline=deadline)
            dense = densify(p, path)
            if dense is None and (path.shape != raw.shape or not np.array_equal(path, raw)):
                # A shortcut that passed the coarse motion check failed at the fine
                # resolution: the tree path itself may still hold.
                dense = densify(p, raw)
            if dense is None:
                # The connection leaves the constraints (or collides) between its nodes at
                # the fine resolution: keep searching for another one (a segment of the
                # learned bottle-in-crate model lost 10 s to one such connection).
                densify_failures += 1
                return None
            return PlannerResult(
                True,
                dense,
                time.perf_counter() - t0,
                "solved",
                "cbirrt",
                it,
                (tr_s.n, tr_g.n),
                goal_index,
                payloads,
            )

        # Straight at the goals first: most segments of a learned model are short moves that
        # the first Extend from the start towards a goal already completes (learned pour-in:
        # 60-400 tree steps per segment otherwise, and smoothing back to nearly a line).
        # The whole way (each step must get closer, so it ends): a reach from the robot's
        # home to a grasp is 2-4 rad, more than ``max_extend_steps`` steps of ε (learned
        # pour-in's first two segments took 1-3 s of random search each when cut at 2 rad).
        steps = max(self.max_extend_steps, int(np.ceil(_length_to(p.start, tb.Q) / self.epsilon)))
        for r in range(min(self.connect_first, tb.n)):
            if time.perf_counter() - t0 >= time_limit:
                break
            if p.steer is not None:
                # Along the problem's waypoints first (e.g. the hand straight in task space;
                # a steer may offer several ways, tried in order and made only when asked for).
                ways = p.steer(p.start, tb.Q[r])
                for W in [ways] if isinstance(ways, np.ndarray) else ways:
                    ia = self._follow(ta, W, 2 * steps)
                    if ia is not None:
                        out = finish(ta, ia, tb, r)
                        if out is not None:
                            return out
            ia, reached = self.extend(ta, 0, tb.Q[r], max_steps=2 * steps)
            if reached:
                out = finish(ta, ia, tb, r)
                if out is not None:
                    return out
        while time.perf_counter() - t0 < time_limit:
            it += 1
            q_rnd = self.sample(rng)
            ia, _ = self.extend(ta, self._nearest(ta, q_rnd), q_rnd)
            q_a = ta.Q[ia].copy()
            ib, reached = self.extend(tb, self._nearest(tb, q_a), q_a)
            if reached:
                if ta is start_tree:
                    out = finish(ta, ia, tb, ib)
                else:
                    out = finish(tb, ib, ta, ia)
                if out is not None:
                    return out
            ta, tb = tb, ta
        sizes = (start_tree.n, (tb if ta is start_tree else ta).n)
        # Connections were found but none densified: say so rather than "timeout".
        reason = "densify_failed" if densify_failures else "timeout"
        return PlannerResult(
            False, np.zeros((0, p.dim)), time.perf_counter() - t0, reason, "cbirrt", it, sizes
        )

    # ------------------------------------------------------------------ smoothing

    def constrained_line(self, qa: Vector, qb: Vector) -> NDArray[np.float64] | None:
        """ε-steps with projection from ``qa`` to ``qb``; the nodes ``(k, d)`` or None."""
        tree = Tree(qa[None])
        i, reached = self.extend(tree, 0, qb)
        if not reached:
            return None
        return tree.Q[tree.branch(i)]

    def smooth(
        self, path: NDArray[np.float64], rng: np.random.Generator, deadline: float | None = None
    ) -> NDArray[np.float64]:
        """Shortcut smoothing (Fig. 3.19): replace stretches by shorter constrained lines."""
        path = np.asarray(path, dtype=np.float64)
        for _ in range(self.smoothing_iterations):
            if path.shape[0] < 3 or (deadline is not None and time.perf_counter() > deadline):
                break
            i, j = sorted(rng.choice(path.shape[0], size=2, replace=False))
            if j - i < 2:
                continue
            line = self.constrained_line(path[i], path[j])
            if line is None:
                continue
            old = _length(path[i : j + 1])
            if _length(line) < old - 1e-9:
                line[-1] = path[j]
                path = np.concatenate([path[:i], line, path[j + 1 :]])
        return path


def _length_to(q: Vector, Q: NDArray[np.float64]) -> float:
    """Largest Euclidean distance from ``q`` ``(d,)`` to the rows of ``Q`` ``(k, d)``."""
    return float(np.linalg.norm(Q - q[None], axis=1).max(initial=0.0))


def _length(P: NDArray[np.float64]) -> float:
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def densify(
    problem: ConstrainedProblem, path: NDArray[np.float64], max_depth: int = 16
) -> NDArray[np.float64] | None:
    """Subdivide ``path`` until every segment passes ``problem.too_far``.

    Each inserted midpoint must be valid (constraints within tolerance, collision-free): the
    plain midpoint if it is, else its projection, which must also stay close to the straight
    segment; returns None if some segment cannot be subdivided that way (the path then leaves
    the constraints between its nodes).
    """
    path = np.asarray(path, dtype=np.float64)
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        seg = _subdivide(problem, a, b, max_depth)
        if seg is None:
            return None
        out.extend(seg)
    return np.stack(out)


def _subdivide(
    problem: ConstrainedProblem, a: Vector, b: Vector, depth: int
) -> list[Vector] | None:
    # Iterative bisection with an explicit stack: returns the points after `a`, ending in `b`.
    out: list[Vector] = []
    stack = [(b, depth)]
    cur = a
    while stack:
        nxt, d = stack[-1]
        if not problem.is_too_far(cur, nxt):
            out.append(nxt)
            cur = nxt
            stack.pop()
            continue
        if d == 0:
            return None
        mid = 0.5 * (cur + nxt)
        if not problem.valid(mid):
            # Only a midpoint off the constraints is projected: between two nearby nodes on
            # the manifold the plain midpoint mostly holds already (a projection costs a
            # residual and a distance check more than the validity test).
            res = problem.do_project(mid)
            seg = float(np.linalg.norm(nxt - cur))
            if (
                not res.success
                or np.linalg.norm(res.q - mid) > 0.5 * seg + 1e-12
                or not problem.valid(res.q)
            ):
                return None
            mid = res.q
        stack[-1] = (nxt, d - 1)
        stack.append((mid, d - 1))
    return out
