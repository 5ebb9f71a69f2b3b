//! `microlancet._native`: the Python bindings' Rust half, a thin layer over the library as the
//! CLI (src/main.rs) is. It converts, releases the GIL and maps errors; every number comes from
//! the library, every report's JSON from `microlancet::json_keys` (the CLI's own serialisation)
//! and every table from `microlancet::columns::write_parquet` (the CLI's `--parquet` bytes).
//! The Python package (`microlancet/__init__.py`) names the arguments with their units, checks
//! shapes and dtypes, and turns the JSON and Parquet into dicts and `pyarrow.Table`s.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use nalgebra::Vector2;
use pyo3::buffer::PyBuffer;
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};

use microlancet::analysis::{self, AnalyzeOptions};
use microlancet::cutting::{self, SimObserver};
use microlancet::error::InputError;
use microlancet::json_keys;
use microlancet::kinematics::Linkage;
use microlancet::record::{RecordTarget, Recorder, RecordingObserver};
use microlancet::scene::Scene;
use microlancet::sim::SimError;
use microlancet::statics::{self, HingeSet};
use microlancet::{clearance, columns, units};

/// How often a run re-takes the GIL to check for Ctrl-C and report progress.
const SIGNAL_CHECK_EVERY: Duration = Duration::from_millis(20);

/// What the observer returns to stop a run when Python raised (Ctrl-C, a failing callback).
const INTERRUPTED: &str = "interrupted from Python";

/// The error and its causes on one line, skipping a cause its parent already quotes: the CLI's
/// `one_line` over the standard error chain, so messages match the CLI's after its `error: `.
fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut out = String::new();
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(c) = cause {
        let text = c.to_string().replace('\n', " ");
        if !out.contains(&text) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&text);
        }
        cause = c.source();
    }
    out
}

/// `microlancet.Error`: a run that failed for a reason other than its input.
fn run_error(py: Python<'_>, message: String) -> PyErr {
    match py.import("microlancet._errors").and_then(|m| m.getattr("Error")).and_then(|c| c.call1((message.clone(),))) {
        Ok(obj) => PyErr::from_value(obj),
        Err(_) => PyRuntimeError::new_err(message),
    }
}

/// `microlancet.InputError` with `.file`, `.line`, `.key`, `.hint`, or `FileNotFoundError` for a
/// file that is not there.
fn input_error(py: Python<'_>, e: &InputError) -> PyErr {
    let message = one_line(e);
    let (file, line, key, hint): (String, Option<usize>, Option<String>, Option<String>) = match e {
        InputError::Io { path, source } => {
            if source.kind() == std::io::ErrorKind::NotFound {
                return PyFileNotFoundError::new_err((2, message, path.display().to_string()));
            }
            (path.display().to_string(), None, None, Some("check the path and that the file exists and is readable".into()))
        }
        InputError::Parse { path, line, .. } => (path.display().to_string(), Some(*line), parse_key(&message), None),
        InputError::Invalid { at, hint, .. } => (at.file.display().to_string(), at.line, Some(at.key.clone()), Some(hint.clone())),
    };
    match py.import("microlancet._errors").and_then(|m| m.getattr("InputError")).and_then(|c| c.call1((message.clone(), file, line, key, hint))) {
        Ok(obj) => PyErr::from_value(obj),
        Err(err) => err,
    }
}

/// The key a TOML parse message names in backticks (`unknown field `mesh`` ...), if any.
fn parse_key(message: &str) -> Option<String> {
    message.split('`').nth(1).map(str::to_string)
}

/// A study's error: its input errors as [`input_error`], the rest as [`run_error`].
fn study_error(py: Python<'_>, e: &microlancet::study::StudyError) -> PyErr {
    match e {
        microlancet::study::StudyError::Input(i) => input_error(py, i),
        other => run_error(py, one_line(other)),
    }
}

fn design_error(_py: Python<'_>, e: &(dyn std::error::Error + 'static)) -> PyErr {
    PyValueError::new_err(one_line(e))
}

/// The first non-finite entry of `values`, as a `ValueError` naming `name[index]`.
fn check_finite(values: &[f64], name: &str) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(PyValueError::new_err(format!("{name}[{i}] = {}: every value must be finite", values[i]))),
        None => Ok(()),
    }
}

/// The first Δu outside the assembling range, as a `ValueError` naming `du_um[index]` and the range.
fn check_in_range(linkage: &Linkage, du_um: &[f64]) -> PyResult<()> {
    let r = linkage.range;
    match du_um.iter().position(|&du| !(du >= r.du_min_um && du <= r.du_max_um)) {
        Some(i) => Err(PyValueError::new_err(format!(
            "du_um[{i}] = {}: outside the assembling range: this design assembles for Δu ∈ [{:.3}, {:.3}] µm; hint: choose a slider displacement inside it",
            du_um[i], r.du_min_um, r.du_max_um
        ))),
        None => Ok(()),
    }
}

