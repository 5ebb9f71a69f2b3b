//! The first natural frequency of the lancet: the linearised one-dof model about neutral
//! (K = d²U/du², reflected mass from the analytic rates and the same link inertias as Rapier)
//! against the ringing of the Rapier model after a force step; settling time; and the stroke
//! frequencies that stay quasi-static.

use nalgebra::{Point2, Rotation2, Vector2};
use rapier2d_f64::prelude::Pose as RapierPose;
use serde::Serialize;

use crate::kinematics::{perp, Linkage};
use crate::sim::bodies::{link_bodies, twice_kinetic_energy, LinkBody};
use crate::sim::config::{LancetConfig, StepSettings};
use crate::sim::drive::{apply_input, InputCommand};
use crate::sim::error::SimError;
use crate::sim::joints::{insert_lancet, rapier_stiffness_un_um};
use crate::sim::state::step_lancet;
use crate::sim::world::LancetWorld;
use crate::statics::{elastic_energy_gradient, HingeSet};

/// Settings of [`dynamics_report`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DynamicsConfig {
    /// Size of the force step that excites the ringing, mN (small: linear response).
    pub step_force_mn: f64,
    /// Number of ringing periods recorded.
    pub periods: f64,
    /// Damping ratio of the first mode for the settling run (medium damping c = 2ζω_n).
    pub settling_damping_ratio: f64,
    /// Band for the settling time, fraction of the final displacement.
    pub settling_band: f64,
    /// Relative force errors for which the quasi-static stroke band is reported.
    pub force_tolerances_rel: [f64; 2],
    /// Depth of the position-driven stroke for the quasi-static band, µm.
    pub stroke_depth_um: f64,
}

impl Default for DynamicsConfig {
    fn default() -> Self {
        DynamicsConfig { step_force_mn: 0.05, periods: 8.0, settling_damping_ratio: 0.7, settling_band: 0.02, force_tolerances_rel: [0.005, 0.001], stroke_depth_um: 20.0 }
    }
}

/// The stroke frequency below which a tolerance holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QuasiStaticBand {
    /// Relative force error allowed.
    pub force_tolerance_rel: f64,
    /// Position-driven cosine stroke (0 → −depth → 0): the inertial force M·(depth/2)·(2πf)²
    /// stays below the tolerance times 5 % of the peak force (the normalisation floor of
    /// [`crate::sim::verify()`], where the inertial term peaks at Δu → 0), Hz.
    pub max_position_stroke_hz: f64,
    /// Force-driven harmonic program: dynamic amplification 1/(1 − (f/f_n)²) − 1 stays below the
    /// tolerance, Hz.
    pub max_force_program_hz: f64,
}

/// First-mode dynamics of the lancet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicsReport {
    /// Effective stiffness at the slider K = d²U/du² at neutral, N/m.
    pub effective_stiffness_n_per_m: f64,
    /// Reflected mass at the slider, 2T/u̇² at neutral (links + slider), ng.
    pub reflected_mass_ng: f64,
    /// √(K/M)/(2π), Hz.
    pub natural_frequency_linear_hz: f64,
    /// Ringing frequency of the Rapier model after a force step (zero crossings), Hz.
    pub ringing_frequency_rapier_hz: f64,
    /// (Rapier − linear)/linear.
    pub frequency_error_rel: f64,
    /// Medium damping of the settling run, 1/s.
    pub settling_medium_damping_per_s: f64,
    /// Time for the step response to stay within the band of its final value, s.
    pub settling_time_s: f64,
    /// Quasi-static stroke bands, one per tolerance.
    pub quasi_static: Vec<QuasiStaticBand>,
    /// Peak virtual-work force over the stroke used for the band, mN.
    pub stroke_peak_force_mn: f64,
    /// Step settings of the Rapier runs.
    pub step: StepSettings,
}

/// Effective stiffness d²U/du² at Δu, N/m, by central differences of dU/du (h = 1e-3 µm).
///
/// # Errors
/// Outside the assembling range.
pub fn effective_stiffness_n_per_m(linkage: &Linkage, du_um: f64, k_mn_um_per_rad: f64) -> Result<f64, SimError> {
    let h = 1e-3;
    let gp = elastic_energy_gradient(linkage, du_um + h, k_mn_um_per_rad, HingeSet::Six)?;
    let gm = elastic_energy_gradient(linkage, du_um - h, k_mn_um_per_rad, HingeSet::Six)?;
    // mN/µm = 1e3 N/m.
    Ok((gp - gm) / (2.0 * h) * 1e3)
}

