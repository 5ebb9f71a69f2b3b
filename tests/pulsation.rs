//! The lumen through the cardiac cycle: Lamé's radial displacement of the wall's thick cylinder
//! equals an independent finite-difference solve of the axisymmetric radial equilibrium; the
//! clearance at the worst phase is the static margin less the radius change (a straight lumen's
//! walls are lines, so every distance to them moves by the radius change); each stroke's phase is
//! its start time × the heart rate; the run's walls are held at its start phase's radius.

use std::path::Path;

use nalgebra::{DMatrix, DVector};

use microlancet::clearance::analytic_sweep;
use microlancet::scene::pulsation::{lame_inner_displacement_um, ElasticLayer};
use microlancet::scene::{RunPulsation, Scene, DEFAULT_SCENE_TOML};

use crate::scene_support::edit_scene;

/// kPa per mmHg (101.325 kPa / 760 mmHg).
const KPA_PER_MMHG: f64 = 0.133_322_368_421;

/// The radial displacement at the inner surface by finite differences, µm: u'' + u'/r − u/r² = 0
/// (d/dr(1/r d(r u)/dr) = 0) on `per_layer` intervals of each layer with central differences,
/// σ_r = c((1 − ν) u' + ν u / r), c = E / ((1 + ν)(1 − 2ν)), equal to −p at the lumen, 0 outside,
/// and continuous across an interface (one-sided second-order differences there); u is
/// continuous by the shared interface node. Layers as (thickness µm, E MPa, ν); p in MPa.
fn fd_inner_displacement_um(a_um: f64, layers: &[(f64, f64, f64)], p_mpa: f64, per_layer: usize) -> f64 {
    let m = per_layer;
    let n = layers.len() * m + 1;
    let mut radius = vec![a_um];
    let mut layer_of = vec![0usize];
    for (i, (t, _, _)) in layers.iter().enumerate() {
        let r0 = radius[radius.len() - 1];
        for k in 1..=m {
            radius.push(r0 + t * k as f64 / m as f64);
            layer_of.push(i);
        }
    }
    let c = |i: usize| layers[i].1 / ((1.0 + layers[i].2) * (1.0 - 2.0 * layers[i].2));
    let h = |i: usize| layers[i].0 / m as f64;
    let mut k = DMatrix::<f64>::zeros(n, n);
    let mut f = DVector::<f64>::zeros(n);
    // Traction of layer i at node j with a forward (dir = +1) or backward (dir = −1) difference.
    let traction = |k: &mut DMatrix<f64>, row: usize, i: usize, j: usize, dir: f64, sign: f64| {
        let (ci, nu, hi, r) = (c(i), layers[i].2, h(i), radius[j]);
        let d = |o: i64| (j as i64 + o * dir as i64) as usize;
        k[(row, j)] += sign * ci * ((1.0 - nu) * (-3.0 * dir) / (2.0 * hi) + nu / r);
        k[(row, d(1))] += sign * ci * (1.0 - nu) * (4.0 * dir) / (2.0 * hi);
        k[(row, d(2))] += sign * ci * (1.0 - nu) * (-dir) / (2.0 * hi);
    };
    traction(&mut k, 0, 0, 0, 1.0, 1.0);
    f[0] = -p_mpa;
    for j in 1..n - 1 {
        if j % m == 0 {
            // Interface between layer j/m − 1 and j/m: σ_r from both sides equal.
            let (left, right) = (j / m - 1, j / m);
            traction(&mut k, j, left, j, -1.0, 1.0);
            traction(&mut k, j, right, j, 1.0, -1.0);
        } else {
            let (hi, r) = (h(layer_of[j]), radius[j]);
            k[(j, j - 1)] = 1.0 / (hi * hi) - 1.0 / (2.0 * hi * r);
            k[(j, j)] = -2.0 / (hi * hi) - 1.0 / (r * r);
            k[(j, j + 1)] = 1.0 / (hi * hi) + 1.0 / (2.0 * hi * r);
        }
    }
    traction(&mut k, n - 1, layers.len() - 1, n - 1, -1.0, 1.0);
    k.lu().solve(&f).expect("the finite-difference system is regular")[0]
}

