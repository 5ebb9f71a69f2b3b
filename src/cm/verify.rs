//! `verify --model cm`: the Rapier compliant mechanism against its own static solve
//! ([`crate::cm::statics`], no Rapier).
//!
//! 1. A slow position-driven stroke 0 → −depth → 0 (a cosine in time). At every sample: the tip,
//!    every body's centre of mass and every chain coordinate against the static solve at the
//!    *measured* Δu, the actuator force against the static multiplier at the Δu Rapier computed it
//!    from (the pre-step Δu), and the closures' residual.
//! 2. A force-driven run: constant cable tension, medium damping for ζ ≈ 1 on the first mode,
//!    the settled Δu and tip against the static solve under the same force.
//!
//! The relative force error is taken against max(|F_static|, 5 % of the stroke's peak), as in
//! [`crate::sim::verify()`]; its known bias is the mechanism's inertia M(u) ü.

use serde::Serialize;

use crate::cm::chain::CmModel;
use crate::cm::modes::cm_modes_hz;
use crate::cm::rapier::{body_poses, insert_cm_lancet, step_cm, CmHandles, CmState};
use crate::cm::statics::{solve, tip_um, CmSolution, Loads};
use crate::design::flexures::Flexures;
use crate::kinematics::Linkage;
use crate::progress::{NoProgress, Progress};
use crate::sim::config::{LancetConfig, StepSettings};
use crate::sim::drive::{apply_input, CosineStroke, DriveProgram, InputCommand};
use crate::sim::error::SimError;
use crate::sim::verify::{force_driven_steps, stroke_steps, StepTicker};
use crate::sim::world::LancetWorld;

/// Step settings for the CM in Rapier: one substep of 0.5 µs with 64 PGS iterations.
///
/// Rapier 0.36 rebuilds and LU-factorises the multibody's dense mass matrix every substep, so a
/// substep costs as the cube of the chain's coordinates (36 here), while the closures (weld and
/// input), solved by PGS on that multibody, converge with iterations. Measured on the verify
/// stroke: 8 substeps × 16 iterations leave 0.01 µm in the weld at 5× the cost of one substep;
/// one substep × 16 iterations 0.1 µm, × 32 9e-3 µm, × 64 6e-5 µm, × 128 6e-7 µm (+15 % time).
pub const CM_STEP_SETTINGS: StepSettings = StepSettings { dt_s: 0.5e-6, substeps: 1, length_unit_um: 100.0, pgs_iterations: 64 };

/// Pass/fail limits of [`verify_cm`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CmTolerances {
    /// Largest tip error, µm.
    pub tip_um: f64,
    /// Largest error of any body's centre of mass, µm.
    pub pose_um: f64,
    /// Largest relative force error.
    pub force_rel: f64,
    /// Largest closure residual, µm.
    pub loop_um: f64,
}

impl Default for CmTolerances {
    /// Tip, bodies and loop 0.01 µm, force 0.5 %.
    fn default() -> Self {
        CmTolerances { tip_um: 0.01, pose_um: 0.01, force_rel: 0.005, loop_um: 0.01 }
    }
}

/// Settings of [`verify_cm`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CmVerifyConfig {
    /// Physical model (masses, link width, drive).
    pub lancet: LancetConfig,
    /// Time stepping.
    pub step: StepSettings,
    /// Depth of the stroke, µm.
    pub stroke_depth_um: f64,
    /// Duration of the stroke 0 → −depth → 0, s.
    pub stroke_period_s: f64,
    /// Samples along the stroke.
    pub samples: usize,
    /// Cable tension of the force-driven run, mN.
    pub force_driven_mn: f64,
    /// Damping ratio of the first mode during the force-driven run.
    pub force_driven_damping_ratio: f64,
    /// Duration of the force-driven run, first-mode periods.
    pub force_driven_periods: f64,
    /// Limits.
    pub tolerances: CmTolerances,
}

impl Default for CmVerifyConfig {
    fn default() -> Self {
        CmVerifyConfig {
            lancet: LancetConfig::default(),
            step: CM_STEP_SETTINGS,
            stroke_depth_um: 20.0,
            stroke_period_s: 4.0e-3,
            samples: 40,
            force_driven_mn: 1.2,
            force_driven_damping_ratio: 1.0,
            force_driven_periods: 12.0,
            tolerances: CmTolerances::default(),
        }
    }
}

