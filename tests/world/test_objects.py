"""Object database: schema, geometry, frames, articulation, caching and URDF export."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pybullet
import pytest
import trimesh
import yaml
from jsonschema import Draft202012Validator

from pbd import PbdError, SchemaError, ValidationError
from pbd.spatial import matrix_from_rotvec, transform_from_pose, transform_points
from pbd.world import (
    DEFAULT_OBJECTS_PATH,
    CollisionWorld,
    Shape,
    export_urdf,
    load_object,
    load_objects,
)

SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "objects.schema.json"
BOTTLES = ("coke_plastic_small", "sprudelflasche", "coke_plastic_large")
CUPS = ("cup", "mug", "glass", "becher", "measuring_cup")
# §5.2.1 grasp objects (Tables 5.1-5.4) and the objects of §5.3-§5.5.
REQUIRED = (
    *BOTTLES,
    *CUPS,
    "pringles",
    "danish_ham",
    "orange_marmelade",
    "vitalis_cereals",
    "smacks",
    "yellow_salt_box",
    "mildessa",
    "saucer",
    "plate_small",
    "plate_large",
    "cylinder",
    "crate",
    "fridge",
    "chips_can",
    "rack",
    "storage_box",
    "keyboard",
    "chessboard",
    "chess_knight",
    "chess_pawn",
    "chess_king",
    "chair",
    "spoon",
    "spatula",
    "table",
    "obstacle_box_large",
    "obstacle_cylinder",
)


@pytest.fixture(scope="module")
def db():
    return load_objects()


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
    undescribed = [p for p, s in _walk_properties(schema) if "description" not in s]
    assert undescribed == []
    doc = yaml.safe_load(DEFAULT_OBJECTS_PATH.read_text())
    assert list(Draft202012Validator(schema).iter_errors(doc)) == []


def test_database_has_the_thesis_objects(db):
    missing = sorted(set(REQUIRED) - set(db))
    assert missing == []
    undocumented = [n for n in db if not db.spec(n).get("description")]
    assert undocumented == []
    assert db["fridge"].joint("door").origin[:3, 3] == pytest.approx([0.3, -0.3, 0.0])


@pytest.mark.parametrize(
    "name", sorted(yaml.safe_load(DEFAULT_OBJECTS_PATH.read_text())["objects"])
)
def test_every_object_builds_with_sane_geometry(db, name):
    m = db[name]
    assert m.mass > 0
    assert sum(link.mass for link in m.links) == pytest.approx(m.mass, rel=1e-9)
    assert all(link.mass > 0 for link in m.links)
    for s in m.shapes:
        if s.kind == "mesh":
            assert s.mesh.is_watertight, f"{name}: boolean result is not watertight"
            assert s.mesh.volume > 0
    mesh = m.mesh()
    assert mesh.volume > 1e-7
    lo, hi = mesh.bounds
    assert lo[2] == pytest.approx(0.0, abs=1e-3), "object frame must be at the bottom"
    ext = hi - lo
    assert np.all(ext > 0.001) and np.all(ext < 2.0), ext
    # Every frame lies within (or on) the object's bounding box, 1 cm slack for handles.
    for fid, T in m.frames.items():
        assert fid.startswith(f"{name}/")
        assert np.all(T[:3, 3] >= lo - 0.01) and np.all(T[:3, 3] <= hi + 0.01), fid
    # Mass over volume must be a plausible density (hollow cups are light, fridges heavy).
    assert 10 < m.mass / mesh.convex_hull.volume < 8000


@pytest.mark.parametrize("name", BOTTLES)
def test_bottles_have_realistic_heights_and_frames(db, name):
    m = db[name]
    height = m.mesh().bounds[1, 2]
    assert 0.2 <= height <= 0.35
    for f in ("cap", "opening", "bottom", "com"):
        assert f"{name}/{f}" in m.frames
    assert m.frame_links[f"{name}/cap"] == "cap"
    cap = m.joint("cap")
    assert cap.type == "revolute" and np.allclose(cap.axis, [0, 0, 1])
    # Opening sits at the top of the neck, under the cap.
    z_open = m.frames[f"{name}/opening"][2, 3]
    assert z_open == pytest.approx(m.link("base").mesh().bounds[1, 2], abs=1e-6)


def test_bottle_sizes_differ(db):
    heights = [db[b].mesh().bounds[1, 2] for b in BOTTLES]
    assert heights == sorted(heights) and heights[-1] - heights[0] > 0.08


@pytest.mark.parametrize("name", CUPS)
def test_cups_are_hollow(db, name):
    m = db[name]
    mesh = m.mesh()
    opening = m.frames[f"{name}/opening"][:3, 3]
    inside = opening - [0.0, 0.0, 0.03]
    assert not mesh.contains([inside])[0]
    assert mesh.volume < 0.5 * mesh.convex_hull.volume


def test_keyboard_has_45_keys_on_a_grid(db):
    m = db["keyboard"]
    keys = {k: T for k, T in m.frames.items() if k.startswith("keyboard/key_")}
    assert len(keys) == 45
    assert list(keys)[26] == "keyboard/key_k"  # the 27th key pressed in the demonstrations
    p = np.array([T[:3, 3] for T in keys.values()])
    assert len(np.unique(p.round(6), axis=0)) == 45
    top = m.mesh().bounds[1, 2]
    assert np.allclose(p[:, 2], top, atol=1e-6)
    d = np.linalg.norm(keys["keyboard/key_f"][:3, 3] - keys["keyboard/key_g"][:3, 3])
    assert d == pytest.approx(0.019, abs=1e-9)


def test_chessboard_has_64_squares(db):
    m = db["chessboard"]
    files, ranks = "abcdefgh", range(1, 9)
    ids = [f"chessboard/{f}{r}" for f in files for r in ranks]
    assert all(i in m.frames for i in ids) and len(ids) == 64
    a1, h8 = m.frames["chessboard/a1"][:3, 3], m.frames["chessboard/h8"][:3, 3]
    assert np.allclose(a1[:2], [-0.1575, -0.1575]) and np.allclose(h8[:2], [0.1575, 0.1575])
    b1, c3 = m.frames["chessboard/b1"][:3, 3], m.frames["chessboard/c3"][:3, 3]
    assert np.allclose(c3 - b1, [0.045, 0.09, 0.0])  # the knight move of §5.3.1
    assert m.surfaces["chessboard/e4"] == (0.045, 0.045)


def test_crate_pockets_are_empty_and_walls_are_solid(db):
    m = db["crate"]
    mesh = m.mesh()
    pockets = [f"crate/pocket_{i}" for i in range(1, 7)]
    centres = np.array([m.frames[p][:3, 3] for p in pockets]) + [0.0, 0.0, 0.05]
    assert not mesh.contains(centres).any()
    # Between two neighbouring pockets there is a wall.
    wall = (centres[0] + centres[1]) / 2
    assert mesh.contains([wall])[0]


def test_fridge_is_articulated(db):
    m = db["fridge"]
    assert [link.name for link in m.links] == ["base", "door"]
    (door,) = m.joints
    assert door.type == "revolute" and door.parent == "base" and door.child == "door"
    assert door.limits == (0.0, 2.0)
    for i in (1, 2, 3):
        assert m.frame_links[f"fridge/door_shelf_{i}"] == "door"
    assert m.frame_links["fridge/shelf_1"] == "base"


def test_door_shelf_frame_rotates_about_the_hinge(db):
    m = db["fridge"]
    q = np.array([0.0, 0.3, 1.0, 1.57, 2.0])
    T = m.frame_transform("fridge/door_shelf_2", {"door": q})
    assert T.shape == (5, 4, 4)
    hinge = transform_from_pose([0.3, -0.3, 0, 0, 0, 0])
    T0 = m.frames["fridge/door_shelf_2"]
    # Axis -z: T(q) = H Rz(-q) H^-1 T0.
    R = np.zeros((5, 4, 4))
    R[:, :3, :3] = matrix_from_rotvec(np.outer(-q, [0, 0, 1]))
    R[:, 3, 3] = 1
    want = hinge @ R @ np.linalg.inv(hinge) @ T0
    assert np.allclose(T, want, atol=1e-12)
    # Opening the door swings the shelf forward (+x, out of the fridge).
    assert T[3, 0, 3] > T[0, 0, 3] + 0.2


def test_models_are_immutable_and_cached(db):
    m = load_object("cup")
    assert load_object("cup") is m
    with pytest.raises(ValueError):
        m.frames["cup/opening"][0, 3] = 1.0
    with pytest.raises(TypeError):
        m.frames["cup/new"] = np.eye(4)
    with pytest.raises(AttributeError):
        m.mass = 2.0


def test_unknown_object_frame_and_link_raise(db):
    with pytest.raises(PbdError, match="unknown object 'unicorn'"):
        db["unicorn"]
    with pytest.raises(PbdError, match="unknown frame 'cup/nose'"):
        db["cup"].frame_transform("cup/nose")
    with pytest.raises(PbdError, match="no joint 'lid'"):
        db["fridge"].link_transforms({"lid": 0.1})


def _write_db(tmp_path, objects):
    p = tmp_path / "objects.yaml"
    p.write_text(yaml.safe_dump({"format": "pbd.objects/1", "objects": objects}))
    return p


def test_schema_error_names_the_yaml_path(tmp_path):
    p = _write_db(
        tmp_path, {"blob": {"mass": 1.0, "geometry": [{"box": {"size": [0.1, 0.1, -1]}}]}}
    )
    with pytest.raises(SchemaError) as e:
        load_objects(p)
    assert e.value.where.startswith("objects.blob.geometry[0]")
    assert str(e.value).startswith(f"{p.resolve()}: objects.blob.geometry[0]")


def test_semantic_errors_name_the_yaml_path(tmp_path):
    box = [{"box": {"size": [0.1, 0.1, 0.1]}, "pose": [0, 0, 0.05, 0, 0, 0]}]
    joint = {
        "type": "revolute",
        "parent": "base",
        "child": "flap",
        "axis": [0, 0, 1],
        "origin": [0, 0, 0, 0, 0, 0],
        "limits": [0, 1],
    }
    p = _write_db(tmp_path, {"thing": {"mass": 1.0, "geometry": box, "joints": {"j": joint}}})
    with pytest.raises(ValidationError) as e:
        load_objects(p)["thing"]
    assert e.value.where == "objects.thing.joints.j.child" and "flap" in e.value.message


def test_symmetry_axis_is_normalised_and_zero_is_an_error(tmp_path):
    can = [{"cylinder": {"radius": 0.03, "height": 0.1}, "pose": [0, 0, 0.05, 0, 0, 0]}]
    objects = {
        "can": {"mass": 0.3, "geometry": can, "symmetry_axis": [0, 0, 2]},
        "box": {"mass": 0.3, "geometry": can},
        "bad": {"mass": 0.3, "geometry": can, "symmetry_axis": [0, 0, 0]},
    }
    db = load_objects(_write_db(tmp_path, objects))
    np.testing.assert_array_equal(db["can"].symmetry_axis, [0.0, 0.0, 1.0])
    assert db["box"].symmetry_axis is None
    with pytest.raises(ValidationError) as e:
        db["bad"]
    assert e.value.where == "objects.bad.symmetry_axis"
    # The shipped bottles are bodies of revolution, the cup with its handle is not.
    shipped = load_objects()
    assert shipped["sprudelflasche"].symmetry_axis is not None
    assert shipped["cup"].symmetry_axis is None


def test_grid_and_scale_parts(tmp_path):
    objects = {
        "tray": {
            "mass": 0.5,
            "geometry": [
                {
                    "grid": {
                        "rows": 2,
                        "cols": 3,
                        "step": [0.1, 0.2],
                        "part": {"sphere": {"radius": 0.01}},
                    },
                    "pose": [0, 0, 0.01, 0, 0, 0],
                },
                {"sphere": {"radius": 0.01}, "scale": [2, 1, 1], "pose": [0.5, 0, 0.01, 0, 0, 0]},
            ],
            "frame_grids": [
                {
                    "labels": {"cols": ["a", "b", "c"], "rows": [1, 2]},
                    "rows": 2,
                    "cols": 3,
                    "step": [0.1, 0.2],
                    "prefix": "s_",
                }
            ],
        }
    }
    m = load_objects(_write_db(tmp_path, objects))["tray"]
    kinds = [s.kind for s in m.shapes]
    assert kinds == ["sphere"] * 6 + ["mesh"]
    centres = np.array([s.T_body_shape[:3, 3] for s in m.shapes[:6]])
    assert np.allclose(centres[:, 0], [-0.1, 0, 0.1, -0.1, 0, 0.1])
    assert np.allclose(centres[:, 1], [-0.1] * 3 + [0.1] * 3)
    assert m.shapes[6].mesh.extents[0] == pytest.approx(0.04, rel=0.01)
    assert np.allclose(m.frames["tray/s_c2"][:3, 3], [0.1, 0.1, 0.0])


# --- collision pieces -----------------------------------------------------------------------

HOLLOW = (*CUPS, "crate", "storage_box", "saucer", "plate_small", "plate_large", "fridge")


def _piece_distance(shapes, pts):
    """Distance (m) of each point ``(n, 3)`` to the union of convex pieces (0 inside)."""
    best = np.full(len(pts), np.inf)
    for s in shapes:
        hull = s.to_trimesh().convex_hull
        n, o = hull.face_normals, hull.triangles[:, 0]
        # For a convex body the largest face-plane offset is <= the true distance outside.
        sd = (pts @ n.T - np.einsum("ij,ij->i", n, o)).max(axis=1)
        d = np.where(sd <= 1e-9, 0.0, np.inf)
        todo = (sd > 1e-9) & (sd < best)
        if todo.any():
            d[todo] = trimesh.proximity.closest_point(hull, pts[todo])[1]
        best = np.minimum(best, d)
    return best


@pytest.mark.parametrize(
    "name", sorted(yaml.safe_load(DEFAULT_OBJECTS_PATH.read_text())["objects"])
)
def test_collision_pieces_are_convex_and_cover_the_visual_mesh(db, name):
    m = db[name]
    assert m.shapes and m.visual_shapes
    for s in m.shapes:
        assert s.kind != "mesh" or s.mesh.is_convex, f"{name}: non-convex collision piece"
    # Every surface point of the boolean mesh lies within 2 mm of some piece.
    pts, _ = trimesh.sample.sample_surface(m.mesh(), 300, seed=0)
    d = _piece_distance(m.shapes, np.asarray(pts))
    assert d.max() < 0.002, f"{name}: {d.max() * 1e3:.2f} mm uncovered"
    # Pieces do not bulge out of the visual object: they stay within its bounds (+1 mm).
    lo, hi = m.mesh().bounds
    for s in m.shapes:
        plo, phi = s.to_trimesh().bounds
        assert np.all(plo >= lo - 1e-3) and np.all(phi <= hi + 1e-3), name
    # Link shapes and object shapes agree; visuals keep the boolean meshes whole.
    assert sum(len(lk.shapes) for lk in m.links) == len(m.shapes)
    assert all(len(lk.colors) == len(lk.visual_shapes) for lk in m.links)


def _probe(world, T_obj, p_obj, radius=0.005):
    """Signed distance (m) of a small sphere at ``p_obj`` (object frame) to the object."""
    T = np.eye(4)
    T[:3, 3] = transform_points(T_obj, np.asarray([p_obj]))[0]
    world.add_body("probe", [Shape("sphere", (radius,))], T)
    try:
        return world.distance("probe", "obj").distance
    finally:
        world.remove_body("probe")


# (object, a point in its cavity, a point inside its wall), object frame, metres.
CAVITIES = [
    ("crate", [0.108, 0.054, 0.13], [0.054, 0.054, 0.13]),
    ("crate", [0.0, -0.054, 0.05], [0.0, 0.0, 0.2]),
    ("storage_box", [0.0, 0.0, 0.06], [0.106, 0.0, 0.06]),
    ("cup", [0.0, 0.0, 0.04], [0.038, 0.0, 0.04]),
    ("mug", [0.0, 0.0, 0.05], [0.0, -0.04, 0.05]),
    ("glass", [0.0, 0.0, 0.06], [0.0, 0.0305, 0.06]),
    ("becher", [0.0, 0.0, 0.05], [0.0, 0.0, 0.0015]),
    ("measuring_cup", [0.02, 0.0, 0.1], [-0.0585, 0.0, 0.1]),
    ("plate_large", [0.05, 0.0, 0.017], [0.115, 0.0, 0.015]),
    ("fridge", [0.0, 0.0, 0.8], [-0.28, 0.0, 0.8]),
]


@pytest.mark.parametrize(("name", "cavity", "wall"), CAVITIES)
def test_insides_of_hollow_objects_are_free_space(db, name, cavity, wall):
    m = db[name]
    T_obj = transform_from_pose([0.3, -0.2, 0.72, 0.0, 0.0, 0.4])
    world = CollisionWorld()
    world.add_body("obj", m.link("base").shapes, T_obj)
    # The convex hull of the boolean mesh (the old collision geometry) fills the cavity...
    assert m.link("base").mesh().convex_hull.contains([cavity])[0]
    # ...the pieces do not: a 5 mm sphere there is clear of the object, one in the wall is not.
    assert _probe(world, T_obj, cavity) > 0.002
    assert _probe(world, T_obj, wall) < 0.0


def test_every_hollow_object_has_a_decomposition(db):
    # A hollow object's pieces are many; their volume is the boolean mesh's (overlaps at wall
    # joints add a little), not the hull's they replace.
    for name in HOLLOW:
        base = db[name].link("base")
        vol = sum(abs(s.to_trimesh().volume) for s in base.shapes)
        mesh = base.mesh()
        assert vol == pytest.approx(mesh.volume, rel=0.15), name
        assert mesh.volume < 0.97 * mesh.convex_hull.volume, name
        assert len(base.shapes) >= 5, name


def test_ring_segments_and_collision_lists(tmp_path):
    wall = {"ring": {"outer_radius": 0.05, "inner_radius": 0.045, "height": 0.1, "segments": 16}}
    objects = {
        "tube": {
            "mass": 0.1,
            "geometry": [
                {
                    "difference": [
                        {"cylinder": {"radius": 0.05, "height": 0.1}},
                        {"cylinder": {"radius": 0.045, "height": 0.12}},
                    ],
                    "pose": [0, 0, 0.05, 0, 0, 0],
                    "collision": [wall],
                }
            ],
        }
    }
    m = load_objects(_write_db(tmp_path, objects))["tube"]
    assert len(m.shapes) == 16 and all(s.kind == "mesh" and s.mesh.is_convex for s in m.shapes)
    assert len(m.visual_shapes) == 1
    # The pieces tile the wall: their volume is the 16-gon annulus, inside the true annulus.
    vol = sum(s.mesh.volume for s in m.shapes)
    gon = 0.5 * 16 * np.sin(2 * np.pi / 16) * (0.05**2 - 0.045**2) * 0.1
    assert vol == pytest.approx(gon, rel=1e-6)
    # The part pose carries over to the pieces.
    assert m.mesh().bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
    assert min(s.to_trimesh().bounds[0, 2] for s in m.shapes) == pytest.approx(0.0, abs=1e-9)
    # A ring is a collision piece only; a scaled part cannot carry a collision list.
    objects["tube"]["geometry"] = [wall]
    with pytest.raises(SchemaError):
        load_objects(_write_db(tmp_path, objects))
    objects["tube"]["geometry"] = [
        {"box": {"size": [0.1, 0.1, 0.1]}, "scale": [1, 1, 2], "collision": [wall]}
    ]
    with pytest.raises(ValidationError) as e:
        load_objects(_write_db(tmp_path, objects))["tube"]
    assert e.value.where == "objects.tube.geometry[0]" and "scaled" in e.value.message


def test_unions_collide_as_their_operands(db):
    # A bottle is the union of body, shoulder and neck: three convex pieces, not one hull.
    m = db["coke_plastic_small"]
    kinds = [s.kind for s in m.link("base").shapes]
    assert kinds == ["cylinder", "mesh", "cylinder"]
    assert len(m.link("base").visual_shapes) == 1


# --- URDF export ----------------------------------------------------------------------------


@pytest.fixture
def bullet():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(cid)


def test_fridge_urdf_loads_with_its_joint(db, tmp_path, bullet):
    path = export_urdf(db["fridge"], tmp_path)
    uid = pybullet.loadURDF(str(path), physicsClientId=bullet)
    assert pybullet.getNumJoints(uid, physicsClientId=bullet) == 1
    info = pybullet.getJointInfo(uid, 0, physicsClientId=bullet)
    assert info[1] == b"door" and info[2] == pybullet.JOINT_REVOLUTE
    assert (info[8], info[9]) == pytest.approx((0.0, 2.0))
    masses = [pybullet.getDynamicsInfo(uid, i, physicsClientId=bullet)[0] for i in (-1, 0)]
    assert sum(masses) == pytest.approx(db["fridge"].mass, rel=1e-6)
    assert masses[1] == pytest.approx(6.0)
    # The door shelf in pybullet matches the frame tree at the same joint value.
    pybullet.resetJointState(uid, 0, 1.2, physicsClientId=bullet)
    pos = pybullet.getLinkState(uid, 0, computeForwardKinematics=1, physicsClientId=bullet)[4]
    T_door = db["fridge"].link_transforms({"door": 1.2})["door"][0]
    assert np.allclose(pos, T_door[:3, 3], atol=1e-6)


@pytest.mark.parametrize("name", ["cup", "coke_plastic_large", "keyboard", "chair", "crate"])
def test_urdf_loads_and_matches_geometry(db, tmp_path, bullet, name):
    m = db[name]
    uid = pybullet.loadURDF(str(export_urdf(m, tmp_path)), physicsClientId=bullet)
    assert pybullet.getNumJoints(uid, physicsClientId=bullet) == len(m.joints)
    lo, hi = m.link("base").mesh().bounds
    a, b = pybullet.getAABB(uid, -1, physicsClientId=bullet)
    # pybullet pads AABBs by its collision margin (a few mm).
    assert np.allclose(a, lo, atol=0.006) and np.allclose(b, hi, atol=0.006)
    inertia = pybullet.getDynamicsInfo(uid, -1, physicsClientId=bullet)[2]
    assert all(v > 0 for v in inertia)
    # One collision element per convex piece, one visual element per visual shape.
    text = export_urdf(m, tmp_path).read_text()
    assert text.count("<collision") == len(m.shapes)
    assert text.count("<visual>") == len(m.visual_shapes)
    assert 'concave="yes"' not in text


def test_dynamic_crate_in_pybullet_has_open_pockets(db, tmp_path, bullet):
    # pybullet collides a dynamic (non-fixed) mesh as its hull; the pieces keep the pockets open.
    uid = pybullet.loadURDF(str(export_urdf(db["crate"], tmp_path)), physicsClientId=bullet)
    assert pybullet.getDynamicsInfo(uid, -1, physicsClientId=bullet)[0] == pytest.approx(1.6)
    ball = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.02, physicsClientId=bullet)
    pocket = db["crate"].frames["crate/pocket_1"][:3, 3] + [0.0, 0.0, 0.1]
    probe = pybullet.createMultiBody(0.1, ball, basePosition=pocket, physicsClientId=bullet)
    near = pybullet.getClosestPoints(uid, probe, 0.1, physicsClientId=bullet)
    assert min(c[8] for c in near) > 0.02


def test_urdf_export_is_deterministic_and_reused(db, tmp_path):
    a = export_urdf(db["cup"], tmp_path / "a")
    b = export_urdf(db["cup"], tmp_path / "b")
    files_a = sorted(p.relative_to(a.parent) for p in a.parent.rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(b.parent) for p in b.parent.rglob("*") if p.is_file())
    assert files_a == files_b and files_a
    for f in files_a:
        assert (a.parent / f).read_bytes() == (b.parent / f).read_bytes()
    mtime = a.stat().st_mtime_ns
    assert export_urdf(db["cup"], tmp_path / "a") == a and a.stat().st_mtime_ns == mtime
    assert not list((tmp_path / "a").rglob("*.tmp"))


def test_inertia_matches_a_solid_box(tmp_path):
    objects = {
        "brick": {
            "mass": 2.0,
            "geometry": [{"box": {"size": [0.2, 0.1, 0.05]}, "pose": [0, 0, 0.025, 0, 0, 0]}],
        }
    }
    m = load_objects(_write_db(tmp_path, objects))["brick"]
    text = export_urdf(m, tmp_path / "out").read_text()
    ixx = 2.0 / 12 * (0.1**2 + 0.05**2)
    izz = 2.0 / 12 * (0.2**2 + 0.1**2)
    got = {k: float(text.split(f'{k}="')[1].split('"')[0]) for k in ("ixx", "izz")}
    assert got["ixx"] == pytest.approx(ixx, rel=1e-6) and got["izz"] == pytest.approx(izz, rel=1e-6)
    assert 'xyz="0 0 0.025"' in text


def test_points_in_object_frame_helper_consistency(db):
    # Frames are stored in the object frame: the keyboard's key_k lies on top of a key shape.
    m = db["keyboard"]
    p = transform_points(m.frames["keyboard/key_k"], np.array([[0.0, 0.0, -0.002]]))
    assert m.mesh().contains(p)[0]
