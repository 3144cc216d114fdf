"""The object database: everyday objects of the thesis experiments as immutable models (§5.1.2).

The thesis uses textured scans from the KIT Object Models database plus hand-made models of cups,
a crate, a fridge, a keyboard, a chessboard and more. We have no scans, so every object is written
declaratively in ``workflows/objects.yaml`` as trimesh primitives and boolean operations at
realistic sizes (metres, kilograms), validated by ``schemas/objects.schema.json``.

Conventions
-----------
* The object frame sits at the bottom centre of the object, z up.
* Geometry and frames are written in the object frame at zero joint values; the loader converts
  them to link frames. A link frame coincides with the frame of the joint that moves it.
* Frame ids are ``<object>/<frame>``; in a scene the instance name replaces ``<object>``.
* Articulated objects (fridge door, bottle cap) are kinematic chains of links joined by revolute
  or prismatic joints (thesis §4.2.3, footnote on objects with inner degrees of freedom).
* Primitive parts become primitive :class:`~pbd.world.Shape` s; boolean results and primitives
  without a :class:`~pbd.world.Shape` kind (frustum, torus, scaled parts) become ``kind="mesh"``.
  Booleans run in manifold3d (``trimesh.boolean.*(engine="manifold")``).
* Every link has two sets of geometry. ``visual_shapes`` are the parts as written (the boolean
  meshes, for rendering, support hulls and volumes). ``shapes`` are convex collision pieces, what
  :class:`~pbd.world.CollisionWorld` (which replaces a mesh by its convex hull), contacts, the
  teacher and URDF ``<collision>`` use: a part with a ``collision:`` list is replaced by those
  pieces (boxes, cylinders, frusta and ``ring`` wall segments, each convex), a ``union`` by the
  pieces of its operands, any other part by itself. So the inside of a cup or a crate pocket is
  free space, where the convex hull of the boolean mesh would fill it.

Built models are cached per process, keyed on the database file, its modification time and the
object name, so a scene that loads twenty chess pieces builds each piece model once.
"""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import trimesh
import yaml
from jsonschema import Draft202012Validator
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError, SchemaError, ValidationError
from pbd.spatial import invert_transform, matrix_from_rotvec, transform_from_pose
from pbd.world._geometry import Shape

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_OBJECTS_PATH = REPO_ROOT / "workflows" / "objects.yaml"
SCHEMA_DIR = REPO_ROOT / "schemas"

JointType = Literal["revolute", "prismatic"]

_RGBA_DEFAULT = (0.7, 0.7, 0.7, 1.0)


# --- records -----------------------------------------------------------------------------------


def _frozen(a: ArrayLike) -> NDArray[np.float64]:
    out = np.array(a, dtype=np.float64)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class ObjectLink:
    """One rigid body of an object.

    Attributes
    ----------
    name : str
        ``"base"`` for the root link.
    mass : float
        kg.
    shapes : tuple of Shape
        Convex collision pieces in the link frame.
    colors : tuple of tuple of float
        RGBA per visual shape (for rendering and URDF visuals).
    T_object_link : ndarray, shape (4, 4)
        Link pose in the object frame at zero joint values.
    visual_shapes : tuple of Shape
        The geometry as written (boolean meshes kept whole) in the link frame.
    """

    name: str
    mass: float
    shapes: tuple[Shape, ...]
    colors: tuple[tuple[float, float, float, float], ...]
    T_object_link: NDArray[np.float64]
    visual_shapes: tuple[Shape, ...] = ()

    def mesh(self) -> trimesh.Trimesh:
        """The visual geometry of the link as one mesh in the link frame."""
        return trimesh.util.concatenate([s.to_trimesh() for s in self.visual_shapes])


