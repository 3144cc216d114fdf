"""``pbd synth TASK``: synthesize a demonstration set with the teacher (DESIGN.md §7).

``pbd synth TASK [--set initial] [--n N] [--seed S] [--out DIR] [--duration-scale F]`` writes
``DIR/demo_000.mcap`` ... (default ``raw_demos/<task>/<set>``) with a progress bar and prints a
one-line summary. ``TASK`` is a task name (``workflows/tasks/<task>.yaml``) or a task file.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from pbd._errors import PbdError

__all__ = ["cmd_synth", "register", "resolve_task"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``synth`` subcommand."""
    p = subparsers.add_parser("synth", help="synthesize demonstrations of a task")
    p.add_argument("task", metavar="TASK", help="task name or task YAML file")
    p.add_argument("--set", default="initial", help="demonstration set (default: initial)")
    p.add_argument("--n", type=int, help="number of demonstrations (default: task file)")
    p.add_argument("--seed", type=int, help="teacher seed (default: task file)")
    p.add_argument("--out", help="output directory (default: raw_demos/<task>/<set>)")
    p.add_argument("--duration-scale", type=float, help="factor on motion durations")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_synth)


def resolve_task(arg: str) -> Path:
    """A task file from a path or a task name."""
    from pbd.tasks import task_path

    path = Path(arg)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.exists():
            raise PbdError("no such task file", file=str(path))
        return path
    candidate = task_path(arg)
    if not candidate.exists():
        raise PbdError(f"no task file {arg!r} and no task {candidate}")
    return candidate


def cmd_synth(args: argparse.Namespace) -> int:
    """Run ``pbd synth``; returns the exit code."""
    from tqdm import tqdm

    from pbd.tasks import load_task
    from pbd.teacher import synthesize

    task = load_task(resolve_task(args.task))
    if args.set not in task.demonstrations:
        raise PbdError(
            f"task {task.name!r} has no demonstration set {args.set!r} "
            f"(sets: {', '.join(task.sets)})",
            file=task.file,
        )
    src = task.demonstrations[args.set]
    n = getattr(src, "n", 0) if args.n is None else args.n
    if args.n is not None and args.n < 1:
        raise PbdError(f"--n must be at least 1, got {args.n}")
    out = Path(args.out) if args.out else Path("raw_demos") / task.name / args.set
    start = time.perf_counter()
    with tqdm(
        total=n,
        desc=f"synth {task.name}/{args.set}",
        unit="demo",
        disable=args.quiet,
        file=sys.stderr,
    ) as bar:
        paths = synthesize(
            task,
            args.set,
            args.n,
            args.seed,
            out,
            duration_scale=args.duration_scale,
            progress=bar.update,
        )
    size = sum(p.stat().st_size for p in paths)
    print(
        f"wrote {len(paths)} demonstrations of {task.name}/{args.set} to {out} "
        f"({size / 1e6:.1f} MB, {time.perf_counter() - start:.1f} s)"
    )
    return 0
