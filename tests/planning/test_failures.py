"""Planner failures through ``pbd plan``: a result with a reason and statistics, never a raise.

The empty goal set (an unreachable pregrasp region) is covered in ``tests/cli/test_plan_cli.py``.
"""

from __future__ import annotations

import argparse
import dataclasses

import yaml

from pbd.cli._plan import cmd_plan
from pbd.graph import save_graph
from pbd.planning import add_plan_arguments, pringles_grasp_graph
from pbd.regions import Box


def _run(tmp_path, graph, time_limit: float, capsys) -> tuple[int, list[str], dict]:
    model = tmp_path / "model.yaml"
    save_graph(graph, model)
    out = tmp_path / "plan" / "plan.mcap"
    ap = argparse.ArgumentParser()
    add_plan_arguments(ap)
    args = ap.parse_args(
        [str(model), "--scene", "grasp_pringles", "--robot", "adero", "--seed", "0"]
        + ["--time-limit", str(time_limit), "--out", str(out), "--no-replay"]
    )
    rc = cmd_plan(args)
    err = capsys.readouterr().err.strip().splitlines()
    summary = yaml.safe_load((out.parent / "summary.yaml").read_text())
    return rc, err, summary


def test_time_out_is_a_result(tmp_path, capsys):
    # 1 s: enough to sample the pregrasp goals (about 0.1 s), not to plan all three segments.
    rc, err, s = _run(tmp_path, pringles_grasp_graph(), 1.0, capsys)
    assert rc == 1
    assert err[-1].startswith("plan: failed: timeout at node")
    assert s["success"] is False and s["reason"] == "timeout"
    assert s["failed_node"] in ("n1", "n2", "n3") and s["progress"] < 2
    assert s["constraint_stats"]["n1.position.right/palm.pringles"]["success"] > 0


def test_inconsistent_constraints_are_a_result(tmp_path, capsys):
    # A second palm region 24 cm above the first: each is reachable, both at once are not.
    g = pringles_grasp_graph()
    n1 = next(n for n in g.nodes if n.id == "n1")
    high = dataclasses.replace(
        n1.constraints[0],
        id="n1.position_high.right/palm.pringles",
        region=Box([0.0, -0.13, 0.35], [0.0, 0.0, 0.0], [-0.02, -0.03, -0.02], [0.02, 0.03, 0.02]),
    )
    n1 = dataclasses.replace(n1, constraints=(*n1.constraints, high))
    g = dataclasses.replace(g, nodes=tuple(n1 if n.id == "n1" else n for n in g.nodes))
    rc, err, s = _run(tmp_path, g, 3.0, capsys)
    assert rc == 1 and len(err) == 1
    # The least-squares projection lands between the regions, so neither holds alone: the
    # planner reports the set as empty rather than as inconsistent (either is a valid reason).
    assert s["reason"] in ("inconsistent_constraints", "empty_goal_set")
    assert err[-1].startswith(f"plan: failed: {s['reason']} at node n1")
    assert s["success"] is False and s["progress"] == 0 and s["failed_node"] == "n1"
    stats = s["constraint_stats"]
    for cid in ("n1.position.right/palm.pringles", "n1.position_high.right/palm.pringles"):
        assert stats[cid]["failure"] > 0


def test_unexpected_error_is_one_line_not_a_traceback(tmp_path, capsys, monkeypatch):
    import pbd.planning._plan_file as pf

    def boom(*_a, **_k):
        raise RuntimeError("solver exploded\nsecond line")

    monkeypatch.setattr(pf, "plan_in_scene", boom)
    model = tmp_path / "model.yaml"
    save_graph(pringles_grasp_graph(), model)
    ap = argparse.ArgumentParser()
    add_plan_arguments(ap)
    args = ap.parse_args(
        [str(model), "--scene", "grasp_pringles", "--out", str(tmp_path / "p.mcap"), "--no-replay"]
    )
    rc = cmd_plan(args)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1
    assert err[0] == "plan: failed: RuntimeError: solver exploded second line"
