"""Segmentation of the synthetic teacher's demonstrations of every task (§4.1.3, §4.2.1).

Per task three demonstrations of the ``initial`` set: the reference (demo 0, no mistake), one
with a forced missing pause and one with a forced extra pause. The pauses found must be the
teacher's (precision and recall >= 0.95, median timing error <= 0.1 s) and both mistaken
demonstrations must be rejected, no correct one. The ingest stops after its resample step
(what Eq. 4.1 reads; ``benchmarks/segment_tasks.py`` runs the whole ingest on larger sets).
"""

from __future__ import annotations

import pytest

from pbd.learning._segment_synth import teacher_task_segmentation
from pbd.tasks import list_tasks, task_path

#: Demo index to forced teacher mistake (None: none).
FORCED = {0: None, 1: "missing", 2: "extra"}


@pytest.mark.parametrize("name", list_tasks())
def test_segmentation_recovers_the_teachers_pauses(tmp_path, name):
    r = teacher_task_segmentation(
        task_path(name), tmp_path, n=len(FORCED), forced=FORCED, full_ingest=False
    )
    per_demo = {k: (v["n_true"], v["n_matched"], v["n_detected"]) for k, v in r["per_demo"].items()}
    assert r["precision"] >= 0.95, per_demo
    assert r["recall"] >= 0.95, per_demo
    assert r["median_timing_error"] <= 0.1
    assert sorted(r["mistake_demos"]) == ["demo_001", "demo_002"]
    assert r["mistakes_rejected"] == 1.0, [d.reason for d in r["result"].demos]
    assert r["false_rejections"] == []
    # The reasons name the mistake: one missing and one extra pause.
    res = r["result"]
    assert "missing pause near" in res.demo("demo_001").reason
    assert "extra pause at" in res.demo("demo_002").reason
