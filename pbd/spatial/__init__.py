"""Rigid transforms, rotation vectors and the composite frame e23 (thesis §3.1.2).

Conventions (used across pbd; see DESIGN.md §3):

* Units are SI: metres and radians.
* ``T_a_b`` is the pose of frame *b* expressed in frame *a*, a 4x4 homogeneous matrix that maps
  coordinates in *b* to coordinates in *a*: ``p_a = T_a_b @ p_b``. Composition reads left to right,
  ``T_a_c = T_a_b @ T_b_c``; ``T_w_x`` is a world pose.
* Rotations in files are rotation vectors ``axis * angle`` (the thesis's SORA representation,
  Eq. 3.6), angle in ``[0, pi]``. A *pose vector* is ``[x, y, z, rx, ry, rz]``.
* Quaternions are ``(x, y, z, w)`` (scipy, ROS and Foxglove order).
* Every function is vectorised: leading dimensions broadcast, e.g. ``(n, 4, 4)`` transforms or
  ``(n, 3)`` rotation vectors. Inputs are converted to float64; wrong shapes raise ``ValueError``
  naming the shape.
* Conversions are named ``<to>_from_<from>``.
"""

from pbd.spatial._checks import (
    check_matrix,
    check_points,
    check_pose,
    check_quat,
    check_rotvec,
    check_transform,
)
from pbd.spatial._rotations import (
    angle_between,
    direction_from_matrix,
    matrix_closest_about_axis,
    matrix_from_quat,
    matrix_from_rotvec,
    quat_from_matrix,
    quat_from_rotvec,
    rotvec_from_matrix,
    rotvec_from_quat,
    slerp,
)
from pbd.spatial._transforms import (
    concat,
    invert_transform,
    pose_from_transform,
    pq_from_transform,
    random_transform,
    relative_transform,
    transform_directions,
    transform_e23,
    transform_from_pose,
    transform_from_pq,
    transform_from_rt,
    transform_points,
)

__all__ = [
    "angle_between",
    "check_matrix",
    "check_points",
    "check_pose",
    "check_quat",
    "check_rotvec",
    "check_transform",
    "concat",
    "direction_from_matrix",
    "invert_transform",
    "matrix_closest_about_axis",
    "matrix_from_quat",
    "matrix_from_rotvec",
    "pose_from_transform",
    "pq_from_transform",
    "quat_from_matrix",
    "quat_from_rotvec",
    "random_transform",
    "relative_transform",
    "rotvec_from_matrix",
    "rotvec_from_quat",
    "slerp",
    "transform_directions",
    "transform_e23",
    "transform_from_pose",
    "transform_from_pq",
    "transform_from_rt",
    "transform_points",
]
