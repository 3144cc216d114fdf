"""Per-call cost of collision checks: a 30-capsule robot in a cluttered 20-object scene, as CSV.

Usage::

    python benchmarks/collision.py [--out benchmarks/out/collision.csv] [--n 300] [--seed 0]

The robot is a synthetic serial chain of 30 capsules (two 15-link arms on a fixed torso box,
radius 2-4 cm, length 8 cm, random revolute angles); the scene is a table with 20 boxes,
cylinders and convex meshes in reach of the arms. Each row times one operation over ``n``
random configurations, for each broad phase (``numpy``, ``fcl``) of :class:`CollisionWorld`:
``set_poses`` of all 30 links plus a robot-world check plus a self-collision check (adjacent
links excluded), the two checks alone, the list of all colliding pairs, and
:func:`find_contacts` (Δx < 5 mm) of the robot against the scene. ``success_rate`` holds the
fraction of configurations in collision. Rows use the columns of ``benchmarks/world.py``.
Absolute times are machine dependent.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

# benchmarks/world.py sits next to this script (sys.path[0] when run as one): the timing, row
# and CSV helpers are shared so both files keep the same columns.
from world import _row as _world_row
from world import _time_calls, write_csv

from pbd.spatial import matrix_from_rotvec, transform_from_rt
from pbd.world import CollisionWorld, Shape, find_contacts

N_LINKS = 30
LINK_LENGTH = 0.08


def _row(op: str, t: NDArray[np.float64], rate: float | None = None) -> dict:
    return _world_row("capsules30", op, t, success=rate)


def chain_poses(angles: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """Link poses of the two 15-link arms for joint angles ``(30,)`` (rad)."""
    out = {}
    per_arm = N_LINKS // 2
    axes = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    for arm, y in (("l", 0.2), ("r", -0.2)):
        T = transform_from_rt(np.eye(3), [0.0, y, 1.1])
        for k in range(per_arm):
            a = angles[(0 if arm == "l" else per_arm) + k]
            T = T @ transform_from_rt(matrix_from_rotvec(axes[k % 3] * a), [0.0, 0.0, 0.0])
            # The capsule's axis is the link's z; the joint sits at its proximal end.
            out[f"{arm}{k}"] = T @ transform_from_rt(np.eye(3), [0, 0, 0.5 * LINK_LENGTH])
            T = T @ transform_from_rt(np.eye(3), [0.0, 0.0, LINK_LENGTH])
    return out


def build_world(rng: np.random.Generator, broadphase: str) -> tuple[CollisionWorld, list[str]]:
    world = CollisionWorld(broadphase)
    links = {}
    adjacent = []
    for arm in ("l", "r"):
        for k in range(N_LINKS // 2):
            r = 0.04 - 0.02 * k / (N_LINKS // 2)
            links[f"{arm}{k}"] = [Shape("capsule", (r, LINK_LENGTH))]
            if k:
                adjacent.append((f"{arm}{k - 1}", f"{arm}{k}"))
    world.add_robot(links, adjacent, poses=chain_poses(np.zeros(N_LINKS)))
    world.add_body(
        "torso",
        [Shape("box", (0.3, 0.5, 0.6))],
        transform_from_rt(np.eye(3), [-0.1, 0, 0.8]),
        group="robot",
    )
    world.allow([("torso", "l0"), ("torso", "r0")])
    world.add_body(
        "table",
        [Shape("box", (0.8, 1.4, 0.04))],
        transform_from_rt(np.eye(3), [0.6, 0, 0.7]),
        group="scene",
    )
    hull = trimesh.creation.icosphere(subdivisions=2, radius=0.05)
    for k in range(19):
        T = transform_from_rt(
            matrix_from_rotvec([0, 0, rng.uniform(-np.pi, np.pi)]),
            [rng.uniform(0.3, 0.9), rng.uniform(-0.6, 0.6), 0.8],
        )
        kind = k % 3
        if kind == 0:
            shape = Shape("box", tuple(rng.uniform(0.04, 0.12, 3)))
        elif kind == 1:
            shape = Shape("cylinder", (rng.uniform(0.02, 0.05), rng.uniform(0.08, 0.2)))
        else:
            shape = Shape("mesh", mesh=hull)
        world.add_body(f"obj{k}", [shape], T, group="scene")
    return world, list(links)


def bench_collision(n: int = 300, seed: int = 0) -> list[dict]:
    """Rows for the 30-capsule robot against the 20-object scene, both broad phases."""
    rows = []
    angles = np.random.default_rng(seed).uniform(-1.2, 1.2, (n, N_LINKS))
    poses = [chain_poses(a) for a in angles]
    for bp in ("numpy", "fcl"):
        world, links = build_world(np.random.default_rng(seed), bp)
        hits: list[bool] = []

        def full(i: int, world=world, hits=hits) -> None:
            world.set_poses(poses[i])
            hits.append(world.in_collision_world("robot") or world.in_collision_self("robot"))

        rows.append(_row(f"{bp}: set_poses+world+self", _time_calls(full, n), float(np.mean(hits))))
        world.set_poses(poses[0])

        def pose_world(i: int, world=world) -> None:
            world.set_poses(poses[i])
            world.in_collision_world("robot")

        def pose_self(i: int, world=world) -> None:
            world.set_poses(poses[i])
            world.in_collision_self("robot")

        def pose_pairs(i: int, world=world) -> None:
            world.set_poses(poses[i])
            world.colliding_pairs()

        rows.append(_row(f"{bp}: set_poses+world", _time_calls(pose_world, n)))
        rows.append(_row(f"{bp}: set_poses+self", _time_calls(pose_self, n)))
        rows.append(_row(f"{bp}: set_poses+colliding_pairs", _time_calls(pose_pairs, n)))
    world, links = build_world(np.random.default_rng(seed), "numpy")
    scene = [b for b in world.bodies if world.group(b) == "scene"]
    pairs = [(a, b) for a in links for b in scene]

    def contacts(i: int) -> None:
        world.set_poses(poses[i])
        find_contacts(world, pairs)

    rows.append(_row("set_poses+find_contacts(robot,scene)", _time_calls(contacts, max(n // 3, 1))))

    def set_only(i: int) -> None:
        world.set_poses(poses[i])

    rows.append(_row("set_poses only", _time_calls(set_only, n)))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/collision.csv"))
    ap.add_argument("--n", type=int, default=300, help="random configurations per operation")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    rows = bench_collision(a.n, a.seed)
    write_csv(rows, a.out)
    for r in rows:
        print(
            f"{r['operation']:<40} median {r['median_us']:>9.1f} us  mean {r['mean_us']:>9.1f} us"
            f"  p95 {r['p95_us']:>9.1f} us  {r['success_rate']}"
        )
    print(f"wrote {a.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
