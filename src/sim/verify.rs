//! Verification of the Rapier model against the analytic solver (issue 3).
//!
//! 1. A slow position-driven stroke Δu = 0 → −depth → 0 (a cosine in time, zero velocity at
//!    both ends). At every sample: the tip N from Rapier against the closed form (eq. 33) at
//!    the *measured* Δu, the six hinge rotations, the actuator force against the virtual-work
//!    force with all six hinges springy, and the loop-closure residual.
//! 2. A force-driven run: a constant cable tension F_m, medium damping for ζ ≈ 1 on the first
//!    mode, and the settled Δu against the root of `virtual_work_input_force(Δu) = F_m`.
//!
//! Known biases of the stroke's force, kept below the tolerance by the stroke period: the
//! inertial force M(u)·ü (estimated per sample in `force_inertial_mn`) and the remainder of the
//! one-step lag of Rapier's joint impulses, which [`crate::sim::step_lancet`] removes by
//! comparing at the pre-step Δu. The relative force error is taken against
//! max(|F_analytic|, 5 % of the stroke's peak force) so that it stays meaningful near Δu = 0.

use nalgebra::Vector2;
use rapier2d_f64::prelude::Pose as RapierPose;
use serde::Serialize;

use crate::kinematics::Linkage;
use crate::progress::{NoProgress, Progress};
use crate::sim::config::{LancetConfig, StepSettings};
use crate::sim::drive::{apply_input, CosineStroke, DriveProgram, InputCommand};
use crate::sim::dynamics::{linear_natural_frequency_hz, reflected_mass_ng};
use crate::sim::equilibrium::equilibrium_check;
use crate::sim::error::SimError;
use crate::sim::joints::{insert_lancet, LancetHandles};
use crate::sim::state::{max_speeds, step_lancet};
use crate::sim::world::LancetWorld;
use crate::statics::{virtual_work_input_force, HingeSet};

/// Pass/fail limits of [`verify`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerances {
    /// Largest tip error, µm.
    pub tip_um: f64,
    /// Largest relative force error.
    pub force_rel: f64,
    /// Largest loop-closure residual, µm.
    pub loop_um: f64,
    /// Largest hinge-rotation error, rad.
    pub hinge_rad: f64,
}

impl Default for Tolerances {
    /// The limits: tip 0.01 µm, force 0.5 %, loop 0.01 µm; hinge 1e-4 rad.
    fn default() -> Self {
        Tolerances { tip_um: 0.01, force_rel: 0.005, loop_um: 0.01, hinge_rad: 1e-4 }
    }
}

/// Settings of [`verify`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerifyConfig {
    /// Physical model.
    pub lancet: LancetConfig,
    /// Time stepping.
    pub step: StepSettings,
    /// Depth of the stroke, µm (the slider goes to −depth).
    pub stroke_depth_um: f64,
    /// Duration of the whole stroke 0 → −depth → 0, s.
    pub stroke_period_s: f64,
    /// Number of samples along the stroke (≥ 20).
    pub samples: usize,
    /// Cable tension of the force-driven run, mN.
    pub force_driven_mn: f64,
    /// Damping ratio of the first mode during the force-driven run.
    pub force_driven_damping_ratio: f64,
    /// Duration of the force-driven run, in first-mode periods.
    pub force_driven_periods: f64,
    /// Pass/fail limits.
    pub tolerances: Tolerances,
}

impl Default for VerifyConfig {
    fn default() -> Self {
        VerifyConfig {
            lancet: LancetConfig::default(),
            step: StepSettings::default(),
            stroke_depth_um: 20.0,
            stroke_period_s: 4.0e-3,
            samples: 40,
            force_driven_mn: 1.2,
            force_driven_damping_ratio: 1.0,
            force_driven_periods: 12.0,
            tolerances: Tolerances::default(),
        }
    }
}

