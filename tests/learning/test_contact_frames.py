"""Contact frames from contacts present on >= 95 % of a segment (§4.2.2) with local features
(§3.3.2)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from pbd.io import Contacts, DerivedStreams, PoseStream, write_derived
from pbd.learning import (
    Segmenter,
    contact_frame_id,
    frame_from_contact_points,
    learn_contact_frames,
    save_contact_frames,
    save_segmentation,
)
from pbd.learning._segment_io import validate_document
from pbd.learning._segment_synth import synthetic_pause_demo
from pbd.spatial import matrix_from_rotvec, transform_from_pose
from stages import contact_frames as contact_stage
from stages import segment as segment_stage

EXTENTS = (0.3, 0.2, 0.1)
PATCH_CENTER = np.array([0.05, -0.03, 0.1])  # on the top face, box frame at the bottom centre
PATCH_ANGLE = np.radians(20.0)  # long axis of the patch in the face plane


def _box_mesh() -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=EXTENTS)
    m.apply_translation([0.0, 0.0, EXTENTS[2] / 2])
    return m


def _scenario(seed: int, support_b: float = 0.8):
    """One demo: a box at a fixed pose; index finger rests on its top face during segment 1
    (every step), thumb touches it on ``support_b`` of segment 2."""
    rng = np.random.default_rng(seed)
    synced, _ = synthetic_pause_demo(rng, 3, demo_id="demo_000")
    m = synced.times.size
    T_w_box = transform_from_pose([0.6, -0.1, 0.72, 0.0, 0.0, np.radians(30.0)])
    quat = np.tile(trimesh.transformations.quaternion_from_matrix(T_w_box)[[1, 2, 3, 0]], (m, 1))
    box = PoseStream(synced.times, np.tile(T_w_box[:3, 3], (m, 1)), quat, "world", "/vision")
    synced = dataclasses.replace(
        synced,
        objects={"box": box},
        valid={**synced.valid, "object/box": np.ones(m, bool)},
    )
    seg = Segmenter().fit([synced], ids=["demo_000"]).result_
    bounds = seg.demos[0].segments()
    t = synced.times

    def steps_in(k: int) -> np.ndarray:
        a, b = bounds[k]
        return np.flatnonzero((t >= a - 1e-9) & (t <= b + 1e-9))

    s1 = steps_in(1)
    s2 = steps_in(2)
    s2 = s2[: int(round(support_b * s2.size))]
    R = matrix_from_rotvec([0.0, 0.0, PATCH_ANGLE])
    local = rng.normal(0.0, [0.006, 0.0015, 0.0], (s1.size, 3)) @ R.T + PATCH_CENTER
    nrm = np.tile([0.0, 0.0, 1.0], (s1.size, 1)) + rng.normal(0.0, 0.02, (s1.size, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    thumb = rng.normal(0.0, 0.002, (s2.size, 3)) * [1, 1, 0] + [-0.15, 0.0, 0.05]
    p_loc = np.vstack([local, thumb])
    n_loc = np.vstack([nrm, np.tile([-1.0, 0.0, 0.0], (s2.size, 1))])
    p_w = p_loc @ T_w_box[:3, :3].T + T_w_box[:3, 3]
    n_w = n_loc @ T_w_box[:3, :3].T
    steps = np.concatenate([s1, s2])
    names = ["right_index_distal"] * s1.size + ["right_thumb_distal"] * s2.size
    order = np.argsort(steps, kind="stable")
    contacts = Contacts(
        steps[order],
        tuple(names[i] for i in order),
        p_w[order] + n_w[order] * 0.001,
        -n_w[order],
        ("box",) * steps.size,
        p_w[order],
        n_w[order],
        np.full(steps.size, 0.001),
    )
    return DerivedStreams(synced, contacts=contacts), seg


def test_fingertip_resting_on_a_face_gives_the_face_frame():
    demo, seg = _scenario(1)
    out = learn_contact_frames([demo], seg, ids=["demo_000"], meshes={"box": _box_mesh()})
    assert [f.frame_id for f in out.frames] == ["contact/right_index_distal@box/s1"]
    f = out.frames[0]
    assert f.o2 == "box" and f.segment == 1 and f.support == pytest.approx(1.0)
    R = f.T_o2_frame[:3, :3]
    assert np.degrees(np.arccos(np.clip(R[:, 2] @ [0, 0, 1], -1, 1))) < 1.0
    assert np.linalg.norm(f.T_o2_frame[:3, 3] - PATCH_CENTER) < 0.002
    long_axis = np.array([np.cos(PATCH_ANGLE), np.sin(PATCH_ANGLE), 0.0])
    assert R[:, 0] @ long_axis > 0.99  # along the long axis, sign by the convention
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0
    assert f.spread[0] == pytest.approx(0.006, rel=0.25)
    assert f.spread[1] == pytest.approx(0.0015, rel=0.35)
    feats = f.features
    assert np.allclose(feats["surface_normal"], [0, 0, 1], atol=1e-9)
    assert feats["surface_distance"] < 0.001
    expect = (PATCH_CENTER - [-0.15, -0.1, 0.0]) / EXTENTS
    assert np.allclose(feats["bbox_coordinates"], expect, atol=0.01)
    # The face frame and the stored transform reconstruct the contact frame (§3.3.2).
    T_face = transform_from_pose(feats["face_frame"])
    assert np.allclose(T_face @ transform_from_pose(feats["T_face_frame"]), f.T_o2_frame, atol=1e-9)


def test_contact_on_80_percent_of_a_segment_gives_no_frame():
    demo, seg = _scenario(2, support_b=0.8)
    out = learn_contact_frames([demo], seg)
    assert all(f.o1 != "right_thumb_distal" for f in out.frames)
    # (segments share their pauses, so the contact also shows partly in segments 1 and 3)
    (below,) = [
        b for b in out.below_support if b["o1"] == "right_thumb_distal" and b["segment"] == 2
    ]
    assert below["support"] == pytest.approx(0.8, abs=0.02)
    full = learn_contact_frames([_scenario(2, support_b=1.0)[0]], seg)
    (thumb,) = [f for f in full.frames if f.o1 == "right_thumb_distal"]
    assert thumb.T_o2_frame[:3, 2] @ [-1, 0, 0] > 0.999


def test_isotropic_patch_frame_is_deterministic():
    g = np.linspace(-0.004, 0.004, 9)
    gx, gy = np.meshgrid(g, g)
    p = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])  # a square patch
    n = np.tile([0.0, 0.0, 1.0], (gx.size, 1))
    T, _ = frame_from_contact_points(p, n)
    assert np.allclose(T[:3, 0], [1, 0, 0], atol=1e-9)  # falls back to the body's x axis
    T2, _ = frame_from_contact_points(p[::-1], n)
    assert np.allclose(T, T2, atol=1e-6)
    with pytest.raises(ValueError, match="points and normals"):
        frame_from_contact_points(np.zeros((0, 3)), np.zeros((0, 3)))


def test_frame_ids_and_unknown_bodies():
    assert contact_frame_id("right/index.tip", "cap", 3) == "contact/right.index.tip@cap/s3"
    demo, seg = _scenario(3)
    bare = DerivedStreams(dataclasses.replace(demo.synced, objects={}), contacts=demo.contacts)
    out = learn_contact_frames([bare], seg, ids=["demo_000"])
    assert out.frames == () and any("no pose of box" in s for s in out.skipped)
    T_w_box = transform_from_pose([0.6, -0.1, 0.72, 0.0, 0.0, np.radians(30.0)])
    static = learn_contact_frames([bare], seg, ids=["demo_000"], static_poses={"box": T_w_box})
    assert [f.frame_id for f in static.frames] == ["contact/right_index_distal@box/s1"]


def test_contact_frames_yaml_is_schema_valid(tmp_path):
    demo, seg = _scenario(5)
    out = learn_contact_frames([demo], seg, meshes={"box": _box_mesh()})
    path = tmp_path / "contact_frames.yaml"
    save_contact_frames(out, path, {"reference": seg.reference})
    doc = yaml.safe_load(path.read_text())
    validate_document(doc, "contact_frames.schema.json")
    assert doc["frames"][0]["parent"] == "box" and len(doc["frames"][0]["pose"]) == 6
    assert {b["o1"] for b in doc["below_support"]} == {"right_index_distal", "right_thumb_distal"}


def test_stage_contact_frames_end_to_end(tmp_path: Path, capsys):
    demo, _ = _scenario(6)
    src = tmp_path / "demo_000.mcap"
    write_derived(src, demo.synced, contacts=demo.contacts)
    seg_yaml = tmp_path / "segmentation.yaml"
    segment_stage.run([src], seg_yaml)
    out = tmp_path / "cf" / "contact_frames.yaml"
    rc = contact_stage.main([str(src), "--segmentation", str(seg_yaml), "--out", str(out)])
    assert rc == 0
    doc = yaml.safe_load(out.read_text())
    validate_document(doc, "contact_frames.schema.json")
    assert [f["id"] for f in doc["frames"]] == ["contact/right_index_distal@box/s1"]
    assert doc["segmentation"]["reference"] == "demo_000"
    # A demo the segmentation does not know, a missing segmentation: one line, exit 1.
    other = tmp_path / "demo_007.mcap"
    other.write_bytes(src.read_bytes())
    bad = tmp_path / "bad.yaml"
    assert contact_stage.main([str(other), "--segmentation", str(seg_yaml), "--out", str(bad)]) == 1
    assert "demo_007" in capsys.readouterr().err and not bad.exists()
    missing = tmp_path / "nope.yaml"
    assert contact_stage.main([str(src), "--segmentation", str(missing), "--out", str(bad)]) == 1
    assert "nope.yaml" in capsys.readouterr().err


def test_save_segmentation_roundtrip_feeds_contact_frames(tmp_path):
    demo, seg = _scenario(7)
    p = tmp_path / "s.yaml"
    save_segmentation(seg, p)
    from pbd.learning import load_segmentation

    again = learn_contact_frames([demo], load_segmentation(p))
    first = learn_contact_frames([demo], seg)
    assert [f.frame_id for f in again.frames] == [f.frame_id for f in first.frames]
    assert np.allclose(again.frames[0].T_o2_frame, first.frames[0].T_o2_frame, atol=1e-5)
