"""Constraint projection (thesis §3.4.1): move a configuration onto the constraint manifold.

Two projectors, both returning a :class:`ProjectionResult`:

* :func:`project_newton` — damped least squares (Levenberg-Marquardt) on a residual with a
  Jacobian: ``dq = J^T (J J^T + λ I)^-1 (-r)``, clipped to the joint limits, for constraints that
  have a gradient (position, orientation, direction; Fraction-Retraction-like, [101] in the
  thesis). Only rows with a non-zero residual (violated constraints) are active, so constraints
  that hold with slack (inside a region with volume) do not pin the configuration.
* :func:`project_rgd` — Randomized Gradient Descent (Stilman et al., the thesis's choice for any
  constraint with a distance): sample random steps, keep the best one that lowers the total
  distance, adapt the step size. Here a whole batch of random steps is evaluated per iteration
  in one vectorised distance call.

:class:`ConstraintProjector` combines them for a :class:`~pbd.planning.CompiledConstraints`:
Newton first, then RGD for whatever is still violated (constraints without a gradient, or a
Newton step that stalled). A configuration counts as projected when every distance is at most
``tol``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.planning._compiled import CompiledConstraints

ResidualFn = Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]]
BatchDistanceFn = Callable[[NDArray[np.float64]], NDArray[np.float64]]


@dataclass(frozen=True, eq=False)
class ProjectionResult:
    """Outcome of a projection.

    Attributes
    ----------
    success : bool
        Every constraint distance is at most the tolerance at ``q``.
    q : ndarray, shape (dof,)
        The projected configuration (the best one found when ``success`` is False).
    iterations : int
        Newton plus RGD iterations.
    max_distance : float
        Largest constraint distance at ``q``.
    """

    success: bool
    q: NDArray[np.float64]
    iterations: int
    max_distance: float


def project_newton(
    q0: ArrayLike,
    residual: ResidualFn,
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    tol: float = 1e-4,
    max_iter: int = 50,
    damping: float = 1e-6,
    max_step: float = 0.5,
    margin: float = 0.0,
) -> ProjectionResult:
    """Damped least squares projection on ``residual(q) -> (r (k,), J (k, dof))``.

    Parameters
    ----------
    q0 : array_like, shape (dof,)
        Start configuration.
    residual : callable
        Residual (zero where a constraint holds) and its Jacobian.
    lower, upper : array_like, shape (dof,)
        Joint limits; every iterate is clipped to them.
    tol : float
        Success when the largest residual norm per 3-row block (or per row, when ``k`` is not a
        multiple of 3) is at most ``tol``.
    max_iter : int
        Iteration budget.
    damping : float
        Levenberg-Marquardt damping added to ``J J^T`` (scaled by ``|r|^2``).
    max_step : float
        Largest joint change per iteration (rad or m); longer steps are scaled down.
    margin : float
        Aim this far past the nearest region point (each non-zero 3-row block of ``r`` is
        lengthened by ``margin``; rows of obeyed constraints stay zero): a configuration pulled
        exactly onto one region's boundary leaves it again on the next step for another
        region, so with many regions the plain iteration creeps along the boundaries; aimed
        slightly inside, a constraint that holds keeps holding. Use it only with regions
        thicker than ``margin`` (or follow with a plain projection).
    """
    q = np.clip(np.asarray(q0, dtype=np.float64).copy(), lower, upper)
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    it = 0
    err = np.inf
    for it in range(1, max_iter + 1):
        r, J = residual(q)
        err = _block_max(r)
        if err <= tol:
            return ProjectionResult(True, q, it - 1, err)
        if margin > 0 and r.size % 3 == 0:
            b = r.reshape(-1, 3)
            nb = np.linalg.norm(b, axis=1, keepdims=True)
            r = (b * (1.0 + margin / np.where(nb > 0, nb, np.inf))).reshape(-1)
        lam = damping + 1e-3 * float(r @ r)
        if r.size == 1:
            # One row (a scalar constraint such as |x| - 1): the solve is a division.
            g = J[0]
            dq = g * (-float(r[0]) / (float(g @ g) + lam))
        else:
            Ja = np.where((r != 0.0)[:, None], J, 0.0)
            if Ja.shape[0] > Ja.shape[1]:
                # Push-through identity: J^T (J J^T + lam I)^-1 = (J^T J + lam I)^-1 J^T, a
                # dof x dof solve instead of one per residual row (hundreds with learned models).
                A = Ja.T @ Ja
                A[np.diag_indices_from(A)] += lam
                dq = -np.linalg.solve(A, Ja.T @ r)
            else:
                A = Ja @ Ja.T
                A[np.diag_indices_from(A)] += lam
                dq = -Ja.T @ np.linalg.solve(A, r)
        step = float(np.abs(dq).max())
        if step > max_step:
            dq *= max_step / step
        if step < 1e-12:
            break
        q = np.clip(q + dq, lo, hi)
    r, _ = residual(q)
    err = _block_max(r)
    return ProjectionResult(err <= tol, q, it, err)


def _block_max(r: NDArray[np.float64]) -> float:
    if r.size == 0:
        return 0.0
    if r.size % 3 == 0:
        return float(np.linalg.norm(r.reshape(-1, 3), axis=1).max())
    return float(np.abs(r).max())


def project_rgd(
    q0: ArrayLike,
    distances: BatchDistanceFn,
    lower: ArrayLike,
    upper: ArrayLike,
    rng: np.random.Generator,
    *,
    tol: float = 1e-4,
    step: float = 0.05,
    min_step: float = 1e-5,
    batch: int = 16,
    max_iter: int = 200,
) -> ProjectionResult:
    """Randomized Gradient Descent (§3.4.1, Fig. 3.15) on ``distances(Q (n, dof)) -> (n, m)``.

    Each iteration draws ``batch`` uniform steps in ``[-step, step]^dof``, keeps the best
    configuration if it lowers the summed distance, and otherwise halves the step (a success
    grows it by 1.5, up to the initial size). Stops when every distance is at most ``tol``, the
    step falls under ``min_step`` or after ``max_iter`` iterations.
    """
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    q = np.clip(np.asarray(q0, dtype=np.float64).copy(), lo, hi)
    d = distances(q[None])[0]
    cost, worst = float(d.sum()), float(d.max(initial=0.0))
    s = step
    it = 0
    for it in range(1, max_iter + 1):
        if worst <= tol or s < min_step:
            it -= 1
            break
        cand = np.clip(q + rng.uniform(-s, s, size=(batch, q.size)), lo, hi)
        D = distances(cand)
        costs = D.sum(axis=1)
        k = int(np.argmin(costs))
        if costs[k] < cost:
            q, cost, worst = cand[k], float(costs[k]), float(D[k].max(initial=0.0))
            s = min(step, 1.5 * s)
        else:
            s *= 0.5
    return ProjectionResult(worst <= tol, q, it, worst)


class ConstraintProjector:
    """Project configurations onto the constraints of a :class:`CompiledConstraints`.

    Parameters
    ----------
    constraints : CompiledConstraints
    lower, upper : array_like, shape (dof,)
        Joint limits.
    tol : float
        Distance tolerance (m for positions, rad for orientations) below which a constraint
        counts as obeyed.
    rng : numpy.random.Generator or int, optional
        Source of the RGD steps.
    newton_iter, rgd_iter : int
        Iteration budgets.
    rgd_step : float
        Initial RGD step (rad or m).
    margin : float
        Newton first aims ``margin`` inside the regions (:func:`project_newton`), then, if
        that does not succeed, projects plainly from there; 0: plain only.
    escape_iter : int
        RGD budget after a failed Newton projection when every constraint has a gradient
        (Newton stopped in a local minimum of the residual; a short random descent sometimes
        escapes it). ``rgd_iter`` applies when some constraint has none (RGD is then the
        projection itself, §3.4.1). On the learned pour-in arcs, a 100-iteration RGD after
        Newton failed in half the calls at 2.3 s each and succeeded after 18 iterations on
        average.
    active : array_like of int, optional
        Joints the projection may move (default all); the others keep their values.
    """

    def __init__(
        self,
        constraints: CompiledConstraints,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        tol: float = 1e-4,
        rng: np.random.Generator | int | None = 0,
        newton_iter: int = 30,
        rgd_iter: int = 100,
        rgd_step: float = 0.05,
        active: ArrayLike | None = None,
        margin: float = 0.0,
        escape_iter: int = 25,
    ):
        self.constraints = constraints
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.mask = np.ones(self.lower.size, dtype=bool)
        if active is not None:
            self.mask[:] = False
            self.mask[np.asarray(active, dtype=np.intp)] = True
        self.tol = float(tol)
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.newton_iter = newton_iter
        self.rgd_iter = rgd_iter
        self.rgd_step = rgd_step
        self.margin = float(margin)
        self.escape_iter = int(escape_iter)

    def _residual(self, q: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        r, J = self.constraints.residual(q)
        return r, np.where(self.mask[None, :], J, 0.0)

    def __call__(self, q: ArrayLike) -> ProjectionResult:
        """Project one configuration ``(dof,)``."""
        cc = self.constraints
        q = np.asarray(q, dtype=np.float64)
        # Fixed joints: bounds collapse to their current values.
        lower = np.where(self.mask, self.lower, q)
        upper = np.where(self.mask, self.upper, q)
        q = np.clip(q, lower, upper)
        iters = 0
        if cc.gradient_columns.size:
            # Aimed ``margin`` inside first (if set), then plainly from where that ended.
            for margin in ([self.margin] if self.margin > 0 else []) + [0.0]:
                res = project_newton(
                    q,
                    self._residual,
                    lower,
                    upper,
                    tol=self.tol,
                    max_iter=self.newton_iter,
                    margin=margin,
                )
                q, iters = res.q, iters + res.iterations
                if res.success:
                    break
        d = cc.distances(q[None])[0]
        worst = float(d.max(initial=0.0))
        if worst <= self.tol:
            return ProjectionResult(True, q, iters, worst)
        budget = self.rgd_iter if cc.has_gradient_free else min(self.rgd_iter, self.escape_iter)
        res = project_rgd(
            q,
            cc.distances,
            lower,
            upper,
            self.rng,
            tol=self.tol,
            step=self.rgd_step,
            max_iter=budget,
        )
        return ProjectionResult(res.success, res.q, iters + res.iterations, res.max_distance)
