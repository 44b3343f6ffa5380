"""Throughput of arealight from Python against the Rust kernel, in one session.

10^6 shading points on a 1000 x 1000 grid under a 1 x 1 quad light, n = 64,
Chebyshev (tolerance 1e-6), all cores: `Kernel.shade` on float64 and on
float32 arrays, in alternation with the Rust kernel's own run of the same job
(`crates/arealight-py/examples/throughput.rs`, run as a separate process that
reports its own time), so that the machine's noise falls on all three alike.
Prints the medians and the ratios to the Rust median.

    cargo build --release -p arealight-py --example throughput
    python examples/python/throughput.py [--repeats 7] [--rust PATH]
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import time

import numpy as np

import arealight

ROOT = pathlib.Path(__file__).resolve().parents[2]
GRID = 1000
QUAD = np.array([[-0.5, -0.5, 2.0], [-0.5, 0.5, 2.0], [0.5, 0.5, 2.0], [0.5, -0.5, 2.0]])
EYE = np.array([0.7, -2.5, 1.5])


def grid_points():
    """The Rust example's points, to the bit: (GRID*GRID, 3) positions and views."""
    c = -2 + 4 * (np.arange(GRID) + 0.5) / GRID
    x, y = np.meshgrid(c, c, indexing="ij")
    points = np.stack([x.ravel(), y.ravel(), np.zeros(GRID * GRID)], axis=-1)
    return points, EYE - points


def rust_run(binary: str):
    """One timed run of the Rust kernel, after one untimed run in the same
    process (its thread pool started, its pages touched): (seconds, checksum)."""
    out = subprocess.run([binary, "2"], capture_output=True, text=True, check=True).stdout
    last = out.splitlines()[-1].split()
    return float(last[1]), float(last[3])


def python_run(kernel, points, normals, views):
    """One timed Kernel.shade call: (seconds, checksum)."""
    started = time.perf_counter()
    d, s = kernel.shade(QUAD, points, normals, views)
    seconds = time.perf_counter() - started
    return seconds, float(np.cumsum(d)[-1] + np.cumsum(s)[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    default_rust = os.environ.get(
        "AREALIGHT_THROUGHPUT", str(ROOT / "target" / "release" / "examples" / "throughput")
    )
    parser.add_argument("--rust", default=default_rust, help="the Rust example's binary")
    args = parser.parse_args()

    points, views = grid_points()
    normals = np.tile([0.0, 0.0, 1.0], (GRID * GRID, 1))
    inputs = {
        "float64": (points, normals, views),
        "float32": tuple(a.astype(np.float32) for a in (points, normals, views)),
    }
    kernel = arealight.Kernel(64.0)
    python_run(kernel, *inputs["float64"])  # warm up the pages and the pool
    times = {"rust": [], "float64": [], "float32": []}
    sums = {}
    for _ in range(args.repeats):
        seconds, sums["rust"] = rust_run(args.rust)
        times["rust"].append(seconds)
        for name, arrays in inputs.items():
            seconds, sums[name] = python_run(kernel, *arrays)
            times[name].append(seconds)
    if sums["rust"] != sums["float64"]:
        raise SystemExit(f"checksums differ: rust {sums['rust']!r}, python {sums['float64']!r}")
    rust = statistics.median(times["rust"])
    print(f"{GRID * GRID} points, quad light, n = 64, chebyshev, {os.cpu_count()} cores, "
          f"medians of {args.repeats} alternating runs")
    print(f"{'':<22} {'median s':>9} {'M points/s':>11} {'time / Rust':>12}")
    for name, label in [("rust", "Rust kernel (rayon)"), ("float64", "Python, float64 input"),
                        ("float32", "Python, float32 input")]:
        median = statistics.median(times[name])
        print(f"{label:<22} {median:9.4f} {GRID * GRID / median / 1e6:11.3f} {median / rust:12.3f}")
    print(f"checksum (sum of D and S): {sums['rust']!r} from Rust and from Python float64")


if __name__ == "__main__":
    main()