/// A 1-D C-contiguous float64 buffer (a numpy array) as a slice; `name` in the error.
fn input_slice<'a>(buf: &'a PyBuffer<f64>, name: &str) -> PyResult<&'a [f64]> {
    if buf.dimensions() != 1 || !buf.is_c_contiguous() {
        return Err(PyValueError::new_err(format!("{name}: expected a contiguous 1-D float64 array, got {} dimensions", buf.dimensions())));
    }
    // SAFETY: the buffer is held (exported) while `buf` lives, C-contiguous, of `item_count` f64.
    Ok(unsafe { std::slice::from_raw_parts(buf.buf_ptr() as *const f64, buf.item_count()) })
}

/// A writable C-contiguous float64 output buffer of `len` items (allocated by the Python layer).
#[allow(clippy::mut_from_ref)]
fn output_slice<'a>(buf: &'a PyBuffer<f64>, len: usize, name: &str) -> PyResult<&'a mut [f64]> {
    if buf.readonly() || !buf.is_c_contiguous() || buf.item_count() != len {
        return Err(PyValueError::new_err(format!("{name}: expected a writable contiguous float64 array of {len} values")));
    }
    // SAFETY: as `input_slice`; the Python layer allocates the array and shares it with no one
    // until this call returns.
    Ok(unsafe { std::slice::from_raw_parts_mut(buf.buf_ptr() as *mut f64, len) })
}

/// A design: the closed form of one Stephenson six-bar (`microlancet::kinematics::Linkage`).
#[pyclass(module = "microlancet._native", name = "Linkage", frozen)]
#[derive(Clone)]
struct PyLinkage {
    linkage: Linkage,
}

