"""Stage ``ingest``: raw demonstration MCAP -> derived MCAP (DESIGN §4.2, §5; thesis §4.1.2).

``run()`` is pure (files in, file out); the work is :func:`pbd.learning.ingest`. A task file
(``workflows/tasks/<task>.yaml``, read by :func:`pbd.tasks.load_task`) contributes:

* ``topics:`` — the ROS 2 topics table (see :mod:`pbd.io._ros2`); needed for ROS 2 recordings;
* ``scene:`` — used when a recording carries no ``scene.yaml`` attachment (ROS 2 bags);
* ``ingest:`` — ``rate`` (Hz), ``max_gap`` (s), ``contact_threshold`` (m), ``classifier``
  (model ``.npz`` path, relative to the working directory).

Command line: ``python -m stages.ingest IN.mcap --out OUT.mcap [--task TASK] [--classifier M]``
(also ``pbd ingest``). Errors print one line ``file: place: message`` and exit 1.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Mapping
from typing import Any

from pbd._errors import PbdError
from pbd.learning import GraspClassifier, IngestReport, run_ingest


def run(
    in_mcap: str | os.PathLike[str],
    out_mcap: str | os.PathLike[str],
    task_file: str | os.PathLike[str] | None = None,
    topics: Mapping[str, Any] | None = None,
    classifier: GraspClassifier | str | os.PathLike[str] | None = None,
    rate: float | None = None,
    *,
    scene: str | os.PathLike[str] | None = None,
) -> IngestReport:
    """Ingest one demonstration; see :func:`pbd.learning.run_ingest` for the parameters."""
    return run_ingest(in_mcap, out_mcap, task_file, topics, classifier, rate, scene=scene)


def main(argv: list[str] | None = None) -> int:
    """``python -m stages.ingest IN.mcap --out OUT.mcap [--task T] [--classifier M] [--rate R]``."""
    ap = argparse.ArgumentParser(prog="python -m stages.ingest", description=__doc__.split("\n")[0])
    ap.add_argument("input", metavar="IN.mcap")
    ap.add_argument("--out", required=True, metavar="OUT.mcap")
    ap.add_argument("--task", help="task file or task name")
    ap.add_argument("--classifier", help="grasp classifier model (.npz)")
    ap.add_argument("--rate", type=float, help="clock rate, Hz (default 100)")
    ap.add_argument("--scene", help="scene file when the recording has no scene.yaml")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        rep = run(
            args.input,
            args.out,
            args.task,
            classifier=args.classifier,
            rate=args.rate,
            scene=args.scene,
        )
    except PbdError as exc:
        print(f"ingest: {exc}", file=sys.stderr)
        return 1
    print(rep.summary())
    return 0


if __name__ == "__main__":
    sys.exit(main())
