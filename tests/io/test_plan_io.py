"""Plan MCAP files (DESIGN §4.5): record, densify, region primitives, write/read, bad input."""

from __future__ import annotations

import json
from dataclasses import replace

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader

from pbd.io import (
    MAX_ANGLE,
    MAX_STEP,
    PLAN_CHANNELS,
    PLAN_METADATA_KEYS,
    ROBOT_DESCRIPTION_SCHEMA,
    SCHEMA_NAMES,
    Attachment,
    JsonMcapWriter,
    Plan,
    PlanRegion,
    RecordingError,
    densify,
    plan_metadata,
    read_plan,
    read_plan_file,
    region_shapes,
    step_sizes,
    validate_message,
    write_plan,
)
from pbd.regions import (
    Box,
    Cone,
    ConvexHull,
    Cylinder,
    EllipsoidSequence,
    Hypercube,
    Intersection,
    Sphere,
    Union,
    from_dict,
)
from pbd.simulation import robot_link_poses
from pbd.spatial import invert_transform, transform_from_pose
from pbd.world import load_robot

SCENE_YAML = "format: pbd.scene/1\nname: plan_test\n"
BASE = transform_from_pose([0.22, 0.0, 0.0, 0.0, 0.0, 0.1])


@pytest.fixture(scope="module")
def robot():
    return load_robot("albert")


@pytest.fixture(scope="module")
def kin(robot):
    return robot.kinematics()


def meta(**kw):
    d = plan_metadata(
        model="models/t/preliminary.yaml",
        model_sha256="ab" * 32,
        scene="plan_test",
        robot="albert",
        seed=3,
        success=True,
        progress=2,
        planning_time=0.75,
        constraint_stats={"n1.position.a.b": {"success": 3, "failure": 2}},
    )
    d.update(kw)
    return d


