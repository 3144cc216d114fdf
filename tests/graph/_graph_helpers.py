"""Small hand-built strategy graphs for the graph tests."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pbd.constraints import Constraint, constraint_from_dict
from pbd.graph import Arc, Frame, Node, StrategyGraph

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
POUR_IN = FIXTURES / "pour_in_model.yaml"
FRAMES = (Frame("a", "object"), Frame("b", "object"))


def cube(
    cid: str, half: float = 0.1, center: Sequence[float] = (0.0, 0.0, 0.0), active: bool = True
) -> Constraint:
    """A position constraint of frame a relative to b in an axis-aligned cube."""
    return constraint_from_dict(
        {
            "id": cid,
            "type": "position",
            "frames": ["a", "b", "b"],
            "active": active,
            "region": {
                "type": "hypercube",
                "center": list(center),
                "lower": [-half] * 3,
                "upper": [half] * 3,
            },
        }
    )


def make_graph(name: str, nodes: Sequence[tuple], arcs: Sequence[tuple]) -> StrategyGraph:
    """``nodes``: ``(id, (lo, hi), [constraints])``; ``arcs``: ``(from, to, (lo, hi), [cs])``
    with an optional fifth element, the arc id."""
    return StrategyGraph(
        name=name,
        nodes=tuple(Node(i, t, tuple(cs)) for i, t, cs in nodes),
        arcs=tuple(Arc(a[0], a[1], a[2], tuple(a[3]), *(a[4:5] or ())) for a in arcs),
        frames=FRAMES,
    )


def ids(cs) -> list[str]:
    return [c.id for c in cs]
