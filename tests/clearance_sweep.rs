//! The sweep's margin never falls as the lumen widens nor rises as the stroke lengthens; the
//! largest safe stroke never shrinks with the diameter nor with the cable force limit, never
//! exceeds the force-limited stroke and names what bounds it; sweeps and Monte Carlo are
//! deterministic whatever the thread count; bad Monte Carlo requests name the CLI flag.

use std::path::Path;

use microlancet::clearance::{monte_carlo, stroke_cap, sweep, StrokeLimit, SweepSpec, ToleranceSpec};
use microlancet::energy::prbm_energy_at;
use microlancet::scene::Scene;
use microlancet::statics::{free_body_input_force, virtual_work_input_force, HingeSet};
use nalgebra::Vector2;

fn scene(name: &str) -> Scene {
    Scene::from_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)).expect("scene")
}

#[test]
fn margin_is_non_decreasing_in_lumen_diameter() {
    let s = scene("tight-concentric-stenosis.toml");
    let spec = SweepSpec {
        diameters_um: vec![760.0, 780.0, 800.0, 850.0, 900.0, 1000.0, 1200.0],
        offsets_x_um: vec![-20.0, 0.0, 20.0],
        // All within the 5.4 mN cable's reach of about 17.2 µm.
        amplitudes_um: vec![5.0, 10.0, 17.0],
        samples: 101,
        required_margin_um: 60.0,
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
    // Narrow lumens are bound by the clearance, wide ones by the cable, never beyond its reach.
    let cap = report.stroke_cap;
    assert_eq!(cap.limit, StrokeLimit::CableForce);
    for l in &report.largest_safe {
        let (a, limit) = (l.amplitude_um.expect("safe"), l.limit.expect("limit"));
        assert!(a <= cap.amplitude_um, "{a} beyond the cap {}", cap.amplitude_um);
        match limit {
            StrokeLimit::Clearance => assert!(a < cap.amplitude_um, "{l:?}"),
            _ => assert_eq!((a, limit), (cap.amplitude_um, cap.limit), "{l:?}"),
        }
    }
    assert_eq!(report.largest_safe[0].limit, Some(StrokeLimit::Clearance));
    assert_eq!(report.largest_safe[6].limit, Some(StrokeLimit::CableForce));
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
    assert_eq!(report.largest_safe[0].limit, Some(StrokeLimit::Clearance), "{a}");
    assert_eq!(report.rows[0].largest_safe_limit, Some(StrokeLimit::Clearance));
    assert!(a + 0.1 < report.stroke_cap.amplitude_um, "{a}");
    let check = |amp: f64| {
        let one = SweepSpec { amplitudes_um: vec![amp], ..spec.clone() };
        sweep(&s, &one).expect("sweep").rows[0].passed
    };
    assert!(check(a), "largest safe stroke {a} fails");
    assert!(!check(a + 0.1), "a stroke 0.1 µm longer than {a} still passes");
}

#[test]
#[cfg(feature = "parallel")] // without it there is one thread (the library's unit tests compare the two paths)
fn sweep_and_monte_carlo_do_not_depend_on_the_thread_count() {
    let s = scene("default.toml");
    let spec = SweepSpec { diameters_um: vec![1700.0, 1900.0], offsets_x_um: vec![400.0, 462.3], amplitudes_um: vec![10.0, 17.0], samples: 51, required_margin_um: 20.0 };
    let mc = ToleranceSpec { samples: 24, seed: 42, clearance_samples: 21, ..ToleranceSpec::default() };
    // Explicit pools: the global pool has one thread on a one-core runner, which would compare
    // the sequential path with itself.
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| (sweep(&s, &spec).expect("sweep"), monte_carlo(&s, &mc).expect("mc")))
    };
    let (sweep_1, mc_1) = on(1);
    let (sweep_4, mc_4) = on(4);
    assert_eq!(sweep_4, sweep_1);
    assert_eq!(mc_4, mc_1);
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