/// The seed's eq. (1) hinge stiffness (Table 4), N·m/rad: the stiffness the default
/// verification's tension, step and stroke time were chosen for.
pub const SEED_K_NM_PER_RAD: f64 = 5.65e-7;

/// The default verification's settings scaled from the seed's stiffness to `k_mn_um_per_rad`
/// (the PRBM's hinge k, or the mean eq. (1) stiffness of the CM's flexures): the force-driven
/// tension in proportion to k (1.2 mN at the seed's 5.65e-7 N·m/rad), the step by √(k_seed/k)
/// when stiffer (the first mode's period shrinks as 1/√k), the stroke lengthened by k_seed/k when
/// softer (inertia and the one-step force lag both weigh more against softer springs). One rule
/// for [`VerifyConfig::scaled_to`] and [`crate::cm::CmVerifyConfig::scaled_to`], applied to their
/// fields of the same names.
pub(crate) fn scale_to_stiffness(k_mn_um_per_rad: f64, force_driven_mn: &mut f64, step: &mut StepSettings, stroke_period_s: &mut f64) {
    let ratio = k_mn_um_per_rad / crate::units::nm_per_rad_to_mn_um(SEED_K_NM_PER_RAD);
    *force_driven_mn *= ratio;
    if ratio > 1.0 {
        step.dt_s /= ratio.sqrt();
    } else {
        *stroke_period_s /= ratio;
    }
}

impl VerifyConfig {
    /// The default verification, scaled to the design's stiffness (what `microlancet verify`
    /// runs): the force-driven tension in proportion to k (1.2 mN at the seed's 5.65e-7 N·m/rad),
    /// the step by √(k_seed/k) when stiffer, the stroke lengthened by k_seed/k when softer — the
    /// one rule (`scale_to_stiffness`) that [`crate::cm::CmVerifyConfig::scaled_to`] applies too.
    pub fn scaled_to(linkage: &Linkage) -> VerifyConfig {
        let mut cfg = VerifyConfig::default();
        scale_to_stiffness(linkage.design.hinges.k_mn_um_per_rad, &mut cfg.force_driven_mn, &mut cfg.step, &mut cfg.stroke_period_s);
        cfg
    }
}

/// One sample of the stroke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VerifySample {
    /// Time, s.
    pub t_s: f64,
    /// Programmed Δu, µm.
    pub du_command_um: f64,
    /// Measured Δu, µm.
    pub du_um: f64,
    /// Tip from Rapier, seed frame, µm.
    pub tip_sim_um: [f64; 2],
    /// Tip from the closed form at the measured Δu, µm.
    pub tip_analytic_um: [f64; 2],
    /// |tip_sim − tip_analytic|, µm.
    pub tip_error_um: f64,
    /// Largest hinge-rotation error, rad.
    pub hinge_error_rad: f64,
    /// Actuator force from the prismatic motor impulse, mN.
    pub force_sim_mn: f64,
    /// Virtual-work force (six hinges) at the Δu the impulse was computed for, mN.
    pub force_analytic_mn: f64,
    /// Estimated inertial part of the force, M(u)·ü, mN (included in `force_sim_mn`).
    pub force_inertial_mn: f64,
    /// |sim − analytic| / max(|analytic|, 5 % of the peak), dimensionless.
    pub force_error_rel: f64,
    /// Loop-closure residual, µm.
    pub loop_residual_um: f64,
}

/// Result of the force-driven run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForceDrivenResult {
    /// Cable tension, mN.
    pub force_mn: f64,
    /// Settled Δu in Rapier, µm.
    pub du_sim_um: f64,
    /// Analytic equilibrium Δu, µm.
    pub du_analytic_um: f64,
    /// |du_sim − du_analytic|, µm.
    pub du_error_um: f64,
    /// |F_vw(du_sim) − F_m| / F_m: the force error at the settled state.
    pub force_error_rel: f64,
    /// Tip error at the settled state against the closed form at du_sim, µm.
    pub tip_error_um: f64,
    /// Medium damping used, 1/s.
    pub medium_damping_per_s: f64,
    /// Settling run length, s.
    pub duration_s: f64,
}