#[pymethods]
impl PyLinkage {
    #[staticmethod]
    fn paper() -> Self {
        PyLinkage { linkage: Linkage::paper() }
    }

    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Linkage::from_path(&path).map(|linkage| PyLinkage { linkage }).map_err(|e| input_error(py, &e))
    }

    /// A copy with the PRBM's hinge stiffness k, N·m/rad (the CLI's `--k`).
    fn with_k_nm_per_rad(&self, k: f64) -> PyResult<Self> {
        if !(k.is_finite() && k > 0.0) {
            return Err(PyValueError::new_err(format!("k_Nm_per_rad = {k}: the hinge stiffness must be a positive number of N·m/rad, e.g. 5.65e-7")));
        }
        let mut linkage = self.linkage.clone();
        linkage.design.hinges = linkage.design.hinges.clone().with_stiffness(units::nm_per_rad_to_mn_um(k));
        Ok(PyLinkage { linkage })
    }

    fn k_nm_per_rad(&self) -> f64 {
        units::mn_um_to_nm_per_rad(self.linkage.design.hinges.k_mn_um_per_rad)
    }

    fn range_um(&self) -> (f64, f64) {
        (self.linkage.range.du_min_um, self.linkage.range.du_max_um)
    }

    fn p_um(&self) -> f64 {
        self.linkage.p_um
    }

    /// Tip N into `tip_out`, a (2, n) µm buffer (x then y: the batch path's own layout, which the
    /// Python layer returns transposed as (n, 2), so nothing is interleaved or copied), and ρ_k
    /// (n,) into `rho_out`, over `du_um` (the batch path). Without `rho_out`, ρ_k goes to this
    /// thread's scratch, kept between calls (a fresh 8 MB per 10⁶ samples costs its page faults).
    #[pyo3(signature = (du_um, tip_out, rho_out))]
    fn evaluate(&self, py: Python<'_>, du_um: PyBuffer<f64>, tip_out: Option<PyBuffer<f64>>, rho_out: Option<PyBuffer<f64>>) -> PyResult<()> {
        let du = input_slice(&du_um, "du_um")?;
        let n = du.len();
        let tip = tip_out.as_ref().map(|b| output_slice(b, 2 * n, "tip")).transpose()?;
        let rho_dst = rho_out.as_ref().map(|b| output_slice(b, n, "rho_k")).transpose()?;
        let linkage = &self.linkage;
        let result = py.detach(|| {
            // The batch path refuses a NaN, an inf or a Δu out of range itself (zero-filling its
            // outputs), so the happy path makes no extra pass over Δu; the error's index and
            // range come from `check_finite` and `check_in_range` below.
            thread_local! {
                static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
            }
            SCRATCH.with_borrow_mut(|scratch| {
                // What the caller does not want (ρ_k for `tip_path`, the tip for `rho_k`) goes here.
                let need = if tip.is_some() { 0 } else { 2 * n } + if rho_dst.is_some() { 0 } else { n };
                if scratch.len() < need {
                    scratch.resize(need, 0.0);
                }
                let (spare_tip, spare_rho) = scratch[..need].split_at_mut(if tip.is_some() { 0 } else { 2 * n });
                let (x, y) = tip.unwrap_or(spare_tip).split_at_mut(n);
                linkage.evaluate_batch(du, x, y, rho_dst.unwrap_or(spare_rho))
            })
        });
        result.or_else(|e| {
            check_finite(du, "du_um")?;
            check_in_range(&self.linkage, du)?;
            Err(design_error(py, &e))
        })
    }

    /// Cable force F (mN) holding Δu against the hinge springs (virtual work, no tip load), into `out`.
    fn input_force_mn(&self, py: Python<'_>, du_um: PyBuffer<f64>, k_nm_per_rad: Option<f64>, hinges: usize, out: PyBuffer<f64>) -> PyResult<()> {
        let du = input_slice(&du_um, "du_um")?;
        check_finite(du, "du_um")?;
        check_in_range(&self.linkage, du)?;
        let out = output_slice(&out, du.len(), "out")?;
        let set = hinge_set(hinges)?;
        let k = match k_nm_per_rad {
            Some(k) if !(k.is_finite() && k > 0.0) => return Err(PyValueError::new_err(format!("k_Nm_per_rad = {k}: must be a positive number of N·m/rad"))),
            Some(k) => units::nm_per_rad_to_mn_um(k),
            None => self.linkage.design.hinges.k_mn_um_per_rad,
        };
        let linkage = &self.linkage;
        fill_each(py, out, |i| statics::virtual_work_input_force(linkage, du[i], k, Vector2::zeros(), set))
    }

    /// Inverse static analysis: the hinge stiffness k (N·m/rad) for which F (mN) holds Δu (µm), into `out`.
    fn isa_k_nm_per_rad(&self, py: Python<'_>, force_mn: PyBuffer<f64>, du_um: PyBuffer<f64>, hinges: usize, out: PyBuffer<f64>) -> PyResult<()> {
        let (f, du) = (input_slice(&force_mn, "force_mN")?, input_slice(&du_um, "du_um")?);
        if f.len() != du.len() {
            return Err(PyValueError::new_err(format!("force_mN and du_um: expected the same length, got {} and {}", f.len(), du.len())));
        }
        check_finite(f, "force_mN")?;
        check_finite(du, "du_um")?;
        check_in_range(&self.linkage, du)?;
        if let Some(i) = du.iter().position(|&d| d == 0.0) {
            return Err(PyValueError::new_err(format!("du_um[{i}] = 0: at Δu = 0 every hinge rotation vanishes and k is undetermined")));
        }
        let out = output_slice(&out, du.len(), "out")?;
        let set = hinge_set(hinges)?;
        let linkage = &self.linkage;
        fill_each(py, out, |i| Ok(units::mn_um_to_nm_per_rad(statics::inverse_static_stiffness(linkage, du[i], f[i], Vector2::zeros(), set)?.k_mn_um_per_rad)))
    }
}

/// `out[i] = value(i)` for every sample, the GIL released; the first error stops it, as a
/// `ValueError` with the library's message (the statics' per-sample evaluations).
fn fill_each(py: Python<'_>, out: &mut [f64], value: impl Fn(usize) -> Result<f64, microlancet::error::StaticsError> + Sync) -> PyResult<()> {
    py.detach(|| {
        for (i, o) in out.iter_mut().enumerate() {
            *o = value(i)?;
        }
        Ok(())
    })
    .map_err(|e: microlancet::error::StaticsError| design_error(py, &e))
}

fn hinge_set(hinges: usize) -> PyResult<HingeSet> {
    HingeSet::from_count(hinges).ok_or_else(|| PyValueError::new_err(format!("hinges = {hinges}: 5 (the seed's ISA, B is the pin in the slot) or 6 (all six)")))
}

/// A validated scene with the text it was read from (so `with_values` edits that text and the
/// loader validates it again, with its lines).
#[pyclass(module = "microlancet._native", name = "Scene", frozen)]
#[derive(Clone)]
struct PyScene {
    scene: Scene,
    text: String,
    path: PathBuf,
}

