"""Strategy-graph operators (thesis App. B.2–B.3, Fig. B.1–B.2, Eq. B.3–B.10).

* :func:`superimpose` — join two models on their common source S and sink E (Fig. B.1c): the
  union of nodes and arcs; S and E carry both models' constraints, their time intervals are
  intersected (both temporal constraints hold), so the result is the intersection of the models.
* :func:`simplify` — merge nodes with identical temporal and domain constraints and then parallel
  arcs with identical ones (Fig. B.1d), until nothing changes. Two nodes are not merged when one
  is reachable from the other (that would create a cycle).
* :func:`concatenate` — replace the sink of the first model by the source of the second
  (Fig. B.1e). The second model's times are shifted so that its source starts where the first
  sink starts; the merged node carries both constraint sets and the intersection of both intervals.
* :func:`decompose` — split at a node every source-sink path passes through (Fig. B.2); the node
  becomes the sink of the first and the source of the second part (times are kept).
* :func:`linearize` — Eq. B.3–B.10 for a topological order.

Constraint *identity* (for :func:`simplify`) compares the constraint dict without ``id`` and
``origin``. When two graphs are combined, ids that collide (nodes, arcs, constraints) get a
``'`` appended until unique, as in the thesis's primed notation; an arc whose id was the default
``from->to`` gets the default id of its new ends. Frames with the same id must be identical.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
from typing import Any

import networkx as nx

from pbd._errors import ValidationError
from pbd.constraints import Constraint
from pbd.graph._model import (
    Arc,
    Frame,
    Node,
    StrategyGraph,
    default_arc_id,
    update_constraint,
)

__all__ = ["concatenate", "decompose", "linearize", "simplify", "superimpose"]


def _fresh(ident: str, taken: set[str]) -> str:
    while ident in taken:
        ident += "'"
    taken.add(ident)
    return ident


def _rename_constraints(cs: Iterable[Constraint], taken: set[str]) -> tuple[Constraint, ...]:
    out = []
    for c in cs:
        new = _fresh(c.id, taken)
        out.append(c if new == c.id else update_constraint(c, id=new))
    return tuple(out)


def _constraint_key(c: Constraint) -> str:
    d = c.to_dict()
    d.pop("id", None)
    d.pop("origin", None)
    return json.dumps(d, sort_keys=True)


def _set_key(cs: Sequence[Constraint]) -> tuple[str, ...]:
    return tuple(sorted(_constraint_key(c) for c in cs))


def _remap_arc(a: Arc, node_map: Mapping[str, str], taken: set[str]) -> Arc:
    f, t = node_map.get(a.from_node, a.from_node), node_map.get(a.to_node, a.to_node)
    was_default = a.id == default_arc_id(a.from_node, a.to_node)
    ident = _fresh(default_arc_id(f, t) if was_default else a.id, taken)
    return replace(a, from_node=f, to_node=t, id=ident)


def _merge_frames(
    first: Sequence[Frame], second: Sequence[Frame], node_map: Mapping[str, str]
) -> tuple[Frame, ...]:
    out = {f.id: f for f in first}
    for f in second:
        if f.node is not None and f.node in node_map:
            f = replace(f, node=node_map[f.node])
        if f.id in out and out[f.id] != f:
            raise ValidationError(f"frame {f.id!r} is defined differently in the two graphs")
        out.setdefault(f.id, f)
    return tuple(out.values())


def _remap_heuristics(
    hs: Iterable[Mapping[str, Any]], arc_map: Mapping[str, str]
) -> list[dict[str, Any]]:
    return [{**h, "arc": arc_map[h["arc"]]} if h.get("arc") in arc_map else dict(h) for h in hs]


def _intersect(a: tuple[float, float], b: tuple[float, float], what: str) -> tuple[float, float]:
    lo, hi = max(a[0], b[0]), min(a[1], b[1])
    if lo > hi:
        raise ValidationError(f"{what}: time intervals {list(a)} and {list(b)} do not overlap")
    return (lo, hi)


def _node_map(a: StrategyGraph, b: StrategyGraph, fixed: Mapping[str, str]) -> dict[str, str]:
    """Ids of ``b``'s nodes in a graph combined with ``a``: ``fixed`` ones as given, the others
    made unique against ``a``'s node ids (and each other)."""
    node_map = dict(fixed)
    taken = {n.id for n in a.nodes}
    for n in b.nodes:
        if n.id not in node_map:
            node_map[n.id] = _fresh(n.id, taken)
    return node_map