@dataclass(frozen=True, eq=False)
class ObjectJoint:
    """A joint between two links of an articulated object.

    Attributes
    ----------
    name, type : str
        ``type`` is ``"revolute"`` or ``"prismatic"``.
    parent, child : str
        Link names.
    axis : ndarray, shape (3,)
        Unit axis in the joint (= child link) frame.
    T_parent_child : ndarray, shape (4, 4)
        Child link frame in the parent link frame at joint value 0 (the URDF joint origin).
    limits : tuple of float
        ``(lower, upper)``; radians or metres.
    default : float
        Value used when a scene gives none.
    friction : float
        Joint friction for dynamics simulation (N m or N).
    """

    name: str
    type: JointType
    parent: str
    child: str
    axis: NDArray[np.float64]
    T_parent_child: NDArray[np.float64]
    limits: tuple[float, float]
    default: float = 0.0
    friction: float = 0.0

    @property
    def origin(self) -> NDArray[np.float64]:
        """The URDF joint origin, ``T_parent_child`` at joint value 0, shape ``(4, 4)``."""
        return self.T_parent_child

    def motion(self, q: ArrayLike) -> NDArray[np.float64]:
        """Joint motion transforms ``(n, 4, 4)`` for joint values ``q`` of shape ``(n,)``."""
        q = np.atleast_1d(np.asarray(q, dtype=np.float64))
        if q.ndim != 1:
            raise ValueError(f"joint values must have shape (n,), got {q.shape}")
        T = np.broadcast_to(np.eye(4), (q.shape[0], 4, 4)).copy()
        if self.type == "revolute":
            T[:, :3, :3] = matrix_from_rotvec(q[:, None] * self.axis)
        else:
            T[:, :3, 3] = q[:, None] * self.axis
        return T


@dataclass(frozen=True, eq=False)
class ObjectModel:
    """An object of the database, built and immutable.

    Attributes
    ----------
    name, description, category : str
    mass : float
        Total mass, kg (sum over links).
    shapes : tuple of Shape
        All convex collision pieces in the object frame at zero joint values.
    visual_shapes : tuple of Shape
        All visual geometry (boolean meshes whole) in the object frame at zero joint values.
    links : tuple of ObjectLink
        ``links[0]`` is the base link.
    joints : tuple of ObjectJoint
        Empty for rigid objects.
    frames : Mapping[str, ndarray]
        Frame id ``<object>/<frame>`` to its pose ``(4, 4)`` in the object frame at zero joint
        values.
    frame_links : Mapping[str, str]
        Frame id to the link the frame is attached to.
    surfaces : Mapping[str, tuple of float]
        Frame ids that are rectangular support surfaces (x, y extents in metres), used to reject
        placements that hang over an edge.
    digest : str
        sha256 of the object's database entry, for caches of exported files.
    symmetry_axis : ndarray, shape (3,), or None
        Unit axis (object frame, through its origin) the object is a body of revolution
        about, when the database says so: a turn about it gives the same object pose.
    """

    name: str
    description: str
    category: str
    mass: float
    shapes: tuple[Shape, ...]
    links: tuple[ObjectLink, ...]
    joints: tuple[ObjectJoint, ...]
    frames: Mapping[str, NDArray[np.float64]]
    frame_links: Mapping[str, str]
    surfaces: Mapping[str, tuple[float, float]]
    digest: str
    visual_shapes: tuple[Shape, ...] = ()
    symmetry_axis: NDArray[np.float64] | None = None
    _link_index: Mapping[str, int] = field(repr=False, default_factory=dict)

    @property
    def articulated(self) -> bool:
        """Whether the object has joints."""
        return bool(self.joints)

    def link(self, name: str) -> ObjectLink:
        """The link called ``name``; unknown names raise :class:`PbdError`."""
        if name not in self._link_index:
            raise PbdError(f"object {self.name!r} has no link {name!r}")
        return self.links[self._link_index[name]]

    def joint(self, name: str) -> ObjectJoint:
        """The joint called ``name``; unknown names raise :class:`PbdError`."""
        for j in self.joints:
            if j.name == name:
                return j
        raise PbdError(f"object {self.name!r} has no joint {name!r}")

    def mesh(self) -> trimesh.Trimesh:
        """The visual geometry as one mesh in the object frame at zero joint values."""
        return trimesh.util.concatenate([s.to_trimesh() for s in self.visual_shapes])

    def link_transforms(
        self, joint_values: Mapping[str, ArrayLike] | None = None, n: int | None = None
    ) -> dict[str, NDArray[np.float64]]:
        """Link poses in the object frame.

        Parameters
        ----------
        joint_values : Mapping[str, array_like], optional
            Joint name to values, scalar or shape ``(n,)``; missing joints take their default.
        n : int, optional
            Number of states; inferred from ``joint_values`` when omitted (1 if all scalar).

        Returns
        -------
        dict of str to ndarray, shape (n, 4, 4)
        """
        joint_values = dict(joint_values or {})
        unknown = set(joint_values) - {j.name for j in self.joints}
        if unknown:
            raise PbdError(f"object {self.name!r} has no joint {sorted(unknown)[0]!r}")
        vals = {k: np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in joint_values.items()}
        if n is None:
            n = max((v.shape[0] for v in vals.values()), default=1)
        out = {"base": np.broadcast_to(np.eye(4), (n, 4, 4))}
        # Joints are stored parents-first (checked at load), so one pass resolves the chain.
        for j in self.joints:
            q = np.broadcast_to(vals.get(j.name, np.asarray([j.default])), (n,))
            out[j.child] = out[j.parent] @ j.T_parent_child @ j.motion(q)
        return out

    def frame_transform(
        self,
        frame_id: str,
        joint_values: Mapping[str, ArrayLike] | None = None,
        n: int | None = None,
    ) -> NDArray[np.float64]:
        """Pose ``(n, 4, 4)`` of frame ``<object>/<frame>`` in the object frame."""
        if frame_id not in self.frames:
            raise PbdError(f"unknown frame {frame_id!r} of object {self.name!r}")
        link = self.link(self.frame_links[frame_id])
        T_link_frame = invert_transform(link.T_object_link) @ self.frames[frame_id]
        return self.link_transforms(joint_values, n)[link.name] @ T_link_frame


