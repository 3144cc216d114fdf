"""Planning learned (human-frame) models: wrist correspondence, resting hands, goal sampling of
many tight regions, failure reasons and reproducible solves (pbd issue 6)."""

from __future__ import annotations

import numpy as np
import pytest

from pbd.constraints import ConstraintSet, OrientationConstraint, PositionConstraint
from pbd.graph import Arc, Frame, Node, StrategyGraph
from pbd.planning import (
    CBiRRT,
    CompiledConstraints,
    ConstrainedProblem,
    FrameResolver,
    GoalSampler,
    GraphPlanner,
    map_to_robot,
    project_newton,
)
from pbd.planning._mapping import REST, rest_phases
from pbd.regions import Box
from pbd.spatial import invert_transform
from pbd.world import POSTURES, HumanHand, load_robot
from pbd.world._robots import GRASP_CENTRE_POSTURE, grasp_centre


@pytest.fixture(scope="module")
def adero():
    return load_robot("adero")


def _box(center, half):
    return Box(center, [0, 0, 0], [-half] * 3, [half] * 3)


def _wpos(cid, frame, center, half=0.02, ref="world"):
    return PositionConstraint(id=cid, frames=(frame, ref, ref), region=_box(center, half))


def _human_frames(*extra):
    return (
        Frame("world", "world"),
        Frame("right", "human"),
        Frame("right/wrist", "human", parent="right"),
        Frame("left", "human"),
        Frame("left/wrist", "human", parent="left"),
        *extra,
    )


@pytest.mark.parametrize("side", ["left", "right"])
def test_human_wrist_frame_shares_the_grasp_centre(adero, side):
    # A human wrist at <side>/human_wrist and the robot hand: the same grasp centre.
    kin = adero.kinematics()
    q = adero.home.copy()
    human = HumanHand(side)
    qh = np.asarray(POSTURES[GRASP_CENTRE_POSTURE])
    for v, name in zip(qh, human.joint_names, strict=True):
        if name in adero.joint_names:
            j = adero.joint_index(name)
            q[j] = np.clip(v, adero.lower[j], adero.upper[j])
    frames = [f"{side}/{f}" for f in ("palm", "thumb.tip", "index.tip", "middle.tip")]
    c_robot = grasp_centre({f: kin.frame_pose(q, f) for f in frames}, side)
    T_w_hw = kin.frame_pose(q, f"{side}/human_wrist")
    hp = human.frame_poses(qh[None], T_w_hw)
    c_human = grasp_centre({f: hp[f][0] for f in frames}, side)
    np.testing.assert_allclose(c_human, c_robot, atol=1e-9)
    # The 1.5x hand: the human wrist sits centimetres towards the fingers and palmar.
    T = invert_transform(kin.frame_pose(q, f"{side}/wrist")) @ T_w_hw
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)
    assert T[0, 3] > 0.02 and T[2, 3] < -0.02
    assert np.sign(T[1, 3]) == (1.0 if side == "right" else -1.0)


def test_robots_without_anthropomorphic_hands_get_no_human_wrist():
    assert "right/human_wrist" not in load_robot("albert").frames
    assert "right/human_wrist" not in load_robot("pr2").frames


def test_human_wrist_constraints_plan_on_the_correspondence_frame(adero):
    start = Frame("start@n1/right/wrist", "start", node="n1", of="right/wrist")
    n1 = Node("n1", (0.0, 1.0), (_wpos("n1.p", "right/wrist", [0.8, -0.2, 1.0]),))
    rel = PositionConstraint(
        id="n2.p",
        frames=("right/wrist", "start@n1/right/wrist", "world"),
        region=_box([0.0, 0.0, 0.1], 0.02),
    )
    n2 = Node("n2", (1.0, 2.0), (rel,))
    g = StrategyGraph(
        "g", (n1, n2), (Arc("n1", "n2", (0.1, 1.0), ()),), frames=_human_frames(start)
    )
    m = map_to_robot(g, adero)
    c1 = m.graph.node("n1").constraints[0]
    c2 = m.graph.node("n2").constraints[0]
    assert c1.frames == ("right/human_wrist", "world", "world")
    assert c2.frames == ("right/human_wrist", "start@n1/right/human_wrist", "world")
    assert c1.id == "n1.p"  # ids stay the model's
    assert dict(m.start_frames) == {"start@n1/right/human_wrist": ("n1", "right/human_wrist")}
    assert m.frame_map["right/wrist"] == "right/human_wrist"
    assert m.sides == ("right",)


