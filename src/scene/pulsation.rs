//! The lumen through the cardiac cycle: its radius at each blood pressure from the thick-walled
//! cylinder (Lamé) of the wall's layers, the pressure over the cycle, and the cardiac phase of
//! each stroke.
//!
//! The scene is a longitudinal section through the vessel's axis: the hoop stress that carries
//! the blood pressure acts out of its plane, so no plane solid of the section can give the radius.
//! It comes from the axisymmetric cross-section instead, the thick-walled cylinder.
//!
//! The model, and why:
//! - **Reference state.** The scene's diameters (`diameter_um`, `diameters_um`, …) are those at
//!   `[lumen] reference_pressure_mmHg`, by default the diastolic pressure: angiographic (QCA) and
//!   IVUS diameters are read on end-diastolic frames. The radius at another pressure p is the
//!   reference radius plus Lamé's radial displacement of the inner surface under the increment
//!   p − p_ref, solved on the reference geometry: linear, incremental elasticity about the
//!   reference state, with the wall material's E as its incremental (tangent) modulus there.
//! - **The wall.** The scene's `[wall]` layer (the media: `media_thickness_um`, and E and ν of its
//!   material) is the one layer; no adventitia is modelled. Its outer surface is traction-free:
//!   the perivascular tissue's support is neglected, which overestimates the radius change.
//! - **End condition: plane strain** (ε_z = 0). An artery is tethered axially in vivo and does not
//!   lengthen over the beat. For one layer u(a) = (1 + ν) p a ((1 − 2ν) a² + b²) / (E (b² − a²));
//!   open ends (σ_z = 0) would give p a ((1 − ν) a² + (1 + ν) b²) / (E (b² − a²)), 18 % more on the
//!   default wall (a = 950 µm, b = 1150 µm, ν = 0.45).
//! - **Pressure over the cycle.** p(φ) = p_d + (p_s − p_d) sin²(πφ), with φ ∈ [0, 1) the fraction
//!   of the R–R interval from the R wave (end-diastole, φ = 0; peak systole at φ = 0.5): a
//!   symmetric stand-in for the arterial waveform, which really peaks at about 0.2–0.3 of the
//!   interval and has a dicrotic notch. The clearance depends only on the extremes p_d and p_s;
//!   only the phase → pressure map of the strokes uses the shape.
//! - **Phase of a stroke.** Stroke k starts at t_k = k / f_stroke; its phase is
//!   φ_k = frac(φ₀ + t_k f_HR), with φ₀ = `[lumen] cardiac_phase` (default 0) and
//!   f_HR = `heart_rate_bpm` / 60. A stroke spans f_HR / f_stroke of the cycle (0.005 at 200 Hz
//!   against 60 bpm), so each sees a near-constant radius. The simulation holds the walls at the
//!   radius of the run's start phase; the phases, the radius each stroke would see and the largest
//!   difference from the held one are reported beside it ([`RunPulsation`]).
//!
//! The margin to the wall can only grow with the radius: a device inside a lumen lies inside every
//! wider lumen on the same centreline, so its distance to the wider lumen's wall is at least its
//! distance to the narrower one's (on a straight lumen it grows by exactly the radius change). The
//! radius grows with the pressure (Lamé's compliance is positive), so the worst phase is the one of
//! the lowest pressure, diastole, and the clearance is evaluated there ([`Pulsation::worst_lumen`]).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::lumen::Lumen;
use crate::units;

/// Default diastolic and systolic pressures, mmHg (a normotensive adult, 120/80).
pub const DEFAULT_PRESSURE_MMHG: [f64; 2] = [80.0, 120.0];
/// Default heart rate, bpm (a pulse of 1 Hz).
pub const DEFAULT_HEART_RATE_BPM: f64 = 60.0;

/// One elastic layer of the wall, from the lumen outward.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ElasticLayer {
    /// Radial thickness, µm.
    pub thickness_um: f64,
    /// Incremental (tangent) Young's modulus about the reference state, MPa.
    #[serde(rename = "E_MPa")]
    pub youngs_modulus_mpa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
}

