"""``pbd scene render`` and ``pbd scene check``: scene files from the command line.

* ``pbd scene render SCENE --out x.png [--robot [R]] [--config Q] [--seed N]`` — a PNG of the
  scene (pybullet TinyRenderer). ``SCENE`` is a file or a task name under ``workflows/scenes``.
  ``--robot`` alone draws the scene's robot, ``--robot R`` another one (looked up with
  :func:`pbd.world.load_robot`); ``--config`` is a YAML file mapping joint names to values (or a
  list in the robot's joint order) or a comma-separated list of values in that order.
  ``--seed`` renders a randomized sample of the scene instead of the nominal one.
* ``pbd scene check SCENE...`` — load each scene and report initial collisions and objects over a
  support edge; exit 1 if any scene has one.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pbd._errors import PbdError

__all__ = ["cmd_check", "cmd_render", "parse_config", "register", "resolve_scene"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``scene`` group with ``render`` and ``check``."""
    group = subparsers.add_parser("scene", help="render and check scene files")
    sub = group.add_subparsers(dest="scene_command", metavar="SUBCOMMAND")
    group.set_defaults(func=lambda args: (group.print_help(), 2)[1])

    p = sub.add_parser("render", help="render a scene to a PNG")
    p.add_argument("scene", metavar="SCENE", help="scene YAML file or task name")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument(
        "--robot",
        nargs="?",
        const="",
        default=None,
        help="draw a robot: the scene's robot when given without a name",
    )
    p.add_argument("--config", help="robot joints: YAML file or comma-separated values")
    p.add_argument("--seed", type=int, help="render a randomized sample drawn with this seed")
    p.add_argument("--width", type=int, default=640, help="image width in pixels")
    p.add_argument("--height", type=int, default=480, help="image height in pixels")
    p.add_argument("--cache", help="directory for exported object URDFs (default: temporary)")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("check", help="load scenes and report initial collisions")
    p.add_argument("scenes", nargs="+", metavar="SCENE", help="scene YAML files or task names")
    p.set_defaults(func=cmd_check)


def resolve_scene(arg: str) -> Path:
    """A scene file from a path or a task name."""
    from pbd.world import scene_path

    path = Path(arg)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    candidate = scene_path(arg)
    if not candidate.exists():
        raise PbdError(f"no scene file {arg!r} and no task scene {candidate}")
    return candidate


def parse_config(text: str, joint_names: tuple[str, ...]) -> dict[str, float]:
    """Joint values from ``--config``: a YAML file (mapping or list) or comma-separated values.

    Raises
    ------
    PbdError
        For a wrong number of values, unknown joint names or unreadable input.
    """
    path = Path(text)
    data: Any
    if path.suffix in (".yaml", ".yml") or path.exists():
        try:
            data = yaml.safe_load(path.read_text())
        except OSError as exc:
            raise PbdError(f"cannot read: {exc.strerror}", file=str(path)) from exc
        except yaml.YAMLError as exc:
            raise PbdError(f"not valid YAML: {exc}".splitlines()[0], file=str(path)) from exc
    else:
        try:
            data = [float(v) for v in text.split(",") if v.strip()]
        except ValueError as exc:
            raise PbdError(f"--config: not a comma-separated list of numbers: {text!r}") from exc
    if isinstance(data, dict):
        unknown = sorted(set(data) - set(joint_names))
        if unknown:
            raise PbdError(f"--config: the robot has no joint {unknown[0]!r}")
        try:
            return {str(k): float(v) for k, v in data.items()}
        except (TypeError, ValueError) as exc:
            raise PbdError(f"--config: joint values must be numbers ({exc})") from exc
    if isinstance(data, list):
        if len(data) != len(joint_names):
            raise PbdError(f"--config: {len(data)} values for {len(joint_names)} robot joints")
        return dict(zip(joint_names, map(float, data), strict=True))
    raise PbdError("--config: expected a mapping of joint names to values or a list of values")


def cmd_render(args: argparse.Namespace) -> int:
    """Render one scene; prints the PNG path and the visible pixels per instance."""
    import pbd.world as world

    scene = world.load_scene(resolve_scene(args.scene))
    if args.seed is not None:
        scene = scene.sample(np.random.default_rng(args.seed))
    robot_urdf, q = None, None
    if args.robot is not None:
        loader = getattr(world, "load_robot", None)
        if loader is None:
            raise PbdError("robot rendering needs pbd.world.load_robot, which is not available")
        robot = loader(args.robot or scene.robot.name)
        robot_urdf = robot.urdf_path
        q = parse_config(args.config, tuple(robot.joint_names)) if args.config else None
    elif args.config:
        raise PbdError("--config needs --robot")
    result = world.render_scene(
        scene,
        args.out,
        robot_urdf=robot_urdf,
        q=q,
        width=args.width,
        height=args.height,
        cache_dir=args.cache,
    )
    hidden = [n for n, c in result.pixels.items() if c == 0]
    print(f"wrote {result.path} ({args.width}x{args.height})")
    if hidden:
        print(f"not visible: {', '.join(hidden)}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    """Load scenes and print collisions and support violations; 1 if any."""
    import pbd.world as world

    bad = 0
    for arg in args.scenes:
        scene = world.load_scene(resolve_scene(arg))
        problems = [f"instances {a!r} and {b!r} collide" for a, b in scene.collisions()]
        problems += [f"instance {n!r} hangs over its support" for n in scene.support_violations()]
        for msg in problems:
            print(f"{scene.file}: {msg}")
        if not problems:
            print(f"{scene.file}: ok ({len(scene.placements)} instances)")
        bad += bool(problems)
    return 1 if bad else 0
