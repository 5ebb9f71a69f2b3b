//! The inputs issue 11 found accepted, crashing or hanging are refused at load, each with one
//! line naming the key and its admissible range, before any work starts.

use std::path::Path;

use microlancet::design::Design;
use microlancet::scene::Scene;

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
        ("cut_law = \"fracture-energy\"", "cut_law = \"fracture-energy\"\nmax_tool_mach = 0.5", "cutting.max_tool_mach", "0.005–0.2 ("),
        ("advance_per_stroke_um = 1.0", "advance_per_stroke_um = 1.0\npreload_ramp_ms = 1e308", "feed.preload_ramp_ms", "0–1000 ms"),
        ("offset_y_um = 0.0", "offset_y_um = 1e308", "device.offset_y_um", "µm"),
        ("rotation_deg = 0.0", "rotation_deg = 1e308", "device.rotation_deg", "-360–360 deg"),
        ("diameter_um = 1900.0", "diameter_um = 1e308", "lumen.diameter_um", "100–30000 µm"),
        ("start_x_um = 0.0", "start_x_um = 1e308", "lumen.start_x_um", "µm"),
        ("frequency_Hz = 200.0", "frequency_Hz = 1e308", "stroke.frequency_Hz", "Hz"),
        ("media_thickness_um = 200.0", "media_thickness_um = 1e308", "wall.media_thickness_um", "10–3000 µm"),
        ("link_width_um = 20.0", "link_width_um = 1e100", "device.link_width_um", "1–200 µm"),
    ];
    for (from, to, key, range) in cases {
        let msg = scene_error(from, to);
        assert!(msg.contains(key) && msg.contains(range) && msg.contains("mutant.toml:"), "{to}: {msg}");
        assert!(!msg.contains("00000000000"), "{to}: the number is shown in exponent form: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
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
