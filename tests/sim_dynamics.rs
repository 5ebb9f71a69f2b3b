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

/// The README's quasi-static band: the inertial estimate puts the 0.5 % force bound of a cosine
/// stroke at ≈ 590 Hz and the 0.1 % bound at ≈ 260 Hz. Derived here from the Rapier model's own
/// ringing (the reflected mass M = K/(2π f_Rapier)², not the report's linearised mass) and the
/// virtual-work force at the stroke's depth: M (A/2)(2πf)² = tol · 0.05 F_peak (verify's 5 %-of-peak
/// floor). The ringing is 0.22 % off the linear mode, so the two bounds agree to about 0.2 %.
#[test]
fn the_quasi_static_stroke_bound_follows_from_the_ringing_mass_and_the_peak_force() {
    let linkage = Linkage::paper();
    let lancet = LancetConfig::default();
    let dyn_cfg = DynamicsConfig::default();
    let report = dynamics_report(&linkage, &lancet, StepSettings::default(), &dyn_cfg).expect("dynamics runs");
    let k_mn = rapier_stiffness_un_um(&linkage, &lancet) * 1e-3;
    let f = |du: f64| virtual_work_input_force(&linkage, du, k_mn, Vector2::zeros(), HingeSet::Six).unwrap();
    let slope_n_per_m = -(f(1e-2) - f(-1e-2)) / 2e-2 * 1e3;
    let omega_rapier = std::f64::consts::TAU * report.ringing_frequency_rapier_hz;
    let mass_kg = slope_n_per_m / (omega_rapier * omega_rapier);
    let peak_n = (0..=200).map(|i| f(-dyn_cfg.stroke_depth_um * i as f64 / 200.0).abs()).fold(0.0, f64::max) * 1e-3;
    let half_depth_m = dyn_cfg.stroke_depth_um / 2.0 * 1e-6;
    let bound_hz = |tol: f64| (tol * 0.05 * peak_n / (mass_kg * half_depth_m)).sqrt() / std::f64::consts::TAU;
    for (tol, readme_hz) in [(5e-3, 590.0), (1e-3, 260.0)] {
        let band = report.quasi_static.iter().find(|b| b.force_tolerance_rel == tol).unwrap_or_else(|| panic!("no band at {tol}"));
        let derived = bound_hz(tol);
        println!("tol {tol}: report {:.1} Hz, from the ringing mass {derived:.1} Hz", band.max_position_stroke_hz);
        assert!((band.max_position_stroke_hz / derived - 1.0).abs() < 3e-3, "tol {tol}: {} Hz vs {derived} Hz", band.max_position_stroke_hz);
        // The README rounds to 10 Hz.
        assert!((derived - readme_hz).abs() < 10.0, "tol {tol}: {derived} Hz, the README's ≈ {readme_hz} Hz");
    }
}
