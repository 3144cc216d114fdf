"""Contact coordinate frames from the contacts measured during a segment (thesis §4.2.2, §3.3.2).

For every segment of the accepted demonstrations and every contact pair ``(o1, o2)`` recorded by
ingest (DESIGN §4.2: ``o1`` a hand link or tracked object, ``o2`` the object it touches):

1. **Support**: the number of clock steps with a contact of the pair inside the segment
   ``[t_min of point k, t_max of point k + 1]`` (§4.2.2), pooled over the accepted
   demonstrations, must be at least ``support`` (95 %) of the segment's steps. The 5 % slack
   absorbs the proximity query's flicker at the Δx threshold.
2. **Points**: the contact points ``p2`` and normals ``n2`` are expressed in the frame of ``o2``
   (its tracked pose at that step, else its static scene pose).
3. **Position**: the statistical mode of the points — the densest contact point under a
   Gaussian kernel of width ``bandwidth``, refined by mean-shift iterations.
4. **Orientation**: z is ``n2`` at the mode (the kernel-weighted mean normal around it); x is
   the first principal component of the points projected onto the plane normal to z; y = z × x.
   Sign convention: x's largest-magnitude component is positive. A patch without a dominant
   direction (the two in-plane variances within 5 % of each other) takes the projection of the
   ``o2`` x axis (y axis when x is nearly parallel to z) instead, so the frame stays
   deterministic.
5. **Local features** for mapping the frame to another object (§3.3.2), when the mesh of
   ``o2`` is known: the closest face of the mesh to the frame origin, its three vertices, the
   face frame (origin at the closest point, z the face normal, x towards the face's first
   vertex) and the fixed transform from that face frame to the contact frame; plus the surface
   distance of the origin and its coordinates normalised to the mesh's bounding box. The thesis
   maps the face vertices with a blended intrinsic map; DESIGN §5 allows a non-rigid
   registration after bounding-box alignment instead, so the bounding-box coordinates are kept
   too. Without a mesh only the patch statistics are stored.

Frame ids are ``contact/<o1>@<o2>/s<k>`` with ``k`` the 0-based segment index (segment ``k``
runs from segmentation point ``k`` to ``k + 1``); a ``/`` inside a body name becomes ``.`` so
that the id splits unambiguously.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.io import DerivedStreams
from pbd.learning._segment import SegmentationResult
from pbd.spatial import (
    invert_transform,
    pose_from_transform,
    transform_from_pq,
)

__all__ = [
    "ContactFrame",
    "ContactFrameSet",
    "contact_frame_id",
    "frame_from_contact_points",
    "learn_contact_frames",
]

#: In-plane variance ratio below which a patch has no dominant direction (see step 4).
_ISOTROPIC = 0.95


def contact_frame_id(o1: str, o2: str, segment: int) -> str:
    """``contact/<o1>@<o2>/s<k>`` (``/`` in body names replaced by ``.``)."""
    return f"contact/{o1.replace('/', '.')}@{o2.replace('/', '.')}/s{segment}"


def _unit(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return v / np.linalg.norm(v)


def _sign_fix(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return x if x[np.argmax(np.abs(x))] >= 0 else -x


def frame_from_contact_points(
    points: ArrayLike,
    normals: ArrayLike,
    bandwidth: float = 0.003,
    max_candidates: int = 400,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Contact frame of a set of contact points (§4.2.2, steps 3–4 of the module docstring).

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Contact points in the frame of the touched body, m.
    normals : array_like, shape (n, 3)
        Outward unit normals of the touched body at the points.
    bandwidth : float
        Gaussian kernel width of the mode estimate, m.
    max_candidates : int
        Number of points (evenly spaced in input order) at which the density is evaluated
        before the mean-shift refinement.

    Returns
    -------
    T : ndarray, shape (4, 4)
        Pose of the contact frame in the touched body's frame.
    spread : ndarray, shape (2,)
        Standard deviation of the points along x and y, m.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    nrm = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    if p.shape[0] == 0 or nrm.shape != p.shape:
        raise ValueError(f"points and normals must be (n, 3), n > 0; got {p.shape}, {nrm.shape}")
    inv2h2 = 0.5 / bandwidth**2
    cand = p[np.unique(np.linspace(0, len(p) - 1, min(max_candidates, len(p))).astype(int))]
    d2 = np.sum((cand[:, None, :] - p[None, :, :]) ** 2, axis=2)
    mode = cand[np.argmax(np.exp(-d2 * inv2h2).sum(axis=1))]
    for _ in range(100):  # mean shift from the densest candidate
        w = np.exp(-np.sum((p - mode) ** 2, axis=1) * inv2h2)
        new = w @ p / w.sum()
        done = np.linalg.norm(new - mode) < 1e-4 * bandwidth
        mode = new
        if done:
            break
    w = np.exp(-np.sum((p - mode) ** 2, axis=1) * inv2h2)
    z = _unit(w @ nrm) if np.linalg.norm(w @ nrm) > 1e-12 else _unit(nrm.mean(axis=0))
    proj = np.eye(3) - np.outer(z, z)
    c = proj @ np.cov(p.T, bias=True).reshape(3, 3) @ proj if len(p) > 1 else np.zeros((3, 3))
    vals, vecs = np.linalg.eigh(c)
    if vals[2] > 1e-12 and vals[1] < _ISOTROPIC * vals[2]:
        x = vecs[:, 2]
    else:
        axis = np.eye(3)[0] if abs(z[0]) < 0.9 else np.eye(3)[1]
        x = proj @ axis
    x = _sign_fix(_unit(proj @ x))
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = mode
    q = (p - p.mean(axis=0)) @ np.column_stack([x, y])
    return T, q.std(axis=0)


def _local_features(mesh: trimesh.Trimesh, T: NDArray[np.float64]) -> dict[str, Any]:
    """§3.3.2 local features of frame ``T`` (in the mesh frame) on ``mesh``."""
    origin = T[:3, 3]
    closest, dist, tri = trimesh.proximity.closest_point(mesh, origin[None])
    face = mesh.vertices[mesh.faces[int(tri[0])]]
    nf = np.asarray(mesh.face_normals[int(tri[0])], dtype=np.float64)
    c = closest[0]
    toward = next((v - c for v in face if np.linalg.norm(v - c) > 1e-9), face[1] - face[0])
    xf = toward - nf * (toward @ nf)
    T_face = np.eye(4)
    xf = _unit(xf)
    T_face[:3, :3] = np.column_stack([xf, np.cross(nf, xf), nf])
    T_face[:3, 3] = c
    lo, hi = mesh.bounds
    ext = np.where(hi - lo > 1e-12, hi - lo, 1.0)

    def r(v: ArrayLike) -> list[float]:  # 1 nm / 1 nrad: far below any sensor
        return [round(float(x), 9) + 0.0 for x in np.asarray(v).ravel()]

    return {
        "surface_normal": r(nf),
        "surface_distance": round(float(dist[0]), 9),
        "face_vertices": [r(row) for row in face],
        "face_frame": r(pose_from_transform(T_face)),
        "T_face_frame": r(pose_from_transform(invert_transform(T_face) @ T)),
        "bbox_min": r(lo),
        "bbox_max": r(hi),
        "bbox_coordinates": r((origin - lo) / ext),
    }


@dataclass(frozen=True)
class ContactFrame:
    """A contact frame relative to the touched body ``o2`` (§4.2.2).

    Attributes
    ----------
    frame_id : str
        See :func:`contact_frame_id`.
    o1, o2 : str
        The touching body and the touched body (the frame's parent).
    segment : int
    T_o2_frame : ndarray, shape (4, 4)
    support : float
        Fraction of the segment's steps with the contact, pooled over the demonstrations.
    support_by_demo : dict of str to float
    n_points : int
    spread : tuple of float
        Standard deviation of the contact points along x and y, m.
    features : dict
        Local features for mapping (module docstring, step 5).
    """

    frame_id: str
    o1: str
    o2: str
    segment: int
    T_o2_frame: NDArray[np.float64]
    support: float
    support_by_demo: dict[str, float]
    n_points: int
    spread: tuple[float, float]
    features: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """YAML form (pose as ``[x, y, z, rx, ry, rz]`` in ``o2``'s frame)."""
        return {
            "id": self.frame_id,
            "kind": "contact",
            "o1": self.o1,
            "parent": self.o2,
            "segment": self.segment,
            "pose": [round(float(v), 9) for v in pose_from_transform(self.T_o2_frame)],
            "support": round(self.support, 6),
            "support_by_demo": {k: round(v, 6) for k, v in self.support_by_demo.items()},
            "n_points": self.n_points,
            "spread": [round(float(v), 9) for v in self.spread],
            "features": self.features,
        }


@dataclass(frozen=True)
class ContactFrameSet:
    """All contact frames of a demonstration set, with the pairs that fell short.

    Attributes
    ----------
    frames : tuple of ContactFrame
        Sorted by segment, then ``o2``, then ``o1``.
    below_support : tuple of dict
        ``{o1, o2, segment, support}`` of the pairs seen in a segment with too little support.
    skipped : tuple of str
        Pairs that could not be used, with the reason (e.g. the pose of ``o2`` is unknown).
    params : dict
    """

    frames: tuple[ContactFrame, ...]
    below_support: tuple[dict[str, Any], ...] = ()
    skipped: tuple[str, ...] = ()
    params: dict[str, Any] = field(default_factory=dict)

    def frame(self, frame_id: str) -> ContactFrame:
        """The frame called ``frame_id``."""
        for f in self.frames:
            if f.frame_id == frame_id:
                return f
        raise KeyError(frame_id)

    def to_dict(self, segmentation: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The ``contact_frames.yaml`` document (``schemas/contact_frames.schema.json``)."""
        return {
            "format": "pbd.contact_frames/1",
            "segmentation": dict(segmentation or {}),
            "params": dict(self.params),
            "frames": [f.to_dict() for f in self.frames],
            "below_support": [dict(b) for b in self.below_support],
            "skipped": list(self.skipped),
        }


def _demo_id(demo: DerivedStreams, fallback: str) -> str:
    meta = demo.synced.metadata.get("pbd.demo", {})
    return str(meta.get("demo_id", fallback)) if isinstance(meta, Mapping) else fallback


def learn_contact_frames(
    demos: Sequence[DerivedStreams],
    segmentation: SegmentationResult,
    *,
    ids: Sequence[str] | None = None,
    support: float = 0.95,
    bandwidth: float = 0.003,
    meshes: Mapping[str, trimesh.Trimesh] | None = None,
    static_poses: Mapping[str, ArrayLike] | None = None,
) -> ContactFrameSet:
    """Contact frames of every segment and contact pair (§4.2.2; see the module docstring).

    Parameters
    ----------
    demos : sequence of DerivedStreams
        The demonstrations given to the segmentation (rejected ones are ignored).
    segmentation : SegmentationResult
    ids : sequence of str, optional
        Ids matching ``segmentation`` (default: ``pbd.demo`` metadata, else ``demo_000``...).
    support : float
        Least fraction of a segment's steps with the contact.
    bandwidth : float
        Kernel width of the mode, m.
    meshes : mapping of str to trimesh.Trimesh, optional
        Geometry of the touched bodies in their own frames, for the local features.
    static_poses : mapping of str to array_like (4, 4), optional
        World poses of bodies that are not tracked (scene furniture).

    Returns
    -------
    ContactFrameSet
    """
    if not 0.0 < support <= 1.0:
        raise ValueError(f"support must lie in (0, 1], got {support}")
    meshes = dict(meshes or {})
    static = {
        k: np.asarray(v, dtype=np.float64).reshape(4, 4) for k, v in (static_poses or {}).items()
    }
    by_id = {d.demo_id: d for d in segmentation.accepted}
    n_seg = len(segmentation.demo(segmentation.reference).points) - 1
    # (o1, o2, k) -> lists over demos: contact step count, segment step count, points, normals
    acc: dict[tuple[str, str, int], dict[str, Any]] = {}
    seg_steps: dict[tuple[str, int], int] = {}
    skipped: list[str] = []
    used = 0
    for i, demo in enumerate(demos):
        did = ids[i] if ids is not None else _demo_id(demo, f"demo_{i:03d}")
        seg = by_id.get(did)
        if seg is None:
            continue
        used += 1
        t = demo.synced.times
        bounds = np.array(seg.segments())  # (n_seg, 2)
        lo = np.searchsorted(t, bounds[:, 0] - 1e-9, side="left")
        hi = np.searchsorted(t, bounds[:, 1] + 1e-9, side="right")
        for k in range(n_seg):
            seg_steps[(did, k)] = int(hi[k] - lo[k])
        c = demo.contacts
        if not c.step.size:
            continue
        pair = np.array([f"{a}\x00{b}" for a, b in zip(c.o1, c.o2, strict=True)])
        names, inv = np.unique(pair, return_inverse=True)
        # Segment of each contact; segments overlap at the pauses, so test each one.
        for j, name in enumerate(names):
            o1, o2 = name.split("\x00")
            sel = np.flatnonzero(inv == j)
            steps = c.step[sel]
            T = _poses(demo, o2, static)
            if T is None:
                msg = f"{o1}@{o2}: no pose of {o2} (neither tracked nor static)"
                if msg not in skipped:
                    skipped.append(msg)
                continue
            Tj = T[steps] if T.shape[0] > 1 else np.broadcast_to(T[0], (steps.size, 4, 4))
            R_inv = np.swapaxes(Tj[:, :3, :3], 1, 2)
            p_loc = np.einsum("nij,nj->ni", R_inv, c.p2[sel] - Tj[:, :3, 3])
            n_loc = np.einsum("nij,nj->ni", R_inv, c.n2[sel])
            for k in range(n_seg):
                inside = (steps >= lo[k]) & (steps < hi[k])
                if not inside.any():
                    continue
                e = acc.setdefault((o1, o2, k), {"count": {}, "p": [], "n": []})
                e["count"][did] = int(np.unique(steps[inside]).size)
                e["p"].append(p_loc[inside])
                e["n"].append(n_loc[inside])
    if not used:
        raise PbdError("no accepted demonstration among the inputs of the contact frames")
    frames, below = [], []
    accepted_ids = [d.demo_id for d in segmentation.accepted if (d.demo_id, 0) in seg_steps]
    for (o1, o2, k), e in sorted(acc.items(), key=lambda kv: (kv[0][2], kv[0][1], kv[0][0])):
        total = sum(seg_steps[(d, k)] for d in accepted_ids)
        count = sum(e["count"].values())
        frac = count / total if total else 0.0
        by_demo = {
            d: (e["count"].get(d, 0) / seg_steps[(d, k)] if seg_steps[(d, k)] else 0.0)
            for d in accepted_ids
        }
        if frac < support:
            below.append({"o1": o1, "o2": o2, "segment": k, "support": round(frac, 6)})
            continue
        p = np.vstack(e["p"])
        n = np.vstack(e["n"])
        T, spread = frame_from_contact_points(p, n, bandwidth)
        feats: dict[str, Any] = {"patch_points": int(len(p))}
        if o2 in meshes:
            feats.update(_local_features(meshes[o2], T))
        frames.append(
            ContactFrame(
                contact_frame_id(o1, o2, k),
                o1,
                o2,
                k,
                T,
                float(frac),
                by_demo,
                int(len(p)),
                (float(spread[0]), float(spread[1])),
                feats,
            )
        )
    params = {"support": support, "bandwidth": bandwidth}
    return ContactFrameSet(tuple(frames), tuple(below), tuple(skipped), params)


def _poses(demo: DerivedStreams, body: str, static: Mapping[str, NDArray[np.float64]]):
    """World poses (m, 4, 4) of ``body`` (tracked object or fingertip frame), or (1, 4, 4) for
    a static body, or None."""
    s = demo.synced.objects.get(body)
    if s is not None:
        return transform_from_pq(s.positions, s.quats)
    if body in demo.fingertips:
        return demo.fingertips[body]
    if body in static:
        return static[body][None]
    return None