#[test]
fn the_stroke_cap_is_where_the_six_hinge_springs_need_the_cable_force_limit() {
    let s = scene("default.toml");
    let linkage = &s.device.linkage;
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let cap = stroke_cap(&s).expect("cap");
    assert_eq!(cap.limit, StrokeLimit::CableForce);
    assert_eq!(cap.force_limit_mn, 5.4);
    // Independently of the bisection inside `equilibrium_displacement`: the spring force rises
    // through 5.4 mN at the cap, and the scene's 15 µm stroke (4.83 mN, scenes/default.toml)
    // lies inside it.
    let force = |a: f64| virtual_work_input_force(linkage, -a, k, Vector2::zeros(), HingeSet::Six).expect("force");
    assert!((force(cap.amplitude_um) - 5.4).abs() < 1e-6, "{}", force(cap.amplitude_um));
    assert!(force(cap.amplitude_um - 0.01) < 5.4 && force(cap.amplitude_um + 0.01) > 5.4);
    // The 15 µm force two other ways: the links' free bodies, and a central difference of the
    // hinge energy U(Δu) (F = −dU/du with no tip load, step 1e-4 µm: truncation ~1e-9 mN).
    let f15_free_body = free_body_input_force(linkage, -15.0, k, Vector2::zeros(), HingeSet::Six).expect("free body").input_force_mn;
    let du = 1e-4;
    let energy = |d: f64| prbm_energy_at(linkage, d, k, HingeSet::Six).expect("energy");
    let f15_energy = -(energy(-15.0 + du) - energy(-15.0 - du)) / (2.0 * du);
    println!("F(15 µm): virtual work {:.9} mN, free body {f15_free_body:.9} mN, −dU/du {f15_energy:.9} mN", force(15.0));
    assert!((force(15.0) - f15_free_body).abs() < FB_TOL_MN && (force(15.0) - f15_energy).abs() < FD_TOL_MN, "{} vs {f15_free_body} / {f15_energy}", force(15.0));
    // The header of scenes/default.toml prints it as 4.83 mN (rounded to 0.005).
    assert!((f15_free_body - 4.83).abs() < 0.005, "{f15_free_body}");
    assert!(cap.amplitude_um > 15.0 && cap.amplitude_um < 0.1 * cap.assembling_limit_um, "{cap:?}");

    // A stronger cable reaches further; one stronger than any pose in the range needs is
    // stopped by the assembling range instead, just inside it.
    let mut strong = s.clone();
    strong.stroke.force_limit_mn = 8.0;
    let further = stroke_cap(&strong).expect("cap");
    assert!(further.amplitude_um > cap.amplitude_um && further.limit == StrokeLimit::CableForce, "{further:?}");
    let reach = -linkage.range.du_min_um;
    let peak = (1..=2000).map(|i| force(reach * f64::from(i) / 2000.0 - 1e-6)).fold(f64::NEG_INFINITY, f64::max);
    strong.stroke.force_limit_mn = 2.0 * peak;
    let unbounded = stroke_cap(&strong).expect("cap");
    assert_eq!(unbounded.limit, StrokeLimit::Assembly);
    assert!(unbounded.amplitude_um < reach && reach - unbounded.amplitude_um <= 0.011, "{unbounded:?}");
    linkage.pose(-unbounded.amplitude_um).expect("the capped stroke assembles");
}

/// Measured: virtual work and free body agree to < 1e-9 mN at 4.833756693 mN, the energy's
/// central difference to 3e-9 mN; 1e-8 mN is far inside a missing hinge (a sixth of the force).
const FB_TOL_MN: f64 = 1e-8;
const FD_TOL_MN: f64 = 1e-8;

