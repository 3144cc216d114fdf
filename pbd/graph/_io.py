"""Strategy-graph YAML files (DESIGN.md §4.3): load with validation, save byte-stable, migrate.

Loading runs four passes and stops after the first one that finds errors:

1. YAML syntax (safe loading only: ``yaml.CSafeLoader``, the libyaml build of ``safe_load``),
   reported with line and column;
2. the ``format`` string: major version must be 1 (the current one), older minor versions are
   upgraded through :data:`MIGRATIONS`, a newer minor is refused;
3. ``schemas/strategy_graph.schema.json`` (JSON Schema draft 2020-12) — every violation;
4. semantic rules the schema cannot state — every violation: unique ids (frames, nodes, arcs, and
   constraint ids across the whole graph), references (constraint frames, frame parents, start
   frames' ``of`` and ``node``, arc ends, heuristic arcs), intervals ``lo <= hi`` (and arc
   durations ``>= 0``), region parameters and constraint shapes (through ``pbd.regions`` and
   ``pbd.constraints``), a directed acyclic graph with a unique source and sink (App. B.2).

Each error is an :class:`ErrorRecord` ``(file, yaml_path, message)``; :func:`load_graph` raises the
first as :class:`~pbd.SchemaError` / :class:`~pbd.ValidationError`, :func:`validate_file` returns
them all.

Saving writes a fixed key order, floats in their shortest round-trip form (``repr``), short scalar
lists in flow style, through one fixed dumper, to a temporary file that replaces the target, so
load -> save -> load -> save yields identical bytes. Saved documents are schema-checked first.
"""

from __future__ import annotations

import datetime
import json
import math
import os
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

import jsonschema
import networkx as nx
import numpy as np
import yaml

from pbd._atomic import write_text_atomic
from pbd._errors import PbdError, SchemaError, ValidationError
from pbd.constraints import constraint_from_dict
from pbd.graph._model import Arc, Frame, Node, Provenance, StrategyGraph, default_arc_id
from pbd.regions import from_dict as region_from_dict

__all__ = [
    "ErrorRecord",
    "FORMAT_ID",
    "FORMAT_VERSION",
    "MIGRATIONS",
    "SCHEMA_PATH",
    "dump_document",
    "format_string",
    "graph_from_document",
    "graph_to_document",
    "load_graph",
    "migrate",
    "parse_format",
    "save_graph",
    "validate_document",
    "validate_file",
    "yaml_path",
]

FORMAT_ID = "pbd.strategy_graph"
#: The (major, minor) version this code reads and writes.
FORMAT_VERSION: tuple[int, int] = (1, 0)
#: ``{(major, minor): fn}``: ``fn(doc) -> doc`` upgrades a document of that version to
#: ``(major, minor + 1)``. Version 1.0 is the first, so nothing needs upgrading yet.
MIGRATIONS: Mapping[tuple[int, int], Callable[[dict[str, Any]], dict[str, Any]]] = MappingProxyType(
    {}
)
SCHEMA_PATH = Path(__file__).resolve().parents[2] / "schemas" / "strategy_graph.schema.json"

# yaml.safe_load semantics with libyaml's parser where available (5x faster on large models).
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_FORMAT_RE = re.compile(r"^pbd\.strategy_graph/(\d+)(?:\.(\d+))?$")
_MAX_MESSAGE = 240


@dataclass(frozen=True)
class ErrorRecord:
    """One problem in a file.

    Parameters
    ----------
    file : str
        The file.
    where : str
        A YAML path like ``nodes[1].time``, ``line 3, column 5`` for syntax errors, or ``""``.
    message : str
        What is wrong.
    kind : str
        ``"read"``, ``"syntax"``, ``"format"``, ``"schema"`` or ``"semantic"``.

    ``str()`` gives ``file: where: message``.
    """

    file: str
    where: str
    message: str
    kind: str = "semantic"

    def __str__(self) -> str:
        return ": ".join(p for p in (self.file, self.where, self.message) if p)

    def to_error(self) -> PbdError:
        """The record as an exception (``SchemaError`` for schema violations)."""
        cls = SchemaError if self.kind == "schema" else ValidationError
        return cls(self.message, file=self.file or None, where=self.where or None)


