"""Which constraints of a learned model a robot can plan, and its grasps (thesis §4.3, §5.2).

A strategy graph learned from human demonstrations names human frames: ``<side>/wrist``,
``<side>/palm``, fingertips ``<side>/<finger>.tip``, force frames, contact frames and
configuration constraints on human finger joints. :func:`map_to_robot` keeps what a robot can
plan directly and reports the rest:

* Pose constraints (position, orientation, direction) whose frames are ``world``, object frames
  ``<inst>/<frame>``, start frames ``start@<node>/<frame>`` of such frames, or the human
  ``<side>/wrist`` / ``<side>/palm`` frames are **planned**. Wrist constraints are the ones the
  planner uses (the deduce rules put e1 on the wrist).
* **Wrist correspondence** (the geometric part of the §4.3 correspondence): the robot hand is
  not the teacher's hand (adero's is 1.5x human size), so the robot wrist at a demonstrated
  human-wrist pose puts the bigger palm and fingers into the object. A robot with a frame
  ``<side>/human_wrist`` on its wrist link (added by :func:`pbd.world.load_robot` to
  anthropomorphic hands) gets the human ``<side>/wrist`` constraints on that frame instead,
  also inside start frames (``start@n/<side>/wrist`` -> ``start@n/<side>/human_wrist``). The
  frame is where a human wrist (:class:`pbd.world.HumanHand`) has the same **grasp centre** as
  the robot hand: the mean of the palm centre and the thumb, index and middle fingertips, both
  hands in the power-grasp prototype posture, wrist axes shared (``pbd.world._robots``). For
  adero the human wrist sits 33 mm towards the fingertips, 12 mm radial and 32 mm palmar of the
  robot wrist: a human-wrist pose puts the robot wrist that far back and away from the object.
  A robot without the frame (albert's Barrett hand, the PR2 gripper) maps the wrist by name.
  The palm maps by name (``<side>/palm``; the hand-written robot models use it). What the
  correspondence does not make feasible is left to the relax stage's region enlargement
  (§4.3, a later stage). :attr:`RobotMapping.frame_map` lists the renamed frames.
* **Resting hands** (the start part of the correspondence): a demonstration starts with the
  teacher's hands at rest, and a hand that waits while the other one works keeps resting where
  the teacher's arm hangs — for adero often inside its own torso or out of its arm's reach.
  :func:`rest_phases` finds, per hand, the arcs and nodes from the source on in which the
  hand rests (its world position in the arc stays within :data:`REST_TOLERANCE` of its goal
  node's region); their pose constraints on that wrist are deferred with reason :data:`REST`
  and the planner leaves the arm where it starts (a level moves only the arms its constraints
  involve, :class:`pbd.planning.GraphPlanner`): the teacher's rest pose corresponds to the
  robot's start configuration.
* Fingertip, force, moment, contact-distance/-direction constraints and configuration
  constraints on human joints are **deferred to relax (§4.3)**: removed from the planned graph
  and listed in :attr:`RobotMapping.deferred` with the reason, never silently dropped.
* Collision constraints (two bodies apart) are enforced by the planner's collision checker and
  listed as deferred with that reason; temporal constraints are listed too (the plan is timed
  by a joint speed limit).
* Grasp-quality constraints mark **Pick goals** (§4.2.3): the object is grasped by that side's
  hand when the node is reached and attached to the hand's palm for the following segments,
  until a later **Place goal** — the first later node with a configuration (preshape)
  constraint of that hand and no grasp quality of the object. They are evaluated after
  planning by closing the robot hand (:class:`pbd.world.close_hand`, :func:`grasp_quality`),
  see :func:`pbd.planning.robot_grasp_quality`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from pbd._errors import PbdError
from pbd.constraints import (
    CollisionConstraint,
    ConfigurationConstraint,
    Constraint,
    DirectionConstraint,
    GraspQualityConstraint,
    OrientationConstraint,
    PositionConstraint,
    TemporalConstraint,
)
from pbd.graph import StrategyGraph
from pbd.world import Robot
from pbd.world._robots import HUMAN_WRIST

__all__ = ["DeferredConstraint", "GraspEvent", "RobotMapping", "map_to_robot", "rest_phases"]

#: Human frames that map onto robot frames (§4.3): by name, or the wrist through the
#: correspondence frame :data:`HUMAN_WRIST`.
MAPPED_HAND_FRAMES = ("wrist", "palm")

#: A hand rests in an arc when every world position of its wrist in the arc's region lies
#: within this distance (m) of the region of the arc's goal node (a moving hand's arc region
#: holds the positions it left, as far from the goal region as the hand travelled).
REST_TOLERANCE = 0.02
REST_SAMPLES = 256
REST = "the teacher's hand rests (§4.3): the robot's arm holds its start configuration"

_POSE = (PositionConstraint, OrientationConstraint, DirectionConstraint)

RELAX = "deferred to relax (§4.3)"


@dataclass(frozen=True)
class DeferredConstraint:
    """A model constraint the planner does not plan with.

    Attributes
    ----------
    id : str
    owner : str
        Node id or arc id ``a->b``.
    kind : str
        Constraint type.
    reason : str
    """

    id: str
    owner: str
    kind: str
    reason: str


@dataclass(frozen=True)
class GraspEvent:
    """An object grasped at a Pick node (``pick``) and released at a Place node (``place``,
    None: held to the end) by ``side``'s hand, attached to robot frame ``frame``."""

    object: str
    side: str
    frame: str
    pick: str
    place: str | None
    quality: GraspQualityConstraint


