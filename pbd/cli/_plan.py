"""``pbd plan`` (plan a model for a robot in a sampled scene) and ``pbd render-plan`` (pictures
of a plan file, DESIGN §4.5, rendered with pybullet).

``pbd plan MODEL --scene SCENE [--robot R] [--seed S] [--time-limit T] --out plan.mcap
[--summary summary.yaml] [--nominal-scene] [--no-replay]`` runs
:func:`pbd.planning.plan_to_file` (as :mod:`stages.plan` does): samples the
scene, plans, writes the plan MCAP and ``summary.yaml`` next to it, replays the plan in physics.
Exit code 0 on success; 1 with a one-line reason on failure (time-out, empty goal set,
inconsistent constraints, unreadable input).

``pbd render-plan PLAN.mcap --out DIR [--keyframes K | --every N] [--regions] [--width W]
[--height H] [--cache DIR]`` reads the plan, rebuilds its scene (attachment ``scene.yaml``) and
robot (metadata ``robot``) in a pybullet DIRECT world, sets the robot and every object to the
plan's state at key frames and writes ``DIR/frame_000.png``, ``frame_001.png``, ... with
TinyRenderer. Key frames are the start, the end, every segment boundary (grasp start/end,
region windows) and either ``K`` evenly spaced samples (default 8) or every ``N``-th sample.
``--regions`` also draws the constraint regions active at each key frame as translucent visual
shapes. One camera, fitted to the first frame, is used for all frames.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

from pbd._errors import PbdError

__all__ = ["cmd_plan", "cmd_render_plan", "keyframe_indices", "register"]


def cmd_plan(args: argparse.Namespace) -> int:
    """``pbd plan`` (see the module docstring); returns the exit code."""
    from pbd.planning import run_plan_args

    return run_plan_args(args)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plan`` and ``render-plan`` subcommands."""
    from pbd.planning import add_plan_arguments

    pp = subparsers.add_parser("plan", help="plan a strategy graph for a robot in a scene")
    add_plan_arguments(pp)
    pp.set_defaults(func=cmd_plan)
    p = subparsers.add_parser("render-plan", help="render key frames of a plan file to PNGs")
    p.add_argument("plan", metavar="PLAN", help="plan MCAP file")
    p.add_argument("--out", required=True, help="directory for frame_NNN.png")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--keyframes", type=int, help="evenly spaced key frames (default 8)")
    g.add_argument("--every", type=int, help="render every N-th plan sample")
    p.add_argument("--regions", action="store_true", help="draw the active constraint regions")
    p.add_argument("--width", type=int, default=640, help="image width in pixels")
    p.add_argument("--height", type=int, default=480, help="image height in pixels")
    p.add_argument("--cache", help="directory for exported object URDFs")
    p.set_defaults(func=cmd_render_plan)


def keyframe_indices(
    times: np.ndarray, boundaries: np.ndarray, keyframes: int | None, every: int | None
) -> np.ndarray:
    """Sorted distinct sample indices: start, end, the sample nearest each boundary time, and
    ``keyframes`` evenly spaced samples or every ``every``-th sample."""
    n = times.size
    idx = [0, n - 1]
    if boundaries.size:
        hi = np.clip(np.searchsorted(times, boundaries), 0, n - 1)
        lo = np.clip(hi - 1, 0, n - 1)
        # The nearest sample (the earlier one on a tie, still inside a window that ends there).
        near = np.where(np.abs(times[lo] - boundaries) <= np.abs(times[hi] - boundaries), lo, hi)
        idx += near.tolist()
    if every is not None:
        idx += list(range(0, n, every))
    else:
        idx += np.rint(np.linspace(0, n - 1, keyframes or 8)).astype(int).tolist()
    return np.unique(np.asarray(idx, dtype=int))


def _save_png(rgb: np.ndarray, path: Path) -> None:
    from PIL import Image

    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".png")
    os.close(fd)
    try:
        Image.fromarray(rgb).save(tmp, format="PNG")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def cmd_render_plan(args: argparse.Namespace) -> int:
    """Render key frames of a plan (see the module docstring); returns the exit code."""
    from pbd.io import read_plan_file
    from pbd.simulation import PhysicsWorld, load_scene_text
    from pbd.world import load_robot

    for opt in ("keyframes", "every", "width", "height"):
        v = getattr(args, opt)
        if v is not None and v < 1:
            raise PbdError(f"--{opt} must be >= 1, got {v}")
    pf = read_plan_file(args.plan)
    plan = pf.plan
    robot_name = plan.metadata.get("robot")
    if not isinstance(robot_name, str) or not robot_name:
        raise PbdError("metadata pbd.plan has no robot name", file=args.plan)
    robot = load_robot(robot_name)
    if tuple(robot.joint_names) != plan.joint_names:
        raise PbdError(
            f"plan joints do not match robot {robot_name!r} ({len(plan.joint_names)} vs "
            f"{robot.dof} joints)",
            file=args.plan,
            where="channel /plan/joint_states",
        )
    scene = load_scene_text(pf.scene_yaml, where=f"{args.plan}: attachment scene.yaml")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    idx = keyframe_indices(plan.times, plan.segment_boundaries(), args.keyframes, args.every)
    with PhysicsWorld(scene, robot, cache_dir=args.cache) as world:
        camera = None
        for k, i in enumerate(idx.tolist()):
            world.set_configuration(plan.positions[i])
            for name, T in plan.object_poses.items():
                if name in world.bodies:
                    world.set_object_pose(name, T[i])
            world.clear_visuals()
            if args.regions:
                t = float(plan.times[i])
                for r in plan.regions:
                    if r.interval[0] <= t <= r.interval[1]:
                        T = r.T_world_frame[i] if r.moving else r.T_world_frame
                        world.add_region_visual(r.region, T)
            if camera is None:
                camera = world.auto_camera()
            _save_png(world.render(args.width, args.height, camera), out / f"frame_{k:03d}.png")
    print(f"wrote {len(idx)} frames to {out}")
    return 0
