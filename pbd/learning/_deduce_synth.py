"""Small synthetic pick-and-place demonstrations with known pauses (tests and benchmarks of the
deduction, §4.2.3).

Not the teacher synthesizer (:mod:`pbd.teacher` plays whole task scripts); this generator makes
just enough of a derived demonstration (DESIGN §4.2) for the preliminary model: the right hand
starts away from a box on a table, reaches above it (pause), descends while closing the fingers
around its top (pause), carries it onto a plate (pause), opens and lifts the hand (pause) and
retreats (rest). Wrist motion is minimum-jerk with tracker-like noise (0.18 mm), the box moves
rigidly with the hand while grasped, thumb, index and middle finger measure about 2 N while the
hand is closed, contact pairs come from :func:`pbd.learning.compute_contacts` on the hand model
and the scene geometry, and the grasp class switches between ``open`` and ``power_cylindrical``
with the finger closure. The segmentation is the ground truth of the pauses (source and sink
included), as a :class:`pbd.learning.SegmentationResult`.

Every demonstration varies box and plate placement (±2 cm), approach yaw (±0.15 rad) and speed
(±10 %). ``glove=False`` drops the data glove and the tactile sensors (ingest then has only the
palm box, rigid in the wrist frame, for contacts, and no grasp classes).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from pbd.io import (
    FINGERS,
    HAND_JOINT_NAMES,
    DerivedStreams,
    ForceStream,
    JointStream,
    PoseStream,
    SyncedStreams,
)
from pbd.learning._ingest import ContactBody, compute_contacts
from pbd.learning._segment import (
    DemoSegmentation,
    SegmentationPoint,
    SegmentationResult,
    Segmenter,
)
from pbd.spatial import pq_from_transform, transform_from_pose
from pbd.world import POSTURES, HumanHand, load_objects, load_scene

__all__ = ["synthetic_pick_place"]

_GRASP = "power_cylindrical"
_SCENE_NAME = "deduce_pick_place"


def _scene_doc(box_xy: NDArray[np.float64], plate_xy: NDArray[np.float64]) -> dict[str, Any]:
    return {
        "format": "pbd.scene/1",
        "name": _SCENE_NAME,
        "description": "synthetic pick-and-place scene for the deduction tests",
        "robot": {"name": "adero", "base_pose": [0.3, 0.0, 0.0, 0.0, 0.0, 0.0]},
        "objects": {
            "table": {"model": "table", "pose": [0.95, 0.0, 0.0, 0.0, 0.0, 0.0]},
            "box": {
                "model": "yellow_salt_box",
                "on": "table/top",
                "pose": [float(box_xy[0]), float(box_xy[1]), 0.0, 0.0, 0.0, 0.0],
            },
            "plate": {
                "model": "plate_small",
                "on": "table/top",
                "pose": [float(plate_xy[0]), float(plate_xy[1]), 0.0, 0.0, 0.0, 0.0],
            },
        },
        "obstacles": {},
    }


def _min_jerk(tau: NDArray[np.float64]) -> NDArray[np.float64]:
    t = np.clip(tau, 0.0, 1.0)
    return t**3 * (10.0 - 15.0 * t + 6.0 * t**2)


def _interp_poses(
    T0: NDArray[np.float64], T1: NDArray[np.float64], s: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Poses ``(n, 4, 4)`` from T0 to T1 at profile values ``s`` (position linear, rotation
    along the geodesic)."""
    out = np.tile(np.eye(4), (s.size, 1, 1))
    out[:, :3, 3] = T0[:3, 3] + s[:, None] * (T1[:3, 3] - T0[:3, 3])
    dr = Rotation.from_matrix(T1[:3, :3] @ T0[:3, :3].T).as_rotvec()
    out[:, :3, :3] = Rotation.from_rotvec(s[:, None] * dr).as_matrix() @ T0[:3, :3]
    return out


