"""HullGroup nearest points: the most-violated-facet fast path against all visible facets, as CSV.

Usage::

    python benchmarks/hull_nearest.py [--model models/pour_in/preliminary.yaml]
        [--arc n4 n5] [--calls 50] [--out benchmarks/out/hull_nearest.csv]

The full-rank 3-D convex hulls of one arc of a learned model (default pour-in n4 -> n5, the
largest arc set of the default task) are evaluated with :meth:`HullGroup.distance` on values
drawn from each hull's points plus Gaussian noise of ``noise`` m (3 mm: the last Newton steps of
a projection; 2 and 10 cm: random samples and RGD candidates), ``n`` values per call (1: a Newton
residual; 16: an RGD batch). ``all_facets_us`` forces the exact part over every visible facet
(``HullGroup._nearest_all``), ``fast_path_us`` is the default :meth:`HullGroup._nearest`, which
settles a (hull, value) pair by its most violated facet when the value projects into it. Rows:
``arc, hulls, n, noise_m, all_facets_us, fast_path_us, speedup, max_abs_diff`` (median over
``--calls`` calls per value set; the distances of both must agree to 1e-12).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _csvout import write_csv  # noqa: E402

from pbd.graph import load_graph  # noqa: E402
from pbd.planning._regions import HullGroup  # noqa: E402
from pbd.regions import ConvexHull  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIELDS = (
    "arc",
    "hulls",
    "n",
    "noise_m",
    "all_facets_us",
    "fast_path_us",
    "speedup",
    "max_abs_diff",
)


class _AllFacets(HullGroup):
    """HullGroup without the fast path (the reference)."""

    def _nearest(self, A, planes, sel, worst):  # noqa: ANN001, ANN202 - same signature
        return self._nearest_all(A, planes, sel)


def _median_us(group: HullGroup, sets: list[np.ndarray], calls: int) -> float:
    group.distance(sets[0])
    ts = []
    for k in range(calls):
        V = sets[k % len(sets)]
        t = time.perf_counter()
        group.distance(V)
        ts.append(time.perf_counter() - t)
    return float(np.median(ts) * 1e6)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", type=Path, default=ROOT / "models/pour_in/preliminary.yaml")
    ap.add_argument("--arc", nargs=2, default=["n4", "n5"])
    ap.add_argument("--calls", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/out/hull_nearest.csv")
    a = ap.parse_args(argv)
    if not a.model.exists():
        print(f"no {a.model}: run the pipeline for its task first", file=sys.stderr)
        return 1
    g = load_graph(a.model)
    arcs = [x for x in g.arcs if (x.from_node, x.to_node) == tuple(a.arc)]
    if not arcs:
        print(f"{a.model}: no arc {a.arc[0]} -> {a.arc[1]}", file=sys.stderr)
        return 1
    hulls = [
        c.region
        for c in arcs[0].constraints
        if isinstance(c.region, ConvexHull) and c.region.dim == 3 and c.region.rank == 3
    ]
    fast, ref = HullGroup(hulls), _AllFacets(hulls)
    rng = np.random.default_rng(a.seed)
    rows = []
    for n in (1, 16):
        for noise in (0.003, 0.02, 0.1):
            sets = []
            for _ in range(10):
                V = np.stack([h.points[rng.integers(len(h.points), size=n)] for h in hulls], 1)
                sets.append(V + rng.normal(0.0, noise, V.shape))
            diff = max(float(np.abs(fast.distance(V) - ref.distance(V)).max()) for V in sets)
            t_ref, t_fast = _median_us(ref, sets, a.calls), _median_us(fast, sets, a.calls)
            rows.append(
                {
                    "arc": "->".join(a.arc),
                    "hulls": len(hulls),
                    "n": n,
                    "noise_m": noise,
                    "all_facets_us": round(t_ref, 1),
                    "fast_path_us": round(t_fast, 1),
                    "speedup": round(t_ref / t_fast, 2),
                    "max_abs_diff": diff,
                }
            )
            print(rows[-1])
    write_csv(a.out, rows, FIELDS)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
