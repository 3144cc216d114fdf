"""Deduction of the preliminary strategy graph (thesis §4.2.1, §4.2.3–4.2.4; DESIGN §5 ``deduce``).

:func:`deduce` turns the accepted demonstrations, their segmentation and the contact frames into
an over-specialised linear strategy graph that every training demonstration satisfies:

1. **Structure** (§4.2.1): one node per segmentation point (source, pauses, sink), a linear chain
   of arcs. Segment ``k`` (arc ``n_k -> n_{k+1}``) spans ``(t_k^min, t_{k+1}^max)``; its arc
   constraints are learned on ``(t_k^min, t_{k+1}^min)`` and the goal constraints of
   ``n_{k+1}`` on ``(t_{k+1}^min, t_{k+1}^max)`` (the pause), pooled over all demonstrations.
   The source node keeps no domain constraints (the start state is given).
2. **Frames** (§4.2.3): wrists, fingertips, force frames, every frame of every scene object,
   the contact frames, ``world``, and start frames ``start@n_k/<frame>`` frozen when node
   ``n_k`` is reached (see :mod:`pbd.learning._deduce_state`). Segment ``k`` gets the start
   frames of the objects that move *in that segment* in some demonstration (an object that
   stays put has a start frame equal to its frame); motion is judged on poses averaged over
   0.5 s (:func:`~pbd.learning._deduce_state.pose_change`), since the maximum of raw vision
   noise over a demonstration reaches 5 mm and 2°. An instance frame that coincides with one
   of its database frames (the box origin is its ``bottom``) is dropped as a duplicate.
   Contact frames serve as references (e2, e3) only — they say where something touched an
   object, not how it moved — in the segment they were measured in (``.../s<k>``), and by
   default only those of fingertips and of objects touching objects
   (``contact_frame_bodies``); constraint set 1 models no fingertips, so it keeps only the
   object–object ones.
3. **Labels** per hand and segment (Fig. 4.10, :mod:`pbd.learning._labels`).
4. **Constraint rules** (§4.2.3) per label, for both the arc and the goal:

   * Free (both sets): e1 = wrist; e2, e3 on scene objects (no start frames); goal: a
     preshape configuration constraint of the finger joints for the grasp class at the end.
   * Pick / Place: e1 = wrist; e2, e3 on the grasped object; Pick goal: a grasp-quality
     constraint; Place goal: the preshape configuration constraint (the thesis's "same
     constraints as in the Place-segment" is read as "as in the Pick-segment").
   * Transport: e1 on the grasped object; e2, e3 on scene objects or start frames.
   * Constrained (set 2): e1 = wrist, e2, e3 on objects or start frames; for each finger with
     measured force a force and a position constraint of the fingertip relative to the touched
     object; for each object touched with force, e1 on that object and e2, e3 on objects or
     start frames.
   * Contact constraints (distance and direction, Eq. 3.21–3.22) for every body pair in
     contact on at least 95 % of the window's steps (pooled): object–object pairs in
     Pick/Place/Transport segments (set 1), plus, in set 2, the pairs of Constrained hands'
     links on fingers with measured force. Set 1 has no fingertip or force constraints.
     The support is counted per window (arc, goal), not over the whole segment: an object set
     down at the goal touches its support only there, and that contact is the point of the goal.

   For position constraints e3 may also be e1 (§4.2.3). Frame combinations: orientation and
   direction values depend on e1 and e3 only (Eq. 3.8–3.9), so they are made for
   ``e2 = e3``; position constraints take ``e3 = e2`` and ``e3 = e1``. That is four
   constraints per (e1, reference) pair, which is what the thesis's pressing-a-key count
   says (45 key frames x 4 x (arc + goal) + 2 = 362, Table 5.7), so ``order3 = "none"`` is
   the default. ``"static"`` adds ``e3`` = an *orientation reference* (``world`` and the
   instance frames of objects that never move: "above the cup in the world's up
   direction"); ``"all"`` pairs every e2 with every reference (quadratic in the frames).
   Removed: constraints whose frames all sit on one rigid body (always obeyed), fingertip and
   force constraints of fingers without measured force or without contact, and
   *equivalent* constraints: a candidate whose training values equal an earlier one's of the
   same type and owner (orientations: to 1e-9; positions: up to a constant offset, i.e.
   relative to another frame of the same body with the same axes) says nothing new in the
   demonstrated scenes — its region is the kept one's, shifted. (When the model is mapped to
   objects of another shape, §3.3, such frames would differ; the kept frame is the first of
   its object in the database order.)
5. **Regions** (§4.2.4): the bag of algorithms (least surface area) per constraint type over
   the pooled values (:data:`DEFAULT_KINDS`, see :func:`_fit_region` for how the sector fits
   are screened); convex kinds are fitted on the extreme points only (same result, less
   work), identical value sets (to 1e-12) are fitted once, and fits run in a process pool
   with ``n_jobs > 1``. A fitted region that misses a training value by rounding is enlarged
   by that distance, so every demonstration satisfies every constraint. Measured cost of the
   default bag: ~0.2 s per distinct 3-D value set and core (``benchmarks/deduce.py``);
   ``params.deduce.kinds`` trims it.
   Grasp quality: ``[min over the goal windows, grasp_quality_max]``, evaluated on
   ``grasp_quality_samples`` evenly spaced steps of each pause (a 6-D hull per step).
   Preshape: the hypercube spanning the demonstrated joint values and the grasp class's
   prototype posture (:data:`pbd.learning.GRASP_PROTOTYPES`).
6. **Temporal constraints** (§3.1.2, Eq. 3.49, 3.51), seconds from each demonstration's first
   clock tick: node ``time = [min t^min, max t^max]`` over the demonstrations; arc
   ``duration = [max(0, min(t_{k+1}^min - t_k^max)), max(t_{k+1}^max - t_k^min)]``, which holds
   every demonstrated arrival-to-arrival and departure-to-departure time.

Missing modalities (no glove / no tactile sensors in some demonstration of a hand): only what all
demonstrations support is used — no fingertip, force, preshape or grasp-quality constraints for
that hand, labels from palm proximity — and provenance ``params.supported`` / ``params.notes``
say so.

Constraint ids: ``<owner>.<type>.<frames joined by ".">`` (``n2.position.box/top.plate.plate``,
arc owners ``n1->n2``); preshapes ``<node>.configuration.<side>.<grasp class>``; grasp quality
``<node>.grasp_quality.<object>.<side>``.
"""

from __future__ import annotations

import datetime
import logging
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull as ScipyHull
from scipy.spatial import QhullError

import pbd
from pbd._errors import PbdError
from pbd.constraints import (
    CachedWorldState,
    ConfigurationConstraint,
    Constraint,
    ContactDirectionConstraint,
    ContactDistanceConstraint,
    DirectionConstraint,
    ForceConstraint,
    GraspQualityConstraint,
    OrientationConstraint,
    PositionConstraint,
)
from pbd.graph import Arc, Frame, Node, Provenance, StrategyGraph
from pbd.io import FINGERS, DerivedStreams
from pbd.learning._deduce_io import as_contact_frame_specs
from pbd.learning._deduce_state import (
    ContactFrameSpec,
    DemoWorld,
    build_demo_world,
    demo_scene,
    hand_body_frame,
    hand_body_side_finger,
    hand_model,
    is_hand_body,
    start_frame_id,
)
from pbd.learning._grasp_classifier import GRASP_PROTOTYPES
from pbd.learning._labels import DELTA_CONTACT, HandObservation, SegmentLabel, vote_label
from pbd.regions import ConvexHull, Hypercube, Region, fit_best
from pbd.regions import from_dict as region_from_dict
from pbd.spatial import pose_from_transform
from pbd.world import WORLD

