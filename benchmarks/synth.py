"""Benchmark of the synthetic teacher: synthesis and writing time per demo, file size, per task.

For every task file (or the ones named), synthesizes ``--n`` demonstrations of the initial set
with the task's own durations and writes them to a temporary directory.

Usage::

    python benchmarks/synth.py [--out benchmarks/out/synth.csv] [--n 3] [--tasks pour_in ...]

The CSV has one row per (task, demo): ``task, demo, duration_s, synth_s, write_s, file_bytes,
pauses, mistake``; a per-task summary (means) is printed.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from pbd.tasks import list_tasks, load_task, task_path
from pbd.teacher import synthesize_demo, write_demo
from pbd.world import load_scene, scene_path


def bench_task(name: str, n: int, tmp: Path) -> list[dict]:
    """Rows of one task: time to synthesize and to write each demo, file size."""
    task = load_task(task_path(name))
    src = task.source("initial")
    scene = load_scene(scene_path(task.scene_of("initial")))
    rows = []
    for i in range(n):
        rng = np.random.default_rng([src.seed, i])
        t0 = time.perf_counter()
        demo = synthesize_demo(task, src.script, rng, scene=scene, mistakes=src.mistakes)
        t1 = time.perf_counter()
        path = write_demo(demo, tmp / f"{name}_{i:03d}.mcap")
        t2 = time.perf_counter()
        rows.append(
            {
                "task": name,
                "demo": i,
                "duration_s": demo.duration,
                "synth_s": t1 - t0,
                "write_s": t2 - t1,
                "file_bytes": path.stat().st_size,
                "pauses": demo.ground_truth["n_pauses"],
                "mistake": demo.ground_truth["is_mistake"],
            }
        )
    return rows


def main() -> None:
    """Run the benchmark and write the CSV."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="benchmarks/out/synth.csv")
    p.add_argument("--n", type=int, default=3, help="demonstrations per task")
    p.add_argument("--tasks", nargs="*", help="task names (default: every task file)")
    args = p.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.tasks or list_tasks():
            rows += bench_task(name, args.n, Path(tmp))
    df = pd.DataFrame(rows)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp_csv = out.with_suffix(".csv.tmp")
    df.to_csv(tmp_csv, index=False)
    tmp_csv.replace(out)
    summary = df.groupby("task")[["duration_s", "synth_s", "write_s", "file_bytes"]].mean()
    print(summary.round(3).to_string())
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
