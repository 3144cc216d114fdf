"""Kinematics: FK against pybullet, Jacobians against finite differences, IK success and failure."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from pbd.world import HumanHand, Kinematics, load_robot

ROBOTS = ("adero", "albert", "pr2")
ARMS = [
    ("adero", "left"),
    ("adero", "right"),
    ("albert", "right"),
    ("pr2", "left"),
    ("pr2", "right"),
]


@pytest.fixture(scope="module")
def bullet():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def _pybullet_link_poses(cid: int, urdf: str, names, Q: np.ndarray):
    """World positions (n, L, 3) and rotations (n, L, 3, 3) of every pybullet link frame."""
    rid = p.loadURDF(urdf, useFixedBase=True, physicsClientId=cid)
    nj = p.getNumJoints(rid, physicsClientId=cid)
    info = [p.getJointInfo(rid, j, physicsClientId=cid) for j in range(nj)]
    jmap = {i[1].decode(): i[0] for i in info}
    links = [i[12].decode() for i in info]
    pos = np.empty((len(Q), nj, 3))
    rot = np.empty((len(Q), nj, 3, 3))
    for n, q in enumerate(Q):
        for name, v in zip(names, q, strict=True):
            p.resetJointState(rid, jmap[name], float(v), physicsClientId=cid)
        states = p.getLinkStates(
            rid, list(range(nj)), computeForwardKinematics=1, physicsClientId=cid
        )
        # Indices 4/5: the URDF link frame (not the inertial frame at 0/1).
        pos[n] = [s[4] for s in states]
        rot[n] = [np.reshape(p.getMatrixFromQuaternion(s[5]), (3, 3)) for s in states]
    p.removeBody(rid, physicsClientId=cid)
    return links, pos, rot


def _check_against_pybullet(cid, urdf, kin: Kinematics, Q):
    links, pos, rot = _pybullet_link_poses(cid, urdf, kin.joint_names, Q)
    F = kin.batch_fk(Q, links)
    P = np.stack([F[k][:, :3, 3] for k in links], axis=1)
    R = np.stack([F[k][:, :3, :3] for k in links], axis=1)
    assert np.abs(P - pos).max() < 1e-6
    assert np.abs(R - rot).max() < 1e-5


@pytest.mark.parametrize("name", ROBOTS)
def test_fk_matches_pybullet_on_1000_random_configurations(bullet, name):
    robot = load_robot(name)
    kin = robot.kinematics()
    Q = np.random.default_rng(7).uniform(robot.lower, robot.upper, (1000, robot.dof))
    _check_against_pybullet(bullet, str(robot.urdf_path), kin, Q)


@pytest.mark.parametrize("side", ["right", "left"])
def test_human_hand_fk_matches_pybullet(bullet, tmp_path, side):
    hand = HumanHand(side)
    urdf = hand.write_urdf(tmp_path / "hand.urdf")
    kin = hand.kinematics
    Q = np.random.default_rng(3).uniform(kin.lower, kin.upper, (1000, kin.dof))
    _check_against_pybullet(bullet, str(urdf), kin, Q)


@pytest.mark.parametrize("name", ROBOTS)
def test_single_fk_matches_batch_fk(name):
    robot = load_robot(name)
    kin = robot.kinematics()
    Q = np.random.default_rng(11).uniform(robot.lower, robot.upper, (20, robot.dof))
    batch = kin.batch_fk(Q)
    for n in range(len(Q)):
        single = kin.fk(Q[n])
        for f in kin.frame_names:
            np.testing.assert_allclose(single[f], batch[f][n], atol=1e-10)
    f = robot.arm_tips[next(iter(robot.arms))]
    np.testing.assert_allclose(kin.frame_pose(Q[0], f), batch[f][0], atol=1e-10)


def test_batch_fk_applies_root_transform():
    robot = load_robot("albert")
    kin = robot.kinematics()
    rng = np.random.default_rng(5)
    Q = rng.uniform(robot.lower, robot.upper, (4, robot.dof))
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T[:3, 3] = [1.0, 2.0, 3.0]
    a = kin.batch_fk(Q, ["right/tcp"])["right/tcp"]
    b = kin.batch_fk(Q, ["right/tcp"], T_w_root=T)["right/tcp"]
    np.testing.assert_allclose(b, T @ a, atol=1e-12)


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_matches_finite_differences(name):
    robot = load_robot(name)
    kin = robot.kinematics()
    rng = np.random.default_rng(2)
    h = 1e-6
    for side in robot.arms:
        frame = robot.arm_tips[side]
        q = rng.uniform(robot.lower, robot.upper)
        J = kin.jacobian(q, frame)
        assert J.shape == (6, robot.dof)
        T0 = kin.frame_pose(q, frame)
        for i in range(robot.dof):
            dq = np.zeros(robot.dof)
            dq[i] = h
            T1 = kin.frame_pose(q + dq, frame)
            v = (T1[:3, 3] - T0[:3, 3]) / h
            W = (T1[:3, :3] @ T0[:3, :3].T - np.eye(3)) / h
            w = np.array([W[2, 1], W[0, 2], W[1, 0]])
            np.testing.assert_allclose(J[:3, i], v, atol=1e-4)
            np.testing.assert_allclose(J[3:, i], w, atol=1e-4)


def _reachable_targets(robot, kin, side, n, rng):
    chain = list(robot.arms[side])
    Q = np.repeat(robot.home[None], n, axis=0)
    Q[:, chain] = rng.uniform(robot.lower[chain], robot.upper[chain], (n, len(chain)))
    return kin.batch_fk(Q, [robot.arm_tips[side]])[robot.arm_tips[side]]


def _check_result(robot, kin, side, res, target=None, position=None, direction=None):
    """The reported errors are those of the returned q, and limits hold."""
    chain = list(robot.arms[side])
    others = np.setdiff1d(np.arange(robot.dof), chain)
    assert np.all(res.q >= robot.lower - 1e-12) and np.all(res.q <= robot.upper + 1e-12)
    np.testing.assert_array_equal(res.q[others], robot.home[others])
    T = kin.frame_pose(res.q, robot.arm_tips[side])
    if target is not None:
        pe = np.linalg.norm(T[:3, 3] - target[:3, 3])
        c = np.clip((np.trace(target[:3, :3] @ T[:3, :3].T) - 1) / 2, -1, 1)
        ae = np.arccos(c)
    else:
        pe = np.linalg.norm(T[:3, 3] - position)
        ae = np.arccos(np.clip(T[:3, 2] @ direction, -1, 1))
    assert abs(pe - res.pos_err) < 1e-9
    assert abs(ae - res.ang_err) < 1e-6
    assert res.success == bool(pe < 1e-3 and ae < np.deg2rad(0.5))
    return pe, ae


def _ik_success_rate(name, side, n, seed):
    robot = load_robot(name)
    kin = robot.kinematics()
    rng = np.random.default_rng(seed)
    targets = _reachable_targets(robot, kin, side, n, rng)
    ok = 0
    for k, T in enumerate(targets):
        res = kin.ik(side, robot.arm_tips[side], T, q_seed=robot.home, rng=k)
        _check_result(robot, kin, side, res, target=T)
        ok += res.success
    return ok / n


@pytest.mark.parametrize(("name", "side"), ARMS)
def test_ik_full_pose_succeeds_on_random_reachable_poses(name, side):
    assert _ik_success_rate(name, side, 1000, seed=13) >= 0.99


@pytest.mark.parametrize(("name", "side"), ARMS)
def test_ik_position_and_direction(name, side):
    robot = load_robot(name)
    kin = robot.kinematics()
    rng = np.random.default_rng(17)
    targets = _reachable_targets(robot, kin, side, 100, rng)
    ok = 0
    for k, T in enumerate(targets):
        res = kin.ik(
            side,
            robot.arm_tips[side],
            position=T[:3, 3],
            direction=T[:3, 2],
            q_seed=robot.home,
            rng=k,
        )
        _check_result(robot, kin, side, res, position=T[:3, 3], direction=T[:3, 2])
        ok += res.success
    assert ok >= 99


@pytest.mark.parametrize(("name", "side"), ARMS)
def test_ik_reports_unreachable_poses_as_failures(name, side):
    robot = load_robot(name)
    kin = robot.kinematics()
    rng = np.random.default_rng(19)
    d = rng.normal(size=(100, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    base = kin.frame_pose(robot.home, robot.arm_tips[side])[:3, 3]
    for k in range(100):
        T = np.eye(4)
        T[:3, 3] = base + 3.0 * d[k]
        res = kin.ik(side, robot.arm_tips[side], T, q_seed=robot.home, rng=k)
        assert not res.success
        assert res.pos_err > 1.0
        _check_result(robot, kin, side, res, target=T)


def test_ik_without_enough_iterations_reports_failure_honestly():
    # Within reach, but two iterations and no restarts cannot converge from home: the result must
    # say so, with the true errors of the returned configuration.
    robot = load_robot("adero")
    kin = robot.kinematics()
    targets = _reachable_targets(robot, kin, "left", 30, np.random.default_rng(23))
    failures = 0
    for k, T in enumerate(targets):
        res = kin.ik("left", "left/tcp", T, q_seed=robot.home, rng=k, max_iter=2, restarts=0)
        _check_result(robot, kin, "left", res, target=T)
        failures += not res.success
    assert failures >= 25


def test_ik_is_deterministic_for_a_seed():
    robot = load_robot("albert")
    kin = robot.kinematics()
    T = _reachable_targets(robot, kin, "right", 1, np.random.default_rng(29))[0]
    a = kin.ik("right", "right/tcp", T, q_seed=robot.home, rng=np.random.default_rng(5))
    b = kin.ik("right", "right/tcp", T, q_seed=robot.home, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a.q, b.q)
    assert a.iterations == b.iterations


def test_kinematics_rejects_bad_input():
    robot = load_robot("albert")
    kin = robot.kinematics()
    with pytest.raises(ValueError, match=r"\(16,\)"):
        kin.fk(np.zeros(3))
    with pytest.raises(ValueError, match=r"\(n, 16\)"):
        kin.batch_fk(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="target"):
        kin.ik("right", "right/tcp", np.eye(3))
    with pytest.raises(ValueError, match="direction"):
        kin.ik("right", "right/tcp", position=np.zeros(3))
    from pbd._errors import ValidationError

    with pytest.raises(ValidationError, match="unknown frame"):
        kin.frame_pose(robot.home, "right/nose")
    with pytest.raises(ValidationError, match="unknown chain"):
        kin.ik("left", "right/tcp", np.eye(4))
