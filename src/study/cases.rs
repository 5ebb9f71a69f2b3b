//! Cases: the cartesian product of the parameter lists, case `i` found by mixed radix (the last
//! parameter of [`Parameter::ALL`] varies fastest), and the edits of the base scene's TOML table
//! values that make its scene. The edited table goes through the normal scene loader, so every
//! validation of a hand-written scene applies to every case.

use std::path::{Path, PathBuf};

use super::file::{Parameter, Study};
use crate::scene::Scene;

/// One value of a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A number in the parameter's unit.
    Number(f64),
    /// A name (material preset).
    Text(String),
}

impl ParamValue {
    /// The number, if it is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            ParamValue::Number(x) => Some(*x),
            ParamValue::Text(_) => None,
        }
    }
}

/// One case of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Index in the study, from 0.
    pub index: u64,
    /// Its value of every crossed parameter, in [`Parameter::ALL`] order.
    pub values: Vec<(Parameter, ParamValue)>,
}

impl Case {
    /// The value of `p`, if the study crosses it.
    pub fn get(&self, p: Parameter) -> Option<&ParamValue> {
        self.values.iter().find(|(q, _)| *q == p).map(|(_, v)| v)
    }

    fn number(&self, p: Parameter) -> Option<f64> {
        self.get(p).and_then(ParamValue::number)
    }
}

/// Case `index` of `study` (mixed radix over the parameter lists); `None` past the last case.
pub fn case_at(study: &Study, index: u64) -> Option<Case> {
    if index >= study.case_count() {
        return None;
    }
    let mut rest = index;
    let mut values: Vec<(Parameter, ParamValue)> = Vec::with_capacity(study.parameters.len());
    for (p, list) in study.parameters.iter().rev() {
        let n = list.len() as u64;
        values.push((*p, list[(rest % n) as usize].clone()));
        rest /= n;
    }
    values.reverse();
    Some(Case { index, values })
}

/// A case that cannot be turned into a scene (its row's error).
pub type CaseError = String;

/// What every case of a run starts from: the base scene's table, parsed once, and the scaled
/// designs.
#[derive(Debug, Clone)]
pub struct CaseBuilder {
    /// The base scene's TOML table.
    pub base: toml::Table,
    /// Design variants per `scale` and `tip_offset_um` values.
    pub designs: DesignVariants,
    /// The folder they are written in (named `design-variants` in messages).
    pub scratch: PathBuf,
}

impl CaseBuilder {
    /// Parses the base scene and writes the design variants into `scratch`.
    ///
    /// # Errors
    /// A scaled design that cannot be written.
    pub fn new(study: &Study, scratch: &Path) -> Result<CaseBuilder, super::StudyError> {
        let base: toml::Table = toml::from_str(&study.scene_text).map_err(|e| super::StudyError::Mismatch(format!("base scene: {}", e.message())))?;
        Ok(CaseBuilder { base, designs: DesignVariants::write(study, scratch)?, scratch: scratch.to_path_buf() })
    }
}

/// Design variants written once per (scale, tip offset) pair before a run (the scene loader
/// reads designs from files), each with its neutral tip N₀ in the seed frame when it assembles.
#[derive(Debug, Clone, Default)]
pub struct DesignVariants {
    files: Vec<(Variant, PathBuf, Option<nalgebra::Point2<f64>>)>,
}

/// `(scale, tip offset)`; `None`: the design's own p.
type Variant = (f64, Option<f64>);

fn variant_of(case: &Case) -> Variant {
    (case.number(Parameter::Scale).unwrap_or(1.0), case.number(Parameter::TipOffsetUm))
}

impl DesignVariants {
    fn get(&self, v: Variant) -> Option<&(Variant, PathBuf, Option<nalgebra::Point2<f64>>)> {
        self.files.iter().find(|(w, _, _)| *w == v)
    }