def _remap_arcs(
    arcs: Iterable[Arc],
    node_map: Mapping[str, str],
    taken: set[str],
    taken_constraints: set[str] | None = None,
) -> tuple[list[Arc], dict[str, str]]:
    """Arcs with their end nodes renamed by ``node_map`` and fresh ids, and the old -> new arc
    id map; with ``taken_constraints`` their constraints are also renamed apart from those."""
    out, arc_map = [], {}
    for x in arcs:
        if taken_constraints is not None:
            x = replace(x, constraints=_rename_constraints(x.constraints, taken_constraints))
        y = _remap_arc(x, node_map, taken)
        arc_map[x.id] = y.id
        out.append(y)
    return out, arc_map


def _combine(
    a: StrategyGraph,
    b: StrategyGraph,
    nodes: Sequence[Node],
    node_map: Mapping[str, str],
    taken_constraints: set[str],
    name: str | None,
) -> StrategyGraph:
    """The graph of ``nodes`` with ``a``'s arcs and ``b``'s remapped arcs, frames merged and
    ``b``'s heuristics re-pointed at the renamed arcs (superimpose and concatenate)."""
    b_arcs, arc_map = _remap_arcs(b.arcs, node_map, {x.id for x in a.arcs}, taken_constraints)
    return StrategyGraph(
        name=name or a.name,
        nodes=tuple(nodes),
        arcs=(*a.arcs, *b_arcs),
        frames=_merge_frames(a.frames, b.frames, node_map),
        heuristics=(*a.heuristics, *_remap_heuristics(b.heuristics, arc_map)),
    )


def superimpose(a: StrategyGraph, b: StrategyGraph, name: str | None = None) -> StrategyGraph:
    """Superimposition of two models (App. B.2, Fig. B.1c).

    Source and sink of ``b`` are identified with those of ``a``; the other nodes and all arcs of
    both are kept. The result is named ``name`` (default: ``a.name``) and has no provenance.
    """
    sa, ea, sb, eb = a.source, a.sink, b.source, b.sink
    if sa == ea or sb == eb:
        raise ValidationError("superimpose: both graphs need a source distinct from the sink")
    node_map = _node_map(a, b, {sb: sa, eb: ea})
    taken_c = {c.id for c in a.iter_constraints()}
    nodes = []
    for n in a.nodes:
        if n.id in (sa, ea):
            other = b.node(sb if n.id == sa else eb)
            time = _intersect(n.time, other.time, f"superimpose node {n.id!r}")
            extra = _rename_constraints(other.constraints, taken_c)
            n = replace(n, time=time, constraints=n.constraints + extra)
        nodes.append(n)
    for n in b.nodes:
        if n.id not in (sb, eb):
            nodes.append(
                replace(
                    n, id=node_map[n.id], constraints=_rename_constraints(n.constraints, taken_c)
                )
            )
    return _combine(a, b, nodes, node_map, taken_c, name)


def simplify(g: StrategyGraph) -> StrategyGraph:
    """Merge identical nodes, then identical parallel arcs, until a fixed point (Fig. B.1d).

    Nodes are identical when their time intervals and constraint sets are equal; arcs when they
    join the same nodes and their duration intervals and constraint sets are equal. The first in
    file order survives; arcs and start frames of a merged node are moved to the survivor.
    """
    while True:
        merged = _merge_one_node_pair(g)
        if merged is None:
            break
        g = merged
    arcs: list[Arc] = []
    arc_map: dict[str, str] = {}
    keys: dict[tuple[Any, ...], str] = {}
    for x in g.arcs:
        k = (x.from_node, x.to_node, x.duration, _set_key(x.constraints))
        if k in keys:
            arc_map[x.id] = keys[k]
        else:
            keys[k] = x.id
            arcs.append(x)
    return replace(g, arcs=tuple(arcs), heuristics=tuple(_remap_heuristics(g.heuristics, arc_map)))


