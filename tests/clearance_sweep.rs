//! The sweep's margin never falls as the lumen widens nor rises as the stroke lengthens; the
//! largest safe stroke never shrinks with the diameter; sweeps and Monte Carlo are
//! deterministic whatever the thread count.

use std::path::Path;

use microlancet::clearance::{monte_carlo, sweep, SweepSpec, ToleranceSpec};
use microlancet::scene::Scene;

fn scene(name: &str) -> Scene {
    Scene::from_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)).expect("scene")
}

#[test]
fn margin_is_non_decreasing_in_lumen_diameter() {
    let s = scene("tight-concentric-stenosis.toml");
    let spec = SweepSpec {
        diameters_um: vec![760.0, 780.0, 800.0, 850.0, 900.0, 1000.0, 1200.0],
        offsets_x_um: vec![-20.0, 0.0, 20.0],
        amplitudes_um: vec![5.0, 20.0, 60.0],
        samples: 101,
        required_margin_um: 40.0,
    };
    let report = sweep(&s, &spec).expect("sweep");
    assert_eq!(report.rows.len(), 7 * 3 * 3);
    for (j, _) in spec.offsets_x_um.iter().enumerate() {
        for (k, _) in spec.amplitudes_um.iter().enumerate() {
            let column: Vec<f64> = (0..7).map(|i| report.rows[(i * 3 + j) * 3 + k].min_margin_um.expect("evaluated")).collect();
            assert!(column.windows(2).all(|w| w[1] >= w[0] - 1e-9), "offset {j} amplitude {k}: {column:?}");
            assert!(column[6] > column[0]);
        }
    }
    for i in 0..7 {
        for j in 0..3 {
            let row: Vec<f64> = (0..3).map(|k| report.rows[(i * 3 + j) * 3 + k].min_margin_um.expect("evaluated")).collect();
            assert!(row.windows(2).all(|w| w[1] <= w[0] + 1e-9), "margin rose with amplitude: {row:?}");
        }
    }
    let safest: Vec<f64> = report.largest_safe.iter().map(|l| l.amplitude_um.unwrap_or(0.0)).collect();
    assert!(safest.windows(2).all(|w| w[1] >= w[0] - 0.02), "{safest:?}");
    assert!(safest[0] < safest[6], "{safest:?}");
    let csv = report.to_csv();
    assert_eq!(csv.lines().count(), 1 + report.rows.len());
    assert!(csv.starts_with("diameter_um,offset_x_um,amplitude_um,"));
}

#[test]
fn largest_safe_stroke_meets_the_margin_just_barely() {
    let s = scene("tight-concentric-stenosis.toml");
    let spec = SweepSpec { diameters_um: vec![800.0], offsets_x_um: vec![0.0], amplitudes_um: vec![10.0], samples: 201, required_margin_um: 60.0 };
    let report = sweep(&s, &spec).expect("sweep");
    let a = report.largest_safe[0].amplitude_um.expect("some stroke is safe");
    let check = |amp: f64| {
        let one = SweepSpec { amplitudes_um: vec![amp], ..spec.clone() };
        sweep(&s, &one).expect("sweep").rows[0].passed
    };
    assert!(check(a), "largest safe stroke {a} fails");
    assert!(!check(a + 0.1), "a stroke 0.1 µm longer than {a} still passes");
}

#[test]
fn sweep_and_monte_carlo_do_not_depend_on_the_thread_count() {
    let s = scene("default.toml");
    let spec = SweepSpec { diameters_um: vec![1700.0, 1900.0], offsets_x_um: vec![400.0, 462.3], amplitudes_um: vec![10.0, 30.0], samples: 51, required_margin_um: 20.0 };
    let mc = ToleranceSpec { samples: 24, seed: 42, clearance_samples: 21, ..ToleranceSpec::default() };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let (sweep_1, mc_1) = pool.install(|| (sweep(&s, &spec).expect("sweep"), monte_carlo(&s, &mc).expect("mc")));
    assert_eq!(sweep(&s, &spec).expect("sweep"), sweep_1);
    assert_eq!(monte_carlo(&s, &mc).expect("mc"), mc_1);
    let other_seed = monte_carlo(&s, &ToleranceSpec { seed: 43, ..mc }).expect("mc");
    assert_ne!(other_seed.min_margin_um, mc_1.min_margin_um);
}

#[test]
fn zero_tolerance_reproduces_the_nominal_device() {
    let s = scene("default.toml");
    let r = monte_carlo(&s, &ToleranceSpec { samples: 8, seed: 3, link_length_tol_um: 0.0, hinge_width_tol_um: 0.0, clearance_samples: 41 }).expect("mc");
    let m = r.min_margin_um.expect("percentiles");
    assert_eq!(r.assembled, 8);
    assert!((m.p5 - r.nominal.min_margin_um).abs() < 1e-9 && (m.p95 - r.nominal.min_margin_um).abs() < 1e-9);
    let k = r.hinge_k_nm_per_rad.expect("k");
    assert!((k.p50 - 5.65e-7).abs() < 1e-18);
}

#[test]
fn hinge_stiffness_spreads_with_the_cube_of_the_width() {
    let s = scene("default.toml");
    let r = monte_carlo(&s, &ToleranceSpec { samples: 401, seed: 9, link_length_tol_um: 0.0, hinge_width_tol_um: 0.5, clearance_samples: 11 }).expect("mc");
    let (w, k) = (r.hinge_width_um.expect("w"), r.hinge_k_nm_per_rad.expect("k"));
    // With 401 samples the percentiles fall on order statistics, which commute with the
    // monotone map w ↦ k0 (w / w0)³.
    for (wp, kp) in [(w.p5, k.p5), (w.p50, k.p50), (w.p95, k.p95)] {
        assert!((kp - 5.65e-7 * (wp / 5.0).powi(3)).abs() < 1e-15, "{wp} {kp}");
    }
    assert!(w.min >= 4.5 && w.max <= 5.5);
}
