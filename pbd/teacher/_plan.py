"""Interpreting a teacher script into submovements, finger and force ramps, pauses and truth.

The planner walks the phases of a script in order and keeps the *end state* of every body (wrist
poses, postures, forces, object poses, joint values). Each phase turns its target into
increments (:mod:`pbd.teacher._motion`) that start at the phase's start time; targets are always
computed from the end state of the previous phases, so keyframes are exact whatever the timing.

Timing (thesis §4.1.3, DESIGN.md §11): a demonstration starts and ends at rest; every phase with
a ``pause`` is followed by a still period of 0.1-0.5 s (hand, fingers and forces constant); a
phase without a pause blends into the next one, which starts 10-25 % of the shorter duration
early, so the hand does not stop there. Phases last at least 0.75 s (times the duration scale)
so that more than 0.6 s of motion separates consecutive pauses, safely more than δ_Time = 0.5 s
(the slow start and end of a minimum-jerk ramp fall below the Eq. 4.1 thresholds: a weak grasp
or release of 0.65 s moved detectably for only 0.57 s).

Grasping: the fingers close from the preshape towards the grasp posture until they touch the
object (:func:`pbd.world.close_hand` against the object's convex geometry) over the first 70 %
of the phase; the pads touch at 57 %, while the fingers still close the last millimetres, and
fingers that touch squeeze with a force drawn from the phase's range from then to the end of the
phase (closing and squeezing overlap, as in a human grasp). The object is attached when the
fingers touch and from then on receives every increment of the hand.
Releasing ramps the forces to zero over the first 30 % of the phase and detaches the object
then; the fingers open from 20 % on (they start while the last of the force goes).
Pressing moves the fingertip onto the surface (70 %) and then ``depth`` into it while the force
ramps up; the force ramps down during the first quarter of the hand's next motion.

Teacher mistakes (§4.2.1): a *missing* pause removes one scripted pause (the phases blend); an
*extra* pause stops the whole scene once in the middle of a motion phase. The extra stop is a
smooth time warp: the plan clock slows to zero with a minimum-jerk profile, holds for the
pause, and speeds up again, so every stream stands still at once.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from pbd._errors import ValidationError
from pbd.spatial import invert_transform, pose_from_transform, transform_from_pose
from pbd.tasks import Phase, Target
from pbd.teacher._clearance import CLEARANCE, plan_clearance
from pbd.teacher._motion import Increment, Ramp, increment_between, rotation_about
from pbd.world import POSTURES, CollisionWorld, HumanHand, Scene, close_hand

SIDES = ("left", "right")
#: Fingers in glove/tactile order.
FINGERS = ("thumb", "index", "middle", "ring", "little")
_SEGMENTS = {
    "thumb": ("metacarpal", "proximal", "distal"),
    **{f: ("proximal", "middle", "distal") for f in FINGERS[1:]},
}
#: Standard deviation of the per-demo posture variation, rad.
POSTURE_SIGMA = 0.03
#: Rest at the start and at the end of a demonstration, s.
REST_RANGE = (0.3, 0.6)
#: Per-demo speed factor range (the teacher is faster or slower).
SPEED_RANGE = (0.85, 1.15)
#: Shortest phase, s (more than 0.6 s of detectable motion between two pauses).
MIN_PHASE = 0.75
#: Grasp timing, fractions of the phase: the fingers close over the first GRASP_CLOSE, the pads
#: touch at GRASP_TOUCH (the closure's minimum-jerk progress is then 95 %, the fingertips a mm
#: or two from their end) and the grip force builds from there to the end of the phase. Were
#: the force to start only when the fingers stop, all of Eq. 4.1 would be still for ~80 ms in
#: between, and that still moment chains the pauses before and after the grasp into one
#: cluster (δ_Time = 0.5 s, §4.1.3) when the closure is small (a box) or the force weak (a
#: pinch).
GRASP_CLOSE = 0.7
GRASP_TOUCH = 0.57
#: Release timing, fractions of the phase: the force falls to zero over the first 30 % (the
#: pads leave the object then) and the fingers open from RELEASE_OPEN to the end; the overlap
#: removes the still moment between the two, as for a grasp.
RELEASE_OPEN = 0.2
#: Largest clearance lift of a phase's motion goals, m: a pregrasp reach must stay on its
#: object; a carried object or a retreating hand can go higher.
MAX_LIFT = {"reach": 0.03, "retreat": 0.1, "transport": 0.1}
#: Highest detour over obstacles on the way to a goal, m.
MAX_OVER = 0.3
#: Step by which a rest pose that meets the scene moves (toward the teacher, up), m.
REST_STEP = np.array([-0.03, 0.0, 0.02])
#: Range of the extra pause of a mistaken demonstration, s.
EXTRA_PAUSE_RANGE = (0.2, 0.4)
#: Rest poses of the wrists [x, y, z, rx, ry, rz] (palm down, in front of the teacher).
REST_POSES = {
    "right": np.array([0.45, -0.3, 0.85, 0.0, 0.0, 0.0]),
    "left": np.array([0.45, 0.3, 0.85, 0.0, 0.0, 0.0]),
}


@dataclass
class HandPlan:
    """Everything planned for one hand.

    Attributes
    ----------
    T0 : ndarray, shape (4, 4)
        Wrist pose at t = 0.
    q0 : ndarray, shape (20,)
        Posture at t = 0, rad.
    increments : list of Increment
        Wrist submovements in order.
    posture_ramps, force_ramps : list of Ramp
    contacts : list of (finger, t_on, t_off)
        Intervals in which a fingertip touches an object (forces may be non-zero only there).
    holds : list of (instance, t_on, t_off)
        Intervals in which the hand holds an object rigidly.
    touches : list of (instance, t_on, t_off)
        Intervals in which the hand may touch an object on purpose (from the start of a grasp
        or press to the end of the release or of the press), exempt from the clearance check.
    """

    T0: NDArray[np.float64]
    q0: NDArray[np.float64]
    increments: list[Increment] = field(default_factory=list)
    posture_ramps: list[Ramp] = field(default_factory=list)
    force_ramps: list[Ramp] = field(default_factory=list)
    contacts: list[list[Any]] = field(default_factory=list)
    holds: list[list[Any]] = field(default_factory=list)
    touches: list[list[Any]] = field(default_factory=list)
    # end state while planning
    T: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))
    q: NDArray[np.float64] = field(default_factory=lambda: np.zeros(20))
    f: NDArray[np.float64] = field(default_factory=lambda: np.zeros(5))
    held: str | None = None
    held_link: str | None = None
    pressing: tuple[str, ...] = ()
    releasing: bool = False
    open_contacts: dict[str, float] = field(default_factory=dict)


@dataclass
class Plan:
    """A planned demonstration in *plan time* (before the mistake time warp).

    Attributes
    ----------
    hands : dict of str to HandPlan
    object_T0 : dict of str to ndarray (4, 4)
    object_increments : dict of str to list of Increment
    joint0 : dict of str to float
    joint_ramps : dict of str to list of Ramp
    duration : float
        Plan time at the end of the final rest, s.
    pauses : list of (t_start, t_end, phase index)
        Still periods after phases (plan time).
    subgoals : list of dict
        Ground truth per phase end: name, kind, hand, time, constraints.
    warp : tuple (t1, a, p) or None
        The extra-pause time warp: deceleration starts at plan time ``t1`` and lasts ``a``,
        the hold ``p`` seconds.
    mistake : dict or None
    """

    hands: dict[str, HandPlan]
    object_T0: dict[str, NDArray[np.float64]]
    object_increments: dict[str, list[Increment]]
    joint0: dict[str, float]
    joint_ramps: dict[str, list[Ramp]]
    duration: float = 0.0
    pauses: list[tuple[float, float, int]] = field(default_factory=list)
    subgoals: list[dict[str, Any]] = field(default_factory=list)
    warp: tuple[float, float, float] | None = None
    mistake: dict[str, Any] | None = None
    phase_times: list[tuple[float, float]] = field(default_factory=list)


# --- time warp of the extra pause ----------------------------------------------------------------


def _ramp_integral(tau: NDArray[np.float64]) -> NDArray[np.float64]:
    """∫_0^τ s(u) du of the minimum-jerk profile, τ clipped to [0, 1]."""
    t = np.clip(tau, 0.0, 1.0)
    return t**4 * (2.5 + t * (-3.0 + t))


def warp_times(
    real: NDArray[np.float64], warp: tuple[float, float, float] | None
) -> NDArray[np.float64]:
    """Plan times of real times under the extra-pause warp (identity without a warp).

    The plan clock runs at rate ``1 - g(t)`` where ``g`` rises from 0 to 1 over ``[t1, t1+a]``
    (minimum jerk), stays 1 for ``p`` seconds and falls back over ``a``.
    """
    if warp is None:
        return real
    t1, a, p = warp
    rise = a * _ramp_integral((real - t1) / a)
    hold = np.clip(real - (t1 + a), 0.0, p)
    t2 = t1 + a + p
    fall_tau = np.clip((real - t2) / a, 0.0, 1.0)
    fall = a * (fall_tau - _ramp_integral(fall_tau))  # ∫ (1 - s) over the fall
    return real - (rise + hold + fall)


def real_from_plan(t_plan: float, warp: tuple[float, float, float] | None) -> float:
    """Real time of a plan time outside the warp's deceleration (after it: shifted by a + p)."""
    if warp is None or t_plan <= warp[0]:
        return t_plan
    t1, a, p = warp
    if t_plan >= t1 + a:
        return t_plan + a + p
    # Inside the stretch: invert numerically (monotone).
    grid = np.linspace(t1, t1 + 2 * a + p, 2001)
    return float(np.interp(t_plan, warp_times(grid, warp), grid))


