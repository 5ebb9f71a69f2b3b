//! The free-body system and virtual work give the same input force; the inverse static analysis
//! recovers the stiffness that produced a force; energy balances the input work.

use microlancet::energy;
use microlancet::kinematics::Linkage;
use microlancet::statics::{self, elastic_energy_gradient, equilibrium_displacement, free_body_input_force, inverse_static_stiffness, virtual_work_input_force, HingeSet};
use nalgebra::Vector2;

const K: f64 = 565.0; // mN·µm/rad = 5.65e-7 N·m/rad

#[test]
fn free_body_agrees_with_virtual_work_to_1e_9() {
    let l = Linkage::paper();
    for hinges in [HingeSet::Five, HingeSet::Six] {
        for tip in [Vector2::zeros(), Vector2::new(0.3, 0.41), Vector2::new(-0.2, -0.1)] {
            for du in [-20.0, -11.0, -3.71, -0.5, 4.0] {
                let fb = free_body_input_force(&l, du, K, tip, hinges).unwrap().input_force_mn;
                let vw = virtual_work_input_force(&l, du, K, tip, hinges).unwrap();
                assert!((fb - vw).abs() <= 1e-9 * vw.abs().max(1e-3), "{hinges:?} tip {tip:?} Δu {du}: FB {fb} vs VW {vw}");
            }
        }
    }
}

#[test]
fn reactions_balance_the_whole_mechanism() {
    // External forces on the moving links: F12 at M0, F16 at A0, the slot F14x and −F_m at B, the tip force.
    let l = Linkage::paper();
    let tip = Vector2::new(0.1, 0.3);
    let fb = free_body_input_force(&l, -7.0, K, tip, HingeSet::Six).unwrap();
    let r = fb.reactions;
    let sum = Vector2::new(r.f12_mn[0] + r.f16_mn[0] + r.f14x_mn + tip.x, r.f12_mn[1] + r.f16_mn[1] - fb.input_force_mn + tip.y);
    assert!(sum.norm() < 1e-9, "net force {sum:?}");
}

#[test]
fn inverse_static_analysis_recovers_the_stiffness() {
    let l = Linkage::paper();
    for hinges in [HingeSet::Five, HingeSet::Six] {
        for du in [-20.0, -3.71, 2.0] {
            let f = virtual_work_input_force(&l, du, K, Vector2::zeros(), hinges).unwrap();
            let isa = inverse_static_stiffness(&l, du, f, Vector2::zeros(), hinges).unwrap();
            assert!((isa.k_mn_um_per_rad - K).abs() < 1e-8 * K, "{hinges:?} {du}: {}", isa.k_mn_um_per_rad);
        }
    }
    assert!(inverse_static_stiffness(&l, 0.0, 1.2, Vector2::zeros(), HingeSet::Five).is_err(), "k is undetermined at the neutral pose");
}

#[test]
fn energy_gradient_matches_finite_differences_and_the_stroke_work_equals_u_r() {
    let l = Linkage::paper();
    let h = 1e-5;
    for du in [-15.0, -1.0, 3.0] {
        let fd = (energy::prbm_energy_at(&l, du + h, K, HingeSet::Six).unwrap() - energy::prbm_energy_at(&l, du - h, K, HingeSet::Six).unwrap()) / (2.0 * h);
        let g = elastic_energy_gradient(&l, du, K, HingeSet::Six).unwrap();
        assert!((g - fd).abs() < 1e-6 * fd.abs(), "{g} vs {fd}");
    }
    for hinges in [HingeSet::Five, HingeSet::Six] {
        let w = energy::input_work(&l, -20.0, K, Vector2::zeros(), hinges, 200).unwrap();
        let u = energy::prbm_energy_at(&l, -20.0, K, hinges).unwrap();
        assert!((w - u).abs() < 1e-8 * u, "{hinges:?}: work {w} vs U_R {u}");
    }
}

#[test]
fn with_no_springs_the_force_ratio_is_the_kinematic_mechanical_advantage() {
    // k = 0: F_m |u̇| = F_out |v_N| for a tip load opposing the tip velocity, so F_out / F_m = ρ_k.
    let l = Linkage::paper();
    for du in [-10.0, 0.0] {
        let v = l.tip_velocity(du, 1.0).unwrap();
        let f_out = 0.41;
        let tip = v.normalize() * f_out; // acting on the tip along dN/du: resists pulling (du < 0)
        let f_m = virtual_work_input_force(&l, du, 0.0, tip, HingeSet::Six).unwrap();
        let rho = l.rho_k(du).unwrap();
        assert!((f_out / f_m - rho).abs() < 1e-12, "F_out/F_m = {} vs ρ_k = {rho}", f_out / f_m);
    }
}

#[test]
fn equilibrium_displacement_balances_the_force() {
    let l = Linkage::paper();
    let du = equilibrium_displacement(&l, 1.2, K, Vector2::zeros(), HingeSet::Five).unwrap().unwrap();
    assert!(du < 0.0);
    let f = virtual_work_input_force(&l, du, K, Vector2::zeros(), HingeSet::Five).unwrap();
    assert!((f - 1.2).abs() < 1e-9);
    assert_eq!(statics::HingeSet::from_count(6), Some(HingeSet::Six));
}

#[test]
fn eq_6_recovers_k_from_the_prbm_energy_and_clapeyron_is_half_f_du() {
    let l = Linkage::paper();
    let pose = l.pose(-12.0).unwrap();
    let rot = l.hinge_rotations(&pose.angles);
    let u = energy::prbm_energy(&rot, K, HingeSet::Six);
    assert!((energy::stiffness_from_energy(u, &rot).unwrap() - K).abs() < 1e-9 * K);
    assert_eq!(energy::clapeyron_work(2.0, -3.0), 3.0);
    let drift = energy::drift_energy(&[Vector2::new(1.0, 2.0)], &[Vector2::new(0.5, 0.25)]);
    assert!((drift - 0.5).abs() < 1e-15);
}

#[test]
fn hinge_stress_follows_the_beam_formula() {
    // σ = 6 k Δθ / (t w²): k = 565 mN·µm/rad, Δθ = 0.01 rad, t = 30 µm, w = 5 µm → 0.0452 mN/µm² = 45.2 MPa.
    let l = Linkage::paper();
    let s = energy::hinge_bending_stress_mpa(&l.design.hinges, 0.01);
    assert!((s - 45.2).abs() < 1e-9, "{s}");
}
