"""Scenes: object instances, obstacles, the robot placement and randomized trials (DESIGN.md §4.4).

A scene file ``workflows/scenes/<task>.yaml`` (schema ``schemas/scene.schema.json``) places
instances of object-database models in the world (origin on the floor, z up). The shipped scenes
keep the thesis's table coordinates (top at 0.72 m, grasp objects at (0.90, -0.40) m, §5.2.1)
with the table's near edge at x = 0.5 m, and stand the robot base in front of it (Adero at
x = 0.30 m, Albert at x = 0.22 m) so the targets lie 0.4-0.7 m from the shoulders. An
instance is placed either by a world pose or ``on: <instance>/<frame>``, in which case its object
frame (bottom centre) goes to that frame, lifted by ``clearance`` (1 mm by default) so resting
objects never touch their support, and its ``pose`` is read relative to that frame.

Randomized trials (§5.2.1: ±0.30 m in x/y and ±45° yaw; §5.2.2: a 3 x 3 grid of positions;
§5.4.1 task A2: ±0.10 m and ±45°) are declared per instance under ``randomize:``. Offsets are
drawn uniformly and applied in the frame the instance is placed in: the position moves by the
offsets, the orientation turns about that frame's z axis. :meth:`Scene.sample` rejects draws
where instances overlap (``trimesh.collision.CollisionManager`` over python-fcl) or an object
hangs over the edge of a support surface (frames with an ``extent`` in the database), so a
sample is a valid initial state. Instances placed on another instance move with it (a bottle in
a pocket moves with the crate).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from pbd._errors import PbdError, ValidationError
from pbd.spatial import (
    invert_transform,
    matrix_from_rotvec,
    pose_from_transform,
    transform_from_pose,
    transform_points,
)
from pbd.world._frames import FrameTree
from pbd.world._objects import ObjectDatabase, ObjectModel, load_validated_yaml

DEFAULT_CLEARANCE = 0.001
_SCHEMA = "scene.schema.json"


@dataclass(frozen=True)
class RobotPlacement:
    """Which robot stands where.

    Attributes
    ----------
    name : str
        ``adero``, ``albert`` or ``pr2``.
    T_world_base : ndarray, shape (4, 4)
    configuration : Mapping[str, float]
        Initial joint values by robot joint name (may be empty).
    """

    name: str
    T_world_base: NDArray[np.float64]
    configuration: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Distribution:
    """Uniform placement offsets of one instance (ranges ``(low, high)`` or ``None``).

    Attributes
    ----------
    x, y, z : tuple of float or None
        Offset ranges in metres, in the placement frame.
    yaw : tuple of float or None
        Rotation range about the placement frame's z axis, radians.
    positions : ndarray, shape (k, 2), or None
        Candidate x, y positions replacing the nominal ones before the offsets.
    """

    x: tuple[float, float] | None = None
    y: tuple[float, float] | None = None
    z: tuple[float, float] | None = None
    yaw: tuple[float, float] | None = None
    positions: NDArray[np.float64] | None = None

    def apply(
        self, T_nominal: NDArray[np.float64], rng: np.random.Generator
    ) -> NDArray[np.float64]:
        """A random placement ``(4, 4)`` around ``T_nominal`` (both in the placement frame)."""
        T = np.array(T_nominal, dtype=np.float64)
        if self.positions is not None:
            T[:2, 3] = self.positions[rng.integers(len(self.positions))]
        for i, r in enumerate((self.x, self.y, self.z)):
            if r is not None:
                T[i, 3] += rng.uniform(*r)
        if self.yaw is not None:
            T[:3, :3] = matrix_from_rotvec([0.0, 0.0, rng.uniform(*self.yaw)]) @ T[:3, :3]
        return T


@dataclass(frozen=True, eq=False)
class Placement:
    """One instance of an object model in the scene.

    Attributes
    ----------
    name : str
        Instance name (frame ids are ``<name>/<frame>``).
    model : str
        Object-database name.
    on : str or None
        Support frame ``<instance>/<frame>``, or ``None`` for a world pose.
    T_ref_nominal : ndarray, shape (4, 4)
        Pose from the file, in the world or relative to ``on``.
    T_ref_object : ndarray, shape (4, 4)
        Current pose in the same reference (differs from nominal after :meth:`Scene.sample`).
    obstacle : bool
        Listed under ``obstacles``.
    """

    name: str
    model: str
    on: str | None
    T_ref_nominal: NDArray[np.float64]
    T_ref_object: NDArray[np.float64]
    obstacle: bool = False


@functools.lru_cache(maxsize=512)
def _hull_vertices(model: ObjectModel) -> NDArray[np.float64]:
    return np.asarray(model.mesh().convex_hull.vertices)


@dataclass(frozen=True, eq=False)
class Scene:
    """A loaded scene; immutable (``sample`` returns a new one).

    Attributes
    ----------
    name, description : str
    file : str or None
    robot : RobotPlacement
    placements : tuple of Placement
        Objects then obstacles, supports before what stands on them.
    joint_values : Mapping[str, float]
        ``<instance>/<joint>`` to value.
    randomize : Mapping[str, Distribution]
    joint_ranges : Mapping[str, tuple of float]
    clearance : float
        Metres.
    database : ObjectDatabase
    """

    name: str
    description: str
    file: str | None
    robot: RobotPlacement
    placements: tuple[Placement, ...]
    joint_values: Mapping[str, float]
    randomize: Mapping[str, Distribution]
    joint_ranges: Mapping[str, tuple[float, float]]
    clearance: float
    database: ObjectDatabase

    # --- access ---------------------------------------------------------------------------

    @property
    def names(self) -> tuple[str, ...]:
        """Instance names in placement order."""
        return tuple(p.name for p in self.placements)

    @property
    def objects(self) -> tuple[str, ...]:
        """Names of the non-obstacle instances."""
        return tuple(p.name for p in self.placements if not p.obstacle)

    @property
    def obstacles(self) -> tuple[str, ...]:
        """Names of the obstacle instances."""
        return tuple(p.name for p in self.placements if p.obstacle)

    def placement(self, name: str) -> Placement:
        """The placement of instance ``name``."""
        for p in self.placements:
            if p.name == name:
                return p
        raise PbdError(f"scene {self.name!r} has no instance {name!r}", file=self.file)

    @property
    def models(self) -> dict[str, ObjectModel]:
        """Instance name to object model."""
        return {p.name: self.database[p.model] for p in self.placements}

    def object_poses(self) -> dict[str, NDArray[np.float64]]:
        """World poses ``(4, 4)`` of every instance's object frame."""
        return _resolve(self.placements, self.models, self.joint_values, self.clearance)

    def frame_tree(self) -> FrameTree:
        """A :class:`FrameTree` over the instances, defaulting to this scene's poses and joints."""
        return FrameTree(self.models, self.object_poses(), self.joint_values)

    def link_poses(self) -> dict[tuple[str, str], NDArray[np.float64]]:
        """World poses ``(4, 4)`` of every link, keyed ``(instance, link)``."""
        return _link_poses(self.models, self.object_poses(), self.joint_values)

    # --- checks ---------------------------------------------------------------------------

    def collisions(self) -> list[tuple[str, str]]:
        """Pairs of instances whose geometry touches or overlaps, sorted."""
        return _Checker(self).collisions(self.object_poses(), self.joint_values)

    def support_violations(self) -> list[str]:
        """Instances that hang over the edge of the support surface they stand on."""
        return _support_violations(
            self.placements, self.models, self.object_poses(), self.frame_tree()
        )

    # --- randomized trials ----------------------------------------------------------------

    def sample(self, rng: np.random.Generator, max_tries: int = 500) -> Scene:
        """A new scene with poses and joint values drawn from the ``randomize`` distributions.

        Draws are rejected while instances collide or stand over a support edge.

        Parameters
        ----------
        rng : numpy.random.Generator
        max_tries : int

        Raises
        ------
        PbdError
            If no valid draw was found in ``max_tries``.
        """
        checker = _Checker(self)
        models = self.models
        for _ in range(max_tries):
            joints = dict(self.joint_values)
            for key, (lo, hi) in self.joint_ranges.items():
                joints[key] = float(rng.uniform(lo, hi))
            placements = tuple(
                replace(p, T_ref_object=self.randomize[p.name].apply(p.T_ref_nominal, rng))
                if p.name in self.randomize
                else replace(p, T_ref_object=p.T_ref_nominal)
                for p in self.placements
            )
            poses = _resolve(placements, models, joints, self.clearance)
            tree = FrameTree(models, poses, joints)
            if _support_violations(placements, models, poses, tree):
                continue
            if checker.collisions(poses, joints):
                continue
            return replace(self, placements=placements, joint_values=MappingProxyType(joints))
        raise PbdError(
            f"no collision-free sample of scene {self.name!r} in {max_tries} tries", file=self.file
        )

    # --- output ---------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The scene as a schema-valid document with the current (possibly sampled) poses.

        The randomization is left out: the document describes one fixed trial (what a robot
        test or a recording's ``scene.yaml`` attachment needs).
        """

        def inst(p: Placement) -> dict[str, Any]:
            d: dict[str, Any] = {"model": p.model, "pose": _pose_list(p.T_ref_object)}
            if p.on:
                d["on"] = p.on
            return d

        doc: dict[str, Any] = {
            "format": "pbd.scene/1",
            "name": self.name,
            "description": self.description,
            "object_database": str(self.database.path),
            "clearance": self.clearance,
            "robot": {
                "name": self.robot.name,
                "base_pose": _pose_list(self.robot.T_world_base),
                "configuration": dict(self.robot.configuration),
            },
            "objects": {p.name: inst(p) for p in self.placements if not p.obstacle},
            "obstacles": {p.name: inst(p) for p in self.placements if p.obstacle},
            "joints": dict(self.joint_values),
        }
        return doc


def _pose_list(T: NDArray[np.float64]) -> list[float]:
    return [round(float(v), 9) for v in pose_from_transform(T)]


def _lift(clearance: float) -> NDArray[np.float64]:
    T = np.eye(4)
    T[2, 3] = clearance
    return T


def _resolve(
    placements: tuple[Placement, ...],
    models: Mapping[str, ObjectModel],
    joints: Mapping[str, float],
    clearance: float,
) -> dict[str, NDArray[np.float64]]:
    """World poses of all instances; ``placements`` are ordered supports first."""
    poses: dict[str, NDArray[np.float64]] = {}
    for p in placements:
        if p.on is None:
            poses[p.name] = p.T_ref_object
            continue
        sup = p.on.split("/", 1)[0]
        tree = FrameTree(
            {sup: models[sup]},
            {sup: poses[sup]},
            {k: v for k, v in joints.items() if k.split("/", 1)[0] == sup},
        )
        T_w_f = tree.world_poses(p.on)[0]
        poses[p.name] = T_w_f @ _lift(clearance) @ p.T_ref_object
    return poses


def _link_poses(
    models: Mapping[str, ObjectModel],
    poses: Mapping[str, NDArray[np.float64]],
    joints: Mapping[str, float],
) -> dict[tuple[str, str], NDArray[np.float64]]:
    out = {}
    for inst, m in models.items():
        q = {j.name: joints[f"{inst}/{j.name}"] for j in m.joints if f"{inst}/{j.name}" in joints}
        for link, T in m.link_transforms(q, 1).items():
            out[(inst, link)] = poses[inst] @ T[0]
    return out


def _support_violations(
    placements: tuple[Placement, ...],
    models: Mapping[str, ObjectModel],
    poses: Mapping[str, NDArray[np.float64]],
    tree: FrameTree,
) -> list[str]:
    bad = []
    for p in placements:
        if p.on is None:
            continue
        sup, local = p.on.split("/", 1)
        ext = models[sup].surfaces.get(f"{models[sup].name}/{local}")
        if ext is None:
            continue
        T_f_o = invert_transform(tree.world_poses(p.on)[0]) @ poses[p.name]
        v = transform_points(T_f_o, _hull_vertices(models[p.name]))
        if np.any(np.abs(v[:, 0]) > ext[0] / 2 + 1e-9) or np.any(
            np.abs(v[:, 1]) > ext[1] / 2 + 1e-9
        ):
            bad.append(p.name)
    return bad


class _Checker:
    """A collision manager built once per scene; poses are updated per query."""

    def __init__(self, scene: Scene):
        self.manager = trimesh.collision.CollisionManager()
        self.models = scene.models
        for inst, m in self.models.items():
            for link in m.links:
                self.manager.add_object(f"{inst}\x1f{link.name}", link.mesh())

    def collisions(
        self, poses: Mapping[str, NDArray[np.float64]], joints: Mapping[str, float]
    ) -> list[tuple[str, str]]:
        for (inst, link), T in _link_poses(self.models, poses, joints).items():
            self.manager.set_transform(f"{inst}\x1f{link}", T)
        hit, names = self.manager.in_collision_internal(return_names=True)
        if not hit:
            return []
        pairs = set()
        for a, b in names:
            ia, ib = a.split("\x1f")[0], b.split("\x1f")[0]
            if ia != ib:  # links of one object touch at their joints by construction
                pairs.add(tuple(sorted((ia, ib))))
        return sorted(pairs)


# --- loading -------------------------------------------------------------------------------


def _normalize(doc: Any) -> Any:
    """Undo YAML 1.1's reading of an unquoted ``on:`` key as ``True`` inside instances."""
    if not isinstance(doc, dict):
        return doc
    for section in ("objects", "obstacles"):
        entries = doc.get(section)
        if isinstance(entries, dict):
            for e in entries.values():
                if isinstance(e, dict) and True in e and "on" not in e:
                    e["on"] = e.pop(True)
    return doc


def _range(r: Any) -> tuple[float, float] | None:
    return None if r is None else (float(r[0]), float(r[1]))


def load_scene(path: str | Path, database: ObjectDatabase | None = None) -> Scene:
    """Load and check a scene file.

    Parameters
    ----------
    path : str or Path
        ``workflows/scenes/<task>.yaml``.
    database : ObjectDatabase, optional
        Overrides the file's ``object_database``.

    Raises
    ------
    SchemaError, ValidationError
        ``file: yaml.path: message`` for schema violations, unknown models, instances, frames or
        joints, and cyclic ``on`` references.
    """
    path = Path(path)
    file = str(path)
    doc = load_validated_yaml(path, _SCHEMA, normalize=_normalize)
    if database is None:
        db_path = doc.get("object_database")
        database = ObjectDatabase(path.parent / db_path if db_path else None)

    entries: dict[str, tuple[str, dict[str, Any], bool]] = {}
    for section, obstacle in (("objects", False), ("obstacles", True)):
        for name, e in (doc.get(section) or {}).items():
            if name in entries:
                raise ValidationError(
                    f"instance {name!r} is defined twice", file=file, where=f"{section}.{name}"
                )
            if e["model"] not in database:
                raise ValidationError(
                    f"unknown object model {e['model']!r} (not in {database.path})",
                    file=file,
                    where=f"{section}.{name}.model",
                )
            entries[name] = (section, e, obstacle)

    # Supports first (topological order over `on`), so a placement can be resolved in one pass.
    order: list[str] = []
    state: dict[str, int] = {}

    def visit(name: str, chain: tuple[str, ...]) -> None:
        if state.get(name) == 2:
            return
        section, e, _ = entries[name]
        if state.get(name) == 1:
            raise ValidationError(
                f"placement cycle {' -> '.join((*chain, name))}",
                file=file,
                where=f"{section}.{name}.on",
            )
        state[name] = 1
        if "on" in e:
            sup, local = e["on"].split("/", 1)
            if sup not in entries:
                raise ValidationError(
                    f"unknown instance {sup!r}", file=file, where=f"{section}.{name}.on"
                )
            sup_model = database[entries[sup][1]["model"]]
            if f"{sup_model.name}/{local}" not in sup_model.frames:
                raise ValidationError(
                    f"unknown frame {e['on']!r} (model {sup_model.name!r} has no frame {local!r})",
                    file=file,
                    where=f"{section}.{name}.on",
                )
            visit(sup, (*chain, name))
        state[name] = 2
        order.append(name)

    for name in entries:
        visit(name, ())

    placements = []
    for name in order:
        section, e, obstacle = entries[name]
        T = transform_from_pose(e.get("pose", [0.0] * 6))
        placements.append(Placement(name, e["model"], e.get("on"), T, T, obstacle))

    def check_joint(key: str, where: str) -> None:
        inst, joint = key.split("/", 1)
        if inst not in entries:
            raise ValidationError(f"unknown instance {inst!r}", file=file, where=where)
        model = database[entries[inst][1]["model"]]
        if joint not in {j.name for j in model.joints}:
            raise ValidationError(
                f"object {model.name!r} has no joint {joint!r}", file=file, where=where
            )

    joints = {}
    for key, v in (doc.get("joints") or {}).items():
        check_joint(key, f"joints.{key}")
        inst, jname = key.split("/", 1)
        lo, hi = database[entries[inst][1]["model"]].joint(jname).limits
        if not lo <= v <= hi:
            raise ValidationError(
                f"value {v} outside the joint limits [{lo}, {hi}]", file=file, where=f"joints.{key}"
            )
        joints[key] = float(v)
    joint_ranges = {}
    for key, r in (doc.get("randomize_joints") or {}).items():
        check_joint(key, f"randomize_joints.{key}")
        joint_ranges[key] = (float(r[0]), float(r[1]))

    randomize = {}
    for name, d in (doc.get("randomize") or {}).items():
        if name not in entries:
            raise ValidationError(
                f"unknown instance {name!r}", file=file, where=f"randomize.{name}"
            )
        for k in ("x", "y", "z", "yaw"):
            if k in d and d[k][0] > d[k][1]:
                raise ValidationError(
                    f"range {d[k]} is decreasing", file=file, where=f"randomize.{name}.{k}"
                )
        randomize[name] = Distribution(
            x=_range(d.get("x")),
            y=_range(d.get("y")),
            z=_range(d.get("z")),
            yaw=_range(d.get("yaw")),
            positions=np.asarray(d["positions"], dtype=np.float64) if "positions" in d else None,
        )

    r = doc["robot"]
    return Scene(
        name=doc["name"],
        description=str(doc.get("description", "")),
        file=file,
        robot=RobotPlacement(
            r["name"],
            transform_from_pose(r["base_pose"]),
            MappingProxyType({k: float(v) for k, v in (r.get("configuration") or {}).items()}),
        ),
        placements=tuple(placements),
        joint_values=MappingProxyType(joints),
        randomize=MappingProxyType(randomize),
        joint_ranges=MappingProxyType(joint_ranges),
        clearance=float(doc.get("clearance", DEFAULT_CLEARANCE)),
        database=database,
    )


SCENES_DIR = Path(__file__).resolve().parents[2] / "workflows" / "scenes"


def scene_path(task: str) -> Path:
    """Path of the scene file of a task name (``workflows/scenes/<task>.yaml``)."""
    return SCENES_DIR / f"{task}.yaml"
