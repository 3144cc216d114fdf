"""The pybullet world: poses in URDF frames, agreement with the kinematics, drawing, scenes."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from _sim_helpers import scene_at

from pbd import PbdError
from pbd.regions import Box, Cylinder
from pbd.simulation import PhysicsWorld, load_scene_text
from pbd.spatial import random_transform
from pbd.world import load_robot


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    d = tmp_path_factory.mktemp("world")
    robot = load_robot("albert")
    w = PhysicsWorld(scene_at(d), robot, cache_dir=d / "urdf-cache")
    yield w
    w.close()


def test_objects_start_at_their_scene_poses_and_move_in_urdf_frames(world):
    for name, T in world.scene.object_poses().items():
        np.testing.assert_allclose(world.object_pose(name), T, atol=1e-6)
    T = random_transform(np.random.default_rng(3), 1)[0]
    T[:3, 3] = [0.7, 0.2, 1.2]
    # The cylinder's centre of mass is 9 cm above its object frame: the conversion matters.
    world.set_object_pose("cylinder", T)
    np.testing.assert_allclose(world.object_pose("cylinder"), T, atol=1e-6)
    world.set_object_pose("cylinder", world.scene.object_poses()["cylinder"])


def test_robot_frames_agree_with_the_kinematics(world):
    robot = world.robot
    kin = robot.kinematics()
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.lower, robot.upper)
    world.set_configuration(q)
    np.testing.assert_allclose(world.configuration(), q, atol=1e-9)
    fk = kin.batch_fk(q[None], list(robot.frames), T_w_root=world.scene.robot.T_world_base)
    for f, T in fk.items():
        np.testing.assert_allclose(world.robot_frame_pose(f), T[0], atol=1e-5, err_msg=f)
    world.set_configuration(robot.home)


def test_unknown_names_raise_pbd_errors(world):
    with pytest.raises(PbdError, match="no object 'mug'"):
        world.object_pose("mug")
    with pytest.raises(PbdError, match="no link or frame 'left/tcp'"):
        world.robot_link("left/tcp")


def test_render_and_region_visuals_change_the_picture(world):
    cam = world.auto_camera()
    plain = world.render(96, 72, cam)
    assert plain.shape == (72, 96, 3) and plain.dtype == np.uint8
    assert plain.reshape(-1, 3).std(axis=0).max() > 10
    T = world.scene.object_poses()["cylinder"]
    ids = world.add_region_visual(
        Cylinder([0, 0, 0.1], [0, 0, 0], [0, 0.1], [0, 6.0], [0, 0.2]).to_dict(), T
    )
    ids += world.add_region_visual(
        Box([0, 0, 0.3], [0, 0, 0.5], [-0.1] * 3, [0.1] * 3).to_dict(), T
    )
    assert len(ids) == 2
    drawn = world.render(96, 72, cam)
    assert np.count_nonzero(np.any(drawn != plain, axis=2)) > 20
    world.clear_visuals()
    np.testing.assert_array_equal(world.render(96, 72, cam), plain)


def test_scene_text_round_trip(world):
    text = yaml.safe_dump(world.scene.to_dict())
    scene = load_scene_text(text)
    assert scene.names == world.scene.names
    for name, T in world.scene.object_poses().items():
        np.testing.assert_allclose(scene.object_poses()[name], T, atol=1e-8)
    with pytest.raises(PbdError, match="scene.yaml"):
        load_scene_text("format: pbd.scene/1\nname: [")


def test_saved_states_restore_robot_and_objects(world):
    robot = world.robot
    sid = world.save_state()
    q_before = world.configuration()
    T_before = world.object_pose("cylinder")
    q = robot.home.copy()
    q[0] += 0.4
    world.set_configuration(q)
    T = T_before.copy()
    T[2, 3] += 0.3
    world.set_object_pose("cylinder", T)
    for _ in range(10):
        world.step()  # the cylinder starts to fall
    assert world.object_pose("cylinder")[2, 3] < T[2, 3]
    world.restore_state(sid)
    world.remove_state(sid)
    np.testing.assert_allclose(world.configuration(), q_before, atol=1e-12)
    np.testing.assert_allclose(world.object_pose("cylinder"), T_before, atol=1e-9)


def test_articulated_furniture_is_fixed_and_articulated_objects_are_free(tmp_path):
    from pbd.world import load_scene, scene_path

    # A fridge (furniture, door joint) and a bottle (screw cap on a revolute joint).
    scene = load_scene(scene_path("bottle_in_fridge"))
    with PhysicsWorld(scene, load_robot("albert"), cache_dir=tmp_path / "urdf-cache") as w:
        assert w.fixed["fridge"] and w.fixed["table"]
        assert not w.fixed["bottle"]
        T_fridge = w.object_pose("fridge")
        T_rest = w.object_pose("bottle")
        T = T_rest.copy()
        T[2, 3] += 0.05
        w.set_object_pose("bottle", T)
        for _ in range(240):
            w.step()
        # The raised bottle falls back onto the table (a fixed base would leave it hanging).
        np.testing.assert_allclose(w.object_pose("bottle")[:3, 3], T_rest[:3, 3], atol=5e-3)
        np.testing.assert_allclose(w.object_pose("fridge"), T_fridge, atol=1e-9)