/// Radial displacement of the inner surface of a thick-walled cylinder of inner radius
/// `inner_radius_um` and the concentric `layers` (bonded, from the lumen outward) under an inner
/// pressure `pressure_kpa` with a traction-free outer surface, plane strain (Lamé), µm; positive
/// outward. In each layer u = A r + B / r and σ_r = E/((1+ν)(1−2ν)) (A − (1−2ν) B / r²); the
/// 2n constants follow from σ_r(a) = −p, σ_r(b) = 0, and u and σ_r continuous at each interface.
/// `None` for no layer, a non-positive size or modulus, ν outside [0, 0.5), or a singular system.
///
/// ```
/// use microlancet::scene::pulsation::{lame_inner_displacement_um, ElasticLayer};
/// // One layer, a = 950 µm, b = 1150 µm, E = 1 MPa, ν = 0.45, p = 1 kPa:
/// // u(a) = (1 + ν) p a ((1 − 2ν) a² + b²) / (E (b² − a²)) = 4.633 µm.
/// let layer = ElasticLayer { thickness_um: 200.0, youngs_modulus_mpa: 1.0, poisson_ratio: 0.45 };
/// let u = lame_inner_displacement_um(950.0, &[layer], 1.0).unwrap();
/// let (a, b, p) = (950.0_f64, 1150.0_f64, 1e-3);
/// let closed = 1.45 * p * a * (0.1 * a * a + b * b) / (b * b - a * a);
/// assert!((u - closed).abs() < 1e-12 * closed && (u - 4.633).abs() < 1e-3);
/// ```
pub fn lame_inner_displacement_um(inner_radius_um: f64, layers: &[ElasticLayer], pressure_kpa: f64) -> Option<f64> {
    let valid = |l: &ElasticLayer| l.thickness_um > 0.0 && l.youngs_modulus_mpa > 0.0 && (0.0..0.5).contains(&l.poisson_ratio) && l.thickness_um.is_finite();
    if layers.is_empty() || !(inner_radius_um > 0.0 && inner_radius_um.is_finite()) || !layers.iter().all(valid) || !pressure_kpa.is_finite() {
        return None;
    }
    let n = layers.len();
    let p_mpa = units::kpa_to_mpa(pressure_kpa);
    // Radius of each surface: r[0] the lumen, r[n] the outer surface.
    let mut r = vec![inner_radius_um];
    for l in layers {
        r.push(r[r.len() - 1] + l.thickness_um);
    }
    // Coefficients of (A_i, B_i) in u and σ_r of layer i at radius ρ.
    let u_row = |rho: f64| [rho, 1.0 / rho];
    let s_row = |l: &ElasticLayer, rho: f64| {
        let c = l.youngs_modulus_mpa / ((1.0 + l.poisson_ratio) * (1.0 - 2.0 * l.poisson_ratio));
        [c, -c * (1.0 - 2.0 * l.poisson_ratio) / (rho * rho)]
    };
    let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mut rhs = DVector::<f64>::zeros(2 * n);
    let put = |m: &mut DMatrix<f64>, row: usize, layer: usize, c: [f64; 2], sign: f64| {
        m[(row, 2 * layer)] += sign * c[0];
        m[(row, 2 * layer + 1)] += sign * c[1];
    };
    put(&mut m, 0, 0, s_row(&layers[0], r[0]), 1.0);
    rhs[0] = -p_mpa;
    for j in 1..n {
        let row = 2 * j - 1;
        put(&mut m, row, j - 1, u_row(r[j]), 1.0);
        put(&mut m, row, j, u_row(r[j]), -1.0);
        put(&mut m, row + 1, j - 1, s_row(&layers[j - 1], r[j]), 1.0);
        put(&mut m, row + 1, j, s_row(&layers[j], r[j]), -1.0);
    }
    put(&mut m, 2 * n - 1, n - 1, s_row(&layers[n - 1], r[n]), 1.0);
    let x = m.lu().solve(&rhs)?;
    let u = x[0] * r[0] + x[1] / r[0];
    u.is_finite().then_some(u)
}

