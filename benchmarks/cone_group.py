"""ConeGroup vs the per-region loop (GenericGroup): time per call for m cone sectors, n values.

Usage: ``python benchmarks/cone_group.py [--calls 300] [--out benchmarks/out/cone_group.csv]``.
Synthetic rows: m random cone sectors (apex within 30 cm, heights up to 0.5 m, partial and full
arcs, p0 = 0 and > 0), n values each sampled from its cone plus 5 cm noise, for distance /
contains / project. Model rows: the Cone regions of each node of
``models/bottle_in_crate/preliminary.yaml``, values sampled likewise, distance only. Each number
is the median over ``--calls`` calls (µs).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _csvout import write_csv  # noqa: E402
from _groupbench import COMPARE_FIELDS, compare_rows  # noqa: E402

from pbd.graph import load_graph  # noqa: E402
from pbd.planning._regions import ConeGroup  # noqa: E402
from pbd.regions import Cone  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIELDS = ["case", "m", *COMPARE_FIELDS]


def _cones(m: int, rng: np.random.Generator) -> list[Cone]:
    out = []
    for j in range(m):
        a0 = rng.uniform(-math.pi, math.pi)
        width = 2 * math.pi if j % 3 == 0 else rng.uniform(0.5, 6.0)
        h0 = 0.0 if j % 4 == 0 else rng.uniform(0.0, 0.2)
        p0 = 0.0 if j % 2 == 0 else rng.uniform(0.0, 0.4)
        out.append(
            Cone(
                rng.normal(size=3) * 0.3,
                rng.normal(size=3),
                (h0, h0 + rng.uniform(0.1, 0.3)),
                (a0, a0 + width),
                (p0, p0 + rng.uniform(0.1, 0.8)),
            )
        )
    return out


def _rows(case, cones, n, rng, calls, ops):
    S = np.stack([c.sample(n, rng) for c in cones], axis=1)
    V = S + rng.normal(size=S.shape) * 0.05
    yield from compare_rows(cones, ConeGroup, V, calls, ops, case=case, m=len(cones))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--calls", type=int, default=300)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/out/cone_group.csv")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for m in (1, 8, 32):
        cones = _cones(m, rng)
        for n in (1, 16):
            rows += list(
                _rows("synthetic", cones, n, rng, args.calls, ("distance", "contains", "project"))
            )
            for r in rows[-3:]:
                print(r, flush=True)
    graph = load_graph(ROOT / "models/bottle_in_crate/preliminary.yaml")
    for node in graph.nodes:
        cones = [c.region for c in node.constraints if isinstance(c.region, Cone)]
        if not cones:
            continue
        for n in (1, 16):
            rows += list(
                _rows(f"bottle_in_crate:{node.id}", cones, n, rng, args.calls, ("distance",))
            )
            print(rows[-1], flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(args.out, rows, FIELDS)


if __name__ == "__main__":
    main()
