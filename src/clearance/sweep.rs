//! Parameter sweep of the analytic clearance over lumen diameter × device offset × stroke
//! amplitude, with the largest safe stroke of every lumen. Parallel with rayon; rows come out
//! in the nested order diameter, offset, amplitude whatever the thread count.

use std::fmt::Write as _;

use rayon::prelude::*;
use serde::Serialize;

use super::{analytic_sweep, ClearanceError, ClearanceReport};
use crate::scene::Scene;

/// Bisection tolerance of the largest safe amplitude, µm.
const AMPLITUDE_TOLERANCE_UM: f64 = 0.01;

/// What to sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSpec {
    /// Nominal lumen diameters (the diameter at the centreline start; others scale with it), µm.
    pub diameters_um: Vec<f64>,
    /// x of the seed-frame origin in the vessel frame, µm.
    pub offsets_x_um: Vec<f64>,
    /// Stroke amplitudes, µm.
    pub amplitudes_um: Vec<f64>,
    /// Δu samples per analytic sweep.
    pub samples: usize,
    /// Required margin, µm.
    pub required_margin_um: f64,
}

impl SweepSpec {
    /// A default grid around a scene: diameters 0.7-1.3 × nominal (7 values), offsets ±100 µm
    /// around the scene's (5), amplitudes 5 µm to the assembling limit (8), 201 samples.
    pub fn around(scene: &Scene) -> SweepSpec {
        let d0 = scene.lumen.nominal_diameter_um();
        let x0 = scene.device.placement.offset_x_um;
        let reach = -scene.device.linkage.range.du_min_um;
        SweepSpec {
            diameters_um: (0..7).map(|i| d0 * (0.7 + 0.1 * i as f64)).collect(),
            offsets_x_um: (0..5).map(|i| x0 - 100.0 + 50.0 * i as f64).collect(),
            amplitudes_um: (0..8).map(|i| 5.0 + (reach - 5.0) * i as f64 / 7.0).collect(),
            samples: 201,
            required_margin_um: scene.clearance.min_margin_um,
        }
    }

    fn validate(&self) -> Result<(), ClearanceError> {
        let bad = |what: &str, v: &[f64], ok: fn(f64) -> bool| {
            if v.is_empty() || !v.iter().all(|x| ok(*x)) {
                Err(ClearanceError::InvalidSpec(format!("{what} must be a non-empty list of valid values, got {v:?}")))
            } else {
                Ok(())
            }
        };
        bad("diameters_um", &self.diameters_um, |x| x.is_finite() && x > 0.0)?;
        bad("offsets_x_um", &self.offsets_x_um, f64::is_finite)?;
        bad("amplitudes_um", &self.amplitudes_um, |x| x.is_finite() && x > 0.0)?;
        if self.samples < 2 || !self.required_margin_um.is_finite() {
            return Err(ClearanceError::InvalidSpec("samples must be ≥ 2 and the margin finite".into()));
        }
        Ok(())
    }
}

/// One grid point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// Nominal lumen diameter, µm.
    pub diameter_um: f64,
    /// Device offset x, µm.
    pub offset_x_um: f64,
    /// Stroke amplitude, µm.
    pub amplitude_um: f64,
    /// `ok`, or why no clearance was computed.
    pub status: String,
    /// Minimum margin, µm.
    pub min_margin_um: Option<f64>,
    /// Where it occurs.
    #[serde(rename = "where")]
    pub location: Option<String>,
    /// Δu there, µm.
    pub du_um: Option<f64>,
    /// Whether the margin is met.
    pub passed: bool,
    /// The largest safe amplitude at this diameter and offset, µm (`None`: not even Δu = 0 is safe).
    pub largest_safe_amplitude_um: Option<f64>,
}

/// The largest safe stroke of one lumen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LargestSafeStroke {
    /// Nominal lumen diameter, µm.
    pub diameter_um: f64,
    /// The offset that allows it, µm (`None`: no offset is safe).
    pub offset_x_um: Option<f64>,
    /// Largest amplitude that meets the margin, µm (bisection to 0.01 µm, capped at the assembling limit).
    pub amplitude_um: Option<f64>,
}

/// Sweep result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// Scene name.
    pub scene: String,
    /// The request.
    pub spec: SweepSpec,
    /// Grid rows: diameter, then offset, then amplitude.
    pub rows: Vec<SweepRow>,
    /// Per diameter, the best offset and its largest safe amplitude.
    pub largest_safe: Vec<LargestSafeStroke>,
}

/// The scene with another nominal diameter, offset and amplitude.
fn variant(scene: &Scene, diameter_um: f64, offset_x_um: f64, amplitude_um: f64) -> Result<Scene, String> {
    let mut s = scene.clone();
    s.lumen = scene.lumen.scaled_diameter(diameter_um / scene.lumen.nominal_diameter_um())?;
    s.device.placement.offset_x_um = offset_x_um;
    s.stroke.amplitude_um = amplitude_um;
    Ok(s)
}

