//! The Rapier lancet follows the analytic PRBM along a slow 20 µm stroke within the tolerances (tip ≤ 0.01 µm, force ≤ 0.5 %, loop ≤ 0.01 µm), settles at the analytic equilibrium under a constant tension, and is deterministic.

use microlancet::kinematics::Linkage;
use microlancet::sim::{verify, VerifyConfig};
use microlancet::statics::{free_body_input_force, HingeSet};
use nalgebra::Vector2;

#[test]
fn verify_meets_the_tolerances_and_is_deterministic() {
    let linkage = Linkage::paper();
    let cfg = VerifyConfig::default();
    let report = verify(&linkage, &cfg).expect("verify runs");
    println!("{}", report.table());
    assert!(report.samples.len() >= 20);
    assert!(report.max_tip_error_um <= 0.01, "tip {}", report.max_tip_error_um);
    assert!(report.max_force_error_rel <= 0.005, "force {}", report.max_force_error_rel);
    assert!(report.max_loop_residual_um <= 0.01, "loop {}", report.max_loop_residual_um);
    assert!(report.force_driven.force_error_rel <= 0.005, "force-driven {:?}", report.force_driven);
    // The settled Δu against the closed-form equilibrium at the same cable force, derived here
    // from the two numbers rather than read from the report's own difference: measured 4.7e-5 µm
    // of a 3.1 µm pull; 1e-3 µm guards the 0.5 % force tolerance's 0.016 µm.
    let fd = &report.force_driven;
    assert!((fd.du_sim_um - fd.du_analytic_um).abs() < 1e-3, "force-driven Δu {} vs analytic {}", fd.du_sim_um, fd.du_analytic_um);
    // The free bodies of the links (not the virtual work the bisection used) need the applied
    // tension at the settled Δu: measured 1.4e-5 relative (1.2000170 mN for 1.2 mN); 1e-4 is
    // inside the report's 0.5 % force tolerance and the 1e-3 µm Δu bound above (×0.37 mN/µm).
    let k_mn = linkage.design.hinges.k_mn_um_per_rad;
    let fb = free_body_input_force(&linkage, fd.du_sim_um, k_mn, Vector2::zeros(), HingeSet::Six).expect("free body").input_force_mn;
    println!("force-driven: F = {} mN, free-body force at the settled Δu {fb:.7} mN ({:.2e})", fd.force_mn, (fb / fd.force_mn - 1.0).abs());
    assert!((fb / fd.force_mn - 1.0).abs() < 1e-4, "free-body force {fb} mN at the settled Δu vs the tension {} mN", fd.force_mn);
    // Each sample's tip error against the closed form's tip at the sample's Δu, from `Linkage`
    // rather than the report's own analytic column: measured 8.24e-4 µm at most, the same as the
    // report's to 1e-9 µm.
    let worst_tip = report
        .samples
        .iter()
        .map(|s| {
            let n = linkage.tip(s.du_um).expect("in range");
            (n.x - s.tip_sim_um[0]).hypot(n.y - s.tip_sim_um[1])
        })
        .fold(0.0, f64::max);
    println!("largest tip error against Linkage::tip {worst_tip:.3e} µm (report {:.3e})", report.max_tip_error_um);
    assert!(worst_tip <= 0.01 && (worst_tip - report.max_tip_error_um).abs() < 1e-9, "tip {worst_tip} µm vs the report's {}", report.max_tip_error_um);
    // The README's table of figures (tip 8.2e-4 µm, force 0.21 %, loop 6.1e-4 µm, hinges 4.2e-6 rad),
    // each held just outside what it measures so a regression of the Rapier model's accuracy shows
    // long before the tolerances (0.01 µm, 0.5 %) would: the tip against `Linkage::tip` above, the
    // loop and hinge errors against the closed form's pose at the sample's Δu.
    assert!(worst_tip < 9e-4, "tip {worst_tip:.3e} µm, the README's 8.2e-4");
    assert!(report.max_force_error_rel < 2.5e-3, "force {:.3e}, the README's 0.21 %", report.max_force_error_rel);
    assert!(report.max_loop_residual_um < 7e-4, "loop {:.3e} µm, the README's 6.1e-4", report.max_loop_residual_um);
    assert!(report.max_hinge_error_rad < 5e-6, "hinges {:.3e} rad, the README's 4.2e-6", report.max_hinge_error_rad);
    assert!(fd.du_analytic_um.abs() > 1.0, "the force-driven run moves the slider: {fd:?}");
    // The stroke really reaches the requested depth.
    let deepest = report.samples.iter().map(|s| s.du_um).fold(0.0, f64::min);
    assert!((deepest + 20.0).abs() < 0.1, "deepest Δu {deepest}");
    assert!(report.passed);
    let again = verify(&linkage, &cfg).expect("verify runs");
    assert_eq!(serde_json::to_string(&report).unwrap(), serde_json::to_string(&again).unwrap(), "same input must give the same report");
}

/// Stops after `after` steps (the Python bindings' Ctrl-C sets the same flag) and counts the
/// steps reported.
struct StopAfter {
    after: u64,
    done: std::sync::atomic::AtomicU64,
    total: std::sync::atomic::AtomicU64,
}

impl microlancet::progress::Progress for StopAfter {
    fn advance(&self, n: u64, total: u64) {
        self.done.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        self.total.store(total, std::sync::atomic::Ordering::Relaxed);
    }
    fn stop_requested(&self) -> bool {
        self.done.load(std::sync::atomic::Ordering::Relaxed) >= self.after
    }
}

#[test]
fn verify_reports_every_rapier_step_and_stops_at_the_next_one_when_asked() {
    use microlancet::sim::{verify_with_progress, SimError};
    use std::sync::atomic::Ordering::Relaxed;
    let linkage = Linkage::paper();
    let cfg = VerifyConfig::default();
    // Run to the end: the steps counted are the stroke's (period / dt) and the force-driven
    // run's (its duration / dt), both from the report's own timing.
    let all = StopAfter { after: u64::MAX, done: 0.into(), total: 0.into() };
    let report = verify_with_progress(&linkage, &cfg, &all).expect("verify runs");
    let steps = (report.stroke_period_s / report.step.dt_s).round() as u64 + (report.force_driven.duration_s / report.step.dt_s).ceil() as u64;
    assert_eq!((all.done.load(Relaxed), all.total.load(Relaxed)), (steps, steps));
    // Asked to stop after 100 steps: the 101st step is never reported.
    let some = StopAfter { after: 100, done: 0.into(), total: 0.into() };
    assert_eq!(verify_with_progress(&linkage, &cfg, &some).unwrap_err(), SimError::Interrupted);
    assert_eq!(some.done.load(Relaxed), 100);
}
