"""Goal configuration sampling (thesis §3.4.2; constraint sampling sets Eq. 3.12–3.20).

A goal configuration obeys every constraint of a (sub)goal node. Sampling one uniformly and
projecting it is hopeless for thin goal manifolds, so (§3.4.2):

1. A *constraint sampling set* is drawn: for every body frame e1 that has a position constraint
   and an orientation or direction constraint, one such pair is picked at random (a body with
   several candidate pairs yields the random subsets of Fig. 3.17). Pairs are ordered by frame
   dependency: a pair whose reference frames e2/e3 move with the robot is sampled after pairs
   with fixed references.
2. Each pair gives a random world pose of its body: a position sample from the position region
   inverted (Eq. 3.19) and a rotation from the orientation region (Eq. 3.20) or a direction
   sample with a random twist about it. Learned nodes put many tight regions on one body
   (a wrist relative to the world, the table and every frame of an object; node and arc
   regions), whose intersection is a small part of any one of them, so ``candidates`` such
   poses are drawn at once and the one closest to the body's other constraints with fixed
   references (position, orientation and direction constraints on e1 whose e2/e3 do not move
   with the robot, or e3 = e1; node and arc constraints) is kept — a check of values only, no
   IK — before IK is spent on it.
3. The body pose becomes a target for the arm tip (the body's offset from the tip at the seed
   configuration; rigid for frames on the tip link and objects attached to it) and inverse
   kinematics solves the arm chain, seeded with the previous result (so several pairs
   accumulate into one configuration); every fourth attempt starts from a random arm
   configuration instead of the current one, so that other IK branches are found too, and
   every fourth other one from a configuration near the current one (most goals should lie on
   the start's branch, where a constrained segment can reach them).
4. The configuration is projected onto all node constraints and the incoming and outgoing
   arc constraints (:class:`ConstraintProjector`; the arcs hold at the goal too: a learned
   arc's region ends where the hand arrived, its node's region covers the pause after it, so
   a sample of the node region alone mostly misses the arc region); it is accepted when all
   of them hold and it is collision-free. A configuration that obeys the constraints but
   collides (a 7-DOF arm's elbow in the table) is retried on other arm branches to the same
   tip poses (IK from random seeds) before it is given up.

Bodies on one robot link (the frames of a grasped object) are sampled as one: one pair per
link per attempt, scored against the fixed-reference constraints of all of them.

Bodies with position constraints only are placed at a sampled position with their orientation
at the seed configuration. Nodes without position constraints, and attempts after IK
failures, fall back to a random configuration of the chain that is then projected (the RGD goal
sampling of [10] in the thesis).

Goals on the start's arm branch (:meth:`GoalSampler.aligned`, an addition to §3.4.2): the tip
poses of sampled goals are reached again from the segment's start by a straight task-space track
with the least joint motion (and the arm's self-motion out of collisions), so that the segment
planner gets goals its straight tries reach.

Every attempt updates per-constraint counts (satisfied / violated at the projected
configuration): the inconsistency statistics of §4.5.2. Sampling stops at ``max_goals`` (thesis:
100) or ``time_limit`` (thesis: 2 s).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._threads import with_single_blas_thread
from pbd.constraints import (
    Constraint,
    DirectionConstraint,
    OrientationConstraint,
    PositionConstraint,
)
from pbd.constraints import _functions as fn
from pbd.planning._compiled import CompiledConstraints
from pbd.planning._projection import ConstraintProjector
from pbd.planning._steer import null_space_walk, task_space_track
from pbd.spatial import invert_transform
from pbd.world import Kinematics


@dataclass(frozen=True)
class ConstraintStats:
    """How often a constraint held (``success``) or not (``failure``) in sampled configurations."""

    success: int = 0
    failure: int = 0

    @property
    def failure_rate(self) -> float:
        """``failure / (success + failure)`` (0 when never evaluated)."""
        total = self.success + self.failure
        return self.failure / total if total else 0.0


@dataclass(frozen=True, eq=False)
class GoalSet:
    """Goal configurations of one node.

    Attributes
    ----------
    goals : ndarray, shape (k, dof)
        Accepted goal configurations.
    attempts : int
        Sampling attempts.
    time : float
        Seconds spent.
    statistics : mapping str -> ConstraintStats
        Per-constraint counts over all attempts (node and arc constraints).
    reason : str
        ``"ok"``, ``"max_goals"`` (stopped at the budget), ``"timeout"`` or ``"empty_goal_set"``.
    satisfied : int
        Attempts whose projected configuration obeyed every constraint (collision-free or not).
    reached : mapping str -> int
        Per constraint, the attempts in which it held at the sampled (IK) configuration or at
        the projected one: a constraint reached alone but never together with the others is
        inconsistent with them, one never reached is out of reach.
    """

    goals: NDArray[np.float64]
    attempts: int
    time: float
    statistics: Mapping[str, ConstraintStats] = field(default_factory=dict)
    reason: str = "ok"
    satisfied: int = 0
    reached: Mapping[str, int] = field(default_factory=dict)

    @property
    def empty(self) -> bool:
        """No goal was found."""
        return self.goals.shape[0] == 0


@dataclass(frozen=True, eq=False)
class SamplingPair:
    """A position constraint and an orientation/direction constraint on one body e1.

    ``rotation`` None: a body with position constraints only; its sampled pose keeps the
    body's orientation at the sampler's seed configuration.
    """

    frame: str
    position: PositionConstraint
    rotation: OrientationConstraint | DirectionConstraint | None


def sampling_pairs(constraints: Sequence[Constraint]) -> dict[str, list[SamplingPair]]:
    """All (position, orientation|direction) pairs per constrained frame e1 (Ψ_S, §3.1.2)."""
    pos: dict[str, list[PositionConstraint]] = {}
    rot: dict[str, list[OrientationConstraint | DirectionConstraint]] = {}
    for c in constraints:
        if isinstance(c, PositionConstraint):
            pos.setdefault(c.e1, []).append(c)
        elif isinstance(c, OrientationConstraint | DirectionConstraint):
            rot.setdefault(c.e1, []).append(c)
    return {f: [SamplingPair(f, p, r) for p in pos[f] for r in rot[f]] for f in pos if f in rot}


#: Joint-space spreads (rad) of the local IK seeds of :meth:`GoalSampler._other_branch`.
_BRANCH_SIGMAS = (0.3, 0.6, 1.0)


class GoalSampler:
    """Sample goal configurations of a node (§3.4.2).

    Parameters
    ----------
    node : CompiledConstraints
        The node's constraints (projected onto and required).
    arcs : sequence of CompiledConstraints
        Incoming and outgoing arc constraints (required at the goal; projected onto with the
        node's unless ``project_arcs`` is False).
    kinematics : Kinematics
        For IK of the arm chain.
    chain : str or sequence of str
        IK chain name(s) (e.g. ``"right"`` or ``("left", "right")``). With several chains each
        body is placed by the chain that moves it (largest Jacobian on the chain's joints).
    tip : str or sequence of str
        The tip frame of each chain (e.g. ``"right/tcp"``).
    lower, upper : array_like, shape (dof,)
        Joint limits.
    collision_free : callable ``q -> bool``, optional
    tol : float
        Constraint tolerance.
    ik_restarts : int
        IK random restarts per target.
    project_arcs : bool
        Project onto the arc constraints too (else onto the node's only).
    margin, rgd_iter : float, int
        Projection settings (:class:`ConstraintProjector`): aim ``margin`` inside the regions
        first; RGD iterations after Newton (few: with tens of hull regions an RGD iteration
        costs milliseconds, and a fresh sample is a better use of the time than a long descent;
        measured on learned nodes: 3-4x the attempts and more accepted goals per second than
        100 iterations).
    candidates : int
        Body poses drawn per sampling pair, of which the one closest to the body's other
        fixed-reference constraints is used (1: the plain §3.4.2 sample).
    branch_tries : int
        IK tries on other arm branches for a configuration that obeys the constraints but
        collides (:meth:`_other_branch`; 0: none): alternately seeded near the sampling's start
        configuration and uniformly.
    escape_iter : int
        RGD iterations after a failed Newton projection when every constraint has a gradient
        (:class:`ConstraintProjector`; RGD still projects constraints without one). Default 0:
        on learned models a fresh sample beats the descent (pour-in, seeds 1-3: 4 of 48
        escapes succeeded, and they took 60 % of the goal-sampling projection time, 4.6-7.8 s
        per run; grasp-pringles 2 of 12).
    seed_spread : float
        Standard deviation (rad) of the IK seeds drawn around the seed configuration in
        every fourth attempt (every fourth other one seeds from a uniformly random
        configuration, the rest from the seed configuration itself).
    nudge : float
        A chain whose violated constraints at the seed are all within this distance (m or
        rad) is left to projection in every other attempt instead of sampled
        (:meth:`_chain_roles`).
    project_seed : bool
        The first attempt projects the seed itself (no region sample, no IK): when the
        projection converges, the goal nearest to the start. Off by default: it made no
        difference on pour-in (17 of 20 either way) and bottle-in-crate planned 3 of 12 with
        it, 6 of 12 without (time-outs at the carry and the descent).
    """

    def __init__(
        self,
        node: CompiledConstraints,
        arcs: Sequence[CompiledConstraints],
        kinematics: Kinematics,
        chain: str | Sequence[str],
        tip: str | Sequence[str],
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        collision_free: Callable[[NDArray[np.float64]], bool] | None = None,
        tol: float = 1e-4,
        ik_restarts: int = 2,
        project_arcs: bool = True,
        margin: float = 1e-3,
        rgd_iter: int = 20,
        candidates: int = 128,
        branch_tries: int = 8,
        escape_iter: int = 0,
        seed_spread: float = 0.3,
        nudge: float = 0.01,
        project_seed: bool = False,
    ):
        self.node = node
        self.arcs = tuple(arcs)
        self.kin = kinematics
        self.chains = (chain,) if isinstance(chain, str) else tuple(chain)
        self.tips = (tip,) if isinstance(tip, str) else tuple(tip)
        if len(self.chains) != len(self.tips) or not self.chains:
            raise ValueError(f"need one tip per chain, got {self.chains} and {self.tips}")
        self.chain, self.tip = self.chains[0], self.tips[0]
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.collision_free = collision_free
        self.tol = float(tol)
        self.ik_restarts = int(ik_restarts)
        self.margin = float(margin)
        self.rgd_iter = int(rgd_iter)
        self.seed_spread = float(seed_spread)
        self.nudge = float(nudge)
        self.project_seed = bool(project_seed)
        self.resolver = node.resolver
        self.target = node
        if project_arcs and any(a.m for a in self.arcs):
            self.target = CompiledConstraints(
                [*node.constraints, *(c for a in self.arcs for c in a.constraints)],
                node.resolver,
                node.joint_names,
                node.state_factory,
            )
        self._chain_cols = [np.array(kinematics.chains[c], dtype=np.intp) for c in self.chains]
        self.chain_idx = np.unique(np.concatenate(self._chain_cols))
        self._body_chain: dict[str, int] = {}
        pairs = sampling_pairs(node.constraints)
        for c in node.constraints:
            # Position-only bodies (e.g. a hand near an object, any orientation): IK to a
            # sampled position at the seed orientation beats a random configuration.
            if isinstance(c, PositionConstraint) and c.e1 not in pairs:
                pairs.setdefault(f"{c.e1}", [])
        for f in [f for f, ps in pairs.items() if not ps]:
            pairs[f] = [
                SamplingPair(f, c, None)
                for c in node.constraints
                if isinstance(c, PositionConstraint) and c.e1 == f
            ]
        self._q_seed: NDArray[np.float64] | None = None
        self._held: frozenset[int] = frozenset()
        # Only bodies that move with the robot can be placed by IK.
        self.pairs = {f: ps for f, ps in pairs.items() if self.resolver.depends_on_q(f)}
        self.candidates = max(1, int(candidates))
        # Bodies on one robot link (the frames of a grasped object, a wrist and its
        # correspondence frame) move rigidly together: one pair per group is sampled and
        # scored against the fixed-reference constraints of all of them.
        self._groups: dict[str | None, list[str]] = {}
        for f in self.pairs:
            self._groups.setdefault(self.resolver.spec(f).robot_frame, []).append(f)
        self._group_of = {f: g for g, fs in self._groups.items() for f in fs}
        self.branch_tries = int(branch_tries)
        self.escape_iter = int(escape_iter)
        # Per body: its cartesian constraints whose value depends on the body's pose only.
        self._filters: dict[str, list[Constraint]] = {}
        required = [*node.constraints, *(c for a in self.arcs for c in a.constraints)]
        for c in required:
            if not isinstance(c, PositionConstraint | OrientationConstraint | DirectionConstraint):
                continue
            e1, e2, e3 = c.frames
            if e1 not in self.pairs:
                continue
            if isinstance(c, PositionConstraint):
                fixed = not self.resolver.depends_on_q(e2) and (
                    e3 == e1 or not self.resolver.depends_on_q(e3)
                )
            else:
                fixed = e3 != e1 and not self.resolver.depends_on_q(e3)
            if fixed:
                self._filters.setdefault(e1, []).append(c)

    def _order(self, chosen: list[SamplingPair]) -> list[SamplingPair]:
        # Fixed references first (§3.4.2: frame dependency order).
        def moving(p: SamplingPair) -> bool:
            refs = (p.position.e2, p.position.e3) + ((p.rotation.e3,) if p.rotation else ())
            return any(self.resolver.depends_on_q(f) for f in refs)

        return sorted(chosen, key=moving)

    def _pose_candidates(
        self, pair: SamplingPair, q: NDArray[np.float64], rng: np.random.Generator, k: int
    ) -> NDArray[np.float64]:
        """``k`` random world poses ``(k, 4, 4)`` of the pair's body obeying both constraints."""
        p, r = pair.position, pair.rotation
        T = np.repeat(np.eye(4)[None], k, axis=0)
        if r is None:
            P = self.resolver.poses([p.e2, p.e3], q[None])[0]
            seed = q if self._q_seed is None else self._q_seed
            T[:, :3, :3] = self.resolver.poses([pair.frame], seed[None])[0, 0, :3, :3]
        else:
            P = self.resolver.poses([p.e2, p.e3, r.e2, r.e3], q[None])[0]
            v = r.sample_values(k, rng)
            if isinstance(r, DirectionConstraint):
                twist = rng.uniform(-np.pi, np.pi, size=k)
                T[:, :3, :3] = r.inverse_rotation(v, P[2][None], P[3][None], twist)
            else:
                T[:, :3, :3] = r.inverse(v, P[2][None], P[3][None])
        v = p.sample_values(k, rng)
        if p.e3 == pair.frame:
            # e3 = e1 (§4.2.3): the value is in the body's own axes, sampled above.
            T[:, :3, 3] = P[0][:3, 3] + np.einsum("kij,kj->ki", T[:, :3, :3], v)
        else:
            T[:, :3, 3] = p.inverse(v, P[0][None], P[1][None])
        return T

    def _body_pose(
        self, pair: SamplingPair, q: NDArray[np.float64], rng: np.random.Generator
    ) -> NDArray[np.float64]:
        """A random world pose ``(4, 4)`` of the pair's body obeying both constraints (the
        best of ``candidates`` for the body's other fixed-reference constraints)."""
        T = self._pose_candidates(pair, q, rng, self.candidates)
        if self.candidates == 1:
            return T[0]
        return T[int(np.argmin(self._pose_cost(pair.frame, T, q)))]

    def pose_feasibility(
        self,
        q: ArrayLike,
        rng: np.random.Generator,
        references: Callable[[str], bool],
        *,
        candidates: int = 256,
        pairs: int = 4,
    ) -> int:
        """How far the node's bodies are from a pose that obeys their fixed-reference
        constraints, with the scene as it is at ``q`` (value checks only, no IK).

        For every body group with a fixed-reference constraint on a frame for which
        ``references(frame)`` holds (e.g. the frames of an object just put down), ``pairs``
        random sampling pairs give ``candidates`` poses each (§3.4.2, step 2); the group's
        score is the fewest fixed-reference constraints any of them violates. Returns the sum
        over the groups: 0 when each group has a pose obeying all of them. A lookahead for the
        goal before this node (:class:`~pbd.planning.GraphPlanner`): where an object is put
        down decides whether the next node's hand regions relative to it and to the world
        intersect at all. Sampling may miss a small intersection, so the score ranks goals
        rather than proving infeasibility.

        Parameters
        ----------
        q : array_like, shape (dof,)
        rng : numpy.random.Generator
        references : callable ``frame id -> bool``
        candidates, pairs : int
        """
        q = np.asarray(q, dtype=np.float64)
        total = 0
        for members in self._groups.values():
            cs = [c for m in members for c in self._filters.get(m, [])]
            if not any(references(f) for c in cs for f in c.frames[1:]):
                continue
            options = [p for m in members for p in self.pairs[m]]
            if not options:
                continue
            best = len(cs)
            for j in rng.choice(len(options), size=min(pairs, len(options)), replace=False):
                pair = options[int(j)]
                T = self._pose_candidates(pair, q, rng, candidates)
                best = min(best, int(np.floor(self._pose_cost(pair.frame, T, q).min())))
                if best == 0:
                    break
            total += best
        return total

    def _pose_cost(
        self, body: str, T: NDArray[np.float64], q: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Cost ``(k,)`` of body poses ``T (k, 4, 4)`` for the body's fixed-reference
        constraints: the number of violated ones, plus, for the poses with the fewest, their
        summed distances (capped at 1 each, scaled below 1; the others get 1)."""
        k = T.shape[0]
        members = self._groups.get(self._group_of.get(body), [body])
        cs = [c for m in members for c in self._filters.get(m, [])]
        if not cs:
            return np.zeros(k)
        refs = sorted({f for c in cs for f in c.frames[1:] if f not in members})
        P = dict(zip(refs, self.resolver.poses(refs, q[None])[0], strict=True))
        # Rigid offsets body -> member (constant on one link).
        W = self.resolver.poses(members, q[None])[0]
        T_b_inv = invert_transform(W[members.index(body)])
        Tm = {m: T @ (T_b_inv @ W[i]) for i, m in enumerate(members)}

        values = []
        n_bad = np.zeros(k)

        def pose(f: str) -> NDArray[np.float64]:
            return Tm[f] if f in Tm else P[f][None]

        for c in cs:
            T1 = Tm[c.e1]
            if isinstance(c, PositionConstraint):
                v = fn.f_position(T1, pose(c.e2), pose(c.e3))
            elif isinstance(c, DirectionConstraint):
                v = fn.f_direction(T1, pose(c.e3), np.asarray(c.axis, dtype=np.float64))
            else:
                v = fn.f_orientation(T1, np.broadcast_to(pose(c.e3), T1.shape))
            values.append(v)
            # Ranking only: hulls are tested by their facets (exact=False, a superset near the
            # corners); exact inclusion and distances cost ten times more.
            n_bad += ~c.contains_values(v, exact=False)
        best = np.flatnonzero(n_bad == n_bad.min())
        extra = np.ones(k)
        if n_bad.min() > 0:
            best = best[:16]
            d = sum(
                np.minimum(c.distance_of_values(v[best]), 1.0)
                for c, v in zip(cs, values, strict=True)
            )
            extra[best] = d / (len(cs) + 1.0)
        else:
            extra[best] = 0.0
        return n_bad + extra

    def _chain_of(self, body: str, q: NDArray[np.float64]) -> int:
        # The chain whose joints move the body most (fixed per body: kinematic structure).
        if body not in self._body_chain:
            if len(self.chains) == 1:
                self._body_chain[body] = 0
            else:
                J = self.resolver.jacobians([body], q)[1][0]
                norms = [np.linalg.norm(J[:, cols]) for cols in self._chain_cols]
                self._body_chain[body] = int(np.argmax(norms))
        return self._body_chain[body]

    def _ik(
        self, T_w_body: NDArray[np.float64], body: str, q: NDArray[np.float64], seed: int
    ) -> NDArray[np.float64]:
        k = self._chain_of(body, q)
        chain, tip = self.chains[k], self.tips[k]
        P = self.resolver.poses([tip, body], q[None])[0]
        T_tip_body = invert_transform(P[0]) @ P[1]
        T_w_tip = T_w_body @ invert_transform(T_tip_body)
        target = invert_transform(self.resolver.T_w_root) @ T_w_tip
        res = self.kin.ik(chain, tip, target, q_seed=q, rng=seed, restarts=self.ik_restarts)
        return res.q

    def _held_chains(self, q: NDArray[np.float64]) -> frozenset[int]:
        """Chains that need not move at ``q`` (:meth:`_chain_roles`)."""
        return self._chain_roles(q)[0]

    def _chain_roles(self, q: NDArray[np.float64]) -> tuple[frozenset[int], frozenset[int]]:
        """Chains that need not move at ``q`` (held) and those that need to move a little
        only (nudged).

        Held: every required constraint on a body they move holds there (e.g. the resting
        hand of a two-handed task while the other hand grasps), or is violated only relative
        to a body of a chain that moves anyway. A violated constraint whose robot frames all
        move with one chain makes that chain move; one relating bodies of several chains
        (pour-in n5: the bottle's opening in the right hand relative to the cup in the left)
        is left to a chain that moves for another constraint when there is one, else to the
        chain of its first frame.

        Nudged: moving chains whose violated constraints are all within ``nudge`` (distance,
        m or rad) at ``q``; projection from ``q`` can fix them (pour-in n5: the cup held by
        the left hand 0.3° outside its learned orientation region, while the right hand must
        carry the bottle 20 cm).

        Held is empty when every chain would be held (nothing left to sample) or when a
        violated constraint's body moves with no chain. Re-solving a held arm by IK from
        random seeds finds other elbow branches of the same pose, often in self-collision or
        in the table (pour-in n2: most satisfied goals collided that way).
        """
        none: tuple[frozenset[int], frozenset[int]] = (frozenset(), frozenset())
        if len(self.chains) < 2:
            return none
        parts = [self.target] if self.target is not self.node else [self.node, *self.arcs]
        cs = [c for p in parts for c in p.constraints]
        viol = np.concatenate([p.violations(q[None], self.tol)[0] for p in parts])
        if not viol.any():
            return none
        dist = np.concatenate([p.distances(q[None])[0] for p in parts])
        need: dict[int, float] = {}  # moving chain -> its largest violation
        shared: list[tuple[list[int], float]] = []
        for c, v, d in zip(cs, viol, dist, strict=True):
            if not v:
                continue
            body = c.frames[0]
            if body in self.chains:  # a configuration constraint names its chain
                k = self.chains.index(body)
                need[k] = max(need.get(k, 0.0), float(d))
                continue
            ks: list[int] = []
            for f in dict.fromkeys(c.frames):
                try:
                    on_robot = self.resolver.depends_on_q(f)
                except (KeyError, ValueError):
                    return none
                if on_robot:
                    k = self._chain_of(f, q)
                    if k not in ks:
                        ks.append(k)
            if not ks:  # nothing the robot moves can fix it
                return none
            if len(ks) == 1:
                need[ks[0]] = max(need.get(ks[0], 0.0), float(d))
            else:
                shared.append((ks, float(d)))
        for ks, d in shared:
            if not set(need).intersection(ks):
                need[ks[0]] = d
        held = frozenset(range(len(self.chains))) - set(need)
        nudged = frozenset(k for k, d in need.items() if d <= self.nudge)
        if len(held) == len(self.chains):
            return none
        return held, nudged

    def _other_branch(
        self, q: NDArray[np.float64], rng: np.random.Generator
    ) -> NDArray[np.float64] | None:
        """A collision-free configuration with the same tip poses as ``q`` (which obeys the
        constraints but collides), or None.

        A 7-DOF arm reaches a tip pose on a one-parameter family of configurations (its
        elbow circle); IK from the current branch often keeps the elbow in the table. IK from
        random seeds to the same tip poses moves along that family; the result must still
        obey every constraint (attached objects and the tips move alike) and be free.
        """
        if self.collision_free is None:
            return None
        T = self.resolver.poses(list(self.tips), q[None])[0]
        root = invert_transform(self.resolver.T_w_root)
        base = self._q_seed if self._q_seed is not None else q
        for i in range(self.branch_tries):
            x = q.copy()
            for k, (chain, tip) in enumerate(zip(self.chains, self.tips, strict=True)):
                if k in self._held:
                    continue
                cols = self._chain_cols[k]
                seed = x.copy()
                lo, hi = self.lower[cols], self.upper[cols]
                if i % 2 == 0:
                    # Near the collision-free configuration sampling started from: uniform
                    # seeds alone mostly land on branches with the elbow in the torso (learned
                    # pour-in, nodes n5-n6: every goal that held the constraints collided so).
                    sigma = _BRANCH_SIGMAS[(i // 2) % len(_BRANCH_SIGMAS)]
                    seed[cols] = np.clip(base[cols] + rng.normal(0.0, sigma, cols.size), lo, hi)
                else:
                    seed[cols] = rng.uniform(lo, hi)
                res = self.kin.ik(
                    chain, tip, root @ T[k], q_seed=seed, rng=int(rng.integers(2**31)), restarts=0
                )
                if not res.success:
                    break
                x[cols] = res.q[cols]
            else:
                if self._holds(x) and self.collision_free(x):
                    return x
        return None

    def _projector(self, active: NDArray[np.intp], rng: np.random.Generator) -> ConstraintProjector:
        """Projection onto the node's and the arcs' constraints moving the joints ``active``."""
        return ConstraintProjector(
            self.target,
            self.lower,
            self.upper,
            tol=self.tol,
            rng=rng,
            active=active,
            margin=self.margin,
            rgd_iter=self.rgd_iter,
            escape_iter=self.escape_iter,
        )

    def _holds(self, q: NDArray[np.float64]) -> bool:
        """Whether the node's and the arcs' constraints all hold at ``q`` ``(dof,)``."""
        return bool(
            self.target.satisfied(q[None], self.tol)[0]
            and all(a.satisfied(q[None], self.tol)[0] for a in self.arcs)
        )

    @with_single_blas_thread
    def aligned(
        self,
        q_start: ArrayLike,
        goals: ArrayLike,
        rng: np.random.Generator,
        *,
        limit: int = 4,
        same: float = 0.05,
    ) -> NDArray[np.float64]:
        """Goals re-solved on the start's arm branch: ``(k, dof)``, at most one per goal.

        Goal sampling finds tip poses on any IK branch (most of them 2-6 rad from the start
        on learned pour-in's pour nodes), and a constrained segment rarely reaches a goal on
        another branch: it must keep the hand and the held objects inside the arc's regions
        the whole way. A node's constraints on the tips and the bodies rigid with them hold
        at a goal's tip poses on any branch, so for each of the first ``limit`` goals the
        tips of the moving chains (those :meth:`sample` does not hold) are tracked straight
        from ``q_start`` to the goal's tip poses with the least joint motion
        (:func:`~pbd.planning.task_space_track`), and the end is projected onto the node and
        arc constraints. Where it collides (the start branch's elbow in a crate wall or the
        robot's torso at the goal pose), the arms' self-motion swings the elbow until it is
        free (:func:`~pbd.planning.null_space_walk`). Kept when every constraint holds and it
        is collision-free. A goal within ``same`` (rad, largest joint difference) of its
        re-solved version is on the start's branch already and gives none.

        Parameters
        ----------
        q_start : array_like, shape (dof,)
        goals : array_like, shape (n, dof)
        rng : numpy.random.Generator
            Directions of the self-motion.
        limit : int
        same : float
        """
        q_start = np.asarray(q_start, dtype=np.float64)
        goals = np.atleast_2d(np.asarray(goals, dtype=np.float64))
        none = np.zeros((0, q_start.size))
        held, _ = self._chain_roles(q_start)
        moving = [k for k in range(len(self.chains)) if k not in held]
        if not moving or limit < 1:
            return none
        idx = np.unique(np.concatenate([self._chain_cols[k] for k in moving]))
        tips = [self.tips[k] for k in moving]
        track = task_space_track(self.resolver, tips, idx, self.lower, self.upper, null_gain=0.0)
        projector = self._projector(idx, rng)

        def free(x: NDArray[np.float64]) -> bool:
            return self.collision_free is None or bool(self.collision_free(x))

        out = []
        for g in goals[:limit]:
            W = track(q_start, g)
            if np.abs(W[-1] - g).max() <= same:
                continue
            res = projector(W[-1])
            q = res.q
            if not (res.success and self._holds(q)):
                continue
            if not free(q):
                q = null_space_walk(
                    self.resolver,
                    tips,
                    idx,
                    self.lower,
                    self.upper,
                    q,
                    lambda x: free(x) and self._holds(x),
                    rng,
                )
                if q is None:
                    continue
            out.append(q)
        return np.stack(out) if out else none

    @with_single_blas_thread
    def sample(
        self,
        q_seed: ArrayLike,
        rng: np.random.Generator | int | None = 0,
        *,
        max_goals: int = 100,
        time_limit: float = 2.0,
        max_attempts: int | None = None,
        min_goals: int | None = None,
        min_goals_after: float = 0.5,
    ) -> GoalSet:
        """Sample up to ``max_goals`` goal configurations within ``time_limit`` seconds.

        ``q_seed`` ``(dof,)`` gives the joints outside the chain and the IK seed. With
        ``min_goals``, sampling also stops once the fraction ``min_goals_after`` of
        ``time_limit`` is spent and that many goals were found (reason ``"ok"``): a path
        planner mostly connects to the first goals it tries, and on learned nodes of 200 and
        more constraints an attempt costs 0.3-0.6 s.
        """
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        q_seed = np.asarray(q_seed, dtype=np.float64)
        self._q_seed = q_seed
        held, nudged = self._chain_roles(q_seed)
        self._held = held

        def joints(ks: Sequence[int]) -> NDArray[np.intp]:
            return np.unique(np.concatenate([self._chain_cols[k] for k in ks]))

        moving = [k for k in range(len(self.chains)) if k not in held]
        move_idx = joints(moving)
        # Every other attempt the nudged chains are not sampled: projection alone moves them
        # from the seed (goals next to it); in the others they are sampled like the rest.
        sampled = {
            keep: [k for k in moving if not (keep and k in nudged)] for keep in (False, True)
        }
        seed_idx = {keep: joints(ks) if ks else move_idx for keep, ks in sampled.items()}
        groups = {
            keep: [b for b in self._groups.values() if self._chain_of(b[0], q_seed) in ks]
            for keep, ks in sampled.items()
        }
        seed_projected = False
        # A held arm stays where it is: projection moves the others only, so that every goal
        # keeps it at the seed and the segment to the goal can leave it out.
        projector = self._projector(move_idx, rng)
        ids = [*self.node.ids, *(i for a in self.arcs for i in a.ids)]
        succ = dict.fromkeys(ids, 0)
        fail = dict.fromkeys(ids, 0)
        reached = dict.fromkeys(ids, 0)
        n_node = len(self.node.ids)
        goals: list[NDArray[np.float64]] = []
        t0 = time.perf_counter()
        attempts = 0
        n_sat = 0
        reason = "timeout"
        while time.perf_counter() - t0 < time_limit:
            if max_attempts is not None and attempts >= max_attempts:
                reason = "ok"
                break
            attempts += 1
            q = q_seed.copy()
            keep = bool(nudged) and attempts % 2 == 1
            if keep and not sampled[True]:
                # Nothing but nudged chains moves: the seed's projection is one goal.
                if seed_projected:
                    keep = False
                seed_projected = True
            chosen = []
            for bodies in groups[keep] if attempts > 1 or not self.project_seed else ():
                ps = self.pairs[bodies[int(rng.integers(len(bodies)))]]
                chosen.append(ps[int(rng.integers(len(ps)))])
            sidx = seed_idx[keep]
            if chosen and attempts % 4 == 0:
                # Every fourth attempt seeds IK from a random arm configuration: IK from the
                # current configuration keeps finding the same (possibly colliding) branch,
                # e.g. elbow down into a table.
                q[sidx] = rng.uniform(self.lower[sidx], self.upper[sidx])
            elif chosen and attempts % 4 == 2:
                # And every fourth from near it: random seeds put most goals on other IK
                # branches, 3-8 rad from the start (learned pour-in n5: 3 of 4 goals), which
                # a constrained segment cannot reach (it must keep the held objects on the
                # demonstrated way); a goal near the start is one the planner connects to.
                near = q_seed[sidx] + rng.normal(0.0, self.seed_spread, sidx.size)
                q[sidx] = np.clip(near, self.lower[sidx], self.upper[sidx])
            if chosen:
                for pair in self._order(chosen):
                    T = self._body_pose(pair, q, rng)
                    q = self._ik(T, pair.frame, q, int(rng.integers(2**31)))
            elif not (keep and not sampled[True]) and (attempts > 1 or not self.project_seed):
                q[sidx] = rng.uniform(self.lower[sidx], self.upper[sidx])
            pre = self.node.violations(q[None], self.tol)[0] if chosen else None
            res = projector(q)
            q = res.q
            oks = [self.node.violations(q[None], self.tol)[0]]
            oks += [a.violations(q[None], self.tol)[0] for a in self.arcs]
            viol = np.concatenate(oks)
            for k, (cid, v) in enumerate(zip(ids, viol, strict=True)):
                if v:
                    fail[cid] += 1
                else:
                    succ[cid] += 1
                if not v or (pre is not None and k < n_node and not pre[k]):
                    reached[cid] += 1
            if viol.any():
                continue
            n_sat += 1
            if self.collision_free is not None and not self.collision_free(q):
                q = self._other_branch(q, rng)
                if q is None:
                    continue
            goals.append(q)
            if len(goals) >= max_goals:
                reason = "max_goals"
                break
            if (
                min_goals is not None
                and len(goals) >= min_goals
                and time.perf_counter() - t0 >= min_goals_after * time_limit
            ):
                reason = "ok"
                break
        stats = MappingProxyType({cid: ConstraintStats(succ[cid], fail[cid]) for cid in ids})
        G = np.stack(goals) if goals else np.zeros((0, q_seed.size))
        if not goals:
            reason = "empty_goal_set"
        return GoalSet(
            G,
            attempts,
            time.perf_counter() - t0,
            stats,
            reason,
            n_sat,
            MappingProxyType(reached),
        )
