"""microlancet: the compliant MEMS micro-lancet for atherectomy, from Python.

A thin layer over the Rust library, as the ``microlancet`` command line is: the same numbers,
the same JSON (as dicts), the same tables (as ``pyarrow.Table``; ``.to_pandas()`` is one call
away), the same error messages.

Units are in the names: µm (``_um``), mN (``_mN``), N·m/rad (``_Nm_per_rad``), s, Hz.

    >>> import numpy as np, microlancet as ml
    >>> link = ml.Linkage.paper()
    >>> tip = link.tip_path(np.linspace(-20.0, 0.0, 5))   # (5, 2) µm, seed frame
    >>> scene = ml.Scene.default().with_values({"cutting.mesh_um": 4.0, "sim.steps_per_stroke": 200})
    >>> run = ml.simulate(scene)
    >>> run.summary["checks"], run.steps.to_pandas().head()
"""

from __future__ import annotations

import io
import json
import math
import os
from typing import TYPE_CHECKING, Any, Callable, Iterable, Mapping

from . import _native
from ._errors import Error, InputError

# numpy and pyarrow are imported where first needed, not here: together they take longer to import
# than the 50 ms a run may add over the CLI (README, Python), and a run that only reads its summary
# needs neither.
if TYPE_CHECKING:
    import numpy as np

__all__ = [
    "Error",
    "InputError",
    "Linkage",
    "Scene",
    "SimulationResult",
    "simulate",
    "clearance",
    "analyze",
    "verify",
    "study",
]


