"""CollisionWorld: signed distance against analytic cases, allowed pairs, attachment, robots.

Tolerances (module docstring of pbd.world._collision): separated pairs that fcl solves
analytically (sphere-sphere, sphere-box, capsule-capsule) and polyhedra: 1e-9 m; penetration
depth 1e-6 m; GJK pairs (capsule-box, convex) 1e-5 m, and 1e-4 m when a curved surface lies
parallel to a face; nearest points 1e-4 m; normals 1e-3 rad.
"""

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from pbd._errors import PbdError
from pbd.spatial import matrix_from_rotvec, transform_from_rt
from pbd.world import CollisionWorld, Shape


def T(x=0.0, y=0.0, z=0.0, rotvec=(0.0, 0.0, 0.0)):
    return transform_from_rt(matrix_from_rotvec(np.asarray(rotvec, float)), [x, y, z])


def two(a, b, Tb, Ta=None, broadphase="numpy"):
    w = CollisionWorld(broadphase)
    w.add_body("a", [a], Ta)
    w.add_body("b", [b], Tb)
    return w


@pytest.mark.parametrize("gap", [0.05, 1e-3, 0.0, -1e-3, -0.05])
def test_sphere_sphere_signed_distance(gap):
    rng = np.random.default_rng(0)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    ca = np.array([0.1, -0.2, 0.3])
    cb = ca + (0.1 + 0.15 + gap) * u
    w = two(Shape("sphere", (0.1,)), Shape("sphere", (0.15,)), T(*cb), T(*ca))
    r = w.distance("a", "b")
    assert r.distance == pytest.approx(gap, abs=1e-9 if gap > 0 else 1e-6)
    np.testing.assert_allclose(r.normal, u, atol=1e-3)
    if gap > 0:
        np.testing.assert_allclose(r.point_a, ca + 0.1 * u, atol=1e-4)
        np.testing.assert_allclose(r.point_b, cb - 0.15 * u, atol=1e-4)
    elif gap < 0:
        # Witness points are the deepest points: each on its own surface, inside the other.
        np.testing.assert_allclose(r.point_a, ca + 0.1 * u, atol=1e-4)
        np.testing.assert_allclose(r.point_b, cb - 0.15 * u, atol=1e-4)
    assert w.in_collision() == (gap < 0)


@pytest.mark.parametrize("z", [0.25, 0.15, 0.1, 0.05])
def test_box_sphere(z):
    w = two(Shape("box", (0.2, 0.3, 0.2)), Shape("sphere", (0.05,)), T(0.02, -0.03, z))
    r = w.distance("a", "b")
    assert r.distance == pytest.approx(z - 0.05 - 0.1, abs=1e-6)
    np.testing.assert_allclose(r.normal, [0, 0, 1], atol=1e-3)
    np.testing.assert_allclose(r.point_a, [0.02, -0.03, 0.1], atol=1e-4)
    np.testing.assert_allclose(r.point_b, [0.02, -0.03, z - 0.05], atol=1e-4)
    # The other way round the normal flips and the points swap.
    r2 = w.distance("b", "a")
    assert r2.distance == pytest.approx(r.distance, abs=1e-6)
    np.testing.assert_allclose(r2.normal, [0, 0, -1], atol=1e-3)


@pytest.mark.parametrize("broadphase", ["numpy", "fcl"])
@pytest.mark.parametrize("z", [0.4, 0.3, 0.25])
def test_box_box_face_to_face(z, broadphase):
    # Box a: 0.4 x 0.4 x 0.2 at the origin (top face z = 0.1); box b: 0.1 x 0.1 x 0.2 above.
    w = two(
        Shape("box", (0.4, 0.4, 0.2)),
        Shape("box", (0.1, 0.1, 0.2)),
        T(0.05, 0, z),
        None,
        broadphase,
    )
    r = w.distance("a", "b")
    assert r.distance == pytest.approx(z - 0.1 - 0.1, abs=1e-9)
    np.testing.assert_allclose(r.normal, [0, 0, 1], atol=1e-6)
    assert r.point_a[2] == pytest.approx(0.1, abs=1e-9)
    assert r.point_b[2] == pytest.approx(z - 0.1, abs=1e-9)
    # Face-to-face: any point of the overlap of the two faces is a nearest point.
    assert 0.0 - 1e-9 <= r.point_a[0] <= 0.1 + 1e-9 and abs(r.point_a[1]) <= 0.05 + 1e-9
    assert w.in_collision() == (z < 0.2)
    assert w.colliding_pairs() == ([("a", "b")] if z < 0.2 else [])


