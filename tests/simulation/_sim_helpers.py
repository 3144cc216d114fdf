"""Scenes and plans for the simulation tests: Albert at a table with a cylinder on it."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import yaml

from pbd.io import Attachment, Plan, plan_metadata
from pbd.spatial import invert_transform
from pbd.world import DEFAULT_OBJECTS_PATH, Robot, Scene, load_scene

SCENE_DOC = {
    "format": "pbd.scene/1",
    "name": "sim_test",
    "description": "Albert in front of a table with one cylinder",
    "object_database": str(DEFAULT_OBJECTS_PATH),
    "robot": {"name": "albert", "base_pose": [0.22, 0, 0, 0, 0, 0]},
    "objects": {
        "table": {"model": "table", "pose": [0.95, 0, 0, 0, 0, 0]},
        "cylinder": {"model": "cylinder", "on": "table/top", "pose": [-0.15, -0.3, 0, 0, 0, 0]},
    },
    "obstacles": {},
}
DOWN = np.array([0.0, 0.0, -1.0])


def write_scene(directory: Path, model: str = "cylinder") -> Path:
    """The test scene as a YAML file in ``directory``; ``model`` replaces the cylinder's model
    (the instance keeps its name ``cylinder`` and its pose)."""
    doc = copy.deepcopy(SCENE_DOC)
    doc["objects"]["cylinder"]["model"] = model
    path = Path(directory) / f"sim_test_{model}.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def scene_at(directory: Path, model: str = "cylinder") -> Scene:
    return load_scene(write_scene(directory, model))


def metadata(success: bool = True) -> dict:
    return plan_metadata(
        model="models/sim_test/preliminary.yaml",
        model_sha256="0" * 64,
        scene="sim_test",
        robot="albert",
        seed=7,
        success=success,
        progress=2,
        planning_time=1.25,
        constraint_stats={"n1.position": {"success": 4, "failure": 1}},
    )


def ik_down(robot: Robot, scene: Scene, position, seed) -> np.ndarray:
    """A configuration with the TCP at world ``position`` pointing down."""
    kin = robot.kinematics()
    T_b_w = invert_transform(scene.robot.T_world_base)
    res = kin.ik(
        "right",
        "right/tcp",
        position=(T_b_w @ np.r_[position, 1.0])[:3],
        direction=T_b_w[:3, :3] @ DOWN,
        q_seed=seed,
    )
    assert res.success, res
    return res.q


def static_objects(scene: Scene, n: int) -> dict[str, np.ndarray]:
    return {k: np.repeat(T[None], n, axis=0) for k, T in scene.object_poses().items()}


def free_plan(robot: Robot, scene: Scene, duration: float = 3.0) -> Plan:
    """A slow joint-space motion in free space above the table (4 samples)."""
    q1 = robot.home.copy()
    q1[0], q1[3] = 0.5, -1.0
    s = np.linspace(0.0, 1.0, 4)
    Q = robot.home + (q1 - robot.home) * s[:, None]
    return Plan(
        s * duration,
        robot.joint_names,
        Q,
        static_objects(scene, 4),
        metadata=metadata(),
        T_world_base=scene.robot.T_world_base,
    )


def pick_plan(robot: Robot, scene: Scene, height: float = 0.26) -> Plan:
    """Home -> above the cylinder -> grasp pose (attach) -> lift 15 cm, object attached from
    t = 3 s to the end; the TCP grasps ``height`` m above the object frame, so the hand stays
    clear of the 18 cm cylinder (the grasp is a fixed joint)."""
    T_w_o = scene.object_poses()["cylinder"]
    grasp = T_w_o[:3, 3] + [0.0, 0.0, height]
    q_pre = ik_down(robot, scene, grasp + [0.0, 0.0, 0.10], robot.home)
    q_g = ik_down(robot, scene, grasp, q_pre)
    q_l = ik_down(robot, scene, grasp + [0.0, 0.0, 0.15], q_g)
    Q = np.stack([robot.home, q_pre, q_g, q_l])
    return _carry(robot, scene, Q, np.array([0.0, 2.0, 3.0, 4.5]), 2)


def through_table_plan(robot: Robot, scene: Scene) -> Plan:
    """Home -> the TCP 10 cm below the table top: the hand must pass through the table."""
    q_low = ik_down(robot, scene, np.array([0.85, 0.1, 0.62]), robot.home)
    Q = np.stack([robot.home, q_low])
    return Plan(
        np.array([0.0, 2.0]),
        robot.joint_names,
        Q,
        static_objects(scene, 2),
        metadata=metadata(success=False),
        T_world_base=scene.robot.T_world_base,
    )


def closed_grasp_plan(robot: Robot, scene: Scene, height: float = 0.12) -> Plan:
    """The hand closed around the object (fingers flexed into it), attached from t = 0; hold
    0.2 s (within the replay's grasp window, in which the object may still touch the table),
    then lift 15 cm in 1.5 s. The start configuration interpenetrates the object."""
    T_w_o = scene.object_poses()["cylinder"]
    grasp = T_w_o[:3, 3] + [0.0, 0.0, height]
    q_g = ik_down(robot, scene, grasp, robot.home)
    q_l = ik_down(robot, scene, grasp + [0.0, 0.0, 0.15], q_g)
    for name in robot.joint_names:
        if name.endswith("_flex"):
            closed = 0.8 if "proximal" in name else 0.6
            q_g[robot.joint_index(name)] = q_l[robot.joint_index(name)] = closed
    Q = np.stack([q_g, q_g, q_l])
    return _carry(robot, scene, Q, np.array([0.0, 0.2, 1.7]), 0)


def _carry(robot: Robot, scene: Scene, Q, times, grasp: int) -> Plan:
    """Plan along ``Q`` at ``times`` with ``cylinder`` attached to the TCP from sample
    ``grasp`` to the end (carried to the last sample)."""
    kin = robot.kinematics()
    T_w_o = scene.object_poses()["cylinder"]
    tcp = kin.batch_fk(Q, ["right/tcp"], T_w_root=scene.robot.T_world_base)["right/tcp"]
    objects = static_objects(scene, len(times))
    objects["cylinder"][-1] = tcp[-1] @ invert_transform(tcp[grasp]) @ T_w_o
    return Plan(
        times,
        robot.joint_names,
        Q,
        objects,
        attachments=(Attachment("cylinder", "right/tcp", float(times[grasp]), float(times[-1])),),
        metadata=metadata(),
        T_world_base=scene.robot.T_world_base,
    )
