"""Shared fixtures: the CLI binary the Python results are compared with, and one cheap run."""

from __future__ import annotations

import os
import pathlib
import shutil

import pytest

import microlancet as ml

ROOT = pathlib.Path(__file__).resolve().parents[2]

# One stroke of the default scene on a 4 µm mesh: 2000 steps (the fewest the 200 Hz stroke is
# verified with is 1827), ~2 s in the CLI's test build, ~20 s in the bindings' dev build.
CHEAP = {"cutting.mesh_um": 4.0, "stroke.strokes": 1}


def cli_path() -> pathlib.Path:
    """The `microlancet` binary: $MICROLANCET_CLI, else the workspace's target/debug build."""
    env = os.environ.get("MICROLANCET_CLI")
    path = pathlib.Path(env) if env else ROOT / "target" / "debug" / "microlancet"
    if not path.exists():
        found = shutil.which("microlancet")
        if found:
            return pathlib.Path(found)
        pytest.fail(f"no microlancet CLI at {path}: run `cargo test --no-run` (or `cargo build`) at the root, or set MICROLANCET_CLI")
    return path


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    return cli_path()


@pytest.fixture(scope="session")
def cheap_scene() -> ml.Scene:
    return ml.Scene.default().with_values(CHEAP)


@pytest.fixture(scope="session")
def cheap_run(cheap_scene):
    return ml.simulate(cheap_scene)
