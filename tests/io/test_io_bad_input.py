"""Bad recordings: each gives a one-line RecordingError naming file and place, or a flagged gap."""

from __future__ import annotations

import numpy as np
import pytest
from _io_helpers import DEMO_META, make_demo, write_pbd
from mcap.writer import Writer

from pbd._errors import PbdError
from pbd.io import JsonMcapWriter, RecordingError, RecordingWriter, read_recording, resample
from pbd.io._writer import joint_angle_messages, ns_from_seconds


def _error(path, **kw) -> str:
    with pytest.raises(RecordingError) as exc:
        read_recording(path, **kw)
    msg = str(exc.value)
    assert isinstance(exc.value, PbdError)
    assert "\n" not in msg and msg.startswith(str(path))
    return msg


@pytest.mark.parametrize("keep", [0.5, 0.9, 0.999])
def test_truncated_file(tmp_path, keep):
    good = write_pbd(tmp_path / "good.mcap", make_demo(duration=1.0, seed=20))
    data = good.read_bytes()
    bad = tmp_path / "cut.mcap"
    bad.write_bytes(data[: int(len(data) * keep)])
    assert "corrupt or truncated MCAP" in _error(bad)


def test_not_an_mcap_file(tmp_path):
    bad = tmp_path / "notes.mcap"
    bad.write_bytes(b"this is not an MCAP file at all, just text" * 10)
    assert "corrupt or truncated MCAP" in _error(bad)
    assert "cannot open" in _error(tmp_path / "missing.mcap")


def test_corrupt_chunk(tmp_path):
    good = write_pbd(tmp_path / "good.mcap", make_demo(duration=1.0, seed=21))
    data = bytearray(good.read_bytes())
    mid = len(data) // 3
    data[mid : mid + 64] = b"\xff" * 64
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(data))
    msg = _error(bad)
    assert "corrupt or truncated MCAP" in msg or "channel" in msg


def test_missing_channel_lists_what_the_file_has(tmp_path):
    d = make_demo(duration=1.0, seed=22)
    d.gloves.clear()
    path = write_pbd(tmp_path / "noglove.mcap", d)
    msg = _error(path)
    assert "missing channel(s) /glove/left/joints, /glove/right/joints" in msg
    assert "/tracker/left/wrist (foxglove.PoseInFrame)" in msg and "/vision/objects" in msg
    rec = read_recording(path, require=())
    assert rec.missing_modalities == ("glove",)


def test_unknown_schema_names_channel_and_schema(tmp_path):
    path = tmp_path / "acme.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("acme.Pose", "jsonschema", b"{}")
        cid = w.register_channel("/tracker/right/wrist", "json", sid)
        w.add_message(cid, log_time=0, data=b"{}", publish_time=0)
        w.finish()
    msg = _error(path)
    assert "channel /tracker/right/wrist" in msg and "unknown schema 'acme.Pose'" in msg


def test_nan_samples_are_dropped_and_flagged(tmp_path):
    d = make_demo(duration=2.0, seed=23)
    d.wrists["right"][0][50:53] = np.nan  # 30 ms of NaN at t = 0.50..0.52 s
    d.gloves["left"][100:150, 3] = np.nan  # 0.55 s of NaN from t = 1.111 s
    path = write_pbd(tmp_path / "nan.mcap", d, allow_nan=True)
    rec = read_recording(path)
    nan_gaps = [g for g in rec.gaps if g.reason == "nan"]
    assert [(g.channel, round(g.t_start, 6), round(g.t_end, 6)) for g in nan_gaps] == [
        ("/glove/left/joints", round(d.t_glove[99], 6), round(d.t_glove[150], 6)),
        ("/tracker/right/wrist", 0.49, 0.53),
    ]
    assert rec.wrists["right"].times.size == d.t_wrist.size - 3
    assert np.isfinite(rec.wrists["right"].positions).all()
    s = resample(rec)
    # 40 ms bridged silently (< 50 ms); the 0.56 s glove hole is flagged invalid.
    assert s.valid["wrist/right"].all()
    inside = (s.times > d.t_glove[99] + 1e-6) & (s.times < d.t_glove[150] - 1e-6)
    assert not s.valid["glove/left"][inside].any() and s.valid["glove/left"][~inside].all()
    assert [g.reason for g in s.gaps] == ["nan"]


