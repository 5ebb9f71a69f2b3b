"""The same inputs through Python and through the CLI's JSON give the same numbers, bit for bit
(the same library code runs; JSON floats round-trip exactly)."""

from __future__ import annotations

import json
import subprocess
import tempfile

import numpy as np
import pyarrow.parquet as pq

import microlancet as ml


def run_cli(cli, *args, ok=(0, 1)):
    # In a scratch folder: a scene's [output] paths (the default's summary JSON) are relative.
    p = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, cwd=tempfile.mkdtemp())
    assert p.returncode in ok, p.stderr
    return p


def test_simulate_summary_and_steps_equal_the_cli(cli, cheap_scene, cheap_run, tmp_path):
    scene_file = tmp_path / "cheap.toml"
    scene_file.write_text(cheap_scene.toml)
    table = tmp_path / "steps.parquet"
    out = run_cli(cli, "simulate", scene_file, "--format", "json", "--no-record", "--parquet", table)
    assert json.loads(out.stdout) == cheap_run.summary
    cli_steps = pq.read_table(table)
    assert cli_steps.column_names == cheap_run.steps.column_names
    assert cli_steps.equals(cheap_run.steps)
    assert cheap_run.steps.num_rows == cheap_scene.total_steps == 2000


def test_analyze_equals_the_cli(cli):
    out = run_cli(cli, "analyze", "--format", "json", "--du-min", "-30", "--du-max", "5", "--steps", "8", "--isa", "1.2:-3.71", "--isa", "0.5:-1.5", ok=(0,))
    py = ml.analyze(du_min_um=-30, du_max_um=5, steps=8, isa=[(1.2, -3.71), (0.5, -1.5)])
    assert py == json.loads(out.stdout)


def test_clearance_equals_the_cli(cli):
    out = run_cli(cli, "clearance", "--format", "json", "--min-margin", "5", "--monte-carlo", "16", "--seed", "3")
    py = ml.clearance(ml.Scene.default(), min_margin_um=5, monte_carlo=16, seed=3)
    assert py == json.loads(out.stdout)


def test_verify_equals_the_cli_and_reports_each_rapier_step(cli):
    out = run_cli(cli, "verify", "--format", "json", "--k", "1.2e-6")
    calls = []
    py = ml.verify(k_Nm_per_rad=1.2e-6, progress=lambda n, total: calls.append((n, total)))
    assert py == json.loads(out.stdout)
    # Every step of the stroke and of the force-driven run, counted from the report's own timing.
    dt = py["step"]["dt_s"]
    steps = round(py["stroke_period_s"] / dt) + int(np.ceil(py["force_driven"]["duration_s"] / dt))
    assert sum(n for n, _ in calls) == steps and {t for _, t in calls} == {steps}, (calls[-3:], steps)


def test_tip_path_and_rho_k_are_the_analyze_path_rows(cli):
    # The CLI's path rows (tip_um, rho_k) at its Δu samples, against tip_path and rho_k there.
    report = json.loads(run_cli(cli, "analyze", "--format", "json", "--du-min", "-20", "--du-max", "0", "--steps", "21", ok=(0,)).stdout)
    du = np.array([row["du_um"] for row in report["path"]])
    link = ml.Linkage.paper()
    tip = link.tip_path(du)
    assert tip.shape == (21, 2) and tip.dtype == np.float64
    np.testing.assert_array_equal(tip, np.array([row["tip_um"] for row in report["path"]]))
    np.testing.assert_array_equal(link.rho_k(du), np.array([row["rho_k"] for row in report["path"]]))
    np.testing.assert_array_equal(link.input_force_mN(du), np.array([row["input_force_mN"] for row in report["path"]]))


def test_isa_reproduces_the_analyze_isa_rows(cli):
    report = json.loads(run_cli(cli, "analyze", "--format", "json", ok=(0,)).stdout)
    for row in report["isa"]:
        k = ml.Linkage.paper().isa([row["force_mN"]], [row["du_um"]], hinges=row["hinges"])
        assert k[0] == row["k_Nm_per_rad"]


def test_study_shard_equals_the_cli_table(cli, tmp_path):
    study = ml.__file__  # noqa: F841 (the path below is the repository's)
    from conftest import ROOT

    path = ROOT / "scenes" / "lumen-study.toml"
    out = tmp_path / "shard.parquet"
    run_cli(cli, "study", path, "--shard", "0/250", "--out", out, ok=(0,))
    calls = []
    py = ml.study(path, shard=(0, 250), progress=lambda n, total: calls.append((n, total)))
    assert py.num_rows == 4
    assert sum(n for n, _ in calls) == 4 and {t for _, t in calls} == {4}, calls
    assert py.equals(pq.read_table(out))
