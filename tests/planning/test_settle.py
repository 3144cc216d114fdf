"""Where put-down objects come to rest (§3.4.1 contact projection after a release)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _planner_helpers import arm_planner
from scipy.spatial.transform import Rotation
from test_graph_grasps import STATIC, T_BOX, T_TOP, _carry_graph, _grasp

from pbd.planning import FrameResolver, PlacementSettler, placement_settler
from pbd.spatial import invert_transform
from pbd.world import CollisionWorld, Shape, load_scene, scene_path

TABLE_TOP = 0.72
R_CUP = 0.04


def _pose(xyz, rotvec=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    T[:3, 3] = xyz
    return T


def _cup_shape():
    # A cylinder with its frame at the centre of its bottom face.
    return Shape("cylinder", (R_CUP, 0.1), _pose([0.0, 0.0, 0.05]))


@pytest.fixture
def settler():
    world = CollisionWorld()
    world.add_body("table", [Shape("box", (1.0, 1.0, 0.05))], _pose([0.5, 0.0, TABLE_TOP - 0.025]))
    world.add_body("cup", [_cup_shape()], _pose([0.5, 0.0, TABLE_TOP]))
    world.add_body("saucer", [Shape("box", (0.2, 0.2, 0.01))], _pose([0.3, 0.3, TABLE_TOP + 0.005]))
    rest = {
        "table": world.pose("table"),
        "cup": _pose([0.5, 0.0, TABLE_TOP], [0.0, 0.0, 0.3]),  # yaw 0.3 rad at rest
        "saucer": world.pose("saucer"),
    }
    return PlacementSettler(world, rest)


def _bottom_gap(T):
    """Height of the lowest point of the cup's bottom rim above the table top, m."""
    u = T[:3, :3] @ np.array([0.0, 0.0, 1.0])
    tilt_down = R_CUP * math.sqrt(max(0.0, 1.0 - u[2] ** 2))
    return T[2, 3] - tilt_down - TABLE_TOP


def _tilt(T):
    return math.acos(np.clip(T[2, 2], -1.0, 1.0))


@pytest.mark.parametrize("dz", [0.004, 0.0005, -0.002, 0.03])
def test_a_released_object_is_levelled_and_dropped_onto_its_support(settler, dz):
    # Released 3 degrees off upright (about a horizontal axis), with a new yaw of -1.0 rad.
    R = Rotation.from_rotvec([0.04, -0.03, 0.0]) * Rotation.from_rotvec([0, 0, -1.0])
    T = _pose([0.4, 0.1, TABLE_TOP + dz])
    T[:3, :3] = R.as_matrix()
    out = settler("cup", T)
    # Upright again: its axis along world z, the yaw where the hand left it.
    assert _tilt(out) <= 1e-9
    yaw = math.atan2(out[1, 0], out[0, 0])
    # The levelling rotation is about a horizontal axis, so the x axis' heading is kept
    # within the small tilt (3 degrees).
    heading = math.atan2(T[1, 0], T[0, 0])
    assert abs(yaw - heading) <= math.radians(0.2)
    # On the table at half the 2 mm threshold (1 mm over it), not moved sideways.
    assert out[2, 3] - TABLE_TOP == pytest.approx(1e-3, abs=2e-5)
    np.testing.assert_allclose(out[:2, 3], T[:2, 3], atol=1e-12)
    # The input is not modified.
    assert T[2, 3] == pytest.approx(TABLE_TOP + dz)


def test_an_object_put_down_on_another_face_keeps_its_orientation(settler):
    # 30 degrees off its resting face: not levelled (it rests on the rim, dropped until it touches).
    T = _pose([0.5, -0.1, TABLE_TOP + 0.05], [math.radians(30.0), 0.0, 0.0])
    out = settler("cup", T)
    np.testing.assert_allclose(out[:3, :3], T[:3, :3], atol=1e-12)
    assert 0.0 <= _bottom_gap(out) <= 2e-3 + 1e-6
    assert out[2, 3] < T[2, 3] - 0.02


