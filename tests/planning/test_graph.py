"""Sequential planning of a linear strategy graph with backtracking."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from _planner_helpers import arm_planner

from pbd.constraints import OrientationConstraint, PositionConstraint
from pbd.graph import Arc, Node, StrategyGraph
from pbd.planning import FrameResolver, GraphPlanner
from pbd.regions import Box

RV = [0.0, np.pi / 2, 0.0]  # TCP approach along world +x


def _pos(cid, center, lo, hi):
    return PositionConstraint(
        id=cid, frames=("right/tcp", "world", "world"), region=Box(center, [0, 0, 0], lo, hi)
    )


def _ori(cid, tol=0.05):
    return OrientationConstraint(
        id=cid,
        frames=("right/tcp", "world", "world"),
        region=Box(RV, [0, 0, 0], [-tol] * 3, [tol] * 3),
    )


def _graph(second_node_extra=()):
    n1 = Node(
        "n1",
        (0.0, 1.0),
        (_pos("n1.pos", [0.85, -0.3, 1.0], [-0.03] * 3, [0.03] * 3), _ori("n1.ori")),
    )
    n2 = Node(
        "n2",
        (2.0, 3.0),
        (
            _pos("n2.pos", [0.85, 0.3, 1.0], [-0.03] * 3, [0.03] * 3),
            _ori("n2.ori"),
            *second_node_extra,
        ),
    )
    # Carry the TCP between the subgoals at 1 m ± 4 cm, keeping its orientation.
    arc = Arc(
        "n1",
        "n2",
        (0.5, 2.0),
        (_pos("a.height", [0.85, 0.0, 1.0], [-0.4, -0.7, -0.04], [0.4, 0.7, 0.04]), _ori("a.ori")),
    )
    return StrategyGraph("carry", (n1, n2), (arc,))


def _planner(albert, **kw):
    return arm_planner(albert, **kw)


def test_linear_graph_is_planned_to_the_end(albert):
    robot, resolver, planner = _planner(albert)
    g = _graph()
    res = planner.plan(g, robot.home, rng=0)
    assert res.success, res.reason
    assert res.reason == "solved" and res.progress == 1 and res.order == ("n1", "n2")
    assert [s.to_node for s in res.segments] == ["n1", "n2"]
    np.testing.assert_allclose(res.path[0], robot.home)
    # The end of each segment obeys its node; the second segment obeys the arc throughout.
    for seg, node in zip(res.segments, g.nodes, strict=True):
        P = resolver.poses(["right/tcp"], seg.path[-1:])[0, 0]
        c = np.array(node.constraints[0].region.center)
        assert np.all(np.abs(P[:3, 3] - c) <= 0.03 + 1e-4)
    Z = resolver.poses(["right/tcp"], res.segments[1].path)[:, 0, 2, 3]
    assert np.all(np.abs(Z - 1.0) <= 0.04 + 1e-4)
    assert res.statistics["n2.pos"].success >= 1
    # The trace: per node a goal round, then the segment attempt that solved it.
    ev = [(e.node, e.kind, e.detail) for e in res.events]
    assert ev[-2:] == [("n2", "goals", ""), ("n2", "segment", "solved")]
    assert ("n1", "segment", "solved") in ev
    times = [e.time for e in res.events]
    assert times == sorted(times) and times[-1] <= res.planning_time
    assert all(0.0 <= e.duration <= e.time for e in res.events)
    assert all(e.count > 0 and e.sampled > 0 for e in res.events if e.kind == "goals")


def test_inconsistent_node_reports_progress_and_reason(albert):
    robot, _, planner = _planner(albert, max_segment_attempts=1)
    far = _pos("n2.far", [0.0, 0.9, 1.7], [-0.02] * 3, [0.02] * 3)
    res = planner.plan(_graph((far,)), robot.home, rng=0)
    assert not res.success
    assert res.progress == 0
    assert res.reason in ("inconsistent_constraints", "empty_goal_set")
    assert res.statistics["n2.far"].failure + res.statistics["n2.pos"].failure > 0
    assert [s.to_node for s in res.segments] == ["n1"]


def test_constraints_needing_a_simulator_give_a_result(albert):
    from pbd.constraints import ForceConstraint

    robot, _, planner = _planner(albert)
    force = ForceConstraint(
        id="n2.force",
        frames=("right/tcp", "world", "world"),
        region=Box([0, 0, 0], [0, 0, 0], [-1.0] * 3, [1.0] * 3),
    )
    res = planner.plan(_graph((force,)), robot.home, rng=0)
    assert not res.success and res.reason == "unsupported_constraints" and res.progress == -1


def _two_arm_planner(robot, resolver, **kw):
    """A planner of adero's two arms with small goal and time budgets."""
    return GraphPlanner(
        resolver,
        robot.joint_names,
        ("left", "right"),
        ("left/tcp", "right/tcp"),
        robot.lower,
        robot.upper,
        max_goals=3,
        goal_time=2.0,
        time_limit=20.0,
        **kw,
    )


