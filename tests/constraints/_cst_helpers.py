"""Shared helpers for the constraint tests: poses, regions, states."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from pbd.regions import Hypercube
from pbd.spatial import transform_from_rt


def rot(axis: str, deg: float) -> np.ndarray:
    """Rotation matrix about a principal axis."""
    return Rotation.from_euler(axis, deg, degrees=True).as_matrix()


def pose(R=None, t=(0.0, 0.0, 0.0)) -> np.ndarray:
    """One 4x4 world pose, shape (1, 4, 4)."""
    R = np.eye(3) if R is None else R
    return transform_from_rt(np.asarray(R), np.asarray(t, dtype=float))[None]


def cube(k: int = 3, half: float = 1.0, center=None) -> Hypercube:
    """Hypercube centred at ``center`` (default 0) with half-width ``half`` per axis."""
    c = np.zeros(k) if center is None else np.asarray(center, dtype=float)
    return Hypercube(c, -half * np.ones(k), half * np.ones(k))


def rng(seed: int = 20130101) -> np.random.Generator:
    """The seeded generator of these tests."""
    return np.random.default_rng(seed)