def _one_demo(
    rng: np.random.Generator, index: int, glove: bool, rate: float
) -> tuple[DerivedStreams, DemoSegmentation]:
    box_xy = np.array([-0.12, -0.25]) + rng.uniform(-0.02, 0.02, 2)
    plate_xy = np.array([-0.12, 0.12]) + rng.uniform(-0.02, 0.02, 2)
    doc = _scene_doc(box_xy, plate_xy)
    text = yaml.safe_dump(doc, sort_keys=False)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "scene.yaml"
        p.write_text(text)
        scene = load_scene(p, database=load_objects())
    poses = scene.object_poses()
    T_box0, T_plate = poses["box"], poses["plate"]
    # Heights of the box top and of the plate's support surface above their object frames.
    box_h = float(scene.models["box"].mesh().bounds[1, 2])
    # The plate is a dish: the box stands on its centre surface (frame ``center``), not the rim.
    plate_h = float(scene.models["plate"].frames["plate_small/center"][2, 3])

    yaw = rng.uniform(-0.15, 0.15)
    R = Rotation.from_euler("z", yaw).as_matrix()
    # Palm centre 2 mm above the box top: the wrist is 36 mm behind and 14 mm above it.
    T_wrist_palm = np.eye(4)
    T_wrist_palm[:3, 3] = [0.036, 0.0, -0.014]
    T_grasp = np.eye(4)
    T_grasp[:3, :3] = R
    T_grasp[:3, 3] = T_box0[:3, 3] + [0, 0, box_h + 0.002] - R @ T_wrist_palm[:3, 3]
    T_box_in_wrist = np.linalg.inv(T_grasp) @ T_box0
    above = np.eye(4)
    above[2, 3] = 0.05
    T_pre = above @ T_grasp
    T_box_goal = T_plate.copy()
    T_box_goal[:3, 3] = T_plate[:3, 3] + [0, 0, plate_h + 0.001]
    T_place = T_box_goal @ np.linalg.inv(T_box_in_wrist)
    lift = np.eye(4)
    lift[2, 3] = 0.06
    T_lifted = lift @ T_place
    T_start = transform_from_pose([-0.25, -0.15, 0.25, 0.0, 0.0, 0.0]) @ T_grasp
    T_start[:3, :3] = T_grasp[:3, :3]
    T_end = transform_from_pose([-0.2, 0.2, 0.25, 0.0, 0.0, 0.0]) @ T_place
    T_end[:3, :3] = T_place[:3, :3]

    v = rng.uniform(0.9, 1.1)
    pause = lambda: float(rng.uniform(0.25, 0.35))  # noqa: E731 - a tiny local sampler
    # (kind, duration, T_from, T_to, fingers from, fingers to, box attached)
    phases = [
        ("rest", 0.4, T_start, T_start, 0.0, 0.0, False),
        ("move", 1.0 * v, T_start, T_pre, 0.0, 0.0, False),
        ("rest", pause(), T_pre, T_pre, 0.0, 0.0, False),
        ("move", 0.8 * v, T_pre, T_grasp, 0.0, 1.0, False),
        ("rest", pause(), T_grasp, T_grasp, 1.0, 1.0, True),
        ("move", 1.2 * v, T_grasp, T_place, 1.0, 1.0, True),
        ("rest", pause(), T_place, T_place, 1.0, 1.0, True),
        ("move", 0.8 * v, T_place, T_lifted, 1.0, 0.0, False),
        ("rest", pause(), T_lifted, T_lifted, 0.0, 0.0, False),
        ("move", 1.0 * v, T_lifted, T_end, 0.0, 0.0, False),
        ("rest", 0.4, T_end, T_end, 0.0, 0.0, False),
    ]
    dt = 1.0 / rate
    wrist, closure, attached, rests = [], [], [], []
    t0 = 0.0
    n_total = 0
    for kind, dur, Ta, Tb, ca, cb, att in phases:
        k = max(int(round(dur * rate)), 2)
        tau = np.arange(k) / (k - 1)
        s = _min_jerk(tau)
        wrist.append(_interp_poses(Ta, Tb, s))
        # Fingers close in the second half of a descent and open in the first half of a lift.
        cs = _min_jerk(2 * tau - 1) if cb > ca else _min_jerk(2 * tau)
        closure.append(ca + (cb - ca) * cs)
        attached.append(np.full(k, att))
        if kind == "rest":
            rests.append((n_total, n_total + k - 1))
        n_total += k
        t0 += k * dt
    T_w = np.concatenate(wrist)
    c = np.concatenate(closure)
    att = np.concatenate(attached)
    n = T_w.shape[0]
    times = np.arange(n) * dt

    # The box rides with the hand from the grasp until the release starts.
    grabbed = np.zeros(n, dtype=bool)
    first, last = rests[2][0], rests[3][1]
    grabbed[first : last + 1] = True
    T_box = np.tile(T_box0, (n, 1, 1))
    T_box[grabbed] = T_w[grabbed] @ T_box_in_wrist
    T_box[last + 1 :] = T_w[last] @ T_box_in_wrist
    del att

    noise = 0.00018 / np.sqrt(3)
    T_w_meas = T_w.copy()
    T_w_meas[:, :3, 3] += rng.normal(0.0, noise, (n, 3))
    T_box_meas = T_box.copy()
    T_box_meas[:, :3, 3] += rng.normal(0.0, 0.0003, (n, 3))
    T_plate_meas = np.tile(T_plate, (n, 1, 1))
    T_plate_meas[:, :3, 3] += rng.normal(0.0, 0.0003, (n, 3))

    q_open, q_grasp = POSTURES["open"], POSTURES[_GRASP]
    q = q_open[None] + c[:, None] * (q_grasp - q_open)[None]
    q = q + rng.normal(0.0, np.deg2rad(0.5), q.shape)
    hand = HumanHand("right")
    wp, wq = pq_from_transform(T_w_meas)
    wrists = {"right": PoseStream(times, wp, wq, "world", "/tracker/right/wrist")}
    bp, bq = pq_from_transform(T_box_meas)
    pp, pq_ = pq_from_transform(T_plate_meas)
    objects = {
        "box": PoseStream(times, bp, bq, "world", "/vision/objects"),
        "plate": PoseStream(times, pp, pq_, "world", "/vision/objects"),
    }
    gloves, forces, tips, grasps = {}, {}, {}, {}
    bodies: list[ContactBody] = []
    if glove:
        gloves["right"] = JointStream(times, q, HAND_JOINT_NAMES, "/glove/right/joints")
        f = np.zeros((n, len(FINGERS)))
        pressing = c > 0.9
        f[pressing, :3] = 2.0 + rng.normal(0.0, 0.05, (int(pressing.sum()), 3))
        f = np.clip(f + rng.normal(0.0, 0.01, f.shape), 0.0, None)
        forces["right"] = ForceStream(times, f, FINGERS, "/tactile/right/forces")
        geo = [name for name in hand.link_names if hand.link_shapes[name]]
        fk = hand.frame_poses(q, T_w_meas, (*hand.tip_frames, *geo))
        tips = {k: fk[k] for k in hand.tip_frames}
        bodies += [ContactBody(k, tuple(hand.link_shapes[k]), fk[k], "hand") for k in geo]
        grasps["right"] = tuple(_GRASP if ci > 0.5 else "open" for ci in c)
    else:
        bodies.append(
            ContactBody("right_wrist", tuple(hand.link_shapes["right_wrist"]), T_w_meas, "hand")
        )
    models = scene.models
    bodies += [
        ContactBody("box", tuple(models["box"].shapes), T_box_meas, "object"),
        ContactBody("plate", tuple(models["plate"].shapes), T_plate_meas, "object"),
        ContactBody("table", tuple(models["table"].shapes), poses["table"][None], "static"),
    ]
    contacts = compute_contacts(bodies, n)
    demo_id = f"demo_{index:03d}"
    missing = () if glove else ("glove", "tactile")
    synced = SyncedStreams(
        times=times,
        rate=rate,
        time_origin_ns=0,
        wrists=wrists,
        gloves=gloves,
        forces=forces,
        objects=objects,
        valid={},
        metadata={"pbd.demo": {"demo_id": demo_id, "task": _SCENE_NAME}},
        attachments={"scene.yaml": text.encode()},
        missing_modalities=missing,
        path=f"<synthetic {demo_id}>",
    )
    derived = DerivedStreams(synced, tips, contacts, grasps, {}, {})
    points = []
    for i, (a, b) in enumerate(rests):
        kind = "source" if i == 0 else ("sink" if i == len(rests) - 1 else "pause")
        ts = times[a : b + 1]
        points.append(
            SegmentationPoint(i, kind, float(ts[0]), float(ts[-1]), float(ts.mean()))  # type: ignore[arg-type]
        )
    seg = DemoSegmentation(demo_id, "", float(times[0]), float(times[-1]), tuple(points))
    return derived, seg


def synthetic_pick_place(
    n_demos: int = 4, *, seed: int = 0, glove: bool = True, rate: float = 100.0
) -> tuple[list[DerivedStreams], SegmentationResult]:
    """Synthetic pick-and-place demonstrations and their ground-truth segmentation.

    Parameters
    ----------
    n_demos : int
    seed : int
        Demo ``i`` uses ``numpy.random.default_rng([seed, i])``.
    glove : bool
        With data glove and tactile sensors (else wrist and vision only).
    rate : float
        Clock rate, Hz.

    Returns
    -------
    demos : list of DerivedStreams
    segmentation : SegmentationResult
        Six points per demonstration: source, four pauses (above the box, grasped, on the
        plate, released), sink.
    """
    demos, segs = [], []
    for i in range(n_demos):
        d, s = _one_demo(np.random.default_rng([seed, i]), i, glove, rate)
        demos.append(d)
        segs.append(s)
    seg = Segmenter()
    return demos, SegmentationResult(
        tuple(segs), segs[0].demo_id, seg.thresholds(rate), seg.get_params()
    )
