"""Benchmark of the deduction of the preliminary model (pbd.learning.deduce, thesis §4.2.3–4.2.4).

On the synthetic pick-and-place demonstrations of :func:`pbd.learning.synthetic_pick_place`
(right hand: reach above a box, grasp it, carry it onto a plate, release, retreat), with the
contact frames of :func:`pbd.learning.learn_contact_frames`:

1. ``counts``: one deduction per constraint set (1, 2) and ``order3`` (none, static, all) with a
   fast region bag (hypercube + convex hull): wall time and the number of constraints by type
   and by segment label, next to the thesis's initial counts (Table 5.7, §5.5.2: pour-in 174,
   pressing a key 362, lifting a spoon 140).
2. ``fits``: the default bag of algorithms (:data:`pbd.learning.DEFAULT_KINDS`) on a sample of
   the constraint value sets of one model, as the deduction fits it (sector kinds screened,
   the best one refined: ``_fit_region``) and exhaustively (every kind at full effort,
   ``fit_best``): seconds, winner and area of both, per constraint type; the default-bag
   deduction time is extrapolated from the screened fits.

Usage::

    python benchmarks/deduce.py [--out benchmarks/out/deduce.csv] [--demos 4] [--sample 6]

Writes ``<out>`` (counts) and ``<out stem>_fits.csv``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from pbd.constraints import CachedWorldState
from pbd.learning import (
    DEFAULT_KINDS,
    deduce_with_report,
    learn_contact_frames,
    prepare_demos,
    synthetic_pick_place,
)
from pbd.learning._deduce import _fit_region
from pbd.regions import fit_best
from pbd.regions import from_dict as region_from_dict

FAST = {k: ("hypercube", "convex_hull") for k in DEFAULT_KINDS}
THESIS = {"pour_in (set 1)": 174, "press_key (set 2)": 362, "lift_spoon (set 2)": 140}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="benchmarks/out/deduce.csv")
    ap.add_argument("--demos", type=int, default=4)
    ap.add_argument("--sample", type=int, default=6, help="value sets per constraint type")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    t = time.perf_counter()
    demos, seg = synthetic_pick_place(args.demos, seed=args.seed)
    cfs = learn_contact_frames(demos, seg)
    print(f"synthesized {args.demos} demos in {time.perf_counter() - t:.2f} s")

    rows = []
    models = {}
    for cs in (1, 2):
        for order3 in ("none", "static", "all"):
            params = {"kinds": FAST, "order3": order3}
            t = time.perf_counter()
            g, rep = deduce_with_report(
                demos, seg, cfs, constraint_set=cs, hands=["right"], name="pp", params=params
            )
            dt = time.perf_counter() - t
            models[(cs, order3)] = g
            row = {
                "constraint_set": cs,
                "order3": order3,
                "demos": args.demos,
                "seconds": round(dt, 3),
                "total": sum(rep.counts.values()),
                **{f"type:{k}": v for k, v in rep.counts.items()},
                **{f"label:{k}": v for k, v in rep.counts_by_label.items()},
                "removed_trivial": rep.removed_trivial,
                "removed_equivalent": rep.removed_equivalent,
            }
            rows.append(row)
            print(row)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    df = pd.DataFrame(rows).fillna(0)
    df.to_csv(out, index=False)
    print(f"thesis initial counts: {THESIS}")

    # Default bag on a sample of value sets of the set-1 model (order3 none).
    g = models[(1, "none")]
    ds = prepare_demos(demos, seg, cfs, hands=["right"], params={"order3": "none"})
    index = {n: i for i, n in enumerate(ds.nodes)}
    rng = np.random.default_rng(args.seed)
    by_type: dict[str, list] = {}
    for loc in g.locate_constraints():
        if loc.constraint.kind in DEFAULT_KINDS:
            by_type.setdefault(loc.constraint.kind, []).append(loc)
    fit_rows = []
    for kind, locs in sorted(by_type.items()):
        pick = rng.choice(len(locs), min(args.sample, len(locs)), replace=False)
        for i in pick:
            loc = locs[int(i)]
            if loc.kind == "node":
                k, sec = index[loc.owner] - 1, "node"
            else:
                k, sec = index[g.arc(loc.owner).from_node], "arc"
            vals = np.concatenate(
                [
                    loc.constraint.value(CachedWorldState(w.subset(ix)))
                    for w, ix in zip(ds.worlds, ds.windows(k, sec), strict=True)
                ]
            )
            vals = vals[np.all(np.isfinite(vals), axis=1)]
            t = time.perf_counter()
            r = region_from_dict(_fit_region(vals, DEFAULT_KINDS[kind], {}))
            dt = time.perf_counter() - t
            t = time.perf_counter()
            full = fit_best(vals, kinds=DEFAULT_KINDS[kind])
            fit_rows.append(
                {
                    "type": kind,
                    "constraint": loc.constraint.id,
                    "points": vals.shape[0],
                    "seconds": round(dt, 4),
                    "winner": r.kind,
                    "area": r.surface_area(),
                    "seconds_exhaustive": round(time.perf_counter() - t, 4),
                    "winner_exhaustive": full.kind,
                    "area_ratio": r.surface_area() / max(full.surface_area(), 1e-300),
                }
            )
            print(fit_rows[-1])
    fits = pd.DataFrame(fit_rows)
    fits.to_csv(out.with_name(out.stem + "_fits.csv"), index=False)
    mean = fits.groupby("type")["seconds"].mean()
    counts = {k: len(v) for k, v in by_type.items()}
    est = sum(mean[k] * counts[k] for k in counts)
    print(f"default-bag fit seconds per constraint by type: {mean.round(3).to_dict()}")
    print(f"extrapolated default-bag fit time for {sum(counts.values())} constraints: {est:.0f} s")
    print(f"winners: {fits.groupby(['type', 'winner']).size().to_dict()}")
    speed = fits["seconds"].sum() / fits["seconds_exhaustive"].sum()
    # Regions around (nearly) constant values have areas of 1e-17..1e-9: their ratios say
    # nothing (the dict form's 1 µm rounding dominates); compare the others.
    real = fits[fits["area"] / fits["area_ratio"] > 1e-8]
    print(
        f"screened / exhaustive: time {speed:.2f}; area ratio over {len(real)} non-degenerate "
        f"regions: median {real['area_ratio'].median():.4f} max {real['area_ratio'].max():.4f}"
    )


if __name__ == "__main__":
    main()
