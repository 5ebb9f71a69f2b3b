//! Fabrication-tolerance Monte Carlo: link lengths and the hinge width drawn uniformly within
//! ± their tolerances (DRIE widths vary by a fraction of a µm), and the resulting distribution
//! of the minimum wall margin, the tip path and the hinge stiffness.
//!
//! Drawn per device: the eight PRBM lengths a, b, c, d, e, g, h_a, h_b and the tip offset p,
//! each within ±`link_length_tol_um`; the hinge width w within ±`hinge_width_tol_um`, one value
//! for all six hinges (the PRBM has one k). The hinge stiffness scales as k ∝ w³ (seed eq. 1,
//! k = E t w³ / (12 L) at fixed L). Positions do not depend on k, so k changes the force the
//! cable needs, not the clearance; its spread is reported for that reason. u0 is set by the
//! cable, not by fabrication, and stays nominal. The link outline width stays nominal.

use serde::Serialize;

use super::rng::Xoshiro256;
use super::{analytic_sweep, ClearanceError};
use crate::design::triangle_angle;
use crate::kinematics::Linkage;
use crate::scene::Scene;
use crate::units;

/// The Monte Carlo request.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ToleranceSpec {
    /// Devices drawn.
    pub samples: usize,
    /// PRNG seed.
    pub seed: u64,
    /// Half-width of the uniform length tolerance, µm.
    pub link_length_tol_um: f64,
    /// Half-width of the uniform hinge-width tolerance, µm.
    pub hinge_width_tol_um: f64,
    /// Δu samples of each device's analytic sweep.
    pub clearance_samples: usize,
}

impl ToleranceSpec {
    /// Checks the request, naming the offending field by its command-line flag
    /// (`--monte-carlo`, `--length-tol`, `--width-tol`).
    ///
    /// ```
    /// use microlancet::clearance::ToleranceSpec;
    /// let e = ToleranceSpec { link_length_tol_um: -0.5, ..ToleranceSpec::default() }.validate().unwrap_err();
    /// assert!(e.to_string().contains("--length-tol -0.5"));
    /// ```
    ///
    /// # Errors
    /// [`ClearanceError::InvalidSpec`] for zero devices, fewer than 2 Δu samples per device, or
    /// a negative or non-finite tolerance.
    pub fn validate(&self) -> Result<(), ClearanceError> {
        let bad = |msg: String| Err(ClearanceError::InvalidSpec(msg));
        if self.samples == 0 {
            return bad("--monte-carlo 0: draw at least 1 device".into());
        }
        let tol_ok = |t: f64| t.is_finite() && t >= 0.0;
        if !tol_ok(self.link_length_tol_um) {
            return bad(format!("--length-tol {}: give a finite link-length tolerance ≥ 0 µm", self.link_length_tol_um));
        }
        if !tol_ok(self.hinge_width_tol_um) {
            return bad(format!("--width-tol {}: give a finite hinge-width tolerance ≥ 0 µm", self.hinge_width_tol_um));
        }
        if self.clearance_samples < 2 {
            // Not a command-line option (the CLI always uses the default of 201).
            return bad(format!("clearance_samples {}: each device's analytic sweep needs at least 2 Δu samples", self.clearance_samples));
        }
        Ok(())
    }
}

impl Default for ToleranceSpec {
    /// 500 devices, seed 1, ±0.5 µm on lengths, ±0.2 µm on the hinge width, 201 Δu samples.
    fn default() -> Self {
        ToleranceSpec { samples: 500, seed: 1, link_length_tol_um: 0.5, hinge_width_tol_um: 0.2, clearance_samples: 201 }
    }
}

