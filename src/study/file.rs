//! The study file as written and as checked. A study names a base scene, crosses lists or
//! ranges of [`Parameter`]s over it, optionally draws fabrication tolerances per case, names the
//! outputs to collect and an objective. Every error is one line naming file:line:key.
//!
//! ```toml
//! [study]
//! name = "lumen-study"
//! scene = "default.toml"      # relative to the study file
//! seed = 1
//! [parameters]
//! lumen_diameter_um = [1500.0, 2000.0, 3000.0]
//! scale = { from = 0.9, to = 1.1, steps = 3 }
//! plaque_material = ["lipid", "fibrous"]
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::cases::ParamValue;
use super::seed::fnv1a64;
use super::StudyError;
use crate::error::{InputError, Location};
use crate::input::{from_toml_error, invalid, locate, Table};
use crate::scene::Scene;

/// Cases a study may have without `--allow-large` (or a larger `[study] max_cases`).
pub const DEFAULT_MAX_CASES: u64 = 10_000;

/// A parameter a study can cross. Its file key is also its column name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Parameter {
    /// `lumen.diameter_um`, µm.
    LumenDiameterUm,
    /// `lumen.cardiac_phase`: the run's start in the cardiac cycle, fraction of the R–R interval
    /// from the R wave (the base scene's lumen must pulsate, `[lumen] pressure_mmHg`). It sets the
    /// radius the simulated outputs' walls are held at; the clearance is the worst phase's whatever
    /// it says.
    CardiacPhase,
    /// `plaque[*].material` of every deposit (a preset name).
    PlaqueMaterial,
    /// Peak thickness of every deposit's profile, µm (its profile scaled to it).
    PlaqueThicknessUm,
    /// Geometric scale factor of the design's link lengths and u0 (hinges kept).
    Scale,
    /// Tip offset FN (the blade beyond F) of the unscaled design, µm (`geometry.p_um`; scaled
    /// with the design). It changes ρ_k and the tip's path; absent: the design's own p.
    TipOffsetUm,
    /// Hinge beam width, µm, at the base design's beam length (k ∝ w³, seed eq. 1).
    HingeWidthUm,
    /// `device.model`: the lancet's model in the simulated outputs, `prbm` or `cm` (the
    /// closed-form outputs are the PRBM's either way).
    Model,
    /// `device.offset_x_um`, µm.
    OffsetXUm,
    /// Gap from the tip to the plaque surface of a right-wall deposit at Δu = 0, µm: sets
    /// `device.offset_x_um` (straight lumens only).
    TipGapUm,
    /// `device.offset_y_um`, µm.
    OffsetYUm,
    /// `device.rotation_deg`, deg.
    RotationDeg,
    /// `stroke.amplitude_um`, µm.
    AmplitudeUm,
    /// `stroke.frequency_Hz`, Hz.
    FrequencyHz,
    /// `stroke.force_limit_mN`, mN.
    ForceLimitMn,
    /// `feed.preload_mN`, mN.
    PreloadMn,
    /// `stroke.strokes` (simulated studies).
    Strokes,
}

impl Parameter {
    /// Every parameter, in the order cases vary them (the last fastest) and columns appear.
    pub const ALL: [Parameter; 17] = [
        Parameter::LumenDiameterUm,
        Parameter::CardiacPhase,
        Parameter::PlaqueMaterial,
        Parameter::PlaqueThicknessUm,
        Parameter::Scale,
        Parameter::TipOffsetUm,
        Parameter::HingeWidthUm,
        Parameter::Model,
        Parameter::OffsetXUm,
        Parameter::TipGapUm,
        Parameter::OffsetYUm,
        Parameter::RotationDeg,
        Parameter::AmplitudeUm,
        Parameter::FrequencyHz,
        Parameter::ForceLimitMn,
        Parameter::PreloadMn,
        Parameter::Strokes,
    ];

