"""Reachability of demonstrated wrist poses by a robot (thesis §3.4.2, §5.2; pbd issue 6).

A preliminary model can only be planned in its demonstrated scene when every subgoal wrist
pose of the demonstration can be taken by the robot's wrist-correspondence frame
``<side>/human_wrist`` (the frame that planning places at demonstrated human wrist poses,
:func:`~pbd.planning.map_to_robot`). :func:`wrist_reachability` answers, pose by pose, whether
the arm chain of one side reaches a sequence of world wrist poses (inverse kinematics in the
robot base frame) and whether it does so without collisions; :func:`demo_reachability` samples
the active interval of each hand of a synthetic demonstration (plus every subgoal pause) and
labels the samples by phase, so that teacher scripts and scenes can be designed for the robot.

Collisions counted are those of the links the side's arm chain moves (arm, wrist, hand) with
each other, with the fixed robot links (base, torso) and with the scene instances the hand
does not hold at that time. The other arms are not at their demonstrated poses and are not
counted; the robot hand keeps its start posture.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.planning._graph import PlanContext
from pbd.planning._robot_plan import SceneCollision, free_start
from pbd.planning._state import FrameResolver
from pbd.spatial import invert_transform, slerp, transform_from_pq
from pbd.world import Robot, Scene

__all__ = ["WristReach", "demo_reachability", "wrist_reachability"]


@dataclass(frozen=True, eq=False)
class WristReach:
    """Per-sample reachability of one side's demonstrated wrist poses.

    Attributes
    ----------
    side : str
        The robot arm (``"left"`` / ``"right"``).
    times : ndarray, shape (n,)
        Sample times, s.
    reachable : ndarray of bool, shape (n,)
        Inverse kinematics of ``<side>/human_wrist`` succeeded (1 mm, 0.5°).
    free : ndarray of bool, shape (n,)
        Reachable by a collision-free configuration (implies ``reachable``).
    phases : ndarray of str, shape (n,)
        Phase containing the sample, ``"pause"`` or ``"rest"`` (``""`` without a labelling).
    subgoals : ndarray of str, shape (n,)
        For the subgoal samples (pause midpoints) the name of the phase the pause follows,
        else ``""``.
    q : ndarray, shape (n, dof)
        The configuration found (the last attempt's if none reached the pose), rad.
    collisions : tuple of tuple of (str, str), length n
        For reachable samples that are not free, the colliding body pairs of the first
        configuration found (``q``); ``()`` otherwise.
    """

    side: str
    times: NDArray[np.float64]
    reachable: NDArray[np.bool_]
    free: NDArray[np.bool_]
    phases: NDArray[np.str_]
    subgoals: NDArray[np.str_]
    q: NDArray[np.float64]
    collisions: tuple[tuple[tuple[str, str], ...], ...] = ()

    @property
    def is_subgoal(self) -> NDArray[np.bool_]:
        """``(n,)`` bool: the sample is a subgoal pose (a pause midpoint)."""
        return self.subgoals != ""


def _moved_links(robot: Robot, resolver: FrameResolver, links: Sequence[str], side: str) -> list:
    """Links with geometry whose pose depends on the arm chain of ``side``."""
    cols = np.asarray(robot.arms[side], dtype=np.intp)
    Q = np.repeat(robot.home[None], 2, axis=0)
    Q[1, cols] += 0.3
    P = resolver.poses(list(links), Q)
    return [ln for k, ln in enumerate(links) if not np.allclose(P[0, k], P[1, k], atol=1e-9)]


def _start_configuration(robot: Robot, scene: Scene) -> NDArray[np.float64]:
    q = robot.home.copy()
    jidx = {j: i for i, j in enumerate(robot.joint_names)}
    for j, v in scene.robot.configuration.items():
        if j in jidx:
            q[jidx[j]] = v
    return q


def wrist_reachability(
    robot: Robot,
    scene: Scene,
    side: str,
    times: ArrayLike,
    T_world_wrist: ArrayLike,
    *,
    phase_of: Callable[[float], str] | None = None,
    seed: int = 0,
    restarts: int = 10,
    collision: bool = True,
    object_poses: Mapping[str, ArrayLike] | None = None,
    ignore: Sequence[Collection[str]] | None = None,
    subgoals: Sequence[str] | None = None,
) -> WristReach:
    """Whether ``side``'s ``human_wrist`` frame reaches each wrist pose, collision-free.

    Poses are solved in order: the first attempt is seeded from the previous solution (the
    start configuration for the first pose), then up to ``restarts`` attempts from uniform
    random configurations of the arm chain until one is collision-free.

    Parameters
    ----------
    robot : Robot
    scene : Scene
        The (sampled) scene; ``scene.robot.T_world_base`` is the robot base pose.
    side : str
        An arm of ``robot``.
    times : array_like, shape (n,)
        Sample times, s.
    T_world_wrist : array_like, shape (n, 4, 4)
        Demonstrated human wrist poses in the world frame (m).
    phase_of : callable ``float -> str``, optional
        Phase label of a time (default ``""``).
    seed : int
        Seed of the random restarts (the result is deterministic for a seed).
    restarts : int
        Random restarts per pose after the seeded attempt.
    collision : bool
        Check collisions (else ``free == reachable``).
    object_poses : mapping str -> array_like (n, 4, 4), optional
        World poses of scene instances at ``times`` (default: their scene poses).
    ignore : sequence of collection of str, optional
        Per sample, instances the hand holds or touches (their collisions are not counted).
    subgoals : sequence of str, optional
        Per sample, the subgoal label (``""``: not a subgoal).

    Returns
    -------
    WristReach

    Raises
    ------
    ValueError
        If the shapes disagree or ``side`` is not an arm of ``robot``.
    """
    t = np.asarray(times, dtype=np.float64)
    T = np.asarray(T_world_wrist, dtype=np.float64)
    if t.ndim != 1:
        raise ValueError(f"times must have shape (n,), got {t.shape}")
    n = t.shape[0]
    if T.shape != (n, 4, 4):
        raise ValueError(f"T_world_wrist must have shape ({n}, 4, 4), got {T.shape}")
    if side not in robot.arms:
        raise ValueError(f"robot {robot.name!r} has no arm {side!r} (arms: {tuple(robot.arms)})")
    if ignore is not None and len(ignore) != n:
        raise ValueError(f"ignore must have {n} entries, got {len(ignore)}")
    if subgoals is not None and len(subgoals) != n:
        raise ValueError(f"subgoals must have {n} entries, got {len(subgoals)}")
    poses_t: dict[str, NDArray[np.float64]] = {}
    for inst, P in (object_poses or {}).items():
        P = np.asarray(P, dtype=np.float64)
        if P.shape != (n, 4, 4):
            raise ValueError(f"object_poses[{inst!r}] must have shape ({n}, 4, 4), got {P.shape}")
        poses_t[inst] = P

    kin = robot.kinematics()
    resolver = FrameResolver(kin, scene.frame_tree(), T_w_root=scene.robot.T_world_base)
    frame = f"{side}/human_wrist"
    T_base_world = invert_transform(scene.robot.T_world_base)
    cols = np.asarray(robot.arms[side], dtype=np.intp)
    lo, hi = robot.lower[cols], robot.upper[cols]
    rng = np.random.default_rng(seed)

    collide: Callable[[NDArray[np.float64], int, bool], list] | None = None
    q0 = _start_configuration(robot, scene)
    if collision:
        coll = SceneCollision(robot, scene, resolver)
        world = coll.world
        moved = _moved_links(robot, resolver, coll.links, side)
        arms = {ln for s in robot.arms for ln in _moved_links(robot, resolver, coll.links, s)}
        # The other arms are not at their demonstrated poses: only the fixed robot links
        # (base, torso) and the scene are obstacles of this arm.
        others = [b for b in world.bodies if b not in arms]
        instances = set(coll.instances)
        # The start configuration: collision-free if possible (the adero home pose reaches
        # into the table of the tabletop scenes), like the plan stage's.
        q0 = free_start(robot, q0, coll.checker(PlanContext(resolver, {}, {})), seed)
        moved_pairs = [(a, b) for k, a in enumerate(moved) for b in moved[k + 1 :]]
        P0 = resolver.poses(coll.links, q0[None])[0]
        static = {ln: P0[k] for k, ln in enumerate(coll.links) if ln not in moved}

        def _collide(q: NDArray[np.float64], i: int, first: bool) -> list:
            """Colliding pairs of ``q`` at sample ``i`` (at most one if ``first``)."""
            skip = set(ignore[i]) if ignore is not None else set()
            poses = dict(static)
            poses |= {o: coll.rest[o] for o in instances}
            poses |= {o: P[i] for o, P in poses_t.items() if o in instances}
            P = resolver.poses(moved, q[None])[0]
            poses |= {ln: P[k] for k, ln in enumerate(moved)}
            world.set_poses(poses)
            pairs = moved_pairs + [(a, b) for a in moved for b in others if b not in skip]
            if first:
                return [True] if world.in_collision(pairs) else []
            return world.colliding_pairs(pairs)

        collide = _collide

    reachable = np.zeros(n, dtype=bool)
    free = np.zeros(n, dtype=bool)
    Qout = np.repeat(q0[None], n, axis=0)
    q_prev = q0
    hits: list[tuple[tuple[str, str], ...]] = [()] * n
    for i in range(n):
        target = T_base_world @ T[i]
        q_found = None
        for k in range(restarts + 1):
            q_seed = q_prev.copy()
            if k > 0:
                q_seed[cols] = rng.uniform(lo, hi)
            res = kin.ik(side, frame, target, q_seed=q_seed, rng=rng, restarts=0)
            Qout[i] = res.q
            if not res.success:
                continue
            reachable[i] = True
            if q_found is None:
                q_found = res.q
            if collide is None or not collide(res.q, i, True):
                free[i] = True
                q_found = res.q
                break
        if q_found is not None:
            Qout[i] = q_found
            q_prev = q_found
            if collide is not None and not free[i]:
                hits[i] = tuple(tuple(p) for p in collide(q_found, i, False))
    labels = np.array([phase_of(float(x)) if phase_of else "" for x in t], dtype=np.str_)
    sg = np.array(list(subgoals) if subgoals is not None else [""] * n, dtype=np.str_)
    return WristReach(side, t, reachable, free, labels.reshape(n), sg.reshape(n), Qout, tuple(hits))


def _interp_poses(
    times: NDArray[np.float64], p: NDArray[np.float64], quat: NDArray[np.float64], query
) -> NDArray[np.float64]:
    """World poses ``(m, 4, 4)`` of a pose stream at ``query`` (linear / slerp)."""
    pos = np.stack([np.interp(query, times, p[:, k]) for k in range(3)], axis=1)
    return transform_from_pq(pos, slerp(times, quat, query))


def _label(gt: Mapping[str, Any], side: str) -> Callable[[float], str]:
    phases = gt["phases"]
    own = [ph for ph in phases if ph["hand"] == side]

    def phase_of(x: float) -> str:
        for group in (own, phases):
            for ph in group:
                a, b = ph["t"]
                if a - 1e-9 <= x <= b + 1e-9:
                    return str(ph["name"])
        if any(a <= x <= b for a, b in gt["pauses"]):
            return "pause"
        return "rest"

    return phase_of


def demo_reachability(
    demo: Any,
    robot: Robot,
    *,
    step: float = 0.1,
    subgoals_only: bool = False,
    seed: int = 0,
    restarts: int = 10,
    collision: bool = True,
) -> dict[str, WristReach]:
    """Reachability of the demonstrated wrist poses of every active hand of ``demo``.

    Each hand is active from the start of its first phase to the end of its last (hands
    without phases are skipped). The active interval is sampled every ``step`` s, and the
    midpoint of every pause (subgoal) inside it is always added. Wrist poses are interpolated
    from the demo's tracker stream, object poses from its vision stream; the objects a hand
    holds are ignored in its collision check from the start of the phase in which the hold
    begins to the end of the phase in which it ends.

    Parameters
    ----------
    demo : pbd.teacher.Demo
        A synthetic demonstration (its ``ground_truth`` gives phases, pauses and holds).
    robot : Robot
    step : float
        Sampling period, s (> 0).
    subgoals_only : bool
        Check only the pause midpoints.
    seed, restarts, collision
        As for :func:`wrist_reachability`.

    Returns
    -------
    dict of str -> WristReach
    """
    if not step > 0:
        raise ValueError(f"step must be > 0 s, got {step!r}")
    gt = demo.ground_truth
    scene = demo.scene
    phases = gt["phases"]
    pauses = [(float(a), float(b)) for a, b in gt["pauses"]]
    rest = [(float(a), float(b)) for a, b in gt.get("rest", [])]
    out = {}
    for side in robot.arms:
        own = [ph for ph in phases if ph["hand"] == side]
        if not own or side not in demo.wrist:
            continue
        t0 = min(float(ph["t"][0]) for ph in own)
        t1 = max(float(ph["t"][1]) for ph in own)
        mids = {
            0.5 * (a + b): _pause_after(phases, a) for a, b in pauses if t0 <= 0.5 * (a + b) <= t1
        }
        ts = [] if subgoals_only else np.arange(t0, t1 + 1e-9, step).tolist()
        ts = [x for x in ts if not any(a < x < b for a, b in rest)]
        times = np.array(sorted(set(ts) | set(mids)), dtype=np.float64)
        if times.size == 0:
            continue
        tw, pw, qw = demo.wrist[side]
        T = _interp_poses(tw, pw, qw, times)
        obj = {
            inst: _interp_poses(demo.vision_times, p, q, times)
            for inst, (p, q) in demo.objects.items()
            if inst in scene.names
        }
        windows = [_hold_window(phases, o, a, b) for o, a, b in gt["holds"].get(side, [])]
        ignore = [{o for o, a, b in windows if a <= x <= b} for x in times.tolist()]
        out[side] = wrist_reachability(
            robot,
            scene,
            side,
            times,
            T,
            phase_of=_label(gt, side),
            seed=seed,
            restarts=restarts,
            collision=collision,
            object_poses=obj,
            ignore=ignore,
            subgoals=[mids.get(x, "") for x in times.tolist()],
        )
    return out


def _pause_after(phases: Sequence[Mapping[str, Any]], a: float) -> str:
    """Name of the phase that ends where the pause starting at ``a`` s starts."""
    best = min(phases, key=lambda ph: abs(float(ph["t"][1]) - a), default=None)
    return str(best["name"]) if best is not None else "pause"


def _hold_window(
    phases: Sequence[Mapping[str, Any]], obj: str, a: float, b: float
) -> tuple[str, float, float]:
    """The hold ``[a, b]`` widened to the phases it starts and ends in (closing, opening)."""
    a0, b0 = float(a), float(b)
    for ph in phases:
        pa, pb = (float(x) for x in ph["t"])
        if pa <= a0 <= pb:
            a0 = min(a0, pa)
        if pa <= float(b) <= pb:
            b0 = max(b0, pb)
    return obj, a0, b0