fn default_scene_with(edits: &[(&str, String)]) -> Scene {
    Scene::from_toml_str(&edit_scene(DEFAULT_SCENE_TOML, edits), Path::new("pulsing.toml")).expect("valid scene")
}

/// The default wall's closed form (one layer, plane strain): u(a) = (1 + ν) p a ((1 − 2ν) a² + b²) / (E (b² − a²)).
fn closed_form_um(a: f64, t: f64, e_mpa: f64, nu: f64, p_mmhg: f64) -> f64 {
    let (b, p) = (a + t, p_mmhg * KPA_PER_MMHG * 1e-3);
    (1.0 + nu) * p * a * ((1.0 - 2.0 * nu) * a * a + b * b) / (e_mpa * (b * b - a * a))
}

#[test]
fn lame_displacement_matches_a_finite_difference_solve_of_radial_equilibrium() {
    // The default scene's wall (media, 200 µm, E = 1 MPa, ν = 0.45) from 80 to 120 mmHg.
    let scene = Scene::default_scene();
    let p = scene.pulsation.as_ref().expect("the default lumen pulsates");
    let lame = p.radius_change_um(950.0, 120.0);
    let fd = |m| fd_inner_displacement_um(950.0, &[(200.0, 1.0, 0.45)], 40.0 * KPA_PER_MMHG * 1e-3, m);
    let (coarse, fine) = (fd(200), fd(400));
    // Measured: Lamé 24.70988 µm; the FD is 2.24e-5 and 5.62e-6 above it at 200 and 400 intervals
    // (second order: ratio 3.98), and its Richardson extrapolation 2.8e-8 (relative) off.
    assert!(((fine - lame) / lame).abs() < 1e-5, "Lamé {lame} µm, FD {fine} µm");
    let ratio = (coarse - lame) / (fine - lame);
    assert!((ratio - 4.0).abs() < 0.1, "second order: {coarse} {fine} {lame}");
    let richardson = (4.0 * fine - coarse) / 3.0;
    assert!(((richardson - lame) / lame).abs() < 1e-6, "Lamé {lame} µm, extrapolated FD {richardson} µm");
    assert!((lame - 24.71).abs() < 0.01, "{lame}");
    // Two bonded layers (media on a softer adventitia), through the library's solver.
    let layers =
        [ElasticLayer { thickness_um: 200.0, youngs_modulus_mpa: 1.0, poisson_ratio: 0.45 }, ElasticLayer { thickness_um: 300.0, youngs_modulus_mpa: 0.3, poisson_ratio: 0.4 }];
    let two = lame_inner_displacement_um(950.0, &layers, 5.0).expect("solves");
    let fd_two = |m| fd_inner_displacement_um(950.0, &[(200.0, 1.0, 0.45), (300.0, 0.3, 0.4)], 5e-3, m);
    // Measured: 18.55844 / 18.55724 µm at 100 / 200 intervals a layer, extrapolated 18.55685 µm.
    let extrapolated = (4.0 * fd_two(200) - fd_two(100)) / 3.0;
    assert!(((two - extrapolated) / two).abs() < 1e-6, "two layers: Lamé {two} µm, extrapolated FD {extrapolated} µm");
    // The soft outer layer still carries load: less than the media alone gives.
    assert!(two < lame_inner_displacement_um(950.0, &layers[..1], 5.0).unwrap());
}