# --- geometry builders (explicit registry: YAML names a builder, never a class) ----------------


def _frustum(p: Mapping[str, float]) -> trimesh.Trimesh:
    r0, r1, h = float(p["bottom_radius"]), float(p["top_radius"]), float(p["height"])
    profile = [[0.0, -h / 2], [r0, -h / 2], [r1, h / 2], [0.0, h / 2]]
    if r1 == 0.0:
        profile = profile[:3]
    return trimesh.creation.revolve(np.asarray(profile), sections=48)


def _torus(p: Mapping[str, float]) -> trimesh.Trimesh:
    return trimesh.creation.torus(
        major_radius=float(p["major_radius"]),
        minor_radius=float(p["minor_radius"]),
        major_sections=48,
        minor_sections=16,
    )


# name -> (Shape kind or None, size from params, mesh builder or None when Shape builds it)
_PRIMITIVES: dict[
    str,
    tuple[
        str | None,
        Callable[[Mapping[str, Any]], tuple[float, ...]],
        Callable[[Mapping[str, Any]], trimesh.Trimesh] | None,
    ],
] = {
    "box": ("box", lambda p: tuple(float(s) for s in p["size"]), None),
    "sphere": ("sphere", lambda p: (float(p["radius"]),), None),
    "cylinder": ("cylinder", lambda p: (float(p["radius"]), float(p["height"])), None),
    "capsule": ("capsule", lambda p: (float(p["radius"]), float(p["length"])), None),
    "frustum": (None, lambda p: (), _frustum),
    "torus": (None, lambda p: (), _torus),
}

