"""CBiRRT vs the OMPL backend on the reference constrained problems, plus the check cost, as CSV.

Usage::

    python benchmarks/planning.py [--out benchmarks/out/planning.csv] [--seeds 20]
                                  [--graph-seeds N] [--time-limit 30]
                                  [--runs-out benchmarks/out/planning_runs.csv]
                                  [--problems sphere torus arm
                                   grasp_fixture pour_fixture grasp_pringles pour_in]

Rows: ``problem, backend, seeds, time_limit_s, runs, successes, success_rate, median_s, mean_s,
std_s, failures`` (planning time over successful runs, including smoothing/simplification and
densification to the problem's resolution; ``failures`` counts the failed runs by reason, e.g.
``timeout=2;empty_goal_set=1``: a planner failure, or an exception ``error:<Type>``, is a result
of its run, never an abort of the benchmark), and rows ``check_170, compiled_us, ...`` with the
microseconds of checking one configuration against a 170-constraint set (FK included) in the
time columns (the reference per-constraint evaluation is ``reference_us``), and rows
``check_pour_in_<arc>_<m>`` with the same for the largest arc set of the learned pour-in model
(:func:`bench_model_check`). ``--runs-out`` gets
one row per run: ``problem, backend, seed, success, reason, planning_time_s``.

Strategy-graph rows (DESIGN §6, thesis §5.2): ``grasp_fixture`` (the hand-written robot grasp
of :func:`pbd.planning.pringles_grasp_graph` in ``grasp_pringles``), ``pour_fixture``
(``tests/fixtures/pour_in_model.yaml`` in ``pour_in``, both arms) and learned models
``models/<task>/preliminary.yaml`` by task name (default ``grasp_pringles``, ``pour_in``; any
task with a task file may be named; skipped when the model does not exist), planned for the
task's robot by :func:`pbd.planning.plan_in_scene`
in a fresh scene sample per seed (``Scene.sample(default_rng(seed))``) with the overall time
limit; backends ``graph_cbirrt`` and ``graph_ompl`` (``plan_in_scene(backend=...)``: OMPL plans
the constrained segments, unconstrained ones stay with CBiRRT), a run succeeds when every node is
reached. Times include goal sampling, all segments, backtracking and densification.

Seeds: both backends run on the same problems with the same seeds ``0 .. seeds-1``; each run
builds its problem afresh (so a problem's own projection generator starts from its seed) and
OMPL is re-seeded per solve (``pbd.planning._ompl``), so every run is reproducible by its seed
unless it stops at the time limit. Absolute times are machine dependent: compare the backends on
the same machine.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from _csvout import write_csv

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
from pbd.world import load_robot, load_scene, scene_path

FIELDS = (
    "problem",
    "backend",
    "seeds",
    "time_limit_s",
    "runs",
    "successes",
    "success_rate",
    "median_s",
    "mean_s",
    "std_s",
    "failures",
)
RUN_FIELDS = ("problem", "backend", "seed", "success", "reason", "planning_time_s")

# Per-problem planner settings, the same for every seed.
SETTINGS = {
    "sphere": {"epsilon": 0.05, "ompl": {}},
    "torus": {"epsilon": 0.05, "ompl": {}},
    "arm": {"epsilon": 0.1, "ompl": {"planner_range": 0.3}},
}


GRAPHS = ("grasp_fixture", "pour_fixture", "grasp_pringles", "pour_in")
FIXTURES = Path(__file__).resolve().parents[1] / "tests" / "fixtures"


@dataclass(frozen=True)
class Run:
    """One planning run: its seed, outcome, failure reason and planning time (s)."""

    problem: str
    backend: str
    seed: int
    success: bool
    reason: str
    planning_time: float


def _guarded(problem: str, backend: str, seed: int, fn: Callable[[], tuple[bool, str, float]]):
    """Run ``fn`` -> (success, reason, time); an exception is a failed run, not an abort."""
    t0 = time.perf_counter()
    try:
        ok, reason, t = fn()
    except Exception as exc:  # noqa: BLE001 - a benchmark reports failures, it does not stop
        ok, reason, t = False, f"error:{type(exc).__name__}", time.perf_counter() - t0
        print(f"{problem}/{backend} seed {seed}: {type(exc).__name__}: {exc}", file=sys.stderr)
    return Run(problem, backend, seed, bool(ok), "solved" if ok else reason, float(t))


def summarize(runs: list[Run], time_limit: float) -> dict:
    """One CSV row from the runs of one (problem, backend)."""
    times = np.array([r.planning_time for r in runs if r.success])
    t = times if times.size else np.array([np.nan])
    fails = Counter(r.reason for r in runs if not r.success)
    ok = int(sum(r.success for r in runs))
    return {
        "problem": runs[0].problem,
        "backend": runs[0].backend,
        "seeds": f"0-{len(runs) - 1}",
        "time_limit_s": time_limit,
        "runs": len(runs),
        "successes": ok,
        "success_rate": ok / len(runs),
        "median_s": float(np.median(t)),
        "mean_s": float(np.mean(t)),
        "std_s": float(np.std(t)),
        "failures": ";".join(f"{k}={v}" for k, v in sorted(fails.items())),
    }


def _graph_case(name: str):
    """(graph, scene, robot) of a strategy-graph row, or None if its model is missing."""
    from pbd.graph import load_graph
    from pbd.planning import pringles_grasp_graph
    from pbd.tasks import load_task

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


def bench_graphs(name: str, seeds: int, time_limit: float) -> list[list[Run]]:
    """Runs of a strategy graph over sampled scenes, per backend (same scenes and seeds)."""
    from pbd.planning import plan_in_scene

    case = _graph_case(name)
    if case is None:
        print(f"{name}: no models/{name}/preliminary.yaml, skipped", file=sys.stderr)
        return []
    graph, scene, robot_name = case
    robot = load_robot(robot_name)
    out = []
    for backend in ("cbirrt", "ompl"):
        runs = []
        for seed in range(seeds):

            def one(seed: int = seed, backend: str = backend) -> tuple[bool, str, float]:
                sc = scene.sample(np.random.default_rng(seed))
                res = plan_in_scene(
                    graph, sc, robot, seed=seed, time_limit=time_limit, backend=backend
                ).result
                return res.success, res.reason, res.planning_time

            runs.append(_guarded(name, f"graph_{backend}", seed, one))
        out.append(runs)
    return out


def _problem(name: str):
    if name == "sphere":
        return sphere_problem()
    if name == "torus":
        return torus_problem()
    return arm_height_problem().problem


def bench_planners(name: str, seeds: int, time_limit: float) -> list[list[Run]]:
    """Runs of both backends on one problem, per backend (same problem and seeds)."""
    cfg = SETTINGS[name]
    out = []
    for backend in ("cbirrt", "ompl"):
        runs = []
        for seed in range(seeds):

            def one(seed: int = seed, backend: str = backend) -> tuple[bool, str, float]:
                # A fresh problem per run: its projection's generator starts from its seed.
                problem = _problem(name)
                if backend == "cbirrt":
                    res = CBiRRT(problem, epsilon=cfg["epsilon"]).solve(time_limit, rng=seed)
                else:
                    res = solve_ompl(problem, time_limit, seed=seed, **cfg["ompl"])
                return res.success, res.reason, res.planning_time

            runs.append(_guarded(name, backend, seed, one))
        out.append(runs)
    return out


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
        out.append(_time_check(f"check_{m}", backend, fn, Q[:n], seed))
    return out


def _time_check(
    problem: str, backend: str, fn: Callable[[np.ndarray], object], Q: np.ndarray, seed: int
) -> dict:
    """A check row: microseconds of ``fn(q)`` per configuration of ``Q`` (after one warm-up)."""
    fn(Q[0])
    t = np.empty(Q.shape[0])
    for i, q in enumerate(Q):
        t0 = time.perf_counter()
        fn(q)
        t[i] = (time.perf_counter() - t0) * 1e6
    return {
        "problem": problem,
        "backend": backend,
        "seeds": str(seed),
        "time_limit_s": "",
        "runs": t.size,
        "successes": t.size,
        "success_rate": 1.0,
        "median_s": float(np.median(t)),
        "mean_s": float(np.mean(t)),
        "std_s": float(np.std(t)),
        "failures": "",
    }


def largest_arc_set(task: str = "pour_in", model: Path | None = None, root: Path = Path()):
    """``(robot, scene, arc id, constraints)`` of a learned model's largest geometric arc set,
    or None when the model is missing.

    The model ``model`` (default ``<root>/models/<task>/preliminary.yaml``, ``root`` the
    repository) is mapped to the task's robot (:func:`pbd.planning.map_to_robot`); of each
    arc, the active position, orientation, direction and configuration constraints are kept
    (constraints on start frames, which exist only once their node is reached, and
    force/contact/grasp-quality constraints, which need a simulator state, are left out).
    ``scene`` is the task's initial scene.
    """
    from pbd.constraints import (
        ConfigurationConstraint,
        DirectionConstraint,
        OrientationConstraint,
        PositionConstraint,
    )
    from pbd.graph import load_graph
    from pbd.planning import map_to_robot
    from pbd.tasks import load_task

    model = Path(model) if model is not None else root / "models" / task / "preliminary.yaml"
    if not model.exists():
        print(f"check_{task}: no {model}, skipped", file=sys.stderr)
        return None
    spec = load_task(root / "workflows/tasks" / f"{task}.yaml")
    robot = load_robot(spec.robot)
    mapping = map_to_robot(load_graph(model), robot)
    scene = load_scene(scene_path(spec.scene_of("initial")))
    kinds = (
        PositionConstraint,
        OrientationConstraint,
        DirectionConstraint,
        ConfigurationConstraint,
    )

    def usable(c) -> bool:  # noqa: ANN001
        return (
            c.active
            and isinstance(c, kinds)
            and not any(f.startswith("start@") for f in getattr(c, "frames", ()))
        )

    arcs = [(a.id, [c for c in a.constraints if usable(c)]) for a in mapping.graph.arcs]
    arc_id, cs = max(arcs, key=lambda x: len(x[1]))
    return robot, scene, arc_id, cs


def bench_model_check(
    task: str = "pour_in", reps: int = 500, seed: int = 0, model: Path | None = None
) -> list[dict]:
    """Median µs to check one configuration against the largest arc set of a learned model
    (:func:`largest_arc_set`), compiled against the task scene's frames with the cup attached
    to the left palm and the bottle to the right (as while pouring), so FK of every robot and
    held-object frame is included. Returns no rows when the model is missing.
    """
    from pbd.planning import FrameResolver
    from pbd.spatial import transform_from_pose

    found = largest_arc_set(task, model)
    if found is None:
        return []
    robot, scene, arc_id, cs = found
    # As the planner sees the arc n4 -> n5: the cup held in the left hand, the bottle in the
    # right (their frames then move with the robot, so FK counts).
    held = {
        "bottle": ("right/palm", transform_from_pose([0.0, 0.05, -0.04, 0, 0, 0])),
        "cup": ("left/palm", transform_from_pose([0.0, -0.05, -0.04, 0, 0, 0])),
    }
    resolver = FrameResolver(
        robot.kinematics(),
        scene.frame_tree(),
        attachments=held,
        T_w_root=scene.robot.T_world_base,
    )
    cc = CompiledConstraints(ConstraintSet(tuple(cs)), resolver, robot.joint_names)
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.lower, robot.upper, size=(reps, robot.dof))
    problem = f"check_{task}_{arc_id}_{len(cs)}"
    return [
        _time_check(problem, "compiled_us", lambda q: cc.satisfied(q[None]), Q, seed),
        _time_check(problem, "compiled_distances_us", lambda q: cc.distances(q[None]), Q, seed),
    ]


def _write_csv(path: Path, rows: list[dict], fields: tuple[str, ...] = FIELDS) -> None:
    write_csv(path, rows, fields)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/planning.csv"))
    ap.add_argument("--runs-out", type=Path, default=Path("benchmarks/out/planning_runs.csv"))
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--graph-seeds", type=int, help="seeds of the strategy-graph rows")
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--problems", nargs="+", default=["sphere", "torus", "arm", *GRAPHS])
    ap.add_argument("--no-check", action="store_true", help="skip the check_170 rows")
    ap.add_argument("--check-model", type=Path, help="pour_in model of the check rows")
    args = ap.parse_args(argv)
    for name in args.problems:
        if not (
            name in SETTINGS
            or name in GRAPHS
            or (Path("workflows/tasks") / f"{name}.yaml").exists()
        ):
            known = ", ".join([*SETTINGS, *GRAPHS])
            print(f"unknown problem {name!r}; choose from {known}", file=sys.stderr)
            return 2
    rows = (
        []
        if args.no_check
        else bench_check() + bench_model_check("pour_in", model=args.check_model)
    )
    all_runs: list[Run] = []
    for name in args.problems:
        if name in SETTINGS:
            groups = bench_planners(name, args.seeds, args.time_limit)
        else:
            groups = bench_graphs(name, args.graph_seeds or args.seeds, args.time_limit)
        for runs in groups:
            rows.append(summarize(runs, args.time_limit))
            all_runs += runs
    _write_csv(args.out, rows)
    _write_csv(
        args.runs_out,
        [
            {
                "problem": r.problem,
                "backend": r.backend,
                "seed": r.seed,
                "success": r.success,
                "reason": r.reason,
                "planning_time_s": round(r.planning_time, 4),
            }
            for r in all_runs
        ],
        RUN_FIELDS,
    )
    print(
        f"{'problem':<14} {'backend':<22} {'succ':>7} {'median':>10} {'mean':>10} {'std':>10}"
        "  failures"
    )
    for r in rows:
        print(
            f"{r['problem']:<14} {r['backend']:<22} {r['successes']:>3}/{r['runs']:<3} "
            f"{r['median_s']:>10.4g} {r['mean_s']:>10.4g} {r['std_s']:>10.4g}  {r['failures']}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
