import copy
import json

import jsonschema
import pytest
import yaml
from _graph_helpers import FIXTURES, POUR_IN, cube, make_graph
from hypothesis import given, settings
from hypothesis import strategies as st

from pbd import SchemaError, ValidationError
from pbd.graph import (
    SCHEMA_PATH,
    graph_to_document,
    load_graph,
    migrate,
    save_graph,
    validate_file,
)

MINIMAL = FIXTURES / "graph" / "minimal.yaml"


def minimal_doc():
    return yaml.safe_load(MINIMAL.read_text())


def write(tmp_path, doc, name="g.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def test_schema_is_valid_and_documented():
    schema = json.loads(SCHEMA_PATH.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    missing = []

    def walk(node, path):
        if isinstance(node, dict):
            for key, sub in node.get("properties", {}).items():
                if "description" not in sub:
                    missing.append(f"{path}.{key}")
            for k, v in node.items():
                walk(v, f"{path}.{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{path}[{i}]")

    walk(schema, "$")
    assert missing == []
    assert schema["$defs"]["region_cone"]["additionalProperties"] is False


def test_pour_in_fixture_is_valid_and_rich():
    assert validate_file(POUR_IN) == []
    g = load_graph(POUR_IN)
    assert g.name == "pour_in" and g.is_linear()
    assert len(g.nodes) == 6 and len(g.arcs) == 5
    cs = list(g.iter_constraints())
    assert len(cs) >= 30
    assert len({c.kind for c in cs}) >= 8
    assert len({c.region.kind for c in cs}) >= 7
    assert g.frame("start@n1/bottle/bottom").node == "n1"
    assert g.arc("n1->n2").from_node == "n1"  # default arc id
    assert not g.constraint("transport.position.bottle/opening.cup/opening").active
    assert g.provenance.stage == "manual"


def test_round_trip_is_byte_stable(tmp_path):
    g = load_graph(POUR_IN)
    p1, p2 = tmp_path / "one.yaml", tmp_path / "two.yaml"
    save_graph(g, p1)
    g1 = load_graph(p1)
    save_graph(g1, p2)
    assert p1.read_bytes() == p2.read_bytes()
    assert graph_to_document(g1) == graph_to_document(g)
    text = p1.read_text()
    assert "time: [1.0, 1.8]" in text  # short numeric lists in flow style
    assert text.startswith("format: pbd.strategy_graph/1\nname: pour_in\n")
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp")]


def test_floats_round_trip_exactly(tmp_path):
    v = 0.1 + 0.2  # 0.30000000000000004
    g = make_graph(
        "f",
        [
            ("S", (0.0, 1e-7), [cube("c", half=v, center=(1e-05, -2.5e20, 3.0))]),
            ("E", (1.0, 2.0), []),
        ],
        [("S", "E", (0.5, 1.5), [])],
    )
    p = tmp_path / "f.yaml"
    save_graph(g, p)
    d = load_graph(p).constraint("c").region.to_dict()
    assert d["upper"] == [v, v, v] and d["center"] == [1e-05, -2.5e20, 3.0]
    assert load_graph(p).node("S").time == (0.0, 1e-7)


def test_migration_registry():
    doc = {"format": "pbd.strategy_graph/1.0", "name": "x", "nodes": []}

    def up(d):
        return {**d, "name": d["name"] + "+1"}

    out = migrate(doc, migrations={(1, 0): up, (1, 1): up}, current=(1, 2))
    assert out["name"] == "x+1+1" and out["format"] == "pbd.strategy_graph/1.2"
    assert migrate(doc) == doc  # 1.0 is the current version: nothing to do
    with pytest.raises(ValidationError, match="major version 2"):
        migrate({**doc, "format": "pbd.strategy_graph/2"})
    with pytest.raises(ValidationError, match="newer"):
        migrate({**doc, "format": "pbd.strategy_graph/1.7"})
    with pytest.raises(ValidationError, match="no migration"):
        migrate(doc, migrations={}, current=(1, 1))


def test_older_minor_loads(tmp_path):
    doc = minimal_doc()
    doc["format"] = "pbd.strategy_graph/1.0"
    assert load_graph(write(tmp_path, doc)).name == "minimal"


def test_schema_error_names_yaml_path(tmp_path):
    doc = minimal_doc()
    doc["nodes"][1]["constraints"][0]["region"]["radius"] = [0.1]
    with pytest.raises(SchemaError) as exc:
        load_graph(write(tmp_path, doc))
    assert exc.value.where == "nodes[1].constraints[0].region.radius"
    assert "too short" in str(exc.value)


@pytest.mark.parametrize(
    ("edit", "where", "text"),
    [
        (
            lambda d: d["nodes"][1]["constraints"][0]["frames"].__setitem__(1, "zz"),
            "nodes[1].constraints[0].frames[1]",
            "unknown frame 'zz'",
        ),
        (lambda d: d["nodes"][1].__setitem__("id", "n0"), "nodes[1].id", "duplicate node id"),
        (
            lambda d: d["arcs"][0]["constraints"][0].__setitem__("id", "n1.position.a.b"),
            "arcs[0].constraints[0].id",
            "duplicate constraint id",
        ),
        (lambda d: d["nodes"][1].__setitem__("time", [2.0, 1.0]), "nodes[1].time", "lo > hi"),
        (lambda d: d["arcs"][0].__setitem__("to", "n9"), "arcs[0].to", "unknown node 'n9'"),
        (
            lambda d: d["nodes"][1].__setitem__("time", [1.0, float("nan")]),
            "nodes[1].time",
            "must be finite",
        ),
        (
            lambda d: d["nodes"][1]["constraints"][0]["region"].__setitem__("radius", [0.2, 0.1]),
            "nodes[1].constraints[0].region",
            "",
        ),
        (
            lambda d: d["frames"].append({"id": "s", "kind": "start", "of": "a", "node": "n7"}),
            "frames[2].node",
            "unknown node 'n7'",
        ),
    ],
)
def test_semantic_errors(tmp_path, edit, where, text):
    doc = minimal_doc()
    edit(doc)
    p = write(tmp_path, doc)
    errors = validate_file(p)
    assert len(errors) >= 1
    assert errors[0].where.startswith(where), errors
    assert text in errors[0].message
    assert str(errors[0]).startswith(f"{p}: {errors[0].where}: ")
    with pytest.raises(ValidationError):
        load_graph(p)


def test_all_errors_are_collected(tmp_path):
    doc = minimal_doc()
    doc["nodes"][1]["time"] = [3.0, 1.0]
    doc["arcs"][0]["duration"] = [-1.0, 1.0]
    doc["arcs"][0]["constraints"][0]["frames"] = ["a", "q", "b"]
    errors = validate_file(write(tmp_path, doc))
    assert {e.where for e in errors} == {
        "nodes[1].time",
        "arcs[0].duration",
        "arcs[0].constraints[0].frames[1]",
    }
    doc = minimal_doc()
    doc["nodes"][0]["time"] = "soon"
    doc["arcs"][0]["extra"] = 1
    errors = validate_file(write(tmp_path, doc))
    assert {e.where for e in errors} == {"nodes[0].time", "arcs[0]"}
    assert all(e.kind == "schema" for e in errors)


def test_structure_errors(tmp_path):
    doc = minimal_doc()
    doc["arcs"].append({"from": "n1", "to": "n0", "duration": [0.0, 1.0]})
    errors = validate_file(write(tmp_path, doc))
    assert [e.where for e in errors] == ["arcs"] and "cycle" in errors[0].message
    doc = minimal_doc()
    doc["nodes"].append({"id": "n2", "time": [0.0, 1.0]})
    errors = validate_file(write(tmp_path, doc))
    assert [e.where for e in errors] == ["nodes", "nodes"]
    assert "exactly one source" in errors[0].message


def test_read_errors(tmp_path):
    (tmp_path / "bad.yaml").write_text("format: pbd.strategy_graph/1\nnodes: [\n  - id: x\n")
    [e] = validate_file(tmp_path / "bad.yaml")
    assert e.kind == "syntax" and e.where.startswith("line ") and ", column " in e.where
    [e] = validate_file(tmp_path / "missing.yaml")
    assert e.kind == "read" and "no such file" in e.message
    (tmp_path / "list.yaml").write_text("- 1\n")
    [e] = validate_file(tmp_path / "list.yaml")
    assert "not a mapping" in e.message


def test_save_refuses_schema_invalid_graph(tmp_path):
    g = make_graph("", [("S", (0, 0), []), ("E", (1, 1), [])], [("S", "E", (0, 1), [])])
    with pytest.raises(SchemaError):
        save_graph(g, tmp_path / "x.yaml")
    assert list(tmp_path.iterdir()) == []


def test_unquoted_timestamp_is_accepted(tmp_path):
    doc = copy.deepcopy(minimal_doc())
    text = (
        yaml.safe_dump(doc, sort_keys=False) + "provenance: {stage: manual, created: "
        "2026-12-12T05:00:00Z}\n"
    )
    p = tmp_path / "t.yaml"
    p.write_text(text)
    assert load_graph(p).provenance.created.startswith("2026-12-12T05:00:00")


@settings(max_examples=25, deadline=None)
@given(
    center=st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=3, max_size=3),
    half=st.floats(0.0, 1e3, allow_nan=False),
    t=st.floats(0.0, 1e4, allow_nan=False),
)
def test_save_load_is_exact_for_any_float(tmp_path_factory, center, half, t):
    g = make_graph(
        "h",
        [("S", (0.0, t), [cube("c", half=half, center=center)]), ("E", (t, t + 1.0), [])],
        [("S", "E", (0.0, t + 1.0), [])],
    )
    d = tmp_path_factory.mktemp("h")
    save_graph(g, d / "a.yaml")
    g2 = load_graph(d / "a.yaml")
    assert graph_to_document(g2) == graph_to_document(g)
    save_graph(g2, d / "b.yaml")
    assert (d / "a.yaml").read_bytes() == (d / "b.yaml").read_bytes()
