"""What changed between two strategy graphs (``pbd diff``, DESIGN.md §4.3).

Constraints, nodes and arcs are matched by id. A constraint counts as *changed* when any field
of its dict differs (``region``, ``active``, ``keep``, ``frames``, ``origin``, type-specific keys)
or when it moved to another node or arc (field ``location``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pbd.graph._model import StrategyGraph

__all__ = ["ConstraintChange", "GraphDiff", "ItemChange", "diff_graphs"]


@dataclass(frozen=True)
class ConstraintChange:
    """A constraint present in both graphs whose ``fields`` differ (``before`` / ``after`` hold
    the differing values)."""

    id: str
    fields: tuple[str, ...]
    before: dict[str, Any]
    after: dict[str, Any]


@dataclass(frozen=True)
class ItemChange:
    """A node or arc present in both graphs whose ``fields`` differ."""

    id: str
    fields: tuple[str, ...]
    before: dict[str, Any]
    after: dict[str, Any]


@dataclass(frozen=True)
class GraphDiff:
    """Differences ``a -> b``; ids are sorted in the order they appear in their graph."""

    added_nodes: tuple[str, ...] = ()
    removed_nodes: tuple[str, ...] = ()
    changed_nodes: tuple[ItemChange, ...] = ()
    added_arcs: tuple[str, ...] = ()
    removed_arcs: tuple[str, ...] = ()
    changed_arcs: tuple[ItemChange, ...] = ()
    added_constraints: tuple[str, ...] = ()
    removed_constraints: tuple[str, ...] = ()
    changed_constraints: tuple[ConstraintChange, ...] = ()

    @property
    def empty(self) -> bool:
        """True if the graphs do not differ in nodes, arcs or constraints."""
        return not any(getattr(self, f) for f in self.__dataclass_fields__)

    def lines(self) -> list[str]:
        """A readable report, one change per line."""
        out: list[str] = []
        for what in ("node", "arc", "constraint"):
            out += [f"+ {what} {i}" for i in getattr(self, f"added_{what}s")]
            out += [f"- {what} {i}" for i in getattr(self, f"removed_{what}s")]
            for ch in getattr(self, f"changed_{what}s"):
                for f in ch.fields:
                    out += _field_lines(f"~ {what} {ch.id}: ", f, ch.before.get(f), ch.after.get(f))
        return out


def _field_lines(head: str, name: str, before: Any, after: Any) -> list[str]:
    # A changed region of the same type reads best key by key (``region.radius: a -> b``).
    if (
        isinstance(before, dict)
        and isinstance(after, dict)
        and before.get("type") == after.get("type")
    ):
        keys = [k for k in dict.fromkeys([*before, *after]) if before.get(k) != after.get(k)]
        out: list[str] = []
        for k in keys:
            out += _field_lines(head, f"{name}.{k}", before.get(k), after.get(k))
        return out
    return [f"{head}{name}: {_fmt(before)} -> {_fmt(after)}"]


def _fmt(v: Any) -> str:
    text = (
        repr(v)
        if not isinstance(v, dict)
        else "{" + ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items()) + "}"
    )
    return text if len(text) <= 200 else text[:197] + "..."


def _changes(da: dict[str, Any], db: dict[str, Any]) -> tuple[tuple[str, ...], dict, dict]:
    keys = list(dict.fromkeys([*da, *db]))
    fields = tuple(k for k in keys if da.get(k) != db.get(k))
    return fields, {k: da.get(k) for k in fields}, {k: db.get(k) for k in fields}


def _constraint_table(g: StrategyGraph) -> dict[str, dict[str, Any]]:
    out = {}
    for loc in g.locate_constraints():
        d = loc.constraint.to_dict()
        d["location"] = f"{loc.kind} {loc.owner}"
        out[loc.constraint.id] = d
    return out


def diff_graphs(a: StrategyGraph, b: StrategyGraph) -> GraphDiff:
    """Differences from graph ``a`` to graph ``b`` (matched by id)."""
    na = {n.id: {"time": list(n.time)} for n in a.nodes}
    nb = {n.id: {"time": list(n.time)} for n in b.nodes}
    aa = {
        x.id: {"from": x.from_node, "to": x.to_node, "duration": list(x.duration)} for x in a.arcs
    }
    ab = {
        x.id: {"from": x.from_node, "to": x.to_node, "duration": list(x.duration)} for x in b.arcs
    }
    ca, cb = _constraint_table(a), _constraint_table(b)

    def compare(ta: dict, tb: dict, cls: type) -> tuple[tuple, tuple, tuple]:
        added = tuple(k for k in tb if k not in ta)
        removed = tuple(k for k in ta if k not in tb)
        changed = []
        for k in ta:
            if k in tb:
                fields, before, after = _changes(ta[k], tb[k])
                if fields:
                    changed.append(cls(k, fields, before, after))
        return added, removed, tuple(changed)

    an, rn, chn = compare(na, nb, ItemChange)
    aarc, rarc, charc = compare(aa, ab, ItemChange)
    ac, rc, chc = compare(ca, cb, ConstraintChange)
    return GraphDiff(an, rn, chn, aarc, rarc, charc, ac, rc, chc)
