"""Reachability of the demonstrated wrist poses by the task's robot (pbd issue 6), as CSV.

Usage::

    python benchmarks/reachability.py [--tasks pour_in bottle_in_crate grasp_pringles]
                                      [--demos 6] [--step 0.1] [--seed 0] [--restarts 10]
                                      [--out benchmarks/out/reachability.csv]

For demos ``0 .. demos-1`` of each task's ``initial`` set (careful: no teacher mistakes,
:func:`pbd.teacher.synthesize_set_demo`), :func:`pbd.planning.demo_reachability` checks whether
the robot's ``<side>/human_wrist`` frame reaches the demonstrated wrist poses of every active
hand (every ``step`` s and at every pause midpoint, the subgoals) by inverse kinematics, and
whether it does so without collisions with the scene instances the hand does not hold and with
the fixed robot links.

Rows: ``task, demo, side, phase, after, t0_s, t1_s, samples, reachable, free, subgoals,
subgoals_reachable, subgoals_free``: one per (task, demo, side, phase); samples inside pauses have
``phase = pause`` and ``after`` = the phase the pause follows (one row per pause). The summary
printed per task gives the fraction of subgoal poses that are free, of all active poses, and the
phases with the lowest free fraction.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
from _csvout import write_csv

from pbd.planning import demo_reachability
from pbd.tasks import load_task
from pbd.teacher import synthesize_set_demo
from pbd.world import load_robot

FIELDS = (
    "task",
    "demo",
    "side",
    "phase",
    "after",
    "t0_s",
    "t1_s",
    "samples",
    "reachable",
    "free",
    "subgoals",
    "subgoals_reachable",
    "subgoals_free",
    "collisions",
)
ROOT = Path(__file__).resolve().parents[1]


def _pause_of(pauses: list, x: float) -> float | None:
    """Start of the pause containing ``x`` s (None if none)."""
    for a, b in pauses:
        if a <= x <= b:
            return float(a)
    return None


def _top_pairs(collisions: tuple, idx: list[int], k: int = 4) -> str:
    """The ``k`` body pairs colliding most often in samples ``idx``: ``a|b:count;...``."""
    c = Counter(p for i in idx for p in collisions[i])
    return ";".join(f"{a}|{b}:{n}" for (a, b), n in c.most_common(k))


def task_rows(task_name: str, demos: int, step: float, seed: int, restarts: int) -> list[dict]:
    """CSV rows of one task (module docstring)."""
    task = load_task(ROOT / "workflows" / "tasks" / f"{task_name}.yaml")
    robot = load_robot(task.robot)
    rows = []
    for i in range(demos):
        demo = synthesize_set_demo(task, "initial", i, careful=True)
        gt = demo.ground_truth
        pauses = [(float(a), float(b)) for a, b in gt["pauses"]]
        # The phase each pause follows: the one ending closest to the pause start.
        ends = {float(ph["t"][1]): ph["name"] for ph in gt["phases"]}
        after_of = {a: ends[min(ends, key=lambda e: abs(e - a))] for a, _ in pauses}
        res = demo_reachability(demo, robot, step=step, seed=seed, restarts=restarts)
        for side, w in res.items():
            groups: dict[tuple[str, str], list[int]] = defaultdict(list)
            for k, (ph, x) in enumerate(zip(w.phases.tolist(), w.times.tolist(), strict=True)):
                a = _pause_of(pauses, x) if ph == "pause" else None
                groups[(ph, after_of[a] if a is not None else "")].append(k)
            for (ph, after), idx in groups.items():
                m = np.array(idx)
                sg = w.is_subgoal[m]
                rows.append(
                    {
                        "task": task_name,
                        "demo": demo.demo_id,
                        "side": side,
                        "phase": ph,
                        "after": after,
                        "t0_s": round(float(w.times[m].min()), 3),
                        "t1_s": round(float(w.times[m].max()), 3),
                        "samples": int(m.size),
                        "reachable": int(w.reachable[m].sum()),
                        "free": int(w.free[m].sum()),
                        "subgoals": int(sg.sum()),
                        "subgoals_reachable": int(w.reachable[m][sg].sum()),
                        "subgoals_free": int(w.free[m][sg].sum()),
                        "collisions": _top_pairs(w.collisions, idx),
                    }
                )
    return rows


def _parse_pairs(text: str) -> Counter:
    out: Counter = Counter()
    for item in filter(None, text.split(";")):
        pair, n = item.rsplit(":", 1)
        out[pair] += int(n)
    return out


def summary(task_name: str, rows: list[dict], worst: int = 5) -> str:
    """Per-task summary lines: fractions over demos and sides, every subgoal, worst phases."""
    rs = [r for r in rows if r["task"] == task_name]

    def tot(key: str) -> int:
        return sum(r[key] for r in rs)

    n, ns = tot("samples"), tot("subgoals")
    lines = [
        f"{task_name}: {len({r['demo'] for r in rs})} demos; subgoal poses free "
        f"{tot('subgoals_free')}/{ns} ({tot('subgoals_free') / max(ns, 1):.0%}), reachable "
        f"{tot('subgoals_reachable')}/{ns}; all active poses free {tot('free')}/{n} "
        f"({tot('free') / max(n, 1):.0%}), reachable {tot('reachable')}/{n} "
        f"({tot('reachable') / max(n, 1):.0%})"
    ]
    agg: dict[tuple[str, str, str], list] = defaultdict(lambda: [0, 0, 0, 0, 0, 0, Counter()])
    for r in rs:
        a = agg[(r["side"], r["phase"], r["after"])]
        for k, key in enumerate(FIELDS[7:13]):
            a[k] += r[key]
        a[6] += _parse_pairs(r["collisions"])

    def pairs(c: Counter) -> str:
        return ", ".join(f"{p} {m}" for p, m in c.most_common(3))

    for side in dict.fromkeys(r["side"] for r in rs):
        sg = [(k[2], v) for k, v in agg.items() if k[0] == side and v[3]]
        lines.append(
            f"  {side} subgoals (free/reachable/n): "
            + ", ".join(f"{name} {v[5]}/{v[4]}/{v[3]}" for name, v in sg)
        )
    motion = [(v[2] / v[0], k, v) for k, v in agg.items() if k[1] != "pause" and v[2] < v[0]]
    for frac, (side, ph, _), v in sorted(motion, key=lambda x: x[0])[:worst]:
        lines.append(
            f"  {side} {ph}: free {v[2]}/{v[0]} ({frac:.0%}), reachable {v[1]}/{v[0]}"
            + (f"; collisions: {pairs(v[6])}" if v[6] else "")
        )
    bad = Counter()
    for (_, ph, _), v in agg.items():
        if ph == "pause":
            bad += v[6]
    if bad:
        lines.append(f"  pause collisions (pair samples): {pairs(bad)}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="+", default=["pour_in", "bottle_in_crate", "grasp_pringles"])
    ap.add_argument("--demos", type=int, default=6)
    ap.add_argument("--step", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--restarts", type=int, default=10)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "reachability.csv")
    args = ap.parse_args(argv)
    rows: list[dict] = []
    for name in args.tasks:
        t0 = time.perf_counter()
        rows += task_rows(name, args.demos, args.step, args.seed, args.restarts)
        print(summary(name, rows), f"\n  ({time.perf_counter() - t0:.1f} s)", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(args.out, rows, FIELDS)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
