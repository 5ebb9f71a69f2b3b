//! Parameter sweep of the analytic clearance over lumen diameter × device offset × stroke
//! amplitude, with the largest safe stroke of every lumen. Parallel with rayon (feature `parallel`,
//! sequential without); rows come out in the nested order diameter, offset, amplitude whatever
//! the thread count.
//!
//! A stroke is only as long as the cable can pull it: the strokes are capped at the
//! force-limited stroke ([`stroke_cap`]), the |Δu| at which the six hinge springs need the
//! scene's cable force limit (`stroke.force_limit_mN`), or, when the limit is never reached
//! inside the assembling range, at the assembling limit less [`ASSEMBLY_MARGIN_UM`]. Each
//! largest safe stroke says which of clearance, cable force or assembly bound it.

use std::fmt::Write as _;

use nalgebra::Vector2;
use serde::Serialize;

use super::{analytic_sweep, par, ClearanceError, ClearanceReport};
use crate::scene::Scene;
use crate::statics::{self, HingeSet};

/// Bisection tolerance of the largest safe amplitude, µm.
const AMPLITUDE_TOLERANCE_UM: f64 = 0.01;

/// How far inside the assembling limit the stroke cap stays when the cable force does not
/// bind, µm: at the limit itself a loop's discriminant vanishes and the pose is a dead centre.
pub const ASSEMBLY_MARGIN_UM: f64 = 0.01;

/// What ends a stroke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum StrokeLimit {
    /// The wall margin: a longer stroke comes closer to a wall than required.
    #[serde(rename = "clearance")]
    Clearance,
    /// The cable force limit: the hinge springs need more force for a longer stroke.
    #[serde(rename = "cable force")]
    CableForce,
    /// The assembling range: a longer stroke does not close a loop.
    #[serde(rename = "assembly")]
    Assembly,
}

impl StrokeLimit {
    /// `clearance`, `cable force` or `assembly`.
    pub fn name(self) -> &'static str {
        match self {
            StrokeLimit::Clearance => "clearance",
            StrokeLimit::CableForce => "cable force",
            StrokeLimit::Assembly => "assembly",
        }
    }
}

/// The longest stroke the device can make, whatever the lumen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrokeCap {
    /// Longest stroke amplitude |Δu|, µm.
    pub amplitude_um: f64,
    /// [`StrokeLimit::CableForce`] or [`StrokeLimit::Assembly`].
    pub limit: StrokeLimit,
    /// The cable force limit, mN (`stroke.force_limit_mN`).
    #[serde(rename = "force_limit_mN")]
    pub force_limit_mn: f64,
    /// Hinge stiffness used, mN·µm/rad (six hinges).
    #[serde(rename = "hinge_k_mN_um_per_rad")]
    pub hinge_k_mn_um_per_rad: f64,
    /// |Δu| at the assembling limit, µm.
    pub assembling_limit_um: f64,
}

