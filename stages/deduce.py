"""Stage ``deduce``: derived MCAPs + segmentation + contact frames + task -> the preliminary
strategy graph ``models/<task>/preliminary.yaml`` (DESIGN §5; thesis §4.2.1, §4.2.3–4.2.4).

``run()`` is pure (files in, one file out); the work is :func:`pbd.learning.deduce_with_report`.
Demo ids are the file stems, as in :mod:`stages.segment`. The task file gives the constraint set
(1 or 2), the hands, the scene (for recordings without a ``scene.yaml`` attachment) and the
parameter overrides ``params.deduce`` (:class:`pbd.learning.DeduceParams`).

A model file is never overwritten unless this stage wrote it (``provenance.stage: deduce``): a
hand-edited model survives re-runs (DESIGN §4.3); the stage then fails with "refusing to
overwrite hand-edited model".

Command line::

    python -m stages.deduce IN.mcap... --segmentation segmentation.yaml \\
        --contact-frames contact_frames.yaml --task workflows/tasks/<task>.yaml \\
        --out models/<task>/preliminary.yaml [--jobs N]

Errors print one line ``deduce: file: place: message`` and exit 1.
"""

from __future__ import annotations

import argparse
import hashlib
import logging
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from pbd._errors import PbdError
from pbd.graph import save_graph
from pbd.io import read_derived
from pbd.learning import deduce_with_report, load_contact_frame_specs, load_segmentation
from pbd.tasks import load_task

log = logging.getLogger("stages.deduce")


def _sha256(path: str | os.PathLike[str]) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def check_overwrite(out_yaml: str | os.PathLike[str]) -> None:
    """Raise unless ``out_yaml`` is absent or was written by this stage.

    Raises
    ------
    PbdError
        "refusing to overwrite hand-edited model ..." naming the file and what it found.
    """
    p = Path(out_yaml)
    if not p.exists():
        return
    try:
        doc = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise PbdError(
            f"refusing to overwrite hand-edited model: cannot read its provenance ({exc})",
            file=str(p),
        ) from None
    stage = None
    if isinstance(doc, dict) and isinstance(doc.get("provenance"), dict):
        stage = doc["provenance"].get("stage")
    if stage != "deduce":
        raise PbdError(
            f"refusing to overwrite hand-edited model (provenance.stage is {stage!r}, not "
            "'deduce'); move it away or point the task at it under another name",
            file=str(p),
            where="provenance.stage",
        )


def run(
    derived_paths: Sequence[str | os.PathLike[str]],
    segmentation_yaml: str | os.PathLike[str],
    contact_frames_yaml: str | os.PathLike[str] | None,
    task_file: str | os.PathLike[str],
    out_yaml: str | os.PathLike[str],
    *,
    n_jobs: int = 1,
    progress: bool = True,
) -> dict[str, Any]:
    """Deduce the preliminary model and write it.

    Parameters
    ----------
    derived_paths : sequence of path
        Derived demonstrations (``results/<task>/ingest/initial/<demo>.mcap``); ids are stems.
    segmentation_yaml : path
        ``results/<task>/segment/segmentation.yaml``.
    contact_frames_yaml : path or None
        ``results/<task>/contact_frames/contact_frames.yaml`` (None: no contact frames).
    task_file : path
        ``workflows/tasks/<task>.yaml``.
    out_yaml : path
        ``models/<task>/preliminary.yaml``; refused if it exists and was not written here.
    n_jobs : int
        Worker processes for the region fits.
    progress : bool
        tqdm bars on stderr.

    Returns
    -------
    dict
        ``out``, ``nodes``, ``arcs``, ``constraints`` (total), ``counts`` by type,
        ``counts_by_label``, ``labels`` per arc and hand, ``notes``, ``seconds``.
    """
    t0 = time.perf_counter()
    check_overwrite(out_yaml)
    task = load_task(task_file)
    seg = load_segmentation(segmentation_yaml)
    cfs = load_contact_frame_specs(contact_frames_yaml) if contact_frames_yaml else []
    accepted = {d.demo_id for d in seg.accepted}
    demos = {}
    used = []
    for path in derived_paths:
        stem = Path(path).stem
        if stem in accepted:
            demos[stem] = read_derived(path)
            used.append(str(path))
    inputs = [
        (str(p), _sha256(p))
        for p in [*used, segmentation_yaml, *([contact_frames_yaml] if contact_frames_yaml else [])]
    ] + [(str(task_file), _sha256(task_file))]
    graph, report = deduce_with_report(
        demos, seg, cfs, task, n_jobs=n_jobs, progress=progress, inputs=inputs
    )
    Path(out_yaml).parent.mkdir(parents=True, exist_ok=True)
    save_graph(graph, out_yaml)
    summary = {
        "out": str(out_yaml),
        "nodes": len(graph.nodes),
        "arcs": len(graph.arcs),
        "constraints": sum(report.counts.values()),
        "counts": report.counts,
        "counts_by_label": report.counts_by_label,
        "labels": report.labels,
        "notes": list(report.notes),
        "seconds": round(time.perf_counter() - t0, 3),
    }
    log.info("deduce: %s", summary)
    return summary


def main(argv: list[str] | None = None) -> int:
    """Command line (module docstring)."""
    ap = argparse.ArgumentParser(prog="python -m stages.deduce", description=__doc__.split("\n")[0])
    ap.add_argument("inputs", nargs="+", metavar="IN.mcap", help="derived demonstrations")
    ap.add_argument("--segmentation", required=True, metavar="segmentation.yaml")
    ap.add_argument("--contact-frames", metavar="contact_frames.yaml")
    ap.add_argument("--task", required=True, metavar="TASK.yaml")
    ap.add_argument("--out", required=True, metavar="OUT.yaml")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes for region fits")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        s = run(
            args.inputs,
            args.segmentation,
            args.contact_frames,
            args.task,
            args.out,
            n_jobs=args.jobs,
            progress=not args.no_progress,
        )
    except PbdError as exc:
        print(f"deduce: {exc}", file=sys.stderr)
        return 1
    print(
        f"deduce: {s['out']}: {s['nodes']} nodes, {s['arcs']} arcs, {s['constraints']} "
        f"constraints {s['counts']} in {s['seconds']} s"
    )
    for note in s["notes"]:
        print(f"deduce: note: {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
