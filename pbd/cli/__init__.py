"""The ``pbd`` command line: one entry point, one module per group of subcommands.

Each module in ``_COMMAND_MODULES`` defines ``register(subparsers)``, which adds its subcommands
and sets ``func`` on each parser; ``func(args)`` returns the exit code. Errors derived from
:class:`pbd.PbdError` print one line ``pbd: file: place: message`` and exit 1, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from pbd._errors import PbdError

_COMMAND_MODULES = (
    "pbd.cli._graph",  # validate, info, diff
    "pbd.cli._scene",  # scene render, scene check
    "pbd.cli._plan",  # render-plan
    "pbd.cli._synth",  # synth
    "pbd.cli._ingest",  # ingest
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    from pbd import __version__

    parser = argparse.ArgumentParser(
        prog="pbd", description="Learn strategy graphs from demonstrations and plan with them."
    )
    parser.add_argument("--version", action="version", version=f"pbd {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (also used by ``python -m pbd``)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except PbdError as exc:
        print(f"pbd: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("pbd: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # Output piped into a pager or `head` that closed early: not an error of ours.
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