def test_robot_declared_wrist_maps_by_name(adero):
    frames = (Frame("world", "world"), Frame("right/wrist", "robot"))
    n1 = Node("n1", (0.0, 1.0), (_wpos("n1.p", "right/wrist", [0.8, -0.2, 1.0]),))
    g = StrategyGraph("g", (n1,), (), frames=frames)
    m = map_to_robot(g, adero)
    assert m.graph.node("n1").constraints[0].frames[0] == "right/wrist"
    assert not m.frame_map


def _rest_graph():
    # The right hand rests at the same place in the arc and at n1, then moves in n1 -> n2;
    # the left hand moves at once (its arc region reaches 30 cm from its goal region).
    rest = [0.45, -0.3, 0.86]
    n0 = Node("n0", (0.0, 0.1), ())
    n1 = Node(
        "n1",
        (1.0, 1.5),
        (
            _wpos("n1.r", "right/wrist", rest),
            _wpos("n1.l", "left/wrist", [0.8, 0.2, 0.8]),
            OrientationConstraint(
                id="n1.r.o", frames=("right/wrist", "world", "world"), region=_box([0, 0, 0], 0.1)
            ),
        ),
    )
    n2 = Node("n2", (2.0, 2.5), (_wpos("n2.r", "right/wrist", [0.8, -0.2, 0.8]),))
    a01 = Arc(
        "n0",
        "n1",
        (0.5, 1.5),
        (
            _wpos("a01.r", "right/wrist", rest),
            PositionConstraint(
                id="a01.l",
                frames=("left/wrist", "world", "world"),
                region=Box([0.65, 0.2, 0.8], [0, 0, 0], [-0.17, -0.02, -0.02], [0.17, 0.02, 0.02]),
            ),
        ),
    )
    a12 = Arc(
        "n1",
        "n2",
        (0.5, 1.5),
        (
            PositionConstraint(
                id="a12.r",
                frames=("right/wrist", "world", "world"),
                region=Box([0.6, -0.25, 0.83], [0, 0, 0], [-0.2, -0.1, -0.05], [0.2, 0.1, 0.05]),
            ),
        ),
    )
    return StrategyGraph("rest", (n0, n1, n2), (a01, a12), frames=_human_frames())


def test_resting_hand_is_detected_and_held(adero):
    g = _rest_graph()
    assert rest_phases(g, ["left", "right"]) == {"left": (), "right": ("n0->n1", "n1")}
    m = map_to_robot(g, adero)
    rest = {d.id for d in m.deferred if d.reason == REST}
    assert rest == {"a01.r", "n1.r", "n1.r.o"}
    planned = {c.id for n in m.graph.nodes for c in n.constraints}
    planned |= {c.id for a in m.graph.arcs for c in a.constraints}
    assert planned == {"n1.l", "n2.r", "a01.l", "a12.r"}


def test_level_with_one_arm_holds_the_other(adero):
    # Only the right hand is constrained: the left arm keeps its start configuration.
    kin = adero.kinematics()
    resolver = FrameResolver(kin)
    q0 = adero.home.copy()
    target = resolver.poses(["right/tcp"], q0[None])[0, 0, :3, 3] + [0.0, 0.0, 0.05]
    node = Node(
        "n1", (0.0, 1.0), (_wpos("n1.r", "right/tcp", target.tolist(), half=0.02, ref="world"),)
    )
    g = StrategyGraph("one_arm", (node,), ())
    planner = GraphPlanner(
        resolver,
        adero.joint_names,
        ["left", "right"],
        ["left/tcp", "right/tcp"],
        adero.lower,
        adero.upper,
        max_goals=3,
        goal_time=2.0,
        time_limit=20.0,
    )
    res = planner.plan(g, q0, rng=0)
    assert res.success
    left = np.array(adero.arms["left"])
    np.testing.assert_array_equal(res.path[:, left], np.repeat(q0[None, left], len(res.path), 0))
    assert np.abs(res.path[:, np.array(adero.arms["right"])] - q0[adero.arms["right"],]).max() > 0


def _albert_planner(albert, **kw):
    robot, kin = albert
    resolver = FrameResolver(kin)
    return resolver, GraphPlanner(
        resolver, robot.joint_names, "right", "right/tcp", robot.lower, robot.upper, **kw
    )


def test_time_limit_inside_the_first_goal_sampling_is_a_timeout(albert):
    robot, _ = albert
    # An unreachable region: a full round would call the goal set empty; a round cut short by
    # the overall limit is no evidence.
    far = Node("n1", (0.0, 1.0), (_wpos("n1.far", "right/tcp", [5.0, 0.0, 1.0]),))
    g = StrategyGraph("far", (far,), ())
    _, short = _albert_planner(albert, goal_time=2.0, time_limit=0.05)
    assert short.plan(g, robot.home, rng=0).reason == "timeout"
    _, full = _albert_planner(albert, goal_time=0.3, time_limit=2.0, goal_rounds=1)
    assert full.plan(g, robot.home, rng=0).reason == "empty_goal_set"