#[pymethods]
impl PyScene {
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|source| input_error(py, &InputError::Io { path: path.clone(), source }))?;
        let scene = Scene::from_toml_str(&text, &path).map_err(|e| input_error(py, &e))?;
        Ok(PyScene { scene, text, path })
    }

    #[staticmethod]
    fn default() -> Self {
        let path = PathBuf::from("<built-in default.toml>");
        PyScene { scene: Scene::default_scene(), text: microlancet::scene::DEFAULT_SCENE_TOML.to_string(), path }
    }

    /// A copy with dotted keys (`cutting.mesh_um`, `plaque[0].profile_um`) set, validated again.
    fn with_values(&self, py: Python<'_>, values: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        let mut converted = Vec::with_capacity(values.len());
        for (key, value) in &values {
            converted.push((key.clone(), to_toml(value).map_err(|why| PyValueError::new_err(format!("values[{key:?}]: {why}")))?));
        }
        let text = edit_scene_text(&self.text, &converted).map_err(PyValueError::new_err)?;
        let scene = Scene::from_toml_str(&text, &self.path).map_err(|e| input_error(py, &e))?;
        Ok(PyScene { scene, text, path: self.path.clone() })
    }

    fn name(&self) -> String {
        self.scene.name.clone()
    }
    fn source(&self) -> String {
        self.path.display().to_string()
    }
    fn toml(&self) -> String {
        self.text.clone()
    }
    fn total_steps(&self) -> usize {
        self.scene.total_steps()
    }
    fn linkage(&self) -> PyLinkage {
        PyLinkage { linkage: self.scene.device.linkage.clone() }
    }
}

/// A Python value as a TOML value: bool, int, float, str, or a (nested) sequence of them.
fn to_toml(v: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Ok(toml::Value::Boolean(v.extract::<bool>().map_err(|e| e.to_string())?));
    }
    if v.is_instance_of::<pyo3::types::PyInt>() {
        return Ok(toml::Value::Integer(v.extract::<i64>().map_err(|e| e.to_string())?));
    }
    if let Ok(f) = v.extract::<f64>() {
        if !f.is_finite() {
            return Err(format!("{f} is not finite"));
        }
        return Ok(toml::Value::Float(f));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(list) = v.cast::<PyList>() {
        return list.iter().map(|item| to_toml(&item)).collect::<Result<Vec<_>, _>>().map(toml::Value::Array);
    }
    if let Ok(seq) = v.extract::<Vec<Bound<'_, PyAny>>>() {
        return seq.iter().map(to_toml).collect::<Result<Vec<_>, _>>().map(toml::Value::Array);
    }
    Err(format!("cannot be a scene value (a bool, int, float, str or list of them), got {}", v.get_type().name().map(|n| n.to_string()).unwrap_or_default()))
}

/// One key segment: `name` or `name[index]`.
fn segment(seg: &str) -> Result<(&str, Option<usize>), String> {
    match seg.split_once('[') {
        Some((name, rest)) => rest.strip_suffix(']').and_then(|n| n.parse().ok()).map(|i| (name, Some(i))).ok_or_else(|| format!("`{seg}`: expected name[index]")),
        None => Ok((seg, None)),
    }
}

/// The span of the value at `key` in the parsed scene, and whether it is a float; `None` if absent.
fn value_span(root: &toml::de::DeTable<'_>, key: &str) -> Result<Option<(std::ops::Range<usize>, bool)>, String> {
    use toml::de::DeValue;
    let segs: Vec<&str> = key.split('.').collect();
    let mut table = root;
    for (n, seg) in segs.iter().enumerate() {
        let (name, index) = segment(seg)?;
        let Some((_, v)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name) else { return Ok(None) };
        let v = match index {
            None => v,
            Some(i) => match v.get_ref() {
                DeValue::Array(a) => a.get(i).ok_or_else(|| format!("`{name}[{i}]`: the scene has {} of them", a.len()))?,
                _ => return Err(format!("`{name}` is not an array")),
            },
        };
        if n + 1 == segs.len() {
            return Ok(Some((v.span(), matches!(v.get_ref(), DeValue::Float(_)))));
        }
        table = match v.get_ref() {
            DeValue::Table(t) => t,
            _ => return Err(format!("`{name}` is a value, not a table")),
        };
    }
    Ok(None)
}

/// The scene text with `values` set. A key the text has is replaced where it stands (every other
/// line kept, so the loader's lines are the file's); with a key the text lacks, the whole table is
/// written anew (the lines are then those of [`PyScene::toml`]). An integer where the file has a
/// float becomes a float (`mesh_um = 4` stays a length).
fn edit_scene_text(text: &str, values: &[(String, toml::Value)]) -> Result<String, String> {
    let parsed = toml::de::DeTable::parse(text).map_err(|e| e.to_string())?;
    let mut edits = Vec::new();
    let mut all_present = true;
    for (key, value) in values {
        match value_span(parsed.get_ref(), key)? {
            Some((span, is_float)) => {
                let v = match value {
                    toml::Value::Integer(i) if is_float => toml::Value::Float(*i as f64),
                    other => other.clone(),
                };
                edits.push((span, v.to_string()));
            }
            None => all_present = false,
        }
    }
    if all_present {
        edits.sort_by_key(|(span, _)| std::cmp::Reverse(span.start));
        let mut out = text.to_string();
        for (span, v) in edits {
            out.replace_range(span, &v);
        }
        return Ok(out);
    }
    let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    for (key, value) in values {
        set_in_table(&mut table, key, value.clone())?;
    }
    toml::to_string(&table).map_err(|e| e.to_string())
}