def _path(path: str | os.PathLike[str], name: str = "path") -> str:
    """A path that exists, as text; FileNotFoundError otherwise."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{name}: expected a path (str or os.PathLike), got {type(path).__name__}")
    text = os.fspath(path)
    if not os.path.exists(text):
        raise FileNotFoundError(2, f"{text}: cannot read; hint: check the path and that the file exists and is readable", text)
    return text


def _array(values: Any, name: str) -> np.ndarray:
    """``values`` as a contiguous 1-D float64 array; TypeError/ValueError naming ``name``.

    A scalar counts as one sample; integer arrays are converted; complex, bool, object and
    string arrays are refused. Non-finite entries are refused by the native layer, by index.
    """
    import numpy as np

    arr = np.asarray(values)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name}: expected real numbers (a float or integer array), got dtype {arr.dtype}")
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array (one value per sample), got shape {arr.shape}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _table(data: bytes):
    import pyarrow.parquet as pq

    return pq.read_table(io.BytesIO(data))


class Linkage:
    """A design's closed form: the seed's Stephenson six-bar PRBM (positions, ρ_k, statics).

    Build one with :meth:`paper` (the seed's Table 1) or :meth:`from_file` (a design TOML, µm
    and deg). Every method takes Δu, the slider displacement from the neutral pose, in µm, as
    an array (negative pulls the cable), within :attr:`du_range_um`.
    """

    __slots__ = ("_native",)

    def __init__(self, native: Any):
        self._native = native

    @staticmethod
    def paper() -> "Linkage":
        """The seed's design (Table 1), hinge stiffness 5.65e-7 N·m/rad (Table 4)."""
        return Linkage(_native.Linkage.paper())

    @staticmethod
    def from_file(path: str | os.PathLike[str]) -> "Linkage":
        """A design file (TOML, µm and deg), validated as ``microlancet analyze --design`` does.

        Raises:
            FileNotFoundError: no such file.
            InputError: a bad value, with ``.file``, ``.line``, ``.key``, ``.hint``.
        """
        return Linkage(_native.Linkage.from_file(_path(path)))

    def with_k(self, k_Nm_per_rad: float) -> "Linkage":
        """A copy with the PRBM hinge stiffness k, N·m/rad (> 0; the CLI's ``--k``)."""
        return Linkage(self._native.with_k_nm_per_rad(float(k_Nm_per_rad)))

    @property
    def k_Nm_per_rad(self) -> float:
        """The PRBM hinge stiffness k, N·m/rad."""
        return self._native.k_nm_per_rad()

    @property
    def du_range_um(self) -> tuple[float, float]:
        """The assembling range of Δu, µm: (lowest, highest)."""
        return self._native.range_um()

    @property
    def p_um(self) -> float:
        """The coupler offset p (|BN| − b), µm."""
        return self._native.p_um()

    def tip_path(self, du_um: Any) -> np.ndarray:
        """The tip N's position over Δu, seed frame, µm: an (n, 2) float64 array of (x, y)
        (column-major: ``tip[:, 0]`` and ``tip[:, 1]`` are contiguous).

        Args:
            du_um: slider displacements, µm, 1-D (n,), each within :attr:`du_range_um`.

        Raises:
            TypeError: ``du_um`` is not real numbers. ValueError: not 1-D, a NaN or inf (the
            message names the index), or a Δu outside the assembling range (the index and range).
        """
        import numpy as np

        du = _array(du_um, "du_um")
        # x and y as two rows, the batch path's own layout, returned transposed: (n, 2) without an
        # interleaving copy (Fortran order: each column is contiguous).
        tip = np.empty((2, du.shape[0]))
        self._native.evaluate(du, tip, None)
        return tip.T

    def rho_k(self, du_um: Any) -> np.ndarray:
        """The kinematic mechanical advantage ρ_k = |u̇| / |v_N| (eq. 36), dimensionless, (n,).

        Args:
            du_um: slider displacements, µm, 1-D, within :attr:`du_range_um`.
        """
        import numpy as np

        du = _array(du_um, "du_um")
        rho = np.empty(du.shape[0])
        self._native.evaluate(du, None, rho)
        return rho

    def input_force_mN(self, du_um: Any, k_Nm_per_rad: float | None = None, hinges: int = 6) -> np.ndarray:
        """The cable force (mN, (n,)) that holds each Δu against the hinge springs, no tip load.

        Virtual work over the springy hinges (eq. 40 with the energy gradient).

        Args:
            du_um: slider displacements, µm, 1-D, within :attr:`du_range_um`.
            k_Nm_per_rad: hinge stiffness, N·m/rad (> 0); default the design's.
            hinges: 6 (all six, the compliant mechanism) or 5 (the seed's ISA: B is a pin).
        """
        import numpy as np

        k = None if k_Nm_per_rad is None else float(k_Nm_per_rad)
        du = _array(du_um, "du_um")
        out = np.empty(du.shape[0])
        self._native.input_force_mn(du, k, int(hinges), out)
        return out

    def isa(self, force_mN: Any, du_um: Any, hinges: int = 5) -> np.ndarray:
        """Inverse static analysis: the hinge stiffness k (N·m/rad, (n,)) for which each cable
        force holds its Δu (the seed's Table 3: 1.2 mN at −3.71 µm gives ≈ 5.65e-7).

        Args:
            force_mN: cable forces, mN, 1-D.
            du_um: slider displacements, µm, 1-D of the same length, non-zero, in range.
            hinges: 5 (the seed's) or 6.
        """
        import numpy as np

        f = _array(force_mN, "force_mN")
        du = _array(du_um, "du_um")
        if f.shape != du.shape:
            raise ValueError(f"force_mN and du_um: expected the same length, got {f.shape[0]} and {du.shape[0]}")
        out = np.empty(du.shape[0])
        self._native.isa_k_nm_per_rad(f, du, int(hinges), out)
        return out

    def __repr__(self) -> str:
        lo, hi = self.du_range_um
        return f"Linkage(k_Nm_per_rad={self.k_Nm_per_rad:.4g}, du_range_um=({lo:.3f}, {hi:.3f}))"