__all__ = [
    "DEFAULT_KINDS",
    "DeduceParams",
    "DeductionReport",
    "DemoSet",
    "deduce",
    "deduce_with_report",
    "prepare_demos",
    "training_violations",
]

log = logging.getLogger("pbd.deduce")

#: Region kinds of the bag of algorithms per constraint type (§4.2.4).
DEFAULT_KINDS: Mapping[str, tuple[str, ...]] = {
    "position": ("box", "cylinder", "sphere", "cone", "convex_hull"),
    "orientation": ("hypercube", "box", "convex_hull"),
    "direction": ("cone", "sphere", "box", "convex_hull"),
    "force": ("hypercube", "box", "convex_hull"),
    "contact_distance": ("hypercube", "box", "convex_hull"),
    "contact_direction": ("cone", "sphere", "box", "convex_hull"),
}

_ORDER3 = ("none", "static", "all")


@dataclass(frozen=True)
class DeduceParams:
    """Parameters of the deduction (defaults from the thesis and DESIGN §11).

    Attributes
    ----------
    delta_contact : float
        δ_Contact of Eq. 4.2–4.3, m (not given in the thesis; 1 cm).
    contact_support : float
        Share of a window's steps (pooled over demonstrations) a contact pair must be measured
        on to become a contact constraint (§4.2.2: 0.95).
    force_threshold : float
        A fingertip "measures a force" above this magnitude, N (tactile noise is ~0.05 N).
    force_support : float
        ... on at least this share of the segment's steps (pooled).
    order3 : {"none", "static", "all"}
        Which third frames position constraints get (module docstring).
    world_frame : bool
        Use the ``world`` frame as a reference (the thesis has constraints relative to it).
    min_motion, min_rotation : float
        An object moves (and gets start frames) beyond these changes, m and rad.
    grasp_quality_max : float
        Upper bound of grasp-quality regions ("usually u_R = ∞", §3.1.2).
    grasp_quality_samples : int
        Grasp quality is evaluated on this many evenly spaced steps of each demonstration's
        goal window (the hand is still there, and each value is a 6-D hull, ~0.1 s); the
        world states hold NaN at the other steps.
    contact_frame_bodies : {"tips", "all"}
        Which contact frames (§4.2.2) join the frame set: ``"tips"`` those of fingertips
        (distal phalanges) and of objects touching objects, ``"all"`` also those of the palm
        and the proximal and middle phalanges (many, and rarely what a task is relative to).
    noise_sigmas : float
        Learned pose regions are enlarged by this many standard deviations of the measurement
        noise of their frames (:func:`_noise_margin`; 0 keeps the tight fit). The regions are
        fitted to *measured* poses, while a planner (and the demonstrated scene itself) has
        the true ones: a pause sees only a few 15 Hz camera frames, so a tight hull need not
        hold the true value.
    vision_noise, tracker_noise : tuple of float
        Per-axis standard deviation of position (m) and orientation (rad) of vision-tracked
        object poses and of the wrist trackers (§4.1.1, DESIGN §11: 1 mm / 0.5°,
        0.18 mm / 0.5°).
    kinds : mapping of str to tuple of str
        Region kinds per constraint type (default :data:`DEFAULT_KINDS`).
    fit_options : mapping
        Per-kind options for :func:`pbd.regions.fit_best`. ``convex_hull`` gets
        :data:`HULL_FIT_OPTIONS` under the given keys (``max_vertices: null`` keeps the exact
        hulls).
    """

    delta_contact: float = DELTA_CONTACT
    contact_support: float = 0.95
    force_threshold: float = 0.5
    force_support: float = 0.05
    order3: str = "none"
    world_frame: bool = True
    min_motion: float = 0.005
    min_rotation: float = 0.06
    grasp_quality_max: float = 1.0e6
    grasp_quality_samples: int = 5
    contact_frame_bodies: str = "tips"
    noise_sigmas: float = 3.0
    vision_noise: tuple[float, float] = (1.0e-3, 0.0087)
    tracker_noise: tuple[float, float] = (0.18e-3, 0.0087)
    kinds: Mapping[str, tuple[str, ...]] = field(default_factory=lambda: dict(DEFAULT_KINDS))
    fit_options: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.order3 not in _ORDER3:
            raise PbdError(
                f"deduce: order3 must be one of {', '.join(_ORDER3)}, got {self.order3!r}"
            )
        kinds = {**DEFAULT_KINDS, **{k: tuple(v) for k, v in dict(self.kinds).items()}}
        unknown = set(kinds) - set(DEFAULT_KINDS)
        if unknown:
            raise PbdError(f"deduce: kinds for unknown constraint types {sorted(unknown)}")
        object.__setattr__(self, "kinds", kinds)
        for name in ("delta_contact", "force_threshold", "min_motion", "min_rotation"):
            if not getattr(self, name) >= 0:
                raise PbdError(f"deduce: {name} must be >= 0, got {getattr(self, name)!r}")
        if self.contact_frame_bodies not in ("tips", "all"):
            raise PbdError(
                f"deduce: contact_frame_bodies must be 'tips' or 'all', "
                f"got {self.contact_frame_bodies!r}"
            )
        if int(self.grasp_quality_samples) < 1:
            raise PbdError("deduce: grasp_quality_samples must be >= 1")
        if not self.noise_sigmas >= 0:
            raise PbdError(f"deduce: noise_sigmas must be >= 0, got {self.noise_sigmas!r}")
        for name in ("vision_noise", "tracker_noise"):
            v = tuple(float(x) for x in getattr(self, name))
            if len(v) != 2 or min(v) < 0:
                raise PbdError(f"deduce: {name} must be (position m, orientation rad) >= 0")
            object.__setattr__(self, name, v)
        for name in ("contact_support", "force_support"):
            if not 0 <= getattr(self, name) <= 1:
                raise PbdError(f"deduce: {name} must lie in [0, 1], got {getattr(self, name)!r}")
        fo = {k: dict(v) for k, v in dict(self.fit_options).items()}
        fo["convex_hull"] = {**HULL_FIT_OPTIONS, **fo.get("convex_hull", {})}
        _check_hull_options(fo["convex_hull"])
        object.__setattr__(self, "fit_options", fo)

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any] | None) -> DeduceParams:
        """From a task file's ``params.deduce`` (unknown keys are an error)."""
        d = dict(d or {})
        known = set(cls.__dataclass_fields__)
        bad = sorted(set(d) - known)
        if bad:
            raise PbdError(
                f"unknown deduce parameter(s) {', '.join(bad)} (known: {', '.join(sorted(known))})",
                where="params.deduce",
            )
        return cls(**d)

    def to_dict(self) -> dict[str, Any]:
        """Plain form for provenance."""
        d = asdict(self)
        d["kinds"] = {k: list(v) for k, v in self.kinds.items()}
        d["fit_options"] = {k: dict(v) for k, v in dict(self.fit_options).items()}
        d["vision_noise"] = list(self.vision_noise)
        d["tracker_noise"] = list(self.tracker_noise)
        return d


@dataclass(frozen=True)
class DeductionReport:
    """What :func:`deduce_with_report` found besides the graph.

    Attributes
    ----------
    labels : dict of str to dict of str to str
        Arc id -> hand -> label.
    grasped : dict of str to dict of str to str
        Arc id -> hand -> grasped object (where the label has one).
    counts : dict of str to int
        Constraints by type.
    counts_by_label : dict of str to int
        Constraints by the labels of the segment they belong to (``"Free+Pick"`` for a
        bimanual segment).
    removed_trivial : int
        Candidate constraints dropped because all their frames are on one rigid body.
    removed_equivalent : int
        Candidates dropped because an earlier constraint of the same type and owner has the
        same values on every training step (frames of one body with the same axes).
    notes : tuple of str
        Reduced modalities and similar.
    """

    labels: dict[str, dict[str, str]]
    grasped: dict[str, dict[str, str]]
    counts: dict[str, int]
    counts_by_label: dict[str, int]
    removed_trivial: int
    notes: tuple[str, ...]
    removed_equivalent: int = 0