/// The validated pulsation of a scene's lumen (`[lumen] pressure_mmHg`, `heart_rate_bpm`,
/// `reference_pressure_mmHg`, `cardiac_phase`) and the wall layers that carry it.
#[derive(Debug, Clone)]
pub struct Pulsation {
    /// Diastolic (lowest) pressure, mmHg.
    pub diastolic_mmhg: f64,
    /// Systolic (highest) pressure, mmHg.
    pub systolic_mmhg: f64,
    /// Heart rate, bpm.
    pub heart_rate_bpm: f64,
    /// Pressure at which the scene's diameters were measured, mmHg (default: the diastolic).
    pub reference_pressure_mmhg: f64,
    /// Cardiac phase at the start of the run, fraction of the R–R interval in [0, 1) from the R
    /// wave (end-diastole).
    pub start_phase: f64,
    /// The wall's layers, from the lumen outward.
    pub layers: Vec<ElasticLayer>,
    /// The lumen as the file gives it, at the reference pressure.
    reference: Lumen,
}

/// A named phase of the cardiac cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NamedPhase {
    /// End-diastole, the lowest pressure (φ = 0).
    Diastole,
    /// Peak systole, the highest pressure (φ = 0.5).
    Systole,
}

impl NamedPhase {
    /// `diastole` / `systole`.
    pub const fn name(self) -> &'static str {
        match self {
            NamedPhase::Diastole => "diastole",
            NamedPhase::Systole => "systole",
        }
    }

    /// Its fraction of the R–R interval.
    pub const fn phase(self) -> f64 {
        match self {
            NamedPhase::Diastole => 0.0,
            NamedPhase::Systole => 0.5,
        }
    }
}

impl Pulsation {
    /// A pulsation of `reference` (the lumen at `reference_pressure_mmhg`); the caller has checked
    /// the ranges.
    pub fn new(reference: Lumen, pressure_mmhg: [f64; 2], heart_rate_bpm: f64, reference_pressure_mmhg: f64, start_phase: f64, layers: Vec<ElasticLayer>) -> Pulsation {
        Pulsation { diastolic_mmhg: pressure_mmhg[0], systolic_mmhg: pressure_mmhg[1], heart_rate_bpm, reference_pressure_mmhg, start_phase, layers, reference }
    }

    /// The lumen at the reference pressure, as the scene file gives it.
    pub fn reference_lumen(&self) -> &Lumen {
        &self.reference
    }

    /// The same pulsation of another reference lumen (the clearance sweep's diameters).
    #[must_use]
    pub fn with_reference(&self, reference: Lumen) -> Pulsation {
        Pulsation { reference, ..self.clone() }
    }

    /// Blood pressure at phase `phase` (fraction of the R–R interval), mmHg:
    /// p_d + (p_s − p_d) sin²(πφ).
    pub fn pressure_mmhg_at(&self, phase: f64) -> f64 {
        let s = (std::f64::consts::PI * phase).sin();
        self.diastolic_mmhg + (self.systolic_mmhg - self.diastolic_mmhg) * s * s
    }

    /// Cardiac phase at program time `t_s`: frac(φ₀ + t f_HR), in [0, 1).
    pub fn phase_at(&self, t_s: f64) -> f64 {
        let phase = (self.start_phase + t_s * units::bpm_to_hz(self.heart_rate_bpm)).rem_euclid(1.0);
        if phase.is_finite() {
            phase
        } else {
            self.start_phase
        }
    }

    /// Radius change of a lumen of reference radius `reference_radius_um` from the reference
    /// pressure to `pressure_mmhg`, µm (Lamé, plane strain, on the reference geometry). 0 when
    /// the layers admit no solution (the loader has refused such walls).
    pub fn radius_change_um(&self, reference_radius_um: f64, pressure_mmhg: f64) -> f64 {
        let dp_kpa = units::mmhg_to_kpa(pressure_mmhg - self.reference_pressure_mmhg);
        lame_inner_displacement_um(reference_radius_um, &self.layers, dp_kpa).unwrap_or(0.0)
    }

