"""The ingest stage (DESIGN §4.2, §8; thesis §4.1.2): FK, contacts, grasp classes, ROS 2, faults."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap_ros2.writer import Writer as Ros2Writer
from scipy.spatial.transform import Rotation

import pbd.cli
from pbd._errors import PbdError
from pbd.io import FINGERS, Contacts, RecordingWriter, read_derived
from pbd.learning import GRASP_PROTOTYPES, default_grasp_classifier
from pbd.spatial import transform_from_pq
from pbd.world import HumanHand, load_scene, scene_path
from stages.ingest import run

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))
from _io_helpers import POSE_STAMPED, Demo, write_ros2  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
ORIGIN_NS = 1_700_000_000_000_000_000
# The grasp_yellow_salt_box scene: a salt box (0.085 x 0.055 x 0.13 m, frame at the bottom
# centre) on the table (static, never tracked), 1 mm above the table top (scene clearance).
SCENE_NAME = "grasp_yellow_salt_box"
SCENE_TEXT = scene_path(SCENE_NAME).read_text()
SALT = "yellow_salt_box"
T_SALT = load_scene(scene_path(SCENE_NAME)).object_poses()[SALT]
# Right wrist when touching, identity orientation: the flat hand points at the box's -x face at
# half its height, middle finger in line with the box centre.
WRIST_R = T_SALT[:3, 3] + np.array([-0.25, -0.009, 0.065])
GAP_MM = 2.0


def _middle_tip_surface_x(hand: HumanHand, T_w_wrist: np.ndarray) -> float:
    """Front-most x of the right middle distal capsule (independent of the contact code)."""
    T = hand.link_poses(np.zeros(20), T_w_wrist)["right_middle_distal"][0]
    s = hand.link_shapes["right_middle_distal"][0]
    Ts = T @ s.T_body_shape
    r, length = s.size
    ends = Ts[:3, 3] + np.outer([-0.5 * length, 0.5 * length], Ts[:3, 2])
    return float(ends[:, 0].max() + r)


def make_touch_demo(duration: float = 2.0, seed: int = 0) -> tuple[Demo, float]:
    """Right hand (flat) moves 5 cm forward until its middle fingertip is 2 mm from the salt box
    at t = 0.8 s and stays; left hand moves and flexes far from everything."""
    rng = np.random.default_rng(seed)
    tw = np.arange(0.0, duration + 1e-9, 0.01)
    tg = np.arange(0.0, duration + 1e-9, 1 / 90)
    tv = np.arange(0.0, duration + 1e-9, 1 / 15)
    d = Demo(tw, tg, tv)
    hand = HumanHand("right")
    x_face = _middle_tip_surface_x(hand, transform_from_pq(WRIST_R, [0, 0, 0, 1])) + GAP_MM / 1000
    pr = np.tile(WRIST_R, (tw.size, 1))
    pr[:, 0] -= 0.05 * (1.0 - np.minimum(tw / 0.8, 1.0))
    d.wrists["right"] = (pr, np.tile([0.0, 0.0, 0.0, 1.0], (tw.size, 1)))
    pl = np.array([0.3, 0.5, 1.1]) + 0.05 * np.sin(np.outer(tw, [1.0, 2.0, 0.5]))
    ql = Rotation.from_rotvec(np.outer(0.5 * tw, [0.3, 1.0, 0.2])).as_quat()
    d.wrists["left"] = (pl, ql)
    d.gloves["right"] = np.zeros((tg.size, 20))
    amp = 0.5 * (1 - np.cos(np.outer(tg, rng.uniform(0.5, 2.0, 20))))
    d.gloves["left"] = HumanHand("left").clip(GRASP_PROTOTYPES["relaxed"] + 0.3 * amp)
    for side in ("left", "right"):
        d.forces[side] = np.clip(np.sin(np.outer(tw, rng.uniform(0.5, 2.0, 5))), 0, None)
    # Vision sees the box where the scene has it, moved along x so its -x face is at x_face.
    n = tv.size
    salt = np.tile([x_face + 0.0425, T_SALT[1, 3], T_SALT[2, 3]], (n, 1))
    d.objects[SALT] = (salt, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
    return d, x_face


def write_pbd_demo(path: Path, d: Demo, *, glove=True, tactile=True, scene=True) -> Path:
    meta = {"task": "touch", "demo_id": path.stem, "set": "initial", "seed": 0}
    with RecordingWriter(
        path,
        meta,
        scene_yaml=SCENE_TEXT if scene else None,
        time_origin_ns=ORIGIN_NS,
    ) as w:
        for side, (p, q) in d.wrists.items():
            w.write_wrist(side, d.t_wrist, p, q)
        if glove:
            for side, a in d.gloves.items():
                w.write_glove(side, d.t_glove, a)
        if tactile:
            for side, f in d.forces.items():
                w.write_forces(side, d.t_wrist, f)
        w.write_objects(d.t_vision, d.objects, visible=d.visible)
    return path


@pytest.fixture(scope="module")
def classifier():
    return default_grasp_classifier(seed=0, n_per_class=60)


@pytest.fixture(scope="module")
def touch(tmp_path_factory, classifier):
    tmp = tmp_path_factory.mktemp("touch")
    d, x_face = make_touch_demo()
    raw = write_pbd_demo(tmp / "raw.mcap", d)
    rep = run(raw, tmp / "out" / "derived.mcap", classifier=classifier)
    return d, x_face, rep, read_derived(tmp / "out" / "derived.mcap")


def test_fingertips_match_hand_fk(touch):
    _d, _x, rep, der = touch
    s = der.synced
    assert rep.steps == s.times.size == 201 and rep.missing_modalities == ()
    for side in ("left", "right"):
        hand = HumanHand(side)
        T = transform_from_pq(s.wrists[side].positions, s.wrists[side].quats)
        want = hand.fingertip_poses(s.gloves[side].positions, T)
        assert set(k for k in der.fingertips if k.startswith(side)) == set(want)
        for k, v in want.items():
            np.testing.assert_allclose(der.fingertips[k], v, atol=1e-9)
    # The flat right hand's middle tip sits 17.6 cm along the wrist x axis.
    tip = der.fingertips["right/middle.tip"][-1, :3, 3]
    np.testing.assert_allclose(tip - s.wrists["right"].positions[-1], [0.1763, 0.009, 0], atol=1e-3)


def test_contact_when_fingertip_touches_object(touch):
    _d, x_face, rep, der = touch
    call, t = der.contacts, der.synced.times
    assert rep.n_contacts == call.step.size > 0
    pairs = set(zip(call.o1, call.o2, strict=True))
    assert pairs == {("right_middle_distal", SALT), (SALT, "table")}
    # The box rests 1 mm above the table top at every step (tracked object vs static table).
    on_table = np.array([o == SALT for o in call.o1])
    np.testing.assert_array_equal(call.step[on_table], np.arange(t.size))
    np.testing.assert_allclose(call.dx[on_table], 0.001, atol=1e-6)
    np.testing.assert_allclose(call.n1[on_table], np.tile([0, 0, -1.0], (t.size, 1)), atol=1e-6)
    c = Contacts(*(np.asarray(getattr(call, f))[~on_table] for f in Contacts.__dataclass_fields__))
    steps = np.unique(c.step)
    # 2 mm at rest from t = 0.8 s; approaching at 62.5 mm/s it enters 5 mm 48 ms earlier.
    assert t[steps[0]] == pytest.approx(0.8 - 0.003 / 0.0625, abs=0.011)
    np.testing.assert_array_equal(steps, np.arange(steps[0], t.size))
    rest = t[c.step] >= 0.8
    np.testing.assert_allclose(c.dx[rest], GAP_MM / 1000, atol=1e-5)
    np.testing.assert_allclose(c.p2[rest][:, 0], x_face, atol=1e-5)
    np.testing.assert_allclose(c.n1[rest], np.tile([1.0, 0, 0], (rest.sum(), 1)), atol=1e-3)
    np.testing.assert_allclose(call.n2, -call.n1, atol=1e-12)
    assert np.all(call.dx < 0.005)
    assert {"table", SALT, "right_index_distal", "left_wrist"} <= set(rep.contact_bodies)
    # Right hand is flat ("open") throughout; both hands get a grasp class per step.
    assert set(der.grasp_classes["right"]) == {"open"}
    assert len(der.grasp_classes["left"]) == t.size
    assert set(der.velocities) == set(der.synced.streams())
    info = der.metadata["pbd.derived"]["ingest"]
    assert info["contact_threshold"] == 0.005 and info["missing"] == []


def _ros2_objects_as_pose(path: Path, d: Demo) -> Path:
    """Only PoseStamped topics: two wrists and the salt box."""
    with open(path, "wb") as f, Ros2Writer(f) as w:
        sid = w.register_msgdef("geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        streams = [(f"/vrpn/{s}_wrist/pose", d.t_wrist, *d.wrists[s]) for s in d.wrists]
        streams.append(("/vision/salt/pose", d.t_vision, *d.objects[SALT]))
        for topic, t, p, q in streams:
            for ns, pi, qi in zip(
                (np.rint(t * 1e9).astype(np.int64) + ORIGIN_NS).tolist(),
                p.tolist(),
                q.tolist(),
                strict=True,
            ):
                msg = {
                    "header": {
                        "stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9},
                        "frame_id": "world",
                    },
                    "pose": {
                        "position": dict(zip("xyz", pi, strict=True)),
                        "orientation": dict(zip("xyzw", qi, strict=True)),
                    },
                }
                w.write_message(topic, sid, msg, log_time=ns)
    return path


def _task_file(tmp: Path, topics: dict) -> Path:
    """A schema-valid task file for recorded demonstrations of the salt-box scene."""
    task = {
        "format": "pbd.task/1",
        "task": "touch",
        "scene": SCENE_NAME,
        "robot": "adero",
        "constraint_set": 1,
        "hands": ["left", "right"],
        "demonstrations": {"initial": {"recorded": ["raw_demos/touch/initial/demo_000.mcap"]}},
        "topics": topics,
        "ingest": {"rate": 100.0, "contact_threshold": 0.005},
    }
    p = tmp / "touch.yaml"
    p.write_text(yaml.safe_dump(task))
    return p


def test_ros2_recording_gives_the_same_derived_streams(touch, tmp_path, classifier):
    d, _x, _rep, der = touch
    topics = {
        "/vrpn/left_wrist/pose": {"role": "wrist", "side": "left"},
        "/vrpn/right_wrist/pose": {"role": "wrist", "side": "right"},
        "/left/glove/joint_states": {"role": "glove", "side": "left"},
        "/right/glove/joint_states": {"role": "glove", "side": "right"},
        **{
            f"/ft/{s}/{f}": {"role": "forces", "side": s, "finger": f}
            for s in ("left", "right")
            for f in FINGERS
        },
        "/tf": {"role": "objects"},
    }
    raw = write_ros2(tmp_path / "ros.mcap", d, ORIGIN_NS)
    rep = run(raw, tmp_path / "ros_derived.mcap", _task_file(tmp_path, topics), None, classifier)
    r = read_derived(tmp_path / "ros_derived.mcap")
    assert rep.source == "ros2" and rep.missing_modalities == ()
    np.testing.assert_allclose(r.synced.times, der.synced.times, atol=1e-9)
    for k, v in der.fingertips.items():
        np.testing.assert_allclose(r.fingertips[k], v, atol=1e-9)
    for k, v in der.synced.streams().items():
        w = r.synced.streams()[k]
        for name in ("positions", "quats", "forces"):
            if hasattr(v, name):
                np.testing.assert_allclose(getattr(w, name), getattr(v, name), atol=1e-9)
    np.testing.assert_array_equal(r.contacts.step, der.contacts.step)
    assert r.contacts.o1 == der.contacts.o1 and r.contacts.o2 == der.contacts.o2
    np.testing.assert_allclose(r.contacts.dx, der.contacts.dx, atol=1e-9)
    assert r.grasp_classes == der.grasp_classes
    for k, v in der.velocities.items():
        np.testing.assert_allclose(r.velocities[k], v, atol=1e-6)


def test_ros2_wrists_and_objects_only_report_missing_modalities(tmp_path, caplog):
    d, _x = make_touch_demo(duration=1.5)
    topics = {
        "/vrpn/left_wrist/pose": {"role": "wrist", "side": "left"},
        "/vrpn/right_wrist/pose": {"role": "wrist", "side": "right"},
        "/vision/salt/pose": {"role": "objects", "object": SALT},
        "/left/glove/joint_states": {"role": "glove", "side": "left"},  # mapped, not recorded
    }
    raw = _ros2_objects_as_pose(tmp_path / "poses.mcap", d)
    with caplog.at_level("WARNING", logger="pbd.ingest"):
        rep = run(raw, tmp_path / "d.mcap", _task_file(tmp_path, topics))
    assert rep.missing_modalities == ("glove", "tactile")
    assert any("modality glove missing" in m for m in caplog.messages)
    r = read_derived(tmp_path / "d.mcap")
    assert r.fingertips == {} and r.grasp_classes == {}
    assert r.metadata["pbd.derived"]["missing_modalities"] == ["glove", "tactile"]
    assert "fk/right: no glove" in r.metadata["pbd.derived"]["ingest"]["skipped"]
    # Only the palm proxies take part; the flat palm stays ~15 cm behind the box, which rests
    # on the table throughout.
    assert set(rep.contact_bodies) == {"left_wrist", "right_wrist", SALT, "table"}
    assert set(zip(r.contacts.o1, r.contacts.o2, strict=True)) == {(SALT, "table")}
    np.testing.assert_array_equal(r.contacts.step, np.arange(rep.steps))


def test_file_without_mapped_topics_fails_listing_what_it_has(tmp_path):
    d, _x = make_touch_demo(duration=0.5)
    raw = _ros2_objects_as_pose(tmp_path / "poses.mcap", d)
    topics = {"/other/pose": {"role": "wrist", "side": "right"}}
    with pytest.raises(PbdError, match=r"none of the mapped topics .* it has: /vision/salt/pose"):
        run(raw, tmp_path / "d.mcap", topics=topics)
    with RecordingWriter(
        tmp_path / "plan.mcap", {"task": "t", "demo_id": "x", "set": "tests"}
    ) as w:
        w.write_joint_states("/plan/joint_states", [0.0, 0.1], ["j1"], [[0.0], [0.1]])
    with pytest.raises(PbdError, match=r"no demonstration channels.*has: /plan/joint_states"):
        run(tmp_path / "plan.mcap", tmp_path / "d2.mcap")
    assert not (tmp_path / "d.mcap").exists() and not (tmp_path / "d2.mcap").exists()


# ------------------------------------------------------------------ bad input through the CLI


@pytest.fixture
def cli(monkeypatch):
    if "pbd.cli._ingest" not in pbd.cli._COMMAND_MODULES:
        monkeypatch.setattr(
            pbd.cli, "_COMMAND_MODULES", (*pbd.cli._COMMAND_MODULES, "pbd.cli._ingest")
        )
    return pbd.cli.main


def _expect_one_line_error(cli, capsys, raw: Path, out: Path, *patterns: str) -> str:
    code = cli(["ingest", str(raw), "--out", str(out), "-q"])
    err = capsys.readouterr().err.strip()
    assert code == 1
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith(f"pbd: {raw}")
    for p in patterns:
        assert p in err, err
    assert not out.exists() and not list(out.parent.glob(f".{out.name}*"))
    return err


def test_bad_inputs_give_one_line_errors_and_no_output(tmp_path, cli, capsys):
    d, _x = make_touch_demo(duration=1.0)
    good = write_pbd_demo(tmp_path / "good.mcap", d)
    out = tmp_path / "o" / "d.mcap"
    out.parent.mkdir()
    data = good.read_bytes()
    (tmp_path / "trunc.mcap").write_bytes(data[: len(data) // 2])
    _expect_one_line_error(cli, capsys, tmp_path / "trunc.mcap", out, "truncated")
    d2, _ = make_touch_demo(duration=1.0)
    d2.wrists.clear()
    nowrist = write_pbd_demo(tmp_path / "nowrist.mcap", d2)
    _expect_one_line_error(cli, capsys, nowrist, out, "no wrist tracker", "/glove/left/joints")
    d3, _ = make_touch_demo(duration=1.0)
    d3.gloves["right"] = np.full_like(d3.gloves["right"], np.nan)
    with RecordingWriter(
        tmp_path / "nan.mcap", {"task": "t", "demo_id": "n", "set": "initial"}, allow_nan=True
    ) as w:
        w.write_wrist("right", d3.t_wrist, *d3.wrists["right"])
        w.write_glove("right", d3.t_glove, d3.gloves["right"])
    _expect_one_line_error(cli, capsys, tmp_path / "nan.mcap", out, "/glove/right/joints", "NaN")
    with RecordingWriter(
        tmp_path / "back.mcap", {"task": "t", "demo_id": "b", "set": "initial"}
    ) as w:
        t = d.t_wrist.copy()
        t[50] = t[48]
        w.write_wrist("right", t, *d.wrists["right"])
    _expect_one_line_error(
        cli, capsys, tmp_path / "back.mcap", out, "/tracker/right/wrist", "t=0.48 s", "backwards"
    )
    from pbd.io import JsonMcapWriter

    with JsonMcapWriter(tmp_path / "schema.mcap") as w:
        w.add_channel("/tracker/right/wrist", "foxglove.PoseInFrame")
        w._writer.register_schema(name="acme.Thing", encoding="jsonschema", data=b"{}")
        cid = w._writer.register_channel(topic="/acme", message_encoding="json", schema_id=2)
        w._writer.add_message(channel_id=cid, log_time=0, publish_time=0, data=b"{}")
    _expect_one_line_error(cli, capsys, tmp_path / "schema.mcap", out, "unknown schema", "/acme")


def test_long_vision_dropout_is_flagged_not_fatal(tmp_path, classifier):
    d, _x = make_touch_demo(duration=3.0)
    lost = (d.t_vision > 0.5) & (d.t_vision < 2.5)
    d.visible = {SALT: ~lost}
    raw = write_pbd_demo(tmp_path / "drop.mcap", d)
    rep = run(raw, tmp_path / "d.mcap", classifier=classifier)
    gaps = [g for g in rep.gaps if g.channel == f"/vision/objects[{SALT}]"]
    assert len(gaps) == 1 and gaps[0].duration == pytest.approx(2.0, abs=0.07)
    r = read_derived(tmp_path / "d.mcap")
    t, ok = r.synced.times, r.synced.valid[f"object/{SALT}"]
    assert not ok[(t > 0.6) & (t < 2.4)].any() and ok[(t < 0.45) | (t > 2.55)].all()
    assert [g.channel for g in r.synced.gaps] == [f"/vision/objects[{SALT}]"]


def test_vision_ending_early_does_not_cut_the_demonstration(tmp_path, classifier):
    d, _x = make_touch_demo(duration=2.0)
    d.visible = {SALT: d.t_vision < 1.2}  # vision loses the box for the last 0.8 s
    raw = write_pbd_demo(tmp_path / "early.mcap", d)
    rep = run(raw, tmp_path / "d.mcap", classifier=classifier)
    assert rep.steps == 201  # the wrists' 2 s, not vision's 1.2 s
    r = read_derived(tmp_path / "d.mcap")
    t, ok = r.synced.times, r.synced.valid[f"object/{SALT}"]
    assert t[-1] == pytest.approx(2.0) and np.array_equal(ok, t <= d.t_vision[17] + 1e-9)
    (g,) = r.synced.gaps
    assert (g.channel, g.reason) == (f"/vision/objects[{SALT}]", "outside stream")
    assert g.t_start == pytest.approx(d.t_vision[17]) and g.t_end == pytest.approx(2.0)
    # The box holds its last seen pose, so the fingertip still touches it after vision ends.
    box = r.synced.objects[SALT].positions
    np.testing.assert_allclose(box[t > 1.2], np.tile(box[t <= 1.2][-1], ((t > 1.2).sum(), 1)))
    assert set(r.contacts.step.tolist()) >= set(range(150, 201))


def test_stage_module_runs_from_the_command_line(tmp_path):
    d, _x = make_touch_demo(duration=0.5)
    raw = write_pbd_demo(tmp_path / "r.mcap", d)
    ok = subprocess.run(
        [sys.executable, "-m", "stages.ingest", str(raw), "--out", str(tmp_path / "d.mcap")],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert ok.returncode == 0, ok.stderr
    assert "51 steps at 100 Hz" in ok.stdout and (tmp_path / "d.mcap").exists()
    bad = subprocess.run(
        [sys.executable, "-m", "stages.ingest", str(tmp_path / "nope.mcap"), "--out", "x.mcap"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 1 and "Traceback" not in bad.stderr
    assert bad.stderr.strip().count("\n") == 0 and "nope.mcap: cannot open" in bad.stderr


def test_compute_contacts_matches_analytic_distances_and_skips_groups():
    from pbd.learning import ContactBody, compute_contacts
    from pbd.world import Shape

    m = 5
    T = np.tile(np.eye(4), (m, 1, 1))
    T[:, 2, 3] = [0.2, 0.05, 0.013, 0.009, 0.006]  # sphere centre heights over the box top
    ball = ContactBody("ball", (Shape("sphere", (0.01,)),), T, "hand")
    box_T = np.eye(4)[None].copy()
    box_T[0, 2, 3] = -0.01  # top face at z = 0
    box = ContactBody("box", (Shape("box", (0.2, 0.2, 0.02)),), box_T, "static")
    lid_T = np.eye(4)[None].copy()
    lid_T[0, 2, 3] = 0.0005  # a lid 1 mm thick on the box, top at z = 0.001
    lid = ContactBody("box/lid", (Shape("box", (0.1, 0.1, 0.001)),), lid_T, "object", "box")
    base = ContactBody("box/base", (Shape("box", (0.1, 0.1, 0.001)),), box_T, "object", "box")
    c = compute_contacts([ball, box, lid, base], m)
    # Same-group pair (lid, base) is never tested; ball vs lid/base/box where within 5 mm.
    assert ("box/lid", "box/base") not in set(zip(c.o1, c.o2, strict=True))
    pairs = list(zip(c.o1, c.o2, strict=True))
    sel = [i for i, p in enumerate(pairs) if p == ("ball", "box")]
    np.testing.assert_array_equal(c.step[sel], [2, 3, 4])
    np.testing.assert_allclose(c.dx[sel], [0.003, -0.001, -0.004], atol=1e-6)
    np.testing.assert_allclose(c.n1[sel], np.tile([0, 0, -1.0], (3, 1)), atol=1e-6)
    np.testing.assert_allclose(c.p1[sel[0]], [0, 0, 0.003], atol=1e-6)
    np.testing.assert_allclose(c.p2[sel[0]], [0, 0, 0.0], atol=1e-6)
    # The lid touches the box at every step (tracked vs static), the base overlaps it; the
    # ball reaches the lid from step 2 on (2 mm, then overlapping).
    assert sorted(c.step[[i for i, p in enumerate(pairs) if p == ("box/lid", "box")]]) == [
        0,
        1,
        2,
        3,
        4,
    ]
    on_lid = [i for i, p in enumerate(pairs) if p == ("ball", "box/lid")]
    np.testing.assert_array_equal(c.step[on_lid], [2, 3, 4])
    np.testing.assert_allclose(c.dx[on_lid], [0.002, -0.002, -0.005], atol=1e-6)


def test_teacher_hand_length_from_metadata_scales_fk(tmp_path, classifier):
    d, _x = make_touch_demo(duration=0.5)
    path = tmp_path / "big.mcap"
    meta = {
        "task": "t",
        "demo_id": "b",
        "set": "initial",
        "hand_model": "HumanHand(hand_length=0.21)",
    }
    with RecordingWriter(path, meta, scene_yaml=SCENE_TEXT, time_origin_ns=ORIGIN_NS) as w:
        w.write_wrist("left", d.t_wrist, *d.wrists["left"])
        w.write_glove("left", d.t_glove, d.gloves["left"])
        w.write_objects(d.t_vision, d.objects)
    run(path, tmp_path / "d.mcap", classifier=classifier)
    der = read_derived(tmp_path / "d.mcap")
    s = der.synced
    T = transform_from_pq(s.wrists["left"].positions, s.wrists["left"].quats)
    want = HumanHand("left", 0.21).fingertip_poses(s.gloves["left"].positions, T)
    for k, v in want.items():
        np.testing.assert_allclose(der.fingertips[k], v, atol=1e-9)
    assert der.metadata["pbd.derived"]["ingest"]["hand_length"] == 0.21
    meta["hand_length"] = 2.0
    with RecordingWriter(tmp_path / "bad.mcap", meta, scene_yaml=SCENE_TEXT) as w:
        w.write_wrist("left", d.t_wrist, *d.wrists["left"])
    with pytest.raises(PbdError, match="bad.mcap: metadata pbd.demo: hand length 2.0"):
        run(tmp_path / "bad.mcap", tmp_path / "e.mcap", classifier=classifier)


def test_task_topics_do_not_apply_to_pbd_recordings(tmp_path, classifier):
    d, _x = make_touch_demo(duration=0.5)
    raw = write_pbd_demo(tmp_path / "r.mcap", d, scene=False)
    task = _task_file(tmp_path, {"/vrpn/right_wrist/pose": {"role": "wrist", "side": "right"}})
    rep = run(raw, tmp_path / "d.mcap", task, classifier=classifier)
    assert rep.source == "pbd" and rep.n_contacts > 0  # scene from the task file
    assert read_derived(tmp_path / "d.mcap").metadata["pbd.derived"]["ingest"]["task"] == "touch"
