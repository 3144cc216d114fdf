"""Contact pairs between bodies: the artificial contact measurements of §4.1.2.

The thesis runs a proximity query (PQP) on the 3D models of the hand and the objects at every
time step and records a contact pair ``(o1, p1, n1, o2, p2, n2, Δx)`` whenever the two bodies are
closer than Δx < 5 mm, the worst-case localisation error of its sensors (§4.1.2, DESIGN.md §4.2,
§11). Here the query is the signed distance of :class:`~pbd.world.CollisionWorld`: a broad phase
on AABBs grown by the threshold, then one signed-distance query per candidate body pair.

One contact is reported per body pair (the closest pair of their shapes). Penetrating pairs are
reported too, with negative ``dx``; they arise from tracking noise in demonstrations and from
the bisection tolerance of :func:`~pbd.world.close_hand`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.world._collision import CollisionWorld

__all__ = ["CONTACT_THRESHOLD", "Contact", "contacts_over_time", "find_contacts"]

CONTACT_THRESHOLD = 0.005
"""Δx of §4.1.2 (5 mm), in metres."""


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact pair (§4.1.2).

    Attributes
    ----------
    o1, o2 : str
        Body names.
    p1, p2 : ndarray, shape (3,)
        Closest (or, when penetrating, deepest) points on the surfaces of ``o1`` and ``o2``, world
        frame, metres.
    n1, n2 : ndarray, shape (3,)
        Unit outward surface normals of ``o1`` at ``p1`` and of ``o2`` at ``p2`` (``n2 = -n1``);
        ``n1`` points from ``o1`` towards ``o2``.
    dx : float
        Separation in metres; negative when penetrating.
    """

    o1: str
    p1: NDArray[np.float64]
    n1: NDArray[np.float64]
    o2: str
    p2: NDArray[np.float64]
    n2: NDArray[np.float64]
    dx: float

    def swapped(self) -> Contact:
        """The same contact seen from ``o2``."""
        return Contact(self.o2, self.p2, self.n2, self.o1, self.p1, self.n1, self.dx)

    def on(self, body: str) -> Contact:
        """The contact oriented so that ``o1 == body``."""
        if body == self.o1:
            return self
        if body == self.o2:
            return self.swapped()
        raise ValueError(f"contact between {self.o1!r} and {self.o2!r} does not involve {body!r}")


def find_contacts(
    world: CollisionWorld,
    pairs: Iterable[tuple[str, str]] | None = None,
    threshold: float = CONTACT_THRESHOLD,
) -> list[Contact]:
    """All body pairs closer than ``threshold`` (Δx < 5 mm by default, §4.1.2).

    Parameters
    ----------
    world : CollisionWorld
        Bodies at their current poses; allowed-collision pairs are skipped (so a held object
        is not in contact with the link it is attached to unless that pair is disallowed).
    pairs : iterable of (str, str), optional
        Body pairs to test, in this orientation (``o1``, ``o2``); default all pairs, ordered as
        the bodies were added.
    threshold : float
        Δx in metres; pairs with ``dx < threshold`` are returned.

    Returns
    -------
    list of Contact
        Sorted by the order of ``pairs`` (or of the bodies).
    """
    if threshold <= 0:
        raise ValueError(f"contact threshold must be positive, got {threshold}")
    pair_list = None if pairs is None else [tuple(p) for p in pairs]
    candidates = world.candidate_pairs(pair_list, margin=threshold)
    if pair_list is not None:
        # candidate_pairs returns index order; restore the caller's orientation and order.
        keep = {frozenset(p) for p in candidates}
        ordered = [p for p in pair_list if frozenset(p) in keep]
        candidates = list(dict.fromkeys(ordered))
    out = []
    for a, b in candidates:
        r = world.distance(a, b)
        if r.distance < threshold:
            out.append(Contact(a, r.point_a, r.normal, b, r.point_b, -r.normal, r.distance))
    return out


def contacts_over_time(
    world: CollisionWorld,
    poses: Mapping[str, ArrayLike],
    pairs: Sequence[tuple[str, str]] | None = None,
    threshold: float = CONTACT_THRESHOLD,
) -> list[list[Contact]]:
    """Contacts at every time step of a trajectory of body poses.

    Parameters
    ----------
    poses : mapping of str to ndarray, shape (T, 4, 4)
        World poses of the moving bodies over ``T`` time steps; other bodies stay put.

    Returns
    -------
    list of list of Contact
        ``T`` lists, one per time step. The world is left at the last step's poses.
    """
    arrays = {k: np.asarray(v, dtype=np.float64) for k, v in poses.items()}
    lengths = {v.shape[0] for v in arrays.values()}
    if any(v.ndim != 3 or v.shape[1:] != (4, 4) for v in arrays.values()) or len(lengths) > 1:
        shapes = {k: v.shape for k, v in arrays.items()}
        raise ValueError(f"poses must all have the same shape (T, 4, 4), got {shapes}")
    n = lengths.pop() if lengths else 0
    out = []
    for t in range(n):
        world.set_poses({k: v[t] for k, v in arrays.items()})
        out.append(find_contacts(world, pairs, threshold))
    return out