# --- the planner ---------------------------------------------------------------------------------


class Planner:
    """Turns a script into a :class:`Plan` for one sampled scene.

    Parameters
    ----------
    scene : Scene
        The sampled scene of this demonstration.
    phases : sequence of Phase
    rng : numpy.random.Generator
    duration_scale : float
        Factor on all motion durations (not on pauses).
    mistake : {"missing", "extra"} or None
    file : str, optional
        Task file for error messages.
    script_name : str
        ``script`` or ``second_script``, for error messages (``script[3]: ...``).
    """

    def __init__(
        self,
        scene: Scene,
        phases: Sequence[Phase],
        rng: np.random.Generator,
        *,
        duration_scale: float = 1.0,
        mistake: str | None = None,
        file: str | None = None,
        script_name: str = "script",
    ):
        self.scene = scene
        self.phases = list(phases)
        self.rng = rng
        self.scale = float(duration_scale)
        self.mistake = mistake
        self.file = file
        self.script_name = script_name
        self.models = scene.models
        self.tree = scene.frame_tree()
        self.start_poses = scene.object_poses()
        self.obj_T = {k: v.copy() for k, v in self.start_poses.items()}
        self.joints = dict(scene.joint_values)
        for key in self.tree.joint_names:
            inst, j = key.split("/", 1)
            self.joints.setdefault(key, float(self.models[inst].joint(j).default))
        self.hand_models = {s: HumanHand(s) for s in SIDES}
        self.plan: Plan | None = None
        #: Current clearance lift of motion goals and height of the way over obstacles, m
        #: (see :meth:`_plan_unit`).
        self._lift = 0.0
        self._over = 0.0
        #: Instance the reach being planned approaches for a grasp (exempt from clearance).
        self._approach: dict[str, str] = {}
        #: End of the initial rest and number of scripted pauses, set by :meth:`plan_demo`.
        self.rest_start = 0.0
        self.script_pauses = 0

    # ---- helpers --------------------------------------------------------------------------

    def _where(self, ph: Phase) -> str:
        return f"{self.script_name}[{ph.index}]"

    def _uniform(self, r: tuple[float, float] | None, default: float = 0.0) -> float:
        return default if r is None else float(self.rng.uniform(r[0], r[1]))

    def _frame(self, fid: str, ph: Phase, start: bool = False) -> NDArray[np.float64]:
        if fid not in self.tree:
            raise ValidationError(
                f"unknown frame {fid!r} in scene {self.scene.name!r}",
                file=self.file,
                where=self._where(ph),
            )
        poses = self.start_poses if start else self.obj_T
        joints = dict(self.scene.joint_values) if start else self.joints
        return self.tree.world_poses(fid, poses, joints)[0]

    def _posture(self, name: str | None, ph: Phase) -> NDArray[np.float64]:
        if name not in POSTURES:
            raise ValidationError(
                f"unknown posture {name!r} (known: {', '.join(POSTURES)})",
                file=self.file,
                where=self._where(ph),
            )
        q = np.asarray(POSTURES[name]) + self.rng.normal(0.0, POSTURE_SIGMA, 20)
        return self.hand_models["right"].clip(q)

    def _goal(self, tgt: Target, T_moving: NDArray[np.float64], ph: Phase) -> NDArray[np.float64]:
        """World goal pose (4, 4) of the moving frame currently at ``T_moving``."""
        off = np.array(tgt.offset, dtype=np.float64)
        yaw = self._uniform(tgt.yaw)
        Rz = Rotation.from_rotvec([0.0, 0.0, yaw]).as_matrix()
        R_off = Rotation.from_rotvec(off[3:]).as_matrix()
        G = np.eye(4)
        if tgt.frame == "current":
            G[:3, :3] = R_off @ T_moving[:3, :3]
            G[:3, 3] = T_moving[:3, 3] + off[:3]
        else:
            T_ref = (
                self._frame(tgt.frame_id, ph, start=tgt.at_start)
                if tgt.frame_id != "world"
                else np.eye(4)
            )
            if tgt.orient == "frame":
                Rz4 = np.eye(4)
                Rz4[:3, :3] = Rz
                G = T_ref @ Rz4 @ transform_from_pose(off)
            elif tgt.orient == "world":
                G[:3, :3] = Rz @ R_off
                G[:3, 3] = T_ref[:3, 3] + Rz @ off[:3]
            else:  # keep
                G[:3, :3] = T_moving[:3, :3]
                G[:3, 3] = T_ref[:3, 3] + T_ref[:3, :3] @ Rz @ off[:3]
        if tgt.jitter > 0:
            G[:3, 3] += self.rng.normal(0.0, tgt.jitter, 3)
        # Clearance lift along the support normal (world up: every support is a horizontal top),
        # set by _plan_unit when the hand would enter a scene body.
        G[2, 3] += self._lift
        return G

    def _holders(self, obj: str) -> list[str]:
        return [s for s, h in self.plan.hands.items() if h.held == obj]

    def _move(self, sides: Sequence[str], inc: Increment, objects: Sequence[str] = ()) -> None:
        """Apply one world increment to hands, what they hold and extra objects."""
        bodies_hands = set(sides)
        objs = set(objects)
        for s in sides:
            held = self.plan.hands[s].held
            if held:
                objs.add(held)
        for o in list(objs):
            bodies_hands.update(self._holders(o))
        D = inc.total()
        for s in sorted(bodies_hands):
            h = self.plan.hands[s]
            self._end_press(h, inc.t0, inc.duration)
            if h.releasing:
                # The opened hand leaves the released object during its next motion.
                self._end_touches(h, inc.t0 + 0.5 * inc.duration)
                h.releasing = False
            h.increments.append(inc)
            h.T = D @ h.T
        for o in sorted(objs):
            self.plan.object_increments[o].append(inc)
            self.obj_T[o] = D @ self.obj_T[o]

    def _end_press(self, h: HandPlan, t0: float, duration: float) -> None:
        if h.pressing:
            d = 0.25 * duration
            h.force_ramps.append(Ramp(t0, d, -h.f.copy()))
            h.f = np.zeros(5)
            for finger in h.pressing:
                self._contact_off(h, finger, t0 + d)
            h.pressing = ()
            self._end_touches(h, t0 + duration)

    @staticmethod
    def _end_touches(h: HandPlan, t: float) -> None:
        for touch in h.touches:
            if touch[2] == np.inf:
                touch[2] = t

    def _contact_on(self, h: HandPlan, finger: str, t: float) -> None:
        h.open_contacts[finger] = t

    def _contact_off(self, h: HandPlan, finger: str, t: float) -> None:
        if finger in h.open_contacts:
            h.contacts.append([finger, h.open_contacts.pop(finger), t])

    def _tip_offset(self, side: str, finger: str, q: NDArray[np.float64]) -> NDArray[np.float64]:
        T = self.hand_models[side].fingertip_poses(q)[f"{side}/{finger}.tip"][0]
        return T[:3, 3]

    # ---- phases ---------------------------------------------------------------------------

    def _reach(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        truths = []
        for s in ph.sides:
            h = self.plan.hands[s]
            if s in self._approach:
                # The open hand comes to rest at the object it grasps next; touching that object
                # is intended (the grasp phase closes the fingers onto it).
                h.touches.append([self._approach[s], t0, np.inf])
            q_end = self._posture(ph.posture, ph) if ph.posture else h.q
            tgt = ph.targets[s]
            if tgt.tip:
                G = self._goal(tgt, h.T, ph)
                G[:3, 3] = G[:3, 3] - G[:3, :3] @ self._tip_offset(s, tgt.tip, q_end)
            else:
                G = self._goal(tgt, h.T, ph)
            targets_via = [self._goal(v, h.T, ph) for v in ph.via]
            self._wrist_path(s, [*targets_via, G], t0, d, moving=None)
            if ph.posture:
                h.posture_ramps.append(Ramp(t0, d, q_end - h.q))
                h.q = q_end
            T_m = h.T.copy()
            if tgt.tip:
                T_m[:3, 3] = h.T[:3, :3] @ self._tip_offset(s, tgt.tip, h.q) + h.T[:3, 3]
            moving = f"{s}/{tgt.tip}.tip" if tgt.tip else f"{s}/wrist"
            truths.append(self._pose_truth(moving, tgt, s, T_m))
        return truths

    def _pose_truth(self, moving: str, tgt: Target, side: str, T_moving: NDArray[np.float64]):
        if tgt.frame == "current":
            return {"type": "pose", "hand": side, "frames": [moving, "world"]}
        ref = (
            np.eye(4)
            if tgt.frame_id == "world"
            else self.tree.world_poses(
                tgt.frame_id, self.start_poses if tgt.at_start else self.obj_T, self.joints
            )[0]
        )
        T_rel = invert_transform(ref) @ T_moving
        return {
            "type": "pose",
            "hand": side,
            "frames": [moving, tgt.frame],
            "pose": [round(float(v), 6) for v in pose_from_transform(T_rel)],
        }

    def _wrist_path(
        self,
        side: str,
        goals: list[NDArray[np.float64]],
        t0: float,
        d: float,
        moving: NDArray[np.float64] | None,
    ) -> None:
        """Move the wrist (or, with ``moving``, the held object's frame) through goals."""
        h = self.plan.hands[side]
        current = h.T if moving is None else moving
        if self._over > 0.0:
            # Over an obstacle: up from the start, across above the first goal (turning there,
            # high above the scene), then down.
            top = max(current[2, 3], goals[0][2, 3]) + self._over
            up, across = current.copy(), goals[0].copy()
            up[2, 3] = across[2, 3] = top
            goals = [up, across, *goals]
        dists = [np.linalg.norm(goals[0][:3, 3] - current[:3, 3]) + 0.02]
        for a, b in zip(goals[:-1], goals[1:], strict=False):
            dists.append(np.linalg.norm(b[:3, 3] - a[:3, 3]) + 0.02)
        # Via points blend: a segment starts before the previous one ends (by 40 % of the
        # shorter one), so the hand passes them without stopping and every segment ends after
        # the previous one; durations are proportional to the distances, scaled to d.
        seg = np.asarray(dists, dtype=np.float64)
        rel = [0.0]
        for a, b in zip(seg[:-1], seg[1:], strict=True):
            rel.append(rel[-1] + a - 0.4 * min(a, b))
        scale = d / (rel[-1] + seg[-1])
        starts = t0 + np.asarray(rel) * scale
        seg = seg * scale
        for G, ts, dur in zip(goals, starts, seg, strict=True):
            inc = increment_between(current, G, float(ts), float(dur))
            self._move([side], inc)
            current = G

    def _grasp(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        obj = ph.object
        inst, _, link = obj.partition("/")
        if inst not in self.models:
            raise ValidationError(
                f"unknown object {inst!r} in scene {self.scene.name!r}",
                file=self.file,
                where=f"{self._where(ph)}.object",
            )
        model = self.models[inst]
        if link:
            lk = model.link(link)
            q = {j.name: self.joints[f"{inst}/{j.name}"] for j in model.joints}
            T_obj_link = model.link_transforms(q)[link][0]
            shapes, T_body = lk.shapes, self.obj_T[inst] @ T_obj_link
        else:
            shapes, T_body = model.shapes, self.obj_T[inst]
        truths = []
        fingers = ph.fingers or FINGERS
        for s in ph.sides:
            h = self.plan.hands[s]
            hm = self.hand_models[s]
            world = CollisionWorld()
            world.add_body("object", shapes, T_body)
            links = {
                f: [
                    f"{s}_{f}_{seg}" for seg in _SEGMENTS[f] if hm.link_shapes.get(f"{s}_{f}_{seg}")
                ]
                for f in fingers
            }
            for lk_names in links.values():
                for name in lk_names:
                    world.add_body(name, hm.link_shapes[name])
            T_w = h.T.copy()

            def fk(q, hm=hm, T_w=T_w):
                return {k: v[0] for k, v in hm.link_poses(q, T_w).items()}

            q_closed = self._posture(ph.posture, ph)
            res = close_hand(
                fk,
                h.q,
                q_closed,
                world,
                links,
                "object",
                finger_joints={
                    f: list(range(4 * FINGERS.index(f), 4 * FINGERS.index(f) + 4)) for f in fingers
                },
                steps=16,
            )
            # The pads touch when the closure is 95 % done; the rest of it compresses them
            # while the grip force builds (the two overlap, no still moment between them).
            t_touch = t0 + GRASP_TOUCH * d
            h.posture_ramps.append(Ramp(t0, GRASP_CLOSE * d, res.q - h.q))
            h.q = res.q.copy()
            touching = [f for f in fingers if res.touching.get(f)]
            f_new = np.zeros(5)
            level = self._uniform(ph.force or (2.0, 4.0))
            for f in touching:
                f_new[FINGERS.index(f)] = level * self.rng.uniform(0.8, 1.2)
                self._contact_on(h, f, t_touch)
            h.force_ramps.append(Ramp(t_touch, t0 + d - t_touch, f_new - h.f))
            h.f = f_new
            h.touches.append([inst, t0, np.inf])
            if link:
                h.held_link = obj
            else:
                h.held = inst
                h.holds.append([inst, t_touch, np.inf])
            truths.append({"type": "grasp", "hand": s, "object": obj, "fingers": touching})
        return truths

    def _held_frame(self, ph: Phase, side: str) -> tuple[str, NDArray[np.float64]]:
        h = self.plan.hands[side]
        if h.held is None:
            raise ValidationError(
                f"a {ph.kind} phase needs an object in the {side} hand (grasp it first)",
                file=self.file,
                where=self._where(ph),
            )
        fid = ph.moving or h.held
        if fid.split("/", 1)[0] != h.held:
            raise ValidationError(
                f"moving frame {fid!r} is not on the held object {h.held!r}",
                file=self.file,
                where=f"{self._where(ph)}.moving",
            )
        return fid, self._frame(fid, ph)

    def _transport(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        side = ph.sides[0]
        fid, T_m = self._held_frame(ph, side)
        tgt = ph.targets.get(side) or next(iter(ph.targets.values()))
        goals = [self._goal(v, T_m, ph) for v in ph.via] + [self._goal(tgt, T_m, ph)]
        # The held frame travels straight between goals; both hands follow when both hold it.
        self._wrist_path(side, goals, t0, d, moving=T_m)
        return [self._pose_truth(fid, tgt, side, self._frame(fid, ph))]

    def _pour(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        side = ph.sides[0]
        fid, T_m = self._held_frame(ph, side)
        p_to = self._frame(ph.toward, ph)[:3, 3]
        dirn = p_to - T_m[:3, 3]
        dirn[2] = 0.0
        if np.linalg.norm(dirn) < 1e-3:
            dirn = self.plan.hands[side].T[:3, 0].copy()
            dirn[2] = 0.0
        dirn /= np.linalg.norm(dirn)
        axis = np.cross([0.0, 0.0, 1.0], dirn)
        angle = self._uniform(ph.angle)
        self._move([side], rotation_about(T_m[:3, 3], angle * axis, t0, d))
        return [
            {
                "type": "orientation",
                "hand": side,
                "frames": [fid, ph.toward],
                "tilt": round(angle, 6),
            }
        ]

    def _upright(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        side = ph.sides[0]
        fid, T_m = self._held_frame(ph, side)
        z = self.obj_T[self.plan.hands[side].held][:3, 2]
        axis = np.cross(z, [0.0, 0.0, 1.0])
        s = np.linalg.norm(axis)
        angle = float(np.arctan2(s, z[2]))
        omega = np.zeros(3) if s < 1e-9 else axis / s * angle
        self._move([side], rotation_about(T_m[:3, 3], omega, t0, d))
        return [{"type": "direction", "hand": side, "frames": [fid, "world"], "axis": [0, 0, 1]}]

    def _rotate(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        side = ph.sides[0]
        T_f = self._frame(ph.frame, ph)
        axis_w = T_f[:3, :3] @ (np.asarray(ph.axis) / np.linalg.norm(ph.axis))
        angle = self._uniform(ph.angle)
        self._move([side], rotation_about(T_f[:3, 3], angle * axis_w, t0, d))
        truth = {
            "type": "rotation",
            "hand": side,
            "frames": [f"{side}/wrist", ph.frame],
            "angle": round(angle, 6),
        }
        if ph.joint:
            inst, _, jname = ph.joint.partition("/")
            if ph.joint not in self.joints:
                raise ValidationError(
                    f"unknown joint {ph.joint!r}", file=self.file, where=f"{self._where(ph)}.joint"
                )
            j = self.models[inst].joint(jname)
            j_axis_w = self.obj_T[inst][:3, :3] @ np.asarray(j.axis)
            dj = angle * float(np.dot(axis_w, j_axis_w))
            self.plan.joint_ramps.setdefault(ph.joint, []).append(Ramp(t0, d, np.array([dj])))
            self.joints[ph.joint] += dj
            truth["joint"] = ph.joint
            truth["joint_delta"] = round(dj, 6)
        return [truth]

    def _press(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        side = ph.sides[0]
        h = self.plan.hands[side]
        fingers = ph.fingers or ("index",)
        tgt = ph.targets[side]
        q_end = self._posture(ph.posture, ph) if ph.posture else h.q
        G = self._goal(tgt, h.T, ph)
        if tgt.tip:
            G[:3, 3] = G[:3, 3] - G[:3, :3] @ self._tip_offset(side, tgt.tip, q_end)
        t_touch = t0 + 0.7 * d
        self._move([side], increment_between(h.T, G, t0, 0.7 * d))
        if ph.posture:
            h.posture_ramps.append(Ramp(t0, 0.7 * d, q_end - h.q))
            h.q = q_end
        if ph.tilt:
            T_p = self._frame(ph.frame, ph)
            axis_w = T_p[:3, :3] @ (np.asarray(ph.axis) / np.linalg.norm(ph.axis))
            inc = rotation_about(T_p[:3, 3], self._uniform(ph.angle) * axis_w, t_touch, 0.3 * d)
            self._move([side], inc, objects=[ph.object.split("/", 1)[0]])
        else:
            inc = Increment(
                t_touch, 0.3 * d, np.zeros(3), h.T[:3, 3].copy(), np.array([0.0, 0.0, -ph.depth])
            )
            self._move([side], inc)
        h.touches.append([ph.object.split("/", 1)[0], t0, np.inf])
        f_new = h.f.copy()
        level = self._uniform(ph.force or (1.0, 3.0))
        for f in fingers:
            f_new[FINGERS.index(f)] = level
            self._contact_on(h, f, t_touch)
        h.force_ramps.append(Ramp(t_touch, 0.3 * d, f_new - h.f))
        h.f = f_new
        h.pressing = tuple(fingers)
        return [
            {
                "type": "force",
                "hand": side,
                "fingers": list(fingers),
                "object": ph.object,
                "force": round(level, 4),
            }
        ]

    def _release(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        truths = []
        for s in ph.sides:
            h = self.plan.hands[s]
            t_off = t0 + 0.3 * d
            h.force_ramps.append(Ramp(t0, 0.3 * d, -h.f.copy()))
            h.f = np.zeros(5)
            for finger in list(h.open_contacts):
                self._contact_off(h, finger, t_off)
            h.pressing = ()
            q_end = self._posture(ph.posture or "relaxed", ph)
            # The fingers begin to open while the last of the force goes (the first percent of
            # the opening decompresses the pads), so that no still moment separates the two.
            t_open = t0 + RELEASE_OPEN * d
            h.posture_ramps.append(Ramp(t_open, t0 + d - t_open, q_end - h.q))
            h.q = q_end
            truths.append({"type": "release", "hand": s, "object": h.held or h.held_link})
            h.releasing = True
            if h.held is not None:
                h.holds[-1][2] = t_off
            h.held = None
            h.held_link = None
        return truths

    def _preshape(self, ph: Phase, t0: float, d: float) -> list[dict[str, Any]]:
        for s in ph.sides:
            h = self.plan.hands[s]
            q_end = self._posture(ph.posture, ph)
            h.posture_ramps.append(Ramp(t0, d, q_end - h.q))
            h.q = q_end
        return [{"type": "posture", "hand": s, "posture": ph.posture} for s in ph.sides]

    # ---- driver ---------------------------------------------------------------------------

    def _plan_phase(
        self,
        k: int,
        clock: float,
        durs: list[float],
        pauses: list[float | None],
        extra_phase: int | None,
    ) -> float:
        """Plan phase ``k`` starting at ``clock``; returns the clock after it (and its pause)."""
        rng = self.rng
        ph = self.phases[k]
        d = durs[k]
        t0 = clock
        if k > 0 and pauses[k - 1] is None:
            t0 = clock - rng.uniform(0.1, 0.25) * min(durs[k - 1], d)
        handler = {
            "reach": self._reach,
            "retreat": self._reach,
            "preshape": self._preshape,
            "grasp": self._grasp,
            "transport": self._transport,
            "place": self._transport,
            "pour": self._pour,
            "upright": self._upright,
            "rotate": self._rotate,
            "press": self._press,
            "release": self._release,
        }[ph.kind]
        truths = handler(ph, t0, d)
        self.plan.phase_times.append((t0, t0 + d))
        if k == extra_phase:
            a = min(0.3, 0.25 * d)
            self.plan.warp = (
                t0 + 0.5 * d - 0.5 * a,
                a,
                rng.uniform(*EXTRA_PAUSE_RANGE),
            )
        clock = max(clock, t0 + d)
        if pauses[k] is not None:
            self.plan.pauses.append((clock, clock + pauses[k], k))
            self.plan.subgoals.append(
                {
                    "phase": k,
                    "name": ph.name,
                    "kind": ph.kind,
                    "hand": ph.hand,
                    "time": clock,
                    "constraints": truths,
                }
            )
            clock += pauses[k]
        return clock

    def _plan_unit(
        self,
        unit: list[int],
        clock: float,
        durs: list[float],
        pauses: list[float | None],
        extra_phase: int | None,
    ) -> float:
        """Plan phases ``unit`` so that the acting hands clear the scene (lifting if needed).

        The hand links of the acting hands must stay :data:`CLEARANCE` away from every scene
        body other than the one they grasp or press. When they would not, the unit is
        planned again from the same state and random draws: a hand that enters a body at the goal
        gets every motion goal lifted along the support normal (world up) by the shortfall plus
        2 mm (at most :data:`MAX_LIFT` in all); one that enters a body on
        the way goes over it through a via pose above both ends (at most :data:`MAX_OVER`). The
        attempt with the least penetration is kept. Only reaches, retreats and transports are
        replanned (a place must end on its support).
        """
        sides = sorted({s for k in unit for s in self.phases[k].sides})
        max_lift = MAX_LIFT.get(self.phases[unit[0]].kind, 0.0)
        liftable = max_lift > 0.0
        start = (
            copy.deepcopy((self.plan, self.obj_T, self.joints)),
            copy.deepcopy(self.rng.bit_generator.state),
        )
        t_start = clock - (
            0.25 * min(durs[unit[0] - 1], durs[unit[0]])
            if unit[0] > 0 and pauses[unit[0] - 1] is None
            else 0.0
        )
        best = None
        lift = over = 0.0
        while True:
            self._lift, self._over = lift, over
            end = clock
            for k in unit:
                end = self._plan_phase(k, end, durs, pauses, extra_phase)
            self._lift = self._over = 0.0
            t_first = self.plan.phase_times[-len(unit)]
            # The acting hands must clear every body; the other hands only need to clear what
            # the acting hands carry (their own clearance was settled when they last moved).
            carried = {self.plan.hands[s].held for s in sides} - {None}
            check = {s: None if s in sides else carried for s in SIDES}
            pens = plan_clearance(
                self.plan,
                self.scene,
                t_range=(t_start, end),
                sides=check,
                hands=self.hand_models,
                margin=CLEARANCE,
            )
            # Shortfall below the clearance; the unit is fine once nothing is left.
            depth = CLEARANCE - pens[0].distance if pens else 0.0
            if best is None or depth < best[0]:
                best = (depth, end, copy.deepcopy((self.plan, self.obj_T, self.joints)))
            if depth <= 0.0 or not liftable:
                break
            # Entering a body on the way calls for a higher path, at the goal for a higher goal.
            t_arrive = t_first[0] + 0.8 * (t_first[1] - t_first[0])
            way = max((CLEARANCE - p.distance for p in pens if p.time < t_arrive), default=0.0)
            goal = max((CLEARANCE - p.distance for p in pens if p.time >= t_arrive), default=0.0)
            before = (lift, over)
            if way > 0.0:
                over = min(over + min(way, 0.05) + 0.005, MAX_OVER)
            if goal > 0.0 or over >= MAX_OVER:
                lift = min(lift + min(goal or way, 0.03) + 0.002, max_lift)
            if (lift, over) == before:
                break
            state, rng_state = copy.deepcopy(start)
            self.plan, self.obj_T, self.joints = state
            self.rng.bit_generator.state = rng_state
        _, end, state = best
        self.plan, self.obj_T, self.joints = state
        return end

    def _clear_rest_poses(self) -> None:
        """Move a rest pose that is too close to the scene back toward the teacher and up."""
        for _ in range(20):
            pens = plan_clearance(
                self.plan, self.scene, t_range=(0.0, 0.0), hands=self.hand_models, margin=CLEARANCE
            )
            if not pens:
                return
            for side in {p.side for p in pens}:
                h = self.plan.hands[side]
                h.T0[:3, 3] += REST_STEP
                h.T = h.T0.copy()

    def plan_demo(self) -> Plan:
        """Plan the whole demonstration."""
        rng = self.rng
        hands = {}
        for s in SIDES:
            pose = REST_POSES[s].copy()
            pose[:3] += rng.normal(0.0, 0.02, 3)
            T0 = transform_from_pose(pose)
            q0 = self._posture("relaxed", self.phases[0]) if self.phases else np.zeros(20)
            hands[s] = HandPlan(T0=T0, q0=q0, T=T0.copy(), q=q0.copy())
        self.plan = Plan(
            hands=hands,
            object_T0={k: v.copy() for k, v in self.obj_T.items()},
            object_increments={k: [] for k in self.obj_T},
            joint0=dict(self.joints),
            joint_ramps={},
        )
        self._clear_rest_poses()
        speed = rng.uniform(*SPEED_RANGE)
        # A phase that starts after a pause lasts at least MIN_PHASE: the segmentation clusters
        # still points closer than δ_Time = 0.5 s (§4.1.3) and would merge the two pauses.
        durs = [
            max(rng.uniform(*ph.duration) * speed, MIN_PHASE) * self.scale for ph in self.phases
        ]
        pauses = [None if ph.pause is None else rng.uniform(*ph.pause) for ph in self.phases]
        script_pauses = sum(p is not None for p in pauses)
        mistake: dict[str, Any] | None = None
        extra_phase = None
        if self.mistake == "missing":
            cand = [k for k, p in enumerate(pauses) if p is not None]
            if cand:
                k = int(rng.choice(cand))
                pauses[k] = None
                mistake = {"kind": "missing_pause", "phase": k, "name": self.phases[k].name}
        elif self.mistake == "extra":
            # The extra stop goes in the middle of a long motion phase, so that more than
            # δ_Time = 0.5 s of motion separates it from the neighbouring pauses and the
            # segmentation cannot merge it with them (§4.1.3).
            motion = [
                k
                for k, ph in enumerate(self.phases)
                if ph.kind in ("reach", "transport", "place", "retreat")
            ]
            cand = [k for k in motion if durs[k] >= 1.2] or sorted(motion, key=lambda k: -durs[k])[
                :1
            ]
            if cand:
                extra_phase = int(rng.choice(cand))
                mistake = {
                    "kind": "extra_pause",
                    "phase": extra_phase,
                    "name": self.phases[extra_phase].name,
                }
        clock = rng.uniform(*REST_RANGE)
        rest_start = clock
        k = 0
        while k < len(self.phases):
            # A unit is one phase, or a reach with the grasp that follows it (the grasp's
            # closed fingers must clear the support too, and only the reach can move away).
            ph = self.phases[k]
            nxt = self.phases[k + 1] if k + 1 < len(self.phases) else None
            unit = [k]
            if (
                ph.kind == "reach"
                and nxt is not None
                and nxt.kind == "grasp"
                and set(nxt.sides) <= set(ph.sides)
            ):
                unit.append(k + 1)
                self._approach = {s: nxt.object.split("/", 1)[0] for s in nxt.sides}
            elif ph.kind == "transport":
                # A pour or an upright turns the held object about its current pose; only the
                # transport before it can make room for the hand.
                while (
                    unit[-1] + 1 < len(self.phases)
                    and self.phases[unit[-1] + 1].kind in ("pour", "upright")
                    and self.phases[unit[-1] + 1].sides == ph.sides
                ):
                    unit.append(unit[-1] + 1)
            clock = self._plan_unit(unit, clock, durs, pauses, extra_phase)
            self._approach = {}
            k += len(unit)
        for h in self.plan.hands.values():
            for finger in list(h.open_contacts):
                self._contact_off(h, finger, np.inf)
        self.plan.duration = clock + rng.uniform(*REST_RANGE)
        self.plan.mistake = mistake
        self.rest_start = rest_start
        self.script_pauses = script_pauses
        return self.plan