    /// Key in `[parameters]` and column name, with its unit.
    pub const fn name(self) -> &'static str {
        match self {
            Parameter::LumenDiameterUm => "lumen_diameter_um",
            Parameter::CardiacPhase => "cardiac_phase",
            Parameter::PlaqueMaterial => "plaque_material",
            Parameter::PlaqueThicknessUm => "plaque_thickness_um",
            Parameter::Scale => "scale",
            Parameter::TipOffsetUm => "tip_offset_um",
            Parameter::HingeWidthUm => "hinge_width_um",
            Parameter::Model => "model",
            Parameter::OffsetXUm => "offset_x_um",
            Parameter::TipGapUm => "tip_gap_um",
            Parameter::OffsetYUm => "offset_y_um",
            Parameter::RotationDeg => "rotation_deg",
            Parameter::AmplitudeUm => "amplitude_um",
            Parameter::FrequencyHz => "frequency_Hz",
            Parameter::ForceLimitMn => "force_limit_mN",
            Parameter::PreloadMn => "preload_mN",
            Parameter::Strokes => "strokes",
        }
    }

    /// Whether the values are text (material names) rather than numbers.
    pub const fn is_text(self) -> bool {
        matches!(self, Parameter::PlaqueMaterial | Parameter::Model)
    }

    /// Whether it describes the vessel and its plaque (a scenario the design must cope with)
    /// rather than the design or how it is driven.
    pub const fn is_scenario(self) -> bool {
        matches!(self, Parameter::LumenDiameterUm | Parameter::CardiacPhase | Parameter::PlaqueMaterial | Parameter::PlaqueThicknessUm)
    }

    /// The parameter of a `[parameters]` key.
    pub fn parse(name: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// Something a study can collect per case. Its name is its column name, with its unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Output {
    /// ρ_k at Δu = 0 (eq. 36), dimensionless.
    RhoK,
    /// Smallest ρ_k over the stroke, dimensionless.
    RhoKMin,
    /// Largest hinge bending stress over the stroke, MPa.
    MaxHingeStressMpa,
    /// Minimum wall clearance of the nominal device over the stroke (closed form), µm.
    MinClearanceUm,
    /// Available over required cutting force at Δu = 0 ([`crate::cutting::force_margin`]).
    ForceMargin,
    /// The same at full stroke.
    ForceMarginFullStroke,
    /// 5th percentile of the minimum clearance over the tolerance draws, µm.
    ToleranceClearanceP5Um,
    /// Fraction of tolerance draws whose clearance meets the scene's required margin.
    TolerancePassFraction,
    /// Removed volume per stroke, µm³ (simulated).
    RemovedVolumePerStrokeUm3,
    /// Deepest cut, µm (simulated).
    DepthOfCutUm,
    /// Peak tip force, mN (simulated).
    PeakTipForceMn,
    /// Peak pressure on the healthy wall, kPa (simulated).
    WallPressurePeakKpa,
    /// Debris pieces (simulated).
    DebrisCount,
}

impl Output {
    /// Every output, in column order.
    pub const ALL: [Output; 13] = [
        Output::RhoK,
        Output::RhoKMin,
        Output::MaxHingeStressMpa,
        Output::MinClearanceUm,
        Output::ForceMargin,
        Output::ForceMarginFullStroke,
        Output::ToleranceClearanceP5Um,
        Output::TolerancePassFraction,
        Output::RemovedVolumePerStrokeUm3,
        Output::DepthOfCutUm,
        Output::PeakTipForceMn,
        Output::WallPressurePeakKpa,
        Output::DebrisCount,
    ];

    /// Column name with its unit.
    pub const fn name(self) -> &'static str {
        match self {
            Output::RhoK => "rho_k",
            Output::RhoKMin => "rho_k_min",
            Output::MaxHingeStressMpa => "max_hinge_stress_MPa",
            Output::MinClearanceUm => "min_clearance_um",
            Output::ForceMargin => "force_margin",
            Output::ForceMarginFullStroke => "force_margin_full_stroke",
            Output::ToleranceClearanceP5Um => "tolerance_clearance_p5_um",
            Output::TolerancePassFraction => "tolerance_pass_fraction",
            Output::RemovedVolumePerStrokeUm3 => "removed_volume_per_stroke_um3",
            Output::DepthOfCutUm => "depth_of_cut_um",
            Output::PeakTipForceMn => "peak_tip_force_mN",
            Output::WallPressurePeakKpa => "wall_pressure_peak_kPa",
            Output::DebrisCount => "debris_count",
        }
    }

    /// Whether it needs the cutting simulation (`simulate = true`).
    pub const fn is_simulated(self) -> bool {
        matches!(self, Output::RemovedVolumePerStrokeUm3 | Output::DepthOfCutUm | Output::PeakTipForceMn | Output::WallPressurePeakKpa | Output::DebrisCount)
    }

    /// Whether it needs tolerance draws (`[monte_carlo]`).
    pub const fn is_tolerance(self) -> bool {
        matches!(self, Output::ToleranceClearanceP5Um | Output::TolerancePassFraction)
    }

    /// The output of a column name.
    pub fn parse(name: &str) -> Option<Output> {
        Output::ALL.into_iter().find(|o| o.name() == name)
    }
}