def test_two_arms_reach_their_regions_in_one_node():
    from pbd.world import load_robot

    robot = load_robot("adero")
    resolver = FrameResolver(robot.kinematics())

    def box(cid, frame, center):
        return PositionConstraint(
            id=cid,
            frames=(frame, "world", "world"),
            region=Box(center, [0, 0, 0], [-0.03] * 3, [0.03] * 3),
        )

    node = Node(
        "both",
        (1.0, 2.0),
        (
            box("left.pos", "left/tcp", [0.6, 0.35, 1.05]),
            box("right.pos", "right/tcp", [0.6, -0.35, 1.05]),
        ),
    )
    g = StrategyGraph(
        "two_arms", (Node("start", (0.0, 0.0)), node), (Arc("start", "both", (0.5, 2.0)),)
    )
    planner = _two_arm_planner(robot, resolver)
    res = planner.plan(g, robot.home, rng=1)
    assert res.success, res.reason
    P = resolver.poses(["left/tcp", "right/tcp"], res.path[-1:])[0]
    np.testing.assert_allclose(P[0, :3, 3], [0.6, 0.35, 1.05], atol=0.03 + 1e-4)
    np.testing.assert_allclose(P[1, :3, 3], [0.6, -0.35, 1.05], atol=0.03 + 1e-4)
    # Both arms moved; the hands stayed.
    for side in ("left", "right"):
        arm = list(robot.arms[side])
        assert np.abs(res.path[-1, arm] - robot.home[arm]).max() > 1e-3
    hands = [i for s in ("left", "right") for i in robot.hands[s]]
    np.testing.assert_allclose(res.path[:, hands], robot.home[hands][None].repeat(len(res.path), 0))


def test_an_arm_that_keeps_its_joints_in_all_goals_stays_out_of_the_segment(monkeypatch):
    # The left TCP's box holds at the start, so goal sampling holds the left arm; with
    # hold_still the segment plans the right arm's joints only and the left keeps its joints
    # along the whole path (pour-in: the hand holding the cup while the other pours).
    import pbd.planning._graph as graph_mod
    from pbd.world import load_robot

    robot = load_robot("adero")
    resolver = FrameResolver(robot.kinematics())
    p_left = resolver.poses(["left/tcp"], robot.home[None])[0, 0, :3, 3]
    node = Node(
        "right_moves",
        (1.0, 2.0),
        (
            PositionConstraint(
                id="left.pos",
                frames=("left/tcp", "world", "world"),
                region=Box(p_left, [0, 0, 0], [-0.02] * 3, [0.02] * 3),
            ),
            PositionConstraint(
                id="right.pos",
                frames=("right/tcp", "world", "world"),
                region=Box([0.6, -0.35, 1.05], [0, 0, 0], [-0.03] * 3, [0.03] * 3),
            ),
        ),
    )
    g = StrategyGraph(
        "one_arm", (Node("start", (0.0, 0.0)), node), (Arc("start", "right_moves", (0.5, 2.0)),)
    )
    joints = []
    original = graph_mod.GraphPlanner._segment

    def spy(self, arc, q0, goals, *a, **kw):
        joints.append(kw.get("joints", a[-1] if a else None))
        return original(self, arc, q0, goals, *a, **kw)

    monkeypatch.setattr(graph_mod.GraphPlanner, "_segment", spy)
    left, right = list(robot.arms["left"]), list(robot.arms["right"])
    for hold in (True, False):
        joints.clear()
        planner = _two_arm_planner(robot, resolver, hold_still=hold)
        res = planner.plan(g, robot.home, rng=1)
        assert res.success, res.reason
        planned = set(np.asarray(joints[-1]).tolist())
        assert set(right) <= planned
        assert planned.isdisjoint(left) == hold
        assert np.array_equal(res.path[-1, left], robot.home[left])
        if hold:
            assert np.array_equal(
                res.path[:, left], np.repeat(robot.home[left][None], len(res.path), 0)
            )


