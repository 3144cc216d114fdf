"""Stage ``report``: the per-task learning report ``results/<task>/report.md`` (DESIGN §5).

Reads the segmentation, the preliminary model, the deduce summary, the plan summary and the derived
demonstrations; writes the Markdown report with a segmentation plot (thesis Fig. 4.6) and the
learned position regions drawn in the first accepted demonstration's scene (Fig. 4.13).
``run()`` is pure (files in, files out); ``python -m stages.report`` exposes it.

Command line::

    python -m stages.report --task pour_in --segmentation seg.yaml --model preliminary.yaml \\
        [--summary summary.yaml] [--plan-summary plan/summary.yaml --plan-frames plan/frames] \\
        --out results/pour_in/report.md DERIVED.mcap...

With a plan summary the report ends with the plan (result, time, path re-check, physics replay,
the MCAP to open in Foxglove, key frames).

Errors print one line ``report: file: place: message`` and exit 1.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pbd._errors import PbdError
from pbd.evaluation import plan_section, plot_regions, plot_segmentation, write_task_report
from pbd.graph import load_graph
from pbd.io import read_derived
from pbd.learning import build_demo_world, demo_scene, load_segmentation, object_shapes
from pbd.spatial import transform_points


def _frame_poses_at_nodes(
    graph: Any, derived: Any, demo_id: str, seg: Any, sides
) -> tuple[dict, dict]:
    """World poses ``"<node>|<frame>"`` -> (4, 4) of every e2/e3 of the model in one demo, and
    points on every scene object at the demo's start (for context in the picture)."""
    world = build_demo_world(derived, demo_id=demo_id, scene=demo_scene(derived), sides=sides)
    objects: dict[str, np.ndarray] = {}
    rng = np.random.default_rng(0)
    for inst in world.scene.names:
        T = world.state.frame_poses(inst)[0]
        pts = [
            transform_points(T, sh.to_trimesh().sample(150, seed=rng))
            for sh in object_shapes(world.scene, inst)
        ]
        if pts:
            objects[inst] = np.vstack(pts)
    points = next(d for d in seg.demos if d.demo_id == demo_id).points
    order = graph.topological_order()
    node_time = {nid: points[min(i, len(points) - 1)].t_avg for i, nid in enumerate(order)}
    out: dict[str, np.ndarray] = {}
    for node in graph.nodes:
        k = world.step_at(node_time[node.id])
        for c in node.constraints:
            for f in c.frames[1:]:
                key = f"{node.id}|{f}"
                if key in out:
                    continue
                if f.startswith("start@"):
                    start_node, frame = f[len("start@") :].split("/", 1)
                    ks = world.step_at(node_time.get(start_node, node_time[node.id]))
                    try:
                        out[key] = world.state.frame_poses(frame)[ks]
                    except PbdError:
                        pass
                    continue
                try:
                    out[key] = world.state.frame_poses(f)[k]
                except PbdError:
                    pass
    return out, objects


def run(
    task: str,
    derived_paths: Sequence[str | os.PathLike[str]],
    segmentation_yaml: str | os.PathLike[str],
    model_yaml: str | os.PathLike[str],
    out_md: str | os.PathLike[str],
    *,
    summary_yaml: str | os.PathLike[str] | None = None,
    sides: Sequence[str] = ("left", "right"),
    plan_summary: str | os.PathLike[str] | None = None,
    plan_frames: str | os.PathLike[str] | None = None,
) -> Path:
    """Write the report and its figures (next to it, ``<out dir>/figures/``).

    With ``plan_summary`` (the plan stage's ``summary.yaml``) the report gets a plan section
    with the key-frame PNGs found in ``plan_frames``.
    """
    out = Path(out_md)
    seg = load_segmentation(segmentation_yaml)
    graph = load_graph(model_yaml)
    summary = None
    if summary_yaml and Path(summary_yaml).exists():
        summary = yaml.safe_load(Path(summary_yaml).read_text())
    demos = {Path(p).stem: read_derived(p) for p in derived_paths}
    figdir = out.parent / "figures"
    figures = [plot_segmentation(demos, seg, figdir / "segmentation.png")]
    accepted = [d.demo_id for d in seg.demos if d.accepted and d.demo_id in demos]
    if accepted:
        d0 = accepted[0]
        present = tuple(s for s in sides if s in demos[d0].synced.wrists)
        poses, objects = _frame_poses_at_nodes(graph, demos[d0], d0, seg, present)
        figures.append(plot_regions(graph, poses, figdir / "regions.png", object_points=objects))
    extra = []
    if plan_summary and Path(plan_summary).exists():
        ps = yaml.safe_load(Path(plan_summary).read_text())
        frames = sorted(Path(plan_frames).glob("*.png")) if plan_frames else []
        extra.append(plan_section(ps, frames, out.parent, plan_mcap=ps.get("out")))
    return write_task_report(
        task,
        out,
        segmentation=seg,
        graph=graph,
        model_path=str(model_yaml),
        deduce_summary=summary,
        figures=figures,
        extra_sections=extra,
    ).markdown


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m stages.report", description=__doc__.split("\n")[0])
    ap.add_argument("derived", nargs="+", help="derived demonstration MCAPs")
    ap.add_argument("--task", required=True)
    ap.add_argument("--segmentation", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--summary")
    ap.add_argument("--plan-summary", help="the plan stage's summary.yaml")
    ap.add_argument("--plan-frames", help="directory of the plan's key-frame PNGs")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    try:
        path = run(
            args.task,
            args.derived,
            args.segmentation,
            args.model,
            args.out,
            summary_yaml=args.summary,
            plan_summary=args.plan_summary,
            plan_frames=args.plan_frames,
        )
    except PbdError as exc:
        print(f"report: {exc}", file=sys.stderr)
        return 1
    print(f"report: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
