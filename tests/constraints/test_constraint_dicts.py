"""Constraint dicts of the strategy-graph format: round trips and errors naming the YAML path."""

from __future__ import annotations

import copy

import pytest
import yaml

from pbd import ValidationError
from pbd.constraints import (
    CONSTRAINT_CLASSES,
    CONSTRAINT_TYPES,
    Constraint,
    ConstraintSet,
    DirectionConstraint,
    PositionConstraint,
    TemporalConstraint,
    constraint_from_dict,
)
from pbd.regions import Hypercube


def _cube(k: int) -> dict:
    return {"type": "hypercube", "center": [0.0] * k, "lower": [-0.1] * k, "upper": [0.2] * k}


EXAMPLES: dict[str, dict] = {
    "position": {
        "id": "n1.position.bottle/opening.cup/opening",
        "type": "position",
        "frames": ["bottle/opening", "cup/opening", "cup/opening"],
        "region": _cube(3),
        "active": True,
        "keep": False,
        "origin": "learned",
    },
    "orientation": {
        "id": "o",
        "type": "orientation",
        "frames": ["tcp", "box", "table"],
        "region": _cube(3),
        "active": False,
        "keep": True,
        "origin": "manual",
    },
    "direction": {
        "id": "d",
        "type": "direction",
        "frames": ["bottle", "cup", "world"],
        "region": _cube(3),
        "active": True,
        "keep": False,
        "origin": "relaxed",
        "axis": [1.0, 0.0, 0.0],
    },
    "force": {
        "id": "f",
        "type": "force",
        "frames": ["force/right.index", "key", "key"],
        "region": _cube(3),
        "active": True,
        "keep": False,
        "origin": "heuristic",
    },
    "moment": {
        "id": "m",
        "type": "moment",
        "frames": ["force/right.thumb", "cap", "bottle"],
        "region": _cube(3),
        "active": True,
        "keep": False,
        "origin": "tightened",
    },
    "contact_distance": {
        "id": "cd",
        "type": "contact_distance",
        "frames": ["right.index", "cap"],
        "region": _cube(3),
        "active": True,
        "keep": False,
        "origin": "learned",
    },
    "contact_direction": {
        "id": "cn",
        "type": "contact_direction",
        "frames": ["right.index", "cap"],
        "region": _cube(3),
        "active": True,
        "keep": False,
        "origin": "learned",
    },
    "configuration": {
        "id": "q",
        "type": "configuration",
        "frames": ["right_hand"],
        "joints": ["index_1", "index_2"],
        "region": _cube(2),
        "active": True,
        "keep": False,
        "origin": "learned",
    },
    "collision": {
        "id": "c",
        "type": "collision",
        "frames": ["robot", "table", "cup"],
        "region": {"type": "hypercube", "center": [0.0], "lower": [0.0], "upper": [0.0]},
        "active": True,
        "keep": True,
        "origin": "manual",
    },
    "grasp_quality": {
        "id": "g",
        "type": "grasp_quality",
        "frames": ["cup"],
        "hand": "right",
        "region": {"type": "hypercube", "center": [0.0], "lower": [0.3], "upper": [1e9]},
        "active": True,
        "keep": False,
        "origin": "learned",
    },
}


def test_examples_cover_every_type():
    assert set(EXAMPLES) == set(CONSTRAINT_TYPES) == set(CONSTRAINT_CLASSES)
    assert "temporal" not in CONSTRAINT_TYPES


@pytest.mark.parametrize("kind", sorted(EXAMPLES))
def test_round_trip_every_type(kind):
    d = EXAMPLES[kind]
    c = constraint_from_dict(copy.deepcopy(d), where="nodes[0].constraints[0]")
    assert isinstance(c, CONSTRAINT_CLASSES[kind]) and c.kind == kind
    out = c.to_dict()
    assert out == d
    # Plain YAML: safe_dump/safe_load gives the same dict and the same constraint back.
    again = yaml.safe_load(yaml.safe_dump(out))
    assert constraint_from_dict(again).to_dict() == d


def test_defaults_and_normalised_axis():
    d = copy.deepcopy(EXAMPLES["direction"])
    for key in ("active", "keep", "origin", "axis"):
        del d[key]
    c = constraint_from_dict(d)
    assert isinstance(c, DirectionConstraint)
    assert (c.active, c.keep, c.origin, c.axis) == (True, False, "learned", (0.0, 0.0, 1.0))
    d["axis"] = [0, 3, 4]
    assert constraint_from_dict(d).to_dict()["axis"] == [0.0, 0.6, 0.8]


def _bad(kind: str, **changes) -> dict:
    d = copy.deepcopy(EXAMPLES[kind])
    for k, v in changes.items():
        if v is _DELETE:
            del d[k]
        else:
            d[k] = v
    return d


_DELETE = object()
W = "nodes[1].constraints[3]"


