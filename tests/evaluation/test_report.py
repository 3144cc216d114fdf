"""The per-task report: tables from the segmentation and model, and its two figures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pbd.evaluation import constraint_counts, plot_regions, plot_segmentation, write_task_report
from pbd.graph import load_graph
from pbd.learning import deduce_with_report, synthetic_pick_place
from pbd.spatial import transform_from_pose

FAST = {k: ("hypercube",) for k in ("position", "orientation", "direction")}


@pytest.fixture(scope="module")
def learned():
    demos, seg = synthetic_pick_place(2, seed=3)
    graph, report = deduce_with_report(
        demos,
        seg,
        (),
        constraint_set=1,
        hands=["right"],
        name="pp",
        params={"kinds": FAST, "order3": "none"},
        created="2026-01-01T00:00:00+00:00",
    )
    ids = [d.demo_id for d in seg.demos]
    return dict(zip(ids, demos, strict=True)), seg, graph, report


def _is_picture(path):
    img = np.asarray(Image.open(path).convert("L"), dtype=float)
    return img.shape[0] > 100 and img.shape[1] > 100 and img.std() > 5.0


def test_report_lists_demos_counts_and_thesis_numbers(tmp_path, learned):
    demos, seg, graph, report = learned
    fig = plot_segmentation(demos, seg, tmp_path / "figures" / "segmentation.png")
    out = write_task_report(
        "pour_in",
        tmp_path / "report.md",
        segmentation=seg,
        graph=graph,
        model_path="models/pp/preliminary.yaml",
        deduce_summary={
            "counts_by_label": report.counts_by_label,
            "notes": ["a note"],
            "removed": {"trivial": 7, "equivalent": 11},
            "training_violations": 1,
            "violations": ["demo_000: n1.position.x: 1 of 10 steps outside (max distance 0.001)"],
            "demos": ["demo_000", "demo_001"],
        },
        figures=[fig],
    )
    text = out.markdown.read_text()
    counts = constraint_counts(graph)["type"]
    total = sum(counts.values())
    assert total > 0 and out.counts == dict(counts)
    for d in seg.demos:
        assert f"| {d.demo_id} | yes |" in text
    assert f"| **total** | {total} |" in text
    assert "| thesis | 174 |" in text and f"| pbd | {total} |" in text
    assert "![segmentation](figures/segmentation.png)" in text
    assert "- a note" in text
    assert "7 with all frames on one rigid body" in text and "11 equivalent" in text
    assert "(2 demos): **1 violations**" in text and "- demo_000: n1.position.x" in text
    assert _is_picture(fig)
    # atomic write: no temporary files left beside the outputs
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures", "report.md"]


def test_region_figure_draws_regions_in_world(tmp_path, learned):
    _, _, graph, _ = learned
    poses = {}
    for node in graph.nodes:
        for c in node.constraints:
            for f in c.frames[1:]:
                poses[f"{node.id}|{f}"] = transform_from_pose([0.8, 0.0, 0.75, 0.0, 0.0, 0.3])
    path = plot_regions(graph, poses, tmp_path / "regions.png")
    assert _is_picture(path)


def test_counts_of_the_fixture_model():
    g = load_graph(Path(__file__).parents[1] / "fixtures" / "pour_in_model.yaml")
    counts = constraint_counts(g)
    assert sum(counts["type"].values()) == 38  # 39 constraints, one inactive
    assert sum(counts["element"].values()) == 38
    assert counts["type"]["position"] == 12


def test_plan_section_reports_result_checks_and_frames(tmp_path):
    from pbd.evaluation import plan_section

    frame = tmp_path / "plan" / "frames" / "n1.png"
    frame.parent.mkdir(parents=True)
    frame.write_bytes(b"")
    ok = {
        "success": True,
        "reason": "solved",
        "robot": "adero",
        "scene": "pour_in",
        "seed": 3,
        "planning_time": 4.2,
        "time_limit": 30.0,
        "progress": 2,
        "order": ["n0", "n1", "n2", "n3"],
        "path_check": {"ok": True, "violated": [], "collisions": 0},
        "replay": {"success": True, "reason": ""},
        "deferred": {"count": 5},
    }
    text = plan_section(ok, [frame], tmp_path, plan_mcap="results/pour_in/plan/plan.mcap")
    assert "**solved**" in text and "adero / pour_in / 3" in text
    assert "| subgoals reached | 2 of 3 |" in text and "ok, 0 collisions" in text
    assert "`results/pour_in/plan/plan.mcap`" in text and "![n1](plan/frames/n1.png)" in text
    bad = {
        **ok,
        "success": False,
        "reason": "empty_goal_set",
        "progress": 0,
        "failed_node": "n2",
        "path_check": {},
        "replay": {},
    }
    text = plan_section(bad)
    assert "**failed** (empty_goal_set)" in text and "| failed at node | n2 |" in text
    assert "| physics replay | skipped |" in text
