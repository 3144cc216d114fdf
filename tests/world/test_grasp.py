"""Ferrari–Canny ε grasp quality and closing fingers until contact."""

import numpy as np
import pytest

from pbd.spatial import matrix_from_rotvec, transform_from_rt
from pbd.world import (
    CollisionWorld,
    Contact,
    Shape,
    close_hand,
    friction_cone_edges,
    grasp_quality,
    grasp_wrenches,
    max_radius,
    wrench_space_epsilon,
)


def T(x=0.0, y=0.0, z=0.0, rotvec=(0.0, 0.0, 0.0)):
    return transform_from_rt(matrix_from_rotvec(np.asarray(rotvec, float)), [x, y, z])


def ring(k, r, z=0.0, phase=0.0):
    """k contact points on a horizontal circle with inward normals."""
    a = phase + 2 * np.pi * np.arange(k) / k
    p = np.stack([r * np.cos(a), r * np.sin(a), np.full(k, z)], axis=1)
    n = -np.stack([np.cos(a), np.sin(a), np.zeros(k)], axis=1)
    return p, n


def eps(p, n, L, mu=0.5, com=(0, 0, 0)):
    return wrench_space_epsilon(grasp_wrenches(p, n, np.asarray(com, float), L, mu))


def test_cone_edges_have_unit_normal_part_and_friction_slope():
    n = np.array([[0, 0, 1.0], [1, 1, 0]]) * 2.0
    f = friction_cone_edges(n, mu=0.3, n_edges=8)
    assert f.shape == (2, 8, 3)
    unit = n / np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(np.einsum("mkj,mj->mk", f, unit), 1.0, atol=1e-12)
    tang = f - np.einsum("mkj,mj->mk", f, unit)[..., None] * unit[:, None]
    np.testing.assert_allclose(np.linalg.norm(tang, axis=-1), 0.3, atol=1e-12)
    with pytest.raises(ValueError, match="n_edges"):
        friction_cone_edges(n, n_edges=2)


@pytest.mark.parametrize("k", [3, 4])
def test_frictional_ring_on_a_sphere_is_force_closure(k):
    p, n = ring(k, 0.05)
    assert eps(p, n, 0.05) > 0.1


def test_six_face_contacts_on_a_box_are_force_closure():
    h = np.array([0.05, 0.04, 0.03])
    p = np.concatenate([np.diag(h), -np.diag(h)])
    n = -np.sign(p)
    assert eps(p, n, float(np.linalg.norm(h))) > 0.1
    # Without friction the same contacts cannot resist any torque (normals pass the centre).
    assert eps(p, n, float(np.linalg.norm(h)), mu=0.0) == 0.0


def test_two_contacts_on_the_cylinder_axis_score_zero():
    # Contacts on the caps' centres, on the axis line: no torque about the axis is possible.
    p = np.array([[0, 0, 0.1], [0, 0, -0.1]])
    n = np.array([[0, 0, -1.0], [0, 0, 1.0]])
    for mu in (0.5, 1.0, 2.0):
        assert eps(p, n, 0.11, mu) == 0.0
    # Two antipodal contacts on the side cannot resist torque about their line either.
    p2, n2 = ring(2, 0.04)
    assert eps(p2, n2, 0.11) == 0.0


def test_quality_increases_with_friction():
    p, n = ring(3, 0.04, phase=0.3)
    p = np.concatenate([p, [[0, 0, 0.1]]])
    n = np.concatenate([n, [[0, 0, -1.0]]])
    values = [eps(p, n, 0.11, mu) for mu in (0.2, 0.4, 0.6, 0.8)]
    assert all(b > a for a, b in zip(values, values[1:], strict=False)), values
    assert values[0] > 0


