"""Graph planning with grasps: attached objects and the place lookahead (§5.2.1, §3.4.2)."""

from __future__ import annotations

import numpy as np
from _planner_helpers import arm_planner

from pbd.constraints import GraspQualityConstraint, OrientationConstraint, PositionConstraint
from pbd.graph import Arc, Node, StrategyGraph
from pbd.planning import FrameResolver, GoalSampler, GraphPlanner, GraspEvent
from pbd.regions import Box, Hypercube
from pbd.spatial import invert_transform, transform_from_pose

RV = [0.0, np.pi / 2, 0.0]  # TCP approach along world +x (as in test_graph.py)
TOL = 1e-4
#: The box at rest and its top frame (5 cm above its origin); identity orientations.
T_BOX = transform_from_pose([0.85, -0.3, 0.9, 0, 0, 0])
T_TOP = transform_from_pose([0.85, -0.3, 0.95, 0, 0, 0])
STATIC = {"box": T_BOX, "box/top": T_TOP}


def _pos(cid, body, ref, center, half):
    half = np.broadcast_to(np.asarray(half, dtype=np.float64), (3,))
    return PositionConstraint(
        id=cid, frames=(body, ref, ref), region=Box(list(center), [0, 0, 0], -half, half)
    )


def _ori(cid, tol=0.05):
    return OrientationConstraint(
        id=cid,
        frames=("right/tcp", "world", "world"),
        region=Box(RV, [0, 0, 0], [-tol] * 3, [tol] * 3),
    )


def _grasp(pick="pick", place="place"):
    quality = GraspQualityConstraint(
        id=f"{pick}.grasp_quality.box.right",
        frames=("box",),
        region=Hypercube([0.0], [0.0], [1e6]),
        hand="right",
    )
    return GraspEvent("box", "right", "right/tcp", pick, place, quality)


def _planner(albert, **kw):
    robot, _, planner = arm_planner(albert, STATIC, **{"grasps": [_grasp()], **kw})
    return robot, robot.kinematics(), planner


def _pick():
    # The TCP 10 cm above the box at rest (±2 cm), approaching along world +x.
    return Node(
        "pick",
        (0.0, 1.0),
        (_pos("pick.pos", "right/tcp", "box", [0.0, 0.0, 0.1], 0.02), _ori("pick.ori")),
    )


def _carry_graph():
    """pick -> place (the *box* at y = +0.3 m) -> retreat (TCP relative to the box's top)."""
    place = Node(
        "place",
        (2.0, 3.0),
        (_pos("place.box", "box", "world", [0.85, 0.3, 0.9], 0.03), _ori("place.ori")),
    )
    # 10 cm behind and 10 cm above the top of the box wherever it was put.
    retreat = Node(
        "retreat",
        (4.0, 5.0),
        (_pos("retreat.pos", "right/tcp", "box/top", [-0.1, 0.0, 0.1], 0.02), _ori("retreat.ori")),
    )
    # Carry the box at 0.9 m ± 5 cm.
    carry = Arc(
        "pick",
        "place",
        (1.0, 2.0),
        (_pos("carry.height", "box", "world", [0.85, 0.0, 0.9], [0.5, 0.8, 0.05]),),
    )
    return StrategyGraph(
        "pick_place",
        (_pick(), place, retreat),
        (carry, Arc("place", "retreat", (3.0, 4.0))),
    )


def _inside(p, center, half, tol=TOL):
    return bool(np.all(np.abs(np.asarray(p) - np.asarray(center)) <= np.asarray(half) + tol))


def test_a_picked_object_follows_the_hand_and_stays_where_it_was_put(albert):
    robot, kin, planner = _planner(albert)
    res = planner.plan(_carry_graph(), robot.home, rng=0)
    assert res.success, res.reason
    assert [s.to_node for s in res.segments] == ["pick", "place", "retreat"]
    q_pick, q_place, q_end = (s.path[-1] for s in res.segments)
    bare = FrameResolver(kin)
    tcp = lambda Q: bare.poses(["right/tcp"], np.atleast_2d(Q))[:, 0]  # noqa: E731
    # Picked: the box is fixed to the TCP from where the pick node was reached.
    T_tcp_box = invert_transform(tcp(q_pick)[0]) @ T_BOX
    assert _inside(T_BOX[:3, 3] - tcp(q_pick)[0, :3, 3], [0.0, 0.0, -0.1], 0.02)
    held = FrameResolver(kin, STATIC, {"box": ("right/tcp", T_tcp_box)})
    carry = res.segments[1].path
    B = held.poses(["box"], carry)[:, 0]
    np.testing.assert_allclose(B[0], T_BOX, atol=1e-9)
    # Carried: the box obeys the carry arc along the whole path and the place node at its end,
    # which the box at rest (y = -0.3 m) never could.
    assert np.all(np.abs(B[:, 2, 3] - 0.9) <= 0.05 + TOL)
    assert _inside(B[-1, :3, 3], [0.85, 0.3, 0.9], 0.03)
    # ... and its top frame moved with it.
    np.testing.assert_allclose(
        held.poses(["box/top"], q_place[None])[0, 0],
        B[-1] @ invert_transform(T_BOX) @ T_TOP,
        atol=1e-9,
    )
    # Placed: the retreat goal is relative to the box's top where it was put, not at rest.
    T_put = B[-1]
    T_top_put = T_put @ invert_transform(T_BOX) @ T_TOP
    p = tcp(q_end)[0, :3, 3]
    assert _inside(
        invert_transform(T_top_put)[:3, :3] @ (p - T_top_put[:3, 3]), [-0.1, 0, 0.1], 0.02
    )
    assert not _inside(p - T_TOP[:3, 3], [-0.1, 0, 0.1], 0.02)
    # The retreat moved the hand away from the box (released, it did not follow).
    assert np.linalg.norm(tcp(q_end)[0, :3, 3] - tcp(q_place)[0, :3, 3]) > 0.05


