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
   sample with a random twist about it.
3. The body pose becomes a target for the arm tip (the body's offset from the tip at the seed
   configuration; rigid for frames on the tip link and objects attached to it) and inverse
   kinematics solves the arm chain, seeded with the previous result (so several pairs
   accumulate into one configuration); every other attempt starts from a random arm
   configuration instead of the current one, so that other IK branches are found too.
4. The configuration is projected onto all node constraints (:class:`ConstraintProjector`);
   it is accepted when the node constraints and the incoming/outgoing arc constraints hold and
   it is collision-free.

Bodies with position constraints only are placed at a sampled position with their orientation
at the seed configuration. Nodes without position constraints, and attempts after IK
failures, fall back to a random configuration of the chain that is then projected (the RGD goal
sampling of [10] in the thesis).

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

from pbd.constraints import (
    Constraint,
    DirectionConstraint,
    OrientationConstraint,
    PositionConstraint,
)
from pbd.planning._compiled import CompiledConstraints
from pbd.planning._projection import ConstraintProjector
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
    """

    goals: NDArray[np.float64]
    attempts: int
    time: float
    statistics: Mapping[str, ConstraintStats] = field(default_factory=dict)
    reason: str = "ok"
    satisfied: int = 0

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


class GoalSampler:
    """Sample goal configurations of a node (§3.4.2).

    Parameters
    ----------
    node : CompiledConstraints
        The node's constraints (projected onto and required).
    arcs : sequence of CompiledConstraints
        Incoming and outgoing arc constraints (required at the goal, not projected).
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
        self.resolver = node.resolver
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
        # Only bodies that move with the robot can be placed by IK.
        self.pairs = {f: ps for f, ps in pairs.items() if self.resolver.depends_on_q(f)}

    def _order(self, chosen: list[SamplingPair]) -> list[SamplingPair]:
        # Fixed references first (§3.4.2: frame dependency order).
        def moving(p: SamplingPair) -> bool:
            refs = (p.position.e2, p.position.e3) + ((p.rotation.e3,) if p.rotation else ())
            return any(self.resolver.depends_on_q(f) for f in refs)

        return sorted(chosen, key=moving)

    def _body_pose(
        self, pair: SamplingPair, q: NDArray[np.float64], rng: np.random.Generator
    ) -> NDArray[np.float64]:
        """A random world pose ``(4, 4)`` of the pair's body obeying both constraints."""
        p, r = pair.position, pair.rotation
        if r is None:
            P = self.resolver.poses([p.e2, p.e3], q[None])[0]
            T = np.eye(4)
            T[:3, 3] = p.inverse(p.sample_values(1, rng), P[0][None], P[1][None])[0]
            seed = q if self._q_seed is None else self._q_seed
            T[:3, :3] = self.resolver.poses([pair.frame], seed[None])[0, 0, :3, :3]
            return T
        P = self.resolver.poses([p.e2, p.e3, r.e2, r.e3], q[None])[0]
        T = np.eye(4)
        T[:3, 3] = p.inverse(p.sample_values(1, rng), P[0][None], P[1][None])[0]
        v = r.sample_values(1, rng)
        if isinstance(r, DirectionConstraint):
            twist = rng.uniform(-np.pi, np.pi)
            T[:3, :3] = r.inverse_rotation(v, P[2][None], P[3][None], twist)[0]
        else:
            T[:3, :3] = r.inverse(v, P[2][None], P[3][None])[0]
        return T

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

    def sample(
        self,
        q_seed: ArrayLike,
        rng: np.random.Generator | int | None = 0,
        *,
        max_goals: int = 100,
        time_limit: float = 2.0,
        max_attempts: int | None = None,
    ) -> GoalSet:
        """Sample up to ``max_goals`` goal configurations within ``time_limit`` seconds.

        ``q_seed`` ``(dof,)`` gives the joints outside the chain and the IK seed.
        """
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        q_seed = np.asarray(q_seed, dtype=np.float64)
        self._q_seed = q_seed
        projector = ConstraintProjector(
            self.node, self.lower, self.upper, tol=self.tol, rng=rng, active=self.chain_idx
        )
        ids = [*self.node.ids, *(i for a in self.arcs for i in a.ids)]
        succ = dict.fromkeys(ids, 0)
        fail = dict.fromkeys(ids, 0)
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
            chosen = [ps[rng.integers(len(ps))] for ps in self.pairs.values()]
            if chosen and attempts % 2 == 0:
                # Every other attempt seeds IK from a random arm configuration: IK from the
                # current configuration keeps finding the same (possibly colliding) branch,
                # e.g. elbow down into a table.
                q[self.chain_idx] = rng.uniform(
                    self.lower[self.chain_idx], self.upper[self.chain_idx]
                )
            if chosen:
                for pair in self._order(chosen):
                    T = self._body_pose(pair, q, rng)
                    q = self._ik(T, pair.frame, q, int(rng.integers(2**31)))
            else:
                q[self.chain_idx] = rng.uniform(
                    self.lower[self.chain_idx], self.upper[self.chain_idx]
                )
            res = projector(q)
            q = res.q
            oks = [self.node.violations(q[None], self.tol)[0]]
            oks += [a.violations(q[None], self.tol)[0] for a in self.arcs]
            viol = np.concatenate(oks)
            for cid, v in zip(ids, viol, strict=True):
                if v:
                    fail[cid] += 1
                else:
                    succ[cid] += 1
            if viol.any():
                continue
            n_sat += 1
            if self.collision_free is not None and not self.collision_free(q):
                continue
            goals.append(q)
            if len(goals) >= max_goals:
                reason = "max_goals"
                break
        stats = MappingProxyType({cid: ConstraintStats(succ[cid], fail[cid]) for cid in ids})
        G = np.stack(goals) if goals else np.zeros((0, q_seed.size))
        if not goals:
            reason = "empty_goal_set"
        return GoalSet(G, attempts, time.perf_counter() - t0, stats, reason, n_sat)
