//! The independent static solve of the compliant mechanism (Newton on the constrained strain energy, no Rapier) agrees with Rapier's settled CM: to 2e-4 µm held by displacement (measured 7.7e-5 µm), to 1e-5 µm pulled by a cable force with a load on the tip (measured 3.8e-6 µm); Rapier's bodies sit exactly where the chain kinematics put them for Rapier's own joint coordinates; the CM's linear first mode is Rapier's ringing frequency.

use microlancet::cm::modes::cm_modes_hz;
use microlancet::cm::rapier::{body_poses, chain_coordinates};
use microlancet::cm::statics::{solve, Loads};
use microlancet::cm::verify::state_errors;
use microlancet::cm::{insert_cm_lancet, step_cm, CmHandles, CmModel, CM_STEP_SETTINGS};
use microlancet::kinematics::Linkage;
use microlancet::sim::{apply_input, dynamics::zero_crossing_period, InputCommand, LancetConfig, LancetWorld};
use nalgebra::Vector2;
use rapier2d_f64::prelude::*;

fn world_with(medium_damping_per_s: f64) -> (Linkage, LancetConfig, LancetWorld, CmHandles) {
    let linkage = Linkage::paper();
    let config = LancetConfig { medium_damping_per_s, ..LancetConfig::default() };
    let mut world = LancetWorld::new(CM_STEP_SETTINGS).unwrap();
    let h = insert_cm_lancet(&mut world, &linkage, &linkage.design.flexures, &config, Pose::identity()).unwrap();
    (linkage, config, world, h)
}

/// Medium damping for ζ = 1 on the CM's first mode, 1/s.
fn critical_damping_per_s() -> f64 {
    let linkage = Linkage::paper();
    let model = CmModel::new(&linkage, &linkage.design.flexures, &LancetConfig::default()).unwrap();
    2.0 * std::f64::consts::TAU * cm_modes_hz(&model, 1).unwrap()[0]
}

#[test]
fn settled_displacement_drive_matches_the_static_solve() {
    let (_, config, mut world, h) = world_with(critical_damping_per_s());
    let mut state = None;
    for i in 0..2000 {
        // Ramp to −10 µm over 0.2 ms (smoothly), then hold.
        let t = (i as f64 * CM_STEP_SETTINGS.dt_s / 2e-4).min(1.0);
        let du = -10.0 * (0.5 - 0.5 * (std::f64::consts::PI * t).cos());
        apply_input(&mut world, &h, InputCommand::Displacement { du_um: du, rate_um_per_s: 0.0 }, config.drive_stiffness_n_per_m, config.drive_force_limit_mn).unwrap();
        state = Some(step_cm(&mut world, &h).unwrap());
    }
    let state = state.unwrap();
    let sol = solve(&h.model, Loads::displacement(state.lancet.du_um), None).unwrap();
    let (tip, bodies, rot, strain) = state_errors(&world, &h, &state, &sol).unwrap();
    println!("Δu = {:.9} µm: tip {tip:.3e} µm, bodies {bodies:.3e} µm, rotations {rot:.3e} rad, strains {strain:.3e}", state.lancet.du_um);
    // Measured tip 6.8e-5 µm, bodies 7.7e-5 µm (the settling left after 2000 steps at ζ = 1);
    // 2e-4 µm guards a static solve off by one Newton step or a missing strain term, which moves
    // the tip by 1e-2 µm or more at Δu = −10 µm.
    assert!(tip < 2e-4 && bodies < 2e-4, "tip {tip} µm, bodies {bodies} µm");
    assert!((state.lancet.du_um + 10.0).abs() < DU_HELD_TOL_UM, "held Δu {}", state.lancet.du_um);
    // The cable force is the static multiplier.
    let f_err = (state.lancet.actuator_force_mn / sol.input_force_mn - 1.0).abs();
    assert!(f_err < 1e-3, "force {} vs {} mN", state.lancet.actuator_force_mn, sol.input_force_mn);
}

