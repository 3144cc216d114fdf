"""Constraints on the observable world state (thesis §3.1.1–3.1.2, Eq. 3.1–3.22).

A constraint ``(e_1, ..., e_m, f, R)`` holds when its constraint function ``f`` maps the world
state into its region ``R`` (Definition 1); its distance is the region distance of that value
(Extension 1, Eq. 3.1), and cartesian constraints invert ``f`` to turn region samples into poses
(Extension 2, Eq. 3.11, 3.18–3.20).

* :class:`WorldState` — what constraints read, batched over n states; :class:`ArrayWorldState`
  implements it over dicts of arrays, :class:`CachedWorldState` memoises any implementation.
* Constraint types — position, orientation (SORA), direction, force, moment (Eq. 3.7–3.10, relative
  to e23 = position of e2, orientation of e3), contact distance/direction (Eq. 3.21–3.22),
  configuration, temporal, collision, grasp quality. ``CONSTRAINT_CLASSES`` maps dict ``type`` to
  class; :func:`constraint_from_dict` / ``Constraint.to_dict`` use the strategy-graph dict format.
* :class:`ConstraintSet` — a conjunction evaluated with shared lookups, ``(n, m)`` distances.
"""

from pbd.constraints._functions import (
    f_direction,
    f_orientation,
    f_position,
    f_vector,
    inverse_direction,
    inverse_orientation,
    inverse_position,
    inverse_vector,
    rotation_aligning,
)
from pbd.constraints._set import ConstraintSet
from pbd.constraints._state import ArrayWorldState, CachedWorldState, ContactQuery, WorldState
from pbd.constraints._types import (
    CARTESIAN_TYPES,
    CONSTRAINT_CLASSES,
    CONSTRAINT_TYPES,
    ORIGINS,
    STACK_MAX_STATES,
    CartesianConstraint,
    CollisionConstraint,
    ConfigurationConstraint,
    Constraint,
    ContactDirectionConstraint,
    ContactDistanceConstraint,
    DirectionConstraint,
    ForceConstraint,
    GraspQualityConstraint,
    MomentConstraint,
    OrientationConstraint,
    PositionConstraint,
    TemporalConstraint,
    constraint_from_dict,
)

__all__ = [
    "CARTESIAN_TYPES",
    "CONSTRAINT_CLASSES",
    "CONSTRAINT_TYPES",
    "ORIGINS",
    "STACK_MAX_STATES",
    "ArrayWorldState",
    "CachedWorldState",
    "CartesianConstraint",
    "CollisionConstraint",
    "ConfigurationConstraint",
    "Constraint",
    "ConstraintSet",
    "ContactDirectionConstraint",
    "ContactDistanceConstraint",
    "ContactQuery",
    "DirectionConstraint",
    "ForceConstraint",
    "GraspQualityConstraint",
    "MomentConstraint",
    "OrientationConstraint",
    "PositionConstraint",
    "TemporalConstraint",
    "WorldState",
    "constraint_from_dict",
    "f_direction",
    "f_orientation",
    "f_position",
    "f_vector",
    "inverse_direction",
    "inverse_orientation",
    "inverse_position",
    "inverse_vector",
    "rotation_aligning",
]