/// Reflected mass at the slider, ng: Σ bodies' 2T for u̇ = 1 at Δu, from the analytic rates
/// and the bodies' mass properties (COMs carried rigidly from the neutral pose).
///
/// # Errors
/// Outside the assembling range or at a dead centre.
pub fn reflected_mass_ng(linkage: &Linkage, bodies: &[LinkBody; 5], du_um: f64) -> Result<f64, SimError> {
    let p0 = linkage.pose(0.0)?;
    let p = linkage.pose(du_um)?;
    let r = linkage.rates(du_um, 1.0)?;
    let n = &linkage.neutral;
    // COM now = pin now + R(Δφ)(COM0 − pin0).
    let carried = |c0: Point2<f64>, pin0: Point2<f64>, pin: Point2<f64>, dphi: f64| pin + Rotation2::new(dphi) * (c0 - pin0);
    let a = linkage.design.a_um;
    let v_m = perp(Vector2::new(p.angles.alpha.cos(), p.angles.alpha.sin())) * (a * r.alpha);
    let v_b = Vector2::new(0.0, 1.0);
    let [b2, b3, b4, b6, b5] = bodies;
    let c2 = carried(b2.mass.com_um, p0.m0, p.m0, p.angles.alpha - n.alpha);
    let c3 = carried(b3.mass.com_um, p0.m, p.m, p.angles.beta - n.beta);
    let c4 = carried(b4.mass.com_um, p0.b, p.b, p.angles.delta - n.delta);
    let c6 = carried(b6.mass.com_um, p0.a0, p.a0, p.angles.gamma - n.gamma);
    Ok(twice_kinetic_energy(&b2.mass, c2, p.m0, Vector2::zeros(), r.alpha)
        + twice_kinetic_energy(&b3.mass, c3, p.m, v_m, r.beta)
        + twice_kinetic_energy(&b4.mass, c4, p.b, v_b, r.delta)
        + twice_kinetic_energy(&b6.mass, c6, p.a0, Vector2::zeros(), r.gamma)
        + b5.mass.mass_ng)
}

/// Linear natural frequency √(K/M)/(2π) at neutral, Hz, with (K N/m, M ng).
///
/// # Errors
/// As [`reflected_mass_ng`].
pub fn linear_natural_frequency_hz(linkage: &Linkage, config: &LancetConfig) -> Result<(f64, f64, f64), SimError> {
    let k = rapier_stiffness_un_um(linkage, config) * 1e-3;
    let bodies = link_bodies(linkage, &linkage.pose(0.0)?, config);
    let stiffness = effective_stiffness_n_per_m(linkage, 0.0, k)?;
    let mass = reflected_mass_ng(linkage, &bodies, 0.0)?;
    // N/m = µN/µm; µN/µm / ng = 1/µs².
    let omega_per_us = (stiffness / mass).sqrt();
    Ok((stiffness, mass, omega_per_us * 1e6 / std::f64::consts::TAU))
}

/// Mean period of the upward zero crossings of `x − mean(x)` (any unit) sampled every `dt`, in
/// `dt`'s time unit, or `None` with fewer than two crossings.
pub fn zero_crossing_period(x: &[f64], dt: f64) -> Option<f64> {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        let (a, b) = (x[i - 1] - mean, x[i] - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push((i as f64 - 1.0 + a / (a - b)) * dt);
        }
    }
    (crossings.len() >= 2).then(|| (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64)
}

/// Δu(t) of the Rapier model after a force step at t = 0, µm, sampled every step.
///
/// # Errors
/// [`SimError`] from building or stepping the world.
pub fn step_response_um(linkage: &Linkage, config: &LancetConfig, step: StepSettings, force_mn: f64, duration_s: f64) -> Result<Vec<f64>, SimError> {
    let mut world = LancetWorld::new(step)?;
    let h = insert_lancet(&mut world, linkage, config, RapierPose::identity())?;
    apply_input(&mut world, &h, InputCommand::Force { force_mn }, config.drive_stiffness_n_per_m, config.drive_force_limit_mn)?;
    let n = (duration_s / step.dt_s).ceil() as usize;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        out.push(step_lancet(&mut world, &h)?.du_um);
    }
    Ok(out)
}

