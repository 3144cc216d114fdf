"""How far physics moves an object released over the table, with no robot near it, as CSV.

Usage::

    python benchmarks/release_settle.py [--scene pour_in] [--objects bottle cup]
        [--tilts 0 1 2 3] [--heights 0.5 2 4] [--yaw 0.7] [--settle 1.0]
        [--out benchmarks/out/release_settle.csv]

Each object of the scene is put (pybullet, :class:`pbd.simulation.PhysicsWorld`) at its resting
position, tilted by ``tilt`` degrees about the world x axis after a yaw of ``--yaw`` rad, with its
lowest bottom edge ``height`` mm over its resting height, and left to settle for ``--settle`` s.
The learned pour-in place regions allow a held object a few millimetres over the table and a few
degrees off upright, which is where the hand lets go. Rows: ``object, tilt_deg, height_mm,
angle_to_levelled_deg`` (the rotation between the final pose and the pose levelled to its
resting face with the same yaw, what :class:`pbd.planning.PlacementSettler` predicts),
``final_tilt_deg, dz_mm`` (final height over the resting height) and ``dxy_mm`` (horizontal
slide). A physics replay cannot hold a released object's orientation better than
``angle_to_levelled_deg``; the replay tolerance of orientation constraints
(:data:`pbd.planning._plan_file.REPLAY_ANGLE_TOL`) must leave room for it.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _csvout import write_csv  # noqa: E402

FIELDS = (
    "object",
    "tilt_deg",
    "height_mm",
    "angle_to_levelled_deg",
    "final_tilt_deg",
    "dz_mm",
    "dxy_mm",
)


def _angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    c = (np.trace(Ra.T @ Rb) - 1.0) / 2.0
    return math.degrees(math.acos(float(np.clip(c, -1.0, 1.0))))


def main(argv: list[str] | None = None) -> int:
    from scipy.spatial.transform import Rotation

    from pbd._errors import PbdError
    from pbd.simulation import PhysicsWorld
    from pbd.world import load_robot, load_scene, scene_path

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="pour_in")
    ap.add_argument("--robot", default="adero")
    ap.add_argument("--objects", nargs="+", default=["bottle", "cup"])
    ap.add_argument("--tilts", nargs="+", type=float, default=[0.0, 1.0, 2.0, 3.0])
    ap.add_argument("--heights", nargs="+", type=float, default=[0.5, 2.0, 4.0])
    ap.add_argument("--yaw", type=float, default=0.7)
    ap.add_argument("--settle", type=float, default=1.0)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/release_settle.csv"))
    args = ap.parse_args(argv)
    try:
        scene = load_scene(scene_path(args.scene))
        robot = load_robot(args.robot)
    except PbdError as exc:
        print(f"release_settle: {exc}", file=sys.stderr)
        return 1
    rest = scene.object_poses()
    missing = [o for o in args.objects if o not in rest]
    if missing:
        print(f"release_settle: scene {args.scene!r} has no {missing}", file=sys.stderr)
        return 1
    rows = []
    with PhysicsWorld(scene, robot) as world:
        steps = int(round(args.settle / world.time_step))
        for obj in args.objects:
            R_yaw = Rotation.from_rotvec([0.0, 0.0, args.yaw]).as_matrix()
            T_level = rest[obj].copy()
            T_level[:3, :3] = R_yaw @ rest[obj][:3, :3]
            for tilt in args.tilts:
                for h in args.heights:
                    T = T_level.copy()
                    T[:3, :3] = (
                        Rotation.from_rotvec([math.radians(tilt), 0, 0]).as_matrix()
                        @ (T_level[:3, :3])
                    )
                    # Lift until the lowest point clears the resting height by h mm.
                    T[2, 3] += h * 1e-3 + _sink(world, obj, T, T_level)
                    world.set_object_pose(obj, T)
                    world.client.resetBaseVelocity(world.bodies[obj], [0, 0, 0], [0, 0, 0])
                    for _ in range(steps):
                        world.step()
                    F = world.object_pose(obj)
                    rows.append(
                        {
                            "object": obj,
                            "tilt_deg": tilt,
                            "height_mm": h,
                            "angle_to_levelled_deg": round(_angle(F[:3, :3], T_level[:3, :3]), 3),
                            "final_tilt_deg": round(_tilt(F, T_level), 3),
                            "dz_mm": round((F[2, 3] - T_level[2, 3]) * 1e3, 2),
                            "dxy_mm": round(float(np.linalg.norm(F[:2, 3] - T[:2, 3])) * 1e3, 2),
                        }
                    )
                    world.set_object_pose(obj, rest[obj])
                    world.client.resetBaseVelocity(world.bodies[obj], [0, 0, 0], [0, 0, 0])
    write_csv(args.out, rows, FIELDS)
    print(f"{'object':8} {'tilt':>5} {'h mm':>5} {'angle°':>7} {'dz mm':>6} {'dxy mm':>6}")
    for r in rows:
        print(
            f"{r['object']:8} {r['tilt_deg']:5.1f} {r['height_mm']:5.1f} "
            f"{r['angle_to_levelled_deg']:7.2f} {r['dz_mm']:6.2f} {r['dxy_mm']:6.2f}"
        )
    print(f"wrote {args.out}")
    return 0


def _sink(world, obj: str, T: np.ndarray, T_level: np.ndarray) -> float:  # noqa: ANN001
    """How far the lowest point of ``obj`` at ``T`` is below its lowest point at ``T_level``
    (pybullet AABBs of the body at both poses), m."""
    c = world.client
    uid = world.bodies[obj]
    world.set_object_pose(obj, T_level)
    z_level = min(c.getAABB(uid, ln)[0][2] for ln in range(-1, c.getNumJoints(uid)))
    world.set_object_pose(obj, T)
    z_tilt = min(c.getAABB(uid, ln)[0][2] for ln in range(-1, c.getNumJoints(uid)))
    return max(0.0, z_level - z_tilt)


def _tilt(F: np.ndarray, T_level: np.ndarray) -> float:
    """Angle between the axis that points up at ``T_level`` and the world vertical at ``F``, deg."""
    up = F[:3, :3] @ (T_level[:3, :3].T @ np.array([0.0, 0.0, 1.0]))
    return math.degrees(math.acos(float(np.clip(up[2], -1.0, 1.0))))


if __name__ == "__main__":
    raise SystemExit(main())
