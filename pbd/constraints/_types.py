"""Constraint types (thesis §3.1.1 Definition 1 and Extensions 1–2, §3.1.2).

A constraint ``τ = (e_1, ..., e_m, f, R)`` is obeyed when the value of its constraint function
``f`` lies in its region ``R``. Every type here is a frozen dataclass with the fields of the
strategy-graph constraint dict (``id``, ``frames``, ``region``, ``active``, ``keep``, ``origin``,
plus ``axis`` / ``joints`` / ``hand``) and offers, vectorised over the n states of a
:class:`~pbd.constraints.WorldState`:

* ``value(state)`` — the constraint function ``f``, ``(n, k)``;
* ``distance(state)`` — Eq. 3.1, the region distance of the value, ``(n,)``;
* ``satisfied(state, tol)`` — region inclusion (or distance <= tol), ``(n,)`` bool;
* ``sample_values(n, rng)`` — Eq. 3.2, uniform region samples;
* for cartesian types ``inverse(r, T_w_e2, T_w_e3)`` — Eq. 3.11, 3.18–3.20.

Choices where the thesis is silent:

* Non-finite values (no contact information, the collision function's ∞) have distance ∞ and are
  never satisfied; the region is not consulted for them.
* Force and moment constraints (Eq. 3.10) read the world-frame force/moment vector measured at the
  force frame e1 and rotate it into the orientation of e23 (that of e3); e2 does not influence them.
* The temporal constraint (§3.1.2 "Temporal Constraints") is not a constraint dict in a strategy
  graph: nodes store it as ``time`` and arcs as ``duration``. :class:`TemporalConstraint` is built
  from such an interval and reads ``state.time`` (for an arc, the caller's state holds the elapsed
  time since the arc started).
* Equality is identity (``eq=False``): regions hold arrays; compare ``to_dict()`` for content.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError, ValidationError
from pbd.constraints import _functions as fn
from pbd.constraints._state import WorldState
from pbd.regions import Hypercube, Region
from pbd.regions import from_dict as region_from_dict

ORIGINS: tuple[str, ...] = ("learned", "manual", "relaxed", "heuristic", "tightened")

#: Largest batch for which cartesian groups are evaluated in one stacked call.
STACK_MAX_STATES = 64

_COMMON_KEYS = ("id", "type", "frames", "region", "active", "keep", "origin")


def _join(where: str | None, sub: str | None) -> str | None:
    if not sub:
        return where or None
    if not where:
        return sub
    return f"{where}{sub}" if sub.startswith("[") else f"{where}.{sub}"


def _stack(arrays: Sequence[NDArray[np.float64]]) -> NDArray[np.float64]:
    return np.stack([np.asarray(a, dtype=np.float64) for a in arrays], axis=0)


@dataclass(frozen=True, eq=False, kw_only=True)
class Constraint(ABC):
    """Base class: a constraint ``(frames..., f, region)`` (Definition 1, §3.1.1).

    Parameters
    ----------
    id : str
        Unique id inside its node or arc.
    frames : sequence of str
        The entities e_1..e_m (frames or bodies); the count is fixed per type.
    region : Region
        Constraint region R in R^k, k = ``value_dim``.
    active : bool
        Whether the constraint takes part in planning (generalization switches it).
    keep : bool
        User lock: generalization must not deactivate it.
    origin : str
        One of ``ORIGINS``.
    """

    kind: ClassVar[str]
    _n_frames: ClassVar[tuple[int, int | None]]  # (min, max) number of frames; None: unbounded

    id: str
    frames: tuple[str, ...]
    region: Region
    active: bool = True
    keep: bool = False
    origin: str = "learned"

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise ValidationError("constraint id must be a non-empty string", where="id")
        if isinstance(self.frames, str) or not isinstance(self.frames, Sequence):
            raise ValidationError("frames must be a list of frame ids", where="frames")
        frames = tuple(self.frames)
        for i, f in enumerate(frames):
            if not isinstance(f, str) or not f:
                raise ValidationError("frame ids must be non-empty strings", where=f"frames[{i}]")
        lo, hi = self._n_frames
        if len(frames) < lo or (hi is not None and len(frames) > hi):
            want = f"{lo}" if lo == hi else (f"at least {lo}" if hi is None else f"{lo}..{hi}")
            raise ValidationError(
                f"a {self.kind} constraint needs {want} frames, got {len(frames)}", where="frames"
            )
        object.__setattr__(self, "frames", frames)
        for name in ("active", "keep"):
            if not isinstance(getattr(self, name), bool):
                raise ValidationError(f"{name} must be true or false", where=name)
        if self.origin not in ORIGINS:
            raise ValidationError(
                f"origin must be one of {', '.join(ORIGINS)}, got {self.origin!r}", where="origin"
            )
        if not isinstance(self.region, Region):
            raise ValidationError(
                f"region must be a Region, got {type(self.region).__name__}", where="region"
            )
        if self.region.dim != self.value_dim:
            raise ValidationError(
                f"a {self.kind} constraint needs a region of dimension {self.value_dim}, "
                f"got {self.region.kind} of dimension {self.region.dim}",
                where="region",
            )

    @property
    @abstractmethod
    def value_dim(self) -> int:
        """Dimension k of the constraint value."""

    @abstractmethod
    def value(self, state: WorldState) -> NDArray[np.float64]:
        """The constraint function f over the states, ``(n, k)``."""

    @classmethod
    def group_values(
        cls, constraints: Sequence[Constraint], state: WorldState
    ) -> list[NDArray[np.float64]]:
        """Values of several constraints of this type, one ``(n, k)`` array each.

        Subclasses override this to evaluate a whole group in one vectorised call.
        """
        return [c.value(state) for c in constraints]

    # -- distance and inclusion (Extension 1, Eq. 3.1) ---------------------------------------------

    def distance_of_values(self, v: ArrayLike, **region_kw: Any) -> NDArray[np.float64]:
        """Eq. 3.1 for values ``(n, k)``: ``inf_{r in R} |v - r|``, ``(n,)``; ∞ if not finite."""
        v, finite = self._split_finite(v)
        d = np.asarray(self.region.distance(v, **region_kw), dtype=np.float64)
        return np.where(finite, d, np.inf)

    def contains_values(
        self, v: ArrayLike, tol: float = 0.0, **region_kw: Any
    ) -> NDArray[np.bool_]:
        """Inclusion of values ``(n, k)`` in the region, or distance <= ``tol``, ``(n,)`` bool."""
        if tol < 0:
            raise ValueError(f"tol must be >= 0, got {tol}")
        v, finite = self._split_finite(v)
        inside = np.asarray(self.region.contains(v, **region_kw), dtype=bool)
        if tol > 0:
            inside = inside | (np.asarray(self.region.distance(v, **region_kw)) <= tol)
        return inside & finite

    def _split_finite(self, v: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        v = np.asarray(v, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != self.value_dim:
            raise ValueError(f"values must have shape (n, {self.value_dim}), got {v.shape}")
        finite = np.all(np.isfinite(v), axis=1)
        # Non-finite rows get a placeholder so the region sees valid input; they are masked after.
        return np.where(finite[:, None], v, 0.0), finite

    def distance(self, state: WorldState, **region_kw: Any) -> NDArray[np.float64]:
        """Constraint distance (Eq. 3.1) for each state, ``(n,)``; 0 where obeyed."""
        return self.distance_of_values(self.value(state), **region_kw)

    def satisfied(self, state: WorldState, tol: float = 0.0, **region_kw: Any) -> NDArray[np.bool_]:
        """Whether each state obeys the constraint (value in region, or distance <= ``tol``)."""
        return self.contains_values(self.value(state), tol, **region_kw)

    def sample_values(
        self, n: int, rng: np.random.Generator, **region_kw: Any
    ) -> NDArray[np.float64]:
        """Eq. 3.2: ``n`` values ``(n, k)`` drawn uniformly from the region."""
        return np.asarray(self.region.sample(n, rng, **region_kw), dtype=np.float64)

    # -- dict form ---------------------------------------------------------------------------------

    def _specific_dict(self) -> dict[str, Any]:
        return {}

    def to_dict(self) -> dict[str, Any]:
        """The strategy-graph constraint dict (plain lists, floats, strings, bools)."""
        return {
            "id": self.id,
            "type": self.kind,
            "frames": list(self.frames),
            "region": self.region.to_dict(),
            "active": self.active,
            "keep": self.keep,
            "origin": self.origin,
            **self._specific_dict(),
        }


# -- cartesian constraints (Eq. 3.7–3.11) ---------------------------------------------------------


@dataclass(frozen=True, eq=False, kw_only=True)
class CartesianConstraint(Constraint):
    """Cartesian constraint ``(e1, e2, e3, f_cart, R)``, value in R^3 relative to e23 (§3.1.2).

    e23 is the frame with the position of e2 and the orientation of e3 (``transform_e23``).
    """

    _n_frames: ClassVar[tuple[int, int | None]] = (3, 3)

    @property
    def value_dim(self) -> int:
        """Always 3."""
        return 3

    @property
    def e1(self) -> str:
        """The constrained frame."""
        return self.frames[0]

    @property
    def e2(self) -> str:
        """The frame giving e23's position."""
        return self.frames[1]

    @property
    def e3(self) -> str:
        """The frame giving e23's orientation."""
        return self.frames[2]

    def reference_poses(self, state: WorldState) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World poses ``(T_w_e2, T_w_e3)``, each ``(n, 4, 4)``, as :meth:`inverse` takes them."""
        return state.frame_poses(self.e2), state.frame_poses(self.e3)

    @abstractmethod
    def _operands(self, state: WorldState) -> tuple[NDArray[np.float64], ...]:
        """The arrays ``f`` needs, each with leading dimension n (or broadcastable)."""

    @staticmethod
    @abstractmethod
    def _f(*operands: NDArray[np.float64]) -> NDArray[np.float64]:
        """The constraint function over operands with any leading dimensions."""

    def value(self, state: WorldState) -> NDArray[np.float64]:
        """Constraint value ``(n, 3)`` (Eq. 3.7–3.10)."""
        return self._f(*self._operands(state))

    @classmethod
    def group_values(
        cls, constraints: Sequence[Constraint], state: WorldState
    ) -> list[NDArray[np.float64]]:
        """Stack the operands of all constraints ``(m, n, ...)`` and evaluate ``f`` once.

        Stacking saves Python overhead for small batches (the planner's single configurations)
        but copies the operands; beyond ``STACK_MAX_STATES`` states each constraint is evaluated
        on its own (measured crossover about 100 states with 50 constraints).
        """
        if not constraints:
            return []
        if state.n > STACK_MAX_STATES:
            return [c.value(state) for c in constraints]
        ops = [c._operands(state) for c in constraints]  # type: ignore[attr-defined]
        stacked = [_stack([o[i] for o in ops]) for i in range(len(ops[0]))]
        out = cls._f(*stacked)
        return list(out)


@dataclass(frozen=True, eq=False, kw_only=True)
class PositionConstraint(CartesianConstraint):
    """Position of e1 relative to e23, ``R_w_e3^T (t_w_e1 - t_w_e2)`` in m (Eq. 3.7)."""

    kind: ClassVar[str] = "position"

    def _operands(self, state: WorldState) -> tuple[NDArray[np.float64], ...]:
        return (
            state.frame_poses(self.e1),
            state.frame_poses(self.e2),
            state.frame_poses(self.e3),
        )

    @staticmethod
    def _f(*operands: NDArray[np.float64]) -> NDArray[np.float64]:
        return fn.f_position(*operands)

    def inverse(self, r: ArrayLike, T_w_e2: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
        """Eq. 3.11, 3.19: world position ``(n, 3)`` of e1 whose value is ``r`` ``(n, 3)``.

        ``T_w_e2``, ``T_w_e3`` are world poses ``(n, 4, 4)`` (or broadcastable).
        """
        return fn.inverse_position(r, T_w_e2, T_w_e3)


@dataclass(frozen=True, eq=False, kw_only=True)
class OrientationConstraint(CartesianConstraint):
    """Rotation vector (SORA, Eq. 3.6) of e1's orientation relative to e23, rad (Eq. 3.8)."""

    kind: ClassVar[str] = "orientation"

    def _operands(self, state: WorldState) -> tuple[NDArray[np.float64], ...]:
        return (state.frame_poses(self.e1), state.frame_poses(self.e3))

    @staticmethod
    def _f(*operands: NDArray[np.float64]) -> NDArray[np.float64]:
        return fn.f_orientation(*operands)

    def inverse(self, r: ArrayLike, T_w_e2: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
        """Eq. 3.20: world rotation ``R_w_e1`` ``(n, 3, 3)`` whose value is ``r`` ``(n, 3)``.

        ``T_w_e2`` is accepted for a uniform signature; orientation does not depend on it. For
        ``|r| > pi`` the value is the equivalent rotation vector with angle in ``[0, pi]``.
        """
        return fn.inverse_orientation(r, T_w_e3)


@dataclass(frozen=True, eq=False, kw_only=True)
class DirectionConstraint(CartesianConstraint):
    """Body axis of e1 (default z) expressed in e23, a unit vector (Eq. 3.9).

    Parameters
    ----------
    axis : sequence of 3 floats
        Body-fixed axis of e1; normalised on construction.
    """

    kind: ClassVar[str] = "direction"
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        # Type-specific fields first: the region dimension check may depend on them.
        try:
            a = np.asarray(self.axis, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValidationError("axis must be 3 numbers", where="axis") from None
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            raise ValidationError(f"axis must be 3 finite numbers, got {self.axis!r}", where="axis")
        norm = float(np.linalg.norm(a))
        if norm < 1e-9:
            raise ValidationError("axis must be non-zero", where="axis")
        object.__setattr__(self, "axis", tuple(float(x) for x in a / norm))
        super().__post_init__()

    def _operands(self, state: WorldState) -> tuple[NDArray[np.float64], ...]:
        return (
            state.frame_poses(self.e1),
            state.frame_poses(self.e3),
            np.asarray(self.axis, dtype=np.float64)[None, :],
        )

    @staticmethod
    def _f(*operands: NDArray[np.float64]) -> NDArray[np.float64]:
        return fn.f_direction(*operands)

    def inverse(self, r: ArrayLike, T_w_e2: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
        """World direction ``(n, 3)`` of e1's axis whose value is ``r / |r|`` (Eq. 3.20).

        Region samples need not be unit vectors; direction values are, so ``r`` is normalised.
        """
        return fn.inverse_direction(r, T_w_e3)

    def inverse_rotation(
        self,
        r: ArrayLike,
        T_w_e2: ArrayLike,
        T_w_e3: ArrayLike,
        twist: ArrayLike = 0.0,
    ) -> NDArray[np.float64]:
        """A world rotation ``R_w_e1`` ``(n, 3, 3)`` whose value is ``r / |r|`` (Eq. 3.20).

        The rotation about the axis is free; ``twist`` (rad, scalar or ``(n,)``) chooses it,
        measured from the shortest-arc rotation of the world-frame axis onto the direction.
        """
        d_w = self.inverse(r, T_w_e2, T_w_e3)
        return fn.rotation_aligning(self.axis, d_w, twist)

    def _specific_dict(self) -> dict[str, Any]:
        return {"axis": [float(x) for x in self.axis]}


@dataclass(frozen=True, eq=False, kw_only=True)
class _WrenchConstraint(CartesianConstraint):
    """A world vector measured at force frame e1, rotated into e23's orientation (Eq. 3.10).

    ``_measured`` names the :class:`WorldState` method that reads the vector.
    """

    _measured: ClassVar[str]

    def _operands(self, state: WorldState) -> tuple[NDArray[np.float64], ...]:
        return (getattr(state, self._measured)(self.e1), state.frame_poses(self.e3))

    @staticmethod
    def _f(*operands: NDArray[np.float64]) -> NDArray[np.float64]:
        return fn.f_vector(*operands)

    def inverse(self, r: ArrayLike, T_w_e2: ArrayLike, T_w_e3: ArrayLike) -> NDArray[np.float64]:
        """World vector ``(n, 3)`` at e1 whose value is ``r`` (``R_w_e3 r``)."""
        return fn.inverse_vector(r, T_w_e3)


@dataclass(frozen=True, eq=False, kw_only=True)
class ForceConstraint(_WrenchConstraint):
    """Force at force frame e1 (world vector, N) rotated into e23's orientation (Eq. 3.10)."""

    kind: ClassVar[str] = "force"
    _measured: ClassVar[str] = "force"


@dataclass(frozen=True, eq=False, kw_only=True)
class MomentConstraint(_WrenchConstraint):
    """Moment at force frame e1 (world vector, N m) rotated into e23's orientation (Eq. 3.10)."""

    kind: ClassVar[str] = "moment"
    _measured: ClassVar[str] = "moment"


# -- contact constraints (Eq. 3.21–3.22) ---------------------------------------------------------


@dataclass(frozen=True, eq=False, kw_only=True)
class _ContactConstraint(Constraint):
    """A field of the contact query of bodies (e1, e2), rotated into e2's orientation.

    ``_quantity`` names the :class:`~pbd.constraints.ContactQuery` field (world vectors).
    """

    _n_frames: ClassVar[tuple[int, int | None]] = (2, 2)
    _quantity: ClassVar[str]

    @property
    def value_dim(self) -> int:
        """Always 3."""
        return 3

    def value(self, state: WorldState) -> NDArray[np.float64]:
        """``R_w_e2^T`` times the world contact vector of (e1, e2), ``(n, 3)``."""
        q = state.contact(self.frames[0], self.frames[1])
        return fn.f_vector(getattr(q, self._quantity), state.frame_poses(self.frames[1]))


@dataclass(frozen=True, eq=False, kw_only=True)
class ContactDistanceConstraint(_ContactConstraint):
    """Distance vector from body e1 to body e2 in e2's orientation, m (Eq. 3.21).

    The value is ``R_w_e2^T d_con(e1, e2)``; NaN (no contact information) gives distance ∞.
    """

    kind: ClassVar[str] = "contact_distance"
    _quantity: ClassVar[str] = "distance"


@dataclass(frozen=True, eq=False, kw_only=True)
class ContactDirectionConstraint(_ContactConstraint):
    """Contact normal on body e2 in e2's orientation, unit vector (Eq. 3.22).

    The value is ``R_w_e2^T n_con(e1, e2)``; NaN (no contact information) gives distance ∞.
    """

    kind: ClassVar[str] = "contact_direction"
    _quantity: ClassVar[str] = "normal"


# -- configuration, temporal, collision, grasp quality -------------------------------------------


@dataclass(frozen=True, eq=False, kw_only=True)
class ConfigurationConstraint(Constraint):
    """Joint values of a robot or articulated object, identity function (§3.1.2).

    Parameters
    ----------
    joints : sequence of str
        Joint names, in the order of the region's coordinates; ``frames`` is ``[body]``.
    """

    kind: ClassVar[str] = "configuration"
    _n_frames: ClassVar[tuple[int, int | None]] = (1, 1)
    joints: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        # Type-specific fields first: the region dimension check may depend on them.
        if isinstance(self.joints, str) or not isinstance(self.joints, Sequence):
            raise ValidationError("joints must be a list of joint names", where="joints")
        joints = tuple(self.joints)
        if not joints:
            raise ValidationError("joints must name at least one joint", where="joints")
        for i, j in enumerate(joints):
            if not isinstance(j, str) or not j:
                raise ValidationError("joint names must be non-empty strings", where=f"joints[{i}]")
        if len(set(joints)) != len(joints):
            raise ValidationError("joint names must be unique", where="joints")
        object.__setattr__(self, "joints", joints)
        super().__post_init__()

    @property
    def value_dim(self) -> int:
        """Number of joints."""
        return len(self.joints)

    def value(self, state: WorldState) -> NDArray[np.float64]:
        """Joint values in the order of ``joints``, ``(n, len(joints))``."""
        return np.asarray(state.joint_values(self.joints), dtype=np.float64)

    def inverse(self, r: ArrayLike) -> NDArray[np.float64]:
        """The identity (§3.1.2): joint values ``(n, k)`` whose value is ``r``."""
        return np.asarray(r, dtype=np.float64).copy()

    def _specific_dict(self) -> dict[str, Any]:
        return {"joints": list(self.joints)}


@dataclass(frozen=True, eq=False, kw_only=True)
class TemporalConstraint(Constraint):
    """Interval on the time of a state, s, identity function (§3.1.2 "Temporal Constraints").

    A node's ``time`` and an arc's ``duration`` in a strategy graph; not a constraint dict.
    ``frames`` is empty.
    """

    kind: ClassVar[str] = "temporal"
    _n_frames: ClassVar[tuple[int, int | None]] = (0, 0)
    frames: tuple[str, ...] = ()

    @property
    def value_dim(self) -> int:
        """Always 1."""
        return 1

    def value(self, state: WorldState) -> NDArray[np.float64]:
        """``state.time`` as a column, ``(n, 1)``."""
        return np.asarray(state.time, dtype=np.float64)[:, None]

    @classmethod
    def from_interval(
        cls, id: str, interval: Sequence[float], *, where: str | None = None, **fields: Any
    ) -> TemporalConstraint:
        """Build from ``[lo, hi]`` (a node's ``time`` or an arc's ``duration``), seconds."""
        try:
            lo, hi = (float(x) for x in interval)
        except (TypeError, ValueError):
            raise ValidationError(
                f"time interval must be [lo, hi], got {interval!r}", where=where
            ) from None
        if not (np.isfinite(lo) and np.isfinite(hi)) or lo > hi:
            raise ValidationError(
                f"time interval needs finite lo <= hi, got {interval!r}", where=where
            )
        region = Hypercube([0.0], [lo], [hi])
        return cls(id=id, region=region, **fields)

    @property
    def interval(self) -> tuple[float, float]:
        """``(lo, hi)`` in seconds, for a hypercube region (the only kind a graph stores)."""
        d = self.region.to_dict()
        if d.get("type") != "hypercube":
            raise PbdError(f"temporal constraint '{self.id}' has a {d.get('type')} region")
        c = float(d["center"][0])
        return c + float(d["lower"][0]), c + float(d["upper"][0])


@dataclass(frozen=True, eq=False, kw_only=True)
class CollisionConstraint(Constraint):
    """Collision among bodies (§3.1.1): value ∞ where any pair collides, else 0; region [0, 0]."""

    kind: ClassVar[str] = "collision"
    _n_frames: ClassVar[tuple[int, int | None]] = (2, None)

    def __post_init__(self) -> None:
        super().__post_init__()
        if len(set(self.frames)) != len(self.frames):
            raise ValidationError("collision bodies must be distinct", where="frames")

    @property
    def value_dim(self) -> int:
        """Always 1."""
        return 1

    def value(self, state: WorldState) -> NDArray[np.float64]:
        """``(n, 1)``: ∞ where a pair of ``frames`` collides, 0 otherwise."""
        hit = np.asarray(state.collision(self.frames), dtype=bool)
        return np.where(hit, np.inf, 0.0)[:, None]


@dataclass(frozen=True, eq=False, kw_only=True)
class GraspQualityConstraint(Constraint):
    """Grasp quality of ``hand`` on the object ``frames[0]`` (§3.1.2 "Additional Constraints").

    Parameters
    ----------
    hand : str
        Hand name (e.g. ``right``).
    """

    kind: ClassVar[str] = "grasp_quality"
    _n_frames: ClassVar[tuple[int, int | None]] = (1, 1)
    hand: str = ""

    def __post_init__(self) -> None:
        # Type-specific fields first: the region dimension check may depend on them.
        if not isinstance(self.hand, str) or not self.hand:
            raise ValidationError("hand must be a non-empty string", where="hand")
        super().__post_init__()

    @property
    def value_dim(self) -> int:
        """Always 1."""
        return 1

    def value(self, state: WorldState) -> NDArray[np.float64]:
        """Grasp quality ``(n, 1)``."""
        return np.asarray(state.grasp_quality(self.frames[0], self.hand), dtype=np.float64)[:, None]

    def _specific_dict(self) -> dict[str, Any]:
        return {"hand": self.hand}


# -- registry and dict I/O -----------------------------------------------------------------------

CONSTRAINT_CLASSES: Mapping[str, type[Constraint]] = {
    c.kind: c
    for c in (
        PositionConstraint,
        OrientationConstraint,
        DirectionConstraint,
        ForceConstraint,
        MomentConstraint,
        ContactDistanceConstraint,
        ContactDirectionConstraint,
        ConfigurationConstraint,
        CollisionConstraint,
        GraspQualityConstraint,
    )
}
"""Constraint dict ``type`` -> class (the explicit registry; temporal is not a dict type)."""

CONSTRAINT_TYPES: tuple[str, ...] = tuple(CONSTRAINT_CLASSES)
"""The ``type`` values of strategy-graph constraint dicts."""

CARTESIAN_TYPES: tuple[str, ...] = ("position", "orientation", "direction", "force", "moment")

# Type-specific keys: name -> required?
_SPECIFIC_KEYS: dict[str, dict[str, bool]] = {
    "direction": {"axis": False},
    "configuration": {"joints": True},
    "grasp_quality": {"hand": True},
}


def constraint_from_dict(d: Any, where: str | None = None) -> Constraint:
    """Build a constraint from its strategy-graph dict.

    Parameters
    ----------
    d : mapping
        ``{id, type, frames, region, active, keep, origin, ...type-specific}``.
    where : str, optional
        YAML path of ``d`` (e.g. ``nodes[1].constraints[3]``), prefixed to error places.

    Raises
    ------
    ValidationError
        Naming the YAML path of the offending key (``<where>.frames``, ``<where>.region``, ...).
    """
    if not isinstance(d, Mapping):
        raise ValidationError(
            f"a constraint must be a mapping, got {type(d).__name__}", where=where
        )
    kind = d.get("type")
    if kind not in CONSTRAINT_CLASSES:
        raise ValidationError(
            f"unknown constraint type {kind!r} (expected one of {', '.join(CONSTRAINT_TYPES)})",
            where=_join(where, "type"),
        )
    specific = _SPECIFIC_KEYS.get(kind, {})
    allowed = (*_COMMON_KEYS, *specific)
    for key in d:
        if key not in allowed:
            raise ValidationError(
                f"unknown key {key!r} in a {kind} constraint (allowed: {', '.join(allowed)})",
                where=_join(where, str(key)),
            )
    for key in ("id", "frames", "region", *(k for k, req in specific.items() if req)):
        if key not in d:
            raise ValidationError(f"a {kind} constraint needs '{key}'", where=where)

    rd = d["region"]
    region_path = _join(where, "region") or "region"
    if not isinstance(rd, Mapping):
        raise ValidationError("region must be a mapping", where=region_path)
    # Region errors already name their full path (e.g. `<where>.region.radius`).
    region = region_from_dict(rd, path=region_path)

    kwargs: dict[str, Any] = {
        "id": d["id"],
        "frames": d["frames"],
        "region": region,
        "active": d.get("active", True),
        "keep": d.get("keep", False),
        "origin": d.get("origin", "learned"),
    }
    for key in specific:
        if key in d:
            kwargs[key] = d[key]
    if isinstance(kwargs["frames"], str) or not isinstance(kwargs["frames"], Sequence):
        raise ValidationError("frames must be a list of frame ids", where=_join(where, "frames"))
    try:
        return CONSTRAINT_CLASSES[kind](**kwargs)
    except ValidationError as exc:
        raise ValidationError(exc.message, where=_join(where, exc.where)) from None