def test_first_arc_constraints_violated_at_the_start_are_relaxed(albert):
    robot, resolver, planner = _planner(albert)
    g = _graph()
    # The home TCP is at z = 1.088 m, outside this first-arc band: the band cannot hold on the
    # way out of the start, so it is left out of that segment and reported.
    band = _pos("s.band", [0.85, 0.0, 1.0], [-0.4, -0.7, -0.04], [0.4, 0.7, 0.04])
    src = Node("s", (0.0, 0.0))
    g = StrategyGraph(
        "carry_from_start", (src, *g.nodes), (Arc("s", "n1", (0.5, 2.0), (band,)), *g.arcs)
    )
    res = planner.plan(g, robot.home, rng=0)
    assert res.success, res.reason
    assert res.relaxed == ("s.band",)
    # The goal of n1 still obeys the band (a goal must obey its incoming arc).
    z = resolver.poses(["right/tcp"], res.segments[1].path[-1:])[0, 0, 2, 3]
    assert abs(z - 1.0) <= 0.04 + 1e-4


def test_goals_obey_the_outgoing_arc_on_start_frames_frozen_there(albert, monkeypatch):
    # The arc n1 -> n2 keeps where the TCP was at n1 (start frame ``start@n1/right/tcp``,
    # frozen when n1 is reached) in the lower half of n1's box. At n1 the start frame is the
    # live TCP, so every goal sampled for n1 must already be in that half; otherwise the n2
    # segment would start outside its arc ("invalid_start").
    import pbd.planning._graph as graph_mod

    start = "start@n1/right/tcp"
    low = PositionConstraint(
        id="a.start_low",
        frames=(start, "world", "world"),
        region=Box([0.85, -0.3, 0.985], [0, 0, 0], [-0.03, -0.03, -0.015], [0.03, 0.03, 0.015]),
    )
    g = _graph()
    arc = g.arcs[0]
    g = StrategyGraph(g.name, g.nodes, (replace(arc, constraints=(*arc.constraints, low)),))
    robot, resolver, planner = _planner(albert, start_frames={start: ("n1", "right/tcp")})
    sampled = []
    original = graph_mod.GoalSampler.sample

    def spy(self, q, rng, **kw):
        gs = original(self, q, rng, **kw)
        sampled.append((self.node.ids, gs.goals))
        return gs

    monkeypatch.setattr(graph_mod.GoalSampler, "sample", spy)
    res = planner.plan(g, robot.home, rng=0)
    assert res.success, res.reason
    n1_goals = np.concatenate([G for ids, G in sampled if "n1.pos" in ids])
    assert n1_goals.shape[0] >= 1
    z = resolver.poses(["right/tcp"], n1_goals)[:, 0, 2, 3]
    assert np.all(z <= 1.0 + 1e-3)


def test_the_segment_planner_gets_the_nearest_goals_first(albert, monkeypatch):
    # Goal sampling returns the goals in the order it found them (IK seeded from random
    # configurations finds far branches); with nearest_goals_first each segment receives them
    # sorted by joint distance from its start, so its straight tries go to the nearest.
    import pbd.planning._graph as graph_mod

    handed = []
    original = graph_mod.GraphPlanner._segment

    def spy(self, arc, q0, goals, *a, **kw):
        handed.append((q0.copy(), goals.copy()))
        return original(self, arc, q0, goals, *a, **kw)

    monkeypatch.setattr(graph_mod.GraphPlanner, "_segment", spy)
    for near in (True, False):
        handed.clear()
        # (no re-solved goals put first: GoalSampler.aligned, tested below)
        robot, _, planner = _planner(albert, nearest_goals_first=near, align_goals=0)
        res = planner.plan(_graph(), robot.home, rng=1)
        assert res.success, res.reason
        d = [np.linalg.norm(G - q0[None], axis=1) for q0, G in handed if G.shape[0] > 1]
        assert d
        if near:
            assert all(np.all(np.diff(x) >= 0) for x in d)
        else:
            assert not all(np.all(np.diff(x) >= 0) for x in d)  # sampled order is not sorted


