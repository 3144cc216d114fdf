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

import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd.world import CONTACT_THRESHOLD, CollisionWorld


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


class PlacementSettler:
    """Where a released object comes to rest on its support (§3.4.1 contact projection).

    The planner reaches a placing goal with the object held somewhere inside the learned place
    region: a few millimetres above the table or into it, and tilted by up to the region's
    spread (learned from demonstrations with vision noise). Released there, the object drops or
    pops up and levels out in the physics replay, and the constraints of the following
    arcs (the hand's retreat relative to the object, the object's pose in the world) then hold
    for a pose the plan never had. The settled pose is what the plan should use after the
    release:

    1. *Level*: an object that was put down within ``upright_tol`` of the orientation it stood
       in at the start (up to a rotation about the vertical) is turned back onto that resting
       face, keeping its yaw; one put down otherwise keeps its orientation.
    2. *Drop*: it moves along gravity until what is below it stops it (the floor or another
       instance at its current pose; a wall beside it does not, see :meth:`_drop`), and rests
       half the ``threshold`` above it.

    A projection that finds no support within ``max_drop`` (or that cannot back out of a
    penetration, e.g. into a wall) leaves the pose where the hand released it.

    Parameters
    ----------
    world : CollisionWorld
        The scene's instances and supports (a floor) as bodies, used for distance queries
        only (each call moves its instances to their rest or ``moved`` poses).
    rest_poses : mapping str -> ndarray (4, 4)
        Each instance's pose at the start: where it is unless moved, and the orientation it
        is levelled back to.
    upright_tol : float
        Largest tilt from the resting orientation that is levelled, rad.
    threshold : float
        Contact threshold of the drop, m: the pose ends 0 to ``threshold`` above its support,
        half of it when it had to move (the default 2 mm gives the 1 mm a scene puts between an
        object and what it stands ``on``).
    max_drop : float
        Largest translation of the drop, m.
    """

    def __init__(
        self,
        world: CollisionWorld,
        rest_poses: Mapping[str, ArrayLike],
        *,
        upright_tol: float = math.radians(10.0),
        threshold: float = 2e-3,
        max_drop: float = 0.05,
    ):
        self.world = world
        self.rest_poses = {k: np.asarray(v, dtype=np.float64) for k, v in rest_poses.items()}
        self.upright_tol = float(upright_tol)
        self.threshold = float(threshold)
        self.max_drop = float(max_drop)
        self._cache: dict[tuple, NDArray[np.float64]] = {}

    def level(self, name: str, T_w_o: ArrayLike) -> NDArray[np.float64]:
        """``T_w_o`` turned back onto the face ``name`` rested on (see the class docstring)."""
        T = np.array(T_w_o, dtype=np.float64)
        R0 = self.rest_poses.get(name)
        if R0 is None:
            return T
        up = np.array([0.0, 0.0, 1.0])
        # The object axis that pointed up at rest, where it points now.
        v = T[:3, :3] @ (R0[:3, :3].T @ up)
        axis = np.cross(v, up)
        sin = float(np.linalg.norm(axis))
        tilt = math.atan2(sin, float(v @ up))
        if sin < 1e-12 or tilt > self.upright_tol:
            return T
        R = Rotation.from_rotvec(axis / sin * tilt).as_matrix()
        T[:3, :3] = R @ T[:3, :3]
        return T

    def _drop(
        self, T: NDArray[np.float64], signed_distance: Callable[[NDArray[np.float64]], float]
    ) -> NDArray[np.float64] | None:
        """``T`` lowered until it rests half the threshold over what is below it; None when
        nothing is within :attr:`max_drop`.

        The distance to the nearest body does not say how far the object can fall: a bottle
        lowered into a crate pocket is nearer a pocket wall beside it than the floor under it
        (the plan stage put it 11-13 mm over the floor, and physics dropped it there). So the
        drop steps down by the clearance (conservative advancement: no body is nearer than
        that) or by the threshold once a probe that far down is clear, until the probe
        penetrates; the contact is bisected between the two. An object released inside its
        support (a few millimetres into the table) backs out along gravity
        (:func:`project_contact`).
        """
        thr, target = self.threshold, 0.5 * self.threshold

        def at(s: float) -> NDArray[np.float64]:
            X = T.copy()
            X[2, 3] -= s
            return X

        d = float(signed_distance(T))
        if d < 0.0:
            res = project_contact(T, signed_distance, threshold=thr, max_travel=self.max_drop)
            if not res.success:
                return None
            X = res.T.copy()
            X[2, 3] += target - res.distance
            return X if 0.0 <= signed_distance(X) <= thr else res.T
        s = 0.0
        while s <= self.max_drop:
            if signed_distance(at(s + thr)) < 0.0:
                lo, hi = s, s + thr
                while hi - lo > 1e-6:
                    mid = 0.5 * (lo + hi)
                    if signed_distance(at(mid)) >= 0.0:
                        lo = mid
                    else:
                        hi = mid
                return at(lo - target)
            # Safe: nothing is nearer than d, and the probe at s + thr was clear.
            s += max(d - target, thr)
            d = float(signed_distance(at(s)))
        return None

    def __call__(
        self,
        name: str,
        T_w_o: ArrayLike,
        moved: Mapping[str, ArrayLike] | None = None,
        held: Collection[str] = (),
    ) -> NDArray[np.float64]:
        """The settled pose ``(4, 4)`` of ``name`` released at ``T_w_o`` ``(4, 4)``.

        ``moved`` gives the poses of instances that are no longer where they rested (objects
        put down earlier); instances in ``held`` (carried by another hand) are no support.
        """
        T_held = np.asarray(T_w_o, dtype=np.float64)
        if name not in self.world:
            return T_held.copy()
        moved = dict(moved or {})
        held = set(held)
        bodies = [b for b in self.world.bodies if b != name and b not in held]
        key = (
            name,
            T_held.round(9).tobytes(),
            tuple(sorted(held)),
            tuple((o, np.asarray(moved[o]).round(9).tobytes()) for o in sorted(moved)),
        )
        hit = self._cache.get(key)
        if hit is not None:
            return hit.copy()
        self.world.set_poses(
            {b: moved.get(b, self.rest_poses[b]) for b in bodies if b in self.rest_poses}
        )

        def signed_distance(T: NDArray[np.float64]) -> float:
            self.world.set_pose(name, T)
            return min(self.world.distance(name, b).distance for b in bodies)

        out = T_held.copy()
        if bodies:
            T = self.level(name, T_held)
            dropped = self._drop(T, signed_distance)
            if dropped is not None:
                out = dropped
        self._cache[key] = out
        return out.copy()
