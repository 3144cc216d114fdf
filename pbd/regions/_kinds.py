"""The explicit registry of leaf region kinds (``type`` key -> class); never built from names."""

from __future__ import annotations

from pbd.regions._base import Region
from pbd.regions._box import Box
from pbd.regions._cone import Cone
from pbd.regions._cylinder import Cylinder
from pbd.regions._ellipsoids import EllipsoidSequence
from pbd.regions._hull import ConvexHull
from pbd.regions._hypercube import Hypercube
from pbd.regions._sphere import Sphere

LEAF_KINDS: dict[str, type[Region]] = {
    "hypercube": Hypercube,
    "box": Box,
    "sphere": Sphere,
    "cone": Cone,
    "cylinder": Cylinder,
    "convex_hull": ConvexHull,
    "ellipsoid_sequence": EllipsoidSequence,
}
