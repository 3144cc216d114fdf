"""Where the time of a compiled constraint check goes: FK, values, inclusion, as CSV.

Usage: ``python benchmarks/check_breakdown.py [--reps 500] [--out <csv>]`` (default
``benchmarks/out/check_breakdown.csv``).

Problems: ``check_170`` (170 random position / orientation / direction constraints among the
albert example frames, :func:`pbd.planning.random_constraint_set`, as ``benchmarks/planning.py``)
and the largest arc set of the pour-in preliminary model on adero
(``benchmarks/planning.py``'s ``largest_arc_set``) twice: ``pour_in_rest`` with the objects at
rest (every frame of that arc is a scene frame, so no FK), and ``pour_in_held`` with the bottle
attached to the right palm (the arc's bottle constraints then move with the robot, as when the
planner extends that arc; ``benchmarks/planning.py`` also holds the cup in the left palm).
Skipped when the model is missing.

Stages, per configuration (one ``q[None]`` at a time, as the planner checks; the stages are
interleaved per configuration so that the machine load affects them alike): ``poses``
(:meth:`CompiledConstraints.poses`, the FK), ``values`` (the cartesian values from those poses),
``inclusion:<group>`` (each inclusion block from those values), and the public calls
``satisfied``, ``violations`` and ``distances`` (FK included). Each number is the median (and
90th percentile) over ``--reps`` random configurations in µs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _csvout import write_csv  # noqa: E402
from planning import largest_arc_set  # noqa: E402

from pbd.constraints import (  # noqa: E402
    ConstraintSet,
)
from pbd.planning import (  # noqa: E402
    CompiledConstraints,
    FrameResolver,
    example_resolver,
    random_constraint_set,
)
from pbd.spatial import transform_from_pose  # noqa: E402
from pbd.world import load_robot  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIELDS = ["problem", "constraints", "frames", "stage", "median_us", "p90_us", "reps"]


def _problems(reps: int, seed: int):
    """(name, compiled constraints, configurations) of each problem."""
    robot = load_robot("albert")
    rng = np.random.default_rng(seed)
    cs = random_constraint_set(rng, 170)
    cc = CompiledConstraints(cs, example_resolver(robot.kinematics()), robot.joint_names)
    yield "check_170", cc, rng.uniform(robot.lower, robot.upper, size=(reps, robot.dof))

    found = largest_arc_set("pour_in", root=ROOT)
    if found is None:
        return
    robot, scene, _, cs = found
    kin, tree, T = robot.kinematics(), scene.frame_tree(), scene.robot.T_world_base
    held = {"bottle": ("right/palm", transform_from_pose([0.0, 0.05, -0.04, 0, 0, 0]))}
    Q = np.random.default_rng(seed).uniform(robot.lower, robot.upper, size=(reps, robot.dof))
    for name, attachments in (("pour_in_rest", None), ("pour_in_held", held)):
        resolver = FrameResolver(kin, tree, attachments=attachments, T_w_root=T)
        yield name, CompiledConstraints(ConstraintSet(tuple(cs)), resolver, robot.joint_names), Q


def _stages(cc: CompiledConstraints):
    """(stage, fn(q)) pairs; the internal stages reuse the poses and values of the same q."""
    memo: dict[str, object] = {}

    def poses(q):  # noqa: ANN001, ANN202
        memo["P"] = cc.poses(q[None])

    def values(q):  # noqa: ANN001, ANN202
        memo["V"] = cc._cart_cm(memo["P"])[0]

    out = [("poses", poses), ("values", values)]
    for rows, _, group in cc._inclusion:
        out.append(
            (
                f"inclusion:{type(group).__name__}[{rows.stop - rows.start}]",
                lambda q, rows=rows, group=group: group.contains_cm(memo["V"][:, :, rows]),
            )
        )
    out += [
        ("satisfied", lambda q: cc.satisfied(q[None])),
        ("violations", lambda q: cc.violations(q[None])),
        ("distances", lambda q: cc.distances(q[None])),
    ]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--reps", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/out/check_breakdown.csv")
    args = ap.parse_args()
    rows = []
    for name, cc, Q in _problems(args.reps, args.seed):
        stages = _stages(cc)
        for _, fn in stages:  # warm-up
            fn(Q[0])
        t = np.empty((len(stages), Q.shape[0]))
        for i, q in enumerate(Q):
            for k, (_, fn) in enumerate(stages):
                t0 = time.perf_counter()
                fn(q)
                t[k, i] = (time.perf_counter() - t0) * 1e6
        for k, (stage, _) in enumerate(stages):
            row = {
                "problem": name,
                "constraints": cc.m,
                "frames": len(cc.frames),
                "stage": stage,
                "median_us": round(float(np.median(t[k])), 1),
                "p90_us": round(float(np.percentile(t[k], 90)), 1),
                "reps": Q.shape[0],
            }
            rows.append(row)
            print(", ".join(str(row[f]) for f in FIELDS))
    write_csv(args.out, rows, FIELDS)


if __name__ == "__main__":
    main()
