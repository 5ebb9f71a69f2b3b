//! The Rapier lancet follows the analytic PRBM along a slow 20 µm stroke within the tolerances (tip ≤ 0.01 µm, force ≤ 0.5 %, loop ≤ 0.01 µm), settles at the analytic equilibrium under a constant tension, and is deterministic.

use microlancet::kinematics::Linkage;
use microlancet::sim::{verify, VerifyConfig};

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
    assert!((fd.du_error_um - (fd.du_sim_um - fd.du_analytic_um).abs()).abs() < 1e-12);
    assert!(fd.du_analytic_um.abs() > 1.0, "the force-driven run moves the slider: {fd:?}");
    // The stroke really reaches the requested depth.
    let deepest = report.samples.iter().map(|s| s.du_um).fold(0.0, f64::min);
    assert!((deepest + 20.0).abs() < 0.1, "deepest Δu {deepest}");
    assert!(report.passed);
    let again = verify(&linkage, &cfg).expect("verify runs");
    assert_eq!(serde_json::to_string(&report).unwrap(), serde_json::to_string(&again).unwrap(), "same input must give the same report");
}
