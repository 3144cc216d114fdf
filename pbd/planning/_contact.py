"""Contact projection (thesis §3.4.1, Fig. 3.16): move a body along a direction into contact.

A contact constraint defines a thin manifold: in a random configuration the two bodies either
overlap or are apart. For a free body (an object treated as a 6-DOF holonomic robot, §3.4.2)
the thesis moves it along gravity (or the contact normal) until it touches: penetration depth
when overlapping, distance-based (conservative advancement, C2A) when apart.

:func:`project_contact` does this with any signed distance function (``CollisionWorld.distance``
gives one): it translates the body along ``direction`` by the current signed distance minus
half the contact threshold (a step that cannot tunnel through a convex support, since moving by
``s`` changes the distance by at most ``s``), and backs out of penetration the same way, until
``0 <= d <= threshold``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd.world import CONTACT_THRESHOLD


@dataclass(frozen=True, eq=False)
class ContactProjection:
    """Outcome of :func:`project_contact`.

    Attributes
    ----------
    success : bool
        ``0 <= distance <= threshold`` at the returned pose.
    T : ndarray, shape (4, 4)
        The moved body pose.
    distance : float
        Signed distance at ``T``, m.
    iterations : int
    """

    success: bool
    T: NDArray[np.float64]
    distance: float
    iterations: int


def project_contact(
    T_w_body: ArrayLike,
    signed_distance: Callable[[NDArray[np.float64]], float],
    direction: ArrayLike = (0.0, 0.0, -1.0),
    *,
    threshold: float = CONTACT_THRESHOLD,
    max_iter: int = 50,
    max_travel: float = 2.0,
) -> ContactProjection:
    """Translate a body along ``direction`` until it touches (within ``threshold``, m).

    Parameters
    ----------
    T_w_body : array_like, shape (4, 4)
        Start pose of the body.
    signed_distance : callable ``T (4, 4) -> float``
        Signed distance of the body at pose ``T`` to what it should touch (negative inside).
    direction : array_like, shape (3,)
        Direction of motion (default gravity, world -z); normalised.
    threshold : float
        Contact threshold (default :data:`pbd.world.CONTACT_THRESHOLD`, 5 mm).
    max_iter : int
    max_travel : float
        Largest total translation before giving up (no support below), m.
    """
    T = np.array(T_w_body, dtype=np.float64)
    u = np.asarray(direction, dtype=np.float64)
    u = u / np.linalg.norm(u)
    target = 0.5 * threshold
    travelled = 0.0
    d = float(signed_distance(T))
    it = 0
    for it in range(1, max_iter + 1):
        if 0.0 <= d <= threshold:
            return ContactProjection(True, T, d, it - 1)
        step = d - target  # positive: move towards the support; negative: back out
        travelled += abs(step)
        if travelled > max_travel:
            break
        T[:3, 3] += step * u
        d = float(signed_distance(T))
    return ContactProjection(bool(0.0 <= d <= threshold), T, d, it)
