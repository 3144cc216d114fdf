"""Stage ``deduce``: derived MCAPs + segmentation + contact frames + task -> the preliminary
strategy graph ``models/<task>/preliminary.yaml`` (DESIGN §5; thesis §4.2.1, §4.2.3–4.2.4).

``run()`` is pure (files in, one file out); the work is :func:`pbd.learning.deduce_with_report`.
Demo ids are the file stems, as in :mod:`stages.segment`. The task file gives the constraint set
(1 or 2), the hands, the scene (for recordings without a ``scene.yaml`` attachment) and the
parameter overrides ``params.deduce`` (:class:`pbd.learning.DeduceParams`). Learned convex
hulls are outer approximations with few facets by default
(``pbd.learning._deduce.HULL_FIT_OPTIONS``: ``max_vertices: 32, method: shift``); a task
changes that with e.g. ``params: {deduce: {fit_options: {convex_hull: {max_vertices: 48}}}}``
(``max_vertices: null`` learns the exact hulls; see :meth:`pbd.regions.ConvexHull.simplified`).

A model file is never overwritten unless this stage wrote it (``provenance.stage: deduce``): a
hand-edited model survives re-runs (DESIGN §4.3); the stage then fails with "refusing to
overwrite hand-edited model".

Command line::

    python -m stages.deduce IN.mcap... --segmentation segmentation.yaml \\
        --contact-frames contact_frames.yaml --task workflows/tasks/<task>.yaml \\
        --out models/<task>/preliminary.yaml [--summary summary.yaml] [--jobs N]

The summary (``results/<task>/deduce/summary.yaml``) holds the counts by type and label beside
the thesis's (Table 5.7, §5.5.2), the labels per arc and hand, and the result of re-checking
every training demonstration against every learned constraint on its window
(``training_violations``: must be 0).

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

from pbd._atomic import write_text_atomic
from pbd._errors import PbdError
from pbd.evaluation import THESIS_CONSTRAINT_COUNTS
from pbd.graph import load_graph, save_graph
from pbd.io import read_derived
from pbd.learning import (
    deduce_with_report,
    load_contact_frame_specs,
    load_segmentation,
    prepare_demos,
    training_violations,
)
from pbd.tasks import load_task
from pbd.world import scene_path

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
    summary_yaml: str | os.PathLike[str] | None = None,
    n_jobs: int = 1,
    progress: bool = True,
    check: bool = True,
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
    summary_yaml : path, optional
        Where to write the summary (YAML, atomically).
    n_jobs : int
        Worker processes for the region fits.
    progress : bool
        tqdm bars on stderr.
    check : bool
        Re-evaluate the model on the training demonstrations (:func:`training_violations`).

    Returns
    -------
    dict
        ``out``, ``nodes``, ``arcs``, ``constraints`` (total), ``counts`` by type,
        ``counts_by_label``, ``labels`` per arc and hand, ``thesis`` (the thesis's total for
        the task, if it reports one), ``removed`` (trivial / equivalent candidates),
        ``training_violations`` (count) and ``violations`` (the first 20), ``notes``,
        ``seconds``.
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
    violations: list[str] = []
    if check:
        ds = prepare_demos(
            demos,
            seg,
            cfs,
            hands=task.hands,
            params=dict(task.params.get("deduce", {}) or {}),
            scene_path=str(scene_path(task.scene)),
        )
        # Check the file as written (rounded hull points), not the in-memory graph.
        violations = training_violations(load_graph(out_yaml), ds)
    summary = {
        "out": str(out_yaml),
        "task": task.name,
        "nodes": len(graph.nodes),
        "arcs": len(graph.arcs),
        "constraints": sum(report.counts.values()),
        "thesis": THESIS_CONSTRAINT_COUNTS.get(task.name),
        "counts": report.counts,
        "counts_by_label": report.counts_by_label,
        "labels": report.labels,
        "removed": {"trivial": report.removed_trivial, "equivalent": report.removed_equivalent},
        "training_violations": len(violations) if check else None,
        "violations": violations[:20],
        "demos": sorted(demos),
        "notes": list(report.notes),
        "seconds": round(time.perf_counter() - t0, 3),
    }
    if summary_yaml is not None:
        write_text_atomic(summary_yaml, yaml.safe_dump(summary, sort_keys=False))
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
    ap.add_argument("--summary", metavar="summary.yaml", help="write the summary here")
    ap.add_argument("--no-check", action="store_true", help="skip the training re-check")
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
            summary_yaml=args.summary,
            n_jobs=args.jobs,
            progress=not args.no_progress,
            check=not args.no_check,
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
    if s["training_violations"]:
        print(
            f"deduce: {s['out']}: {s['training_violations']} training violations, e.g. "
            f"{s['violations'][0]}",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