/// The stroke cap of a scene: the |Δu| at which the six hinge springs
/// (`device.linkage.design.hinges.k_mn_um_per_rad`, no tip load) need the cable force limit
/// `stroke.force_limit_mN` ([`statics::equilibrium_displacement`]); when no pulled Δu in the
/// assembling range needs that much, the assembling limit less [`ASSEMBLY_MARGIN_UM`].
///
/// ```
/// use microlancet::clearance::sweep::{stroke_cap, StrokeLimit};
/// use microlancet::statics::{virtual_work_input_force, HingeSet};
/// let scene = microlancet::scene::Scene::default_scene();
/// let cap = stroke_cap(&scene).unwrap();
/// assert_eq!(cap.limit, StrokeLimit::CableForce);
/// // At the cap the six hinge springs need exactly the 5.4 mN limit.
/// let linkage = &scene.device.linkage;
/// let f = virtual_work_input_force(linkage, -cap.amplitude_um, cap.hinge_k_mn_um_per_rad, nalgebra::Vector2::zeros(), HingeSet::Six).unwrap();
/// assert!((f - 5.4).abs() < 1e-6);
/// assert!(cap.amplitude_um > 15.0 && cap.amplitude_um < 20.0);
/// ```
///
/// # Errors
/// [`ClearanceError::Statics`] when the spring force cannot be evaluated on the way (a dead
/// centre inside the range).
pub fn stroke_cap(scene: &Scene) -> Result<StrokeCap, ClearanceError> {
    let linkage = &scene.device.linkage;
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let force = scene.stroke.force_limit_mn;
    let assembling_limit_um = -linkage.range.du_min_um;
    let by_assembly = (assembling_limit_um - ASSEMBLY_MARGIN_UM).max(0.0);
    let du = statics::equilibrium_displacement(linkage, force, k, Vector2::zeros(), HingeSet::Six)?;
    let (amplitude_um, limit) = match du {
        // A root on the push side (Δu ≥ 0) means no pulled stroke in the range needs the limit.
        Some(du) if du < 0.0 && -du < by_assembly => (-du, StrokeLimit::CableForce),
        _ => (by_assembly, StrokeLimit::Assembly),
    };
    Ok(StrokeCap { amplitude_um, limit, force_limit_mn: force, hinge_k_mn_um_per_rad: k, assembling_limit_um })
}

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
    /// around the scene's (5), amplitudes k/8 of the [`stroke_cap`], k = 1..8 (the last is the
    /// cap itself), 201 samples. Should the cap not be computable the grid ends at the
    /// assembling limit less [`ASSEMBLY_MARGIN_UM`], and [`sweep()`] reports the error.
    pub fn around(scene: &Scene) -> SweepSpec {
        let d0 = scene.reference_diameter_um();
        let x0 = scene.device.placement.offset_x_um;
        let cap = stroke_cap(scene).map_or(-scene.device.linkage.range.du_min_um - ASSEMBLY_MARGIN_UM, |c| c.amplitude_um);
        SweepSpec {
            diameters_um: (0..7).map(|i| d0 * (0.7 + 0.1 * i as f64)).collect(),
            offsets_x_um: (0..5).map(|i| x0 - 100.0 + 50.0 * i as f64).collect(),
            // Multiplying by k ≤ 8 and dividing by 8 rounds at most once, never past the cap
            // (k = 8 gives the cap exactly).
            amplitudes_um: (1..=8).map(|k| cap * k as f64 / 8.0).collect(),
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
    /// What bounds it (`None` when nothing is safe).
    pub largest_safe_limit: Option<StrokeLimit>,
}

/// The largest safe stroke of one lumen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LargestSafeStroke {
    /// Nominal lumen diameter, µm.
    pub diameter_um: f64,
    /// The offset that allows it, µm (`None`: no offset is safe).
    pub offset_x_um: Option<f64>,
    /// Largest amplitude that meets the margin, µm (bisection to 0.01 µm, capped at the
    /// [`stroke_cap`]).
    pub amplitude_um: Option<f64>,
    /// What bounds it: the clearance, or the cap's cable force or assembly (`None` when
    /// nothing is safe).
    pub limit: Option<StrokeLimit>,
}

/// Sweep result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// Scene name.
    pub scene: String,
    /// The request.
    pub spec: SweepSpec,
    /// The longest stroke the cable and the assembling range allow.
    pub stroke_cap: StrokeCap,
    /// Grid rows: diameter, then offset, then amplitude.
    pub rows: Vec<SweepRow>,
    /// Per diameter, the best offset and its largest safe amplitude.
    pub largest_safe: Vec<LargestSafeStroke>,
}

/// The scene with another nominal diameter, offset and amplitude.
fn variant(scene: &Scene, diameter_um: f64, offset_x_um: f64, amplitude_um: f64) -> Result<Scene, String> {
    let mut s = scene.with_reference_diameter_um(diameter_um)?;
    s.device.placement.offset_x_um = offset_x_um;
    s.stroke.amplitude_um = amplitude_um;
    Ok(s)
}