/// The verification report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerifyReport {
    /// Largest tip error over the stroke, µm.
    pub max_tip_error_um: f64,
    /// Largest relative force error over the stroke.
    pub max_force_error_rel: f64,
    /// Largest loop-closure residual over the stroke, µm.
    pub max_loop_residual_um: f64,
    /// Largest hinge-rotation error over the stroke, rad.
    pub max_hinge_error_rad: f64,
    /// Largest |M ü| / peak force over the samples: the inertial bias left in the comparison.
    pub max_inertial_bias_rel: f64,
    /// Largest link speed over the stroke divided by Rapier's linear velocity cap.
    pub linear_speed_cap_fraction: f64,
    /// Largest link angular speed divided by Rapier's angular cap.
    pub angular_speed_cap_fraction: f64,
    /// The stroke samples.
    pub samples: Vec<VerifySample>,
    /// The force-driven run.
    pub force_driven: ForceDrivenResult,
    /// Limits applied.
    pub tolerances: Tolerances,
    /// Step settings used.
    pub step: StepSettings,
    /// Stroke depth, µm, and period, s.
    pub stroke_depth_um: f64,
    /// Stroke period, s.
    pub stroke_period_s: f64,
    /// Whether every check is within its tolerance.
    pub passed: bool,
}

fn validate(cfg: &VerifyConfig) -> Result<(), SimError> {
    cfg.lancet.validate()?;
    cfg.step.validate()?;
    let bad = |field, problem: &str| Err(SimError::InvalidConfig { field, problem: problem.into() });
    if cfg.samples < 20 {
        return bad("samples", "at least 20 samples are required");
    }
    if !(cfg.stroke_depth_um.is_finite() && cfg.stroke_depth_um > 0.0) {
        return bad("stroke_depth_um", "must be finite and > 0");
    }
    if !(cfg.stroke_period_s.is_finite() && cfg.stroke_period_s > 0.0) {
        return bad("stroke_period_s", "must be finite and > 0");
    }
    if !(cfg.force_driven_mn.is_finite() && cfg.force_driven_mn > 0.0) {
        return bad("force_driven_mn", "must be finite and > 0");
    }
    Ok(())
}

/// Runs the stroke and the force-driven check.
///
/// # Errors
/// [`SimError::InvalidConfig`] for bad settings; [`SimError::NonFinite`] if Rapier diverges;
/// analytic errors if the measured Δu leaves the assembling range.
pub fn verify(linkage: &Linkage, cfg: &VerifyConfig) -> Result<VerifyReport, SimError> {
    verify_with_progress(linkage, cfg, &NoProgress)
}

/// [`verify`], reporting each Rapier step of its two runs to `progress` (the total known from the
/// start), which may stop it: [`SimError::Interrupted`] at the next step.
///
/// # Errors
/// As [`verify`], and [`SimError::Interrupted`].
pub fn verify_with_progress(linkage: &Linkage, cfg: &VerifyConfig, progress: &dyn Progress) -> Result<VerifyReport, SimError> {
    validate(cfg)?;
    let (_, _, f_n_hz) = linear_natural_frequency_hz(linkage, &cfg.lancet)?;
    let (stroke_steps, force_steps) = (stroke_steps(cfg.stroke_period_s, cfg.step.dt_s), force_driven_steps(cfg.force_driven_periods, f_n_hz, cfg.step.dt_s));
    let ticker = StepTicker::new(progress, (stroke_steps + force_steps) as u64);
    let stroke = stroke_run(linkage, cfg, &ticker)?;
    let force_driven = force_driven_run(linkage, cfg, f_n_hz, &ticker)?;
    let samples = stroke.samples;
    let max = |f: fn(&VerifySample) -> f64| samples.iter().map(f).fold(0.0, f64::max);
    let tol = cfg.tolerances;
    let max_tip = max(|s| s.tip_error_um);
    let max_force = max(|s| s.force_error_rel);
    let max_loop = max(|s| s.loop_residual_um);
    let max_hinge = max(|s| s.hinge_error_rad);
    let mut report = VerifyReport {
        max_tip_error_um: max_tip,
        max_force_error_rel: max_force,
        max_loop_residual_um: max_loop,
        max_hinge_error_rad: max_hinge,
        max_inertial_bias_rel: stroke.inertial_bias_rel,
        linear_speed_cap_fraction: stroke.linear_cap_fraction,
        angular_speed_cap_fraction: stroke.angular_cap_fraction,
        samples,
        force_driven,
        tolerances: tol,
        step: cfg.step,
        stroke_depth_um: cfg.stroke_depth_um,
        stroke_period_s: cfg.stroke_period_s,
        passed: false,
    };
    report.passed = report.failed_checks().is_empty();
    Ok(report)
}

