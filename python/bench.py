"""The README's Python speed figures, measured in one process (run with an optimised build:
`pip install ./python`, then `python python/bench.py`).

1. tip_path over 10^6 samples from Python against the Rust batch path (`Linkage::evaluate_batch`,
   the closed form's throughput in the README's Benchmarks) on the same array, timed inside the
   extension without Python: best of 7 each.
2. What `simulate` adds over the CLI: its wall time minus the run's own, timed inside the
   extension as the CLI runs it (same scene: one stroke of the default scene on a 2 µm mesh).
"""

import sys
import time

import numpy as np

import microlancet as ml
from microlancet import _native

link = ml.Linkage.paper()
du = np.random.default_rng(1).uniform(-20.0, 0.0, 1_000_000)


def best_of(f, n=7):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


best_py = best_of(lambda: link.tip_path(du))
best_rs = _native.batch_seconds(link._native, du, 7)
print(f"tip_path, 1e6 samples: Python {best_py * 1e3:.2f} ms ({1e6 / best_py / 1e6:.1f} million Δu/s), Rust batch {best_rs * 1e3:.2f} ms ({1e6 / best_rs / 1e6:.1f} million Δu/s): ratio {best_py / best_rs:.2f}")

mesh_um = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
scene = ml.Scene.default().with_values({"cutting.mesh_um": mesh_um, "stroke.strokes": 1})
over = []
for _ in range(runs):
    core = _native.simulate_core_seconds(scene._native)
    t0 = time.perf_counter()
    run = ml.simulate(scene)
    total = time.perf_counter() - t0
    over.append(total - core)
    print(f"simulate: {total:.3f} s, the run alone {core:.3f} s: Python adds {1e3 * (total - core):.1f} ms ({run.steps.num_rows} steps)")
print(f"median overhead {1e3 * sorted(over)[len(over) // 2]:.1f} ms")