_BOOLEANS: dict[str, Callable[[list[trimesh.Trimesh]], trimesh.Trimesh]] = {
    "union": lambda ms: trimesh.boolean.union(ms, engine="manifold"),
    "difference": lambda ms: trimesh.boolean.difference(ms, engine="manifold"),
    "intersection": lambda ms: trimesh.boolean.intersection(ms, engine="manifold"),
}


def _part_pose(part: Mapping[str, Any]) -> NDArray[np.float64]:
    T = transform_from_pose(part.get("pose", [0.0] * 6))
    if "scale" in part:
        T = T @ np.diag([*map(float, part["scale"]), 1.0])
    return T


def _grid_offsets(rows: int, cols: int, step: ArrayLike) -> NDArray[np.float64]:
    """Row-major offsets ``(rows*cols, 3)`` of a grid centred on its origin (row along +y)."""
    dx, dy = (float(s) for s in step)
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    off = np.zeros((rows * cols, 3))
    off[:, 0] = (c.ravel() - (cols - 1) / 2) * dx
    off[:, 1] = (r.ravel() - (rows - 1) / 2) * dy
    return off


def _expand_grid(part: Mapping[str, Any]) -> list[tuple[NDArray[np.float64], Mapping[str, Any]]]:
    g = part["grid"]
    T = _part_pose(part)
    out = []
    for off in _grid_offsets(int(g["rows"]), int(g["cols"]), g["step"]):
        Toff = np.eye(4)
        Toff[:3, 3] = off
        out.append((T @ Toff, g["part"]))
    return out


def _part_mesh(part: Mapping[str, Any], where: str) -> trimesh.Trimesh:
    """The mesh of any part in its parent's frame (pose and scale applied)."""
    T = _part_pose(part)
    if "grid" in part:
        meshes = []
        for Tc, child in _expand_grid(part):
            m = _part_mesh(child, f"{where}.grid.part")
            m.apply_transform(Tc)
            meshes.append(m)
        return _boolean("union", meshes, where)
    for op in _BOOLEANS:
        if op in part:
            ms = [_part_mesh(c, f"{where}.{op}[{i}]") for i, c in enumerate(part[op])]
            m = _boolean(op, ms, where)
            m.apply_transform(T)
            return m
    (name,) = [k for k in part if k in _PRIMITIVES]
    kind, size_of, build = _PRIMITIVES[name]
    m = Shape(kind, size_of(part[name])).to_trimesh() if build is None else build(part[name])
    m.apply_transform(T)
    return m


def _boolean(op: str, meshes: list[trimesh.Trimesh], where: str) -> trimesh.Trimesh:
    try:
        m = _BOOLEANS[op](meshes)
    except Exception as exc:  # manifold raises plain exceptions on bad input
        raise ValidationError(f"{op} failed: {exc}", where=where) from exc
    if m.is_empty:
        raise ValidationError(f"{op} produced an empty mesh", where=where)
    return m


def _part_shapes(part: Mapping[str, Any], T_parent: NDArray[np.float64], where: str) -> list[Shape]:
    """Shapes of a top-level part: primitives stay primitive, everything else becomes a mesh."""
    if "grid" in part:
        out: list[Shape] = []
        for i, (Tc, child) in enumerate(_expand_grid(part)):
            out += _part_shapes(child, T_parent @ Tc, f"{where}.grid[{i}]")
        return out
    prim = [k for k in part if k in _PRIMITIVES]
    if prim and "scale" not in part and _PRIMITIVES[prim[0]][0] is not None:
        kind, size_of, _ = _PRIMITIVES[prim[0]]
        return [Shape(kind, size_of(part[prim[0]]), T_parent @ _part_pose(part))]
    mesh = _part_mesh(part, where)
    return [Shape("mesh", (), T_parent, mesh=mesh)]


def _radii(v: float | list[float]) -> tuple[float, float]:
    """``(bottom, top)`` radius from a scalar or a pair."""
    return (float(v), float(v)) if np.isscalar(v) else (float(v[0]), float(v[1]))