@pytest.mark.parametrize("z", [0.3, 0.15, 0.12])
def test_capsule_on_plate(z):
    # A large thin box stands in for a plane; an upright capsule (r 0.05, length 0.2) above.
    w = two(Shape("box", (2.0, 2.0, 0.02)), Shape("capsule", (0.05, 0.2)), T(0.3, 0.1, z))
    r = w.distance("a", "b")
    bottom = z - 0.1 - 0.05
    assert r.distance == pytest.approx(bottom - 0.01, abs=1e-5)
    np.testing.assert_allclose(r.normal, [0, 0, 1], atol=1e-3)
    np.testing.assert_allclose(r.point_b, [0.3, 0.1, bottom], atol=1e-4)
    assert r.point_a[2] == pytest.approx(0.01, abs=1e-6)


def test_tilted_capsule_and_cylinder():
    # Capsule lying along x (rotated 90 deg about y) above a box: distance set by its radius.
    # Parallel to a face GJK is at its worst (measured 7e-5 m), hence 1e-4.
    w = two(
        Shape("box", (1.0, 1.0, 0.2)),
        Shape("capsule", (0.03, 0.3)),
        T(0, 0, 0.2, (0, np.pi / 2, 0)),
    )
    assert w.distance("a", "b").distance == pytest.approx(0.2 - 0.1 - 0.03, abs=1e-4)
    # A cylinder standing on its cap, with the shape offset inside its body frame.
    cyl = Shape("cylinder", (0.04, 0.1), T(0, 0, 0.05))
    w2 = two(Shape("box", (1.0, 1.0, 0.2)), cyl, T(0.1, 0, 0.13))
    assert w2.distance("a", "b").distance == pytest.approx(0.13 - 0.1, abs=1e-6)


def test_mesh_uses_convex_hull_with_signed_distance():
    # A mesh box: signed distance works (a BVH model would report 0 on overlap).
    mesh = trimesh.creation.box(extents=(0.2, 0.2, 0.2))
    for z, want in [(0.3, 0.15), (0.1, -0.05)]:
        w = two(Shape("mesh", mesh=mesh), Shape("sphere", (0.05,)), T(0.01, 0, z))
        assert w.distance("a", "b").distance == pytest.approx(want, abs=1e-5)


def test_multi_shape_body_minimum_and_shape_index():
    dumbbell = [Shape("sphere", (0.05,), T(-0.2)), Shape("sphere", (0.05,), T(0.2))]
    w = CollisionWorld()
    w.add_body("d", dumbbell)
    w.add_body("s", [Shape("sphere", (0.05,))], T(0.4))
    r = w.distance("d", "s")
    assert r.distance == pytest.approx(0.1, abs=1e-6)
    assert (r.shape_a, r.shape_b) == (1, 0)


def test_allowed_pairs_are_skipped():
    w = CollisionWorld()
    for name, x in [("a", 0.0), ("b", 0.15), ("c", 0.3)]:
        w.add_body(name, [Shape("sphere", (0.1,))], T(x))
    assert w.colliding_pairs() == [("a", "b"), ("b", "c")]
    w.allow([("b", "a")])
    assert w.colliding_pairs() == [("b", "c")]
    assert w.in_collision([("a", "b")]) is False
    assert w.in_collision([("c", "b")]) is True
    w.disallow([("a", "b")])
    assert w.colliding_pairs() == [("a", "b"), ("b", "c")]
    with pytest.raises(PbdError, match="unknown body 'zz'"):
        w.allow([("a", "zz")])


