"""A conjunction of constraints evaluated together (thesis §3.1.1: the manifold ``∩ M(τ_i)``).

:class:`ConstraintSet` evaluates its constraints over n states at once. Queries go through a
:class:`~pbd.constraints.CachedWorldState`, so constraints sharing frames share pose lookups, and
constraints of one cartesian type are evaluated in one stacked call (``group_values``).
The set evaluates every constraint it holds, active or not; use :meth:`ConstraintSet.active_only`
to restrict it to the active ones.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pbd._errors import ValidationError
from pbd.constraints._state import CachedWorldState, WorldState
from pbd.constraints._types import CONSTRAINT_CLASSES, Constraint, constraint_from_dict


@dataclass(frozen=True, eq=False)
class ConstraintSet:
    """An immutable tuple of constraints with unique ids.

    Parameters
    ----------
    constraints : sequence of Constraint
    """

    constraints: tuple[Constraint, ...] = ()

    def __post_init__(self) -> None:
        cs = tuple(self.constraints)
        seen: set[str] = set()
        for i, c in enumerate(cs):
            if not isinstance(c, Constraint):
                raise TypeError(f"constraints[{i}] is a {type(c).__name__}, not a Constraint")
            if c.id in seen:
                raise ValidationError(f"duplicate constraint id {c.id!r}", where=f"[{i}].id")
            seen.add(c.id)
        object.__setattr__(self, "constraints", cs)

    def __len__(self) -> int:
        return len(self.constraints)

    def __iter__(self) -> Iterator[Constraint]:
        return iter(self.constraints)

    def __getitem__(self, i: int) -> Constraint:
        return self.constraints[i]

    @property
    def ids(self) -> tuple[str, ...]:
        """Constraint ids, in column order of :meth:`distance`."""
        return tuple(c.id for c in self.constraints)

    def by_id(self, constraint_id: str) -> Constraint:
        """The constraint with this id (``KeyError`` if absent)."""
        for c in self.constraints:
            if c.id == constraint_id:
                return c
        raise KeyError(constraint_id)

    def active_only(self) -> ConstraintSet:
        """The subset of active constraints."""
        return ConstraintSet(tuple(c for c in self.constraints if c.active))

    def values(self, state: WorldState) -> list[NDArray[np.float64]]:
        """Constraint values, one ``(n, k_j)`` array per constraint, grouped by type."""
        cached = state if isinstance(state, CachedWorldState) else CachedWorldState(state)
        groups: dict[type[Constraint], list[int]] = {}
        for j, c in enumerate(self.constraints):
            groups.setdefault(type(c), []).append(j)
        out: list[NDArray[np.float64]] = [np.empty((0, 0))] * len(self.constraints)
        for cls, idx in groups.items():
            vals = cls.group_values([self.constraints[j] for j in idx], cached)
            for j, v in zip(idx, vals, strict=True):
                out[j] = v
        return out

    def distance(self, state: WorldState, **region_kw: Any) -> NDArray[np.float64]:
        """Constraint distances (Eq. 3.1), ``(n, m)`` for m constraints; ∞ for non-finite values."""
        vals = self.values(state)
        cols = [c.distance_of_values(v, **region_kw) for c, v in zip(self, vals, strict=True)]
        return np.stack(cols, axis=1) if cols else np.zeros((state.n, 0))

    def violations(
        self, state: WorldState, tol: float = 0.0, **region_kw: Any
    ) -> NDArray[np.bool_]:
        """``(n, m)`` bool: True where constraint j is violated in state i (beyond ``tol``)."""
        vals = self.values(state)
        cols = [~c.contains_values(v, tol, **region_kw) for c, v in zip(self, vals, strict=True)]
        return np.stack(cols, axis=1) if cols else np.zeros((state.n, 0), dtype=bool)

    def satisfied(self, state: WorldState, tol: float = 0.0, **region_kw: Any) -> NDArray[np.bool_]:
        """``(n,)`` bool: True where every constraint of the set is obeyed (within ``tol``)."""
        return ~np.any(self.violations(state, tol, **region_kw), axis=1)

    def violated_ids(
        self, state: WorldState, tol: float = 0.0, **region_kw: Any
    ) -> list[tuple[str, ...]]:
        """For each state, the ids of the violated constraints."""
        v = self.violations(state, tol, **region_kw)
        ids = np.asarray(self.ids, dtype=object)
        return [tuple(ids[row]) for row in v]

    def to_dicts(self) -> list[dict[str, Any]]:
        """Strategy-graph constraint dicts (temporal constraints have no dict form and raise)."""
        out = []
        for i, c in enumerate(self.constraints):
            if c.kind not in CONSTRAINT_CLASSES:
                raise ValidationError(
                    f"a {c.kind} constraint is stored as a node time / arc duration, not a dict",
                    where=f"[{i}]",
                )
            out.append(c.to_dict())
        return out

    @classmethod
    def from_dicts(cls, items: Sequence[Any], where: str | None = None) -> ConstraintSet:
        """Build from a list of constraint dicts; errors name ``<where>[i]...``."""
        if isinstance(items, str | bytes) or not isinstance(items, Sequence):
            raise ValidationError("constraints must be a list", where=where)
        cs = tuple(
            constraint_from_dict(d, where=f"{where or ''}[{i}]") for i, d in enumerate(items)
        )
        try:
            return cls(cs)
        except ValidationError as exc:
            raise ValidationError(exc.message, where=f"{where or ''}{exc.where or ''}") from None
