"""Per-call costs of kinematics (FK, Jacobian, IK) per robot and the human hand, as CSV.

Usage::

    python benchmarks/world.py [--out benchmarks/out/world.csv] [--n-ik 200] [--seed 0]

Rows: ``robot, operation, calls, mean_us, median_us, p95_us, success_rate``. Absolute times are
machine dependent. Collision checking of the full bimanual robot in a cluttered scene has its own
function, :func:`bench_collision` (maintained with the collision module).
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pbd.world import HumanHand, Shape, load_robot

ROBOTS = ("adero", "albert", "pr2")
FIELDS = ("robot", "operation", "calls", "mean_us", "median_us", "p95_us", "success_rate")


def _time_calls(fn: Callable[[int], object], n: int) -> NDArray[np.float64]:
    """Wall time of ``fn(i)`` for i in range(n), in microseconds per call."""
    out = np.empty(n)
    for i in range(n):
        t = time.perf_counter()
        fn(i)
        out[i] = (time.perf_counter() - t) * 1e6
    return out


def _row(
    robot: str, op: str, t_us: NDArray[np.float64], per: int = 1, success: float | None = None
) -> dict:
    t = t_us / per
    return {
        "robot": robot,
        "operation": op,
        "calls": len(t_us) * per,
        "mean_us": round(float(t.mean()), 3),
        "median_us": round(float(np.median(t)), 3),
        "p95_us": round(float(np.percentile(t, 95)), 3),
        "success_rate": "" if success is None else round(success, 4),
    }


def _bench_ik(kin, side: str, tip: str, targets, seed_q, label: str, name: str) -> dict:
    ok: list[bool] = []

    def ik(i: int) -> None:
        ok.append(kin.ik(side, tip, targets[i], q_seed=seed_q, rng=i).success)

    t = _time_calls(ik, len(targets))
    return _row(name, label, t, success=float(np.mean(ok)))


def bench_robot(name: str, n_ik: int, rng: np.random.Generator) -> list[dict]:
    """FK (one frame, all frames, batch of 1000), Jacobian and IK per arm of one robot."""
    robot = load_robot(name)
    kin = robot.kinematics()
    Q = rng.uniform(robot.lower, robot.upper, (1000, robot.dof))
    tip = robot.arm_tips[next(iter(robot.arms))]
    rows = [
        _row(name, "fk_one_frame", _time_calls(lambda i: kin.frame_pose(Q[i], tip), 1000)),
        _row(name, "fk_all_frames", _time_calls(lambda i: kin.fk(Q[i]), 200)),
        _row(
            name, "batch_fk_1000_one_frame", _time_calls(lambda i: kin.batch_fk(Q, [tip]), 5), 1000
        ),
        _row(name, "jacobian", _time_calls(lambda i: kin.jacobian(Q[i], tip), 1000)),
    ]
    for side, chain in robot.arms.items():
        c = list(chain)
        tip = robot.arm_tips[side]
        Qa = np.repeat(robot.home[None], n_ik, axis=0)
        Qa[:, c] = rng.uniform(robot.lower[c], robot.upper[c], (n_ik, len(c)))
        targets = kin.batch_fk(Qa, [tip])[tip]
        rows.append(_bench_ik(kin, side, tip, targets, robot.home, f"ik_pose_{side}", name))
        far = targets[: min(n_ik, 100)].copy()
        far[:, :3, 3] += [3.0, 0.0, 0.0]
        rows.append(_bench_ik(kin, side, tip, far, robot.home, f"ik_unreachable_{side}", name))
    return rows


def bench_hand(rng: np.random.Generator) -> list[dict]:
    """Vectorised human hand FK (fingertips, all links) and single-posture FK."""
    hand = HumanHand("right")
    Qh = rng.uniform(hand.lower, hand.upper, (1000, 20))
    return [
        _row(
            "human_hand",
            "fingertips_batch_1000",
            _time_calls(lambda i: hand.fingertip_poses(Qh), 5),
            1000,
        ),
        _row(
            "human_hand",
            "all_links_batch_1000",
            _time_calls(lambda i: hand.link_poses(Qh), 5),
            1000,
        ),
        _row(
            "human_hand",
            "fingertips_single",
            _time_calls(lambda i: hand.fingertip_poses(Qh[i]), 200),
        ),
    ]


def bench_kinematics(n_ik: int, seed: int) -> list[dict]:
    """All kinematics rows: every robot, then the human hand."""
    rng = np.random.default_rng(seed)
    rows = []
    for name in ROBOTS:
        rows += bench_robot(name, n_ik, rng)
    return rows + bench_hand(rng)


# --- collision of the full bimanual robot against a cluttered scene ---------------------------
# Maintained together with pbd.world's collision module; edit only this function.
def bench_collision(seed: int) -> list[dict]:
    """Adero (all links) against a table with 20 random boxes and cylinders, random arm poses."""
    from pbd.world import CollisionWorld

    rng = np.random.default_rng(seed)
    robot = load_robot("adero")
    kin = robot.kinematics()
    world = CollisionWorld()
    links = [k for k, v in robot.link_shapes.items() if v]
    world.add_robot({k: robot.link_shapes[k] for k in links}, robot.adjacent_pairs)
    T = np.eye(4)
    T[:3, 3] = [0.7, 0.0, 0.70]
    world.add_body("table", (Shape("box", (0.8, 1.4, 0.04)),), T, group="scene")
    for k in range(20):
        T = np.eye(4)
        T[:3, 3] = [rng.uniform(0.4, 1.0), rng.uniform(-0.6, 0.6), 0.80]
        if k % 2:
            shape = Shape("box", tuple(rng.uniform(0.04, 0.12, 3)))
        else:
            shape = Shape("cylinder", (rng.uniform(0.02, 0.05), rng.uniform(0.08, 0.2)))
        world.add_body(f"obj{k}", (shape,), T, group="scene")
    Q = np.repeat(robot.home[None], 300, axis=0)
    for side in robot.arms:
        c = list(robot.arms[side])
        Q[:, c] = rng.uniform(robot.lower[c], robot.upper[c], (300, len(c)))
    poses = kin.batch_fk(Q, links)
    hits = []

    def check(i: int) -> None:
        world.set_poses({k: poses[k][i] for k in links})
        hits.append(world.in_collision_world("robot") or world.in_collision_self("robot"))

    t = _time_calls(check, len(Q))
    return [
        _row("adero", "collision_full_robot_vs_20_objects", t, success=1.0 - float(np.mean(hits)))
    ]


def write_csv(rows: list[dict], out: Path) -> None:
    """Write rows atomically."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, suffix=".tmp")
    with os.fdopen(fd, "w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/world.csv"))
    ap.add_argument("--n-ik", type=int, default=200, help="IK queries per arm")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip-collision", action="store_true")
    a = ap.parse_args(argv)
    rows = bench_kinematics(a.n_ik, a.seed)
    if not a.skip_collision:
        rows += bench_collision(a.seed)
    write_csv(rows, a.out)
    for r in rows:
        print(
            f"{r['robot']:>10} {r['operation']:<36} median {r['median_us']:>9.1f} us"
            f"  mean {r['mean_us']:>9.1f} us  {r['success_rate']}"
        )
    print(f"wrote {a.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