def test_all_nan_stream_is_an_error(tmp_path):
    d = make_demo(duration=0.5, seed=24)
    d.forces["left"][:] = np.nan
    msg = _error(write_pbd(tmp_path / "allnan.mcap", d, allow_nan=True))
    assert "channel /tactile/left/forces" in msg and "NaN" in msg


def test_time_going_backwards_names_channel_and_time(tmp_path):
    d = make_demo(duration=1.0, seed=25)
    t = d.t_glove.copy()
    t[40] = t[38]  # 0.4222 s, after 0.4333 s
    path = tmp_path / "back.mcap"
    with RecordingWriter(path, DEMO_META) as w:
        w.write_glove("right", t, d.gloves["right"])
    msg = _error(path, require=())
    assert "channel /glove/right/joints at t=0.422222222 s" in msg
    assert "time goes backwards" in msg and "t=0.433333333 s" in msg


def test_repeated_timestamp(tmp_path):
    d = make_demo(duration=0.5, seed=26)
    t = d.t_wrist.copy()
    t[10] = t[9]
    path = tmp_path / "rep.mcap"
    with RecordingWriter(path, DEMO_META) as w:
        w.write_wrist("left", t, *d.wrists["left"])
    assert "repeated timestamp" in _error(path, require=())


def test_schema_invalid_message_names_channel_and_time(tmp_path):
    d = make_demo(duration=1.0, seed=27)
    path = tmp_path / "short.mcap"
    ns = ns_from_seconds(d.t_glove)
    msgs = joint_angle_messages(ns, "left", [f"j{i}" for i in range(20)], d.gloves["left"], "lh")
    msgs[45]["positions"] = msgs[45]["positions"][:19]
    with JsonMcapWriter(path) as w:
        w.write_messages("/glove/left/joints", "pbd.JointAngles", ns, msgs)
    msg = _error(path, require=())
    assert "channel /glove/left/joints at t=0.5 s" in msg
    assert "message 45 does not match schema pbd.JointAngles: positions" in msg


def test_non_unit_quaternion(tmp_path):
    d = make_demo(duration=0.5, seed=28)
    d.wrists["left"][1][7] *= 2.0
    msg = _error(write_pbd(tmp_path / "quat.mcap", d))
    assert "channel /tracker/left/wrist at t=0.07 s" in msg and "unit quaternion" in msg


def test_vision_dropout_is_a_flagged_gap(tmp_path):
    d = make_demo(duration=4.0, seed=29)
    lost = (d.t_vision > 1.0) & (d.t_vision < 3.0)  # 2 s without any detection
    d.visible = {oid: ~lost for oid in d.objects}
    rec = read_recording(write_pbd(tmp_path / "dropout.mcap", d))
    gaps = [g for g in rec.gaps if g.channel.startswith("/vision")]
    assert len(gaps) == len(d.objects)
    for g in gaps:
        assert g.reason == "dropout"
        assert g.t_start == pytest.approx(1.0, abs=1e-9)
        assert g.t_end == pytest.approx(3.0, abs=1e-9)
        assert g.duration == pytest.approx(2.0, abs=1e-9)
    s = resample(rec)
    for oid in d.objects:
        v = s.valid[f"object/{oid}"]
        assert not v[(s.times > 1.0 + 1e-6) & (s.times < 3.0 - 1e-6)].any()
        assert v[(s.times <= 1.0) | (s.times >= 3.0)].all()
    assert s.valid["wrist/left"].all() and s.valid["glove/right"].all()
    assert {g.channel for g in s.gaps} == {f"/vision/objects[{o}]" for o in d.objects}


def test_object_seen_late_gets_open_gap(tmp_path):
    d = make_demo(duration=2.0, seed=30, objects=2)
    d.visible = {"obj0": np.ones(d.t_vision.size, bool), "obj1": d.t_vision >= 1.0}
    rec = read_recording(write_pbd(tmp_path / "late.mcap", d))
    (g,) = [g for g in rec.gaps if g.channel == "/vision/objects[obj1]"]
    assert g.t_start == 0.0 and g.t_end == pytest.approx(1.0, abs=1e-9)


def test_required_channel_without_messages(tmp_path):
    path = tmp_path / "empty.mcap"
    with JsonMcapWriter(path) as w:
        w.add_channel("/vision/objects", "foxglove.FrameTransforms")
    msg = _error(path, require=["/vision/objects"])
    assert "channel /vision/objects" in msg and "no messages" in msg
