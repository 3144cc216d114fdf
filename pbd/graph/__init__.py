"""Strategy graphs: the model, YAML I/O, operators and metrics (thesis §3.2, App. B).

* Model (:mod:`._model`): :class:`StrategyGraph` of :class:`Node` (time interval + domain
  constraints, Eq. 3.49–3.50), :class:`Arc` (duration interval + constraints on the segment,
  Eq. 3.51–3.52), :class:`Frame` and :class:`Provenance`; ``constraints_at(t)`` is Eq. 3.53.
* Files (:mod:`._io`): :func:`load_graph` / :func:`save_graph` (schema
  ``schemas/strategy_graph.schema.json``, semantic checks, byte-stable output, format migration),
  :func:`validate_file` collecting every error as an :class:`ErrorRecord`.
* Operators (:mod:`._operators`, App. B.2–B.3): :func:`superimpose`, :func:`simplify`,
  :func:`concatenate`, :func:`decompose`, :func:`linearize`.
* Metrics (:mod:`._metrics`, App. B.1): :func:`constraint_distance` (Hausdorff, Eq. B.1, sample
  estimate), :func:`path_model_distance` (Eq. B.2).
* :func:`diff_graphs` — added/removed/changed nodes, arcs and constraints.
"""

from pbd.graph._diff import ConstraintChange, GraphDiff, ItemChange, diff_graphs
from pbd.graph._io import (
    FORMAT_ID,
    FORMAT_VERSION,
    MIGRATIONS,
    SCHEMA_PATH,
    ErrorRecord,
    dump_document,
    format_string,
    graph_from_document,
    graph_to_document,
    load_graph,
    migrate,
    parse_format,
    save_graph,
    validate_document,
    validate_file,
    yaml_path,
)
from pbd.graph._metrics import constraint_distance, hausdorff_distance, path_model_distance
from pbd.graph._model import (
    FRAME_KINDS,
    Arc,
    ConstraintLocation,
    Frame,
    Node,
    Provenance,
    StrategyGraph,
    default_arc_id,
    update_constraint,
)
from pbd.graph._operators import concatenate, decompose, linearize, simplify, superimpose

__all__ = [
    "FORMAT_ID",
    "FORMAT_VERSION",
    "FRAME_KINDS",
    "MIGRATIONS",
    "SCHEMA_PATH",
    "Arc",
    "ConstraintChange",
    "ConstraintLocation",
    "ErrorRecord",
    "Frame",
    "GraphDiff",
    "ItemChange",
    "Node",
    "Provenance",
    "StrategyGraph",
    "concatenate",
    "constraint_distance",
    "decompose",
    "default_arc_id",
    "diff_graphs",
    "dump_document",
    "format_string",
    "graph_from_document",
    "graph_to_document",
    "hausdorff_distance",
    "linearize",
    "load_graph",
    "migrate",
    "parse_format",
    "path_model_distance",
    "save_graph",
    "simplify",
    "superimpose",
    "update_constraint",
    "validate_document",
    "validate_file",
    "yaml_path",
]
