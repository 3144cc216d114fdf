"""Benchmark of segmentation (§4.1.3) and contact-frame learning (§4.2.2) quality and speed.

Synthetic sets (:func:`pbd.learning._segment_synth.synthetic_pause_demo`): for each noise scale
(factor on the sensor spec of §4.1.1) and repeat, 10 demonstrations of one task with 4 planned
pauses, one with an extra and one with a missing pause. Optionally also a directory of derived
files with ``pbd.ground_truth`` (e.g. the teacher's pour-in after ingest).

Usage::

    python benchmarks/segment.py [--out benchmarks/out/segment.csv] [--repeats 3]
                                 [--derived results/pour_in/ingest/initial]

The CSV has one row per (source, noise_scale, repeat): ``source, noise_scale, repeat, demos,
precision, recall, median_timing_error_s, mistakes_rejected, false_rejections,
mistakes_located, seconds_per_demo``. ``mistakes_located`` is the fraction of rejected mistake
demos (synthetic only) whose reason names the right pause (extra: within 0.3 s of the true
extra pause; missing: the reference's pause of the skipped subgoal).
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

import numpy as np
import pandas as pd

from pbd.io import read_derived
from pbd.learning import Segmenter, segmentation_scores
from pbd.learning._segment_synth import synthetic_pause_demo


def synthetic_row(noise: float, repeat: int) -> dict:
    rng = np.random.default_rng([int(noise * 100), repeat])
    demos, gts = [], {}
    for i in range(10):
        mistake = {3: "extra", 7: "missing"}.get(i)
        s, gt = synthetic_pause_demo(
            rng, 4, noise_scale=noise, mistake=mistake, demo_id=f"demo_{i:03d}", task_seed=repeat
        )
        demos.append(s)
        gts[f"demo_{i:03d}"] = gt
    t0 = time.perf_counter()
    res = Segmenter().fit(demos).result_
    dt = (time.perf_counter() - t0) / len(demos)
    sc = segmentation_scores(res, gts)
    ref = res.demo(res.reference)
    located = []
    for d in res.demos:
        gt = gts[d.demo_id]
        if gt["mistake"] is None or d.accepted:
            continue
        if gt["mistake"] == "extra_pause":
            ts = [float(x) for x in re.findall(r"extra pause at ([0-9.]+) s", d.reason)]
            located.append(len(ts) == 1 and abs(ts[0] - gt["mistake_time"]) < 0.3)
        else:
            ts = [float(x) for x in re.findall(r"pauses at ([0-9.]+) s", d.reason)]
            want = ref.points[gt["mistake_index"]].t_avg
            located.append(len(ts) == 1 and abs(ts[0] - want) < 0.01)
    return {
        "source": "synthetic",
        "noise_scale": noise,
        "repeat": repeat,
        "demos": len(demos),
        "precision": sc["precision"],
        "recall": sc["recall"],
        "median_timing_error_s": sc["median_timing_error"],
        "mistakes_rejected": sc["mistakes_rejected"],
        "false_rejections": len(sc["false_rejections"]),
        "mistakes_located": float(np.mean(located)) if located else float("nan"),
        "seconds_per_demo": dt,
    }


def derived_row(folder: Path) -> dict:
    paths = sorted(folder.glob("demo_*.mcap"))
    demos = [read_derived(p) for p in paths]
    ids = [p.stem for p in paths]
    t0 = time.perf_counter()
    res = Segmenter().fit(demos, ids=ids).result_
    dt = (time.perf_counter() - t0) / len(demos)
    gts = {i: d.metadata.get("pbd.ground_truth", {}) for i, d in zip(ids, demos, strict=True)}
    sc = segmentation_scores(res, gts)
    return {
        "source": str(folder),
        "noise_scale": 1.0,
        "repeat": 0,
        "demos": len(demos),
        "precision": sc["precision"],
        "recall": sc["recall"],
        "median_timing_error_s": sc["median_timing_error"],
        "mistakes_rejected": sc["mistakes_rejected"],
        "false_rejections": len(sc["false_rejections"]),
        "mistakes_located": float("nan"),
        "seconds_per_demo": dt,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="benchmarks/out/segment.csv")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--noise", type=float, nargs="*", default=[0.5, 1.0, 1.5, 2.0])
    ap.add_argument("--derived", type=Path, help="folder of derived MCAPs with ground truth")
    args = ap.parse_args()
    rows = [synthetic_row(n, r) for n in args.noise for r in range(args.repeats)]
    if args.derived is not None:
        rows.append(derived_row(args.derived))
    df = pd.DataFrame(rows)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out, index=False)
    print(df.groupby("source").mean(numeric_only=True).to_string())
    print(df.groupby("noise_scale").mean(numeric_only=True).to_string())


if __name__ == "__main__":
    main()