def _ring_pieces(p: Mapping[str, Any]) -> list[trimesh.Trimesh]:
    """Convex wall segments of a (possibly tapered) tube around z, centred on its frame.

    Segment ``k`` is the convex hull of the 8 corners of the annulus sector between two angles
    at the bottom and the top, with straight chords for the arcs: the pieces tile the wall with
    no gaps, lie inside its outer surface and leave the bore free except for the chord sag
    ``r (1 - cos(pi / segments))`` (< 1 mm for a 6 cm cup at 32 segments).

    Returns
    -------
    list of trimesh.Trimesh
        ``segments`` convex meshes.
    """
    ro, ri = _radii(p["outer_radius"]), _radii(p["inner_radius"])
    h, n = float(p["height"]), int(p.get("segments", 32))
    a0, a1 = (float(a) for a in p.get("angles", [0.0, 2.0 * np.pi]))
    th = np.linspace(a0, a1, n + 1)
    ang = np.stack([th[:-1], th[1:]], axis=1)  # (n, 2)
    # corners (n, 8, 3): {inner, outer} x {bottom, top} x {start, end}
    r = np.array([[ri[0], ri[1]], [ro[0], ro[1]]])  # (radial, level)
    z = np.array([-h / 2, h / 2])
    R = np.broadcast_to(r[None, :, :, None], (n, 2, 2, 2))
    A = np.broadcast_to(ang[:, None, None, :], (n, 2, 2, 2))
    Z = np.broadcast_to(z[None, None, :, None], (n, 2, 2, 2))
    pts = np.stack([R * np.cos(A), R * np.sin(A), Z], axis=-1).reshape(n, 8, 3)
    return [trimesh.convex.convex_hull(q) for q in pts]


def _collision_shapes(
    part: Mapping[str, Any], T_parent: NDArray[np.float64], where: str
) -> list[Shape]:
    """Convex collision pieces of a part (see the module notes)."""
    if "ring" in part:
        T = T_parent @ _part_pose(part)
        return [Shape("mesh", (), T, mesh=m) for m in _ring_pieces(part["ring"])]
    if "grid" in part and "collision" not in part:
        out: list[Shape] = []
        for i, (Tc, child) in enumerate(_expand_grid(part)):
            out += _collision_shapes(child, T_parent @ Tc, f"{where}.grid[{i}]")
        return out
    if "collision" in part:
        if "scale" in part:
            raise ValidationError("a scaled part cannot have a collision list", where=where)
        T = T_parent @ transform_from_pose(part.get("pose", [0.0] * 6))
        out = []
        for i, c in enumerate(part["collision"]):
            w = f"{where}.collision[{i}]"
            pieces = _collision_shapes(c, T, w)
            if any(s.kind == "mesh" and not s.mesh.is_convex for s in pieces):
                raise ValidationError("collision pieces must be convex", where=w)
            out += pieces
        return out
    if "union" in part and "scale" not in part:
        T = T_parent @ _part_pose(part)
        out = []
        for i, c in enumerate(part["union"]):
            out += _collision_shapes(c, T, f"{where}.union[{i}]")
        return out
    return _part_shapes(part, T_parent, where)


# --- loading -----------------------------------------------------------------------------------