def test_contradictory_regions_are_inconsistent(albert):
    robot, kin = albert
    tcp = FrameResolver(kin).poses(["right/tcp"], robot.home[None])[0, 0, :3, 3]
    # Two reachable boxes 30 cm apart on the same frame: each holds alone, never both.
    a = _wpos("n1.a", "right/tcp", (tcp + [0.0, -0.15, 0.0]).tolist(), half=0.02)
    b = _wpos("n1.b", "right/tcp", (tcp + [0.0, 0.15, 0.0]).tolist(), half=0.02)
    g = StrategyGraph("two", (Node("n1", (0.0, 1.0), (a, b)),), ())
    _, planner = _albert_planner(albert, goal_time=1.0, time_limit=3.0, goal_rounds=1)
    res = planner.plan(g, robot.home, rng=0)
    assert res.reason == "inconsistent_constraints"
    assert res.statistics["n1.a"].failure > 0 and res.statistics["n1.b"].failure > 0


def test_goal_sampler_handles_position_relative_to_the_body_itself(albert):
    # e3 = e1 (deduce's position rule): the sampled body pose obeys the pair it came from.
    robot, kin = albert
    bottle = np.eye(4)
    bottle[:3, 3] = [0.85, -0.1, 0.8]
    resolver = FrameResolver(kin, {"bottle": bottle})
    pos = PositionConstraint(
        id="p.self",
        frames=("right/tcp", "bottle", "right/tcp"),
        region=_box([0.0, 0.0, -0.1], 0.01),
    )
    ori = OrientationConstraint(
        id="o", frames=("right/tcp", "bottle", "bottle"), region=_box([0.0, 1.5, 0.0], 0.05)
    )
    cc = CompiledConstraints(ConstraintSet((pos, ori)), resolver, robot.joint_names)
    sampler = GoalSampler(cc, [], kin, "right", "right/tcp", robot.lower, robot.upper)
    rng = np.random.default_rng(0)
    pair = sampler.pairs["right/tcp"][0]
    for _ in range(5):
        T = sampler._body_pose(pair, robot.home, rng)
        v = np.linalg.inv(T[:3, :3]) @ (T[:3, 3] - bottle[:3, 3])
        assert pos.contains_values(v[None])[0]


def test_newton_with_a_margin_stays_inside_overlapping_regions():
    # Two overlapping boxes on a point in the plane (identity map): the plain projection ends
    # on a boundary, the margin ends inside both.
    boxes = [((0.0, 0.0), (1.0, 1.0)), ((0.9, 0.9), (2.0, 2.0))]

    def residual(q):
        r = []
        for lo, hi in boxes:
            r += [*(q - np.clip(q, lo, hi)), 0.0]
        J = np.zeros((6, 2))
        J[[0, 3], 0] = 1.0
        J[[1, 4], 1] = 1.0
        return np.array(r), J

    q0 = np.array([3.0, -1.0])
    res = project_newton(q0, residual, [-5, -5], [5, 5], tol=1e-6, margin=1e-3, max_iter=50)
    assert res.success
    assert np.all(res.q >= 0.9) and np.all(res.q <= 1.0)


def test_resolving_the_same_problem_object_is_reproducible(albert):
    robot, kin = albert
    resolver = FrameResolver(kin)
    q0 = robot.home.copy()
    tcp = resolver.poses(["right/tcp"], q0[None])[0, 0, :3, 3]
    height = PositionConstraint(
        id="h",
        frames=("right/tcp", "world", "world"),
        region=Box(tcp, [0, 0, 0], [-0.5, -0.5, -0.01], [0.5, 0.5, 0.01]),
    )
    cc = CompiledConstraints(ConstraintSet((height,)), resolver, robot.joint_names)
    sampler = GoalSampler(
        CompiledConstraints(
            ConstraintSet((_wpos("g", "right/tcp", (tcp + [0.0, 0.2, 0.0]).tolist(), 0.01),)),
            resolver,
            robot.joint_names,
        ),
        [cc],
        kin,
        "right",
        "right/tcp",
        robot.lower,
        robot.upper,
    )
    goals = sampler.sample(q0, 0, max_goals=1, time_limit=5.0).goals
    assert goals.shape[0] == 1
    idx = np.array(robot.arms["right"])
    problem = ConstrainedProblem.from_constraints(
        cc, robot.lower, robot.upper, q0, goals, joints=idx, rng=0
    )
    paths = [CBiRRT(problem, epsilon=0.1).solve(10.0, rng=3).path for _ in range(2)]
    assert paths[0].shape[0] > 1
    np.testing.assert_array_equal(paths[0], paths[1])