def _merge_one_node_pair(g: StrategyGraph) -> StrategyGraph | None:
    nxg = g.to_networkx()
    seen: dict[tuple[Any, ...], list[str]] = {}
    for n in g.nodes:
        earlier = seen.setdefault((n.time, _set_key(n.constraints)), [])
        mergeable = [
            m for m in earlier if not (nx.has_path(nxg, m, n.id) or nx.has_path(nxg, n.id, m))
        ]
        if not mergeable:
            earlier.append(n.id)
            continue
        keep = mergeable[0]
        node_map = {n.id: keep}
        arcs, arc_map = _remap_arcs(g.arcs, node_map, set())
        frames = [replace(f, node=keep) if f.node == n.id else f for f in g.frames]
        return replace(
            g,
            nodes=tuple(m for m in g.nodes if m.id != n.id),
            arcs=tuple(arcs),
            frames=tuple(frames),
            heuristics=tuple(_remap_heuristics(g.heuristics, arc_map)),
        )
    return None


def concatenate(a: StrategyGraph, b: StrategyGraph, name: str | None = None) -> StrategyGraph:
    """Concatenation (App. B.2, Fig. B.1e): the sink of ``a`` is replaced by the source of ``b``.

    ``b``'s node times are shifted by ``lo(sink a) - lo(source b)`` so that ``b`` starts when
    ``a`` ends; the joined node keeps the id of ``a``'s sink, both constraint sets and the
    intersection of both time intervals.
    """
    ea, sb = a.sink, b.source
    e_node, s_node = a.node(ea), b.node(sb)
    delta = e_node.time[0] - s_node.time[0]
    node_map = _node_map(a, b, {sb: ea})
    taken_c = {c.id for c in a.iter_constraints()}
    joined = replace(
        e_node,
        time=_intersect(
            e_node.time,
            (s_node.time[0] + delta, s_node.time[1] + delta),
            f"concatenate node {ea!r}",
        ),
        constraints=e_node.constraints + _rename_constraints(s_node.constraints, taken_c),
    )
    nodes = [joined if n.id == ea else n for n in a.nodes]
    for n in b.nodes:
        if n.id != sb:
            nodes.append(
                replace(
                    n,
                    id=node_map[n.id],
                    time=(n.time[0] + delta, n.time[1] + delta),
                    constraints=_rename_constraints(n.constraints, taken_c),
                )
            )
    return _combine(a, b, nodes, node_map, taken_c, name)


def decompose(g: StrategyGraph, node_id: str) -> tuple[StrategyGraph, StrategyGraph]:
    """Decomposition at ``node_id`` (App. B.2, Fig. B.2).

    ``node_id`` must not be S or E and every other node must lie strictly before it (an
    ancestor) or strictly after it (a descendant), with no arc bypassing it. The first part holds
    the ancestors and the node (its sink), the second the node (its source) and the descendants;
    each keeps the arcs, start frames and heuristics that belong to it (other frames go to both).
    Names are ``<name>.1`` and ``<name>.2``.
    """
    g.node(node_id)
    if node_id in (g.source, g.sink):
        raise ValidationError(f"decompose: {node_id!r} is the source or sink of {g.name!r}")
    nxg = g.to_networkx()
    before = nx.ancestors(nxg, node_id)
    after = nx.descendants(nxg, node_id)
    rest = {n.id for n in g.nodes} - before - after - {node_id}
    bypass = [a.id for a in g.arcs if a.from_node in before and a.to_node in after]
    if rest or bypass:
        raise ValidationError(
            f"decompose: removing {node_id!r} does not split {g.name!r} in two "
            f"(parallel nodes {sorted(rest)}, bypassing arcs {bypass})"
        )
    parts = []
    for k, keep in enumerate((before | {node_id}, after | {node_id}), start=1):
        arcs = tuple(a for a in g.arcs if a.from_node in keep and a.to_node in keep)
        arc_ids = {a.id for a in arcs}
        parts.append(
            StrategyGraph(
                name=f"{g.name}.{k}",
                nodes=tuple(n for n in g.nodes if n.id in keep),
                arcs=arcs,
                frames=tuple(f for f in g.frames if f.node is None or f.node in keep),
                heuristics=tuple(h for h in g.heuristics if h.get("arc") in arc_ids),
            )
        )
    return parts[0], parts[1]


