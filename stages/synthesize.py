"""Stage ``synthesize`` (DESIGN.md §5): task file -> ``raw_demos/<task>/<set>/<demo>.mcap``.

``run()`` is pure (no Snakemake globals); ``python -m stages.synthesize TASK_FILE --set S --out
DIR [--n N] [--seed S]`` runs it from the command line or a Snakemake rule.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from pbd._errors import PbdError
from pbd.tasks import load_task
from pbd.teacher import synthesize


def run(
    task_file: str | Path,
    set_name: str,
    out_dir: str | Path,
    n: int | None = None,
    seed: int | None = None,
    demos: Sequence[str] | None = None,
) -> list[Path]:
    """Synthesize one demonstration set of a task.

    Parameters
    ----------
    task_file : path
        ``workflows/tasks/<task>.yaml``.
    set_name : str
        ``initial`` or ``second``.
    out_dir : path
        Where ``demo_000.mcap`` ... go (each written atomically).
    n, seed : int, optional
        Override the task file.
    demos : sequence of str, optional
        Only these demo ids (``demo_003``); each file equals the one of a whole-set run.

    Returns
    -------
    list of Path
    """
    task = load_task(task_file)
    return synthesize(task, set_name, n, seed, out_dir, only=demos)


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the exit code."""
    p = argparse.ArgumentParser(prog="python -m stages.synthesize", description=__doc__)
    p.add_argument("task_file")
    p.add_argument("--set", default="initial", dest="set_name")
    p.add_argument("--out", required=True)
    p.add_argument("--n", type=int)
    p.add_argument("--seed", type=int)
    p.add_argument("--demo", action="append", help="only this demo id (repeatable)")
    args = p.parse_args(argv)
    try:
        paths = run(args.task_file, args.set_name, args.out, args.n, args.seed, args.demo)
    except PbdError as exc:
        print(f"synthesize: {exc}", file=sys.stderr)
        return 1
    print(f"synthesize: wrote {len(paths)} demonstrations to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
