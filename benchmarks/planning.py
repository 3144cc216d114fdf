"""CBiRRT vs the OMPL backend on the reference constrained problems, plus the check cost, as CSV.

Usage::

    python benchmarks/planning.py [--out benchmarks/out/planning.csv] [--seeds 20]
                                  [--time-limit 30] [--problems sphere torus arm
                                   grasp_fixture pour_fixture grasp_pringles pour_in]

Rows: ``problem, backend, runs, successes, success_rate, median_s, mean_s, std_s`` (planning
time over successful runs, including smoothing/simplification and densification to the problem's
resolution), and one row ``check_170, compiled, ...`` with the median microseconds of checking
one configuration against a 170-constraint set (FK included) in ``median_s`` column units of
µs (backend ``compiled_us``; the reference per-constraint evaluation is ``reference_us``).

Strategy-graph rows (DESIGN §6, thesis §5.2): ``grasp_fixture`` (the hand-written robot grasp
of :func:`pbd.planning.pringles_grasp_graph` in ``grasp_pringles``), ``pour_fixture``
(``tests/fixtures/pour_in_model.yaml`` in ``pour_in``, both arms) and learned models
``models/<task>/preliminary.yaml`` by task name (default ``grasp_pringles``, ``pour_in``; any
task with a task file may be named; skipped when the model does not exist), planned for the
task's robot by :func:`pbd.planning.plan_in_scene`
in a fresh scene sample per seed (``Scene.sample(default_rng(seed))``) with the overall time
limit; backend ``graph_cbirrt``, a run succeeds when every node is reached. Times include goal
sampling, all segments, backtracking and densification.

Seeds: CBiRRT takes the seed per run; OMPL's generator is seeded once per process (see
``pbd.planning._ompl``), so its runs differ but are not reproducible one by one. Absolute times
are machine dependent: compare the backends on the same machine.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from pbd.constraints import ConstraintSet
from pbd.planning import (
    CBiRRT,
    CompiledConstraints,
    RobotWorldState,
    arm_height_problem,
    example_resolver,
    random_constraint_set,
    solve_ompl,
    sphere_problem,
    torus_problem,
)
from pbd.world import load_robot

FIELDS = ("problem", "backend", "runs", "successes", "success_rate", "median_s", "mean_s", "std_s")

# Per-problem planner settings, the same for every seed.
SETTINGS = {
    "sphere": {"epsilon": 0.05, "ompl": {}},
    "torus": {"epsilon": 0.05, "ompl": {}},
    "arm": {"epsilon": 0.1, "ompl": {"planner_range": 0.3}},
}


GRAPHS = ("grasp_fixture", "pour_fixture", "grasp_pringles", "pour_in")
FIXTURES = Path(__file__).resolve().parents[1] / "tests" / "fixtures"


def _graph_case(name: str):
    """(graph, scene, robot) of a strategy-graph row, or None if its model is missing."""
    from pbd.graph import load_graph
    from pbd.planning import pringles_grasp_graph
    from pbd.tasks import load_task
    from pbd.world import load_scene, scene_path

    if name == "grasp_fixture":
        return pringles_grasp_graph(), load_scene(scene_path("grasp_pringles")), "adero"
    if name == "pour_fixture":
        g = load_graph(FIXTURES / "pour_in_model.yaml")
        return g, load_scene(scene_path("pour_in")), "adero"
    model = Path("models") / name / "preliminary.yaml"
    if not model.exists():
        return None
    task = load_task(Path("workflows/tasks") / f"{name}.yaml")
    return load_graph(model), load_scene(scene_path(task.scene)), task.robot


def bench_graphs(name: str, seeds: int, time_limit: float) -> list[dict]:
    """Success rate and planning time of a strategy graph over sampled scenes."""
    from pbd.planning import plan_in_scene

    case = _graph_case(name)
    if case is None:
        print(f"{name}: no models/{name}/preliminary.yaml, skipped", file=sys.stderr)
        return []
    graph, scene, robot_name = case
    robot = load_robot(robot_name)
    times, ok = [], 0
    for seed in range(seeds):
        sc = scene.sample(np.random.default_rng(seed))
        res = plan_in_scene(graph, sc, robot, seed=seed, time_limit=time_limit).result
        if res.success:
            ok += 1
            times.append(res.planning_time)
    t = np.array(times) if times else np.array([np.nan])
    return [
        {
            "problem": name,
            "backend": "graph_cbirrt",
            "runs": seeds,
            "successes": ok,
            "success_rate": ok / seeds,
            "median_s": float(np.median(t)),
            "mean_s": float(np.mean(t)),
            "std_s": float(np.std(t)),
        }
    ]


def _problem(name: str):
    if name == "sphere":
        return sphere_problem()
    if name == "torus":
        return torus_problem()
    return arm_height_problem().problem


def bench_planners(name: str, seeds: int, time_limit: float) -> list[dict]:
    """Success rate and planning-time statistics of both backends on one problem."""
    problem = _problem(name)
    cfg = SETTINGS[name]
    rows = []
    for backend in ("cbirrt", "ompl"):
        times, ok = [], 0
        for seed in range(seeds):
            if backend == "cbirrt":
                res = CBiRRT(problem, epsilon=cfg["epsilon"]).solve(time_limit, rng=seed)
            else:
                res = solve_ompl(problem, time_limit, seed=seed, **cfg["ompl"])
            if res.success:
                ok += 1
                times.append(res.planning_time)
        t = np.array(times) if times else np.array([np.nan])
        rows.append(
            {
                "problem": name,
                "backend": backend,
                "runs": seeds,
                "successes": ok,
                "success_rate": ok / seeds,
                "median_s": float(np.median(t)),
                "mean_s": float(np.mean(t)),
                "std_s": float(np.std(t)),
            }
        )
    return rows


def bench_check(m: int = 170, reps: int = 500, seed: int = 0) -> list[dict]:
    """Median µs to check one configuration against m constraints (FK included)."""
    robot = load_robot("albert")
    resolver = example_resolver(robot.kinematics())
    rng = np.random.default_rng(seed)
    cs: ConstraintSet = random_constraint_set(rng, m)
    cc = CompiledConstraints(cs, resolver, robot.joint_names)
    Q = rng.uniform(robot.lower, robot.upper, size=(reps, robot.dof))
    out = []
    for backend, fn in (
        ("compiled_us", lambda q: cc.satisfied(q[None])),
        ("compiled_distances_us", lambda q: cc.distances(q[None])),
        ("reference_us", lambda q: cs.satisfied(RobotWorldState(robot, resolver, q[None]))),
    ):
        n = reps if backend != "reference_us" else max(10, reps // 20)
        fn(Q[0])
        t = np.empty(n)
        for i in range(n):
            t0 = time.perf_counter()
            fn(Q[i])
            t[i] = (time.perf_counter() - t0) * 1e6
        out.append(
            {
                "problem": f"check_{m}",
                "backend": backend,
                "runs": n,
                "successes": n,
                "success_rate": 1.0,
                "median_s": float(np.median(t)),
                "mean_s": float(np.mean(t)),
                "std_s": float(np.std(t)),
            }
        )
    return out


def _write_csv(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/planning.csv"))
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--problems", nargs="+", default=["sphere", "torus", "arm", *GRAPHS])
    args = ap.parse_args(argv)
    rows = bench_check()
    for name in args.problems:
        if name in GRAPHS or (Path("workflows/tasks") / f"{name}.yaml").exists():
            rows += bench_graphs(name, args.seeds, args.time_limit)
            continue
        if name not in SETTINGS:
            known = ", ".join([*SETTINGS, *GRAPHS])
            print(f"unknown problem {name!r}; choose from {known}", file=sys.stderr)
            return 2
        rows += bench_planners(name, args.seeds, args.time_limit)
    _write_csv(args.out, rows)
    print(f"{'problem':<10} {'backend':<22} {'succ':>7} {'median':>10} {'mean':>10} {'std':>10}")
    for r in rows:
        print(
            f"{r['problem']:<10} {r['backend']:<22} {r['successes']:>3}/{r['runs']:<3} "
            f"{r['median_s']:>10.4g} {r['mean_s']:>10.4g} {r['std_s']:>10.4g}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
