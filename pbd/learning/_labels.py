"""Segment labels of constraint sets 1 and 2 (thesis §4.2.3, Fig. 4.10, Eq. 4.2–4.3).

For each manipulator j and segment ``(t_i^min, t_{i+1}^max)`` the label follows from a predicate
at the segment's first and last time point:

* constraint set 1 (Pick–Transport–Place tasks), Eq. 4.2:
  ``g_j(t) = grasp classified(t) ∧ min_k d(hand_j, object_k)(t) <= δ_Contact``; Fig. 4.10a:
  ``(-, +)`` Pick, ``(+, -)`` Place, ``(+, +)`` Transport, ``(-, -)`` Free;
* constraint set 2 (fingertip manipulation), Eq. 4.3: ``g'_j(t) = min_k d <= δ_Contact``;
  Fig. 4.10b: ``(-, -)`` Free, otherwise Constrained.

Choices where the thesis is silent:

* δ_Contact = 1 cm (DESIGN §11: "not given: choose ≈ 1 cm"): twice the 5 mm contact threshold of
  §4.1.2, so a finger resting on an object counts despite tracking noise, while a hand hovering
  a few centimetres above it does not.
* "A grasp was classified" means the grasp classifier's label is not one of the free-hand
  classes :data:`pbd.learning.NON_GRASP_CLASSES` (``open``, ``relaxed``).
* The distance is the least signed distance between any link of the hand model with geometry
  (palm box and phalanges; the thesis says "a finger", the palm touching an object counts too)
  and any scene object, at the clock step nearest to the time point.
* Without a data glove there is neither a grasp class nor finger geometry: the predicate is the
  proximity of the palm box (rigid in the tracked wrist frame) alone, for both sets.
* Across demonstrations each predicate value is a majority vote (ties count as true); the
  *grasped object* of a hand (the object the Pick ends on, or the Transport/Place starts with)
  is the object nearest to the hand at that time point, by majority over the demonstrations.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from pbd.learning._grasp_classifier import NON_GRASP_CLASSES

__all__ = [
    "DELTA_CONTACT",
    "SET1_LABELS",
    "SET2_LABELS",
    "HandObservation",
    "SegmentLabel",
    "label_from_predicates",
    "vote_label",
]

#: δ_Contact of Eq. 4.2–4.3, m.
DELTA_CONTACT = 0.01

#: Fig. 4.10a: (g(t_i^min), g(t_{i+1}^max)) -> label.
SET1_LABELS: Mapping[tuple[bool, bool], str] = {
    (False, True): "Pick",
    (True, False): "Place",
    (True, True): "Transport",
    (False, False): "Free",
}

#: Fig. 4.10b.
SET2_LABELS: Mapping[tuple[bool, bool], str] = {
    (False, True): "Constrained",
    (True, False): "Constrained",
    (True, True): "Constrained",
    (False, False): "Free",
}


@dataclass(frozen=True)
class HandObservation:
    """What one demonstration shows of one hand at one time point.

    Attributes
    ----------
    distances : mapping of str to float
        Least distance (m) of the hand to each scene object.
    grasp_class : str or None
        Grasp class at that step (None without a data glove).
    """

    distances: Mapping[str, float]
    grasp_class: str | None

    @property
    def nearest(self) -> str | None:
        """The nearest object (None if there are no objects)."""
        if not self.distances:
            return None
        return min(sorted(self.distances), key=lambda k: self.distances[k])

    def close(self, delta_contact: float) -> bool:
        """``min_k d_k <= δ_Contact``."""
        return bool(self.distances) and min(self.distances.values()) <= delta_contact

    def predicate(self, constraint_set: int, delta_contact: float) -> bool:
        """g_j (Eq. 4.2) for set 1, g'_j (Eq. 4.3) for set 2."""
        near = self.close(delta_contact)
        if constraint_set == 2 or self.grasp_class is None:
            return near
        return near and self.grasp_class not in NON_GRASP_CLASSES


def label_from_predicates(constraint_set: int, first: bool, last: bool) -> str:
    """The label of Fig. 4.10 for the predicate values at the first and last time point."""
    table = SET1_LABELS if constraint_set == 1 else SET2_LABELS
    return table[(bool(first), bool(last))]


@dataclass(frozen=True)
class SegmentLabel:
    """The label of one hand on one segment, with the evidence.

    Attributes
    ----------
    label : str
    grasped : str or None
        Set 1: the object picked (at the end of a Pick) or carried (at the start of a Transport
        or Place); None for Free and for set 2.
    votes : tuple of (bool, bool)
        Per demonstration, the predicate at the first and the last time point.
    grasp_class_end : str or None
        Majority grasp class at the last time point (the preshape of a Free / Place goal).
    """

    label: str
    grasped: str | None
    votes: tuple[tuple[bool, bool], ...]
    grasp_class_end: str | None


def _majority(values: Sequence[bool]) -> bool:
    return 2 * sum(values) >= len(values)


def vote_label(
    first: Sequence[HandObservation],
    last: Sequence[HandObservation],
    constraint_set: int,
    delta_contact: float = DELTA_CONTACT,
) -> SegmentLabel:
    """The label of one hand on one segment from all demonstrations (majority vote).

    Parameters
    ----------
    first, last : sequence of HandObservation
        Per demonstration, at ``t_i^min`` and ``t_{i+1}^max``.
    constraint_set : {1, 2}
    delta_contact : float
        δ_Contact, m.
    """
    if constraint_set not in (1, 2):
        raise ValueError(f"constraint_set must be 1 or 2, got {constraint_set!r}")
    if len(first) != len(last) or not first:
        raise ValueError("need one observation per demonstration at both time points")
    votes = tuple(
        (a.predicate(constraint_set, delta_contact), b.predicate(constraint_set, delta_contact))
        for a, b in zip(first, last, strict=True)
    )
    g0 = _majority([v[0] for v in votes])
    g1 = _majority([v[1] for v in votes])
    label = label_from_predicates(constraint_set, g0, g1)
    grasped = None
    if label in ("Transport", "Place"):
        grasped = _vote([o.nearest for o in first])
    elif label == "Pick":
        grasped = _vote([o.nearest for o in last])
    classes = [o.grasp_class for o in last if o.grasp_class is not None]
    return SegmentLabel(label, grasped, votes, _vote(classes) if classes else None)


def _vote(items: Sequence[str | None]) -> str | None:
    items = [x for x in items if x is not None]
    if not items:
        return None
    counts = Counter(items)
    best = max(counts.values())
    return sorted(k for k, v in counts.items() if v == best)[0]
