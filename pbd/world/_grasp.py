"""Grasp quality (Ferrari–Canny ε) and closing a hand until its fingers touch an object.

The grasp quality constraint ``(e1, f_qual, [l, u])`` of §3.1.2 needs a scalar quality of the
grasp on object e1; the thesis evaluates it on planned grasps (§5.2.1, Tables 5.1–5.4) but does
not name the measure, so we use the standard Ferrari–Canny ε (L1 variant, "Q1"):

* Each contact i at point ``p_i`` with inward unit normal ``n_i`` gets a Coulomb friction cone
  (coefficient μ, default 0.5) linearised as a pyramid of ``n_edges`` (default 8) edge forces
  ``f_ik = n_i + μ (cos θ_k t1_i + sin θ_k t2_i)``, ``θ_k = 2πk / n_edges``: unit normal
  component, so the total normal force of the grasp is bounded by 1 (the L1 bound).
* Primitive wrenches ``w_ik = [f_ik, (p_i - c) × f_ik / L]`` with ``c`` the object's centre of
  mass and ``L`` a characteristic length (the object's maximum radius about c) so forces and
  torques are commensurate and ε does not depend on the unit of length.
* ε is the radius of the largest origin-centred ball inside the convex hull of all ``w_ik``
  (``scipy.spatial.ConvexHull`` in 6-D): the minimum distance from the origin to a hull facet.
  ε = 0 when the origin is not strictly inside, including degenerate wrench sets (rank < 6,
  e.g. two contacts on one line cannot resist torque about it).

:func:`close_hand` mimics the teacher's fingers closing until contact (DESIGN.md §7, teacher
synthesizer; contact projection of §3.4.1 in its simplest form): each finger's joints move on the
straight line from the open to the closed posture, independently of the other fingers, until the
first contact of any of its links with the object, refined by bisection until the gap is below
``tol`` (0.5 mm). Then, as GraspIt!'s auto-grasp, the joints that move the touching link stop and
the distal joints keep closing (``wrap=True``), so a finger whose proximal phalanx touches first
still brings its fingertip onto the object.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

from pbd._errors import PbdError
from pbd.spatial import check_points
from pbd.world._collision import CollisionWorld
from pbd.world._contacts import CONTACT_THRESHOLD, Contact, find_contacts
from pbd.world._geometry import Shape

__all__ = [
    "HandClosing",
    "close_hand",
    "friction_cone_edges",
    "grasp_quality",
    "grasp_wrenches",
    "max_radius",
    "wrench_space_epsilon",
]

DEFAULT_MU = 0.5
DEFAULT_EDGES = 8


def _tangents(n: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit tangents ``(m, 3)`` orthogonal to unit normals ``n`` ``(m, 3)`` and each other."""
    # Cross with the world axis least aligned with n: never (nearly) parallel.
    axis = np.eye(3)[np.argmin(np.abs(n), axis=1)]
    t1 = np.cross(n, axis)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(n, t1)


def friction_cone_edges(
    normals: ArrayLike, mu: float = DEFAULT_MU, n_edges: int = DEFAULT_EDGES
) -> NDArray[np.float64]:
    """Edge forces of linearised Coulomb cones.

    Parameters
    ----------
    normals : ndarray, shape (m, 3)
        Inward contact normals (into the object); normalised here.
    mu : float
        Friction coefficient (≥ 0).
    n_edges : int
        Edges per pyramid (≥ 3).

    Returns
    -------
    ndarray, shape (m, n_edges, 3)
        Forces with unit normal component.
    """
    n = check_points(normals, 3, name="normals")
    if mu < 0 or n_edges < 3:
        raise ValueError(f"need mu >= 0 and n_edges >= 3, got mu={mu}, n_edges={n_edges}")
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("contact normals must be non-zero")
    n = n / norm
    t1, t2 = _tangents(n)
    th = 2 * np.pi * np.arange(n_edges) / n_edges
    tang = np.cos(th)[None, :, None] * t1[:, None, :] + np.sin(th)[None, :, None] * t2[:, None, :]
    return n[:, None, :] + mu * tang


def grasp_wrenches(
    points: ArrayLike,
    normals: ArrayLike,
    com: ArrayLike,
    length: float,
    mu: float = DEFAULT_MU,
    n_edges: int = DEFAULT_EDGES,
) -> NDArray[np.float64]:
    """Primitive wrenches ``[f, (p - c) × f / L]`` ``(m * n_edges, 6)`` of frictional contacts.

    ``points`` ``(m, 3)`` and inward ``normals`` ``(m, 3)`` in one frame (metres), ``com`` ``(3,)``
    in the same frame, ``length`` L in metres (> 0).
    """
    p = check_points(points, 3, name="points")
    c = np.asarray(com, dtype=np.float64)
    if c.shape != (3,):
        raise ValueError(f"com must have shape (3,), got {c.shape}")
    if not length > 0:
        raise ValueError(f"characteristic length must be positive, got {length}")
    f = friction_cone_edges(normals, mu, n_edges)
    if f.shape[0] != p.shape[0]:
        raise ValueError(f"{p.shape[0]} points but {f.shape[0]} normals")
    tau = np.cross((p - c)[:, None, :], f) / length
    return np.concatenate([f, tau], axis=-1).reshape(-1, 6)


