"""Executing plans in pybullet: tracking, collisions, grasps, constraint checks, determinism."""

from __future__ import annotations

import numpy as np
import pytest
from _sim_helpers import closed_grasp_plan, free_plan, pick_plan, scene_at, through_table_plan

from pbd.constraints import ForceConstraint, PositionConstraint
from pbd.io import densify
from pbd.regions import Box
from pbd.simulation import (
    PhysicsWorld,
    ReplayStateBuilder,
    check_constraints,
    relative_pose_error,
    replay,
)
from pbd.spatial import invert_transform
from pbd.world import load_robot


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    d = tmp_path_factory.mktemp("sim")
    robot = load_robot("albert")
    return robot, scene_at(d), d / "urdf-cache"


@pytest.fixture(scope="module")
def pick(env):
    robot, scene, cache = env
    plan = densify(pick_plan(robot, scene), robot.kinematics())
    with PhysicsWorld(scene, robot, cache_dir=cache) as world:
        return plan, replay(world, plan)


def test_slow_free_motion_succeeds_with_small_tracking_error(env):
    robot, scene, cache = env
    plan = densify(free_plan(robot, scene), robot.kinematics())
    with PhysicsWorld(scene, robot, cache_dir=cache) as world:
        res = replay(world, plan)
    assert res.success, res.reason
    assert res.reason == ""
    assert res.contacts == ()
    assert res.tcp_error.shape == (plan.n,)
    assert res.tcp_error.max() < 5e-3
    assert res.joint_error.max() < 0.01
    assert res.final_joint_error < 2e-3
    assert res.final_tcp_error < 2e-3
    # Resting objects stay put.
    dp, da = res.final_object_errors["cylinder"]
    assert dp < 2e-3 and da < np.radians(1.0)


def test_arm_through_the_table_fails_naming_the_bodies(env):
    robot, scene, cache = env
    plan = densify(through_table_plan(robot, scene), robot.kinematics())
    with PhysicsWorld(scene, robot, cache_dir=cache) as world:
        res = replay(world, plan)
    assert not res.success
    assert {"robot", "table"} <= res.colliding_bodies
    assert "unexpected contact" in res.reason and "table" in res.reason
    hit = next(c for c in res.contacts if c.body_b == "table")
    assert hit.link_a in robot.link_names
    assert 0.0 < hit.first_time < plan.times[-1]
    # The table stops the hand: the goal under the table top is not reached.
    assert res.final_tcp_error > 0.02


def test_contacts_in_allowed_pairs_are_not_failures(env):
    robot, scene, cache = env
    plan = densify(through_table_plan(robot, scene), robot.kinematics())
    with PhysicsWorld(scene, robot, cache_dir=cache) as world:
        res = replay(world, plan, allowed_contacts=[("robot", "table")])
    assert all(c.body_b != "table" for c in res.contacts)


def test_attached_object_follows_the_tcp(pick):
    plan, res = pick
    assert res.success, res.reason
    inside = plan.times >= 3.0
    T_tcp = res.frame_poses["right/tcp"][inside]
    T_obj = res.object_poses["cylinder"][inside]
    rel = invert_transform(T_tcp) @ T_obj
    drift = np.linalg.norm(rel[:, :3, 3] - rel[0, :3, 3], axis=1)
    assert drift.max() < 3e-3
    # ... and matches the planned grasp transform (TCP by FK of the plan).
    kin = load_robot("albert").kinematics()
    i0 = int(np.flatnonzero(inside)[0])
    T_tcp_plan = kin.batch_fk(plan.positions[i0 : i0 + 1], ["right/tcp"], plan.T_world_base)
    planned = invert_transform(T_tcp_plan["right/tcp"][0]) @ plan.object_poses["cylinder"][i0]
    d, a = relative_pose_error(planned[None], rel[:1])
    assert d[0] < 5e-3 and a[0] < np.radians(2.0)
    # The object was lifted 15 cm with the hand.
    lift = res.object_poses["cylinder"][-1, 2, 3] - res.object_poses["cylinder"][0, 2, 3]
    assert lift == pytest.approx(0.15, abs=5e-3)