class Scene:
    """A validated lumen scene: lumen, plaque, wall, device, stroke, integration settings.

    :meth:`load` reads a scene TOML (``scenes/*.toml``), :meth:`default` is the bundled
    ``scenes/default.toml``; :meth:`with_values` sets the file's dotted keys and validates again.
    """

    __slots__ = ("_native",)

    def __init__(self, native: Any):
        self._native = native

    @staticmethod
    def load(path: str | os.PathLike[str]) -> "Scene":
        """Reads and validates a scene file (as ``microlancet simulate FILE`` does).

        Raises:
            FileNotFoundError: no such file.
            InputError: bad input, with ``.file``, ``.line``, ``.key`` and ``.hint``.
        """
        return Scene(_native.Scene.load(_path(path)))

    @staticmethod
    def default() -> "Scene":
        """The bundled default scene (scenes/default.toml)."""
        return Scene(_native.Scene.default())

    def with_values(self, values: Mapping[str, Any] | None = None, **keys: Any) -> "Scene":
        """A copy with scene-file keys set, validated exactly as a file is.

        Keys are the file's dotted keys with their units, e.g. ``{"cutting.mesh_um": 4.0,
        "sim.steps_per_stroke": 200, "stroke.strokes": 1, "plaque[0].material": "fibrous"}``;
        keyword arguments use ``__`` for the dot (``cutting__mesh_um=4.0``). Values are bool,
        int, float, str or lists of them. The file's other lines are kept, so an
        :class:`InputError` names the line of the scene text (:attr:`toml`).
        """
        merged: dict[str, Any] = dict(values or {})
        merged.update({k.replace("__", "."): v for k, v in keys.items()})
        for k in merged:
            if not isinstance(k, str):
                raise TypeError(f"values: keys are dotted scene keys (str), got {type(k).__name__}")
        return Scene(self._native.with_values(list(merged.items())))

    @property
    def name(self) -> str:
        """The scene's name."""
        return self._native.name()

    @property
    def source(self) -> str:
        """The file the scene was read from (``<built-in default.toml>`` for the default)."""
        return self._native.source()

    @property
    def toml(self) -> str:
        """The scene's TOML text (with :meth:`with_values`'s edits)."""
        return self._native.toml()

    @property
    def total_steps(self) -> int:
        """Rapier steps of the whole stroke program (strokes × steps per stroke)."""
        return self._native.total_steps()

    @property
    def linkage(self) -> Linkage:
        """The scene's device design."""
        return Linkage(self._native.linkage())

    def __repr__(self) -> str:
        return f"Scene(name={self.name!r}, source={self.source!r}, total_steps={self.total_steps})"


class SimulationResult:
    """One run of a scene.

    Attributes:
        summary: the CLI's ``simulate --format json`` as a dict (keys with units:
            ``peak_tip_force_mN``, ``checks``, ``strokes``, ``clearance`` ...).
        steps: the per-step time series as a ``pyarrow.Table``, the columns of the CLI's
            ``--csv``/``--parquet`` (``time_s``, ``du_um``, ``input_force_mN`` ...), decoded
            from the run's Parquet bytes on first access (so a run read only for its summary
            does not import pyarrow).
    """

    __slots__ = ("summary", "_parquet", "_steps")

    def __init__(self, summary: dict, parquet: bytes):
        self.summary = summary
        self._parquet = parquet
        self._steps = None

    @property
    def steps(self):
        """The per-step time series, a ``pyarrow.Table`` (the CLI's ``--parquet`` columns)."""
        if self._steps is None:
            self._steps = _table(self._parquet)
        return self._steps

    @property
    def passed(self) -> bool:
        """Whether every check passed (``summary["checks"]``; the CLI exits 1 otherwise)."""
        checks = self.summary.get("checks", {})
        return all(v for k, v in checks.items() if isinstance(v, bool))

    def __repr__(self) -> str:
        return f"SimulationResult(steps={self.steps.num_rows} rows, passed={self.passed})"


def _scene(scene: Any) -> None:
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: expected microlancet.Scene, got {type(scene).__name__}")


def _callback(progress: Callable | None, name: str = "progress") -> Callable | None:
    if progress is not None and not callable(progress):
        raise TypeError(f"{name}: expected a callable or None, got {type(progress).__name__}")
    return progress