impl CmVerifyConfig {
    /// The CM's default verification scaled to the design's beams, as
    /// [`crate::sim::VerifyConfig::scaled_to`] scales the PRBM's, by the mean eq. (1) stiffness of
    /// the six flexures (what `microlancet verify --model cm` runs).
    pub fn scaled_to(flexures: &Flexures) -> CmVerifyConfig {
        let k_mean = flexures.hinges.iter().map(|f| f.eq1_stiffness_mn_um_per_rad()).sum::<f64>() / 6.0;
        let mut cfg = CmVerifyConfig::default();
        crate::sim::verify::scale_to_stiffness(k_mean, &mut cfg.force_driven_mn, &mut cfg.step, &mut cfg.stroke_period_s);
        cfg
    }
}

/// One sample of the stroke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CmVerifySample {
    /// Time, s.
    pub t_s: f64,
    /// Measured Δu, µm.
    pub du_um: f64,
    /// |tip_Rapier − tip_static|, µm.
    pub tip_error_um: f64,
    /// Largest |COM_Rapier − COM_static| over every body, µm.
    pub pose_error_um: f64,
    /// Largest |θ_Rapier − θ_static| over the chain joints, rad.
    pub rotation_error_rad: f64,
    /// Largest |e_Rapier − e_static| / ℓ over the chain joints (axial strain).
    pub strain_error: f64,
    /// Actuator force from Rapier, mN.
    pub force_sim_mn: f64,
    /// Static multiplier at the pre-step Δu, mN.
    pub force_static_mn: f64,
    /// Relative force error.
    pub force_error_rel: f64,
    /// Closure residual, µm.
    pub loop_residual_um: f64,
}

/// The force-driven run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CmForceDriven {
    /// Cable tension, mN.
    pub force_mn: f64,
    /// Settled Δu in Rapier, µm.
    pub du_sim_um: f64,
    /// Static Δu under the same force, µm.
    pub du_static_um: f64,
    /// |du_sim − du_static|, µm.
    pub du_error_um: f64,
    /// Tip error, µm.
    pub tip_error_um: f64,
    /// Medium damping used, 1/s.
    pub medium_damping_per_s: f64,
}

/// The report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CmVerifyReport {
    /// Largest tip error over the stroke, µm.
    pub max_tip_error_um: f64,
    /// Largest body error, µm.
    pub max_pose_error_um: f64,
    /// Largest joint-rotation error, rad.
    pub max_rotation_error_rad: f64,
    /// Largest axial-strain error.
    pub max_strain_error: f64,
    /// Largest relative force error.
    pub max_force_error_rel: f64,
    /// Largest closure residual, µm.
    pub max_loop_residual_um: f64,
    /// The samples.
    pub samples: Vec<CmVerifySample>,
    /// The force-driven run.
    pub force_driven: CmForceDriven,
    /// Limits.
    pub tolerances: CmTolerances,
    /// Step settings.
    pub step: StepSettings,
    /// Stroke depth, µm.
    pub stroke_depth_um: f64,
    /// Stroke period, s.
    pub stroke_period_s: f64,
    /// Elements per hinge [M0, M, F, A, A0, B].
    pub segments: [usize; 6],
    /// Whether every check passed.
    pub passed: bool,
}

/// How far a Rapier state is from a static solution: the tip (µm), the largest body-COM error
/// (µm), the largest joint-rotation error (rad) and axial-strain error.
///
/// # Errors
/// [`SimError::MissingHandle`] or [`SimError::NonFinite`] reading the world.
pub fn state_errors(world: &LancetWorld, h: &CmHandles, state: &CmState, sol: &CmSolution) -> Result<(f64, f64, f64, f64), SimError> {
    let m = &h.model;
    let pose = m.forward(&sol.q);
    let tip = (state.lancet.points.n - tip_um(m, &pose)).norm();
    let poses = body_poses(world, h)?;
    let body = poses.iter().zip(&pose.bodies).map(|(a, b)| (a.translation.vector - b.translation.vector).norm()).fold(0.0, f64::max);
    let (mut rot, mut strain) = (0.0f64, 0.0f64);
    for (j, jt) in m.joints.iter().enumerate() {
        rot = rot.max((state.q[CmModel::rotation_dof(j)] - sol.q[CmModel::rotation_dof(j)]).abs());
        strain = strain.max((state.q[CmModel::axial_dof(j)] - sol.q[CmModel::axial_dof(j)]).abs() / jt.element_um);
    }
    Ok((tip, body, rot, strain))
}