def test_goals_resolved_on_the_start_branch_are_handed_first(albert, monkeypatch):
    # With steer and align_goals, a node's goals reach the segment planner with their
    # re-solved versions on the start's arm branch in front (GoalSampler.aligned), each
    # obeying the node's constraints.
    import pbd.planning._graph as graph_mod

    handed, aligned = [], []
    seg, al = graph_mod.GraphPlanner._segment, graph_mod.GoalSampler.aligned

    def spy_segment(self, arc, q0, goals, *a, **kw):
        handed.append((q0.copy(), goals.copy()))
        return seg(self, arc, q0, goals, *a, **kw)

    def spy_aligned(self, q0, goals, *a, **kw):
        out = al(self, q0, goals, *a, **kw)
        aligned.append((q0.copy(), goals.copy(), out.copy(), self.node))
        return out

    monkeypatch.setattr(graph_mod.GraphPlanner, "_segment", spy_segment)
    monkeypatch.setattr(graph_mod.GoalSampler, "aligned", spy_aligned)
    robot, _, planner = _planner(albert, align_goals=2, nearest_goals_first=True)
    res = planner.plan(_graph(), robot.home, rng=1)
    assert res.success, res.reason
    assert aligned and len(aligned) == len(handed)
    for (q0, sampled, out, node), (q0s, goals) in zip(aligned, handed, strict=True):
        np.testing.assert_array_equal(q0, q0s)
        assert out.shape[0] <= 2 and goals.shape[0] == sampled.shape[0] + out.shape[0]
        np.testing.assert_array_equal(goals[: out.shape[0]], out)
        np.testing.assert_array_equal(goals[out.shape[0] :], sampled)
        if out.shape[0]:
            assert node.satisfied(out, planner.tol).all()
    # (the home start's branch differs from the goals' at both nodes of this graph)
    assert all(a[2].shape[0] >= 1 for a in aligned)


def test_min_goals_after_is_a_fraction(albert):
    with pytest.raises(ValueError, match="min_goals_after"):
        _planner(albert, min_goals_after=1.5)


@pytest.mark.parametrize("radius", [0.0, 0.4])
def test_backtracking_drops_goals_near_the_abandoned_one(albert, monkeypatch, radius):
    # Every segment into n2 fails, so the search backtracks to n1 and plans to its next goal.
    # With branch_radius, the goals left at n1 within that joint distance of the goal just
    # abandoned are not tried: neighbours on the same arm branch lead nowhere either.
    import pbd.planning._graph as graph_mod
    from pbd.planning._cbirrt import PlannerResult

    n1_calls, reached = [], []
    seg = graph_mod.GraphPlanner._segment

    def spy(self, arc, q0, goals, *a, **kw):
        if arc.m:  # the arc into n2 (the first segment, from home, has no constraints)
            return PlannerResult(False, np.zeros((0, q0.size)), 0.0, "timeout", "cbirrt")
        n1_calls.append((list(reached), goals.copy()))
        res = seg(self, arc, q0, goals, *a, **kw)
        if res.success:
            reached.append(goals[res.goal_index if res.goal_index >= 0 else 0])
        return res

    monkeypatch.setattr(graph_mod.GraphPlanner, "_segment", spy)
    robot, _, planner = _planner(
        albert, max_goals=8, max_segment_attempts=1, branch_radius=radius, time_limit=20.0
    )
    res = planner.plan(_graph(), robot.home, rng=3)
    assert not res.success and res.progress == 0
    assert len(reached) >= 2
    # Every goal handed at n1 after a backtrack against the goals abandoned there before
    # (n1 has the robot's start before it, so they stay abandoned; fresh samples included).
    near = [
        np.abs(G[:, None] - np.stack(before)[None]).max(axis=2).min()
        for before, G in n1_calls
        if before and G.shape[0]
    ]
    assert len(near) >= 2
    # The trace shows each failed attempt into n2 and the backtrack after it.
    into_n2 = [e for e in res.events if e.node == "n2" and e.kind == "segment"]
    assert len(into_n2) >= 2 and all(e.detail == "timeout" for e in into_n2)
    backs = [e for e in res.events if e.kind == "backtrack"]
    assert len(backs) >= len(reached) - 1 and all(e.node == "n2" for e in backs)
    if radius:
        assert min(near) > radius
    else:
        assert min(near) <= 0.4  # the control: neighbours are tried without the radius


