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
    // The stroke really reaches the requested depth.
    let deepest = report.samples.iter().map(|s| s.du_um).fold(0.0, f64::min);
    assert!((deepest + 20.0).abs() < 0.1, "deepest Δu {deepest}");
    assert!(report.passed);
    let again = verify(&linkage, &cfg).expect("verify runs");
    assert_eq!(serde_json::to_string(&report).unwrap(), serde_json::to_string(&again).unwrap(), "same input must give the same report");
}