@dataclass(frozen=True, eq=False)
class RobotMapping:
    """Result of :func:`map_to_robot`.

    Attributes
    ----------
    graph : StrategyGraph
        The model with only the plannable constraints.
    deferred : tuple of DeferredConstraint
    sides : tuple of str
        Arms whose hand the planned constraints (or a grasp) refer to.
    grasps : tuple of GraspEvent
    start_frames : mapping str -> (node, frame)
        Start frame id -> the node at which it is frozen and the frame it copies (robot frame
        names, after the wrist correspondence).
    frame_map : mapping str -> str
        Model frame -> the robot frame its planned constraints use, for the renamed ones
        (``right/wrist`` -> ``right/human_wrist``).
    """

    graph: StrategyGraph
    deferred: tuple[DeferredConstraint, ...]
    sides: tuple[str, ...]
    grasps: tuple[GraspEvent, ...]
    start_frames: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    frame_map: Mapping[str, str] = field(default_factory=dict)

    def deferred_summary(self) -> dict[str, object]:
        """``{"count": int, "by_reason": {reason: count}, "constraints": [...]}`` for reports."""
        by: dict[str, int] = {}
        for d in self.deferred:
            by[d.reason] = by.get(d.reason, 0) + 1
        return {
            "count": len(self.deferred),
            "by_reason": by,
            "constraints": [
                {"id": d.id, "owner": d.owner, "type": d.kind, "reason": d.reason}
                for d in self.deferred
            ],
        }


def _world_position(cs, frame: str) -> PositionConstraint | None:  # noqa: ANN001
    return next(
        (
            c
            for c in cs
            if isinstance(c, PositionConstraint) and c.frames == (frame, "world", "world")
        ),
        None,
    )


