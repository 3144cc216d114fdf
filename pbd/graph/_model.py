"""The strategy graph (thesis §3.2.1–3.2.2, App. B): nodes = (sub-)goals, arcs = segments.

A planning model ``(X, Y_node, Psi_node, Y_arc, Psi_arc, theta)`` is stored as a directed acyclic
graph. Each node ``i`` carries one temporal constraint, the closed interval ``time = [l, u]`` on its
time point ``t_i`` (Eq. 3.49, seconds from the start of the task), and a set of domain constraints
``Psi_node(i)`` (Eq. 3.50). Each arc ``(i, j)`` carries one temporal constraint on the duration
``t_j - t_i`` (Eq. 3.51) and a set of domain constraints ``Psi_arc(i, j)`` obeyed on the whole
segment ``t_i <= t <= t_j`` (Eq. 3.52).

App. B.2 requires a unique *source* S (start of the task, no incoming arc) and a unique *sink* E
(end, no outgoing arc); :attr:`StrategyGraph.source` and :attr:`StrategyGraph.sink` raise
:class:`~pbd.ValidationError` when they are not unique. A linear graph (§3.2.3) is a chain
``S = x_1 -> x_2 -> ... -> x_n = E``.

Domain constraints are :class:`pbd.constraints.Constraint` objects; a graph is immutable and every
"edit" (e.g. :meth:`StrategyGraph.with_constraint_active`) returns a new graph.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import networkx as nx

from pbd._errors import ValidationError
from pbd.constraints import Constraint, TemporalConstraint

__all__ = [
    "Arc",
    "ConstraintLocation",
    "Frame",
    "FRAME_KINDS",
    "Node",
    "Provenance",
    "StrategyGraph",
    "default_arc_id",
    "update_constraint",
]

FRAME_KINDS = ("object", "robot", "human", "start", "contact", "force", "world")


def default_arc_id(from_node: str, to_node: str) -> str:
    """The id an arc gets when the file gives none: ``"<from>-><to>"``."""
    return f"{from_node}->{to_node}"


def _interval(value: Sequence[float], what: str) -> tuple[float, float]:
    lo, hi = (float(v) for v in value)
    if not lo <= hi:
        raise ValidationError(f"{what} [{lo!r}, {hi!r}] has lo > hi")
    return (lo, hi)


@dataclass(frozen=True)
class Frame:
    """An entity frame (§3.1.2) that constraints refer to by id.

    Parameters
    ----------
    id : str
        Frame id, possibly hierarchical (``bottle/opening``, ``right/index.tip``).
    kind : str
        One of :data:`FRAME_KINDS`.
    parent : str, optional
        Id of the frame this one is rigidly attached to (a listed frame or ``world``).
    pose : tuple of 6 float, optional
        Pose in the parent ``[x, y, z, rx, ry, rz]`` (m, rotation vector in rad).
    of : str, optional
        Start frames: the frame whose pose at the start of ``node`` is frozen.
    node : str, optional
        Start frames: the node at whose start the pose is taken.
    features : mapping, optional
        Local features (free-form), e.g. for mapping contact frames to new objects (§3.3).
    """

    id: str
    kind: str
    parent: str | None = None
    pose: tuple[float, ...] | None = None
    of: str | None = None
    node: str | None = None
    features: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        if self.kind not in FRAME_KINDS:
            raise ValidationError(f"frame {self.id!r}: unknown kind {self.kind!r}")
        if self.pose is not None:
            pose = tuple(float(v) for v in self.pose)
            if len(pose) != 6:
                raise ValidationError(f"frame {self.id!r}: pose needs 6 values, got {len(pose)}")
            object.__setattr__(self, "pose", pose)
        if self.kind == "start" and (self.of is None or self.node is None):
            raise ValidationError(f"start frame {self.id!r} needs `of` and `node`")


@dataclass(frozen=True)
class Node:
    """A (sub-)goal: temporal constraint ``time`` (s) and domain constraints (Eq. 3.49–3.50)."""

    id: str
    time: tuple[float, float]
    constraints: tuple[Constraint, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _interval(self.time, f"node {self.id!r}: time"))
        object.__setattr__(self, "constraints", tuple(self.constraints))


@dataclass(frozen=True)
class Arc:
    """A segment ``from_node -> to_node``: duration bounds (s, Eq. 3.51) and domain constraints
    obeyed on the whole segment (Eq. 3.52)."""

    from_node: str
    to_node: str
    duration: tuple[float, float]
    constraints: tuple[Constraint, ...] = ()
    id: str = ""

    def __post_init__(self) -> None:
        if not self.id:
            object.__setattr__(self, "id", default_arc_id(self.from_node, self.to_node))
        object.__setattr__(self, "duration", _interval(self.duration, f"arc {self.id!r}: duration"))
        object.__setattr__(self, "constraints", tuple(self.constraints))


@dataclass(frozen=True)
class Provenance:
    """Where a model comes from (DESIGN.md §4.3).

    ``parent`` and ``inputs`` entries are ``(path, sha256)`` pairs; ``created`` is an ISO 8601 time.
    """

    stage: str
    parent: tuple[str, str] | None = None
    inputs: tuple[tuple[str, str], ...] = ()
    params: Mapping[str, Any] = field(default_factory=dict)
    code: str | None = None
    created: str | None = None

    def __post_init__(self) -> None:
        if self.parent is not None:
            object.__setattr__(self, "parent", tuple(self.parent))
        object.__setattr__(self, "inputs", tuple(tuple(i) for i in self.inputs))


@dataclass(frozen=True)
class ConstraintLocation:
    """Where a constraint sits: ``kind`` is ``"node"`` or ``"arc"``, ``owner`` the node/arc id."""

    kind: str
    owner: str
    constraint: Constraint


@dataclass(frozen=True)
class StrategyGraph:
    """A strategy graph (§3.2.1, App. B). Immutable; edits return new graphs.

    Parameters
    ----------
    name : str
        Task name.
    nodes : sequence of Node
        The (sub-)goals; ids unique.
    arcs : sequence of Arc
        The segments; ids unique, endpoints must be nodes.
    frames : sequence of Frame
        Entity frames the constraints refer to.
    heuristics : sequence of mapping
        Learned search heuristics (§4.6.2), free-form records with an ``arc`` id.
    provenance : Provenance, optional
        Where the model comes from.
    """

    name: str
    nodes: tuple[Node, ...]
    arcs: tuple[Arc, ...] = ()
    frames: tuple[Frame, ...] = ()
    heuristics: tuple[Mapping[str, Any], ...] = ()
    provenance: Provenance | None = None

    def __post_init__(self) -> None:
        for name in ("nodes", "arcs", "frames", "heuristics"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        node_ids = [n.id for n in self.nodes]
        _check_unique(node_ids, "node")
        _check_unique([a.id for a in self.arcs], "arc")
        _check_unique([f.id for f in self.frames], "frame")
        _check_unique([c.id for c in self.iter_constraints()], "constraint")
        known = set(node_ids)
        for a in self.arcs:
            for end in (a.from_node, a.to_node):
                if end not in known:
                    raise ValidationError(f"arc {a.id!r}: unknown node {end!r}")

    # --- lookup ---------------------------------------------------------------------------

    def node(self, node_id: str) -> Node:
        """The node with id ``node_id`` (``KeyError`` if absent)."""
        for n in self.nodes:
            if n.id == node_id:
                return n
        raise KeyError(node_id)

    def arc(self, arc_id: str) -> Arc:
        """The arc with id ``arc_id`` (``KeyError`` if absent)."""
        for a in self.arcs:
            if a.id == arc_id:
                return a
        raise KeyError(arc_id)

    def frame(self, frame_id: str) -> Frame:
        """The frame with id ``frame_id`` (``KeyError`` if absent)."""
        for f in self.frames:
            if f.id == frame_id:
                return f
        raise KeyError(frame_id)

    def successors(self, node_id: str) -> tuple[str, ...]:
        """Ids of the nodes reached by an arc out of ``node_id``, in arc order."""
        return tuple(dict.fromkeys(a.to_node for a in self.arcs if a.from_node == node_id))

    def predecessors(self, node_id: str) -> tuple[str, ...]:
        """Ids of the nodes with an arc into ``node_id``, in arc order."""
        return tuple(dict.fromkeys(a.from_node for a in self.arcs if a.to_node == node_id))

    def in_arcs(self, node_id: str) -> tuple[Arc, ...]:
        """Arcs ending in ``node_id``."""
        return tuple(a for a in self.arcs if a.to_node == node_id)

    def out_arcs(self, node_id: str) -> tuple[Arc, ...]:
        """Arcs starting in ``node_id``."""
        return tuple(a for a in self.arcs if a.from_node == node_id)

    def to_networkx(self) -> nx.MultiDiGraph:
        """The structure as a ``networkx.MultiDiGraph`` (arc ids as edge keys)."""
        g = nx.MultiDiGraph()
        g.add_nodes_from(n.id for n in self.nodes)
        for a in self.arcs:
            g.add_edge(a.from_node, a.to_node, key=a.id)
        return g

    # --- structure ------------------------------------------------------------------------

    @property
    def sources(self) -> tuple[str, ...]:
        """Nodes without incoming arcs."""
        targets = {a.to_node for a in self.arcs}
        return tuple(n.id for n in self.nodes if n.id not in targets)

    @property
    def sinks(self) -> tuple[str, ...]:
        """Nodes without outgoing arcs."""
        starts = {a.from_node for a in self.arcs}
        return tuple(n.id for n in self.nodes if n.id not in starts)

    @property
    def source(self) -> str:
        """The unique source S (App. B.2); ``ValidationError`` if there is not exactly one."""
        s = self.sources
        if len(s) != 1:
            raise ValidationError(f"graph {self.name!r} has {len(s)} sources {list(s)}, needs 1")
        return s[0]

    @property
    def sink(self) -> str:
        """The unique sink E (App. B.2); ``ValidationError`` if there is not exactly one."""
        s = self.sinks
        if len(s) != 1:
            raise ValidationError(f"graph {self.name!r} has {len(s)} sinks {list(s)}, needs 1")
        return s[0]

    def topological_order(self) -> tuple[str, ...]:
        """Node ids in a topological order; ties broken by the centre of the node time interval
        (the ordering of §B.3), then by file order. ``ValidationError`` on a cycle."""
        g = self.to_networkx()
        rank = {n.id: (n.time[0] + n.time[1], i) for i, n in enumerate(self.nodes)}
        try:
            return tuple(nx.lexicographical_topological_sort(g, key=rank.__getitem__))
        except nx.NetworkXUnfeasible:
            cycle = [u for u, _v, _k in nx.find_cycle(g)]
            raise ValidationError(
                f"graph {self.name!r} has a cycle through nodes {cycle}"
            ) from None

    def is_linear(self) -> bool:
        """True for a chain ``x_1 -> ... -> x_n`` (§3.2.3): n - 1 arcs, one in and one out each."""
        if not self.nodes or len(self.arcs) != len(self.nodes) - 1:
            return False
        if any(len(self.out_arcs(n.id)) > 1 or len(self.in_arcs(n.id)) > 1 for n in self.nodes):
            return False
        g = self.to_networkx()
        return nx.is_directed_acyclic_graph(g) and nx.is_weakly_connected(g)

    # --- constraints ----------------------------------------------------------------------

    def iter_constraints(self) -> Iterator[Constraint]:
        """Every domain constraint, nodes first then arcs, in file order."""
        for n in self.nodes:
            yield from n.constraints
        for a in self.arcs:
            yield from a.constraints

    def locate_constraints(self) -> tuple[ConstraintLocation, ...]:
        """Every constraint with the node or arc it belongs to."""
        out = [ConstraintLocation("node", n.id, c) for n in self.nodes for c in n.constraints]
        out += [ConstraintLocation("arc", a.id, c) for a in self.arcs for c in a.constraints]
        return tuple(out)

    def constraint(self, constraint_id: str) -> Constraint:
        """The constraint with id ``constraint_id`` (``KeyError`` if absent)."""
        for c in self.iter_constraints():
            if c.id == constraint_id:
                return c
        raise KeyError(constraint_id)

    def active_constraints(self) -> tuple[Constraint, ...]:
        """All constraints with ``active`` set."""
        return tuple(c for c in self.iter_constraints() if c.active)

    def constraints_at(
        self,
        t: float,
        times: Mapping[str, float] | None = None,
        *,
        include_inactive: bool = False,
        atol: float = 1e-9,
    ) -> tuple[Constraint, ...]:
        """The constraint set Psi(t) to obey at time ``t`` (Eq. 3.53).

        With an assignment ``times`` (node id -> t_i, s), Psi(t) is the union of Psi_node(i) for
        ``|t_i - t| <= atol`` and Psi_arc(i, j) for ``t_i <= t <= t_j``. Without one, each node time
        is only known to lie in its interval ``[l_i, u_i]`` and the result is every constraint that
        *may* be active: nodes with ``l_i <= t <= u_i`` and arcs with ``l_i <= t <= u_j``.

        Parameters
        ----------
        t : float
            Time, s.
        times : mapping str -> float, optional
            An assignment of every node's time point.
        include_inactive : bool
            Also return constraints with ``active`` unset.
        atol : float
            Tolerance (s) of the time comparisons.

        Returns
        -------
        tuple of Constraint
            Node constraints first, then arc constraints, in file order, without duplicates.
        """
        if times is not None:
            missing = [n.id for n in self.nodes if n.id not in times]
            if missing:
                raise ValidationError(f"constraints_at: no time given for nodes {missing}")
            lo = {k: float(v) for k, v in times.items()}
            hi = lo
        else:
            lo = {n.id: n.time[0] for n in self.nodes}
            hi = {n.id: n.time[1] for n in self.nodes}
        out: list[Constraint] = []
        for n in self.nodes:
            if lo[n.id] - atol <= t <= hi[n.id] + atol:
                out.extend(n.constraints)
        for a in self.arcs:
            if lo[a.from_node] - atol <= t <= hi[a.to_node] + atol:
                out.extend(a.constraints)
        if not include_inactive:
            out = [c for c in out if c.active]
        return tuple(dict.fromkeys(out))

    def node_time_constraint(self, node_id: str) -> TemporalConstraint:
        """The temporal node constraint of ``node_id`` as a constraint object (Eq. 3.49)."""
        n = self.node(node_id)
        return TemporalConstraint.from_interval(f"{n.id}.time", n.time)

    def arc_duration_constraint(self, arc_id: str) -> TemporalConstraint:
        """The temporal arc constraint on ``t_j - t_i`` of ``arc_id`` (Eq. 3.51)."""
        a = self.arc(arc_id)
        return TemporalConstraint.from_interval(f"{a.id}.duration", a.duration)

    # --- edits (new graphs) ---------------------------------------------------------------

    def map_constraints(self, fn: Any) -> StrategyGraph:
        """A new graph with every constraint ``c`` replaced by ``fn(c)``."""
        nodes = [replace(n, constraints=tuple(fn(c) for c in n.constraints)) for n in self.nodes]
        arcs = [replace(a, constraints=tuple(fn(c) for c in a.constraints)) for a in self.arcs]
        return replace(self, nodes=tuple(nodes), arcs=tuple(arcs))

    def with_constraint_active(self, constraint_id: str, active: bool) -> StrategyGraph:
        """A new graph in which constraint ``constraint_id`` has ``active = active``."""
        self.constraint(constraint_id)  # KeyError for an unknown id
        return self.map_constraints(
            lambda c: update_constraint(c, active=bool(active)) if c.id == constraint_id else c
        )


def update_constraint(c: Constraint, **changes: Any) -> Constraint:
    """A copy of constraint ``c`` with some fields (``id``, ``active``, ``keep``, ...) changed.

    Constraints are frozen dataclasses, so this is ``dataclasses.replace`` (which re-runs their
    validation).
    """
    return replace(c, **changes)


def _check_unique(ids: Sequence[str], what: str) -> None:
    seen: set[str] = set()
    dup = [i for i in ids if i in seen or seen.add(i)]  # type: ignore[func-returns-value]
    if dup:
        raise ValidationError(f"duplicate {what} id {dup[0]!r}")