@pytest.fixture(scope="module")
def bottle_env(tmp_path_factory):
    """The test scene with a 0.55 kg PET bottle whose screw cap turns on a revolute joint (an
    articulated object that is not furniture) in place of the cylinder."""
    d = tmp_path_factory.mktemp("sim-bottle")
    return load_robot("albert"), scene_at(d, "coke_plastic_small"), d / "urdf-cache"


def test_grasped_articulated_bottle_is_lifted_and_the_arm_tracks(bottle_env):
    robot, scene, cache = bottle_env
    # The bottle is 4 cm taller than the cylinder: grasp 4 cm higher to stay clear of it.
    plan = densify(pick_plan(robot, scene, height=0.30), robot.kinematics())
    with PhysicsWorld(scene, robot, cache_dir=cache) as world:
        # A cap joint does not anchor the bottle to the world (a fixed base would hold the arm).
        assert not world.fixed["cylinder"]
        res = replay(world, plan)
    assert res.success, res.reason
    assert res.tcp_error.max() < 5e-3
    assert res.final_tcp_error < 2e-3
    lift = res.object_poses["cylinder"][-1, 2, 3] - res.object_poses["cylinder"][0, 2, 3]
    assert lift == pytest.approx(0.15, abs=5e-3)
    dp, da = res.final_object_errors["cylinder"]
    assert dp < 5e-3 and da < np.radians(2.0)


@pytest.mark.parametrize("model", ["cylinder", "coke_plastic_small"])
def test_closed_hand_around_an_attached_object_does_not_fight_the_grasp(tmp_path, model):
    robot = load_robot("albert")
    scene = scene_at(tmp_path, model)
    plan = densify(closed_grasp_plan(robot, scene), robot.kinematics())
    with PhysicsWorld(scene, robot, cache_dir=tmp_path / "urdf-cache") as world:
        world.set_configuration(plan.positions[0])
        # The closed fingers and the wrist are inside the object (> 5 mm deep) ...
        depth = -world.closest("robot", "cylinder", 0.0)
        assert depth > 5e-3
        res = replay(world, plan)
        # ... yet while attached no contact pushes the object against the constraint:
        assert res.success, res.reason
        assert res.contacts == ()
        assert res.tcp_error.max() < 5e-3
        assert res.joint_error.max() < 0.01
        lift = res.object_poses["cylinder"][-1, 2, 3] - res.object_poses["cylinder"][0, 2, 3]
        assert lift == pytest.approx(0.15, abs=5e-3)
        # Released (end of the replay) inside the closed hand: the overlapping finger and
        # wrist pairs stay off, so no contact pushes the object out of the hand ...
        T_rel = world.object_pose("cylinder")
        world.step()
        assert not any(c.body_b == "cylinder" for c in world.contacts("robot"))
        # ... and once apart, the hand collides with it again.
        T_away = T_rel.copy()
        T_away[:3, 3] += [0.0, 0.0, 1.0]
        world.set_object_pose("cylinder", T_away)
        world.step()
        world.set_object_pose("cylinder", T_rel)
        world.step()
        assert any(c.body_b == "cylinder" for c in world.contacts("robot"))


def test_replay_is_deterministic(env):
    robot, scene, cache = env
    plan = densify(free_plan(robot, scene, duration=1.0), robot.kinematics())
    runs = []
    for _ in range(2):
        with PhysicsWorld(scene, robot, cache_dir=cache) as world:
            runs.append(replay(world, plan))
    np.testing.assert_array_equal(runs[0].positions, runs[1].positions)
    np.testing.assert_array_equal(
        runs[0].object_poses["cylinder"], runs[1].object_poses["cylinder"]
    )


