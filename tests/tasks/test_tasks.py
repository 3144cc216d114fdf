"""Task files: schema, loading, cross-references and one-line errors with the YAML path."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from jsonschema import Draft202012Validator

from pbd._errors import PbdError, SchemaError, ValidationError
from pbd.tasks import PHASE_KINDS, Recorded, Synthesize, list_tasks, load_task, task_path
from pbd.world import SCENES_DIR

SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "task.schema.json"
EXPECTED = {
    "pour_in",
    "bottle_in_fridge",
    "bottle_in_crate",
    "cylinder_in_crate",
    "chips_can_to_rack",
    "press_key",
    "cup_on_saucer",
    "bottle_opening",
    "bottle_closing",
    "lift_chair",
    "chess_knight",
    "lift_spoon",
}


def _described(node, path="schema"):
    """Every property of the schema carries a description (or a $ref to one)."""
    if isinstance(node, dict):
        for key, sub in node.get("properties", {}).items():
            assert "description" in sub or "$ref" in sub, f"{path}.{key} lacks a description"
        for key, sub in node.items():
            _described(sub, f"{path}.{key}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            _described(sub, f"{path}[{i}]")


def test_schema_is_valid_and_described():
    schema = json.loads(SCHEMA.read_text())
    Draft202012Validator.check_schema(schema)
    assert schema["$schema"].endswith("2020-12/schema")
    _described(schema)
    assert set(schema["$defs"]["phase"]["properties"]["kind"]["enum"]) == set(PHASE_KINDS)


def test_every_design_task_and_grasp_scene_has_a_task_file():
    names = set(list_tasks())
    grasp_scenes = {p.stem for p in SCENES_DIR.glob("grasp_*.yaml")}
    assert EXPECTED <= names
    # A grasp scene is a task's scene, or the scene a task's demonstration set is recorded in
    # (the teaching scene of §5.2.1: the fixed pose with small variation).
    used = names | {
        load_task(task_path(n)).scene_of(s) for n in names for s in load_task(task_path(n)).sets
    }
    assert grasp_scenes and grasp_scenes <= used
    assert {n for n in names if n.startswith("grasp_")} <= grasp_scenes


@pytest.mark.parametrize("name", list_tasks())
def test_task_files_load(name):
    task = load_task(task_path(name))
    assert task.name == name
    assert (SCENES_DIR / f"{task.scene}.yaml").exists()
    assert task.constraint_set in (1, 2)
    src = task.source("initial")
    assert isinstance(src, Synthesize) and src.script in task.scripts
    ids = task.demo_ids("initial")
    assert ids[0] == "demo_000" and len(ids) == src.n
    assert task.demo_ids("initial", 3) == ["demo_000", "demo_001", "demo_002"]
    for phases in task.scripts.values():
        assert all(p.pause is None or 0.1 <= p.pause[0] <= p.pause[1] <= 0.5 for p in phases)
        assert sum(p.pause is not None for p in phases) >= 1
    if "second" in task.sets:
        a = task.scripts["script"]
        b = task.scripts[task.source("second").script]
        # §4.2.1: demonstrations with another number of pauses are rejected.
        assert sum(p.pause is not None for p in a) == sum(p.pause is not None for p in b)


def _write(tmp_path, doc) -> Path:
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.fixture
def doc():
    return yaml.safe_load(task_path("pour_in").read_text())


def test_schema_error_names_the_yaml_path(tmp_path, doc):
    doc["constraint_set"] = 3
    with pytest.raises(SchemaError) as err:
        load_task(_write(tmp_path, doc))
    assert str(err.value).startswith(f"{tmp_path / 'task.yaml'}: constraint_set: ")
    doc["constraint_set"] = 1
    doc["script"][4]["duration"] = [1.0]
    with pytest.raises(SchemaError, match=r"script\[4\]\.duration: "):
        load_task(_write(tmp_path, doc))


def test_reference_errors_name_the_place(tmp_path, doc):
    bad = dict(doc, hands=["right"])
    with pytest.raises(ValidationError, match=r"script\[0\]\.hand: hand 'left' does not act"):
        load_task(_write(tmp_path, bad))
    bad = dict(doc)
    del bad["second_script"]
    with pytest.raises(ValidationError, match=r"demonstrations\.second\.synthesize\.script: "):
        load_task(_write(tmp_path, bad))
    bad = yaml.safe_load(yaml.safe_dump(doc))
    bad["script"][0]["pause"] = [0.4, 0.2]
    with pytest.raises(ValidationError, match=r"script\[0\]\.pause: range"):
        load_task(_write(tmp_path, bad))
    bad = yaml.safe_load(yaml.safe_dump(doc))
    del bad["script"][1]["object"]
    with pytest.raises(ValidationError, match=r"script\[1\]: a grasp phase needs 'object'"):
        load_task(_write(tmp_path, bad))
    bad = dict(doc, topics={"/x": {"role": "nonsense"}})
    with pytest.raises(ValidationError, match=r"topics\['/x'\]\.role"):
        load_task(_write(tmp_path, bad))


def test_unknown_frame_is_reported_at_synthesis(tmp_path, doc):
    import numpy as np

    from pbd.teacher import synthesize_demo

    doc["script"][0]["target"]["frame"] = "cup/spout"
    task = load_task(_write(tmp_path, doc))
    with pytest.raises(ValidationError, match=r"script\[0\]: unknown frame 'cup/spout'"):
        synthesize_demo(task, "script", np.random.default_rng(0))


def test_missing_and_broken_files(tmp_path):
    with pytest.raises(PbdError, match="cannot read task file"):
        load_task(tmp_path / "nope.yaml")
    path = tmp_path / "broken.yaml"
    path.write_text("task: [unclosed\n")
    with pytest.raises(PbdError, match="line 2: not valid YAML"):
        load_task(path)


def test_recorded_set(tmp_path, doc):
    doc["demonstrations"] = {"initial": {"recorded": ["raw/a/d01.mcap", "raw/a/d02.mcap"]}}
    task = load_task(_write(tmp_path, doc))
    assert isinstance(task.source("initial"), Recorded)
    assert task.demo_ids("initial") == ["d01", "d02"]
