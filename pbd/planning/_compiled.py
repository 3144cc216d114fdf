"""Fast constraint checks for planning: a constraint set compiled into batched evaluators.

The planner checks every extended configuration against all constraints of a node or arc
(thesis §3.4.3, Algorithm 9), and strategy graphs learned from demonstrations hold a hundred and
more constraints per node (§4.2.3: all frame combinations up to order 3). Evaluating them one at
a time costs a Python call per constraint and an FK per frame. :class:`CompiledConstraints`
instead

1. collects every frame the cartesian constraints read and computes all of their world poses in
   one FK pass (:class:`~pbd.planning.FrameResolver`);
2. evaluates each cartesian type (position Eq. 3.7, orientation Eq. 3.8, direction Eq. 3.9) for
   all of its constraints with index arrays into that pose stack;
3. evaluates the region inclusion or distance of all cartesian constraints whose regions share a
   kind (box, sphere sector, cylinder sector, hypercube) in one vectorised call, whatever their
   type (:mod:`pbd.planning._regions`); other region kinds are evaluated one by one.

Measured on albert (2 shared cores): checking one configuration against 170 constraints among
11 frames, FK included, took about 190 µs for ``satisfied`` and 320 µs for ``distances`` when
first measured and 344 and 562 µs on the machine of a later session (median, nothing else
running; FK 55 µs, the cartesian values 125 µs, the four region groups the rest: numpy call
overhead, not array size), against 6.3-7.7 ms for
:meth:`~pbd.constraints.ConstraintSet.satisfied` on a :class:`RobotWorldState`
(``benchmarks/planning.py``).

Configuration constraints read ``Q`` directly. Other constraint types (force, moment, contact,
collision, grasp quality) are evaluated through ``state_factory`` (a callable building a
:class:`~pbd.constraints.WorldState` for ``Q``, e.g. from a simulator), one constraint at a time.

For projection (§3.4.1) the position, orientation and direction constraints also give a residual
``v - P_R(v)`` (value minus its nearest region point) and its Jacobian from the frame Jacobians:

* position ``v = R3^T (t1 - t2)``: ``dv = R3^T (J1v - J2v + [t1 - t2]x J3w)``;
* direction ``v = R3^T R1 a``: ``dv = -R3^T [R1 a]x (J1w - J3w)``;
* orientation ``v = log(R3^T R1)``: ``dv = Jl^-1(v) R3^T (J1w - J3w)`` (inverse left Jacobian
  of SO(3)).

The nearest point is held fixed when differentiating (a Gauss-Newton step towards it).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd._errors import PbdError
from pbd.constraints import (
    ConfigurationConstraint,
    Constraint,
    ConstraintSet,
    DirectionConstraint,
    OrientationConstraint,
    PositionConstraint,
    WorldState,
)
from pbd.planning._regions import RegionGroup, region_group
from pbd.planning._state import FrameResolver

StateFactory = Callable[[NDArray[np.float64]], WorldState]

_CART = (PositionConstraint, OrientationConstraint, DirectionConstraint)


@dataclass(frozen=True, eq=False)
class _TypeGroup:
    """Cartesian constraints of one type; their values fill ``vrows`` of the value stack."""

    kind: str
    vrows: NDArray[np.intp]  # rows in the stacked cartesian values
    i1: NDArray[np.intp]  # frame indices of e1, e2, e3 into the pose stack
    i2: NDArray[np.intp]
    i3: NDArray[np.intp]
    axes: NDArray[np.float64]  # (m, 3), direction constraints only


@dataclass(frozen=True, eq=False)
class _RegionBucket:
    """Cartesian constraints whose regions share one kind."""

    cols: NDArray[np.intp]  # columns in the constraint order
    vrows: NDArray[np.intp]  # rows in the stacked cartesian values
    regions: RegionGroup
    gradient: NDArray[np.bool_]  # (m,) whether the region offers a nearest point


def _rotvec(R: NDArray[np.float64]) -> NDArray[np.float64]:
    lead = R.shape[:-2]
    r = Rotation.from_matrix(R.reshape(-1, 3, 3), assume_valid=True).as_rotvec()
    return r.reshape((*lead, 3))


def _skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(..., 3) -> (..., 3, 3)`` cross-product matrices."""
    z = np.zeros(v.shape[:-1])
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], -2
    )


