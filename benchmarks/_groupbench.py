"""Timing a batched region group against one call per region (shared by the group benchmarks)."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from pbd.planning._regions import GenericGroup, RegionGroup

#: Columns every comparison row has (benchmarks add their own first).
COMPARE_FIELDS = ["n", "op", "loop_us", "group_us", "speedup"]


def median_us(f: Callable[[np.ndarray], Any], V: np.ndarray, calls: int) -> float:
    """Median wall time of ``f(V)`` over ``calls`` calls after one warm-up, µs."""
    f(V)
    ts = []
    for _ in range(calls):
        t = time.perf_counter()
        f(V)
        ts.append(time.perf_counter() - t)
    return float(np.median(ts) * 1e6)


def compare_rows(
    regions: Sequence,
    group: type[RegionGroup],
    V: np.ndarray,
    calls: int,
    ops: Sequence[str],
    **extra: Any,
) -> Iterator[dict[str, Any]]:
    """One row per operation: ``GenericGroup`` (a call per region) vs ``group`` on values
    ``V (n, m, 3)``; ``extra`` columns go first."""
    a, b = GenericGroup(regions), group(regions)
    for op in ops:
        g, h = median_us(getattr(a, op), V, calls), median_us(getattr(b, op), V, calls)
        yield {
            **extra,
            "n": V.shape[0],
            "op": op,
            "loop_us": round(g, 1),
            "group_us": round(h, 1),
            "speedup": round(g / h, 2),
        }
