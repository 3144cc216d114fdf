"""Collision checking and signed distance between named rigid bodies on python-fcl.

The collision constraint of the thesis (§3.1.2, "Additional Constraints") is a boolean over pairs
of bodies; contact constraints and contact projection (§3.1.2, §3.4.1) need the distance vector,
the closest points and the contact normal, with the penetration depth when bodies overlap. Both
come from :class:`CollisionWorld`.

Choices (DESIGN.md leaves them open):

* A body is a tuple of :class:`~pbd.world.Shape`; each shape becomes one ``fcl.CollisionObject``
  with its own geometry. Primitives map to ``fcl.Box``/``Sphere``/``Cylinder``/``Capsule`` (same
  size conventions as :class:`Shape`). Meshes become ``fcl.Convex`` of their **convex hull**: on
  python-fcl 0.7 a ``BVHModel`` reports distance 0 and garbage nearest points on overlap even with
  ``enable_signed_distance=True`` (PLATFORM.md, re-measured here), while ``Convex`` gives signed
  distance and is ~10x faster. Concave meshes must therefore be decomposed into convex pieces
  (several shapes) by the caller.
* Signed distance: ``distance`` is negative when the bodies overlap, its magnitude the penetration
  depth. Separated pairs use fcl's unsigned distance (analytic for sphere-sphere, sphere-box,
  capsule-capsule; GJK otherwise); overlapping pairs use fcl's contact query (analytic for
  sphere/capsule pairs, libccd EPA otherwise); the penetrating witness point on *b* lies on the
  line through fcl's contact point along the normal, at the depth of *b*'s support point.
  ``enable_signed_distance=True`` is *not* used: measured here it hangs forever on two collinear
  overlapping capsules (a finger's own phalanges) and its points are noisier.
* ``normal`` is the unit vector from body *a* towards body *b*: the outward surface normal of *a*
  at ``point_a`` (``-normal`` is outward on *b*): ``point_b - point_a`` normalised when separated,
  the contact normal when penetrating, and, when the witness points (nearly) coincide, the
  gradient of the signed distance under translations of *b* (central differences, 0.1 mm).
* Accuracy measured against analytic cases (tests/world/test_collision.py): separated analytic
  pairs and polyhedra to ~1e-12 m; GJK pairs (capsule-box, convex, ...) median ~1e-8 m, worst
  ~1e-5 m, up to ~1e-4 m when a curved surface lies parallel to a face (libccd's GJK tolerance,
  not exposed by python-fcl); penetration depth ~1e-6 m; nearest points ~1e-4 m; normals ~1e-3
  rad. All far below the 5 mm contact threshold and the 0.5 mm hand-closing tolerance.
* Broad phase: ``broadphase="numpy"`` (default) computes all world AABBs at once with numpy and
  intersects them as a matrix masked by the allowed-collision set and the requested pairs, so only
  candidate shape pairs reach the narrow phase and fcl transforms are synchronised lazily;
  ``broadphase="fcl"`` uses ``fcl.DynamicAABBTreeCollisionManager``. python-fcl's manager calls a
  Python callback per overlapping pair with anonymous object copies, so allowed pairs can only be
  filtered *after* a narrow-phase test. ``benchmarks/collision.py`` measures both; the numpy path
  was faster for a 30-link robot in a 20-object scene, hence the default.
* Attachment: ``attach(obj, link)`` fixes ``T_link_obj`` and adds ``(obj, link)`` to the allowed
  set; every later ``set_pose(link, ...)`` moves the object along (a grasped object follows the
  hand, §4.1, DESIGN.md §6).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from itertools import combinations
from typing import Literal, NamedTuple

import fcl
import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.spatial import check_transform
from pbd.world._geometry import Shape

__all__ = ["CollisionWorld", "DistanceResult", "fcl_geometry"]

# fcl's unsigned distance is analytic for sphere/capsule/box-sphere pairs and returns -1 on
# overlap; only then do we pay for the contact query (penetration depth and normal).
_UNSIGNED_REQUEST = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=False)
_COLLIDE_REQUEST = fcl.CollisionRequest()
_CONTACT_REQUEST = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
# Below this separation of the witness points their difference no longer gives a direction.
_NORMAL_POINT_TOL = 1e-6
_NORMAL_FD_STEP = 1e-4


@dataclass(frozen=True, eq=False)
class DistanceResult:
    """Signed distance between two bodies.

    Attributes
    ----------
    distance : float
        Separation in metres; negative when the bodies overlap (minus the penetration depth).
    point_a, point_b : ndarray, shape (3,)
        Witness points in the world frame, on the surfaces of *a* and *b*. When penetrating, each
        is the deepest point of one body inside the other.
    normal : ndarray, shape (3,)
        Unit vector from *a* towards *b*: outward normal of *a* at ``point_a``.
    shape_a, shape_b : int
        Indices of the shapes (within each body's shape tuple) that realise the distance.
    """

    distance: float
    point_a: NDArray[np.float64]
    point_b: NDArray[np.float64]
    normal: NDArray[np.float64]
    shape_a: int = 0
    shape_b: int = 0


_ShapeDistance = tuple[
    float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None, int, int
]


class _Pairs(NamedTuple):
    """Body pairs to test: body mask and the flat shape index pairs it expands to."""

    mask: NDArray[np.bool_]
    I: NDArray[np.intp]
    J: NDArray[np.intp]


class _GroupSpec(NamedTuple):
    """Pairs inside a group or between a group and the rest; a cache key for pair masks."""

    kind: Literal["within", "between"]
    group: str


def fcl_geometry(shape: Shape) -> fcl.CollisionGeometry:
    """A new fcl geometry for one shape, in the shape's own frame.

    Meshes become the ``fcl.Convex`` of their convex hull (see the module docstring).
    """
    if shape.kind == "box":
        return fcl.Box(*shape.size)
    if shape.kind == "sphere":
        return fcl.Sphere(shape.size[0])
    if shape.kind == "cylinder":
        return fcl.Cylinder(shape.size[0], shape.size[1])
    if shape.kind == "capsule":
        return fcl.Capsule(shape.size[0], shape.size[1])
    assert shape.mesh is not None
    hull = shape.mesh.convex_hull
    faces = np.hstack([np.full((len(hull.faces), 1), 3), hull.faces]).astype(np.int32).ravel()
    return fcl.Convex(np.asarray(hull.vertices, dtype=np.float64), len(hull.faces), faces)


_FclEntry = tuple[fcl.CollisionGeometry, fcl.CollisionObject, NDArray[np.float64] | None]


def _fcl_entry(shape: Shape) -> _FclEntry:
    """Geometry, collision object and (for meshes) hull vertices of one shape."""
    geom = fcl_geometry(shape)
    hull = None
    if shape.kind == "mesh":
        assert shape.mesh is not None
        hull = np.asarray(shape.mesh.convex_hull.vertices, dtype=np.float64)
    return geom, fcl.CollisionObject(geom, fcl.Transform()), hull


def _local_aabb(shape: Shape) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centre and half extents ``(3,)`` of a shape's AABB in its own frame."""
    if shape.kind == "box":
        return np.zeros(3), 0.5 * np.asarray(shape.size)
    if shape.kind == "sphere":
        return np.zeros(3), np.full(3, shape.size[0])
    if shape.kind == "cylinder":
        r, h = shape.size
        return np.zeros(3), np.array([r, r, 0.5 * h])
    if shape.kind == "capsule":
        r, h = shape.size
        return np.zeros(3), np.array([r, r, 0.5 * h + r])
    assert shape.mesh is not None
    lo, hi = np.asarray(shape.mesh.bounds, dtype=np.float64)
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


def _set_fcl_pose(obj: fcl.CollisionObject, T: NDArray[np.float64]) -> None:
    obj.setRotation(T[:3, :3])
    obj.setTranslation(T[:3, 3])


class CollisionWorld:
    """Named rigid bodies with poses, an allowed-collision set and collision/distance queries.

    Parameters
    ----------
    broadphase : {"numpy", "fcl"}
        Broad phase for :meth:`colliding_pairs` / :meth:`in_collision` (module docstring).

    Notes
    -----
    Bodies carry an optional *group* label (e.g. ``"robot"``, ``"world"``); :meth:`pairs_within`
    and :meth:`pairs_between` turn groups into pair lists for self-collision and robot–world
    queries. Allowed pairs are skipped by every query except :meth:`distance`, which answers
    for any two bodies.
    """

    def __init__(self, broadphase: Literal["numpy", "fcl"] = "numpy") -> None:
        if broadphase not in ("numpy", "fcl"):
            raise ValueError(f"broadphase must be 'numpy' or 'fcl', got {broadphase!r}")
        self.broadphase = broadphase
        self._names: list[str] = []
        self._index: dict[str, int] = {}
        self._shapes: dict[str, tuple[Shape, ...]] = {}
        self._groups: dict[str, str | None] = {}
        self._pose_array = np.zeros((0, 4, 4))
        self._allowed: set[frozenset[str]] = set()
        self._attached: dict[str, tuple[str, NDArray[np.float64], bool]] = {}
        self._fcl_cache: dict[str, list[_FclEntry]] = {}
        self._rebuild()

    # ---------------------------------------------------------------- bodies and poses

    @property
    def bodies(self) -> tuple[str, ...]:
        """Body names in insertion order."""
        return tuple(self._names)

    def shapes(self, name: str) -> tuple[Shape, ...]:
        """The shapes of one body."""
        return self._shapes[self._check(name)]

    def group(self, name: str) -> str | None:
        """The group label of one body."""
        return self._groups[self._check(name)]

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def add_body(
        self,
        name: str,
        shapes: Sequence[Shape],
        T_w_body: ArrayLike | None = None,
        *,
        group: str | None = None,
    ) -> None:
        """Add a body made of ``shapes`` (in the body frame) at pose ``T_w_body`` ``(4, 4)``."""
        if name in self._index:
            raise PbdError(f"body {name!r} already exists in the collision world")
        shapes = tuple(shapes)
        if not shapes or not all(isinstance(s, Shape) for s in shapes):
            raise ValueError(f"body {name!r} needs a non-empty sequence of Shape, got {shapes!r}")
        T = np.eye(4) if T_w_body is None else check_transform(T_w_body, tol=1e-6)
        if T.shape != (4, 4):
            raise ValueError(f"T_w_body of {name!r} must have shape (4, 4), got {T.shape}")
        self._index[name] = len(self._names)
        self._names.append(name)
        self._shapes[name] = shapes
        self._groups[name] = group
        self._pose_array = np.concatenate([self._pose_array, np.asarray(T, np.float64)[None]])
        self._rebuild()

    def add_robot(
        self,
        links: Mapping[str, Sequence[Shape]],
        adjacent: Iterable[tuple[str, str]] = (),
        *,
        poses: Mapping[str, ArrayLike] | None = None,
        group: str = "robot",
    ) -> None:
        """Add every link with geometry as a body of ``group`` and allow the ``adjacent`` pairs.

        Parameters
        ----------
        links : mapping of str to sequence of Shape
            Link name (the body name) to its collision shapes in the link frame; links without
            shapes are skipped.
        adjacent : iterable of (str, str)
            Link pairs excluded from self-collision (parent/child links that always touch).
        poses : mapping of str to ndarray (4, 4), optional
            Initial world poses ``T_w_link``.
        """
        poses = poses or {}
        for link, shapes in links.items():
            if shapes:
                self.add_body(link, shapes, poses.get(link), group=group)
        self.allow(adjacent)

    def remove_body(self, name: str) -> None:
        """Remove a body, its allowed pairs and attachments involving it."""
        self._check(name)
        for obj in [o for o, (link, _, _) in self._attached.items() if name in (o, link)]:
            self.detach(obj)
        i = self._index.pop(name)
        del self._names[i]
        self._pose_array = np.delete(self._pose_array, i, axis=0)
        del self._shapes[name]
        del self._groups[name]
        self._index = {n: k for k, n in enumerate(self._names)}
        self._allowed = {p for p in self._allowed if name not in p}
        self._rebuild()

    def pose(self, name: str) -> NDArray[np.float64]:
        """World pose ``T_w_body`` ``(4, 4)`` of a body (a copy)."""
        return self._pose_array[self._index[self._check(name)]].copy()

    def set_pose(self, name: str, T_w_body: ArrayLike) -> None:
        """Move a body (and the objects attached to it) to ``T_w_body`` ``(4, 4)``."""
        self.set_poses({name: T_w_body})

    def set_poses(self, poses: Mapping[str, ArrayLike]) -> None:
        """Move several bodies at once; names not in the world raise ``PbdError``.

        Objects attached to a moved link follow it; an attached object's own pose entry is
        ignored while it is attached.
        """
        names = [n for n in poses if n not in self._attached]
        try:
            idx = np.array([self._index[n] for n in names], dtype=np.intp)
        except KeyError as e:
            raise PbdError(f"unknown body {e.args[0]!r} in the collision world") from None
        if not names:
            arr = np.zeros((0, 4, 4))
        else:
            try:
                arr = np.asarray([poses[n] for n in names], dtype=np.float64)
            except ValueError:
                arr = np.zeros(0)
        if arr.shape != (len(names), 4, 4):
            bad = {n: np.shape(poses[n]) for n in names if np.shape(poses[n]) != (4, 4)}
            raise ValueError(f"poses must have shape (4, 4), got {bad}")
        for n in poses:
            self._check(n)
        self._pose_array[idx] = arr
        moved = np.zeros(len(self._names), dtype=bool)
        moved[idx] = True
        for obj, (link, T_link_obj, _) in self._attached.items():
            if link in poses:
                j = self._index[obj]
                self._pose_array[j] = self._pose_array[self._index[link]] @ T_link_obj
                moved[j] = True
        self._dirty |= moved[self._shape_body]

    # ---------------------------------------------------------------- allowed set, attachment

    def allow(self, pairs: Iterable[tuple[str, str]]) -> None:
        """Add body pairs to the allowed-collision set (they are skipped by queries)."""
        for a, b in pairs:
            self._allowed.add(frozenset((self._check(a), self._check(b))))
        self._mask_cache.clear()

    def disallow(self, pairs: Iterable[tuple[str, str]]) -> None:
        """Remove body pairs from the allowed-collision set."""
        for a, b in pairs:
            self._allowed.discard(frozenset((a, b)))
        self._mask_cache.clear()

    def is_allowed(self, a: str, b: str) -> bool:
        """Whether the pair ``(a, b)`` is in the allowed-collision set."""
        return frozenset((a, b)) in self._allowed

    def attach(self, obj: str, link: str, T_link_obj: ArrayLike | None = None) -> None:
        """Attach body ``obj`` to body ``link`` so it follows the link's pose.

        Parameters
        ----------
        T_link_obj : ndarray, shape (4, 4), optional
            Pose of the object in the link frame; default: the current relative pose. The
            object is moved to ``T_w_link @ T_link_obj`` now. The pair ``(obj, link)`` is added
            to the allowed set until :meth:`detach`.
        """
        self._check(obj)
        self._check(link)
        if obj == link:
            raise PbdError(f"cannot attach body {obj!r} to itself")
        if obj in self._attached:
            raise PbdError(f"body {obj!r} is already attached to {self._attached[obj][0]!r}")
        T_w_link = self._pose_array[self._index[link]]
        if T_link_obj is None:
            T_link_obj = np.linalg.solve(T_w_link, self._pose_array[self._index[obj]])
        T_link_obj = np.asarray(T_link_obj, dtype=np.float64)
        if T_link_obj.shape != (4, 4):
            raise ValueError(f"T_link_obj must have shape (4, 4), got {T_link_obj.shape}")
        was_allowed = self.is_allowed(obj, link)
        self._attached[obj] = (link, T_link_obj.copy(), was_allowed)
        self.allow([(obj, link)])
        j = self._index[obj]
        self._pose_array[j] = T_w_link @ T_link_obj
        self._mark_dirty(j)

    def detach(self, obj: str) -> None:
        """Release an attached object; it stays where it is."""
        if obj not in self._attached:
            raise PbdError(f"body {obj!r} is not attached")
        link, _, was_allowed = self._attached.pop(obj)
        if not was_allowed:
            self.disallow([(obj, link)])

    def attached(self) -> dict[str, str]:
        """Attached object to the link that holds it."""
        return {o: link for o, (link, _, _) in self._attached.items()}

    # ---------------------------------------------------------------- pair lists

    def pairs_within(self, group: str) -> list[tuple[str, str]]:
        """All body pairs inside one group (self-collision), allowed pairs removed."""
        names = [n for n in self._names if self._groups[n] == group]
        return [(a, b) for a, b in combinations(names, 2) if not self.is_allowed(a, b)]

    def pairs_between(
        self, group_a: str | Iterable[str], group_b: str | Iterable[str] | None = None
    ) -> list[tuple[str, str]]:
        """Body pairs with one body in ``group_a`` and the other in ``group_b``.

        Each argument is a group label or an iterable of body names; ``group_b=None`` means
        every body not in ``group_a`` (e.g. robot against the rest of the world).
        """
        A = self._select(group_a)
        B = [n for n in self._names if n not in A] if group_b is None else self._select(group_b)
        return [(a, b) for a in A for b in B if a != b and not self.is_allowed(a, b)]

    # ---------------------------------------------------------------- queries

    def in_collision(self, pairs: Iterable[tuple[str, str]] | None = None) -> bool:
        """Whether any non-allowed pair (of ``pairs``, default all) overlaps (§3.1.2 f_coll)."""
        return bool(self._colliding(pairs, first_only=True))

    def colliding_pairs(
        self, pairs: Iterable[tuple[str, str]] | None = None
    ) -> list[tuple[str, str]]:
        """Non-allowed body pairs (of ``pairs``, default all) that overlap, sorted by index."""
        return self._colliding(pairs, first_only=False)

    def self_collision(self, group: str = "robot") -> list[tuple[str, str]]:
        """Colliding non-allowed body pairs inside ``group`` (adjacent links excluded)."""
        return self._colliding(_GroupSpec("within", group), first_only=False)

    def world_collision(self, group: str = "robot") -> list[tuple[str, str]]:
        """Colliding non-allowed pairs between ``group`` and every body outside it."""
        return self._colliding(_GroupSpec("between", group), first_only=False)

    def in_collision_self(self, group: str = "robot") -> bool:
        """Whether ``group`` collides with itself (allowed and adjacent pairs skipped)."""
        return bool(self._colliding(_GroupSpec("within", group), first_only=True))

    def in_collision_world(self, group: str = "robot") -> bool:
        """Whether ``group`` collides with any body outside it (allowed pairs skipped)."""
        return bool(self._colliding(_GroupSpec("between", group), first_only=True))

    def distance(self, a: str, b: str) -> DistanceResult:
        """Signed distance between bodies ``a`` and ``b`` (minimum over their shape pairs)."""
        ia, ib = self._index[self._check(a)], self._index[self._check(b)]
        if ia == ib:
            raise PbdError(f"distance of body {a!r} to itself is undefined")
        sa, sb = self._ranges[ia], self._ranges[ib]
        self._sync([*range(*sa), *range(*sb)])
        best: _ShapeDistance | None = None
        for i in range(*sa):
            for j in range(*sb):
                r = self._shape_distance(i, j)
                if best is None or r[0] < best[0]:
                    best = (*r, i, j)
        assert best is not None
        d, pa, pb, n, i, j = best
        if n is None:
            n = self._normal(i, j, d, pa, pb)
        return DistanceResult(float(d), pa, pb, n, i - sa[0], j - sb[0])

    def candidate_pairs(
        self, pairs: Iterable[tuple[str, str]] | None = None, margin: float = 0.0
    ) -> list[tuple[str, str]]:
        """Non-allowed body pairs whose AABBs, grown by ``margin`` metres, overlap."""
        mask = self._pair_mask(pairs)
        si, sj = self._aabb_candidates(mask, margin)
        bi, bj = self._shape_body[si], self._shape_body[sj]
        uniq = np.unique(np.stack([np.minimum(bi, bj), np.maximum(bi, bj)], axis=1), axis=0)
        return [(self._names[i], self._names[j]) for i, j in uniq]

    # ---------------------------------------------------------------- internals

    def _check(self, name: str) -> str:
        if name not in self._index:
            raise PbdError(f"unknown body {name!r} in the collision world")
        return name

    def _select(self, sel: str | Iterable[str]) -> list[str]:
        """A group label (if any body has it), else one body name, else body names."""
        if isinstance(sel, str):
            if sel in self._groups.values():
                return [n for n in self._names if self._groups[n] == sel]
            return [self._check(sel)]
        return [self._check(n) for n in sel]

    def _rebuild(self) -> None:
        """Recreate the flat per-shape arrays after bodies change (fcl objects are cached)."""
        self._fcl_cache = {k: v for k, v in self._fcl_cache.items() if k in self._index}
        shape_body: list[int] = []
        self._ranges: list[tuple[int, int]] = []
        T_bs, centres, halves = [], [], []
        self._objs: list[fcl.CollisionObject] = []
        self._geom_shape: dict[int, int] = {}
        self._shape_list: list[Shape] = []
        self._hull_vertices: dict[int, NDArray[np.float64]] = {}
        for b, name in enumerate(self._names):
            start = len(shape_body)
            if name not in self._fcl_cache:
                self._fcl_cache[name] = [_fcl_entry(s) for s in self._shapes[name]]
            for s, (geom, obj, hull) in zip(self._shapes[name], self._fcl_cache[name], strict=True):
                if hull is not None:
                    self._hull_vertices[len(shape_body)] = hull
                self._shape_list.append(s)
                self._geom_shape[id(geom)] = len(shape_body)
                self._objs.append(obj)
                shape_body.append(b)
                T_bs.append(s.T_body_shape)
                c, h = _local_aabb(s)
                centres.append(c)
                halves.append(h)
            self._ranges.append((start, len(shape_body)))
        n = len(shape_body)
        self._shape_body = np.asarray(shape_body, dtype=np.intp)
        self._T_body_shape = np.asarray(T_bs).reshape(n, 4, 4)
        self._c_local = np.asarray(centres).reshape(n, 3)
        self._h_local = np.asarray(halves).reshape(n, 3)
        # Two dirty flags: world shape poses (numpy) and fcl object transforms, synced lazily.
        self._dirty = np.ones(n, dtype=bool)
        self._fcl_dirty = np.ones(n, dtype=bool)
        self._T_w_shape = np.zeros((n, 4, 4))
        self._mask_cache: dict[object, _Pairs] = {}
        self._manager: fcl.DynamicAABBTreeCollisionManager | None = None

    def _mark_dirty(self, body: int) -> None:
        self._dirty[slice(*self._ranges[body])] = True

    def _world_shape_poses(self) -> NDArray[np.float64]:
        if self._dirty.any():
            idx = np.flatnonzero(self._dirty)
            T_w_body = self._pose_array[self._shape_body[idx]]
            self._T_w_shape[idx] = T_w_body @ self._T_body_shape[idx]
            self._fcl_dirty[idx] = True
            self._dirty[:] = False
        return self._T_w_shape

    def _sync(self, idx: Iterable[int] | None = None) -> None:
        """Push world poses to the fcl objects ``idx`` (default all) that changed."""
        T = self._world_shape_poses()
        fd = self._fcl_dirty
        todo = np.flatnonzero(fd) if idx is None else [i for i in idx if fd[i]]
        for i in todo:
            _set_fcl_pose(self._objs[i], T[i])
            fd[i] = False

    def _world_aabbs(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        T = self._world_shape_poses()
        R = T[:, :3, :3]
        centre = (R @ self._c_local[:, :, None])[:, :, 0] + T[:, :3, 3]
        half = (np.abs(R) @ self._h_local[:, :, None])[:, :, 0]
        return centre - half, centre + half

    def _pair_mask(self, pairs: Iterable[tuple[str, str]] | _GroupSpec | None) -> _Pairs:
        """Body×body mask of the pairs to test (upper triangle, allowed removed), cached."""
        key: object
        if pairs is None or isinstance(pairs, _GroupSpec):
            key = pairs
        else:
            pairs = [tuple(p) for p in pairs]
            key = tuple(pairs)
        cached = self._mask_cache.get(key)
        if cached is not None:
            return cached
        if isinstance(pairs, _GroupSpec):
            g = pairs.group
            pairs = self.pairs_within(g) if pairs.kind == "within" else self.pairs_between(g)
        nb = len(self._names)
        if pairs is None:
            mask = np.triu(np.ones((nb, nb), dtype=bool), 1)
        else:
            mask = np.zeros((nb, nb), dtype=bool)
            for a, b in pairs:
                i, j = self._index[self._check(a)], self._index[self._check(b)]
                if i != j:
                    mask[min(i, j), max(i, j)] = True
        for p in self._allowed:
            a, b = tuple(p)
            i, j = self._index[a], self._index[b]
            mask[min(i, j), max(i, j)] = False
        # All shape pairs of the masked body pairs, for a broad phase over those pairs only.
        sb = self._shape_body
        I, J = np.nonzero(mask[sb[:, None], sb[None, :]])
        rec = _Pairs(mask, I.astype(np.intp), J.astype(np.intp))
        if len(self._mask_cache) > 64:
            self._mask_cache.clear()
        self._mask_cache[key] = rec
        return rec

    def _aabb_candidates(self, pairs: _Pairs, margin: float) -> tuple[NDArray[np.intp], ...]:
        """Shape index pairs ``(i, j)`` of the masked body pairs whose grown AABBs overlap."""
        if pairs.I.size == 0:
            return pairs.I, pairs.J
        lo, hi = self._world_aabbs()
        if margin:
            lo = lo - 0.5 * margin
            hi = hi + 0.5 * margin
        I, J = pairs.I, pairs.J
        ok = np.all((lo[I] <= hi[J]) & (lo[J] <= hi[I]), axis=1)
        return I[ok], J[ok]

    def _colliding(
        self, pairs: Iterable[tuple[str, str]] | _GroupSpec | None, first_only: bool
    ) -> list[tuple[str, str]]:
        mask = self._pair_mask(pairs)
        if self.broadphase == "fcl":
            hits = self._colliding_fcl(mask, first_only)
        else:
            si, sj = self._aabb_candidates(mask, 0.0)
            self._sync(np.union1d(si, sj))
            hits = set()
            sb = self._shape_body
            for i, j in zip(si.tolist(), sj.tolist(), strict=True):
                key = (min(sb[i], sb[j]), max(sb[i], sb[j]))
                if key in hits:
                    continue
                res = fcl.CollisionResult()
                if fcl.collide(self._objs[i], self._objs[j], _COLLIDE_REQUEST, res):
                    hits.add(key)
                    if first_only:
                        break
        return [(self._names[i], self._names[j]) for i, j in sorted(hits)]

    def _colliding_fcl(self, mask: _Pairs, first_only: bool) -> set[tuple[int, int]]:
        self._sync()
        if self._manager is None:
            self._manager = fcl.DynamicAABBTreeCollisionManager()
            self._manager.registerObjects(self._objs)
            self._manager.setup()
        else:
            self._manager.update()
        hits: set[tuple[int, int]] = set()
        sb, gs = self._shape_body, self._geom_shape

        def callback(o1: fcl.CollisionObject, o2: fcl.CollisionObject, _: object) -> bool:
            res = fcl.CollisionResult()
            if fcl.collide(o1, o2, _COLLIDE_REQUEST, res):
                c = res.contacts[0]
                b1, b2 = sb[gs[id(c.o1)]], sb[gs[id(c.o2)]]
                key = (min(b1, b2), max(b1, b2))
                if mask.mask[key]:
                    hits.add(key)
                    return first_only
            return False

        self._manager.collide(None, callback)
        return hits

    def _shape_distance(
        self, i: int, j: int
    ) -> tuple[float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
        """Signed distance, witness points and (when penetrating) normal of shapes i, j."""
        oi, oj = self._objs[i], self._objs[j]
        res = fcl.DistanceResult()
        d = float(fcl.distance(oi, oj, _UNSIGNED_REQUEST, res))
        if d > 0:
            pa, pb = res.nearest_points
            return d, np.asarray(pa, dtype=np.float64), np.asarray(pb, dtype=np.float64), None
        # Overlap (-1, or a negative depth from the analytic capsule/sphere solvers). fcl's
        # signed-distance EPA can loop forever on degenerate input (two collinear overlapping
        # capsules), so depth and normal come from the contact query instead (analytic for
        # sphere/capsule pairs, libccd EPA otherwise), and the witness points from the support
        # point of shape j against the normal (the deepest point of j inside i).
        cres = fcl.CollisionResult()
        if fcl.collide(oi, oj, _CONTACT_REQUEST, cres) and cres.contacts:
            c = cres.contacts[0]
            n = np.asarray(c.normal, dtype=np.float64)
            nn = float(np.linalg.norm(n))
            if nn > 0:
                n = n / nn
                depth = float(c.penetration_depth)
                # Depth coordinate from the support point, lateral position from fcl's contact
                # point (the support point alone picks an arbitrary corner of a contact patch).
                pos = np.asarray(c.pos, dtype=np.float64)
                pb = pos + float((self._support(j, -n) - pos) @ n) * n
                return -depth, pb + depth * n, pb, n
        # Touching without overlap: zero distance; the normal comes from _normal.
        pa, pb = (np.asarray(p, dtype=np.float64) for p in res.nearest_points)
        return 0.0, pa, pb, None

    def _support(self, i: int, direction: NDArray[np.float64]) -> NDArray[np.float64]:
        """Point of shape ``i`` furthest along the world ``direction`` ``(3,)``."""
        T = self._world_shape_poses()[i]
        R = T[:3, :3]
        u = R.T @ direction
        shape = self._shape_list[i]
        if shape.kind == "box":
            local = 0.5 * np.asarray(shape.size) * np.where(u >= 0, 1.0, -1.0)
        elif shape.kind == "sphere":
            local = shape.size[0] * u / np.linalg.norm(u)
        elif shape.kind in ("capsule", "cylinder"):
            r, h = shape.size
            end = np.array([0.0, 0.0, 0.5 * h if u[2] >= 0 else -0.5 * h])
            if shape.kind == "capsule":
                local = end + r * u / np.linalg.norm(u)
            else:
                radial = np.array([u[0], u[1], 0.0])
                nr = float(np.linalg.norm(radial))
                local = end + (r * radial / nr if nr > 1e-12 else 0.0)
        else:
            verts = self._hull_vertices[i]
            local = verts[np.argmax(verts @ u)]
        return R @ local + T[:3, 3]

    def _signed_value(self, i: int, j: int) -> float:
        return self._shape_distance(i, j)[0]

    def _normal(
        self, i: int, j: int, d: float, pa: NDArray[np.float64], pb: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        v = pb - pa if d > 0 else pa - pb
        nv = float(np.linalg.norm(v))
        if nv > _NORMAL_POINT_TOL:
            return v / nv
        # Witness points coincide (touching or barely overlapping): use the gradient of the
        # signed distance under translations of shape j.
        obj = self._objs[j]
        t0 = np.array(obj.getTranslation(), dtype=np.float64)
        g = np.zeros(3)
        h = _NORMAL_FD_STEP
        try:
            for k in range(3):
                e = np.zeros(3)
                e[k] = h
                obj.setTranslation(t0 + e)
                dp = self._signed_value(i, j)
                obj.setTranslation(t0 - e)
                dm = self._signed_value(i, j)
                g[k] = (dp - dm) / (2 * h)
        finally:
            obj.setTranslation(t0)
        ng = float(np.linalg.norm(g))
        if ng > 1e-9:
            return g / ng
        c = self._T_w_shape[j, :3, 3] - self._T_w_shape[i, :3, 3]
        nc = float(np.linalg.norm(c))
        return c / nc if nc > 0 else np.array([0.0, 0.0, 1.0])