def test_branch_lookahead_hands_the_goals_whose_branch_goes_furthest(albert, monkeypatch):
    # With branch_lookahead, the first node's goals are scored by how many later nodes their
    # arm branch reaches straight (then by joint-limit margin) and handed best first. A
    # branch whose joint cannot turn as the carry needs (the arm's first joint pinned)
    # scores 0.
    import pbd.planning._graph as graph_mod

    scored, handed = [], []
    score_fn, seg = graph_mod.GraphPlanner._branch_scores, graph_mod.GraphPlanner._segment

    def spy_scores(self, *args):
        out = score_fn(self, *args)
        scored.append((args, out.copy()))
        return out

    def spy_segment(self, arc, q0, goals, *a, **kw):
        handed.append(goals.copy())
        return seg(self, arc, q0, goals, *a, **kw)

    monkeypatch.setattr(graph_mod.GraphPlanner, "_branch_scores", spy_scores)
    monkeypatch.setattr(graph_mod.GraphPlanner, "_segment", spy_segment)
    robot, _, planner = _planner(albert, branch_lookahead=1, max_goals=8)
    res = planner.plan(_graph(), robot.home, rng=0)
    assert res.success, res.reason
    assert len(scored) == 1  # at the first constrained node only
    args, score = scored[0]
    goals = args[5]
    assert goals.shape[0] >= 2
    assert 1 < score.max() < 2  # n2's pose reached on some branch (+ margin / 4)
    # The segment into n1 gets the goals best first.
    first = next(G for G in handed if G.shape[0] > 1)
    np.testing.assert_array_equal(first, goals[np.argsort(-score, kind="stable")])
    # Pin the joint that turns the arm towards n2 at the first goal's value: no branch of
    # that goal reaches n2 any more.
    j = robot.arms["right"][0]
    k = int(np.argmax(score))
    planner.lower = planner.lower.copy()
    planner.upper = planner.upper.copy()
    planner.lower[j], planner.upper[j] = goals[k, j] - 1e-3, goals[k, j] + 1e-3
    assert score_fn(planner, *args[:-1], np.random.default_rng(0))[k] == 0


def test_quick_goals_then_a_full_round_when_they_fail(albert, monkeypatch):
    # quick_goals: each node first samples that many goals and gives its segment quick_time;
    # a segment that fails then gets a full goal round (max_goals) and segment_time.
    import pbd.planning._graph as graph_mod
    from pbd.planning._cbirrt import PlannerResult

    asked, budgets = [], []
    sample, seg = graph_mod.GoalSampler.sample, graph_mod.GraphPlanner._segment

    def spy_sample(self, q0, rng, **kw):
        asked.append(kw["max_goals"])
        return sample(self, q0, rng, **kw)

    def spy_segment(self, arc, q0, goals, time_limit, *a, **kw):
        budgets.append((bool(arc.m), time_limit))
        if arc.m and time_limit <= 0.5 + 1e-9:  # the quick try into n2 fails
            return PlannerResult(False, np.zeros((0, q0.size)), 0.0, "timeout", "cbirrt")
        return seg(self, arc, q0, goals, time_limit, *a, **kw)

    monkeypatch.setattr(graph_mod.GoalSampler, "sample", spy_sample)
    monkeypatch.setattr(graph_mod.GraphPlanner, "_segment", spy_segment)
    robot, _, planner = _planner(albert, quick_goals=2, quick_time=0.5, max_goals=6)
    res = planner.plan(_graph(), robot.home, rng=0)
    assert res.success, res.reason
    assert asked == [2, 2, 6]  # n1 quick (solved), n2 quick (failed), n2 full
    assert [b for _, b in budgets] == [0.5, 0.5, 10.0]
