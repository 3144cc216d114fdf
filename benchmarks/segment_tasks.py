"""Segmentation (§4.1.3, §4.2.1) of the synthetic teacher's demonstrations of every task.

For every task file ``workflows/tasks/*.yaml``: synthesize its ``initial`` set (the task file's
seed and mistake rate; ``--n`` demonstrations, default 6, ``--n 0`` for the task file's ``n``),
ingest it in-process, segment it with the task's ``segment:`` parameters and score the pauses
against the recordings' ``pbd.ground_truth``
(:func:`pbd.learning._segment_synth.teacher_task_segmentation`). Optionally every
``--force-every``-th demo (from demo 1) gets a forced teacher mistake (alternately missing and
extra) so that the rejection is exercised on every task.

Usage::

    python benchmarks/segment_tasks.py [--n 6] [--force-every 0] [--tasks pour_in ...]
                                       [--out benchmarks/out/segment_tasks.csv]

The CSV has one row per task: ``task, demos, mistakes, precision, recall,
median_timing_error_s, max_timing_error_s, mistakes_rejected, false_rejections, n_true,
n_detected, synth_s, ingest_s, segment_s``; the table is printed with the total wall time.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from pbd.learning import default_grasp_classifier
from pbd.learning._segment import _true_pauses
from pbd.learning._segment_synth import teacher_task_segmentation

TASKS = Path(__file__).resolve().parents[1] / "workflows" / "tasks"


def forced_mistakes(n: int, every: int) -> dict[int, str | None] | None:
    """Demo index to a forced mistake: demos ``1, 1 + every, ...`` (the reference, demo 0, and
    the others are forced correct), alternately missing and extra."""
    if every <= 0:
        return None
    out: dict[int, str | None] = dict.fromkeys(range(n))
    for k, i in enumerate(range(1, n, every)):
        out[i] = ("missing", "extra")[k % 2]
    return out


def task_row(task_file: Path, n: int | None, every: int, clf, work: Path) -> dict:
    count = n if n else None
    r = teacher_task_segmentation(
        task_file,
        work / task_file.stem,
        n=count,
        forced=forced_mistakes(count or 0, every) if count else None,
        classifier=clf,
    )
    res, gts = r["result"], r["ground_truth"]
    errs = []
    for d in res.demos:
        truth = _true_pauses(gts[d.demo_id])
        td = np.array([p.t_avg for p in d.points if p.detected])
        if truth.size and td.size:
            errs += list(np.min(np.abs(td[:, None] - truth[None, :]), axis=0))
    return {
        "task": r["task"],
        "demos": r["demos"],
        "mistakes": r["n_mistakes"],
        "precision": r["precision"],
        "recall": r["recall"],
        "median_timing_error_s": r["median_timing_error"],
        "max_timing_error_s": float(max(errs)) if errs else float("nan"),
        "mistakes_rejected": r["mistakes_rejected"] if r["n_mistakes"] else float("nan"),
        "false_rejections": len(r["false_rejections"]),
        "n_true": r["n_true"],
        "n_detected": r["n_detected"],
        "synth_s": r["seconds"]["synthesize"],
        "ingest_s": r["seconds"]["ingest"],
        "segment_s": r["seconds"]["segment"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=6, help="demos per task (0: the task file's n)")
    ap.add_argument("--force-every", type=int, default=0, help="force a mistake every k demos")
    ap.add_argument("--tasks", nargs="*", help="task names (default: all)")
    ap.add_argument("--out", default="benchmarks/out/segment_tasks.csv")
    args = ap.parse_args()
    files = sorted(TASKS.glob("*.yaml"))
    if args.tasks:
        files = [f for f in files if f.stem in set(args.tasks)]
    t0 = time.perf_counter()
    clf = default_grasp_classifier()
    rows = []
    with tempfile.TemporaryDirectory(prefix="pbd_segment_tasks_") as tmp:
        for f in files:
            rows.append(task_row(f, args.n, args.force_every, clf, Path(tmp)))
            r = rows[-1]
            print(
                f"{r['task']:28s} P={r['precision']:.3f} R={r['recall']:.3f} "
                f"med={r['median_timing_error_s']:.3f}s rej={r['mistakes_rejected']} "
                f"false_rej={r['false_rejections']}",
                flush=True,
            )
    total = time.perf_counter() - t0
    df = pd.DataFrame(rows)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp_out = out.with_suffix(".csv.tmp")
    df.to_csv(tmp_out, index=False)
    os.replace(tmp_out, out)
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(df.round(3).to_string(index=False))
    ok = (
        (df.precision >= 0.95)
        & (df.recall >= 0.95)
        & (df.median_timing_error_s <= 0.1)
        & (df.mistakes_rejected.fillna(1.0) >= 1.0)
    )
    print(f"{int(ok.sum())}/{len(df)} tasks pass; total {total:.1f} s -> {out}")


if __name__ == "__main__":
    main()
