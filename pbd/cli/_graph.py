"""``pbd validate``, ``pbd info`` and ``pbd diff``: strategy-graph files from the command line.

* ``pbd validate FILE...`` — every problem of every file, one line ``file: yaml.path: message``
  each on stdout; exit 0 if all files are valid, else 1.
* ``pbd info MODEL`` — nodes, arcs and active-constraint counts by type and by frame.
* ``pbd diff A B`` — added (``+``), removed (``-``) and changed (``~``) nodes, arcs and
  constraints; ``--exit-code`` makes differences exit 1 (like ``git diff --exit-code``).
"""

from __future__ import annotations

import argparse
from collections import Counter
from collections.abc import Sequence

from pbd.graph import StrategyGraph, diff_graphs, load_graph, validate_file

__all__ = ["cmd_diff", "cmd_info", "cmd_validate", "format_info", "register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``validate``, ``info`` and ``diff`` to the ``pbd`` parser."""
    p = subparsers.add_parser("validate", help="check strategy-graph YAML files")
    p.add_argument("files", nargs="+", metavar="FILE", help="strategy-graph YAML files")
    p.set_defaults(func=cmd_validate)

    p = subparsers.add_parser("info", help="summarise a strategy graph")
    p.add_argument("model", metavar="MODEL", help="strategy-graph YAML file")
    p.set_defaults(func=cmd_info)

    p = subparsers.add_parser("diff", help="show what changed between two strategy graphs")
    p.add_argument("a", metavar="A", help="the old model")
    p.add_argument("b", metavar="B", help="the new model")
    p.add_argument("--exit-code", action="store_true", help="exit 1 if the models differ")
    p.set_defaults(func=cmd_diff)


def cmd_validate(args: argparse.Namespace) -> int:
    """Print every error of every file; 0 if all are valid."""
    bad = 0
    for f in args.files:
        try:
            lines = [str(e) for e in validate_file(f)]
        except Exception as exc:  # a bug must still give one line per file, not a traceback
            lines = [f"{f}: internal error while validating ({type(exc).__name__}: {exc})"]
        for line in lines:
            print(line)
        bad += bool(lines)
    if not bad:
        print(f"{len(args.files)} file(s) valid")
    return 1 if bad else 0


def _table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> list[str]:
    cells = [[str(h) for h in header], *[[str(c) for c in r] for r in rows]]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return lines


def _interval(v: tuple[float, float]) -> str:
    return f"[{v[0]:g}, {v[1]:g}]"


def format_info(g: StrategyGraph) -> list[str]:
    """The lines ``pbd info`` prints for a graph."""
    out = [f"name: {g.name}"]
    if g.provenance is not None:
        out.append(f"stage: {g.provenance.stage}")
    total = sum(1 for _ in g.iter_constraints())
    active = g.active_constraints()
    out.append(
        f"{len(g.nodes)} nodes, {len(g.arcs)} arcs, {len(g.frames)} frames, "
        f"{len(active)}/{total} constraints active, "
        f"{'linear' if g.is_linear() else 'non-linear'}"
    )

    def count(cs: Sequence) -> str:
        return f"{sum(c.active for c in cs)}/{len(cs)}"

    out += ["", "nodes:"]
    out += _table(
        ["id", "time [s]", "active/all"],
        [(n.id, _interval(n.time), count(n.constraints)) for n in g.nodes],
    )
    out += ["", "arcs:"]
    out += _table(
        ["id", "from", "to", "duration [s]", "active/all"],
        [
            (a.id, a.from_node, a.to_node, _interval(a.duration), count(a.constraints))
            for a in g.arcs
        ],
    )
    by_type = Counter(c.kind for c in active)
    by_frame = Counter(f for c in active for f in dict.fromkeys(c.frames))
    out += ["", "active constraints by type:"]
    out += _table(["type", "count"], sorted(by_type.items(), key=lambda kv: (-kv[1], kv[0])))
    out += ["", "active constraints by frame:"]
    out += _table(["frame", "count"], sorted(by_frame.items(), key=lambda kv: (-kv[1], kv[0])))
    return out


def cmd_info(args: argparse.Namespace) -> int:
    """Print a summary of a model."""
    for line in format_info(load_graph(args.model)):
        print(line)
    return 0


def cmd_diff(args: argparse.Namespace) -> int:
    """Print the differences between two models."""
    d = diff_graphs(load_graph(args.a), load_graph(args.b))
    lines = d.lines()
    for line in lines:
        print(line)
    if not lines:
        print("no differences")
    return 1 if (args.exit_code and lines) else 0
