"""Benchmark of the ingest stage on a synthetic 20 s two-hand demonstration (DESIGN §4.2).

The demonstration: the right hand approaches an upright cylinder on a table, closes to a power
grasp (a few phalanges within about 1 mm of it), lifts, carries and puts it down,
opens and retreats; the left hand wanders with a relaxed, moving posture; a salt box is tracked
too and a block and the table stay at their scene poses. Rates as DESIGN §4.1: wrist and tactile
100 Hz, glove 90 Hz, vision 15 Hz; tracker noise 0.18 mm, glove noise 1.5°.

Writes a CSV (``--out``, default ``benchmarks/out/ingest.csv``) with one row per run and phase
(``read``, ``resample``, ``fk``, ``contacts``, ``grasp``, ``velocities``, ``write``, ``total``):
wall-clock and CPU seconds (the machine is shared, so CPU time is the steadier number);
``cold`` is the first run in the process (object database and scene built), ``warm`` later
runs (median of ``--repeat``); ``cli`` is the wall time of ``python -m stages.ingest`` in a new
process (Python start-up and imports included). Also times ``read_derived`` on the output.

``--teacher pour_in`` benchmarks a demonstration synthesized by :mod:`pbd.teacher` instead.

``python benchmarks/ingest.py [--out CSV] [--repeat N] [--teacher TASK]``
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from pbd.io import RecordingWriter, read_derived  # noqa: E402
from pbd.learning import GRASP_PROTOTYPES, default_grasp_classifier, ingest  # noqa: E402
from pbd.world import HumanHand  # noqa: E402

SCENE = {
    "format": "pbd.scene/1",
    "name": "bench_ingest",
    "robot": {"name": "adero", "base_pose": [0, 0, 0, 0, 0, 0]},
    "objects": {
        "table": {"model": "table", "pose": [0.95, 0.0, 0, 0, 0, 0]},
        "cylinder": {"model": "cylinder", "pose": [0.7, 0.0, 0.721, 0, 0, 0]},
        "salt": {"model": "yellow_salt_box", "pose": [0.9, 0.4, 0.721, 0, 0, 0]},
        "block": {"model": "obstacle_box_small", "pose": [1.2, -0.5, 0.721, 0, 0, 0]},
    },
}


def _minjerk(tau: np.ndarray) -> np.ndarray:
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def write_demo(path: Path, duration: float = 20.0, seed: int = 0) -> Path:
    """Write the benchmark demonstration (see the module docstring)."""
    rng = np.random.default_rng(seed)
    tw = np.arange(0.0, duration + 1e-9, 0.01)
    tg = np.arange(0.0, duration + 1e-9, 1 / 90)
    tv = np.arange(0.0, duration + 1e-9, 1 / 15)
    # Wrist y up, palm (-z of the wrist) facing +y: the fingers wrap around a vertical axis.
    R = Rotation.from_euler("x", 90, degrees=True)
    # Cylinder bottom centre in the wrist frame: its axis is where 60 % of the power posture
    # leaves the most room (found by a grid search over the finger capsules), ~1 mm from the
    # nearest phalanges.
    T_wrist_cyl = np.array([0.03, -0.09, -0.07])
    grasp = np.array([0.7, 0.0, 0.721]) - R.apply(T_wrist_cyl)

    def wrist(t: np.ndarray) -> np.ndarray:
        p = np.tile(grasp, (t.size, 1))
        p[:, 1] -= 0.15 * (1 - _minjerk(t / 3.0))  # approach
        p[:, 2] += 0.15 * (_minjerk((t - 5) / 3) - _minjerk((t - 12) / 3))  # lift, lower
        p[:, 0] += 0.10 * _minjerk((t - 8) / 4)  # carry
        p[:, 1] -= 0.15 * _minjerk((t - 16) / 3)  # retreat
        return p

    pw = wrist(tw) + rng.normal(0, 0.00018, (tw.size, 3))
    qw = (Rotation.from_rotvec(rng.normal(0, np.deg2rad(0.5), (tw.size, 3))) * R).as_quat()
    close = _minjerk(tg - 3.0) - _minjerk(tg - 15.0)
    q_power = 0.6 * GRASP_PROTOTYPES["power_cylindrical"]
    q_right = np.outer(close, q_power) + rng.normal(0, np.deg2rad(1.5), (tg.size, 20))
    pl = np.array([0.3, 0.5, 1.1]) + 0.08 * np.sin(np.outer(tw, [0.3, 0.5, 0.2]))
    ql = Rotation.from_rotvec(np.outer(0.2 * np.sin(tw), [0.3, 1.0, 0.2])).as_quat()
    amp = 0.3 * (1 - np.cos(np.outer(tg, rng.uniform(0.2, 1.0, 20))))
    q_left = HumanHand("left").clip(GRASP_PROTOTYPES["relaxed"] + amp)
    forces = {
        "right": np.outer(np.interp(tw, tg, close), [3, 2, 2, 1.5, 1])
        + rng.normal(0, 0.05, (tw.size, 5)),
        "left": np.abs(rng.normal(0, 0.05, (tw.size, 5))),
    }
    pc = wrist(np.clip(tv, 3.0, 16.0)) + R.apply(T_wrist_cyl)
    ps = np.tile([0.9, 0.4, 0.721], (tv.size, 1)) + rng.normal(0, 0.001, (tv.size, 3))
    ident = np.tile([0.0, 0.0, 0.0, 1.0], (tv.size, 1))
    meta = {"task": "bench_ingest", "demo_id": "d00", "set": "initial", "seed": seed}
    with RecordingWriter(path, meta, scene_yaml=yaml.safe_dump(SCENE)) as w:
        w.write_wrist("right", tw, pw, qw)
        w.write_wrist("left", tw, pl, ql)
        w.write_glove("right", tg, q_right)
        w.write_glove("left", tg, q_left)
        for side, f in forces.items():
            w.write_forces(side, tw, np.clip(f, 0, None))
        w.write_objects(tv, {"cylinder": (pc, ident), "salt": (ps, ident)})
    return path


PHASES = ("read", "resample", "fk", "contacts", "grasp", "velocities", "write")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(REPO / "benchmarks" / "out" / "ingest.csv"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument(
        "--teacher",
        metavar="TASK",
        help="benchmark demo_000 of TASK synthesized by pbd.teacher instead (e.g. pour_in)",
    )
    args = ap.parse_args(argv)
    rows: list[dict] = []
    scene = None
    with tempfile.TemporaryDirectory() as d:
        if args.teacher:
            from pbd.learning import task_params
            from pbd.tasks import load_task, task_path
            from pbd.teacher import synthesize

            raw = synthesize(load_task(task_path(args.teacher)), "initial", 1, out_dir=d)[0]
            scene = task_params(args.teacher)["scene"]
        else:
            raw = write_demo(Path(d) / "demo.mcap")
        clf = default_grasp_classifier()
        runs = []
        for i in range(1 + args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            rep = ingest(raw, Path(d) / "derived.mcap", classifier=clf, scene_path=scene)
            total, ctotal = time.perf_counter() - t0, time.process_time() - c0
            runs.append(
                {
                    **{k: (v, rep.cpu_timings[k]) for k, v in rep.timings.items()},
                    "total": (total, ctotal),
                }
            )
            if i == 0:
                print(rep.summary())
        for phase in (*PHASES, "total"):
            w0, c0 = runs[0][phase]
            rows.append({"run": "cold", "phase": phase, "seconds": w0, "cpu_seconds": c0})
            warm = np.median([r[phase] for r in runs[1:]], axis=0)
            rows.append({"run": "warm", "phase": phase, "seconds": warm[0], "cpu_seconds": warm[1]})
        t0, c0 = time.perf_counter(), time.process_time()
        der = read_derived(Path(d) / "derived.mcap")
        rows.append(
            {
                "run": "warm",
                "phase": "read_derived",
                "seconds": time.perf_counter() - t0,
                "cpu_seconds": time.process_time() - c0,
            }
        )
        t0 = time.perf_counter()
        task = ["--task", args.teacher] if args.teacher else []
        subprocess.run(
            [
                sys.executable,
                "-m",
                "stages.ingest",
                str(raw),
                "--out",
                str(Path(d) / "c.mcap"),
                *task,
            ],
            cwd=REPO,
            check=True,
            capture_output=True,
        )
        rows.append(
            {
                "run": "cli",
                "phase": "total",
                "seconds": time.perf_counter() - t0,
                "cpu_seconds": np.nan,
            }
        )
        info = (
            f"steps={rep.steps} contacts={rep.n_contacts} "
            f"contact_steps={np.unique(der.contacts.step).size} bodies={len(rep.contact_bodies)}"
        )
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=["run", "phase", "seconds", "cpu_seconds"])
        wr.writeheader()
        wr.writerows(
            {**r, "seconds": f"{r['seconds']:.4f}", "cpu_seconds": f"{r['cpu_seconds']:.4f}"}
            for r in rows
        )
    print(info)
    for r in rows:
        print(
            f"{r['run']:>5} {r['phase']:<12} {r['seconds']:.3f} s wall {r['cpu_seconds']:.3f} s cpu"
        )
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
