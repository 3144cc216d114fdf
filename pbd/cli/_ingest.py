"""``pbd ingest IN.mcap --task TASK --out OUT.mcap``: one demonstration to derived streams.

The work is :func:`pbd.learning.run_ingest`, as in ``stages/ingest.py`` (DESIGN §4.2, §4.1.2).
Errors raise :class:`pbd.PbdError`; the dispatcher prints them as one line and exits 1.
"""

from __future__ import annotations

import argparse
import logging
import sys

__all__ = ["cmd_ingest", "register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``ingest`` subcommand."""
    p = subparsers.add_parser("ingest", help="raw demonstration MCAP -> derived MCAP")
    p.add_argument("input", metavar="IN.mcap", help="raw recording (pbd or ROS 2 MCAP)")
    p.add_argument("--out", required=True, metavar="OUT.mcap", help="derived MCAP to write")
    p.add_argument("--task", help="task file or name (topics table, scene, ingest parameters)")
    p.add_argument("--classifier", help="grasp classifier model (.npz)")
    p.add_argument("--rate", type=float, help="clock rate in Hz (default: task's, else 100)")
    p.add_argument("--scene", help="scene file for recordings without a scene.yaml attachment")
    p.add_argument("-q", "--quiet", action="store_true", help="print only warnings and errors")
    p.set_defaults(func=cmd_ingest)


def cmd_ingest(args: argparse.Namespace) -> int:
    """Run ingest and print its report."""
    from pbd.learning import run_ingest

    logging.basicConfig(
        level=logging.WARNING, format="pbd: %(levelname)s: %(message)s", stream=sys.stderr
    )
    rep = run_ingest(
        args.input, args.out, args.task, None, args.classifier, args.rate, scene=args.scene
    )
    if not args.quiet:
        print(rep.summary())
    return 0
