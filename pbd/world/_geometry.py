"""Collision and visual geometry shared by objects, robots, the human hand and the collision world.

A :class:`Shape` is one primitive or mesh in the local frame of the body that owns it; a body's
geometry is a tuple of shapes, each with its own ``T_body_shape``. Sizes are metres.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import trimesh

ShapeKind = Literal["box", "sphere", "cylinder", "capsule", "mesh"]


@dataclass(frozen=True, eq=False)
class Shape:
    """One piece of geometry of a body.

    Parameters
    ----------
    kind : {"box", "sphere", "cylinder", "capsule", "mesh"}
    size : tuple of float
        ``box``: full extents (x, y, z); ``sphere``: (radius,); ``cylinder`` and ``capsule``:
        (radius, length) along the local z axis, centred at the origin (the capsule's length
        excludes its hemispherical caps); ``mesh``: empty.
    T_body_shape : ndarray, shape (4, 4)
        Pose of the shape in the body frame.
    mesh : trimesh.Trimesh, optional
        The triangle mesh, for ``kind="mesh"`` (in the shape frame).
    """

    kind: ShapeKind
    size: tuple[float, ...] = ()
    T_body_shape: np.ndarray = field(default_factory=lambda: np.eye(4))
    mesh: trimesh.Trimesh | None = None

    def __post_init__(self) -> None:
        want = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2, "mesh": 0}
        if self.kind not in want:
            raise ValueError(f"unknown shape kind {self.kind!r}; expected one of {sorted(want)}")
        if len(self.size) != want[self.kind]:
            raise ValueError(f"{self.kind} needs {want[self.kind]} size values, got {self.size}")
        if any(s <= 0 for s in self.size):
            raise ValueError(f"{self.kind} sizes must be positive, got {self.size}")
        if self.kind == "mesh" and self.mesh is None:
            raise ValueError("mesh shape needs a trimesh.Trimesh")
        T = np.asarray(self.T_body_shape, dtype=np.float64)
        if T.shape != (4, 4):
            raise ValueError(f"T_body_shape must have shape (4, 4), got {T.shape}")
        object.__setattr__(self, "T_body_shape", T)

    def to_trimesh(self) -> trimesh.Trimesh:
        """The shape as a triangle mesh in the body frame."""
        if self.kind == "box":
            m = trimesh.creation.box(extents=self.size)
        elif self.kind == "sphere":
            m = trimesh.creation.icosphere(subdivisions=3, radius=self.size[0])
        elif self.kind == "cylinder":
            m = trimesh.creation.cylinder(radius=self.size[0], height=self.size[1], sections=32)
        elif self.kind == "capsule":
            m = trimesh.creation.capsule(height=self.size[1], radius=self.size[0], count=[16, 16])
        else:
            assert self.mesh is not None
            m = self.mesh.copy()
        m.apply_transform(self.T_body_shape)
        return m
