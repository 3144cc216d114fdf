"""The planner's scene collision model: the floor, and starting configurations (pbd issue 6)."""

from __future__ import annotations

import numpy as np
import pytest

from pbd.planning import FrameResolver, PlanContext, free_start
from pbd.planning._robot_plan import FLOOR, SceneCollision
from pbd.world import load_robot, load_scene, scene_path


def _setup(scene_name, grasps=()):
    robot = load_robot("adero")
    scene = load_scene(scene_path(scene_name)).sample(np.random.default_rng(0))
    resolver = FrameResolver(
        robot.kinematics(), scene.frame_tree(), T_w_root=scene.robot.T_world_base
    )
    coll = SceneCollision(robot, scene, resolver, grasps)
    return robot, scene, resolver, coll, coll.checker(PlanContext(resolver, {}, {}))


@pytest.fixture(scope="module")
def grasp_setup():
    robot, _, resolver, coll, free = _setup("grasp_pringles_teach")
    return robot, resolver, coll, free


def _arm(robot, side):
    return np.asarray(robot.arms[side], dtype=np.intp)


def test_an_arm_through_the_floor_collides_and_the_robot_base_does_not(grasp_setup):
    robot, resolver, coll, free = grasp_setup
    assert FLOOR in coll.world
    q = free_start(robot, robot.home.copy(), free, seed=0)
    assert free(q)  # the base and torso stand on the floor without colliding with it
    # Random right-arm configurations whose hand reaches below the floor must collide with it.
    rng = np.random.default_rng(1)
    cols = _arm(robot, "right")
    tip = robot.arm_tips["right"]
    below = 0
    for _ in range(300):
        x = q.copy()
        x[cols] = rng.uniform(robot.lower[cols], robot.upper[cols])
        if resolver.poses([tip], x[None])[0, 0][2, 3] > -0.05:
            continue
        below += 1
        P = resolver.poses(coll.links, x[None])[0]
        coll.world.set_poses({n: P[k] for k, n in enumerate(coll.links)})
        pairs = coll.world.colliding_pairs()
        assert any(FLOOR in p for p in pairs), pairs
    assert below >= 3


def test_free_start_keeps_the_hands_at_home_height(grasp_setup):
    robot, resolver, _, free = grasp_setup
    home = robot.home.copy()
    assert not free(home)  # adero's home reaches into the table
    tips = list(robot.arm_tips.values())
    z_home = resolver.poses(tips, home[None])[0][:, 2, 3]
    for seed in range(6):
        q = free_start(robot, home, free, seed=seed)
        assert free(q)
        z = resolver.poses(tips, q[None])[0][:, 2, 3]
        assert np.all(z >= z_home - 0.05 - 1e-9), (seed, z, z_home)


@pytest.fixture(scope="module")
def crate_setup():
    from pbd.constraints import GraspQualityConstraint
    from pbd.planning._mapping import GraspEvent
    from pbd.regions import Hypercube

    quality = GraspQualityConstraint(
        id="n2.grasp_quality.bottle.right",
        frames=("bottle",),
        region=Hypercube([0.0], [0.0], [1e6]),
        hand="right",
    )
    grasp = GraspEvent("bottle", "right", "right/palm", "n2", "n5", quality)
    robot, scene, resolver, coll, free = _setup("bottle_in_crate", [grasp])
    q = free_start(robot, robot.home.copy(), free, seed=0)
    return robot, scene, resolver, coll, q


def test_a_carried_object_may_touch_but_not_pass_through_another(crate_setup):
    robot, scene, resolver, coll, q = crate_setup
    T_palm = resolver.poses(["right/palm"], q[None])[0, 0]
    T_pocket = scene.object_poses()["crate"] @ scene.models["crate"].frames["crate/pocket_2"]
    verdicts = []
    # The bottle, upright, lowered into a pocket onto and then into the crate's bottom plate.
    for dz in np.linspace(0.031, -0.029, 25):  # steps of 2.5 mm, off the 5 mm boundary
        T_b = T_pocket.copy()
        T_b[2, 3] += dz
        ctx = PlanContext(resolver, {"bottle": ("right/palm", np.linalg.inv(T_palm) @ T_b)}, {})
        free = coll.checker(ctx)(q)
        depth = -coll.world.distance("bottle", "crate").distance
        assert free == (depth <= coll.contact_depth + 1e-9), (dz, depth)
        verdicts.append(free)
    assert any(verdicts) and not all(verdicts)


def test_resting_objects_touching_each_other_are_not_collisions(crate_setup):
    robot, scene, resolver, coll, q = crate_setup
    # Not carried: the bottle put 2 cm deep into the crate's bottom is the scene's own business.
    T_b = scene.object_poses()["crate"].copy()
    T_b[2, 3] -= 0.02
    free = coll.checker(PlanContext(resolver, {}, {"bottle": T_b}))
    assert free(q)
    assert coll.world.distance("bottle", "crate").distance < -coll.contact_depth


def test_robot_links_keep_clearance_from_an_object_to_be_grasped(crate_setup):
    robot, scene, resolver, coll, q = crate_setup
    T_palm = resolver.poses(["right/palm"], q[None])[0, 0]
    free = coll.checker(PlanContext(resolver, {}, {}))
    assert free(q)
    link = "right_iiwa_link_4"
    T_link = resolver.poses([link], q[None])[0, 0]
    # Put the (not yet grasped) bottle next to link 4 at a few gaps: below the 2 mm clearance
    # the configuration is rejected, beyond it accepted.
    for gap, ok in ((0.0005, False), (0.0015, False), (0.004, True), (0.02, True)):
        lo, hi = -0.5, 0.5
        T_b = T_link.copy()
        # Slide the bottle along the palm's x axis until its distance to the link is ``gap``.
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            T_b[:3, 3] = T_link[:3, 3] + T_palm[:3, 0] * mid
            coll.world.set_poses({"bottle": T_b})
            d = coll.world.distance(link, "bottle").distance
            lo, hi = (mid, hi) if d < gap else (lo, mid)
        ctx = PlanContext(resolver, {}, {"bottle": T_b})
        check = coll.checker(ctx)
        assert check(q) == ok, (gap, coll.world.distance(link, "bottle").distance)