def test_objects_put_down_earlier_support_and_held_ones_do_not(settler):
    over = _pose([0.3, 0.3, TABLE_TOP + 0.05])
    # The saucer where it rests (1 cm thick): the cup lands on it.
    out = settler("cup", over)
    assert 0.0 <= out[2, 3] - (TABLE_TOP + 0.01) <= 2e-3 + 1e-9
    # Moved away earlier: the cup lands on the table.
    away = {"saucer": _pose([0.7, -0.3, TABLE_TOP + 0.005])}
    out = settler("cup", over, away)
    assert 0.0 <= out[2, 3] - TABLE_TOP <= 2e-3 + 1e-9
    # Held by the other hand (wherever the world last had it): no support either.
    out = settler("cup", over, None, {"saucer"})
    assert 0.0 <= out[2, 3] - TABLE_TOP <= 2e-3 + 1e-9


def test_without_a_support_in_reach_the_pose_is_where_the_hand_let_go(settler):
    # 20 cm over the table (more than max_drop = 5 cm) and beside it.
    for T in (_pose([0.5, 0.0, TABLE_TOP + 0.2]), _pose([2.0, 0.0, TABLE_TOP])):
        out = settler("cup", T)
        np.testing.assert_array_equal(out, T)
    # An unknown body is left alone.
    T = _pose([0.5, 0.0, 0.9])
    np.testing.assert_array_equal(settler("spoon", T), T)


def test_the_scene_settler_drops_a_scene_object_onto_the_table():
    scene = load_scene(scene_path("pour_in"))
    rest = scene.object_poses()
    s = placement_settler(scene)
    T = rest["cup"].copy()
    T[:3, 3] += [0.05, 0.02, 0.006]
    out = s("cup", T)
    # The cup stood on the table at the start (1 mm over it): it comes back to that height.
    assert out[2, 3] - rest["cup"][2, 3] == pytest.approx(0.0, abs=1e-4)
    np.testing.assert_allclose(out[:2, 3], T[:2, 3], atol=1e-12)


def test_the_graph_planner_puts_objects_where_they_settle(albert):
    calls = []

    def settle(obj, T, moved, held):
        calls.append((obj, T.copy(), dict(moved), set(held)))
        out = T.copy()
        out[2, 3] -= 0.03  # a drop of 3 cm onto an (imagined) support
        return out

    robot, resolver, planner = arm_planner(albert, STATIC, grasps=[_grasp()], settle=settle)
    res = planner.plan(_carry_graph(), robot.home, rng=0)
    assert res.success, res.reason
    assert calls and {c[0] for c in calls} == {"box"}
    assert all(not c[3] for c in calls)  # nothing else is held
    q_pick, q_place, q_end = (s.path[-1] for s in res.segments)
    kin = robot.kinematics()
    bare = FrameResolver(kin)
    tcp = lambda q: bare.poses(["right/tcp"], q[None])[0, 0]  # noqa: E731
    T_put = tcp(q_place) @ invert_transform(tcp(q_pick)) @ T_BOX
    T_settled = T_put.copy()
    T_settled[2, 3] -= 0.03
    # The retreat node is 10 cm behind and above the top of the box where it *settled*.
    T_top = T_settled @ invert_transform(T_BOX) @ T_TOP
    d = invert_transform(T_top)[:3, :3] @ (tcp(q_end)[:3, 3] - T_top[:3, 3])
    assert np.all(np.abs(d - [-0.1, 0.0, 0.1]) <= 0.02 + 1e-4)
    # The settle callable got the pose where the hand let go (last call: the goal chosen).
    assert any(np.allclose(c[1], T_put, atol=1e-6) for c in calls)


class _LiftResolver:
    """A resolver whose one frame ``hand`` is at height ``q[0]`` over the table top (m)."""

    def poses(self, frames, Q):
        Q = np.atleast_2d(Q)
        out = np.tile(np.eye(4), (Q.shape[0], len(frames), 1, 1))
        out[:, :, 0, 3] = 0.5
        out[:, :, 2, 3] = TABLE_TOP + Q[:, :1]
        return out


