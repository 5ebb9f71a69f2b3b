//! Each torsional-spring implementation the lancet uses (implicit multibody spring; ForceBased motor on an impulse joint attached to a multibody link) oscillates at √(k/I)/(2π) and deflects τ/k under a static torque, k in physical units.

use microlancet::sim::joints::closure_spring;
use microlancet::sim::{LancetWorld, StepSettings};
use rapier2d_f64::prelude::*;

/// Silicon bar 300 × 20 × 30 µm pivoting at its centre: m = ρ·V, I = m(L² + w²)/12 (ng·µm²).
fn bar_inertia_ng_um2() -> (f64, f64) {
    let m = 2.329e-3 * 300.0 * 20.0 * 30.0;
    (m, m * (300.0f64.powi(2) + 20.0f64.powi(2)) / 12.0)
}

const K_UN_UM: f64 = 5.65e5; // 5.65e-7 N·m/rad

#[derive(Clone, Copy)]
enum Spring {
    Multibody,
    ClosureMotor,
}

/// A bar on a fixed pivot through its COM, spring per `spring`; returns (world, bar).
fn oscillator(spring: Spring) -> (LancetWorld, RigidBodyHandle, MultibodyJointHandle) {
    let step = StepSettings { dt_s: 0.05e-6, substeps: 4, length_unit_um: 100.0, pgs_iterations: 4 };
    let mut w = LancetWorld::new(step).unwrap();
    let (m, i) = bar_inertia_ng_um2();
    let ground = w.bodies.insert(RigidBodyBuilder::fixed().build());
    let anchor = w.bodies.insert(RigidBodyBuilder::fixed().build());
    let bar = w.bodies.insert(RigidBodyBuilder::dynamic().additional_mass_properties(MassProperties::new(Vector::ZERO, m, i)).can_sleep(false).build());
    let mh = w.multibody_joints.insert(ground, bar, RevoluteJointBuilder::new().contacts_enabled(false), true).unwrap();
    match spring {
        Spring::Multibody => {
            let (mb, link) = w.multibody_joints.get_mut(mh).unwrap();
            mb.link_mut(link).unwrap().joint.set_spring(JointAxis::AngX as usize, K_UN_UM, 0.0);
        }
        Spring::ClosureMotor => {
            // A redundant closure at the same pivot (consistent, zero error) carries the spring.
            w.impulse_joints.insert(bar, anchor, closure_spring(RevoluteJointBuilder::new().contacts_enabled(false), K_UN_UM), true);
        }
    }
    w.settle_setup();
    (w, bar, mh)
}

fn period_us(spring: Spring) -> f64 {
    let (mut w, bar, mh) = oscillator(spring);
    let (_, i) = bar_inertia_ng_um2();
    let omega = (K_UN_UM / i).sqrt();
    {
        let (mb, _) = w.multibody_joints.get_mut(mh).unwrap();
        mb.generalized_velocity_mut()[0] = 0.01 * omega;
    }
    let t_analytic = std::f64::consts::TAU / omega;
    let n = (4.0 * t_analytic / w.params.dt) as usize;
    let angles: Vec<f64> = (0..n)
        .map(|_| {
            w.step();
            w.bodies[bar].rotation().angle()
        })
        .collect();
    microlancet::sim::dynamics::zero_crossing_period(&angles, w.params.dt).unwrap()
}

fn static_deflection_rad(spring: Spring, torque: f64) -> f64 {
    let (mut w, bar, mh) = oscillator(spring);
    let (_, i) = bar_inertia_ng_um2();
    {
        let (mb, _) = w.multibody_joints.get_mut(mh).unwrap();
        mb.damping_mut()[0] = 0.5 * (K_UN_UM * i).sqrt();
    }
    w.bodies[bar].add_torque(torque, true);
    for _ in 0..6000 {
        w.step();
    }
    w.bodies[bar].rotation().angle()
}

#[test]
fn both_spring_paths_match_sqrt_k_over_i_and_tau_over_k() {
    let (_, i) = bar_inertia_ng_um2();
    let t_analytic = std::f64::consts::TAU * (i / K_UN_UM).sqrt(); // 14.94 µs
    let tau = 0.01 * K_UN_UM;
    for spring in [Spring::Multibody, Spring::ClosureMotor] {
        let t = period_us(spring);
        assert!((t / t_analytic - 1.0).abs() < 1e-3, "period {t} vs {t_analytic}");
        let theta = static_deflection_rad(spring, tau);
        assert!((theta / (tau / K_UN_UM) - 1.0).abs() < 1e-3, "deflection {theta} vs {}", tau / K_UN_UM);
    }
}
