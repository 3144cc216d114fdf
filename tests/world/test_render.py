"""Rendering scenes with pybullet's TinyRenderer, and the ``pbd scene`` command line."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pybullet_data
import pytest
from PIL import Image

from pbd import PbdError
from pbd.cli import main
from pbd.cli._scene import parse_config
from pbd.world import SCENES_DIR, Camera, load_scene, render_scene, scene_path

ALL_SCENES = sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))
W, H = 160, 120
KUKA = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("urdf-cache")


@pytest.mark.parametrize("name", ALL_SCENES)
def test_every_scene_renders_with_its_objects_in_view(name, tmp_path, cache):
    scene = load_scene(scene_path(name))
    out = tmp_path / f"{name}.png"
    result = render_scene(scene, out, width=W, height=H, cache_dir=cache)
    img = np.asarray(Image.open(out))
    assert img.shape == (H, W, 3)
    assert img.reshape(-1, 3).std(axis=0).max() > 10  # not a uniform picture
    assert set(result.pixels) == set(scene.names)
    for p in scene.placements:
        hidden_in_pocket = p.on is not None and "/pocket_" in p.on
        if not hidden_in_pocket:
            assert result.pixels[p.name] > 0, f"{p.name} is not visible"
    # The task objects (not furniture) are what the camera frames: they cover real area.
    task = [n for n, m in scene.models.items() if m.category != "furniture"]
    assert sum(result.pixels[n] for n in task) >= 10 or not task


def test_render_with_a_robot_and_joint_values(tmp_path, cache):
    scene = load_scene(scene_path("grasp_smacks"))
    q = {f"lbr_iiwa_joint_{i}": 0.3 for i in range(1, 8)}
    a = render_scene(
        scene, tmp_path / "a.png", KUKA, [0.3, 0, 0.72, 0, 0, 0], q, W, H, cache_dir=cache
    )
    assert a.pixels["robot"] > 50 and a.pixels["smacks"] > 0
    b = render_scene(
        scene, tmp_path / "b.png", KUKA, np.eye(4), {"lbr_iiwa_joint_2": 1.2}, W, H, cache_dir=cache
    )
    assert not np.array_equal(np.asarray(Image.open(a.path)), np.asarray(Image.open(b.path)))
    with pytest.raises(PbdError, match="no joint 'elbow'"):
        render_scene(scene, tmp_path / "c.png", KUKA, None, {"elbow": 0.1}, W, H, cache_dir=cache)
    assert not (tmp_path / "c.png").exists()


def test_camera_and_joint_values_change_the_picture(tmp_path, cache):
    scene = load_scene(scene_path("bottle_in_fridge"))
    a = render_scene(scene, tmp_path / "a.png", width=W, height=H, cache_dir=cache)
    b = render_scene(
        scene,
        tmp_path / "b.png",
        width=W,
        height=H,
        cache_dir=cache,
        camera=Camera(target=(1.0, 0.45, 0.7), distance=2.5, yaw=np.pi, pitch=0.3),
    )
    assert a.pixels != b.pixels
    closed = replace(scene, joint_values={"fridge/door": 0.0})
    c = render_scene(
        closed,
        tmp_path / "c.png",
        width=W,
        height=H,
        cache_dir=cache,
        camera=Camera(target=(1.0, 0.45, 0.7), distance=2.5, yaw=np.pi, pitch=0.3),
    )
    assert c.pixels["fridge"] != b.pixels["fridge"]


def test_cli_render_and_check(tmp_path, capsys):
    out = tmp_path / "x.png"
    rc = main(
        [
            "scene",
            "render",
            "pour_in",
            "--out",
            str(out),
            "--width",
            "120",
            "--height",
            "90",
            "--seed",
            "3",
        ]
    )
    assert rc == 0 and out.exists()
    assert Image.open(out).size == (120, 90)
    assert main(["scene", "check", "pour_in", str(scene_path("press_key"))]) == 0
    assert "ok" in capsys.readouterr().out
    assert main(["scene", "render", "no_such_task", "--out", str(out)]) == 1
    assert "no_such_task" in capsys.readouterr().err
    assert main(["scene", "render", "pour_in", "--config", "1,2", "--out", str(out)]) == 1
    assert "--config needs --robot" in capsys.readouterr().err


def test_cli_reports_colliding_scene(tmp_path, capsys):
    # The bottle moved onto the cup's table position.
    text = scene_path("pour_in").read_text()
    text = text.replace("pose: [-0.2, 0.0, 0,", "pose: [-0.2, 0.25, 0,")
    assert text.count("pose: [-0.2, 0.25, 0,") == 2
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    assert main(["scene", "check", str(p)]) == 1
    assert "'bottle' and 'cup' collide" in capsys.readouterr().out


def test_parse_config(tmp_path):
    names = ("j1", "j2", "j3")
    assert parse_config("0.1, 0.2,0.3", names) == {"j1": 0.1, "j2": 0.2, "j3": 0.3}
    f = tmp_path / "q.yaml"
    f.write_text("j2: 0.5\n")
    assert parse_config(str(f), names) == {"j2": 0.5}
    f.write_text("[1, 2, 3]\n")
    assert parse_config(str(f), names) == {"j1": 1.0, "j2": 2.0, "j3": 3.0}
    with pytest.raises(PbdError, match="2 values for 3"):
        parse_config("1,2", names)
    with pytest.raises(PbdError, match="no joint 'j9'"):
        f.write_text("j9: 1\n")
        parse_config(str(f), names)
    with pytest.raises(PbdError, match="comma-separated"):
        parse_config("a,b", names)


def test_cli_render_with_the_scene_robot(tmp_path, capsys):
    import pbd.world

    if not hasattr(pbd.world, "load_robot"):
        pytest.skip("pbd.world.load_robot is not available")
    out = tmp_path / "r.png"
    rc = main(["scene", "render", "chips_can_to_rack", "--robot", "--out", str(out),
               "--width", "120", "--height", "90"])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    assert "robot" not in capsys.readouterr().out  # nothing reported as invisible
    assert main(["scene", "render", "pour_in", "--robot", "robbie", "--out", str(out)]) == 1