/// Time after which `x` stays within `band·|final|` of its last value, s.
fn settling_time_s(x: &[f64], dt_s: f64, band: f64) -> f64 {
    let last = x.last().copied().unwrap_or(0.0);
    let tol = band * last.abs();
    let outside = x.iter().rposition(|v| (v - last).abs() > tol).map_or(0, |i| i + 1);
    outside as f64 * dt_s
}

/// Peak virtual-work force over a stroke 0 → −depth, mN.
fn peak_stroke_force_mn(linkage: &Linkage, k_mn_um_per_rad: f64, depth_um: f64) -> Result<f64, SimError> {
    let mut peak: f64 = 0.0;
    for i in 0..=40 {
        let du = -depth_um * i as f64 / 40.0;
        let f = crate::statics::virtual_work_input_force(linkage, du, k_mn_um_per_rad, Vector2::zeros(), HingeSet::Six)?;
        peak = peak.max(f.abs());
    }
    Ok(peak)
}

/// The first-mode report: linear model vs Rapier ringing, settling time, quasi-static bands.
///
/// # Errors
/// [`SimError`] from the analytic model or the Rapier runs; [`SimError::Measurement`] when the
/// ringing shows fewer than two periods.
pub fn dynamics_report(linkage: &Linkage, config: &LancetConfig, step: StepSettings, dyn_cfg: &DynamicsConfig) -> Result<DynamicsReport, SimError> {
    let (stiffness, mass, f_lin_hz) = linear_natural_frequency_hz(linkage, config)?;
    let free = LancetConfig { medium_damping_per_s: 0.0, ..config.clone() };
    let period_s = 1.0 / f_lin_hz;
    let ring = step_response_um(linkage, &free, step, dyn_cfg.step_force_mn, dyn_cfg.periods * period_s)?;
    let f_rapier_hz = 1.0 / zero_crossing_period(&ring, step.dt_s).ok_or_else(|| SimError::Measurement { what: "no ringing after the force step".into() })?;
    let omega = std::f64::consts::TAU * f_lin_hz;
    let damping_per_s = 2.0 * dyn_cfg.settling_damping_ratio * omega;
    let damped = LancetConfig { medium_damping_per_s: damping_per_s, ..config.clone() };
    let settle = step_response_um(linkage, &damped, step, dyn_cfg.step_force_mn, 12.0 * period_s)?;
    let settling = settling_time_s(&settle, step.dt_s, dyn_cfg.settling_band);
    let k = rapier_stiffness_un_um(linkage, config) * 1e-3;
    let peak = peak_stroke_force_mn(linkage, k, dyn_cfg.stroke_depth_um)?;
    let half_depth_m = 0.5 * dyn_cfg.stroke_depth_um * 1e-6;
    let mass_kg = mass * 1e-12;
    let quasi_static = dyn_cfg
        .force_tolerances_rel
        .iter()
        .map(|&tol| QuasiStaticBand {
            force_tolerance_rel: tol,
            // M (A/2) (2πf)² ≤ tol · 0.05 F_peak.
            max_position_stroke_hz: (tol * 0.05 * peak * 1e-3 / (mass_kg * half_depth_m)).sqrt() / std::f64::consts::TAU,
            max_force_program_hz: f_lin_hz * (tol / (1.0 + tol)).sqrt(),
        })
        .collect();
    Ok(DynamicsReport {
        effective_stiffness_n_per_m: stiffness,
        reflected_mass_ng: mass,
        natural_frequency_linear_hz: f_lin_hz,
        ringing_frequency_rapier_hz: f_rapier_hz,
        frequency_error_rel: (f_rapier_hz - f_lin_hz) / f_lin_hz,
        settling_medium_damping_per_s: damping_per_s,
        settling_time_s: settling,
        quasi_static,
        stroke_peak_force_mn: peak,
        step,
    })
}