#[test]
fn the_default_grid_ends_at_the_cap_and_every_column_is_evaluated() {
    let s = scene("default.toml");
    let cap = stroke_cap(&s).expect("cap");
    let mut spec = SweepSpec::around(&s);
    assert_eq!(spec.amplitudes_um.len(), 8);
    assert_eq!(*spec.amplitudes_um.last().expect("some"), cap.amplitude_um);
    assert!(spec.amplitudes_um.windows(2).all(|w| w[0] < w[1]) && spec.amplitudes_um.iter().all(|&a| a <= cap.amplitude_um));
    // Two lumens keep the test quick; the full grid is what `clearance --sweep` runs.
    spec.diameters_um = vec![spec.diameters_um[0], spec.diameters_um[3]];
    spec.samples = 51;
    let report = sweep(&s, &spec).expect("sweep");
    assert!(report.rows.iter().all(|r| r.status == "ok"), "{:?}", report.rows.iter().find(|r| r.status != "ok"));
    // The nominal 1.9 mm lumen is safe up to the cable's reach.
    let nominal = &report.largest_safe[1];
    assert_eq!((nominal.amplitude_um, nominal.limit), (Some(cap.amplitude_um), Some(StrokeLimit::CableForce)), "{nominal:?}");
    let table = report.table();
    assert!(table.contains("cable force") && table.contains(&format!("stroke cap {:.3} µm", cap.amplitude_um)), "{table}");
    let csv = report.to_csv();
    assert!(csv.lines().next().expect("header").ends_with(",largest_safe_limit"));
    let json = serde_json::to_value(&report).expect("json");
    assert_eq!(json["largest_safe"][1]["limit"], "cable force");
    assert_eq!(json["stroke_cap"]["limit"], "cable force");

    // A stroke beyond the cap is a row with a status, not a clearance.
    let beyond = SweepSpec { amplitudes_um: vec![cap.amplitude_um + 1.0], diameters_um: vec![1900.0], offsets_x_um: vec![460.3], ..spec };
    let row = &sweep(&s, &beyond).expect("sweep").rows[0];
    assert!(row.status.contains("beyond the cable force limit") && row.min_margin_um.is_none() && !row.passed, "{row:?}");
}

#[test]
fn largest_safe_stroke_never_shrinks_with_the_cable_force_limit() {
    let s = scene("tight-concentric-stenosis.toml");
    let spec = SweepSpec { diameters_um: vec![800.0, 1000.0], offsets_x_um: vec![0.0], amplitudes_um: vec![5.0], samples: 101, required_margin_um: 60.0 };
    let mut previous = [0.0; 2];
    let mut limits = vec![];
    for force_mn in [2.0, 4.0, 5.4, 8.0, 12.0] {
        let mut strong = s.clone();
        strong.stroke.force_limit_mn = force_mn;
        let report = sweep(&strong, &spec).expect("sweep");
        for (i, l) in report.largest_safe.iter().enumerate() {
            let a = l.amplitude_um.expect("safe");
            assert!(a >= previous[i] - 0.02, "{force_mn} mN, lumen {i}: {a} < {}", previous[i]);
            assert!(a <= report.stroke_cap.amplitude_um);
            previous[i] = a;
        }
        limits.push(report.largest_safe[0].limit.expect("limit"));
    }
    // The 0.8 mm lumen: a weak cable binds first, a strong one lets the wall margin bind.
    assert_eq!(limits.first(), Some(&StrokeLimit::CableForce), "{limits:?}");
    assert_eq!(limits.last(), Some(&StrokeLimit::Clearance), "{limits:?}");
}

#[test]
fn bad_monte_carlo_requests_name_the_flag() {
    let s = scene("default.toml");
    let msg = |spec: ToleranceSpec| monte_carlo(&s, &spec).expect_err("rejected").to_string();
    let m = msg(ToleranceSpec { samples: 0, ..ToleranceSpec::default() });
    assert!(m.contains("--monte-carlo 0") && m.contains("at least 1"), "{m}");
    let m = msg(ToleranceSpec { link_length_tol_um: -0.5, ..ToleranceSpec::default() });
    assert!(m.contains("--length-tol -0.5") && m.contains("≥ 0 µm"), "{m}");
    let m = msg(ToleranceSpec { hinge_width_tol_um: f64::NAN, ..ToleranceSpec::default() });
    assert!(m.contains("--width-tol NaN") && m.contains("finite"), "{m}");
    for m in [m, msg(ToleranceSpec { clearance_samples: 1, ..ToleranceSpec::default() })] {
        assert!(!m.contains("ToleranceSpec") && !m.contains('{') && !m.contains('\n'), "{m}");
    }
}
