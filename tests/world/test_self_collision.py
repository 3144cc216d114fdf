"""Self-collision pairs decided as MoveIt's Setup Assistant does (adjacent, default, always)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh

from pbd.world import CollisionWorld, Shape, load_robot
from pbd.world._urdf_gen import connected_link_pairs


@pytest.fixture(scope="module")
def adero():
    robot = load_robot("adero")
    links = [n for n, s in robot.link_shapes.items() if s]
    world = CollisionWorld()
    # Exactly how the planners build their world (pbd.planning._robot_plan).
    world.add_robot({n: robot.link_shapes[n] for n in links}, robot.adjacent_pairs)
    return robot, robot.kinematics(), links, world


def _hits(adero, q) -> set[tuple[str, str]]:
    _, kin, links, world = adero
    world.set_poses(kin.fk(q, links))
    return {tuple(sorted(p)) for p in world.self_collision()}


def _config(robot, **joints) -> np.ndarray:
    q = robot.home.copy()
    for name, v in joints.items():
        i = robot.joint_index(name)
        # Fractions of the limit: stay inside the joint range whatever its exact value.
        q[i] = v * (robot.upper[i] if v > 0 else -robot.lower[i])
    return q


def test_connected_pairs_walk_through_links_without_geometry():
    box = (Shape("box", (0.1, 0.1, 0.1)),)
    parents = {"a": None, "m": "a", "b": "m", "c": "m", "d": "b"}
    shapes = {"a": box, "m": (), "b": box, "c": box, "d": box}
    assert connected_link_pairs(parents, shapes) == {
        ("a", "b"),
        ("a", "c"),
        ("b", "c"),
        ("b", "d"),
    }


def test_home_is_free_and_pairs_are_counted(adero):
    robot, _, links, _ = adero
    assert not _hits(adero, robot.home)
    pairs = set(itertools.combinations(sorted(links), 2))
    disabled = {p for p in robot.adjacent_pairs if p in pairs}
    checked = pairs - disabled
    print(f"adero: {len(links)} links, {len(pairs)} pairs, {len(checked)} checked")
    assert set(robot.disabled_collisions) == set(robot.adjacent_pairs)
    assert set(robot.disabled_collisions.values()) <= {"adjacent", "default", "always", "srdf"}
    assert len(checked) > 0.9 * len(pairs)


def test_pairs_that_can_collide_are_checked(adero):
    robot = adero[0]
    for side, other in (("left", "right"), ("right", "left")):
        arm = [f"{side}_iiwa_link_{k}" for k in range(8)]
        hand = [n for n in robot.link_shapes if n.startswith(f"{side}_") and "iiwa" not in n]
        must = [(arm[i], arm[j]) for i in range(1, 8) for j in range(i + 2, 8)]
        must += [(h, arm[k]) for h in hand for k in range(1, 5)]
        must += [(a, f"{other}_iiwa_link_{k}") for a in arm[2:] for k in range(2, 8)]
        must += [("base_link", a) for a in arm[3:]]
        for a, b in must:
            if (a, b) not in {(f"{side}_iiwa_link_5", f"{side}_iiwa_link_7")}:
                assert tuple(sorted((a, b))) not in robot.adjacent_pairs, (a, b)
    # Overlapping at home by construction: the capsules of iiwa links 5 and 7.
    assert robot.disabled_collisions[("left_iiwa_link_5", "left_iiwa_link_7")] == "default"
    assert robot.disabled_collisions[("left_iiwa_link_3", "left_iiwa_link_4")] == "adjacent"


def test_arm_folded_into_itself_is_in_collision(adero):
    robot = adero[0]
    # Elbow and wrist folded to 99 % of their limits: the fingers reach back to links 1-2.
    folded = _config(robot, left_iiwa_joint_4=0.99, left_iiwa_joint_6=-0.99)
    hits = _hits(adero, folded)
    assert ("left_iiwa_link_2", "left_index_proximal") in hits
    assert ("left_iiwa_link_3", "left_iiwa_link_5") in hits
    # Shoulder at its limit: link 3 comes back onto link 1 (two joints apart).
    assert ("left_iiwa_link_1", "left_iiwa_link_3") in _hits(
        adero, _config(robot, left_iiwa_joint_2=-0.99)
    )


def test_one_arm_against_the_other_is_in_collision(adero):
    robot = adero[0]
    q = robot.home.copy()
    values = {
        "left": [0.9, 1.87, 1.81, -0.9, -1.61, 1.14, 1.25],
        "right": [2.16, -1.48, 2.15, -0.28, -1.34, -0.66, 3.01],
    }
    for side, v in values.items():
        for k, x in enumerate(v, start=1):
            q[robot.joint_index(f"{side}_iiwa_joint_{k}")] = x
    hits = _hits(adero, q)
    assert ("left_iiwa_link_5", "right_iiwa_link_5") in hits
    assert ("left_wrist", "right_iiwa_link_4") in hits


def test_disabled_pairs_agree_with_an_independent_sampling(adero):
    # Oracle: FCL through trimesh (not CollisionWorld) at 50 configurations of another seed.
    robot, kin, links, _ = adero
    rng = np.random.default_rng(12345)
    Q = rng.uniform(robot.lower, robot.upper, size=(50, robot.dof))
    counts: dict[tuple[str, str], int] = {}
    for q in Q:
        poses = kin.fk(q, links)
        cm = trimesh.collision.CollisionManager()
        for link in links:
            for k, s in enumerate(robot.link_shapes[link]):
                cm.add_object(f"{link}#{k}", s.to_trimesh(), transform=poses[link])
        _, names = cm.in_collision_internal(return_names=True)
        for p in {tuple(sorted((a.rsplit("#", 1)[0], b.rsplit("#", 1)[0]))) for a, b in names}:
            if p[0] != p[1]:
                counts[p] = counts.get(p, 0) + 1
    always = {p for p, c in counts.items() if c == len(Q)}
    sometimes = {p for p, c in counts.items() if c <= 0.9 * len(Q)}
    # Always colliding: disabled. Colliding only sometimes: checked unless adjacent or at home.
    assert always <= robot.adjacent_pairs
    assert {
        p for p in sometimes & robot.adjacent_pairs if robot.disabled_collisions[p] == "always"
    } == set()
    assert sometimes - robot.adjacent_pairs  # pairs that really collide somewhere are checked
