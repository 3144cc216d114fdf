"""URDF export of object models, for pybullet and any URDF tool (DESIGN.md §6 dynamics mode).

Each object becomes ``<directory>/<name>-<digest>/<name>.urdf`` with its meshes under
``meshes/``. Primitives stay URDF primitives (box, sphere, cylinder; capsules and everything else
are written as OBJ meshes), links carry inertials from trimesh mass properties scaled to the link
mass, and articulated objects keep their joints with limits and friction. ``<visual>`` elements
are the link's visual shapes (boolean meshes whole, with colours); ``<collision>`` elements are its
convex collision pieces, so pybullet treats the inside of a hollow object (cup, crate) as free
space whether the body is static or dynamic (pybullet honours ``concave="yes"`` only for static
bodies and otherwise collides with a mesh's convex hull). A mesh piece that is not convex still
carries ``concave="yes"``.

The output is deterministic (fixed float formatting, sorted content) and keyed by the sha256 of
the object's database entry, so an existing export is reused as is. Every file is written to a
temporary name in the same directory and renamed; the URDF is written last, so its presence marks
a complete export.
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from pbd._atomic import write_bytes_atomic
from pbd.world._geometry import Shape
from pbd.world._objects import ObjectLink, ObjectModel

_EFFORT = 100.0
_VELOCITY = 2.0


def _f(v: float) -> str:
    s = f"{float(v):.9g}"
    return "0" if s == "-0" else s


def _vec(v: NDArray[np.float64] | list[float] | tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in v)


def _origin(T: NDArray[np.float64]) -> str:
    rpy = Rotation.from_matrix(np.asarray(T)[:3, :3]).as_euler("xyz")
    return f'<origin xyz="{_vec(T[:3, 3])}" rpy="{_vec(rpy)}"/>'


def _geometry(shape: Shape, mesh_file: str | None) -> str:
    if shape.kind == "box":
        return f'<box size="{_vec(shape.size)}"/>'
    if shape.kind == "sphere":
        return f'<sphere radius="{_f(shape.size[0])}"/>'
    if shape.kind == "cylinder":
        return f'<cylinder radius="{_f(shape.size[0])}" length="{_f(shape.size[1])}"/>'
    assert mesh_file is not None
    return f'<mesh filename={quoteattr(mesh_file)} scale="1 1 1"/>'


def _local_mesh(shape: Shape) -> trimesh.Trimesh:
    """The shape's mesh in its own frame (no ``T_body_shape``)."""
    if shape.kind == "mesh":
        assert shape.mesh is not None
        return shape.mesh
    return Shape(shape.kind, shape.size).to_trimesh()


def _mesh_file(shape: Shape, out: Path, name: str) -> str | None:
    """Write ``shape`` as ``out/name`` (OBJ) unless it is a URDF primitive; the relative path."""
    if shape.kind in ("box", "sphere", "cylinder"):
        return None
    text = trimesh.exchange.obj.export_obj(
        _local_mesh(shape),
        include_normals=False,
        include_color=False,
        include_texture=False,
        header=None,
    )
    write_bytes_atomic(out / name, text.encode())
    return name


def _inertial(link: ObjectLink) -> str:
    m = trimesh.util.concatenate([s.to_trimesh() for s in link.visual_shapes])
    vol = abs(float(m.volume))
    if vol <= 0 or not np.isfinite(vol):
        com, inertia = m.bounds.mean(axis=0), np.eye(3) * 1e-6
    else:
        com = np.asarray(m.center_mass)
        # trimesh gives the inertia about the centre of mass for unit density.
        inertia = np.asarray(m.moment_inertia) * (link.mass / vol)
    inertia = 0.5 * (inertia + inertia.T) + np.eye(3) * 1e-9
    return (
        f'    <inertial>\n      <origin xyz="{_vec(com)}" rpy="0 0 0"/>\n'
        f'      <mass value="{_f(link.mass)}"/>\n'
        f'      <inertia ixx="{_f(inertia[0, 0])}" ixy="{_f(inertia[0, 1])}" '
        f'ixz="{_f(inertia[0, 2])}" iyy="{_f(inertia[1, 1])}" iyz="{_f(inertia[1, 2])}" '
        f'izz="{_f(inertia[2, 2])}"/>\n    </inertial>\n'
    )


def export_urdf(model: ObjectModel, directory: str | os.PathLike[str]) -> Path:
    """Write ``model`` as URDF plus OBJ meshes under ``directory``; returns the URDF path.

    Parameters
    ----------
    model : ObjectModel
    directory : path-like
        A cache directory the caller owns (e.g. under ``results/`` or a temp dir); created if
        missing.

    Returns
    -------
    Path
        ``<directory>/<name>-<digest[:12]>/<name>.urdf``; an existing complete export is reused.
    """
    out = Path(directory) / f"{model.name}-{model.digest[:12]}"
    urdf_path = out / f"{model.name}.urdf"
    if urdf_path.exists():
        return urdf_path
    (out / "meshes").mkdir(parents=True, exist_ok=True)

    parts = [f'<?xml version="1.0"?>\n<robot name={quoteattr(model.name)}>\n']
    for link in model.links:
        parts.append(f"  <link name={quoteattr(link.name)}>\n")
        parts.append(_inertial(link))
        for i, (shape, rgba) in enumerate(zip(link.visual_shapes, link.colors, strict=True)):
            geom = _geometry(shape, _mesh_file(shape, out, f"meshes/{link.name}_{i}.obj"))
            parts.append(
                f"    <visual>\n      {_origin(shape.T_body_shape)}\n"
                f"      <geometry>{geom}</geometry>\n"
                f'      <material name="{link.name}_{i}"><color rgba="{_vec(rgba)}"/></material>\n'
                f"    </visual>\n"
            )
        for i, shape in enumerate(link.shapes):
            mesh_file = _mesh_file(shape, out, f"meshes/{link.name}_collision_{i}.obj")
            geom = _geometry(shape, mesh_file)
            concave = ""
            if mesh_file is not None and shape.mesh is not None and not shape.mesh.is_convex:
                concave = ' concave="yes"'
            parts.append(
                f"    <collision{concave}>\n      {_origin(shape.T_body_shape)}\n"
                f"      <geometry>{geom}</geometry>\n    </collision>\n"
            )
        parts.append("  </link>\n")
    for j in model.joints:
        parts.append(
            f"  <joint name={quoteattr(j.name)} type={quoteattr(j.type)}>\n"
            f"    <parent link={quoteattr(j.parent)}/>\n    <child link={quoteattr(j.child)}/>\n"
            f'    {_origin(j.T_parent_child)}\n    <axis xyz="{_vec(j.axis)}"/>\n'
            f'    <limit lower="{_f(j.limits[0])}" upper="{_f(j.limits[1])}" '
            f'effort="{_f(_EFFORT)}" velocity="{_f(_VELOCITY)}"/>\n'
            f'    <dynamics damping="0" friction="{_f(j.friction)}"/>\n'
            f"  </joint>\n"
        )
    parts.append("</robot>\n")
    write_bytes_atomic(urdf_path, "".join(parts).encode())
    return urdf_path
