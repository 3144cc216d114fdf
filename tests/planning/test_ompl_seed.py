"""OMPL backend: one seed, one path, however many solves ran before in the process."""

from __future__ import annotations

import numpy as np
import pytest

from pbd.planning import solve_ompl, sphere_problem, torus_problem


def _same(a, b) -> bool:
    return a.path.shape == b.path.shape and np.array_equal(a.path, b.path)


@pytest.mark.parametrize("make", [sphere_problem, torus_problem])
def test_same_seed_same_path_in_one_process(make):
    problem = make()
    first = solve_ompl(problem, time_limit=30.0, seed=3)
    other = solve_ompl(problem, time_limit=30.0, seed=4)
    again = solve_ompl(problem, time_limit=30.0, seed=3)
    assert first.success and other.success and again.success
    assert _same(first, again)
    # A different seed explores differently (the generator is really re-seeded).
    assert not _same(first, other)


def test_seed_does_not_depend_on_earlier_solves():
    # A fresh problem object and a solve with another seed in between: still the same path.
    a = solve_ompl(sphere_problem(), time_limit=30.0, seed=11)
    solve_ompl(torus_problem(), time_limit=30.0, seed=0)
    b = solve_ompl(sphere_problem(), time_limit=30.0, seed=11)
    assert a.success and _same(a, b)
