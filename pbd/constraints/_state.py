"""The observable outputs θ a constraint reads (thesis §3.1.1, Fig. 3.3), batched over n states.

A constraint function ``f(e_1, ..., e_m, θ)`` (Definition 1) never sees a simulator: it reads frame
poses, joint values, forces and moments, contact queries, collision flags, grasp qualities and the
time from a :class:`WorldState`. Every query answers for ``n`` states at once, so learning can
evaluate a whole demonstration and the planner a batch of configurations in one call.

:class:`ArrayWorldState` is the plain implementation over dicts of arrays (recorded demonstrations,
tests). :class:`CachedWorldState` wraps any state and memoises its queries, so a set of constraints
that share frames looks each pose up once.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import combinations
from types import MappingProxyType
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.spatial import check_transform


@dataclass(frozen=True, eq=False)
class ContactQuery:
    """Result of a proximity query between two bodies e1, e2 (Eq. 3.21–3.22), for n states.

    Parameters
    ----------
    distance : ndarray, shape (n, 3)
        Distance vector from the closest point on e1 to the closest point on e2, world frame, m.
        NaN rows where no contact information is available.
    normal : ndarray, shape (n, 3)
        Unit contact normal on the surface of e2 at its closest point, world frame. NaN rows where
        no contact information is available.
    """

    distance: NDArray[np.float64]
    normal: NDArray[np.float64]

    def __post_init__(self) -> None:
        d = np.asarray(self.distance, dtype=np.float64)
        nrm = np.asarray(self.normal, dtype=np.float64)
        if d.ndim != 2 or d.shape[1] != 3 or nrm.shape != d.shape:
            raise ValueError(
                f"contact distance and normal must both have shape (n, 3), got {d.shape} and "
                f"{nrm.shape}"
            )
        object.__setattr__(self, "distance", d)
        object.__setattr__(self, "normal", nrm)

    @property
    def n(self) -> int:
        """Number of states."""
        return int(self.distance.shape[0])


@runtime_checkable
class WorldState(Protocol):
    """What constraints may ask of the world, for ``n`` states at once (§3.1.1, the outputs θ).

    Implementations raise :class:`~pbd.PbdError` naming the missing item when asked for something
    they do not have.
    """

    @property
    def n(self) -> int:
        """Number of states."""
        ...

    @property
    def time(self) -> NDArray[np.float64]:
        """Time of each state, s, shape ``(n,)``."""
        ...

    def frame_poses(self, frame_id: str) -> NDArray[np.float64]:
        """World poses ``T_w_frame`` of a frame, shape ``(n, 4, 4)``."""
        ...

    def joint_values(self, names: Sequence[str]) -> NDArray[np.float64]:
        """Joint values (rad or m) in the order of ``names``, shape ``(n, len(names))``."""
        ...

    def force(self, frame_id: str) -> NDArray[np.float64]:
        """World-frame force vector acting at a force frame, N, shape ``(n, 3)``."""
        ...

    def moment(self, frame_id: str) -> NDArray[np.float64]:
        """World-frame moment vector acting at a force frame, N m, shape ``(n, 3)``."""
        ...

    def contact(self, body1: str, body2: str) -> ContactQuery:
        """Proximity query from ``body1`` (e1) to ``body2`` (e2), see :class:`ContactQuery`."""
        ...

    def collision(self, bodies: Sequence[str]) -> NDArray[np.bool_]:
        """True where any pair of ``bodies`` collides, shape ``(n,)``."""
        ...

    def grasp_quality(self, object_id: str, hand: str) -> NDArray[np.float64]:
        """Grasp quality of ``hand`` on ``object_id``, shape ``(n,)``."""
        ...


def _pair(a: str, b: str) -> tuple[str, str]:
    # Collision is symmetric: store and look up unordered pairs in one canonical order.
    return (a, b) if a <= b else (b, a)


def _freeze(d: dict[Any, Any]) -> Mapping[Any, Any]:
    return MappingProxyType(d)


def _readonly(x: ArrayLike, dtype: Any) -> NDArray[Any]:
    # A private read-only copy: the state is a record and must not change under its users.
    a = np.array(x, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class ArrayWorldState:
    """A :class:`WorldState` over dicts of arrays (a recorded demonstration, a test batch).

    Every array is copied to a read-only float64 array (collisions to bool) and checked against
    ``n``. Missing entries raise :class:`~pbd.PbdError` naming the frame, joint, body pair or hand.

    Parameters
    ----------
    poses : mapping str -> array, shape (n, 4, 4) or (4, 4)
        World poses ``T_w_frame``; a single ``(4, 4)`` pose is a static frame, broadcast to n.
    joints : mapping str -> array, shape (n,)
        Joint values by joint name, rad or m.
    forces, moments : mapping str -> array, shape (n, 3)
        World-frame force (N) and moment (N m) vectors by force-frame id.
    contacts : mapping (str, str) -> ContactQuery
        Proximity queries by ordered body pair (e1, e2); direction matters (Eq. 3.21).
    collisions : mapping (str, str) -> array, shape (n,)
        Collision flags by unordered body pair.
    grasp_qualities : mapping (str, str) -> array, shape (n,)
        Grasp quality by (object, hand).
    times : array, shape (n,), optional
        Time of each state, s.
    n : int, optional
        Number of states; inferred from the arrays when omitted.
    """

    poses: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    joints: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    forces: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    moments: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    contacts: Mapping[tuple[str, str], ContactQuery] = field(default_factory=dict)
    collisions: Mapping[tuple[str, str], NDArray[np.bool_]] = field(default_factory=dict)
    grasp_qualities: Mapping[tuple[str, str], NDArray[np.float64]] = field(default_factory=dict)
    times: NDArray[np.float64] | None = None
    n: int | None = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        sizes: list[tuple[int, str]] = []

        def arr(x: ArrayLike, tail: tuple[int, ...], what: str, dtype: Any = np.float64):
            a = _readonly(x, dtype)
            if a.ndim != 1 + len(tail) or a.shape[1:] != tail:
                want = "(n" + "".join(f", {t}" for t in tail) + ")"
                raise ValueError(f"{what} must have shape {want}, got {a.shape}")
            sizes.append((a.shape[0], what))
            return a

        poses: dict[str, NDArray[np.float64]] = {}
        for k, v in self.poses.items():
            a = _readonly(v, np.float64)
            if a.shape == (4, 4):
                poses[k] = a
            else:
                poses[k] = arr(a, (4, 4), f"pose of frame '{k}'")
            # Validated once here so constraint functions can skip per-call rotation checks.
            check_transform(a, name=f"pose of frame '{k}'", tol=1e-6)
        joints = {k: arr(v, (), f"joint '{k}'") for k, v in self.joints.items()}
        forces = {k: arr(v, (3,), f"force at '{k}'") for k, v in self.forces.items()}
        moments = {k: arr(v, (3,), f"moment at '{k}'") for k, v in self.moments.items()}
        contacts: dict[tuple[str, str], ContactQuery] = {}
        for (a, b), q in self.contacts.items():
            if not isinstance(q, ContactQuery):
                raise TypeError(f"contact ({a!r}, {b!r}) must be a ContactQuery")
            contacts[(a, b)] = q
            sizes.append((q.n, f"contact ({a}, {b})"))
        collisions = {
            _pair(a, b): arr(v, (), f"collision ({a}, {b})", dtype=bool)
            for (a, b), v in self.collisions.items()
        }
        quals = {
            (o, h): arr(v, (), f"grasp quality ({o}, {h})")
            for (o, h), v in self.grasp_qualities.items()
        }
        times = None if self.times is None else arr(self.times, (), "times")

        n = self.n
        for size, what in sizes:
            if n is None:
                n = size
            elif size != n:
                raise ValueError(f"{what} has {size} states, expected {n}")
        if n is None:
            raise ValueError("cannot infer the number of states: pass n or at least one array")
        object.__setattr__(self, "n", int(n))
        object.__setattr__(self, "poses", _freeze(poses))
        object.__setattr__(self, "joints", _freeze(joints))
        object.__setattr__(self, "forces", _freeze(forces))
        object.__setattr__(self, "moments", _freeze(moments))
        object.__setattr__(self, "contacts", _freeze(contacts))
        object.__setattr__(self, "collisions", _freeze(collisions))
        object.__setattr__(self, "grasp_qualities", _freeze(quals))
        object.__setattr__(self, "times", times)

    def subset(self, idx: ArrayLike) -> ArrayWorldState:
        """The states at indices ``idx`` (rows of this already validated state).

        Skips the validation of the constructor: every array is a read-only row selection of
        an array checked when this state was built (deduction takes thousands of windows).

        Parameters
        ----------
        idx : array of int, shape (m,)
        """
        ix = np.asarray(idx, dtype=np.int64)
        if ix.ndim != 1:
            raise ValueError(f"idx must have shape (m,), got {ix.shape}")

        def rows(a: NDArray[Any]) -> NDArray[Any]:
            r = a[ix]
            r.setflags(write=False)
            return r

        def take(d: Mapping[Any, NDArray[Any]]) -> Mapping[Any, NDArray[Any]]:
            return _freeze(
                {k: v if v.ndim == 2 and v.shape == (4, 4) else rows(v) for k, v in d.items()}
            )

        out = object.__new__(ArrayWorldState)
        for name, value in (
            ("n", int(ix.size)),
            ("poses", take(self.poses)),
            ("joints", _freeze({k: rows(v) for k, v in self.joints.items()})),
            ("forces", _freeze({k: rows(v) for k, v in self.forces.items()})),
            ("moments", _freeze({k: rows(v) for k, v in self.moments.items()})),
            (
                "contacts",
                _freeze(
                    {
                        k: ContactQuery(rows(q.distance), rows(q.normal))
                        for k, q in self.contacts.items()
                    }
                ),
            ),
            ("collisions", _freeze({k: rows(v) for k, v in self.collisions.items()})),
            ("grasp_qualities", _freeze({k: rows(v) for k, v in self.grasp_qualities.items()})),
            ("times", None if self.times is None else rows(self.times)),
        ):
            object.__setattr__(out, name, value)
        return out

    @property
    def time(self) -> NDArray[np.float64]:
        """Time of each state, s, ``(n,)``."""
        if self.times is None:
            raise PbdError("world state has no time")
        return self.times

    def frame_poses(self, frame_id: str) -> NDArray[np.float64]:
        """World poses ``T_w_frame``, ``(n, 4, 4)``."""
        try:
            T = self.poses[frame_id]
        except KeyError:
            raise PbdError(f"world state has no pose for frame '{frame_id}'") from None
        if T.ndim == 2:
            return np.broadcast_to(T, (self.n, 4, 4))
        return T

    def joint_values(self, names: Sequence[str]) -> NDArray[np.float64]:
        """Joint values in the order of ``names``, ``(n, len(names))``."""
        missing = [j for j in names if j not in self.joints]
        if missing:
            raise PbdError(f"world state has no value for joint(s) {', '.join(missing)}")
        if not names:
            return np.zeros((self.n, 0))
        return np.stack([self.joints[j] for j in names], axis=1)

    def force(self, frame_id: str) -> NDArray[np.float64]:
        """World-frame force vector at a force frame, N, ``(n, 3)``."""
        try:
            return self.forces[frame_id]
        except KeyError:
            raise PbdError(f"world state has no force at frame '{frame_id}'") from None

    def moment(self, frame_id: str) -> NDArray[np.float64]:
        """World-frame moment vector at a force frame, N m, ``(n, 3)``."""
        try:
            return self.moments[frame_id]
        except KeyError:
            raise PbdError(f"world state has no moment at frame '{frame_id}'") from None

    def contact(self, body1: str, body2: str) -> ContactQuery:
        """Proximity query from ``body1`` to ``body2`` (ordered pair)."""
        try:
            return self.contacts[(body1, body2)]
        except KeyError:
            hint = (
                f" (only ({body2}, {body1}); contact queries are directional)"
                if (body2, body1) in self.contacts
                else ""
            )
            raise PbdError(
                f"world state has no contact information for ({body1}, {body2}){hint}"
            ) from None

    def collision(self, bodies: Sequence[str]) -> NDArray[np.bool_]:
        """True where any pair of ``bodies`` collides, ``(n,)``."""
        out = np.zeros(self.n, dtype=bool)
        for a, b in combinations(bodies, 2):
            key = _pair(a, b)
            if key not in self.collisions:
                raise PbdError(f"world state has no collision information for ({a}, {b})")
            out |= self.collisions[key]
        return out

    def grasp_quality(self, object_id: str, hand: str) -> NDArray[np.float64]:
        """Grasp quality of ``hand`` on ``object_id``, ``(n,)``."""
        try:
            return self.grasp_qualities[(object_id, hand)]
        except KeyError:
            raise PbdError(
                f"world state has no grasp quality for object '{object_id}' and hand '{hand}'"
            ) from None


class CachedWorldState:
    """Memoising wrapper around a :class:`WorldState` (one lookup per frame, joint set, pair).

    Use it for one evaluation pass over many constraints; it assumes the wrapped state does not
    change while the wrapper lives.
    """

    def __init__(self, state: WorldState):
        self._state = state
        self._cache: dict[tuple[Any, ...], Any] = {}

    def _get(self, key: tuple[Any, ...], fn: Any, *args: Any) -> Any:
        if key not in self._cache:
            self._cache[key] = fn(*args)
        return self._cache[key]

    @property
    def n(self) -> int:
        """Number of states."""
        return self._state.n

    @property
    def time(self) -> NDArray[np.float64]:
        """Time of each state, ``(n,)``."""
        return self._get(("time",), lambda: self._state.time)

    def frame_poses(self, frame_id: str) -> NDArray[np.float64]:
        """World poses ``(n, 4, 4)``."""
        return self._get(("pose", frame_id), self._state.frame_poses, frame_id)

    def joint_values(self, names: Sequence[str]) -> NDArray[np.float64]:
        """Joint values ``(n, len(names))``."""
        names = tuple(names)
        return self._get(("joints", names), self._state.joint_values, names)

    def force(self, frame_id: str) -> NDArray[np.float64]:
        """Force ``(n, 3)``."""
        return self._get(("force", frame_id), self._state.force, frame_id)

    def moment(self, frame_id: str) -> NDArray[np.float64]:
        """Moment ``(n, 3)``."""
        return self._get(("moment", frame_id), self._state.moment, frame_id)

    def contact(self, body1: str, body2: str) -> ContactQuery:
        """Proximity query (ordered pair)."""
        return self._get(("contact", body1, body2), self._state.contact, body1, body2)

    def collision(self, bodies: Sequence[str]) -> NDArray[np.bool_]:
        """Collision flags ``(n,)``."""
        bodies = tuple(bodies)
        return self._get(("collision", bodies), self._state.collision, bodies)

    def grasp_quality(self, object_id: str, hand: str) -> NDArray[np.float64]:
        """Grasp quality ``(n,)``."""
        return self._get(("quality", object_id, hand), self._state.grasp_quality, object_id, hand)