def linearize(g: StrategyGraph, order: Sequence[str] | None = None) -> StrategyGraph:
    """Linearization (§3.2.3, App. B.3, Eq. B.3–B.10) along a topological ``order``.

    Default order: :meth:`StrategyGraph.topological_order` (by interval centres, as in B.3). For
    consecutive nodes ``(i-1), (i)`` of the order the new arc gets

    * the union of the domain constraints of every arc spanning the step, i.e. from a node at or
      before ``(i-1)`` to a node at or after ``(i)`` (Eq. B.5),
    * the duration ``[min l, max u]`` over all arcs into ``(i)`` (Eq. B.7);

    node domain constraints stay (Eq. B.6); the first node keeps its time (Eq. B.8) and every
    next node gets ``[l + a, u + b]`` from its predecessor's new time ``[l, u]`` and the new arc
    duration ``[a, b]`` (Eq. B.9–B.10). An arc constraint copied into several new arcs gets the
    id ``<id>@<new arc id>`` in each. Heuristics of arcs that no longer exist are dropped.
    """
    order = tuple(order) if order is not None else g.topological_order()
    ids = [n.id for n in g.nodes]
    if sorted(order) != sorted(ids):
        raise ValidationError(f"linearize: order {list(order)} is not a permutation of {ids}")
    pos = {n: k for k, n in enumerate(order)}
    backward = [a.id for a in g.arcs if pos[a.from_node] >= pos[a.to_node]]
    if backward:
        raise ValidationError(
            f"linearize: order {list(order)} is not topological (arcs {backward} go backwards)"
        )
    steps = []
    for i in range(1, len(order)):
        into = g.in_arcs(order[i])
        if not into:
            raise ValidationError(f"linearize: node {order[i]!r} has no incoming arc")
        duration = (min(a.duration[0] for a in into), max(a.duration[1] for a in into))
        spanning = [a for a in g.arcs if pos[a.from_node] <= i - 1 and pos[a.to_node] >= i]
        cs = tuple(dict.fromkeys(c for a in spanning for c in a.constraints))
        steps.append((order[i - 1], order[i], duration, cs))
    uses: dict[str, int] = {}
    for _f, _t, _d, cs in steps:
        for c in cs:
            uses[c.id] = uses.get(c.id, 0) + 1
    arcs = []
    for f, t, dur, cs in steps:
        aid = default_arc_id(f, t)
        cs = tuple(update_constraint(c, id=f"{c.id}@{aid}") if uses[c.id] > 1 else c for c in cs)
        arcs.append(Arc(from_node=f, to_node=t, duration=dur, constraints=cs))
    times = {order[0]: g.node(order[0]).time}
    for a in arcs:
        lo, hi = times[a.from_node]
        times[a.to_node] = (lo + a.duration[0], hi + a.duration[1])
    nodes = tuple(replace(g.node(n), time=times[n]) for n in order)
    arc_ids = {a.id for a in arcs}
    return replace(
        g,
        nodes=nodes,
        arcs=tuple(arcs),
        heuristics=tuple(h for h in g.heuristics if h.get("arc") in arc_ids),
    )