def interpolation_plan(robot, kin, seed=0, n=5, duration=2.0) -> Plan:
    """Joint interpolation between two random configurations; a box attached to the TCP from
    the middle sample on (its poses follow the TCP there)."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower, robot.upper
    qa = rng.uniform(0.7 * lo + 0.3 * hi, 0.3 * lo + 0.7 * hi)
    qb = np.clip(qa + rng.uniform(-0.6, 0.6, robot.dof), lo, hi)
    s = np.linspace(0.0, 1.0, n)
    Q = qa + (qb - qa) * s[:, None]
    times = s * duration
    tcp = kin.batch_fk(Q, ["right/tcp"], T_w_root=BASE)["right/tcp"]
    mid = n // 2
    T_tcp_box = transform_from_pose([0.0, 0.0, 0.05, 0.0, 0.0, 0.0])
    box = np.repeat((tcp[mid] @ T_tcp_box)[None], n, axis=0)
    box[mid:] = tcp[mid:] @ T_tcp_box
    table = np.repeat(transform_from_pose([0.95, 0, 0, 0, 0, 0])[None], n, axis=0)
    regions = (
        PlanRegion(
            "n1.position.box.table",
            "table/top",
            transform_from_pose([0.95, 0, 0.72, 0, 0, 0]),
            Box([0, 0, 0.1], [0, 0, 0.2], [-0.1] * 3, [0.1] * 3).to_dict(),
            (0.0, times[mid]),
        ),
        PlanRegion(
            "a1.position.box.tcp",
            "e23/a1.position.box.tcp",
            tcp,
            Cylinder([0, 0, 0], [0, 0, 0], [0.0, 0.02], [0.0, 3.0], [0.0, 0.1]).to_dict(),
            (times[mid], times[-1]),
        ),
        PlanRegion(
            "n1.position.box.table",  # the same constraint id twice (a node and an arc)
            "world",
            np.eye(4),
            Sphere([0.9, 0, 1.0], [0, 0, 0], [0, 0.05], [0, 2 * np.pi], [0, np.pi]).to_dict(),
            (times[1], times[1]),
        ),
    )
    return Plan(
        times,
        robot.joint_names,
        Q,
        {"box": box, "table": table},
        attachments=(Attachment("box", "right/tcp", float(times[mid]), float(times[-1])),),
        regions=regions,
        metadata=meta(),
        T_world_base=BASE,
    )


def write(tmp_path, robot, plan, name="plan.mcap"):
    path = tmp_path / name
    poses, parents = robot_link_poses(robot, plan)
    write_plan(path, plan, robot.urdf_text, SCENE_YAML, link_poses=poses, link_parents=parents)
    return path


# --- record ---------------------------------------------------------------------------------


def test_plan_record_checks_shapes(robot, kin):
    plan = interpolation_plan(robot, kin)
    with pytest.raises(ValueError, match="strictly increasing"):
        replace(plan, times=plan.times[::-1])
    with pytest.raises(ValueError, match=r"positions must have shape \(5, 16\)"):
        replace(plan, positions=plan.positions[:, :3])
    with pytest.raises(ValueError, match="unknown object 'mug'"):
        replace(plan, attachments=(Attachment("mug", "right/tcp", 0.0, 1.0),))
    with pytest.raises(ValueError, match="end 0.0 < start 1.0"):
        Attachment("box", "right/tcp", 1.0, 0.0)
    assert plan.attached_to(0.0) == {}
    assert plan.attached_to(plan.times[-1]) == {"box": "right/tcp"}
    np.testing.assert_allclose(plan.segment_boundaries(), [0.0, 0.5, 1.0, 2.0])


# --- densify --------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_densify_bounds_every_step(robot, kin, seed):
    plan = interpolation_plan(robot, kin, seed=seed, n=3)
    d0, a0 = step_sizes(plan, kin)
    assert max(d0.max() / MAX_STEP, a0.max() / MAX_ANGLE) > 2  # the input is coarse
    dense = densify(plan, kin)
    d, a = step_sizes(dense, kin)
    assert d.max() <= MAX_STEP + 1e-12 and a.max() <= MAX_ANGLE + 1e-12
    # Independent check over every link and named frame, objects included.
    fk = kin.batch_fk(dense.positions, None, T_w_root=BASE)
    for T in [*fk.values(), *dense.object_poses.values()]:
        assert np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1).max() <= MAX_STEP + 1e-12
        cosang = (np.einsum("nij,nij->n", T[:-1, :3, :3], T[1:, :3, :3]) - 1) / 2
        assert np.arccos(np.clip(cosang, -1, 1)).max() <= MAX_ANGLE + 1e-9
    # The original samples are kept, the ends are unchanged.
    keep = np.searchsorted(dense.times, plan.times)
    np.testing.assert_allclose(dense.times[keep], plan.times, atol=1e-12)
    np.testing.assert_allclose(dense.positions[keep], plan.positions, atol=1e-12)
    # The attached box stays rigid with the TCP at the inserted samples.
    inside = dense.attachments[0].active(dense.times)
    tcp = kin.batch_fk(dense.positions[inside], ["right/tcp"], T_w_root=BASE)["right/tcp"]
    rel = invert_transform(tcp) @ dense.object_poses["box"][inside]
    np.testing.assert_allclose(rel, np.broadcast_to(rel[0], rel.shape), atol=1e-9)
    # A moving region frame is resampled with the plan, a fixed one stays fixed.
    assert dense.regions[1].T_world_frame.shape == (dense.n, 4, 4)
    assert dense.regions[0].T_world_frame.shape == (4, 4)


def test_densify_with_tighter_limits_and_a_frame_subset(robot, kin):
    plan = interpolation_plan(robot, kin, seed=4, n=2)
    dense = densify(plan, kin, ["right/tcp"], max_step=0.002, max_angle=np.radians(0.5))
    d, a = step_sizes(dense, kin, ["right/tcp"])
    assert d.max() <= 0.002 and a.max() <= np.radians(0.5)
    with pytest.raises(ValueError, match="must be > 0"):
        densify(plan, kin, max_step=0.0)


# --- region primitives ----------------------------------------------------------------------

MESHED = [
    Cylinder([0.1, 0, 0], [0.2, 0, 0], [0.01, 0.05], [0.5, 2.0], [0.0, 0.1]),
    Cylinder([0, 0, 0], [0, 0, 0], [0.02, 0.05], [0.0, 2 * np.pi], [-0.05, 0.05]),
    Sphere([0, 0.1, 0], [0, 0.3, 0], [0.02, 0.06], [0.0, 1.5], [0.2, 1.2]),
    Cone([0, 0, 0.1], [0.1, 0, 0], [0.02, 0.1], [0.0, 4.0], [0.1, 0.5]),
    ConvexHull(np.random.default_rng(1).normal(size=(12, 3)) * 0.05),
    ConvexHull(np.random.default_rng(2).normal(size=(8, 3)) * 0.05, margin=0.01),
]


@pytest.mark.parametrize("region", MESHED, ids=lambda r: r.kind)
def test_meshed_regions_have_their_vertices_on_the_region(region):
    (shape,) = region_shapes(region.to_dict())
    assert shape.kind == "mesh"
    V, F = shape.mesh()
    assert F.shape[1] == 3 and F.max() < len(V)
    # Every vertex lies in the region (up to the margin approximation of dilated hulls; a
    # hull's dict form rounds its points to 1 µm)...
    tol = 2e-6 if getattr(region, "margin", 0.0) == 0 else 2e-3
    assert region.distance(V).max() < tol
    # ... and the vertices span it: samples are near the mesh's bounding box.
    S = region.sample(200, np.random.default_rng(0))
    assert np.all(S >= V.min(axis=0) - 5e-3) and np.all(S <= V.max(axis=0) + 5e-3)


def test_exact_primitives_for_boxes_full_spheres_cylinders_and_cones():
    (c,) = region_shapes(Box([1, 2, 3], [0, 0, 0.5], [-0.1, 0, 0], [0.3, 0.2, 0.4]).to_dict())
    assert c.kind == "cube"
    np.testing.assert_allclose(c.size, [0.4, 0.2, 0.4])
    assert Box([1, 2, 3], [0, 0, 0.5], [-0.1, 0, 0], [0.3, 0.2, 0.4]).contains(
        c.T_frame_shape[:3, 3][None]
    )[0]
    (h,) = region_shapes(Hypercube([1, 0, 0], [-0.1] * 3, [0.3] * 3).to_dict())
    assert h.kind == "cube"
    np.testing.assert_allclose(h.T_frame_shape[:3, 3], [1.1, 0.1, 0.1])
    (s,) = region_shapes(
        Sphere([0, 0, 1], [0, 0, 0], [0, 0.2], [0, 2 * np.pi], [0, np.pi]).to_dict()
    )
    assert s.kind == "sphere" and np.allclose(s.size, 0.4)
    (y,) = region_shapes(
        Cylinder([0, 0, 0], [0, 0, 0], [0, 0.1], [0, 2 * np.pi], [0.2, 0.4]).to_dict()
    )
    assert y.kind == "cylinder" and np.allclose(y.size, [0.2, 0.2, 0.2])
    assert y.T_frame_shape[2, 3] == pytest.approx(0.3)
    (k,) = region_shapes(Cone([0, 0, 0], [0, 0, 0], [0.1, 0.2], [0, 2 * np.pi], [0, 0.3]).to_dict())
    assert k.kind == "cylinder" and k.bottom_scale == pytest.approx(0.5) and k.top_scale == 1.0
    cone = Cone([0, 0, 0], [0, 0, 0], [0.1, 0.2], [0, 2 * np.pi], [0, 0.3])
    V, _ = k.mesh()
    assert cone.distance(V).max() < 1e-9
    seq = EllipsoidSequence([0, 1], [[0, 0, 0], [0.1, 0, 0]], np.stack([np.eye(3) * 1e-4] * 2))
    e = region_shapes(seq.to_dict())
    assert [x.kind for x in e] == ["sphere", "sphere"] and np.allclose(e[0].size, 0.06)
    parts = [
        Box([0, 0, 0], [0, 0, 0], [0] * 3, [0.1] * 3),
        Box([1, 0, 0], [0, 0, 0], [0] * 3, [0.1] * 3),
    ]
    assert len(region_shapes(Union(parts).to_dict())) == 2
    assert region_shapes(Intersection(parts).to_dict()) == []
    assert region_shapes(Hypercube([0, 0], [-1, -1], [1, 1]).to_dict()) == []
    with pytest.raises(ValueError, match="unknown region type 'blob'"):
        region_shapes({"type": "blob"})


# --- write / read ---------------------------------------------------------------------------


def test_round_trip(tmp_path, robot, kin):
    plan = densify(interpolation_plan(robot, kin), kin)
    path = write(tmp_path, robot, plan)
    pf = read_plan_file(path)
    back = pf.plan
    np.testing.assert_allclose(back.times, plan.times, atol=1e-9)
    assert back.joint_names == plan.joint_names
    np.testing.assert_allclose(back.positions, plan.positions, rtol=0, atol=1e-12)
    assert set(back.object_poses) == {"box", "table"}
    for k, T in plan.object_poses.items():
        np.testing.assert_allclose(back.object_poses[k], T, atol=1e-12)
    assert back.attachments == plan.attachments
    np.testing.assert_allclose(back.T_world_base, BASE, atol=1e-12)
    assert dict(back.metadata) == json.loads(json.dumps(dict(plan.metadata)))
    assert len(back.regions) == 3
    for a, b in zip(back.regions, plan.regions, strict=True):
        assert (a.constraint_id, a.frame_id, a.interval, a.moving) == (
            b.constraint_id,
            b.frame_id,
            b.interval,
            b.moving,
        )
        assert from_dict(dict(a.region)).to_dict() == dict(b.region)
        np.testing.assert_allclose(a.T_world_frame, b.T_world_frame, atol=1e-12)
    assert pf.urdf_text == robot.urdf_text
    assert pf.scene_yaml == SCENE_YAML
    # Robot links chained from the URDF-tree transforms equal the forward kinematics.
    fk = kin.batch_fk(plan.positions, ["right_palm", "base_link"], T_w_root=BASE)
    for link, T in fk.items():
        np.testing.assert_allclose(pf.link_poses[link], T, atol=1e-9)
    assert read_plan(path).n == plan.n


def test_every_message_validates_and_the_plain_mcap_reader_sees_the_channels(tmp_path, robot, kin):
    plan = interpolation_plan(robot, kin)
    path = write(tmp_path, robot, plan)
    counts: dict[str, int] = {}
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert {c.topic for c in summary.channels.values()} == set(PLAN_CHANNELS)
        for schema, channel, message in reader.iter_messages():
            msg = json.loads(message.data)
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            assert PLAN_CHANNELS[channel.topic] == schema.name
            if schema.name in SCHEMA_NAMES:
                assert validate_message(schema.name, msg) is None, channel.topic
            else:
                assert json.loads(schema.data) == ROBOT_DESCRIPTION_SCHEMA
                jsonschema.validate(msg, ROBOT_DESCRIPTION_SCHEMA)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        atts = {a.name for a in reader.iter_attachments()}
    assert counts["/plan/joint_states"] == counts["/plan/objects"] == plan.n
    assert counts["/plan/robot_links"] == counts["/plan/region_frames"] == plan.n
    assert counts["/robot_description"] == 1
    assert counts["/plan/regions"] == 3  # distinct window starts
    assert set(json.loads(meta["pbd.plan"]["constraint_stats"])) == {"n1.position.a.b"}
    assert set(PLAN_METADATA_KEYS) <= set(meta["pbd.plan"])
    assert atts == {"robot.urdf", "scene.yaml"}


def test_region_entities_use_primitives_in_their_reference_frame(tmp_path, robot, kin):
    plan = interpolation_plan(robot, kin)
    path = write(tmp_path, robot, plan)
    with open(path, "rb") as fh:
        ents = [
            e
            for _s, _c, m in make_reader(fh).iter_messages(topics=["/plan/regions"])
            for e in json.loads(m.data)["entities"]
        ]
    by_id = {e["id"]: e for e in ents}
    assert set(by_id) == {"n1.position.box.table", "a1.position.box.tcp", "n1.position.box.table#1"}
    box = by_id["n1.position.box.table"]
    assert box["frame_id"] == "table/top" and len(box["cubes"]) == 1
    assert box["lifetime"] == {"sec": 1, "nsec": 0}
    assert by_id["a1.position.box.tcp"]["triangles"][0]["points"]
    assert len(by_id["n1.position.box.table#1"]["spheres"]) == 1
    assert by_id["n1.position.box.table#1"]["lifetime"]["nsec"] >= 1


def test_write_checks_metadata_and_is_atomic(tmp_path, robot, kin):
    plan = interpolation_plan(robot, kin)
    bad = replace(plan, metadata={"model": "x"})
    with pytest.raises(ValueError, match="plan metadata lacks model_sha256"):
        write_plan(tmp_path / "p.mcap", bad, robot.urdf_text, SCENE_YAML)
    poses, _ = robot_link_poses(robot, plan)
    with pytest.raises(ValueError, match="together"):
        write_plan(tmp_path / "p.mcap", plan, robot.urdf_text, SCENE_YAML, link_poses=poses)
    assert list(tmp_path.iterdir()) == []
    # Without link poses the optional channel is left out and the file still reads.
    write_plan(tmp_path / "p.mcap", plan, robot.urdf_text, SCENE_YAML)
    assert read_plan_file(tmp_path / "p.mcap").link_poses == {}
    assert [p.name for p in tmp_path.iterdir()] == ["p.mcap"]


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text
    return text


def test_bad_input_gives_one_line_errors(tmp_path, robot, kin):
    not_mcap = tmp_path / "notes.mcap"
    not_mcap.write_text("hello, I am not an MCAP file\n" * 10)
    with pytest.raises(RecordingError) as e:
        read_plan(not_mcap)
    assert str(not_mcap) in _one_line(e.value)
    with pytest.raises(RecordingError, match="cannot open"):
        read_plan(tmp_path / "missing.mcap")

    only_joints = tmp_path / "joints.mcap"
    with JsonMcapWriter(only_joints) as w:
        w.write_joint_states("/plan/joint_states", [0.0, 1.0], ["a"], [[0.0], [1.0]])
    with pytest.raises(RecordingError) as e:
        read_plan(only_joints)
    msg = _one_line(e.value)
    assert "missing channel(s) /plan/objects, /plan/regions, /robot_description" in msg

    good = write(tmp_path, robot, interpolation_plan(robot, kin))
    data = good.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(RecordingError, match="truncated"):
        read_plan(cut)


def test_regions_in_object_and_link_frames_reuse_those_transforms(tmp_path, robot, kin):
    plan = interpolation_plan(robot, kin)
    palm = kin.batch_fk(plan.positions, ["right_palm"], T_w_root=BASE)["right_palm"]
    sphere = Sphere([0, 0, 0], [0, 0, 0], [0, 0.05], [0, 2 * np.pi], [0, np.pi]).to_dict()
    regions = (
        PlanRegion("on.box", "box", plan.object_poses["box"], sphere, (0.0, 2.0)),
        PlanRegion("on.palm", "right_palm", palm, sphere, (0.0, 2.0)),
    )
    plan = replace(plan, regions=regions)
    path = write(tmp_path, robot, plan)
    with open(path, "rb") as fh:
        topics = {c.topic for c in make_reader(fh).get_summary().channels.values()}
    assert "/plan/region_frames" not in topics  # no second parent for box or right_palm
    back = read_plan(path)
    for a, b in zip(back.regions, regions, strict=True):
        assert a.frame_id == b.frame_id and a.moving
        np.testing.assert_allclose(a.T_world_frame, b.T_world_frame, atol=1e-9)


def test_plan_region_for_a_position_constraint():
    from pbd.constraints import ArrayWorldState, PositionConstraint

    rng = np.random.default_rng(5)
    T2 = np.stack([transform_from_pose(np.r_[rng.normal(size=3), rng.normal(size=3)])] * 2)
    T3 = transform_from_pose([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    box = Box([0.1, 0, 0], [0, 0, 0.3], [-0.02] * 3, [0.02] * 3)
    c = PositionConstraint(id="n1.position.a.b", frames=("a", "b", "c"), region=box)
    r = PlanRegion.for_constraint(c, T2, T3, (0.0, 1.0))
    assert r.frame_id == "e23/b|c" and r.moving and r.region == box.to_dict()
    # A point at the cube's centre, expressed in the world, satisfies the constraint.
    (cube,) = region_shapes(r.region)
    p_w = r.T_world_frame[0] @ np.r_[cube.T_frame_shape[:3, 3], 1.0]
    T1 = np.eye(4)
    T1[:3, 3] = p_w[:3]
    state = ArrayWorldState(poses={"a": T1, "b": T2[0], "c": T3}, n=1)
    assert c.satisfied(state)[0]
    same = PositionConstraint(id="x", frames=("a", "b", "b"), region=box)
    assert PlanRegion.for_constraint(same, T2[0], T2[0], (0.0, 1.0)).frame_id == "b"


def test_missing_metadata_and_backwards_time_are_reported(tmp_path):
    from pbd.io._plan import _PlanWriter

    def minimal(path, times, with_meta):
        with _PlanWriter(path) as w:
            if with_meta:
                w.add_metadata("pbd.plan", meta())
                w.add_metadata("pbd.plan.layout", {"base_pose": [0.0] * 6, "attachments": []})
                w.add_attachment("robot.urdf", "<robot name='r'/>", "application/xml")
                w.add_attachment("scene.yaml", SCENE_YAML, "application/yaml")
            w.add_inline_channel(
                "/robot_description", "std_msgs/msg/String", ROBOT_DESCRIPTION_SCHEMA
            )
            w.write_messages("/robot_description", "", np.zeros(1, dtype=np.int64), [{"data": ""}])
            w.write_joint_states("/plan/joint_states", times, ["j"], np.zeros((len(times), 1)))
            ns = np.rint(np.asarray(times) * 1e9).astype(np.int64)
            w.write_messages(
                "/plan/objects", "foxglove.FrameTransforms", ns, [{"transforms": []}] * len(times)
            )
            w.add_channel("/plan/regions", "foxglove.SceneUpdate")

    minimal(tmp_path / "a.mcap", [0.0, 1.0], with_meta=False)
    with pytest.raises(RecordingError, match="metadata record 'pbd.plan' missing"):
        read_plan(tmp_path / "a.mcap")
    minimal(tmp_path / "b.mcap", [0.0, 1.0], with_meta=True)
    assert read_plan(tmp_path / "b.mcap").n == 2
    minimal(tmp_path / "c.mcap", [0.0, 1.0, 1.0], with_meta=True)
    with pytest.raises(RecordingError) as e:
        read_plan(tmp_path / "c.mcap")
    assert "channel /plan/joint_states at t=1 s: time does not increase" in _one_line(e.value)