fn evaluate(scene: &Scene, spec: &SweepSpec, cap: &StrokeCap, d: f64, x: f64, a: f64) -> Result<ClearanceReport, String> {
    if a > cap.amplitude_um {
        return Err(match cap.limit {
            StrokeLimit::CableForce => format!("beyond the cable force limit: {:.2} mN pulls the six hinges to at most {:.3} µm", cap.force_limit_mn, cap.amplitude_um),
            _ => format!("beyond the assembling range: the stroke is capped at {:.3} µm", cap.amplitude_um),
        });
    }
    let s = variant(scene, d, x, a).map_err(|e| format!("lumen: {e}"))?;
    analytic_sweep(&s, &scene.device.linkage, spec.samples).map(|r| r.with_required_margin(spec.required_margin_um)).map_err(|e| e.to_string())
}

fn safe(scene: &Scene, spec: &SweepSpec, cap: &StrokeCap, d: f64, x: f64, a: f64) -> bool {
    evaluate(scene, spec, cap, d, x, a).is_ok_and(|r| r.passed)
}

/// Largest amplitude in (0, cap] that meets the margin, and what bounds it. The minimum over
/// [−A, 0] can only fall as A grows, so bisection applies.
fn largest_safe_amplitude(scene: &Scene, spec: &SweepSpec, cap: &StrokeCap, d: f64, x: f64) -> Option<(f64, StrokeLimit)> {
    let mut lo = 1e-6_f64.min(cap.amplitude_um);
    if !safe(scene, spec, cap, d, x, lo) {
        return None;
    }
    let mut hi = cap.amplitude_um;
    if safe(scene, spec, cap, d, x, hi) {
        return Some((hi, cap.limit));
    }
    while hi - lo > AMPLITUDE_TOLERANCE_UM {
        let mid = 0.5 * (lo + hi);
        if safe(scene, spec, cap, d, x, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((lo, StrokeLimit::Clearance))
}

/// Runs the sweep.
///
/// # Errors
/// [`ClearanceError::InvalidSpec`] for empty or non-finite lists; [`ClearanceError::Statics`]
/// when the [`stroke_cap`] cannot be computed. A grid point that cannot be evaluated (lumen
/// too narrow for an arc, stroke beyond the cap) becomes a row with a status.
pub fn sweep(scene: &Scene, spec: &SweepSpec) -> Result<SweepReport, ClearanceError> {
    sweep_with_progress(scene, spec, &crate::progress::NoProgress)
}

/// [`sweep()`], reporting one unit to `progress` per largest-safe-amplitude search (one per
/// diameter and offset) and per grid point.
///
/// # Errors
/// As [`sweep()`].
pub fn sweep_with_progress(scene: &Scene, spec: &SweepSpec, progress: &dyn crate::progress::Progress) -> Result<SweepReport, ClearanceError> {
    spec.validate()?;
    let cap = stroke_cap(scene)?;
    let cap = &cap;
    let pairs: Vec<(f64, f64)> = spec.diameters_um.iter().flat_map(|&d| spec.offsets_x_um.iter().map(move |&x| (d, x))).collect();
    let grid: Vec<(usize, f64)> = (0..pairs.len()).flat_map(|p| spec.amplitudes_um.iter().map(move |&a| (p, a))).collect();
    let total = (pairs.len() + grid.len()) as u64;
    let safest: Vec<Option<(f64, StrokeLimit)>> = par::map_indices(pairs.len(), |p| {
        let s = largest_safe_amplitude(scene, spec, cap, pairs[p].0, pairs[p].1);
        progress.advance(1, total);
        s
    });
    let rows: Vec<SweepRow> = par::map_indices(grid.len(), |g| {
        let (p, a) = grid[g];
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
            largest_safe_amplitude_um: safest[p].map(|s| s.0),
            largest_safe_limit: safest[p].map(|s| s.1),
        };
        let row = match evaluate(scene, spec, cap, d, x, a) {
            Ok(r) => SweepRow { min_margin_um: Some(r.min_margin_um), location: Some(r.location), du_um: Some(r.du_um), passed: r.passed, ..base },
            Err(why) => SweepRow { status: why, ..base },
        };
        progress.advance(1, total);
        row
    });
    let largest_safe = spec
        .diameters_um
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let n = spec.offsets_x_um.len();
            // The first offset wins ties, so the choice does not depend on the thread count.
            let best =
                (0..n).filter_map(|j| safest[i * n + j].map(|(a, l)| (spec.offsets_x_um[j], a, l))).fold(None, |acc: Option<(f64, f64, StrokeLimit)>, (x, a, l)| match acc {
                    Some((_, best_a, _)) if best_a >= a => acc,
                    _ => Some((x, a, l)),
                });
            LargestSafeStroke { diameter_um: d, offset_x_um: best.map(|b| b.0), amplitude_um: best.map(|b| b.1), limit: best.map(|b| b.2) }
        })
        .collect();
    Ok(SweepReport { scene: scene.name.clone(), spec: spec.clone(), stroke_cap: *cap, rows, largest_safe })
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.digits$}"))
}