    /// Diameter at `pressure_mmhg` of a lumen whose reference diameter is `reference_diameter_um`, µm.
    pub fn diameter_um_at(&self, reference_diameter_um: f64, pressure_mmhg: f64) -> f64 {
        reference_diameter_um + 2.0 * self.radius_change_um(0.5 * reference_diameter_um, pressure_mmhg)
    }

    /// The lumen at `pressure_mmhg`: every diameter of the reference moved by Lamé's change.
    ///
    /// # Errors
    /// As [`Lumen::new`], for a lumen that degenerates (not expected in the admitted ranges).
    pub fn lumen_at_pressure(&self, pressure_mmhg: f64) -> Result<Lumen, String> {
        self.reference.with_diameters(|d| self.diameter_um_at(d, pressure_mmhg))
    }

    /// The lumen at phase `phase`.
    ///
    /// # Errors
    /// As [`Pulsation::lumen_at_pressure`].
    pub fn lumen_at_phase(&self, phase: f64) -> Result<Lumen, String> {
        self.lumen_at_pressure(self.pressure_mmhg_at(phase))
    }

    /// The phase whose lumen is the narrowest, which is the worst for the clearance (see the
    /// module documentation): the lowest pressure, diastole.
    pub fn worst_phase(&self) -> NamedPhase {
        NamedPhase::Diastole
    }

    /// The lumen at the worst phase.
    ///
    /// # Errors
    /// As [`Pulsation::lumen_at_pressure`].
    pub fn worst_lumen(&self) -> Result<Lumen, String> {
        self.lumen_at_phase(self.worst_phase().phase())
    }

    /// The wall and pressures as the reports give them.
    pub fn wall_motion(&self) -> WallMotion {
        let d_ref = self.reference.nominal_diameter_um();
        let first = self.layers.first().copied();
        WallMotion {
            model: PULSATING_MODEL,
            note: format!(
                "the lumen's diameters are those at {} mmHg; each phase's from Lamé's thick-walled cylinder of the wall layer, plane strain, with the material's E as the incremental modulus",
                self.reference_pressure_mmhg
            ),
            pressure_mmhg: Some([self.diastolic_mmhg, self.systolic_mmhg]),
            heart_rate_bpm: Some(self.heart_rate_bpm),
            reference_pressure_mmhg: Some(self.reference_pressure_mmhg),
            reference_diameter_um: Some(d_ref),
            diastolic_diameter_um: Some(self.diameter_um_at(d_ref, self.diastolic_mmhg)),
            systolic_diameter_um: Some(self.diameter_um_at(d_ref, self.systolic_mmhg)),
            e_mpa: first.map(|l| l.youngs_modulus_mpa),
            poisson_ratio: first.map(|l| l.poisson_ratio),
            thickness_um: Some(self.layers.iter().map(|l| l.thickness_um).sum()),
        }
    }
}

/// `model` of a pulsating wall in the reports.
pub const PULSATING_MODEL: &str = "lame-plane-strain";
/// `model` of a static wall in the reports.
pub const STATIC_MODEL: &str = "static";

/// What a report says about the lumen's wall through the cardiac cycle: a static wall (only
/// `model` and `note`), or the pressures, the diameters and the wall's elastic values used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallMotion {
    /// [`STATIC_MODEL`] (the scene gives no pressures) or [`PULSATING_MODEL`].
    pub model: &'static str,
    /// One line saying what was assumed.
    pub note: String,
    /// `[diastolic, systolic]`, mmHg.
    #[serde(rename = "pressure_mmHg")]
    pub pressure_mmhg: Option<[f64; 2]>,
    /// Heart rate, bpm.
    pub heart_rate_bpm: Option<f64>,
    /// Pressure at which the scene's diameters were measured, mmHg.
    #[serde(rename = "reference_pressure_mmHg")]
    pub reference_pressure_mmhg: Option<f64>,
    /// The scene's nominal diameter (at the lumen's start), µm.
    pub reference_diameter_um: Option<f64>,
    /// Nominal diameter at the diastolic pressure, µm.
    pub diastolic_diameter_um: Option<f64>,
    /// Nominal diameter at the systolic pressure, µm.
    pub systolic_diameter_um: Option<f64>,
    /// The wall's incremental Young's modulus, MPa (its first layer's: the media).
    #[serde(rename = "E_MPa")]
    pub e_mpa: Option<f64>,
    /// The wall's Poisson's ratio (its first layer's).
    pub poisson_ratio: Option<f64>,
    /// Total wall thickness, µm.
    pub thickness_um: Option<f64>,
}