/// Percentiles of a sample (linear interpolation between order statistics), every field in the
/// unit of the sampled quantity (the `_um`, `_nm_per_rad` of the report field holding it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Percentiles {
    /// 5th percentile, in the sample's unit.
    pub p5: f64,
    /// Median, in the sample's unit.
    pub p50: f64,
    /// 95th percentile, in the sample's unit.
    pub p95: f64,
    /// Smallest value, in the sample's unit.
    pub min: f64,
    /// Largest value, in the sample's unit.
    pub max: f64,
    /// Mean, in the sample's unit.
    pub mean: f64,
}

impl Percentiles {
    /// Percentiles of `values`; `None` when empty or when a value is not finite.
    pub fn of(values: &[f64]) -> Option<Percentiles> {
        if values.is_empty() || !values.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let pos = p * (v.len() - 1) as f64;
            let (i, f) = (pos.floor() as usize, pos.fract());
            if i + 1 < v.len() {
                v[i] * (1.0 - f) + v[i + 1] * f
            } else {
                v[i]
            }
        };
        Some(Percentiles { p5: q(0.05), p50: q(0.5), p95: q(0.95), min: v[0], max: v[v.len() - 1], mean: v.iter().sum::<f64>() / v.len() as f64 })
    }
}

/// One drawn device's outcome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DeviceSample {
    /// Minimum wall margin over the stroke, µm.
    pub min_margin_um: f64,
    /// |N(−A) − N(0)|, µm.
    pub tip_travel_um: f64,
    /// Largest |x_N(Δu) − x_N(0)| in the seed frame (bend toward the lumen's inside), µm.
    pub tip_lateral_um: f64,
    /// Hinge width, µm.
    pub hinge_width_um: f64,
    /// Hinge stiffness, N·m/rad.
    pub hinge_k_nm_per_rad: f64,
}

/// The distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToleranceReport {
    /// Scene name.
    pub scene: String,
    /// The request.
    pub spec: ToleranceSpec,
    /// The nominal device.
    pub nominal: DeviceSample,
    /// Devices that assemble over the whole stroke.
    pub assembled: usize,
    /// Devices that do not.
    pub failed_to_assemble: usize,
    /// Minimum wall margin, µm.
    pub min_margin_um: Option<Percentiles>,
    /// Tip displacement at full stroke, µm.
    pub tip_travel_um: Option<Percentiles>,
    /// Lateral tip deviation over the stroke, µm.
    pub tip_lateral_um: Option<Percentiles>,
    /// Hinge width, µm.
    pub hinge_width_um: Option<Percentiles>,
    /// Hinge stiffness, N·m/rad (∝ w³).
    #[serde(rename = "hinge_k_Nm_per_rad")]
    pub hinge_k_nm_per_rad: Option<Percentiles>,
    /// Required margin, µm.
    pub required_margin_um: f64,
    /// Fraction of assembled devices that meet it.
    pub pass_fraction: f64,
    /// Every draw in order (`None`: the device does not assemble over the stroke). Not in the
    /// JSON (thousands of rows); see [`ToleranceReport::draw_columns`].
    #[serde(skip)]
    pub draws: Vec<Option<DeviceSample>>,
}

/// A drawn linkage and its hinge width, or `None` when it does not assemble at u0.
fn draw(nominal: &Linkage, spec: &ToleranceSpec, index: u64) -> Option<(Linkage, f64)> {
    let mut rng = Xoshiro256::for_sample(spec.seed, index);
    let tol = spec.link_length_tol_um;
    let mut d = nominal.design.clone();
    for len in [&mut d.a_um, &mut d.b_um, &mut d.c_um, &mut d.d_um, &mut d.e_um, &mut d.g_um, &mut d.h_a_um, &mut d.h_b_um] {
        *len += rng.symmetric(tol);
    }
    d.p_um = Some(nominal.p_um + rng.symmetric(tol));
    let w0 = nominal.design.hinges.width_um;
    let w = (w0 + rng.symmetric(spec.hinge_width_tol_um)).max(1e-3);
    d.hinges.k_mn_um_per_rad = nominal.design.hinges.k_mn_um_per_rad * (w / w0).powi(3);
    d.hinges.width_um = w;
    d.zeta_rad = triangle_angle(d.c_um, d.d_um, d.e_um)?;
    Linkage::new(d).ok().map(|l| (l, w))
}

