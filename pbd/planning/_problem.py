"""The constrained planning problem both planner backends solve (thesis §3.4.3; DESIGN.md §6).

A :class:`ConstrainedProblem` is a set of injected callables over configurations ``x`` in a box
of R^d, not a simulator:

* ``function(x) -> (k,)`` and ``jacobian(x) -> (k, d)``: the constraint residual, zero where
  every constraint holds (OMPL's ``ob.Constraint`` interface);
* ``satisfied(x) -> bool``: the full constraint test (may hold constraints without a residual);
* ``project(x) -> ProjectionResult``: move ``x`` onto the constraints;
* ``collision_free(x) -> bool``;
* ``too_far(xa, xb) -> bool``: whether a straight segment is longer than the checking resolution
  (joint-space distance by default; :func:`task_space_resolution` gives the thesis's
  1 cm / 1° between samples of every frame).

:meth:`ConstrainedProblem.from_constraints` builds one from a
:class:`~pbd.planning.CompiledConstraints` (residual rows of satisfied constraints are zeroed so
they do not pin the configuration during projection).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.planning._compiled import CompiledConstraints
from pbd.planning._projection import ConstraintProjector, ProjectionResult, project_newton
from pbd.planning._state import FrameResolver

Vector = NDArray[np.float64]


def _always(_: Vector) -> bool:
    return True


@dataclass(frozen=True, eq=False)
class ConstrainedProblem:
    """A constrained motion planning problem.

    Parameters
    ----------
    lower, upper : array_like, shape (d,)
        Bounds of the configuration space.
    start : array_like, shape (d,)
        Start configuration (should satisfy the constraints).
    goals : array_like, shape (g, d)
        Goal configurations (one goal tree each in CBiRRT).
    function : callable ``x -> (k,)``
        Constraint residual, zero on the manifold.
    jacobian : callable ``x -> (k, d)``, optional
        Residual Jacobian (finite differences if omitted).
    tolerance : float
        Residual norm (and distance) tolerance.
    satisfied : callable ``x -> bool``, optional
        Full constraint test (default: ``|function(x)| <= tolerance``).
    project : callable ``x -> ProjectionResult``, optional
        Projection (default: damped least squares on ``function`` / ``jacobian``).
    collision_free : callable ``x -> bool``, optional
        Default: always free.
    too_far : callable ``(xa, xb) -> bool``, optional
        Default: joint-space distance above ``resolution``.
    resolution : float
        Joint-space checking resolution for the default ``too_far``.
    name : str
        Label for reports.
    full : callable ``x -> (dof,)``, optional
        Maps a problem configuration to the full robot configuration (planning a subset of
        the joints); identity when omitted.
    reseed : callable ``int -> None``, optional
        Re-seeds the randomness of ``project`` (RGD); the planners call it with a seed drawn
        from their own generator at the start of every solve, so a solve depends on its seed
        only, not on earlier solves of the same problem object.
    project_sample : callable ``x -> ProjectionResult``, optional
        A cheaper projection for random samples that only serve as Extend targets (default:
        ``project``): a sample far from the manifold whose Newton projection fails is used
        unprojected, so a long random descent on it is wasted.
    steer : callable ``(xa, xb) -> (k, d)``, optional
        Waypoints from ``xa`` to ``xb`` (ending with ``xb``) for the planner's straight tries
        to follow instead of the joint-space line, e.g. :func:`~pbd.planning.task_space_steer`;
        or an iterable of such arrays, tried in order.
    """

    lower: Vector
    upper: Vector
    start: Vector
    goals: Vector
    function: Callable[[Vector], Vector]
    jacobian: Callable[[Vector], NDArray[np.float64]] | None = None
    tolerance: float = 1e-3
    satisfied: Callable[[Vector], bool] | None = None
    project: Callable[[Vector], ProjectionResult] | None = None
    collision_free: Callable[[Vector], bool] = _always
    too_far: Callable[[Vector, Vector], bool] | None = None
    resolution: float = 0.01
    name: str = "problem"
    full: Callable[[Vector], Vector] | None = None
    reseed: Callable[[int], None] | None = None
    project_sample: Callable[[Vector], ProjectionResult] | None = None
    steer: Callable[[Vector, Vector], NDArray[np.float64]] | None = None
    _defaults: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        lo = np.asarray(self.lower, dtype=np.float64).reshape(-1)
        hi = np.asarray(self.upper, dtype=np.float64).reshape(-1)
        d = lo.size
        start = np.asarray(self.start, dtype=np.float64).reshape(-1)
        goals = np.atleast_2d(np.asarray(self.goals, dtype=np.float64))
        if hi.size != d or start.size != d or goals.shape[1] != d:
            raise ValueError(
                f"bounds, start and goals must share dimension {d}: got {hi.size}, {start.size}, "
                f"{goals.shape}"
            )
        if np.any(lo > hi):
            raise ValueError("lower bounds must be <= upper bounds")
        for name, v in (("lower", lo), ("upper", hi), ("start", start), ("goals", goals)):
            object.__setattr__(self, name, v)
        self._defaults["k"] = int(np.asarray(self.function(start)).size)

    @property
    def dim(self) -> int:
        """Configuration space dimension d."""
        return int(self.lower.size)

    @property
    def codim(self) -> int:
        """Number of residual rows k."""
        return int(self._defaults["k"])

    def jac(self, x: Vector) -> NDArray[np.float64]:
        """The residual Jacobian ``(k, d)`` (central differences without ``jacobian``)."""
        if self.jacobian is not None:
            return np.asarray(self.jacobian(x), dtype=np.float64).reshape(self.codim, self.dim)
        h = 1e-6
        E = np.eye(self.dim) * h
        cols = [(self.function(x + e) - self.function(x - e)) / (2 * h) for e in E]
        return np.stack(cols, axis=1)

    def is_satisfied(self, x: Vector) -> bool:
        """The full constraint test."""
        if self.satisfied is not None:
            return bool(self.satisfied(x))
        f = np.asarray(self.function(x), dtype=np.float64)
        return bool(np.linalg.norm(f) <= self.tolerance)

    def do_project(self, x: Vector) -> ProjectionResult:
        """Project ``x`` onto the constraints."""
        if self.project is not None:
            return self.project(x)

        def residual(q: Vector) -> tuple[Vector, NDArray[np.float64]]:
            return np.asarray(self.function(q), dtype=np.float64), self.jac(q)

        res = project_newton(
            x, residual, self.lower, self.upper, tol=self.tolerance * 0.5, max_iter=30
        )
        ok = res.success and self.is_satisfied(res.q)
        return ProjectionResult(ok, res.q, res.iterations, res.max_distance)

    def do_project_sample(self, x: Vector) -> ProjectionResult:
        """Project a random Extend target ``x`` (``project_sample``, else :meth:`do_project`)."""
        if self.project_sample is not None:
            return self.project_sample(x)
        return self.do_project(x)

    def is_too_far(self, xa: Vector, xb: Vector) -> bool:
        """Whether the segment ``xa -> xb`` must be subdivided for checking."""
        if self.too_far is not None:
            return bool(self.too_far(xa, xb))
        return bool(np.linalg.norm(xb - xa) > self.resolution)

    def valid(self, x: Vector) -> bool:
        """In bounds, constraints satisfied and collision-free."""
        return bool(
            np.all(x >= self.lower - 1e-12)
            and np.all(x <= self.upper + 1e-12)
            and self.is_satisfied(x)
            and self.collision_free(x)
        )

    @classmethod
    def from_constraints(
        cls,
        constraints: CompiledConstraints,
        lower: ArrayLike,
        upper: ArrayLike,
        start: ArrayLike,
        goals: ArrayLike,
        *,
        tolerance: float = 1e-4,
        collision_free: Callable[[Vector], bool] = _always,
        too_far: Callable[[Vector, Vector], bool] | None = None,
        rng: np.random.Generator | int | None = 0,
        joints: ArrayLike | None = None,
        q_fixed: ArrayLike | None = None,
        resolution: float = 0.05,
        name: str = "constraints",
        steer: Callable[[Vector, Vector], NDArray[np.float64]] | None = None,
    ) -> ConstrainedProblem:
        """A problem whose residual is the stacked ``v - P_R(v)`` of the gradient constraints.

        ``satisfied`` checks every constraint (distance <= ``tolerance``); ``project`` is a
        :class:`ConstraintProjector` (Newton, then RGD).

        Parameters
        ----------
        lower, upper : array_like, shape (dof,)
            Joint limits of the full robot configuration.
        start, goals : array_like, shapes (dof,) and (g, dof)
            Full configurations (only ``joints`` are planned).
        joints : array_like of int, optional
            The planned joints (e.g. one arm chain); the problem's configurations ``x`` are
            these joints only, the others stay at ``q_fixed`` (default: ``start``).
        collision_free, too_far : callables on full configurations ``(dof,)``.
        resolution : float
            Joint-space resolution (rad): the default ``too_far`` and OMPL's geodesic step.
        steer : callable ``(qa, qb) -> (k, dof)`` or an iterable of such arrays, optional
            Waypoints between full configurations (:func:`~pbd.planning.task_space_steer`).
        """
        lower = np.asarray(lower, dtype=np.float64)
        upper = np.asarray(upper, dtype=np.float64)
        start = np.asarray(start, dtype=np.float64)
        goals = np.atleast_2d(np.asarray(goals, dtype=np.float64))
        idx = np.arange(lower.size) if joints is None else np.asarray(joints, dtype=np.intp)
        base = start.copy() if q_fixed is None else np.asarray(q_fixed, dtype=np.float64).copy()
        projector = ConstraintProjector(
            constraints, lower, upper, tol=tolerance, rng=rng, active=idx
        )
        # Random Extend targets: Newton only (RGD only where it is the projection itself, with
        # a short budget). On the learned bottle-in-crate carry arc (72 constraints) the
        # random-descent escape after a failed Newton made a sample cost 160 ms, 60 % of the
        # search time, and the sample was then used unprojected anyway.
        quick = ConstraintProjector(
            constraints,
            lower,
            upper,
            tol=tolerance,
            rng=rng,
            active=idx,
            rgd_iter=20,
            escape_iter=0,
        )

        def full(x: Vector) -> Vector:
            q = base.copy()
            q[idx] = x
            return q

        def function(x: Vector) -> Vector:
            return constraints.residual(full(x))[0]

        def jacobian(x: Vector) -> NDArray[np.float64]:
            r, J = constraints.residual(full(x))
            # Rows of obeyed constraints carry no information for a projection step.
            return np.where((np.abs(r) > 0)[:, None], J[:, idx], 0.0)

        def satisfied(x: Vector) -> bool:
            return bool(constraints.satisfied(full(x)[None], tolerance)[0])

        def project(x: Vector) -> ProjectionResult:
            res = projector(full(x))
            return ProjectionResult(res.success, res.q[idx], res.iterations, res.max_distance)

        def project_sample(x: Vector) -> ProjectionResult:
            res = quick(full(x))
            return ProjectionResult(res.success, res.q[idx], res.iterations, res.max_distance)

        def free(x: Vector) -> bool:
            return bool(collision_free(full(x)))

        def reseed(seed: int) -> None:
            projector.rng = np.random.default_rng(seed)
            quick.rng = np.random.default_rng(seed + 1)

        far = None if too_far is None else (lambda a, b: bool(too_far(full(a), full(b))))

        def way(a: Vector, b: Vector) -> NDArray[np.float64] | Iterator[NDArray[np.float64]]:
            W = steer(full(a), full(b))  # type: ignore[misc]
            return W[:, idx] if isinstance(W, np.ndarray) else (w[:, idx] for w in W)

        return cls(
            lower=lower[idx],
            upper=upper[idx],
            start=start[idx],
            goals=goals[:, idx],
            function=function,
            jacobian=jacobian,
            tolerance=tolerance,
            satisfied=satisfied,
            project=project,
            collision_free=free,
            too_far=far,
            resolution=resolution,
            name=name,
            full=full,
            reseed=reseed,
            project_sample=project_sample,
            steer=None if steer is None else way,
        )


def task_space_resolution(
    resolver: FrameResolver,
    frames: Sequence[str],
    linear: float = 0.01,
    angular: float = np.deg2rad(1.0),
) -> Callable[[Vector, Vector], bool]:
    """``too_far(qa, qb)``: whether some frame moves more than ``linear`` m or ``angular`` rad.

    Compares the frames' world poses at both ends (DESIGN.md §4.5: no frame moves more than
    1 cm or 1° between samples). Path checking bisects until every segment passes.
    """
    frames = tuple(frames)

    def too_far(qa: Vector, qb: Vector) -> bool:
        P = resolver.poses(frames, np.stack([qa, qb]))
        dp = np.linalg.norm(P[1, :, :3, 3] - P[0, :, :3, 3], axis=1)
        Rrel = np.swapaxes(P[0, :, :3, :3], -1, -2) @ P[1, :, :3, :3]
        c = np.clip((np.trace(Rrel, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
        return bool(np.any(dp > linear) or np.any(np.arccos(c) > angular))

    return too_far
