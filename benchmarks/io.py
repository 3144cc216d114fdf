"""Benchmark of pbd.io: write, read, resample a synthetic 20 s two-hand demonstration.

Streams as in DESIGN §4.1: two wrists and two tactile hands at 100 Hz, two gloves at 90 Hz,
vision at 15 Hz with 5 objects. Also writes and reads the derived file (§4.2, format
``pbd.derived/2``) with the velocities and the 10 fingertip frames ingest writes.

Usage::

    python benchmarks/io.py [--out benchmarks/out/io.csv] [--repeats 3] [--duration 20]

The CSV has one row per (step, repeat): ``step, repeat, seconds, cpu_seconds, file_bytes,
messages`` (wall and CPU time: the machine is shared, so CPU time is the steadier number;
``messages`` is the message count of the file the step writes or reads).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from mcap.reader import make_reader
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


def _fingertips(synced, seed: int) -> dict[str, np.ndarray]:
    """10 smoothly moving frames (m, 4, 4) standing in for the hand FK of ingest."""
    rng = np.random.default_rng(seed)
    t = synced.times
    out = {}
    for side in ("left", "right"):
        for finger in ("thumb", "index", "middle", "ring", "little"):
            T = np.tile(np.eye(4), (t.size, 1, 1))
            T[:, :3, :3] = Rotation.from_rotvec(np.outer(t, rng.normal(size=3))).as_matrix()
            T[:, :3, 3] = 0.05 * np.sin(np.outer(t, rng.uniform(0.5, 2.0, 3))) + [0.3, 0, 0.9]
            out[f"{side}/{finger}.tip"] = T
    return out


def _messages(path: Path) -> int:
    with open(path, "rb") as f:
        return make_reader(f).get_summary().statistics.message_count


def run(duration: float, repeats: int, workdir: Path) -> pd.DataFrame:
    s = synth_streams(duration, seed=0)
    rows = []
    raw, derived = workdir / "demo.mcap", workdir / "derived.mcap"

    def timed(fn, *args, **kw):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn(*args, **kw)
        return out, time.perf_counter() - t0, time.process_time() - c0

    for r in range(repeats):
        _, w_wr, c_wr = timed(write_demo, raw, s)
        rec, w_rd, c_rd = timed(read_recording, raw)
        synced, w_rs, c_rs = timed(resample, rec)
        vel = stream_velocities(synced)
        tips = _fingertips(synced, seed=1)
        _, w_wd, c_wd = timed(write_derived, derived, synced, fingertips=tips, velocities=vel)
        _, w_rdd, c_rdd = timed(read_derived, derived)
        raw_b, der_b = raw.stat().st_size, derived.stat().st_size
        n_raw, n_der = _messages(raw), _messages(derived)
        rows += [
            ("write_recording", r, w_wr, c_wr, raw_b, n_raw),
            ("read_recording", r, w_rd, c_rd, raw_b, n_raw),
            ("resample_100hz", r, w_rs, c_rs, raw_b, n_raw),
            ("read_and_resample", r, w_rd + w_rs, c_rd + c_rs, raw_b, n_raw),
            ("write_derived", r, w_wd, c_wd, der_b, n_der),
            ("read_derived", r, w_rdd, c_rdd, der_b, n_der),
        ]
    cols = ["step", "repeat", "seconds", "cpu_seconds", "file_bytes", "messages"]
    return pd.DataFrame(rows, columns=cols)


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
        median_cpu_s=("cpu_seconds", "median"),
        file_bytes=("file_bytes", "first"),
        messages=("messages", "first"),
    )
    print(summary.to_string())
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
