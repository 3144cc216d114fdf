"""Hand-scene clearance of a planned demonstration (no hand link inside a scene body).

A human teacher's hand does not pass through the table, a crate wall or a fridge door, and a
penetrating hand makes ingest report thousands of spurious contacts (thesis §4.1.2: contacts are
pairs closer than Δx = 5 mm). :func:`plan_clearance` samples the noise-free planned motion (plan
time, default every 50 ms), poses every hand link (palm box and the 15 phalanx capsules of
:class:`pbd.world.HumanHand`) and every link of every scene body, selects candidate (time, link,
body) triples with a vectorised bounding-box test and measures the signed distance of those with
:meth:`pbd.world.CollisionWorld.distance`. The body a hand grasps, turns or presses is exempt
while it does so (:attr:`pbd.teacher._plan.HandPlan.touches`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pbd.teacher._motion import compose_poses, compose_signal
from pbd.world import CollisionWorld, HumanHand, Scene, Shape

#: Deepest allowed penetration of a hand link into a non-target body, m.
MAX_PENETRATION = 0.001
#: Clearance the teacher keeps from bodies it does not touch, m: the 5 mm contact threshold of
#: ingest (§4.1.2) plus ~3σ of tracker noise and tremor, so no spurious contacts appear.
CLEARANCE = 0.009
#: Default sampling step of the check, s (plan time).
CHECK_STEP = 0.05

_SIGNS = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, 8).T


@dataclass(frozen=True)
class Penetration:
    """The closest approach of one hand link to one scene body (closer than the margin).

    Attributes
    ----------
    side, link, body : str
        Hand side, hand link name (``left_index_distal``), scene body (``table``,
        ``fridge/door``).
    time : float
        Plan time of the closest sample, s.
    distance : float
        Signed distance there, m (negative: the link is inside the body).
    """

    side: str
    link: str
    body: str
    time: float
    distance: float

    @property
    def depth(self) -> float:
        """Penetration depth, m (``-distance``; negative when the link stays outside)."""
        return -self.distance


def _corners(shapes: Sequence[Shape]) -> NDArray[np.float64]:
    """Corners (8, 3) of a box in the body frame containing every shape."""
    pts = []
    for s in shapes:
        if s.kind == "mesh":
            lo, hi = np.asarray(s.mesh.bounds, dtype=np.float64)
            c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
        elif s.kind == "box":
            c, h = np.zeros(3), 0.5 * np.asarray(s.size, dtype=np.float64)
        elif s.kind == "sphere":
            c, h = np.zeros(3), np.full(3, s.size[0])
        else:
            r, ln = s.size
            c = np.zeros(3)
            h = np.array([r, r, 0.5 * ln + (r if s.kind == "capsule" else 0.0)])
        T = s.T_body_shape
        pts.append((c + _SIGNS * h) @ T[:3, :3].T + T[:3, 3])
    p = np.concatenate(pts)
    lo, hi = p.min(axis=0), p.max(axis=0)
    return np.array(np.meshgrid(*zip(lo, hi, strict=True), indexing="ij")).reshape(3, 8).T


def _aabbs(corners: NDArray[np.float64], T: NDArray[np.float64]):
    w = np.einsum("nij,kj->nki", T[:, :3, :3], corners) + T[:, None, :3, 3]
    return w.min(axis=1), w.max(axis=1)


def scene_body_poses(
    scene: Scene,
    object_T0: Mapping[str, NDArray[np.float64]],
    object_increments: Mapping[str, list],
    joint0: Mapping[str, float],
    joint_ramps: Mapping[str, list],
    times: NDArray[np.float64],
) -> dict[str, tuple[tuple[Shape, ...], NDArray[np.float64], str]]:
    """Scene bodies with geometry: name -> ``(shapes, poses (n, 4, 4), instance)``.

    The base link of instance ``o`` is body ``o``, its other links ``o/<link>``.
    """
    out = {}
    n = times.shape[0]
    for inst, model in scene.models.items():
        T = compose_poses(object_T0[inst], list(object_increments.get(inst, [])), times)
        if model.articulated:
            jv = {
                j.name: compose_signal(
                    [joint0[f"{inst}/{j.name}"]],
                    list(joint_ramps.get(f"{inst}/{j.name}", [])),
                    times,
                )[:, 0]
                for j in model.joints
            }
            links = model.link_transforms(jv, n)
        else:
            links = {model.links[0].name: np.eye(4)[None]}
        for k, link in enumerate(model.links):
            if not link.shapes:
                continue
            name = inst if k == 0 else f"{inst}/{link.name}"
            out[name] = (tuple(link.shapes), T @ links[link.name], inst)
    return out


def plan_clearance(
    plan: Any,
    scene: Scene,
    *,
    step: float = CHECK_STEP,
    t_range: tuple[float, float] | None = None,
    sides: Mapping[str, set[str] | None] | None = None,
    hands: Mapping[str, HumanHand] | None = None,
    margin: float = 0.0,
) -> list[Penetration]:
    """Hand links closer than ``margin`` to scene bodies they do not touch on purpose.

    Parameters
    ----------
    plan : pbd.teacher.Plan
        A planned demonstration (plan time).
    scene : Scene
        The sampled scene the plan was made for.
    step : float
        Sampling step, s.
    t_range : (float, float), optional
        Plan-time window to check (default the whole demonstration).
    sides : mapping of str to (set of str or None), optional
        Hands to check (default both), each against the bodies of the given instances or,
        with None, against every body.
    hands : mapping of str to HumanHand, optional
        Hand models per side (built when not given).
    margin : float
        Report links closer than this, m (0: only penetrations).

    Returns
    -------
    list of Penetration
        One per (side, link, body) closer than ``margin`` (penetrating deeper than 0.01 mm
        for ``margin=0``), closest first.
    """
    a, b = (0.0, plan.duration) if t_range is None else t_range
    times = np.arange(a, b + 0.5 * step, step)
    bodies = scene_body_poses(
        scene, plan.object_T0, plan.object_increments, plan.joint0, plan.joint_ramps, times
    )
    world = CollisionWorld()
    for name, (shapes, T, _) in bodies.items():
        world.add_body(name, shapes, T[0])
    body_boxes = {name: _aabbs(_corners(s), T) for name, (s, T, _) in bodies.items()}
    found: dict[tuple[str, str, str], Penetration] = {}
    for side, h in plan.hands.items():
        if sides is not None and side not in sides:
            continue
        hm = HumanHand(side) if hands is None else hands[side]
        T_w = compose_poses(h.T0, h.increments, times)
        q = compose_signal(h.q0, h.posture_ramps, times)
        links = hm.link_poses(q, T_w)
        for lname, T_l in links.items():
            shapes = hm.link_shapes.get(lname)
            if not shapes:
                continue
            lo, hi = _aabbs(_corners(shapes), T_l)
            lo, hi = lo - margin, hi + margin
            hname = f"hand:{lname}"
            world.add_body(hname, shapes, T_l[0])
            only = None if sides is None else sides[side]
            for bname, (blo, bhi) in body_boxes.items():
                inst = bodies[bname][2]
                if only is not None and inst not in only:
                    continue
                hit = np.all((lo <= bhi) & (hi >= blo), axis=1)
                for o, t_on, t_off in h.touches:
                    if o == inst:
                        hit &= ~((times >= t_on) & (times <= t_off))
                for i in np.flatnonzero(hit):
                    world.set_pose(hname, T_l[i])
                    world.set_pose(bname, bodies[bname][1][i])
                    d = world.distance(hname, bname).distance
                    key = (side, lname, bname)
                    if d < margin - 1e-5 and (key not in found or d < found[key].distance):
                        found[key] = Penetration(side, lname, bname, float(times[i]), d)
            world.remove_body(hname)
    return sorted(found.values(), key=lambda p: p.distance)
