"""Stage ``plan``: a grasp model planned, densified, written, re-checked and replayed; failures
as results; the robot mapping of a bimanual model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from pbd.graph import load_graph, save_graph
from pbd.io import read_plan_file, step_sizes
from pbd.planning import map_to_robot, plan_in_scene, pringles_grasp_graph, timed_path
from pbd.world import load_robot, load_scene, scene_path
from stages.plan import run

FIXTURES = Path(__file__).parents[1] / "fixtures"


@pytest.fixture(scope="module")
def adero():
    return load_robot("adero")


@pytest.fixture(scope="module")
def grasp_model(tmp_path_factory):
    p = tmp_path_factory.mktemp("model") / "grasp.yaml"
    save_graph(pringles_grasp_graph(), p)
    return p


@pytest.fixture(scope="module")
def planned(grasp_model, tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "plan.mcap"
    # A goal budget that sampling never hits (it stops at max_goals): the same plan on a fast
    # and on a loaded machine.
    return out, run(
        grasp_model, "grasp_pringles", "adero", out, seed=0, time_limit=300, goal_time=120
    )


def test_grasp_model_plans_checks_and_replays(planned, adero):
    out, s = planned
    assert s["success"] and s["planned"] and s["reason"] == "solved", s["reason"]
    assert s["progress"] == 3 and s["order"] == ["n0", "n1", "n2", "n3"]
    assert s["planning_time"] <= 30.0
    pc = s["path_check"]
    # Zero violations beyond the tolerance and zero collisions along the dense path.
    assert pc["ok"] and pc["violated"] == [] and pc["unchecked"] == []
    assert pc["collisions"] == 0
    assert pc["max_step_m"] <= 0.01 + 1e-9 and pc["max_step_deg"] <= 1.0 + 1e-6
    assert max(pc["max_distance"].values()) <= 1e-3
    # The plan reads back with the grasp attachment and replays in physics.
    pf = read_plan_file(out)
    plan = pf.plan
    assert plan.joint_names == adero.joint_names and plan.n == s["samples"]
    d, a = step_sizes(plan, adero.kinematics())
    assert d.max() <= 0.01 + 1e-9 and np.degrees(a.max()) <= 1.0 + 1e-6
    (att,) = plan.attachments
    assert att.object == "pringles" and att.link == "right/palm"
    assert att.start == pytest.approx(s["node_times"]["n2"], abs=1e-4)
    # While attached the can keeps its pose in the palm; at the end it is ~10 cm higher.
    z = plan.object_poses["pringles"][:, 2, 3]
    assert 0.07 - 1e-3 <= z[-1] - z[0] <= 0.13 + 1e-3
    assert plan.metadata["success"] is True and plan.metadata["robot"] == "adero"
    assert yaml.safe_load(pf.scene_yaml)["name"] == "grasp_pringles"
    rp = s["replay"]
    assert rp["success"], rp["reason"]
    assert rp["constraints"]["ok"], rp["constraints"]["reason"]
    # The grasp quality of the Pick goal is evaluated and listed with the deferred ones.
    assert "n2.grasp_quality.pringles.right" in s["grasp_quality"]
    ids = [c["id"] for c in s["deferred"]["constraints"]]
    assert ids == ["n2.grasp_quality.pringles.right"] and s["deferred"]["count"] == 1
    on_disk = yaml.safe_load((out.parent / "summary.yaml").read_text())
    assert on_disk["success"] is True and on_disk["constraint_stats"] == s["constraint_stats"]


def test_second_seed_in_the_nominal_scene(adero):
    scene = load_scene(scene_path("grasp_pringles"))
    sp = plan_in_scene(pringles_grasp_graph(), scene, adero, seed=1, time_limit=300, goal_time=120)
    assert sp.result.success, sp.result.reason
    assert sp.collision.plan_collisions(sp.plan, sp.touch_from) == []
    # Every reached node holds at its time in the dense plan.
    for node in sp.mapping.graph.nodes:
        i = int(np.argmin(np.abs(sp.plan.times - sp.node_times[node.id])))
        assert abs(sp.plan.times[i] - sp.node_times[node.id]) < 1e-9


def test_unreachable_node_is_an_empty_goal_set(tmp_path):
    model = tmp_path / "far.yaml"
    save_graph(pringles_grasp_graph(unreachable=True), model)
    s = run(model, "grasp_pringles", "adero", tmp_path / "p.mcap", seed=0, time_limit=5)
    assert not s["success"] and s["reason"] == "empty_goal_set"
    assert s["progress"] == 0 and s["failed_node"] == "n1"
    assert s["constraint_stats"]["n1.position.right/palm.pringles"]["success"] == 0
    # The MCAP still exists (the start), and so does the summary.
    assert read_plan_file(tmp_path / "p.mcap").plan.n >= 1
    assert (tmp_path / "summary.yaml").exists()


def test_pour_in_mapping_defers_finger_constraints(adero):
    m = map_to_robot(load_graph(FIXTURES / "pour_in_model.yaml"), adero)
    assert m.sides == ("left", "right")
    picks = {(g.object, g.side, g.pick, g.place) for g in m.grasps}
    assert picks == {("bottle", "right", "n1", "n5"), ("cup", "left", "n1", None)}
    kinds = {d.kind for d in m.deferred}
    assert {"force", "contact_distance", "configuration", "grasp_quality"} <= kinds
    planned = {c.id for n in m.graph.nodes for c in n.constraints}
    assert "n1.position.right/palm.bottle" in planned
    assert not planned & {d.id for d in m.deferred}
    total = sum(len(n.constraints) for n in load_graph(FIXTURES / "pour_in_model.yaml").nodes)
    total += sum(len(a.constraints) for a in load_graph(FIXTURES / "pour_in_model.yaml").arcs)
    arcs = sum(len(a.constraints) for a in m.graph.arcs)
    assert len(planned) + arcs + len(m.deferred) == total
    assert dict(m.start_frames)["start@n1/bottle/bottom"] == ("n1", "bottle/bottom")


def test_timed_path_orders_segments():
    a = np.zeros((1, 2))
    b = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.5]])
    c = np.array([[1.0, 0.5]])
    t, Q, ends = timed_path([a, b, c], joint_speed=0.5, min_segment_time=0.5, pause=0.2)
    assert np.all(np.diff(t) > 0)
    assert ends[0] == 0 and t[0] == 0.0
    np.testing.assert_allclose(Q[ends[1]], [1.0, 0.5])
    # Segment b moves 1 rad on its largest joint: at a peak speed of 0.5 rad/s with the
    # sinusoidal scaling that takes pi s, then it holds for 0.2 s; c stands still for 0.5 s.
    assert t[ends[1]] - t[ends[0]] == pytest.approx(np.pi + 0.2)
    assert t[ends[2]] - t[ends[1]] == pytest.approx(0.5)
    # Every planned sample is on the timed path (it follows the planned lines) ...
    assert all(np.min(np.abs(Q - p).max(axis=1)) < 1e-12 for p in b)
    # ... at most at the joint speed, starting and ending at rest, and holding at the end.
    speed = np.abs(np.diff(Q, axis=0)).max(axis=1) / np.diff(t)
    assert speed.max() == pytest.approx(0.5, rel=0.02)
    assert speed[0] < 0.05 and speed[ends[1] - 2] < 0.05
    assert speed[ends[1] - 1] == 0.0
    # Samples at most 0.05 s apart while moving.
    assert np.diff(t[: ends[1] - 1]).max() <= 0.05 + 1e-9
