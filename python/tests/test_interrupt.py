"""Ctrl-C during the long runs: KeyboardInterrupt soon after, and nothing left written."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from conftest import ROOT

# The child restores Python's own Ctrl-C handler first, as an interactive Python has it: a child of
# a background job of a non-interactive shell (CI runs pytest beside the fast tier) inherits SIGINT
# ignored, and Python then installs no handler at all. The progress callback prints "running" once,
# so that the signal comes while the run is under way (not while it starts or once it is done).
PRELUDE = r"""
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
import microlancet as ml
said = []
def progress(*_):
    if not said:
        said.append(1)
        print("running", flush=True)
try:
"""
EPILOGUE = r"""
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def interrupt(call: str, env: dict | None = None, wait_s: float = 0.5):
    """Runs `call` (one line using `progress`) in a child Python, sends SIGINT once it reports
    progress (and `wait_s` later), and returns (exit code, stdout + stderr, seconds it took to stop)."""
    script = PRELUDE + "    " + call + EPILOGUE
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    first = p.stdout.readline().strip()
    assert first == "running", first + p.stdout.read() + p.stderr.read()
    time.sleep(wait_s)
    os.kill(p.pid, signal.SIGINT)
    start = time.monotonic()
    out, err = p.communicate(timeout=120)
    return p.returncode, out + err, time.monotonic() - start


def test_sigint_during_simulate_raises_keyboard_interrupt_and_leaves_nothing(tmp_path):
    # Three strokes on a 4 µm mesh take tens of seconds; 3 s in is past the recording's opening.
    rec = tmp_path / "run.rrd"
    call = f'ml.simulate(ml.Scene.default().with_values({{"cutting.mesh_um": 4.0, "stroke.strokes": 3}}), record={str(rec)!r}, progress=progress)'
    code, text, waited = interrupt(call, wait_s=3.0)
    assert code == 130 and "KeyboardInterrupt" in text, text
    print(f"stopped {waited:.3f} s after SIGINT")
    assert waited < 5.0, waited
    assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())


def test_sigint_during_verify_raises_keyboard_interrupt_within_a_step():
    # A tenth of the seed's stiffness: the stroke lasts ten times longer (VerifyConfig::scaled_to),
    # tens of thousands of Rapier steps; the stop is checked at each one.
    code, text, waited = interrupt("ml.verify(k_Nm_per_rad=5.65e-8, progress=progress)")
    assert code == 130 and "KeyboardInterrupt" in text, text
    print(f"stopped {waited:.3f} s after SIGINT")
    assert waited < 2.0, waited


def test_sigint_during_study_raises_keyboard_interrupt_and_removes_its_scratch(tmp_path):
    # The whole 1000-case study on one thread (minutes in this build); its scaled designs go to a
    # scratch folder in the temp folder, which must be gone afterwards.
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = dict(os.environ, TMPDIR=str(tmp))
    code, text, waited = interrupt('ml.study("scenes/lumen-study.toml", threads=1, progress=progress)', env=env)
    assert code == 130 and "KeyboardInterrupt" in text, text
    print(f"stopped {waited:.3f} s after SIGINT")
    assert waited < 5.0, waited
    assert list(tmp.iterdir()) == [], list(tmp.iterdir())
