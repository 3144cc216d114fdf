"""Resampling to one clock, velocities, and the derived-stream file."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest
from _io_helpers import make_demo, write_pbd
from mcap.reader import make_reader
from scipy.spatial.transform import Rotation

from pbd.io import (
    Contacts,
    ForceStream,
    JointStream,
    PoseStream,
    Recording,
    RecordingError,
    read_derived,
    read_recording,
    resample,
    stream_velocities,
    write_derived,
)


def _linear_recording() -> tuple[Recording, np.ndarray, np.ndarray]:
    """Wrist moving linearly and turning at a constant rate about z; streams on odd clocks."""
    tw = np.arange(0.003, 2.0, 0.0107)
    v, wz = np.array([0.1, -0.2, 0.05]), 0.7
    wrist = PoseStream(
        tw,
        np.outer(tw, v) + [0.3, 0.0, 0.9],
        Rotation.from_rotvec(np.outer(tw, [0, 0, wz])).as_quat(),
        "world",
        "/w",
    )
    tg = np.arange(0.0, 2.1, 1 / 90)
    glove = JointStream(tg, np.outer(tg, np.linspace(0.1, 2.0, 20)), channel="/g")
    tf = np.arange(0.01, 1.895, 0.01)
    forces = ForceStream(tf, np.outer(tf, np.arange(1.0, 6.0)), channel="/f")
    rec = Recording(
        "mem", 0, wrists={"right": wrist}, gloves={"right": glove}, forces={"right": forces}
    )
    return rec, v, np.array([0.0, 0.0, wz])


def test_clock_spans_the_wrists_and_linear_signals_are_exact():
    rec, v, w = _linear_recording()
    s = resample(rec, rate=50.0)
    # Wrist samples span [0.003, 1.9932] s: the clock is that span snapped to the 50 Hz grid.
    assert s.times[0] == pytest.approx(0.02) and s.times[-1] == pytest.approx(1.98)
    np.testing.assert_allclose(np.diff(s.times), 0.02, atol=1e-12)
    wr = s.wrists["right"]
    np.testing.assert_allclose(wr.positions, np.outer(s.times, v) + [0.3, 0.0, 0.9], atol=1e-12)
    angle = Rotation.from_quat(wr.quats).as_rotvec()[:, 2]
    np.testing.assert_allclose(angle, 0.7 * s.times, atol=1e-9)
    np.testing.assert_allclose(
        s.gloves["right"].positions, np.outer(s.times, np.linspace(0.1, 2.0, 20)), atol=1e-12
    )
    # The tactile stream ends at 1.89 s, 90 ms (> 50 ms max_gap) before the clock: measured up
    # to there, its last value held and flagged after.
    inside = s.times <= 1.89 + 1e-9
    assert np.array_equal(s.valid["forces/right"], inside) and inside.sum() == s.times.size - 5
    np.testing.assert_allclose(
        s.forces["right"].forces[inside],
        np.outer(s.times[inside], np.arange(1.0, 6.0)),
        atol=1e-12,
    )
    np.testing.assert_allclose(
        s.forces["right"].forces[~inside], np.tile(1.89 * np.arange(1.0, 6.0), (5, 1))
    )
    assert s.valid["wrist/right"].all() and s.valid["glove/right"].all()
    (g,) = s.gaps
    assert (g.channel, g.reason) == ("/f", "outside stream")
    assert g.t_start == pytest.approx(1.89) and g.t_end == pytest.approx(1.98)
    vel = stream_velocities(s)
    np.testing.assert_allclose(vel["wrist/right"][:, :3], np.tile(v, (s.times.size, 1)), atol=1e-9)
    np.testing.assert_allclose(vel["wrist/right"][:, 3:], np.tile(w, (s.times.size, 1)), atol=1e-9)
    np.testing.assert_allclose(
        vel["forces/right"][inside][:-1],
        np.tile(np.arange(1.0, 6.0), (inside.sum() - 1, 1)),
        atol=1e-9,
    )


def test_object_outside_its_own_time_range_does_not_cut_the_clock():
    """Vision sees the bottle only from 0.5 s to 1.2 s of a 2 s demonstration."""
    tw = np.arange(0.0, 2.0 + 1e-9, 0.01)
    wrist = PoseStream(tw, np.zeros((tw.size, 3)), np.tile([0, 0, 0, 1.0], (tw.size, 1)))
    tv = np.arange(0.5, 1.2 + 1e-9, 1 / 15)
    p = np.outer(tv, [0.1, 0.0, 0.0]) + [0.5, 0.0, 0.8]
    bottle = PoseStream(
        tv, p, Rotation.from_rotvec(np.outer(tv, [0, 0, 1.0])).as_quat(), "world", "/vision"
    )
    # The cup's last sample is 0.2 s before the wrists' (< 0.3 s max_gap): bridged silently.
    cup = PoseStream(np.array([0.0, 1.8]), np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1)))
    rec = Recording("mem", 0, wrists={"left": wrist}, objects={"bottle": bottle, "cup": cup})
    s = resample(rec, max_gap={"object/cup": 2.0})
    assert s.valid["object/cup"].all()
    assert s.times[0] == 0.0 and s.times[-1] == pytest.approx(2.0) and s.times.size == 201
    ok = s.valid["object/bottle"]
    inside = (s.times >= tv[0] - 1e-9) & (s.times <= tv[-1] + 1e-9)
    assert np.array_equal(ok, inside) and s.valid["wrist/left"].all()
    b = s.objects["bottle"]
    np.testing.assert_allclose(
        b.positions[s.times < tv[0]], np.tile(p[0], ((s.times < 0.5).sum(), 1))
    )
    np.testing.assert_allclose(b.positions[s.times > tv[-1]][-1], p[-1], atol=1e-12)
    np.testing.assert_allclose(b.quats[-1], bottle.quats[-1], atol=1e-12)
    np.testing.assert_allclose(
        b.positions[inside],
        np.interp(s.times[inside], tv, p[:, 0])[:, None] * [1, 0, 0] + [0, 0, 0.8],
        atol=1e-12,
    )
    assert [(g.channel, g.reason) for g in s.gaps] == [("/vision", "outside stream")] * 2
    first, last = s.gaps
    assert first.t_start == 0.0 and first.t_end == pytest.approx(tv[0])
    assert last.t_start == pytest.approx(tv[-1]) and last.t_end == pytest.approx(2.0)


def test_short_gaps_bridged_long_gaps_flagged():
    rec, _, _ = _linear_recording()
    w = rec.wrists["right"]
    keep = (w.times < 0.5) | (w.times > 0.53)  # 43 ms hole: bridged at the 50 ms default
    keep &= (w.times < 1.0) | (w.times > 1.2)  # 0.2 s hole: flagged
    holey = PoseStream(w.times[keep], w.positions[keep], w.quats[keep], "world", "/w")
    rec2 = Recording("mem", 0, wrists={"right": holey}, gloves=rec.gloves, forces=rec.forces)
    s = resample(rec2)
    bad = ~s.valid["wrist/right"]
    assert bad.any()
    assert s.times[bad].min() > 0.99 and s.times[bad].max() < 1.21
    (g,) = (g for g in s.gaps if g.reason == "dropout")  # plus the tactile stream's early end
    assert g.channel == "/w" and g.t_start < 1.0 < 1.2 < g.t_end and g.duration < 0.23
    # Values are still interpolated across the flagged gap (no holes in the arrays).
    assert np.isfinite(s.wrists["right"].positions).all()
    assert resample(rec2, max_gap={"wrist": 0.5}).valid["wrist/right"].all()
    assert not resample(rec2, max_gap=0.01).valid["wrist/right"].all()


def test_without_wrists_the_clock_spans_all_streams():
    a = ForceStream(np.array([0.0, 1.0]), np.zeros((2, 5)), channel="/a")
    b = ForceStream(np.array([2.0, 3.0]), np.ones((2, 5)), channel="/b")
    s = resample(Recording("x.mcap", 0, forces={"left": a, "right": b}), 10.0, max_gap=1.5)
    assert s.times[0] == 0.0 and s.times[-1] == pytest.approx(3.0) and s.times.size == 31
    assert s.valid["forces/left"].sum() == 11 and s.valid["forces/right"].sum() == 11
    assert [(g.channel, g.reason) for g in s.gaps] == [
        ("/a", "outside stream"),
        ("/b", "outside stream"),
    ]


def test_clock_span_without_a_tick():
    a = ForceStream(np.array([0.001, 0.004]), np.zeros((2, 5)), channel="/a")
    rec = Recording("x.mcap", 0, forces={"left": a})
    with pytest.raises(RecordingError, match="x.mcap: streams span no tick of the 100 Hz clock"):
        resample(rec)


def test_derived_round_trip_and_schema_validity(tmp_path):
    d = make_demo(duration=1.0, seed=40)
    lost = (d.t_vision > 0.3) & (d.t_vision < 0.7)
    d.visible = {oid: ~lost for oid in d.objects}
    s = resample(read_recording(write_pbd(tmp_path / "raw.mcap", d)))
    m = s.times.size
    rng = np.random.default_rng(0)
    tips = {f"right.{f}": np.tile(np.eye(4), (m, 1, 1)) for f in ("thumb", "index")}
    tips["right.index"][:, :3, 3] = rng.normal(size=(m, 3))
    tips["right.index"][:, :3, :3] = Rotation.random(m, random_state=1).as_matrix()
    steps = np.sort(rng.integers(0, m, 7))
    contacts = Contacts(
        steps,
        tuple(f"o{i}" for i in range(7)),
        rng.normal(size=(7, 3)),
        rng.normal(size=(7, 3)),
        ("bottle",) * 7,
        rng.normal(size=(7, 3)),
        rng.normal(size=(7, 3)),
        rng.uniform(0, 0.005, 7),
    )
    grasps = {"right": ["none"] * (m // 2) + ["power_cylinder"] * (m - m // 2)}
    vel = stream_velocities(s)
    out = tmp_path / "ingest" / "raw.mcap"
    write_derived(
        out,
        s,
        fingertips=tips,
        contacts=contacts,
        grasp_classes=grasps,
        velocities=vel,
        metadata={"contact_threshold": 0.005},
    )
    r = read_derived(out)
    np.testing.assert_allclose(r.synced.times, s.times, atol=1e-9, rtol=0)
    for key, a in s.streams().items():
        b = r.synced.streams()[key]
        for name in ("positions", "quats", "forces"):
            if hasattr(a, name):
                np.testing.assert_allclose(getattr(b, name), getattr(a, name), atol=1e-12)
        assert b.channel == a.channel
        assert np.array_equal(r.synced.valid[key], s.valid[key])
    assert r.synced.gaps == s.gaps and len(s.gaps) == len(d.objects)
    assert r.synced.metadata["pbd.demo"] == s.metadata["pbd.demo"]
    assert r.synced.attachments == s.attachments
    assert r.metadata["pbd.derived"]["contact_threshold"] == 0.005
    for k, T in tips.items():
        np.testing.assert_allclose(r.fingertips[k], T, atol=1e-12)
    np.testing.assert_array_equal(r.contacts.step, steps)
    assert r.contacts.o1 == contacts.o1 and r.contacts.o2 == contacts.o2
    np.testing.assert_allclose(r.contacts.p2, contacts.p2, atol=0)
    np.testing.assert_allclose(r.contacts.dx, contacts.dx, atol=0)
    assert r.contacts.at(int(steps[0])).o1[0] == "o0"
    assert r.grasp_classes["right"] == tuple(grasps["right"])
    for k, v in vel.items():
        np.testing.assert_allclose(r.velocities[k], v, atol=1e-12)
    with open(out, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        validators = {
            cid: jsonschema.Draft202012Validator(json.loads(summary.schemas[ch.schema_id].data))
            for cid, ch in summary.channels.items()
        }
        counts: dict[str, int] = {}
        for _s, ch, msg in reader.iter_messages():
            validators[ch.id].validate(json.loads(msg.data))
            counts[ch.topic] = counts.get(ch.topic, 0) + 1
    # 101 steps at 100 Hz: two 1 s blocks per array channel; /tf every 4th step (25 Hz).
    blocks = {"/synced/clock", "/synced/valid", *(f"/synced/{k}" for k in s.streams())}
    blocks |= {f"/derived/{k}" for k in ("fingertips", "contacts", "grasp", "velocity")}
    assert counts == {**dict.fromkeys(blocks, 2), "/tf": 26}
    assert r.metadata["pbd.derived"]["format"] == "pbd.derived/2"


def test_derived_rejects_wrong_shapes(tmp_path):
    s = resample(read_recording(write_pbd(tmp_path / "raw.mcap", make_demo(duration=0.5))))
    with pytest.raises(ValueError, match="fingertips"):
        write_derived(tmp_path / "d.mcap", s, fingertips={"x": np.tile(np.eye(4), (3, 1, 1))})
    with pytest.raises(ValueError, match="grasp_classes"):
        write_derived(tmp_path / "d.mcap", s, grasp_classes={"left": ["none"]})
    assert not (tmp_path / "d.mcap").exists()
