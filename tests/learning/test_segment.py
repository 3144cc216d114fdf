"""Segmentation at the teacher's pauses (§4.1.3, Eq. 4.1) and rejection (§4.2.1)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.cluster.hierarchy import fcluster, linkage

from pbd._errors import PbdError, SchemaError
from pbd.io import read_derived, write_derived
from pbd.learning import (
    Segmenter,
    cluster_times,
    dtw_path,
    estimate_noise,
    load_segmentation,
    noise_thresholds,
    save_segmentation,
    segmentation_scores,
)
from pbd.learning._segment_io import validate_document
from pbd.learning._segment_synth import min_jerk, synthetic_pause_demo
from stages import segment as segment_stage


def _demo_set(seed: int, n: int, n_pauses: int = 4, mistakes=None, task_seed: int = 0):
    """``n`` demonstrations of one synthetic task with noise scaled 0.5–1.0 of the spec."""
    rng = np.random.default_rng(seed)
    demos, gts = [], {}
    for i in range(n):
        did = f"demo_{i:03d}"
        s, gt = synthetic_pause_demo(
            rng,
            n_pauses,
            noise_scale=float(rng.uniform(0.5, 1.0)),
            mistake=(mistakes or {}).get(i),
            demo_id=did,
            task_seed=task_seed,
            variation=0.01,
        )
        demos.append(s)
        gts[did] = gt
    return demos, gts


def test_noise_thresholds_follow_the_noise_and_the_window():
    base = noise_thresholds(100.0)
    double = noise_thresholds(100.0, noise={"hand": 0.36e-3, "force": 0.1})
    assert double["hand"] == pytest.approx(2 * base["hand"], rel=1e-12)
    assert double["force"] == pytest.approx(2 * base["force"], rel=1e-12)
    assert double["finger"] == pytest.approx(base["finger"], rel=1e-12)
    longer = noise_thresholds(100.0, window=0.3)
    assert all(longer[k] < base[k] for k in base)
    # Pure sensor noise at the nominal level never exceeds the threshold over 20 s.
    rng = np.random.default_rng(3)
    sigma = 0.18e-3 / np.sqrt(3.0)
    x = rng.normal(0.0, sigma, (2000, 3))
    from scipy.signal import savgol_filter

    v = np.linalg.norm(savgol_filter(x, 15, 2, deriv=1, delta=0.01, axis=0), axis=1)[7:-7]
    assert v.max() < base["hand"]  # away from the ends, where the fit extrapolates
    assert np.median(v) > 0.2 * base["hand"]  # and the threshold is not absurdly loose


@pytest.mark.parametrize("scale", [0.5, 1.0, 2.5])
def test_estimate_noise_recovers_the_sensor_noise(scale):
    s, _ = synthetic_pause_demo(np.random.default_rng(12), 4, noise_scale=scale)
    est = estimate_noise(s)
    assert est["hand"] == pytest.approx(scale * 0.18e-3, rel=0.15)
    assert est["hand_rot"] == pytest.approx(scale * np.radians(0.5), rel=0.15)
    assert est["finger"] == pytest.approx(scale * np.radians(1.0), rel=0.15)
    # Forces are clipped at 0 N like a tactile pad's, which hides part of their noise.
    assert 0.6 * scale * 0.05 < est["force"] < 1.15 * scale * 0.05


def test_estimated_noise_keeps_pauses_of_noisier_sensors():
    rng = np.random.default_rng(13)
    demos, gts = [], {}
    for i in range(6):
        s, gt = synthetic_pause_demo(rng, 4, noise_scale=2.5, demo_id=f"demo_{i:03d}")
        demos.append(s)
        gts[f"demo_{i:03d}"] = gt
    est = Segmenter().fit(demos)
    assert est.noise_["hand"] == pytest.approx(2.5 * 0.18e-3, rel=0.15)
    scores = segmentation_scores(est.result_, gts)
    assert scores["recall"] >= 0.95 and scores["precision"] >= 0.95
    # The spec's thresholds are too tight for 2.5x the spec noise: pauses break up and vanish.
    spec = segmentation_scores(Segmenter(noise=None).fit(demos).result_, gts)
    assert spec["recall"] < 0.5


def test_thresholds_do_not_fire_on_moving_segments_but_cover_pauses():
    demos, gts = _demo_set(11, 6)
    seg = Segmenter()
    for s, gt in zip(demos, gts.values(), strict=True):
        still = seg.candidates(s)
        t = s.times
        v = np.linalg.norm(np.gradient(s.wrists["right"].positions, t, axis=0), axis=1)
        # Where the wrist moves faster than 5 cm/s (true speed, smoothed), nothing is still.
        true_v = np.convolve(v, np.ones(15) / 15, mode="same")
        assert not np.any(still & (true_v > 0.05))
        for a, b in gt["pauses"]:
            inside = (t > a + 0.02) & (t < b - 0.02)
            assert still[inside].mean() > 0.9


def test_cluster_times_merges_within_delta_time():
    t = np.array([0.0, 0.1, 0.55, 1.2, 1.21, 2.0])
    assert cluster_times(t, 0.5).tolist() == [0, 0, 0, 1, 1, 2]
    assert cluster_times(np.array([]), 0.5).size == 0


def test_segmenter_merges_pauses_closer_than_delta_time():
    s, gt = synthetic_pause_demo(np.random.default_rng(14), 3, move_range=(0.8, 0.9))
    fine = Segmenter().segment(s)
    assert len(fine.pauses) == 3
    # 0.8-0.9 s of motion between the still periods: delta_time = 1.2 s chains them all.
    coarse = Segmenter(delta_time=1.2).segment(s)
    assert len(coarse.points) == 2 and coarse.points[0].detected
    assert coarse.points[0].t_max == pytest.approx(fine.points[-1].t_max, abs=1e-9)
    assert coarse.points[0].t_min == pytest.approx(fine.points[0].t_min, abs=1e-9)
    assert not coarse.points[1].detected  # the sink is inserted at the last tick


@settings(deadline=None, max_examples=40)
@given(
    st.lists(st.floats(0.0, 20.0, allow_nan=False), min_size=2, max_size=60),
    st.floats(0.05, 2.0),
)
def test_cluster_times_equals_scipy_single_linkage(times, delta):
    t = np.sort(np.asarray(times))
    ours = cluster_times(t, delta)
    ref = fcluster(linkage(t[:, None], method="single"), t=delta, criterion="distance")
    # Same partition (labels may be numbered differently).
    assert len(set(zip(ours.tolist(), ref.tolist(), strict=True))) == len(set(ref.tolist()))
    assert len(set(ours.tolist())) == len(set(ref.tolist()))


def test_dtw_path_aligns_a_time_warped_copy():
    t = np.linspace(0.0, 1.0, 60)
    a = np.column_stack([np.sin(2 * np.pi * t), t])
    warp = min_jerk(t)  # same curve, different timing
    b = np.column_stack([np.sin(2 * np.pi * warp), warp])
    ia, ib, cost = dtw_path(a, b)
    assert (ia[0], ib[0]) == (0, 0) and (ia[-1], ib[-1]) == (59, 59)
    assert np.all(np.diff(ia) >= 0) and np.all(np.diff(ib) >= 0)
    assert np.all((np.diff(ia) + np.diff(ib)) >= 1)
    # The path follows the warp: b's sample j corresponds to a's time warp[j].
    assert np.max(np.abs(t[ia] - warp[ib])) < 0.08
    assert cost < 0.2 * dtw_path(a, b[::-1])[2]


def test_precision_recall_and_timing_on_synthetic_demos():
    demos, gts = [], {}
    for task in range(3):  # 12 demos, 3 tasks, noise 0.5–1.0 of the sensor spec
        d, g = _demo_set(100 + task, 4, n_pauses=3 + task, task_seed=task)
        demos += d
        gts.update({f"t{task}_{k}": v for k, v in g.items()})
    ids = list(gts)
    res = Segmenter().fit(demos, ids=ids).result_
    scores = segmentation_scores(res, gts)
    assert scores["n_true"] >= 40
    assert scores["precision"] >= 0.95
    assert scores["recall"] >= 0.95
    assert scores["median_timing_error"] <= 0.1


def test_mistaken_demos_are_rejected_with_the_time_of_the_mistake():
    demos, gts = _demo_set(7, 6, n_pauses=4, mistakes={2: "extra", 4: "missing"})
    res = Segmenter().fit(demos).result_
    assert res.reference == "demo_000"
    assert [d.accepted for d in res.demos] == [True, True, False, True, False, True]
    ref = res.demo("demo_000")
    extra = res.demo("demo_002")
    assert extra.reason.startswith("demo_002: 5 pauses, reference demo_000 has 4: extra pause at")
    (t_extra,) = [float(x) for x in re.findall(r"extra pause at ([0-9.]+) s", extra.reason)]
    assert abs(t_extra - gts["demo_002"]["mistake_time"]) < 0.3
    missing = res.demo("demo_004")
    assert "3 pauses, reference demo_000 has 4: missing pause near" in missing.reason
    found = re.search(r"near ([0-9.]+) s \(demo_000 pauses at ([0-9.]+) s", missing.reason)
    t_near, t_ref = (float(x) for x in found.groups())
    skipped = gts["demo_004"]["mistake_index"]  # 1-based planned pause the teacher skipped
    assert t_ref == pytest.approx(ref.points[skipped].t_avg, abs=0.006)
    # The expected time lies between the demo's points around the skipped subgoal.
    assert missing.points[skipped - 1].t_max < t_near < missing.points[skipped].t_min
    assert abs(t_near - gts["demo_004"]["mistake_time"]) < 0.6
    scores = segmentation_scores(res, gts)
    assert scores["mistakes_rejected"] == 1.0
    assert scores["false_rejections"] == []


def test_majority_reference_survives_a_mistaken_first_demo():
    demos, _ = _demo_set(8, 4, n_pauses=3, mistakes={0: "extra"})
    first = Segmenter().fit(demos).result_
    assert [d.accepted for d in first.demos] == [True, False, False, False]
    major = Segmenter(reference="majority").fit(demos).result_
    assert major.reference == "demo_001"
    assert [d.accepted for d in major.demos] == [False, True, True, True]


def test_source_and_sink_are_inserted_when_the_demo_does_not_rest():
    rng = np.random.default_rng(5)
    s, gt = synthetic_pause_demo(rng, 2, rest=0.0)
    seg = Segmenter().segment(s)
    assert seg.points[0].kind == "source" and not seg.points[0].detected
    assert seg.points[0].t_avg == pytest.approx(s.times[0])
    assert seg.points[-1].kind == "sink" and not seg.points[-1].detected
    assert len(seg.pauses) == 2
    rested = Segmenter().segment(synthetic_pause_demo(rng, 2)[0])
    assert rested.points[0].detected and rested.points[-1].detected


def test_segmentation_yaml_is_schema_valid_and_round_trips(tmp_path):
    demos, _ = _demo_set(9, 3, n_pauses=2, mistakes={2: "missing"})
    res = Segmenter().fit(demos).result_
    out = tmp_path / "segmentation.yaml"
    doc = save_segmentation(res, out, {"stage": "test"})
    validate_document(yaml.safe_load(out.read_text()), "segmentation.schema.json")
    back = load_segmentation(out)
    assert back.reference == res.reference
    assert [d.accepted for d in back.demos] == [True, True, False]
    assert back.demos[1].points[2].t_max == pytest.approx(res.demos[1].points[2].t_max, abs=1e-6)
    assert doc["subgoals"][1]["kind"] == "pause" and len(doc["subgoals"]) == 4
    bad = dict(doc)
    bad["demos"] = [dict(doc["demos"][0], accepted="yes")]
    with pytest.raises(SchemaError, match=r"demos\[0\]\.accepted"):
        validate_document(bad, "segmentation.schema.json", "x.yaml")
    (tmp_path / "broken.yaml").write_text("format: [unclosed")
    with pytest.raises(PbdError, match="broken.yaml"):
        load_segmentation(tmp_path / "broken.yaml")


def _write_set(tmp_path: Path, demos) -> list[Path]:
    paths = []
    for i, s in enumerate(demos):
        p = tmp_path / f"demo_{i:03d}.mcap"
        write_derived(p, s)
        paths.append(p)
    return paths


def test_stage_segment_reads_derived_files_and_fails_cleanly(tmp_path, capsys):
    demos, gts = _demo_set(10, 3, n_pauses=2)
    paths = _write_set(tmp_path, demos)
    assert read_derived(paths[0]).metadata["pbd.ground_truth"]["pauses"]
    out = tmp_path / "out" / "segmentation.yaml"
    assert segment_stage.main([*map(str, paths), "--out", str(out)]) == 0
    doc = yaml.safe_load(out.read_text())
    assert [d["id"] for d in doc["demos"]] == ["demo_000", "demo_001", "demo_002"]
    assert doc["n_accepted"] == 3 and doc["n_points"] == 4
    assert len(doc["provenance"]["inputs"]) == 3
    # No inputs, an unreadable file: one line naming the problem, exit 1, no output.
    out2 = tmp_path / "none.yaml"
    assert segment_stage.main(["--out", str(out2)]) == 1
    assert "no demonstrations" in capsys.readouterr().err
    junk = tmp_path / "demo_009.mcap"
    junk.write_bytes(b"not an mcap file")
    assert segment_stage.main([str(paths[0]), str(junk), "--out", str(out2)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "demo_009.mcap" in err
    assert not out2.exists()
    assert segment_stage.main([str(paths[0]), "--out", str(out2), "--param", "bogus=1"]) == 1
    assert "bogus" in capsys.readouterr().err
    # A recording shorter than the smoothing window: named by file and demo id.
    short = tmp_path / "demo_008.mcap"
    write_derived(
        short,
        dataclasses.replace(
            demos[0],
            times=demos[0].times[:8],
            wrists={
                k: dataclasses.replace(
                    w, times=w.times[:8], positions=w.positions[:8], quats=w.quats[:8]
                )
                for k, w in demos[0].wrists.items()
            },
            gloves={
                k: dataclasses.replace(g, times=g.times[:8], positions=g.positions[:8])
                for k, g in demos[0].gloves.items()
            },
            forces={
                k: dataclasses.replace(f, times=f.times[:8], forces=f.forces[:8])
                for k, f in demos[0].forces.items()
            },
            valid={k: v[:8] for k, v in demos[0].valid.items()},
        ),
    )
    assert segment_stage.main([str(paths[0]), str(short), "--out", str(out2)]) == 1
    err = capsys.readouterr().err
    assert "demo_008.mcap" in err and "smoothing window" in err and not out2.exists()


@pytest.fixture(scope="module")
def pour_in_demos(tmp_path_factory):
    """Three pour-in demonstrations of the synthetic teacher, ingested: a correct one, one with
    an extra pause and one with a missing pause (about 7 s each to synthesize and ingest), with
    their ground truth."""
    from pbd.learning import run_ingest
    from pbd.tasks import load_task
    from pbd.teacher import synthesize_demo, write_demo
    from pbd.world import load_scene, scene_path

    task_file = "workflows/tasks/pour_in.yaml"
    task = load_task(task_file)
    scene = load_scene(scene_path(task.scene_of("initial")))
    d = tmp_path_factory.mktemp("pour_in")
    paths, gts = [], {}
    for i, mistake in ((0, None), (4, "extra"), (5, "missing")):
        demo = synthesize_demo(
            task,
            "script",
            np.random.default_rng([1, i]),
            demo_id=f"demo_{i:03d}",
            scene=scene,
            mistake=mistake,
        )
        raw = write_demo(demo, d / f"raw_{i:03d}.mcap")
        run_ingest(raw, d / f"demo_{i:03d}.mcap", task_file)
        paths.append(d / f"demo_{i:03d}.mcap")
        gts[f"demo_{i:03d}"] = demo.ground_truth
    return paths, gts


def test_teacher_pour_in_demos(pour_in_demos, tmp_path):
    paths, gts = pour_in_demos
    res = segment_stage.run(paths, tmp_path / "segmentation.yaml")
    scores = segmentation_scores(res, gts)
    assert scores["precision"] >= 0.95 and scores["recall"] >= 0.9
    assert scores["median_timing_error"] <= 0.1
    assert [d.accepted for d in res.demos] == [True, False, False]
    # Extra pause: the reason's time lies in the phase the teacher interrupted.
    gt_extra = gts["demo_004"]
    a, b = gt_extra["phases"][gt_extra["mistake"]["phase"]]["t"]
    (t_extra,) = [float(x) for x in re.findall(r"extra pause at ([0-9.]+) s", res.demos[1].reason)]
    assert a < t_extra < b
    # Missing pause: the reason names the reference's pause after the skipped phase.
    gt_ref = gts["demo_000"]
    phase_end = gt_ref["phases"][gts["demo_005"]["mistake"]["phase"]]["t"][1]
    (ref_pause,) = [p for p in gt_ref["pauses"] if abs(p[0] - phase_end) < 0.05]
    (t_ref,) = [
        float(x) for x in re.findall(r"demo_000 pauses at ([0-9.]+) s", res.demos[2].reason)
    ]
    assert abs(t_ref - 0.5 * (ref_pause[0] + ref_pause[1])) < 0.1