#: The lookahead graph: the box may be put anywhere in a large world box; after the release
#: the TCP must be 13 cm above the box (±1 cm: 3 cm higher than it held it) and in a small
#: world box that covers only a small part (some 10-20 %) of the place region.
PLACE_REGION = ([0.8, 0.05, 0.9], [0.15, 0.4, 0.1])
LIFT = ([0.0, 0.0, 0.13], 0.01)
WORLD_BOX = ([0.85, 0.3, 1.03], 0.08)


def _lookahead_graph():
    place = Node(
        "place",
        (2.0, 3.0),
        (_pos("place.box", "box", "world", *PLACE_REGION), _ori("place.ori")),
    )
    lift = Node(
        "retreat",
        (4.0, 5.0),
        (
            _pos("retreat.box", "right/tcp", "box", *LIFT),
            _pos("retreat.world", "right/tcp", "world", *WORLD_BOX),
            _ori("retreat.ori"),
        ),
    )
    return StrategyGraph(
        "pick_place_lift",
        (_pick(), place, lift),
        (Arc("pick", "place", (1.0, 2.0)), Arc("place", "retreat", (3.0, 4.0))),
    )


def test_the_place_lookahead_keeps_the_goals_that_leave_room_for_the_next_node(albert, monkeypatch):
    events: list[tuple] = []
    sample, feasibility, segment = (
        GoalSampler.sample,
        GoalSampler.pose_feasibility,
        GraphPlanner._segment,
    )

    def spy_sample(self, *a, **kw):
        gs = sample(self, *a, **kw)
        events.append(("sample", gs.goals.copy()))
        return gs

    def spy_feasibility(self, q, *a, **kw):
        s = feasibility(self, q, *a, **kw)
        events.append(("score", np.array(q, copy=True), s))
        return s

    def spy_segment(self, arc, q0, goals, *a, **kw):
        r = segment(self, arc, q0, goals, *a, **kw)
        events.append(("segment", np.array(goals, copy=True), r))
        return r

    monkeypatch.setattr(GoalSampler, "sample", spy_sample)
    monkeypatch.setattr(GoalSampler, "pose_feasibility", spy_feasibility)
    monkeypatch.setattr(GraphPlanner, "_segment", spy_segment)

    # (no re-solved goals in front of the kept ones: GoalSampler.aligned)
    robot, kin, planner = _planner(albert, max_goals=20, time_limit=60.0, align_goals=0)
    res = planner.plan(_lookahead_graph(), robot.home, rng=0)
    assert res.success, res.reason
    q_pick, q_place, q_end = (s.path[-1] for s in res.segments)

    # Where the box was put (attached at the pick, carried to the place goal) ...
    bare = FrameResolver(kin)
    T_tcp_box = invert_transform(bare.poses(["right/tcp"], q_pick[None])[0, 0]) @ T_BOX
    held = FrameResolver(kin, STATIC, {"box": ("right/tcp", T_tcp_box)})
    T_put = held.poses(["box"], q_place[None])[0, 0]
    assert _inside(T_put[:3, 3], *PLACE_REGION)
    # ... is one from which the hand reaches both retreat regions: the final configuration
    # obeys them, the one relative to the box at where it was put.
    p = bare.poses(["right/tcp"], q_end[None])[0, 0, :3, 3]
    assert _inside(invert_transform(T_put)[:3, :3] @ (p - T_put[:3, 3]), *LIFT)
    assert _inside(p, *WORLD_BOX)

    # The lookahead: each run of scores follows the place node's goal sampling (which follows
    # the segment that reached the pick) and scores its goals in order until
    # ``lookahead_keep`` of them score 0 (else all of them); the next segment is planned to
    # the min-score goals among those scored only.
    keep = planner.lookahead_keep
    batches = []
    for i, ev in enumerate(events):
        if ev[0] != "score" or events[i - 1][0] == "score":
            continue
        assert events[i - 1][0] == "sample"
        goals = events[i - 1][1]
        run = []
        for e in events[i:]:
            if e[0] != "score":
                break
            run.append(e)
        scores = np.array([e[2] for e in run])
        assert len(run) == len(goals) or np.count_nonzero(scores == 0) == keep
        for k, e in enumerate(run):
            np.testing.assert_array_equal(e[1], goals[k])
        after = events[i + len(run)]
        assert after[0] == "segment"
        # (nearest first: the same goals, sorted by distance from the segment's start)
        kept, got = goals[: len(run)][scores == scores.min()], after[1]
        assert got.shape == kept.shape
        np.testing.assert_array_equal(got[np.lexsort(got.T)], kept[np.lexsort(kept.T)])
        # The configuration the pick was reached at: the goal of the last successful segment.
        reached = [e for e in events[:i] if e[0] == "segment" and e[2].success]
        batches.append(
            (reached[-1][1][max(reached[-1][2].goal_index, 0)], goals[: len(run)], scores)
        )
    assert batches
    # The place goal reached comes from the batch sampled after the final pick.
    np.testing.assert_allclose(batches[-1][0], q_pick, atol=1e-12)
    # The scores are those of the box where each goal puts it (attached at that pick): with
    # the LIFT region's world half-extent ``ext`` about its centre ``c``, a goal scoring 0 has
    # its LIFT region meet the world box (up to its bounding box), one scoring >= 1 does not
    # have its LIFT region inside the world box.
    for q_at_pick, goals, scores in batches:
        T_tcp_box = invert_transform(bare.poses(["right/tcp"], q_at_pick[None])[0, 0]) @ T_BOX
        held = FrameResolver(kin, STATIC, {"box": ("right/tcp", T_tcp_box)})
        for T, s in zip(held.poses(["box"], goals)[:, 0], scores, strict=True):
            c = T[:3, 3] + T[:3, :3] @ np.array(LIFT[0])
            ext = LIFT[1] * np.abs(T[:3, :3]).sum(axis=1)
            d = np.abs(c - WORLD_BOX[0])
            if s == 0:
                assert np.all(d <= WORLD_BOX[1] + ext + 1e-3), (d, ext)
            else:
                assert not np.all(d <= WORLD_BOX[1] - ext - 1e-3), (d, ext)
    every = np.concatenate([b[2] for b in batches])
    # Most place goals leave no room for the hand, and the lookahead dropped them; the goal
    # reached obeyed the lookahead (score 0).
    assert np.mean(every > 0) > 0.5
    assert any(b[2].min() == 0 and b[2].max() > 0 for b in batches)
    scored = [(e[1], e[2]) for e in events if e[0] == "score"]
    dist = [np.abs(q - q_place).max() for q, _ in scored]
    assert min(dist) <= 1e-9 and scored[int(np.argmin(dist))][1] == 0


