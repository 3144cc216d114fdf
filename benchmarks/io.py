"""Benchmark of pbd.io: write, read, resample a synthetic 20 s two-hand demonstration.

Streams as in DESIGN §4.1: two wrists and two tactile hands at 100 Hz, two gloves at 90 Hz,
vision at 15 Hz with 5 objects. Also writes and reads the derived file (§4.2).

Usage::

    python benchmarks/io.py [--out benchmarks/out/io.csv] [--repeats 3] [--duration 20]

The CSV has one row per (step, repeat): ``step, repeat, seconds, file_bytes, messages``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from pbd.io import (
    RecordingWriter,
    read_derived,
    read_recording,
    resample,
    stream_velocities,
    write_derived,
)


def synth_streams(duration: float, seed: int) -> dict:
    """Smooth random streams of a two-hand demonstration (arrays per stream)."""
    rng = np.random.default_rng(seed)
    tw, tg, tv = (np.arange(0.0, duration, dt) for dt in (0.01, 1 / 90, 1 / 15))
    out: dict = {"tw": tw, "tg": tg, "tv": tv, "wrist": {}, "glove": {}, "forces": {}}
    for side in ("left", "right"):
        p = 0.1 * np.sin(np.outer(tw, rng.uniform(0.5, 2.0, 3))) + [0.3, 0.0, 0.9]
        q = Rotation.from_rotvec(np.outer(tw, rng.normal(size=3))).as_quat()
        out["wrist"][side] = (p, q)
        out["glove"][side] = 0.5 * (1 - np.cos(np.outer(tg, rng.uniform(0.5, 3.0, 20))))
        out["forces"][side] = np.clip(3 * np.sin(np.outer(tw, rng.uniform(0.5, 2, 5))), 0, None)
    out["objects"] = {
        f"object{i}": (
            np.outer(tv, rng.normal(scale=0.02, size=3)) + [0.5, 0.1 * i, 0.8],
            Rotation.from_rotvec(np.outer(tv, rng.normal(scale=0.2, size=3))).as_quat(),
        )
        for i in range(5)
    }
    return out


def write_demo(path: Path, s: dict) -> None:
    demo = {"task": "benchmark", "demo_id": "b01", "set": "initial", "seed": 0}
    with RecordingWriter(path, demo, scene_yaml="objects: []\n") as w:
        for side in ("left", "right"):
            w.write_wrist(side, s["tw"], *s["wrist"][side])
            w.write_glove(side, s["tg"], s["glove"][side])
            w.write_forces(side, s["tw"], s["forces"][side])
        w.write_objects(s["tv"], s["objects"])


def run(duration: float, repeats: int, workdir: Path) -> pd.DataFrame:
    s = synth_streams(duration, seed=0)
    n_msgs = 4 * s["tw"].size + 2 * s["tg"].size + s["tv"].size
    rows = []
    raw, derived = workdir / "demo.mcap", workdir / "derived.mcap"
    for r in range(repeats):
        t0 = time.perf_counter()
        write_demo(raw, s)
        t1 = time.perf_counter()
        rec = read_recording(raw)
        t2 = time.perf_counter()
        synced = resample(rec)
        t3 = time.perf_counter()
        vel = stream_velocities(synced)
        write_derived(derived, synced, velocities=vel)
        t4 = time.perf_counter()
        read_derived(derived)
        t5 = time.perf_counter()
        raw_b, der_b = raw.stat().st_size, derived.stat().st_size
        n_der = synced.times.size * (1 + len(synced.streams()) - len(synced.objects) + 1 + len(vel))
        rows += [
            ("write_recording", r, t1 - t0, raw_b, n_msgs),
            ("read_recording", r, t2 - t1, raw_b, n_msgs),
            ("resample_100hz", r, t3 - t2, raw_b, n_msgs),
            ("read_and_resample", r, t3 - t1, raw_b, n_msgs),
            ("write_derived", r, t4 - t3, der_b, n_der),
            ("read_derived", r, t5 - t4, der_b, n_der),
        ]
    return pd.DataFrame(rows, columns=["step", "repeat", "seconds", "file_bytes", "messages"])


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/out/io.csv"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="demo length, s")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        df = run(args.duration, args.repeats, Path(tmp))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_csv = tempfile.mkstemp(dir=args.out.parent, suffix=".csv.tmp")
    with os.fdopen(fd, "w") as f:
        df.to_csv(f, index=False)
    os.replace(tmp_csv, args.out)
    summary = df.groupby("step", sort=False).agg(
        median_s=("seconds", "median"),
        file_bytes=("file_bytes", "first"),
        messages=("messages", "first"),
    )
    print(summary.to_string())
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