def test_attach_detach_moves_object_with_link():
    w = CollisionWorld()
    w.add_body("hand", [Shape("box", (0.1, 0.1, 0.05))])
    w.add_body("bottle", [Shape("cylinder", (0.03, 0.2))], T(0, 0, 0.1))
    w.add_body("wall", [Shape("box", (0.1, 1.0, 1.0))], T(1.0))
    assert w.in_collision()  # hand and bottle overlap before attaching
    w.attach("bottle", "hand")
    assert not w.in_collision()  # attached pair is allowed
    w.set_pose("hand", T(0.5, 0, 0, (0, 0, np.pi / 2)))
    np.testing.assert_allclose(w.pose("bottle"), T(0.5, 0, 0.1, (0, 0, np.pi / 2)), atol=1e-12)
    w.set_pose("hand", T(0.95, 0, -0.1))
    assert w.colliding_pairs() == [("hand", "wall"), ("bottle", "wall")]
    w.detach("bottle")
    w.set_pose("hand", T(0, 0, 0))
    np.testing.assert_allclose(w.pose("bottle")[:3, 3], [0.95, 0, 0.0], atol=1e-12)
    assert w.colliding_pairs() == [("bottle", "wall")]
    with pytest.raises(PbdError, match="not attached"):
        w.detach("bottle")


def test_attach_with_explicit_offset_and_pose_entry_ignored():
    w = CollisionWorld()
    w.add_body("link", [Shape("sphere", (0.01,))], T(1, 2, 3))
    w.add_body("obj", [Shape("sphere", (0.01,))])
    w.attach("obj", "link", T(0, 0, 0.5))
    np.testing.assert_allclose(w.pose("obj")[:3, 3], [1, 2, 3.5])
    w.set_poses({"link": T(0, 0, 0), "obj": T(9, 9, 9)})
    np.testing.assert_allclose(w.pose("obj")[:3, 3], [0, 0, 0.5])


def _chain(n, radius=0.02, length=0.1):
    """A straight chain of capsules along x, each link overlapping its neighbour."""
    links = {
        f"l{i}": [Shape("capsule", (radius, length), T(rotvec=(0, np.pi / 2, 0)))] for i in range(n)
    }
    poses = {f"l{i}": T(i * length) for i in range(n)}
    adjacent = [(f"l{i}", f"l{i + 1}") for i in range(n - 1)]
    return links, poses, adjacent


@pytest.mark.parametrize("broadphase", ["numpy", "fcl"])
def test_self_collision_excludes_adjacent_pairs(broadphase):
    links, poses, adjacent = _chain(5)
    w = CollisionWorld(broadphase)
    w.add_robot(links, adjacent, poses=poses)
    w.add_body("table", [Shape("box", (1.0, 1.0, 0.1))], T(0.2, 0, -0.5), group="world")
    assert w.self_collision() == []
    assert w.distance("l0", "l1").distance < -0.01  # adjacent links do overlap
    assert not w.in_collision_self()
    assert not w.in_collision_world()
    # Fold the last link back onto the first: a non-adjacent self-collision.
    w.set_pose("l4", T(-0.05, 0.0, 0.0))
    assert w.self_collision() == [("l0", "l4")]
    assert w.in_collision_self()
    assert not w.in_collision_world()
    # Lower the whole chain into the table: robot-world collisions, not self-collisions.
    w.set_poses({k: T(0.1 * i, 0, -0.45) for i, k in enumerate(links)})
    assert w.world_collision() == [(k, "table") for k in links]
    assert w.self_collision() == []
    assert set(w.pairs_within("robot")) == {
        (f"l{i}", f"l{j}") for i in range(5) for j in range(i + 2, 5)
    }


