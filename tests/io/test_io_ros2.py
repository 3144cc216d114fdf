"""ROS 2 MCAP ingest through a topics table."""

from __future__ import annotations

import numpy as np
import pytest
from _io_helpers import (
    POSE_STAMPED,
    ROS2_TOPICS,
    TF_MESSAGE,
    make_demo,
    write_pbd,
    write_ros2,
)
from mcap_ros2.writer import Writer as Ros2Writer

from pbd.io import RecordingError, read_recording, read_ros2_recording, resample, validate_topics

ORIGIN = 1_700_000_123_000_000_000


def test_ros2_reads_into_same_arrays_as_pbd(tmp_path):
    d = make_demo(duration=2.0, seed=11)
    own = resample(read_recording(write_pbd(tmp_path / "own.mcap", d)))
    ros = resample(read_recording(write_ros2(tmp_path / "ros.mcap", d, ORIGIN), topics=ROS2_TOPICS))
    assert ros.source == "ros2" and ros.missing_modalities == ()
    assert ros.time_origin_ns == ORIGIN
    np.testing.assert_allclose(ros.times, own.times, atol=1e-9, rtol=0)
    assert set(ros.streams()) == set(own.streams())
    for key, a in own.streams().items():
        b = ros.streams()[key]
        for name in ("positions", "quats", "forces"):
            if hasattr(a, name):
                np.testing.assert_allclose(
                    getattr(b, name), getattr(a, name), atol=1e-9, rtol=0, err_msg=f"{key}.{name}"
                )
        assert np.array_equal(ros.valid[key], own.valid[key])
    assert ros.gloves["left"].names == own.gloves["left"].names
    assert ros.forces["right"].fingers == own.forces["right"].fingers


def test_ros2_wrist_and_objects_only_reports_missing_modalities(tmp_path):
    d = make_demo(duration=1.0, seed=12)
    path = write_ros2(tmp_path / "ros.mcap", d, ORIGIN, glove=False, tactile=False)
    rec = read_ros2_recording(path, ROS2_TOPICS)
    assert rec.missing_modalities == ("glove", "tactile")
    assert set(rec.wrists) == {"left", "right"} and sorted(rec.objects) == ["obj0", "obj1", "obj2"]
    np.testing.assert_allclose(rec.objects["obj1"].positions, d.objects["obj1"][0], atol=1e-12)
    assert rec.objects["obj1"].frame_id == "world" and rec.objects["obj1"].channel == "/tf[obj1]"


