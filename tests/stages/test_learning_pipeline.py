"""The learning stages end to end on a small task (issue 5: "the tests run the learning stages on
a small task in CI"): synthesize -> ingest -> segment -> contact_frames -> deduce -> report,
through each stage's ``run()`` as the Snakemake rules call them, with the default region bag."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from pbd._errors import PbdError
from pbd.cli import main as pbd_main
from pbd.graph import load_graph
from pbd.learning import default_grasp_classifier
from stages import contact_frames, deduce, ingest, report, segment, synthesize

REPO = Path(__file__).resolve().parents[2]
TASK = REPO / "workflows" / "tasks" / "grasp_becher.yaml"


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("grasp_becher")
    raw = synthesize.run(TASK, "initial", tmp / "raw", n=4, seed=10)
    classifier = default_grasp_classifier(seed=0, n_per_class=60)
    derived = []
    for r in raw:
        out = tmp / "ingest" / Path(r).name
        ingest.run(r, out, TASK, classifier=classifier)
        derived.append(out)
    seg_yaml = tmp / "segment" / "segmentation.yaml"
    seg = segment.run(derived, seg_yaml)
    cf_yaml = tmp / "contact_frames" / "contact_frames.yaml"
    contact_frames.run(derived, seg_yaml, cf_yaml)
    model = tmp / "models" / "preliminary.yaml"
    summary_yaml = tmp / "deduce" / "summary.yaml"
    summary = deduce.run(
        derived, seg_yaml, cf_yaml, TASK, model, summary_yaml=summary_yaml, progress=False
    )
    md = report.run(
        "grasp_becher",
        derived,
        seg_yaml,
        model,
        tmp / "report.md",
        summary_yaml=summary_yaml,
        sides=("right",),
    )
    return {
        "tmp": tmp,
        "seg": seg,
        "model": model,
        "summary": summary,
        "summary_yaml": summary_yaml,
        "report": md,
        "derived": derived,
        "seg_yaml": seg_yaml,
        "cf_yaml": cf_yaml,
    }


def test_segmentation_keeps_the_three_subgoals(pipeline):
    seg = pipeline["seg"]
    accepted = [d for d in seg.demos if d.accepted]
    assert len(accepted) >= 3
    # source, pregrasp, grasp, lifted (sink)
    assert all(len(d.points) == 4 for d in accepted)


def test_model_is_valid_and_labelled_free_pick_transport(pipeline, capsys):
    assert pbd_main(["validate", str(pipeline["model"])]) == 0
    g = load_graph(pipeline["model"])
    assert [a.id for a in g.arcs] == ["n0->n1", "n1->n2", "n2->n3"]
    labels = pipeline["summary"]["labels"]
    assert [labels[a]["right"] for a in ("n0->n1", "n1->n2", "n2->n3")] == [
        "Free",
        "Pick",
        "Transport",
    ]
    assert g.provenance.stage == "deduce"
    assert pbd_main(["info", str(pipeline["model"])]) == 0
    assert "n2->n3" in capsys.readouterr().out


def test_every_training_demo_satisfies_every_constraint(pipeline):
    s = yaml.safe_load(pipeline["summary_yaml"].read_text())
    assert s["training_violations"] == 0, s["violations"]
    assert s["constraints"] == sum(s["counts"].values()) > 0
    # The Pick goal carries a grasp-quality constraint, Free goals a preshape.
    assert s["counts"].get("grasp_quality", 0) == 1
    assert s["counts"].get("configuration", 0) >= 1


def test_report_lists_counts_and_pictures(pipeline):
    text = Path(pipeline["report"]).read_text()
    assert "grasp_becher" in text
    assert str(pipeline["summary"]["constraints"]) in text
    pngs = list(Path(pipeline["report"]).parent.rglob("*.png"))
    assert pngs, "the report has no pictures"


def test_rerun_refuses_a_hand_edited_model(pipeline, tmp_path):
    edited = tmp_path / "preliminary.yaml"
    doc = yaml.safe_load(pipeline["model"].read_text())
    doc["provenance"]["stage"] = "manual"
    edited.write_text(yaml.safe_dump(doc))
    before = edited.read_bytes()
    with pytest.raises(PbdError, match="refusing to overwrite hand-edited model"):
        deduce.run(
            pipeline["derived"],
            pipeline["seg_yaml"],
            pipeline["cf_yaml"],
            TASK,
            edited,
            progress=False,
            check=False,
        )
    assert edited.read_bytes() == before