def test_fcl_and_numpy_broadphase_agree_on_random_scenes():
    rng = np.random.default_rng(3)
    kinds = [
        ("sphere", (0.05,)),
        ("box", (0.1, 0.06, 0.08)),
        ("capsule", (0.03, 0.1)),
        ("cylinder", (0.04, 0.08)),
    ]
    worlds = [CollisionWorld("numpy"), CollisionWorld("fcl")]
    for i in range(12):
        kind, size = kinds[i % 4]
        for w in worlds:
            w.add_body(f"b{i}", [Shape(kind, size)])
    for _ in range(10):
        poses = {f"b{i}": T(*rng.uniform(-0.2, 0.2, 3), rng.normal(size=3)) for i in range(12)}
        got = []
        for w in worlds:
            w.set_poses(poses)
            got.append(w.colliding_pairs())
        assert got[0] == got[1]
        # Collisions agree with the sign of the signed distance.
        for a, b in got[0]:
            assert worlds[0].distance(a, b).distance < 1e-6


def test_bad_input():
    w = CollisionWorld()
    w.add_body("a", [Shape("sphere", (0.1,))])
    with pytest.raises(PbdError, match="already exists"):
        w.add_body("a", [Shape("sphere", (0.1,))])
    with pytest.raises(ValueError, match=r"\(4, 4\)"):
        w.set_pose("a", np.eye(3))
    with pytest.raises(PbdError, match="unknown body"):
        w.set_pose("nope", np.eye(4))
    with pytest.raises(ValueError, match="non-empty"):
        w.add_body("e", [])
    with pytest.raises(ValueError, match="broadphase"):
        CollisionWorld("bullet")
    w.add_body("b", [Shape("sphere", (0.1,))], T(1))
    w.remove_body("a")
    assert w.bodies == ("b",)
    assert w.colliding_pairs() == []


def test_collinear_overlapping_capsules_do_not_hang():
    # fcl's signed-distance EPA loops forever on this input; the contact query does not.
    cap = Shape("capsule", (0.02, 0.1), T(rotvec=(0, np.pi / 2, 0)))
    w = two(cap, cap, T(0.1))
    r = w.distance("a", "b")
    assert r.distance == pytest.approx(-0.04, abs=1e-9)
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-9)
    np.testing.assert_allclose(r.point_b, [0.03, 0, 0], atol=1e-9)
    np.testing.assert_allclose(r.point_a, [0.07, 0, 0], atol=1e-9)


@pytest.mark.parametrize("kind,size", [("cylinder", (0.04, 0.1)), ("capsule", (0.03, 0.1))])
def test_penetration_depth_side_contact(kind, size):
    # Shapes lying on their side in a slab, sunk 5 mm: depth 5 mm, normal up.
    Tb = T(0, 0, 0.01 + size[0] - 0.005, (np.pi / 2, 0, 0))
    w = two(Shape("box", (1.0, 1.0, 0.02)), Shape(kind, size), Tb)
    r = w.distance("a", "b")
    assert r.distance == pytest.approx(-0.005, abs=1e-4)
    np.testing.assert_allclose(r.normal, [0, 0, 1], atol=1e-3)
    assert r.point_b[2] == pytest.approx(0.005, abs=1e-4)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    centre=st.lists(st.floats(-0.25, 0.25), min_size=3, max_size=3),
    rotvec=st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
    radius=st.floats(0.01, 0.08),
)
def test_box_sphere_signed_distance_matches_closed_form(centre, rotvec, radius):
    h = np.array([0.1, 0.06, 0.04])
    Tbox = T(0.01, -0.02, 0.03, rotvec)
    c = np.asarray(centre)
    w = two(Shape("box", tuple(2 * h)), Shape("sphere", (radius,)), T(*c), Tbox)
    # Signed distance of the centre to the box, in the box frame, minus the radius.
    p = Tbox[:3, :3].T @ (c - Tbox[:3, 3])
    q = np.abs(p) - h
    sd = np.linalg.norm(np.maximum(q, 0)) + min(q.max(), 0.0)
    want = sd - radius
    r = w.distance("a", "b")
    assert r.distance == pytest.approx(want, abs=1e-5)
    assert w.in_collision() == (want < 0) or abs(want) < 1e-5
    assert np.linalg.norm(r.normal) == pytest.approx(1.0, abs=1e-9)
    if abs(want) > 1e-4:
        # Moving the sphere along the normal by |d| + margin separates the bodies.
        w.set_pose("b", T(*(c + (abs(want) + 1e-3) * r.normal)))
        assert w.distance("a", "b").distance > 0
