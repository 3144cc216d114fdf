"""Motion planning from constraint sets (thesis §3.2.3, §3.4; DESIGN.md §6).

* World states of configurations: :class:`FrameResolver` (robot frames by FK, scene frames,
  objects attached to robot links, base pose) and :class:`RobotWorldState` (a
  :class:`~pbd.constraints.WorldState` of ``Q (n, dof)``).
* Fast checks: :class:`CompiledConstraints` — one FK pass, one vectorised call per constraint
  type and per region kind; residuals ``v - P_R(v)`` with Jacobians for projection.
* Projection (§3.4.1): :func:`project_newton` (damped least squares), :func:`project_rgd`
  (randomized gradient descent), :class:`ConstraintProjector` (both), :class:`ProjectionResult`;
  :func:`project_contact` moves a free body along gravity/a normal into contact;
  :class:`PlacementSettler` levels and drops a released object onto its support.
* Goal sampling (§3.4.2): :class:`GoalSampler` from constraint sampling sets
  (:func:`sampling_pairs`), :class:`GoalSet` with per-constraint :class:`ConstraintStats`.
* Planners on a :class:`ConstrainedProblem` of injected callables: :class:`CBiRRT`
  (Algorithm 9, shortcut smoothing, :func:`densify` to the 1 cm / 1° resolution) and
  :func:`solve_ompl` (OMPL ``RRTConnect`` on ``ProjectedStateSpace``), both returning a
  :class:`PlannerResult`.
* Strategy graphs: :class:`GraphPlanner` plans a linear graph node by node with backtracking
  into a :class:`PlanResult`, over one or several arm chains, with grasps attached at Pick
  goals and released at Place goals (a :class:`PlanContext` per level); its trace of goal
  rounds, segment attempts and backtracks is :attr:`PlanResult.events` (:class:`PlanEvent`).
* Robots and scenes: :func:`map_to_robot` (which model constraints a robot plans, which are
  deferred to the relax stage, §4.3; grasps; human wrists onto the robot's
  ``<side>/human_wrist`` correspondence frames; hands at rest, :func:`rest_phases`),
  :func:`plan_in_scene` (a :class:`ScenePlan`: mapping, planning, timing, densified
  :class:`pbd.io.Plan`, grasp quality at Pick goals by :func:`robot_grasp_quality`),
  :class:`SceneCollision`; :func:`plan_to_file` (the ``plan``
  stage and ``pbd plan``: sampled scene, plan MCAP, path and physics-replay checks, summary).
* Reference problems: :func:`sphere_problem`, :func:`torus_problem`,
  :func:`arm_height_problem`, :func:`random_constraint_set`.
"""

from pbd.planning._cbirrt import CBiRRT, PlannerResult, Tree, densify
from pbd.planning._compiled import CompiledConstraints
from pbd.planning._contact import ContactProjection, PlacementSettler, project_contact
from pbd.planning._examples import (
    ArmProblem,
    arm_height_problem,
    example_resolver,
    pringles_grasp_graph,
    random_constraint_set,
    sphere_function,
    sphere_problem,
    torus_function,
    torus_problem,
)
from pbd.planning._goals import ConstraintStats, GoalSampler, GoalSet, SamplingPair, sampling_pairs
from pbd.planning._graph import GraphPlanner, PlanContext, PlanEvent, PlanResult, Segment
from pbd.planning._mapping import (
    DeferredConstraint,
    GraspEvent,
    RobotMapping,
    map_to_robot,
    rest_phases,
)
from pbd.planning._ompl import solve_ompl
from pbd.planning._plan_file import (
    add_plan_arguments,
    one_line,
    path_check,
    plan_to_file,
    replay_check,
    replay_supports,
    run_plan_args,
)
from pbd.planning._problem import ConstrainedProblem, task_space_resolution
from pbd.planning._projection import (
    ConstraintProjector,
    ProjectionResult,
    project_newton,
    project_rgd,
)
from pbd.planning._reach import WristReach, demo_reachability, wrist_reachability
from pbd.planning._robot_plan import (
    SceneCollision,
    ScenePlan,
    free_start,
    placement_settler,
    plan_in_scene,
    robot_grasp_quality,
    timed_path,
)
from pbd.planning._state import PIN_MAX_BATCH, FrameResolver, FrameSpec, RobotWorldState
from pbd.planning._steer import null_space_walk, task_space_steer, task_space_track

__all__ = [
    "ContactProjection",
    "PlacementSettler",
    "project_contact",
    "GraphPlanner",
    "PlanContext",
    "DeferredConstraint",
    "GraspEvent",
    "RobotMapping",
    "map_to_robot",
    "rest_phases",
    "WristReach",
    "demo_reachability",
    "wrist_reachability",
    "SceneCollision",
    "add_plan_arguments",
    "one_line",
    "path_check",
    "replay_check",
    "replay_supports",
    "plan_to_file",
    "run_plan_args",
    "ScenePlan",
    "free_start",
    "placement_settler",
    "plan_in_scene",
    "robot_grasp_quality",
    "timed_path",
    "PlanEvent",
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
    "pringles_grasp_graph",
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
    "null_space_walk",
    "null_space_walk",
    "task_space_steer",
    "task_space_track",
]
