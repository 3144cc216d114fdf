"""Bodies in space: object database, scenes, frame trees, robots, the human hand, kinematics,
collision, contacts and grasp quality (DESIGN.md §4.4, §6, §7; thesis §3.1.2, §4.1, §5.1).

This file is shared by several modules; each keeps to its own section below.
"""

from pbd.world._geometry import Shape, ShapeKind

__all__ = ["Shape", "ShapeKind"]

# --- objects, scenes, frame tree, URDF export, rendering -------------------------------------

# --- robots, human hand, kinematics -----------------------------------------------------------

# --- collision, distance, contacts, grasp quality ---------------------------------------------