#[test]
fn the_worst_phase_margin_is_the_static_margin_less_the_radius_change() {
    let static_scene = default_scene_with(&[("pressure_mmHg =", String::new()), ("heart_rate_bpm =", String::new())]);
    assert!(static_scene.pulsation.is_none());
    let static_margin = analytic_sweep(&static_scene, &static_scene.device.linkage, 201).expect("sweep").min_margin_um;
    // Diameters measured at systole: diastole narrows each wall by Lamé's change for 40 mmHg.
    // The run starts at systole (the file's lumen): at diastole the plaque, which rides on the
    // wall, would overlap the blade by 2.5 µm at the neutral pose.
    let systolic_ref = default_scene_with(&[("heart_rate_bpm =", "heart_rate_bpm = 60.0\nreference_pressure_mmHg = 120.0\ncardiac_phase = 0.5".into())]);
    let dr = closed_form_um(950.0, 200.0, 1.0, 0.45, 40.0);
    let report = analytic_sweep(&systolic_ref, &systolic_ref.device.linkage, 201).expect("sweep");
    let pulsation = report.pulsation.as_ref().expect("the sweep says which wall it used");
    assert_eq!(pulsation.worst_phase, Some("diastole"));
    // Measured: 186.500 − 24.710 = 161.790 µm, to 1e-10 µm.
    assert!((report.min_margin_um - (static_margin - dr)).abs() < 1e-6, "{} vs {static_margin} − {dr}", report.min_margin_um);
    assert_eq!(pulsation.min_margin_um, Some(report.min_margin_um));
    assert!((pulsation.wall.diastolic_diameter_um.unwrap() - (1900.0 - 2.0 * dr)).abs() < 1e-9);
    // Diameters measured at diastole (the default): the worst phase is the file's lumen, and a
    // systolic lumen (a static scene at the systolic diameter) is wider by the change, never closer.
    let default = Scene::default_scene();
    let worst = analytic_sweep(&default, &default.device.linkage, 201).expect("sweep");
    assert!((worst.min_margin_um - static_margin).abs() < 1e-9, "{} {static_margin}", worst.min_margin_um);
    let d_sys = worst.pulsation.as_ref().and_then(|p| p.wall.systolic_diameter_um).expect("systolic diameter");
    assert!((d_sys - (1900.0 + 2.0 * dr)).abs() < 1e-9, "{d_sys}");
    let systolic = default_scene_with(&[("pressure_mmHg =", String::new()), ("heart_rate_bpm =", String::new()), ("diameter_um =", format!("diameter_um = {d_sys}"))]);
    let at_systole = analytic_sweep(&systolic, &systolic.device.linkage, 201).expect("sweep").min_margin_um;
    assert!((at_systole - (static_margin + dr)).abs() < 1e-6, "{at_systole} vs {static_margin} + {dr}");
}

#[test]
fn each_strokes_phase_is_its_start_time_times_the_heart_rate() {
    let scene = default_scene_with(&[("heart_rate_bpm =", "heart_rate_bpm = 75.0\ncardiac_phase = 0.999".into())]);
    let run = RunPulsation::of(scene.pulsation.as_ref(), 5, 200.0);
    assert_eq!(run.strokes.len(), 5);
    for (k, s) in run.strokes.iter().enumerate() {
        let t = k as f64 / 200.0;
        let phase = (0.999 + t * 75.0 / 60.0).fract();
        let pressure = 80.0 + 40.0 * (std::f64::consts::PI * phase).sin().powi(2);
        let diameter = 1900.0 + 2.0 * closed_form_um(950.0, 200.0, 1.0, 0.45, pressure - 80.0);
        assert!((s.start_time_s - t).abs() < 1e-15 && (s.cardiac_phase - phase).abs() < 1e-12, "{s:?}");
        assert!((s.pressure_mmhg - pressure).abs() < 1e-9 && (s.diameter_um - diameter).abs() < 1e-9, "{s:?}");
    }
    // Stroke 1 starts past the R wave: 0.999 + 0.00625 wraps to 0.00525.
    assert!((run.strokes[1].cardiac_phase - 0.00525).abs() < 1e-12);
    assert!((run.cycle_fraction_per_stroke.unwrap() - 75.0 / 60.0 / 200.0).abs() < 1e-15);
    // The default's five strokes from the R wave at 60 bpm: the last starts at φ = 0.02, its
    // diameter 2 Δr sin²(0.02π) = 0.19484 µm above the held diastolic one.
    let default = Scene::default_scene();
    let run = RunPulsation::of(default.pulsation.as_ref(), 5, 200.0);
    let dr = closed_form_um(950.0, 200.0, 1.0, 0.45, 40.0);
    let expected = 2.0 * dr * (0.02 * std::f64::consts::PI).sin().powi(2);
    assert!((run.largest_diameter_difference_um.unwrap() - expected).abs() < 1e-9 && (expected - 0.19484).abs() < 1e-5, "{expected}");
    // A static wall reports no phases and says so.
    let static_run = RunPulsation::of(None, 5, 200.0);
    assert!(static_run.strokes.is_empty() && static_run.wall.model == "static" && static_run.wall.note.contains("static wall"));
}

