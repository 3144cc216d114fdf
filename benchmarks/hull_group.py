"""HullGroup vs GenericGroup: time per call of distance / contains / project for m convex hulls.

Usage: ``python benchmarks/hull_group.py [--calls 200] [--out benchmarks/out/hull_group.csv]``.
Synthetic rows: m hulls of ``v`` vertices (random points on an ellipsoid, radius ~5 cm,
margin 1 mm), n values each sampled from its hull plus 1 cm noise. Model rows: the ConvexHull
regions of each node of ``models/grasp_pringles/preliminary.yaml``, values sampled likewise.
Each number is the median over ``--calls`` calls.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _csvout import write_csv  # noqa: E402
from _groupbench import COMPARE_FIELDS, compare_rows  # noqa: E402

from pbd.graph import load_graph  # noqa: E402
from pbd.planning._regions import HullGroup  # noqa: E402
from pbd.regions import ConvexHull  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIELDS = ["case", "m", "vertices", *COMPARE_FIELDS]


def _values(hulls, n, rng):
    S = np.stack([h.sample(n, rng) for h in hulls], axis=1)
    return S + rng.normal(size=S.shape) * 0.01


def _rows(case, hulls, n, rng, calls, ops, vertices):
    V = _values(hulls, n, rng)
    yield from compare_rows(
        hulls, HullGroup, V, calls, ops, case=case, m=len(hulls), vertices=vertices
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--calls", type=int, default=200)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/out/hull_group.csv")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for m in (10, 36):
        for nv in (30, 170):
            hulls = []
            for _ in range(m):
                P = rng.normal(size=(nv, 3))
                P /= np.linalg.norm(P, axis=1, keepdims=True)
                P = P * rng.uniform(0.03, 0.07, 3) + rng.normal(size=3) * 0.3
                hulls.append(ConvexHull(P, 0.001))
            for n in (1, 64):
                ops = ("distance", "contains", "project")
                rows += list(_rows("synthetic", hulls, n, rng, args.calls, ops, nv))
                print(rows[-3:], flush=True)
    graph = load_graph(ROOT / "models/grasp_pringles/preliminary.yaml")
    for node in graph.nodes:
        hulls = [c.region for c in node.constraints if isinstance(c.region, ConvexHull)]
        if not hulls:
            continue
        nv = int(np.mean([len(h.points) for h in hulls]))
        for n in (1, 64):
            rows += list(_rows(f"pringles:{node.id}", hulls, n, rng, args.calls, ("distance",), nv))
            print(rows[-1], flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(args.out, rows, FIELDS)


if __name__ == "__main__":
    main()
