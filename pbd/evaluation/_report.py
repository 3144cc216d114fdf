"""The per-task report of the learning pipeline (``results/<task>/report.md``).

It answers what a reader of thesis §4.2 and §5 asks first: which demonstrations were used and
which rejected (and why, §4.2.1), where the segmentation points lie (Fig. 4.6/4.7), how many
constraints of which type and segment label the preliminary model holds (compared with the
counts the thesis reports: pour-in ≈ 170, pressing a key ≈ 360, lifting a spoon ≈ 140; Table 5.7,
§5.5.2), and what the learned regions look like in the scene (Fig. 4.13).
"""

from __future__ import annotations

import os
import tempfile
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pbd.graph import StrategyGraph
from pbd.io import DerivedStreams
from pbd.regions import from_dict as region_from_dict
from pbd.spatial import transform_points

# Preliminary-model constraint counts reported in the thesis (Table 5.7 "initial", §5.5.2).
THESIS_CONSTRAINT_COUNTS: Mapping[str, int] = {
    "bottle_in_fridge": 5,
    "pour_in": 174,
    "bottle_in_crate": 15,
    "press_key": 362,
    "cup_on_saucer": 26,
    "bottle_opening": 16,
    "lift_chair": 12,
    "lift_spoon": 140,
}


@dataclass(frozen=True)
class TaskReport:
    """What :func:`write_task_report` wrote.

    Attributes
    ----------
    markdown : Path
    figures : tuple of Path
    counts : dict of str to int
        Active constraints by type.
    """

    markdown: Path
    figures: tuple[Path, ...]
    counts: dict[str, int] = field(default_factory=dict)


def constraint_counts(graph: StrategyGraph, active_only: bool = True) -> dict[str, Counter]:
    """Constraint counts of a model.

    Returns
    -------
    dict
        ``"type"``: by constraint type; ``"element"``: by node/arc id; ``"frame"``: by the
        constrained frame e1.
    """
    by_type: Counter = Counter()
    by_element: Counter = Counter()
    by_frame: Counter = Counter()
    elements = [(n.id, n.constraints) for n in graph.nodes] + [
        (a.id, a.constraints) for a in graph.arcs
    ]
    for eid, cons in elements:
        for c in cons:
            if active_only and not c.active:
                continue
            t = c.to_dict()["type"]
            by_type[t] += 1
            by_element[eid] += 1
            by_frame[c.frames[0]] += 1
    return {"type": by_type, "element": by_element, "frame": by_frame}


