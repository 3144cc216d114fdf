"""Constraint checks on replayed plans, and robot link poses for plan files.

:func:`check_constraints` evaluates the constraints of a strategy graph on the *simulated*
world states of a :class:`ReplayResult`: each constraint set comes with the time window in which
it must hold (a node's time, an arc's duration); a state builder turns the replayed joint
positions and object poses into an :class:`pbd.constraints.ArrayWorldState`; each constraint's
``satisfied(state, tol)`` is counted over the window. :class:`ReplayStateBuilder` is the default
builder: robot frames by forward kinematics of the simulated joints (so they agree with the
planner's frames), object frames through the scene's :class:`pbd.world.FrameTree` at the
simulated object poses, plus any fixed extra frames (start frames of the graph).

Constraints that need more than poses and joints (forces, contacts, collisions, grasp quality)
cannot be evaluated from a replay; they are reported as unchecked with the reason instead of
failing the check.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.constraints import (
    ArrayWorldState,
    Constraint,
    DirectionConstraint,
    OrientationConstraint,
    WorldState,
)
from pbd.io import Plan, write_plan
from pbd.simulation._replay import ReplayResult
from pbd.world import WORLD, Robot, Scene

#: Constraint types whose regions are in radians (``angle_tol`` of :func:`check_constraints`).
_ANGULAR = (OrientationConstraint, DirectionConstraint)

StateBuilder = Callable[[ReplayResult, NDArray[np.intp], Sequence[str]], WorldState]


@dataclass(frozen=True)
class ConstraintOutcome:
    """How one constraint fared over its window.

    Attributes
    ----------
    constraint_id : str
    window : tuple of float
        ``(start, end)``, s.
    n_states : int
        Replay samples inside the window.
    n_satisfied : int
    max_distance : float
        Largest constraint distance (Eq. 3.1) in the window (0 if none).
    first_violation : float or None
        Time of the first violating sample, s.
    error : str
        Why the constraint could not be evaluated (empty when it was).
    """

    constraint_id: str
    window: tuple[float, float]
    n_states: int
    n_satisfied: int
    max_distance: float
    first_violation: float | None
    error: str = ""

    @property
    def checked(self) -> bool:
        """Whether the constraint was evaluated."""
        return not self.error

    @property
    def holds(self) -> bool:
        """Evaluated and satisfied at every sample of the window."""
        return self.checked and self.n_satisfied == self.n_states


@dataclass(frozen=True)
class ConstraintCheck:
    """Result of :func:`check_constraints`.

    Attributes
    ----------
    ok : bool
        Every evaluated constraint held in its whole window.
    outcomes : tuple of ConstraintOutcome
    reason : str
        The violated constraints with their first violation time (empty if ok).
    """

    ok: bool
    outcomes: tuple[ConstraintOutcome, ...]
    reason: str

    @property
    def unchecked(self) -> tuple[ConstraintOutcome, ...]:
        """Outcomes of constraints that could not be evaluated."""
        return tuple(o for o in self.outcomes if not o.checked)


class ReplayStateBuilder:
    """Build world states from a replay: robot frames by FK, object frames by the frame tree.

    Parameters
    ----------
    robot : Robot
    scene : Scene
        Supplies the frame tree and the robot base pose.
    extra_poses : mapping of str to array (4, 4), optional
        Fixed frames the graph refers to that are neither robot nor scene frames (start
        frames).
    """

    def __init__(
        self, robot: Robot, scene: Scene, extra_poses: Mapping[str, ArrayLike] | None = None
    ) -> None:
        self.robot = robot
        self.kin = robot.kinematics()
        self.tree = scene.frame_tree()
        self.T_world_base = np.asarray(scene.robot.T_world_base, dtype=np.float64)
        self.extra = {k: np.asarray(v, dtype=np.float64) for k, v in (extra_poses or {}).items()}

    def __call__(
        self, replay: ReplayResult, idx: NDArray[np.intp], frames: Sequence[str]
    ) -> ArrayWorldState:
        """World state of the replay samples ``idx`` with poses of ``frames``."""
        Q = replay.positions[idx]
        robot_frames = [f for f in frames if f in self.kin.frame_names]
        poses: dict[str, NDArray[np.float64]] = dict(
            self.kin.batch_fk(Q, robot_frames, T_w_root=self.T_world_base)
        )
        objects = {o: T[idx] for o, T in replay.object_poses.items()}
        for f in frames:
            if f in poses:
                continue
            if f == WORLD:
                poses[f] = np.eye(4)
            elif f in self.extra:
                poses[f] = self.extra[f]
            elif f in self.tree:
                poses[f] = self.tree.world_poses(f, objects)
            else:
                raise PbdError(f"unknown frame {f!r} (not a robot, scene or extra frame)")
        joints = {j: Q[:, i] for i, j in enumerate(self.robot.joint_names)}
        return ArrayWorldState(poses=poses, joints=joints, times=replay.times[idx], n=len(idx))


def check_constraints(
    replay: ReplayResult,
    constraints_by_time_window: Sequence[tuple[tuple[float, float], Sequence[Constraint]]],
    state_builder: StateBuilder,
    *,
    tol: float = 1e-3,
    angle_tol: float | None = None,
) -> ConstraintCheck:
    """Check that constraint sets hold on the replayed states in their time windows.

    Parameters
    ----------
    replay : ReplayResult
    constraints_by_time_window : sequence of ((start, end), constraints)
        Each constraint set with the window (s, plan time) in which it must hold.
    state_builder : callable (replay, indices (m,), frame ids) -> WorldState
        E.g. a :class:`ReplayStateBuilder`.
    tol : float
        Distance (region units: m, rad) within which a value counts as inside its region.
    angle_tol : float, optional
        Tolerance of the orientation and direction constraints (rad), default ``tol``.

    Returns
    -------
    ConstraintCheck
    """
    outcomes = []
    for (t0, t1), constraints in constraints_by_time_window:
        idx = np.flatnonzero((replay.times >= t0 - 1e-9) & (replay.times <= t1 + 1e-9))
        if idx.size == 0 or not constraints:
            outcomes += [ConstraintOutcome(c.id, (t0, t1), 0, 0, 0.0, None) for c in constraints]
            continue
        frames = sorted({f for c in constraints for f in c.frames})
        try:
            state: WorldState | None = state_builder(replay, idx, frames)
        except PbdError:
            state = None  # some frame is not a pose (a body name): evaluate one by one
        for c in constraints:
            try:
                st = state if state is not None else state_builder(replay, idx, list(c.frames))
                t = angle_tol if angle_tol is not None and isinstance(c, _ANGULAR) else tol
                sat = np.asarray(c.satisfied(st, t), dtype=bool)
                dist = np.asarray(c.distance(st), dtype=np.float64)
            except PbdError as exc:
                outcomes.append(
                    ConstraintOutcome(c.id, (t0, t1), int(idx.size), 0, 0.0, None, str(exc))
                )
                continue
            bad = np.flatnonzero(~sat)
            outcomes.append(
                ConstraintOutcome(
                    c.id,
                    (float(t0), float(t1)),
                    int(idx.size),
                    int(sat.sum()),
                    float(np.max(dist)) if dist.size else 0.0,
                    float(replay.times[idx[bad[0]]]) if bad.size else None,
                )
            )
    failed = [o for o in outcomes if o.checked and not o.holds]
    reason = "; ".join(
        f"{o.constraint_id} violated at t={o.first_violation:.3f} s "
        f"({o.n_states - o.n_satisfied}/{o.n_states} samples, max distance {o.max_distance:.4g})"
        for o in failed
    )
    return ConstraintCheck(not failed, tuple(outcomes), reason)


def robot_link_poses(
    robot: Robot, plan: Plan
) -> tuple[dict[str, NDArray[np.float64]], dict[str, str | None]]:
    """World poses ``(n, 4, 4)`` of every robot link along ``plan`` and the link parents.

    The pair is what :func:`pbd.io.write_plan` takes as ``link_poses`` / ``link_parents``.
    """
    kin = robot.kinematics()
    links = [ln for ln in robot.link_names if ln in kin.frame_names]
    poses = kin.batch_fk(plan.positions, links, T_w_root=plan.T_world_base)
    return dict(poses), {ln: robot.link_parents.get(ln) for ln in links}


def write_robot_plan(
    path: str | os.PathLike[str], plan: Plan, robot: Robot, scene_yaml: str
) -> None:
    """:func:`pbd.io.write_plan` with the robot's URDF and link transforms filled in."""
    poses, parents = robot_link_poses(robot, plan)
    write_plan(path, plan, robot.urdf_text, scene_yaml, link_poses=poses, link_parents=parents)