#[test]
fn settled_force_drive_with_a_tip_load_matches_the_static_solve() {
    let (_, config, mut world, h) = world_with(critical_damping_per_s());
    let tip_force_mn = Vector2::new(0.1, 0.41);
    let n_local = h.local.n_on_3;
    let mut state = None;
    for _ in 0..2000 {
        apply_input(&mut world, &h, InputCommand::Force { force_mn: 1.2 }, config.drive_stiffness_n_per_m, config.drive_force_limit_mn).unwrap();
        // The tip load at N as a user force on link 3 (µN), re-applied every step.
        let rb = world.bodies.get_mut(h.link3).unwrap();
        rb.reset_torques(true);
        let n_world = rb.position().transform_point(Vector::new(n_local[0], n_local[1]));
        rb.reset_forces(true);
        rb.add_force_at_point(Vector::new(tip_force_mn.x, tip_force_mn.y) * 1e3, n_world, true);
        state = Some(step_cm(&mut world, &h).unwrap());
    }
    let state = state.unwrap();
    let sol = solve(&h.model, Loads::force(1.2).with_tip_force(tip_force_mn), None).unwrap();
    let (tip, bodies, ..) = state_errors(&world, &h, &state, &sol).unwrap();
    println!(
        "F_m = 1.2 mN, tip load {tip_force_mn:?} mN: Δu sim {:.9} static {:.9} µm (differ by {:.3e} µm); tip {tip:.3e} µm, bodies {bodies:.3e} µm",
        state.lancet.du_um,
        sol.du_um,
        (state.lancet.du_um - sol.du_um).abs()
    );
    // Measured tip 3.8e-6 µm, bodies 3.4e-6 µm; 1e-5 µm is far inside what the tip load does (it
    // holds the slider at Δu = −0.102 µm where 1.2 mN alone pulls it to −3.679 µm).
    assert!(tip < 1e-5 && bodies < 1e-5, "tip {tip} µm, bodies {bodies} µm");
    assert!((state.lancet.du_um - sol.du_um).abs() < DU_FORCE_TOL_UM, "Δu sim {} vs static {}", state.lancet.du_um, sol.du_um);
}

/// The held Δu against the command: measured 2.0e-7 µm off −10 µm (the drive spring's give under
/// the hinges' 3.4 mN).
const DU_HELD_TOL_UM: f64 = 1e-6;
/// The pulled Δu against the static solve's: measured 1.25e-6 µm.
const DU_FORCE_TOL_UM: f64 = 5e-6;

#[test]
fn rapier_bodies_follow_the_chain_kinematics_of_its_own_coordinates() {
    let (_, config, mut world, h) = world_with(0.0);
    for i in 0..400 {
        let du = -15.0 * (i as f64 / 400.0);
        apply_input(&mut world, &h, InputCommand::Displacement { du_um: du, rate_um_per_s: 0.0 }, config.drive_stiffness_n_per_m, config.drive_force_limit_mn).unwrap();
        step_cm(&mut world, &h).unwrap();
    }
    let q = chain_coordinates(&world, &h).unwrap();
    let mine = h.model.forward(&q);
    let theirs = body_poses(&world, &h).unwrap();
    let worst =
        mine.bodies.iter().zip(&theirs).map(|(a, b)| (a.translation.vector - b.translation.vector).norm() + (a.rotation.angle() - b.rotation.angle()).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "chain kinematics differ from Rapier's by {worst}");
    assert!(q.amax() > 1e-3, "the chain must have moved");
}

#[test]
fn linear_first_mode_is_the_ringing_frequency() {
    let (_, config, mut world, h) = world_with(0.0);
    let f_lin = cm_modes_hz(&h.model, 1).unwrap()[0];
    let steps = (8.0 / f_lin / CM_STEP_SETTINGS.dt_s) as usize;
    let mut du = Vec::with_capacity(steps);
    apply_input(&mut world, &h, InputCommand::Force { force_mn: 0.05 }, config.drive_stiffness_n_per_m, config.drive_force_limit_mn).unwrap();
    for _ in 0..steps {
        du.push(step_cm(&mut world, &h).unwrap().lancet.du_um);
    }
    let f_rapier = 1.0 / (zero_crossing_period(&du, CM_STEP_SETTINGS.dt_s).unwrap());
    println!("first mode: linear {f_lin:.1} Hz, Rapier ringing {f_rapier:.1} Hz");
    assert!((f_rapier / f_lin - 1.0).abs() < 0.01);
}