fn static_at(model: &CmModel, loads: Loads, guess: Option<&CmSolution>) -> Result<CmSolution, SimError> {
    solve(model, loads, guess).map_err(|e| SimError::Measurement { what: e.to_string() })
}

/// Runs the stroke and the force-driven check.
///
/// # Errors
/// [`SimError`] for bad settings, a diverging world or a failing static solve.
pub fn verify_cm(linkage: &Linkage, flexures: &Flexures, cfg: &CmVerifyConfig) -> Result<CmVerifyReport, SimError> {
    verify_cm_with_progress(linkage, flexures, cfg, &NoProgress)
}

/// [`verify_cm`], reporting each Rapier step of its two runs to `progress` (the total known from
/// the start), which may stop it: [`SimError::Interrupted`] at the next step.
///
/// # Errors
/// As [`verify_cm`], and [`SimError::Interrupted`].
pub fn verify_cm_with_progress(linkage: &Linkage, flexures: &Flexures, cfg: &CmVerifyConfig, progress: &dyn Progress) -> Result<CmVerifyReport, SimError> {
    cfg.lancet.validate()?;
    cfg.step.validate()?;
    if cfg.samples < 2 || !(cfg.stroke_depth_um > 0.0 && cfg.stroke_period_s > 0.0 && cfg.force_driven_mn > 0.0) {
        return Err(SimError::InvalidConfig { field: "cm verify", problem: "need ≥ 2 samples and a positive depth, period and force".into() });
    }
    let model = CmModel::new(linkage, flexures, &cfg.lancet).map_err(|e| SimError::Measurement { what: e.to_string() })?;
    let f1_hz = cm_modes_hz(&model, 1).map_err(|e| SimError::Measurement { what: e.to_string() })?.first().copied().unwrap_or(3.0e4);
    let ticker = StepTicker::new(progress, (stroke_steps(cfg.stroke_period_s, cfg.step.dt_s) + force_driven_steps(cfg.force_driven_periods, f1_hz, cfg.step.dt_s)) as u64);
    let samples = stroke_run(linkage, flexures, cfg, &ticker)?;
    let force_driven = force_driven_run(linkage, flexures, cfg, f1_hz, &ticker)?;
    let max = |f: fn(&CmVerifySample) -> f64| samples.iter().map(f).fold(0.0, f64::max);
    let t = cfg.tolerances;
    let report = CmVerifyReport {
        max_tip_error_um: max(|s| s.tip_error_um),
        max_pose_error_um: max(|s| s.pose_error_um),
        max_rotation_error_rad: max(|s| s.rotation_error_rad),
        max_strain_error: max(|s| s.strain_error),
        max_force_error_rel: max(|s| s.force_error_rel),
        max_loop_residual_um: max(|s| s.loop_residual_um),
        samples,
        force_driven,
        tolerances: t,
        step: cfg.step,
        stroke_depth_um: cfg.stroke_depth_um,
        stroke_period_s: cfg.stroke_period_s,
        segments: flexures.hinges.map(|f| f.segments),
        passed: false,
    };
    let report = CmVerifyReport { passed: false, ..report };
    Ok(CmVerifyReport { passed: report.failed_checks().is_empty(), ..report })
}

