"""Planning the learned preliminary models in fresh samples of their scenes (pbd issue 6), as CSV.

Usage::

    python benchmarks/planning_learned.py [--tasks pour_in bottle_in_crate grasp_pringles]
        [--seeds 100] [--seed-start 0] [--time-limit 30] [--backend cbirrt] [--no-path-check]
        [--scenes sampled|demonstrated] [--replay] [--min-goals-after F] [--segment-time S]
        [--segment-attempts N] [--branch-radius R] [--branch-lookahead N]
        [--quick-goals N] [--max-goals N] [--goal-time S]
        [--carry-clearance M] [--no-detour] [--no-steer]
        [--out benchmarks/out/planning_learned.csv]
        [--runs-out benchmarks/out/planning_learned_runs.csv]
        [--stats-out benchmarks/out/planning_learned_constraints.csv]

For every task with a model ``models/<task>/preliminary.yaml`` (tasks without one are skipped
with a note), seed ``s`` plans the model for the task's robot with
:func:`pbd.planning.plan_in_scene` (seed ``s``, the overall time limit, the stage's defaults
otherwise) in

* ``--scenes sampled`` (default): a fresh sample of the initial set's scene, as the ``plan`` stage
  draws it (``Scene.sample(default_rng(s))``, :func:`pbd.planning.plan_to_file`): object poses
  the teacher never used, where an over-specialised preliminary model may have no solution;
* ``--scenes demonstrated``: the scene of accepted demonstration ``s mod n`` (the ``scene.yaml``
  attached to ``results/<task>/ingest/initial/demo_*.mcap``), in which the model was learned.
 A run is ``planned`` when every node is reached and ``success`` when
the path check of the plan stage also holds (planned constraints on the densified plan, no
unexpected collisions; :func:`pbd.planning.path_check`; ``--no-path-check``: success = planned).
With ``--replay`` a checked plan is also executed with physics
(:func:`pbd.planning.replay_check`, as the plan stage does) and succeeds only when the replay
succeeds and re-checks every planned constraint (``reason`` ``replay`` otherwise).

Outputs:

* ``--runs-out``: one row per run: ``task, scenes, seed, success, planned, reason, progress,
  failed_node, planning_time_s, goal_s, segment_s, backtracks, collisions, violated, replay,
  replay_violated`` (``goal_s``, ``segment_s``: seconds in goal rounds and segment attempts,
  ``backtracks``: their count, from :attr:`pbd.planning.PlanResult.events`; ``reason``
  ``path_check`` when planned but the check failed; an exception is a failed run
  ``error:<Type>``, never an abort).
* ``--out``: one row per task: ``task, scenes, backend, seeds, time_limit_s, runs, successes,
  success_rate, median_s, mean_s, std_s, max_s, failures`` (times over successful runs, including
  goal sampling, all segments, backtracking and densification; ``failures`` e.g.
  ``empty_goal_set@n2=3;timeout@n3=1``).
* ``--stats-out``: the goal-sampling statistics summed over the runs per constraint
  (``task, constraint, success, failure, failure_rate``): constraints that block goal sampling
  show up with high failure rates (the inconsistency statistics of §4.5.2).

A table of the task rows and the ten most-failing constraints per task is printed. Absolute
times are machine dependent.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from _csvout import write_csv

DEFAULT_TASKS = ("pour_in", "bottle_in_crate", "grasp_pringles")
FIELDS = (
    "task",
    "scenes",
    "backend",
    "seeds",
    "time_limit_s",
    "runs",
    "successes",
    "success_rate",
    "median_s",
    "mean_s",
    "std_s",
    "max_s",
    "failures",
)
RUN_FIELDS = (
    "task",
    "scenes",
    "seed",
    "success",
    "planned",
    "reason",
    "progress",
    "failed_node",
    "planning_time_s",
    "goal_s",
    "segment_s",
    "backtracks",
    "collisions",
    "first_collision",
    "violated",
    "replay",
    "replay_violated",
)
STAT_FIELDS = ("task", "constraint", "success", "failure", "failure_rate")


def _write_csv(path: Path, rows: list[dict], fields: tuple[str, ...]) -> None:
    write_csv(path, rows, fields)


def demonstrated_scenes(task: str, results: Path = Path("results")) -> list:
    """The scenes of the task's initial demonstrations that the model was learned from (their
    attached ``scene.yaml``): the demos segmentation accepted (``segmentation.yaml``), not the
    rejected ones (a teacher mistake is not a demonstration of the task)."""
    import yaml
    from mcap.reader import make_reader

    from pbd.io._mcapfile import read_attachments
    from pbd.world import load_scene

    seg = results / task / "segment" / "segmentation.yaml"
    with open(seg, encoding="utf-8") as f:
        accepted = {d["id"] for d in yaml.safe_load(f)["demos"] if d["accepted"]}
    out = []
    for p in sorted((results / task / "ingest" / "initial").glob("demo_*.mcap")):
        if p.stem not in accepted:
            continue
        with open(p, "rb") as f:
            text = read_attachments(make_reader(f), str(p))["scene.yaml"]
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "scene.yaml"
            path.write_bytes(text)
            out.append(load_scene(path))
    return out


def run_task(
    task: str,
    seeds: range,
    time_limit: float,
    backend: str = "cbirrt",
    check: bool = True,
    models: Path = Path("models"),
    scenes: str = "sampled",
    tasks_dir: Path = Path("workflows/tasks"),
    do_replay: bool = False,
    plan_options: Mapping[str, Any] | None = None,
) -> tuple[list[dict], dict[str, list[int]]] | None:
    """Runs of one task's model over ``seeds``; None when the model or task file is missing.

    ``plan_options`` override :func:`pbd.planning.plan_in_scene`'s defaults (keyword: value).

    Returns ``(run rows, {constraint id: [success, failure]})``.
    """
    from pbd.graph import load_graph
    from pbd.planning import path_check, plan_in_scene, replay_check
    from pbd.tasks import load_task
    from pbd.world import load_robot, load_scene, scene_path

    model = models / task / "preliminary.yaml"
    task_file = tasks_dir / f"{task}.yaml"
    if not model.exists() or not task_file.exists():
        print(f"{task}: no {model} (or task file), skipped", file=sys.stderr)
        return None
    spec = load_task(task_file)
    graph = load_graph(model)
    # The demonstrated scene distribution: the initial set's scene (as the plan rule uses).
    scene = load_scene(scene_path(spec.scene_of("initial")))
    demos = demonstrated_scenes(task) if scenes == "demonstrated" else []
    if scenes == "demonstrated" and not demos:
        print(f"{task}: no demonstration scenes in results/{task}/ingest", file=sys.stderr)
        return None
    robot = load_robot(spec.robot)
    rows = []
    stats: dict[str, list[int]] = {}
    for seed in seeds:
        t0 = time.perf_counter()
        row = {
            "task": task,
            "scenes": scenes,
            "seed": seed,
            "collisions": "",
            "first_collision": "",
            "violated": "",
            "replay": "",
            "replay_violated": "",
        }
        try:
            if demos:
                sc = demos[seed % len(demos)]
            else:
                sc = scene.sample(np.random.default_rng(seed))
            sp = plan_in_scene(
                graph,
                sc,
                robot,
                seed=int(seed),
                time_limit=time_limit,
                backend=backend,
                **dict(plan_options or {}),
            )
            res = sp.result
            for cid, st in res.statistics.items():
                s = stats.setdefault(cid, [0, 0])
                s[0] += st.success
                s[1] += st.failure
            ok, reason = res.success, res.reason
            if res.success and check:
                windows, builder, doc = path_check(sp, robot, sc)
                row["collisions"] = doc["collisions"]
                row["first_collision"] = " ".join(map(str, doc["first_collision"] or ()))
                row["violated"] = " ".join(doc["violated"])
                if not (doc["ok"] and not doc["collisions"]):
                    ok, reason = False, "path_check"
                elif do_replay:
                    rp = replay_check(sp, robot, sc, windows, builder)
                    viol = rp.get("constraints", {}).get("violated", [])
                    row["replay"] = rp["reason"] if not rp["success"] else "ok"
                    row["replay_violated"] = " ".join(viol)
                    if not rp["success"] or viol:
                        ok, reason = False, "replay"
            failed = (
                res.order[res.progress + 1]
                if not res.success and res.progress + 1 < len(res.order)
                else ""
            )
            row |= {
                "success": bool(ok),
                "planned": bool(res.success),
                "reason": "solved" if ok else reason,
                "progress": res.progress,
                "failed_node": failed,
                "planning_time_s": round(res.planning_time, 4),
                # Where the time went (PlanResult.events): goal rounds, segment attempts.
                "goal_s": round(sum(e.duration for e in res.events if e.kind == "goals"), 3),
                "segment_s": round(sum(e.duration for e in res.events if e.kind == "segment"), 3),
                "backtracks": sum(e.kind == "backtrack" for e in res.events),
            }
        except Exception as exc:  # noqa: BLE001 - a benchmark reports failures, it does not stop
            print(f"{task} seed {seed}: {type(exc).__name__}: {exc}", file=sys.stderr)
            row |= {
                "success": False,
                "planned": False,
                "reason": f"error:{type(exc).__name__}",
                "progress": -1,
                "failed_node": "",
                "planning_time_s": round(time.perf_counter() - t0, 4),
                "goal_s": "",
                "segment_s": "",
                "backtracks": "",
            }
        rows.append(row)
        print(
            f"{task} seed {seed}: {row['reason']} {row['failed_node']} "
            f"{row['planning_time_s']:.2f} s",
            file=sys.stderr,
            flush=True,
        )
    return rows, stats


def summarize(
    task: str, rows: list[dict], time_limit: float, backend: str, scenes: str = "sampled"
) -> dict:
    """One summary row from the runs of a task."""
    t = np.array([r["planning_time_s"] for r in rows if r["success"]], dtype=float)
    t = t if t.size else np.array([np.nan])
    fails = Counter(
        r["reason"] + (f"@{r['failed_node']}" if r["failed_node"] else "")
        for r in rows
        if not r["success"]
    )
    ok = sum(bool(r["success"]) for r in rows)
    return {
        "task": task,
        "scenes": scenes,
        "backend": backend,
        "seeds": f"{rows[0]['seed']}-{rows[-1]['seed']}",
        "time_limit_s": time_limit,
        "runs": len(rows),
        "successes": ok,
        "success_rate": ok / len(rows),
        "median_s": float(np.median(t)),
        "mean_s": float(np.mean(t)),
        "std_s": float(np.std(t)),
        "max_s": float(np.max(t)),
        "failures": ";".join(f"{k}={v}" for k, v in sorted(fails.items())),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="+", default=list(DEFAULT_TASKS))
    ap.add_argument("--seeds", type=int, default=100)
    ap.add_argument("--seed-start", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--backend", choices=("cbirrt", "ompl"), default="cbirrt")
    ap.add_argument("--scenes", choices=("sampled", "demonstrated"), default="sampled")
    ap.add_argument("--no-path-check", action="store_true")
    ap.add_argument(
        "--replay",
        action="store_true",
        help="also execute every checked plan with physics and re-check it (success needs both)",
    )
    ap.add_argument("--tol", type=float, help="planner tolerance (default: the plan stage's)")
    ap.add_argument(
        "--min-goals-after",
        type=float,
        help="fraction of the goal time after which 4 goals suffice (default: the plan stage's)",
    )
    ap.add_argument(
        "--segment-time", type=float, help="time per segment attempt, s (default: the stage's)"
    )
    ap.add_argument(
        "--segment-attempts", type=int, help="segment attempts per node (default: the stage's)"
    )
    ap.add_argument(
        "--branch-radius",
        type=float,
        help="on backtracking, drop goals this close (rad) to the abandoned one",
    )
    ap.add_argument(
        "--branch-lookahead",
        type=int,
        help="rank the first node's goals by the later nodes their arm branch reaches",
    )
    ap.add_argument(
        "--quick-goals",
        type=int,
        help="first sample this many goals per node and try them for 1 s (0: off)",
    )
    ap.add_argument("--max-goals", type=int, help="goals sampled per node and round")
    ap.add_argument("--goal-time", type=float, help="goal sampling time per node and round, s")
    ap.add_argument("--carry-clearance", type=float, help="carried objects' clearance to others, m")
    ap.add_argument("--no-detour", action="store_true", help="no level-then-vertical straight try")
    ap.add_argument("--no-steer", action="store_true", help="straight tries in joint space only")
    ap.add_argument("--models", type=Path, default=Path("models"))
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/planning_learned.csv"))
    ap.add_argument(
        "--runs-out", type=Path, default=Path("benchmarks/out/planning_learned_runs.csv")
    )
    ap.add_argument(
        "--stats-out", type=Path, default=Path("benchmarks/out/planning_learned_constraints.csv")
    )
    args = ap.parse_args(argv)
    seeds = range(args.seed_start, args.seed_start + args.seeds)
    # Only the options given on the command line override plan_in_scene's defaults.
    opts = {
        k: v
        for k, v in {
            "tol": args.tol,
            "min_goals_after": args.min_goals_after,
            "segment_time": args.segment_time,
            "max_segment_attempts": args.segment_attempts,
            "branch_radius": args.branch_radius,
            "branch_lookahead": args.branch_lookahead,
            "quick_goals": args.quick_goals,
            "max_goals": args.max_goals,
            "goal_time": args.goal_time,
            "carry_clearance": args.carry_clearance,
            "detour": False if args.no_detour else None,
            "steer": False if args.no_steer else None,
        }.items()
        if v is not None
    }
    summary, runs, stat_rows = [], [], []
    for task in args.tasks:
        out = run_task(
            task,
            seeds,
            args.time_limit,
            args.backend,
            not args.no_path_check,
            args.models,
            args.scenes,
            do_replay=args.replay,
            plan_options=opts,
        )
        if out is None:
            continue
        rows, stats = out
        runs += rows
        summary.append(summarize(task, rows, args.time_limit, args.backend, args.scenes))
        for cid, (s, f) in sorted(stats.items()):
            stat_rows.append(
                {
                    "task": task,
                    "constraint": cid,
                    "success": s,
                    "failure": f,
                    "failure_rate": round(f / (s + f), 4) if s + f else 0.0,
                }
            )
    _write_csv(args.out, summary, FIELDS)
    _write_csv(args.runs_out, runs, RUN_FIELDS)
    _write_csv(args.stats_out, stat_rows, STAT_FIELDS)
    print(f"{'task':<18} {'succ':>8} {'median':>8} {'mean':>8} {'std':>8} {'max':>8}  failures")
    for r in summary:
        print(
            f"{r['task']:<18} {r['successes']:>3}/{r['runs']:<4} {r['median_s']:>8.3g} "
            f"{r['mean_s']:>8.3g} {r['std_s']:>8.3g} {r['max_s']:>8.3g}  {r['failures']}"
        )
    for task in {r["task"] for r in summary}:
        worst = sorted(
            (r for r in stat_rows if r["task"] == task and r["failure"]),
            key=lambda r: (-r["failure_rate"], -r["failure"]),
        )[:10]
        if worst:
            print(f"{task}: most-failing goal constraints (failure rate, failures)")
            for r in worst:
                print(f"  {r['failure_rate']:.3f} {r['failure']:>6}  {r['constraint']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
