import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pbd import spatial as sp


@pytest.fixture
def rng():
    return np.random.default_rng(0)


def test_rotvec_matrix_roundtrip(rng):
    r = Rotation.random(500, random_state=rng).as_rotvec()
    R = sp.matrix_from_rotvec(r)
    assert R.shape == (500, 3, 3)
    np.testing.assert_allclose(sp.rotvec_from_matrix(R), r, atol=1e-9)
    # SORA definition, Eq. 3.6: theta / sin(theta/2) * (qx, qy, qz)
    q = sp.quat_from_rotvec(r)
    theta = 2 * np.arccos(q[:, 3])
    sora = (theta / np.sin(theta / 2))[:, None] * q[:, :3]
    np.testing.assert_allclose(sora, r, atol=1e-9)


def test_quat_roundtrip_and_leading_dims(rng):
    r = Rotation.random(12, random_state=rng).as_rotvec().reshape(3, 4, 3)
    q = sp.quat_from_rotvec(r)
    assert q.shape == (3, 4, 4)
    assert np.all(q[..., 3] >= 0)
    np.testing.assert_allclose(sp.rotvec_from_quat(q), r, atol=1e-9)
    np.testing.assert_allclose(sp.matrix_from_quat(q), sp.matrix_from_rotvec(r), atol=1e-12)
    np.testing.assert_allclose(sp.quat_from_matrix(sp.matrix_from_quat(q)), q, atol=1e-12)


def test_transform_compose_invert(rng):
    T_a_b = sp.random_transform(rng, 50)
    T_b_c = sp.random_transform(rng, 50)
    T_a_c = sp.concat(T_a_b, T_b_c)
    P_c = rng.normal(size=(50, 3))
    np.testing.assert_allclose(
        sp.transform_points(T_a_c, P_c), sp.transform_points(T_a_b, sp.transform_points(T_b_c, P_c))
    )
    np.testing.assert_allclose(
        sp.concat(T_a_b, sp.invert_transform(T_a_b)), np.tile(np.eye(4), (50, 1, 1)), atol=1e-12
    )
    np.testing.assert_allclose(sp.relative_transform(T_a_b, T_a_c), T_b_c, atol=1e-12)


def test_pose_and_pq_roundtrip(rng):
    T = sp.random_transform(rng, 20)
    np.testing.assert_allclose(sp.transform_from_pose(sp.pose_from_transform(T)), T, atol=1e-12)
    p, q = sp.pq_from_transform(T)
    np.testing.assert_allclose(sp.transform_from_pq(p, q), T, atol=1e-12)


def test_e23_position_of_e2_orientation_of_e3(rng):
    T2, T3 = sp.random_transform(rng, 2)
    T23 = sp.transform_e23(T2, T3)
    np.testing.assert_allclose(T23[:3, 3], T2[:3, 3])
    np.testing.assert_allclose(T23[:3, :3], T3[:3, :3])


def test_direction_and_angle(rng):
    R = sp.matrix_from_rotvec([0.0, np.pi / 2, 0.0])
    np.testing.assert_allclose(sp.direction_from_matrix(R), [1.0, 0.0, 0.0], atol=1e-12)
    R1 = Rotation.random(30, random_state=rng).as_matrix()
    r = rng.uniform(-1, 1, size=(30, 3))
    r = r / np.linalg.norm(r, axis=1, keepdims=True) * rng.uniform(0, np.pi, size=(30, 1))
    R2 = R1 @ sp.matrix_from_rotvec(r)
    np.testing.assert_allclose(sp.angle_between(R1, R2), np.linalg.norm(r, axis=1), atol=1e-7)


def test_slerp_endpoints_and_midpoint():
    q0 = sp.quat_from_rotvec([0, 0, 0])
    q1 = sp.quat_from_rotvec([0, 0, 1.0])
    q = sp.slerp([0.0, 1.0], np.stack([q0, q1]), [0.0, 0.5, 1.0, 2.0])
    np.testing.assert_allclose(
        sp.rotvec_from_quat(q), [[0, 0, 0], [0, 0, 0.5], [0, 0, 1], [0, 0, 1]], atol=1e-12
    )


@pytest.mark.parametrize(
    "fn, arg",
    [
        (sp.matrix_from_rotvec, np.zeros((4, 2))),
        (sp.transform_from_pose, np.zeros(5)),
        (sp.check_points, np.zeros((2, 2, 2))),
        (sp.check_quat, np.zeros(4)),
        (sp.check_transform, np.eye(3)),
    ],
)
def test_bad_shapes_raise_value_error_with_shape(fn, arg):
    with pytest.raises(ValueError, match=r"\(|norm"):
        fn(arg)


def test_check_matrix_rejects_reflection():
    with pytest.raises(ValueError, match="proper rotation"):
        sp.check_matrix(np.diag([1.0, 1.0, -1.0]))


def test_closest_about_axis_removes_the_spin_and_keeps_the_tilt(rng):
    # A body of revolution spun by any angle about its axis and tilted a little: turned back
    # about its own axis it differs from the reference only by the tilt, and the axis stays.
    a = np.array([0.2, 0.3, 0.9]) / np.linalg.norm([0.2, 0.3, 0.9])
    R_ref = Rotation.random(50, random_state=rng).as_matrix()
    spin = Rotation.from_rotvec(np.outer(rng.uniform(-np.pi, np.pi, 50), a)).as_matrix()
    tilt = Rotation.from_rotvec(rng.normal(0.0, 0.02, (50, 3))).as_matrix()
    R = R_ref @ tilt @ spin
    out = sp.matrix_closest_about_axis(R, R_ref, a)
    np.testing.assert_allclose(out @ a, R @ a, atol=1e-12)  # the axis does not move
    np.testing.assert_allclose(np.linalg.det(out), 1.0, atol=1e-12)
    got = sp.angle_between(out, R_ref)
    assert np.all(got <= sp.angle_between(R_ref @ tilt, R_ref) + 1e-9)
    # No other angle about the axis comes closer (a 0.1° grid).
    th = np.radians(np.arange(-180.0, 180.0, 0.1))
    A = Rotation.from_rotvec(np.outer(th, a)).as_matrix()
    for k in range(5):
        assert got[k] <= sp.angle_between(R[k] @ A, R_ref[k]).min() + 1e-9
    with pytest.raises(ValueError, match="axis"):
        sp.matrix_closest_about_axis(R, R_ref, [0.0, 0.0, 0.0])
