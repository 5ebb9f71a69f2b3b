//! Running cases: one case's outputs ([`run_case`]), and many on an explicit rayon pool
//! ([`run_cases`]) with a checkpoint after every chunk so that an interrupted run resumes.
//! A case's bad input, a stage that cannot be evaluated, a non-finite number or a panic in the
//! physics is that case's row with its error; it never ends the study.

use std::path::PathBuf;

use rayon::prelude::*;

use super::cases::{case_at, case_scene, Case, CaseBuilder};
use super::file::{Output, Study};
use super::output::Row;
use super::seed::case_seed;
use super::StudyError;
use crate::clearance::{self, ToleranceSpec};
use crate::cutting;
use crate::energy::hinge_bending_stress_mpa;
use crate::kinematics::Linkage;
use crate::progress::{NoProgress, Progress};
use crate::scene::Scene;

/// Δu samples of ρ_k and hinge stress along the stroke.
const STROKE_SAMPLES: usize = 21;

/// How a run is carried out.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Worker threads (an explicit pool, not rayon's global one).
    pub threads: usize,
    /// Cases between checkpoints.
    pub checkpoint_every: usize,
    /// Folder for the scaled designs (a run number is appended; removed after the run).
    pub scratch: PathBuf,
}

impl RunOptions {
    /// `threads` workers, a checkpoint every 256 cases, scratch in the system's temp folder.
    pub fn new(study: &Study, threads: usize) -> RunOptions {
        let scratch = std::env::temp_dir().join(format!("microlancet-study-{}-{}", super::seed::hex(study.hash), std::process::id()));
        RunOptions { threads: threads.max(1), checkpoint_every: 256, scratch }
    }
}

/// Runs the cases `indices` of `study` on `options.threads` threads; after every chunk of
/// `options.checkpoint_every` cases `checkpoint` gets every row so far (in `indices` order).
///
/// `progress` hears of every case done and may stop the run ([`Progress::stop_requested`]): the
/// cases not started are skipped, a simulating case stops at its next step, and the run returns
/// [`StudyError::Interrupted`] before the next checkpoint, its scratch removed.
///
/// # Errors
/// The pool cannot be built, a scaled design cannot be written, `checkpoint` fails, or the caller
/// stopped the run.
pub fn run_cases(
    study: &Study,
    indices: &[u64],
    options: &RunOptions,
    progress: &dyn Progress,
    checkpoint: &mut dyn FnMut(&[Row]) -> Result<(), StudyError>,
) -> Result<Vec<Row>, StudyError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(options.threads).build().map_err(|e| StudyError::Pool { threads: options.threads, why: e.to_string() })?;
    // One folder per run, even for runs of one study in one process at once.
    static RUNS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let mut scratch = options.scratch.clone().into_os_string();
    scratch.push(format!("-run{}", RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed)));
    let scratch = PathBuf::from(scratch);
    let builder = CaseBuilder::new(study, &scratch)?;
    let total = indices.len() as u64;
    let mut rows = Vec::with_capacity(indices.len());
    let result = (|| {
        for chunk in indices.chunks(options.checkpoint_every.max(1)) {
            let done: Vec<Option<Row>> = pool.install(|| {
                chunk
                    .par_iter()
                    .map(|&i| {
                        if progress.stop_requested() {
                            return None;
                        }
                        let row = run_case_until(study, i, &builder, progress);
                        progress.advance(1, total);
                        Some(row)
                    })
                    .collect()
            });
            if progress.stop_requested() {
                return Err(StudyError::Interrupted);
            }
            rows.extend(done.into_iter().flatten());
            checkpoint(&rows)?;
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&scratch);
    result.map(|()| rows)
}

/// The row of case `index`: its scene built and validated, then every collected output.
pub fn run_case(study: &Study, index: u64, builder: &CaseBuilder) -> Row {
    run_case_until(study, index, builder, &NoProgress)
}

/// [`run_case`], its simulation stopped at the next step when `stop` asks (the row then says
/// so; [`run_cases`] drops it).
fn run_case_until(study: &Study, index: u64, builder: &CaseBuilder, stop: &dyn Progress) -> Row {
    let seed = case_seed(study.seed, index);
    let Some(case) = case_at(study, index) else {
        return Row { case: index, seed, values: Vec::new(), error: Some(format!("case {index} is past the study's last case")), outputs: Vec::new() };
    };
    let mut outputs: Vec<(Output, Option<f64>)> = study.outputs.iter().map(|&o| (o, None)).collect();
    let evaluated = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| evaluate(study, &case, seed, builder, &mut outputs, stop)));
    let error = match evaluated {
        Ok(Ok(())) => None,
        Ok(Err(e)) => Some(crate::input::one_line(&e)),
        Err(_) => Some("the evaluation panicked (a defect: please report this case)".into()),
    };
    Row { case: index, seed, values: case.values, error, outputs }
}