def simulate(scene: Scene, record: str | os.PathLike[str] | None = None, progress: Callable[[float], Any] | None = None) -> SimulationResult:
    """Runs a scene's cutting strokes in Rapier (``microlancet simulate SCENE --format json``).

    The GIL is released while it runs; Ctrl-C raises KeyboardInterrupt within ~20 ms and leaves
    nothing written (an unfinished recording's ``.tmp`` is removed).

    Args:
        scene: the scene.
        record: a Rerun recording file (``.rrd``) to write, renamed into place only when the
            run completes; ``None`` (default) records nothing.
        progress: called with the fraction done (0..1) at most every 1 % and 20 ms, e.g.
            ``tqdm``'s ``lambda f: bar.update(f * 100 - bar.n)``.

    Returns:
        :class:`SimulationResult` (``.summary`` dict, ``.steps`` pyarrow.Table). A failed
        check is in ``summary["checks"]``, not an exception.

    Raises:
        Error: the run failed (e.g. diverged; the message names the scene keys to change).
    """
    _scene(scene)
    rec = None if record is None else os.fspath(record)
    text, data = _native.simulate(scene._native, rec, _callback(progress))
    return SimulationResult(json.loads(text), data)


def clearance(
    scene: Scene,
    min_margin_um: float | None = None,
    dynamic: bool = False,
    sweep: bool = False,
    monte_carlo: int | None = None,
    seed: int = 1,
    length_tol_um: float = 0.5,
    width_tol_um: float = 0.2,
    progress: Callable[[int, int], Any] | None = None,
) -> dict:
    """Minimum distance from the device to the lumen wall over the stroke
    (``microlancet clearance --format json``), as a dict.

    Args:
        scene: the scene.
        min_margin_um: required margin, µm (≥ 0); default the scene's ``clearance.min_margin_um``.
        dynamic: also simulate the scene and report its clearance (``analytic``/``dynamic``).
        sweep: sweep lumen diameter, device offset and stroke amplitude around the scene (``sweep``).
        monte_carlo: this many devices drawn within fabrication tolerance (``monte_carlo``).
        seed: the Monte Carlo's seed.
        length_tol_um: half-width of the uniform link-length tolerance, µm.
        width_tol_um: half-width of the uniform hinge-width tolerance, µm.
        progress: called with (units done since the last call, total) every ~20 ms, on the
            calling thread.

    A violated margin is ``passed: False``, not an exception.
    """
    _scene(scene)
    if monte_carlo is not None and (not isinstance(monte_carlo, int) or monte_carlo < 1):
        raise ValueError(f"monte_carlo: expected a number of devices >= 1, got {monte_carlo!r}")
    m = None if min_margin_um is None else float(min_margin_um)
    text = _native.clearance_json(scene._native, m, bool(dynamic), bool(sweep), monte_carlo, int(seed), float(length_tol_um), float(width_tol_um), _callback(progress))
    return json.loads(text)


def _design(design: Linkage | str | os.PathLike[str] | None, k_Nm_per_rad: float | None, model: str) -> Linkage:
    """The design ``analyze`` and ``verify`` run, checked as the CLI checks its flags: the model
    one of ``"prbm"``/``"cm"``, and no hinge stiffness with the CM (its beams set it)."""
    if model not in ("prbm", "cm"):
        raise ValueError(f"model: expected 'prbm' or 'cm', got {model!r}")
    if model == "cm" and k_Nm_per_rad is not None:
        raise ValueError("k_Nm_per_rad with model='cm': the compliant mechanism's stiffness follows from its beams (eq. 1, k = E I / L); hint: edit the design's [flexures] table instead")
    if design is None:
        link = Linkage.paper()
    elif isinstance(design, Linkage):
        link = design
    else:
        link = Linkage.from_file(design)
    return link if k_Nm_per_rad is None else link.with_k(k_Nm_per_rad)