impl CmVerifyReport {
    /// Each check outside its tolerance, as "what: measured > limit" (empty when all pass).
    pub fn failed_checks(&self) -> Vec<String> {
        let t = &self.tolerances;
        let fd = &self.force_driven;
        let over = crate::sim::verify::over_limit;
        [
            over("stroke tip error", self.max_tip_error_um, t.tip_um, " µm"),
            over("body pose error", self.max_pose_error_um, t.pose_um, " µm"),
            over("stroke input force error (relative)", self.max_force_error_rel, t.force_rel, ""),
            over("loop-closure residual", self.max_loop_residual_um, t.loop_um, " µm"),
            over("force-driven tip error", fd.tip_error_um, t.tip_um, " µm"),
            over("force-driven Δu error", fd.du_error_um, t.tip_um, " µm"),
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

fn stroke_run(linkage: &Linkage, flexures: &Flexures, cfg: &CmVerifyConfig, ticker: &StepTicker<'_>) -> Result<Vec<CmVerifySample>, SimError> {
    let lancet = LancetConfig { medium_damping_per_s: 0.0, ..cfg.lancet.clone() };
    let mut world = LancetWorld::new(cfg.step)?;
    let h = insert_cm_lancet(&mut world, linkage, flexures, &lancet, rapier2d_f64::prelude::Pose::identity())?;
    let program = CosineStroke { depth_um: cfg.stroke_depth_um, period_s: cfg.stroke_period_s };
    let steps = stroke_steps(cfg.stroke_period_s, cfg.step.dt_s);
    let every = (steps / cfg.samples).max(1);
    let floor_mn = 0.05 * static_at(&h.model, Loads::displacement(-cfg.stroke_depth_um), None)?.input_force_mn.abs();
    let mut guess: Option<CmSolution> = None;
    let mut out = Vec::with_capacity(cfg.samples);
    for i in 1..=steps {
        let t_end = i as f64 * cfg.step.dt_s;
        apply_input(&mut world, &h, program.command_at(t_end), lancet.drive_stiffness_n_per_m, lancet.drive_force_limit_mn)?;
        let state = step_cm(&mut world, &h)?;
        ticker.tick()?;
        if i % every != 0 || out.len() >= cfg.samples {
            continue;
        }
        let at_du = static_at(&h.model, Loads::displacement(state.lancet.du_um), guess.as_ref())?;
        let at_force_du = static_at(&h.model, Loads::displacement(state.lancet.force_du_um), Some(&at_du))?;
        let (tip, pose, rot, strain) = state_errors(&world, &h, &state, &at_du)?;
        let f_sim = state.lancet.actuator_force_mn;
        out.push(CmVerifySample {
            t_s: world.time_s(),
            du_um: state.lancet.du_um,
            tip_error_um: tip,
            pose_error_um: pose,
            rotation_error_rad: rot,
            strain_error: strain,
            force_sim_mn: f_sim,
            force_static_mn: at_force_du.input_force_mn,
            force_error_rel: (f_sim - at_force_du.input_force_mn).abs() / at_force_du.input_force_mn.abs().max(floor_mn),
            loop_residual_um: state.lancet.loop_residual_um,
        });
        guess = Some(at_du);
    }
    Ok(out)
}

fn force_driven_run(linkage: &Linkage, flexures: &Flexures, cfg: &CmVerifyConfig, f1_hz: f64, ticker: &StepTicker<'_>) -> Result<CmForceDriven, SimError> {
    let damping_per_s = 2.0 * cfg.force_driven_damping_ratio * std::f64::consts::TAU * f1_hz;
    let lancet = LancetConfig { medium_damping_per_s: damping_per_s, ..cfg.lancet.clone() };
    let mut world = LancetWorld::new(cfg.step)?;
    let h = insert_cm_lancet(&mut world, linkage, flexures, &lancet, rapier2d_f64::prelude::Pose::identity())?;
    let steps = force_driven_steps(cfg.force_driven_periods, f1_hz, cfg.step.dt_s);
    apply_input(&mut world, &h, InputCommand::Force { force_mn: cfg.force_driven_mn }, lancet.drive_stiffness_n_per_m, lancet.drive_force_limit_mn)?;
    let mut state = step_cm(&mut world, &h)?;
    ticker.tick()?;
    for _ in 1..steps {
        state = step_cm(&mut world, &h)?;
        ticker.tick()?;
    }
    let sol = static_at(&h.model, Loads::force(cfg.force_driven_mn), None)?;
    let (tip, ..) = state_errors(&world, &h, &state, &sol)?;
    Ok(CmForceDriven {
        force_mn: cfg.force_driven_mn,
        du_sim_um: state.lancet.du_um,
        du_static_um: sol.du_um,
        du_error_um: (state.lancet.du_um - sol.du_um).abs(),
        tip_error_um: tip,
        medium_damping_per_s: damping_per_s,
    })
}

impl CmVerifyReport {
    /// A plain-text table of the samples and the summary.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "Rapier CM vs its static solve (Newton, no Rapier): stroke 0 → −{} µm → 0 in {:.3} ms; dt = {} µs, {} substep(s), {} PGS iterations; elements per hinge {:?}",
            self.stroke_depth_um,
            self.stroke_period_s * 1e3,
            self.step.dt_s * 1e6,
            self.step.substeps,
            self.step.pgs_iterations,
            self.segments
        );
        let _ = writeln!(
            out,
            "{:>9} {:>10} {:>10} {:>10} {:>11} {:>11} {:>11} {:>10}",
            "t [ms]", "Δu [µm]", "tip [µm]", "body [µm]", "F_sim [mN]", "F_stat [mN]", "F err [%]", "loop [µm]"
        );
        for s in &self.samples {
            let _ = writeln!(
                out,
                "{:>9.4} {:>10.4} {:>10.2e} {:>10.2e} {:>11.5} {:>11.5} {:>11.4} {:>10.2e}",
                s.t_s * 1e3,
                s.du_um,
                s.tip_error_um,
                s.pose_error_um,
                s.force_sim_mn,
                s.force_static_mn,
                s.force_error_rel * 100.0,
                s.loop_residual_um
            );
        }
        let t = &self.tolerances;
        let mark = |ok: bool| if ok { "ok" } else { "FAIL" };
        let _ = writeln!(out, "max tip error      {:.3e} µm  (≤ {:.0e})  {}", self.max_tip_error_um, t.tip_um, mark(self.max_tip_error_um <= t.tip_um));
        let _ = writeln!(out, "max body error     {:.3e} µm  (≤ {:.0e})  {}", self.max_pose_error_um, t.pose_um, mark(self.max_pose_error_um <= t.pose_um));
        let _ =
            writeln!(out, "max force error    {:.4} %    (≤ {:.2} %)  {}", self.max_force_error_rel * 100.0, t.force_rel * 100.0, mark(self.max_force_error_rel <= t.force_rel));
        let _ = writeln!(out, "max loop residual  {:.3e} µm  (≤ {:.0e})  {}", self.max_loop_residual_um, t.loop_um, mark(self.max_loop_residual_um <= t.loop_um));
        let _ = writeln!(out, "max joint rotation error {:.3e} rad, axial strain error {:.3e}", self.max_rotation_error_rad, self.max_strain_error);
        let f = &self.force_driven;
        let _ = writeln!(
            out,
            "force-driven F_m = {:.4} mN: Δu sim {:.5} µm, static {:.5} µm (|Δ| {:.2e} µm, tip {:.2e} µm)  {}",
            f.force_mn,
            f.du_sim_um,
            f.du_static_um,
            f.du_error_um,
            f.tip_error_um,
            mark(f.tip_error_um <= t.tip_um && f.du_error_um <= t.tip_um)
        );
        let _ = writeln!(out, "{}", if self.passed { "PASSED" } else { "FAILED" });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::VerifyConfig;

    /// The CM's verification scales as the PRBM's does at the flexures' mean eq. (1) stiffness:
    /// the same tension, the same step and stroke factors over each model's defaults.
    #[test]
    fn scaled_to_scales_as_the_prbm_at_the_mean_flexure_stiffness() {
        let mut linkage = Linkage::paper();
        let flexures = linkage.design.flexures.clone();
        let k_mean = flexures.hinges.iter().map(|f| f.eq1_stiffness_mn_um_per_rad()).sum::<f64>() / 6.0;
        linkage.design.hinges = linkage.design.hinges.clone().with_stiffness(k_mean);
        let (cm, prbm) = (CmVerifyConfig::scaled_to(&flexures), VerifyConfig::scaled_to(&linkage));
        let (cm0, prbm0) = (CmVerifyConfig::default(), VerifyConfig::default());
        assert_eq!(cm.force_driven_mn, prbm.force_driven_mn);
        assert_eq!(cm.step.dt_s / cm0.step.dt_s, prbm.step.dt_s / prbm0.step.dt_s);
        assert_eq!(cm.stroke_period_s / cm0.stroke_period_s, prbm.stroke_period_s / prbm0.stroke_period_s);
    }
}