def test_ros2_pose_stamped_objects_and_tf_wrist(tmp_path):
    """One PoseStamped object topic; the left wrist and an object share /tf."""
    path = tmp_path / "mixed.mcap"
    t = np.arange(0, 1.0, 0.01)
    with open(path, "wb") as f, Ros2Writer(f) as w:
        s_pose = w.register_msgdef("geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        s_tf = w.register_msgdef("tf2_msgs/msg/TFMessage", TF_MESSAGE)
        for ti in t:
            ns = ORIGIN + int(round(ti * 1e9))
            st = {"sec": ns // 10**9, "nanosec": ns % 10**9}
            q = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
            w.write_message(
                "/cup/pose",
                s_pose,
                {
                    "header": {"stamp": st, "frame_id": "table"},
                    "pose": {"position": {"x": ti, "y": 0.0, "z": 0.0}, "orientation": q},
                },
                log_time=ns,
            )
            tfs = [
                {
                    "header": {"stamp": st, "frame_id": "world"},
                    "child_frame_id": c,
                    "transform": {"translation": {"x": 0.0, "y": y, "z": ti}, "rotation": q},
                }
                for c, y in (("l_wrist", 1.0), ("bottle", 2.0))
            ]
            w.write_message("/tf", s_tf, {"transforms": tfs}, log_time=ns)
    topics = {
        "/cup/pose": {"role": "objects", "object": "cup"},
        "/tf": [{"role": "wrist", "side": "left", "child_frame": "l_wrist"}, {"role": "objects"}],
    }
    rec = read_ros2_recording(path, topics)
    assert sorted(rec.objects) == ["bottle", "cup"] and list(rec.wrists) == ["left"]
    np.testing.assert_allclose(rec.wrists["left"].positions[:, 1], 1.0)
    np.testing.assert_allclose(rec.objects["cup"].positions[:, 0], t, atol=1e-12)
    assert rec.objects["cup"].frame_id == "table"
    assert rec.missing_modalities == ("glove", "tactile")


def test_ros2_without_mapped_topics_lists_what_it_has(tmp_path):
    path = write_ros2(
        tmp_path / "ros.mcap", make_demo(duration=0.5, seed=13), ORIGIN, glove=False, tactile=False
    )
    with pytest.raises(RecordingError) as exc:
        read_ros2_recording(path, {"/other/pose": {"role": "wrist", "side": "right"}})
    msg = str(exc.value)
    assert str(path) in msg and "/other/pose" in msg and "\n" not in msg
    for topic in ("/tf", "/vrpn/left_wrist/pose", "/vrpn/right_wrist/pose"):
        assert topic in msg
    assert "tf2_msgs/msg/TFMessage" in msg


def test_ros2_file_needs_a_topics_mapping(tmp_path):
    path = write_ros2(
        tmp_path / "ros.mcap", make_demo(duration=0.5, seed=14), ORIGIN, glove=False, tactile=False
    )
    with pytest.raises(RecordingError, match="topics mapping"):
        read_recording(path)


def test_ros2_role_must_fit_message_type(tmp_path):
    path = write_ros2(
        tmp_path / "ros.mcap", make_demo(duration=0.5, seed=15), ORIGIN, glove=False, tactile=False
    )
    with pytest.raises(
        RecordingError, match=r"channel /tf: message type .*cannot carry role glove"
    ):
        read_ros2_recording(path, {"/tf": {"role": "glove", "side": "left"}})


@pytest.mark.parametrize(
    ("topics", "match"),
    [
        ({"/a": {"role": "arm"}}, r"topics\['/a'\]\.role: role 'arm' is not one of"),
        ({"/a": {"role": "wrist"}}, r"topics\['/a'\]: role wrist needs 'side'"),
        ({"/a": {"role": "wrist", "side": "up"}}, r"topics\['/a'\]\.side: side 'up'"),
        ({"/a": {"role": "forces", "side": "left", "finger": "pinky"}}, r"\.finger: finger"),
        ({"/a": {"role": "glove", "side": "left", "hz": 90}}, r"topics\['/a'\]\.hz: unknown key"),
        ({"/a": {"role": "glove", "side": "left", "joints": "j1"}}, r"\.joints: must be a list"),
        (
            {"/a": {"role": "wrist", "side": "left"}, "/b": {"role": "wrist", "side": "left"}},
            r"wrist/left is already mapped by topics\['/a'\]",
        ),
        ({}, "non-empty mapping"),
        ({"/a": "wrist"}, "entry must be a mapping"),
    ],
)
def test_topics_table_is_validated(topics, match):
    with pytest.raises(RecordingError, match=match):
        validate_topics(topics, file="task.yaml")


def test_glove_joint_selection(tmp_path):
    d = make_demo(duration=0.5, seed=16)
    path = write_ros2(tmp_path / "ros.mcap", d, ORIGIN, tactile=False)
    names = ["index_pip", "thumb_ip"]
    topics = {"/left/glove/joint_states": {"role": "glove", "side": "left", "joints": names}}
    rec = read_ros2_recording(path, topics)
    g = rec.gloves["left"]
    assert g.names == tuple(names)
    np.testing.assert_allclose(g.positions, d.gloves["left"][:, [6, 3]], atol=1e-12)
    bad = {"/left/glove/joint_states": {"role": "glove", "side": "left", "joints": ["nope"]}}
    with pytest.raises(RecordingError, match=r"channel /left/glove/joint_states: .*'nope'"):
        read_ros2_recording(path, bad)