    /// Writes the base design for every combination of the study's `scale` and `tip_offset_um`
    /// values into `dir` (nothing when the study crosses neither).
    ///
    /// # Errors
    /// A file that cannot be written, or a base design that does not parse.
    pub fn write(study: &Study, dir: &Path) -> Result<DesignVariants, super::StudyError> {
        let list = |p: Parameter| study.parameters.iter().find(|(q, _)| *q == p).map(|(_, l)| l.iter().filter_map(ParamValue::number).collect::<Vec<f64>>());
        let (scales, offsets) = (list(Parameter::Scale), list(Parameter::TipOffsetUm));
        if scales.is_none() && offsets.is_none() {
            return Ok(DesignVariants::default());
        }
        let base_text = match &study.base.device.design_path {
            Some(p) => std::fs::read_to_string(p).map_err(|source| super::StudyError::Io { path: p.clone(), source })?,
            None => crate::design::PAPER_DESIGN_TOML.to_string(),
        };
        let base: toml::Table = toml::from_str(&base_text).map_err(|e| super::StudyError::Mismatch(format!("base design: {}", e.message())))?;
        std::fs::create_dir_all(dir).map_err(|source| super::StudyError::Io { path: dir.to_path_buf(), source })?;
        let offsets: Vec<Option<f64>> = offsets.map_or(vec![None], |o| o.into_iter().map(Some).collect());
        let mut files = Vec::new();
        for (i, s) in scales.unwrap_or(vec![1.0]).into_iter().enumerate() {
            for (j, p) in offsets.iter().enumerate() {
                let path = dir.join(format!("design-{i}-{j}.toml"));
                let text = toml::to_string(&design_variant(&base, s, *p)).unwrap_or_default();
                std::fs::write(&path, text).map_err(|source| super::StudyError::Io { path: path.clone(), source })?;
                let tip = crate::kinematics::Linkage::from_path(&path).ok().and_then(|l| l.tip(0.0).ok());
                files.push(((s, *p), path, tip));
            }
        }
        Ok(DesignVariants { files })
    }
}

/// The design table with the tip offset set (when given) and every `[geometry]` length
/// (`*_um`, p included) multiplied by `scale`; the angles, root signs and hinges stay (ρ_k is
/// scale-free, the hinges keep their k).
fn design_variant(base: &toml::Table, scale: f64, tip_offset_um: Option<f64>) -> toml::Table {
    let mut t = base.clone();
    if let Some(toml::Value::Table(g)) = t.get_mut("geometry") {
        if let Some(p) = tip_offset_um {
            g.insert("p_um".into(), toml::Value::Float(p));
        }
        for (k, v) in g.iter_mut() {
            if k.ends_with("_um") {
                if let Some(x) = v.as_float().or_else(|| v.as_integer().map(|i| i as f64)) {
                    *v = toml::Value::Float(x * scale);
                }
            }
        }
    }
    t
}

/// The scene of `case`: the base scene's TOML values edited, then loaded and validated by
/// [`Scene::from_toml_str`] under the name `<scene file>#case<i>`; messages name it by its file
/// name (`default.toml#case7`), their lines are the edited text's.
///
/// # Errors
/// The one-line message of an edit that does not apply or of the scene loader.
pub fn case_scene(study: &Study, case: &Case, builder: &CaseBuilder) -> Result<Scene, CaseError> {
    let mut table = builder.base.clone();
    apply(study, case, &builder.designs, &mut table)?;
    // A study that never steps the multibody (closed-form and clearance outputs) does not hold its
    // cases to the scene's step count: the loader then picks one inside the verified step box of
    // each case's design (a stiffer hinge has a shorter first-mode period, so a shorter step).
    if !study.outputs.iter().any(|o| o.is_simulated()) {
        if let Some(toml::Value::Table(sim)) = table.get_mut("sim") {
            sim.remove("steps_per_stroke");
            sim.remove("dt_s");
        }
    }
    let text = toml::to_string(&table).map_err(|e| e.to_string())?;
    let mut name = study.scene_path.as_os_str().to_owned();
    name.push(format!("#case{}", case.index));
    // Messages name the scene by its file name only and the variants' folder by a fixed name, so
    // that a row depends neither on the folder the study ran from nor on the process (shards run
    // elsewhere must give the same rows).
    let short = format!("{}#case{}", study.scene_path.file_name().map_or(std::borrow::Cow::Borrowed("scene"), |n| n.to_string_lossy()), case.index);
    let scratch = builder.scratch.display().to_string();
    Scene::from_toml_str(&text, Path::new(&name)).map_err(|e| e.to_string().replace(&name.to_string_lossy().into_owned(), &short).replace(&scratch, "design-variants"))
}

