"""Vertex-bounded hull simplification (``ConvexHull.simplified``) on a learned model.

Usage::

    python benchmarks/hull_simplify.py [--model models/pour_in/preliminary.yaml] [--task pour_in]
        [--max-vertices 16 24 32 48 64] [--tol 0.001] [--shift 16 24 32] [--reps 300]
        [--out benchmarks/out/hull_simplify.csv]
        [--hulls-out benchmarks/out/hull_simplify_hulls.csv]

Every setting (``exact``, each ``max_vertices`` and each ``tol`` of ``method="dilate"``, each
``--shift`` ``max_vertices`` of ``method="shift"``) replaces each ConvexHull region of the model
by ``region.simplified(...)``: ``conv(V')`` dilated by the region's margin plus ``delta``, or
the facets of ``conv(V')`` shifted out to support the vertices. That is the region the deduce
stage learns with ``fit_options.convex_hull`` set so (the simplification commutes with the
noise enlargement, which only adds to the margin), without re-running deduce.

Summary rows (``--out``), one per setting: hulls (full-rank 3-D ones simplified), total
vertices and facets, largest facet count, the facets of the largest arc set's hulls, the
volume and surface ratios new / exact (median, p90, max), the margin growth ``delta`` (m or
rad; median, max; ~0 for ``shift``),
simplification seconds, the model's YAML size, and the check time of one configuration against
the largest arc set (``satisfied`` and ``distances``, median µs, FK included), compiled as
``benchmarks/planning.py``'s ``bench_model_check`` does. The settings' checks are timed
interleaved (one configuration through every setting, then the next), so a loaded machine
slows them alike. Per-hull rows go to ``--hulls-out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _csvout import write_csv  # noqa: E402

from pbd.constraints import (  # noqa: E402
    ConfigurationConstraint,
    ConstraintSet,
    DirectionConstraint,
    OrientationConstraint,
    PositionConstraint,
)
from pbd.graph import StrategyGraph, load_graph  # noqa: E402
from pbd.graph._io import dump_document, graph_to_document  # noqa: E402
from pbd.planning import CompiledConstraints, FrameResolver, map_to_robot  # noqa: E402
from pbd.regions import ConvexHull  # noqa: E402
from pbd.tasks import load_task  # noqa: E402
from pbd.world import load_robot, load_scene, scene_path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIELDS = [
    "setting",
    "hulls",
    "simplified",
    "vertices",
    "facets",
    "max_facets",
    "arc",
    "arc_constraints",
    "arc_facets",
    "volume_ratio_median",
    "volume_ratio_p90",
    "volume_ratio_max",
    "area_ratio_median",
    "area_ratio_max",
    "delta_median",
    "delta_max",
    "simplify_s",
    "model_bytes",
    "check_us",
    "distances_us",
]
HULL_FIELDS = [
    "setting",
    "arc",
    "constraint",
    "vertices_before",
    "vertices_after",
    "facets_before",
    "facets_after",
    "margin",
    "delta",
    "volume_ratio",
    "area_ratio",
    "seconds",
]
_KINDS = (PositionConstraint, OrientationConstraint, DirectionConstraint, ConfigurationConstraint)


def _facets(h: ConvexHull) -> int:
    return int(h._eq.shape[0]) if h.rank >= 2 else 0


def simplify_graph(
    graph: StrategyGraph, setting: str, opts: dict
) -> tuple[StrategyGraph, list[dict], float]:
    """``graph`` with every ConvexHull region simplified by ``opts``, per-hull rows, seconds."""
    rows: list[dict] = []
    total = 0.0

    def conv(owner: str, cs: tuple) -> tuple:
        nonlocal total
        out = []
        for c in cs:
            h = c.region
            if isinstance(h, ConvexHull):
                t0 = time.perf_counter()
                s = h.simplified(**opts) if opts else h
                dt = time.perf_counter() - t0
                total += dt
                if h.dim == 3 and h.rank == 3:
                    rows.append(
                        {
                            "setting": setting,
                            "arc": owner,
                            "constraint": c.id,
                            "vertices_before": len(h.points),
                            "vertices_after": len(s.points),
                            "facets_before": _facets(h),
                            "facets_after": _facets(s),
                            "margin": h.margin,
                            "delta": s.margin - h.margin,
                            "volume_ratio": s.volume() / h.volume(),
                            "area_ratio": s.surface_area() / h.surface_area(),
                            "seconds": round(dt, 4),
                        }
                    )
                c = dataclasses.replace(c, region=s)
            out.append(c)
        return tuple(out)

    nodes = tuple(
        dataclasses.replace(n, constraints=conv(n.id, n.constraints)) for n in graph.nodes
    )
    arcs = tuple(dataclasses.replace(a, constraints=conv(a.id, a.constraints)) for a in graph.arcs)
    return dataclasses.replace(graph, nodes=nodes, arcs=arcs), rows, total


def _usable(c) -> bool:  # noqa: ANN001
    return (
        c.active
        and isinstance(c, _KINDS)
        and not any(f.startswith("start@") for f in getattr(c, "frames", ()))
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", type=Path, default=ROOT / "models/pour_in/preliminary.yaml")
    ap.add_argument("--task", default="pour_in")
    ap.add_argument("--max-vertices", type=int, nargs="*", default=[16, 24, 32, 48, 64])
    ap.add_argument("--tol", type=float, nargs="*", default=[0.001])
    ap.add_argument("--shift", type=int, nargs="*", default=[16, 24, 32], help="max_vertices")
    ap.add_argument("--reps", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/out/hull_simplify.csv")
    ap.add_argument(
        "--hulls-out", type=Path, default=ROOT / "benchmarks/out/hull_simplify_hulls.csv"
    )
    args = ap.parse_args()
    settings = [("exact", {})]
    settings += [(f"max_vertices={m}", {"max_vertices": m}) for m in args.max_vertices]
    settings += [(f"tol={t:g}", {"tol": t}) for t in args.tol]
    settings += [
        (f"shift:max_vertices={m}", {"max_vertices": m, "method": "shift"}) for m in args.shift
    ]

    graph = load_graph(args.model)
    spec = load_task(ROOT / "workflows/tasks" / f"{args.task}.yaml")
    robot = load_robot(spec.robot)
    scene = load_scene(scene_path(spec.scene_of("initial")))
    resolver = FrameResolver(
        robot.kinematics(), scene.frame_tree(), T_w_root=scene.robot.T_world_base
    )
    rng = np.random.default_rng(args.seed)
    Q = rng.uniform(robot.lower, robot.upper, size=(args.reps, robot.dof))

    summary, hull_rows, checks = [], [], []
    for name, opts in settings:
        g, rows, secs = simplify_graph(graph, name, opts)
        mapped = map_to_robot(g, robot).graph
        arcs = [(a.id, [c for c in a.constraints if _usable(c)]) for a in mapped.arcs]
        arc_id, cs = max(arcs, key=lambda x: len(x[1]))
        cc = CompiledConstraints(ConstraintSet(tuple(cs)), resolver, robot.joint_names)
        checks.append(cc)
        vr = np.array([r["volume_ratio"] for r in rows])
        ar = np.array([r["area_ratio"] for r in rows])
        dl = np.array([r["delta"] for r in rows])
        hulls = [
            c.region for a in g.arcs for c in a.constraints if isinstance(c.region, ConvexHull)
        ]
        hulls += [
            c.region for n in g.nodes for c in n.constraints if isinstance(c.region, ConvexHull)
        ]
        summary.append(
            {
                "setting": name,
                "hulls": len(hulls),
                "simplified": int(sum(r["vertices_after"] < r["vertices_before"] for r in rows)),
                "vertices": sum(len(h.points) for h in hulls),
                "facets": sum(_facets(h) for h in hulls),
                "max_facets": max(_facets(h) for h in hulls),
                "arc": arc_id,
                "arc_constraints": len(cs),
                "arc_facets": sum(
                    _facets(c.region) for c in cs if isinstance(c.region, ConvexHull)
                ),
                "volume_ratio_median": round(float(np.median(vr)), 4),
                "volume_ratio_p90": round(float(np.percentile(vr, 90)), 4),
                "volume_ratio_max": round(float(vr.max()), 4),
                "area_ratio_median": round(float(np.median(ar)), 4),
                "area_ratio_max": round(float(ar.max()), 4),
                "delta_median": float(np.median(dl)),
                "delta_max": float(dl.max()),
                "simplify_s": round(secs, 2),
                "model_bytes": len(dump_document(graph_to_document(g)).encode()),
            }
        )
        hull_rows += rows
        print({k: summary[-1][k] for k in FIELDS[:-2]}, flush=True)

    # interleaved timing: one configuration through every setting, then the next
    sat = np.empty((len(checks), Q.shape[0]))
    dist = np.empty_like(sat)
    for cc in checks:  # warm-up
        cc.satisfied(Q[:1])
        cc.distances(Q[:1])
    for i, q in enumerate(Q):
        for j, cc in enumerate(checks):
            t0 = time.perf_counter()
            cc.satisfied(q[None])
            t1 = time.perf_counter()
            cc.distances(q[None])
            t2 = time.perf_counter()
            sat[j, i], dist[j, i] = (t1 - t0) * 1e6, (t2 - t1) * 1e6
    for j, row in enumerate(summary):
        row["check_us"] = round(float(np.median(sat[j])), 1)
        row["distances_us"] = round(float(np.median(dist[j])), 1)
        print(row["setting"], row["arc_facets"], row["check_us"], row["distances_us"], flush=True)
    write_csv(args.out, summary, FIELDS)
    write_csv(args.hulls_out, hull_rows, HULL_FIELDS)


if __name__ == "__main__":
    main()
