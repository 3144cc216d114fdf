"""The derived-stream file, format pbd.derived/2: block layout, viewing channel, bad files."""

from __future__ import annotations

import base64
import json

import numpy as np
import pytest
from _io_helpers import make_demo, write_pbd
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from scipy.spatial.transform import Rotation

from pbd._errors import PbdError
from pbd.io import (
    Contacts,
    JsonMcapWriter,
    RecordingError,
    read_derived,
    read_recording,
    resample,
    stream_velocities,
    write_derived,
)


@pytest.fixture(scope="module")
def synced(tmp_path_factory):
    raw = tmp_path_factory.mktemp("raw") / "raw.mcap"
    return resample(read_recording(write_pbd(raw, make_demo(duration=2.5, seed=50))))


def _tips(m: int) -> dict[str, np.ndarray]:
    T = np.tile(np.eye(4), (m, 1, 1))
    T[:, :3, :3] = Rotation.random(m, random_state=3).as_matrix()
    T[:, :3, 3] = np.random.default_rng(3).normal(size=(m, 3))
    return {"right/index.tip": T}


def _messages(path) -> list[tuple[str, str, int, dict]]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        names = {cid: summary.schemas[ch.schema_id].name for cid, ch in summary.channels.items()}
        return [
            (ch.topic, names[ch.id], msg.log_time, json.loads(msg.data))
            for _s, ch, msg in reader.iter_messages()
        ]


