"""Write/read round trips of pbd recordings, checked also with the plain mcap reader."""

from __future__ import annotations

import json
import os

import jsonschema
import numpy as np
import pytest
from _io_helpers import DEMO_META, SCENE, make_demo, write_pbd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from scipy.spatial.transform import Rotation

from pbd.io import (
    DEMO_CHANNELS,
    HAND_JOINT_NAMES,
    SCHEMA_DIR,
    SCHEMA_NAMES,
    JsonMcapWriter,
    RecordingWriter,
    read_recording,
    schema_text,
)


def _same_rotation(q1: np.ndarray, q2: np.ndarray) -> float:
    """Largest |1 - |<q1, q2>|| over rows: 0 when the rotations agree (q ~ -q)."""
    return float(np.max(1.0 - np.abs(np.sum(q1 * q2, axis=1))))


def test_round_trip_every_stream(tmp_path):
    d = make_demo(duration=2.0, seed=1)
    rec = read_recording(write_pbd(tmp_path / "demo.mcap", d))
    assert rec.source == "pbd" and rec.missing_modalities == () and rec.gaps == ()
    assert rec.time_origin_ns == 0
    for side in ("left", "right"):
        w = rec.wrists[side]
        np.testing.assert_allclose(w.times, d.t_wrist, atol=1e-9, rtol=0)
        np.testing.assert_allclose(w.positions, d.wrists[side][0], atol=1e-12, rtol=0)
        assert _same_rotation(w.quats, d.wrists[side][1]) < 1e-12
        assert w.frame_id == "world" and w.channel == f"/tracker/{side}/wrist"
        g = rec.gloves[side]
        np.testing.assert_allclose(g.times, d.t_glove, atol=1e-9, rtol=0)
        np.testing.assert_allclose(g.positions, d.gloves[side], atol=1e-12, rtol=0)
        assert g.names == HAND_JOINT_NAMES and len(g.names) == 20
        f = rec.forces[side]
        np.testing.assert_allclose(f.forces, d.forces[side], atol=1e-12, rtol=0)
    assert sorted(rec.objects) == sorted(d.objects)
    for oid, (p, q) in d.objects.items():
        o = rec.objects[oid]
        np.testing.assert_allclose(o.times, d.t_vision, atol=1e-9, rtol=0)
        np.testing.assert_allclose(o.positions, p, atol=1e-12, rtol=0)
        assert _same_rotation(o.quats, q) < 1e-12
        assert o.channel == f"/vision/objects[{oid}]"
    assert rec.metadata["pbd.demo"] == DEMO_META
    assert rec.metadata["pbd.ground_truth"] == {"pauses": [0.5, 1.2]}
    assert rec.attachments == {"scene.yaml": SCENE.encode()}
    assert not rec.wrists["left"].positions.flags.writeable


def test_time_origin_keeps_nanoseconds(tmp_path):
    d = make_demo(duration=1.0, seed=2)
    origin = 1_712_345_678_000_000_000
    rec = read_recording(write_pbd(tmp_path / "abs.mcap", d, time_origin_ns=origin))
    assert rec.time_origin_ns == origin
    np.testing.assert_allclose(rec.wrists["right"].times, d.t_wrist, atol=1e-9, rtol=0)


def test_plain_mcap_reader_and_schema_validator(tmp_path):
    path = write_pbd(tmp_path / "demo.mcap", make_demo(duration=1.0, seed=3))
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {ch.topic: ch for ch in summary.channels.values()}
        assert set(topics) == set(DEMO_CHANNELS)
        validators = {}
        for topic, ch in topics.items():
            schema = summary.schemas[ch.schema_id]
            assert schema.name == DEMO_CHANNELS[topic]
            assert schema.encoding == "jsonschema" and ch.message_encoding == "json"
            assert schema.data == (SCHEMA_DIR / f"{schema.name}.json").read_bytes()
            validators[topic] = jsonschema.Draft202012Validator(json.loads(schema.data))
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        counts = dict.fromkeys(topics, 0)
        for _schema, ch, msg in reader.iter_messages():
            validators[ch.topic].validate(json.loads(msg.data))
            counts[ch.topic] += 1
        assert counts["/tracker/left/wrist"] == 101 and counts["/vision/objects"] == 16
        assert {m.name for m in reader.iter_metadata()} == {"pbd.demo", "pbd.ground_truth"}
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        assert json.loads(meta["pbd.demo"]["seed"]) == 7
        assert [a.name for a in reader.iter_attachments()] == ["scene.yaml"]


