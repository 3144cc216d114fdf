"""Constraint regions (thesis §3.1.3): the subsets of R^k a constraint value must stay in.

Region types and their dict forms (``to_dict`` / :func:`from_dict`) follow the shared region
format: :class:`Hypercube` (any k), :class:`Box` (oriented), the sectors :class:`Sphere`,
:class:`Cone` and :class:`Cylinder` (radius / angle / height / polar ranges in a local frame
``y = R^T (x - center)``, rotation as a rotation vector), :class:`ConvexHull` (any k, with a
dilation margin), the time-indexed :class:`EllipsoidSequence` and the composites
:class:`Union` / :class:`Intersection`.

Every region implements the characteristics of §3.1.3 and §4.3.2, vectorised over ``(n, k)``:
``contains``, ``distance`` (Euclidean; exact except where a class says it is a bound),
``sample`` (uniform in volume, ``numpy.random.Generator`` in), ``fit(points)`` (least surface
area of its kind holding all points, §4.2.4), ``enlarge(eps)`` (holds every eps-ball centred in
the region), ``surface_area``, ``volume`` and ``to_dict``; most also ``project`` (nearest
point). :func:`fit_best` is the thesis's bag of algorithms.
"""

from pbd.regions._base import Region
from pbd.regions._box import Box
from pbd.regions._composite import Intersection, Union
from pbd.regions._cone import Cone
from pbd.regions._cylinder import Cylinder
from pbd.regions._ellipsoids import EllipsoidSequence
from pbd.regions._hull import ConvexHull
from pbd.regions._hypercube import Hypercube
from pbd.regions._registry import BAG_3D, KINDS, fit, fit_best, from_dict
from pbd.regions._sphere import Sphere

__all__ = [
    "BAG_3D",
    "KINDS",
    "Box",
    "Cone",
    "ConvexHull",
    "Cylinder",
    "EllipsoidSequence",
    "Hypercube",
    "Intersection",
    "Region",
    "Sphere",
    "Union",
    "fit",
    "fit_best",
    "from_dict",
]