def _copy(src, dst, edit) -> None:
    """Rewrite ``src`` as ``dst`` with ``edit(topic, index on topic, message)`` applied to every
    message (return the new message, or None to drop it)."""
    with open(src, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        meta = list(reader.iter_metadata())
        msgs = list(reader.iter_messages())
    with open(dst, "wb") as out:
        w = Writer(out, compression=CompressionType.ZSTD)
        w.start()
        sids = {
            sid: w.register_schema(s.name, s.encoding, s.data) for sid, s in summary.schemas.items()
        }
        cids = {
            cid: w.register_channel(ch.topic, ch.message_encoding, sids[ch.schema_id])
            for cid, ch in summary.channels.items()
        }
        seen: dict[str, int] = {}
        for _s, ch, msg in msgs:
            i = seen[ch.topic] = seen.get(ch.topic, -1) + 1
            new = edit(ch.topic, i, json.loads(msg.data))
            if new is not None:
                data = json.dumps(new).encode()
                w.add_message(cids[ch.id], msg.log_time, data, msg.publish_time)
        for rec in meta:
            w.add_metadata(rec.name, rec.metadata)
        w.finish()


def _error(path) -> str:
    with pytest.raises(RecordingError) as exc:
        read_derived(path)
    msg = str(exc.value)
    assert isinstance(exc.value, PbdError) and "\n" not in msg and msg.startswith(str(path))
    return msg


def test_block_layout_and_viewing_channel(tmp_path, synced):
    s, m = synced, synced.times.size
    assert m == 251
    tips = _tips(m)
    out = tmp_path / "d.mcap"
    write_derived(out, s, fingertips=tips, velocities=stream_velocities(s))
    msgs = _messages(out)
    blocks = [x for x in msgs if x[1] == "pbd.ArrayBlock"]
    by_topic: dict[str, list[dict]] = {}
    for topic, _n, log, msg in blocks:
        by_topic.setdefault(topic, []).append(msg)
        sec, nsec = msg["timestamp"]["sec"], msg["timestamp"]["nsec"]
        assert log == sec * 1_000_000_000 + nsec
    for topic, bs in by_topic.items():
        assert [(b["start"], b["count"]) for b in bs] == [(0, 100), (100, 100), (200, 51)], topic
    clock = b"".join(base64.b64decode(b["arrays"]["t"]["data"]) for b in by_topic["/synced/clock"])
    np.testing.assert_array_equal(np.frombuffer(clock, "<f8"), s.times)
    joints = by_topic["/synced/glove/left"][0]["arrays"]["positions"]
    assert joints["shape"] == [100, 20] and joints["columns"] == list(s.gloves["left"].names)
    assert by_topic["/derived/fingertips"][0]["arrays"]["right/index.tip"]["shape"] == [100, 3, 4]
    # Viewing: every 4th step (25 Hz), all wrists, objects and fingertips in one message.
    view = [x for x in msgs if x[0] == "/tf"]
    assert {x[1] for x in view} == {"foxglove.FrameTransforms"} and len(view) == 63
    step = 4 * 17
    tf = {t["child_frame_id"]: t for t in view[17][3]["transforms"]}
    assert set(tf) == {"left/wrist", "right/wrist", *s.objects, *tips}
    tr = tf["obj1"]["translation"]
    np.testing.assert_allclose(
        [tr["x"], tr["y"], tr["z"]], s.objects["obj1"].positions[step], atol=1e-15
    )
    tr = tf["right/index.tip"]["translation"]
    np.testing.assert_allclose([tr["x"], tr["y"], tr["z"]], tips["right/index.tip"][step, :3, 3])
    assert tf["right/wrist"]["parent_frame_id"] == "world"
    r = read_derived(out)
    np.testing.assert_array_equal(r.fingertips["right/index.tip"], tips["right/index.tip"])


def test_contacts_and_labels_split_over_blocks(tmp_path, synced):
    m = synced.times.size
    steps = np.array([0, 5, 99, 100, 100, 250])
    rng = np.random.default_rng(4)
    c = Contacts(
        steps,
        ("a", "b", "a", "c", "a", "d"),
        *rng.normal(size=(2, 6, 3)),
        ("x",) * 6,
        *rng.normal(size=(2, 6, 3)),
        rng.uniform(0, 0.005, 6),
    )
    labels = ["open"] * 120 + ["pinch"] * 30 + ["open"] * (m - 150)
    out = tmp_path / "d.mcap"
    write_derived(out, synced, contacts=c, grasp_classes={"left": labels})
    counts = [
        msg["arrays"]["step"]["shape"][0]
        for t, *_x, msg in _messages(out)
        if t.endswith("contacts")
    ]
    assert counts == [3, 2, 1]
    r = read_derived(out)
    np.testing.assert_array_equal(r.contacts.step, steps)
    assert r.contacts.o1 == c.o1 and r.contacts.o2 == c.o2
    np.testing.assert_array_equal(r.contacts.n1, c.n1)
    assert r.grasp_classes == {"left": tuple(labels)}
    write_derived(out, synced, contacts=Contacts.empty())
    assert read_derived(out).contacts.step.size == 0


def test_format_tag_is_the_writers(tmp_path, synced):
    out = tmp_path / "d.mcap"
    write_derived(out, synced, metadata={"format": "mine", "ingest": {"task": "t"}})
    info = read_derived(out).metadata["pbd.derived"]
    assert info["format"] == "pbd.derived/2" and info["ingest"] == {"task": "t"}


def test_old_format_asks_to_rerun_ingest(tmp_path):
    old = tmp_path / "old.mcap"
    with JsonMcapWriter(old) as w:
        w.add_metadata("pbd.derived", {"rate": 100.0, "time_origin_ns": 0, "steps": 1})
        w.write_messages(
            "/synced/valid",
            "pbd.StreamValidity",
            np.array([0]),
            [{"timestamp": {"sec": 0, "nsec": 0}, "streams": [], "valid": []}],
        )
    msg = _error(old)
    assert "format pbd.derived/1" in msg and "re-run ingest" in msg


def test_incomplete_metadata_record(tmp_path):
    bad = tmp_path / "bad.mcap"
    with JsonMcapWriter(bad) as w:
        w.add_metadata("pbd.derived", {"format": "pbd.derived/2", "rate": 100.0})
        w.write_messages("/synced/clock", "pbd.ArrayBlock", np.array([0]), [{}])
    assert "metadata record pbd.derived lacks time_origin_ns, steps" in _error(bad)


def test_not_a_derived_file(tmp_path):
    raw = write_pbd(tmp_path / "raw.mcap", make_demo(duration=0.3, seed=51))
    assert "missing metadata record pbd.derived" in _error(raw)
    assert "cannot open" in _error(tmp_path / "missing.mcap")


def test_truncated_derived_file(tmp_path, synced):
    out = tmp_path / "d.mcap"
    write_derived(out, synced)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(out.read_bytes()[: out.stat().st_size // 2])
    assert "corrupt or truncated MCAP" in _error(cut)


def test_damaged_blocks_name_channel_and_step(tmp_path, synced):
    out = tmp_path / "d.mcap"
    write_derived(out, synced, velocities=stream_velocities(synced))

    def bad_base64(topic, i, msg):
        if topic == "/synced/wrist/left" and i == 1:
            msg["arrays"]["quats"]["data"] = "not base64!"
        return msg

    def short(topic, i, msg):
        if topic == "/derived/velocity" and i == 2:
            a = msg["arrays"]["glove/left"]
            a["shape"] = [a["shape"][0] - 1, a["shape"][1]]
            raw = base64.b64decode(a["data"])
            a["data"] = base64.b64encode(raw[: -8 * a["shape"][1]]).decode()
        return msg

    def dropped(topic, i, msg):
        return None if topic == "/synced/forces/right" and i == 1 else msg

    def schema(topic, i, msg):
        if topic == "/synced/valid" and i == 0:
            msg["start"] = -1
        return msg

    cases = {
        bad_base64: "channel /synced/wrist/left, block at step 100, array 'quats': bad array",
        short: "channel /derived/velocity, block at step 200, array 'glove/left': array has 50 "
        "rows for 51 steps",
        dropped: "channel /synced/forces/right: blocks do not tile the clock of 251 steps",
        schema: "channel /synced/valid: message 0 does not match schema pbd.ArrayBlock: start",
    }
    for edit, expected in cases.items():
        bad = tmp_path / f"{edit.__name__}.mcap"
        _copy(out, bad, edit)
        assert expected in _error(bad)


def test_failed_write_leaves_destination_untouched(tmp_path, synced):
    out = tmp_path / "d.mcap"
    write_derived(out, synced)
    before = out.read_bytes()
    vel = stream_velocities(synced)
    vel["wrist/left"][7, 2] = np.nan
    with pytest.raises(ValueError, match=r"velocities\['wrist/left'\]: non-finite value at row 7"):
        write_derived(out, synced, velocities=vel)
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.mcap"]


def test_20_s_demo_round_trips_in_blocks(tmp_path):
    """A full 20 s demo with 5 objects survives the block format (speed: benchmarks/io.py)."""
    raw = write_pbd(tmp_path / "raw.mcap", make_demo(duration=20.0, seed=52, objects=5))
    s = resample(read_recording(raw))
    vel, tips = stream_velocities(s), _tips(s.times.size)
    write_derived(tmp_path / "d.mcap", s, fingertips=tips, velocities=vel)
    r = read_derived(tmp_path / "d.mcap")
    assert r.synced.times.size == 2001
    np.testing.assert_array_equal(r.velocities["object/obj4"], vel["object/obj4"])