def _held_ctx(attachments, object_poses=None):
    from types import SimpleNamespace

    return SimpleNamespace(
        resolver=_LiftResolver(), attachments=attachments, object_poses=object_poses or {}
    )


def test_a_carried_object_is_kept_off_what_it_stood_on(settler):
    from pbd.planning import GraspEvent
    from pbd.planning._robot_plan import HeldClearance, start_supports

    # At rest the cup stands 1 mm over the table (the scene's clearance) and far from the saucer.
    settler.world.set_pose("cup", _pose([0.5, 0.0, TABLE_TOP + 0.001]))
    grasp = GraspEvent("cup", "right", "hand", "pick", "place", None)
    supports = start_supports(settler.world, [grasp])
    assert supports == {"cup": ["table"]}
    held = HeldClearance(settler.world, settler.rest_poses, supports, gap=8e-4)
    assert held.checker(_held_ctx({})) is None  # nothing carried
    # The cup hangs from the hand frame with its bottom at the frame.
    clear = held.checker(_held_ctx({"cup": ("hand", np.eye(4))}))
    assert clear(np.array([0.001]))  # lifted from rest
    assert clear(np.array([0.05]))
    assert not clear(np.array([0.0005]))  # less than the gap over the table
    assert not clear(np.array([-0.002]))  # pressed into it
    # A support moved away by the plan is no obstacle where it stood.
    gone = {"table": _pose([5.0, 0.0, TABLE_TOP - 0.025])}
    assert held.checker(_held_ctx({"cup": ("hand", np.eye(4))}, gone))(np.array([-0.002]))


def test_the_replay_lets_a_grasped_object_touch_only_what_it_stands_on():
    from types import SimpleNamespace

    from pbd.planning import replay_supports

    scene = load_scene(scene_path("pour_in"))
    rest = scene.object_poses()
    # The cup ends on the bottle's top (an odd put-down, but a support there).
    on_bottle = rest["bottle"].copy()
    on_bottle[2, 3] += 0.2215
    plan = SimpleNamespace(
        object_poses={
            "cup": np.stack([rest["cup"], on_bottle]),
            "bottle": np.stack([rest["bottle"], rest["bottle"]]),
        }
    )
    pairs = replay_supports(scene, plan, ["cup"])
    assert ("cup", "table") in pairs  # where it stood
    assert ("cup", "bottle") in pairs  # where it was put
    assert all(o == "cup" for o, _ in pairs) and ("cup", "floor") not in pairs
    # The bottle carries the cup at the end; standing apart at both ends, it may not touch it.
    assert replay_supports(scene, plan, ["bottle"]) == [("bottle", "cup"), ("bottle", "table")]
    moved = rest["cup"].copy()
    moved[:2, 3] += [0.1, 0.05]
    plan.object_poses["cup"] = np.stack([rest["cup"], moved])
    assert replay_supports(scene, plan, ["bottle"]) == [("bottle", "table")]


def test_an_object_released_beside_a_wall_drops_to_the_floor():
    # A pocket: floor and a wall 1.5 mm from the cup's side. The nearest body is the wall, but
    # it does not hold the cup up: it falls the 12 mm to the floor (the plan stage used to
    # keep a bottle released in a crate pocket where the hand let go, and physics dropped it).
    world = CollisionWorld()
    world.add_body(
        "crate",
        [
            Shape("box", (0.3, 0.3, 0.01), _pose([0.0, 0.0, -0.005])),
            Shape("box", (0.01, 0.3, 0.2), _pose([R_CUP + 0.0015 + 0.005, 0.0, 0.1])),
        ],
        _pose([0.5, 0.0, TABLE_TOP]),
    )
    world.add_body("cup", [_cup_shape()], _pose([0.5, 0.0, TABLE_TOP + 0.001]))
    s = PlacementSettler(world, {"crate": world.pose("crate"), "cup": world.pose("cup")})
    out = s("cup", _pose([0.5, 0.0, TABLE_TOP + 0.012]))
    assert out[2, 3] - TABLE_TOP == pytest.approx(1e-3, abs=2e-5)
    np.testing.assert_allclose(out[:2, 3], [0.5, 0.0], atol=1e-12)