@pytest.mark.parametrize("name", SCHEMA_NAMES)
def test_schemas_are_valid_json_schemas(name):
    schema = json.loads(schema_text(name))
    assert schema["title"] == name
    jsonschema.Draft202012Validator.check_schema(schema)
    if name.startswith("pbd."):
        assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        assert schema["description"]


def test_writer_is_atomic_on_exception(tmp_path):
    d = make_demo(duration=1.0, seed=4)
    dest = tmp_path / "demo.mcap"
    with pytest.raises(RuntimeError, match="sensor died"):
        with RecordingWriter(dest, DEMO_META) as w:
            w.write_wrist("right", d.t_wrist, *d.wrists["right"])
            raise RuntimeError("sensor died")
    assert os.listdir(tmp_path) == []
    # An existing destination survives a failed rewrite untouched.
    write_pbd(dest, d)
    before = dest.read_bytes()
    with pytest.raises(ValueError, match="positions"):
        with RecordingWriter(dest, DEMO_META) as w:
            w.write_wrist("left", d.t_wrist, d.wrists["left"][0][:-1], d.wrists["left"][1])
    assert dest.read_bytes() == before
    assert os.listdir(tmp_path) == ["demo.mcap"]


def test_writer_rejects_bad_input(tmp_path):
    t = np.arange(5) * 0.01
    with pytest.raises(ValueError, match="set"):
        RecordingWriter(tmp_path / "x.mcap", {**DEMO_META, "set": "bogus"})
    with pytest.raises(ValueError, match="demo_id"):
        RecordingWriter(tmp_path / "x.mcap", {"task": "t", "set": "initial"})
    with pytest.raises(ValueError, match=r"angles must have shape \(n, 20\)"):
        with RecordingWriter(tmp_path / "x.mcap", DEMO_META) as w:
            w.write_glove("left", t, np.zeros((5, 19)))
    with pytest.raises(ValueError, match="side"):
        with RecordingWriter(tmp_path / "x.mcap", DEMO_META) as w:
            w.write_forces("middle", t, np.zeros((5, 5)))
    with pytest.raises(ValueError, match="Out of range float"):
        with RecordingWriter(tmp_path / "x.mcap", DEMO_META) as w:
            w.write_forces("left", t, np.full((5, 5), np.nan))
    assert os.listdir(tmp_path) == []


def test_topics_selection_and_require(tmp_path):
    path = write_pbd(tmp_path / "demo.mcap", make_demo(duration=1.0, seed=5))
    rec = read_recording(path, require=(), topics=["/tracker/right/wrist", "/vision/objects"])
    assert list(rec.wrists) == ["right"] and not rec.gloves and not rec.forces
    assert rec.missing_modalities == ("glove", "tactile")


def test_plan_joint_states_validate(tmp_path):
    path = tmp_path / "plan.mcap"
    t = np.linspace(0.0, 1.0, 11)
    q = np.outer(t, np.arange(7.0))
    with JsonMcapWriter(path) as w:
        w.write_joint_states("/plan/joint_states", t, [f"j{i}" for i in range(7)], q)
    with open(path, "rb") as f:
        reader = make_reader(f)
        (ch,) = reader.get_summary().channels.values()
        schema = reader.get_summary().schemas[ch.schema_id]
        assert schema.name == "pbd.JointState"
        v = jsonschema.Draft202012Validator(json.loads(schema.data))
        got = []
        for _s, _c, msg in reader.iter_messages():
            m = json.loads(msg.data)
            v.validate(m)
            got.append(m["positions"])
    np.testing.assert_allclose(np.array(got), q, atol=0)


@settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    n=st.integers(min_value=2, max_value=40),
    seed=st.integers(min_value=0, max_value=2**31),
    scale=st.sampled_from([1e-300, 1e-6, 1.0, 1e6, 1e300]),
)
def test_float_values_survive_json_exactly(tmp_path, n, seed, scale):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.001, 0.05, n))
    f = rng.normal(size=(n, 5)) * scale
    q = Rotation.random(n, random_state=seed % 2**32).as_quat()
    path = tmp_path / f"p{seed}_{n}.mcap"
    with RecordingWriter(path, DEMO_META) as w:
        w.write_forces("right", t, f)
        w.write_wrist("right", t, f[:, :3], q)
    rec = read_recording(path, require=())
    assert np.array_equal(rec.forces["right"].forces, f)
    assert np.array_equal(rec.wrists["right"].positions, f[:, :3])
    np.testing.assert_allclose(rec.forces["right"].times, t, atol=1e-9, rtol=0)
    assert _same_rotation(rec.wrists["right"].quats, q) < 1e-15