#[test]
fn the_run_holds_its_walls_at_the_start_phase_and_the_clearance_stays_at_diastole() {
    let systole = default_scene_with(&[("heart_rate_bpm =", "heart_rate_bpm = 60.0\ncardiac_phase = 0.5".into())]);
    let dr = closed_form_um(950.0, 200.0, 1.0, 0.45, 40.0);
    assert!((systole.lumen.nominal_diameter_um() - (1900.0 + 2.0 * dr)).abs() < 1e-9, "{}", systole.lumen.nominal_diameter_um());
    assert!((systole.reference_diameter_um() - 1900.0).abs() < 1e-12);
    let run = RunPulsation::of(systole.pulsation.as_ref(), 1, 200.0);
    assert_eq!(run.held_diameter_um, Some(systole.lumen.nominal_diameter_um()));
    let at_systole = analytic_sweep(&systole, &systole.device.linkage, 201).expect("sweep").min_margin_um;
    let default = Scene::default_scene();
    let at_default = analytic_sweep(&default, &default.device.linkage, 201).expect("sweep").min_margin_um;
    assert_eq!(at_systole, at_default, "the clearance is the worst phase's whatever phase the run starts at");
}

#[test]
fn a_tapered_lumen_moves_each_end_by_its_own_lame_change_and_the_clearance_follows() {
    // The calcified nodule's lumen tapers 2000 → 1700 µm under the default 200 µm media. Its
    // diameters measured at systole: at diastole each end narrows by its own Lamé change (a = 1000
    // and 850 µm), so the worst phase's lumen is the static one with those two diameters.
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/calcified-nodule.toml")).expect("bundled");
    let pulsing =
        edit_scene(&text, &[("diameter_end_um =", "diameter_end_um = 1700.0\npressure_mmHg = [80.0, 120.0]\nreference_pressure_mmHg = 120.0\ncardiac_phase = 0.5".into())]);
    let pulsing = Scene::from_toml_str(&pulsing, Path::new("tapered.toml")).expect("valid");
    let (d0, d1) = (2000.0 - 2.0 * closed_form_um(1000.0, 200.0, 1.0, 0.45, 40.0), 1700.0 - 2.0 * closed_form_um(850.0, 200.0, 1.0, 0.45, 40.0));
    let diastolic = edit_scene(&text, &[("diameter_start_um =", format!("diameter_start_um = {d0}")), ("diameter_end_um =", format!("diameter_end_um = {d1}"))]);
    let diastolic = Scene::from_toml_str(&diastolic, Path::new("diastolic.toml")).expect("valid");
    let static_scene = Scene::from_toml_str(&text, Path::new("static.toml")).expect("valid");
    let margin = |s: &Scene| analytic_sweep(s, &s.device.linkage, 201).expect("sweep").min_margin_um;
    let (worst, at_diastole, as_measured) = (margin(&pulsing), margin(&diastolic), margin(&static_scene));
    assert!((worst - at_diastole).abs() < 1e-9, "{worst} {at_diastole}");
    // The ends move by different amounts (27.06 and 20.32 µm): the margin falls by between the two.
    let (dr0, dr1) = ((2000.0 - d0) / 2.0, (1700.0 - d1) / 2.0);
    assert!(dr0 > dr1 + 1.0, "{dr0} {dr1}");
    assert!(as_measured - worst > dr1 - 0.5 && as_measured - worst < dr0 + 0.5, "{as_measured} − {worst} against {dr1}–{dr0}");
}
