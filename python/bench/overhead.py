"""The package's overhead against the same work in Rust (docs/PERFORMANCE.md, "Python").

    EGORADAR_BIN=target/release/egoradar python python/bench/overhead.py [--reps 7] [--frames 30]

Simulate: `Scene.simulate` against `egoradar simulate` (whole process: start-up, scene load,
synthesis, and also its .bin/CSV encoding and writing, which the package does not do).
Estimate: `read_bin` + `estimate` (all methods, with the capture's IMU) against
`egoradar estimate DIR --out FILE` (whole process: read, decode, estimate, CSV). Runs are
interleaved, `reps` of each; the median wall time is reported, per thread count.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import egoradar

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "scenes" / "paper" / "refl_2static_1dynamic.toml"


def wall(f) -> float:
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--frames", type=int, default=30)
    a = ap.parse_args()
    cli = os.environ.get("EGORADAR_BIN", str(ROOT / "target" / "release" / "egoradar"))
    scene = egoradar.Scene.from_file(SCENE)
    with tempfile.TemporaryDirectory() as tmp:
        cap = Path(tmp) / "cap"
        for threads in (1, 2):
            env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
            run = lambda *args: subprocess.run([cli, *args], env=env, check=True, capture_output=True)
            t_py_sim, t_cli_sim, t_py_est, t_cli_est = [], [], [], []
            for _ in range(a.reps):
                t_cli_sim.append(wall(lambda: run("simulate", str(SCENE), "--out", str(cap),
                                                  "--frames", str(a.frames), "--seed", "1")))
                t_py_sim.append(wall(lambda: scene.simulate(frames=a.frames, seed=1, threads=threads)))
                t_cli_est.append(wall(lambda: run("estimate", str(cap), "--out", str(Path(tmp) / "e.csv"))))

                def py_est():
                    c = egoradar.read_capture(cap)
                    egoradar.estimate(c["adc"], c["cfg"], imu=c["imu"], threads=threads)

                t_py_est.append(wall(py_est))
            for what, py, rs in (("simulate", t_py_sim, t_cli_sim), ("estimate", t_py_est, t_cli_est)):
                p, r = statistics.median(py), statistics.median(rs)
                print(f"{what:8s} threads={threads}  python {p * 1e3:8.1f} ms  cli {r * 1e3:8.1f} ms  "
                      f"ratio {p / r:5.3f}  ({a.frames} frames, median of {a.reps})")


if __name__ == "__main__":
    main()