/// Sets a dotted key in a table, making the tables on its way.
fn set_in_table(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let segs: Vec<&str> = key.split('.').collect();
    let (last, path) = segs.split_last().ok_or("an empty key")?;
    let mut t = table;
    for seg in path {
        let (name, index) = segment(seg)?;
        let entry = t.entry(name.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let entry = match index {
            None => entry,
            Some(i) => entry.as_array_mut().and_then(|a| a.get_mut(i)).ok_or_else(|| format!("`{name}[{i}]`: no such entry"))?,
        };
        t = entry.as_table_mut().ok_or_else(|| format!("`{name}` is a value, not a table"))?;
    }
    let value = match (t.get(*last), value) {
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (_, v) => v,
    };
    t.insert(last.to_string(), value);
    Ok(())
}

/// Wraps the run's observer: re-takes the GIL every [`SIGNAL_CHECK_EVERY`] to run Python's
/// signal handlers (Ctrl-C raises KeyboardInterrupt there) and the progress callback; a Python
/// error stops the run at the next step and is raised when `simulate` returns.
struct PythonObserver<'a> {
    inner: &'a mut dyn SimObserver,
    progress: Option<Py<PyAny>>,
    last_check: Instant,
    fraction: f64,
    reported: f64,
    raised: Option<PyErr>,
}

impl<'a> PythonObserver<'a> {
    fn new(inner: &'a mut dyn SimObserver, progress: Option<Py<PyAny>>) -> Self {
        PythonObserver { inner, progress, last_check: Instant::now(), fraction: 0.0, reported: -1.0, raised: None }
    }

    /// Checks for signals and reports progress; the error stops the run.
    fn poll(&mut self, force: bool) -> Result<(), SimError> {
        if !force && self.last_check.elapsed() < SIGNAL_CHECK_EVERY {
            return Ok(());
        }
        self.last_check = Instant::now();
        let fraction = self.fraction;
        let report = self.progress.is_some() && (force || fraction - self.reported >= 0.01);
        let result = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            if report {
                if let Some(cb) = &self.progress {
                    cb.call1(py, (fraction,))?;
                }
            }
            Ok(())
        });
        if report {
            self.reported = fraction;
        }
        result.map_err(|e| {
            self.raised = Some(e);
            SimError::Measurement { what: INTERRUPTED.into() }
        })
    }
}

impl SimObserver for PythonObserver<'_> {
    fn start(&mut self, scene: &Scene, path: &[[f64; 2]]) -> Result<(), SimError> {
        self.inner.start(scene, path)?;
        self.poll(true)
    }
    fn step(
        &mut self,
        sample: &cutting::StepSample,
        joints: &microlancet::kinematics::JointPoints,
        contacts: &[cutting::Contact],
        clearance: Option<([f64; 2], [f64; 2])>,
    ) -> Result<(), SimError> {
        self.inner.step(sample, joints, contacts, clearance)?;
        self.poll(false)
    }
    fn wants_tissue_frame(&self) -> bool {
        self.inner.wants_tissue_frame()
    }
    fn tissue(&mut self, frame: &cutting::TissueFrame<'_>) -> Result<(), SimError> {
        self.inner.tissue(frame)
    }
    fn debris(&mut self, time_s: f64, pieces: &[cutting::DebrisPiece]) -> Result<(), SimError> {
        self.inner.debris(time_s, pieces)
    }
    fn progress(&mut self, fraction: f64) {
        self.inner.progress(fraction);
        self.fraction = fraction;
    }
}

/// The recorder's observer holds a `Box<dyn FnMut>` and so is not `Send`; `Python::detach` asks
/// for `Send` only so that nothing tied to the GIL crosses into the closure, and runs it on this
/// same thread, where the observer stays.
struct AssertSend<T>(T);
// SAFETY: see above: the closure runs on the calling thread; the observer never changes thread.
unsafe impl<T> Send for AssertSend<T> {}

