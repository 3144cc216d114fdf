"""Robot descriptions: YAML + URDF loading, chains, frames, geometry, self-collision pairs."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from pbd._errors import SchemaError, ValidationError
from pbd.world import Shape, generated_urdf_text, list_robots, load_robot
from pbd.world._robots import ROBOTS_DIR

FINGERS = {
    "adero": ("thumb", "index", "middle", "ring"),
    "albert": ("thumb", "index", "middle"),
    "pr2": ("thumb", "index"),
}
SIDES = {"adero": ("left", "right"), "albert": ("right",), "pr2": ("left", "right")}


def test_list_robots():
    assert {"adero", "albert", "pr2"} <= set(list_robots())


@pytest.mark.parametrize("name", ["adero", "albert", "pr2"])
def test_structure_frames_and_home(name):
    r = load_robot(name)
    assert r.name == name and r.urdf_path.exists()
    assert set(r.arms) == set(SIDES[name])
    for side in SIDES[name]:
        assert len(r.arms[side]) == 7
        assert r.arm_tips[side] == f"{side}/tcp"
        for f in ("tcp", "wrist", "palm", *(f"{x}.tip" for x in FINGERS[name])):
            assert f"{side}/{f}" in r.frames
            assert r.frames[f"{side}/{f}"].link in r.link_names
        assert not set(r.arms[side]) & set(r.hands[side])
    assert r.lower.shape == r.upper.shape == r.home.shape == (r.dof,)
    assert np.all(r.home >= r.lower) and np.all(r.home <= r.upper)
    assert np.all(np.isfinite(r.lower)) and np.all(r.lower < r.upper)
    assert set(r.link_shapes) == set(r.link_names)
    assert all(isinstance(s, Shape) for ss in r.link_shapes.values() for s in ss)


def test_adero_is_bimanual_with_four_finger_hands():
    r = load_robot("adero")
    assert r.dof == 2 * 7 + 2 * 16
    for side in ("left", "right"):
        names = [r.joint_names[i] for i in r.hands[side]]
        for f in FINGERS["adero"]:
            assert sum(n.startswith(f"{side}_{f}_") for n in names) >= 3
        arm = [r.joint_names[i] for i in r.arms[side]]
        assert arm == [f"{side}_iiwa_joint_{k}" for k in range(1, 8)]
    # Primitive geometry only (portable URDF), capsules on the arm links.
    kinds = {s.kind for ss in r.link_shapes.values() for s in ss}
    assert kinds <= {"box", "sphere", "capsule"}
    assert [s.kind for s in r.link_shapes["left_iiwa_link_4"]] == ["capsule"]
    # Hands are ~1.5x human: index finger phalanges 1.5 x 0.0956 m.
    k = r.kinematics()
    T = k.fk(np.zeros(r.dof), ["right_index_mcp_abd_link", "right/index.tip"])
    d = np.linalg.norm(T["right/index.tip"][:3, 3] - T["right_index_mcp_abd_link"][:3, 3])
    assert d == pytest.approx(1.5 * (0.265 + 0.143 + 0.097) * 0.19, abs=1e-9)


def test_adero_arms_are_mirror_images():
    r = load_robot("adero")
    k = r.kinematics()
    M = np.diag([1.0, -1.0, 1.0, 1.0])
    q = np.random.default_rng(0).uniform(r.lower, r.upper)
    # Mirrored iiwa chains: alternating joint signs give the mirrored arm pose.
    q[list(r.arms["right"])] = q[list(r.arms["left"])] * np.array([-1, 1, -1, 1, -1, 1, -1])
    T = k.fk(q, ["left/wrist", "right/wrist"])
    np.testing.assert_allclose(T["right/wrist"][:3, 3], (M @ T["left/wrist"])[:3, 3], atol=1e-12)


def test_iiwa_capsules_enclose_the_pybullet_meshes():
    import pybullet_data

    r = load_robot("albert")
    mesh_dir = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "meshes"
    for k in range(8):
        cap = r.link_shapes[f"right_iiwa_link_{k}"][0]
        V = trimesh.load(mesh_dir / f"link_{k}.stl", force="mesh").vertices
        # Distance of each vertex from the capsule's axis segment.
        local = (np.linalg.inv(cap.T_body_shape) @ np.c_[V, np.ones(len(V))].T).T[:, :3]
        z = np.clip(local[:, 2], -cap.size[1] / 2, cap.size[1] / 2)
        d = np.linalg.norm(local - np.c_[np.zeros((len(V), 2)), z], axis=1)
        assert d.max() <= cap.size[0] + 1e-6


def test_pr2_from_example_robot_data():
    r = load_robot("pr2")
    assert r.dof == 30
    assert [r.joint_names[i] for i in r.arms["right"]] == [
        "r_shoulder_pan_joint",
        "r_shoulder_lift_joint",
        "r_upper_arm_roll_joint",
        "r_elbow_flex_joint",
        "r_forearm_roll_joint",
        "r_wrist_flex_joint",
        "r_wrist_roll_joint",
    ]
    i = r.joint_index("r_wrist_roll_joint")
    assert (r.lower[i], r.upper[i]) == pytest.approx((-np.pi, np.pi))
    meshes = [s for ss in r.link_shapes.values() for s in ss if s.kind == "mesh"]
    assert len(meshes) > 20 and all(len(s.mesh.faces) > 0 for s in meshes)
    # SRDF pairs are excluded from self-collision.
    assert ("r_shoulder_pan_link", "r_upper_arm_roll_link") in r.adjacent_pairs
    assert "package://" not in r.urdf_text


@pytest.mark.parametrize("name", ["adero", "albert", "pr2"])
def test_no_self_collision_at_home_outside_the_excluded_pairs(name):
    r = load_robot(name)
    k = r.kinematics()
    poses = k.fk(r.home, list(r.link_names))
    cm = trimesh.collision.CollisionManager()
    for link, shapes in r.link_shapes.items():
        for j, s in enumerate(shapes):
            cm.add_object(f"{link}#{j}", s.to_trimesh(), transform=poses[link])
    _, pairs = cm.in_collision_internal(return_names=True)
    hits = {tuple(sorted((a.rsplit("#", 1)[0], b.rsplit("#", 1)[0]))) for a, b in pairs}
    assert not {h for h in hits if h[0] != h[1]} - r.adjacent_pairs
    # Parent-child pairs are excluded; distant pairs are not.
    if name != "pr2":
        side = SIDES[name][0]
        assert (f"{side}_iiwa_link_3", f"{side}_iiwa_link_4") in r.adjacent_pairs
        assert (f"{side}_iiwa_link_1", f"{side}_index_distal") not in r.adjacent_pairs
    if name == "adero":
        assert ("left_index_distal", "right_index_distal") not in r.adjacent_pairs


def test_robot_record_is_immutable():
    r = load_robot("albert")
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.name = "x"  # type: ignore[misc]
    with pytest.raises(ValueError):
        r.home[0] = 1.0
    with pytest.raises(TypeError):
        r.arms["left"] = (1,)  # type: ignore[index]


@pytest.mark.parametrize("name", ["adero", "albert"])
def test_committed_urdf_matches_the_generator(name):
    assert generated_urdf_text(name) == (ROBOTS_DIR / f"{name}.urdf").read_text()


def _copy_robot(tmp_path: Path, name: str, edit) -> Path:
    doc = yaml.safe_load((ROBOTS_DIR / f"{name}.yaml").read_text())
    edit(doc)
    out = tmp_path / f"{name}.yaml"
    out.write_text(yaml.safe_dump(doc))
    if doc["urdf"]["source"] == "generated":
        shutil.copy(ROBOTS_DIR / doc["urdf"]["file"], tmp_path / doc["urdf"]["file"])
    return out


def test_schema_errors_name_file_and_place(tmp_path):
    path = _copy_robot(tmp_path, "albert", lambda d: d.pop("arms"))
    with pytest.raises(SchemaError, match="arms") as e:
        load_robot(path)
    assert e.value.file == str(path.resolve())
    path = _copy_robot(
        tmp_path, "albert", lambda d: d["frames"].update({"right/nose": {"link": "x"}})
    )
    with pytest.raises(SchemaError) as e:
        load_robot(path)
    assert e.value.where == "$.frames"


def test_unknown_links_are_reported(tmp_path):
    path = _copy_robot(
        tmp_path, "albert", lambda d: d["frames"].update({"right/tcp": {"link": "no_such_link"}})
    )
    with pytest.raises(ValidationError, match="no_such_link") as e:
        load_robot(path)
    assert e.value.where == "frames.right/tcp.link"
    path = _copy_robot(tmp_path, "albert", lambda d: d["home"].update({"elbow": 1.0}))
    with pytest.raises(ValidationError, match="unknown joint"):
        load_robot(path)


def test_third_party_urdf_is_cached_by_content(tmp_path, monkeypatch):
    monkeypatch.setenv("PBD_CACHE_DIR", str(tmp_path / "cache"))
    path = _copy_robot(tmp_path, "pr2", lambda d: d.update({"description": "copy"}))
    r = load_robot(path)
    assert r.urdf_path.parent == tmp_path / "cache" / "robots"
    assert r.urdf_path.name.startswith("pr2-") and r.dof == 30


@pytest.mark.parametrize(
    ("name", "link", "axis"),
    [
        ("adero", "{side}_palm", np.array([0.0, 0.0, -1.0])),  # into the palm
        ("albert", "{side}_iiwa_link_7", np.array([0.0, 0.0, 1.0])),  # out of the flange
        ("pr2", "{s}_gripper_tool_frame", np.array([1.0, 0.0, 0.0])),  # between the fingers
    ],
)
def test_tcp_z_is_the_approach_direction(name, link, axis):
    r = load_robot(name)
    k = r.kinematics()
    q = np.random.default_rng(1).uniform(r.lower, r.upper)
    for side in r.arms:
        ref = link.format(side=side, s=side[0])
        T = k.fk(q, [f"{side}/tcp", ref])
        np.testing.assert_allclose(T[f"{side}/tcp"][:3, 2], T[ref][:3, :3] @ axis, atol=1e-12)
        assert np.linalg.det(T[f"{side}/tcp"][:3, :3]) == pytest.approx(1.0)