def yaml_path(parts: Iterator[Any] | list[Any]) -> str:
    """A jsonschema path as ``a.b[2].c``."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


@functools.lru_cache(maxsize=8)
def _validator(schema_name: str) -> Draft202012Validator:
    schema = json.loads((SCHEMA_DIR / schema_name).read_text())
    Draft202012Validator.check_schema(schema)
    return Draft202012Validator(schema)


def load_validated_yaml(
    path: str | Path,
    schema_name: str,
    normalize: Callable[[Any], Any] | None = None,
) -> dict[str, Any]:
    """Read a YAML file with ``safe_load`` and validate it against ``schemas/<schema_name>``.

    ``normalize`` may rewrite the parsed document before validation (used to undo YAML 1.1
    surprises such as the key ``on`` parsing as ``True``).

    Raises
    ------
    SchemaError
        ``file: yaml.path: message`` for the most relevant schema violation.
    PbdError
        If the file is missing or not YAML.
    """
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise PbdError(f"cannot read: {exc.strerror}", file=str(path)) from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        msg = f"not valid YAML: {exc}".splitlines()[0]
        raise PbdError(msg, file=str(path), where=where) from exc
    if normalize is not None:
        doc = normalize(doc)
    errors = sorted(_validator(schema_name).iter_errors(doc), key=lambda e: list(e.absolute_path))
    if errors:
        from jsonschema.exceptions import best_match

        err = best_match(errors)
        raise SchemaError(err.message, file=str(path), where=yaml_path(list(err.absolute_path)))
    return doc


def _canonical_digest(spec: Mapping[str, Any]) -> str:
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def _frame_entries(
    name: str, spec: Mapping[str, Any]
) -> list[tuple[str, NDArray[np.float64], str, tuple[float, float] | None, str]]:
    """(frame id, T_object_frame, link, surface extent, yaml path) for every frame."""
    out = []
    for fname, f in (spec.get("frames") or {}).items():
        f = {"pose": f} if isinstance(f, list) else f
        ext = tuple(map(float, f["extent"])) if "extent" in f else None
        out.append(
            (
                f"{name}/{fname}",
                transform_from_pose(f["pose"]),
                f.get("link", "base"),
                ext,
                f"objects.{name}.frames.{fname}",
            )
        )
    for gi, g in enumerate(spec.get("frame_grids") or []):
        rows, cols = int(g["rows"]), int(g["cols"])
        where = f"objects.{name}.frame_grids[{gi}]"
        if "names" in g:
            names = [str(s) for s in g["names"]]
        else:
            names = [f"{c}{r}" for r in g["labels"]["rows"] for c in g["labels"]["cols"]]
        if len(names) != rows * cols:
            raise ValidationError(f"needs {rows * cols} names, got {len(names)}", where=where)
        T0 = transform_from_pose(g.get("origin", [0.0] * 6))
        ext = tuple(map(float, g["extent"])) if "extent" in g else None
        for n_, off in zip(names, _grid_offsets(rows, cols, g["step"]), strict=True):
            Toff = np.eye(4)
            Toff[:3, 3] = off
            out.append(
                (f"{name}/{g.get('prefix', '')}{n_}", T0 @ Toff, g.get("link", "base"), ext, where)
            )
    return out


def _build(name: str, spec: Mapping[str, Any], file: str) -> ObjectModel:
    where0 = f"objects.{name}"
    link_specs: dict[str, Mapping[str, Any]] = {
        "base": {
            "geometry": spec["geometry"],
            "color": spec.get("color"),
            "mass": spec.get("base_mass"),
        }
    }
    link_specs.update(spec.get("links") or {})
    # Joints: parents first, each child moved by exactly one joint.
    joints_spec = spec.get("joints") or {}
    T_obj_link = {"base": np.eye(4)}
    ordered: list[tuple[str, Mapping[str, Any]]] = []
    pending = dict(joints_spec)
    while pending:
        ready = [k for k, j in pending.items() if j["parent"] in T_obj_link]
        if not ready:
            k = sorted(pending)[0]
            raise ValidationError(
                f"parent link {pending[k]['parent']!r} is unknown or forms a cycle",
                file=file,
                where=f"{where0}.joints.{k}.parent",
            )
        for k in ready:
            j = pending.pop(k)
            for end in ("parent", "child"):
                if j[end] not in link_specs:
                    raise ValidationError(
                        f"unknown link {j[end]!r}", file=file, where=f"{where0}.joints.{k}.{end}"
                    )
            if j["child"] in T_obj_link:
                raise ValidationError(
                    f"link {j['child']!r} already has a parent joint",
                    file=file,
                    where=f"{where0}.joints.{k}.child",
                )
            T_obj_link[j["child"]] = transform_from_pose(j["origin"])
            ordered.append((k, j))
    orphans = set(link_specs) - set(T_obj_link)
    if orphans:
        raise ValidationError(
            f"link {sorted(orphans)[0]!r} is not attached by any joint", file=file, where=where0
        )

    color0 = tuple(spec.get("color") or _RGBA_DEFAULT)
    links_geom: dict[str, tuple[list[Shape], list[tuple[float, ...]]]] = {}
    links_coll: dict[str, list[Shape]] = {}
    for lname, ls in link_specs.items():
        T_link_obj = invert_transform(T_obj_link[lname])
        shapes: list[Shape] = []
        coll: list[Shape] = []
        colors: list[tuple[float, ...]] = []
        lcolor = tuple(ls.get("color") or color0)
        where = f"{where0}.geometry" if lname == "base" else f"{where0}.links.{lname}.geometry"
        for i, part in enumerate(ls["geometry"]):
            try:
                new = _part_shapes(part, T_link_obj, f"{where}[{i}]")
                coll += _collision_shapes(part, T_link_obj, f"{where}[{i}]")
            except ValidationError as exc:
                raise ValidationError(exc.message, file=file, where=exc.where) from exc
            shapes += new
            colors += [tuple(part.get("color") or lcolor)] * len(new)
        links_geom[lname] = (shapes, colors)
        links_coll[lname] = coll

    # Mass: links with an explicit mass keep it; the rest share the remainder by volume.
    total = float(spec["mass"])
    fixed = {k: float(v["mass"]) for k, v in link_specs.items() if v.get("mass") is not None}
    rest = total - sum(fixed.values())
    if rest < 0 or (rest == 0 and len(fixed) < len(link_specs)):
        raise ValidationError(
            f"link masses {fixed} leave no mass for the other links of total {total}",
            file=file,
            where=f"{where0}.mass",
        )
    vols = {
        k: max(abs(float(trimesh.util.concatenate([s.to_trimesh() for s in g[0]]).volume)), 1e-12)
        for k, g in links_geom.items()
        if k not in fixed
    }
    vsum = sum(vols.values()) or 1.0
    masses = {**fixed, **{k: rest * v / vsum for k, v in vols.items()}}

    links = tuple(
        ObjectLink(
            name=k,
            mass=masses[k],
            shapes=tuple(links_coll[k]),
            colors=tuple(links_geom[k][1]),  # type: ignore[arg-type]
            T_object_link=_frozen(T_obj_link[k]),
            visual_shapes=tuple(links_geom[k][0]),
        )
        for k in ["base", *[j["child"] for _, j in ordered]]
    )
    joints = tuple(
        ObjectJoint(
            name=k,
            type=j["type"],
            parent=j["parent"],
            child=j["child"],
            axis=_frozen(np.asarray(j["axis"], float) / np.linalg.norm(j["axis"])),
            T_parent_child=_frozen(
                invert_transform(T_obj_link[j["parent"]]) @ T_obj_link[j["child"]]
            ),
            limits=(float(j["limits"][0]), float(j["limits"][1])),
            default=float(j.get("default", 0.0)),
            friction=float(j.get("friction", 0.0)),
        )
        for k, j in ordered
    )
    for k, j in ordered:
        lo, hi = j["limits"]
        if not lo <= j.get("default", 0.0) <= hi or lo >= hi:
            raise ValidationError(
                f"limits {j['limits']} must be increasing and hold the default",
                file=file,
                where=f"{where0}.joints.{k}.limits",
            )

    frames: dict[str, NDArray[np.float64]] = {}
    frame_links: dict[str, str] = {}
    surfaces: dict[str, tuple[float, float]] = {}
    for fid, T, lname, ext, where in _frame_entries(name, spec):
        if fid in frames:
            raise ValidationError(f"duplicate frame id {fid!r}", file=file, where=where)
        if lname not in link_specs:
            raise ValidationError(f"unknown link {lname!r}", file=file, where=f"{where}.link")
        frames[fid] = _frozen(T)
        frame_links[fid] = lname
        if ext is not None:
            surfaces[fid] = ext  # type: ignore[assignment]

    def in_object(attr: str) -> tuple[Shape, ...]:
        return tuple(
            Shape(s.kind, s.size, link.T_object_link @ s.T_body_shape, mesh=s.mesh)
            for link in links
            for s in getattr(link, attr)
        )

    axis = None
    if spec.get("symmetry_axis") is not None:
        axis = np.asarray(spec["symmetry_axis"], dtype=np.float64)
        if not np.linalg.norm(axis) > 1e-9:
            raise ValidationError(
                "symmetry_axis must not be zero", file=file, where=f"{where0}.symmetry_axis"
            )
        axis = _frozen(axis / np.linalg.norm(axis))

    return ObjectModel(
        name=name,
        description=str(spec.get("description", "")),
        category=str(spec.get("category", "")),
        mass=total,
        shapes=in_object("shapes"),
        links=links,
        joints=joints,
        frames=MappingProxyType(frames),
        frame_links=MappingProxyType(frame_links),
        surfaces=MappingProxyType(surfaces),
        digest=_canonical_digest(spec),
        visual_shapes=in_object("visual_shapes"),
        symmetry_axis=axis,
        _link_index=MappingProxyType({lk.name: i for i, lk in enumerate(links)}),
    )


@functools.lru_cache(maxsize=4)
def _read_database(path: str, mtime_ns: int) -> Mapping[str, Any]:
    doc = load_validated_yaml(path, "objects.schema.json")
    return MappingProxyType(doc["objects"])


@functools.lru_cache(maxsize=512)
def _build_cached(path: str, mtime_ns: int, name: str) -> ObjectModel:
    return _build(name, _read_database(path, mtime_ns)[name], path)


class ObjectDatabase(Mapping[str, ObjectModel]):
    """Read-only mapping from object name to :class:`ObjectModel`, built lazily and cached.

    Parameters
    ----------
    path : str or Path, optional
        The database YAML; default ``workflows/objects.yaml`` of the repository.
    """

    def __init__(self, path: str | Path | None = None):
        p = Path(path or DEFAULT_OBJECTS_PATH).resolve()
        try:
            self._mtime = p.stat().st_mtime_ns
        except OSError as exc:
            raise PbdError(f"cannot read: {exc.strerror}", file=str(p)) from exc
        self.path = p
        self._specs = _read_database(str(p), self._mtime)

    def __getitem__(self, name: str) -> ObjectModel:
        if name not in self._specs:
            raise PbdError(f"unknown object {name!r}", file=str(self.path))
        return _build_cached(str(self.path), self._mtime, name)

    def __contains__(self, name: object) -> bool:
        return name in self._specs

    def __iter__(self) -> Iterator[str]:
        return iter(self._specs)

    def __len__(self) -> int:
        return len(self._specs)

    def spec(self, name: str) -> Mapping[str, Any]:
        """The raw (validated) database entry of ``name``."""
        if name not in self._specs:
            raise PbdError(f"unknown object {name!r}", file=str(self.path))
        return self._specs[name]


def load_objects(path: str | Path | None = None) -> ObjectDatabase:
    """Open the object database (schema-checked; objects are built on first access)."""
    return ObjectDatabase(path)


def load_object(name: str, path: str | Path | None = None) -> ObjectModel:
    """Build (or fetch from the per-process cache) one object of the database."""
    return ObjectDatabase(path)[name]
