"""Ctrl-C during simulate: KeyboardInterrupt, and no temporary file left."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

# The child restores Python's own Ctrl-C handler first, as an interactive Python has it: a child of
# a background job of a non-interactive shell (CI runs pytest beside the fast tier) inherits SIGINT
# ignored, and Python then installs no handler at all.
SCRIPT = r"""
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
import microlancet as ml
scene = ml.Scene.default().with_values({"cutting.mesh_um": 4.0, "stroke.strokes": 3})
print("started", flush=True)
try:
    ml.simulate(scene, record=sys.argv[1], progress=lambda f: None)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def test_sigint_during_simulate_raises_keyboard_interrupt_and_leaves_nothing(tmp_path):
    rec = tmp_path / "run.rrd"
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, str(rec)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    # Well inside the run (3 strokes take tens of seconds), past the recording's opening.
    time.sleep(3.0)
    os.kill(p.pid, signal.SIGINT)
    start = time.monotonic()
    out, err = p.communicate(timeout=60)
    waited = time.monotonic() - start
    assert p.returncode == 130, err
    assert "KeyboardInterrupt" in out, out + err
    assert waited < 5.0, waited
    assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())