/// Runs the scene with the GIL released; a Python error raised in the observer comes back as it was.
fn run_scene(py: Python<'_>, scene: &Scene, inner: &mut dyn SimObserver, progress: Option<Py<PyAny>>) -> PyResult<(cutting::SimulationSummary, Vec<cutting::StepSample>)> {
    let mut observer = AssertSend(PythonObserver::new(inner, progress));
    let mut samples = Vec::new();
    let result = py.detach(|| {
        let observer = &mut observer;
        let r = cutting::simulate(scene, &mut observer.0, &mut samples);
        if r.is_ok() {
            // The last progress (1.0), and a Ctrl-C that came during the last steps.
            observer.0.poll(true)?;
        }
        r
    });
    let mut observer = observer.0;
    if let Some(e) = observer.raised.take() {
        return Err(e);
    }
    match result {
        Ok(summary) => Ok((summary, samples)),
        // The CLI's context: the scene's file before the run's message.
        Err(e) => Err(run_error(py, format!("{}: {}", scene.source.display(), one_line(&e)))),
    }
}

fn json_text<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<String> {
    json_keys::to_text(value).map_err(|e| run_error(py, e.to_string()))
}

/// `simulate`: the summary's JSON (the CLI's `--format json`) and the per-step table as Parquet
/// bytes (the CLI's `--parquet`). `record`: a Rerun file, written only when the run completes.
#[pyfunction]
#[pyo3(signature = (scene, record, progress))]
fn simulate<'py>(py: Python<'py>, scene: &PyScene, record: Option<PathBuf>, progress: Option<Py<PyAny>>) -> PyResult<(String, Bound<'py, PyBytes>)> {
    let scene = &scene.scene;
    let target = record.map_or(RecordTarget::None, RecordTarget::File);
    let mut rec = Recorder::open(&target, &scene.name).map_err(|e| run_error(py, one_line(&e)))?.with_every_n_steps(20);
    let (mut summary, samples) = {
        let mut inner = RecordingObserver::new(&mut rec, None);
        run_scene(py, scene, &mut inner, progress)?
    };
    if let RecordTarget::File(p) = &target {
        summary.recording = Some(p.display().to_string());
    }
    let bytes = columns::write_parquet(&cutting::samples_columns(&samples)).map_err(|e| run_error(py, one_line(&e)))?;
    let json = json_keys::simulate_json(&summary, scene).map_err(|e| run_error(py, e.to_string()))?;
    py.detach(|| rec.finish()).map_err(|e| run_error(py, one_line(&e)))?;
    Ok((json, PyBytes::new(py, &bytes)))
}

/// A computation's progress and its stop request, shared by the threads that run it and the
/// calling thread that reports to Python ([`run_interruptible`]): workers only touch atomics.
#[derive(Default)]
struct SharedProgress {
    done: AtomicU64,
    total: AtomicU64,
    stop: AtomicBool,
    /// Set by the worker as its last act, just before it wakes the caller (`is_finished` turns
    /// true only once the closure has returned, which may be after the caller woke and looked).
    finished: AtomicBool,
}

