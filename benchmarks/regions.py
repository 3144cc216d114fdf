"""Throughput of ``contains`` and ``distance`` per region type (points per second).

Usage: ``python benchmarks/regions.py [--n 1000000] [--out benchmarks/out/regions.csv]``.
Query points are uniform in the region's sample bounding box padded by 20 %, so roughly half
fall inside. Each timing is the best of ``--repeat`` runs on the same array.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

import pbd.regions as R


def regions() -> dict[str, tuple[R.Region, dict]]:
    """One representative instance per type and the keyword arguments of its queries."""
    rng = np.random.default_rng(0)
    box = R.Box([0.1, -0.2, 0.3], [0.3, -0.5, 0.2], [-0.4, -0.1, -0.2], [0.5, 0.3, 0.1])
    ts = np.linspace(0.0, 1.0, 50)
    seq = R.EllipsoidSequence(
        ts,
        np.column_stack([ts, np.sin(2 * ts), 0.2 * ts]),
        np.stack([np.diag([0.01, 0.004, 0.002]) * (1 + t) for t in ts]),
    )
    return {
        "hypercube": (R.Hypercube([0.1, 0.2, -0.3], [-0.5, -0.1, 0.0], [0.2, 0.4, 0.3]), {}),
        "box": (box, {}),
        "cylinder": (
            R.Cylinder([0.1, 0.2, 0.3], [0.3, 0.2, 0.1], (0.3, 0.6), (0.5, 2.5), (-0.2, 0.4)),
            {},
        ),
        "cylinder (full circle)": (
            R.Cylinder([0, 0, 0], [0.3, 0.2, 0.1], (0.0, 0.5), (-math.pi, math.pi), (0, 0.4)),
            {},
        ),
        "sphere": (
            R.Sphere([0.1, 0.2, 0.3], [0.3, 0.2, 0.1], (0.3, 0.7), (0.3, 2.0), (0.4, 1.9)),
            {},
        ),
        "cone": (
            R.Cone([0.1, 0.2, 0.3], [0.3, 0.2, 0.1], (0.2, 0.7), (0.3, 2.0), (0.2, 0.6)),
            {},
        ),
        "convex_hull (40 pts)": (R.ConvexHull.fit(rng.normal(size=(40, 3))), {}),
        "ellipsoid_sequence (t per point)": (seq, {"t": "per-point"}),
        "ellipsoid_sequence (union, m=50)": (seq, {}),
        "union (box + cylinder)": (
            R.Union([box, R.Cylinder([0, 0, 0], [0, 0, 0], (0, 0.3), (-math.pi, math.pi), (0, 1))]),
            {},
        ),
        "intersection (box + sphere)": (
            R.Intersection([box, R.Sphere([0.1, 0, 0.2], [0, 0, 0], (0, 0.45))]),
            {},
        ),
    }


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def run(n: int, repeat: int) -> pd.DataFrame:
    rows = []
    rng = np.random.default_rng(1)
    for name, (region, kw) in regions().items():
        S = region.sample(2000, rng)
        lo, hi = S.min(axis=0), S.max(axis=0)
        pad = 0.2 * (hi - lo)
        X = rng.uniform(lo - pad, hi + pad, (n, region.dim))
        q = {"t": rng.uniform(0, 1, n)} if kw.get("t") == "per-point" else {}
        region.contains(X[:1000], **{k: v[:1000] for k, v in q.items()})  # warm-up
        tc = _best(lambda region=region, X=X, q=q: region.contains(X, **q), repeat)
        td = _best(lambda region=region, X=X, q=q: region.distance(X, **q), repeat)
        inside = float(region.contains(X, **q).mean())
        rows.append(
            {
                "region": name,
                "kind": region.kind,
                "n_points": n,
                "inside_fraction": round(inside, 3),
                "contains_s": tc,
                "distance_s": td,
                "contains_points_per_s": n / tc,
                "distance_points_per_s": n / td,
            }
        )
    return pd.DataFrame(rows)


def _write_atomic(df: pd.DataFrame, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        df.to_csv(tmp, index=False)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="query points per call")
    ap.add_argument("--repeat", type=int, default=3, help="timings per call (best is kept)")
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/regions.csv"))
    args = ap.parse_args(argv)
    df = run(args.n, args.repeat)
    _write_atomic(df, args.out)
    table = df[["region", "inside_fraction", "contains_points_per_s", "distance_points_per_s"]]
    fmt = {
        "inside_fraction": "{:.2f}".format,
        "contains_points_per_s": "{:,.0f}".format,
        "distance_points_per_s": "{:,.0f}".format,
    }
    print(table.to_string(index=False, formatters=fmt))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
