"""Forward kinematics, frame Jacobians and inverse kinematics of robots and the human hand.

Single configurations go through Pinocchio (``pin``; about a microsecond per FK or Jacobian in
C++, a few microseconds from Python); batches of ``n`` configurations go through
:class:`KinematicTree`, a numpy re-implementation of the same joint tree vectorised over ``n``
(a loop over joints, not over configurations). Both read the same Pinocchio model built from the
URDF, so they agree to rounding; the tests also check both against pybullet.

Inverse kinematics (used by goal sampling, DESIGN.md §6, thesis §3.4.2) is damped least squares
(Levenberg-Marquardt damping that grows with the error) over the joints of one arm chain, with
joint-limit clamping after every step and seeded random restarts. A target is a full pose, or a
position plus a direction that one axis of the frame must point along (the thesis's direction
constraints, §3.1.2). A result is reported as a success only when a fresh FK of the returned
configuration is within the tolerances (default 1 mm and 0.5 degrees); otherwise ``success`` is
``False`` and the best configuration found is returned for inspection.

Conventions: configurations ``q`` are ``(dof,)`` in the order of ``Kinematics.joint_names``
(Pinocchio's depth-first order); every joint has one coordinate (continuous joints are turned into
revolute joints with limits by the robot loader). Jacobians are ``(6, dof)`` with rows
``[v; omega]`` of the frame origin, expressed in world-aligned axes (Pinocchio's
``LOCAL_WORLD_ALIGNED``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pbd._errors import ValidationError
from pbd.world._urdf_gen import strip_geometry

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True, eq=False)
class IKResult:
    """Outcome of an inverse kinematics query.

    Attributes
    ----------
    success : bool
        ``True`` only if the returned ``q`` reaches the target within the tolerances.
    q : ndarray, shape (dof,)
        The full configuration (joints outside the chain keep their seed values).
    pos_err : float
        Position error of the returned ``q`` in metres.
    ang_err : float
        Orientation error (full pose) or direction error (position + direction) in radians.
    iterations : int
        Damped-least-squares iterations over all restarts.
    restarts : int
        Random restarts used (0 if the seed converged).
    """

    success: bool
    q: NDArray[np.float64]
    pos_err: float
    ang_err: float
    iterations: int
    restarts: int


def _rodrigues(axis: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrices ``(n, 3, 3)`` about a fixed unit ``axis`` by angles ``q`` ``(n,)``."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s = np.sin(q)[:, None, None]
    c = np.cos(q)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


class KinematicTree:
    """Vectorised forward kinematics of a Pinocchio model whose joints have one coordinate each.

    Parameters
    ----------
    model : pinocchio.Model
        Joints must be 1-DOF revolute or prismatic (any axis).
    """

    def __init__(self, model: pin.Model):
        data = model.createData()
        nj = model.njoints
        self.njoints = nj
        self.nq = model.nq
        self.parents = np.array([model.parents[j] for j in range(nj)], dtype=np.intp)
        self.M = np.stack([model.jointPlacements[j].homogeneous for j in range(nj)])
        self.idx_q = np.array([model.joints[j].idx_q for j in range(nj)], dtype=np.intp)
        self.axis = np.zeros((nj, 3))
        self.revolute = np.zeros(nj, dtype=bool)
        q0 = pin.neutral(model)
        for j in range(1, nj):
            if model.joints[j].nq != 1 or model.joints[j].nv != 1:
                raise ValidationError(
                    f"joint {model.names[j]!r} has {model.joints[j].nq} coordinates; "
                    "only 1-DOF joints are supported"
                )
            # The joint's own motion at unit coordinate reveals its type and axis for any
            # Pinocchio joint class (RX/RY/RZ/unaligned, PX/.../unaligned).
            q = q0.copy()
            q[model.joints[j].idx_q] = 1.0
            pin.forwardKinematics(model, data, q)
            motion = pin.log6(model.jointPlacements[j].inverse() * data.liMi[j])
            w, v = motion.angular, motion.linear
            if np.linalg.norm(w) > 0.5:
                self.revolute[j] = True
                self.axis[j] = w / np.linalg.norm(w)
            else:
                self.axis[j] = v / np.linalg.norm(v)

    def joint_poses(self, Q: ArrayLike, T_w_root: ArrayLike | None = None) -> NDArray[np.float64]:
        """World poses ``(n, njoints, 4, 4)`` of all joint frames for configurations ``(n, nq)``.

        Index 0 is the root (universe) frame, equal to ``T_w_root`` (identity by default,
        ``(4, 4)`` or ``(n, 4, 4)``).
        """
        Q = np.asarray(Q, dtype=np.float64)
        if Q.ndim != 2 or Q.shape[1] != self.nq:
            raise ValueError(f"configurations must have shape (n, {self.nq}), got {Q.shape}")
        n = Q.shape[0]
        out = np.empty((n, self.njoints, 4, 4))
        out[:, 0] = np.eye(4) if T_w_root is None else np.broadcast_to(T_w_root, (n, 4, 4))
        for j in range(1, self.njoints):
            par = out[:, self.parents[j]]
            local = np.broadcast_to(self.M[j], (n, 4, 4)).copy()
            qj = Q[:, self.idx_q[j]]
            if self.revolute[j]:
                local[:, :3, :3] = self.M[j, :3, :3] @ _rodrigues(self.axis[j], qj)
            else:
                local[:, :3, 3] += (self.M[j, :3, :3] @ self.axis[j])[None, :] * qj[:, None]
            out[:, j] = par @ local
        return out


class Kinematics:
    """FK, Jacobians and IK of one kinematic tree (a robot or a hand) from URDF text.

    Parameters
    ----------
    urdf_text : str
        The URDF (geometry is ignored).
    frames : mapping of str to (str, ndarray (4, 4)), optional
        Named frames: name -> (link name, ``T_link_frame``). Every URDF link is also a frame under
        its own name.
    chains : mapping of str to sequence of int, optional
        Named joint chains for IK (e.g. ``{"left": (...), "right": (...)}``), as indices into
        ``joint_names``.

    Notes
    -----
    An instance holds Pinocchio work data that every call overwrites: use one instance per
    thread (processes each build their own).
    """

    def __init__(
        self,
        urdf_text: str,
        frames: Mapping[str, tuple[str, ArrayLike]] | None = None,
        chains: Mapping[str, Sequence[int]] | None = None,
    ):
        self.model = pin.buildModelFromXML(strip_geometry(urdf_text))
        self.tree = KinematicTree(self.model)
        m = self.model
        self.joint_names: tuple[str, ...] = tuple(m.names[j] for j in range(1, m.njoints))
        self.dof = m.nq
        self.lower = np.array(m.lowerPositionLimit, dtype=np.float64)
        self.upper = np.array(m.upperPositionLimit, dtype=np.float64)
        self.link_names: tuple[str, ...] = tuple(
            f.name for f in m.frames if f.type == pin.FrameType.BODY
        )
        self._frame_ids: dict[str, int] = {n: m.getFrameId(n) for n in self.link_names}
        for name, (link, T) in (frames or {}).items():
            if link not in self._frame_ids:
                raise ValidationError(f"frame {name!r} refers to unknown link {link!r}")
            parent = m.frames[self._frame_ids[link]]
            placement = parent.placement * pin.SE3(np.asarray(T, dtype=np.float64))
            fr = pin.Frame(
                name, parent.parentJoint, self._frame_ids[link], placement, pin.FrameType.OP_FRAME
            )
            self._frame_ids[name] = m.addFrame(fr, False)
        self.data = m.createData()
        self.frame_names: tuple[str, ...] = tuple(self._frame_ids)
        self._frame_index = {n: k for k, n in enumerate(self.frame_names)}
        self._fparent = np.array([m.frames[i].parentJoint for i in self._frame_ids.values()])
        self._fplace = np.stack(
            [m.frames[i].placement.homogeneous for i in self._frame_ids.values()]
        )
        self.chains: dict[str, tuple[int, ...]] = {
            k: tuple(int(i) for i in v) for k, v in (chains or {}).items()
        }
        self._reach_cache: dict[tuple[tuple[int, ...], str], float] = {}

    # ----------------------------------------------------------------------------- helpers
    def frame_id(self, name: str) -> int:
        """Pinocchio frame id of a named frame or link."""
        try:
            return self._frame_ids[name]
        except KeyError:
            raise ValidationError(f"unknown frame {name!r}") from None

    def _q(self, q: ArrayLike) -> NDArray[np.float64]:
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (self.dof,):
            raise ValueError(f"configuration must have shape ({self.dof},), got {q.shape}")
        return q

    # ----------------------------------------------------------------------------- FK
    def frame_pose(self, q: ArrayLike, frame: str) -> NDArray[np.float64]:
        """World pose ``(4, 4)`` of one frame at configuration ``q`` ``(dof,)``."""
        fid = self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, self._q(q))
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def fk(
        self, q: ArrayLike, frames: Sequence[str] | None = None
    ) -> dict[str, NDArray[np.float64]]:
        """World poses ``(4, 4)`` of named frames (default: all) at one configuration."""
        pin.forwardKinematics(self.model, self.data, self._q(q))
        names = self.frame_names if frames is None else frames
        return {
            n: pin.updateFramePlacement(self.model, self.data, self.frame_id(n)).homogeneous
            for n in names
        }

    def batch_fk(
        self,
        Q: ArrayLike,
        frames: Sequence[str] | None = None,
        T_w_root: ArrayLike | None = None,
    ) -> dict[str, NDArray[np.float64]]:
        """World poses ``(n, 4, 4)`` of named frames for configurations ``Q`` ``(n, dof)``.

        ``T_w_root`` ``(4, 4)`` or ``(n, 4, 4)`` places the model root (identity by default).
        """
        names = list(self.frame_names if frames is None else frames)
        try:
            sel = np.array([self._frame_index[n] for n in names], dtype=np.intp)
        except KeyError as e:
            raise ValidationError(f"unknown frame {e.args[0]!r}") from None
        P = self.tree.joint_poses(Q, T_w_root)
        T = P[:, self._fparent[sel]] @ self._fplace[sel][None]
        return {n: T[:, k] for k, n in enumerate(names)}

    # ----------------------------------------------------------------------------- Jacobian
    def jacobian(self, q: ArrayLike, frame: str) -> NDArray[np.float64]:
        """Frame Jacobian ``(6, dof)``: rows ``[v; omega]`` of the frame origin, world axes."""
        fid = self.frame_id(frame)
        pin.computeJointJacobians(self.model, self.data, self._q(q))
        pin.updateFramePlacement(self.model, self.data, fid)
        return pin.getFrameJacobian(self.model, self.data, fid, _LWA)

    # ----------------------------------------------------------------------------- IK
    def _chain(self, chain: str | Sequence[int]) -> tuple[int, ...]:
        if isinstance(chain, str):
            if chain not in self.chains:
                raise ValidationError(f"unknown chain {chain!r}; have {sorted(self.chains)}")
            return self.chains[chain]
        return tuple(int(i) for i in chain)

    def _reach(self, idx: tuple[int, ...], fid: int, frame: str) -> float:
        """Upper bound on the distance from the chain's first joint to the frame origin.

        For revolute joints the distance between consecutive joint origins is fixed, so their
        sum (plus the last joint to the frame) bounds the reach; prismatic joints add their
        stroke.
        """
        key = (idx, frame)
        if key not in self._reach_cache:
            m = self.model
            q = pin.neutral(m)
            pin.forwardKinematics(m, self.data, q)
            jids = [m.getJointId(self.joint_names[i]) for i in idx]
            pts = [self.data.oMi[j].translation.copy() for j in jids]
            pts.append(pin.updateFramePlacement(m, self.data, fid).translation.copy())
            reach = float(np.linalg.norm(np.diff(np.array(pts), axis=0), axis=1).sum())
            for i in idx:
                if not self.tree.revolute[jids[idx.index(i)]]:
                    reach += float(self.upper[i] - self.lower[i])
            self._reach_cache[key] = reach
        return self._reach_cache[key]

    def ik(
        self,
        chain: str | Sequence[int],
        frame: str,
        target: ArrayLike | None = None,
        *,
        position: ArrayLike | None = None,
        direction: ArrayLike | None = None,
        axis: ArrayLike = (0.0, 0.0, 1.0),
        q_seed: ArrayLike | None = None,
        rng: np.random.Generator | int | None = 0,
        max_iter: int = 100,
        restarts: int = 30,
        pos_tol: float = 1e-3,
        ang_tol: float = np.deg2rad(0.5),
    ) -> IKResult:
        """Joint values of ``chain`` that bring ``frame`` to a target.

        Parameters
        ----------
        chain : str or sequence of int
            A named chain (e.g. ``"left"``) or joint indices; other joints keep ``q_seed``.
        frame : str
            The frame to place (e.g. ``"right/tcp"``).
        target : ndarray, shape (4, 4), optional
            Full world pose target. Give either ``target`` or ``position`` and ``direction``.
        position : ndarray, shape (3,), optional
            World position target (m).
        direction : ndarray, shape (3,), optional
            World direction that the frame's ``axis`` must point along.
        axis : ndarray, shape (3,)
            The frame axis for ``direction`` targets (default z).
        q_seed : ndarray, shape (dof,), optional
            Start configuration (default: the middle of the joint ranges).
        rng : numpy.random.Generator or int or None
            Source of the restarts (uniform within the chain's limits).
        max_iter, restarts : int
            Iterations per attempt and random restarts after the seed attempt.
        pos_tol, ang_tol : float
            Success tolerances in m and rad.
        """
        idx = self._chain(chain)
        cols = np.array(idx, dtype=np.intp)
        fid = self.frame_id(frame)
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        q = (0.5 * (self.lower + self.upper)).copy() if q_seed is None else self._q(q_seed).copy()
        lo, hi = self.lower[cols], self.upper[cols]
        full = target is not None
        if full:
            T_t = np.asarray(target, dtype=np.float64)
            if T_t.shape != (4, 4):
                raise ValueError(f"target must have shape (4, 4), got {T_t.shape}")
            p_t, R_t = T_t[:3, 3], T_t[:3, :3]
        else:
            if position is None or direction is None:
                raise ValueError("give target (4, 4), or position (3,) and direction (3,)")
            p_t = np.asarray(position, dtype=np.float64).reshape(3)
            d_t = np.asarray(direction, dtype=np.float64).reshape(3)
            d_t = d_t / np.linalg.norm(d_t)
            a_loc = np.asarray(axis, dtype=np.float64).reshape(3)
            a_loc = a_loc / np.linalg.norm(a_loc)
        m, data = self.model, self.data

        def errors(
            qq: NDArray[np.float64],
        ) -> tuple[NDArray[np.float64], NDArray[np.float64], float, float]:
            pin.computeJointJacobians(m, data, qq)
            M = pin.updateFramePlacement(m, data, fid)
            J = pin.getFrameJacobian(m, data, fid, _LWA)[:, cols]
            e_p = p_t - M.translation
            if full:
                e_r = pin.log3(R_t @ M.rotation.T)
                ang = float(np.linalg.norm(e_r))
                Jr = J[3:]
            else:
                a_w = M.rotation @ a_loc
                c = np.cross(a_w, d_t)
                s = float(np.linalg.norm(c))
                ang = float(np.arctan2(s, float(a_w @ d_t)))
                e_r = (
                    c * (ang / s) if s > 1e-12 else (np.zeros(3) if ang < 1.0 else _perp(a_w) * ang)
                )
                # Spinning about the frame axis does not change the direction.
                Jr = J[3:] - np.outer(a_w, a_w @ J[3:])
            Jfull = np.vstack([J[:3], Jr])
            return np.concatenate([e_p, e_r]), Jfull, float(np.linalg.norm(e_p)), ang

        # Unreachable by any configuration: fail at once instead of burning restarts.
        pin.forwardKinematics(m, data, q)
        base = data.oMi[m.getJointId(self.joint_names[idx[0]])].translation
        if np.linalg.norm(p_t - base) > self._reach(idx, fid, frame) + pos_tol:
            _, _, pe, ae = errors(q)
            return IKResult(False, q, pe, ae, 0, 0)

        best = (np.inf, q.copy(), np.inf, np.inf)
        iters = 0
        for attempt in range(restarts + 1):
            if attempt > 0:
                q[cols] = rng.uniform(lo, hi)
            prev = np.inf
            for it in range(max_iter):
                e, J, pe, ae = errors(q)
                iters += 1
                score = pe + 0.1 * ae
                if score < best[0]:
                    best = (score, q.copy(), pe, ae)
                if pe < 0.05 * pos_tol and ae < 0.05 * ang_tol:
                    break
                # Stalled (local minimum or limits): restart early.
                if it >= 20 and it % 10 == 0:
                    if score > 0.95 * prev:
                        break
                    prev = score
                lam2 = 1e-6 + 1e-2 * float(e @ e)
                dq = J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(6), e)
                step = float(np.abs(dq).max())
                if step > 0.5:
                    dq *= 0.5 / step
                q[cols] = np.clip(q[cols] + dq, lo, hi)
            if best[2] < pos_tol and best[3] < ang_tol:
                break
        _, qb, _, _ = best
        _, _, pe, ae = errors(qb)
        ok = bool(pe < pos_tol and ae < ang_tol)
        return IKResult(ok, qb, pe, ae, iters, attempt)


def _perp(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """A unit vector perpendicular to ``a`` (for the antiparallel direction case)."""
    b = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    c = np.cross(a, b)
    return c / np.linalg.norm(c)
