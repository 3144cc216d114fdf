"""``pbd render-plan``: key frames of a plan file as PNGs, and one-line errors on bad input."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from PIL import Image

import pbd.cli
from pbd.cli import main
from pbd.cli._plan import keyframe_indices
from pbd.io import JsonMcapWriter, Plan, PlanRegion, plan_metadata, read_plan
from pbd.regions import Box
from pbd.simulation import write_robot_plan
from pbd.world import DEFAULT_OBJECTS_PATH, load_robot, load_scene

SCENE = {
    "format": "pbd.scene/1",
    "name": "render_test",
    "description": "",
    "object_database": str(DEFAULT_OBJECTS_PATH),
    "robot": {"name": "albert", "base_pose": [0.22, 0, 0, 0, 0, 0]},
    "objects": {
        "table": {"model": "table", "pose": [0.95, 0, 0, 0, 0, 0]},
        "cylinder": {"model": "cylinder", "on": "table/top", "pose": [-0.15, -0.3, 0, 0, 0, 0]},
    },
    "obstacles": {},
}
W, H = 96, 72


@pytest.fixture(autouse=True)
def with_render_plan(monkeypatch):
    # The lead registers the module in _COMMAND_MODULES; until then add it for the tests.
    if "pbd.cli._plan" not in pbd.cli._COMMAND_MODULES:
        monkeypatch.setattr(
            pbd.cli, "_COMMAND_MODULES", (*pbd.cli._COMMAND_MODULES, "pbd.cli._plan")
        )


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("render-plan")
    (d / "scene.yaml").write_text(yaml.safe_dump(SCENE))
    scene = load_scene(d / "scene.yaml")
    robot = load_robot("albert")
    q1 = robot.home.copy()
    q1[0], q1[1] = 0.8, 0.2
    s = np.linspace(0, 1, 6)
    n = s.size
    objects = {k: np.repeat(T[None], n, axis=0) for k, T in scene.object_poses().items()}
    objects["cylinder"][:, 1, 3] += 0.2 * s  # slides along y
    region = PlanRegion(
        "n1.position.cylinder.table",
        "table/top",
        scene.frame_tree().world_poses("table/top")[0],
        Box([-0.15, -0.2, 0.1], [0, 0, 0], [-0.1] * 3, [0.1] * 3).to_dict(),
        (0.0, 1.0),
    )
    plan = Plan(
        2.0 * s,
        robot.joint_names,
        robot.home + (q1 - robot.home) * s[:, None],
        objects,
        regions=(region,),
        metadata=plan_metadata(
            model="m.yaml",
            model_sha256="0" * 64,
            scene="render_test",
            robot="albert",
            seed=1,
            success=True,
            progress=1,
            planning_time=0.5,
        ),
        T_world_base=scene.robot.T_world_base,
    )
    path = d / "plan.mcap"
    write_robot_plan(path, plan, robot, yaml.safe_dump(scene.to_dict()))
    return path, d / "cache"


def _frames(directory):
    return sorted(directory.glob("frame_*.png"))


def test_render_plan_writes_distinct_non_uniform_frames(plan_file, tmp_path, capsys):
    path, cache = plan_file
    out = tmp_path / "frames"
    args = ["render-plan", str(path), "--out", str(out), "--keyframes", "3"]
    assert main([*args, "--width", str(W), "--height", str(H), "--cache", str(cache)]) == 0
    plan = read_plan(path)
    expect = keyframe_indices(plan.times, plan.segment_boundaries(), 3, None)
    files = _frames(out)
    assert [f.name for f in files] == [f"frame_{k:03d}.png" for k in range(len(expect))]
    assert "wrote" in capsys.readouterr().out
    imgs = [np.asarray(Image.open(f).convert("RGB")) for f in files]
    for im in imgs:
        assert im.shape == (H, W, 3)
        assert im.reshape(-1, 3).std(axis=0).max() > 10
    # The robot moved between the first and the last frame.
    assert np.count_nonzero(np.any(imgs[0] != imgs[-1], axis=2)) > 30


def test_regions_are_drawn_only_while_active(plan_file, tmp_path):
    path, cache = plan_file
    common = ["--every", "5", "--width", str(W), "--height", str(H), "--cache", str(cache)]
    assert main(["render-plan", str(path), "--out", str(tmp_path / "a"), *common]) == 0
    assert main(["render-plan", str(path), "--out", str(tmp_path / "b"), "--regions", *common]) == 0
    a, b = _frames(tmp_path / "a"), _frames(tmp_path / "b")
    # Samples 0 and 5 (every 5th) plus sample 2 (t = 0.8 s), the nearest to the window end 1 s.
    assert len(a) == len(b) == 3
    imgs = [[np.asarray(Image.open(f).convert("RGB")) for f in frames] for frames in (a, b)]
    for k in (0, 1):  # region active: drawn
        assert np.count_nonzero(np.any(imgs[0][k] != imgs[1][k], axis=2)) > 20
    np.testing.assert_array_equal(imgs[0][2], imgs[1][2])  # window over at t = 2 s


def _assert_one_line_error(capsys, *needles):
    err = capsys.readouterr().err
    assert err.startswith("pbd: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for n in needles:
        assert n in err, err


def test_not_an_mcap_file(tmp_path, capsys):
    bad = tmp_path / "plan.mcap"
    bad.write_text("not an mcap\n" * 20)
    assert main(["render-plan", str(bad), "--out", str(tmp_path / "f")]) == 1
    _assert_one_line_error(capsys, str(bad))


def test_missing_channel(tmp_path, capsys):
    bad = tmp_path / "joints_only.mcap"
    with JsonMcapWriter(bad) as w:
        w.write_joint_states("/plan/joint_states", [0.0, 1.0], ["j"], [[0.0], [1.0]])
    assert main(["render-plan", str(bad), "--out", str(tmp_path / "f")]) == 1
    _assert_one_line_error(capsys, "missing channel", "/plan/objects")


def test_bad_options(plan_file, tmp_path, capsys):
    path, _ = plan_file
    assert main(["render-plan", str(path), "--out", str(tmp_path / "f"), "--every", "0"]) == 1
    _assert_one_line_error(capsys, "--every must be >= 1")
    with pytest.raises(SystemExit):
        main(["render-plan", str(path), "--out", "x", "--every", "2", "--keyframes", "2"])


def test_keyframe_indices():
    t = np.linspace(0.0, 2.0, 11)  # 0.2 s apart
    np.testing.assert_array_equal(keyframe_indices(t, np.array([]), 3, None), [0, 5, 10])
    np.testing.assert_array_equal(
        keyframe_indices(t, np.array([0.5, 0.61]), 2, None), [0, 2, 3, 10]
    )
    np.testing.assert_array_equal(keyframe_indices(t, np.array([]), None, 4), [0, 4, 8, 10])
