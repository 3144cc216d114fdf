"""One BLAS thread for the small-matrix work of planning (private).

Planning solves thousands of tiny systems (dof x dof normal equations, 3 x 3 rotations, a few
hundred residual rows). Multi-threaded OpenBLAS gains nothing on these and, on a loaded machine,
loses a lot: a 210 x 46 normal-equation step took 6.2 ms with the default thread pool at load 7 on
2 cores and 0.25 ms with one thread (``benchmarks/blas_threads.py``). The limit is scoped with
:mod:`threadpoolctl` (restored on exit) instead of set process-wide, so a user's own numpy code
is untouched; entering it costs about 0.4 ms, so it wraps whole plans, not single calls.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import wraps
from typing import ParamSpec, TypeVar

from threadpoolctl import threadpool_limits

__all__ = ["single_blas_thread", "with_single_blas_thread"]

P = ParamSpec("P")
R = TypeVar("R")


@contextmanager
def single_blas_thread() -> Iterator[None]:
    """Limit BLAS to one thread inside the block."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def with_single_blas_thread(fn: Callable[P, R]) -> Callable[P, R]:
    """Decorator form of :func:`single_blas_thread`."""

    @wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with single_blas_thread():
            return fn(*args, **kwargs)

    return wrapper