# --- paths and formats --------------------------------------------------------------------


def yaml_path(parts: Sequence[str | int]) -> str:
    """``["nodes", 1, "time"]`` -> ``"nodes[1].time"``."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def parse_format(value: Any) -> tuple[int, int]:
    """``"pbd.strategy_graph/1.2"`` -> ``(1, 2)``; a missing minor is 0. ``ValidationError`` if
    the string is not a strategy-graph format id."""
    m = _FORMAT_RE.match(value) if isinstance(value, str) else None
    if not m:
        raise ValidationError(
            f"format {value!r} is not a strategy graph format "
            f"(expected '{format_string(FORMAT_VERSION)}')"
        )
    return int(m.group(1)), int(m.group(2) or 0)


def format_string(version: tuple[int, int]) -> str:
    """``(1, 0)`` -> ``"pbd.strategy_graph/1"``, ``(1, 2)`` -> ``"pbd.strategy_graph/1.2"``."""
    major, minor = version
    return f"{FORMAT_ID}/{major}" + (f".{minor}" if minor else "")


def migrate(
    doc: dict[str, Any],
    *,
    migrations: Mapping[tuple[int, int], Callable[[dict[str, Any]], dict[str, Any]]] = MIGRATIONS,
    current: tuple[int, int] = FORMAT_VERSION,
) -> dict[str, Any]:
    """Upgrade a document to version ``current`` by applying the minor-version migrations in turn.

    Raises ``ValidationError`` for another major version, a newer minor version, or a gap in the
    migration chain.
    """
    version = parse_format(doc.get("format"))
    if version[0] != current[0]:
        raise ValidationError(
            f"{doc.get('format')!r} has major version {version[0]}; this pbd reads only "
            f"major version {current[0]} ('{format_string(current)}')"
        )
    if version[1] > current[1]:
        raise ValidationError(
            f"{doc.get('format')!r} is newer than this pbd reads "
            f"('{format_string(current)}'); update pbd"
        )
    while version != current:
        fn = migrations.get(version)
        if fn is None:
            raise ValidationError(f"no migration from format version {version[0]}.{version[1]}")
        doc = fn(dict(doc))
        version = (version[0], version[1] + 1)
        doc["format"] = format_string(version)
    return doc


# --- schema -------------------------------------------------------------------------------


@cache
def _validator() -> jsonschema.Draft202012Validator:
    with open(SCHEMA_PATH, encoding="utf-8") as f:
        schema = json.load(f)
    return jsonschema.Draft202012Validator(schema)


def _short(msg: str) -> str:
    return msg if len(msg) <= _MAX_MESSAGE else msg[: _MAX_MESSAGE - 3] + "..."


def _path_key(parts: Sequence[str | int]) -> tuple[tuple[int, int | str], ...]:
    return tuple((0, p) if isinstance(p, int) else (1, p) for p in parts)


def _thin(x: Any, keep: int = 8) -> Any:
    """``x`` with every long all-number array cut to its first ``keep`` rows.

    jsonschema checks a learned model's million hull coordinates one by one (~20 s); an array
    whose every leaf is an int or float passes the schema iff its first rows do, and the region
    parsers check every value and shape after the schema anyway.
    """
    if isinstance(x, dict):
        return {k: _thin(v, keep) for k, v in x.items()}
    if isinstance(x, list):
        if len(x) > keep:
            try:
                kind = np.asarray(x).dtype.kind
            except ValueError:  # ragged: let the schema and the parser say where
                kind = "O"
            if kind in "fi":
                return x[:keep]
        return [_thin(v, keep) for v in x]
    return x


def _schema_errors(doc: Any, file: str) -> list[ErrorRecord]:
    errs = sorted(
        _validator().iter_errors(_thin(doc)),
        key=lambda e: (_path_key(list(e.absolute_path)), e.message),
    )
    return [
        ErrorRecord(file, yaml_path(list(e.absolute_path)), _short(e.message), "schema")
        for e in errs
    ]


# --- semantic checks and building ---------------------------------------------------------


class _Collector:
    def __init__(self, file: str):
        self.file = file
        self.errors: list[ErrorRecord] = []

    def add(self, where: str, message: str) -> None:
        self.errors.append(ErrorRecord(self.file, where, message))

    def add_exc(self, where: str, exc: PbdError) -> None:
        inner = exc.where or ""
        if inner and not inner.startswith(where):
            inner = f"{where}.{inner}" if not inner.startswith("[") else f"{where}{inner}"
        # Nested modules join their own path pieces; collapse an empty piece ("a..b").
        self.add(re.sub(r"\.{2,}", ".", inner or where), exc.message)


def _interval_ok(col: _Collector, value: Sequence[float], where: str, nonneg: bool) -> bool:
    lo, hi = value
    if not (math.isfinite(lo) and math.isfinite(hi)):
        col.add(where, f"interval [{lo!r}, {hi!r}] must be finite")
        return False
    if not lo <= hi:
        col.add(where, f"interval [{lo!r}, {hi!r}] has lo > hi")
        return False
    if nonneg and lo < 0:
        col.add(where, f"duration [{lo!r}, {hi!r}] is negative (t_j >= t_i, Eq. 3.51)")
        return False
    return True


def _check_ids(col: _Collector, items: Sequence[tuple[str, str]], what: str) -> None:
    first: dict[str, str] = {}
    for ident, where in items:
        if ident in first:
            col.add(where, f"duplicate {what} id {ident!r} (first at {first[ident]})")
        else:
            first[ident] = where


def _build_constraints(
    col: _Collector, items: Sequence[Mapping[str, Any]], base: str, frame_ids: set[str]
) -> tuple[Any, ...]:
    out = []
    for k, d in enumerate(items):
        where = f"{base}[{k}]"
        ok = True
        for m, fr in enumerate(d["frames"]):
            if fr not in frame_ids:
                col.add(f"{where}.frames[{m}]", f"unknown frame {fr!r} (not listed in frames)")
                ok = False
        try:
            # Regions first, with their full YAML path, so range errors name the exact key.
            region_from_dict(d["region"], path=f"{where}.region")
            c = constraint_from_dict(d, where=where)
        except PbdError as exc:
            col.add_exc(where, exc)
            continue
        except (ValueError, TypeError, KeyError) as exc:
            col.add(where, f"invalid constraint: {exc}")
            continue
        if ok:
            out.append(c)
    return tuple(out)


def _check_structure(col: _Collector, doc: Mapping[str, Any]) -> None:
    g = nx.MultiDiGraph()
    g.add_nodes_from(n["id"] for n in doc["nodes"])
    g.add_edges_from(
        (a["from"], a["to"]) for a in doc.get("arcs", []) if a["from"] in g and a["to"] in g
    )
    if not nx.is_directed_acyclic_graph(g):
        cycle = [u for u, _v, _k in nx.find_cycle(g)]
        col.add("arcs", f"the arcs form a cycle through nodes {cycle}")
        return
    for label, deg in (("source", g.in_degree), ("sink", g.out_degree)):
        ends = [n for n in g.nodes if deg(n) == 0]
        if len(ends) != 1:
            col.add(
                "nodes",
                f"a strategy graph needs exactly one {label} (App. B.2), found {len(ends)}: {ends}",
            )


def graph_from_document(
    doc: Mapping[str, Any], file: str = ""
) -> tuple[StrategyGraph | None, list[ErrorRecord]]:
    """Check a schema-valid, migrated document semantically and build the graph.

    Returns ``(graph, [])`` or ``(None, errors)`` with every error found.
    """
    col = _Collector(file)
    frames_doc = doc.get("frames", [])
    nodes_doc = doc["nodes"]
    arcs_doc = doc.get("arcs", [])
    arc_ids = [a.get("id") or default_arc_id(a["from"], a["to"]) for a in arcs_doc]

    _check_ids(col, [(f["id"], f"frames[{i}].id") for i, f in enumerate(frames_doc)], "frame")
    _check_ids(col, [(n["id"], f"nodes[{i}].id") for i, n in enumerate(nodes_doc)], "node")
    _check_ids(col, [(a, f"arcs[{i}]") for i, a in enumerate(arc_ids)], "arc")
    cids = [
        (c["id"], f"nodes[{i}].constraints[{k}].id")
        for i, n in enumerate(nodes_doc)
        for k, c in enumerate(n.get("constraints", []))
    ]
    cids += [
        (c["id"], f"arcs[{i}].constraints[{k}].id")
        for i, a in enumerate(arcs_doc)
        for k, c in enumerate(a.get("constraints", []))
    ]
    _check_ids(col, cids, "constraint")

    frame_ids = {f["id"] for f in frames_doc}
    node_ids = {n["id"] for n in nodes_doc}
    for i, f in enumerate(frames_doc):
        if "parent" in f and f["parent"] != "world" and f["parent"] not in frame_ids:
            col.add(f"frames[{i}].parent", f"unknown parent frame {f['parent']!r}")
        if "of" in f and f["of"] not in frame_ids:
            col.add(f"frames[{i}].of", f"unknown frame {f['of']!r}")
        if "node" in f and f["node"] not in node_ids:
            col.add(f"frames[{i}].node", f"unknown node {f['node']!r}")
    for i, a in enumerate(arcs_doc):
        for key in ("from", "to"):
            if a[key] not in node_ids:
                col.add(f"arcs[{i}].{key}", f"unknown node {a[key]!r}")
    known_arcs = set(arc_ids)
    for i, h in enumerate(doc.get("heuristics", [])):
        if h["arc"] not in known_arcs:
            col.add(f"heuristics[{i}].arc", f"unknown arc {h['arc']!r}")

    nodes = []
    for i, n in enumerate(nodes_doc):
        ok = _interval_ok(col, n["time"], f"nodes[{i}].time", nonneg=False)
        cs = _build_constraints(col, n.get("constraints", []), f"nodes[{i}].constraints", frame_ids)
        if ok:
            nodes.append(Node(id=n["id"], time=tuple(n["time"]), constraints=cs))
    arcs = []
    for i, a in enumerate(arcs_doc):
        ok = _interval_ok(col, a["duration"], f"arcs[{i}].duration", nonneg=True)
        cs = _build_constraints(col, a.get("constraints", []), f"arcs[{i}].constraints", frame_ids)
        if ok:
            arcs.append(
                Arc(
                    id=arc_ids[i],
                    from_node=a["from"],
                    to_node=a["to"],
                    duration=tuple(a["duration"]),
                    constraints=cs,
                )
            )
    if not any(
        e.where.startswith("arcs[") and e.where.endswith((".from", ".to")) for e in col.errors
    ):
        _check_structure(col, doc)
    if col.errors:
        return None, col.errors

    frames = [
        Frame(
            id=f["id"],
            kind=f["kind"],
            parent=f.get("parent"),
            pose=f.get("pose"),
            of=f.get("of"),
            node=f.get("node"),
            features=f.get("features"),
        )
        for f in frames_doc
    ]
    prov = None
    if "provenance" in doc:
        p = doc["provenance"]
        parent = p.get("parent")
        prov = Provenance(
            stage=p["stage"],
            parent=(parent["path"], parent["sha256"]) if parent else None,
            inputs=tuple((x["path"], x["sha256"]) for x in p.get("inputs", [])),
            params=p.get("params", {}),
            code=p.get("code"),
            created=p.get("created"),
        )
    try:
        graph = StrategyGraph(
            name=doc["name"],
            nodes=tuple(nodes),
            arcs=tuple(arcs),
            frames=tuple(frames),
            heuristics=tuple(doc.get("heuristics", [])),
            provenance=prov,
        )
    except PbdError as exc:  # defensive: the checks above should have caught it
        return None, [ErrorRecord(file, "", exc.message)]
    return graph, []


def validate_document(doc: Any, file: str = "") -> tuple[StrategyGraph | None, list[ErrorRecord]]:
    """Run format, migration, schema and semantic checks on a parsed YAML document."""
    if not isinstance(doc, dict):
        msg = (
            "the document is not a mapping (a strategy graph starts with "
            f"'format: {format_string(FORMAT_VERSION)}')"
        )
        return None, [ErrorRecord(file, "", msg, "format")]
    if "format" not in doc:
        msg = f"missing (expected '{format_string(FORMAT_VERSION)}')"
        return None, [ErrorRecord(file, "format", msg, "format")]
    doc = _normalize_dates(doc)
    try:
        doc = migrate(doc)
    except PbdError as exc:
        return None, [ErrorRecord(file, "format", exc.message, "format")]
    errors = _schema_errors(doc, file)
    if errors:
        return None, errors
    return graph_from_document(doc, file)


def _normalize_dates(doc: dict[str, Any]) -> dict[str, Any]:
    # An unquoted ISO time is a YAML timestamp; the format stores it as a string.
    prov = doc.get("provenance")
    if isinstance(prov, dict) and isinstance(
        prov.get("created"), (datetime.date, datetime.datetime)
    ):
        doc = {**doc, "provenance": {**prov, "created": prov["created"].isoformat()}}
    return doc


def _read(path: str | os.PathLike[str]) -> tuple[Any, list[ErrorRecord]]:
    file = os.fspath(path)
    try:
        with open(file, encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        return None, [ErrorRecord(file, "", "no such file", "read")]
    except (OSError, UnicodeDecodeError) as exc:
        return None, [ErrorRecord(file, "", f"cannot read: {exc}", "read")]
    try:
        return yaml.load(text, Loader=_SafeLoader), []
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        return None, [ErrorRecord(file, where, f"YAML syntax error: {problem}", "syntax")]


def validate_file(path: str | os.PathLike[str]) -> list[ErrorRecord]:
    """Every problem of a strategy-graph file (empty list if it is valid)."""
    doc, errors = _read(path)
    if errors:
        return errors
    return validate_document(doc, os.fspath(path))[1]


def load_graph(path: str | os.PathLike[str]) -> StrategyGraph:
    """Read, migrate and validate a strategy-graph YAML file.

    Raises
    ------
    SchemaError
        The document does not match the schema (message ``yaml.path: message``).
    ValidationError
        Syntax, format, reference, id, interval or region-range errors.
    """
    doc, errors = _read(path)
    if not errors:
        graph, errors = validate_document(doc, os.fspath(path))
        if graph is not None:
            return graph
    raise errors[0].to_error()


# --- writing ------------------------------------------------------------------------------

_CONSTRAINT_HEAD = ("id", "type", "frames", "axis", "joints", "hand")
_CONSTRAINT_TAIL = ("region", "active", "keep", "origin")


def _plain(x: Any) -> Any:
    """Plain YAML data: numpy scalars/arrays to Python floats/lists, tuples to lists."""
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x)
    return x


def _region_doc(d: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {"type": d["type"]}
    for k, v in d.items():
        if k == "regions":
            out[k] = [_region_doc(r) for r in v]
        elif k != "type":
            out[k] = _plain(v)
    return out


def _constraint_doc(c: Any) -> dict[str, Any]:
    d = dict(c.to_dict())
    out = {k: _plain(d[k]) for k in _CONSTRAINT_HEAD if k in d}
    out.update(
        {
            k: _plain(v)
            for k, v in d.items()
            if k not in _CONSTRAINT_HEAD and k not in _CONSTRAINT_TAIL
        }
    )
    out["region"] = _region_doc(d["region"])
    out.update({k: _plain(d[k]) for k in _CONSTRAINT_TAIL[1:] if k in d})
    return out


def graph_to_document(graph: StrategyGraph) -> dict[str, Any]:
    """The plain-data document of a graph (key order fixed, as written by :func:`save_graph`)."""
    doc: dict[str, Any] = {"format": format_string(FORMAT_VERSION), "name": graph.name}
    p = graph.provenance
    if p is not None:
        prov: dict[str, Any] = {"stage": p.stage}
        prov["parent"] = {"path": p.parent[0], "sha256": p.parent[1]} if p.parent else None
        prov["inputs"] = [{"path": a, "sha256": b} for a, b in p.inputs]
        prov["params"] = _plain(p.params)
        if p.code is not None:
            prov["code"] = p.code
        if p.created is not None:
            prov["created"] = p.created
        doc["provenance"] = prov
    frames = []
    for f in graph.frames:
        fd: dict[str, Any] = {"id": f.id, "kind": f.kind}
        for key in ("parent", "pose", "of", "node", "features"):
            v = getattr(f, key)
            if v is not None:
                fd[key] = _plain(v)
        frames.append(fd)
    doc["frames"] = frames
    doc["nodes"] = [
        {
            "id": n.id,
            "time": list(n.time),
            "constraints": [_constraint_doc(c) for c in n.constraints],
        }
        for n in graph.nodes
    ]
    arcs = []
    for a in graph.arcs:
        ad: dict[str, Any] = {}
        if a.id != default_arc_id(a.from_node, a.to_node):
            ad["id"] = a.id
        ad.update(
            {
                "from": a.from_node,
                "to": a.to_node,
                "duration": list(a.duration),
                "constraints": [_constraint_doc(c) for c in a.constraints],
            }
        )
        arcs.append(ad)
    doc["arcs"] = arcs
    if graph.heuristics:
        doc["heuristics"] = [_plain(h) for h in graph.heuristics]
    return doc


class _Dumper(yaml.SafeDumper):
    """The one dumper every model is written with (the byte-stability contract)."""


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    # Lists of scalars (vectors, intervals, frame lists) read best on one line.
    flow = all(not isinstance(v, (list, dict)) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _represent_float(dumper: yaml.SafeDumper, data: float) -> yaml.Node:
    if math.isnan(data):
        text = ".nan"
    elif math.isinf(data):
        text = ".inf" if data > 0 else "-.inf"
    else:
        text = repr(data)
        # YAML 1.1 (PyYAML) reads a float only with a '.': 1e-05 -> 1.0e-05.
        if "." not in text and "e" in text:
            mant, exp = text.split("e")
            text = f"{mant}.0e{exp}"
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(list, _represent_list)
_Dumper.add_representer(float, _represent_float)


def dump_document(doc: Mapping[str, Any]) -> str:
    """The YAML text of a document, with the fixed dumper and options."""
    return yaml.dump(
        doc,
        Dumper=_Dumper,
        sort_keys=False,
        default_flow_style=False,
        allow_unicode=True,
        width=100,
        indent=2,
    )


def save_graph(graph: StrategyGraph, path: str | os.PathLike[str]) -> None:
    """Write a graph as YAML atomically (temp file in the same directory, then ``os.replace``).

    The document is checked against the schema first (``SchemaError`` if it does not match).
    """
    file = os.fspath(path)
    doc = graph_to_document(graph)
    errors = _schema_errors(doc, file)
    if errors:
        raise errors[0].to_error()
    write_text_atomic(file, dump_document(doc))