# --- inputs -------------------------------------------------------------------------------------


def _demo_id_of(d: DerivedStreams, fallback: str) -> str:
    meta = d.synced.metadata.get("pbd.demo", {})
    return str(meta.get("demo_id", fallback)) if isinstance(meta, Mapping) else fallback


def _accepted(segmentation: Any) -> list[Any]:
    demos = segmentation.accepted if hasattr(segmentation, "accepted") else segmentation
    out = [d for d in demos if getattr(d, "accepted", True)]
    if not out:
        raise PbdError("deduce: the segmentation has no accepted demonstration")
    n = len(out[0].points)
    for d in out:
        if len(d.points) != n:
            raise PbdError(
                f"deduce: demonstration {d.demo_id!r} has {len(d.points)} segmentation points, "
                f"the reference {out[0].demo_id!r} has {n}"
            )
    if n < 2:
        raise PbdError(f"deduce: need at least 2 segmentation points (source and sink), got {n}")
    return out


def _match_demos(
    derived: Mapping[str, DerivedStreams] | Sequence[DerivedStreams], ids: Sequence[str]
) -> list[DerivedStreams]:
    if isinstance(derived, Mapping):
        table = dict(derived)
    else:
        table = {_demo_id_of(d, f"demo_{i:03d}"): d for i, d in enumerate(derived)}
    missing = [i for i in ids if i not in table]
    if missing:
        raise PbdError(
            f"deduce: no derived streams for accepted demonstration(s) {', '.join(missing)} "
            f"(have: {', '.join(sorted(table)) or 'none'})"
        )
    return [table[i] for i in ids]


def _modalities(d: DerivedStreams) -> set[str]:
    info = d.metadata.get("pbd.derived", {})
    ingest = info.get("ingest", {}) if isinstance(info, Mapping) else {}
    return {*d.synced.missing_modalities, *(ingest.get("missing", []) or [])}


# --- templates ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Template:
    """A constraint before its region is learned: type, frames and type-specific fields."""

    type: str
    frames: tuple[str, ...]
    extra: tuple[tuple[str, Any], ...] = ()

    def key(self) -> tuple[Any, ...]:
        return (self.type, self.frames, self.extra)


def _cartesian(
    e1s: Iterable[str],
    refs: Sequence[str],
    ori_refs: Sequence[str],
    order3: str,
) -> list[_Template]:
    """Position, orientation and direction templates of e1s relative to refs (rule 4)."""
    out: list[_Template] = []
    for e1 in e1s:
        for r in refs:
            out.append(_Template("position", (e1, r, r)))
            out.append(_Template("position", (e1, r, e1)))
            out.append(_Template("orientation", (e1, r, r)))
            out.append(_Template("direction", (e1, r, r)))
            if order3 == "none":
                continue
            for o in refs:
                # Order 3 takes e3 among the rule's references too (Pick: the grasped object).
                if o not in (r, e1) and (order3 == "all" or o in ori_refs):
                    out.append(_Template("position", (e1, r, o)))
    return out


_VALUE_CLASSES: Mapping[str, type[Constraint]] = {
    "position": PositionConstraint,
    "orientation": OrientationConstraint,
    "direction": DirectionConstraint,
    "force": ForceConstraint,
    "contact_distance": ContactDistanceConstraint,
    "contact_direction": ContactDirectionConstraint,
}


def _probe(t: _Template, id: str) -> Constraint:
    """A constraint of the template with a placeholder region, to evaluate its values."""
    cls = _VALUE_CLASSES[t.type]
    return cls(id=id, frames=t.frames, region=Hypercube([0.0] * 3, [0.0] * 3, [0.0] * 3))


def _constraint_id(owner: str, t: _Template) -> str:
    return ".".join((owner, t.type, *t.frames))


# --- region fitting -----------------------------------------------------------------------------


_CONVEX_KINDS = frozenset({"hypercube", "box", "convex_hull"})

#: Default :meth:`pbd.regions.ConvexHull.fit` options of the deduction: the outer
#: approximation :meth:`pbd.regions.ConvexHull.simplified` with the facet planes of a
#: 32-vertex subset hull moved out to support all vertices (``method="shift"``). Learned hulls
#: of long arcs have up to ~1 600 vertices (3 200 facets). On pour-in's 1 343 hulls this cuts
#: the facets 2.9x (the largest arc set's 18 472 to 3 988) and the model 2.6x, for a volume
#: growth of 0.35 % median, 3.1 % p90, 8.9 % max. The same 32 vertices dilated
#: (``method="dilate"``) have fewer facets (2 986) but grow more (5.3 % p90, 17 % max) and
#: check slower (the dilation puts values inside the exact hull into the margin band, where
#: exact distances are needed): 0.65x the exact hulls' time to check one configuration against
#: that arc set, against 0.42x. An absolute ``tol`` is not the default: it grows small hulls
#: (contact directions) by up to 10x. ``benchmarks/hull_simplify.py``.
HULL_FIT_OPTIONS: Mapping[str, Any] = MappingProxyType(
    {"max_vertices": 32, "tol": None, "method": "shift"}
)


_HULL_OPTION_KEYS = frozenset({"margin", "max_vertices", "tol", "method"})
# A tetrahedron with an interior point: a trial fit that runs every option's own checks.
_TRIAL_POINTS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0.2, 0.2, 0.2]], float)


def _check_hull_options(opts: Mapping[str, Any]) -> None:
    """Refuse bad ``fit_options.convex_hull`` when the parameters are read, not minutes into
    the deduction in a worker process."""
    where = "params.deduce.fit_options.convex_hull"
    bad = sorted(set(opts) - _HULL_OPTION_KEYS)
    if bad:
        raise PbdError(
            f"unknown convex-hull option(s) {', '.join(bad)} "
            f"(known: {', '.join(sorted(_HULL_OPTION_KEYS))})",
            where=where,
        )
    try:
        ConvexHull.fit(_TRIAL_POINTS, **opts)
    except (TypeError, ValueError) as exc:
        raise PbdError(f"bad convex-hull option: {exc}", where=where) from exc


