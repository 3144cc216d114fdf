"""Which constraints of a learned model a robot can plan, and its grasps (thesis §4.3, §5.2).

A strategy graph learned from human demonstrations names human frames: ``<side>/wrist``,
``<side>/palm``, fingertips ``<side>/<finger>.tip``, force frames, contact frames and
configuration constraints on human finger joints. :func:`map_to_robot` keeps what a robot with
frames of the same names can plan directly and reports the rest:

* Pose constraints (position, orientation, direction) whose frames are ``world``, object frames
  ``<inst>/<frame>``, start frames ``start@<node>/<frame>`` of such frames, or the robot's
  ``<side>/wrist`` / ``<side>/palm`` frames are **planned**: the human wrist (palm) maps by
  name to the robot frame of the same name. The offset between a human wrist and a robot
  wrist holding the same object (different hand sizes and kinematics) is *not* corrected here;
  that is the job of the correspondence / relax stage (§4.3, a later stage). Wrist constraints
  are the ones the planner uses.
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

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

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

__all__ = ["DeferredConstraint", "GraspEvent", "RobotMapping", "map_to_robot"]

#: Human frames that map by name onto robot frames (§4.3).
MAPPED_HAND_FRAMES = ("wrist", "palm")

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
        Start frame id -> the node at which it is frozen and the frame it copies.
    """

    graph: StrategyGraph
    deferred: tuple[DeferredConstraint, ...]
    sides: tuple[str, ...]
    grasps: tuple[GraspEvent, ...]
    start_frames: Mapping[str, tuple[str, str]] = field(default_factory=dict)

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
            bad = [f for f in c.frames if not frame_ok(f)]
            if bad:
                kind = kinds.get(_start_of(bad[0])[1] if _start_of(bad[0]) else bad[0], "human")
                return defer(f"{RELAX}: {kind} frame without a robot counterpart")
            for f in c.frames:
                st = _start_of(f)
                g = st[1] if st else f
                if g in hand_frames:
                    sides.add(g.split("/", 1)[0])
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

    planned = [
        (
            n.id,
            tuple(c for c in n.constraints if keep(c)),
        )
        for n in graph.nodes
    ]
    planned_arcs = [(a.id, tuple(c for c in a.constraints if keep(c))) for a in graph.arcs]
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
        f.id: (f.node, f.of)
        for f in graph.frames
        if f.kind == "start" and f.node is not None and f.of is not None
    }
    return RobotMapping(
        g2,
        tuple(deferred),
        tuple(s for s in robot.arms if s in sides),
        tuple(grasps),
        MappingProxyType(starts),
    )
