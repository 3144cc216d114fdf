"""Motion planning from constraint sets (thesis §3.2.3, §3.4; DESIGN.md §6).

* World states of configurations: :class:`FrameResolver` (robot frames by FK, scene frames,
  objects attached to robot links, base pose) and :class:`RobotWorldState` (a
  :class:`~pbd.constraints.WorldState` of ``Q (n, dof)``).
* Fast checks: :class:`CompiledConstraints` — one FK pass, one vectorised call per constraint
  type and per region kind; residuals ``v - P_R(v)`` with Jacobians for projection.
* Projection (§3.4.1): :func:`project_newton` (damped least squares), :func:`project_rgd`
  (randomized gradient descent), :class:`ConstraintProjector` (both), :class:`ProjectionResult`;
  :func:`project_contact` moves a free body along gravity/a normal into contact.
* Goal sampling (§3.4.2): :class:`GoalSampler` from constraint sampling sets
  (:func:`sampling_pairs`), :class:`GoalSet` with per-constraint :class:`ConstraintStats`.
* Planners on a :class:`ConstrainedProblem` of injected callables: :class:`CBiRRT`
  (Algorithm 9, shortcut smoothing, :func:`densify` to the 1 cm / 1° resolution) and
  :func:`solve_ompl` (OMPL ``RRTConnect`` on ``ProjectedStateSpace``), both returning a
  :class:`PlannerResult`.
* Strategy graphs: :class:`GraphPlanner` plans a linear graph node by node with backtracking
  into a :class:`PlanResult`.
* Reference problems: :func:`sphere_problem`, :func:`torus_problem`,
  :func:`arm_height_problem`, :func:`random_constraint_set`.
"""

from pbd.planning._cbirrt import CBiRRT, PlannerResult, Tree, densify
from pbd.planning._compiled import CompiledConstraints
from pbd.planning._contact import ContactProjection, project_contact
from pbd.planning._examples import (
    ArmProblem,
    arm_height_problem,
    example_resolver,
    random_constraint_set,
    sphere_function,
    sphere_problem,
    torus_function,
    torus_problem,
)
from pbd.planning._goals import ConstraintStats, GoalSampler, GoalSet, SamplingPair, sampling_pairs
from pbd.planning._graph import GraphPlanner, PlanResult, Segment
from pbd.planning._ompl import solve_ompl
from pbd.planning._problem import ConstrainedProblem, task_space_resolution
from pbd.planning._projection import (
    ConstraintProjector,
    ProjectionResult,
    project_newton,
    project_rgd,
)
from pbd.planning._state import PIN_MAX_BATCH, FrameResolver, FrameSpec, RobotWorldState

__all__ = [
    "ContactProjection",
    "project_contact",
    "GraphPlanner",
    "PlanResult",
    "Segment",
    "ConstraintStats",
    "GoalSampler",
    "GoalSet",
    "SamplingPair",
    "sampling_pairs",
    "ArmProblem",
    "arm_height_problem",
    "example_resolver",
    "random_constraint_set",
    "sphere_function",
    "sphere_problem",
    "torus_function",
    "torus_problem",
    "PIN_MAX_BATCH",
    "CBiRRT",
    "CompiledConstraints",
    "ConstrainedProblem",
    "ConstraintProjector",
    "FrameResolver",
    "FrameSpec",
    "PlannerResult",
    "ProjectionResult",
    "RobotWorldState",
    "Tree",
    "densify",
    "project_newton",
    "project_rgd",
    "solve_ompl",
    "task_space_resolution",
]