def _inv_left_jacobian(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Inverse left Jacobian of SO(3) at rotation vectors ``(m, 3)`` -> ``(m, 3, 3)``."""
    th = np.linalg.norm(r, axis=-1)
    K = _skew(r)
    small = th < 1e-6
    ths = np.where(small, 1.0, th)
    c = np.where(
        small, 1.0 / 12.0, 1.0 / ths**2 - (1.0 + np.cos(ths)) / (2.0 * ths * np.sin(ths) + 1e-300)
    )
    return np.eye(3) - 0.5 * K + c[:, None, None] * (K @ K)


class CompiledConstraints:
    """A constraint set compiled for fast checks of robot configurations.

    Parameters
    ----------
    constraints : ConstraintSet or sequence of Constraint
        The constraints (all of them are evaluated, active or not; pass
        ``ConstraintSet.active_only()`` to plan with the active ones).
    resolver : FrameResolver
        Frame poses for configurations.
    joint_names : sequence of str
        Robot joint names in configuration order (for configuration constraints).
    state_factory : callable, optional
        ``Q (n, dof) -> WorldState`` for the constraint types that need more than frame poses
        and joint values.

    Raises
    ------
    PbdError
        If a constraint needs ``state_factory`` and none is given.
    """

    def __init__(
        self,
        constraints: ConstraintSet | Sequence[Constraint],
        resolver: FrameResolver,
        joint_names: Sequence[str],
        state_factory: StateFactory | None = None,
    ):
        self.constraints = tuple(constraints)
        self.resolver = resolver
        self.joint_names = tuple(joint_names)
        self.state_factory = state_factory
        self.ids = tuple(c.id for c in self.constraints)
        self.m = len(self.constraints)
        jindex = {n: i for i, n in enumerate(joint_names)}
        frames: dict[str, int] = {}

        def fidx(f: str) -> int:
            if f not in frames:
                resolver.spec(f)  # unknown frames fail here, at compile time
                frames[f] = len(frames)
            return frames[f]

        by_type: dict[str, list[int]] = {}
        self._config: list[tuple[int, NDArray[np.intp], Constraint]] = []
        self._other: list[int] = []
        for j, c in enumerate(self.constraints):
            if isinstance(c, _CART):
                by_type.setdefault(c.kind, []).append(j)
            elif isinstance(c, ConfigurationConstraint):
                missing = [n for n in c.joints if n not in jindex]
                if missing:
                    raise PbdError(
                        f"constraint {c.id!r} names unknown joint(s) {', '.join(missing)}"
                    )
                self._config.append((j, np.array([jindex[n] for n in c.joints]), c))
            else:
                self._other.append(j)
        if self._other and state_factory is None:
            names = ", ".join(self.ids[j] for j in self._other)
            raise PbdError(f"constraints {names} need a state_factory (simulator state)")

        # Cartesian values are stacked type by type: row r holds constraint cart_cols[r].
        cart_cols = [j for cols in by_type.values() for j in cols]
        self._cart_cols = np.array(cart_cols, dtype=np.intp)
        vrow = {j: r for r, j in enumerate(cart_cols)}
        self._types: list[_TypeGroup] = []
        for kind, cols in by_type.items():
            cs = [self.constraints[j] for j in cols]
            self._types.append(
                _TypeGroup(
                    kind,
                    np.array([vrow[j] for j in cols], dtype=np.intp),
                    np.array([fidx(c.frames[0]) for c in cs], dtype=np.intp),
                    np.array([fidx(c.frames[1]) for c in cs], dtype=np.intp),
                    np.array([fidx(c.frames[2]) for c in cs], dtype=np.intp),
                    np.array([getattr(c, "axis", (0.0, 0.0, 1.0)) for c in cs], dtype=np.float64),
                )
            )
        by_region: dict[type, list[int]] = {}
        for j in cart_cols:
            by_region.setdefault(type(self.constraints[j].region), []).append(j)
        self._buckets: list[_RegionBucket] = []
        for cols in by_region.values():
            rg = region_group([self.constraints[j].region for j in cols])
            grad = np.asarray(getattr(rg, "projectable", np.ones(len(cols), bool)), dtype=bool)
            self._buckets.append(
                _RegionBucket(
                    np.array(cols, dtype=np.intp),
                    np.array([vrow[j] for j in cols], dtype=np.intp),
                    rg,
                    grad,
                )
            )
        self.frames = tuple(frames)
        self._vrow_of = np.full(self.m, -1, dtype=np.intp)
        self._vrow_of[self._cart_cols] = np.arange(self._cart_cols.size)
        self._grad_cols = np.sort(
            np.concatenate([b.cols[b.gradient] for b in self._buckets] or [np.zeros(0, np.intp)])
        ).astype(np.intp)

    # ------------------------------------------------------------------ values and distances

    def _type_values(self, P: NDArray[np.float64], g: _TypeGroup) -> NDArray[np.float64]:
        """Values ``(n, m_g, 3)`` of one type group from poses ``(n, F, 4, 4)``."""
        R3 = P[:, g.i3][..., :3, :3]
        if g.kind == "position":
            # P[:, i][..., 3]: a slice between two index arrays would move the indexed axes first.
            d = P[:, g.i1][..., :3, 3] - P[:, g.i2][..., :3, 3]
            return np.einsum("nmji,nmj->nmi", R3, d)
        if g.kind == "direction":
            u = np.einsum("nmij,mj->nmi", P[:, g.i1][..., :3, :3], g.axes)
            return np.einsum("nmji,nmj->nmi", R3, u)
        return _rotvec(np.swapaxes(R3, -1, -2) @ P[:, g.i1][..., :3, :3])

    def _cart_values(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        """Stacked cartesian values ``(n, M, 3)`` (row order of ``_cart_cols``)."""
        V = np.empty((P.shape[0], self._cart_cols.size, 3))
        for g in self._types:
            V[:, g.vrows] = self._type_values(P, g)
        return V

    def poses(self, Q: ArrayLike) -> NDArray[np.float64]:
        """World poses ``(n, F, 4, 4)`` of :attr:`frames` for configurations ``(n, dof)``."""
        return self.resolver.poses(self.frames, Q)

    def values(self, Q: ArrayLike) -> list[NDArray[np.float64]]:
        """Constraint values, one ``(n, k_j)`` array per constraint, in constraint order."""
        Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
        out: list[NDArray[np.float64]] = [np.empty((0, 0))] * self.m
        if self._types:
            V = self._cart_values(self.poses(Q))
            for r, j in enumerate(self._cart_cols):
                out[j] = V[:, r]
        for j, idx, _ in self._config:
            out[j] = Q[:, idx]
        if self._other:
            state = self.state_factory(Q)  # type: ignore[misc]
            for j in self._other:
                out[j] = self.constraints[j].value(state)
        return out

    def distances(self, Q: ArrayLike) -> NDArray[np.float64]:
        """Constraint distances (Eq. 3.1) ``(n, m)`` for configurations ``(n, dof)``; 0 = obeyed."""
        Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
        D = np.empty((Q.shape[0], self.m))
        if self._types:
            V = self._cart_values(self.poses(Q))
            for b in self._buckets:
                D[:, b.cols] = b.regions.distance(V[:, b.vrows])
        for j, idx, c in self._config:
            D[:, j] = c.region.distance(Q[:, idx])
        if self._other:
            state = self.state_factory(Q)  # type: ignore[misc]
            for j in self._other:
                D[:, j] = self.constraints[j].distance(state)
        # Non-finite values (no information) count as violated, as in pbd.constraints.
        return np.where(np.isfinite(D), D, np.inf)

    def _inside(self, Q: NDArray[np.float64], tol: float = 0.0) -> NDArray[np.bool_]:
        """``(n, m)``: constraint j holds within ``tol`` (distance <= tol; inclusion at 0)."""
        ok = np.empty((Q.shape[0], self.m), dtype=bool)
        if self._types:
            V = self._cart_values(self.poses(Q))
            finite = np.all(np.isfinite(V), axis=-1)
            for b in self._buckets:
                Vb = V[:, b.vrows]
                got = b.regions.contains(Vb) if tol <= 0.0 else b.regions.within(Vb, tol)
                ok[:, b.cols] = got & finite[:, b.vrows]
        for j, idx, c in self._config:
            if tol <= 0.0:
                ok[:, j] = c.region.contains(Q[:, idx])
            else:
                ok[:, j] = c.region.distance(Q[:, idx]) <= tol
        if self._other:
            state = self.state_factory(Q)  # type: ignore[misc]
            for j in self._other:
                c = self.constraints[j]
                ok[:, j] = c.satisfied(state) if tol <= 0.0 else c.distance(state) <= tol
        return ok

    def violations(self, Q: ArrayLike, tol: float = 0.0) -> NDArray[np.bool_]:
        """``(n, m)``: True where constraint j is violated by more than ``tol``.

        Region groups answer "within ``tol``" without exact distances where they can (a convex
        hull needs one only in its ``margin + tol`` band); with ``tol = 0`` this is inclusion.
        """
        Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
        return ~self._inside(Q, tol)

    def satisfied(self, Q: ArrayLike, tol: float = 0.0) -> NDArray[np.bool_]:
        """``(n,)``: True where every constraint holds within ``tol``."""
        return ~np.any(self.violations(Q, tol), axis=1)

    def total_distance(self, Q: ArrayLike) -> NDArray[np.float64]:
        """Sum of the constraint distances ``(n,)`` (the RGD objective, §3.4.1)."""
        return self.distances(Q).sum(axis=1)

    # ------------------------------------------------------------------ gradients

    @property
    def gradient_columns(self) -> NDArray[np.intp]:
        """Columns of the constraints that have a residual Jacobian (cartesian, projectable)."""
        return self._grad_cols

    @property
    def has_gradient_free(self) -> bool:
        """Whether some constraints have no Jacobian (projected by RGD only)."""
        return self._grad_cols.size < self.m

    def residual(self, q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Residuals ``v - P_R(v)`` ``(3 G,)`` and Jacobian ``(3 G, dof)`` at one ``q``.

        G is the number of gradient constraints, ordered as :attr:`gradient_columns`; the
        residual of an obeyed constraint is zero, and so are its Jacobian rows (a projection
        step uses only the violated constraints' rows).
        """
        q = np.asarray(q, dtype=np.float64)
        dof = q.shape[0]
        G = self._grad_cols.size
        r = np.zeros((G, 3))
        J = np.zeros((G, 3, dof))
        if G == 0:
            return r.reshape(0), J.reshape(0, dof)
        P, Jf = self.resolver.jacobians(self.frames, q)
        V = self._cart_values(P[None])  # (1, M, 3)
        # Nearest region points, bucket by bucket (gradient rows only).
        near = V.copy()
        for b in self._buckets:
            if b.gradient.all():
                near[:, b.vrows] = b.regions.project(V[:, b.vrows])
            else:
                for k in np.flatnonzero(b.gradient):
                    reg = b.regions.regions[k]  # type: ignore[attr-defined]
                    near[:, b.vrows[k]] = reg.project(V[:, b.vrows[k]])
        res_all = (V - near)[0]
        # Jacobian rows only for the violated constraints: a projection step ignores the rows
        # of obeyed ones (zero residual), and near the manifold most of a learned node's hundred
        # constraints hold (pour-in n4 -> n5: 102 constraints, a handful violated per step).
        hot = np.zeros(self._cart_cols.size, dtype=bool)
        hot[self._vrow_of[self._grad_cols]] = True
        hot &= np.any(res_all != 0.0, axis=1)
        dv_all = np.zeros((self._cart_cols.size, 3, dof))
        for g in self._types:
            sel = hot[g.vrows]
            if not sel.any():
                continue
            i1, i2, i3 = g.i1[sel], g.i2[sel], g.i3[sel]
            R3T = np.swapaxes(P[i3][:, :3, :3], -1, -2)
            Jw1, Jw3 = Jf[i1][:, 3:], Jf[i3][:, 3:]
            if g.kind == "position":
                d = P[i1][:, :3, 3] - P[i2][:, :3, 3]
                dv = R3T @ (Jf[i1][:, :3] - Jf[i2][:, :3] + _skew(d) @ Jw3)
            elif g.kind == "direction":
                u = np.einsum("mij,mj->mi", P[i1][:, :3, :3], g.axes[sel])
                dv = -R3T @ _skew(u) @ (Jw1 - Jw3)
            else:
                dv = _inv_left_jacobian(V[0, g.vrows[sel]]) @ R3T @ (Jw1 - Jw3)
            dv_all[g.vrows[sel]] = dv
        rows = self._vrow_of[self._grad_cols]
        return res_all[rows].reshape(-1), dv_all[rows].reshape(-1, dof)
