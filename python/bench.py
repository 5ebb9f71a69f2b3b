"""The README's Python speed figures, measured in one process with an optimised build
(`pip install ./python`, then `python -P python/bench.py [MESH_UM] [RUNS]`: `-P` so that the
installed package is imported, not the source tree's beside this file). Medians throughout.

1. tip_path over 10^6 samples from Python against the Rust batch path (`Linkage::evaluate_batch`,
   the closed form's throughput in the README's Benchmarks, warm output buffers) on the same array,
   timed inside the extension without Python: the two alternate, 21 pairs, in this one run.
2. What calling `simulate` adds over the run itself: its wall time minus the run's own, timed
   inside the extension as the CLI runs it (same scene: one stroke of the default scene, 4 µm mesh
   by default), then what reading `.steps` (pyarrow's import and the Parquet decoding) adds.
   The process-level comparison with the CLI is farm-bench's (README, Python).
"""

import statistics
import sys
import time

import numpy as np

import microlancet as ml
from microlancet import _native

link = ml.Linkage.paper()
du = np.random.default_rng(1).uniform(-20.0, 0.0, 1_000_000)

py_s, rs_s = [], []
link.tip_path(du)  # warm-up: the thread's ρ_k scratch
for _ in range(21):
    t0 = time.perf_counter()
    link.tip_path(du)
    py_s.append(time.perf_counter() - t0)
    rs_s.append(_native.batch_seconds(link._native, du, 1)[0])
ratios = [p / r for p, r in zip(py_s, rs_s)]
py_med, rs_med = statistics.median(py_s), statistics.median(rs_s)
print(
    f"tip_path, 1e6 samples, median of 21 alternating pairs: Python {py_med * 1e3:.2f} ms ({1 / py_med:.1f} million Δu/s), "
    f"Rust batch {rs_med * 1e3:.2f} ms ({1 / rs_med:.1f} million Δu/s): ratio {statistics.median(ratios):.3f} (pairs {min(ratios):.3f} to {max(ratios):.3f})"
)

mesh_um = float(sys.argv[1]) if len(sys.argv) > 1 else 4.0
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
scene = ml.Scene.default().with_values({"cutting.mesh_um": mesh_um, "stroke.strokes": 1})
over, steps_read = [], []
for _ in range(runs):
    core = _native.simulate_core_seconds(scene._native)
    t0 = time.perf_counter()
    run = ml.simulate(scene)
    total = time.perf_counter() - t0
    t1 = time.perf_counter()
    rows = run.steps.num_rows
    steps_read.append(time.perf_counter() - t1)
    over.append(total - core)
    print(f"simulate: {total:.3f} s, the run alone {core:.3f} s: Python adds {1e3 * (total - core):.1f} ms; .steps {1e3 * steps_read[-1]:.1f} ms ({rows} rows)")
print(f"median over {runs}: simulate adds {1e3 * statistics.median(over):.1f} ms; the first .steps (pyarrow's import) {1e3 * steps_read[0]:.1f} ms, later ones {1e3 * statistics.median(steps_read[1:] or steps_read):.1f} ms")
