"""The teacher's hand: an articulated 20-DOF human hand model (thesis §4.1.1-4.1.2, DESIGN.md §7).

A data glove (the thesis uses CyberGlove II) measures 4 DOF per finger; the model has exactly those
joints, in glove order (``HumanHand.joint_names``)::

    thumb:  cmc_abd, cmc_flex, mcp, ip
    index, middle, ring, little:  mcp_abd, mcp_flex, pip, dip

Segment lengths are the hand-length coefficients of Buchholz, Armstrong & Goldstein (1992),
"Anthropometric data for describing the kinematics of the human hand", Ergonomics 35(3):261-273
(metacarpal, proximal, middle, distal as fractions of hand length), with a typical adult male hand
length of 0.19 m. The model (user-independent, like Fig. 4.3d) is a tree of capsules, one per
phalanx, on a palm box.

Frames (right hand; the left hand is its mirror image across the x-z plane of the wrist frame):

* ``<side>/wrist``: origin at the wrist (the carpometacarpal line), x toward the fingertips along
  the middle finger, z out of the back of the hand, y = z cross x (toward the thumb on the right
  hand, away from it on the left).
* ``<side>/palm``: centre of the palmar surface, axes as the wrist.
* ``<side>/<finger>.tip``: the end of each distal phalanx, x along the phalanx.

Signs: flexion is positive (about the joint's y axis, toward the palm); abduction is positive
toward the thumb side (radial) on both hands; the thumb's CMC abduction moves it out of the palm
plane (palmar abduction). Zero angles are the flat hand.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from pathlib import Path
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from pbd._atomic import write_text_atomic
from pbd._errors import ValidationError
from pbd.world._geometry import Shape
from pbd.world._kinematics import Kinematics
from pbd.world._urdf_gen import (
    FingerSpec,
    JointSpec,
    LinkSpec,
    SegmentSpec,
    adjacent_link_pairs,
    finger_specs,
    mirror_specs,
    urdf_from_specs,
)

FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "little")

#: Segment lengths as fractions of hand length (Buchholz et al. 1992, Table 2): thumb
#: (metacarpal, proximal, distal); fingers (metacarpal, proximal, middle, distal).
SEGMENT_COEFFICIENTS: dict[str, tuple[float, ...]] = {
    "thumb": (0.251, 0.196, 0.158),
    "index": (0.374, 0.265, 0.143, 0.097),
    "middle": (0.373, 0.277, 0.170, 0.108),
    "ring": (0.336, 0.259, 0.165, 0.107),
    "little": (0.295, 0.206, 0.117, 0.093),
}

#: Typical adult male hand length (wrist crease to middle fingertip), m.
HAND_LENGTH = 0.19

#: Phalanx radii (m), proximal to distal, from typical finger widths (~18 mm index proximal).
_RADII: dict[str, tuple[float, float, float]] = {
    "thumb": (0.0110, 0.0100, 0.0090),
    "index": (0.0090, 0.0080, 0.0072),
    "middle": (0.0092, 0.0082, 0.0074),
    "ring": (0.0085, 0.0077, 0.0070),
    "little": (0.0075, 0.0068, 0.0062),
}

#: MCP lateral offsets (m) in the right wrist frame (+y = radial); breadth at the MCPs ~ 85 mm.
_MCP_Y: dict[str, float] = {"index": 0.030, "middle": 0.009, "ring": -0.012, "little": -0.031}

#: Human joint limits (rad), per finger in glove order (active range of motion, rounded).
HUMAN_LIMITS: dict[str, tuple[tuple[float, float], ...]] = {
    "thumb": ((-0.35, 1.05), (-0.35, 1.05), (-0.20, 1.05), (-0.30, 1.40)),
    **{
        f: ((-0.35, 0.35), (-0.35, 1.57), (0.0, 1.92), (-0.10, 1.40))
        for f in ("index", "middle", "ring", "little")
    },
}

JOINT_SUFFIXES: dict[str, tuple[str, str, str, str]] = {
    "thumb": ("cmc_abd", "cmc_flex", "mcp", "ip"),
    **{f: ("mcp_abd", "mcp_flex", "pip", "dip") for f in ("index", "middle", "ring", "little")},
}

_Y = (0.0, 1.0, 0.0)
_Z = (0.0, 0.0, 1.0)


def thumb_base(scale: float = 1.0) -> NDArray[np.float64]:
    """Pose of the thumb CMC joint frame in the right wrist frame.

    The flat thumb points 40 degrees radially off the fingers and is pronated by 60 degrees so
    that its flexion (about its y axis) sweeps across the palm toward the little finger.
    """
    T = np.eye(4)
    T[:3, :3] = (
        Rotation.from_euler("z", 40, degrees=True) * Rotation.from_euler("x", -60, degrees=True)
    ).as_matrix()
    T[:3, 3] = np.array([0.012, 0.022, -0.012]) * scale
    return T


def anthropomorphic_fingers(
    fingers: Sequence[str] = FINGERS,
    *,
    hand_length: float = HAND_LENGTH,
    scale: float = 1.0,
    limits: dict[str, tuple[tuple[float, float], ...]] | None = None,
) -> list[FingerSpec]:
    """Finger chains of a right human-like hand (also the robot hands, at ``scale`` 1.5).

    Parameters
    ----------
    fingers : sequence of str
        A subset of :data:`FINGERS`.
    hand_length : float
        Hand length in m (segment lengths are coefficients times this).
    scale : float
        Uniform size factor on lengths, radii and placement.
    limits : dict, optional
        Per-finger joint limits in glove order (default :data:`HUMAN_LIMITS`).
    """
    limits = limits or HUMAN_LIMITS
    out = []
    for f in fingers:
        if f not in SEGMENT_COEFFICIENTS:
            raise ValidationError(f"unknown finger {f!r}; expected one of {FINGERS}")
        c = np.asarray(SEGMENT_COEFFICIENTS[f]) * hand_length * scale
        r = np.asarray(_RADII[f]) * scale
        sfx, lim = JOINT_SUFFIXES[f], limits[f]
        if f == "thumb":
            T = thumb_base(scale)
            lengths, names = c, ("metacarpal", "proximal", "distal")
        else:
            T = np.eye(4)
            T[:3, 3] = [c[0], _MCP_Y[f] * scale, 0.0]
            lengths, names = c[1:], ("proximal", "middle", "distal")
        segs = (
            SegmentSpec(
                names[0],
                float(lengths[0]),
                float(r[0]),
                ((sfx[0], _Z, *lim[0]), (sfx[1], _Y, *lim[1])),
            ),
            SegmentSpec(names[1], float(lengths[1]), float(r[1]), ((sfx[2], _Y, *lim[2]),)),
            SegmentSpec(names[2], float(lengths[2]), float(r[2]), ((sfx[3], _Y, *lim[3]),)),
        )
        out.append(FingerSpec(f, T, segs))
    return out


def hand_specs(
    side: str,
    fingers: Sequence[FingerSpec],
    *,
    palm_size: tuple[float, float, float],
    palm_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
    prefix: str | None = None,
    T_wrist_palm: ArrayLike | None = None,
) -> tuple[list[LinkSpec], list[JointSpec]]:
    """Links and joints of a hand rooted at ``<prefix>wrist`` (right hand built, left mirrored).

    The palm is a box of ``palm_size`` (x, y, z) m starting at the wrist and centred on
    ``palm_offset`` in y/z; a geometry-free ``<prefix>palm`` link marks the palmar surface centre
    (or ``T_wrist_palm``, if given).
    """
    if side not in ("left", "right"):
        raise ValidationError(f"side must be 'left' or 'right', got {side!r}")
    pre = f"{side}_" if prefix is None else prefix
    # Build a right hand; a left hand is built under a placeholder prefix and then mirrored.
    rpre = pre if side == "right" else "__right__"
    wrist = f"{rpre}wrist"
    T_box = np.eye(4)
    T_box[:3, 3] = [0.5 * palm_size[0], palm_offset[1], palm_offset[2]]
    links = [LinkSpec(wrist, (Shape("box", tuple(palm_size), T_box),), 0.4)]
    if T_wrist_palm is None:
        T_palm = np.eye(4)
        T_palm[:3, 3] = [0.5 * palm_size[0], palm_offset[1], palm_offset[2] - 0.5 * palm_size[2]]
    else:
        T_palm = np.asarray(T_wrist_palm, dtype=np.float64)
    joints = [JointSpec(f"{rpre}palm_joint", "fixed", wrist, f"{rpre}palm", T_palm)]
    links.append(LinkSpec(f"{rpre}palm", (), 0.001))
    for f in fingers:
        lk, jt = finger_specs(f, rpre, wrist)
        links += lk
        joints += jt
    if side == "left":
        return mirror_specs(links, joints, {rpre: pre})
    return links, joints


def _frozen(a: ArrayLike) -> NDArray[np.float64]:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def _posture(thumb, index, middle, ring, little) -> NDArray[np.float64]:
    return _frozen(np.concatenate([thumb, index, middle, ring, little]))


#: Named postures (20-vectors in rad, glove order) for the grasp classifier and the teacher,
#: after the usual grasp taxonomy classes (Cutkosky 1989; Feix et al. 2016).
POSTURES = MappingProxyType(
    {
        "open": _posture([0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]),
        "relaxed": _posture(
            [0.3, 0.2, 0.2, 0.2],
            [0.05, 0.3, 0.4, 0.2],
            [0, 0.35, 0.45, 0.25],
            [-0.05, 0.4, 0.5, 0.25],
            [-0.1, 0.45, 0.5, 0.25],
        ),
        "power_cylindrical": _posture(
            [0.6, 0.3, 0.3, 0.3],
            [0.05, 0.9, 1.1, 0.6],
            [0, 0.95, 1.15, 0.6],
            [-0.05, 1.0, 1.15, 0.6],
            [-0.1, 1.05, 1.1, 0.6],
        ),
        "precision_pinch": _posture(
            [0.8, 0.7, 0.3, 0.3],
            [0.0, 0.75, 0.75, 0.35],
            [0, 0.4, 0.5, 0.3],
            [-0.05, 0.45, 0.55, 0.3],
            [-0.1, 0.5, 0.6, 0.3],
        ),
        "tripod": _posture(
            [0.8, 0.7, 0.3, 0.25],
            [0.05, 0.75, 0.7, 0.3],
            [-0.05, 0.8, 0.7, 0.3],
            [-0.05, 0.9, 1.2, 0.7],
            [-0.1, 0.95, 1.2, 0.7],
        ),
        "lateral": _posture(
            [0.1, 0.0, 0.3, 0.3],
            [0.0, 1.1, 1.4, 0.8],
            [0, 1.2, 1.5, 0.9],
            [-0.05, 1.25, 1.5, 0.9],
            [-0.1, 1.3, 1.5, 0.9],
        ),
        "hook": _posture(
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.2, 1.5, 1.1],
            [0, 0.2, 1.5, 1.1],
            [0, 0.2, 1.5, 1.1],
            [0, 0.2, 1.5, 1.1],
        ),
        "spherical": _posture(
            [0.9, 0.5, 0.3, 0.3],
            [0.2, 0.6, 0.6, 0.3],
            [0.0, 0.6, 0.65, 0.3],
            [-0.15, 0.6, 0.65, 0.3],
            [-0.3, 0.6, 0.6, 0.3],
        ),
        # Index extended (bent 0.6 rad at the MCP only, so its tip leads a hand that is pitched
        # towards the surface), the other fingers flexed as in a fist, the thumb folded over
        # them: pressing a key or a spoon with the index tip keeps the rest of the hand clear.
        "pointing": _posture(
            [0.6, 0.3, 0.8, 0.8],
            [0.0, 0.6, 0.2, 0.1],
            [0, 1.45, 1.7, 1.1],
            [-0.05, 1.45, 1.7, 1.1],
            [-0.1, 1.45, 1.7, 1.1],
        ),
        "fist": _posture(
            [0.3, 0.0, 0.4, 0.4],
            [0.0, 1.5, 1.8, 1.2],
            [0, 1.5, 1.8, 1.2],
            [0, 1.5, 1.8, 1.2],
            [0, 1.5, 1.8, 1.2],
        ),
    }
)


class HumanHand:
    """Articulated 20-DOF human hand of one side, with vectorised FK.

    Parameters
    ----------
    side : {"right", "left"}
    hand_length : float
        Hand length in m (default :data:`HAND_LENGTH`); segment lengths scale with it.

    Attributes
    ----------
    joint_names : tuple of str, length 20
        ``<side>_<finger>_<joint>`` in glove order.
    lower, upper : ndarray, shape (20,)
        Joint limits in rad.
    segment_lengths : dict of str to tuple of float
        Per finger, the lengths (m) of the moving segments from the first joint to the tip.
    tip_frames : tuple of str
        ``<side>/<finger>.tip`` in finger order.
    link_names : tuple of str
        All links (``<side>_wrist`` holds the palm box; phalanges ``<side>_<finger>_<segment>``).
    adjacent_pairs : frozenset of tuple of str
        Sorted link pairs that touch by construction (exclude them from self-collision).
    """

    dof = 20

    def __init__(self, side: str = "right", hand_length: float = HAND_LENGTH):
        if side not in ("left", "right"):
            raise ValidationError(f"side must be 'left' or 'right', got {side!r}")
        self.side = side
        self.hand_length = float(hand_length)
        s = self.hand_length / HAND_LENGTH
        self.fingers = anthropomorphic_fingers(FINGERS, hand_length=self.hand_length)
        self._links, self._joints = hand_specs(
            side, self.fingers, palm_size=(0.072 * s, 0.085 * s, 0.028 * s)
        )
        self.urdf = urdf_from_specs(
            f"human_hand_{side}", self._links, self._joints, rgba="0.9 0.75 0.65 1"
        )
        pre = f"{side}_"
        frames = {
            f"{side}/wrist": (f"{pre}wrist", np.eye(4)),
            f"{side}/palm": (f"{pre}palm", np.eye(4)),
        }
        for f in FINGERS:
            frames[f"{side}/{f}.tip"] = (f"{pre}{f}_tip", np.eye(4))
        self.kinematics = Kinematics(self.urdf, frames=frames)
        self.joint_names = tuple(f"{pre}{f}_{j}" for f in FINGERS for j in JOINT_SUFFIXES[f])
        kin = self.kinematics
        # Glove order -> model order (Pinocchio orders joints depth-first in URDF order).
        self._perm = np.array([kin.joint_names.index(n) for n in self.joint_names])
        self.lower = _frozen(kin.lower[self._perm])
        self.upper = _frozen(kin.upper[self._perm])
        self.segment_lengths = {
            f.name: tuple(seg.length for seg in f.segments) for f in self.fingers
        }
        self.tip_frames = tuple(f"{side}/{f}.tip" for f in FINGERS)
        self.frame_names = (f"{side}/wrist", f"{side}/palm", *self.tip_frames)
        self.link_names = tuple(lk.name for lk in self._links)
        parents: dict[str, str | None] = {lk.name: None for lk in self._links}
        parents.update({j.child: j.parent for j in self._joints})
        self.link_parents = MappingProxyType(parents)
        self.adjacent_pairs = frozenset(
            adjacent_link_pairs(
                parents,
                {j.child: j.kind == "fixed" for j in self._joints},
                {lk.name: lk.shapes for lk in self._links},
            )
        )

    @cached_property
    def link_shapes(self) -> MappingProxyType:
        """Collision geometry per link: link name -> tuple of :class:`Shape` (link frame)."""
        return MappingProxyType({lk.name: lk.shapes for lk in self._links})

    def _model_q(self, q: ArrayLike) -> NDArray[np.float64]:
        q = np.asarray(q, dtype=np.float64)
        if q.ndim == 1:
            q = q[None]
        if q.ndim != 2 or q.shape[1] != 20:
            raise ValueError(f"hand postures must have shape (n, 20), got {q.shape}")
        Q = np.empty_like(q)
        Q[:, self._perm] = q
        return Q

    def frame_poses(
        self, q: ArrayLike, T_w_wrist: ArrayLike | None = None, frames: Sequence[str] | None = None
    ) -> dict[str, NDArray[np.float64]]:
        """World poses ``(n, 4, 4)`` of hand frames or links for postures ``q`` ``(n, 20)``.

        ``T_w_wrist`` is ``(4, 4)`` or ``(n, 4, 4)`` (identity by default).
        """
        Q = self._model_q(q)
        if T_w_wrist is not None:
            T_w_wrist = np.asarray(T_w_wrist, dtype=np.float64)
            if T_w_wrist.shape[-2:] != (4, 4) or T_w_wrist.ndim not in (2, 3):
                raise ValueError(
                    f"T_w_wrist must have shape (4, 4) or (n, 4, 4), got {T_w_wrist.shape}"
                )
        return self.kinematics.batch_fk(
            Q, self.frame_names if frames is None else frames, T_w_wrist
        )

    def fingertip_poses(
        self, q: ArrayLike, T_w_wrist: ArrayLike | None = None
    ) -> dict[str, NDArray[np.float64]]:
        """Fingertip world poses: ``<side>/<finger>.tip`` -> ``(n, 4, 4)``."""
        return self.frame_poses(q, T_w_wrist, self.tip_frames)

    def link_poses(
        self, q: ArrayLike, T_w_wrist: ArrayLike | None = None
    ) -> dict[str, NDArray[np.float64]]:
        """World poses ``(n, 4, 4)`` of every link (pair them with :attr:`link_shapes`)."""
        return self.frame_poses(q, T_w_wrist, self.link_names)

    def clip(self, q: ArrayLike) -> NDArray[np.float64]:
        """Postures clipped to the joint limits, same shape as ``q``."""
        return np.clip(np.asarray(q, dtype=np.float64), self.lower, self.upper)

    def write_urdf(self, path: Path) -> Path:
        """Write the hand URDF (atomically) and return its path."""
        write_text_atomic(Path(path), self.urdf)
        return Path(path)