impl microlancet::progress::Progress for SharedProgress {
    fn advance(&self, n: u64, total: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.fetch_add(n, Ordering::Relaxed);
    }
    fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// Runs `work` on a worker thread with the GIL released, while this (the calling, usually main)
/// thread re-takes the GIL every [`SIGNAL_CHECK_EVERY`] to run Python's signal handlers (only the
/// main thread runs them) and the progress callback, `progress(units done since the last call,
/// total)`. A Python error there (Ctrl-C's KeyboardInterrupt, a raising callback) asks the work
/// to stop ([`SharedProgress::stop_requested`]), waits for it and is returned instead of its
/// result: what the work wrote is its own to remove (a study's scratch; `verify` writes nothing).
fn run_interruptible<T: Send>(py: Python<'_>, progress: Option<Py<PyAny>>, work: impl FnOnce(&SharedProgress) -> T + Send) -> PyResult<T> {
    let shared = SharedProgress::default();
    let (value, raised) = py.detach(|| {
        std::thread::scope(|scope| {
            let (caller, shared_ref) = (std::thread::current(), &shared);
            let worker = scope.spawn(move || {
                let value = work(shared_ref);
                shared_ref.finished.store(true, Ordering::Release);
                caller.unpark();
                value
            });
            let mut raised: Option<PyErr> = None;
            let mut reported = 0u64;
            loop {
                // (`is_finished` too: a worker that panicked never sets the flag.)
                let finished = shared.finished.load(Ordering::Acquire) || worker.is_finished();
                if raised.is_none() {
                    let done = shared.done.load(Ordering::Relaxed);
                    let result = Python::attach(|py| -> PyResult<()> {
                        py.check_signals()?;
                        if let Some(cb) = progress.as_ref().filter(|_| done > reported) {
                            cb.call1(py, (done - reported, shared.total.load(Ordering::Relaxed)))?;
                        }
                        Ok(())
                    });
                    reported = done;
                    if let Err(e) = result {
                        shared.stop.store(true, Ordering::Relaxed);
                        raised = Some(e);
                    }
                }
                if finished {
                    break;
                }
                std::thread::park_timeout(SIGNAL_CHECK_EVERY);
            }
            // A panic in the work is the library's defect: re-raised here as Rust's, as before.
            let value = worker.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (value, raised)
        })
    });
    match raised {
        Some(e) => Err(e),
        None => Ok(value),
    }
}

/// `clearance`: the CLI's JSON (`clearance --format json`).
#[pyfunction]
#[pyo3(signature = (scene, min_margin_um, dynamic, sweep, monte_carlo, seed, length_tol_um, width_tol_um, progress))]
#[allow(clippy::too_many_arguments)]
fn clearance_json(
    py: Python<'_>,
    scene: &PyScene,
    min_margin_um: Option<f64>,
    dynamic: bool,
    sweep: bool,
    monte_carlo: Option<usize>,
    seed: u64,
    length_tol_um: f64,
    width_tol_um: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let mut scene = scene.scene.clone();
    if let Some(m) = min_margin_um {
        if !(m.is_finite() && m >= 0.0) {
            return Err(PyValueError::new_err(format!("min_margin_um = {m}: give the required distance to the wall as a finite number of µm, zero or more")));
        }
    }
    let required = min_margin_um.unwrap_or(scene.clearance.min_margin_um);
    scene.clearance.min_margin_um = required;
    let analytic =
        py.detach(|| clearance::analytic_sweep(&scene, &scene.device.linkage, scene.clearance.samples)).map_err(|e| run_error(py, one_line(&e)))?.with_required_margin(required);
    let dynamic_report = if dynamic {
        let mut none = cutting::NoObserver;
        let (summary, _) = run_scene(py, &scene, &mut none, None)?;
        Some(summary.clearance.with_required_margin(required))
    } else {
        None
    };
    let sweep_report = if sweep {
        let spec = clearance::SweepSpec::around(&scene);
        let callback = progress.as_ref().map(|cb| cb.clone_ref(py));
        Some(run_interruptible(py, callback, |bar| clearance::sweep_with_progress(&scene, &spec, bar))?.map_err(|e| run_error(py, one_line(&e)))?)
    } else {
        None
    };
    let tolerance = match monte_carlo {
        Some(samples) => {
            let spec = clearance::ToleranceSpec { samples, seed, link_length_tol_um: length_tol_um, hinge_width_tol_um: width_tol_um, ..clearance::ToleranceSpec::default() };
            Some(run_interruptible(py, progress, |bar| clearance::monte_carlo_with_progress(&scene, &spec, bar))?.map_err(|e| run_error(py, one_line(&e)))?)
        }
        None => None,
    };
    let json = clearance::report_json(&analytic, dynamic_report.as_ref(), sweep_report.as_ref(), tolerance.as_ref(), scene.device.model.name())
        .map_err(|e| run_error(py, e.to_string()))?;
    json_text(py, &json)
}

/// `analyze`: the CLI's JSON (`analyze --format json`); the range checks are the caller's.
#[pyfunction]
fn analyze_json(py: Python<'_>, linkage: &PyLinkage, du_min_um: f64, du_max_um: f64, steps: usize, isa: Vec<(f64, f64)>, model: &str) -> PyResult<String> {
    let linkage = &linkage.linkage;
    let opts = AnalyzeOptions { du_min_um, du_max_um, steps, isa_pairs: if isa.is_empty() { AnalyzeOptions::default().isa_pairs } else { isa } };
    match model {
        "cm" => {
            let report = py.detach(|| microlancet::cm::analyze_cm(linkage, &opts, &microlancet::sim::LancetConfig::default())).map_err(|e| run_error(py, one_line(&e)))?;
            json_text(py, &report)
        }
        _ => {
            let report = py.detach(|| analysis::analyze(linkage, &opts)).map_err(|e| run_error(py, one_line(&e)))?;
            json_text(py, &report)
        }
    }
}

/// `verify`: the CLI's JSON (`verify --format json`), the configuration scaled to the design
/// exactly as the CLI scales it.
/// Interruptible ([`run_interruptible`]); `progress` hears of its Rapier steps.
#[pyfunction]
#[pyo3(signature = (linkage, model, progress))]
fn verify_json(py: Python<'_>, linkage: &PyLinkage, model: &str, progress: Option<Py<PyAny>>) -> PyResult<String> {
    let linkage = &linkage.linkage;
    match model {
        "cm" => {
            let flexures = &linkage.design.flexures;
            let cfg = microlancet::cm::CmVerifyConfig::scaled_to(flexures);
            let report = run_interruptible(py, progress, |bar| microlancet::cm::verify_cm_with_progress(linkage, flexures, &cfg, bar))?.map_err(|e| run_error(py, one_line(&e)))?;
            json_text(py, &report)
        }
        _ => {
            let cfg = microlancet::sim::VerifyConfig::scaled_to(linkage);
            let report = run_interruptible(py, progress, |bar| microlancet::sim::verify_with_progress(linkage, &cfg, bar))?.map_err(|e| run_error(py, one_line(&e)))?;
            json_text(py, &report)
        }
    }
}

/// `study`: every case of the shard (all by default), in memory, as the table's Parquet bytes
/// (the columns `microlancet study` writes).
#[pyfunction]
#[pyo3(signature = (path, shard, threads, allow_large, progress))]
fn study_parquet<'py>(
    py: Python<'py>,
    path: PathBuf,
    shard: Option<String>,
    threads: Option<usize>,
    allow_large: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    use microlancet::study::{self, Shard, Study};
    if !path.exists() {
        return Err(PyFileNotFoundError::new_err((
            2,
            format!("{}: cannot read; hint: check the path and that the file exists and is readable", path.display()),
            path.display().to_string(),
        )));
    }
    let spec = Study::from_path(&path).map_err(|e| study_error(py, &e))?;
    spec.check_size(allow_large).map_err(|e| study_error(py, &e))?;
    let shard = match shard {
        Some(text) => Shard::parse(&text).map_err(|e| PyValueError::new_err(format!("shard: {}", one_line(&e))))?,
        None => Shard::ALL,
    };
    let threads = match threads {
        Some(0) => return Err(PyValueError::new_err("threads = 0: give at least 1 worker thread")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let todo = shard.cases(spec.case_count());
    let options = study::RunOptions::new(&spec, threads);
    // Interruptible ([`run_interruptible`]): the cases not started are skipped, a simulating case
    // stops at its next step, and the run's scratch designs are removed.
    let table = run_interruptible(py, progress, |bar| -> Result<study::Table, study::StudyError> {
        let rows = study::run_cases(&spec, &todo, &options, bar, &mut |_| Ok(()))?;
        Ok(study::rows_to_columns(&spec, &rows).sorted_by_case())
    })?
    .map_err(|e| study_error(py, &e))?;
    let bytes = columns::write_parquet(&table.columns).map_err(|e| run_error(py, one_line(&e)))?;
    Ok(PyBytes::new(py, &bytes))
}

/// Wall times (s) of `repeats` runs of the Rust batch path over `du_um`, timed here without
/// Python, into warm buffers (one untimed run first): the closed form's own throughput, which the
/// README compares with `tip_path`'s in the same process (python/bench.py).
#[pyfunction]
fn batch_seconds(py: Python<'_>, linkage: &PyLinkage, du_um: PyBuffer<f64>, repeats: usize) -> PyResult<Vec<f64>> {
    let du = input_slice(&du_um, "du_um")?;
    let n = du.len();
    let linkage = &linkage.linkage;
    py.detach(|| {
        let (mut x, mut y, mut rho) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        linkage.evaluate_batch(du, &mut x, &mut y, &mut rho)?;
        let mut times = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let t = Instant::now();
            linkage.evaluate_batch(std::hint::black_box(du), &mut x, &mut y, &mut rho)?;
            std::hint::black_box((&x, &y, &rho));
            times.push(t.elapsed().as_secs_f64());
        }
        Ok(times)
    })
    .map_err(|e: microlancet::error::KinematicsError| design_error(py, &e))
}

/// Wall time (s) of the run alone, as the CLI runs it (`Recorder` on no target, the recording
/// observer, every 20th step): what `simulate` adds over the CLI is its time minus this one.
#[pyfunction]
fn simulate_core_seconds(py: Python<'_>, scene: &PyScene) -> PyResult<f64> {
    let scene = &scene.scene;
    py.detach(|| {
        let started = Instant::now();
        let mut rec = Recorder::open(&RecordTarget::None, &scene.name).map_err(|e| one_line(&e))?.with_every_n_steps(20);
        let mut samples = Vec::new();
        {
            let mut observer = RecordingObserver::new(&mut rec, None);
            cutting::simulate(scene, &mut observer, &mut samples).map_err(|e| one_line(&e))?;
        }
        Ok::<f64, String>(started.elapsed().as_secs_f64())
    })
    .map_err(|e| run_error(py, e))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLinkage>()?;
    m.add_class::<PyScene>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(clearance_json, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_json, m)?)?;
    m.add_function(wrap_pyfunction!(verify_json, m)?)?;
    m.add_function(wrap_pyfunction!(study_parquet, m)?)?;
    m.add_function(wrap_pyfunction!(batch_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_core_seconds, m)?)?;
    Ok(())
}
