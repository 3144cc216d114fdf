"""Region construction by kind: ``from_dict``, ``fit`` and the bag of algorithms ``fit_best``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from numpy.typing import ArrayLike

from pbd._errors import ValidationError
from pbd.regions._base import Region
from pbd.regions._common import check_keys
from pbd.regions._composite import Intersection, Union
from pbd.regions._kinds import LEAF_KINDS
from pbd.spatial import check_points

_COMPOSITES: dict[str, type[Region]] = {"union": Union, "intersection": Intersection}
_CLASSES: dict[str, type[Region]] = {**LEAF_KINDS, **_COMPOSITES}

#: Every region ``type`` understood by :func:`from_dict` and :func:`fit`.
KINDS: tuple[str, ...] = tuple(_CLASSES)

#: Kinds :func:`fit_best` tries by default in R^3 (time-independent ones; §4.2.4).
BAG_3D: tuple[str, ...] = ("hypercube", "box", "sphere", "cone", "cylinder", "convex_hull")


def from_dict(d: Mapping[str, Any], path: str = "region") -> Region:
    """Build a region from its dict form (``Region.to_dict``), validating every parameter.

    Parameters
    ----------
    d : mapping
        ``{"type": kind, ...}`` as in the shared region format.
    path : str
        Where ``d`` sits in its document (e.g. ``nodes[0].constraints[2].region``); error
        messages name ``path.key``.

    Raises
    ------
    ValidationError
        Unknown type, missing or unknown keys, wrong shapes or bad ranges, e.g.
        ``region.radius: r0 must be <= r1``.
    """
    if not isinstance(d, Mapping):
        raise ValidationError(f"expected a mapping, got {type(d).__name__}", where=path)
    if "type" not in d:
        raise ValidationError("missing key", where=f"{path}.type")
    kind = d["type"]
    if not isinstance(kind, str) or kind not in _CLASSES:
        raise ValidationError(
            f"unknown region type {kind!r} (expected one of {', '.join(KINDS)})",
            where=f"{path}.type",
        )
    if kind in _COMPOSITES:
        check_keys(d, ("regions",), path)
        items = d["regions"]
        if not isinstance(items, Sequence) or isinstance(items, str) or not items:
            raise ValidationError("expected a non-empty list of regions", where=f"{path}.regions")
        parts = [from_dict(r, f"{path}.regions[{i}]") for i, r in enumerate(items)]
        dims = [p.dim for p in parts]
        if len(set(dims)) != 1:
            raise ValidationError(
                f"regions must have equal dimension, got {dims}", where=f"{path}.regions"
            )
        return _COMPOSITES[kind](parts)
    try:
        return LEAF_KINDS[kind]._from_dict(d, path)
    except ValueError as exc:  # a rule the per-key checks did not name
        raise ValidationError(str(exc), where=path) from None


def fit(kind: str, points: ArrayLike, **opts: Any) -> Region:
    """Fit a region of ``kind`` to ``points`` ``(n, k)`` (see each class's ``fit``)."""
    if kind not in _CLASSES:
        raise ValueError(f"unknown region kind {kind!r}; expected one of {KINDS}")
    return _CLASSES[kind].fit(points, **opts)


def fit_best(
    points: ArrayLike,
    kinds: Sequence[str] | None = None,
    options: Mapping[str, Mapping[str, Any]] | None = None,
) -> Region:
    """The bag of algorithms (§4.2.4): fit every kind, return the least surface area.

    Parameters
    ----------
    points : array_like, shape (n, k)
    kinds : sequence of str, optional
        Candidates; default :data:`BAG_3D` for k = 3, else hypercube and convex hull. Kinds
        that do not apply (wrong dimension) are skipped. Note that the convex hull has the
        least area of all convex regions holding the points, so only non-convex sectors (hollow
        cylinders/spheres) beat it; leave it out to choose among parametric shapes.
    options : mapping, optional
        Per-kind keyword arguments for ``fit``, e.g. ``{"cylinder": {"max_points": 500}}``.

    Ties go to the earlier kind.
    """
    P = check_points(points)
    k = P.shape[1]
    if kinds is None:
        kinds = BAG_3D if k == 3 else ("hypercube", "convex_hull")
    options = options or {}
    best, best_area = None, float("inf")
    for kind in kinds:
        if kind in ("box", "sphere", "cone", "cylinder") and k != 3:
            continue
        region = fit(kind, P, **dict(options.get(kind, {})))
        area = region.surface_area()
        if area < best_area:
            best, best_area = region, area
    if best is None:
        raise ValueError(f"no region kind in {tuple(kinds)} applies to {k}-D points")
    return best
