"""The synthetic teacher: recordings, determinism, pauses, rigid grasps, forces, mistakes."""

from __future__ import annotations

import argparse
import json

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader
from scipy.signal import savgol_filter

from pbd._errors import PbdError
from pbd.cli import _synth
from pbd.io import DEMO_CHANNELS, read_recording
from pbd.spatial import matrix_from_quat
from pbd.tasks import list_tasks, load_task, task_path
from pbd.teacher import min_jerk, synthesize, synthesize_demo, write_demo
from pbd.teacher._plan import warp_times

FINGERS = ("thumb", "index", "middle", "ring", "little")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pbd")
    _synth.register(parser.add_subparsers(dest="command"))
    return parser


@pytest.fixture(scope="module")
def pour_in():
    return load_task(task_path("pour_in"))


@pytest.fixture(scope="module")
def pour_demo(pour_in):
    return synthesize_demo(pour_in, "script", np.random.default_rng([1, 0]))


def _speed(times: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Wrist speed (n,) after a 0.11 s Savitzky-Golay smoothing of the noisy tracker."""
    p = savgol_filter(positions, 11, 2, axis=0)
    return np.linalg.norm(np.gradient(p, times, axis=0), axis=1)


def test_cli_writes_schema_valid_recordings(tmp_path, capsys):
    args = _parser().parse_args(
        ["synth", "pour_in", "--n", "2", "--seed", "5", "--out", str(tmp_path), "--quiet"]
    )
    assert args.func(args) == 0
    assert "wrote 2 demonstrations of pour_in/initial" in capsys.readouterr().out
    paths = sorted(tmp_path.glob("*.mcap"))
    assert [p.name for p in paths] == ["demo_000.mcap", "demo_001.mcap"]
    for path in paths:
        rec = read_recording(path)
        assert set(rec.wrists) == set(rec.gloves) == set(rec.forces) == {"left", "right"}
        assert {"bottle", "cup", "table"} <= set(rec.objects)
        assert rec.metadata["pbd.demo"]["task"] == "pour_in"
        assert rec.metadata["pbd.ground_truth"]["script_pauses"] == 10
        assert np.median(np.diff(rec.wrists["right"].times)) == pytest.approx(0.01, abs=1e-6)
        assert np.median(np.diff(rec.gloves["left"].times)) == pytest.approx(1 / 90, abs=1e-6)
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            topics = {ch.topic: ch for ch in summary.channels.values()}
            assert set(topics) == set(DEMO_CHANNELS)
            validators = {
                t: jsonschema.Draft202012Validator(json.loads(summary.schemas[ch.schema_id].data))
                for t, ch in topics.items()
            }
            n = 0
            for _s, ch, msg in reader.iter_messages():
                validators[ch.topic].validate(json.loads(msg.data))
                n += 1
            assert n > 5000


def test_cli_bad_task_is_one_line_error(tmp_path):
    args = _parser().parse_args(["synth", "no_such_task", "--out", str(tmp_path)])
    with pytest.raises(PbdError, match="no task file 'no_such_task'"):
        args.func(args)
    args = _parser().parse_args(["synth", "pour_in", "--set", "tests", "--out", str(tmp_path)])
    with pytest.raises(PbdError, match="no demonstration set 'tests'"):
        args.func(args)
    assert not list(tmp_path.iterdir())


def test_same_seed_same_bytes_and_demo_subset(tmp_path, pour_in):
    a = synthesize(pour_in, "initial", 2, 7, tmp_path / "a", duration_scale=0.5)
    b = synthesize(pour_in, "initial", 2, 7, tmp_path / "b", duration_scale=0.5)
    c = synthesize(pour_in, "initial", 2, 7, tmp_path / "c", duration_scale=0.5, only=["demo_001"])
    d = synthesize(pour_in, "initial", 1, 8, tmp_path / "d", duration_scale=0.5)
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert c[0].read_bytes() == a[1].read_bytes()
    assert a[0].read_bytes() != a[1].read_bytes()
    assert d[0].read_bytes() != a[0].read_bytes()


def test_pauses_are_still_and_motion_is_not(pour_demo):
    gt = pour_demo.ground_truth
    assert gt["n_pauses"] == gt["script_pauses"] == 10 and not gt["is_mistake"]
    for side in ("left", "right"):
        t, p, _q = pour_demo.wrist[side]
        v = _speed(t, p)
        for a, b in gt["pauses"]:
            inside = (t > a + 0.03) & (t < b - 0.03)
            assert inside.sum() >= 5
            assert v[inside].max() < 0.02, (side, a, b, v[inside].max())
        tf, f = pour_demo.tactile[side]
        tg, qg = pour_demo.glove[side]
        for a, b in gt["pauses"]:
            inside = (tf > a + 0.03) & (tf < b - 0.03)
            # Forces hold still in a pause: spread within the 0.02 N sensor noise.
            assert np.all(np.ptp(f[inside], axis=0) < 0.15)
            ing = (tg > a + 0.03) & (tg < b - 0.03)
            assert np.all(np.ptp(qg[ing], axis=0) < 0.05)
    t, p, _ = pour_demo.wrist["right"]
    phases = [ph for ph in gt["phases"] if ph["hand"] == "right" and ph["kind"] == "transport"]
    for ph in phases:
        inside = (t > ph["t"][0]) & (t < ph["t"][1])
        assert _speed(t, p)[inside].max() > 0.15


def test_grasped_object_moves_rigidly_with_the_wrist(tmp_path, pour_demo):
    path = write_demo(pour_demo, tmp_path / "d.mcap")
    rec = read_recording(path)
    ((obj, t_on, t_off),) = pour_demo.ground_truth["holds"]["right"]
    assert obj == "bottle"
    wr, ob = rec.wrists["right"], rec.objects["bottle"]
    held = (ob.times > t_on + 0.05) & (ob.times < t_off - 0.05)
    assert held.sum() > 10
    idx = np.searchsorted(wr.times, ob.times[held])
    Rw = matrix_from_quat(wr.quats[idx])
    rel = np.einsum("nji,nj->ni", Rw, ob.positions[held] - wr.positions[idx])
    # Vision noise is 1 mm per axis and the samples are up to 5 ms apart: a few mm at most.
    assert np.max(np.std(rel, axis=0)) < 0.004
    # The bottle travels far while held (it is carried, not left behind).
    assert np.ptp(ob.positions[held], axis=0).max() > 0.2
    free = ob.times < t_on - 0.1
    assert np.ptp(ob.positions[free], axis=0).max() < 0.01


def test_tactile_forces_only_in_contact(pour_demo):
    for side in ("left", "right"):
        t, f = pour_demo.tactile[side]
        contacts = pour_demo.ground_truth["contacts"][side]
        assert contacts
        in_contact = np.zeros(f.shape, dtype=bool)
        for finger, a, b in contacts:
            in_contact[:, FINGERS.index(finger)] |= (t > a) & (t < b)
        assert np.all(f[~in_contact] == 0.0)
        assert np.all(f >= 0.0)
        for finger, a, b in contacts:
            mid = (t > a + 0.4) & (t < b - 0.4)
            assert np.median(f[mid, FINGERS.index(finger)]) > 0.5


@pytest.mark.parametrize("kind, delta", [("missing", -1), ("extra", 1)])
def test_mistake_changes_the_pause_count(pour_in, kind, delta):
    demo = synthesize_demo(pour_in, "script", np.random.default_rng([3, 1]), mistake=kind)
    gt = demo.ground_truth
    assert gt["is_mistake"] and gt["mistake"]["kind"] == f"{kind}_pause"
    assert gt["n_pauses"] == gt["script_pauses"] + delta == len(gt["pauses"])
    t, p, _ = demo.wrist["right"]
    v = _speed(t, p)
    for a, b in gt["pauses"]:
        inside = (t > a + 0.03) & (t < b - 0.03)
        assert v[inside].max() < 0.02
    if kind == "missing":
        # Where the pause was dropped the hands do not come to rest: no still 0.1 s window.
        k = gt["mistake"]["phase"]
        end = gt["phases"][k]["t"][1]
        speeds = []
        for s in ("left", "right"):
            # Each stream has its own clock offset: its own time mask.
            ts, ps, _ = demo.wrist[s]
            near = (ts > end - 0.05) & (ts < end + 0.05)
            speeds.append(_speed(ts, ps)[near].max())
        assert max(speeds) > 0.02


def test_mistake_share_is_drawn_per_demo(pour_in):
    flags = [
        synthesize_demo(
            pour_in, "script", np.random.default_rng([9, i]), mistakes=0.5, duration_scale=0.3
        ).ground_truth["is_mistake"]
        for i in range(8)
    ]
    assert 0 < sum(flags) < 8


def test_min_jerk_profile_and_warp():
    s = min_jerk(np.linspace(-0.5, 1.5, 9))
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) >= 0)
    assert min_jerk(0.5) == pytest.approx(0.5)
    t = np.linspace(0.0, 5.0, 5001)
    w = warp_times(t, (1.0, 0.3, 0.4))
    assert np.all(np.diff(w) >= -1e-12)
    hold = (t > 1.31) & (t < 1.69)
    assert np.ptp(w[hold]) < 1e-9
    assert w[-1] == pytest.approx(5.0 - 0.7, abs=1e-9)


@pytest.mark.parametrize("name", list_tasks())
def test_every_task_synthesizes(tmp_path, name):
    task = load_task(task_path(name))
    for set_name in task.sets:
        paths = synthesize(task, set_name, 1, 3, tmp_path / set_name, duration_scale=0.4)
        rec = read_recording(paths[0])
        gt = rec.metadata["pbd.ground_truth"]
        assert gt["n_pauses"] == gt["script_pauses"] or gt["is_mistake"]
        assert set(rec.wrists) == {"left", "right"}


def test_dispatcher_prints_one_line_and_exits_1(monkeypatch, capsys, tmp_path):
    import pbd.cli

    if "pbd.cli._synth" not in pbd.cli._COMMAND_MODULES:  # registered by the dispatcher now
        monkeypatch.setattr(
            pbd.cli, "_COMMAND_MODULES", (*pbd.cli._COMMAND_MODULES, "pbd.cli._synth")
        )
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: pbd.task/1\ntask: bad\n")
    assert pbd.cli.main(["synth", str(bad), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"pbd: {bad}: (top level): ")
    assert not (tmp_path / "o").exists()


def test_vision_drops_out_while_held_or_occluded(pour_demo):
    gt = pour_demo.ground_truth
    tv = pour_demo.vision_times
    assert np.median(np.diff(tv)) == pytest.approx(1 / 15, abs=1e-9)
    ((obj, t_on, t_off),) = gt["holds"]["right"]
    held = (tv > t_on) & (tv < t_off)
    vis = pour_demo.visible[obj]
    assert vis[~held].mean() > vis[held].mean() + 0.2
    assert 0.9 < pour_demo.visible["table"].mean() < 1.0