@pytest.mark.parametrize(
    ("d", "where", "match"),
    [
        (_bad("position", type="velocity"), f"{W}.type", "unknown constraint type 'velocity'"),
        (_bad("position", type="temporal"), f"{W}.type", "unknown constraint type"),
        (_bad("position", frames=["a", "b"]), f"{W}.frames", "needs 3 frames, got 2"),
        (_bad("contact_distance", frames=["a"]), f"{W}.frames", "needs 2 frames"),
        (_bad("collision", frames=["a"]), f"{W}.frames", "at least 2"),
        (_bad("collision", frames=["a", "a"]), f"{W}.frames", "distinct"),
        (_bad("position", frames="a b c"), f"{W}.frames", "list"),
        (_bad("position", frames=["a", 3, "c"]), f"{W}.frames[1]", "non-empty strings"),
        (_bad("position", region=_cube(2)), f"{W}.region", "dimension 3"),
        (_bad("configuration", region=_cube(3)), f"{W}.region", "dimension 2"),
        (_bad("grasp_quality", region=_cube(2)), f"{W}.region", "dimension 1"),
        (_bad("position", colour="red"), f"{W}.colour", "unknown key 'colour'"),
        (_bad("position", axis=[0, 0, 1]), f"{W}.axis", "unknown key 'axis'"),
        (_bad("position", joints=["a"]), f"{W}.joints", "unknown key"),
        (_bad("direction", axis=[0, 0, 0]), f"{W}.axis", "non-zero"),
        (_bad("direction", axis=[0, 1]), f"{W}.axis", "3 finite numbers"),
        (_bad("configuration", joints=[]), f"{W}.joints", "at least one"),
        (_bad("configuration", joints=["a", "a"]), f"{W}.joints", "unique"),
        (_bad("configuration", joints=_DELETE), W, "needs 'joints'"),
        (_bad("grasp_quality", hand=_DELETE), W, "needs 'hand'"),
        (_bad("grasp_quality", hand=""), f"{W}.hand", "non-empty"),
        (_bad("position", origin="guessed"), f"{W}.origin", "origin must be one of"),
        (_bad("position", active="yes"), f"{W}.active", "true or false"),
        (_bad("position", id=""), f"{W}.id", "non-empty"),
        (_bad("position", region=_DELETE), W, "needs 'region'"),
        (_bad("position", region=[1, 2]), f"{W}.region", "mapping"),
        ("position", W, "mapping"),
    ],
)
def test_bad_dicts_name_the_yaml_path(d, where, match):
    with pytest.raises(ValidationError, match=match) as info:
        constraint_from_dict(d, where=W)
    assert info.value.where == where
    assert str(info.value).startswith(where)


def test_constructor_validates_too():
    with pytest.raises(ValidationError, match="dimension 3"):
        PositionConstraint(id="p", frames=("a", "b", "c"), region=Hypercube([0], [0], [1]))
    with pytest.raises(ValidationError, match="Region"):
        PositionConstraint(id="p", frames=("a", "b", "c"), region=_cube(3))  # type: ignore[arg-type]
    c = PositionConstraint(
        id="p", frames=["a", "b", "c"], region=Hypercube([0] * 3, [0] * 3, [1] * 3)
    )
    assert c.frames == ("a", "b", "c")
    with pytest.raises(AttributeError):
        c.active = False  # type: ignore[misc]


def test_constraint_set_dicts_round_trip_and_paths():
    items = [copy.deepcopy(EXAMPLES[k]) for k in sorted(EXAMPLES)]
    cs = ConstraintSet.from_dicts(items, where="arcs[0].constraints")
    assert len(cs) == len(EXAMPLES) and all(isinstance(c, Constraint) for c in cs)
    assert cs.to_dicts() == items
    items[4] = _bad(sorted(EXAMPLES)[4], origin="nope")
    with pytest.raises(ValidationError) as info:
        ConstraintSet.from_dicts(items, where="arcs[0].constraints")
    assert info.value.where == "arcs[0].constraints[4].origin"
    dup = [copy.deepcopy(EXAMPLES["position"])] * 2
    with pytest.raises(ValidationError, match="duplicate") as info:
        ConstraintSet.from_dicts(dup, where="nodes[2].constraints")
    assert info.value.where == "nodes[2].constraints[1].id"
    t = TemporalConstraint.from_interval("n1.time", [0.0, 1.0])
    with pytest.raises(ValidationError, match="node time"):
        ConstraintSet((t,)).to_dicts()


def _cylinder(**changes) -> dict:
    d = {
        "type": "cylinder",
        "center": [0.0, 0.0, 0.0],
        "rotation": [0.05, 0.0, 0.0],
        "radius": [0.0, 0.02],
        "angle": [0.0, 6.283185307179586],
        "height": [0.05, 0.15],
    }
    d.update(changes)
    return d


def test_round_trip_with_sector_and_composite_regions():
    box = {
        "type": "box",
        "center": [0.1, 0.0, 0.2],
        "rotation": [0.0, 0.0, 0.3],
        "lower": [-0.1, -0.2, 0.0],
        "upper": [0.1, 0.2, 0.05],
    }
    union = {"type": "union", "regions": [_cylinder(), box]}
    for region in (_cylinder(), box, union):
        d = _bad("position", region=region)
        out = constraint_from_dict(copy.deepcopy(d)).to_dict()
        assert out["region"]["type"] == region["type"]
        assert constraint_from_dict(out).to_dict() == out


def test_bad_region_errors_name_the_region_path():
    for region, sub in (
        (_cylinder(radius=[0.03, 0.02]), ".region.radius"),
        ({"type": "hypercube", "center": [0.0] * 3, "lower": [0.0] * 3}, ".region.upper"),
        ({"type": "blob"}, ".region.type"),
    ):
        with pytest.raises(ValidationError) as info:
            constraint_from_dict(_bad("position", region=region), where=W)
        assert info.value.where == W + sub