impl WallMotion {
    /// The static wall of a scene without pressures.
    pub fn static_wall() -> WallMotion {
        WallMotion {
            model: STATIC_MODEL,
            note: "static wall: the scene's [lumen] gives neither pressure_mmHg nor heart_rate_bpm, so the lumen keeps its diameters through the cardiac cycle".into(),
            pressure_mmhg: None,
            heart_rate_bpm: None,
            reference_pressure_mmhg: None,
            reference_diameter_um: None,
            diastolic_diameter_um: None,
            systolic_diameter_um: None,
            e_mpa: None,
            poisson_ratio: None,
            thickness_um: None,
        }
    }

    /// Of a scene's pulsation, or the static wall.
    pub fn of(pulsation: Option<&Pulsation>) -> WallMotion {
        pulsation.map_or_else(WallMotion::static_wall, Pulsation::wall_motion)
    }

    /// One line for the tables.
    pub fn line(&self) -> String {
        match (self.pressure_mmhg, self.diastolic_diameter_um, self.systolic_diameter_um, self.e_mpa, self.poisson_ratio, self.thickness_um) {
            (Some([pd, ps]), Some(dd), Some(ds), Some(e), Some(nu), Some(t)) => format!(
                "pulsating: {pd}/{ps} mmHg at {} bpm, Ø {dd:.2} µm (diastole) to {ds:.2} µm (systole); Lamé, plane strain, E = {e} MPa (incremental), ν = {nu}, wall {t} µm",
                self.heart_rate_bpm.unwrap_or(0.0)
            ),
            _ => self.note.clone(),
        }
    }
}

/// One stroke's place in the cardiac cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrokePhase {
    /// 0-based stroke.
    pub stroke: u32,
    /// The stroke's start on the program, s.
    pub start_time_s: f64,
    /// Cardiac phase at its start, fraction of the R–R interval from the R wave.
    pub cardiac_phase: f64,
    /// Blood pressure there, mmHg.
    #[serde(rename = "pressure_mmHg")]
    pub pressure_mmhg: f64,
    /// Nominal lumen diameter at that pressure, µm.
    pub diameter_um: f64,
}

/// `simulate`'s `pulsation`: the wall model, and with a pulsating wall the phase of each stroke,
/// the radius the walls were held at, and how far each stroke's own radius is from it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunPulsation {
    /// The wall and pressures.
    #[serde(flatten)]
    pub wall: WallMotion,
    /// Cardiac phase at the start of the run.
    pub start_phase: Option<f64>,
    /// Nominal diameter the simulation's walls are held at (the start phase's), µm.
    pub held_diameter_um: Option<f64>,
    /// Fraction of the cardiac cycle one stroke spans (f_HR / f_stroke).
    pub cycle_fraction_per_stroke: Option<f64>,
    /// Largest |diameter at a stroke's start − the held diameter|, µm.
    pub largest_diameter_difference_um: Option<f64>,
    /// Each stroke's phase (empty for a static wall).
    pub strokes: Vec<StrokePhase>,
}

