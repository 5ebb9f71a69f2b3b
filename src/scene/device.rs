//! The device in the lumen (design, placement, outline sizes), the stroke program, the
//! simulation settings and the outputs.

use std::f64::consts::TAU;
use std::path::PathBuf;

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::{Pose, Vector};
use serde::Serialize;

use crate::kinematics::Linkage;

/// The seed's maximum cable force, mN (seed, section 2.13).
pub const DEFAULT_FORCE_LIMIT_MN: f64 = 5.4;

/// Placement of the seed frame in the vessel frame: `p_vessel = R(rotation) p_seed + offset`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Placement {
    /// x of the seed origin in the vessel frame, µm.
    pub offset_x_um: f64,
    /// y of the seed origin in the vessel frame, µm.
    pub offset_y_um: f64,
    /// Rotation of the seed axes, rad.
    pub rotation_rad: f64,
}

impl Placement {
    /// The transform vessel ← seed as a parry pose.
    pub fn vessel_from_seed(&self) -> Pose {
        Pose::new(Vector::new(self.offset_x_um, self.offset_y_um), self.rotation_rad)
    }

    /// A seed-frame point in the vessel frame, µm.
    pub fn point_to_vessel(&self, p_seed: Point2<f64>) -> Point2<f64> {
        let v = self.vector_to_vessel(p_seed.coords);
        Point2::new(v.x + self.offset_x_um, v.y + self.offset_y_um)
    }

    /// A seed-frame vector in the vessel frame.
    pub fn vector_to_vessel(&self, v_seed: Vector2<f64>) -> Vector2<f64> {
        let (s, c) = self.rotation_rad.sin_cos();
        Vector2::new(c * v_seed.x - s * v_seed.y, s * v_seed.x + c * v_seed.y)
    }

    /// Unit feed direction in the vessel frame: the seed's +x, the side the tip faces.
    pub fn feed_direction(&self) -> Vector2<f64> {
        self.vector_to_vessel(Vector2::x())
    }

    /// This placement advanced by `feed_um` along [`Placement::feed_direction`].
    #[must_use]
    pub fn fed(&self, feed_um: f64) -> Placement {
        let d = self.feed_direction() * feed_um;
        Placement { offset_x_um: self.offset_x_um + d.x, offset_y_um: self.offset_y_um + d.y, rotation_rad: self.rotation_rad }
    }
}

/// The lancet of a scene.
#[derive(Debug, Clone)]
pub struct Device {
    /// The linkage, with the scene's hinge stiffness applied.
    pub linkage: Linkage,
    /// Design file it came from; `None` for the built-in Table 1 design.
    pub design_path: Option<PathBuf>,
    /// Where the seed frame sits in the vessel frame.
    pub placement: Placement,
    /// In-plane link width, µm (outlines are capsules of radius width/2).
    pub link_width_um: f64,
    /// Radius of the tip N, µm.
    pub tip_radius_um: f64,
    /// Which model of the lancet `simulate` and `clearance --dynamic` step (`[device] model`).
    pub model: MechanismModel,
}

impl Device {
    /// The lancet's physical configuration for the Rapier model: this device's link width and
    /// tip radius, with the scene's medium damping and cable force limit.
    pub fn lancet_config(&self, medium_damping_per_s: f64, force_limit_mn: f64) -> crate::sim::LancetConfig {
        crate::sim::LancetConfig {
            link_width_um: self.link_width_um,
            tip_radius_um: self.tip_radius_um,
            medium_damping_per_s,
            drive_force_limit_mn: force_limit_mn,
            ..crate::sim::LancetConfig::default()
        }
    }
}

/// The model of the lancet a scene's Rapier simulation steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MechanismModel {
    /// The pseudo-rigid-body model: ideal pivots with torsion springs ([`crate::sim`]).
    #[default]
    Prbm,
    /// The compliant mechanism: the design's `[flexures]` as chains of beam elements ([`crate::cm`]).
    Cm,
}

impl MechanismModel {
    /// Every model, in the order messages list them.
    pub const ALL: [MechanismModel; 2] = [MechanismModel::Prbm, MechanismModel::Cm];

    /// The name in scene files, JSON and CSV (`prbm`, `cm`).
    pub const fn name(self) -> &'static str {
        match self {
            MechanismModel::Prbm => "prbm",
            MechanismModel::Cm => "cm",
        }
    }

    /// The model of a name in a scene file.
    pub fn parse(name: &str) -> Option<MechanismModel> {
        MechanismModel::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Shape of one stroke of the cable, Δu(t) from 0 down to −amplitude and back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "waveform")]
pub enum Waveform {
    /// Linear pull over the first half period, linear release over the second (triangle).
    Ramp,
    /// Δu = −A (1 − cos 2πft) / 2.
    Sine,
    /// Pull over `ramp_fraction` of the period, hold, release over `ramp_fraction`, rest.
    Trapezoid {
        /// Fraction of the period per ramp, in (0, 0.5].
        ramp_fraction: f64,
    },
}