/// Tip travel and lateral deviation over Δu ∈ [−A, 0].
fn tip_path(linkage: &Linkage, amplitude_um: f64, samples: usize) -> Option<(f64, f64)> {
    let n0 = linkage.tip(0.0).ok()?;
    let mut lateral: f64 = 0.0;
    let mut end = n0;
    for k in 0..samples {
        let du = -amplitude_um * k as f64 / (samples - 1) as f64;
        end = linkage.tip(du).ok()?;
        lateral = lateral.max((end.x - n0.x).abs());
    }
    Some(((end - n0).norm(), lateral))
}

fn evaluate(scene: &Scene, linkage: &Linkage, w: f64, samples: usize) -> Option<DeviceSample> {
    let report = analytic_sweep(scene, linkage, samples).ok()?;
    let (travel, lateral) = tip_path(linkage, scene.stroke.amplitude_um, samples)?;
    Some(DeviceSample {
        min_margin_um: report.min_margin_um,
        tip_travel_um: travel,
        tip_lateral_um: lateral,
        hinge_width_um: w,
        hinge_k_nm_per_rad: units::mn_um_to_nm_per_rad(linkage.design.hinges.k_mn_um_per_rad),
    })
}

/// Runs the Monte Carlo: deterministic for a seed, parallel over devices. The pass fraction
/// uses the scene's required margin (set `scene.clearance.min_margin_um` to override).
///
/// # Errors
/// [`ClearanceError::InvalidSpec`] for zero samples, fewer than 2 Δu samples or negative or
/// non-finite tolerances; [`ClearanceError::Kinematics`] when the nominal device itself fails.
pub fn monte_carlo(scene: &Scene, spec: &ToleranceSpec) -> Result<ToleranceReport, ClearanceError> {
    monte_carlo_with_progress(scene, spec, &crate::progress::NoProgress)
}

/// [`monte_carlo`], reporting one unit to `progress` per drawn device.
///
/// # Errors
/// As [`monte_carlo`].
pub fn monte_carlo_with_progress(scene: &Scene, spec: &ToleranceSpec, progress: &dyn crate::progress::Progress) -> Result<ToleranceReport, ClearanceError> {
    spec.validate()?;
    let linkage = &scene.device.linkage;
    let nominal_report = analytic_sweep(scene, linkage, spec.clearance_samples)?;
    let (travel, lateral) = tip_path(linkage, scene.stroke.amplitude_um, spec.clearance_samples).ok_or(ClearanceError::NoSamples)?;
    let nominal = DeviceSample {
        min_margin_um: nominal_report.min_margin_um,
        tip_travel_um: travel,
        tip_lateral_um: lateral,
        hinge_width_um: linkage.design.hinges.width_um,
        hinge_k_nm_per_rad: units::mn_um_to_nm_per_rad(linkage.design.hinges.k_mn_um_per_rad),
    };
    let total = spec.samples as u64;
    let drawn: Vec<Option<DeviceSample>> = super::par::map_indices(spec.samples, |i| {
        let d = draw(linkage, spec, i as u64).and_then(|(l, w)| evaluate(scene, &l, w, spec.clearance_samples));
        progress.advance(1, total);
        d
    });
    let ok: Vec<DeviceSample> = drawn.iter().flatten().copied().collect();
    let column = |f: fn(&DeviceSample) -> f64| Percentiles::of(&ok.iter().map(f).collect::<Vec<_>>());
    let required = scene.clearance.min_margin_um;
    let passing = ok.iter().filter(|s| s.min_margin_um >= required).count();
    Ok(ToleranceReport {
        scene: scene.name.clone(),
        spec: *spec,
        nominal,
        assembled: ok.len(),
        failed_to_assemble: spec.samples - ok.len(),
        min_margin_um: column(|s| s.min_margin_um),
        tip_travel_um: column(|s| s.tip_travel_um),
        tip_lateral_um: column(|s| s.tip_lateral_um),
        hinge_width_um: column(|s| s.hinge_width_um),
        hinge_k_nm_per_rad: column(|s| s.hinge_k_nm_per_rad),
        required_margin_um: required,
        pass_fraction: if ok.is_empty() { 0.0 } else { passing as f64 / ok.len() as f64 },
        draws: drawn,
    })
}