impl RunPulsation {
    /// The run of `strokes` strokes at `stroke_frequency_hz` against `pulsation` (or a static wall).
    pub fn of(pulsation: Option<&Pulsation>, strokes: u32, stroke_frequency_hz: f64) -> RunPulsation {
        let Some(p) = pulsation else {
            return RunPulsation {
                wall: WallMotion::static_wall(),
                start_phase: None,
                held_diameter_um: None,
                cycle_fraction_per_stroke: None,
                largest_diameter_difference_um: None,
                strokes: Vec::new(),
            };
        };
        let d_ref = p.reference.nominal_diameter_um();
        let held = p.diameter_um_at(d_ref, p.pressure_mmhg_at(p.start_phase));
        let phases: Vec<StrokePhase> = (0..strokes)
            .map(|k| {
                let start_time_s = f64::from(k) / stroke_frequency_hz;
                let cardiac_phase = p.phase_at(start_time_s);
                let pressure_mmhg = p.pressure_mmhg_at(cardiac_phase);
                StrokePhase { stroke: k, start_time_s, cardiac_phase, pressure_mmhg, diameter_um: p.diameter_um_at(d_ref, pressure_mmhg) }
            })
            .collect();
        let largest = phases.iter().map(|s| (s.diameter_um - held).abs()).fold(0.0, f64::max);
        RunPulsation {
            wall: p.wall_motion(),
            start_phase: Some(p.start_phase),
            held_diameter_um: Some(held),
            cycle_fraction_per_stroke: Some(units::bpm_to_hz(p.heart_rate_bpm) / stroke_frequency_hz),
            largest_diameter_difference_um: Some(largest),
            strokes: phases,
        }
    }

    /// Lines for `simulate`'s table.
    pub fn table(&self) -> String {
        let mut s = format!("Lumen wall: {}\n", self.wall.line());
        if let (Some(held), Some(diff), Some(frac)) = (self.held_diameter_um, self.largest_diameter_difference_um, self.cycle_fraction_per_stroke) {
            s.push_str(&format!(
                "  walls held at Ø {held:.2} µm (phase {:.3}); a stroke spans {frac:.4} of the cycle; its start's Ø differs from the held one by at most {diff:.3} µm\n",
                self.start_phase.unwrap_or(0.0)
            ));
            for k in &self.strokes {
                s.push_str(&format!(
                    "  stroke {:>3}: t = {:.4} s, phase {:.4}, {:.1} mmHg, Ø {:.2} µm\n",
                    k.stroke, k.start_time_s, k.cardiac_phase, k.pressure_mmhg, k.diameter_um
                ));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::LumenShape;

    fn media() -> ElasticLayer {
        ElasticLayer { thickness_um: 200.0, youngs_modulus_mpa: 1.0, poisson_ratio: 0.45 }
    }

    #[test]
    fn two_equal_layers_are_one_layer_of_their_sum() {
        let half = ElasticLayer { thickness_um: 100.0, ..media() };
        let one = lame_inner_displacement_um(950.0, &[media()], 5.0).unwrap();
        let two = lame_inner_displacement_um(950.0, &[half, half], 5.0).unwrap();
        assert!((one - two).abs() < 1e-10 * one, "{one} {two}");
    }

    #[test]
    fn a_thin_wall_tends_to_the_membrane_hoop_strain() {
        // t ≪ a: Δr = p a² (1 − ν²) / (E t) (plane strain membrane), to O(t/a).
        let thin = ElasticLayer { thickness_um: 1.0, ..media() };
        let u = lame_inner_displacement_um(950.0, &[thin], 1.0).unwrap();
        let membrane = 1e-3 * 950.0 * 950.0 * (1.0 - 0.45 * 0.45) / 1.0;
        assert!((u / membrane - 1.0).abs() < 2e-3, "{u} {membrane}");
    }

    #[test]
    fn the_phase_wraps_and_the_pressure_peaks_at_half_the_cycle() {
        let lumen = Lumen::new(LumenShape::Straight { start_um: [0.0, 0.0], length_um: 1000.0, diameter_um: 1900.0 }).unwrap();
        let p = Pulsation::new(lumen, [80.0, 120.0], 60.0, 80.0, 0.75, vec![media()]);
        assert!((p.phase_at(0.5) - 0.25).abs() < 1e-12);
        assert!((p.pressure_mmhg_at(0.5) - 120.0).abs() < 1e-12 && (p.pressure_mmhg_at(0.0) - 80.0).abs() < 1e-12);
        assert_eq!(p.radius_change_um(950.0, 80.0), 0.0);
        assert!(p.worst_lumen().unwrap().nominal_diameter_um() < p.lumen_at_phase(0.5).unwrap().nominal_diameter_um());
    }
}
