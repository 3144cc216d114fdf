"""Scenes of every task (DESIGN.md §10), randomized trials, schema errors and the frame tree."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from jsonschema import Draft202012Validator

from pbd import PbdError, SchemaError, ValidationError
from pbd.spatial import invert_transform, matrix_from_rotvec, rotvec_from_matrix
from pbd.world import (
    SCENES_DIR,
    CollisionWorld,
    FrameTree,
    find_contacts,
    load_objects,
    load_scene,
    scene_path,
)

SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "scene.schema.json"
GRASP_OBJECTS = (
    "coke_plastic_large",
    "coke_plastic_small",
    "pringles",
    "danish_ham",
    "orange_marmelade",
    "vitalis_cereals",
    "smacks",
    "yellow_salt_box",
    "mildessa",
    "becher",
)
TASKS = (
    *(f"grasp_{o}" for o in GRASP_OBJECTS),
    "pour_in",
    "bottle_in_fridge",
    "bottle_in_crate",
    "cylinder_in_crate",
    "chips_can_to_rack",
    "press_key",
    "cup_on_saucer",
    "bottle_opening",
    "bottle_closing",
    "lift_chair",
    "chess_knight",
    "lift_spoon",
)
ALL_SCENES = sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))


def _walk_properties(node, path="$"):
    """Yield (path, schema) of every declared property in a JSON schema."""
    if isinstance(node, dict):
        for name, sub in (node.get("properties") or {}).items():
            yield f"{path}.{name}", sub
        for key, sub in node.items():
            yield from _walk_properties(sub, f"{path}.{key}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            yield from _walk_properties(sub, f"{path}[{i}]")


def test_schema_is_valid_and_every_key_is_described():
    schema = json.loads(SCHEMA.read_text())
    Draft202012Validator.check_schema(schema)
    assert [p for p, s in _walk_properties(schema) if "description" not in s] == []


def test_every_task_has_a_scene():
    assert sorted(set(TASKS) - set(ALL_SCENES)) == []


@pytest.mark.parametrize("name", ALL_SCENES)
def test_scene_loads_without_initial_collisions(name):
    scene = load_scene(scene_path(name))
    assert scene.name == name
    assert scene.robot.name in ("adero", "albert", "pr2")
    assert scene.collisions() == []
    assert scene.support_violations() == []
    poses = scene.object_poses()
    assert set(poses) == set(scene.names)
    # Everything stands on the floor or above it, and the tree resolves every frame.
    tree = scene.frame_tree()
    for fid in tree.frame_ids:
        T = tree.world_poses(fid)
        assert T.shape == (1, 4, 4) and np.isfinite(T).all()
    for inst, model in scene.models.items():
        low = (poses[inst] @ np.c_[model.mesh().vertices, np.ones(len(model.mesh().vertices))].T)[2]
        assert low.min() > -1e-6, inst


@pytest.mark.parametrize("name", ALL_SCENES)
def test_scene_collision_pieces_start_apart(name):
    # The convex collision pieces (what CollisionWorld, contacts and the teacher use) of
    # different instances do not overlap in the initial scene either.
    scene = load_scene(scene_path(name))
    poses = scene.object_poses()
    world = CollisionWorld()
    for inst, m in scene.models.items():
        q = {
            j.name: scene.joint_values[f"{inst}/{j.name}"]
            for j in m.joints
            if f"{inst}/{j.name}" in scene.joint_values
        }
        for link, T in m.link_transforms(q, 1).items():
            world.add_body(f"{inst}/{link}", m.link(link).shapes, poses[inst] @ T[0], group=inst)
    pairs = [
        (a, b)
        for i, a in enumerate(world.bodies)
        for b in world.bodies[i + 1 :]
        if world.group(a) != world.group(b)
    ]
    deep = [(c.o1, c.o2, c.dx) for c in find_contacts(world, pairs, 1e-6) if c.dx < -1e-4]
    assert deep == []


@pytest.mark.parametrize("obj", GRASP_OBJECTS)
def test_grasp_scenes_use_the_fixed_pose_of_section_5_2_1(obj):
    scene = load_scene(scene_path(f"grasp_{obj}"))
    T = scene.object_poses()[obj]
    assert np.allclose(T[:3, 3], [0.90, -0.40, 0.721], atol=1e-9)
    assert np.allclose(T[:3, :3], np.eye(3))
    d = scene.randomize[obj]
    assert d.x == (-0.3, 0.3) and d.y == (-0.3, 0.3)
    assert d.yaw == pytest.approx((-np.pi / 4, np.pi / 4), abs=1e-5)


def test_sample_is_reproducible_and_within_ranges():
    scene = load_scene(scene_path("grasp_smacks"))
    nominal = scene.object_poses()["smacks"]
    a = [scene.sample(np.random.default_rng(7)).object_poses()["smacks"] for _ in range(2)]
    assert np.array_equal(a[0], a[1])
    rng = np.random.default_rng(3)
    samples = [scene.sample(rng).object_poses()["smacks"] for _ in range(30)]
    off = np.array([T[:3, 3] - nominal[:3, 3] for T in samples])
    yaw = np.array([rotvec_from_matrix(T[:3, :3])[2] for T in samples])
    assert np.all(np.abs(off[:, :2]) <= 0.3 + 1e-12) and np.allclose(off[:, 2], 0.0)
    assert np.all(np.abs(yaw) <= np.pi / 4 + 1e-6)
    assert off[:, 0].std() > 0.05 and yaw.std() > 0.1  # really random, not the nominal pose
    s = scene.sample(rng)
    assert s.sample(np.random.default_rng(7)).object_poses()["smacks"] == pytest.approx(a[0])
    assert np.array_equal(scene.object_poses()["smacks"], nominal)  # the original is unchanged


def test_pour_in_samples_distinct_grid_positions():
    scene = load_scene(scene_path("pour_in"))
    # The bottle column spans x -0.35..-0.05; the cup's ends 10 cm nearer (out of reach).
    grid = {(round(x, 6), 0.0) for x in (-0.35, -0.2, -0.05)}
    grid |= {(round(x, 6), 0.25) for x in (-0.35, -0.25, -0.15)}
    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(40):
        s = scene.sample(rng)
        b = tuple(np.round(s.placement("bottle").T_ref_object[:2, 3], 6))
        c = tuple(np.round(s.placement("cup").T_ref_object[:2, 3], 6))
        assert b in grid and c in grid and b != c
        # The left hand holds the cup: it stands in the left column, the bottle in the middle
        # one (the teacher never crosses the arms).
        assert c[1] == 0.25 and b[1] == 0.0
        seen.add((b, c))
    assert len(seen) == 9  # every cup/bottle pair of the two columns is drawn


def test_sampled_crate_carries_and_joint_ranges():
    scene = load_scene(scene_path("cylinder_in_crate_obstacles"))
    crate = scene.object_poses()["crate"]
    obst = scene.object_poses()["obstacle_1"]
    assert obst[2, 3] == pytest.approx(crate[2, 3] + 0.011 + 0.001)
    s = load_scene(scene_path("bottle_in_fridge"))
    vals = [s.sample(np.random.default_rng(i)).joint_values["fridge/door"] for i in range(10)]
    assert all(1.2 <= v <= 1.7 for v in vals) and np.std(vals) > 0.05


def test_sample_rejects_overlaps_and_off_table(tmp_path):
    # A crate randomized over a range much wider than the table: every accepted sample must be
    # on the table and clear of the bottle.
    doc = yaml.safe_load(scene_path("bottle_in_crate").read_text())
    doc["randomize"] = {"crate": {"x": [-0.6, 0.6], "y": [-1.2, 1.2], "yaw": [-3.14, 3.14]}}
    p = tmp_path / "wide.yaml"
    p.write_text(yaml.safe_dump(doc))
    scene = load_scene(p)
    rng = np.random.default_rng(5)
    for _ in range(15):
        s = scene.sample(rng)
        assert s.collisions() == [] and s.support_violations() == []
    doc["randomize"] = {"crate": {"x": [5.0, 6.0]}}
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(PbdError, match="no collision-free sample"):
        load_scene(p).sample(rng, max_tries=5)


def _scene_doc(**objects):
    return {
        "format": "pbd.scene/1",
        "name": "test",
        "robot": {"name": "albert", "base_pose": [0, 0, 0, 0, 0, 0]},
        "objects": {"table": {"model": "table", "pose": [0.95, 0, 0, 0, 0, 0]}, **objects},
    }


def _write(tmp_path, doc, text=None):
    p = tmp_path / "scene.yaml"
    p.write_text(text if text is not None else yaml.safe_dump(doc))
    return p


def test_collisions_are_detected(tmp_path):
    doc = _scene_doc(
        a={"model": "cup", "on": "table/top"},
        b={"model": "cup", "on": "table/top", "pose": [0.03, 0, 0, 0, 0, 0]},
        c={"model": "cup", "on": "table/top", "pose": [0.3, 0, 0, 0, 0, 0]},
    )
    assert load_scene(_write(tmp_path, doc)).collisions() == [("a", "b")]
    # Resting contact without the clearance counts as a collision; with 1 mm it does not.
    doc = _scene_doc(a={"model": "cup", "on": "table/top"})
    doc["clearance"] = 0.0
    assert load_scene(_write(tmp_path, doc)).collisions() == [("a", "table")]


def test_support_violation_is_detected(tmp_path):
    doc = _scene_doc(a={"model": "smacks", "on": "table/top", "pose": [0.44, 0, 0, 0, 0, 0]})
    assert load_scene(_write(tmp_path, doc)).support_violations() == ["a"]


def test_unquoted_on_key_is_understood(tmp_path):
    text = (
        yaml.safe_dump(_scene_doc(), sort_keys=False)
        + "  mug:\n    model: mug\n    on: table/top\n"
    )
    scene = load_scene(_write(tmp_path, None, text))
    assert scene.placement("mug").on == "table/top"
    assert scene.object_poses()["mug"][2, 3] == pytest.approx(0.721)


@pytest.mark.parametrize(
    "edit, where, message",
    [
        (lambda d: d["robot"].update(name="robbie"), "robot.name", "is not one of"),
        (lambda d: d["objects"]["table"].update(pose=[0, 0]), "objects.table.pose", "short"),
        (lambda d: d["objects"].update(x={"model": "unicorn"}), "objects.x.model", "unicorn"),
        (
            lambda d: d["objects"].update(x={"model": "cup", "on": "table/nope"}),
            "objects.x.on",
            "unknown frame 'table/nope'",
        ),
        (
            lambda d: d["objects"].update(
                x={"model": "crate", "on": "y/top"}, y={"model": "crate", "on": "x/top"}
            ),
            "objects.x.on",
            "cycle",
        ),
        (lambda d: d.update(joints={"table/door": 1.0}), "joints.table/door", "no joint"),
        (lambda d: d.update(randomize={"ghost": {"x": [0, 1]}}), "randomize.ghost", "ghost"),
        (lambda d: d.update(randomize={"table": {"x": [1, 0]}}), "randomize.table.x", "decreasing"),
    ],
)
def test_errors_name_file_and_yaml_path(tmp_path, edit, where, message):
    doc = _scene_doc()
    edit(doc)
    p = _write(tmp_path, doc)
    with pytest.raises((SchemaError, ValidationError)) as e:
        load_scene(p)
    assert e.value.file == str(p) and e.value.where == where
    assert message in e.value.message
    assert str(e.value).startswith(f"{p}: {where}: ")


def test_joint_value_outside_limits(tmp_path):
    doc = _scene_doc(fridge={"model": "fridge", "pose": [2, 2, 0, 0, 0, 0]})
    doc["joints"] = {"fridge/door": 2.5}
    with pytest.raises(ValidationError, match="outside the joint limits"):
        load_scene(_write(tmp_path, doc))


def test_to_dict_round_trips_a_sample(tmp_path):
    scene = load_scene(scene_path("cup_on_saucer"))
    s = scene.sample(np.random.default_rng(2))
    p = tmp_path / "sampled.yaml"
    p.write_text(yaml.safe_dump(s.to_dict()))
    back = load_scene(p)
    for name, T in s.object_poses().items():
        assert np.allclose(back.object_poses()[name], T, atol=1e-8)


# --- frame tree -----------------------------------------------------------------------------


def test_frame_tree_follows_object_poses_and_joints():
    scene = load_scene(scene_path("bottle_in_fridge"))
    tree = scene.frame_tree()
    T_fridge = scene.object_poses()["fridge"]
    q = np.linspace(0.0, 2.0, 7)
    T = tree.world_poses("fridge/door_shelf_1", joint_values={"fridge/door": q})
    assert T.shape == (7, 4, 4)
    model = scene.models["fridge"]
    hinge = model.frames["fridge/door"]
    T0 = model.frames["fridge/door_shelf_1"]
    R = np.tile(np.eye(4), (7, 1, 1))
    R[:, :3, :3] = matrix_from_rotvec(np.outer(q, [0, 0, -1]))
    assert np.allclose(T, T_fridge @ hinge @ R @ invert_transform(hinge) @ T0, atol=1e-12)
    # Frames on the fridge body do not move with the door; the scene default door angle is used.
    a = tree.world_poses("fridge/shelf_1", joint_values={"fridge/door": q})
    assert np.allclose(a, T_fridge @ model.frames["fridge/shelf_1"])
    d = tree.world_poses("fridge/door_shelf_1")
    assert np.allclose(
        d[0], tree.world_poses("fridge/door_shelf_1", joint_values={"fridge/door": 1.4})[0]
    )


def test_frame_tree_vectorised_over_object_poses():
    scene = load_scene(scene_path("bottle_opening"))
    tree = scene.frame_tree()
    rng = np.random.default_rng(0)
    n = 6
    T_w_b = np.tile(np.eye(4), (n, 1, 1))
    T_w_b[:, :3, 3] = rng.normal(size=(n, 3))
    T_w_b[:, :3, :3] = matrix_from_rotvec(rng.normal(size=(n, 3)))
    cap_q = rng.uniform(-3, 3, size=n)
    T = tree.world_poses("bottle/cap", {"bottle": T_w_b}, {"bottle/cap": cap_q})
    model = scene.models["bottle"]
    cap_id = f"{model.name}/cap"
    T_local = np.array([model.frame_transform(cap_id, {"cap": v})[0] for v in cap_q])
    assert np.allclose(T, T_w_b @ T_local, atol=1e-12)
    # Turning the cap rotates it about the bottle axis without moving it.
    assert np.allclose(T_local[:, :3, 3], model.frames[cap_id][:3, 3])
    assert np.allclose(rotvec_from_matrix(T_local[:, :3, :3])[:, :2], 0, atol=1e-12)
    assert np.allclose(tree.world_poses("bottle", {"bottle": T_w_b}), T_w_b)
    assert np.allclose(tree.world_poses("world", {"bottle": T_w_b}), np.eye(4))


def test_frame_tree_errors():
    tree = load_scene(scene_path("press_key")).frame_tree()
    assert len([f for f in tree.frame_ids if f.startswith("keyboard/key_")]) == 45
    with pytest.raises(PbdError, match="unknown frame 'keyboard/key_f13'"):
        tree.world_poses("keyboard/key_f13")
    with pytest.raises(PbdError, match="unknown joint"):
        tree.world_poses("keyboard/key_a", joint_values={"keyboard/lid": 0.1})
    bare = FrameTree({"cup": load_objects()["cup"]})
    with pytest.raises(PbdError, match="no pose for instance 'cup'"):
        bare.world_poses("cup/opening")
    with pytest.raises(ValueError, match="shape"):
        bare.world_poses("cup/opening", {"cup": np.eye(3)})


@pytest.mark.parametrize(
    "name", [n for n in ALL_SCENES if n.startswith(("pour", "bottle", "chess"))]
)
def test_samples_of_randomized_scenes_are_valid_and_seeded(name):
    scene = load_scene(scene_path(name))
    a = scene.sample(np.random.default_rng(1))
    b = scene.sample(np.random.default_rng(1))
    for inst, T in a.object_poses().items():
        assert np.array_equal(T, b.object_poses()[inst])
    assert dict(a.joint_values) == dict(b.joint_values)
    assert a.collisions() == [] and a.support_violations() == []


def test_objects_on_the_door_move_with_it():
    scene = load_scene(scene_path("bottle_in_fridge_obstacle"))
    tree = scene.frame_tree()
    shelf = tree.world_poses("fridge/door_shelf_2")[0]
    T = scene.object_poses()["bottle_2"]
    assert np.allclose(
        invert_transform(shelf) @ T, _lift() @ scene.placement("bottle_2").T_ref_object
    )
    moved = replace(scene, joint_values={"fridge/door": 1.0})
    assert not np.allclose(moved.object_poses()["bottle_2"], T)
    shelf_1 = moved.frame_tree().world_poses("fridge/door_shelf_2")[0]
    assert np.allclose(
        invert_transform(shelf_1) @ moved.object_poses()["bottle_2"], invert_transform(shelf) @ T
    )


def _lift():
    T = np.eye(4)
    T[2, 3] = 0.001
    return T