def _atomic_savefig(fig: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _speed(times: np.ndarray, positions: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.gradient(positions, times, axis=0), axis=1)


def plot_segmentation(
    demos: Mapping[str, DerivedStreams], segmentation: Any, out_png: str | os.PathLike[str]
) -> Path:
    """Wrist speed over time per demonstration with the detected pauses shaded (Fig. 4.6).

    Parameters
    ----------
    demos : mapping of demo id to DerivedStreams
    segmentation : pbd.learning.SegmentationResult
    out_png : path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    segs = {d.demo_id: d for d in segmentation.demos}
    ids = [i for i in demos if i in segs]
    fig, axes = plt.subplots(len(ids), 1, figsize=(9, 1.6 * len(ids) + 0.6), squeeze=False)
    for ax, demo_id in zip(axes[:, 0], ids, strict=True):
        s = demos[demo_id].synced
        for side, stream in sorted(s.wrists.items()):
            ax.plot(s.times, _speed(s.times, stream.positions), lw=0.8, label=f"{side} wrist")
        d = segs[demo_id]
        for p in d.points:
            ax.axvspan(p.t_min, p.t_max, color="tab:green" if d.accepted else "tab:red", alpha=0.3)
        status = "accepted" if d.accepted else f"rejected: {d.reason}"
        ax.set_title(f"{demo_id} ({status})", fontsize=8, loc="left")
        ax.set_ylabel("m/s", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle("Wrist speed and segmentation points (shaded)", fontsize=10)
    path = Path(out_png)
    _atomic_savefig(fig, path)
    plt.close(fig)
    return path


def plot_regions(
    graph: StrategyGraph,
    frame_poses: Mapping[str, np.ndarray],
    out_png: str | os.PathLike[str],
    *,
    object_points: Mapping[str, np.ndarray] | None = None,
    max_per_node: int = 12,
    n_samples: int = 300,
    seed: int = 0,
) -> Path:
    """Learned position regions of every node, drawn in the world of one demonstration (Fig. 4.13).

    Each panel is one node; each active position constraint is shown as samples of its region
    mapped into the world through its reference frame e23 (position of e2, orientation of e3)
    at that node's time in the demonstration.

    Parameters
    ----------
    graph : StrategyGraph
    frame_poses : mapping of (node id, frame id) joined as ``"<node>|<frame>"`` to (4, 4)
        World pose of each reference frame at the node.
    object_points : mapping of object id to (k, 3), optional
        Points of the objects (e.g. mesh vertices in the world) for context.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(seed)
    nodes = list(graph.nodes)
    cols = min(3, max(1, len(nodes)))
    rows = int(np.ceil(len(nodes) / cols))
    fig = plt.figure(figsize=(4.2 * cols, 3.8 * rows))
    cmap = plt.get_cmap("tab20")
    for k, node in enumerate(nodes):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        for pts in (object_points or {}).values():
            ax.scatter(*pts.T, s=0.3, c="0.6", alpha=0.4)
        shown = 0
        for c in node.constraints:
            if not c.active or c.to_dict()["type"] != "position" or shown >= max_per_node:
                continue
            e2, e3 = c.frames[1], c.frames[2]
            T2 = frame_poses.get(f"{node.id}|{e2}")
            T3 = frame_poses.get(f"{node.id}|{e3}")
            if T2 is None or T3 is None:
                continue
            T = np.eye(4)
            T[:3, :3] = T3[:3, :3]
            T[:3, 3] = T2[:3, 3]
            region = region_from_dict(c.region.to_dict())
            try:
                local = region.sample(n_samples, rng)
            except Exception:  # noqa: BLE001 - a degenerate region is skipped in a picture
                continue
            world = transform_points(T, local)
            ax.scatter(*world.T, s=1.5, color=cmap(shown % 20), alpha=0.5, label=c.frames[0])
            shown += 1
        ax.set_title(f"{node.id}: {shown} position regions", fontsize=8)
        ax.tick_params(labelsize=6)
        ax.set_xlabel("x", fontsize=7)
        ax.set_ylabel("y", fontsize=7)
        ax.set_zlabel("z", fontsize=7)
    fig.suptitle("Learned position regions in the first accepted demonstration's scene")
    path = Path(out_png)
    _atomic_savefig(fig, path)
    plt.close(fig)
    return path


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return "\n".join(lines)


def plan_section(
    summary: Mapping[str, Any],
    frames: Sequence[str | os.PathLike[str]] = (),
    relative_to: str | os.PathLike[str] = ".",
    plan_mcap: str | None = None,
) -> str:
    """Markdown for a plan summary (``results/<task>/plan/summary.yaml``) and its key frames.

    Parameters
    ----------
    summary : mapping
        The plan stage's summary (:func:`pbd.planning.plan_to_file`).
    frames : sequence of path
        Key-frame PNGs (``pbd render-plan``), embedded relative to ``relative_to``.
    plan_mcap : str, optional
        Shown as the file to open in Foxglove.
    """
    s = summary
    path = s.get("path_check") or {}
    replay = s.get("replay") or {}
    verdict = "**solved**" if s.get("success") else f"**failed** ({s.get('reason')})"
    rows = [
        ["result", verdict],
        ["robot / scene / seed", f"{s.get('robot')} / {s.get('scene')} / {s.get('seed')}"],
        ["planning time (s)", f"{s.get('planning_time')} (limit {s.get('time_limit')})"],
        ["subgoals reached", f"{s.get('progress', 0)} of {len(s.get('order', [])) - 1}"],
        [
            "path re-check (1 cm / 1°)",
            f"{'ok' if path.get('ok') else 'violations: ' + ', '.join(path.get('violated', []))}, "
            f"{path.get('collisions', 0)} collisions",
        ],
        [
            "physics replay",
            (
                f"{'ok' if replay.get('success') else 'failed: ' + str(replay.get('reason'))}"
                if replay
                else "skipped"
            ),
        ],
        ["constraints deferred to relax (§4.3)", (s.get("deferred") or {}).get("count", 0)],
    ]
    if s.get("failed_node"):
        rows.insert(3, ["failed at node", s["failed_node"]])
    parts = ["## Plan", ""]
    parts += [
        "The preliminary model planned for the task's robot in a fresh sample of the "
        "demonstrated scene distribution (§3.4, DESIGN §6).",
        "",
        _table(["", ""], rows),
        "",
    ]
    if plan_mcap:
        parts += [f"Plan MCAP (open in Foxglove): `{plan_mcap}`", ""]
    for f in frames:
        rel = os.path.relpath(f, relative_to)
        parts += [f"![{Path(f).stem}]({rel})", ""]
    return "\n".join(parts)


def write_task_report(
    task: str,
    out_md: str | os.PathLike[str],
    *,
    segmentation: Any,
    graph: StrategyGraph,
    model_path: str,
    deduce_summary: Mapping[str, Any] | None = None,
    figures: Sequence[str | os.PathLike[str]] = (),
    extra_sections: Sequence[str] = (),
) -> TaskReport:
    """Write ``report.md`` (atomically) from the segmentation and the preliminary model.

    Parameters
    ----------
    task : str
    out_md : path
    segmentation : pbd.learning.SegmentationResult
    graph : StrategyGraph
    model_path : str
        Shown in the report (relative to the workflow directory).
    deduce_summary : mapping, optional
        The deduce stage's summary (``counts_by_label``, ``labels``, ``notes``).
    figures : sequence of path
        PNGs to embed (paths relative to the report's directory are written as given).
    extra_sections : sequence of str
        Markdown appended at the end (e.g. the planning section).
    """
    out = Path(out_md)
    counts = constraint_counts(graph)
    total = sum(counts["type"].values())
    accepted = [d for d in segmentation.demos if d.accepted]
    rejected = [d for d in segmentation.demos if not d.accepted]

    parts = [f"# Task `{task}`: learning report", ""]
    parts += [
        f"Model: `{model_path}` ({len(graph.nodes)} nodes, {len(graph.arcs)} arcs, "
        f"{total} active constraints).",
        "",
        "## Demonstrations",
        "",
        f"{len(accepted)} used, {len(rejected)} rejected; reference `{segmentation.reference}`.",
        "",
    ]
    rows = [
        [d.demo_id, "yes" if d.accepted else "no", len(d.pauses), d.reason or ""]
        for d in segmentation.demos
    ]
    parts += [_table(["demo", "used", "pauses", "reason"], rows), ""]

    parts += ["## Segments", ""]
    ref = next((d for d in segmentation.demos if d.demo_id == segmentation.reference), None)
    if accepted and ref is not None:
        rows = []
        for i, p in enumerate(ref.points):
            t = np.array([d.points[i].t_avg for d in accepted])
            lo = np.array([d.points[i].t_min for d in accepted])
            hi = np.array([d.points[i].t_max for d in accepted])
            rows.append(
                [i, p.kind, f"{t.mean():.2f} ± {t.std():.2f}", f"{lo.min():.2f}", f"{hi.max():.2f}"]
            )
        parts += [_table(["point", "kind", "t_avg (s)", "t_min (s)", "t_max (s)"], rows), ""]

    parts += ["## Constraints of the preliminary model", ""]
    rows = [[k, v] for k, v in sorted(counts["type"].items())] + [["**total**", total]]
    parts += [_table(["type", "active"], rows), ""]
    if deduce_summary and deduce_summary.get("counts_by_label"):
        rows = sorted(deduce_summary["counts_by_label"].items())
        parts += ["By segment label (Fig. 4.10):", "", _table(["labels", "constraints"], rows), ""]
    rows = [[e, v] for e, v in counts["element"].items()]
    parts += ["By node and arc:", "", _table(["element", "active"], rows), ""]
    thesis = THESIS_CONSTRAINT_COUNTS.get(task)
    parts += [
        "Compared with the thesis (preliminary model, Table 5.7 / §5.5.2):",
        "",
        _table(
            ["", "constraints"],
            [["thesis", thesis if thesis is not None else "not reported"], ["pbd", total]],
        ),
        "",
    ]
    if deduce_summary:
        removed = deduce_summary.get("removed") or {}
        if removed:
            parts += [
                f"Candidates removed before fitting: {removed.get('trivial', 0)} with all "
                f"frames on one rigid body (always obeyed), {removed.get('equivalent', 0)} "
                "equivalent to a kept one (same values on every training step up to a constant "
                "offset: frames of one body with the same axes).",
                "",
            ]
        if deduce_summary.get("training_violations") is not None:
            n_bad = int(deduce_summary["training_violations"])
            demos = len(deduce_summary.get("demos", []))
            parts += [
                f"Training re-check: every learned constraint re-evaluated on every training "
                f"demonstration's window ({demos} demos): **{n_bad} violations**.",
                "",
            ]
            parts += [f"- {v}" for v in deduce_summary.get("violations", [])[:10]]
            if deduce_summary.get("violations"):
                parts += [""]
    if deduce_summary and deduce_summary.get("notes"):
        parts += ["Notes from deduction:", ""]
        parts += [f"- {n}" for n in deduce_summary["notes"]] + [""]

    if figures:
        parts += ["## Pictures", ""]
        for f in figures:
            rel = os.path.relpath(f, out.parent)
            parts += [f"![{Path(f).stem}]({rel})", ""]
    parts += list(extra_sections)

    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, suffix=".md")
    with os.fdopen(fd, "w") as fh:
        fh.write("\n".join(parts).rstrip() + "\n")
    os.replace(tmp, out)
    return TaskReport(out, tuple(Path(f) for f in figures), dict(counts["type"]))
