"""Synthesizing demonstrations: plan a script, render the sensor streams, write MCAP files.

Demo ``i`` of a set is drawn with ``numpy.random.default_rng([seed, i])``: the same seed gives the
same bytes, and demo ``i`` does not change when ``n`` does. Per demonstration the scene is
sampled (:meth:`pbd.world.Scene.sample`), the teacher's speed (±15 %), phase durations, approach
yaw, posture (0.03 rad per joint), rest poses and tremor vary. With probability ``mistakes`` the
demonstration has a teacher mistake, a missing or an extra pause (equally likely), except demo 0:
the first demonstration of a set is the reference the others are checked against (§4.2.1), and
the teacher, who knows that, demonstrates it carefully (a mistaken reference would get every
correct demonstration rejected and its own mistake learned).

Both hands are always recorded (an idle hand rests, still, in front of the teacher) so every
recording has the channels of DESIGN.md §4.1.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from pbd._errors import PbdError
from pbd.io import HAND_JOINT_NAMES, RecordingWriter
from pbd.tasks import Recorded, Task
from pbd.teacher._motion import compose_poses, compose_signal
from pbd.teacher._plan import SIDES, Plan, Planner, real_from_plan, warp_times
from pbd.teacher._sensors import (
    FORCE_SIGMA,
    GLOVE_RATE,
    GLOVE_SIGMA,
    HELD_DROPOUT,
    OCCLUDED_DROPOUT,
    RANDOM_DROPOUT,
    SENSOR_SPECS,
    TACTILE_RATE,
    TRACKER_RATE,
    VISION_POS_SIGMA,
    VISION_RATE,
    VISION_ROT_SIGMA,
    Tremor,
    occluded,
    perturb_poses,
    sample_times,
    tracker_noise,
)
from pbd.world import HAND_LENGTH, Scene, load_scene, scene_path

HAND_MODEL = f"pbd.world.HumanHand(hand_length={HAND_LENGTH})"
#: Palm centre in the wrist frame (for occlusion), m.
_PALM = np.array([0.036, 0.0, -0.014, 1.0])


@dataclass(frozen=True, eq=False)
class Demo:
    """One synthesized demonstration: sensor streams and ground truth.

    Attributes
    ----------
    task, set, demo_id, script : str
    seed : list of int
        Seed sequence of this demo (``[seed, i]``).
    scene : Scene
        The sampled scene.
    wrist : Mapping[str, tuple]
        Side to ``(times (n,), positions (n, 3), quats (n, 4))`` as measured.
    glove : Mapping[str, tuple]
        Side to ``(times (m,), angles (m, 20))``.
    tactile : Mapping[str, tuple]
        Side to ``(times (n,), forces (n, 5))``.
    vision_times : ndarray, shape (k,)
    objects : Mapping[str, tuple]
        Vision frame id to ``(positions (k, 3), quats (k, 4))``.
    visible : Mapping[str, ndarray]
        Vision frame id to detections ``(k,)`` bool.
    ground_truth : Mapping[str, Any]
        The ``pbd.ground_truth`` metadata (JSON-serialisable).
    """

    task: str
    set: str
    demo_id: str
    script: str
    seed: list[int]
    scene: Scene
    wrist: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]
    glove: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]]
    tactile: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]]
    vision_times: NDArray[np.float64]
    objects: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]]
    visible: Mapping[str, NDArray[np.bool_]]
    ground_truth: Mapping[str, Any]

    @property
    def duration(self) -> float:
        """Length of the demonstration, s."""
        return float(self.ground_truth["duration"])


def _mask(intervals: list[tuple[float, float]], t: NDArray[np.float64]) -> NDArray[np.bool_]:
    m = np.zeros(t.shape[0], dtype=bool)
    for a, b in intervals:
        m |= (t > a) & (t < b)
    return m


def _round(x: float) -> float:
    return round(float(x), 6)


def synthesize_demo(
    task: Task,
    script: str,
    rng: np.random.Generator,
    *,
    set_name: str = "initial",
    demo_id: str = "demo_000",
    seed: list[int] | None = None,
    scene: Scene | None = None,
    mistakes: float = 0.0,
    duration_scale: float = 1.0,
    mistake: str | None = None,
) -> Demo:
    """Synthesize one demonstration of ``task`` following ``task.scripts[script]``.

    Parameters
    ----------
    task : Task
    script : str
        ``script`` or ``second_script``.
    rng : numpy.random.Generator
        The only source of randomness.
    set_name, demo_id : str
        Recorded in the metadata.
    seed : list of int, optional
        Recorded in the metadata.
    scene : Scene, optional
        Nominal scene; default the task's scene file for this set.
    mistakes : float
        Probability of a teacher mistake (drawn from ``rng``).
    duration_scale : float
        Factor on every motion duration (pauses keep their length).
    mistake : {"missing", "extra"}, optional
        Force this mistake (overrides ``mistakes``).

    Returns
    -------
    Demo
    """
    planner, plan = plan_demo(
        task,
        script,
        rng,
        set_name=set_name,
        scene=scene,
        mistakes=mistakes,
        duration_scale=duration_scale,
        mistake=mistake,
    )
    return _render(task, plan, planner, planner.scene, rng, set_name, demo_id, script, seed)


def plan_demo(
    task: Task,
    script: str,
    rng: np.random.Generator,
    *,
    set_name: str = "initial",
    scene: Scene | None = None,
    mistakes: float = 0.0,
    duration_scale: float = 1.0,
    mistake: str | None = None,
) -> tuple[Planner, Plan]:
    """The noise-free plan of one demonstration (the first half of :func:`synthesize_demo`).

    Same parameters as :func:`synthesize_demo`; draws the same numbers from ``rng``. The
    planner's ``scene`` is the sampled scene. Returns ``(planner, plan)``.
    """
    if script not in task.scripts:
        raise PbdError(f"task {task.name!r} has no {script!r}", file=task.file)
    if scene is None:
        scene = load_scene(scene_path(task.scene_of(set_name)))
    sampled = scene.sample(rng)
    if mistake is None and rng.uniform() < mistakes:
        mistake = ("missing", "extra")[int(rng.integers(2))]
    planner = Planner(
        sampled,
        task.scripts[script],
        rng,
        duration_scale=duration_scale,
        mistake=mistake,
        file=task.file,
        script_name=script,
    )
    return planner, planner.plan_demo()


def _render(
    task: Task,
    plan: Plan,
    planner: Planner,
    scene: Scene,
    rng: np.random.Generator,
    set_name: str,
    demo_id: str,
    script: str,
    seed: list[int] | None,
) -> Demo:
    warp = plan.warp
    duration = real_from_plan(plan.duration, warp)
    wrist, glove, tactile = {}, {}, {}
    palms_at_vision = []
    tv = sample_times(duration, VISION_RATE, rng)
    tv_plan = warp_times(tv, warp)
    for side in SIDES:
        h = plan.hands[side]
        tremor = Tremor.sample(rng)
        tw = sample_times(duration, TRACKER_RATE, rng)
        T = compose_poses(h.T0, h.increments, warp_times(tw, warp))
        tr = tremor(tw)
        dx, dr = tracker_noise(tw.shape[0], rng)
        p, q = perturb_poses(T, tr[:, :3] + dx, tr[:, 3:] + dr)
        wrist[side] = (tw, p, q)
        Tv = compose_poses(h.T0, h.increments, tv_plan)
        palms_at_vision.append((Tv @ _PALM)[:, :3])

        tg = sample_times(duration, GLOVE_RATE, rng)
        qg = compose_signal(h.q0, h.posture_ramps, warp_times(tg, warp))
        glove[side] = (tg, qg + rng.normal(0.0, GLOVE_SIGMA, qg.shape))

        tt = sample_times(duration, TACTILE_RATE, rng)
        tt_plan = warp_times(tt, warp)
        f = compose_signal(np.zeros(5), h.force_ramps, tt_plan)
        contact = np.zeros(f.shape, dtype=bool)
        for finger, a, b in h.contacts:
            contact[:, ("thumb", "index", "middle", "ring", "little").index(finger)] |= (
                tt_plan > a
            ) & (tt_plan < b)
        noisy = np.clip(f + rng.normal(0.0, FORCE_SIGMA, f.shape), 0.0, None)
        tactile[side] = (tt, np.where(contact, noisy, 0.0))

    # Vision: object frames, and the moving links of articulated objects.
    objects, visible = {}, {}
    holds = [(o, a, b) for h in plan.hands.values() for o, a, b in h.holds]
    models = scene.models
    for inst, T0 in plan.object_T0.items():
        T = compose_poses(T0, plan.object_increments[inst], tv_plan)
        frames = {inst: T}
        model = models[inst]
        # Moving links (a turned cap) are published as <instance>/<link> so the joint motion
        # is observable; links whose joints stay put are implied by the object pose.
        moving = [j for j in model.joints if plan.joint_ramps.get(f"{inst}/{j.name}")]
        if moving:
            jv = {
                j.name: compose_signal(
                    [plan.joint0[f"{inst}/{j.name}"]],
                    plan.joint_ramps.get(f"{inst}/{j.name}", []),
                    tv_plan,
                )[:, 0]
                for j in model.joints
            }
            links = model.link_transforms(jv, tv.shape[0])
            for j in moving:
                frames[f"{inst}/{j.child}"] = T @ links[j.child]
        held = np.zeros(tv.shape[0], dtype=bool)
        for o, a, b in holds:
            if o == inst:
                held |= (tv_plan > a) & (tv_plan < b)
        for fid, Tf in frames.items():
            n = tv.shape[0]
            p, q = perturb_poses(
                Tf,
                rng.normal(0.0, VISION_POS_SIGMA, (n, 3)),
                rng.normal(0.0, VISION_ROT_SIGMA, (n, 3)),
            )
            hidden = occluded(palms_at_vision, Tf[:, :3, 3])
            vis = ~(hidden & (rng.uniform(size=n) < OCCLUDED_DROPOUT))
            vis &= ~(held & (rng.uniform(size=n) < HELD_DROPOUT))
            vis &= rng.uniform(size=n) >= RANDOM_DROPOUT
            objects[fid] = (p, q)
            visible[fid] = vis

    gt = _ground_truth(plan, planner, duration, scene, script)
    return Demo(
        task=task.name,
        set=set_name,
        demo_id=demo_id,
        script=script,
        seed=list(seed or []),
        scene=scene,
        wrist=wrist,
        glove=glove,
        tactile=tactile,
        vision_times=tv,
        objects=objects,
        visible=visible,
        ground_truth=gt,
    )


def _ground_truth(
    plan: Plan, planner: Planner, duration: float, scene: Scene, script: str
) -> dict[str, Any]:
    warp = plan.warp

    def real(t: float) -> float:
        return _round(min(real_from_plan(t, warp), duration))

    pauses = [[real(a), real(b)] for a, b, _ in plan.pauses]
    if warp is not None:
        t1, a, p = warp
        pauses.append([_round(t1 + a), _round(t1 + a + p)])
        pauses.sort()
    subgoals = []
    for sg in plan.subgoals:
        d = dict(sg)
        d["time"] = real(sg["time"])
        subgoals.append(d)
    last = max((b for _, b in plan.phase_times), default=planner.rest_start)
    return {
        "script": script,
        "scene": scene.name,
        "duration": _round(duration),
        "pauses": pauses,
        "n_pauses": len(pauses),
        "script_pauses": planner.script_pauses,
        "is_mistake": plan.mistake is not None,
        "mistake": plan.mistake,
        "rest": [[0.0, real(planner.rest_start)], [real(last), _round(duration)]],
        "phases": [
            {"name": ph.name, "kind": ph.kind, "hand": ph.hand, "t": [real(a), real(b)]}
            for ph, (a, b) in zip(planner.phases, plan.phase_times, strict=True)
        ],
        "subgoals": subgoals,
        "contacts": {
            s: [[f, real(a), real(b)] for f, a, b in plan.hands[s].contacts] for s in SIDES
        },
        "holds": {s: [[o, real(a), real(b)] for o, a, b in plan.hands[s].holds] for s in SIDES},
        "joints": {
            k: [_round(plan.joint0[k]), _round(plan.joint0[k] + sum(r.delta[0] for r in ramps))]
            for k, ramps in plan.joint_ramps.items()
        },
    }


def write_demo(demo: Demo, path: str | os.PathLike[str]) -> Path:
    """Write a demonstration as a pbd recording (atomically) and return its path."""
    meta = {
        "task": demo.task,
        "demo_id": demo.demo_id,
        "set": demo.set,
        "seed": demo.seed,
        "script": demo.script,
        "scene": demo.scene.name,
        "hand_model": HAND_MODEL,
        "sensors": SENSOR_SPECS,
        "synthetic": True,
    }
    scene_yaml = yaml.safe_dump(demo.scene.to_dict(), sort_keys=False)
    with RecordingWriter(path, meta, scene_yaml=scene_yaml, ground_truth=demo.ground_truth) as w:
        for side in SIDES:
            w.write_wrist(side, *demo.wrist[side])
            w.write_glove(side, demo.glove[side][0], demo.glove[side][1], HAND_JOINT_NAMES)
            w.write_forces(side, *demo.tactile[side])
        w.write_objects(demo.vision_times, demo.objects, visible=demo.visible)
    return Path(path)


def _synthesized(task: Task, set_name: str) -> Any:
    """The ``synthesize:`` source of a set (``PbdError`` if the set is recorded)."""
    src = task.demonstrations[set_name]
    if isinstance(src, Recorded):
        raise PbdError(
            f"set {set_name!r} of task {task.name!r} is recorded, not synthesized",
            file=task.file,
            where=f"demonstrations.{set_name}",
        )
    return src


def synthesize_set_demo(
    task: Task,
    set_name: str,
    i: int,
    *,
    seed: int | None = None,
    scene: Scene | None = None,
    duration_scale: float | None = None,
    demo_id: str | None = None,
    mistake: str | None = None,
    careful: bool = False,
) -> Demo:
    """Demo ``i`` of a synthesized set, exactly as :func:`synthesize` makes it.

    Parameters
    ----------
    task : Task
    set_name : str
        A synthesized set of ``task``.
    i : int
        Index in the set: ``rng = default_rng([seed, i])``; demo 0 (the reference) never has a
        mistake, the others one with the set's ``mistakes`` probability.
    seed : int, optional
        Default the set's seed.
    scene : Scene, optional
        Nominal scene (default: loaded from the set's scene file).
    duration_scale : float, optional
        Default the set's.
    demo_id : str, optional
        Default ``demo_{i:03d}``.
    mistake : {"missing", "extra"}, optional
        Force this mistake (tests, benchmarks).
    careful : bool
        No mistake (tests, benchmarks; ``mistake`` wins).

    Returns
    -------
    Demo
    """
    src = _synthesized(task, set_name)
    seed = src.seed if seed is None else int(seed)
    if scene is None:
        scene = load_scene(scene_path(task.scene_of(set_name)))
    return synthesize_demo(
        task,
        src.script,
        np.random.default_rng([seed, i]),
        set_name=set_name,
        demo_id=demo_id or f"demo_{i:03d}",
        seed=[seed, i],
        scene=scene,
        mistakes=0.0 if (i == 0 or careful) else src.mistakes,
        duration_scale=src.duration_scale if duration_scale is None else float(duration_scale),
        mistake=mistake,
    )


def synthesize(
    task: Task,
    set_name: str,
    n: int | None = None,
    seed: int | None = None,
    out_dir: str | os.PathLike[str] = ".",
    *,
    duration_scale: float | None = None,
    progress: Callable[[int], None] | None = None,
    only: Sequence[str] | None = None,
) -> list[Path]:
    """Synthesize a demonstration set and write ``out_dir/demo_000.mcap`` ...

    Parameters
    ----------
    task : Task
    set_name : str
        ``initial`` or ``second``; its ``synthesize:`` entry gives script, n, seed, mistakes.
    n, seed : int, optional
        Override the task file's values.
    out_dir : path
    duration_scale : float, optional
        Override the set's ``duration_scale``.
    progress : callable, optional
        Called with 1 after each written demo (a progress bar's ``update``).
    only : sequence of str, optional
        Write only these demo ids (``demo_003``); demo ``i`` is the same as in a full run.

    Returns
    -------
    list of Path
        The written files, in demo order.

    Raises
    ------
    PbdError
        If the set does not exist or is recorded rather than synthesized.
    """
    if set_name not in task.demonstrations:
        raise PbdError(
            f"task {task.name!r} has no demonstration set {set_name!r} "
            f"(sets: {', '.join(task.sets)})",
            file=task.file,
        )
    src = _synthesized(task, set_name)
    n = src.n if n is None else int(n)
    seed = src.seed if seed is None else int(seed)
    scale = src.duration_scale if duration_scale is None else float(duration_scale)
    scene = load_scene(scene_path(task.scene_of(set_name)))
    out = Path(out_dir)
    ids = task.demo_ids(set_name, n)
    if only is not None:
        unknown = sorted(set(only) - set(ids))
        if unknown:
            raise PbdError(
                f"set {set_name!r} of task {task.name!r} has no demo {unknown[0]!r} "
                f"({ids[0]} ... {ids[-1]})",
                file=task.file,
            )
    paths = []
    for i, demo_id in enumerate(ids):
        if only is not None and demo_id not in only:
            continue
        demo = synthesize_set_demo(
            task, set_name, i, seed=seed, scene=scene, duration_scale=scale, demo_id=demo_id
        )
        paths.append(write_demo(demo, out / f"{demo_id}.mcap"))
        if progress is not None:
            progress(1)
    return paths
