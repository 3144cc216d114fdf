"""Stage ``segment``: derived MCAPs -> ``segmentation.yaml`` (DESIGN §5; thesis §4.1.3, §4.2.1).

``run()`` is pure (files in, file out); the work is :class:`pbd.learning.Segmenter`. Demo ids
are the file stems (``demo_000.mcap`` -> ``demo_000``) so that downstream stages and Snakemake
wildcards agree. The first input is the reference demonstration (thesis §4.2.1).

Command line: ``python -m stages.segment IN.mcap... --out segmentation.yaml [--param k=v]``.
Errors (no inputs, an unreadable file, an inconsistent set) print one line
``segment: file: place: message`` and exit 1; the output is written atomically or not at all.
"""

from __future__ import annotations

import argparse
import hashlib
import logging
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

import pbd
from pbd._errors import PbdError
from pbd.io import read_derived
from pbd.learning import SegmentationResult, Segmenter, save_segmentation
from pbd.tasks import load_task

log = logging.getLogger("stages.segment")


def _sha256(path: str | os.PathLike[str]) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_demos(paths: Sequence[str | os.PathLike[str]]):
    """Read derived demonstrations; ids are the file stems (duplicates are an error)."""
    if not paths:
        raise PbdError("no demonstrations given")
    ids = [Path(p).stem for p in paths]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise PbdError(f"demonstration id {dup[0]!r} given twice", file=str(paths[0]))
    return [read_derived(p) for p in paths], ids


def run(
    derived_paths: Sequence[str | os.PathLike[str]],
    out_yaml: str | os.PathLike[str],
    params: Mapping[str, Any] | None = None,
) -> SegmentationResult:
    """Segment the demonstrations and write ``out_yaml``.

    Parameters
    ----------
    derived_paths : sequence of path
        ``results/<task>/ingest/initial/<demo>.mcap``; the first is the reference.
    out_yaml : path
    params : mapping, optional
        :class:`pbd.learning.Segmenter` parameters.

    Raises
    ------
    PbdError
        No inputs, an unreadable input (naming the file), bad parameters.
    """
    demos, ids = read_demos(derived_paths)
    try:
        seg = Segmenter(**dict(params or {}))
    except TypeError as exc:
        raise PbdError(f"bad segment parameters: {exc}") from exc
    files = [str(p) for p in derived_paths]
    for d, f in zip(demos, files, strict=True):
        if not d.synced.wrists:
            raise PbdError("no wrist stream to segment", file=f)
    try:
        result = seg.fit(demos, ids=ids, files=files).result_
    except PbdError as exc:
        if exc.file is None:
            raise PbdError(exc.message, file=files[0], where=exc.where) from exc
        raise
    for d in result.demos:
        if not d.accepted:
            log.warning("rejected %s", d.reason)
    provenance = {
        "stage": "segment",
        "inputs": [{"path": f, "sha256": _sha256(f)} for f in files],
        "code": pbd.__version__,
    }
    save_segmentation(result, out_yaml, provenance)
    return result


def _parse_param(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    k, v = text.split("=", 1)
    return k, yaml.safe_load(v)


def main(argv: list[str] | None = None) -> int:
    """``python -m stages.segment IN.mcap... --out segmentation.yaml [--task TASK.yaml]
    [--param key=value]`` (``--param`` overrides the task file)."""
    ap = argparse.ArgumentParser(
        prog="python -m stages.segment", description=__doc__.split("\n")[0]
    )
    ap.add_argument("inputs", nargs="*", metavar="IN.mcap")
    ap.add_argument("--out", required=True, metavar="segmentation.yaml")
    ap.add_argument(
        "--task", metavar="TASK.yaml", help="take the Segmenter parameters from its `segment:` key"
    )
    ap.add_argument(
        "--param",
        action="append",
        type=_parse_param,
        default=[],
        help="Segmenter parameter, e.g. delta_time=0.5 (repeatable)",
    )
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        params = dict(load_task(args.task).segment) if args.task else {}
        res = run(args.inputs, args.out, {**params, **dict(args.param)})
    except PbdError as exc:
        print(f"segment: {exc}", file=sys.stderr)
        return 1
    ref = res.demo(res.reference)
    print(
        f"segment: {len(res.accepted)}/{len(res.demos)} demonstrations accepted, "
        f"{len(ref.pauses)} pauses (reference {res.reference}) -> {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
