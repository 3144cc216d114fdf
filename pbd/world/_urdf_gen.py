"""URDF generation and parsing helpers shared by the robots and the human hand model.

Generated bodies are described by :class:`LinkSpec` and :class:`JointSpec` records and written as
URDF text with :func:`urdf_from_specs`. Fingers (human and robot) are built from
:class:`FingerSpec` chains by :func:`finger_specs`, and a left hand is the mirror image of a right
hand (:func:`mirror_specs`, reflection ``y -> -y`` of the hand base frame).

Choices written down here:

* Capsules are written with the ``<capsule radius length>`` element that pybullet reads (URDF
  proper has no capsule; ``length`` excludes the caps, as in :class:`pbd.world.Shape`). Pinocchio's
  URDF reader rejects that element, so kinematics is built from :func:`strip_geometry` output.
* Numbers are written with 12 significant digits so that regenerating a URDF from the same
  parameters gives the same text (generated URDFs are committed and compared in the tests).
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd._errors import ValidationError
from pbd.world._geometry import Shape

#: Reflection of the hand base frame that maps a right hand onto a left hand.
MIRROR = np.diag([1.0, -1.0, 1.0, 1.0])

#: Rotation taking a shape's z axis to the body x axis (rpy (pi/2, 0, pi/2): no gimbal lock).
_Z_TO_X = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True, eq=False)
class LinkSpec:
    """A generated URDF link: collision (and visual) shapes in the link frame, and a mass in kg."""

    name: str
    shapes: tuple[Shape, ...] = ()
    mass: float = 0.05


@dataclass(frozen=True, eq=False)
class JointSpec:
    """A generated URDF joint.

    Parameters
    ----------
    name, parent, child : str
    kind : {"revolute", "fixed"}
    T_parent_joint : ndarray, shape (4, 4)
        Pose of the joint (= child link) frame in the parent link frame at zero angle.
    axis : ndarray, shape (3,)
        Unit rotation axis in the joint frame.
    lower, upper : float
        Limits in rad (ignored for fixed joints).
    effort : float
        Torque limit, N m (the physics replay's motor limit).
    """

    name: str
    kind: str
    parent: str
    child: str
    T_parent_joint: NDArray[np.float64] = field(default_factory=lambda: np.eye(4))
    axis: NDArray[np.float64] = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    lower: float = 0.0
    upper: float = 0.0
    effort: float = 100.0


@dataclass(frozen=True)
class SegmentSpec:
    """One phalanx: the joints at its proximal end, then a rigid bone of ``length`` along +x.

    ``joints`` holds ``(suffix, axis, lower, upper)`` tuples; several joints at one place
    (e.g. MCP abduction then flexion) are stacked with geometry-free intermediate links.
    """

    name: str
    length: float
    radius: float
    joints: tuple[tuple[str, tuple[float, float, float], float, float], ...]


@dataclass(frozen=True, eq=False)
class FingerSpec:
    """A finger: its base pose in the hand base frame (x along the straight finger) and segments."""

    name: str
    T_base: NDArray[np.float64]
    segments: tuple[SegmentSpec, ...]


def fmt(x: float) -> str:
    """A number as URDF text with 12 significant digits (no negative zero)."""
    v = float(x)
    if abs(v) < 1e-15:
        v = 0.0
    return f"{v:.12g}"


def _vec(v: Iterable[float]) -> str:
    return " ".join(fmt(x) for x in v)


def rpy_from_matrix(R: ArrayLike) -> NDArray[np.float64]:
    """URDF roll-pitch-yaw (fixed axes x, y, z: ``R = Rz(y) Ry(p) Rx(r)``) from ``(3, 3)``."""
    with warnings.catch_warnings():
        # At pitch +-90 degrees scipy warns and sets yaw to zero; the angles still reproduce R.
        warnings.simplefilter("ignore", UserWarning)
        return Rotation.from_matrix(np.asarray(R, dtype=np.float64)).as_euler("xyz")


def matrix_from_rpy(rpy: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix ``(3, 3)`` from URDF roll-pitch-yaw."""
    return Rotation.from_euler("xyz", np.asarray(rpy, dtype=np.float64)).as_matrix()


def transform_from_xyz_rpy(xyz: ArrayLike, rpy: ArrayLike) -> NDArray[np.float64]:
    """Homogeneous ``(4, 4)`` transform from a URDF ``<origin xyz rpy>``."""
    T = np.eye(4)
    T[:3, :3] = matrix_from_rpy(rpy)
    T[:3, 3] = np.asarray(xyz, dtype=np.float64)
    return T


def _origin_xml(T: NDArray[np.float64]) -> str:
    return f'<origin xyz="{_vec(T[:3, 3])}" rpy="{_vec(rpy_from_matrix(T[:3, :3]))}"/>'


def _geometry_xml(shape: Shape) -> str:
    if shape.kind == "box":
        return f'<box size="{_vec(shape.size)}"/>'
    if shape.kind == "sphere":
        return f'<sphere radius="{fmt(shape.size[0])}"/>'
    if shape.kind == "cylinder":
        return f'<cylinder radius="{fmt(shape.size[0])}" length="{fmt(shape.size[1])}"/>'
    if shape.kind == "capsule":
        return f'<capsule radius="{fmt(shape.size[0])}" length="{fmt(shape.size[1])}"/>'
    raise ValueError(f"generated links hold primitives only, got a {shape.kind}")


def urdf_from_specs(
    name: str,
    links: Sequence[LinkSpec],
    joints: Sequence[JointSpec],
    *,
    rgba: str = "0.7 0.7 0.75 1",
) -> str:
    """URDF text of a robot made of generated links and joints.

    Every link gets an inertial element (a small mass and a diagonal inertia) so that pybullet does
    not invent one; visuals repeat the collision primitives.
    """
    out = [f'<?xml version="1.0"?>\n<robot name="{name}">']
    out.append(f'  <material name="pbd_grey"><color rgba="{rgba}"/></material>')
    for link in links:
        out.append(f'  <link name="{link.name}">')
        inertia = fmt(1e-4 * max(link.mass, 1e-3))
        out.append(
            f'    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{fmt(link.mass)}"/>'
            f'<inertia ixx="{inertia}" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="{inertia}"/>'
            "</inertial>"
        )
        for s in link.shapes:
            geo = f"{_origin_xml(s.T_body_shape)}<geometry>{_geometry_xml(s)}</geometry>"
            out.append(f'    <visual>{geo}<material name="pbd_grey"/></visual>')
            out.append(f"    <collision>{geo}</collision>")
        out.append("  </link>")
    for j in joints:
        out.append(f'  <joint name="{j.name}" type="{j.kind}">')
        out.append(f'    <parent link="{j.parent}"/><child link="{j.child}"/>')
        out.append(f"    {_origin_xml(np.asarray(j.T_parent_joint))}")
        if j.kind != "fixed":
            out.append(f'    <axis xyz="{_vec(j.axis)}"/>')
            out.append(
                f'    <limit lower="{fmt(j.lower)}" upper="{fmt(j.upper)}" '
                f'effort="{fmt(j.effort)}" '
                'velocity="2"/>'
            )
        out.append("  </joint>")
    out.append("</robot>\n")
    return "\n".join(out)


def strip_geometry(urdf_text: str) -> str:
    """URDF text without ``<visual>`` and ``<collision>`` elements (kinematics only)."""
    root = ET.fromstring(urdf_text)
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    return ET.tostring(root, encoding="unicode")


def capsule_along_x(length: float, radius: float, start: float = 0.0) -> Shape:
    """A capsule whose axis runs along +x from ``start`` to ``start + length`` (caps outside)."""
    T = np.eye(4)
    T[:3, :3] = _Z_TO_X
    T[0, 3] = start + 0.5 * length
    return Shape("capsule", (radius, max(length, 1e-6)), T)


def finger_specs(
    finger: FingerSpec, prefix: str, base_link: str
) -> tuple[list[LinkSpec], list[JointSpec]]:
    """Links and joints of one finger chain attached to ``base_link``.

    Names: joints ``<prefix><finger>_<suffix>``, bone links ``<prefix><finger>_<segment>``,
    intermediate links ``<prefix><finger>_<suffix>_link``, and a fixed fingertip link
    ``<prefix><finger>_tip`` at the end of the last bone. The last capsule stops one radius short
    of the tip so that its cap ends at the fingertip frame.
    """
    links: list[LinkSpec] = []
    joints: list[JointSpec] = []
    parent = base_link
    T_next = np.asarray(finger.T_base, dtype=np.float64)
    base = f"{prefix}{finger.name}"
    for k, seg in enumerate(finger.segments):
        for m, (suffix, axis, lower, upper) in enumerate(seg.joints):
            last = m == len(seg.joints) - 1
            child = f"{base}_{seg.name}" if last else f"{base}_{suffix}_link"
            joints.append(
                JointSpec(
                    f"{base}_{suffix}",
                    "revolute",
                    parent,
                    child,
                    T_next,
                    np.asarray(axis, dtype=np.float64),
                    float(lower),
                    float(upper),
                )
            )
            if not last:
                links.append(LinkSpec(child, (), 0.005))
            parent = child
            T_next = np.eye(4)
        is_last = k == len(finger.segments) - 1
        cap_len = seg.length - seg.radius if is_last else seg.length
        links.append(LinkSpec(parent, (capsule_along_x(cap_len, seg.radius),), 0.02))
        T_next = np.eye(4)
        T_next[0, 3] = seg.length
    tip = f"{base}_tip"
    joints.append(JointSpec(f"{base}_tip_joint", "fixed", parent, tip, T_next))
    links.append(LinkSpec(tip, (), 0.001))
    return links, joints


def mirror_transform(T: ArrayLike) -> NDArray[np.float64]:
    """The mirror image ``M T M`` (a proper rigid transform) of ``(..., 4, 4)`` transforms."""
    return MIRROR @ np.asarray(T, dtype=np.float64) @ MIRROR


def mirror_specs(
    links: Sequence[LinkSpec], joints: Sequence[JointSpec], rename: dict[str, str] | None = None
) -> tuple[list[LinkSpec], list[JointSpec]]:
    """Mirror a chain across the x-z plane of its root frame (right hand -> left hand).

    Joint frames and shape poses are conjugated by ``M = diag(1, -1, 1)``; rotation axes, being
    pseudo-vectors, map to ``-M a`` so the same joint angle gives the mirrored motion.
    ``rename`` maps name prefixes (e.g. ``{"right_": "left_"}``).
    """
    rename = rename or {}

    def rn(s: str) -> str:
        for a, b in rename.items():
            if s.startswith(a):
                return b + s[len(a) :]
        return s

    out_links = [
        LinkSpec(
            rn(lk.name),
            tuple(
                Shape(s.kind, s.size, mirror_transform(s.T_body_shape), s.mesh) for s in lk.shapes
            ),
            lk.mass,
        )
        for lk in links
    ]
    out_joints = [
        JointSpec(
            rn(j.name),
            j.kind,
            rn(j.parent),
            rn(j.child),
            mirror_transform(j.T_parent_joint),
            -(MIRROR[:3, :3] @ np.asarray(j.axis)),
            j.lower,
            j.upper,
        )
        for j in joints
    ]
    return out_links, out_joints


def fit_capsule(mesh: trimesh.Trimesh) -> Shape:
    """The tightest-radius capsule along one of the mesh's coordinate axes that holds all vertices.

    For each axis, the radius is the largest distance of a vertex from the axis line through the
    bounding-box centre; the segment ends are the smallest interval such that every vertex lies
    within that radius of the segment. The axis with the smallest capsule volume wins.
    """
    V = np.asarray(mesh.vertices, dtype=np.float64)
    centre = 0.5 * (V.min(axis=0) + V.max(axis=0))
    best: tuple[float, Shape] | None = None
    for ax in range(3):
        other = [i for i in range(3) if i != ax]
        d = V[:, other] - centre[other]
        r = np.sqrt((d**2).sum(axis=1))
        R = float(r.max()) + 1e-4
        t = V[:, ax]
        slack = np.sqrt(np.maximum(R**2 - r**2, 0.0))
        a = float((t + slack).min())
        b = float((t - slack).max())
        if b < a:
            a = b = 0.5 * (a + b)
        length = max(b - a, 1e-4)
        vol = np.pi * R**2 * length + 4.0 / 3.0 * np.pi * R**3
        T = np.eye(4)
        T[:3, 3] = centre
        T[ax, 3] = 0.5 * (a + b)
        if ax == 0:
            T[:3, :3] = _Z_TO_X
        elif ax == 1:
            T[:3, :3] = Rotation.from_euler("x", -np.pi / 2).as_matrix()
        # Round outward (radius up by >= 2e-5) so that the 12-digit URDF text still encloses
        # the mesh after the centre is rounded to 1e-6.
        R_out = math.ceil((R + 2e-5) * 1e5) / 1e5
        shape = Shape("capsule", (R_out, math.ceil(length * 1e5) / 1e5), T.round(6))
        if best is None or vol < best[0]:
            best = (vol, shape)
    assert best is not None
    return best[1]


def resolve_mesh_path(filename: str, urdf_dir: Path, package_dirs: Sequence[Path]) -> Path:
    """File path of a URDF mesh reference (``package://``, ``file://`` or relative)."""
    if filename.startswith("package://"):
        rel = filename[len("package://") :]
        for d in package_dirs:
            cand = Path(d) / rel
            if cand.exists():
                return cand
        raise ValidationError(f"mesh {filename!r} not found under {list(map(str, package_dirs))}")
    if filename.startswith("file://"):
        return Path(filename[len("file://") :])
    p = Path(filename)
    return p if p.is_absolute() else urdf_dir / p


def parse_collision_shapes(
    urdf_path: Path, package_dirs: Sequence[Path] = ()
) -> dict[str, tuple[Shape, ...]]:
    """Collision geometry of every link of a URDF file, as :class:`Shape` tuples in link frames.

    Primitives (box, sphere, cylinder, capsule) map one to one; meshes are loaded with trimesh
    (with the URDF ``scale``). Links without collision elements map to an empty tuple.
    """
    urdf_path = Path(urdf_path)
    root = ET.parse(urdf_path).getroot()
    out: dict[str, tuple[Shape, ...]] = {}
    meshes: dict[Path, trimesh.Trimesh] = {}
    for link in root.findall("link"):
        shapes: list[Shape] = []
        for k, col in enumerate(link.findall("collision")):
            where = f"link {link.get('name')!r} collision[{k}]"
            org = col.find("origin")
            xyz = [
                float(v) for v in (org.get("xyz", "0 0 0") if org is not None else "0 0 0").split()
            ]
            rpy = [
                float(v) for v in (org.get("rpy", "0 0 0") if org is not None else "0 0 0").split()
            ]
            T = transform_from_xyz_rpy(xyz, rpy)
            geo = col.find("geometry")
            g = None if geo is None else next(iter(geo), None)
            if g is None:
                raise ValidationError(
                    "collision without geometry", file=str(urdf_path), where=where
                )
            if g.tag == "box":
                shapes.append(Shape("box", tuple(float(v) for v in g.get("size", "").split()), T))
            elif g.tag == "sphere":
                shapes.append(Shape("sphere", (float(g.get("radius", "0")),), T))
            elif g.tag in ("cylinder", "capsule"):
                size = (float(g.get("radius", "0")), float(g.get("length", "0")))
                shapes.append(Shape(g.tag, size, T))  # type: ignore[arg-type]
            elif g.tag == "mesh":
                path = resolve_mesh_path(g.get("filename", ""), urdf_path.parent, package_dirs)
                if path not in meshes:
                    m = trimesh.load(path, force="mesh")
                    if not isinstance(m, trimesh.Trimesh):
                        raise ValidationError(
                            f"cannot read mesh {path}", file=str(urdf_path), where=where
                        )
                    meshes[path] = m
                m = meshes[path].copy()
                scale = g.get("scale")
                if scale:
                    m.apply_scale([float(v) for v in scale.split()])
                shapes.append(Shape("mesh", (), T, m))
            else:
                raise ValidationError(
                    f"unsupported collision geometry <{g.tag}>", file=str(urdf_path), where=where
                )
        out[str(link.get("name"))] = tuple(shapes)
    return out


def connected_link_pairs(
    parents: dict[str, str | None], shapes: dict[str, tuple[Shape, ...]]
) -> set[tuple[str, str]]:
    """Sorted link pairs with geometry joined by one joint or by a chain of links without
    geometry (MoveIt Setup Assistant's "adjacent" pairs, of any joint type).

    Unlike :func:`adjacent_link_pairs`, two links fixed to a common parent that has geometry
    (e.g. both arm mounts on the torso) are not adjacent: whether they touch is left to the
    default-configuration and random-sampling tests.
    """
    nbrs: dict[str, set[str]] = {link: set() for link in parents}
    for link, p in parents.items():
        if p is not None:
            nbrs[link].add(p)
            nbrs.setdefault(p, set()).add(link)
    pairs: set[tuple[str, str]] = set()
    for a in parents:
        if not shapes.get(a):
            continue
        # Walk through geometry-less links only; stop at the first link with geometry.
        seen, stack = {a}, list(nbrs[a])
        while stack:
            b = stack.pop()
            if b in seen:
                continue
            seen.add(b)
            if shapes.get(b):
                pairs.add((a, b) if a < b else (b, a))
            else:
                stack.extend(nbrs[b])
    return pairs


def adjacent_link_pairs(
    parents: dict[str, str | None],
    fixed_to_parent: dict[str, bool],
    shapes: dict[str, tuple[Shape, ...]],
) -> set[tuple[str, str]]:
    """Sorted link pairs that always touch: each link with geometry and its nearest ancestor with
    geometry (links without geometry are skipped), and links rigidly joined by fixed joints.

    ``parents`` maps link -> parent link (None at the root), ``fixed_to_parent`` link -> whether
    the joint to its parent is fixed, ``shapes`` link -> its collision shapes.
    """
    pairs: set[tuple[str, str]] = set()

    def add(a: str, b: str) -> None:
        if a != b:
            pairs.add((a, b) if a < b else (b, a))

    # Rigid groups: links joined by fixed joints move together.
    group: dict[str, str] = {}
    for link in parents:
        g = link
        while fixed_to_parent.get(g) and parents[g] is not None:
            g = parents[g]  # type: ignore[assignment]
        group[link] = g
    members: dict[str, list[str]] = {}
    for link, g in group.items():
        if shapes.get(link):
            members.setdefault(g, []).append(link)
    for ms in members.values():
        for i, a in enumerate(ms):
            for b in ms[i + 1 :]:
                add(a, b)
    for link in parents:
        if not shapes.get(link):
            continue
        p = parents[link]
        while p is not None and not shapes.get(p):
            p = parents[p]
        if p is not None:
            add(link, p)
            # Geometry in the parent's rigid group touches this link as well.
            for b in members.get(group[p], []):
                add(link, b)
    return pairs