def wrench_space_epsilon(wrenches: ArrayLike, tol: float = 1e-9) -> float:
    """Radius of the largest origin-centred ball in the convex hull of ``wrenches`` ``(k, 6)``.

    0 when the hull is degenerate (rank < 6) or the origin is not inside by more than ``tol``.
    """
    W = np.asarray(wrenches, dtype=np.float64)
    if W.ndim != 2 or W.shape[1] != 6:
        raise ValueError(f"wrenches must have shape (k, 6), got {W.shape}")
    if W.shape[0] < 7 or np.linalg.matrix_rank(W, tol=1e-9) < 6:
        return 0.0
    try:
        hull = ConvexHull(W)
    except QhullError:
        return 0.0
    # Facets satisfy a·x + b <= 0 inside with |a| = 1, so -b is the origin's distance to each.
    eps = float(np.min(-hull.equations[:, -1]))
    return eps if eps > tol else 0.0


def max_radius(shapes: Sequence[Shape], com: ArrayLike) -> float:
    """Maximum distance in metres of a body's surface from ``com`` ``(3,)`` (body frame).

    Shapes are tessellated (:meth:`Shape.to_trimesh`); for curved shapes the result is within
    the tessellation error (< 0.5 % here).
    """
    c = np.asarray(com, dtype=np.float64)
    verts = np.concatenate([s.to_trimesh().vertices for s in shapes])
    return float(np.max(np.linalg.norm(verts - c, axis=1)))


def grasp_quality(
    contacts: Sequence[Contact],
    object_com: ArrayLike,
    *,
    object_name: str | None = None,
    length: float | None = None,
    mu: float = DEFAULT_MU,
    n_edges: int = DEFAULT_EDGES,
) -> float:
    """Ferrari–Canny ε (L1) of a set of contacts on one object (module docstring).

    Parameters
    ----------
    contacts : sequence of Contact
        Contacts between the hand and the object; each is read from the object's side (its
        point on the object surface, inward normal ``-n`` of the object's outward normal).
    object_com : ndarray, shape (3,)
        Object centre of mass, world frame.
    object_name : str, optional
        The object's body name; default the one body common to all contacts.
    length : float, optional
        Characteristic length L (metres), e.g. :func:`max_radius` of the object; default the
        largest distance of a contact point from the centre of mass.
    mu, n_edges
        Friction coefficient and pyramid edges.

    Returns
    -------
    float
        ε ≥ 0 (dimensionless: unit normal forces, torques divided by L); 0 without force closure.
    """
    if not contacts:
        return 0.0
    if object_name is None:
        common = set.intersection(*({c.o1, c.o2} for c in contacts))
        if len(common) != 1:
            raise PbdError(f"cannot tell the grasped object from contacts; common bodies {common}")
        object_name = common.pop()
    on = [c.on(object_name) for c in contacts]
    points = np.stack([c.p1 for c in on])
    inward = -np.stack([c.n1 for c in on])
    com = np.asarray(object_com, dtype=np.float64)
    if length is None:
        length = float(np.max(np.linalg.norm(points - com, axis=1)))
        if length <= 0:
            return 0.0
    return wrench_space_epsilon(grasp_wrenches(points, inward, com, length, mu, n_edges))


@dataclass(frozen=True, eq=False)
class HandClosing:
    """Result of :func:`close_hand`.

    Attributes
    ----------
    q : ndarray, shape (n,)
        Final joint vector.
    contacts : list of Contact
        Contacts (``dx`` below the contact threshold) between finger and palm links (``o1``) and
        the object (``o2``) at ``q``.
    fraction : dict of str to float
        Per finger, how far it moved from open (0) to closed (1) before its first contact.
    touching : dict of str to bool
        Per finger, whether it touched the object (False: reached ``q_closed`` without).
    """

    q: NDArray[np.float64]
    contacts: list[Contact]
    fraction: dict[str, float] = field(default_factory=dict)
    touching: dict[str, bool] = field(default_factory=dict)