def _grip_graph():
    """pick (TCP 10 cm above the box, ±2 cm) -> place, where the TCP must be within 5 mm of
    10 cm above the box: a constraint on the grasp itself, fixed once the box is attached."""
    place = Node(
        "place",
        (2.0, 3.0),
        (
            _pos("place.box", "box", "world", [0.85, 0.3, 0.9], 0.03),
            _pos("place.grip", "right/tcp", "box", [0.0, 0.0, 0.1], 0.005),
            _ori("place.ori"),
        ),
    )
    retreat = Node(
        "retreat",
        (4.0, 5.0),
        (_pos("retreat.pos", "right/tcp", "box/top", [-0.1, 0.0, 0.1], 0.02), _ori("retreat.ori")),
    )
    return StrategyGraph(
        "pick_place_grip",
        (_pick(), place, retreat),
        (Arc("pick", "place", (1.0, 2.0)), Arc("place", "retreat", (3.0, 4.0))),
    )


def test_later_constraints_on_the_grasp_hold_at_the_pick(albert):
    # place.grip relates only the TCP (the grasping frame) and the box: attached, its value
    # is the one the pick goal gives it, so the pick's goals must obey it. place.box (box
    # relative to the world) and the retreat (after the release) are not such constraints.
    robot, kin, planner = _planner(albert, grasp_invariants=True)
    g = _grip_graph()
    order = g.topological_order()
    nodes = [g.node(n) for n in order]
    arcs = [None] + [
        next(a for a in g.arcs if a.from_node == order[i - 1] and a.to_node == order[i])
        for i in range(1, len(order))
    ]
    inv = planner._grasp_invariants(order, nodes, arcs)
    assert {k: [c.id for c in v] for k, v in inv.items()} == {0: ["place.grip"]}
    res = planner.plan(g, robot.home, rng=0)
    assert res.success, res.reason
    q_pick = res.segments[0].path[-1]
    p = FrameResolver(kin).poses(["right/tcp"], q_pick[None])[0, 0, :3, 3]
    assert _inside(p - T_BOX[:3, 3], [0.0, 0.0, 0.1], 0.005)
