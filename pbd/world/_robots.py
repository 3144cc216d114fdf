"""Robot descriptions: ``workflows/robots/<name>.yaml`` and a URDF (DESIGN.md §4.4, §7; §5.1, 5.7).

A robot YAML (schema ``schemas/robot.schema.json``) names its URDF, the arm chains and hands per
side, named frames and a home configuration::

    format: pbd.robot/1
    name: adero
    urdf: {source: generated, file: adero.urdf}          # or source: example-robot-data
    generator: {kind: arms_on_base, ...}                  # parameters of the generated URDF
    arms:  {left: {root: base_link, tip: left/tcp}, ...}  # chain = movable joints root -> tip
    hands: {left: {root: left_wrist}, ...}                # hand = movable joints below root
    frames: {left/tcp: {link: left_palm, pose: [x, y, z, rx, ry, rz]}, ...}
    home: {left_iiwa_joint_2: 0.5, ...}                   # others 0 (clipped to the limits)

Frame names follow ``<side>/tcp``, ``<side>/wrist``, ``<side>/palm`` and
``<side>/<finger>.tip``. Every ``<side>/tcp`` has z along the approach direction (out of the palm,
or between the gripper fingers).

URDF sources: ``generated`` URDFs live next to the YAML (regenerate with
:func:`regenerate_urdf`); ``example-robot-data`` URDFs are read from the wheel's
``cmeel.prefix/share/example-robot-data`` in site-packages and rewritten once into a cache
directory (``$PBD_CACHE_DIR`` or ``~/.cache/pbd``, file name keyed by content hash) with absolute
mesh paths and continuous joints turned into revolute joints with limits ``±continuous_limit``
(default pi), so that every joint has one coordinate in Pinocchio and pybullet alike.

Self-collision (:attr:`Robot.adjacent_pairs`, the pairs *not* checked; the reason per pair in
:attr:`Robot.disabled_collisions`) is decided as MoveIt's Setup Assistant builds its allowed
collision matrix (``compute_default_collisions``), over the links with geometry:

* ``adjacent``: joined by one joint, or by a chain of links without geometry
  (:func:`~pbd.world._urdf_gen.connected_link_pairs`);
* ``default``: overlapping at the home configuration (so home must be a sensible, open-handed
  pose);
* ``always``: in collision in more than 95 % of a batch of 200 seeded uniform random
  configurations (all joints within their limits), batches repeated until one disables no new
  pair (at most :data:`ALWAYS_MAX_BATCHES`);
* ``srdf``: the SRDF's ``disable_collisions`` pairs when the YAML names one.

Wrist correspondence (the geometric part of the thesis's §4.3 correspondence): every hand with
``<side>/wrist``, the grasp-centre frames ``<side>/palm``, ``<side>/{thumb,index,middle}.tip``
and finger joints named like the human hand's (``<side>_<finger>_<joint>``, the anthropomorphic
hands) gets a frame ``<side>/human_wrist`` on its wrist link (not in the YAML, whose schema
names only the standard frames): the pose of a human (:class:`pbd.world.HumanHand`) wrist at
which the human hand and the robot hand have the same **grasp centre** — the mean of the palm
centre and the thumb, index and middle fingertips, both hands in the power-grasp prototype
posture (:data:`GRASP_CENTRE_POSTURE`; robot joints take the human values by name, clipped to
their limits) — with the wrist axes shared. Human wrist constraints of a learned model are
planned on this frame (:func:`pbd.planning.map_to_robot`). Adero's 1.5x hand: 33 mm towards
the fingertips, 12 mm radial and 32 mm palmar of the robot wrist.

Pairs never seen in collision stay checked (MoveIt's optional "never" step is not applied: a
claim of absence from samples, and the broad phase makes such pairs cheap). So the pairs that can
collide are checked: links two or more joints apart on one arm (iiwa links 1-3, 2-4, 3-5 do
collide near the joint limits with the fitted capsules), the hand against its own upper arm, one
arm against the other and every link against the torso.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import site
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

import jsonschema
import numpy as np
import yaml
from numpy.typing import NDArray

from pbd._atomic import write_text_atomic
from pbd._errors import SchemaError, ValidationError
from pbd.spatial import transform_from_pose
from pbd.world._geometry import Shape
from pbd.world._kinematics import Kinematics
from pbd.world._urdf_gen import connected_link_pairs, parse_collision_shapes

_REPO = Path(__file__).resolve().parents[2]
ROBOTS_DIR = _REPO / "workflows" / "robots"
_SCHEMA = _REPO / "schemas" / "robot.schema.json"
SIDES = ("left", "right")
ALWAYS_FRACTION = 0.95
ALWAYS_BATCH = 200
ALWAYS_MAX_BATCHES = 10
ALWAYS_SEED = 0

#: ``<side>/human_wrist``: the wrist-correspondence frame (module docstring).
HUMAN_WRIST = "human_wrist"
#: The posture (:data:`pbd.world.POSTURES`) and hand frames that define the grasp centre.
GRASP_CENTRE_POSTURE = "power_cylindrical"
GRASP_CENTRE_FRAMES = ("palm", "thumb.tip", "index.tip", "middle.tip")


@dataclass(frozen=True, eq=False)
class RobotFrame:
    """A named frame fixed to a link: ``T_link_frame`` ``(4, 4)``."""

    name: str
    link: str
    T_link_frame: NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Robot:
    """An immutable robot record.

    Attributes
    ----------
    name : str
    urdf_path : Path
        The URDF that the kinematics, pybullet and the plan MCAP use.
    joint_names : tuple of str
        Movable joints in configuration order (Pinocchio's depth-first order).
    lower, upper : ndarray, shape (dof,)
        Joint limits (rad or m).
    arms : mapping of side -> tuple of int
        Joint indices of each arm chain (root to tip).
    arm_tips : mapping of side -> str
        The frame each arm chain ends in (its IK frame, ``<side>/tcp``).
    hands : mapping of side -> tuple of int
        Joint indices of each hand.
    frames : mapping of str -> RobotFrame
        Named frames.
    link_names : tuple of str
        All URDF links.
    link_parents : mapping of str -> str or None
        Parent link of each link (None for the root).
    link_shapes : mapping of str -> tuple of Shape
        Collision geometry per link in the link frame (empty tuple if none).
    adjacent_pairs : frozenset of tuple of str
        Sorted link pairs excluded from self-collision checks (module notes).
    home : ndarray, shape (dof,)
        Home configuration.
    source : Path
        The robot YAML file.
    disabled_collisions : mapping of (str, str) -> str
        Why each pair of ``adjacent_pairs`` is excluded: ``"adjacent"``, ``"default"``,
        ``"always"`` or ``"srdf"`` (the first reason that applies, in that order).
    """

    name: str
    urdf_path: Path
    joint_names: tuple[str, ...]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    arms: MappingProxyType
    arm_tips: MappingProxyType
    hands: MappingProxyType
    frames: MappingProxyType
    link_names: tuple[str, ...]
    link_parents: MappingProxyType
    link_shapes: MappingProxyType
    adjacent_pairs: frozenset[tuple[str, str]]
    home: NDArray[np.float64]
    source: Path
    disabled_collisions: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    @property
    def dof(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    @property
    def urdf_text(self) -> str:
        """The URDF as a string (for ``/robot_description``)."""
        return self.urdf_path.read_text(encoding="utf-8")

    def joint_index(self, name: str) -> int:
        """Index of a joint in the configuration vector."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise ValidationError(f"robot {self.name!r} has no joint {name!r}") from None

    def kinematics(self) -> Kinematics:
        """A new :class:`Kinematics` (Pinocchio model + numpy tree) with the named frames and arm
        chains (chain names are the sides)."""
        return Kinematics(
            self.urdf_text,
            frames={n: (f.link, f.T_link_frame) for n, f in self.frames.items()},
            chains=dict(self.arms),
        )


def _frozen(a: Any) -> NDArray[np.float64]:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def example_robot_data_dir() -> Path:
    """The ``share`` directory of the example-robot-data wheel (holds ``example-robot-data/``)."""
    cands = [*sys.path, *site.getsitepackages(), site.getusersitepackages()]
    for c in cands:
        d = Path(c) / "cmeel.prefix" / "share"
        if (d / "example-robot-data" / "robots").is_dir():
            return d
    raise ValidationError(
        "example-robot-data not found in site-packages (pip install example-robot-data)"
    )


def cache_dir() -> Path:
    """Where rewritten third-party URDFs are kept (``$PBD_CACHE_DIR`` or ``~/.cache/pbd``)."""
    return Path(os.environ.get("PBD_CACHE_DIR", Path.home() / ".cache" / "pbd")) / "robots"


@lru_cache(maxsize=1)
def _schema() -> dict[str, Any]:
    return json.loads(_SCHEMA.read_text(encoding="utf-8"))


def read_robot_yaml(path: Path) -> dict[str, Any]:
    """Read and schema-validate a robot YAML file."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as e:
        raise ValidationError(f"invalid YAML: {e}", file=str(path)) from None
    except OSError as e:
        raise ValidationError(f"cannot read robot file: {e.strerror}", file=str(path)) from None
    errors = sorted(
        jsonschema.Draft202012Validator(_schema()).iter_errors(doc), key=lambda e: e.json_path
    )
    if errors:
        e = errors[0]
        raise SchemaError(e.message, file=str(path), where=e.json_path)
    return doc


def _rewrite_third_party(urdf: Path, share: Path, limit: float) -> str:
    """URDF text with absolute mesh paths and continuous joints turned revolute."""
    root = ET.parse(urdf).getroot()
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename", "")
        if fn.startswith("package://"):
            rel = fn[len("package://") :]
            hits = [
                d / rel
                for d in (share, share / "example-robot-data" / "robots")
                if (d / rel).exists()
            ]
            if not hits:
                raise ValidationError(f"mesh {fn!r} not found", file=str(urdf))
            mesh.set("filename", str(hits[0]))
        elif not Path(fn).is_absolute():
            mesh.set("filename", str(urdf.parent / fn))
    for j in root.iter("joint"):
        if j.get("type") == "continuous":
            j.set("type", "revolute")
            lim = j.find("limit")
            if lim is None:
                lim = ET.SubElement(j, "limit", {"effort": "10", "velocity": "1"})
            lim.set("lower", repr(-limit))
            lim.set("upper", repr(limit))
    return ET.tostring(root, encoding="unicode")


def _third_party_urdf(name: str, doc: dict[str, Any], yaml_path: Path) -> Path:
    share = example_robot_data_dir()
    src = share / "example-robot-data" / doc["urdf"]["path"]
    if not src.exists():
        raise ValidationError(f"URDF {src} not found", file=str(yaml_path), where="urdf.path")
    text = _rewrite_third_party(src, share, float(doc["urdf"].get("continuous_limit", math.pi)))
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    out = cache_dir() / f"{name}-{digest}.urdf"
    if not out.exists():
        write_text_atomic(out, text)
    return out


def _srdf_pairs(path: Path) -> set[tuple[str, str]]:
    root = ET.parse(path).getroot()
    pairs = set()
    for el in root.iter("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        if a and b:
            pairs.add((a, b) if a < b else (b, a))
    return pairs


def _sorted(a: str, b: str) -> tuple[str, str]:
    return (a, b) if a < b else (b, a)


def _disabled_collisions(
    kin: Kinematics,
    shapes: dict[str, tuple[Shape, ...]],
    parents: dict[str, str | None],
    home: NDArray[np.float64],
    srdf_pairs: set[tuple[str, str]],
    *,
    seed: int = ALWAYS_SEED,
) -> dict[tuple[str, str], str]:
    """The pairs excluded from self-collision checks and why (module notes; MoveIt's
    ``compute_default_collisions``: adjacent, default, always)."""
    from pbd.world._collision import CollisionWorld  # _collision imports nothing of ours

    links = [n for n in parents if shapes.get(n)]
    reasons: dict[tuple[str, str], str] = {}
    for p in connected_link_pairs(parents, shapes):
        reasons.setdefault(p, "adjacent")
    world = CollisionWorld()
    world.add_robot({n: shapes[n] for n in links}, reasons)

    def colliding(q: NDArray[np.float64]) -> list[tuple[str, str]]:
        world.set_poses(kin.fk(q, links))
        return [_sorted(a, b) for a, b in world.self_collision()]

    # Default: overlap at home by construction (e.g. the fitted iiwa capsules of links 5 and 7
    # near a straight wrist), so checking them would reject every configuration near home.
    for p in colliding(home):
        reasons.setdefault(p, "default")
    world.allow(list(reasons))
    rng = np.random.default_rng(seed)
    for _ in range(ALWAYS_MAX_BATCHES):
        Q = rng.uniform(kin.lower, kin.upper, size=(ALWAYS_BATCH, kin.dof))
        counts: dict[tuple[str, str], int] = {}
        for q in Q:
            for p in colliding(q):
                counts[p] = counts.get(p, 0) + 1
        new = [p for p, c in counts.items() if c > ALWAYS_FRACTION * ALWAYS_BATCH]
        if not new:
            break
        for p in new:
            reasons.setdefault(p, "always")
        world.allow(new)
    for p in srdf_pairs:
        reasons.setdefault(p, "srdf")
    return reasons


def grasp_centre(poses: dict[str, NDArray[np.float64]], side: str) -> NDArray[np.float64]:
    """The grasp centre ``(3,)``: mean position of ``side``'s :data:`GRASP_CENTRE_FRAMES` in
    ``poses`` (frame -> ``(4, 4)`` in any common reference frame)."""
    return np.mean([np.asarray(poses[f"{side}/{f}"])[:3, 3] for f in GRASP_CENTRE_FRAMES], axis=0)


def _human_wrist_offset(
    kin: Kinematics, frames: dict[str, RobotFrame], side: str
) -> NDArray[np.float64] | None:
    """``T_wrist_humanwrist`` ``(4, 4)`` of ``side``'s hand (module docstring, wrist
    correspondence), or None for a hand without the grasp-centre frames or human-named joints."""
    from pbd.world._hand import POSTURES, HumanHand

    need = [f"{side}/wrist", *(f"{side}/{f}" for f in GRASP_CENTRE_FRAMES)]
    if any(f not in frames for f in need):
        return None
    human = HumanHand(side)
    qh = np.asarray(POSTURES[GRASP_CENTRE_POSTURE], dtype=np.float64)
    c_h = grasp_centre({k: v[0] for k, v in human.frame_poses(qh[None]).items()}, side)
    q = np.clip(np.zeros(kin.dof), kin.lower, kin.upper)
    named = [n for n in human.joint_names if n in kin.joint_names]
    if not named:
        return None
    for v, n in zip(qh, human.joint_names, strict=True):
        if n in kin.joint_names:
            j = kin.joint_names.index(n)
            q[j] = np.clip(v, kin.lower[j], kin.upper[j])
    P = {f: kin.frame_pose(q, f) for f in need}
    Tinv = np.linalg.inv(P[need[0]])
    c_r = grasp_centre({f: Tinv @ P[f] for f in need[1:]}, side)
    T = np.eye(4)
    T[:3, 3] = c_r - c_h
    return T


def _path_joints(
    root: str, tip: str, parents: dict[str, str | None], joint_of: dict[str, str]
) -> list[str]:
    chain = []
    link = tip
    while link != root:
        p = parents.get(link)
        if p is None:
            raise ValidationError(f"link {tip!r} is not below {root!r}")
        chain.append(joint_of[link])
        link = p
    return chain[::-1]


def load_robot(name: str | Path, robots_dir: Path | None = None) -> Robot:
    """Load a robot by name (``<robots_dir>/<name>.yaml``) or from a YAML path.

    Results are memoised per (name, directory); a :class:`Robot` is immutable.
    """
    p = Path(name)
    path = p if p.suffix in (".yaml", ".yml") else Path(robots_dir or ROBOTS_DIR) / f"{name}.yaml"
    return _load(path.resolve())


@lru_cache(maxsize=16)
def _load(path: Path) -> Robot:
    doc = read_robot_yaml(path)
    name = doc["name"]
    if doc["urdf"]["source"] == "generated":
        urdf = path.parent / doc["urdf"]["file"]
        if not urdf.exists():
            raise ValidationError(
                f"generated URDF {urdf.name} missing; run pbd.world.regenerate_urdf({name!r})",
                file=str(path),
                where="urdf.file",
            )
        package_dirs: list[Path] = []
    else:
        urdf = _third_party_urdf(name, doc, path)
        package_dirs = [example_robot_data_dir()]
    text = urdf.read_text(encoding="utf-8")
    root = ET.fromstring(text)
    parents: dict[str, str | None] = {str(lk.get("name")): None for lk in root.findall("link")}
    joint_of: dict[str, str] = {}
    for j in root.findall("joint"):
        c = str(j.find("child").get("link"))  # type: ignore[union-attr]
        parents[c] = str(j.find("parent").get("link"))  # type: ignore[union-attr]
        joint_of[c] = str(j.get("name"))

    frames: dict[str, RobotFrame] = {}
    for fname, f in doc.get("frames", {}).items():
        if f["link"] not in parents:
            raise ValidationError(
                f"unknown link {f['link']!r}", file=str(path), where=f"frames.{fname}.link"
            )
        frames[fname] = RobotFrame(
            fname, f["link"], _frozen(transform_from_pose(f.get("pose", [0.0] * 6)))
        )
    kin = Kinematics(text, frames={n: (f.link, f.T_link_frame) for n, f in frames.items()})
    jn = kin.joint_names
    for side in doc.get("hands", {}):
        T = _human_wrist_offset(kin, frames, side)
        if T is not None:
            w = frames[f"{side}/wrist"]
            hw = f"{side}/{HUMAN_WRIST}"
            frames[hw] = RobotFrame(hw, w.link, _frozen(w.T_link_frame @ T))

    def indices(joints: list[str]) -> tuple[int, ...]:
        return tuple(jn.index(j) for j in joints if j in jn)

    arms, tips = {}, {}
    for side, a in doc.get("arms", {}).items():
        where = f"arms.{side}"
        if a["tip"] not in frames and a["tip"] not in parents:
            raise ValidationError(f"unknown tip frame {a['tip']!r}", file=str(path), where=where)
        tip_link = frames[a["tip"]].link if a["tip"] in frames else a["tip"]
        try:
            arms[side] = indices(_path_joints(a["root"], tip_link, parents, joint_of))
        except ValidationError as e:
            raise ValidationError(e.message, file=str(path), where=where) from None
        tips[side] = a["tip"]
    hands = {}
    for side, h in doc.get("hands", {}).items():
        if h["root"] not in parents:
            raise ValidationError(
                f"unknown link {h['root']!r}", file=str(path), where=f"hands.{side}.root"
            )
        below = []
        for link in parents:
            x: str | None = link
            while x is not None and x != h["root"]:
                x = parents[x]
            if x is not None and link != h["root"]:
                below.append(joint_of[link])
        hands[side] = tuple(sorted(indices(below)))

    home = np.zeros(kin.dof)
    for j, v in doc.get("home", {}).items():
        if j not in jn:
            raise ValidationError(f"unknown joint {j!r}", file=str(path), where=f"home.{j}")
        home[jn.index(j)] = float(v)
    home = np.clip(home, kin.lower, kin.upper)

    shapes = parse_collision_shapes(urdf, package_dirs)
    srdf = doc["urdf"].get("srdf")
    srdf_pairs = (
        _srdf_pairs(example_robot_data_dir() / "example-robot-data" / srdf) if srdf else set()
    )
    disabled = _disabled_collisions(kin, shapes, parents, home, srdf_pairs)
    return Robot(
        name=name,
        urdf_path=urdf,
        joint_names=jn,
        lower=_frozen(kin.lower),
        upper=_frozen(kin.upper),
        arms=MappingProxyType(arms),
        arm_tips=MappingProxyType(tips),
        hands=MappingProxyType(hands),
        frames=MappingProxyType(frames),
        link_names=tuple(parents),
        link_parents=MappingProxyType(parents),
        link_shapes=MappingProxyType(shapes),
        adjacent_pairs=frozenset(disabled),
        home=_frozen(home),
        source=path,
        disabled_collisions=MappingProxyType(disabled),
    )


def list_robots(robots_dir: Path | None = None) -> list[str]:
    """Names of the robot YAML files in ``robots_dir`` (default ``workflows/robots``)."""
    return sorted(p.stem for p in Path(robots_dir or ROBOTS_DIR).glob("*.yaml"))


def generated_urdf_text(name: str, robots_dir: Path | None = None) -> str:
    """The URDF text that the ``generator:`` block of a robot YAML produces."""
    from pbd.world._robot_gen import generate_robot_urdf

    path = Path(robots_dir or ROBOTS_DIR) / f"{name}.yaml"
    doc = read_robot_yaml(path)
    if doc["urdf"]["source"] != "generated":
        raise ValidationError("robot URDF is not generated", file=str(path), where="urdf.source")
    return generate_robot_urdf(doc["name"], doc["generator"])


def regenerate_urdf(name: str, robots_dir: Path | None = None) -> Path:
    """Write the generated URDF of a robot next to its YAML (atomically) and return its path."""
    d = Path(robots_dir or ROBOTS_DIR)
    doc = read_robot_yaml(d / f"{name}.yaml")
    out = d / doc["urdf"]["file"]
    write_text_atomic(out, generated_urdf_text(name, d))
    _load.cache_clear()
    return out
