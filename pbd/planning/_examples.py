"""Reference constrained planning problems for tests and benchmarks.

* :func:`sphere_problem` — OMPL's ConstrainedPlanningSphere demo: a point on the unit sphere in
  R^3 from the south pole ``(0, 0, -1)`` to the north pole ``(0, 0, 1)`` past three thin walls,
  each with a narrow gap (the demo's ``obstacles`` function).
* :func:`torus_problem` — a point on a torus (tube radius 1 about a circle of radius 2 in the
  xy plane, OMPL's ConstrainedPlanningTorus shape) from ``(-2, 0, -1)`` to ``(2, 0, 1)``, with a
  wall across the tube at ``x ≈ 0, y > 0`` so the path must take the other side.
* :func:`arm_height_problem` — a 7-DOF arm (albert's KUKA iiwa) moving its TCP between two
  poses while keeping a fixed height (±5 mm) and a fixed orientation (±0.02 rad per rotation
  vector component), box regions relative to the world, above a block, with self- and world-
  collision checks (python-fcl via :class:`~pbd.world.CollisionWorld`) and the 1 cm / 1°
  path resolution.
* :func:`pringles_grasp_graph` — a hand-written robot strategy graph: reach, side-grasp and lift
  the Pringles can of the ``grasp_pringles`` scene with adero's right hand.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pbd.constraints import (
    ConstraintSet,
    DirectionConstraint,
    OrientationConstraint,
    PositionConstraint,
)
from pbd.planning._compiled import CompiledConstraints
from pbd.planning._problem import ConstrainedProblem, task_space_resolution
from pbd.planning._state import FrameResolver
from pbd.regions import Box, Cylinder, Hypercube, Region, Sphere
from pbd.spatial import matrix_from_rotvec, transform_from_pose
from pbd.world import CollisionWorld, Kinematics, Robot, Shape, load_robot

if TYPE_CHECKING:
    from pbd.graph import StrategyGraph


def _sphere_free(x: NDArray[np.float64]) -> bool:
    # The walls of OMPL's ConstrainedPlanningSphere demo (True = free).
    if -0.8 < x[2] < -0.6:
        return bool(-0.05 < x[1] < 0.05 and x[0] > 0)
    if -0.1 < x[2] < 0.1:
        return bool(-0.05 < x[0] < 0.05 and x[1] < 0)
    if 0.6 < x[2] < 0.8:
        return bool(-0.05 < x[1] < 0.05 and x[0] < 0)
    return True


def sphere_function(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """``|x| - 1``, shape ``(1,)``."""
    return np.array([np.linalg.norm(x) - 1.0])


def _sphere_jacobian(x: NDArray[np.float64]) -> NDArray[np.float64]:
    n = float(np.linalg.norm(x))
    return (x / n)[None] if n > 0 else np.array([[1.0, 0.0, 0.0]])


def sphere_problem(tolerance: float = 1e-3, resolution: float = 0.05) -> ConstrainedProblem:
    """OMPL's sphere demo as a :class:`ConstrainedProblem` (bounds ``[-2, 2]^3``)."""
    return ConstrainedProblem(
        lower=-2.0 * np.ones(3),
        upper=2.0 * np.ones(3),
        start=np.array([0.0, 0.0, -1.0]),
        goals=np.array([[0.0, 0.0, 1.0]]),
        function=sphere_function,
        jacobian=_sphere_jacobian,
        tolerance=tolerance,
        collision_free=_sphere_free,
        resolution=resolution,
        name="sphere",
    )


TORUS_R, TORUS_r = 2.0, 1.0