def test_epsilon_is_the_inscribed_ball_radius():
    # Independent check: ε equals the minimum over directions u of the support h(u) = max w·u,
    # attained at the closest facet; random directions can only overestimate it.
    rng = np.random.default_rng(11)
    p, n = ring(4, 0.05, z=0.01, phase=0.2)
    W = grasp_wrenches(p, n, np.zeros(3), 0.06, 0.5)
    e = wrench_space_epsilon(W)
    u = rng.normal(size=(20000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    support = np.max(u @ W.T, axis=1)
    assert e > 0
    assert np.all(support >= e - 1e-9)
    assert support.min() < 1.5 * e
    # Moving the whole grasp off the centre of mass changes ε, scaling L scales torques.
    assert wrench_space_epsilon(grasp_wrenches(p, n, np.array([0, 0, 0.03]), 0.06)) != e


def test_grasp_quality_from_contacts_reads_the_object_side():
    p, n = ring(3, 0.05)
    contacts = [
        Contact(f"tip{i}", p[i] - 0.001 * n[i], n[i], "ball", p[i], -n[i], 0.001) for i in range(3)
    ]
    q = grasp_quality(contacts, np.zeros(3), length=0.05)
    assert q == pytest.approx(eps(p, n, 0.05), rel=1e-12)
    # Swapped orientation and an explicit object name give the same value.
    assert grasp_quality(
        [c.swapped() for c in contacts], np.zeros(3), object_name="ball", length=0.05
    ) == pytest.approx(q, rel=1e-12)
    assert grasp_quality([], np.zeros(3)) == 0.0


def test_max_radius_of_a_box():
    shapes = [Shape("box", (0.2, 0.1, 0.1))]
    assert max_radius(shapes, np.zeros(3)) == pytest.approx(np.sqrt(0.01 + 0.0025 + 0.0025))


def _gripper():
    """Two one-joint fingers: capsules that swing about hinges at x = ±0.1 toward x = 0.

    q = (a_left, a_right); finger i is a capsule of length 0.08 hanging down from its hinge,
    rotated about y by the joint angle so its tip sweeps towards the centre.
    """
    hinges = {"left": np.array([-0.1, 0.0, 0.1]), "right": np.array([0.1, 0.0, 0.1])}
    signs = {"left": -1.0, "right": 1.0}

    def fk(q):
        out = {}
        for k, (name, h) in enumerate(hinges.items()):
            R = matrix_from_rotvec(np.array([0.0, signs[name] * q[k], 0.0]))
            out[f"{name}.tip"] = transform_from_rt(R, h) @ T(0, 0, -0.065)
        return out

    shapes = [Shape("capsule", (0.01, 0.08))]
    return fk, shapes


def test_close_hand_stops_each_finger_at_contact():
    fk, shapes = _gripper()
    w = CollisionWorld()
    q0 = np.zeros(2)
    for name, Tl in fk(q0).items():
        w.add_body(name, shapes, Tl, group="hand")
    # Off-centre object: the right finger touches much earlier than the left one.
    w.add_body("cube", [Shape("box", (0.06, 0.06, 0.06))], T(0.03, 0, 0.03))
    res = close_hand(
        fk,
        q0,
        np.array([1.2, 1.2]),
        w,
        {"left": ["left.tip"], "right": ["right.tip"]},
        "cube",
        finger_joints={"left": [0], "right": [1]},
    )
    assert res.touching == {"left": True, "right": True}
    assert res.fraction["right"] < res.fraction["left"]
    assert {c.o1 for c in res.contacts} == {"left.tip", "right.tip"}
    for c in res.contacts:
        assert c.o2 == "cube"
        assert 0.0 <= c.dx < 5e-4
        assert w.distance(c.o1, "cube").distance == pytest.approx(c.dx, abs=1e-9)
    np.testing.assert_allclose(w.pose("left.tip"), fk(res.q)["left.tip"], atol=1e-12)
    # A finger that meets nothing closes fully.
    w.set_pose("cube", T(0.0, 0.5, 0.03))
    res2 = close_hand(
        fk,
        q0,
        np.array([0.3, 0.3]),
        w,
        {"left": ["left.tip"], "right": ["right.tip"]},
        "cube",
        finger_joints={"left": [0], "right": [1]},
    )
    assert res2.touching == {"left": False, "right": False}
    np.testing.assert_allclose(res2.q, [0.3, 0.3])
    assert res2.contacts == []


def test_human_hand_cylindrical_grasp_around_a_bottle():
    from pbd.world import FINGERS, POSTURES, HumanHand, load_object

    hand = HumanHand("right")
    bottle = load_object("coke_plastic_large")
    com = bottle.frames["coke_plastic_large/com"][:3, 3]
    w = CollisionWorld()
    w.add_body("bottle", bottle.shapes)
    w.add_robot(
        {k: hand.link_shapes[k] for k in hand.link_names}, hand.adjacent_pairs, group="hand"
    )
    # Bottle upright at the origin; the hand's y axis (across the MCPs) along the bottle axis,
    # palm facing +y 1 mm off the bottle's side, fingers tilted 0.4 rad about the palm normal.
    R = np.column_stack([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]) @ matrix_from_rotvec([0, 0, 0.4])
    T_w_wrist = transform_from_rt(R, [-0.06, -0.062, 0.12])

    def fk(q):
        return {k: v[0] for k, v in hand.link_poses(q, T_w_wrist).items()}

    q_open = np.array(POSTURES["open"])
    q_open[0] = 0.9  # thumb CMC abduction: out of the palm plane, opposite the fingers
    q_closed = hand.clip(np.array(POSTURES["power_cylindrical"]) * 1.8)
    w.set_poses({k: v for k, v in fk(q_open).items() if k in w})
    assert not w.in_collision(w.pairs_between("hand", "bottle"))
    fingers = {
        f: [k for k in hand.link_names if k.startswith(f"right_{f}_") and hand.link_shapes[k]]
        for f in FINGERS
    }
    res = close_hand(
        fk,
        q_open,
        q_closed,
        w,
        fingers,
        "bottle",
        finger_joints={f: list(range(4 * i, 4 * i + 4)) for i, f in enumerate(FINGERS)},
        palm_links=["right_wrist"],
    )
    assert all(res.touching.values())
    tips = {c.o1: c for c in res.contacts}
    for f in FINGERS:
        c = tips[f"right_{f}_distal"]
        assert -1e-9 <= c.dx < 5e-4
    assert all(c.dx > -1e-6 for c in res.contacts)  # nothing was pushed into the bottle
    assert np.all((res.q - q_open) * (q_closed - q_open) >= -1e-12)
    L = max_radius(bottle.shapes, com)
    assert grasp_quality(res.contacts, com, object_name="bottle", length=L) > 0.01
    # A subset of the contacts cannot score higher: its wrench hull lies inside the full one.
    tip_only = [tips[f"right_{f}_distal"] for f in FINGERS]
    assert grasp_quality(tip_only, com, object_name="bottle", length=L) <= grasp_quality(
        res.contacts, com, object_name="bottle", length=L
    )


def _two_link_finger():
    """A planar finger: proximal and distal capsules (5 cm) flexing about y toward -z."""
    length = 0.05

    def fk(q):
        prox = T(rotvec=(0, q[0], 0))
        dist = prox @ T(length) @ T(rotvec=(0, q[1], 0))
        return {"prox": prox @ T(length / 2), "dist": dist @ T(length / 2)}

    cap = [Shape("capsule", (0.01, length - 0.02), T(rotvec=(0, np.pi / 2, 0)))]
    return fk, cap


@pytest.mark.parametrize("wrap", [False, True])
def test_close_hand_wraps_distal_joints_after_proximal_contact(wrap):
    fk, cap = _two_link_finger()
    w = CollisionWorld()
    for k, v in fk(np.zeros(2)).items():
        w.add_body(k, cap, v)
    w.allow([("prox", "dist")])
    # A block under the proximal phalanx only: it touches first.
    w.add_body("block", [Shape("box", (0.06, 0.1, 0.02))], T(0.0, 0, -0.04))
    res = close_hand(
        fk,
        np.zeros(2),
        np.array([1.2, 1.6]),
        w,
        {"f": ["prox", "dist"]},
        "block",
        finger_joints={"f": [0, 1]},
        wrap=wrap,
    )
    touching = {c.o1 for c in res.contacts if c.dx < 5e-4}
    assert res.touching == {"f": True}
    assert "prox" in touching
    assert ("dist" in touching) == wrap
    # The proximal joint is the same either way: only the distal one kept closing.
    want = res.fraction["f"] * np.array([1.2, 1.6])
    assert res.q[0] == pytest.approx(want[0], abs=1e-12)
    assert (res.q[1] > want[1] + 0.1) == wrap
    assert all(c.dx >= 0 for c in res.contacts)
