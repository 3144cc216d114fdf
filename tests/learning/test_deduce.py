"""Deduction of the preliminary strategy graph (thesis §4.2.3–4.2.4) on small synthetic
pick-and-place demonstrations (:func:`pbd.learning.synthetic_pick_place`): the right hand
reaches above a box, grasps it, carries it onto a plate, releases it and retreats."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from pbd._errors import PbdError
from pbd.constraints import (
    CARTESIAN_TYPES,
    ConfigurationConstraint,
    GraspQualityConstraint,
)
from pbd.graph import load_graph, save_graph, update_constraint, validate_file
from pbd.io import write_derived
from pbd.learning import (
    DeduceParams,
    HandObservation,
    deduce_with_report,
    label_from_predicates,
    learn_contact_frames,
    prepare_demos,
    save_contact_frames,
    save_segmentation,
    synthetic_pick_place,
    training_violations,
    vote_label,
)
from pbd.regions import Hypercube
from pbd.world import HumanHand

REPO = Path(__file__).resolve().parents[2]

#: Fast region bag for tests (the sector fits take ~1 s each); the default bag is exercised by
#: benchmarks/deduce.py.
FAST = {
    "position": ("hypercube", "convex_hull"),
    "orientation": ("hypercube", "convex_hull"),
    "direction": ("hypercube", "convex_hull"),
    "force": ("hypercube",),
    "contact_distance": ("hypercube",),
    "contact_direction": ("hypercube",),
}
PARAMS = {"kinds": FAST, "order3": "static"}
TOL = 1e-9
CREATED = "2026-01-01T00:00:00+00:00"


@pytest.fixture(scope="module")
def pick_place():
    demos, seg = synthetic_pick_place(3, seed=7)
    cfs = learn_contact_frames(demos, seg)
    return demos, seg, cfs


@pytest.fixture(scope="module")
def model1(pick_place):
    demos, seg, cfs = pick_place
    graph, report = deduce_with_report(
        demos,
        seg,
        cfs,
        constraint_set=1,
        hands=["right"],
        name="pp",
        params=PARAMS,
        created=CREATED,
    )
    ds = prepare_demos(demos, seg, cfs, hands=["right"], params=PARAMS)
    return graph, report, ds


@pytest.fixture(scope="module")
def model2(pick_place):
    demos, seg, cfs = pick_place
    params = {**PARAMS, "order3": "none"}
    graph, report = deduce_with_report(
        demos,
        seg,
        cfs,
        constraint_set=2,
        hands=["right"],
        name="pp",
        params=params,
        created=CREATED,
    )
    ds = prepare_demos(demos, seg, cfs, hands=["right"], params=params)
    return graph, report, ds


@pytest.fixture(scope="module")
def model_noglove():
    demos, seg = synthetic_pick_place(3, seed=7, glove=False)
    graph, report = deduce_with_report(
        demos,
        seg,
        (),
        constraint_set=1,
        hands=["right"],
        name="pp",
        params=PARAMS,
        created=CREATED,
    )
    ds = prepare_demos(demos, seg, (), hands=["right"], params=PARAMS)
    return graph, report, ds


# --- labels --------------------------------------------------------------------------------------


def test_fig_4_10_tables():
    assert label_from_predicates(1, False, True) == "Pick"
    assert label_from_predicates(1, True, False) == "Place"
    assert label_from_predicates(1, True, True) == "Transport"
    assert label_from_predicates(1, False, False) == "Free"
    assert label_from_predicates(2, False, False) == "Free"
    assert {label_from_predicates(2, a, b) for a, b in [(0, 1), (1, 0), (1, 1)]} == {"Constrained"}


def test_grasp_predicate_needs_class_and_proximity():
    near = {"box": 0.004, "table": 0.3}
    far = {"box": 0.05, "table": 0.3}
    # Eq. 4.2: both a grasp class and a finger within δ_Contact = 1 cm.
    assert HandObservation(near, "power_cylindrical").predicate(1, 0.01)
    assert not HandObservation(near, "open").predicate(1, 0.01)
    assert not HandObservation(far, "power_cylindrical").predicate(1, 0.01)
    # Eq. 4.3 ignores the class; no glove: proximity alone.
    assert HandObservation(near, "open").predicate(2, 0.01)
    assert HandObservation(near, None).predicate(1, 0.01)
    lab = vote_label(
        [HandObservation(far, "open")] * 3,
        [HandObservation(near, "power_cylindrical")] * 2 + [HandObservation(far, "open")],
        1,
    )
    assert lab.label == "Pick" and lab.grasped == "box"
    assert lab.grasp_class_end == "power_cylindrical"


def test_set1_labels(model1):
    _, report, _ = model1
    assert [v["right"] for v in report.labels.values()] == [
        "Free",
        "Pick",
        "Transport",
        "Place",
        "Free",
    ]
    assert report.grasped["n1->n2"] == {"right": "box"}
    assert report.grasped["n2->n3"] == {"right": "box"}


def test_set2_labels(model2):
    _, report, _ = model2
    assert [v["right"] for v in report.labels.values()] == [
        "Free",
        "Constrained",
        "Constrained",
        "Constrained",
        "Free",
    ]


# --- every demonstration satisfies every constraint ----------------------------------------------


def _window_states(ds, graph):
    """(constraint, [(demo, window, state)]) by re-slicing the demo states directly: node i on
    (t_i^min, t_i^max), arc k -> k+1 on (t_k^min, t_{k+1}^min)."""
    index = {n: i for i, n in enumerate(ds.nodes)}
    cache = {}

    def state(j, lo, hi):
        if (j, lo, hi) not in cache:
            cache[(j, lo, hi)] = ds.worlds[j].window(lo, hi)
        return cache[(j, lo, hi)]

    out = []
    for loc in graph.locate_constraints():
        if loc.kind == "node":
            i = index[loc.owner]
            wins = [(ds.table[j, i, 0], ds.table[j, i, 1]) for j in range(len(ds.worlds))]
        else:
            k = index[graph.arc(loc.owner).from_node]
            wins = [(ds.table[j, k, 0], ds.table[j, k + 1, 0]) for j in range(len(ds.worlds))]
        items = [(ds.worlds[j], (lo, hi), state(j, lo, hi)) for j, (lo, hi) in enumerate(wins)]
        out.append((loc.constraint, items))
    return out


@pytest.mark.parametrize("which", ["model1", "model2", "model_noglove"])
def test_every_demo_satisfies_every_constraint(which, request):
    graph, _, ds = request.getfixturevalue(which)
    checked = 0
    for c, items in _window_states(ds, graph):
        for w, (lo, hi), state in items:
            if isinstance(c, GraspQualityConstraint):
                ix = w.steps(lo, hi)
                pick = ix[np.unique(np.linspace(0, ix.size - 1, 5).round().astype(int))]
                state = w.with_grasp_qualities([(c.frames[0], c.hand, pick)]).subset(pick)
            v = c.value(state)
            finite = np.all(np.isfinite(v), axis=1)
            # Unmeasured values (a contact outside Δx on a few steps) are not evidence.
            assert finite.mean() >= 0.9, c.id
            ok = c.region.contains(v[finite]) | (c.region.distance(v[finite]) <= TOL)
            assert ok.all(), f"{w.demo_id}: {c.id}"
            checked += 1
    assert checked == 3 * len(list(graph.iter_constraints()))
    assert training_violations(graph, ds) == []


def test_violation_check_can_fail(model1):
    graph, _, ds = model1
    c = next(c for c in graph.iter_constraints() if c.kind == "position")
    far = update_constraint(c, region=Hypercube([10.0, 10.0, 10.0], [0.0] * 3, [0.0] * 3))
    bad = graph.map_constraints(lambda x: far if x.id == c.id else x)
    v = training_violations(bad, ds)
    assert len(v) == 3 and all(c.id in line for line in v)


def test_temporal_constraints_span_the_demos(model1):
    graph, _, ds = model1
    t0 = np.array([w.times[0] for w in ds.worlds])[:, None]
    tmin, tmax = ds.table[:, :, 0] - t0, ds.table[:, :, 1] - t0
    for i, n in enumerate(graph.nodes):
        assert n.time[0] == pytest.approx(tmin[:, i].min(), abs=1e-12)
        assert n.time[1] == pytest.approx(tmax[:, i].max(), abs=1e-12)
    for k, a in enumerate(graph.arcs):
        arrival = tmin[:, k + 1] - tmin[:, k]
        assert np.all(a.duration[0] <= arrival) and np.all(arrival <= a.duration[1])
        assert a.duration[0] >= 0
    assert graph.is_linear() and graph.source == "n0" and graph.sink == "n5"


# --- which constraints ---------------------------------------------------------------------------


def test_no_trivially_satisfied_constraints(model1, model2):
    for graph, _, ds in (model1, model2):
        body = ds.worlds[0].body_of
        for c in graph.iter_constraints():
            if c.kind in CARTESIAN_TYPES:
                assert len({body[f] for f in c.frames}) > 1, c.id
    # ...and the rule was exercised: the Transport segment would have had some.
    assert model1[1].removed_trivial > 0


def test_rules_of_constraint_set_1(model1):
    graph, report, _ = model1
    arc_free = graph.arc("n0->n1")
    assert all(c.frames[0] == "right/wrist" for c in arc_free.constraints)
    assert not any(f.startswith("start@") for c in arc_free.constraints for f in c.frames)
    pick = graph.arc("n1->n2")
    cart = [c for c in pick.constraints if c.kind in CARTESIAN_TYPES]
    assert cart and all(c.frames[0] == "right/wrist" for c in cart)
    assert all(f.startswith(("box", "contact/", "right/wrist")) for c in cart for f in c.frames)
    transport = graph.arc("n2->n3")
    cart = [c for c in transport.constraints if c.kind in CARTESIAN_TYPES]
    assert all(c.frames[0].startswith("box/") for c in cart)
    assert any(f.startswith("start@n2/box") for c in cart for f in c.frames)
    # The box does not turn while carried, so its frames' positions relative to the plate
    # differ by constants: one of them stands for all (equivalent candidates are dropped).
    rel_plate = [c for c in cart if c.kind == "position" and c.frames[1:] == ("plate/center",) * 2]
    assert len(rel_plate) == 1 and rel_plate[0].frames[0].startswith("box/")
    assert report.removed_equivalent > 0
    # Order 3 ("static"): positions expressed in a third frame, the world or a static object.
    order3 = [c for c in cart if c.kind == "position" and c.frames[2] not in c.frames[:2]]
    assert order3 and all(c.frames[2] in ("world", "table", "plate") for c in order3)
    # Set 1 has no fingertip or force constraints, and contact constraints only between objects.
    for c in graph.iter_constraints():
        assert not any(f.endswith((".tip", ".force")) for f in c.frames), c.id
    place_goal = {c.id for c in graph.node("n3").constraints}
    assert "n3.contact_distance.box.plate" in place_goal
    assert "n3.contact_direction.box.plate" in place_goal
    assert sum(report.counts.values()) == len(list(graph.iter_constraints()))


def test_grasp_quality_on_the_pick_goal_only(model1):
    graph, _, _ = model1
    gq = [
        (loc.owner, loc.constraint)
        for loc in graph.locate_constraints()
        if isinstance(loc.constraint, GraspQualityConstraint)
    ]
    assert [o for o, _ in gq] == ["n2"]
    c = gq[0][1]
    assert c.frames == ("box",) and c.hand == "right"
    lo = float(c.region.to_dict()["lower"][0])
    assert lo >= 0.0


def test_preshape_on_free_and_place_goals(model1):
    graph, _, _ = model1
    joints = HumanHand("right").joint_names
    cfg = {
        loc.owner: loc.constraint
        for loc in graph.locate_constraints()
        if isinstance(loc.constraint, ConfigurationConstraint)
    }
    assert set(cfg) == {"n1", "n4", "n5"}  # Free, Place, Free goals
    for c in cfg.values():
        assert c.joints == joints and c.frames == ("right",)
        assert c.id.endswith(".open")


def test_set2_force_and_fingertip_constraints(model2):
    graph, report, _ = model2
    ids = [c.id for c in graph.iter_constraints()]
    forces = [c for c in graph.iter_constraints() if c.kind == "force"]
    assert forces
    fingers = {c.frames[0].split("/")[1].split(".")[0] for c in forces}
    # Thumb, index and middle press the box; ring and little touch it without force.
    assert fingers == {"thumb", "index", "middle"}
    assert not any("ring.tip" in i or "little.tip" in i or "ring.force" in i for i in ids)
    assert "n2.position.right/index.tip.box/top.box/top" in ids
    assert report.counts["force"] == len(forces)


def test_missing_glove_gives_no_finger_constraints(model_noglove):
    graph, report, _ = model_noglove
    assert [v["right"] for v in report.labels.values()] == [
        "Free",
        "Pick",
        "Transport",
        "Place",
        "Free",
    ]
    for c in graph.iter_constraints():
        assert c.kind not in ("force", "configuration", "grasp_quality"), c.id
        assert not any(f.endswith((".tip", ".force")) for f in c.frames), c.id
    prm = graph.provenance.params
    assert prm["supported"] == {"glove": [], "tactile": []}
    assert any("no data glove" in n for n in prm["notes"])
    assert set(prm["missing_modalities"]["demo_000"]) >= {"glove", "tactile"}


# --- the model file ------------------------------------------------------------------------------


def test_model_validates_and_round_trips(model1, model_noglove, tmp_path):
    # The smaller model keeps the four schema validations quick; frames come from model1.
    graph = model_noglove[0]
    path = tmp_path / "preliminary.yaml"
    save_graph(graph, path)
    assert validate_file(path) == []
    g2 = load_graph(path)
    assert [c.id for c in g2.iter_constraints()] == [c.id for c in graph.iter_constraints()]
    assert g2.provenance.stage == "deduce" and g2.provenance.code
    kinds = {f.id: f for f in model1[0].frames}
    assert kinds["right/wrist"].kind == "human"
    assert kinds["box/top"].kind == "object" and kinds["box/top"].parent == "box"
    st = kinds["start@n2/box/top"]
    assert st.kind == "start" and st.of == "box/top" and st.node == "n2"
    cf = [f for f in model1[0].frames if f.kind == "contact"]
    assert cf and all(f.parent in ("box", "plate") and f.pose is not None for f in cf)
    used = {f for c in model1[0].iter_constraints() for f in c.frames}
    assert used <= set(kinds)
    out = subprocess.run(
        [sys.executable, "-m", "pbd", "validate", str(path)],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=60,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_bad_params_are_one_line_errors(pick_place):
    demos, seg, _ = pick_place
    with pytest.raises(PbdError, match="unknown deduce parameter"):
        DeduceParams.from_mapping({"delta": 0.01})
    with pytest.raises(PbdError, match="order3"):
        DeduceParams(order3="quadratic")
    with pytest.raises(PbdError, match="constraint_set"):
        deduce_with_report(demos, seg, constraint_set=3, hands=["right"])
    with pytest.raises(PbdError, match="no derived streams"):
        deduce_with_report(demos[:1], seg, constraint_set=1, hands=["right"])


# --- the stage -----------------------------------------------------------------------------------


def _stage_inputs(tmp_path, pick_place):
    demos, seg, cfs = pick_place
    paths = []
    for d in demos:
        did = d.synced.metadata["pbd.demo"]["demo_id"]
        p = tmp_path / f"{did}.mcap"
        write_derived(
            p,
            d.synced,
            fingertips=d.fingertips,
            contacts=d.contacts,
            grasp_classes=d.grasp_classes,
        )
        paths.append(p)
    seg_path = tmp_path / "segmentation.yaml"
    save_segmentation(seg, seg_path)
    cf_path = tmp_path / "contact_frames.yaml"
    save_contact_frames(cfs, cf_path)
    task = {
        "format": "pbd.task/1",
        "task": "deduce_pick_place",
        "description": "synthetic pick and place",
        "scene": "grasp_yellow_salt_box",
        "robot": "adero",
        "constraint_set": 1,
        "hands": ["right"],
        "demonstrations": {"initial": {"recorded": [p.name for p in paths]}},
        "params": {"deduce": {"order3": "none", "kinds": {k: list(v) for k, v in FAST.items()}}},
    }
    task_path = tmp_path / "task.yaml"
    task_path.write_text(yaml.safe_dump(task, sort_keys=False))
    return paths, seg_path, cf_path, task_path


def test_stage_writes_and_refuses_hand_edited_model(tmp_path, pick_place):
    from stages.deduce import run

    paths, seg_path, cf_path, task_path = _stage_inputs(tmp_path, pick_place)
    out = tmp_path / "models" / "preliminary.yaml"
    summary = run(paths, seg_path, cf_path, task_path, out, progress=False)
    assert summary["nodes"] == 6 and summary["arcs"] == 5
    assert summary["constraints"] == sum(summary["counts"].values()) > 50
    g = load_graph(out)
    prov = g.provenance
    assert prov.stage == "deduce" and prov.params["order3"] == "none"
    names = [Path(p).name for p, _ in prov.inputs]
    assert names[:3] == ["demo_000.mcap", "demo_001.mcap", "demo_002.mcap"]
    assert all(len(h) == 64 for _, h in prov.inputs)
    # Re-running over its own output is allowed...
    run(paths, seg_path, cf_path, task_path, out, progress=False)
    # ...but a hand-edited model is not overwritten.
    text = out.read_text().replace("stage: deduce", "stage: manual", 1)
    out.write_text(text)
    with pytest.raises(PbdError, match="refusing to overwrite hand-edited model"):
        run(paths, seg_path, cf_path, task_path, out, progress=False)
    assert out.read_text() == text
