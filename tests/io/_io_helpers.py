"""Synthetic demonstrations for the pbd.io tests: smooth analytic streams, pbd and ROS 2 files."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mcap_ros2.writer import Writer as Ros2Writer
from scipy.spatial.transform import Rotation

from pbd.io import FINGERS, HAND_JOINT_NAMES, RecordingWriter

SEP = "=" * 80
_HEADER = f"""{SEP}
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
{SEP}
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec"""
_VEC = f"""{SEP}
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z"""
_QUAT = f"""{SEP}
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w"""
POSE_STAMPED = f"""std_msgs/Header header
Pose pose
{_HEADER}
{SEP}
MSG: geometry_msgs/Pose
Point position
Quaternion orientation
{SEP}
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
{_QUAT}"""
JOINT_STATE = f"""std_msgs/Header header
string[] name
float64[] position
float64[] velocity
float64[] effort
{_HEADER}"""
WRENCH_STAMPED = f"""std_msgs/Header header
Wrench wrench
{_HEADER}
{SEP}
MSG: geometry_msgs/Wrench
Vector3 force
Vector3 torque
{_VEC}"""
TF_MESSAGE = f"""geometry_msgs/TransformStamped[] transforms
{SEP}
MSG: geometry_msgs/TransformStamped
std_msgs/Header header
string child_frame_id
Transform transform
{_HEADER}
{SEP}
MSG: geometry_msgs/Transform
Vector3 translation
Quaternion rotation
{_VEC}
{_QUAT}"""

DEMO_META = {
    "task": "pour_in",
    "demo_id": "d03",
    "set": "initial",
    "seed": 7,
    "hand_model": "human_right_v1",
    "sensors": {"tracker": {"rms_mm": 0.18}},
}
SCENE = "objects:\n  - {id: bottle, pose: [0.5, 0.0, 0.8, 0, 0, 0]}\n"


@dataclass
class Demo:
    """Analytic streams of a short two-hand demonstration."""

    t_wrist: np.ndarray
    t_glove: np.ndarray
    t_vision: np.ndarray
    wrists: dict = field(default_factory=dict)
    gloves: dict = field(default_factory=dict)
    forces: dict = field(default_factory=dict)
    objects: dict = field(default_factory=dict)
    visible: dict | None = None


def _rot(t: np.ndarray, axis, rate: float, phase: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return Rotation.from_rotvec(np.outer(phase + rate * t, axis)).as_quat()


def make_demo(duration: float = 2.0, seed: int = 0, objects: int = 3) -> Demo:
    """Smooth, seeded streams at 100 Hz (wrist, tactile), 90 Hz (glove), 15 Hz (vision)."""
    rng = np.random.default_rng(seed)
    tw = np.arange(0.0, duration + 1e-9, 0.01)
    tg = np.arange(0.0, duration + 1e-9, 1 / 90)
    tv = np.arange(0.0, duration + 1e-9, 1 / 15)
    d = Demo(tw, tg, tv)
    for k, side in enumerate(("left", "right")):
        a, w = rng.uniform(0.05, 0.2, 3), rng.uniform(0.5, 2.0, 3)
        p = np.array([0.3, 0.2 if side == "left" else -0.2, 0.9]) + a * np.sin(np.outer(tw, w))
        d.wrists[side] = (p, _rot(tw, rng.normal(size=3), 0.8 + k, 0.3))
        amp = rng.uniform(0.1, 0.8, 20)
        d.gloves[side] = amp * (1 - np.cos(np.outer(tg, rng.uniform(0.5, 3.0, 20))))
        d.forces[side] = np.clip(3.0 * np.sin(np.outer(tw, rng.uniform(0.5, 2.0, 5))), 0, None)
    for i in range(objects):
        v = rng.normal(scale=0.05, size=3)
        p = np.array([0.5 + 0.1 * i, 0.0, 0.8]) + np.outer(tv, v)
        d.objects[f"obj{i}"] = (p, _rot(tv, rng.normal(size=3), 0.3, 0.1 * i))
    return d


def write_pbd(path: Path, d: Demo, *, time_origin_ns: int = 0, **kw) -> Path:
    """The demonstration as a pbd recording."""
    with RecordingWriter(
        path,
        DEMO_META,
        scene_yaml=SCENE,
        ground_truth={"pauses": [0.5, 1.2]},
        time_origin_ns=time_origin_ns,
        **kw,
    ) as w:
        for side in d.wrists:
            w.write_wrist(side, d.t_wrist, *d.wrists[side])
        for side in d.gloves:
            w.write_glove(side, d.t_glove, d.gloves[side])
        for side in d.forces:
            w.write_forces(side, d.t_wrist, d.forces[side])
        if d.objects:
            w.write_objects(d.t_vision, d.objects, visible=d.visible)
    return path


def _stamp(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _ns(t: np.ndarray, origin: int) -> list[int]:
    return (np.rint(t * 1e9).astype(np.int64) + origin).tolist()


#: Topics table for the files of :func:`write_ros2`.
ROS2_TOPICS = {
    "/vrpn/left_wrist/pose": {"role": "wrist", "side": "left"},
    "/vrpn/right_wrist/pose": {"role": "wrist", "side": "right"},
    "/left/glove/joint_states": {"role": "glove", "side": "left"},
    "/right/glove/joint_states": {"role": "glove", "side": "right"},
    **{
        f"/ft/{side}/{f}": {"role": "forces", "side": side, "finger": f}
        for side in ("left", "right")
        for f in FINGERS
    },
    "/tf": {"role": "objects"},
}


def write_ros2(path: Path, d: Demo, origin_ns: int, *, glove=True, tactile=True) -> Path:
    """The same demonstration as a ROS 2 MCAP (PoseStamped, JointState, WrenchStamped, TF)."""
    with open(path, "wb") as f, Ros2Writer(f) as w:
        s_pose = w.register_msgdef("geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        s_js = w.register_msgdef("sensor_msgs/msg/JointState", JOINT_STATE)
        s_wr = w.register_msgdef("geometry_msgs/msg/WrenchStamped", WRENCH_STAMPED)
        s_tf = w.register_msgdef("tf2_msgs/msg/TFMessage", TF_MESSAGE)
        for side, (p, q) in d.wrists.items():
            for ns, pi, qi in zip(_ns(d.t_wrist, origin_ns), p.tolist(), q.tolist(), strict=True):
                msg = {
                    "header": {"stamp": _stamp(ns), "frame_id": "world"},
                    "pose": {
                        "position": dict(zip("xyz", pi, strict=True)),
                        "orientation": dict(zip("xyzw", qi, strict=True)),
                    },
                }
                w.write_message(f"/vrpn/{side}_wrist/pose", s_pose, msg, log_time=ns)
        if glove:
            for side, a in d.gloves.items():
                for ns, row in zip(_ns(d.t_glove, origin_ns), a.tolist(), strict=True):
                    msg = {
                        "header": {"stamp": _stamp(ns), "frame_id": ""},
                        "name": list(HAND_JOINT_NAMES),
                        "position": row,
                        "velocity": [],
                        "effort": [],
                    }
                    w.write_message(f"/{side}/glove/joint_states", s_js, msg, log_time=ns)
        if tactile:
            for side, fmat in d.forces.items():
                for j, finger in enumerate(FINGERS):
                    for ns, fz in zip(_ns(d.t_wrist, origin_ns), fmat[:, j].tolist(), strict=True):
                        msg = {
                            "header": {"stamp": _stamp(ns), "frame_id": finger},
                            "wrench": {
                                "force": {"x": 0.0, "y": 0.0, "z": fz},
                                "torque": {"x": 0.0, "y": 0.0, "z": 0.0},
                            },
                        }
                        w.write_message(f"/ft/{side}/{finger}", s_wr, msg, log_time=ns)
        for i, ns in enumerate(_ns(d.t_vision, origin_ns)):
            tfs = [
                {
                    "header": {"stamp": _stamp(ns), "frame_id": "world"},
                    "child_frame_id": oid,
                    "transform": {
                        "translation": dict(zip("xyz", p[i].tolist(), strict=True)),
                        "rotation": dict(zip("xyzw", q[i].tolist(), strict=True)),
                    },
                }
                for oid, (p, q) in d.objects.items()
            ]
            w.write_message("/tf", s_tf, {"transforms": tfs}, log_time=ns)
    return path
