"""URDF generation of the thesis robots from the ``generator:`` parameters of a robot YAML.

Adero (thesis §5.1.1: two KUKA lightweight arms with 7 DOF and two Schunk anthropomorphic hands)
becomes two ``kuka_iiwa/model.urdf`` arms from pybullet_data on a fixed torso, each with a
four-finger anthropomorphic hand 1.5 times human size (thumb, index, middle, ring; 4 DOF each;
§4.3.1 asks for >= 4 fingers with >= 3 DOF including an opposing one). Albert II (a 6-DOF arm with
a 4-DOF Barrett hand) becomes one iiwa arm on a platform box with a three-finger Barrett-like hand
(3 DOF per finger: spread, proximal and distal flexion, uncoupled because URDF mimic joints are
read differently by pybullet and Pinocchio).

The iiwa kinematics (joint origins, axes, limits) are copied from pybullet_data's URDF; its
collision meshes are replaced by capsules fitted to them (:func:`pbd.world._urdf_gen.fit_capsule`),
so the generated URDF holds primitives only, is portable (no absolute mesh paths) and is cheap for
collision checking. The generated text is committed under ``workflows/robots/`` and a test checks
that regeneration gives the same text.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pybullet_data
import trimesh

from pbd._errors import ValidationError
from pbd.spatial import transform_from_pose
from pbd.world._geometry import Shape
from pbd.world._hand import FINGERS, anthropomorphic_fingers, hand_specs
from pbd.world._urdf_gen import (
    FingerSpec,
    JointSpec,
    LinkSpec,
    SegmentSpec,
    fit_capsule,
    transform_from_xyz_rpy,
    urdf_from_specs,
)

#: Hand base (x along the fingers, z out of the back) on the arm flange (z out of the flange).
T_FLANGE_HAND = np.array(
    [[0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)

#: Joint limits of the anthropomorphic robot hand (rad), like the SAH: thumb opposition 90 deg,
#: finger abduction +-15 deg, flexion 0-90 deg.
ROBOT_HAND_LIMITS: dict[str, tuple[tuple[float, float], ...]] = {
    "thumb": ((0.0, 1.57), (-0.2, 1.2), (0.0, 1.4), (0.0, 1.4)),
    **{f: ((-0.26, 0.26), (0.0, 1.57), (0.0, 1.57), (0.0, 1.57)) for f in FINGERS[1:]},
}


def kuka_iiwa_specs(prefix: str) -> tuple[list[LinkSpec], list[JointSpec], str, str]:
    """Links and joints of pybullet_data's ``kuka_iiwa/model.urdf`` with capsule geometry.

    Returns links, joints, the base link name and the last link name (all names prefixed).
    """
    path = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
    root = ET.parse(path).getroot()
    links: list[LinkSpec] = []
    for link in root.findall("link"):
        name = str(link.get("name"))
        mass_el = link.find("inertial/mass")
        mass = float(mass_el.get("value", "1")) if mass_el is not None else 1.0
        shapes = []
        for col in link.findall("collision"):
            mesh_el = col.find("geometry/mesh")
            if mesh_el is None:
                continue
            mesh = trimesh.load(path.parent / str(mesh_el.get("filename")), force="mesh")
            if isinstance(mesh, trimesh.Trimesh):
                shapes.append(fit_capsule(mesh))
        links.append(LinkSpec(prefix + name.replace("lbr_", ""), tuple(shapes), mass))
    joints: list[JointSpec] = []
    for j in root.findall("joint"):
        org = j.find("origin")
        xyz = [float(v) for v in org.get("xyz", "0 0 0").split()] if org is not None else [0, 0, 0]
        rpy = [float(v) for v in org.get("rpy", "0 0 0").split()] if org is not None else [0, 0, 0]
        lim = j.find("limit")
        ax = j.find("axis")
        joints.append(
            JointSpec(
                prefix + str(j.get("name")).replace("lbr_", ""),
                "revolute" if j.get("type") != "fixed" else "fixed",
                prefix + str(j.find("parent").get("link")).replace("lbr_", ""),  # type: ignore[union-attr]
                prefix + str(j.find("child").get("link")).replace("lbr_", ""),  # type: ignore[union-attr]
                transform_from_xyz_rpy(xyz, rpy),
                np.array(
                    [
                        float(v)
                        for v in (ax.get("xyz", "0 0 1") if ax is not None else "0 0 1").split()
                    ]
                ),
                float(lim.get("lower", "0")) if lim is not None else 0.0,
                float(lim.get("upper", "0")) if lim is not None else 0.0,
                # The source model's torque limits: 100 N m cannot hold an outstretched arm
                # of 4 kg links (about 150 N m at the shoulder), so the replay sagged.
                float(lim.get("effort", "100")) if lim is not None else 100.0,
            )
        )
    return links, joints, links[0].name, links[-1].name


def barrett_fingers(scale: float = 1.0) -> list[FingerSpec]:
    """Three fingers of a Barrett-like hand in the hand base frame (x = approach).

    Index (F1) and middle (F2) sit side by side on the +z side of the palm top and spread about
    their own long axes in opposite senses; the thumb (F3) faces them from the -z side.
    """
    lp, ld, r = 0.070 * scale, 0.058 * scale, 0.011 * scale
    top = 0.08 * scale
    out = []
    for name, y, z, flip, spread in (
        ("index", 0.025, 0.025, False, (0.0, 3.14)),
        ("middle", -0.025, 0.025, False, (-3.14, 0.0)),
        ("thumb", 0.0, -0.025, True, (-0.5, 0.5)),
    ):
        T = np.eye(4)
        T[:3, 3] = [top, y * scale, z * scale]
        if flip:
            T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # 180 deg about x: flexes toward +z
        segs = (
            SegmentSpec(
                "proximal",
                lp,
                r,
                (
                    ("spread", (1.0, 0.0, 0.0), *spread),
                    ("proximal_flex", (0.0, 1.0, 0.0), 0.0, 2.44),
                ),
            ),
            SegmentSpec("distal", ld, r * 0.9, (("distal_flex", (0.0, 1.0, 0.0), 0.0, 1.4),)),
        )
        out.append(FingerSpec(name, T, segs))
    return out


def _hand(side: str, spec: Mapping[str, Any]) -> tuple[list[LinkSpec], list[JointSpec]]:
    kind = spec.get("kind")
    if kind == "anthropomorphic":
        scale = float(spec.get("scale", 1.5))
        fingers = anthropomorphic_fingers(
            spec.get("fingers", FINGERS[:4]), scale=scale, limits=ROBOT_HAND_LIMITS
        )
        return hand_specs(
            side,
            fingers,
            palm_size=(0.072 * scale, 0.070 * scale, 0.028 * scale),
            palm_offset=(0.0, 0.002 * scale, 0.0),
        )
    if kind == "barrett":
        scale = float(spec.get("scale", 1.0))
        T_palm = np.eye(4)
        T_palm[0, 3] = 0.08 * scale
        return hand_specs(
            side,
            barrett_fingers(scale),
            palm_size=(0.08 * scale, 0.09 * scale, 0.08 * scale),
            T_wrist_palm=T_palm,
        )
    raise ValidationError(f"unknown hand kind {kind!r}; expected 'anthropomorphic' or 'barrett'")


def _shape(d: Mapping[str, Any]) -> Shape:
    return Shape(
        d["kind"], tuple(float(v) for v in d["size"]), transform_from_pose(d.get("pose", [0] * 6))
    )


_ARMS = {"kuka_iiwa": kuka_iiwa_specs}


def generate_robot_urdf(name: str, generator: Mapping[str, Any]) -> str:
    """URDF text of a robot from the ``generator:`` mapping of its YAML (see module docstring)."""
    if generator.get("kind") != "arms_on_base":
        raise ValidationError(
            f"unknown generator kind {generator.get('kind')!r}", where="generator.kind"
        )
    base = str(generator.get("base_link", "base_link"))
    links = [LinkSpec(base, tuple(_shape(s) for s in generator.get("base_shapes", [])), 50.0)]
    joints: list[JointSpec] = []
    flange = float(generator.get("flange_offset", 0.045))
    for side, arm in generator["arms"].items():
        if arm["model"] not in _ARMS:
            raise ValidationError(
                f"unknown arm model {arm['model']!r}", where=f"generator.arms.{side}"
            )
        al, aj, first, last = _ARMS[arm["model"]](f"{side}_")
        joints.append(
            JointSpec(f"{side}_mount", "fixed", base, first, transform_from_pose(arm["mount"]))
        )
        links += al
        joints += aj
        hl, hj = _hand(side, generator["hand"])
        T = T_FLANGE_HAND.copy()
        T[2, 3] = flange
        joints.append(JointSpec(f"{side}_flange", "fixed", last, f"{side}_wrist", T))
        links += hl
        joints += hj
    return urdf_from_specs(name, links, joints)