impl SweepReport {
    /// The grid as named columns, the CSV's names and units (see [`SweepReport::to_csv`]), at
    /// full precision: `diameter_um`, `offset_x_um`, `amplitude_um`, `status`,
    /// `min_margin_um`, `where`, `du_um`, `passed`, `largest_safe_amplitude_um`,
    /// `largest_safe_limit` (empty values are nulls).
    pub fn columns(&self) -> Vec<crate::columns::Column> {
        use crate::columns::Column;
        let rows = &self.rows;
        vec![
            Column::f64("diameter_um", rows.iter().map(|r| r.diameter_um)),
            Column::f64("offset_x_um", rows.iter().map(|r| r.offset_x_um)),
            Column::f64("amplitude_um", rows.iter().map(|r| r.amplitude_um)),
            Column::text("status", rows.iter().map(|r| Some(r.status.clone()))),
            Column::opt_f64("min_margin_um", rows.iter().map(|r| r.min_margin_um)),
            Column::text("where", rows.iter().map(|r| r.location.clone())),
            Column::opt_f64("du_um", rows.iter().map(|r| r.du_um)),
            Column::bool("passed", rows.iter().map(|r| r.passed)),
            Column::opt_f64("largest_safe_amplitude_um", rows.iter().map(|r| r.largest_safe_amplitude_um)),
            Column::text("largest_safe_limit", rows.iter().map(|r| r.largest_safe_limit.map(|l| l.name().to_string()))),
        ]
    }

    /// The grid as CSV, one header line, one row per grid point (empty fields where no value).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("diameter_um,offset_x_um,amplitude_um,status,min_margin_um,where,du_um,passed,largest_safe_amplitude_um,largest_safe_limit\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{:.3},{:.3},{:.3},\"{}\",{},\"{}\",{},{},{},\"{}\"",
                r.diameter_um,
                r.offset_x_um,
                r.amplitude_um,
                r.status.replace('"', "'"),
                opt(r.min_margin_um, 4),
                r.location.clone().unwrap_or_default(),
                opt(r.du_um, 4),
                r.passed,
                opt(r.largest_safe_amplitude_um, 3),
                r.largest_safe_limit.map_or("", StrokeLimit::name)
            );
        }
        s
    }

    /// The largest safe stroke per lumen, as a table.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let c = &self.stroke_cap;
        let _ = writeln!(s, "Largest safe stroke of scene `{}` (required margin {:.2} µm)", self.scene, self.spec.required_margin_um);
        let _ = writeln!(
            s,
            "  stroke cap {:.3} µm, set by the {} ({:.2} mN on six hinges of k = {:.4} mN·µm/rad; assembling limit {:.3} µm)",
            c.amplitude_um,
            c.limit.name(),
            c.force_limit_mn,
            c.hinge_k_mn_um_per_rad,
            c.assembling_limit_um
        );
        let _ = writeln!(s, "  {:>14} {:>14} {:>20} {:>12}", "diameter (µm)", "offset x (µm)", "largest stroke (µm)", "bound by");
        for l in &self.largest_safe {
            let x = l.offset_x_um.map_or("—".to_string(), |x| format!("{x:.1}"));
            let a = l.amplitude_um.map_or("none safe".to_string(), |a| format!("{a:.2}"));
            let _ = writeln!(s, "  {:>14.1} {:>14} {:>20} {:>12}", l.diameter_um, x, a, l.limit.map_or("—", StrokeLimit::name));
        }
        let passed = self.rows.iter().filter(|r| r.passed).count();
        let _ = writeln!(s, "  {} of {} grid points meet the margin", passed, self.rows.len());
        s
    }
}