def close_hand(
    fk_links: Callable[[NDArray[np.float64]], Mapping[str, NDArray[np.float64]]],
    q_open: ArrayLike,
    q_closed: ArrayLike,
    world: CollisionWorld,
    hand_links: Mapping[str, Sequence[str]],
    object_name: str,
    *,
    finger_joints: Mapping[str, Sequence[int]],
    palm_links: Sequence[str] = (),
    wrap: bool = True,
    steps: int = 32,
    tol: float = 5e-4,
    contact_threshold: float = CONTACT_THRESHOLD,
    max_bisections: int = 60,
) -> HandClosing:
    """Close each finger from ``q_open`` towards ``q_closed`` until it touches ``object_name``.

    Parameters
    ----------
    fk_links : callable
        ``fk_links(q)`` returns world poses ``T_w_link`` ``(4, 4)`` of (at least) every link in
        ``hand_links`` for a joint vector ``q`` ``(n,)``.
    q_open, q_closed : ndarray, shape (n,)
        Open and closed postures (radians). Joints outside ``finger_joints`` keep ``q_open``.
    world : CollisionWorld
        Holds the hand links (body name = link name) and the object; link poses are updated in
        place and left at the final posture.
    hand_links : mapping of str to sequence of str
        Finger name to the links (bodies) that may touch the object.
    object_name : str
        The object's body name.
    finger_joints : mapping of str to sequence of int
        Finger name to its indices in ``q``.
    palm_links : sequence of str
        Further links (e.g. the palm) whose contacts with the object are reported; they do not
        move and do not stop any finger.
    wrap : bool
        After a link touches, stop only the joints that move it and keep closing the joints
        distal to it, so the finger wraps around the object (as in a power grasp); with
        ``False`` the whole finger stops at its first contact.
    steps : int
        Coarse steps from open to closed; a finger thinner than ``1/steps`` of its sweep could
        pass through a thin object, so keep it fine enough.
    tol : float
        Stop once the gap is in ``[0, tol)`` metres (bisection, default 0.5 mm).
    contact_threshold : float
        Δx for the returned contacts (default 5 mm, §4.1.2).

    Returns
    -------
    HandClosing
    """
    q = np.array(q_open, dtype=np.float64)
    q_end = np.asarray(q_closed, dtype=np.float64)
    if q.ndim != 1 or q.shape != q_end.shape:
        raise ValueError(
            f"q_open and q_closed must be equal-length vectors: {q.shape}, {q_end.shape}"
        )
    if set(hand_links) != set(finger_joints):
        raise PbdError(
            f"hand_links fingers {sorted(hand_links)} differ from "
            f"finger_joints fingers {sorted(finger_joints)}"
        )
    if steps < 1 or tol <= 0:
        raise ValueError(f"need steps >= 1 and tol > 0, got steps={steps}, tol={tol}")
    fraction: dict[str, float] = {}
    touching: dict[str, bool] = {}

    def gap(idx: NDArray[np.intp], values: NDArray[np.float64], links: list[str]) -> float:
        q[idx] = values
        T = fk_links(q)
        world.set_poses({k: T[k] for k in links})
        return min(world.distance(k, object_name).distance for k in links)

    def sweep(idx: NDArray[np.intp], links: list[str]) -> float | None:
        """Move joints ``idx`` of ``q`` towards ``q_end``; the fraction at contact, or None."""
        start, delta = q[idx].copy(), q_end[idx] - q[idx]
        if gap(idx, start, links) < tol:
            return 0.0
        s_prev = 0.0
        for k in range(1, steps + 1):
            s = k / steps
            g = gap(idx, start + s * delta, links)
            if 0 <= g < tol:
                return s
            if g < 0:
                lo, hi = s_prev, s
                for _ in range(max_bisections):
                    mid = 0.5 * (lo + hi)
                    g = gap(idx, start + mid * delta, links)
                    if 0 <= g < tol:
                        return mid
                    lo, hi = (lo, mid) if g < 0 else (mid, hi)
                gap(idx, start + lo * delta, links)
                return lo
            s_prev = s
        return None

    def moved_links(idx: NDArray[np.intp], links: list[str]) -> list[str]:
        """The links of ``links`` whose pose depends on the joints ``idx`` (probed by FK)."""
        T0 = fk_links(q)
        q_probe = q.copy()
        q_probe[idx] += 1e-3
        T1 = fk_links(q_probe)
        return [k for k in links if not np.allclose(T0[k], T1[k], atol=1e-9)]

    for finger, finger_links in hand_links.items():
        active = np.asarray(finger_joints[finger], dtype=np.intp)
        links = moved_links(active, list(finger_links)) or list(finger_links)
        first = True
        touching[finger] = False
        while active.size:
            s_hit = sweep(active, links)
            if first:
                fraction[finger] = 1.0 if s_hit is None else s_hit
                first = False
            if s_hit is None:
                q[active] = q_end[active]
                break
            touching[finger] = True
            if not wrap:
                break
            # Wrap (as GraspIt!'s auto-grasp): the joints that move the touching link stop,
            # the joints distal to it keep closing.
            d = {k: world.distance(k, object_name).distance for k in links}
            hit = min(d, key=d.__getitem__)
            stopped = set()
            for j in active:
                if hit in moved_links(np.array([j]), [hit]):
                    stopped.add(int(j))
            active = np.array([j for j in active if int(j) not in stopped], dtype=np.intp)
            links = moved_links(active, links) if active.size else []
            if not links:
                break
    T = fk_links(q)
    all_links = [k for links in hand_links.values() for k in links]
    world.set_poses({k: T[k] for k in all_links})
    reported = [*all_links, *palm_links]
    contacts = find_contacts(world, [(k, object_name) for k in reported], contact_threshold)
    return HandClosing(q.copy(), contacts, fraction, touching)