fn apply(study: &Study, case: &Case, designs: &DesignVariants, t: &mut toml::Table) -> Result<(), CaseError> {
    let set = |t: &mut toml::Table, table: &str, key: &str, v: toml::Value| -> Result<(), CaseError> {
        match t.get_mut(table) {
            Some(toml::Value::Table(inner)) => {
                inner.insert(key.to_string(), v);
                Ok(())
            }
            _ => Err(format!("the base scene has no [{table}] table to set `{key}` in")),
        }
    };
    let f = toml::Value::Float;
    for (p, v) in &case.values {
        match (p, v) {
            (Parameter::LumenDiameterUm, ParamValue::Number(x)) => set(t, "lumen", "diameter_um", f(*x))?,
            (Parameter::CardiacPhase, ParamValue::Number(x)) => set(t, "lumen", "cardiac_phase", f(*x))?,
            (Parameter::OffsetXUm, ParamValue::Number(x)) => set(t, "device", "offset_x_um", f(*x))?,
            (Parameter::OffsetYUm, ParamValue::Number(x)) => set(t, "device", "offset_y_um", f(*x))?,
            (Parameter::RotationDeg, ParamValue::Number(x)) => set(t, "device", "rotation_deg", f(*x))?,
            (Parameter::AmplitudeUm, ParamValue::Number(x)) => set(t, "stroke", "amplitude_um", f(*x))?,
            (Parameter::FrequencyHz, ParamValue::Number(x)) => set(t, "stroke", "frequency_Hz", f(*x))?,
            (Parameter::ForceLimitMn, ParamValue::Number(x)) => set(t, "stroke", "force_limit_mN", f(*x))?,
            (Parameter::Strokes, ParamValue::Number(x)) => set(t, "stroke", "strokes", toml::Value::Integer(*x as i64))?,
            (Parameter::PreloadMn, ParamValue::Number(x)) => set(t, "feed", "preload_mN", f(*x))?,
            (Parameter::HingeWidthUm, ParamValue::Number(w)) => {
                set(t, "device", "hinge_width_um", f(*w))?;
                set(t, "device", "hinge_length_um", f(study.base.device.linkage.design.hinges.length_um))?;
            }
            (Parameter::Scale | Parameter::TipOffsetUm, ParamValue::Number(_)) => {}
            (Parameter::Model, ParamValue::Text(m)) => set(t, "device", "model", toml::Value::String(m.clone()))?,
            (Parameter::PlaqueMaterial, ParamValue::Text(m)) => for_each_deposit(t, |d| {
                d.insert("material".into(), toml::Value::String(m.clone()));
                Some(())
            })?,
            (Parameter::PlaqueThicknessUm, ParamValue::Number(h)) => for_each_deposit(t, |d| scale_profile(d, *h))?,
            (Parameter::TipGapUm, ParamValue::Number(_)) => {}
            (p, v) => return Err(format!("`{}` cannot take the value {v:?}", p.name())),
        }
    }
    let variant = designs.get(variant_of(case));
    if let Some((_, path, _)) = variant {
        set(t, "device", "design", toml::Value::String(path.display().to_string()))?;
    }
    if let Some(gap) = case.number(Parameter::TipGapUm) {
        let n0 = match variant {
            Some((_, _, Some(tip))) => *tip,
            Some((_, _, None)) => return Err("tip_gap_um: this design variant does not assemble at u0".into()),
            None => study.base.device.linkage.tip(0.0).map_err(|e| e.to_string())?,
        };
        let x = offset_for_tip_gap(t, n0, study.base.device.tip_radius_um, gap)?;
        set(t, "device", "offset_x_um", f(x))?;
    }
    Ok(())
}

