"""Bad input: InputError with the file's key and line; shapes, dtypes, NaN, missing paths."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import microlancet as ml

from conftest import cli_path


def line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if line.strip().startswith(needle))


def test_input_error_names_key_and_line_of_a_file(tmp_path):
    text = ml.Scene.default().toml.replace("mesh_um = 1.0", "mesh_um = -2.0")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ml.InputError) as err:
        ml.Scene.load(path)
    e = err.value
    assert e.key == "cutting.mesh_um"
    assert e.line == line_of(text, "mesh_um =")
    assert e.file == str(path)
    assert e.hint
    # The CLI's message, after its "error: ".
    p = subprocess.run([str(cli_path()), "simulate", str(path), "--no-record"], capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip() == f"error: {e}"


def test_with_values_keeps_the_lines_and_names_the_key():
    scene = ml.Scene.default()
    with pytest.raises(ml.InputError) as err:
        scene.with_values({"sim.steps_per_stroke": 100})
    assert err.value.key == "sim.steps_per_stroke"
    assert err.value.line == line_of(scene.toml, "steps_per_stroke =")


def test_with_values_sets_the_key():
    scene = ml.Scene.default().with_values({"cutting.mesh_um": 4, "stroke.strokes": 2})
    assert scene.total_steps == 2 * 2000
    assert "mesh_um = 4.0" in scene.toml


def test_unknown_key_is_an_input_error():
    with pytest.raises(ml.InputError) as err:
        ml.Scene.default().with_values({"cutting.mesh": 4.0})
    assert "mesh" in str(err.value)


def test_missing_paths_raise_file_not_found(tmp_path):
    for call in (ml.Scene.load, ml.Linkage.from_file, ml.study):
        with pytest.raises(FileNotFoundError):
            call(tmp_path / "nope.toml")


def test_arrays_of_the_wrong_shape_or_dtype_name_the_argument():
    link = ml.Linkage.paper()
    with pytest.raises(ValueError, match="du_um"):
        link.tip_path(np.zeros((3, 2)))
    with pytest.raises(TypeError, match="du_um"):
        link.tip_path(np.array(["a", "b"]))
    with pytest.raises(TypeError, match="du_um"):
        link.rho_k(np.array([1j]))
    with pytest.raises(ValueError, match="force_mN and du_um"):
        link.isa([1.0, 2.0], [-1.0])


def test_non_finite_values_name_the_index():
    link = ml.Linkage.paper()
    with pytest.raises(ValueError, match=r"du_um\[2\] = NaN"):
        link.tip_path([0.0, -1.0, np.nan])
    with pytest.raises(ValueError, match=r"du_um\[1\] = inf"):
        link.rho_k([0.0, np.inf])
    with pytest.raises(ValueError, match=r"force_mN\[0\]"):
        link.isa([np.nan], [-1.0])


def test_outside_the_assembling_range_names_index_and_range():
    link = ml.Linkage.paper()
    lo, hi = link.du_range_um
    with pytest.raises(ValueError, match=r"du_um\[1\].*assembling range"):
        link.tip_path([0.0, lo - 1.0])


def test_a_failed_check_is_not_an_exception():
    # A required margin beyond the lumen's radius cannot be met: passed is False.
    report = ml.clearance(ml.Scene.default(), min_margin_um=5000.0)
    assert report["passed"] is False