def analyze(
    design: Linkage | str | os.PathLike[str] | None = None,
    du_min_um: float = -20.0,
    du_max_um: float = 0.0,
    steps: int = 21,
    k_Nm_per_rad: float | None = None,
    isa: Iterable[tuple[float, float]] | None = None,
    model: str = "prbm",
) -> dict:
    """Closed-form analysis of a design (``microlancet analyze --format json``), as a dict:
    topology, neutral pose, the quasi-static path, the ISA, the energy check.

    Args:
        design: a :class:`Linkage`, a design file, or ``None`` for the seed's Table 1.
        du_min_um, du_max_um: the path's first and last Δu, µm, in the assembling range.
        steps: path samples (≥ 2).
        k_Nm_per_rad: hinge stiffness, N·m/rad (PRBM only).
        isa: (force_mN, du_um) pairs; default [(1.2, -3.71)] (the seed's Table 3).
        model: ``"prbm"`` (ideal pivots) or ``"cm"`` (flexures as curved beams).
    """
    link = _design(design, k_Nm_per_rad, model)
    lo, hi = link.du_range_um
    du_min_um, du_max_um = float(du_min_um), float(du_max_um)
    if not (math.isfinite(du_min_um) and math.isfinite(du_max_um)) or du_min_um > du_max_um:
        raise ValueError(f"du_min_um {du_min_um}, du_max_um {du_max_um}: need finite values with du_min_um <= du_max_um (µm)")
    hint = f"this design assembles for Δu ∈ [{lo:.3f}, {hi:.3f}] µm; hint: choose a slider displacement inside it"
    for name, du in (("du_min_um", du_min_um), ("du_max_um", du_max_um)):
        if du < lo or du > hi:
            raise ValueError(f"{name} = {du}: outside the assembling range: {hint}")
    if int(steps) < 2:
        raise ValueError(f"steps = {steps}: need at least 2 samples")
    pairs = [(float(f), float(du)) for f, du in (isa or [])]
    for i, (f, du) in enumerate(pairs):
        if not (math.isfinite(f) and math.isfinite(du)) or du == 0.0:
            raise ValueError(f"isa[{i}] = ({f}, {du}): force and displacement must be finite and Δu non-zero")
        if du < lo or du > hi:
            raise ValueError(f"isa[{i}] = ({f}, {du}): Δu outside the assembling range: {hint}")
    return json.loads(_native.analyze_json(link._native, du_min_um, du_max_um, int(steps), pairs, model))


def verify(
    design: Linkage | str | os.PathLike[str] | None = None,
    k_Nm_per_rad: float | None = None,
    model: str = "prbm",
    progress: Callable[[int, int], Any] | None = None,
) -> dict:
    """The Rapier multibody against the closed form (``microlancet verify --format json``), as a
    dict: a slow 20 µm stroke and a force-driven run, scaled to the design's k as the CLI does.
    A tolerance exceeded is ``passed: False``, not an exception. Takes seconds: the GIL is
    released, and Ctrl-C raises KeyboardInterrupt within ~20 ms (it writes nothing).

    Args:
        design: a :class:`Linkage`, a design file, or ``None`` for the seed's Table 1.
        k_Nm_per_rad: hinge stiffness, N·m/rad (PRBM only).
        model: ``"prbm"`` against the closed form, ``"cm"`` against its static solve.
        progress: called with (Rapier steps done since the last call, total) every ~20 ms.
    """
    link = _design(design, k_Nm_per_rad, model)
    return json.loads(_native.verify_json(link._native, model, _callback(progress)))


def study(path: str | os.PathLike[str], shard: str | tuple[int, int] | None = None, threads: int | None = None, allow_large: bool = False, progress: Callable[[int, int], Any] | None = None):
    """Every case of a study file (``scenes/*study*.toml``) as a ``pyarrow.Table``, one row per
    case: the columns ``microlancet study`` writes (``case``, the parameters, ``ok``,
    ``error``, the outputs with their units). Runs in memory: nothing is written.

    Args:
        path: the study file.
        shard: ``"i/n"`` or ``(i, n)``: every n-th case from case i; default all.
        threads: worker threads (default the available cores).
        allow_large: run a study whose case count exceeds its bound.
        progress: called with (cases done since the last call, total) every ~20 ms.

    Ctrl-C raises KeyboardInterrupt within ~20 ms plus the cases under way (a simulating case
    stops at its next step); the run's scratch designs are removed.
    """
    text = _path(path)
    if isinstance(shard, tuple):
        shard = f"{shard[0]}/{shard[1]}"
    if shard is not None and not isinstance(shard, str):
        raise TypeError(f"shard: expected 'i/n' or (i, n), got {type(shard).__name__}")
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ValueError(f"threads: expected a number of worker threads >= 1, got {threads!r}")
    return _table(_native.study_parquet(text, shard, threads, bool(allow_large), _callback(progress)))
