"""Small-matrix BLAS work with the default thread pool vs one thread (pbd._threads), as CSV.

Usage::

    python benchmarks/blas_threads.py [--repeat 2000] [--out benchmarks/out/blas_threads.csv]

Times the operations the planner repeats thousands of times per plan: the damped normal
equations of a Newton projection step (``J^T J`` of a ``rows x dof`` Jacobian, a ``dof x dof``
solve) for adero (46 joints) and albert-sized (14) problems, and a batch of 3 x 3 rotation
products. Columns: ``case, rows, dof, threads, us_per_call, load_1min``. The load average is
recorded because the gap grows with it: threads waiting for busy cores.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from _csvout import write_csv
from threadpoolctl import threadpool_info

from pbd._threads import single_blas_thread

FIELDS = ("case", "rows", "dof", "threads", "us_per_call", "load_1min")


def _normal_step(J: np.ndarray, r: np.ndarray) -> np.ndarray:
    A = J.T @ J
    A[np.diag_indices_from(A)] += 1e-3
    return -np.linalg.solve(A, J.T @ r)


def _time(fn, repeat: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - t0) / repeat * 1e6


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2000)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/blas_threads.csv"))
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    default_threads = max((i.get("num_threads", 1) for i in threadpool_info()), default=1)
    cases = []
    for rows, dof in ((210, 46), (720, 46), (60, 14)):
        J = rng.normal(size=(rows, dof))
        r = rng.normal(size=rows)
        cases.append((f"newton_step_{rows}x{dof}", rows, dof, lambda J=J, r=r: _normal_step(J, r)))
    R = rng.normal(size=(256, 3, 3))
    cases.append(("rotations_256", 256, 3, lambda: R @ R))
    out = []
    for name, rows, dof, fn in cases:
        for label in ("default", "one"):
            if label == "one":
                with single_blas_thread():
                    us = _time(fn, args.repeat)
                threads = 1
            else:
                us = _time(fn, args.repeat)
                threads = default_threads
            row = {
                "case": name,
                "rows": rows,
                "dof": dof,
                "threads": threads,
                "us_per_call": round(us, 2),
                "load_1min": round(os.getloadavg()[0], 2),
            }
            out.append(row)
            print(row)
    write_csv(args.out, out, FIELDS)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
