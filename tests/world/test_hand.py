"""The 20-DOF human hand model: structure, anthropometry, mirror symmetry, limits, postures."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pbd.spatial import matrix_from_rotvec
from pbd.world import FINGERS, HAND_LENGTH, POSTURES, SEGMENT_COEFFICIENTS, HumanHand, Shape

M = np.diag([1.0, -1.0, 1.0, 1.0])


@pytest.fixture(scope="module")
def right():
    return HumanHand("right")


@pytest.fixture(scope="module")
def left():
    return HumanHand("left")


def test_twenty_dof_four_per_finger_in_glove_order(right, left):
    assert right.dof == 20 and right.kinematics.dof == 20
    assert len(right.joint_names) == 20
    for k, f in enumerate(FINGERS):
        assert all(n.startswith(f"right_{f}_") for n in right.joint_names[4 * k : 4 * k + 4])
    assert right.joint_names[:4] == (
        "right_thumb_cmc_abd",
        "right_thumb_cmc_flex",
        "right_thumb_mcp",
        "right_thumb_ip",
    )
    assert left.joint_names == tuple(n.replace("right_", "left_") for n in right.joint_names)
    assert np.all(right.lower < right.upper)
    np.testing.assert_array_equal(right.lower, left.lower)


def test_segment_lengths_follow_buchholz_coefficients(right):
    for f in FINGERS:
        c = np.asarray(SEGMENT_COEFFICIENTS[f]) * HAND_LENGTH
        want = c if f == "thumb" else c[1:]
        np.testing.assert_allclose(right.segment_lengths[f], want, rtol=1e-12)
    # The middle finger from the MCP to the tip is ~ 0.105 m for a 0.19 m hand.
    assert 0.09 < sum(right.segment_lengths["middle"]) < 0.12


def test_open_hand_tip_positions_are_segment_length_sums(right):
    q = POSTURES["open"][None]
    np.testing.assert_array_equal(q[0], np.zeros(20))
    tips = right.fingertip_poses(q)
    base = right.frame_poses(
        q, frames=[f"right_{f}_{'cmc_abd' if f == 'thumb' else 'mcp_abd'}_link" for f in FINGERS]
    )
    for f in FINGERS:
        b = base[f"right_{f}_{'cmc_abd' if f == 'thumb' else 'mcp_abd'}_link"][0]
        t = tips[f"right/{f}.tip"][0]
        d = t[:3, 3] - b[:3, 3]
        assert np.linalg.norm(d) == pytest.approx(sum(right.segment_lengths[f]), abs=1e-12)
        # Straight finger: the tip lies on the base x axis and keeps its orientation.
        np.testing.assert_allclose(d / np.linalg.norm(d), b[:3, 0], atol=1e-12)
        np.testing.assert_allclose(t[:3, :3], b[:3, :3], atol=1e-12)
    # Long fingers point along the wrist x axis: tip = (metacarpal + phalanges, MCP offset, 0).
    c = np.asarray(SEGMENT_COEFFICIENTS["middle"]) * HAND_LENGTH
    np.testing.assert_allclose(tips["right/middle.tip"][0, 0, 3], c.sum(), atol=1e-12)


def test_left_hand_is_the_mirror_image_of_the_right(right, left):
    rng = np.random.default_rng(0)
    q = rng.uniform(right.lower, right.upper, (200, 20))
    T_w = np.tile(np.eye(4), (200, 1, 1))
    T_w[:, :3, 3] = rng.normal(size=(200, 3))
    r = right.link_poses(q)
    lft = left.link_poses(q)
    for name, Tr in r.items():
        Tl = lft[name.replace("right_", "left_", 1)]
        np.testing.assert_allclose(Tl, M @ Tr @ M, atol=1e-12)
    # World placement composes on the left.
    tips = left.fingertip_poses(q, T_w)
    local = left.fingertip_poses(q)
    for f, T in tips.items():
        np.testing.assert_allclose(T, T_w @ local[f], atol=1e-12)
    # Thumb on the +y side of the right wrist frame, on the -y side of the left one.
    assert right.fingertip_poses(np.zeros(20))["right/thumb.tip"][0, 1, 3] > 0.05
    assert left.fingertip_poses(np.zeros(20))["left/thumb.tip"][0, 1, 3] < -0.05


def test_flexion_moves_fingertips_toward_the_palm(right):
    tips = right.fingertip_poses(POSTURES["power_cylindrical"])
    for f in FINGERS[1:]:
        assert tips[f"right/{f}.tip"][0, 2, 3] < -0.04  # palmar side is -z
    open_tips = right.fingertip_poses(POSTURES["open"])
    for f in FINGERS[1:]:
        assert tips[f"right/{f}.tip"][0, 0, 3] < open_tips[f"right/{f}.tip"][0, 0, 3] - 0.03


def test_postures_are_within_limits_and_free_of_self_collision(right):
    assert {
        "open",
        "power_cylindrical",
        "precision_pinch",
        "tripod",
        "lateral",
        "hook",
        "spherical",
        "pointing",
    } <= set(POSTURES)
    for name, q in POSTURES.items():
        assert q.shape == (20,), name
        assert not q.flags.writeable
        assert np.all(q >= right.lower) and np.all(q <= right.upper), name
        poses = right.link_poses(q)
        cm = trimesh.collision.CollisionManager()
        for link, shapes in right.link_shapes.items():
            for k, s in enumerate(shapes):
                cm.add_object(f"{link}#{k}", s.to_trimesh(), transform=poses[link][0])
        _, pairs = cm.in_collision_internal(return_names=True)
        hits = {tuple(sorted((a.split("#")[0], b.split("#")[0]))) for a, b in pairs}
        assert not (hits - right.adjacent_pairs), (name, hits - right.adjacent_pairs)
    # Pinch: thumb and index tips close together, far from the open hand's 9.5 cm.
    tips = right.fingertip_poses(POSTURES["precision_pinch"])
    gap = np.linalg.norm(tips["right/thumb.tip"][0, :3, 3] - tips["right/index.tip"][0, :3, 3])
    assert gap < 0.045


def test_pointing_leads_with_the_index_tip(right):
    # Pressing with the index tip: pitched so that tip points down (as when pressing a key),
    # every other link of the hand stays at least 1.5 cm above the tip.
    q = POSTURES["pointing"]
    tips = right.fingertip_poses(q)
    index = tips["right/index.tip"][0, :3, 3]
    others = [tips[f"right/{f}.tip"][0, :3, 3] for f in ("thumb", "middle", "ring", "little")]
    # Index reaches furthest along the fingers; the curled fingers end near the palm.
    assert index[0] > 0.13
    assert all(p[0] < index[0] - 0.05 for p in others)
    pitch = matrix_from_rotvec([0.0, 0.6, 0.0])
    T = np.eye(4)
    T[:3, :3] = pitch
    poses = right.link_poses(q, T)
    tip_z = (T[:3, :3] @ index)[2]
    for link, shapes in right.link_shapes.items():
        if not shapes or link.startswith("right_index"):
            continue
        low = min(
            s.to_trimesh().apply_transform(poses[link][0]).vertices[:, 2].min() for s in shapes
        )
        assert low > tip_z + 0.015, link


def test_geometry_is_capsules_per_phalanx_and_a_palm_box(right):
    shapes = right.link_shapes
    capsules = [s for ss in shapes.values() for s in ss if s.kind == "capsule"]
    assert len(capsules) == 15
    assert all(isinstance(s, Shape) for ss in shapes.values() for s in ss)
    assert [s.kind for s in shapes["right_wrist"]] == ["box"]
    # The distal capsule's cap ends at the fingertip frame.
    tips = right.frame_poses(np.zeros(20), frames=["right/index.tip", "right_index_distal"])
    cap = shapes["right_index_distal"][0]
    end = cap.T_body_shape[:3, 3] + cap.T_body_shape[:3, 2] * (cap.size[1] / 2 + cap.size[0])
    world = tips["right_index_distal"][0] @ np.append(end, 1.0)
    np.testing.assert_allclose(world[:3], tips["right/index.tip"][0, :3, 3], atol=1e-12)
    assert ("right_index_proximal", "right_wrist") in right.adjacent_pairs
    assert ("right_index_distal", "right_thumb_distal") not in right.adjacent_pairs


def test_frames_and_bad_input(right):
    assert set(right.frame_names) == {
        "right/wrist",
        "right/palm",
        *(f"right/{f}.tip" for f in FINGERS),
    }
    wrist = right.frame_poses(np.zeros((3, 20)), frames=["right/wrist"])["right/wrist"]
    np.testing.assert_allclose(wrist, np.tile(np.eye(4), (3, 1, 1)))
    with pytest.raises(ValueError, match=r"\(n, 20\)"):
        right.fingertip_poses(np.zeros((2, 19)))
    with pytest.raises(ValueError, match="T_w_wrist"):
        right.fingertip_poses(np.zeros((2, 20)), np.eye(3))
    from pbd._errors import ValidationError

    with pytest.raises(ValidationError, match="side"):
        HumanHand("middle")
    np.testing.assert_array_equal(right.clip(np.full(20, 10.0)), right.upper)


def test_write_urdf(tmp_path, right):
    path = right.write_urdf(tmp_path / "h" / "hand.urdf")
    assert path.read_text() == right.urdf
    assert "<capsule" in right.urdf and right.urdf.count('type="revolute"') == 20
