"""A GraphPlanner for albert's right arm with self-collision checks (shared by graph tests)."""

from __future__ import annotations

from pbd.planning import FrameResolver, GraphPlanner
from pbd.planning._examples import _arm_free
from pbd.world import CollisionWorld


def arm_planner(albert, static=None, **kw):
    """``(robot, resolver, planner)``: right arm, TCP tip, static frame poses ``static``; the
    budgets default to 5 goals, 2 s goal sampling, 10 s per segment, 40 s in all (``kw``
    overrides them and adds any other :class:`GraphPlanner` option)."""
    robot, kin = albert
    resolver = FrameResolver(kin, static or {})
    world = CollisionWorld()
    world.add_robot({n: s for n, s in robot.link_shapes.items() if s}, robot.adjacent_pairs)
    options = {"max_goals": 5, "goal_time": 2.0, "segment_time": 10.0, "time_limit": 40.0, **kw}
    planner = GraphPlanner(
        resolver,
        robot.joint_names,
        "right",
        "right/tcp",
        robot.lower,
        robot.upper,
        collision_free=lambda q: _arm_free(robot, resolver, world, q),
        **options,
    )
    return robot, resolver, planner