/// "`name` `value` > `limit`" (with `unit`) when `value` is not within `limit` (a NaN is not), the
/// line a failed verification check gives; `None` when it is.
pub(crate) fn over_limit(name: &str, value: f64, limit: f64, unit: &str) -> Option<String> {
    (!(value <= limit)).then(|| format!("{name} {value:.3e}{unit} > {limit:.1e}{unit}"))
}

/// Largest fraction of Rapier's velocity caps a verification stroke may reach: nearer the cap,
/// the solver clips the motion it is checked on.
const SPEED_CAP_FRACTION: f64 = 0.01;

impl VerifyReport {
    /// Each check outside its tolerance, as "what: measured > limit" (empty when all pass).
    pub fn failed_checks(&self) -> Vec<String> {
        let t = &self.tolerances;
        let fd = &self.force_driven;
        [
            over_limit("stroke tip error", self.max_tip_error_um, t.tip_um, " µm"),
            over_limit("stroke input force error (relative)", self.max_force_error_rel, t.force_rel, ""),
            over_limit("loop-closure residual", self.max_loop_residual_um, t.loop_um, " µm"),
            over_limit("hinge rotation error", self.max_hinge_error_rad, t.hinge_rad, " rad"),
            over_limit("force-driven force error (relative)", fd.force_error_rel, t.force_rel, ""),
            over_limit("force-driven tip error", fd.tip_error_um, t.tip_um, " µm"),
            (!(self.linear_speed_cap_fraction < SPEED_CAP_FRACTION))
                .then(|| format!("link speed {:.3} of Rapier's linear cap ≥ {SPEED_CAP_FRACTION}", self.linear_speed_cap_fraction)),
            (!(self.angular_speed_cap_fraction < SPEED_CAP_FRACTION))
                .then(|| format!("link angular speed {:.3} of Rapier's cap ≥ {SPEED_CAP_FRACTION}", self.angular_speed_cap_fraction)),
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

/// Rapier steps of the position-driven stroke.
pub(crate) fn stroke_steps(period_s: f64, dt_s: f64) -> usize {
    (period_s / dt_s).round().max(1.0) as usize
}

/// Rapier steps of the force-driven run: `periods` of the first mode.
pub(crate) fn force_driven_steps(periods: f64, f1_hz: f64, dt_s: f64) -> usize {
    (periods / f1_hz / dt_s).ceil() as usize
}

/// A verification's Rapier steps reported one by one to its caller's [`Progress`], which may stop it.
pub(crate) struct StepTicker<'a> {
    progress: &'a dyn Progress,
    total: u64,
}

impl<'a> StepTicker<'a> {
    pub(crate) fn new(progress: &'a dyn Progress, total: u64) -> Self {
        StepTicker { progress, total }
    }

    /// One more step done; [`SimError::Interrupted`] when the caller asks to stop.
    pub(crate) fn tick(&self) -> Result<(), SimError> {
        if self.progress.stop_requested() {
            return Err(SimError::Interrupted);
        }
        self.progress.advance(1, self.total);
        Ok(())
    }
}

struct StrokeRun {
    samples: Vec<VerifySample>,
    inertial_bias_rel: f64,
    linear_cap_fraction: f64,
    angular_cap_fraction: f64,
}

/// Peak virtual-work force over 0 → −depth, mN.
fn peak_force_mn(linkage: &Linkage, k_mn_um_per_rad: f64, depth_um: f64) -> Result<f64, SimError> {
    let mut peak: f64 = 0.0;
    for i in 0..=40 {
        let f = virtual_work_input_force(linkage, -depth_um * i as f64 / 40.0, k_mn_um_per_rad, Vector2::zeros(), HingeSet::Six)?;
        peak = peak.max(f.abs());
    }
    Ok(peak)
}

fn new_lancet(linkage: &Linkage, lancet: &LancetConfig, step: StepSettings) -> Result<(LancetWorld, LancetHandles), SimError> {
    let mut world = LancetWorld::new(step)?;
    let handles = insert_lancet(&mut world, linkage, lancet, RapierPose::identity())?;
    Ok((world, handles))
}

fn stroke_run(linkage: &Linkage, cfg: &VerifyConfig, ticker: &StepTicker<'_>) -> Result<StrokeRun, SimError> {
    let lancet = LancetConfig { medium_damping_per_s: 0.0, ..cfg.lancet.clone() };
    let (mut world, h) = new_lancet(linkage, &lancet, cfg.step)?;
    let program = CosineStroke { depth_um: cfg.stroke_depth_um, period_s: cfg.stroke_period_s };
    let steps = stroke_steps(cfg.stroke_period_s, cfg.step.dt_s);
    let every = (steps / cfg.samples).max(1);
    let k_mn = h.k_un_um_per_rad * 1e-3;
    let floor_mn = 0.05 * peak_force_mn(linkage, k_mn, cfg.stroke_depth_um)?;
    let (v_cap, w_cap) = world.velocity_caps();
    let (mut v_max, mut w_max) = (0.0f64, 0.0f64);
    let mut samples = Vec::with_capacity(cfg.samples);
    let mut inertial_bias_rel: f64 = 0.0;
    for i in 1..=steps {
        // The command for the end of this step.
        let t_end = i as f64 * cfg.step.dt_s;
        apply_input(&mut world, &h, program.command_at(t_end), lancet.drive_stiffness_n_per_m, lancet.drive_force_limit_mn)?;
        let state = step_lancet(&mut world, &h)?;
        ticker.tick()?;
        let (v, w) = max_speeds(&world, &h)?;
        v_max = v_max.max(v);
        w_max = w_max.max(w);
        if i % every != 0 || samples.len() >= cfg.samples {
            continue;
        }
        let eq = equilibrium_check(linkage, &state, Vector2::zeros())?;
        let pose = linkage.pose(state.du_um)?;
        let inertial_mn = -reflected_mass_ng(linkage, &h.bodies, state.du_um)? * program.accel_um_per_s2(t_end) * 1e-12 * 1e-3;
        inertial_bias_rel = inertial_bias_rel.max(inertial_mn.abs() / (floor_mn * 20.0));
        samples.push(VerifySample {
            t_s: world.time_s(),
            du_command_um: program.du_um(t_end),
            du_um: state.du_um,
            tip_sim_um: [state.points.n.x, state.points.n.y],
            tip_analytic_um: [pose.n.x, pose.n.y],
            tip_error_um: eq.tip_error_um,
            hinge_error_rad: eq.hinge_error_rad,
            force_sim_mn: eq.force_sim_mn,
            force_analytic_mn: eq.force_analytic_mn,
            force_inertial_mn: inertial_mn,
            force_error_rel: (eq.force_sim_mn - eq.force_analytic_mn).abs() / eq.force_analytic_mn.abs().max(floor_mn),
            loop_residual_um: eq.loop_residual_um,
        });
    }
    Ok(StrokeRun { samples, inertial_bias_rel, linear_cap_fraction: v_max / v_cap, angular_cap_fraction: w_max / w_cap })
}

/// The Δu where the virtual-work force equals `force_mn`, by bisection on [du_min, 0], µm.
///
/// # Errors
/// [`SimError::Measurement`] when the force is not reached inside the assembling range.
pub fn analytic_equilibrium_du_um(linkage: &Linkage, force_mn: f64, k_mn_um_per_rad: f64) -> Result<f64, SimError> {
    let f = |du: f64| -> Result<f64, SimError> { Ok(virtual_work_input_force(linkage, du, k_mn_um_per_rad, Vector2::zeros(), HingeSet::Six)? - force_mn) };
    let (mut lo, mut hi) = (0.98 * linkage.range.du_min_um, 0.0);
    if f(lo)? * f(hi)? > 0.0 {
        return Err(SimError::Measurement { what: format!("F_m = {force_mn} mN is not reached on the pulled side of the assembling range") });
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

fn force_driven_run(linkage: &Linkage, cfg: &VerifyConfig, f_n_hz: f64, ticker: &StepTicker<'_>) -> Result<ForceDrivenResult, SimError> {
    // Mass-proportional damping c gives ζ = c / (2ω) on the first mode.
    let damping_per_s = 2.0 * cfg.force_driven_damping_ratio * std::f64::consts::TAU * f_n_hz;
    let lancet = LancetConfig { medium_damping_per_s: damping_per_s, ..cfg.lancet.clone() };
    let (mut world, h) = new_lancet(linkage, &lancet, cfg.step)?;
    let duration_s = cfg.force_driven_periods / f_n_hz;
    let steps = force_driven_steps(cfg.force_driven_periods, f_n_hz, cfg.step.dt_s);
    apply_input(&mut world, &h, InputCommand::Force { force_mn: cfg.force_driven_mn }, lancet.drive_stiffness_n_per_m, lancet.drive_force_limit_mn)?;
    let mut state = step_lancet(&mut world, &h)?;
    ticker.tick()?;
    for _ in 1..steps {
        state = step_lancet(&mut world, &h)?;
        ticker.tick()?;
    }
    let k_mn = h.k_un_um_per_rad * 1e-3;
    let du_analytic = analytic_equilibrium_du_um(linkage, cfg.force_driven_mn, k_mn)?;
    let f_at_sim = virtual_work_input_force(linkage, state.du_um, k_mn, Vector2::zeros(), HingeSet::Six)?;
    let pose = linkage.pose(state.du_um)?;
    Ok(ForceDrivenResult {
        force_mn: cfg.force_driven_mn,
        du_sim_um: state.du_um,
        du_analytic_um: du_analytic,
        du_error_um: (state.du_um - du_analytic).abs(),
        force_error_rel: (f_at_sim - cfg.force_driven_mn).abs() / cfg.force_driven_mn,
        tip_error_um: (state.points.n - pose.n).norm(),
        medium_damping_per_s: damping_per_s,
        duration_s,
    })
}

impl VerifyReport {
    /// A plain-text table of the samples and the summary, for the CLI.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "Rapier vs analytic: stroke 0 → −{} µm → 0 in {:.3} ms; dt = {} µs, {} substeps, {} PGS iterations",
            self.stroke_depth_um,
            self.stroke_period_s * 1e3,
            self.step.dt_s * 1e6,
            self.step.substeps,
            self.step.pgs_iterations
        );
        let _ = writeln!(
            out,
            "{:>9} {:>10} {:>10} {:>11} {:>11} {:>11} {:>10} {:>10}",
            "t [ms]", "Δu [µm]", "tip [µm]", "F_sim [mN]", "F_vw [mN]", "F err [%]", "θ err [rad]", "loop [µm]"
        );
        for s in &self.samples {
            let _ = writeln!(
                out,
                "{:>9.4} {:>10.4} {:>10.2e} {:>11.5} {:>11.5} {:>11.4} {:>10.2e} {:>10.2e}",
                s.t_s * 1e3,
                s.du_um,
                s.tip_error_um,
                s.force_sim_mn,
                s.force_analytic_mn,
                s.force_error_rel * 100.0,
                s.hinge_error_rad,
                s.loop_residual_um
            );
        }
        let t = &self.tolerances;
        let mark = |ok: bool| if ok { "ok" } else { "FAIL" };
        let _ = writeln!(out, "max tip error      {:.3e} µm  (≤ {:.0e})  {}", self.max_tip_error_um, t.tip_um, mark(self.max_tip_error_um <= t.tip_um));
        let _ =
            writeln!(out, "max force error    {:.4} %    (≤ {:.2} %)  {}", self.max_force_error_rel * 100.0, t.force_rel * 100.0, mark(self.max_force_error_rel <= t.force_rel));
        let _ = writeln!(out, "max loop residual  {:.3e} µm  (≤ {:.0e})  {}", self.max_loop_residual_um, t.loop_um, mark(self.max_loop_residual_um <= t.loop_um));
        let _ = writeln!(out, "max hinge error    {:.3e} rad (≤ {:.0e})  {}", self.max_hinge_error_rad, t.hinge_rad, mark(self.max_hinge_error_rad <= t.hinge_rad));
        let f = &self.force_driven;
        let _ = writeln!(
            out,
            "force-driven F_m = {:.4} mN: Δu sim {:.5} µm, analytic {:.5} µm (|Δ| {:.2e} µm, force error {:.4} %, tip {:.2e} µm)  {}",
            f.force_mn,
            f.du_sim_um,
            f.du_analytic_um,
            f.du_error_um,
            f.force_error_rel * 100.0,
            f.tip_error_um,
            mark(f.force_error_rel <= t.force_rel && f.tip_error_um <= t.tip_um)
        );
        let _ = writeln!(out, "velocity caps: linear {:.1e}, angular {:.1e} of the cap", self.linear_speed_cap_fraction, self.angular_speed_cap_fraction);
        let _ = writeln!(out, "{}", if self.passed { "PASSED" } else { "FAILED" });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule against its closed form: 4 × the seed's k quadruples the tension and halves the
    /// step (√4), a quarter of it quarters the tension and quadruples the stroke; the seed's k
    /// leaves the defaults as they are.
    #[test]
    fn scale_to_stiffness_follows_the_seeds_ratio() {
        let seed = crate::units::nm_per_rad_to_mn_um(SEED_K_NM_PER_RAD);
        let base = VerifyConfig::default();
        let scaled = |k: f64| {
            let mut cfg = VerifyConfig::default();
            scale_to_stiffness(k, &mut cfg.force_driven_mn, &mut cfg.step, &mut cfg.stroke_period_s);
            cfg
        };
        let stiff = scaled(4.0 * seed);
        assert!((stiff.force_driven_mn - 4.0 * base.force_driven_mn).abs() < 1e-12);
        assert!((stiff.step.dt_s - base.step.dt_s / 2.0).abs() < 1e-18);
        assert_eq!(stiff.stroke_period_s, base.stroke_period_s);
        let soft = scaled(0.25 * seed);
        assert!((soft.force_driven_mn - 0.25 * base.force_driven_mn).abs() < 1e-12);
        assert_eq!(soft.step.dt_s, base.step.dt_s);
        assert!((soft.stroke_period_s - 4.0 * base.stroke_period_s).abs() < 1e-15);
        assert_eq!(scaled(seed), base);
    }

    /// `scaled_to` is the rule at the design's own k: the paper's design is the seed's stiffness.
    #[test]
    fn scaled_to_the_papers_design_is_the_default() {
        assert_eq!(VerifyConfig::scaled_to(&Linkage::paper()), VerifyConfig::default());
    }
}
