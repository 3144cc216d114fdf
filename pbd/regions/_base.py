"""The region interface (thesis §3.1.3): the five characteristics every constraint region has.

A region is a subset of R^k. Every method is vectorised over ``(n, k)`` arrays. Regions are
immutable: ``enlarge`` and ``fit`` return new objects.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray


class Region(ABC):
    """Abstract constraint region in R^k.

    Subclasses set ``kind`` (the ``type`` key of their dict form) and implement the abstract
    methods. ``distance`` is the Euclidean distance to the region (Eq. 3.1): 0 inside, positive
    outside and continuous; where it is a bound rather than exact the subclass docstring says so.
    """

    kind: ClassVar[str]

    @property
    @abstractmethod
    def dim(self) -> int:
        """Dimension k of the space the region lives in."""

    @abstractmethod
    def contains(self, X: ArrayLike, **kw: Any) -> NDArray[np.bool_]:
        """Inclusion test. ``X`` ``(n, k)`` -> ``(n,)`` bool."""

    @abstractmethod
    def distance(self, X: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        """Distance to the region. ``X`` ``(n, k)`` -> ``(n,)``, 0 inside."""

    @abstractmethod
    def sample(self, n: int, rng: np.random.Generator, **kw: Any) -> NDArray[np.float64]:
        """``n`` samples ``(n, k)`` drawn uniformly from the region."""

    @classmethod
    @abstractmethod
    def fit(cls, points: ArrayLike, **opts: Any) -> Region:
        """Minimal-surface-area region of this kind containing all ``points`` ``(n, k)``."""

    @abstractmethod
    def enlarge(self, eps: float) -> Region:
        """A region containing every ``eps``-ball centred in this one."""

    @abstractmethod
    def surface_area(self) -> float:
        """Surface measure of the boundary (for k = 3 an area in m^2 or rad^2)."""

    @abstractmethod
    def volume(self) -> float:
        """k-dimensional volume (Monte Carlo where no closed form exists)."""

    @abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """Plain-YAML form: ``{"type": kind, ...parameters}`` with lists of floats."""