def torus_function(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance from the tube surface: ``|x - R c(x)| - r``, shape ``(1,)``."""
    rho = float(np.hypot(x[0], x[1]))
    c = np.array([x[0], x[1], 0.0]) * (TORUS_R / rho) if rho > 0 else np.array([TORUS_R, 0, 0])
    return np.array([np.linalg.norm(x - c) - TORUS_r])


def _torus_jacobian(x: NDArray[np.float64]) -> NDArray[np.float64]:
    rho = float(np.hypot(x[0], x[1]))
    c = np.array([x[0], x[1], 0.0]) * (TORUS_R / rho) if rho > 0 else np.array([TORUS_R, 0, 0])
    d = x - c
    n = float(np.linalg.norm(d))
    # The gradient of |x - c(x)| is (x - c)/|x - c| (c moves perpendicular to x - c).
    return (d / n)[None] if n > 0 else np.array([[0.0, 0.0, 1.0]])


def _torus_free(x: NDArray[np.float64]) -> bool:
    return not (abs(x[0]) < 0.1 and x[1] > 0)


def torus_problem(tolerance: float = 1e-3, resolution: float = 0.05) -> ConstrainedProblem:
    """A torus (R = 2, r = 1) with a wall across the tube at ``x ≈ 0, y > 0``."""
    return ConstrainedProblem(
        lower=np.array([-3.5, -3.5, -1.5]),
        upper=np.array([3.5, 3.5, 1.5]),
        start=np.array([-2.0, 0.0, -1.0]),
        goals=np.array([[2.0, 0.0, 1.0]]),
        function=torus_function,
        jacobian=_torus_jacobian,
        tolerance=tolerance,
        collision_free=_torus_free,
        resolution=resolution,
        name="torus",
    )


@dataclass(frozen=True, eq=False)
class ArmProblem:
    """The arm problem and what is needed to check its paths.

    Attributes
    ----------
    problem : ConstrainedProblem
        Over the 7 arm joints.
    robot : Robot
    kinematics : Kinematics
    resolver : FrameResolver
    constraints : CompiledConstraints
        TCP height and orientation, full configurations.
    collision : CollisionWorld
    height : float
        TCP height, m.
    """

    problem: ConstrainedProblem
    robot: Robot
    kinematics: Kinematics
    resolver: FrameResolver
    constraints: CompiledConstraints
    collision: CollisionWorld
    height: float

    def collision_free(self, q: NDArray[np.float64]) -> bool:
        """Whether the full configuration ``(dof,)`` is free of self and world collisions."""
        return _arm_free(self.robot, self.resolver, self.collision, q)


def _arm_free(robot: Robot, resolver: FrameResolver, world: CollisionWorld, q) -> bool:  # noqa: ANN001
    links = [n for n, s in robot.link_shapes.items() if s]
    P = resolver.poses(links, q[None])[0]
    world.set_poses({n: P[k] for k, n in enumerate(links)})
    return not world.in_collision()


def arm_height_problem(
    height: float = 1.0, tolerance: float = 1e-4, robot: str = "albert"
) -> ArmProblem:
    """The TCP keeps ``height`` (±5 mm) and a horizontal approach (±0.02 rad) between two poses.

    Start and goal come from IK at ``y = -0.3`` and ``y = +0.3`` (x = 0.85 m, the goal seeded
    from the start), a block (0.3 x 0.3 x 0.8 m) stands under the TCP path, and the hand joints
    stay at home.
    """
    rob = load_robot(robot)
    kin = rob.kinematics()
    resolver = FrameResolver(kin)
    tcp = rob.arm_tips["right"]
    arm = np.array(rob.arms["right"], dtype=np.intp)
    # Approach (TCP z) along world +x: a quarter turn about y.
    rv = np.array([0.0, np.pi / 2, 0.0])
    cs = ConstraintSet(
        (
            PositionConstraint(
                id="tcp.height",
                frames=(tcp, "world", "world"),
                region=Box([0.85, 0.0, height], [0, 0, 0], [-0.4, -0.7, -0.005], [0.4, 0.7, 0.005]),
            ),
            OrientationConstraint(
                id="tcp.orientation",
                frames=(tcp, "world", "world"),
                region=Box(rv, [0, 0, 0], [-0.02] * 3, [0.02] * 3),
            ),
        )
    )
    cc = CompiledConstraints(cs, resolver, rob.joint_names)
    world = CollisionWorld()
    links = {n: s for n, s in rob.link_shapes.items() if s}
    world.add_robot(links, rob.adjacent_pairs)
    world.add_body(
        "block",
        [Shape("box", (0.3, 0.3, 0.8))],
        np.array([[1, 0, 0, 0.85], [0, 1, 0, 0.0], [0, 0, 1, 0.4], [0, 0, 0, 1.0]]),
        group="world",
    )
    T = np.eye(4)
    T[:3, :3] = matrix_from_rotvec(rv)
    ends = []
    rng = np.random.default_rng(0)
    for y in (-0.3, 0.3):
        T[:3, 3] = [0.85, y, height]
        best = None
        for attempt in range(20):
            # The goal is seeded from the start so both lie on one IK branch.
            seed = rob.home.copy() if not ends else ends[0].copy()
            if attempt:
                seed[arm] = rng.uniform(rob.lower[arm], rob.upper[arm])
            res = kin.ik("right", tcp, T, q_seed=seed, rng=attempt)
            if res.success and _arm_free(rob, resolver, world, res.q):
                best = res.q
                break
        if best is None:
            raise RuntimeError(f"no collision-free IK solution for the arm problem at y={y}")
        ends.append(best)
    too_far = task_space_resolution(
        resolver, [tcp, *[n for n in links if n.startswith("right_iiwa_link")]]
    )
    problem = ConstrainedProblem.from_constraints(
        cc,
        rob.lower,
        rob.upper,
        ends[0],
        ends[1][None],
        tolerance=tolerance,
        collision_free=lambda q: _arm_free(rob, resolver, world, q),
        too_far=too_far,
        joints=arm,
        # Joint-space resolution (OMPL's geodesic step); paths are checked at 1 cm / 1° anyway.
        resolution=0.05,
        name="arm",
    )
    return ArmProblem(problem, rob, kin, resolver, cc, world, height)


#: Robot frames of albert used by :func:`random_constraint_set`.
EXAMPLE_ROBOT_FRAMES = (
    "right/tcp",
    "right/palm",
    "right/index.tip",
    "right/thumb.tip",
    "right/middle.tip",
    "right/wrist",
)
#: Scene frames of :func:`example_resolver` (``bottle`` is held at the TCP).
EXAMPLE_SCENE_FRAMES = ("table", "bottle", "bottle/opening", "cup", "world")


def example_resolver(kinematics: Kinematics) -> FrameResolver:
    """Albert in a small scene: table, cup, a bottle held at the TCP, base moved and turned."""
    static = {
        "table": transform_from_pose([0.9, 0.0, 0.72, 0, 0, 0.3]),
        "bottle": transform_from_pose([0.8, 0.2, 0.72, 0, 0, 0]),
        "bottle/opening": transform_from_pose([0.8, 0.2, 0.95, 0.1, 0, 0]),
        "cup": transform_from_pose([0.7, -0.2, 0.72, 0, 0, 1.0]),
    }
    return FrameResolver(
        kinematics,
        static,
        attachments={"bottle": ("right/tcp", transform_from_pose([0, 0, 0.05, 0, 0.2, 0]))},
        T_w_root=transform_from_pose([0.1, 0.0, 0.0, 0, 0, 0.2]),
    )


def random_region(rng: np.random.Generator, i: int) -> Region:
    """Box, sphere sector, cylinder sector or hypercube (by ``i % 4``) with random parameters."""
    c = rng.normal(size=3) * 0.3
    rv = rng.normal(size=3)
    kind = i % 4
    if kind == 0:
        return Box(c, rv, -rng.uniform(0.05, 0.3, 3), rng.uniform(0.05, 0.3, 3))
    if kind == 1:
        a0 = rng.uniform(-3, 3)
        return Sphere(c, rv, [0.1, 0.6], [a0, a0 + rng.uniform(0.5, 6.28)], [0.2, 2.5])
    if kind == 2:
        a0 = rng.uniform(-3, 3)
        return Cylinder(c, rv, [0.05, 0.4], [a0, a0 + rng.uniform(0.5, 6.28)], [-0.2, 0.3])
    return Hypercube(c, -rng.uniform(0.05, 0.3, 3), rng.uniform(0.05, 0.3, 3))


def random_constraint_set(rng: np.random.Generator, m: int) -> ConstraintSet:
    """m position/orientation/direction constraints among the example robot and scene frames.

    Mimics a learned node (§4.2.3: all frame combinations) for check-speed measurements.
    """
    frames = np.array(EXAMPLE_ROBOT_FRAMES + EXAMPLE_SCENE_FRAMES)
    out: list = []
    for i in range(m):
        e1, e2, e3 = (str(f) for f in rng.choice(frames, 3, replace=False))
        reg = random_region(rng, i)
        kind = i % 3
        if kind == 0:
            out.append(PositionConstraint(id=f"c{i}", frames=(e1, e2, e3), region=reg))
        elif kind == 1:
            out.append(OrientationConstraint(id=f"c{i}", frames=(e1, e2, e3), region=reg))
        else:
            axis = tuple(float(a) for a in rng.normal(size=3))
            out.append(DirectionConstraint(id=f"c{i}", frames=(e1, e2, e3), region=reg, axis=axis))
    return ConstraintSet(tuple(out))


def _half_box(center: list[float], half: list[float]) -> Box:
    h = np.asarray(half, dtype=np.float64)
    return Box(center, [0.0, 0.0, 0.0], -h, h)


def pringles_grasp_graph(unreachable: bool = False) -> StrategyGraph:
    """A side grasp of the Pringles can in the ``grasp_pringles`` scene with robot palm frames.

    ``n0`` (start) -> ``n1`` pregrasp: the palm 13 cm on the can's -y side, 11 cm up, its
    normal (palm -z) along world +y -> ``n2`` grasp: the palm 7 cm from the can axis (a Pick
    goal: grasp quality of the right hand) -> ``n3`` lifted: the can 10 cm above where it was
    grasped (``start@n2/pringles``), upright. The arc ``n1 -> n2`` keeps the palm at the can's
    height; ``n2 -> n3`` keeps the can upright (§5.2.1, Tables 5.1–5.4, written by hand).
    ``unreachable=True`` moves the pregrasp region 2 m to the side (no goal exists).
    """
    from pbd.constraints import GraspQualityConstraint
    from pbd.graph import Arc, Frame, Node, StrategyGraph

    palm_obj = ("right/palm", "pringles", "world")

    def palm_dir(cid: str) -> DirectionConstraint:
        return DirectionConstraint(
            id=cid,
            frames=("right/palm", "world", "world"),
            axis=(0.0, 0.0, -1.0),
            region=_half_box([0.0, 0.97, 0.0], [0.3, 0.05, 0.25]),
        )

    upright = _half_box([0.0, 0.0, 0.97], [0.2, 0.2, 0.05])
    frames = (
        Frame("world", "world"),
        Frame("table", "object"),
        Frame("pringles", "object"),
        Frame("right", "human"),
        Frame("right/palm", "human", parent="right"),
        Frame("start@n2/pringles", "start", of="pringles", node="n2"),
    )
    c1 = [0.0, 2.0, 0.11] if unreachable else [0.0, -0.13, 0.11]
    n1 = Node(
        "n1",
        (1.0, 1.5),
        (
            PositionConstraint(
                id="n1.position.right/palm.pringles",
                frames=palm_obj,
                region=_half_box(c1, [0.02, 0.03, 0.02]),
            ),
            palm_dir("n1.direction.right/palm.pringles"),
        ),
    )
    n2 = Node(
        "n2",
        (2.0, 2.5),
        (
            PositionConstraint(
                id="n2.position.right/palm.pringles",
                frames=palm_obj,
                region=_half_box([0.0, -0.07, 0.11], [0.015, 0.01, 0.02]),
            ),
            palm_dir("n2.direction.right/palm.pringles"),
            GraspQualityConstraint(
                id="n2.grasp_quality.pringles.right",
                frames=("pringles",),
                hand="right",
                region=Hypercube([0.0], [0.0], [1000.0]),
            ),
        ),
    )
    n3 = Node(
        "n3",
        (3.0, 3.5),
        (
            PositionConstraint(
                id="n3.position.pringles.start@n2/pringles",
                frames=("pringles", "start@n2/pringles", "start@n2/pringles"),
                region=_half_box([0.0, 0.0, 0.1], [0.02, 0.02, 0.03]),
            ),
            DirectionConstraint(
                id="n3.direction.pringles.world",
                frames=("pringles", "world", "world"),
                region=upright,
            ),
        ),
    )
    a12 = Arc(
        "n1",
        "n2",
        (0.5, 2.0),
        (
            PositionConstraint(
                id="n1->n2.position.right/palm.pringles",
                frames=palm_obj,
                region=Box([0.0, -0.1, 0.11], [0, 0, 0], [-0.05, -0.06, -0.04], [0.05, 0.06, 0.04]),
            ),
        ),
    )
    a23 = Arc(
        "n2",
        "n3",
        (0.5, 2.0),
        (
            DirectionConstraint(
                id="n2->n3.direction.pringles.world",
                frames=("pringles", "world", "world"),
                region=upright,
            ),
        ),
    )
    return StrategyGraph(
        "grasp_pringles_robot",
        (Node("n0", (0.0, 0.0)), n1, n2, n3),
        (Arc("n0", "n1", (0.5, 3.0)), a12, a23),
        frames=frames,
    )
