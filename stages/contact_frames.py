"""Stage ``contact_frames``: derived MCAPs + ``segmentation.yaml`` -> ``contact_frames.yaml``
(DESIGN §5; thesis §4.2.2, §3.3.2).

``run()`` is pure; the work is :func:`pbd.learning.learn_contact_frames`. Demo ids are the file
stems, as in :mod:`stages.segment`. The touched bodies' meshes (for the local features) and the
poses of untracked bodies come from the ``scene.yaml`` attachment of the reference recording
and the object database; without one, frames are still made for tracked bodies, without mesh
features.

Command line:
``python -m stages.contact_frames IN.mcap... --segmentation segmentation.yaml --out OUT.yaml``.
Errors print one line ``contact_frames: file: place: message`` and exit 1.
"""

from __future__ import annotations

import argparse
import hashlib
import logging
import os
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import trimesh

import pbd
from pbd._errors import PbdError
from pbd.io import DerivedStreams
from pbd.learning import (
    ContactFrameSet,
    learn_contact_frames,
    load_segmentation,
    save_contact_frames,
)
from pbd.world import load_objects, load_scene
from stages.segment import read_demos

log = logging.getLogger("stages.contact_frames")


def _sha256(path: str | os.PathLike[str]) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def scene_geometry(
    demo: DerivedStreams, file: str
) -> tuple[dict[str, trimesh.Trimesh], dict[str, np.ndarray]]:
    """Meshes (object frame, scene joint values ignored) and scene poses of the instances of
    the ``scene.yaml`` attachment; empty when there is none."""
    data = demo.synced.attachments.get("scene.yaml")
    if data is None:
        return {}, {}
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "scene.yaml"
        p.write_bytes(data)
        try:
            scene = load_scene(p, database=load_objects())
        except PbdError as exc:
            where = f"attachment scene.yaml{': ' + exc.where if exc.where else ''}"
            raise PbdError(exc.message, file=file, where=where) from exc
    meshes = {n: m.mesh() for n, m in scene.models.items() if m.shapes}
    return meshes, dict(scene.object_poses())


def run(
    derived_paths: Sequence[str | os.PathLike[str]],
    segmentation_yaml: str | os.PathLike[str],
    out_yaml: str | os.PathLike[str],
    support: float = 0.95,
    bandwidth: float = 0.003,
) -> ContactFrameSet:
    """Contact frames of the accepted demonstrations; writes ``out_yaml``.

    Raises
    ------
    PbdError
        No inputs, unreadable inputs, a segmentation that does not list the inputs.
    """
    seg = load_segmentation(segmentation_yaml)
    demos, ids = read_demos(derived_paths)
    known = {d.demo_id for d in seg.demos}
    for i, f in zip(ids, derived_paths, strict=True):
        if i not in known:
            raise PbdError(f"demonstration {i!r} is not in {segmentation_yaml}", file=str(f))
    accepted = {d.demo_id for d in seg.accepted}
    if not accepted & set(ids):
        raise PbdError("no accepted demonstration among the inputs", file=str(segmentation_yaml))
    ref = ids.index(seg.reference) if seg.reference in ids else 0
    meshes, poses = scene_geometry(demos[ref], str(derived_paths[ref]))
    frames = learn_contact_frames(
        demos,
        seg,
        ids=ids,
        support=support,
        bandwidth=bandwidth,
        meshes=meshes,
        static_poses=poses,
    )
    for s in frames.skipped:
        log.warning("skipped %s", s)
    seg_info = {
        "path": str(segmentation_yaml),
        "sha256": _sha256(segmentation_yaml),
        "reference": seg.reference,
        "n_points": len(seg.demo(seg.reference).points),
    }
    provenance = {
        "stage": "contact_frames",
        "inputs": [{"path": str(f), "sha256": _sha256(f)} for f in derived_paths],
        "code": pbd.__version__,
    }
    save_contact_frames(frames, out_yaml, seg_info, provenance)
    return frames


def main(argv: list[str] | None = None) -> int:
    """``python -m stages.contact_frames IN.mcap... --segmentation S.yaml --out OUT.yaml``."""
    ap = argparse.ArgumentParser(
        prog="python -m stages.contact_frames", description=__doc__.split("\n")[0]
    )
    ap.add_argument("inputs", nargs="*", metavar="IN.mcap")
    ap.add_argument("--segmentation", required=True, metavar="segmentation.yaml")
    ap.add_argument("--out", required=True, metavar="contact_frames.yaml")
    ap.add_argument("--support", type=float, default=0.95)
    ap.add_argument("--bandwidth", type=float, default=0.003, help="mode kernel width, m")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        res = run(args.inputs, args.segmentation, args.out, args.support, args.bandwidth)
    except PbdError as exc:
        print(f"contact_frames: {exc}", file=sys.stderr)
        return 1
    print(f"contact_frames: {len(res.frames)} frames -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
