"""Execution check of a plan in physics simulation (DESIGN §6 dynamics mode, thesis §3.4.4).

:func:`replay` drives the robot of a :class:`PhysicsWorld` along a :class:`pbd.io.Plan` with
pybullet's joint position controller (``setJointMotorControlArray(POSITION_CONTROL)``, a PD law
on position and velocity error with a force limit per joint, like the position controller of the
thesis's ODE simulation), at the fixed time step of the world, and reports what happened:

* tracking: joint error (rad, largest over the joints) and TCP position error (m, largest over
  the arm tips) at every plan sample;
* object poses at every plan sample (so a pushed or dropped object is visible);
* unexpected contacts, per body pair with the first time and the deepest penetration. A contact
  of the robot with an object is expected while that object is attached and within
  ``grasp_window`` s of its attachment's start or end (the hand closes and opens there); a
  contact of an attached object with anything but the robot is expected within ``grasp_window``
  of its attachment's end (placing it) and start (lifting it). Everything else — the robot
  touching the table, another object or the floor — is a failure unless the pair is listed in
  ``allowed_contacts``;
* whether the goal is reached: after a settling time the final joint positions, TCP poses and
  object poses are compared with the plan's last sample.

Bodies of revolution (an object model's ``symmetry_axis``: bottles, cans) are recorded turned
about their axis to the plan's orientation (:func:`pbd.spatial.matrix_closest_about_axis`): a
bottle that spins 5-10° about its axis as the hand lets go of it is where the plan put it,
and the constraints re-checked on the replay (relative to its opening frame, say) should see
it so. No sensor could tell the two apart.

Grasps: when the plan says an object is attached to a robot frame, a fixed pybullet constraint
(``createConstraint(JOINT_FIXED)``) is created at the current relative pose and removed at the
end of the attachment. We do not rely on contact friction: the generated hands close to a
posture, not to a force, and a friction grasp in pybullet would make every transport test depend
on contact parameters instead of on the plan.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.io import Plan
from pbd.simulation._world import ROBOT, BodyContact, PhysicsWorld
from pbd.spatial import angle_between, invert_transform, matrix_closest_about_axis

#: Default PD gains of pybullet's position controller (dimensionless: pybullet scales them by
#: the time step internally).
POSITION_GAIN = 0.3
VELOCITY_GAIN = 1.0


@dataclass(frozen=True)
class ContactEvent:
    """Unexpected contacts between two bodies during a replay.

    Attributes
    ----------
    body_a, link_a, body_b, link_b : str
        The pair (first contact's links).
    first_time : float
        Plan time of the first contact, s.
    steps : int
        Number of simulation steps with contact.
    min_distance : float
        Deepest signed distance, m (negative: penetration).
    """

    body_a: str
    link_a: str
    body_b: str
    link_b: str
    first_time: float
    steps: int
    min_distance: float

    def describe(self) -> str:
        """``robot/right_palm - table/base at t=1.25 s (depth 3.1 mm)``."""
        return (
            f"{self.body_a}/{self.link_a} - {self.body_b}/{self.link_b} at "
            f"t={self.first_time:.3f} s (depth {max(-self.min_distance, 0) * 1e3:.1f} mm)"
        )


@dataclass(frozen=True, eq=False)
class ReplayResult:
    """What happened when a plan was executed in simulation.

    Attributes
    ----------
    success : bool
        No unexpected contact, tracking within tolerance, goal reached.
    reason : str
        Why not (empty on success); the failures joined with ``; ``.
    times : ndarray, shape (n,)
        Plan sample times, s.
    positions : ndarray, shape (n, dof)
        Simulated joint positions at the samples, rad.
    joint_error : ndarray, shape (n,)
        Largest absolute joint tracking error per sample, rad.
    tcp_error : ndarray, shape (n,)
        Largest TCP position error over the arm tips per sample, m (plan FK vs simulation).
    frame_poses : Mapping[str, ndarray (n, 4, 4)]
        Simulated world poses of the robot's named frames.
    object_poses : Mapping[str, ndarray (n, 4, 4)]
        Simulated world poses of every scene object.
    contacts : tuple of ContactEvent
        Unexpected contacts.
    final_joint_error : float
        After settling, rad.
    final_tcp_error : float
        After settling, m.
    final_object_errors : Mapping[str, tuple of float]
        Object -> (position error m, angle error rad) after settling, against the plan's last
        sample.
    """

    success: bool
    reason: str
    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    joint_error: NDArray[np.float64]
    tcp_error: NDArray[np.float64]
    frame_poses: Mapping[str, NDArray[np.float64]]
    object_poses: Mapping[str, NDArray[np.float64]]
    contacts: tuple[ContactEvent, ...] = ()
    final_joint_error: float = 0.0
    final_tcp_error: float = 0.0
    final_object_errors: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def colliding_bodies(self) -> set[str]:
        """Names of every body in an unexpected contact."""
        return {b for c in self.contacts for b in (c.body_a, c.body_b)}


def _interp(times: NDArray, X: NDArray, query: NDArray) -> NDArray:
    i = np.clip(np.searchsorted(times, query, side="right") - 1, 0, max(times.size - 2, 0))
    if times.size == 1:
        return np.repeat(X, query.size, axis=0)
    f = np.clip((query - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0)[:, None]
    return X[i] + f * (X[i + 1] - X[i])


def _pair_allowed(c: BodyContact, allowed: Collection[tuple[str, str]]) -> bool:
    keys = {(c.body_a, c.body_b), (c.body_b, c.body_a)}
    keys |= {(f"{c.body_a}/{c.link_a}", c.body_b), (c.body_b, f"{c.body_a}/{c.link_a}")}
    keys |= {(f"{c.body_a}/{c.link_a}", f"{c.body_b}/{c.link_b}")}
    keys |= {(f"{c.body_b}/{c.link_b}", f"{c.body_a}/{c.link_a}")}
    return bool(keys & set(allowed))


def replay(
    world: PhysicsWorld,
    plan: Plan,
    *,
    position_gains: float | ArrayLike = POSITION_GAIN,
    velocity_gains: float | ArrayLike = VELOCITY_GAIN,
    max_force: float | ArrayLike | None = None,
    substeps: int = 1,
    settle: float = 0.5,
    allowed_contacts: Collection[tuple[str, str]] = (),
    grasp_window: float = 0.3,
    contact_tol: float = 0.0,
    tracking_tol: float = 0.05,
    goal_joint_tol: float = 0.02,
    goal_position_tol: float = 0.01,
    goal_angle_tol: float = math.radians(5.0),
    grasp_force: float = 1e4,
    touch_from: Mapping[str, float] | None = None,
) -> ReplayResult:
    """Execute ``plan`` in ``world`` and check it (see the module docstring).

    Parameters
    ----------
    world : PhysicsWorld
        Its robot must have the plan's joints; it is reset to the plan's first sample.
    plan : Plan
    position_gains, velocity_gains : float or array_like (dof,)
        pybullet position-controller gains.
    max_force : float or array_like (dof,), optional
        Force/torque limit per joint (N, N m); default the URDF effort limits.
    substeps : int
        pybullet sub-steps per time step (``numSubSteps``).
    settle : float
        Time the final target is held before the goal check, s.
    allowed_contacts : collection of (str, str)
        Body pairs whose contacts are not failures (names ``robot``, instance names, ``floor``;
        ``body/link`` narrows a side to one link).
    grasp_window : float
        Time around attachment start and end in which contacts with the grasped object are
        expected, s.
    contact_tol : float
        Points with signed distance <= this count as contact, m.
    tracking_tol : float
        Largest TCP tracking error allowed during the motion, m.
    goal_joint_tol, goal_position_tol, goal_angle_tol : float
        Final joint (rad), TCP and object position (m) and object angle (rad) tolerances.
    grasp_force : float
        Force limit of the grasp constraints, N.
    touch_from : mapping str -> float, optional
        Object -> time (s) from which the robot may touch it until its attachment ends (the
        planner lets the hand touch an object it is about to grasp from the start of the
        approach, :attr:`pbd.planning.ScenePlan.touch_from`); a contact that moves the object
        still fails the object-pose check.

    Returns
    -------
    ReplayResult
    """
    robot = world.robot
    touch = dict(touch_from or {})
    if tuple(plan.joint_names) != tuple(robot.joint_names):
        raise ValueError(
            f"plan joints {plan.joint_names[:3]}... differ from robot {robot.name!r} joints"
        )
    c, pb = world.client, world.pb
    dof = robot.dof
    kp = np.broadcast_to(np.asarray(position_gains, dtype=float), (dof,)).tolist()
    kd = np.broadcast_to(np.asarray(velocity_gains, dtype=float), (dof,)).tolist()
    forces = world.max_forces if max_force is None else np.broadcast_to(max_force, (dof,))
    forces = np.asarray(forces, dtype=float).tolist()
    c.setPhysicsEngineParameter(numSubSteps=int(substeps), deterministicOverlappingPairs=1)
    dt = world.time_step

    world.set_configuration(plan.positions[0])
    for name, T in plan.object_poses.items():
        if name in world.bodies and not world.fixed[name]:
            world.set_object_pose(name, T[0])
    t0 = float(plan.times[0])
    n_motion = int(math.ceil(plan.duration / dt - 1e-9))
    n_total = n_motion + int(math.ceil(settle / dt))
    t_sim = t0 + dt * np.arange(1, n_total + 1)
    Q_ref = _interp(plan.times, plan.positions, t_sim)
    V_ref = np.gradient(Q_ref, dt, axis=0) if n_total > 1 else np.zeros_like(Q_ref)
    V_ref[t_sim >= plan.times[-1]] = 0.0
    # Record at the first simulation step at or after each plan sample.
    rec = np.clip(np.ceil((plan.times - t0) / dt - 1e-9).astype(int) - 1, 0, n_total - 1)
    rec_at: dict[int, list[int]] = {}
    for i, k in enumerate(rec.tolist()):
        rec_at.setdefault(k, []).append(i)

    tips = list(robot.arm_tips.values())
    objects = list(world.scene.names)
    n = plan.n
    Qs = np.zeros((n, dof))
    frame_names = list(robot.frames)
    Fs = {f: np.zeros((n, 4, 4)) for f in frame_names}
    Os = {o: np.zeros((n, 4, 4)) for o in objects}
    grasps: dict[str, int] = {}
    events: dict[tuple[str, str], list] = {}
    spans = [(a.object, a.start, a.end) for a in plan.attachments]

    for k in range(n_total):
        t = float(t_sim[k])
        for a in plan.attachments:
            # A grasp that lasts to the end of the plan also holds while settling.
            holds = a.start <= t and (t <= a.end or a.end >= plan.times[-1])
            if holds and a.object not in grasps:
                grasps[a.object] = world.attach(a.object, a.link, grasp_force)
            elif not holds and a.object in grasps and t > a.end:
                world.detach(a.object, grasps.pop(a.object))
        c.setJointMotorControlArray(
            world.robot_id,
            world.joint_ids,
            pb.POSITION_CONTROL,
            targetPositions=Q_ref[k].tolist(),
            targetVelocities=V_ref[k].tolist(),
            positionGains=kp,
            velocityGains=kd,
            forces=forces,
        )
        world.step()
        contacts = world.contacts(ROBOT, contact_tol)
        for g in grasps:
            contacts += [x for x in world.contacts(g, contact_tol) if x.body_b != ROBOT]
        for x in contacts:
            if _expected(x, t, grasps, spans, grasp_window, allowed_contacts, touch):
                continue
            key = (x.body_a, x.body_b)
            ev = events.get(key)
            if ev is None:
                events[key] = [x.link_a, x.link_b, t, 1, x.distance, k]
            else:
                if ev[5] != k:
                    ev[3] += 1
                    ev[5] = k
                ev[4] = min(ev[4], x.distance)
        for i in rec_at.get(k, ()):
            Qs[i] = world.configuration()
            for f in frame_names:
                Fs[f][i] = world.robot_frame_pose(f)
            for o in objects:
                Os[o][i] = world.object_pose(o)

    # Bodies of revolution: the spin about the axis is not part of the pose.
    models = world.scene.models
    axes = {
        o: models[o].symmetry_axis
        for o in objects
        if o in models and models[o].symmetry_axis is not None and o in plan.object_poses
    }
    for o, axis in axes.items():
        Os[o][:, :3, :3] = matrix_closest_about_axis(
            Os[o][:, :3, :3], plan.object_poses[o][:, :3, :3], axis
        )
    q_final = world.configuration()
    kin = robot.kinematics()
    T_plan_tips = kin.batch_fk(plan.positions, tips, T_w_root=world.scene.robot.T_world_base)
    joint_err = np.abs(Qs - plan.positions).max(axis=1) if dof else np.zeros(n)
    tcp_err = np.zeros(n)
    final_tcp = 0.0
    for tip in tips:
        e = np.linalg.norm(Fs[tip][:, :3, 3] - T_plan_tips[tip][:, :3, 3], axis=1)
        tcp_err = np.maximum(tcp_err, e)
        final_tcp = max(
            final_tcp,
            float(np.linalg.norm(world.robot_frame_pose(tip)[:3, 3] - T_plan_tips[tip][-1, :3, 3])),
        )
    final_joint = float(np.abs(q_final - plan.positions[-1]).max()) if dof else 0.0
    final_obj: dict[str, tuple[float, float]] = {}
    for name, T in plan.object_poses.items():
        if name not in world.bodies:
            continue
        T_sim = world.object_pose(name).copy()
        if name in axes:
            T_sim[:3, :3] = matrix_closest_about_axis(T_sim[:3, :3], T[-1, :3, :3], axes[name])
        final_obj[name] = (
            float(np.linalg.norm(T_sim[:3, 3] - T[-1, :3, 3])),
            float(angle_between(T_sim[:3, :3], T[-1, :3, :3])),
        )
    for g, cid in list(grasps.items()):
        world.detach(g, cid)

    contact_events = tuple(
        ContactEvent(a, ev[0], b, ev[1], float(ev[2]), int(ev[3]), float(ev[4]))
        for (a, b), ev in sorted(events.items(), key=lambda kv: kv[1][2])
    )
    reasons = []
    if contact_events:
        reasons.append("unexpected contact " + ", ".join(e.describe() for e in contact_events))
    if n and tcp_err.max() > tracking_tol:
        i = int(np.argmax(tcp_err))
        reasons.append(
            f"TCP tracking error {tcp_err[i] * 1e3:.1f} mm at t={plan.times[i]:.3f} s "
            f"(limit {tracking_tol * 1e3:.1f} mm)"
        )
    if final_joint > goal_joint_tol or final_tcp > goal_position_tol:
        reasons.append(
            f"goal configuration not reached (joint error {final_joint:.4f} rad, TCP "
            f"{final_tcp * 1e3:.1f} mm)"
        )
    for name, (dp, da) in final_obj.items():
        if dp > goal_position_tol or da > goal_angle_tol:
            reasons.append(
                f"object {name} ends {dp * 1e3:.1f} mm / {math.degrees(da):.1f} deg from its "
                "planned pose"
            )
    return ReplayResult(
        success=not reasons,
        reason="; ".join(reasons),
        times=plan.times.copy(),
        positions=Qs,
        joint_error=joint_err,
        tcp_error=tcp_err,
        frame_poses=MappingProxyType(Fs),
        object_poses=MappingProxyType(Os),
        contacts=contact_events,
        final_joint_error=final_joint,
        final_tcp_error=final_tcp,
        final_object_errors=MappingProxyType(final_obj),
    )


def _expected(
    x: BodyContact,
    t: float,
    grasps: Mapping[str, int],
    attachments: list[tuple[str, float, float]],
    window: float,
    allowed: Collection[tuple[str, str]],
    touch: Mapping[str, float] | None = None,
) -> bool:
    if allowed and _pair_allowed(x, allowed):
        return True
    if x.body_a == ROBOT:
        if x.body_b in grasps:
            return True
        t0 = (touch or {}).get(x.body_b)
        return any(
            o == x.body_b and min(s, t0 if t0 is not None else s) - window <= t <= e + window
            for o, s, e in attachments
        )
    # An attached object touching the world: expected only while it is picked up or put down.
    return any(
        o == x.body_a and (abs(t - s) <= window or abs(t - e) <= window) for o, s, e in attachments
    )


def relative_pose_error(
    T_a: NDArray[np.float64], T_b: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Position (m) and angle (rad) of ``inv(T_a) @ T_b`` for pose stacks ``(n, 4, 4)``."""
    R = invert_transform(T_a) @ T_b
    return np.linalg.norm(R[..., :3, 3], axis=-1), angle_between(R[..., :3, :3], np.eye(3))