/// Applies `edit` to every `[[plaque]]` table; an edit returning `None` means "not applicable".
fn for_each_deposit(t: &mut toml::Table, mut edit: impl FnMut(&mut toml::Table) -> Option<()>) -> Result<(), CaseError> {
    let Some(toml::Value::Array(list)) = t.get_mut("plaque") else {
        return Err("the base scene has no [[plaque]] to edit".into());
    };
    for (i, d) in list.iter_mut().enumerate() {
        let toml::Value::Table(d) = d else { return Err(format!("plaque[{i}] is not a table")) };
        edit(d).ok_or_else(|| format!("plaque[{i}] cannot take this value (plaque_thickness_um needs a `profile_um` deposit)"))?;
    }
    Ok(())
}

/// Scales a deposit's `profile_um` thicknesses so that its peak is `h_um`.
fn scale_profile(d: &mut toml::Table, h_um: f64) -> Option<()> {
    let toml::Value::Array(points) = d.get_mut("profile_um")? else { return None };
    let num = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let peak = points.iter().filter_map(|p| p.as_array().and_then(|a| a.get(1)).and_then(num)).fold(0.0, f64::max);
    if peak <= 0.0 {
        return None;
    }
    for p in points.iter_mut() {
        let toml::Value::Array(a) = p else { return None };
        let y = num(a.get(1)?)?;
        a[1] = toml::Value::Float(y * h_um / peak);
    }
    Some(())
}

/// The seed-frame offset across a straight lumen that puts the tip (radius r) `gap_um` inside
/// the surface of the deposit on the right wall: x = x_c + D/2 − t − r − gap − (R·N₀)_x, with N₀
/// the neutral tip of the case's design (seed frame) and R the device rotation.
fn offset_for_tip_gap(t: &toml::Table, n0: nalgebra::Point2<f64>, base_tip_radius_um: f64, gap_um: f64) -> Result<f64, CaseError> {
    let get = |table: &str, key: &str| t.get(table).and_then(|v| v.get(key)).and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)));
    if t.get("lumen").and_then(|l| l.get("shape")).and_then(|s| s.as_str()) != Some("straight") {
        return Err("tip_gap_um needs a straight lumen; give offset_x_um instead".into());
    }
    let diameter = get("lumen", "diameter_um").ok_or("tip_gap_um needs lumen.diameter_um")?;
    let centre_x = get("lumen", "start_x_um").unwrap_or(0.0);
    let right = t.get("plaque").and_then(|p| p.as_array()).and_then(|list| list.iter().find(|d| d.get("wall").and_then(|w| w.as_str()) == Some("right")));
    let thickness = right
        .and_then(|d| d.get("profile_um"))
        .and_then(|p| p.as_array())
        .map(|points| points.iter().filter_map(|p| p.as_array().and_then(|a| a.get(1)).and_then(|v| v.as_float())).fold(0.0, f64::max))
        .ok_or("tip_gap_um needs a deposit with `profile_um` on the right wall")?;
    let tip_radius = get("device", "tip_radius_um").unwrap_or(base_tip_radius_um);
    let rotation = get("device", "rotation_deg").unwrap_or(0.0).to_radians();
    let tip_x = rotation.cos() * n0.x - rotation.sin() * n0.y;
    Ok(centre_x + diameter / 2.0 - thickness - tip_radius - gap_um - tip_x)
}