impl ToleranceReport {
    /// The draws as named columns, one row per drawn device: `draw` (its index, the seed's
    /// stream), `assembled`, `min_margin_um`, `tip_travel_um`, `tip_lateral_um`,
    /// `hinge_width_um`, `hinge_k_Nm_per_rad` (nulls for a device that does not assemble) and
    /// `meets_margin` (against [`ToleranceReport::required_margin_um`]).
    pub fn draw_columns(&self) -> Vec<crate::columns::Column> {
        use crate::columns::Column;
        let d = &self.draws;
        let of = |f: fn(&DeviceSample) -> f64| d.iter().map(move |s| s.as_ref().map(f));
        vec![
            Column::i64("draw", (0..d.len() as i64).collect::<Vec<_>>()),
            Column::bool("assembled", d.iter().map(Option::is_some)),
            Column::opt_f64("min_margin_um", of(|s| s.min_margin_um)),
            Column::opt_f64("tip_travel_um", of(|s| s.tip_travel_um)),
            Column::opt_f64("tip_lateral_um", of(|s| s.tip_lateral_um)),
            Column::opt_f64("hinge_width_um", of(|s| s.hinge_width_um)),
            Column::opt_f64("hinge_k_Nm_per_rad", of(|s| s.hinge_k_nm_per_rad)),
            Column::bool("meets_margin", d.iter().map(|s| s.is_some_and(|s| s.min_margin_um >= self.required_margin_um))),
        ]
    }

    /// A human-readable table.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Fabrication tolerance of scene `{}`: {} devices (seed {}), lengths ±{} µm, hinge width ±{} µm",
            self.scene, self.spec.samples, self.spec.seed, self.spec.link_length_tol_um, self.spec.hinge_width_tol_um
        );
        let _ = writeln!(s, "  assembled {} / {}; meeting the {:.2} µm margin: {:.1} %", self.assembled, self.spec.samples, self.required_margin_um, 100.0 * self.pass_fraction);
        let _ = writeln!(s, "  {:<26} {:>12} {:>12} {:>12} {:>12}", "", "nominal", "p5", "p50", "p95");
        let rows: [(&str, f64, Option<Percentiles>); 5] = [
            ("min margin (µm)", self.nominal.min_margin_um, self.min_margin_um),
            ("tip travel (µm)", self.nominal.tip_travel_um, self.tip_travel_um),
            ("tip lateral (µm)", self.nominal.tip_lateral_um, self.tip_lateral_um),
            ("hinge width (µm)", self.nominal.hinge_width_um, self.hinge_width_um),
            ("hinge k (N·m/rad)", self.nominal.hinge_k_nm_per_rad, self.hinge_k_nm_per_rad),
        ];
        for (name, nominal, p) in rows {
            let f = |v: f64| if v.abs() < 1e-3 && v != 0.0 { format!("{v:.4e}") } else { format!("{v:.4}") };
            match p {
                Some(p) => {
                    let _ = writeln!(s, "  {name:<26} {:>12} {:>12} {:>12} {:>12}", f(nominal), f(p.p5), f(p.p50), f(p.p95));
                }
                None => {
                    let _ = writeln!(s, "  {name:<26} {:>12} {:>12} {:>12} {:>12}", f(nominal), "—", "—", "—");
                }
            }
        }
        s
    }
}