/// Fills `outputs` stage by stage; the first stage that fails ends the case with its message.
fn evaluate(study: &Study, case: &Case, seed: u64, builder: &CaseBuilder, outputs: &mut [(Output, Option<f64>)], stop: &dyn Progress) -> Result<(), String> {
    let mut scene = case_scene(study, case, builder)?;
    if let Some(n) = study.clearance_samples {
        scene.clearance.samples = n as usize;
    }
    let mut put = |o: Output, v: f64| -> Result<(), String> {
        if !v.is_finite() {
            return Err(format!("{} is not finite ({v})", o.name()));
        }
        if let Some(slot) = outputs.iter_mut().find(|(x, _)| *x == o) {
            slot.1 = Some(v);
        }
        Ok(())
    };
    let linkage = &scene.device.linkage;
    let (rho0, rho_min, stress) = stroke_analytics(linkage, scene.stroke.amplitude_um).map_err(|e| format!("closed form: {e}"))?;
    put(Output::RhoK, rho0)?;
    put(Output::RhoKMin, rho_min)?;
    put(Output::MaxHingeStressMpa, stress)?;
    let sweep = clearance::analytic_sweep(&scene, linkage, scene.clearance.samples).map_err(|e| format!("clearance: {e}"))?;
    put(Output::MinClearanceUm, sweep.min_margin_um)?;
    let margin = cutting::force_margin(&scene).map_err(|e| format!("force margin: {e}"))?;
    put(Output::ForceMargin, margin.margin)?;
    put(Output::ForceMarginFullStroke, margin.margin_full_stroke)?;
    if let Some(t) = study.tolerances {
        let spec =
            ToleranceSpec { samples: t.draws, seed, link_length_tol_um: t.link_length_tol_um, hinge_width_tol_um: t.hinge_width_tol_um, clearance_samples: t.clearance_samples };
        let report = clearance::monte_carlo(&scene, &spec).map_err(|e| format!("tolerance draws: {e}"))?;
        let p5 = report.min_margin_um.map(|p| p.p5).ok_or("tolerance draws: no drawn device assembles")?;
        put(Output::ToleranceClearanceP5Um, p5)?;
        put(Output::TolerancePassFraction, report.pass_fraction)?;
    }
    drop(put);
    if study.simulate && outputs.iter().any(|(o, _)| o.is_simulated()) {
        simulated(&scene, outputs, stop)?;
    }
    Ok(())
}

/// ρ_k at Δu = 0, its minimum over the stroke, and the largest hinge bending stress over it
/// (σ = 6 k |Δθ| / (t w²) per hinge), sampled at [`STROKE_SAMPLES`] points of Δu ∈ [−A, 0].
fn stroke_analytics(linkage: &Linkage, amplitude_um: f64) -> Result<(f64, f64, f64), crate::error::KinematicsError> {
    let rho0 = linkage.rho_k(0.0)?;
    let (mut rho_min, mut stress) = (rho0, 0.0f64);
    for i in 0..STROKE_SAMPLES {
        let du = -amplitude_um * i as f64 / (STROKE_SAMPLES - 1) as f64;
        rho_min = rho_min.min(linkage.rho_k(du)?);
        let pose = linkage.pose(du)?;
        for r in linkage.hinge_rotations(&pose.angles) {
            stress = stress.max(hinge_bending_stress_mpa(&linkage.design.hinges, r));
        }
    }
    Ok((rho0, rho_min, stress))
}

/// Stops a case's simulation at the next step when the caller asks.
struct StopObserver<'a>(&'a dyn Progress);

impl cutting::SimObserver for StopObserver<'_> {
    fn step(&mut self, _: &cutting::StepSample, _: &crate::kinematics::JointPoints, _: &[cutting::Contact], _: Option<([f64; 2], [f64; 2])>) -> Result<(), crate::sim::SimError> {
        if self.0.stop_requested() {
            Err(crate::sim::SimError::Interrupted)
        } else {
            Ok(())
        }
    }
}

/// The cutting simulation's outputs (seconds per case).
fn simulated(scene: &Scene, outputs: &mut [(Output, Option<f64>)], stop: &dyn Progress) -> Result<(), String> {
    let mut samples = Vec::new();
    let s = cutting::simulate(scene, &mut StopObserver(stop), &mut samples).map_err(|e| format!("simulation: {e}"))?;
    let values = [
        (Output::RemovedVolumePerStrokeUm3, s.removed_volume_um3 / f64::from(s.strokes.max(1))),
        (Output::DepthOfCutUm, s.depth_of_cut_um),
        (Output::PeakTipForceMn, s.peak_tip_force_mn),
        (Output::WallPressurePeakKpa, s.wall_pressure_peak_kpa),
        (Output::DebrisCount, s.debris.count as f64),
    ];
    for (o, v) in values {
        if !v.is_finite() {
            return Err(format!("simulation: {} is not finite", o.name()));
        }
        if let Some(slot) = outputs.iter_mut().find(|(x, _)| *x == o) {
            slot.1 = Some(v);
        }
    }
    Ok(())
}
