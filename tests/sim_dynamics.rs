//! The Rapier lancet rings after a small force step at the first natural frequency of the linearised one-dof model √(K/M)/(2π) within 0.3 % (measured 0.22 %), with K
//! cross-checked as the slope of the virtual-work force; with mass-proportional damping c = 2ζω_n it settles into a 2 % band at the time of the
//! closed-form step response of a linear oscillator with that ζ and ω_n.

use microlancet::kinematics::Linkage;
use microlancet::sim::joints::rapier_stiffness_un_um;
use microlancet::sim::{dynamics_report, DynamicsConfig, LancetConfig, StepSettings};
use microlancet::statics::{virtual_work_input_force, HingeSet};
use nalgebra::Vector2;

/// Time after which the unit step response of x'' + 2ζω x' + ω² x = ω² stays within `band` of 1, s
/// (closed form x = 1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t), sampled every `dt_s`).
fn linear_oscillator_settling_s(zeta: f64, omega_per_s: f64, band: f64, dt_s: f64) -> f64 {
    let wd = omega_per_s * (1.0 - zeta * zeta).sqrt();
    let x = |t: f64| 1.0 - (-zeta * omega_per_s * t).exp() * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin());
    let n = (20.0 / (zeta * omega_per_s) / dt_s) as usize;
    let last_out = (0..n).rev().find(|&i| (x(i as f64 * dt_s) - 1.0).abs() > band).map_or(0, |i| i + 1);
    last_out as f64 * dt_s
}

#[test]
fn ringing_matches_the_linearised_first_mode() {
    let linkage = Linkage::paper();
    let lancet = LancetConfig::default();
    let step = StepSettings::default();
    let dyn_cfg = DynamicsConfig::default();
    let report = dynamics_report(&linkage, &lancet, step, &dyn_cfg).expect("dynamics runs");
    println!("{}", serde_json::to_string_pretty(&report).unwrap());

    // K another way: the slope of the virtual-work input force F_m = −dU/du at neutral (mN/µm = 1e3 N/m).
    let k_mn = rapier_stiffness_un_um(&linkage, &lancet) * 1e-3;
    let h = 1e-2;
    let f = |du: f64| virtual_work_input_force(&linkage, du, k_mn, Vector2::zeros(), HingeSet::Six).unwrap();
    let slope_n_per_m = -(f(h) - f(-h)) / (2.0 * h) * 1e3;
    assert!((slope_n_per_m - report.effective_stiffness_n_per_m).abs() < 1e-4 * slope_n_per_m, "K {} vs slope of F_vw {slope_n_per_m}", report.effective_stiffness_n_per_m);
    // f_n = √(K/M)/(2π), with N/m / ng = 1e12 /s².
    let f_n_hz = (report.effective_stiffness_n_per_m / report.reflected_mass_ng * 1e12).sqrt() / std::f64::consts::TAU;
    assert!((f_n_hz - report.natural_frequency_linear_hz).abs() < 1e-9 * f_n_hz);
    // The README's 30.44 kHz, which the ringing below confirms within 0.3 %.
    assert!((f_n_hz - 30.44e3).abs() < 5.0, "f_n = {f_n_hz} Hz");

    // The ringing against the linear model: measured 0.22 % (the zero-crossing estimate over 8 periods at 0.5 µs steps); 0.3 % catches an
    // error of about 1 % in M or K (f ∝ √(K/M)), where the old 2 % let 4 % through.
    let ringing_error = (report.ringing_frequency_rapier_hz - f_n_hz) / f_n_hz;
    assert!(ringing_error.abs() < 3e-3, "ringing {} Hz vs linear {f_n_hz} Hz: {ringing_error}", report.ringing_frequency_rapier_hz);

    // Settling: the damping the run used is 2ζω_n, and the settling time is the linear oscillator's (ω_n t_s ≈ 5.98 for ζ = 0.7 and a 2 %
    // band; the envelope estimate −ln(band √(1−ζ²))/(ζω_n) is 6.07). Without damping the run would not settle in its 12 periods (≈ 400 µs),
    // and half the damping would double t_s: 5 % guards both, and leaves room for Rapier's implicit damping v/(1 + c dt) (c dt = 0.13).
    let omega = std::f64::consts::TAU * f_n_hz;
    let zeta = dyn_cfg.settling_damping_ratio;
    assert!((report.settling_medium_damping_per_s - 2.0 * zeta * omega).abs() < 1e-9 * report.settling_medium_damping_per_s);
    let expected_s = linear_oscillator_settling_s(zeta, omega, dyn_cfg.settling_band, step.dt_s);
    println!("settling: Rapier {:.3} µs, linear oscillator {:.3} µs, 4/(ζω_n) = {:.3} µs", report.settling_time_s * 1e6, expected_s * 1e6, 4.0 / (zeta * omega) * 1e6);
    assert!((report.settling_time_s - expected_s).abs() < 0.05 * expected_s, "settling {} s vs linear oscillator {expected_s} s", report.settling_time_s);
}