fn evaluate(scene: &Scene, spec: &SweepSpec, d: f64, x: f64, a: f64) -> Result<ClearanceReport, String> {
    let reach = -scene.device.linkage.range.du_min_um;
    if a > reach {
        return Err(format!("does not assemble beyond {reach:.2} µm"));
    }
    let s = variant(scene, d, x, a).map_err(|e| format!("lumen: {e}"))?;
    analytic_sweep(&s, &scene.device.linkage, spec.samples).map(|r| r.with_required_margin(spec.required_margin_um)).map_err(|e| e.to_string())
}

fn safe(scene: &Scene, spec: &SweepSpec, d: f64, x: f64, a: f64) -> bool {
    evaluate(scene, spec, d, x, a).is_ok_and(|r| r.passed)
}

/// Largest amplitude in (0, reach] that meets the margin. The minimum over [−A, 0] can only
/// fall as A grows, so bisection applies.
fn largest_safe_amplitude(scene: &Scene, spec: &SweepSpec, d: f64, x: f64) -> Option<f64> {
    let reach = -scene.device.linkage.range.du_min_um;
    let mut lo = 1e-6;
    if !safe(scene, spec, d, x, lo) {
        return None;
    }
    let mut hi = reach;
    if safe(scene, spec, d, x, hi) {
        return Some(hi);
    }
    while hi - lo > AMPLITUDE_TOLERANCE_UM {
        let mid = 0.5 * (lo + hi);
        if safe(scene, spec, d, x, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// Runs the sweep.
///
/// # Errors
/// [`ClearanceError::InvalidSpec`] for empty or non-finite lists. A grid point that cannot be
/// evaluated (lumen too narrow for an arc, stroke beyond assembly) becomes a row with a status.
pub fn sweep(scene: &Scene, spec: &SweepSpec) -> Result<SweepReport, ClearanceError> {
    spec.validate()?;
    let pairs: Vec<(f64, f64)> = spec.diameters_um.iter().flat_map(|&d| spec.offsets_x_um.iter().map(move |&x| (d, x))).collect();
    let safest: Vec<Option<f64>> = pairs.par_iter().map(|&(d, x)| largest_safe_amplitude(scene, spec, d, x)).collect();
    let grid: Vec<(usize, f64)> = (0..pairs.len()).flat_map(|p| spec.amplitudes_um.iter().map(move |&a| (p, a))).collect();
    let rows: Vec<SweepRow> = grid
        .par_iter()
        .map(|&(p, a)| {
            let (d, x) = pairs[p];
            let base = SweepRow {
                diameter_um: d,
                offset_x_um: x,
                amplitude_um: a,
                status: "ok".into(),
                min_margin_um: None,
                location: None,
                du_um: None,
                passed: false,
                largest_safe_amplitude_um: safest[p],
            };
            match evaluate(scene, spec, d, x, a) {
                Ok(r) => SweepRow { min_margin_um: Some(r.min_margin_um), location: Some(r.location), du_um: Some(r.du_um), passed: r.passed, ..base },
                Err(why) => SweepRow { status: why, ..base },
            }
        })
        .collect();
    let largest_safe = spec
        .diameters_um
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let n = spec.offsets_x_um.len();
            let best = (0..n).filter_map(|j| safest[i * n + j].map(|a| (spec.offsets_x_um[j], a))).fold(None, |acc: Option<(f64, f64)>, (x, a)| match acc {
                Some((_, best_a)) if best_a >= a => acc,
                _ => Some((x, a)),
            });
            LargestSafeStroke { diameter_um: d, offset_x_um: best.map(|b| b.0), amplitude_um: best.map(|b| b.1) }
        })
        .collect();
    Ok(SweepReport { scene: scene.name.clone(), spec: spec.clone(), rows, largest_safe })
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.digits$}"))
}

impl SweepReport {
    /// The grid as CSV, one header line, one row per grid point (empty fields where no value).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("diameter_um,offset_x_um,amplitude_um,status,min_margin_um,where,du_um,passed,largest_safe_amplitude_um\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{:.3},{:.3},{:.3},\"{}\",{},\"{}\",{},{},{}",
                r.diameter_um,
                r.offset_x_um,
                r.amplitude_um,
                r.status.replace('"', "'"),
                opt(r.min_margin_um, 4),
                r.location.clone().unwrap_or_default(),
                opt(r.du_um, 4),
                r.passed,
                opt(r.largest_safe_amplitude_um, 3)
            );
        }
        s
    }

    /// The largest safe stroke per lumen, as a table.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Largest safe stroke of scene `{}` (required margin {:.2} µm)", self.scene, self.spec.required_margin_um);
        let _ = writeln!(s, "  {:>14} {:>14} {:>20}", "diameter (µm)", "offset x (µm)", "largest stroke (µm)");
        for l in &self.largest_safe {
            let x = l.offset_x_um.map_or("—".to_string(), |x| format!("{x:.1}"));
            let a = l.amplitude_um.map_or("none safe".to_string(), |a| format!("{a:.2}"));
            let _ = writeln!(s, "  {:>14.1} {:>14} {:>20}", l.diameter_um, x, a);
        }
        let passed = self.rows.iter().filter(|r| r.passed).count();
        let _ = writeln!(s, "  {} of {} grid points meet the margin", passed, self.rows.len());
        s
    }
}