def rest_phases(graph: StrategyGraph, sides: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """Per side, the arcs and nodes from the source on in which the teacher's hand rests.

    A hand rests in arc ``a -> b`` when the world positions of its ``<side>/wrist`` in the arc's
    region (``REST_SAMPLES`` seeded samples) all lie within :data:`REST_TOLERANCE` of node
    ``b``'s region; the phase ends at the first arc in which it moves (or that has no such
    constraints). Returns ``{side: (arc id, node id, ...)}`` (empty when the hand moves at once
    or the graph is not linear).
    """
    try:
        order = graph.topological_order() if graph.is_linear() else []
    except PbdError:
        order = []
    arcs = {(a.from_node, a.to_node): a for a in graph.arcs}
    out: dict[str, tuple[str, ...]] = {}
    for side in sides:
        wrist = f"{side}/wrist"
        owners: list[str] = []
        for a, b in zip(order, order[1:], strict=False):
            arc = arcs.get((a, b))
            ca = _world_position(arc.constraints, wrist) if arc else None
            cn = _world_position(graph.node(b).constraints, wrist)
            if ca is None or cn is None:
                break
            v = ca.sample_values(REST_SAMPLES, np.random.default_rng(0))
            if float(np.max(cn.distance_of_values(v))) > REST_TOLERANCE:
                break
            owners += [arc.id, b]  # type: ignore[union-attr]
        out[side] = tuple(owners)
    return out


def _start_of(frame: str) -> tuple[str, str] | None:
    if not frame.startswith("start@") or "/" not in frame:
        return None
    node, of = frame[len("start@") :].split("/", 1)
    return node, of


def map_to_robot(graph: StrategyGraph, robot: Robot) -> RobotMapping:
    """Split ``graph``'s constraints into planned and deferred ones for ``robot`` (module doc).

    Parameters
    ----------
    graph : StrategyGraph
        A linear model (human or robot frames).
    robot : Robot
        Provides the ``<side>/wrist``, ``<side>/palm`` frames and the arms.

    Returns
    -------
    RobotMapping
    """
    kinds = {f.id: f.kind for f in graph.frames}
    hand_frames = {f"{s}/{n}" for s in robot.arms for n in MAPPED_HAND_FRAMES} & set(robot.frames)

    def frame_ok(f: str) -> bool:
        st = _start_of(f)
        if st is not None:
            return frame_ok(st[1])
        if f == "world" or f in hand_frames:
            return True
        # Object frames (not human, force or contact frames of the model).
        return kinds.get(f, "object") == "object" and f.split("/", 1)[0] in kinds

    # Human wrists go onto the wrist-correspondence frames (frames declared "robot" stay).
    corr = {
        f"{s}/wrist": f"{s}/{HUMAN_WRIST}"
        for s in robot.arms
        if f"{s}/{HUMAN_WRIST}" in robot.frames and kinds.get(f"{s}/wrist", "human") == "human"
    }

    def rename(f: str) -> str:
        st = _start_of(f)
        if st is not None:
            return f"start@{st[0]}/{corr[st[1]]}" if st[1] in corr else f
        return corr.get(f, f)

    human_sides = [s for s in robot.arms if kinds.get(f"{s}/wrist", "human") == "human"]
    phases = rest_phases(graph, human_sides)
    resting = {(side, owner) for side, owners in phases.items() for owner in owners}
    frame_map: dict[str, str] = {}
    deferred: list[DeferredConstraint] = []
    quality: list[tuple[str, GraspQualityConstraint]] = []
    sides: set[str] = set()
    owners = {id(c): n.id for n in graph.nodes for c in n.constraints}
    owners |= {id(c): a.id for a in graph.arcs for c in a.constraints}

    def keep(c: Constraint) -> bool:
        owner = owners.get(id(c), "?")

        def defer(reason: str) -> bool:
            deferred.append(DeferredConstraint(c.id, owner, c.kind, reason))
            return False

        if isinstance(c, _POSE):
            hands = {(_start_of(f) or (None, f))[1] for f in c.frames}
            if any((s, owner) in resting and f"{s}/wrist" in hands for s in robot.arms):
                return defer(REST)
            bad = [f for f in c.frames if not frame_ok(f)]
            if bad:
                kind = kinds.get(_start_of(bad[0])[1] if _start_of(bad[0]) else bad[0], "human")
                return defer(f"{RELAX}: {kind} frame without a robot counterpart")
            for f in c.frames:
                st = _start_of(f)
                g = st[1] if st else f
                if g in hand_frames:
                    sides.add(g.split("/", 1)[0])
                if rename(f) != f:
                    frame_map[f] = rename(f)
            return True
        if isinstance(c, GraspQualityConstraint):
            quality.append((owner, c))
            return defer("checked at the Pick goal by closing the robot hand")
        if isinstance(c, TemporalConstraint):
            return defer("timing: the plan is timed by joint speed, not by the model")
        if isinstance(c, CollisionConstraint):
            return defer("enforced by the planner's collision checker")
        if isinstance(c, ConfigurationConstraint):
            return defer(f"{RELAX}: configuration of human joints")
        return defer(f"{RELAX}: {c.kind} constraint")

    def mapped(c: Constraint) -> Constraint:
        frames = tuple(rename(f) for f in c.frames)
        return c if frames == c.frames else replace(c, frames=frames)

    planned = [(n.id, tuple(mapped(c) for c in n.constraints if keep(c))) for n in graph.nodes]
    planned_arcs = [(a.id, tuple(mapped(c) for c in a.constraints if keep(c))) for a in graph.arcs]
    node_map = dict(planned)
    arc_map = dict(planned_arcs)
    g2 = replace(
        graph,
        nodes=tuple(replace(n, constraints=node_map[n.id]) for n in graph.nodes),
        arcs=tuple(replace(a, constraints=arc_map[a.id]) for a in graph.arcs),
    )
    order = list(graph.topological_order())
    pos = {nid: i for i, nid in enumerate(order)}
    grasps: list[GraspEvent] = []
    seen: set[tuple[str, str]] = set()
    for owner, q in sorted(quality, key=lambda oq: pos.get(oq[0], 0)):
        obj, side = q.frames[0], q.hand
        if (obj, side) in seen or owner not in pos:
            continue
        seen.add((obj, side))
        place = None
        for nid in order[pos[owner] + 1 :]:
            node = graph.node(nid)
            holds = any(
                isinstance(c, GraspQualityConstraint) and c.frames[0] == obj
                for c in node.constraints
            )
            preshape = any(
                isinstance(c, ConfigurationConstraint) and c.frames and c.frames[0] == side
                for c in node.constraints
            )
            if preshape and not holds:
                place = nid
                break
        frame = f"{side}/palm" if f"{side}/palm" in robot.frames else robot.arm_tips[side]
        grasps.append(GraspEvent(obj, side, frame, owner, place, q))
        sides.add(side)
    starts = {
        rename(f.id): (f.node, rename(f.of))
        for f in graph.frames
        if f.kind == "start" and f.node is not None and f.of is not None
    }
    return RobotMapping(
        g2,
        tuple(deferred),
        tuple(s for s in robot.arms if s in sides),
        tuple(grasps),
        MappingProxyType(starts),
        MappingProxyType(frame_map),
    )
