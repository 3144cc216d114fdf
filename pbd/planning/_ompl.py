"""OMPL backend: ``RRTConnect`` over ``ob.ProjectedStateSpace`` (DESIGN.md §6; PLATFORM.md).

The same :class:`~pbd.planning.ConstrainedProblem` as :class:`~pbd.planning.CBiRRT` is posed
to OMPL 2.x through its nanobind bindings:

* one Python ``ob.Constraint`` subclass carries the whole residual (``ConstraintIntersection``
  cannot be built from Python). OMPL needs a co-dimension below the ambient dimension; when
  the residual has ``k >= d`` rows they are combined into one row ``|r|`` with gradient
  ``r^T J / |r|``;
* the state validity checker returns a Python ``bool`` (a ``numpy.bool_`` raises
  ``std::bad_cast``) from ``problem.collision_free`` and, for constraints without a residual,
  ``problem.satisfied``;
* goals are an ``ob.GoalStates`` holding every goal configuration;
* ``Constraint.project`` is overridden by the problem's projection (optional).

The solution is simplified and interpolated by OMPL, then densified and re-checked with the
problem's own projection and resolution (:func:`~pbd.planning.densify`), so both backends return
paths validated the same way.

Seeding (one solve per seed, reproducible within a process): OMPL draws every ``RNG``'s local
seed from one process-wide seed generator when the ``RNG`` is constructed (the state sampler of
the planner, the path simplifier, the nearest-neighbour structure are all built inside a
solve). ``ou.RNG.setSeed`` re-seeds that generator even after seeds were drawn; OMPL then
logs "Random number generation already started ... will not lead to deterministic sampling",
which holds for ``RNG`` objects that already exist, not for those constructed afterwards.
:func:`solve_ompl` therefore calls ``setSeed`` (log silenced) before it builds any OMPL object,
so the same seed gives the same path, on the same problem, in any order of calls (tested in
``tests/planning/test_ompl_seed.py``). ``RNG.setLocalSeed`` is bound but only for ``RNG``
objects Python owns; the planner's generators are not reachable from the bindings. The
alternative, one fresh worker process per solve, costs 1.4-1.7 s per solve with ``spawn`` (a new
interpreter importing OMPL and pbd), about 10 ms with a ``forkserver`` that preloads them, and
needs a picklable problem (ours hold closures and pybullet clients); it is not used. Two
caveats: a solve that stops at the time limit depends on the machine's speed, and a problem whose
own projection draws random numbers (the RGD fallback of
:class:`~pbd.planning.ConstraintProjector`) must reset that generator itself to repeat a solve.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from pbd.planning._cbirrt import PlannerResult, densify
from pbd.planning._problem import ConstrainedProblem


def _ompl():  # imported lazily: the bindings print noise at exit and load slowly
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    return ob, og, ou


def _reseed(ou, seed: int) -> None:  # noqa: ANN001 - the ompl.util module
    """Re-seed OMPL's process-wide seed generator: every ``RNG`` built afterwards is seeded
    from it deterministically (module notes)."""
    # The seed generator's seeds are 32-bit and 0 is rejected: map any int to 1 .. 2**32 - 1.
    ou.setLogLevel(ou.LogLevel.LOG_NONE)  # setSeed's "already started" error is expected
    try:
        ou.RNG.setSeed(int(seed) % (2**32 - 1) + 1)
    finally:
        ou.setLogLevel(ou.LogLevel.LOG_ERROR)


def _constraint_class(ob):  # type: ignore[no-untyped-def]
    class ProblemConstraint(ob.Constraint):
        """All residual rows of a problem as one OMPL constraint."""

        def __init__(self, problem: ConstrainedProblem, aggregate: bool, own_projection: bool):
            self.problem = problem
            self.aggregate = aggregate or problem.codim >= problem.dim
            self.own_projection = own_projection
            super().__init__(problem.dim, 1 if self.aggregate else problem.codim)
            self.setTolerance(problem.tolerance)

        def project(self, x):  # noqa: ANN001 - OMPL callback signature
            if not self.own_projection:
                return super().project(x)
            res = self.problem.do_project(np.asarray(x, dtype=np.float64))
            x[:] = res.q
            return bool(res.success)

        def function(self, x, out):  # noqa: ANN001 - OMPL callback signature
            f = np.asarray(self.problem.function(np.asarray(x, dtype=np.float64)))
            if self.aggregate:
                out[0] = float(np.linalg.norm(f))
            else:
                out[:] = f

        def jacobian(self, x, out):  # noqa: ANN001 - OMPL callback signature
            x = np.asarray(x, dtype=np.float64)
            J = self.problem.jac(x)
            if self.aggregate:
                f = np.asarray(self.problem.function(x))
                nrm = float(np.linalg.norm(f))
                out[0, :] = (f @ J) / nrm if nrm > 0 else 0.0
            else:
                out[:, :] = J

    return ProblemConstraint


def solve_ompl(
    problem: ConstrainedProblem,
    time_limit: float = 10.0,
    seed: int | None = 0,
    *,
    planner_range: float | None = None,
    delta: float | None = None,
    simplify: bool = True,
    check_satisfied: bool = False,
    aggregate: bool = False,
    own_projection: bool | None = None,
) -> PlannerResult:
    """Plan with OMPL's ``RRTConnect`` on the projected constrained state space.

    Parameters
    ----------
    problem : ConstrainedProblem
    time_limit : float
        Seconds for ``solve``.
    seed : int, optional
        Re-seeds OMPL's seed generator before the solve (module notes): the same seed gives
        the same path. ``None`` leaves OMPL's generator as it is (not reproducible).
    planner_range : float, optional
        ``RRTConnect.setRange`` (configuration-space units).
    delta : float, optional
        ``ProjectedStateSpace.setDelta``, the step of the discrete geodesic (default: the
        problem's resolution).
    simplify : bool
        Run OMPL's path simplifier.
    own_projection : bool, optional
        Override ``Constraint.project`` with ``problem.project`` (damped Newton + RGD); default:
        when the problem has its own ``project``. OMPL's
        own undamped Newton rarely projects uniform samples of a 7-DOF arm onto six
        position/orientation rows (measured: no tree growth in 20 s); with this projection
        and ``planner_range=0.3`` the arm problem solves.
    aggregate : bool
        Pose the residual as one row ``|r|`` even when ``k < d``.
    check_satisfied : bool
        Also require ``problem.satisfied`` in the validity checker (for constraints that have
        no residual).
    """
    ob, og, ou = _ompl()
    t0 = time.perf_counter()
    d = problem.dim
    if not problem.valid(problem.start):
        return PlannerResult(False, np.zeros((0, d)), 0.0, "invalid_start", "ompl")
    goals = [g for g in problem.goals if problem.valid(g)]
    if not goals:
        return PlannerResult(False, np.zeros((0, d)), 0.0, "invalid_goal", "ompl")
    if seed is not None:
        _reseed(ou, int(seed))
        if problem.reseed is not None:
            problem.reseed(int(seed))
    ou.setLogLevel(ou.LogLevel.LOG_ERROR)

    rvss = ob.RealVectorStateSpace(d)
    bounds = ob.RealVectorBounds(d)
    for i in range(d):
        bounds.setLow(i, float(problem.lower[i]))
        bounds.setHigh(i, float(problem.upper[i]))
    rvss.setBounds(bounds)
    if own_projection is None:
        own_projection = problem.project is not None
    constraint = _constraint_class(ob)(problem, aggregate, own_projection)
    css = ob.ProjectedStateSpace(rvss, constraint)
    # The discrete geodesic step is also OMPL's motion-check resolution: match the problem's.
    css.setDelta(float(problem.resolution if delta is None else delta))
    # Check motions at the problem's resolution (OMPL's default is 1 % of the extent).
    extent = float(np.linalg.norm(problem.upper - problem.lower))
    css.setLongestValidSegmentFraction(min(0.01, problem.resolution / max(extent, 1e-12)))
    csi = ob.ConstrainedSpaceInformation(css)
    ss = og.SimpleSetup(csi)

    def valid(state) -> bool:  # noqa: ANN001 - OMPL callback signature
        x = np.fromiter((state[i] for i in range(d)), dtype=np.float64, count=d)
        if not problem.collision_free(x):
            return False
        return bool(problem.is_satisfied(x)) if check_satisfied else True

    ss.setStateValidityChecker(valid)
    start = css.allocState()
    start.copy([float(v) for v in problem.start])
    ss.setStartState(start)
    goal_states = ob.GoalStates(csi)
    for g in goals:
        st = css.allocState()
        st.copy([float(v) for v in g])
        goal_states.addState(st)
    ss.setGoal(goal_states)
    planner = og.RRTConnect(csi)
    if planner_range is not None:
        planner.setRange(float(planner_range))
    ss.setPlanner(planner)
    ss.setup()
    # The time limit covers the set-up above, the solve and the simplification below (OMPL's
    # own limit is for its solve alone; graph plans overran their limit by 15 % without this).
    status = ss.solve(max(float(time_limit) - (time.perf_counter() - t0), 1e-3))
    solved = bool(status) and bool(ss.haveExactSolutionPath())
    if not solved:
        return PlannerResult(False, np.zeros((0, d)), time.perf_counter() - t0, "timeout", "ompl")
    raw = ss.getSolutionPath()
    raw.interpolate()
    P_raw = _states(raw.getStates(), d)
    P = P_raw
    left = float(time_limit) - (time.perf_counter() - t0)
    if simplify and left > 0:
        ss.simplifySolution(left)
        path = ss.getSolutionPath()
        path.interpolate()
        P = _states(path.getStates(), d)
    goal_index = int(np.argmin(np.linalg.norm(problem.goals - P[-1], axis=1)))
    dense = densify(problem, P)
    if dense is None and simplify:
        # A shortcut of the simplifier can pass between OMPL's check points; fall back to the
        # path as planned.
        dense = densify(problem, P_raw)
    if dense is None:
        return PlannerResult(
            False, np.zeros((0, d)), time.perf_counter() - t0, "densify_failed", "ompl"
        )
    return PlannerResult(
        True, dense, time.perf_counter() - t0, "solved", "ompl", goal_index=goal_index
    )


def _states(states, d: int) -> NDArray[np.float64]:  # noqa: ANN001 - OMPL state list
    return np.array([[s[i] for i in range(d)] for s in states], dtype=np.float64)