def _reduce_points(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """The extreme points of ``points`` (all of them if Qhull cannot build a hull).

    A convex region holds a point set iff it holds its hull vertices, so convex kinds are fitted
    on these (fits cost grows with the number of points).
    """
    P = np.unique(points, axis=0)
    if P.shape[0] <= P.shape[1] + 1:
        return P
    try:
        return P[ScipyHull(P).vertices]
    except (QhullError, ValueError):
        return P


#: Cheap optimiser settings for screening a sector kind (see :func:`_fit_region`).
SCREEN_OPTIONS: Mapping[str, Any] = {
    "max_points": 150,
    "n_random_starts": 0,
    "search": {"screen_iter": 40, "keep": 1, "maxiter": 120, "polish": False, "prescreen": 3},
}
#: Settings of the refit of the best screened sector (see :func:`_fit_region`).
REFINE_OPTIONS: Mapping[str, Any] = {
    "max_points": 200,
    "n_random_starts": 0,
    "search": {"prescreen": 3, "keep": 1, "maxiter": 300, "polish": False},
}
#: The best screened sector is refitted when its area is below this factor times the best
#: convex area.
REFINE_RATIO = 1.25


def _fit_region(
    points: NDArray[np.float64],
    kinds: Sequence[str],
    options: Mapping[str, Mapping[str, Any]],
) -> dict[str, Any]:
    """Least-area region of ``kinds`` holding every point (§4.2.4), as a region dict.

    Convex kinds go first, on the hull vertices. With ``convex_hull`` in the bag a box or
    hypercube can never have less area (the hull is the least-area convex set holding the
    points), so they are not fitted; the hull compared is the one ``options`` make (by default
    the outer approximation of :data:`HULL_FIT_OPTIONS`, a little larger than the exact hull,
    which a box beats only where it is within that growth of the exact hull). The sector
    kinds (cylinder, sphere, cone) are local searches costing ~1 s each at full effort: each
    is first fitted with
    :data:`SCREEN_OPTIONS` (~0.05 s), and the best screened one is refitted with
    :data:`REFINE_OPTIONS` (updated by ``options``) when its area is within
    :data:`REFINE_RATIO` of the best convex area. On pour-in value sets every sector
    that a full fit makes smaller than the hull screened below 0.41 x the hull's area
    (``benchmarks/deduce.py``); most sectors are several times the hull's area.
    Runs in worker processes (plain arguments and result).
    """
    reduced = _reduce_points(points)
    has_hull = "convex_hull" in kinds
    best: Region | None = None
    best_area = float("inf")

    def consider(region: Region) -> None:
        nonlocal best, best_area
        area = region.surface_area()
        if area < best_area:
            best, best_area = region, area

    for kind in kinds:
        if kind in _CONVEX_KINDS and not (has_hull and kind in ("box", "hypercube")):
            consider(fit_best(reduced, kinds=(kind,), options=options))
    convex_area = best_area
    screened = [
        fit_best(points, kinds=(kind,), options={kind: SCREEN_OPTIONS})
        for kind in kinds
        if kind not in _CONVEX_KINDS
    ]
    if screened:
        top = min(screened, key=lambda r: r.surface_area())
        for r in screened:
            consider(r)
        if top.surface_area() < REFINE_RATIO * convex_area:
            opts = {top.kind: {**REFINE_OPTIONS, **options.get(top.kind, {})}}
            consider(fit_best(points, kinds=(top.kind,), options=opts))
    if best is None:
        raise PbdError(f"deduce: no region kind of {tuple(kinds)} fits {points.shape[1]}-D values")
    return _take_in(best, points).to_dict()


def _take_in(region: Region, points: NDArray[np.float64]) -> Region:
    """``region`` enlarged just enough to hold ``points`` (a fit's rounding may leave a training
    value a hair outside). Only points outside are measured: exact distances to dilated hulls
    are costly."""
    out = ~np.asarray(region.contains(points), dtype=bool)
    if not out.any():
        return region
    d = float(np.max(region.distance(points[out])))
    return region.enlarge(d * (1 + 1e-6) + 1e-12) if d > 0 else region


def _fit_all(
    jobs: Sequence[tuple[NDArray[np.float64], Sequence[str]]],
    options: Mapping[str, Mapping[str, Any]],
    executor: Executor | None,
    progress: Callable[[Iterable[Any]], Iterable[Any]],
) -> list[Region]:
    opts = {k: dict(v) for k, v in dict(options).items()}
    if executor is None:
        dicts = [_fit_region(p, k, opts) for p, k in progress(jobs)]
    else:
        futures = [executor.submit(_fit_region, p, tuple(k), opts) for p, k in jobs]
        dicts = [f.result() for f in progress(futures)]
    return [region_from_dict(d) for d in dicts]


# --- the deduction ------------------------------------------------------------------------------


def _node_ids(n: int) -> list[str]:
    return [f"n{i}" for i in range(n)]


def _segments_table(segs: Sequence[Any]) -> NDArray[np.float64]:
    """``(demos, points, 3)``: t_min, t_max, t_avg of every point, s on each demo's clock."""
    return np.array([[[p.t_min, p.t_max, p.t_avg] for p in d.points] for d in segs])


def _object_frames(world: DemoWorld, inst: str) -> list[str]:
    """The database frames of one instance, and the instance frame itself unless a frame of the
    base link coincides with it (e.g. ``bottom``), which would only duplicate constraints."""
    model = world.scene.models[inst]
    own = [f"{inst}/{fid.split('/', 1)[1]}" for fid in model.frames]
    same = any(
        model.frame_links[fid] == model.links[0].name and np.allclose(T, np.eye(4), atol=1e-9)
        for fid, T in model.frames.items()
    )
    return [*([] if same else [inst]), *own]


def _sample_steps(ix: NDArray[np.int64], n: int) -> NDArray[np.int64]:
    """``n`` evenly spaced entries of ``ix`` (all if fewer)."""
    pick = np.unique(np.linspace(0, ix.size - 1, max(int(n), 1)).round().astype(int))
    return ix[pick]


@dataclass(frozen=True, eq=False)
class DemoSet:
    """The accepted demonstrations prepared for deduction (and for checking a model on them).

    Attributes
    ----------
    worlds : tuple of DemoWorld
        World states with start frames ``start@n_k/...`` for every node but the sink.
    derived : tuple of DerivedStreams
    table : ndarray, shape (demos, points, 3)
        ``t_min, t_max, t_avg`` of every segmentation point, s (derived clock).
    nodes : tuple of str
        ``n0 ... n_{P-1}``.
    use_glove, use_tactile : dict of str to bool
        Per hand, whether every demonstration has the modality.
    notes : tuple of str
    object_frames : dict of str to list of str
        Database frames of each scene instance (constrained frames e1, references, start
        frames).
    reference_frames : dict of str to list of str
        ``object_frames`` plus the contact frames on each instance (references e2, e3 only:
        a contact frame describes where something touched the object, not how it moved).
    moving : tuple of str
        Instances that move in some demonstration.
    start_sources : tuple of str
        Frames that get start frames (those of moving instances).
    contact_frames : tuple of ContactFrameSpec
        The contact frames in use.
    """

    worlds: tuple[DemoWorld, ...]
    derived: tuple[DerivedStreams, ...]
    table: NDArray[np.float64]
    nodes: tuple[str, ...]
    use_glove: dict[str, bool]
    use_tactile: dict[str, bool]
    notes: tuple[str, ...]
    object_frames: dict[str, list[str]]
    reference_frames: dict[str, list[str]]
    moving: tuple[str, ...]
    start_sources: tuple[str, ...]
    contact_frames: tuple[ContactFrameSpec, ...] = ()
    segment_moving: tuple[frozenset[str], ...] = ()

    def windows(self, k: int, section: str) -> list[NDArray[np.int64]]:
        """Per demonstration the clock steps of segment ``k``'s arc ``(t_k^min, t_{k+1}^min)``
        or goal ``(t_{k+1}^min, t_{k+1}^max)`` (``section`` ``"arc"`` or ``"node"``)."""
        t = self.table
        if section == "arc":
            return [
                w.steps(float(t[j, k, 0]), float(t[j, k + 1, 0])) for j, w in enumerate(self.worlds)
            ]
        return [
            w.steps(float(t[j, k + 1, 0]), float(t[j, k + 1, 1])) for j, w in enumerate(self.worlds)
        ]


def prepare_demos(
    derived_demos: Mapping[str, DerivedStreams] | Sequence[DerivedStreams],
    segmentation: Any,
    contact_frames: Sequence[ContactFrameSpec] = (),
    *,
    hands: Sequence[str],
    params: DeduceParams | Mapping[str, Any] | None = None,
    scene_path: str | None = None,
) -> DemoSet:
    """World states of the accepted demonstrations (steps 1–2 of the module docstring).

    Raises
    ------
    PbdError
        No accepted demonstration, differing point counts, missing derived streams or wrist
        trackers, demonstrations with different scene objects.
    """
    p = params if isinstance(params, DeduceParams) else DeduceParams.from_mapping(params)
    hands = tuple(hands)
    contact_frames = [
        cf
        for cf in as_contact_frame_specs(contact_frames)
        if p.contact_frame_bodies == "all"
        or not cf.o1
        or not is_hand_body(hand_body_frame(cf.o1))
        or hand_body_frame(cf.o1).endswith(".tip")
    ]
    segs = _accepted(segmentation)
    ids = [d.demo_id for d in segs]
    derived = _match_demos(derived_demos, ids)
    table = _segments_table(segs)
    nodes = _node_ids(table.shape[1])

    # Use only what every demonstration of a hand has, so every constraint can be evaluated
    # on every demonstration.
    notes: list[str] = []
    use_glove = {h: True for h in hands}
    use_tactile = {h: True for h in hands}
    for d in derived:
        miss = _modalities(d)
        for h in hands:
            if "glove" in miss or f"glove/{h}" in miss or h not in d.synced.gloves:
                use_glove[h] = False
            if "tactile" in miss or h not in d.synced.forces:
                use_tactile[h] = False
    for h in hands:
        if not use_glove[h]:
            use_tactile[h] = False
            notes.append(
                f"{h}: no data glove in every demonstration: no fingertip, force, preshape or "
                "grasp-quality constraints; labels from palm-object proximity only"
            )
        elif not use_tactile[h]:
            notes.append(f"{h}: no tactile sensors in every demonstration: no force constraints")

    worlds: list[DemoWorld] = []
    for did, d in zip(ids, derived, strict=True):
        worlds.append(
            build_demo_world(
                d,
                demo_id=did,
                scene=demo_scene(d, scene_path),
                sides=hands,
                contact_frames=contact_frames,
                use_glove=[h for h in hands if use_glove[h]],
                use_tactile=[h for h in hands if use_tactile[h]],
                min_motion=p.min_motion,
                min_rotation=p.min_rotation,
            )
        )
    names = worlds[0].scene.names
    for w in worlds[1:]:
        if w.scene.names != names:
            raise PbdError(
                f"deduce: demonstration {w.demo_id!r} has scene objects {list(w.scene.names)}, "
                f"{worlds[0].demo_id!r} has {list(names)}"
            )
    moving = sorted(set().union(*(w.moving for w in worlds)))
    obj_frames = {i: _object_frames(worlds[0], i) for i in names}
    ref_frames = {
        i: [*obj_frames[i], *(cf.id for cf in contact_frames if cf.parent == i)] for i in names
    }
    start_src = [f for i in moving for f in obj_frames[i]]
    # Per segment, the instances that move in it in some demonstration: a start frame of an
    # object that stays put through the segment equals the object's frame there.
    seg_moving = tuple(
        frozenset(
            i
            for i in moving
            if any(
                w.moves(
                    i,
                    w.steps(float(table[j, k, 0]), float(table[j, k + 1, 1])),
                    p.min_motion,
                    p.min_rotation,
                )
                for j, w in enumerate(worlds)
            )
        )
        for k in range(len(nodes) - 1)
    )
    worlds = [
        w.with_start_frames(
            {nodes[k]: float(table[j, k, 0]) for k in range(len(nodes) - 1)}, start_src
        )
        for j, w in enumerate(worlds)
    ]
    return DemoSet(
        contact_frames=tuple(contact_frames),
        worlds=tuple(worlds),
        derived=tuple(derived),
        table=table,
        nodes=tuple(nodes),
        use_glove=use_glove,
        use_tactile=use_tactile,
        notes=tuple(notes),
        object_frames=obj_frames,
        reference_frames=ref_frames,
        moving=tuple(moving),
        start_sources=tuple(start_src),
        segment_moving=seg_moving,
    )


def training_violations(
    graph: StrategyGraph,
    demos: DemoSet,
    tol: float = 1e-9,
    grasp_quality_samples: int = DeduceParams.grasp_quality_samples,
) -> list[str]:
    """Constraints of ``graph`` that a training demonstration violates on its window.

    Node ``n_i`` constraints are checked on ``(t_i^min, t_i^max)``, arc ``n_k -> n_{k+1}``
    constraints on ``(t_k^min, t_{k+1}^min)``, and the temporal constraints on the segmentation
    times. Values that are not measured (a contact pair outside Δx on some steps, grasp
    quality off its sampled steps) are skipped. ``graph`` must have the nodes of ``demos``.

    Returns
    -------
    list of str
        ``"<demo>: <constraint id>: <count> of <n> steps outside (max distance d)"``.
    """
    out: list[str] = []
    index = {n: i for i, n in enumerate(demos.nodes)}
    t0 = np.array([w.times[0] for w in demos.worlds])
    for j, w in enumerate(demos.worlds):
        tmin, tmax = demos.table[j, :, 0] - t0[j], demos.table[j, :, 1] - t0[j]
        for n in graph.nodes:
            i = index[n.id]
            if tmin[i] < n.time[0] - tol or tmax[i] > n.time[1] + tol:
                out.append(f"{w.demo_id}: {n.id}.time {n.time} misses [{tmin[i]}, {tmax[i]}]")
        for a in graph.arcs:
            k = index[a.from_node]
            for dur in (tmin[k + 1] - tmin[k], tmax[k + 1] - tmax[k]):
                if not a.duration[0] - tol <= dur <= a.duration[1] + tol:
                    out.append(f"{w.demo_id}: {a.id}.duration {a.duration} misses {dur}")
    groups: dict[tuple[int, str], list[Constraint]] = {}
    for loc in graph.locate_constraints():
        if loc.kind == "node":
            key = (index[loc.owner] - 1, "node")
        else:
            key = (index[graph.arc(loc.owner).from_node], "arc")
        groups.setdefault(key, []).append(loc.constraint)
    for (k, section), cs in groups.items():
        for w, ix in zip(demos.worlds, demos.windows(k, section), strict=True):
            state = CachedWorldState(w.subset(ix))
            for c in cs:
                steps = ix
                if isinstance(c, GraspQualityConstraint):
                    steps = _sample_steps(ix, grasp_quality_samples)
                    gw = w.with_grasp_qualities([(c.frames[0], c.hand, steps)])
                    v = c.value(gw.subset(steps))
                else:
                    v = c.value(state)
                finite = np.all(np.isfinite(v), axis=1)
                bad = finite & ~c.contains_values(v, tol)
                if bad.any():
                    d = float(np.max(c.distance_of_values(v[bad])))
                    out.append(
                        f"{w.demo_id}: {c.id}: {int(bad.sum())} of {steps.size} steps outside "
                        f"(max distance {d:.3g})"
                    )
    return out


def deduce(
    derived_demos: Mapping[str, DerivedStreams] | Sequence[DerivedStreams],
    segmentation: Any,
    contact_frames: Sequence[ContactFrameSpec] = (),
    task: Any = None,
    **kwargs: Any,
) -> StrategyGraph:
    """Deduce the preliminary strategy graph (module docstring); see :func:`deduce_with_report`."""
    return deduce_with_report(derived_demos, segmentation, contact_frames, task, **kwargs)[0]


def deduce_with_report(
    derived_demos: Mapping[str, DerivedStreams] | Sequence[DerivedStreams],
    segmentation: Any,
    contact_frames: Sequence[ContactFrameSpec] = (),
    task: Any = None,
    *,
    constraint_set: int | None = None,
    hands: Sequence[str] | None = None,
    name: str | None = None,
    params: DeduceParams | Mapping[str, Any] | None = None,
    scene_path: str | None = None,
    executor: Executor | None = None,
    n_jobs: int = 1,
    progress: bool = False,
    created: str | None = None,
    inputs: Sequence[tuple[str, str]] = (),
) -> tuple[StrategyGraph, DeductionReport]:
    """Deduce the preliminary strategy graph and report labels and counts.

    Parameters
    ----------
    derived_demos : mapping of str to DerivedStreams, or sequence
        Derived demonstrations by demo id (a sequence is keyed by ``pbd.demo`` metadata, else
        ``demo_000``... in order).
    segmentation : SegmentationResult or sequence of DemoSegmentation
        Only accepted demonstrations are used; all must have the same number of points.
    contact_frames : sequence of ContactFrameSpec
    task : pbd.tasks.Task, optional
        Supplies ``constraint_set``, ``hands``, ``name``, ``params["deduce"]`` and the scene used
        for demonstrations without a ``scene.yaml`` attachment.
    constraint_set, hands, name, params, scene_path
        Override the task's values (needed without a task).
    executor : concurrent.futures.Executor, optional
        Where region fits run; else a process pool of ``n_jobs`` workers when ``n_jobs > 1``,
        else in this process.
    progress : bool
        Show tqdm bars over segments and region fits.
    created : str, optional
        ISO time for provenance (default now, UTC).
    inputs : sequence of (path, sha256)
        Input files for provenance.

    Returns
    -------
    graph : StrategyGraph
    report : DeductionReport
    """
    if task is not None:
        constraint_set = constraint_set if constraint_set is not None else task.constraint_set
        hands = hands if hands is not None else task.hands
        name = name if name is not None else task.name
        if params is None:
            params = dict(task.params.get("deduce", {}) or {})
        if scene_path is None:
            from pbd.world import scene_path as _scene_path

            scene_path = str(_scene_path(task.scene))
    if constraint_set not in (1, 2):
        raise PbdError(f"deduce: constraint_set must be 1 or 2, got {constraint_set!r}")
    if not hands:
        raise PbdError("deduce: no hands given (task key `hands`)")
    hands = tuple(hands)
    p = params if isinstance(params, DeduceParams) else DeduceParams.from_mapping(params)
    name = name or "task"

    from tqdm import tqdm

    def bar(it: Iterable[Any], **kw: Any) -> Iterable[Any]:
        return tqdm(it, disable=not progress, leave=False, **kw)

    ds = prepare_demos(
        derived_demos,
        segmentation,
        contact_frames,
        hands=hands,
        params=p,
        scene_path=scene_path,
    )
    worlds, table, nodes, derived = list(ds.worlds), ds.table, list(ds.nodes), ds.derived
    contact_frames = ds.contact_frames
    ids = [w.demo_id for w in worlds]
    n_points = len(nodes)
    use_glove, use_tactile, notes = ds.use_glove, ds.use_tactile, list(ds.notes)
    names = worlds[0].scene.names
    obj_frames = ds.object_frames
    start_src = ds.start_sources
    ori_refs = ([WORLD] if p.world_frame else []) + [i for i in names if i not in ds.moving]
    seg_moving = ds.segment_moving or tuple(frozenset(ds.moving) for _ in range(n_points - 1))
    cf_segment = {cf.id: _contact_frame_segment(cf.id) for cf in contact_frames}

    def refs_of(inst: str, k: int) -> list[str]:
        # A contact frame says where something touched the object in its own segment; set 1
        # models no fingertips (§4.2.3), so it keeps only the object-object contact frames.
        return [
            *obj_frames[inst],
            *(
                cf.id
                for cf in contact_frames
                if cf.parent == inst
                and cf_segment[cf.id] in (None, k)
                and (constraint_set == 2 or not cf.o1 or not is_hand_body(hand_body_frame(cf.o1)))
            ),
        ]

    # -- labels -------------------------------------------------------------------------------
    labels: list[dict[str, SegmentLabel]] = []
    for k in range(n_points - 1):
        per_hand: dict[str, SegmentLabel] = {}
        for h in hands:
            first, last = [], []
            for j, w in enumerate(worlds):
                for t, out in ((table[j, k, 0], first), (table[j, k + 1, 1], last)):
                    step = w.step_at(float(t))
                    cls = None
                    g = derived[j].grasp_classes.get(h)
                    if use_glove[h] and g is not None and len(g) == w.n:
                        cls = g[step]
                    out.append(HandObservation(w.hand_object_distances(h, step), cls))
            per_hand[h] = vote_label(first, last, constraint_set, p.delta_contact)
        labels.append(per_hand)

    # -- templates per segment ------------------------------------------------------------------
    arcs_ids = [f"{nodes[k]}->{nodes[k + 1]}" for k in range(n_points - 1)]
    sections: list[tuple[str, int, str, list[_Template]]] = []  # (owner, k, "arc"/"node", tpls)
    extras: list[tuple[str, int, str, Any]] = []  # goal constraints built directly
    removed = 0
    for k in bar(range(n_points - 1), desc="deduce: segments"):
        starts = [
            start_frame_id(nodes[k], f) for f in start_src if f.partition("/")[0] in seg_moving[k]
        ]
        ref_frames = {i: refs_of(i, k) for i in names}
        scene_refs = [f for i in names for f in ref_frames[i]] + ([WORLD] if p.world_frame else [])
        tpls: list[_Template] = []
        pressing: dict[str, set[str]] = {}
        for h in hands:
            lab = labels[k][h]
            wrist = f"{h}/wrist"
            if lab.label == "Free":
                tpls += _cartesian([wrist], scene_refs, ori_refs, p.order3)
            elif lab.label in ("Pick", "Place") and lab.grasped is not None:
                tpls += _cartesian([wrist], ref_frames[lab.grasped], ori_refs, p.order3)
            elif lab.label == "Transport" and lab.grasped is not None:
                tpls += _cartesian(obj_frames[lab.grasped], scene_refs + starts, ori_refs, p.order3)
            elif lab.label == "Constrained":
                tpls += _cartesian([wrist], scene_refs + starts, ori_refs, p.order3)
                for finger, obj in _force_fingers(worlds, table, k, h, use_tactile[h], p):
                    pressing.setdefault(h, set()).add(finger)
                    tip, force = f"{h}/{finger}.tip", f"{h}/{finger}.force"
                    for r in ref_frames[obj]:
                        tpls.append(_Template("force", (force, r, r)))
                        tpls.append(_Template("position", (tip, r, r)))
                        tpls.append(_Template("position", (tip, r, tip)))
                    tpls += _cartesian(obj_frames[obj], scene_refs + starts, ori_refs, p.order3)
        uniq: dict[tuple[Any, ...], _Template] = {}
        for t in tpls:
            bodies = {worlds[0].body_of.get(f, f) for f in t.frames}
            if len(bodies) == 1:
                removed += 1
                continue
            uniq.setdefault(t.key(), t)
        tpls = list(uniq.values())
        for section in ("arc", "node"):
            owner = arcs_ids[k] if section == "arc" else nodes[k + 1]
            windows = [
                (table[j, k, 0], table[j, k + 1, 0])
                if section == "arc"
                else (table[j, k + 1, 0], table[j, k + 1, 1])
                for j in range(len(worlds))
            ]
            contact = _contact_templates(worlds, windows, labels[k], constraint_set, pressing, p)
            sections.append((owner, k, section, tpls + contact))
        for h in hands:
            lab = labels[k][h]
            if not use_glove[h]:
                continue
            if constraint_set == 1 and lab.label == "Pick" and lab.grasped is not None:
                extras.append((nodes[k + 1], k, "grasp_quality", (lab.grasped, h)))
            if lab.label in ("Free", "Place"):
                extras.append((nodes[k + 1], k, "preshape", (h, lab.grasp_class_end)))

    # -- values and regions ---------------------------------------------------------------------
    windows_of = {
        (k, sec): ds.windows(k, sec) for k in range(n_points - 1) for sec in ("arc", "node")
    }
    gq_requests: dict[int, list[tuple[str, str, NDArray[np.int64]]]] = {}
    for _owner, k, kind, arg in extras:
        if kind == "grasp_quality":
            obj, h = arg
            for j in range(len(worlds)):
                ix = _sample_steps(windows_of[(k, "node")][j], p.grasp_quality_samples)
                gq_requests.setdefault(j, []).append((obj, h, ix))
    worlds = [w.with_grasp_qualities(gq_requests.get(j, [])) for j, w in enumerate(worlds)]

    # Many value sets coincide (frames of one rigid body with the same orientation give the
    # same orientation values): fit each distinct set once (to 1e-12) and reuse the region.
    jobs: list[tuple[NDArray[np.float64], Sequence[str]]] = []
    job_of: dict[tuple[Any, ...], int] = {}
    pending: list[tuple[str, Constraint, NDArray[np.float64], int]] = []
    equivalent = 0
    for owner, k, section, tpls in sections:
        states = [
            CachedWorldState(w.subset(ix))
            for w, ix in zip(worlds, windows_of[(k, section)], strict=True)
        ]
        seen: set[tuple[Any, ...]] = set()
        for t in tpls:
            probe = _probe(t, _constraint_id(owner, t))
            vals = np.concatenate([probe.value(s) for s in states])
            vals = vals[np.all(np.isfinite(vals), axis=1)]
            if vals.shape[0] == 0:
                continue
            # Same type and the same values on every training step up to a constant offset
            # (orientations of two frames of one body with the same axes; positions relative
            # to two such frames): one constraint says it all, its region shifted.
            rel = vals - vals[:1] if t.type == "position" else vals
            same = (t.type, vals.shape, np.round(rel, 9).tobytes())
            if same in seen:
                equivalent += 1
                continue
            seen.add(same)
            kinds = tuple(p.kinds[t.type])
            key = (kinds, vals.shape, np.round(vals, 12).tobytes())
            if key not in job_of:
                job_of[key] = len(jobs)
                jobs.append((vals, kinds))
            pending.append((owner, probe, vals, job_of[key]))
    pool: Executor | None = executor
    own_pool = None
    if pool is None and n_jobs > 1 and len(jobs) > 1:
        own_pool = pool = ProcessPoolExecutor(max_workers=n_jobs)
    try:
        regions = _fit_all(
            jobs, p.fit_options, pool, lambda it: bar(it, desc="deduce: regions", total=len(jobs))
        )
    finally:
        if own_pool is not None:
            own_pool.shutdown()
    log.info("deduce: %d constraints, %d distinct value sets fitted", len(pending), len(jobs))
    by_owner: dict[str, list[Constraint]] = {}
    tracked = {i for i in names if any(w.state.poses[i].ndim == 3 for w in worlds)}
    parents = {cf.id: cf.parent for cf in contact_frames}
    for owner, probe, vals, job in pending:
        region = _take_in(regions[job], vals)
        margin = _noise_margin(probe, vals, tracked, parents, p)
        if margin > 0:
            region = region.enlarge(margin)
        by_owner.setdefault(owner, []).append(replace(probe, region=region))

    for owner, k, kind, arg in extras:
        idx = windows_of[(k, "node")]
        if kind == "grasp_quality":
            obj, h = arg
            q = np.concatenate(
                [w.state.grasp_qualities[(obj, h)][ix] for w, ix in zip(worlds, idx, strict=True)]
            )
            lo = float(np.nanmin(q)) if np.isfinite(q).any() else 0.0
            c = GraspQualityConstraint(
                id=f"{owner}.grasp_quality.{obj}.{h}",
                frames=(obj,),
                hand=h,
                region=Hypercube([0.0], [max(lo, 0.0)], [max(p.grasp_quality_max, lo)]),
            )
        else:
            h, cls = arg
            joints = hand_model(h).joint_names
            vals = np.concatenate(
                [w.state.joint_values(joints)[ix] for w, ix in zip(worlds, idx, strict=True)]
            )
            if cls is not None and cls in GRASP_PROTOTYPES:
                vals = np.vstack([vals, np.asarray(GRASP_PROTOTYPES[cls])[None]])
            c = ConfigurationConstraint(
                id=f"{owner}.configuration.{h}.{cls or 'preshape'}",
                frames=(h,),
                joints=joints,
                region=Hypercube.fit(vals),
            )
        by_owner.setdefault(owner, []).append(c)

    # -- temporal constraints and the graph ---------------------------------------------------
    t0 = np.array([w.times[0] for w in worlds])[:, None]
    tmin, tmax = table[:, :, 0] - t0, table[:, :, 1] - t0
    graph_nodes = [
        Node(
            id=nodes[i],
            time=(float(tmin[:, i].min()), float(tmax[:, i].max())),
            constraints=tuple(by_owner.get(nodes[i], ())),
        )
        for i in range(n_points)
    ]
    graph_arcs = []
    for k in range(n_points - 1):
        lo = float(max(0.0, (tmin[:, k + 1] - tmax[:, k]).min()))
        hi = float((tmax[:, k + 1] - tmin[:, k]).max())
        graph_arcs.append(
            Arc(
                from_node=nodes[k],
                to_node=nodes[k + 1],
                duration=(lo, hi),
                constraints=tuple(by_owner.get(arcs_ids[k], ())),
            )
        )
    used = {f for n in graph_nodes for c in n.constraints for f in c.frames}
    used |= {f for a in graph_arcs for c in a.constraints for f in c.frames}
    frames = _frame_records(used, worlds[0], contact_frames)

    label_doc = {arcs_ids[k]: {h: labels[k][h].label for h in hands} for k in range(n_points - 1)}
    grasped_doc = {
        arcs_ids[k]: {h: labels[k][h].grasped for h in hands if labels[k][h].grasped}
        for k in range(n_points - 1)
    }
    prov = Provenance(
        stage="deduce",
        inputs=tuple(inputs),
        params={
            **p.to_dict(),
            "constraint_set": int(constraint_set),
            "hands": list(hands),
            "demos": list(ids),
            "labels": label_doc,
            "grasped": {k: v for k, v in grasped_doc.items() if v},
            "supported": {
                "glove": [h for h in hands if use_glove[h]],
                "tactile": [h for h in hands if use_tactile[h]],
            },
            "missing_modalities": {
                i: sorted(_modalities(d)) for i, d in zip(ids, derived, strict=True)
            },
            "notes": notes,
        },
        code=pbd.__version__,
        created=created or datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    )
    graph = StrategyGraph(
        name=name,
        nodes=tuple(graph_nodes),
        arcs=tuple(graph_arcs),
        frames=tuple(frames),
        provenance=prov,
    )
    counts: dict[str, int] = {}
    by_label: dict[str, int] = {}
    for loc in graph.locate_constraints():
        counts[loc.constraint.kind] = counts.get(loc.constraint.kind, 0) + 1
        k = arcs_ids.index(loc.owner) if loc.kind == "arc" else nodes.index(loc.owner) - 1
        key = "+".join(labels[k][h].label for h in hands)
        by_label[key] = by_label.get(key, 0) + 1
    report = DeductionReport(
        labels=label_doc,
        grasped={k: dict(v) for k, v in grasped_doc.items()},
        counts=dict(sorted(counts.items())),
        counts_by_label=dict(sorted(by_label.items())),
        removed_trivial=removed,
        removed_equivalent=equivalent,
        notes=tuple(notes),
    )
    return graph, report


def _frame_noise(
    frame: str, tracked: set[str], parents: Mapping[str, str], p: DeduceParams
) -> tuple[float, float]:
    """Per-axis measurement noise (position m, orientation rad) of a frame's pose."""
    if frame == WORLD:
        return 0.0, 0.0
    if frame.startswith("start@"):  # frozen at one step: that step's noise
        return _frame_noise(frame.split("/", 1)[1], tracked, parents, p)
    if frame in parents:
        return _frame_noise(parents[frame], tracked, parents, p)
    inst = frame.partition("/")[0]
    if inst in ("left", "right"):
        return p.tracker_noise
    return p.vision_noise if inst in tracked else (0.0, 0.0)


def _noise_margin(
    c: Constraint,
    vals: NDArray[np.float64],
    tracked: set[str],
    parents: Mapping[str, str],
    p: DeduceParams,
) -> float:
    """How far to enlarge a pose region for the measurement noise of its frames.

    ``noise_sigmas`` times the noise of the value: position ``p_e1 - p_e2`` in e3's axes
    gets both positions' noise plus e3's orientation noise times the lever ``|value|``;
    orientation and direction values get the orientation noise of e1 and e3. Other types
    (forces, contacts, configurations) are not enlarged.
    """
    if p.noise_sigmas <= 0 or c.kind not in ("position", "orientation", "direction"):
        return 0.0
    e1, e2, e3 = (tuple(c.frames) + (c.frames[-1],) * 3)[:3]
    n1, n2, n3 = (_frame_noise(f, tracked, parents, p) for f in (e1, e2, e3))
    if c.kind == "position":
        lever = float(np.max(np.linalg.norm(vals, axis=1))) if vals.size else 0.0
        sigma = n1[0] + n2[0] + n3[1] * lever
    else:
        sigma = n1[1] + n3[1]
    return float(p.noise_sigmas * sigma)


def _contact_frame_segment(frame_id: str) -> int | None:
    """Segment index of a contact frame id ``contact/<o1>@<o2>/s<k>`` (None without one)."""
    m = re.search(r"/s(\d+)$", frame_id)
    return int(m.group(1)) if m else None


def _force_fingers(
    worlds: Sequence[DemoWorld],
    table: NDArray[np.float64],
    k: int,
    side: str,
    tactile: bool,
    p: DeduceParams,
) -> list[tuple[str, str]]:
    """Fingers of ``side`` with measured force on segment ``k`` and the object each touches.

    A finger qualifies when its force exceeds ``force_threshold`` on at least
    ``force_support`` of the segment's steps (pooled) and one of its links is in contact with
    an object in the segment; the touched object is the one it touches on most steps.
    """
    if not tactile:
        return []
    out = []
    for finger in FINGERS:
        fid = f"{side}/{finger}.force"
        strong, total = 0, 0
        touch: dict[str, int] = {}
        for j, w in enumerate(worlds):
            ix = w.steps(float(table[j, k, 0]), float(table[j, k + 1, 1]))
            if fid not in w.state.forces:
                return []
            mag = np.linalg.norm(w.state.forces[fid][ix], axis=1)
            strong += int(np.sum(mag > p.force_threshold))
            total += ix.size
            for (a, b), mask in w.contact_steps.items():
                sf = hand_body_side_finger(a)
                if sf == (side, finger) and not is_hand_body(b):
                    touch[b] = touch.get(b, 0) + int(mask[ix].sum())
        touch = {o: c for o, c in touch.items() if c > 0}
        if total and strong >= p.force_support * total and touch:
            best = max(touch.values())
            out.append((finger, sorted(o for o, c in touch.items() if c == best)[0]))
    return out


def _contact_templates(
    worlds: Sequence[DemoWorld],
    windows: Sequence[tuple[float, float]],
    labels: Mapping[str, SegmentLabel],
    constraint_set: int,
    pressing: Mapping[str, set[str]],
    p: DeduceParams,
) -> list[_Template]:
    """Contact constraints of one window (module docstring, rule 4).

    Hand–object pairs (set 2 only) are kept for the links of fingers with measured force.
    """
    labs = {h: s.label for h, s in labels.items()}
    if constraint_set == 1:
        if not any(v in ("Pick", "Place", "Transport") for v in labs.values()):
            return []
    elif not any(v == "Constrained" for v in labs.values()):
        return []
    support: dict[tuple[str, str], int] = {}
    total = 0
    for w, (lo, hi) in zip(worlds, windows, strict=True):
        ix = w.steps(float(lo), float(hi))
        total += ix.size
        for pair, mask in w.contact_steps.items():
            support[pair] = support.get(pair, 0) + int(mask[ix].sum())
    out = []
    for (a, b), cnt in sorted(support.items()):
        if cnt < p.contact_support * total:
            continue
        # Every demonstration must carry the pair, or its state cannot answer the query.
        if not all((a, b) in w.contact_steps for w in worlds):
            continue
        hand = hand_body_side_finger(a) or hand_body_side_finger(b)
        if hand is not None:
            side, finger = hand
            if constraint_set == 1 or labs.get(side) != "Constrained":
                continue
            if finger not in pressing.get(side, set()):
                continue
        out.append(_Template("contact_distance", (a, b)))
        out.append(_Template("contact_direction", (a, b)))
    return out


_KIND_ORDER = {"world": 0, "object": 1, "contact": 2, "start": 3, "human": 4, "force": 5}


def _frame_records(
    used: set[str], world: DemoWorld, contact_frames: Sequence[ContactFrameSpec]
) -> list[Frame]:
    """Frame records for every used frame and the frames they hang from."""
    cfs = {cf.id: cf for cf in contact_frames}
    records: dict[str, Frame] = {}
    todo = sorted(used)
    models = world.scene.models
    while todo:
        f = todo.pop()
        if f in records:
            continue
        if f == WORLD:
            rec = Frame(id=WORLD, kind="world")
        elif f.startswith("start@"):
            node, _, of = f[len("start@") :].partition("/")
            rec = Frame(id=f, kind="start", of=of, node=node)
            todo.append(of)
        elif f in cfs:
            cf = cfs[f]
            rec = Frame(
                id=f,
                kind="contact",
                parent=cf.parent,
                pose=tuple(pose_from_transform(cf.T_parent_frame)),
                features=dict(cf.features) or None,
            )
            todo.append(cf.parent)
        elif f in models:
            rec = Frame(id=f, kind="object")
        elif f.partition("/")[0] in models:
            inst, _, local = f.partition("/")
            model = models[inst]
            T = model.frames[f"{model.name}/{local}"]
            rec = Frame(id=f, kind="object", parent=inst, pose=tuple(pose_from_transform(T)))
            todo.append(inst)
        elif f in ("left", "right"):
            rec = Frame(id=f, kind="human")
        elif f.endswith(".force"):
            tip = f.removesuffix(".force") + ".tip"
            rec = Frame(id=f, kind="force", parent=tip)
            todo.append(tip)
        elif f.endswith("/wrist"):
            side = f.partition("/")[0]
            rec = Frame(id=f, kind="human", parent=side)
            todo.append(side)
        else:
            side = f.partition("/")[0]
            rec = Frame(id=f, kind="human", parent=f"{side}/wrist")
            todo.append(f"{side}/wrist")
        records[f] = rec
    return sorted(records.values(), key=lambda r: (_KIND_ORDER.get(r.kind, 9), r.id))
