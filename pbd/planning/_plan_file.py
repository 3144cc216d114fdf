"""Plan a model into a plan MCAP and a summary, with checks (the ``plan`` stage's work;
DESIGN §4.5, §6; thesis §3.4, §5.2).

:func:`plan_to_file` samples a fresh scene from the scene file's randomisation
(``Scene.sample``: object poses the teacher never used), plans the model for the robot
(:func:`pbd.planning.plan_in_scene`: constraint mapping §4.3, goal sampling §3.4.2, CBiRRT
§3.4.3, grasps §5.2.1), densifies the path to 1 cm / 1°, writes the plan MCAP
(:func:`pbd.simulation.write_robot_plan`), then checks it:

* ``path_check``: the planned constraints re-checked on the dense plan (node constraints when
  the node is reached, arc constraints over the segment; :func:`pbd.simulation.check_constraints`
  with tolerance 1e-3), the largest step of any robot frame (m, deg) and collisions at every
  dense sample;
* ``replay``: the plan executed in pybullet physics (:func:`pbd.simulation.replay`) and the
  constraints checked on the simulated states (tolerance 1 cm, 2° for orientations and
  directions: :data:`REPLAY_TOL`, :data:`REPLAY_ANGLE_TOL`);
* ``grasp_quality``: ε of the robot hand closed on the object at each Pick goal against the
  model's bound;
* ``deferred``: the model constraints not planned (finger, force, contact, preshape: the relax
  stage, §4.3), counted and listed.

The summary (YAML) is written next to the MCAP (``summary.yaml`` unless ``summary`` is given).
``success`` is: planned to the last node and the path check holds. Failures (time-out, empty
goal set, inconsistent constraints) are results: the MCAP then holds the path up to the last
node reached.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import os
import sys
import tempfile
import time
from collections.abc import Collection
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pbd._errors import PbdError
from pbd.graph import StrategyGraph, load_graph
from pbd.io import plan_metadata, step_sizes
from pbd.planning._robot_plan import placement_settler, plan_in_scene
from pbd.simulation import (
    PhysicsWorld,
    ReplayResult,
    ReplayStateBuilder,
    check_constraints,
    replay,
    write_robot_plan,
)
from pbd.world import Robot, Scene, load_robot, load_scene, scene_path

__all__ = [
    "add_plan_arguments",
    "one_line",
    "path_check",
    "plan_to_file",
    "replay_supports",
    "run_plan_args",
]

PATH_TOL = 1e-3
#: Replay tolerances, m and rad. Physics turns a released object where the plan has it still:
#: dropped from 4 mm with a 3° tilt (the learned pour-in place regions allow both) a bottle
#: comes to rest 0.8° off its levelled pose with no robot near it
#: (``benchmarks/release_settle.py``), and 1.2-1.9° with the opening hand around it in the
#: learned pour-in replays, while the orientation regions that then constrain the retreating
#: hand relative to it are a few tenths of a degree wide (vision noise of the demonstrations).
REPLAY_TOL = 1e-2
REPLAY_ANGLE_TOL = math.radians(2.0)


def _load_scene(scene: str | os.PathLike[str]) -> Scene:
    p = Path(scene)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return load_scene(p)
    return load_scene(scene_path(str(scene)))


def _write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _windows(graph: StrategyGraph, sp: Any) -> list[tuple[tuple[float, float], list]]:
    """(window, active planned constraints) for every reached node and planned segment.

    Constraints the planner relaxed (first-arc constraints the robot's start violates,
    ``PlanResult.relaxed``) are left out: the plan does not claim them.
    """
    relaxed = set(getattr(sp.result, "relaxed", ()))
    out = []
    for n in graph.nodes:
        if n.id in sp.node_times:
            t = sp.node_times[n.id]
            out.append(((t, t), [c for c in n.constraints if c.active]))
    arcs = {a.id: a for a in graph.arcs}
    for aid, w in sp.segment_windows:
        a = arcs.get(aid) or next(
            (x for x in graph.arcs if f"{x.from_node}->{x.to_node}" == aid), None
        )
        if a is not None:
            out.append((w, [c for c in a.constraints if c.active and c.id not in relaxed]))
    return out


def _as_replay(plan: Any) -> ReplayResult:
    """The planned states as a :class:`ReplayResult` (for :func:`check_constraints`)."""
    z = np.zeros(plan.n)
    return ReplayResult(True, "", plan.times, plan.positions, z, z, {}, dict(plan.object_poses))


def _check_dict(chk: Any) -> dict[str, Any]:
    return {
        "ok": bool(chk.ok),
        "reason": chk.reason,
        "violated": [o.constraint_id for o in chk.outcomes if o.checked and not o.holds],
        "unchecked": [o.constraint_id for o in chk.unchecked],
        "max_distance": {o.constraint_id: round(o.max_distance, 6) for o in chk.outcomes},
    }


def path_check(
    sp: Any, robot: Robot, scene: Scene, plan: Any = None
) -> tuple[list, ReplayStateBuilder, dict[str, Any]]:
    """The ``path_check`` of a :class:`~pbd.planning.ScenePlan` (module docstring).

    Returns ``(windows, state builder, summary dict)``; the dict has ``ok`` (planned constraints
    hold on the dense plan), ``collisions`` (count of unexpected contacts), the step sizes and
    the violated constraints. ``plan`` defaults to ``sp.plan``.
    """
    plan = sp.plan if plan is None else plan
    windows = _windows(sp.mapping.graph, sp)
    builder = ReplayStateBuilder(robot, scene, extra_poses=sp.start_poses)
    chk = check_constraints(_as_replay(plan), windows, builder, tol=PATH_TOL)
    d, a = step_sizes(plan, robot.kinematics())
    collisions = (
        sp.collision.plan_collisions(plan, sp.touch_from) if sp.collision is not None else []
    )
    doc = {
        **_check_dict(chk),
        "tolerance": PATH_TOL,
        "max_step_m": round(float(d.max()) if d.size else 0.0, 6),
        "max_step_deg": round(math.degrees(float(a.max())) if a.size else 0.0, 6),
        "collisions": len(collisions),
        "first_collision": list(collisions[0]) if collisions else None,
    }
    return windows, builder, doc


def replay_supports(
    scene: Scene, plan: Any, objects: Collection[str], margin: float = 0.005
) -> list[tuple[str, str]]:
    """``(object, body)`` pairs: the scene bodies (and ``floor``) within ``margin`` (m) of each
    of ``objects`` at the plan's first and last object poses (what it stood on and where it
    was put down)."""
    world = placement_settler(scene).world
    pairs: set[tuple[str, str]] = set()
    for k in (0, -1):
        world.set_poses({o: T[k] for o, T in plan.object_poses.items() if o in world})
        for o in objects:
            if o not in world:
                continue
            pairs |= {
                (o, b) for b in world.bodies if b != o and world.distance(o, b).distance < margin
            }
    return sorted(pairs)


def replay_check(
    sp: Any,
    robot: Robot,
    scene: Scene,
    windows: list | None = None,
    builder: ReplayStateBuilder | None = None,
    plan: Any = None,
) -> dict[str, Any]:
    """Execute ``sp``'s plan with physics (pybullet) and re-check its constraints on the replay.

    A grasped object may touch what it stands on at the start and at the end of the plan
    (:func:`replay_supports`) and, around its pick-up and put-down, anything
    (:func:`pbd.simulation.replay`'s ``grasp_window``); every other contact fails the replay
    (a bottle that grazes a crate wall on its way into a pocket). ``windows`` and
    ``builder`` default to those of :func:`path_check`. Returns the ``replay`` dict of the plan
    summary: ``success`` (the replay's own verdict: tracking and contacts), ``reason``, tracking
    errors, contacts and ``constraints`` (violations at :data:`REPLAY_TOL`); a replay that
    cannot run is ``success: false`` with the reason, never an exception.
    """
    plan = sp.plan if plan is None else plan
    if windows is None or builder is None:
        windows = _windows(sp.mapping.graph, sp)
        builder = ReplayStateBuilder(robot, scene, extra_poses=sp.start_poses)
    grasped = {g.object for g in sp.mapping.grasps}
    allowed = replay_supports(scene, plan, grasped)
    try:
        with PhysicsWorld(scene, robot) as world:
            rr = replay(world, plan, allowed_contacts=allowed, touch_from=sp.touch_from)
        rchk = check_constraints(rr, windows, builder, tol=REPLAY_TOL, angle_tol=REPLAY_ANGLE_TOL)
    except PbdError as exc:
        return {"success": False, "reason": f"replay failed: {exc}"}
    return {
        "success": bool(rr.success),
        "reason": rr.reason,
        "max_tcp_error": round(float(rr.tcp_error.max()), 6),
        "max_joint_error": round(float(rr.joint_error.max()), 6),
        "contacts": len(rr.contacts),
        "constraints": {
            **_check_dict(rchk),
            "tolerance": REPLAY_TOL,
            "angle_tolerance": round(REPLAY_ANGLE_TOL, 6),
        },
    }


def plan_to_file(
    model_yaml: str | os.PathLike[str],
    scene: str | os.PathLike[str],
    robot: str,
    out_mcap: str | os.PathLike[str],
    seed: int = 0,
    time_limit: float = 30.0,
    sample_scene: bool = True,
    *,
    summary: str | os.PathLike[str] | None = None,
    do_replay: bool = True,
    goal_time: float = 2.0,
) -> dict[str, Any]:
    """Plan, write the MCAP and the summary, check (module docstring); returns the summary.

    Parameters
    ----------
    model_yaml : path
        Strategy graph (``models/<task>/preliminary.yaml`` or a hand-written model).
    scene : str or path
        Scene name (``workflows/scenes/<name>.yaml``) or scene file.
    robot : str
        Robot name (``adero``, ``albert``, ``pr2``).
    out_mcap : path
    seed : int
        Seeds the scene sample and the planner.
    time_limit : float
        Planning limit, s.
    sample_scene : bool
        Draw object poses from the scene's randomisation (else the nominal scene).
    summary : path, optional
        Default ``summary.yaml`` next to ``out_mcap``.
    do_replay : bool
        Run the physics replay.
    goal_time : float
        Goal-sampling budget per node, s (:func:`plan_in_scene`). Sampling stops at
        ``max_goals`` or this budget; a budget that is never hit makes the plan independent of
        the machine's speed.

    Raises
    ------
    PbdError
        Unreadable model, scene or robot (planning failures are results, not errors).
    """
    out_mcap = Path(out_mcap)
    summary_path = Path(summary) if summary is not None else out_mcap.parent / "summary.yaml"
    graph = load_graph(model_yaml)
    rob: Robot = load_robot(robot)
    sc = _load_scene(scene)
    rng = np.random.default_rng(seed)
    if sample_scene:
        sc = sc.sample(rng)
    t0 = time.perf_counter()
    sp = plan_in_scene(
        graph, sc, rob, seed=int(seed), time_limit=float(time_limit), goal_time=float(goal_time)
    )
    res = sp.result
    plan = sp.plan
    sha = hashlib.sha256(Path(model_yaml).read_bytes()).hexdigest()
    stats = {k: {"success": v.success, "failure": v.failure} for k, v in res.statistics.items()}
    scene_yaml = yaml.safe_dump(sc.to_dict(), sort_keys=False)
    plan = replace(
        plan,
        metadata=plan_metadata(
            model=str(model_yaml),
            model_sha256=sha,
            scene=sc.name,
            robot=rob.name,
            seed=int(seed),
            success=res.success,
            progress=res.progress,
            planning_time=res.planning_time,
            constraint_stats=stats,
            reason=res.reason,
            order=list(res.order),
            deferred=sp.mapping.deferred_summary()["count"],
        ),
    )
    out_mcap.parent.mkdir(parents=True, exist_ok=True)
    write_robot_plan(out_mcap, plan, rob, scene_yaml)

    windows, builder, path_doc = path_check(sp, rob, sc, plan)
    path_ok = path_doc["ok"] and not path_doc["collisions"]
    quality = {}
    for g in sp.mapping.grasps:
        if g.quality.id in sp.grasp_qualities:
            eps = sp.grasp_qualities[g.quality.id]
            inside = g.quality.region.contains(np.array([[eps]]))
            quality[g.quality.id] = {
                "epsilon": round(eps, 6),
                "ok": bool(np.ravel(inside)[0]),
                "pick": g.pick,
            }
    summary_doc: dict[str, Any] = {
        "success": bool(res.success and path_ok),
        "planned": bool(res.success),
        "progress": int(res.progress),
        "reason": res.reason if res.success is False else ("solved" if path_ok else "path_check"),
        "planning_time": round(float(res.planning_time), 3),
        "model": str(model_yaml),
        "scene": sc.name,
        "robot": rob.name,
        "seed": int(seed),
        "time_limit": float(time_limit),
        "order": list(res.order),
        "failed_node": (
            res.order[res.progress + 1]
            if not res.success and res.progress + 1 < len(res.order)
            else None
        ),
        "node_times": {k: round(v, 4) for k, v in sp.node_times.items()},
        "sides": list(sp.mapping.sides),
        "grasps": [
            {"object": g.object, "side": g.side, "frame": g.frame, "pick": g.pick, "place": g.place}
            for g in sp.mapping.grasps
        ],
        "attachments": [
            {"object": x.object, "link": x.link, "start": x.start, "end": x.end}
            for x in plan.attachments
        ],
        "samples": int(plan.n),
        "constraint_stats": stats,
        "relaxed_at_start": list(res.relaxed),
        "events": [e.as_dict() for e in res.events],
        "path_check": path_doc,
        "grasp_quality": quality,
        "deferred": sp.mapping.deferred_summary(),
    }
    if do_replay:
        summary_doc["replay"] = replay_check(sp, rob, sc, windows, builder, plan)
    summary_doc["seconds"] = round(time.perf_counter() - t0, 3)
    summary_doc["out"] = str(out_mcap)
    _write_text(summary_path, yaml.safe_dump(summary_doc, sort_keys=False))
    return summary_doc


def one_line(s: dict[str, Any]) -> str:
    """The one-line report of a summary."""
    rp = s.get("replay", {})
    if s["success"]:
        return (
            f"plan: solved in {s['planning_time']} s, {s['samples']} samples, replay "
            f"{'ok' if rp.get('success') else 'failed: ' + str(rp.get('reason', 'skipped'))}, "
            f"{s['deferred']['count']} constraints deferred -> {s['out']}"
        )
    if s["planned"]:
        return f"plan: failed: path check: {s['path_check']['reason'] or 'collisions'}"
    return (
        f"plan: failed: {s['reason']} at node {s['failed_node']} ({s['progress'] + 2} of "
        f"{len(s['order'])}) after {s['planning_time']} s"
    )


def add_plan_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of ``pbd plan`` and ``python -m stages.plan``."""
    ap.add_argument("model", metavar="MODEL", help="strategy graph YAML")
    ap.add_argument("--scene", required=True, help="scene name or scene YAML")
    ap.add_argument("--robot", default="adero", help="robot name (default adero)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=30.0, help="planning limit, s")
    ap.add_argument("--out", required=True, help="plan MCAP")
    ap.add_argument("--summary", help="summary YAML (default summary.yaml next to --out)")
    ap.add_argument("--nominal-scene", action="store_true", help="do not sample the scene")
    ap.add_argument("--no-replay", action="store_true", help="skip the physics replay")


def run_plan_args(args: argparse.Namespace) -> int:
    """Run from parsed options; print one line; return the exit code."""
    try:
        s = plan_to_file(
            args.model,
            args.scene,
            args.robot,
            args.out,
            seed=args.seed,
            time_limit=args.time_limit,
            sample_scene=not args.nominal_scene,
            summary=args.summary,
            do_replay=not args.no_replay,
        )
    except (PbdError, OSError, ValueError) as exc:
        print(f"plan: failed: {exc}".replace("\n", " "), file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - the CLI contract: one line, never a traceback
        print(f"plan: failed: {type(exc).__name__}: {exc}".replace("\n", " "), file=sys.stderr)
        return 1
    line = one_line(s)
    print(line, file=sys.stdout if s["success"] else sys.stderr)
    return 0 if s["success"] else 1