/// Fabrication tolerance draws per case (uniform within ± the half-widths).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Devices drawn per case.
    pub draws: usize,
    /// Half-width on every link length, µm.
    pub link_length_tol_um: f64,
    /// Half-width on the hinge width, µm.
    pub hinge_width_tol_um: f64,
    /// Δu samples of each drawn device's clearance sweep.
    pub clearance_samples: usize,
}

/// The design synthesis asked for: per lumen diameter, the case with the largest `maximize`
/// whose clearance (under the tolerance draws when there are any) meets the requirement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// Output to maximise.
    pub maximize: Output,
    /// Required clearance to the healthy wall, µm.
    pub required_clearance_um: f64,
}

/// A checked study.
#[derive(Debug, Clone)]
pub struct Study {
    /// Name.
    pub name: String,
    /// Study file (messages).
    pub path: PathBuf,
    /// Study file text (to locate keys in messages).
    pub text: String,
    /// Base scene file.
    pub scene_path: PathBuf,
    /// Base scene text (cases edit its TOML values).
    pub scene_text: String,
    /// Base scene, loaded once to check it.
    pub base: Scene,
    /// Study seed.
    pub seed: u64,
    /// Case bound without `--allow-large`.
    pub max_cases: u64,
    /// Whether each case also runs the cutting simulation.
    pub simulate: bool,
    /// Δu samples of each case's analytic clearance sweep (`None`: the scene's).
    pub clearance_samples: Option<u32>,
    /// Crossed parameters with their values, in [`Parameter::ALL`] order.
    pub parameters: Vec<(Parameter, Vec<ParamValue>)>,
    /// Tolerance draws per case.
    pub tolerances: Option<Tolerances>,
    /// Collected outputs, in [`Output::ALL`] order.
    pub outputs: Vec<Output>,
    /// Optional objective.
    pub objective: Option<Objective>,
    /// Hash of the study and base scene texts: rows of different studies never mix.
    pub hash: u64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    study: StudySection,
    #[serde(default)]
    parameters: toml::Table,
    #[serde(default)]
    monte_carlo: Option<MonteCarloSection>,
    #[serde(default)]
    outputs: Option<OutputsSection>,
    #[serde(default)]
    objective: Option<ObjectiveSection>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudySection {
    name: String,
    scene: String,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    max_cases: Option<u64>,
    #[serde(default)]
    simulate: Option<bool>,
    #[serde(default)]
    clearance_samples: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MonteCarloSection {
    draws: usize,
    link_length_tol_um: f64,
    hinge_width_tol_um: f64,
    #[serde(default)]
    clearance_samples: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputsSection {
    collect: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectiveSection {
    maximize: String,
    required_clearance_um: f64,
}

/// Messages about one study file.
struct Ctx<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Ctx<'_> {
    fn bad(&self, table: &str, key: &str, problem: impl Into<String>, hint: impl Into<String>) -> InputError {
        invalid(self.path, self.text, Table::plain(table), key, problem, hint)
    }
}

impl Study {
    /// Reads and checks a study file and its base scene.
    ///
    /// # Errors
    /// [`StudyError::Input`], one line naming file:line:key: unreadable files, TOML syntax, an
    /// unknown parameter or output, empty or non-finite values, a bad base scene.
    pub fn from_path(path: &Path) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Io { path: path.to_path_buf(), source })?;
        Study::from_toml_str(&text, path)
    }

    /// Parses and checks study text; `path` locates the base scene and names the file in messages.
    ///
    /// # Errors
    /// See [`Study::from_path`].
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Study, StudyError> {
        let file: StudyFile = toml::from_str(text).map_err(|e| from_toml_error(path, text, &e))?;
        let ctx = Ctx { path, text };
        if file.study.name.trim().is_empty() {
            return Err(ctx.bad("study", "name", "must not be empty", "give the study a name").into());
        }
        let scene_path = path.parent().map(|d| d.join(&file.study.scene)).unwrap_or_else(|| PathBuf::from(&file.study.scene));
        let scene_text = std::fs::read_to_string(&scene_path)
            .map_err(|e| ctx.bad("study", "scene", format!("cannot read the base scene {}: {e}", scene_path.display()), "give a scene file path relative to the study file"))?;
        let base = Scene::from_toml_str(&scene_text, &scene_path)?;
        let parameters = ctx.parameters(&file.parameters)?;
        let simulate = file.study.simulate.unwrap_or(false);
        let tolerances = file.monte_carlo.as_ref().map(|m| ctx.tolerances(m)).transpose()?;
        let outputs = ctx.outputs(file.outputs.as_ref(), simulate, tolerances.is_some())?;
        let objective = file.objective.as_ref().map(|o| ctx.objective(o, &outputs)).transpose()?;
        let max_cases = file.study.max_cases.unwrap_or(DEFAULT_MAX_CASES);
        let hash = fnv1a64(&[text.as_bytes(), &b"\0"[..], scene_text.as_bytes()]);
        Ok(Study {
            name: file.study.name.clone(),
            path: path.to_path_buf(),
            text: text.to_string(),
            scene_path,
            scene_text,
            base,
            seed: file.study.seed.unwrap_or(1),
            max_cases,
            simulate,
            clearance_samples: file.study.clearance_samples,
            parameters,
            tolerances,
            outputs,
            objective,
            hash,
        })
    }

    /// Number of cases: the product of the parameter lists' lengths (1 with no parameters).
    pub fn case_count(&self) -> u64 {
        self.parameters.iter().map(|(_, v)| v.len() as u64).product()
    }

    /// Refuses a study with more cases than its bound unless `allow_large`.
    ///
    /// # Errors
    /// [`StudyError::Input`] naming the `[parameters]` table's line.
    pub fn check_size(&self, allow_large: bool) -> Result<(), StudyError> {
        let n = self.case_count();
        if allow_large || n <= self.max_cases {
            return Ok(());
        }
        Err(InputError::Invalid {
            at: Location { file: self.path.clone(), line: locate(&self.text, Table::plain("parameters"), ""), key: "parameters".into() },
            problem: format!("{n} cases exceed the bound of {} cases", self.max_cases),
            hint: "pass --allow-large, raise [study] max_cases, or shorten the parameter lists".into(),
        }
        .into())
    }
}

impl Ctx<'_> {
    fn parameters(&self, table: &toml::Table) -> Result<Vec<(Parameter, Vec<ParamValue>)>, InputError> {
        for key in table.keys() {
            if Parameter::parse(key).is_none() {
                let names: Vec<&str> = Parameter::ALL.iter().map(|p| p.name()).collect();
                return Err(self.bad("parameters", key, format!("unknown parameter `{key}`"), format!("expected one of: {}", names.join(", "))));
            }
        }
        if table.contains_key(Parameter::OffsetXUm.name()) && table.contains_key(Parameter::TipGapUm.name()) {
            return Err(self.bad("parameters", "tip_gap_um", "both offset_x_um and tip_gap_um place the device across the lumen", "keep one of the two"));
        }
        let mut out = Vec::new();
        for p in Parameter::ALL {
            if let Some(v) = table.get(p.name()) {
                out.push((p, self.values(p, v)?));
            }
        }
        Ok(out)
    }

