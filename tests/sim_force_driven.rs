//! Under constant cable tensions the damped Rapier lancet settles where the virtual-work force equals the tension (bisection on the analytic statics), the
//! free-body statics (link equilibria, not virtual work) at the settled Δu need that same tension, and the settled tip and hinges are the closed form's.

use microlancet::kinematics::Linkage;
use microlancet::sim::verify::analytic_equilibrium_du_um;
use microlancet::sim::*;
use microlancet::statics::{free_body_input_force, HingeSet};
use nalgebra::Vector2;
use rapier2d_f64::prelude::Pose;

#[test]
fn settles_at_the_analytic_equilibrium() {
    let linkage = Linkage::paper();
    let k_mn = linkage.design.hinges.k_mn_um_per_rad;
    for force_mn in [0.5, 3.0] {
        let (_, _, f_n_hz) = dynamics::linear_natural_frequency_hz(&linkage, &LancetConfig::default()).unwrap();
        let cfg = LancetConfig { medium_damping_per_s: 2.0 * std::f64::consts::TAU * f_n_hz, ..LancetConfig::default() };
        let mut world = LancetWorld::new(StepSettings::default()).unwrap();
        // Placed off the origin and rotated: the readback must be in the seed frame.
        let h = insert_lancet(&mut world, &linkage, &cfg, Pose::new(rapier2d_f64::prelude::Vector::new(500.0, -200.0), 0.3)).unwrap();
        apply_input(&mut world, &h, InputCommand::Force { force_mn }, cfg.drive_stiffness_n_per_m, cfg.drive_force_limit_mn).unwrap();
        let mut state = step_lancet(&mut world, &h).unwrap();
        for _ in 0..800 {
            state = step_lancet(&mut world, &h).unwrap();
        }
        let du = analytic_equilibrium_du_um(&linkage, force_mn, k_mn).unwrap();
        assert!((state.du_um - du).abs() < 1e-3, "F = {force_mn}: sim {} vs analytic {du}", state.du_um);
        // The tension a free body of each link needs to hold the settled pose, against the cable tension applied (not the actuator force read
        // back, which in force mode is the tension by construction). Measured 1.6e-5 (0.5 mN) and 1.2e-5 (3 mN) relative; 1e-3 is the settled
        // Δu's 1e-3 µm tolerance times the 0.41 mN/µm slope, over 0.5 mN.
        let fb = free_body_input_force(&linkage, state.du_um, k_mn, Vector2::zeros(), HingeSet::Six).unwrap();
        println!("F = {force_mn} mN: Δu sim {:.6} µm, analytic {du:.6} µm, free-body force at the settled Δu {:.6} mN", state.du_um, fb.input_force_mn);
        assert!((fb.input_force_mn - force_mn).abs() < 1e-3 * force_mn, "F = {force_mn}: free-body force at the settled Δu {}", fb.input_force_mn);
        let eq = equilibrium_check(&linkage, &state, Vector2::zeros()).unwrap();
        assert!(eq.tip_error_um < 0.01 && eq.hinge_error_rad < 1e-4, "{eq:?}");
    }
}