/// The cable program.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrokeProgram {
    /// Waveform.
    pub waveform: Waveform,
    /// Pull per stroke, µm (Δu goes from 0 to −amplitude).
    pub amplitude_um: f64,
    /// Strokes per second, Hz.
    pub frequency_hz: f64,
    /// Number of strokes.
    pub strokes: u32,
    /// Cable force limit, mN.
    pub force_limit_mn: f64,
}

impl StrokeProgram {
    /// Period of one stroke, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.frequency_hz
    }

    /// Length of the whole program, s.
    pub fn duration_s(&self) -> f64 {
        f64::from(self.strokes) * self.period_s()
    }

    /// Normalised pull in [0, 1] at phase `x` ∈ [0, 1) of a stroke.
    fn pull_fraction(&self, x: f64) -> f64 {
        match self.waveform {
            Waveform::Ramp => 1.0 - (2.0 * x - 1.0).abs(),
            Waveform::Sine => 0.5 * (1.0 - (TAU * x).cos()),
            Waveform::Trapezoid { ramp_fraction: r } => {
                if x < r {
                    x / r
                } else if x < 0.5 {
                    1.0
                } else if x < 0.5 + r {
                    1.0 - (x - 0.5) / r
                } else {
                    0.0
                }
            }
        }
    }

    /// Slider displacement Δu at time `t_s` (0 outside the program), µm.
    pub fn du_at(&self, t_s: f64) -> f64 {
        if !(t_s >= 0.0 && t_s < self.duration_s()) {
            return 0.0;
        }
        let x = (t_s * self.frequency_hz).fract();
        -self.amplitude_um * self.pull_fraction(x)
    }

    /// 0-based stroke index at time `t_s` (clamped to the program).
    pub fn stroke_at(&self, t_s: f64) -> u32 {
        let k = (t_s.max(0.0) * self.frequency_hz).floor();
        if k.is_finite() {
            (k as u32).min(self.strokes.saturating_sub(1))
        } else {
            0
        }
    }

    /// First time in stroke `stroke` at which the pull reaches Δu (−amplitude ≤ Δu ≤ 0), s.
    pub fn first_time_at(&self, du_um: f64, stroke: u32) -> f64 {
        let q = if self.amplitude_um > 0.0 { (-du_um / self.amplitude_um).clamp(0.0, 1.0) } else { 0.0 };
        let x = match self.waveform {
            Waveform::Ramp => 0.5 * q,
            Waveform::Sine => (1.0 - 2.0 * q).clamp(-1.0, 1.0).acos() / TAU,
            Waveform::Trapezoid { ramp_fraction } => q * ramp_fraction,
        };
        (f64::from(stroke) + x) * self.period_s()
    }
}

/// Integration settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimSettings {
    /// Time step, s.
    pub dt_s: f64,
    /// Steps per stroke period (dt_s = period / steps, rounded when dt_s was given).
    pub steps_per_stroke: u32,
    /// Solver substeps per step (the PRBM's; the compliant mechanism uses `cm::CM_STEP_SETTINGS`).
    pub substeps: u32,
    /// Damping rate of the medium, 1/s.
    pub medium_damping_per_s: f64,
}

/// Output paths (relative paths are relative to the working directory).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Outputs {
    /// Rerun recording.
    pub recording: Option<PathBuf>,
    /// JSON summary.
    pub summary: Option<PathBuf>,
    /// CSV time series.
    pub csv: Option<PathBuf>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn program(waveform: Waveform) -> StrokeProgram {
        StrokeProgram { waveform, amplitude_um: 10.0, frequency_hz: 2.0, strokes: 3, force_limit_mn: 5.4 }
    }

    #[test]
    fn waveforms_reach_the_amplitude_at_mid_stroke() {
        for w in [Waveform::Ramp, Waveform::Sine, Waveform::Trapezoid { ramp_fraction: 0.2 }] {
            let p = program(w);
            assert!((p.du_at(0.25) + 10.0).abs() < 1e-9, "{w:?}");
            assert!(p.du_at(0.0).abs() < 1e-12);
            let t = p.first_time_at(-5.0, 1);
            assert!((p.du_at(t) + 5.0).abs() < 1e-9 && p.stroke_at(t) == 1, "{w:?}");
        }
        assert_eq!(program(Waveform::Sine).du_at(10.0), 0.0);
    }

    #[test]
    fn placement_rotates_then_translates() {
        let pl = Placement { offset_x_um: 10.0, offset_y_um: 0.0, rotation_rad: std::f64::consts::FRAC_PI_2 };
        let p = pl.point_to_vessel(Point2::new(1.0, 0.0));
        assert!((p - Point2::new(10.0, 1.0)).norm() < 1e-12);
        let q = pl.vessel_from_seed().transform_point(Vector::new(1.0, 0.0));
        assert!((q.x - 10.0).abs() < 1e-12 && (q.y - 1.0).abs() < 1e-12);
    }
}
