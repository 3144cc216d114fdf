"""Fast constraint checks for planning: a constraint set compiled into batched evaluators.

The planner checks every extended configuration against all constraints of a node or arc
(thesis §3.4.3, Algorithm 9), and strategy graphs learned from demonstrations hold a hundred and
more constraints per node (§4.2.3: all frame combinations up to order 3). Evaluating them one at
a time costs a Python call per constraint and an FK per frame. :class:`CompiledConstraints`
instead

1. collects every frame the cartesian constraints read, robot frames first, and computes all of
   their world poses in one FK pass (:class:`~pbd.planning.FrameResolver`);
2. computes the values of all cartesian constraints (position Eq. 3.7, orientation Eq. 3.8,
   direction Eq. 3.9) at once from one product of the pose stack with itself
   (:class:`_CartKernel`), component-major ``(n, 3, M)``;
3. tests the inclusion of all constraints whose regions are boxes, hypercubes or sphere,
   cylinder or cone sectors, whatever their mix and type, in one pass
   (:class:`~pbd.planning._regions.FramedInclusion`), and of all convex hulls in another
   (:class:`~pbd.planning._regions.HullGroup`); distances, nearest points and inclusion within
   a tolerance go region kind by region kind (:mod:`pbd.planning._regions`); other region kinds
   are evaluated one by one.

At one configuration per call numpy costs per call, not per element, so every step is a handful
of calls on contiguous arrays. Measured on albert (2 cores, the lead's planning benchmarks on
the other one; the old implementation in the same process, interleaved; median over 1500
random configurations): checking one configuration against 170 constraints among 11 frames
(``check_170`` of ``benchmarks/planning.py``), FK included, takes 159 µs for ``satisfied``
(349 µs before: FK 51, the values about 120, the four region groups the rest), 151 µs for
``violations`` and 467 µs for ``distances`` (568 before), against 6.4 ms for
:meth:`~pbd.constraints.ConstraintSet.satisfied` on a :class:`RobotWorldState`. The largest
geometric arc set of the pour-in preliminary model (n4 -> n5, 58 constraints: 51 convex hulls,
4 sphere and 3 cone sectors) takes 145 µs for ``satisfied`` (299 before) with the objects at
rest (no frame of that set moves with the robot) and 185 µs (377 before) with the bottle held
by the right palm, so that FK and changing values count (``benchmarks/planning.py`` holds the
cup in the left palm too: 188 µs); ``distances`` 354 and 1105 µs.
``benchmarks/check_breakdown.py`` splits a check into its stages (check_170: FK 33, values 74,
inclusion 57 µs; pour-in at rest: FK 7, values 46, sectors 34, hulls 57 µs, measured
interleaved, hence above the figures of a call alone).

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

import math
from collections.abc import Callable, Iterator, Sequence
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
from pbd.planning._regions import FramedInclusion, RegionGroup, hull_order, region_group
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
    rows: slice  # the same rows as vrows, a contiguous block


def _rotvec(R: NDArray[np.float64]) -> NDArray[np.float64]:
    lead = R.shape[:-2]
    r = Rotation.from_matrix(R.reshape(-1, 3, 3), assume_valid=True).as_rotvec()
    return r.reshape((*lead, 3))


#: Rotation angles above ``pi - _NEAR_PI`` take the quaternion form of the rotation vector.
_NEAR_PI = 1e-4

# Entries (i, j) of R = R3^T R1 read by the rotation vector: skew part w = (R21 - R12,
# R02 - R20, R10 - R01) and the diagonal.
_W_PLUS = ((2, 1), (0, 2), (1, 0))
_W_MINUS = ((1, 2), (2, 0), (0, 1))
_DIAG = ((0, 0), (1, 1), (2, 2))


def _near_pi_rotvec(
    r21: float,
    r02: float,
    r10: float,
    r12: float,
    r20: float,
    r01: float,
    r00: float,
    r11: float,
    r22: float,
) -> list[float]:
    """Rotation vector of a rotation matrix ``R`` near pi, as scipy gives it.

    The axis is the quaternion's vector part of
    :meth:`scipy.spatial.transform.Rotation.from_matrix` (the case of the largest diagonal
    entry ``i``: ``q_m = R_mi + R_im``, ``q_i = 1 - tr + 2 R_ii``, scalar part ``w_i`` of the
    skew part ``w = (R21 - R12, R02 - R20, R10 - R01)``), with scipy's canonical sign (the first
    non-zero of ``(w_i, q)`` positive): at pi exactly the sign of the value is that of rounding
    noise, and the reference evaluation (:mod:`pbd.constraints`) uses scipy. The angle is
    ``atan2(|w|, tr - 1)``. Plain floats (the entries in the order of the kernel's gather):
    the near-pi rows are few per call.
    """
    tr = r00 + r11 + r22
    w0, w1, w2 = r21 - r12, r02 - r20, r10 - r01
    theta = math.atan2(math.sqrt(w0 * w0 + w1 * w1 + w2 * w2), tr - 1.0)
    c = 1.0 - tr
    # near pi the trace (about -1) is never the largest of (R00, R11, R22, tr); ties: first
    if r00 >= r11 and r00 >= r22:
        q0, q1, q2, lead = c + (r00 + r00), r10 + r01, r20 + r02, w0
    elif r11 >= r22:
        q0, q1, q2, lead = r01 + r10, c + (r11 + r11), r21 + r12, w1
    else:
        q0, q1, q2, lead = r02 + r20, r12 + r21, c + (r22 + r22), w2
    if lead == 0.0:
        lead = q0 if q0 != 0.0 else q1 if q1 != 0.0 else q2
    f = (-theta if lead < 0.0 else theta) / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
    return [f * q0, f * q1, f * q2]


class _CartKernel:
    """Position, direction and orientation values of all cartesian rows in a few numpy calls.

    With ``B = [R_0 | t_0 | R_1 | t_1 | ...]`` ``(3, 4F)`` the top rows of all F frame poses,
    every value is a block of ``B^T (B G)``: ``G`` ``(4F, K)`` is a constant matrix whose columns
    pick frame columns (``R_b``), differences of origins (``t1 - t2``, one +1 and one -1) or
    axes (``R1 a``, the axis in the rows of ``R_1``), and ``(B^T X)[4a + i, k] = (R_a^T X)[i, k]``.
    So one copy, two BLAS products and one gather replace the per-type gathers and batched 3x3
    products. Each row then gives

    * position (Eq. 3.7): ``R3^T (t1 - t2)``;
    * direction (Eq. 3.9): ``R3^T (R1 a)``;
    * orientation (Eq. 3.8): the rotation vector of ``R = R3^T R1`` from its skew part
      ``w = (R21 - R12, R02 - R20, R10 - R01) = 2 sin(theta) k`` and trace
      ``1 + 2 cos(theta)``: ``theta = atan2(|w|, tr - 1)``, ``r = theta w / |w|``. Its rounding
      error is about ``eps / sin(theta)`` (1e-12 rad at ``pi - _NEAR_PI``), so angles nearer to
      pi take the quaternion axis of :func:`_near_pi_rotvec` (exact relations of pi between
      frames of one link, e.g. a palm and a TCP, are common). Elsewhere the two forms and
      scipy's ``Rotation.as_rotvec`` agree to ~1e-15.

    The rotation vector is computed for every row (per-call overhead, not array size, dominates
    at the planner's batch sizes) and the row's type selects it. The exact zeros of ``G`` make a
    non-finite pose spread to all rows; the caller then evaluates type by type.
    """

    def __init__(self, types: Sequence[_TypeGroup], F: int, M: int):
        self.M = M
        L = 4 * F
        extra: dict[tuple, int] = {}
        cols: list[NDArray[np.float64]] = []

        def column(key: tuple, vec: NDArray[np.float64]) -> int:
            if key not in extra:
                extra[key] = L + len(cols)
                cols.append(vec)
            return extra[key]

        # (row, column) of B^T (B G) for each row: value (3), w+ (3), w- (3), diagonal (3)
        at = np.zeros((M, 12, 2), dtype=np.intp)
        kind = np.zeros(M, dtype=bool)
        for g in types:
            for r, a, b1, b2, ax in zip(g.vrows, g.i3, g.i1, g.i2, g.axes, strict=True):
                rot = [(4 * a + i, 4 * b1 + j) for i, j in _W_PLUS + _W_MINUS + _DIAG]
                if g.kind == "orientation":
                    kind[r] = True
                    at[r] = rot[-3:] + rot
                    continue
                v = np.zeros(L)
                if g.kind == "position":
                    v[4 * b1 + 3] += 1.0
                    v[4 * b2 + 3] -= 1.0  # b1 = b2 gives zero, t1 - t2 exactly
                    k = column(("p", b1, b2), v)
                else:
                    v[4 * b1 : 4 * b1 + 3] = ax
                    k = column(("d", b1, *ax), v)
                at[r] = [(4 * a + i, k) for i in range(3)] + rot
        K = L + len(cols)
        self.G = np.concatenate([np.eye(L), np.array(cols).reshape(len(cols), L).T], axis=1)
        self.idx = np.ascontiguousarray((at[..., 0] * K + at[..., 1]).T)  # (12, M)
        self.is_rot = kind
        self.any_rot = bool(kind.any())
        self.c_shift = np.where(kind, 1.0, -np.inf)

    def __call__(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        """Component-major values ``(n, 3, M)`` from finite poses ``(n, F, 4, 4)``."""
        n = P.shape[0]
        B = P[:, :, :3, :].transpose(0, 2, 1, 3).reshape(n, 3, -1)
        W = np.matmul(B.transpose(0, 2, 1), B @ self.G).reshape(n, -1)
        Z = W.take(self.idx, axis=1)  # (n, 12, M)
        if not self.any_rot:
            return Z[:, :3]
        w = Z[:, 3:6] - Z[:, 6:9]
        s = w * w
        s = s[:, 0] + s[:, 1] + s[:, 2]
        np.sqrt(s, out=s)  # |w| = 2 sin(theta)
        c = Z[:, 9] + Z[:, 10]
        c += Z[:, 11]
        c -= self.c_shift  # 2 cos(theta); +inf (theta = 0) on the other rows
        theta = np.arctan2(s, c)
        # s = 0: theta = 0 and w = 0 (the identity; theta = pi is the near-pi case)
        np.maximum(s, 1e-300, out=s)
        np.divide(theta, s, out=s)
        rot = w * s[:, None]
        if theta.max() > np.pi - _NEAR_PI:
            nn, mm = np.nonzero(theta > np.pi - _NEAR_PI)
            rot[nn, :, mm] = [_near_pi_rotvec(*e) for e in Z[nn, 3:12, mm].tolist()]
        return np.where(self.is_rot, rot, Z[:, :3])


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
        # Frames in first-use order, those that move with the robot first (one block of the
        # resolver's pose stack; unknown frames fail here, at compile time).
        used = [f for c in self.constraints if isinstance(c, _CART) for f in c.frames[:3]]
        order = sorted(dict.fromkeys(used), key=lambda f: not resolver.depends_on_q(f))
        frames = {f: i for i, f in enumerate(order)}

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

        # Cartesian values are stacked region kind by region kind (row r holds constraint
        # cart_cols[r]), so that every region bucket reads a contiguous block of rows; the kinds
        # that FramedInclusion tests together come first, and hulls in hull_order.
        by_region: dict[type, list[int]] = {}
        for cols in by_type.values():
            for j in cols:
                by_region.setdefault(type(self.constraints[j].region), []).append(j)

        def framed(kind: type) -> bool:
            regs = (self.constraints[j].region for j in by_region[kind])
            return kind in FramedInclusion.KINDS and all(r.dim == 3 for r in regs)

        by_region = dict(sorted(by_region.items(), key=lambda kv: not framed(kv[0])))
        for cols in by_region.values():
            cols.sort()
            cols[:] = [cols[i] for i in hull_order([self.constraints[j].region for j in cols])]
        cart_cols = [j for cols in by_region.values() for j in cols]
        self._cart_cols = np.array(cart_cols, dtype=np.intp)
        vrow = {j: r for r, j in enumerate(cart_cols)}
        self._types: list[_TypeGroup] = []
        for kind, cols in by_type.items():
            cs = [self.constraints[j] for j in cols]
            self._types.append(
                _TypeGroup(
                    kind,
                    np.array([vrow[j] for j in cols], dtype=np.intp),
                    np.array([frames[c.frames[0]] for c in cs], dtype=np.intp),
                    np.array([frames[c.frames[1]] for c in cs], dtype=np.intp),
                    np.array([frames[c.frames[2]] for c in cs], dtype=np.intp),
                    np.array([getattr(c, "axis", (0.0, 0.0, 1.0)) for c in cs], dtype=np.float64),
                )
            )
        self._buckets: list[_RegionBucket] = []
        start = 0
        for cols in by_region.values():
            rg = region_group([self.constraints[j].region for j in cols])
            grad = np.asarray(getattr(rg, "projectable", np.ones(len(cols), bool)), dtype=bool)
            self._buckets.append(
                _RegionBucket(
                    np.array(cols, dtype=np.intp),
                    np.arange(start, start + len(cols), dtype=np.intp),
                    rg,
                    grad,
                    slice(start, start + len(cols)),
                )
            )
            start += len(cols)
        # Inclusion (tol = 0): the framed block at once, the other buckets one by one.
        nf = sum(len(by_region[k]) for k in by_region if framed(k))
        rest = self._buckets[sum(1 for k in by_region if framed(k)) :]
        self._inclusion: list[tuple[slice, NDArray[np.intp], RegionGroup | FramedInclusion]] = [
            (b.rows, b.cols, b.regions) for b in rest
        ]
        if nf:
            regions = [self.constraints[j].region for j in cart_cols[:nf]]
            head = (slice(0, nf), self._cart_cols[:nf], FramedInclusion(regions))
            self._inclusion.insert(0, head)
        self.frames = tuple(frames)
        self._vrow_of = np.full(self.m, -1, dtype=np.intp)
        self._vrow_of[self._cart_cols] = np.arange(self._cart_cols.size)
        self._grad_cols = np.sort(
            np.concatenate([b.cols[b.gradient] for b in self._buckets] or [np.zeros(0, np.intp)])
        ).astype(np.intp)
        self._kernel = _CartKernel(self._types, len(frames), self._cart_cols.size)

    # ------------------------------------------------------------------ values and distances

    def _values_by_type(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        """Values ``(n, M, 3)`` type by type (for poses that are not all finite: the kernel's
        products would spread a NaN to every row)."""
        V = np.empty((P.shape[0], self._cart_cols.size, 3))
        for g in self._types:
            R3 = P[:, g.i3][..., :3, :3]
            if g.kind == "position":
                # P[:, i][..., 3]: a slice between index arrays would move the indexed axes first
                d = P[:, g.i1][..., :3, 3] - P[:, g.i2][..., :3, 3]
                V[:, g.vrows] = np.einsum("nmji,nmj->nmi", R3, d)
            elif g.kind == "direction":
                u = np.einsum("nmij,mj->nmi", P[:, g.i1][..., :3, :3], g.axes)
                V[:, g.vrows] = np.einsum("nmji,nmj->nmi", R3, u)
            else:
                V[:, g.vrows] = _rotvec(np.swapaxes(R3, -1, -2) @ P[:, g.i1][..., :3, :3])
        return V

    def _cart_cm(
        self, P: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_] | None]:
        """Component-major cartesian values ``(n, 3, M)`` (row order of ``_cart_cols``) and
        which rows are finite ``(n, M)`` (None: all of them)."""
        if math.isfinite(P.sum()):  # a sum of finite poses is finite
            return self._kernel(P), None
        V = self._values_by_type(P)
        return np.ascontiguousarray(V.transpose(0, 2, 1)), np.isfinite(V).all(axis=-1)

    def _cart_values(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        """Stacked cartesian values ``(n, M, 3)`` (row order of ``_cart_cols``)."""
        return self._cart_cm(P)[0].transpose(0, 2, 1)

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
            V, _ = self._cart_cm(self.poses(Q))
            for b in self._buckets:
                D[:, b.cols] = b.regions.distance_cm(V[:, :, b.rows])
        for j, idx, c in self._config:
            D[:, j] = c.region.distance(Q[:, idx])
        if self._other:
            state = self.state_factory(Q)  # type: ignore[misc]
            for j in self._other:
                D[:, j] = self.constraints[j].distance(state)
        # Non-finite values (no information) count as violated, as in pbd.constraints.
        return np.where(np.isfinite(D), D, np.inf)

    def _parts_inside(
        self, V: NDArray[np.float64], finite: NDArray[np.bool_] | None, tol: float
    ) -> Iterator[tuple[NDArray[np.intp], NDArray[np.bool_]]]:
        """Per block of cartesian rows: its constraint columns and whether they hold within
        ``tol`` ``(n, m_b)`` (inclusion at 0)."""
        if tol <= 0.0:
            for rows, cols, group in self._inclusion:
                got = group.contains_cm(V[:, :, rows])
                if finite is not None:
                    got &= finite[:, rows]
                yield cols, got
            return
        for b in self._buckets:
            got = b.regions.within_cm(V[:, :, b.rows], tol)
            if finite is not None:
                got &= finite[:, b.rows]
            yield b.cols, got

    def _other_inside(self, Q: NDArray[np.float64], tol: float, ok: NDArray[np.bool_]) -> None:
        """Fill the columns of configuration and simulator constraints of ``ok`` ``(n, m)``."""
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

    def _inside(self, Q: NDArray[np.float64], tol: float = 0.0) -> NDArray[np.bool_]:
        """``(n, m)``: constraint j holds within ``tol`` (distance <= tol; inclusion at 0)."""
        ok = np.empty((Q.shape[0], self.m), dtype=bool)
        if self._types:
            V, finite = self._cart_cm(self.poses(Q))
            for cols, got in self._parts_inside(V, finite, tol):
                ok[:, cols] = got
        self._other_inside(Q, tol, ok)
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
        Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
        if self._config or self._other:
            return ~np.any(self.violations(Q, tol), axis=1)
        # Only cartesian constraints: reduce block by block, without the (n, m) table, and stop
        # once every configuration violates something.
        ok = np.ones(Q.shape[0], dtype=bool)
        if self._types:
            V, finite = self._cart_cm(self.poses(Q))
            for _, got in self._parts_inside(V, finite, tol):
                ok &= np.logical_and.reduce(got, axis=1)
                if not ok.any():
                    break
        return ok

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
