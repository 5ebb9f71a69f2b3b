//! The Rapier lancet rings after a small force step at the first natural frequency of the linearised one-dof model √(K/M)/(2π) (K = d²U/du², M from the analytic rates and the same link inertias) within 2 %.

use microlancet::kinematics::Linkage;
use microlancet::sim::{dynamics_report, DynamicsConfig, LancetConfig, StepSettings};

#[test]
fn ringing_matches_the_linearised_first_mode() {
    let linkage = Linkage::paper();
    let report = dynamics_report(&linkage, &LancetConfig::default(), StepSettings::default(), &DynamicsConfig::default()).expect("dynamics runs");
    println!("{}", serde_json::to_string_pretty(&report).unwrap());
    assert!(report.frequency_error_rel.abs() < 0.02, "{report:?}");
    assert!(report.settling_time_s > 0.0 && report.settling_time_s.is_finite());
}