def test_check_constraints_counts_held_and_violated_constraints(env, pick):
    robot, scene, _ = env
    plan, res = pick
    builder = ReplayStateBuilder(robot, scene)
    # Planned grasp offset of the cylinder in the TCP frame (e23 = TCP).
    kin = robot.kinematics()
    tcp = kin.batch_fk(plan.positions[-1:], ["right/tcp"], T_w_root=plan.T_world_base)
    offset = (invert_transform(tcp["right/tcp"][0]) @ plan.object_poses["cylinder"][-1])[:3, 3]
    held = PositionConstraint(
        id="transport.position.cylinder.tcp",
        frames=("cylinder", "right/tcp", "right/tcp"),
        region=Box(offset, [0, 0, 0], [-0.01] * 3, [0.01] * 3),
    )
    on_table = PositionConstraint(
        id="stay.position.cylinder.table",
        frames=("cylinder", "table/top", "table/top"),
        region=Box([-0.15, -0.3, 0.0], [0, 0, 0], [-0.01] * 3, [0.01] * 3),
    )
    force = ForceConstraint(
        id="n1.force.tcp",
        frames=("right/tcp", "right/tcp", "right/tcp"),
        region=Box([0, 0, 0], [0, 0, 0], [-1.0] * 3, [1.0] * 3),
    )
    check = check_constraints(
        res,
        [((3.0, 4.5), [held, force]), ((0.0, 4.5), [on_table])],
        builder,
        tol=1e-3,
    )
    by_id = {o.constraint_id: o for o in check.outcomes}
    assert by_id[held.id].holds
    assert by_id[held.id].n_states == int(np.count_nonzero(plan.times >= 3.0))
    bad = by_id[on_table.id]
    assert bad.checked and not bad.holds
    assert bad.first_violation is not None and 3.0 < bad.first_violation < 4.5
    assert bad.max_distance > 0.05
    assert not by_id[force.id].checked and "force" in by_id[force.id].error
    assert not check.ok
    assert on_table.id in check.reason and held.id not in check.reason
    # The lifted cylinder satisfies the on-table constraint before the lift starts.
    early = check_constraints(res, [((0.0, 2.9), [on_table])], builder)
    assert early.ok and early.outcomes[0].n_states > 0


def test_touch_window_starts_robot_object_contacts_early():
    from pbd.simulation._replay import _expected
    from pbd.simulation._world import BodyContact

    x = BodyContact("robot", "right_wrist", "can", "base", -1e-4, (0.0, 0.0, 0.0))
    spans = [("can", 5.0, 8.0)]  # attached from 5 s to 8 s
    # Without a touch window, the hand may touch the can only around its attachment.
    assert not _expected(x, 3.0, {}, spans, 0.3, ())
    assert _expected(x, 4.8, {}, spans, 0.3, ())
    # The planner let the hand touch it from 2.5 s on (approach to the grasp).
    assert _expected(x, 3.0, {}, spans, 0.3, (), {"can": 2.5})
    assert not _expected(x, 2.0, {}, spans, 0.3, (), {"can": 2.5})
    assert not _expected(x, 8.5, {}, spans, 0.3, (), {"can": 2.5})
    # Another object is not covered by the can's window.
    y = BodyContact("robot", "right_wrist", "table", "base", -1e-4, (0.0, 0.0, 0.0))
    assert not _expected(y, 3.0, {}, spans, 0.3, (), {"can": 2.5})


@pytest.mark.parametrize("model, symmetric", [("cylinder", True), ("yellow_salt_box", False)])
def test_a_body_of_revolution_is_compared_up_to_a_turn_about_its_axis(
    tmp_path_factory, model, symmetric
):
    # After its first sample the plan has the object turned 20° about its vertical axis
    # (nothing turns it in the replay: it stays as it stands). A cylinder (symmetry_axis z)
    # looks the same either way: recorded in the plan's orientation, no goal error. A box
    # is 20° off.
    from dataclasses import replace

    from scipy.spatial.transform import Rotation

    d = tmp_path_factory.mktemp(f"sim-sym-{model}")
    robot, scene = load_robot("albert"), scene_at(d, model)
    assert (scene.models["cylinder"].symmetry_axis is not None) == symmetric
    plan = densify(free_plan(robot, scene), robot.kinematics())
    T = np.array(plan.object_poses["cylinder"])
    T[1:, :3, :3] = T[1:, :3, :3] @ Rotation.from_euler("z", 20, degrees=True).as_matrix()
    plan = replace(plan, object_poses={**plan.object_poses, "cylinder": T})
    with PhysicsWorld(scene, robot, cache_dir=d / "urdf-cache") as world:
        res = replay(world, plan)
    dp, da = res.final_object_errors["cylinder"]
    assert dp < 2e-3
    if symmetric:
        assert res.success, res.reason
        assert da < np.radians(0.5)
        R = res.object_poses["cylinder"][:, :3, :3]
        assert np.abs(R - T[:, :3, :3]).max() < 0.01
    else:
        assert not res.success and "cylinder ends" in res.reason
        assert da == pytest.approx(np.radians(20.0), abs=np.radians(0.5))
