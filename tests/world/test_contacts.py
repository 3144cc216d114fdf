"""Contact pairs (§4.1.2): threshold, normals, orientation, allowed pairs, trajectories."""

import numpy as np
import pytest

from pbd.spatial import matrix_from_rotvec, transform_from_rt
from pbd.world import CONTACT_THRESHOLD, CollisionWorld, Shape, contacts_over_time, find_contacts


def T(x=0.0, y=0.0, z=0.0, rotvec=(0.0, 0.0, 0.0)):
    return transform_from_rt(matrix_from_rotvec(np.asarray(rotvec, float)), [x, y, z])


def stacked(gap):
    w = CollisionWorld()
    w.add_body("table", [Shape("box", (1.0, 1.0, 0.1))], T(0, 0, -0.05))
    w.add_body("crate", [Shape("box", (0.2, 0.3, 0.1))], T(0.1, 0.0, 0.05 + gap))
    return w


@pytest.mark.parametrize("gap", [0.0, 0.001, 0.0049, -0.002])
def test_stacked_boxes_give_one_contact(gap):
    (c,) = find_contacts(stacked(gap))
    assert (c.o1, c.o2) == ("table", "crate")
    assert c.dx == pytest.approx(gap, abs=1e-6)
    np.testing.assert_allclose(c.n1, [0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(c.n2, -c.n1, atol=0)
    assert c.p1[2] == pytest.approx(0.0, abs=1e-6)
    assert c.p2[2] == pytest.approx(gap, abs=1e-6)
    # The contact point lies on the crate's footprint.
    assert -1e-6 <= c.p2[0] <= 0.2 + 1e-6 and abs(c.p2[1]) <= 0.15 + 1e-6


def test_threshold_is_exclusive_and_configurable():
    assert CONTACT_THRESHOLD == 0.005
    assert find_contacts(stacked(0.0051)) == []
    assert len(find_contacts(stacked(0.0051), threshold=0.01)) == 1
    with pytest.raises(ValueError, match="positive"):
        find_contacts(stacked(0.0), threshold=0.0)


def test_pairs_orientation_and_allowed_pairs():
    w = stacked(0.001)
    w.add_body("finger", [Shape("capsule", (0.01, 0.03))], T(0.1, 0.0, 0.101 + 0.001 + 0.025))
    got = find_contacts(w, pairs=[("crate", "finger"), ("crate", "table")])
    assert [(c.o1, c.o2) for c in got] == [("crate", "finger"), ("crate", "table")]
    np.testing.assert_allclose(got[0].n1, [0, 0, 1], atol=1e-3)
    np.testing.assert_allclose(got[1].n1, [0, 0, -1], atol=1e-6)
    assert got[0].dx == pytest.approx(0.001, abs=1e-5)  # capsule-box is GJK: 1e-5
    assert got[1].on("table").o1 == "table"
    np.testing.assert_allclose(got[1].on("table").n1, [0, 0, 1], atol=1e-6)
    with pytest.raises(ValueError, match="does not involve"):
        got[0].on("table")
    w.allow([("finger", "crate")])
    assert [(c.o1, c.o2) for c in find_contacts(w)] == [("table", "crate")]


def test_sphere_contact_normal_points_between_centres():
    rng = np.random.default_rng(7)
    w = CollisionWorld()
    w.add_body("ball", [Shape("sphere", (0.05,))])
    w.add_body("tip", [Shape("sphere", (0.008,))])
    for _ in range(5):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        gap = rng.uniform(-0.001, 0.004)
        w.set_pose("tip", T(*((0.058 + gap) * u)))
        (c,) = find_contacts(w)
        assert c.dx == pytest.approx(gap, abs=1e-6)
        np.testing.assert_allclose(c.n1, u, atol=1e-3)
        np.testing.assert_allclose(c.p1, 0.05 * u, atol=1e-4)


def test_contacts_over_time_follow_a_trajectory():
    w = stacked(0.1)
    z = np.linspace(0.1, -0.001, 12)  # the crate descends onto the table
    poses = T(0.1, 0.0, 0.05)[None].repeat(len(z), 0)
    poses[:, 2, 3] += z
    per_step = contacts_over_time(w, {"crate": poses})
    touching = [len(c) == 1 for c in per_step]
    assert touching == list(z < CONTACT_THRESHOLD)
    for c, zi in zip(per_step, z, strict=True):
        if c:
            assert c[0].dx == pytest.approx(zi, abs=1e-6)
    with pytest.raises(ValueError, match=r"\(T, 4, 4\)"):
        contacts_over_time(w, {"crate": poses[0]})
