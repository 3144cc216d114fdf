"""``pbd plan``: exit code and a one-line reason on failure."""

from __future__ import annotations

import yaml

from pbd.cli import main
from pbd.graph import save_graph
from pbd.planning import pringles_grasp_graph


def test_unreachable_model_exits_1_with_one_line(tmp_path, capsys):
    model = tmp_path / "far.yaml"
    save_graph(pringles_grasp_graph(unreachable=True), model)
    out = tmp_path / "plan" / "plan.mcap"
    rc = main(
        ["plan", str(model), "--scene", "grasp_pringles", "--robot", "adero", "--seed", "3"]
        + ["--time-limit", "4", "--out", str(out), "--no-replay"]
    )
    assert rc == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("plan: failed: empty_goal_set at node n1")
    s = yaml.safe_load((out.parent / "summary.yaml").read_text())
    assert s["success"] is False and s["seed"] == 3 and s["reason"] == "empty_goal_set"


def test_bad_model_file_is_one_line_not_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: pbd.strategy_graph/1\nnodes: 3\n")
    rc = main(["plan", str(bad), "--scene", "grasp_pringles", "--out", str(tmp_path / "p.mcap")])
    assert rc == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("plan: failed:") and "bad.yaml" in err[0]
