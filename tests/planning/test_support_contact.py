"""Support contacts of carried objects: a pocket floor is one, a pocket wall is not (pbd issue 6).

The crate's floor and walls are one instance, so the rules of :class:`SceneCollision` cannot be
per instance pair: a shallow overlap counts as a support contact only if lifting the carried
object by ``contact_depth`` along world +z resolves it, and a carried object keeps
``carry_clearance`` from instances beside it (measured with it lifted likewise).
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from pbd.constraints import GraspQualityConstraint
from pbd.planning import FrameResolver, PlanContext, free_start
from pbd.planning._mapping import GraspEvent
from pbd.planning._robot_plan import SceneCollision
from pbd.regions import Hypercube
from pbd.world import load_robot, load_scene

# A crate and the task-A cylinder (radius 30 mm: 20 mm clearance in a 0.1 m pocket) on a table,
# both out of the way of adero's arms at home.
SCENE = {
    "format": "pbd.scene/1",
    "name": "support_contact",
    "robot": {"name": "adero", "base_pose": [0.32, 0.0, 0, 0, 0, 0.0]},
    "objects": {
        "table": {"model": "table", "pose": [0.95, 0.0, 0, 0, 0, 0.0]},
        "crate": {"model": "crate", "on": "table/top", "pose": [0.1, -0.3, 0, 0, 0, 0.0]},
        "cylinder": {"model": "cylinder", "on": "table/top", "pose": [0.1, 0.2, 0, 0, 0, 0.0]},
    },
}
RADIUS = 0.03
POCKET_HALF = 0.05
CARRY_CLEARANCE = 0.003


@pytest.fixture(scope="module")
def crate(tmp_path_factory):
    p = tmp_path_factory.mktemp("scene") / "scene.yaml"
    p.write_text(yaml.safe_dump(SCENE))
    scene = load_scene(p)
    robot = load_robot("adero")
    resolver = FrameResolver(
        robot.kinematics(), scene.frame_tree(), T_w_root=scene.robot.T_world_base
    )
    quality = GraspQualityConstraint(
        id="n2.grasp_quality.cylinder.right",
        frames=("cylinder",),
        region=Hypercube([0.0], [0.0], [1e6]),
        hand="right",
    )
    grasp = GraspEvent("cylinder", "right", "right/palm", "n2", "n5", quality)
    coll = SceneCollision(robot, scene, resolver, [grasp], carry_clearance=CARRY_CLEARANCE)
    q = free_start(robot, robot.home.copy(), coll.checker(PlanContext(resolver, {}, {})), seed=0)
    T_pocket = scene.object_poses()["crate"] @ scene.models["crate"].frames["crate/pocket_2"]
    return coll, resolver, q, T_pocket


def _carried_at(crate, dx, dz):
    """Whether ``q`` is free with the cylinder carried at the pocket centre shifted by ``dx``
    along the crate's x axis and ``dz`` up (m), and the cylinder's signed distance to the crate."""
    coll, resolver, q, T_pocket = crate
    T_c = T_pocket.copy()
    T_c[:3, 3] += dx * T_pocket[:3, 0]
    T_c[2, 3] += dz
    T_palm = resolver.poses(["right/palm"], q[None])[0, 0]
    ctx = PlanContext(resolver, {"cylinder": ("right/palm", np.linalg.inv(T_palm) @ T_c)}, {})
    free = coll.checker(ctx)(q)
    return free, coll.world.distance("cylinder", "crate").distance


def test_a_carried_object_may_sink_a_little_into_a_pocket_floor(crate):
    free, d = _carried_at(crate, 0.0, -0.0025)
    assert d == pytest.approx(-0.0025, abs=1e-4)
    assert free
    free, d = _carried_at(crate, 0.0, -0.0075)  # deeper than contact_depth: through the floor
    assert d < -crate[0].contact_depth
    assert not free


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_carried_object_may_not_graze_a_pocket_wall(crate, side):
    # 5 cm above the floor, 2.5 mm into a wall: shallower than contact_depth, but sideways.
    dx = side * (POCKET_HALF - RADIUS + 0.0025)
    free, d = _carried_at(crate, dx, 0.05)
    assert d == pytest.approx(-0.0025, abs=1e-4)
    assert d > -crate[0].contact_depth  # the depth rule alone would let it pass
    assert not free
    # Standing on the floor and grazing the wall: the lift frees the floor, not the wall.
    free, _ = _carried_at(crate, dx, -0.001)
    assert not free
    # Clear of the wall again (by more than carry_clearance).
    free, d = _carried_at(crate, side * (POCKET_HALF - RADIUS - 0.005), 0.05)
    assert d > 0 and free


@pytest.mark.parametrize("gap, ok", [(0.001, False), (0.002, False), (0.004, True), (0.01, True)])
def test_a_carried_object_keeps_carry_clearance_from_a_wall_not_from_the_floor(crate, gap, ok):
    dx = POCKET_HALF - RADIUS - gap
    free, d = _carried_at(crate, dx, 0.05)  # beside the wall, 5 cm above the floor
    assert d == pytest.approx(gap, abs=1e-4)
    assert free == ok
    # Standing on the floor (up to contact_depth deep) or just above it is no nearness.
    for dz in (0.001, 0.0, -0.0025):
        free, _ = _carried_at(crate, dx, dz)
        assert free == ok, dz


def test_the_support_check_leaves_the_poses_and_works_unattached(crate):
    coll, _, _, T_pocket = crate
    # Poses set directly (the plan check's way, nothing attached in the collision world), the
    # carried object named second or first.
    T_c = T_pocket.copy()
    T_c[2, 3] -= 0.0025
    coll._ctx = None
    for obj in list(coll.world.attached()):
        coll.world.detach(obj)
    coll.world.set_poses({"cylinder": T_c})
    T_crate = coll.world.pose("crate")
    pairs = [("crate", "cylinder"), ("cylinder", "crate")]
    assert coll._unexpected(pairs, {"cylinder"}) == []
    np.testing.assert_array_equal(coll.world.pose("crate"), T_crate)
    np.testing.assert_array_equal(coll.world.pose("cylinder"), T_c)
    T_c[:3, 3] += (POCKET_HALF - RADIUS + 0.0025) * T_pocket[:3, 1]
    T_c[2, 3] += 0.05
    coll.world.set_poses({"cylinder": T_c})
    assert coll._unexpected(pairs, {"cylinder"}) == pairs
    # Not carried: resting objects' contacts never count.
    assert coll._unexpected(pairs, set()) == []