    fn values(&self, p: Parameter, v: &toml::Value) -> Result<Vec<ParamValue>, InputError> {
        let key = p.name();
        let form = match p {
            Parameter::Model => "a list of models, e.g. [\"prbm\", \"cm\"]",
            _ if p.is_text() => "a list of material names, e.g. [\"lipid\", \"fibrous\"]",
            _ => "a list of numbers or { from = a, to = b, steps = n }",
        };
        let bad = |problem: String| self.bad("parameters", key, problem, format!("give {form}"));
        let values = match v {
            toml::Value::Array(items) => {
                items.iter().map(|item| self.scalar(p, item)).collect::<Option<Vec<_>>>().ok_or_else(|| bad(format!("`{key}` holds a value of the wrong type")))?
            }
            toml::Value::Table(t) if !p.is_text() => self.range(t).ok_or_else(|| bad("a range needs numbers `from`, `to` and an integer `steps` ≥ 1, nothing else".into()))?,
            other => vec![self.scalar(p, other).ok_or_else(|| bad(format!("`{key}` holds a value of the wrong type")))?],
        };
        if values.is_empty() {
            return Err(bad("the list is empty".into()));
        }
        if let Some(x) = values.iter().find_map(|v| v.number().filter(|x| !x.is_finite())) {
            return Err(bad(format!("{x} is not finite")));
        }
        if let Some(m) = values.iter().find_map(|v| match v {
            ParamValue::Text(m) if p == Parameter::Model && crate::scene::MechanismModel::parse(m).is_none() => Some(m),
            _ => None,
        }) {
            return Err(bad(format!("unknown model `{m}`")));
        }
        if p == Parameter::Strokes && values.iter().any(|v| v.number().is_some_and(|x| x.fract() != 0.0 || x < 1.0)) {
            return Err(self.bad("parameters", key, "strokes must be whole numbers ≥ 1", "give integers, e.g. [5, 10]"));
        }
        Ok(values)
    }

