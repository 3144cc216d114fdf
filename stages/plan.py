"""Stage ``plan``: a strategy graph + a scene + a robot -> ``results/<task>/plan/plan.mcap`` and
``summary.yaml`` next to it (DESIGN §4.5, §6; thesis §3.4, §5.2).

``run()`` is pure (files in, two files out); the work is :func:`pbd.planning.plan_to_file`
(scene sampling, mapping of the model to the robot, planning, densifying, the plan MCAP, path
and physics-replay checks, the summary).

Command line::

    python -m stages.plan MODEL.yaml --scene SCENE --robot ROBOT --out plan.mcap
        [--summary summary.yaml] [--seed S] [--time-limit T] [--nominal-scene] [--no-replay]

Exit code 0 on success, 1 with a one-line reason otherwise (time-out, empty goal set,
inconsistent constraints, unreadable input).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from pbd.planning import add_plan_arguments, plan_to_file, run_plan_args

__all__ = ["main", "run"]


def run(
    model_yaml: str | os.PathLike[str],
    scene: str | os.PathLike[str],
    robot: str,
    out_mcap: str | os.PathLike[str],
    seed: int = 0,
    time_limit: float = 30.0,
    sample_scene: bool = True,
    **kw: Any,
) -> dict[str, Any]:
    """Plan ``model_yaml`` for ``robot`` in a sample of ``scene`` (name or file) into
    ``out_mcap`` and ``summary.yaml`` beside it; returns the summary dict
    (:func:`pbd.planning.plan_to_file`; keywords ``summary``, ``do_replay``)."""
    return plan_to_file(model_yaml, scene, robot, out_mcap, seed, time_limit, sample_scene, **kw)


def main(argv: list[str] | None = None) -> int:
    """Command line (module docstring)."""
    ap = argparse.ArgumentParser(prog="python -m stages.plan", description=__doc__.split("\n")[0])
    add_plan_arguments(ap)
    return run_plan_args(ap.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
