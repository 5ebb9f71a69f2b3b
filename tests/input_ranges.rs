//! The inputs issue 11 found accepted, crashing or hanging are refused at load, each with one
//! line naming the key and its admissible range, before any work starts.

use std::path::Path;

use microlancet::design::Design;
use microlancet::scene::Scene;

use crate::scene_support::edit_scene;

const SCENE: &str = include_str!("../scenes/default.toml");
const DESIGN: &str = include_str!("../scenes/paper-design.toml");

fn scene_error(from: &str, to: &str) -> String {
    let text = SCENE.replacen(from, to, 1);
    assert_ne!(text, SCENE, "`{from}` is in the default scene");
    Scene::from_toml_str(&text, Path::new("mutant.toml")).expect_err(to).to_string()
}

fn design_error(from: &str, to: &str) -> String {
    let text = DESIGN.replacen(from, to, 1);
    assert_ne!(text, DESIGN, "`{from}` is in the paper design");
    Design::from_toml_str(&text, Path::new("mutant-design.toml")).expect_err(to).to_string()
}

#[test]
fn scene_quantities_outside_their_plausible_ranges_are_refused_by_key() {
    let cases = [
        ("advance_per_stroke_um = 1.0", "advance_per_stroke_um = 1e308", "feed.advance_per_stroke_um", "0–1000 µm"),
        ("advance_per_stroke_um = 1.0", "advance_per_stroke_um = 1.0\npreload_ramp_ms = -2.0", "feed.preload_ramp_ms", "0–1000 ms"),
        ("cut_law = \"fracture-energy\"", "cut_law = \"fracture-energy\"\n\n[cutting.explicit]\nmax_tool_mach = 0.5", "cutting.explicit.max_tool_mach", "0.005–0.2 ("),
        ("advance_per_stroke_um = 1.0", "advance_per_stroke_um = 1.0\npreload_ramp_ms = 1e308", "feed.preload_ramp_ms", "0–1000 ms"),
        ("offset_y_um = 0.0", "offset_y_um = 1e308", "device.offset_y_um", "µm"),
        ("rotation_deg = 0.0", "rotation_deg = 1e308", "device.rotation_deg", "-360–360 deg"),
        ("diameter_um = 1900.0", "diameter_um = 1e308", "lumen.diameter_um", "100–30000 µm"),
        ("start_x_um = 0.0", "start_x_um = 1e308", "lumen.start_x_um", "µm"),
        ("frequency_Hz = 200.0", "frequency_Hz = 1e308", "stroke.frequency_Hz", "Hz"),
        ("media_thickness_um = 200.0", "media_thickness_um = 1e308", "wall.media_thickness_um", "10–3000 µm"),
        ("link_width_um = 20.0", "link_width_um = 1e100", "device.link_width_um", "1–200 µm"),
        ("pressure_mmHg = [80.0, 120.0]", "pressure_mmHg = [10.0, 120.0]", "lumen.pressure_mmHg", "20–300 mmHg"),
        ("pressure_mmHg = [80.0, 120.0]", "pressure_mmHg = [80.0, 400.0]", "lumen.pressure_mmHg", "20–300 mmHg"),
        ("heart_rate_bpm = 60.0", "heart_rate_bpm = 300.0", "lumen.heart_rate_bpm", "20–250 bpm"),
        ("heart_rate_bpm = 60.0", "heart_rate_bpm = 10.0", "lumen.heart_rate_bpm", "20–250 bpm"),
    ];
    for (from, to, key, range) in cases {
        let msg = scene_error(from, to);
        assert!(msg.contains(key) && msg.contains(range) && msg.contains("mutant.toml:"), "{to}: {msg}");
        assert!(!msg.contains("00000000000"), "{to}: the number is shown in exponent form: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
}

#[test]
fn a_pulsating_lumen_and_its_wall_are_refused_out_of_order_or_out_of_scale_by_key_and_line() {
    // (from, to, key, what the message names); the line is the key's in the mutant.
    let cases = [
        ("pressure_mmHg = [80.0, 120.0]", "pressure_mmHg = [130.0, 120.0]", "lumen.pressure_mmHg", "diastolic pressure 130 mmHg is above the systolic 120 mmHg"),
        ("pressure_mmHg = [80.0, 120.0]", "pressure_mmHg = [80.0]", "lumen.pressure_mmHg", "give [diastolic, systolic]"),
        ("heart_rate_bpm = 60.0", "heart_rate_bpm = 60.0\nreference_pressure_mmHg = 130.0", "lumen.reference_pressure_mmHg", "outside the cycle's 80–120 mmHg"),
        ("heart_rate_bpm = 60.0", "heart_rate_bpm = 60.0\ncardiac_phase = 1.0", "lumen.cardiac_phase", "outside [0, 1)"),
        // One element of the cutting mesh (h = 20 µm) is thicker than a 15 µm wall.
        (
            "media_thickness_um = 200.0",
            "media_thickness_um = 15.0",
            "wall.media_thickness_um",
            "thinner than one plaque element (cutting.mesh_um = 20 µm): the admissible range here is 20–3000 µm",
        ),
        // The lumen's radius is 950 µm.
        (
            "media_thickness_um = 200.0",
            "media_thickness_um = 960.0",
            "wall.media_thickness_um",
            "thicker than the lumen's smallest radius, 950 µm: the admissible range here is 10–950 µm",
        ),
    ];
    for (from, to, key, what) in cases {
        let mut text = SCENE.replacen(from, to, 1);
        if key == "wall.media_thickness_um" && what.contains("20 µm") {
            text = text.replacen("mesh_um = 1.0", "mesh_um = 20.0", 1);
        }
        assert_ne!(text, SCENE);
        let msg = Scene::from_toml_str(&text, Path::new("mutant.toml")).expect_err(to).to_string();
        let line = text.lines().position(|l| l.starts_with(key.rsplit('.').next().unwrap_or(key))).map(|i| i + 1).expect("the key is in the mutant");
        assert!(msg.starts_with(&format!("mutant.toml:{line}: key `{key}`:")) && msg.contains(what), "{to}: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
    // Without pressures the wall is static, and the keys that only a pulsating lumen reads are refused.
    let static_text = SCENE.replacen("pressure_mmHg = [80.0, 120.0]\nheart_rate_bpm = 60.0\n", "cardiac_phase = 0.5\n", 1);
    let msg = Scene::from_toml_str(&static_text, Path::new("mutant.toml")).expect_err("phase of a static wall").to_string();
    assert!(msg.contains("lumen.cardiac_phase") && msg.contains("static") && msg.contains("pressure_mmHg = [80.0, 120.0]"), "{msg}");
    // A heart rate alone turns the pulsation on at the default 80/120 mmHg.
    let rate_only = Scene::from_toml_str(&SCENE.replacen("pressure_mmHg = [80.0, 120.0]\n", "", 1), Path::new("rate.toml")).expect("valid");
    let p = rate_only.pulsation.expect("pulsates");
    assert_eq!((p.diastolic_mmhg, p.systolic_mmhg, p.reference_pressure_mmhg), (80.0, 120.0, 80.0));
}

#[test]
fn counts_are_bounded_so_that_no_input_runs_for_years() {
    let msg = scene_error("strokes = 5", "strokes = 4294967295");
    assert!(msg.contains("stroke.strokes") && msg.contains("1–1000"), "{msg}");
    let msg = scene_error("min_margin_um = 20.0", "min_margin_um = 20.0\nsamples = 4294967295");
    assert!(msg.contains("clearance.samples") && msg.contains("2–100000"), "{msg}");
    let msg = scene_error("steps_per_stroke = 2000", "steps_per_stroke = 4000000000");
    assert!(msg.contains("sim.steps_per_stroke"), "{msg}");
    // 1000 strokes × 100 000 steps is 1e8 steps, over the 5e7 a run may take.
    let text = SCENE.replacen("strokes = 5", "strokes = 1000", 1).replacen("steps_per_stroke = 2000", "steps_per_stroke = 100000", 1);
    let msg = Scene::from_toml_str(&text, Path::new("mutant.toml")).expect_err("1e8 steps").to_string();
    assert!(msg.contains("sim.steps_per_stroke") && msg.contains("at most 50000 steps per stroke"), "{msg}");
}

#[test]
fn an_unknown_table_is_named_as_itself() {
    let msg = scene_error("[wall]", "[foo]");
    assert!(msg.contains("key `foo`:"), "{msg}");
}

#[test]
fn design_quantities_outside_their_ranges_are_refused_by_key() {
    let msg = design_error("k_Nm_per_rad = 5.65e-7", "k_Nm_per_rad = 1e300");
    assert!(msg.contains("hinges.k_Nm_per_rad") && msg.contains("1e-12–0.001 N·m/rad"), "{msg}");
    let msg = design_error("a_um = 256.5", "a_um = 1e308");
    assert!(msg.contains("geometry.a_um") && msg.contains("1–20000 µm"), "{msg}");
    // k = E t w³ / (12 L) with E = 165.7 GPa, t = 30 µm, w = 5 µm: L = w at k = 1.036e-5 N·m/rad.
    let limit = 165_700.0e6 * 30e-6 * 5e-6_f64.powi(3) / (12.0 * 5e-6);
    assert!((limit - 1.0356e-5).abs() < 1e-8, "{limit}");
    let msg = design_error("k_Nm_per_rad = 5.65e-7", &format!("k_Nm_per_rad = {:e}", 1.01 * limit));
    assert!(msg.contains("hinges.k_Nm_per_rad") && msg.contains("shorter than it is wide"), "{msg}");
    assert!(Design::from_toml_str(&DESIGN.replacen("k_Nm_per_rad = 5.65e-7", &format!("k_Nm_per_rad = {:e}", 0.99 * limit), 1), Path::new("ok.toml")).is_ok());
}

/// The first number after `after` in `msg`.
fn number_after(msg: &str, after: &str) -> f64 {
    let rest = &msg[msg.find(after).unwrap_or_else(|| panic!("`{after}` in {msg}")) + after.len()..];
    let num: String = rest.trim_start().chars().take_while(|c| c.is_ascii_digit() || *c == '.' || *c == 'e' || *c == '-').collect();
    num.parse().unwrap_or_else(|_| panic!("a number after `{after}` in {msg}"))
}

fn edited_scene(edits: &[(&str, String)]) -> Result<Scene, String> {
    Scene::from_toml_str(&edit_scene(SCENE, edits), Path::new("mutant.toml")).map_err(|e| e.to_string())
}

/// The seed's first mode (30.44 kHz, `microlancet verify`; README) over the 12 steps a period
/// the multibody was verified with at its coarse end: the longest step, µs.
const SEED_DT_MAX_US: f64 = 1e6 / 30_440.0 / 12.0;

#[test]
fn steps_per_stroke_outside_the_verified_step_box_is_refused_at_load_with_the_range_that_fits() {
    // 200 Hz: a 5000 µs stroke needs ⌈5000 / 2.7376⌉ = 1827 steps at least.
    let msg = edited_scene(&[("steps_per_stroke =", "steps_per_stroke = 100".into())]).expect_err("50 µs steps");
    let line = edit_scene(SCENE, &[("steps_per_stroke =", "steps_per_stroke = 100".into())]).lines().position(|l| l.starts_with("steps_per_stroke")).unwrap() + 1;
    assert!(msg.starts_with(&format!("mutant.toml:{line}: key `sim.steps_per_stroke`")), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert_eq!(msg.matches("mutant.toml").count(), 1, "the file is named once: {msg}");
    let fewest = number_after(&msg, "give steps_per_stroke between");
    let expected = (5000.0 / SEED_DT_MAX_US).ceil();
    // The README's 30.44 kHz is rounded to 4 digits: ±1 step of 1827.
    assert!((fewest - expected).abs() <= 1.0, "{fewest} vs {expected}: {msg}");
    // The range shown is the range admitted: its lower end loads, one step fewer does not.
    assert!(edited_scene(&[("steps_per_stroke =", format!("steps_per_stroke = {fewest}"))]).is_ok());
    let below = edited_scene(&[("steps_per_stroke =", format!("steps_per_stroke = {}", fewest - 1.0))]).expect_err("one step too few");
    assert!(below.contains("sim.steps_per_stroke"), "{below}");
}

#[test]
fn a_stroke_too_slow_for_any_admitted_step_count_is_refused_on_its_frequency_and_the_slowest_that_fits_runs() {
    let msg = edited_scene(&[("frequency_Hz =", "frequency_Hz = 0.01".into())]).expect_err("0.01 Hz");
    assert!(msg.contains("key `stroke.frequency_Hz`") && msg.contains("mutant.toml:"), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    // At most 1e7 steps a stroke (5 strokes: the run's 5e7 allow as many) of at most 2.7376 µs:
    // 27.4 s, 0.0365 Hz.
    let f_min = number_after(&msg, "give frequency_Hz ≥");
    let expected = 1.0 / (1e7 * SEED_DT_MAX_US * 1e-6);
    // Shown rounded up to 3 digits (+0.3 % at most) from a first mode the README gives to 4.
    assert!((f_min / expected - 1.0).abs() < 6e-3, "{f_min} vs {expected}: {msg}");
    // At that frequency the default 2000 steps are too few, and the message gives the count that runs.
    let edits = |steps: String| vec![("frequency_Hz =", format!("frequency_Hz = {f_min}")), ("steps_per_stroke =", steps)];
    let msg = edited_scene(&edits("steps_per_stroke = 2000".into())).expect_err("2000 steps of a 27 s stroke");
    let fewest = number_after(&msg, "give steps_per_stroke between");
    assert!(fewest <= 1e7, "{msg}");
    assert!(edited_scene(&edits(format!("steps_per_stroke = {fewest}"))).is_ok(), "{fewest} steps at {f_min} Hz");
}

#[test]
fn a_step_of_1e_minus_300_s_is_refused_in_one_short_line_with_exponent_numbers() {
    let msg = edited_scene(&[("steps_per_stroke =", "dt_s = 1e-300".into())]).expect_err("1e-300 s");
    assert!(msg.contains("key `sim.dt_s`") && msg.contains("1e-300"), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    // Was 763 characters of 300-digit numbers.
    assert!(msg.chars().count() < 200, "{} chars: {msg}", msg.chars().count());
    assert!(!msg.contains("0000000"), "{msg}");
}

#[test]
fn a_design_whose_loop_cannot_close_names_the_link_the_user_shortened() {
    // g = 10 µm: A0 (287.2, 0) and B (0, 192.5) lie 345.75 µm apart, beyond d + g = 132.2 µm.
    let msg = design_error("g_um = 339.6", "g_um = 10");
    let line = DESIGN.lines().position(|l| l.starts_with("g_um")).unwrap() + 1;
    assert!(msg.starts_with(&format!("mutant-design.toml:{line}: key `geometry.g_um`")), "{msg}");
    assert!(msg.contains("loop I") && msg.contains("u0 = 192.5") && msg.contains("345.75") && msg.contains("122.20") && msg.contains("10.00"), "{msg}");
    assert!(!msg.contains("flexures"), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    // A link made too long is itself to blame: g = 700 µm > d + |A0B| = 467.95 µm.
    let msg = design_error("g_um = 339.6", "g_um = 700.0");
    assert!(msg.contains("key `geometry.g_um`") && msg.contains("AA0 is longer than BA + |A0B|"), "{msg}");
    // A slider moved too far (u0 = 900 µm: |A0B| = 944.7 µm) is u0's fault: u0 = 0 would close it.
    let msg = design_error("u0_um = 192.5", "u0_um = 900.0");
    assert!(msg.contains("key `geometry.u0_um`") && msg.contains("944.71"), "{msg}");
}

const CLEAR_VESSEL: &str = include_str!("../scenes/clear-vessel.toml");

/// One plaque-free stroke of the clear vessel (2000 steps, under a second) pulled `amplitude_um`
/// with a cable limit of `limit_mn`.
fn clear_stroke(amplitude_um: f64, limit_mn: f64) -> microlancet::cutting::SimulationSummary {
    let text = edit_scene(CLEAR_VESSEL, &[("amplitude_um =", format!("amplitude_um = {amplitude_um}\nforce_limit_mN = {limit_mn}")), ("strokes =", "strokes = 1".into())]);
    let scene = Scene::from_toml_str(&text, Path::new("near-limit.toml")).expect("loads");
    microlancet::cutting::simulate(&scene, &mut microlancet::cutting::NoObserver, &mut Vec::new()).expect("runs")
}

#[test]
fn a_stroke_that_stops_short_of_its_amplitude_says_why_and_fails_the_equilibrium_check() {
    use microlancet::cutting::summary::{StopReason, EQUILIBRIUM_RESIDUAL_TOLERANCE};
    use microlancet::kinematics::Linkage;
    // The seed assembles down to Δu = −204.66 µm (loop II's dead centre): a 204 µm stroke ends
    // 0.66 µm from it, where the springs need 82 mN, under the 100 mN limit.
    let reach = -Linkage::paper().range.du_min_um;
    assert!((reach - 204.66).abs() < 0.01 && 204.0 < reach, "{reach}");
    let near = clear_stroke(204.0, 100.0);
    let s = &near.per_stroke[0];
    // Measured: stopped 2.40 µm short (1.2 %), RMS residual 4.7e-2, peak 21.5 %.
    assert!(!s.force_limited && s.du_reached_um > -204.0 + 2.04, "{s:?}");
    assert_eq!(s.stopped_short_reason, Some(StopReason::LoopSingularity), "{s:?}");
    assert!((s.shortfall_um - (204.0 + s.du_reached_um)).abs() < 1e-9, "{s:?}");
    assert!(s.equilibrium_residual_rel > EQUILIBRIUM_RESIDUAL_TOLERANCE && !near.checks.equilibrium_passed && !near.checks.passed(), "{:?}", near.checks);
    let table = near.table();
    assert!(table.contains("warning: stroke 0 stopped") && table.contains("dead centre") && table.contains("FAIL"), "{table}");
    // The same stroke under a 50 mN cable stops at the limit, and says so.
    let limited = clear_stroke(204.0, 50.0);
    assert_eq!(limited.per_stroke[0].stopped_short_reason, Some(StopReason::ForceLimit), "{:?}", limited.per_stroke[0]);
    // The clear vessel's own 17 µm stroke gets there (measured 0.001 µm short, RMS 4.8e-4).
    let fine = clear_stroke(17.0, 5.4);
    assert_eq!(fine.per_stroke[0].stopped_short_reason, None, "{:?}", fine.per_stroke[0]);
    assert!(fine.checks.equilibrium_passed, "{:?}", fine.per_stroke[0]);
}

/// `[cutting] solver` names one of the two tissue solvers; the explicit solver's own setting lives
/// in `[cutting.explicit]`, is refused in `[cutting]` (where it used to be) with the table to move
/// it to, and is refused under the quasi-static solver, which has no substeps to set.
#[test]
fn the_tissue_solver_and_its_own_keys_are_checked_by_table() {
    let law = "cut_law = \"fracture-energy\"";
    let msg = scene_error(law, &format!("{law}\nsolver = \"implicit\""));
    assert!(msg.contains("mutant.toml:") && msg.contains("cutting.solver") && msg.contains("explicit or quasi-static"), "{msg}");
    let msg = scene_error(law, &format!("{law}\nmax_tool_mach = 0.05"));
    assert!(msg.contains("cutting.max_tool_mach") && msg.contains("[cutting.explicit]"), "{msg}");
    let msg = scene_error(law, &format!("{law}\nsolver = \"quasi-static\"\n\n[cutting.explicit]\nmax_tool_mach = 0.05"));
    assert!(msg.contains("cutting.explicit.max_tool_mach") && msg.contains("quasi-static") && msg.contains("remove it"), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    for solver in ["explicit", "quasi-static"] {
        let text = SCENE.replacen(law, &format!("{law}\nsolver = \"{solver}\""), 1);
        let scene = Scene::from_toml_str(&text, Path::new("ok.toml")).unwrap_or_else(|e| panic!("{solver}: {e}"));
        assert_eq!(scene.cutting.solver.name(), solver);
    }
    let text = SCENE.replacen(law, &format!("{law}\n\n[cutting.explicit]\nmax_tool_mach = 0.025"), 1);
    assert_eq!(Scene::from_toml_str(&text, Path::new("ok.toml")).expect("explicit keys under the explicit solver").cutting.max_tool_mach, 0.025);
}