    fn scalar(&self, p: Parameter, v: &toml::Value) -> Option<ParamValue> {
        match (p.is_text(), v) {
            (true, toml::Value::String(s)) => Some(ParamValue::Text(s.clone())),
            (false, toml::Value::Float(x)) => Some(ParamValue::Number(*x)),
            (false, toml::Value::Integer(i)) => Some(ParamValue::Number(*i as f64)),
            _ => None,
        }
    }

    fn range(&self, t: &toml::Table) -> Option<Vec<ParamValue>> {
        let num = |k: &str| t.get(k).and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)));
        let (from, to, steps) = (num("from")?, num("to")?, t.get("steps")?.as_integer()?);
        if t.len() != 3 || steps < 1 {
            return None;
        }
        let n = steps as usize;
        Some((0..n).map(|i| ParamValue::Number(if n == 1 { from } else { from + (to - from) * i as f64 / (n - 1) as f64 })).collect())
    }

    fn tolerances(&self, m: &MonteCarloSection) -> Result<Tolerances, InputError> {
        if m.draws == 0 {
            return Err(self.bad("monte_carlo", "draws", "must be at least 1", "draw at least one device per case, or remove [monte_carlo]"));
        }
        for (key, v) in [("link_length_tol_um", m.link_length_tol_um), ("hinge_width_tol_um", m.hinge_width_tol_um)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(self.bad("monte_carlo", key, format!("must be a finite tolerance ≥ 0 µm, got {v}"), "give the half-width of the uniform tolerance"));
            }
        }
        let clearance_samples = m.clearance_samples.unwrap_or(101);
        if clearance_samples < 2 {
            return Err(self.bad("monte_carlo", "clearance_samples", "needs at least 2 Δu samples", "e.g. clearance_samples = 101"));
        }
        Ok(Tolerances { draws: m.draws, link_length_tol_um: m.link_length_tol_um, hinge_width_tol_um: m.hinge_width_tol_um, clearance_samples })
    }

    fn outputs(&self, o: Option<&OutputsSection>, simulate: bool, tolerance: bool) -> Result<Vec<Output>, InputError> {
        let Some(o) = o else {
            return Ok(Output::ALL.into_iter().filter(|x| (simulate || !x.is_simulated()) && (tolerance || !x.is_tolerance())).collect());
        };
        let mut out = Vec::new();
        for name in &o.collect {
            let Some(x) = Output::parse(name) else {
                let names: Vec<&str> = Output::ALL.iter().map(|x| x.name()).collect();
                return Err(self.bad("outputs", "collect", format!("unknown output `{name}`"), format!("expected some of: {}", names.join(", "))));
            };
            if x.is_simulated() && !simulate {
                return Err(self.bad("outputs", "collect", format!("`{name}` needs the cutting simulation"), "add `simulate = true` to [study] (seconds per case) or drop it"));
            }
            if x.is_tolerance() && !tolerance {
                return Err(self.bad("outputs", "collect", format!("`{name}` needs tolerance draws"), "add a [monte_carlo] table or drop it"));
            }
            out.push(x);
        }
        out.sort();
        out.dedup();
        Ok(out)
    }

    fn objective(&self, o: &ObjectiveSection, outputs: &[Output]) -> Result<Objective, InputError> {
        let maximize = Output::parse(&o.maximize)
            .filter(|x| outputs.contains(x))
            .ok_or_else(|| self.bad("objective", "maximize", format!("`{}` is not a collected output", o.maximize), "name one of the study's outputs, e.g. \"force_margin\""))?;
        if !o.required_clearance_um.is_finite() {
            return Err(self.bad("objective", "required_clearance_um", "must be finite", "give the clearance to keep to the healthy wall, µm"));
        }
        Ok(Objective { maximize, required_clearance_um: o.required_clearance_um })
    }
}
