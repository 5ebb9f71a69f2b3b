//! One exit-code policy for every command: 0 ran and every check passed, 1 ran and a check
//! failed (named on stderr or in the table, every output asked for still written: `simulate`'s
//! clearance, wall pressure and wall cut, `verify`'s tolerances), 2 bad input with a one-line
//! message and nothing written; a tissue divergence is exit 2 with one line naming the material,
//! the time, the stretch, the Mach and the scene key to change.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

use crate::scene_support::{edit_scene, shortened};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_microlancet")).args(args).output().expect("runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microlancet-exit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `scenes/NAME` with `from` replaced by `to`, written to `dir`.
fn mutant(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)).expect("bundled");
    let edited = text.replacen(from, to, 1);
    assert_ne!(edited, text, "`{from}` is in {name}");
    let path = dir.join(name);
    std::fs::write(&path, edited).expect("writes");
    path
}

fn code(out: &Output) -> Option<i32> {
    out.status.code()
}

fn assert_bad_input(out: &Output, what: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(code(out), Some(2), "{what}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: one line: {err}");
}

#[test]
fn analyze_and_verify_exit_0_on_the_paper_design_and_2_on_a_bad_one() {
    assert_eq!(code(&run(&["analyze", "--steps", "5"])), Some(0));
    assert_eq!(code(&run(&["verify"])), Some(0), "the Rapier multibody meets its tolerances");
    let dir = scratch("design");
    let bad = mutant(&dir, "paper-design.toml", "a_um = 256.5", "a_um = -1.0");
    for cmd in ["analyze", "verify"] {
        let out = run(&[cmd, "--design", bad.to_str().expect("utf-8")]);
        assert_bad_input(&out, cmd);
    }
}

#[test]
fn clearance_exits_1_when_the_required_margin_is_missed() {
    assert_eq!(code(&run(&["clearance"])), Some(0), "the default scene keeps its 20 µm margin");
    let dir = scratch("clearance");
    let tight = mutant(&dir, "default.toml", "min_margin_um = 20.0", "min_margin_um = 2000.0");
    let out = run(&["clearance", tight.to_str().expect("utf-8")]);
    assert_eq!(code(&out), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let bad = mutant(&dir, "default.toml", "diameter_um = 1900.0", "diameter_um = 1e308");
    assert_bad_input(&run(&["clearance", bad.to_str().expect("utf-8")]), "clearance");
}

#[test]
fn simulate_exits_1_when_its_clearance_check_fails_and_2_writing_nothing_on_bad_input() {
    let dir = scratch("simulate");
    // The clear vessel, one stroke, against a margin the lumen cannot give.
    let one = mutant(&dir, "clear-vessel.toml", "strokes = 3", "strokes = 1");
    let text = std::fs::read_to_string(&one).expect("reads").replacen("min_margin_um = 20.0", "min_margin_um = 2000.0", 1);
    std::fs::write(&one, text).expect("writes");
    let csv = dir.join("steps.csv");
    let out = run(&["simulate", one.to_str().expect("utf-8"), "--no-record", "--format", "json", "--csv", csv.to_str().expect("utf-8")]);
    assert_eq!(code(&out), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(csv.is_file(), "a run whose check failed still writes its outputs");
    let checks = &json(&out)["checks"];
    assert!(checks["clearance_passed"] == false && checks["wall_pressure_passed"] == true && checks["wall_not_cut"] == true, "{checks}");
    assert_eq!(stderr_line(&out), "check failed: the device came closer to the healthy wall than the required clearance");
    let bad = mutant(&dir, "default.toml", "strokes = 5", "strokes = 0");
    let bad_csv = dir.join("bad.csv");
    let out = run(&["simulate", bad.to_str().expect("utf-8"), "--record", dir.join("bad.rrd").to_str().expect("utf-8"), "--csv", bad_csv.to_str().expect("utf-8")]);
    assert_bad_input(&out, "simulate");
    let written: Vec<_> = std::fs::read_dir(&dir).expect("lists").flatten().map(|e| e.file_name().to_string_lossy().into_owned()).filter(|n| n.starts_with("bad.")).collect();
    assert!(written.is_empty(), "bad input wrote {written:?}");
}

fn json(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

/// The one line a run prints on stderr.
fn stderr_line(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).trim_end().to_string();
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    err
}

/// The bundled scene `name` with `edits` (see [`edit_scene`]), written to `dir`.
fn edited(dir: &Path, name: &str, edits: &[(&str, String)]) -> PathBuf {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)).expect("bundled");
    let path = dir.join(name);
    std::fs::write(&path, edit_scene(&text, edits)).expect("writes");
    path
}

/// One stroke of 400 steps of the scenes' 2.5 µs on a 4 µm plaque mesh: the checks below flip by
/// factors, not by the resolution, at a quarter of the 2 µm mesh's cost (about 1 s each here).
fn cheap(more: &[(&'static str, String)]) -> Vec<(&'static str, String)> {
    let mut edits = shortened(1, 400);
    edits.push(("mesh_um =", "mesh_um = 4.0".into()));
    edits.extend_from_slice(more);
    edits
}

#[test]
fn simulate_exits_1_when_the_wall_pressure_exceeds_its_strength_and_still_writes_its_outputs() {
    let dir = scratch("wall-pressure");
    let summary = dir.join("summary.json");
    // The fibrous cap, which the tip cannot cut, pressed by 0.1 mN through a 1 N/m spring that
    // hardly relaxes: the wall under its 200 µm feels the whole preload. The loader's Flamant
    // estimate of that, 2P'/(πT) with P' = 0.1 mN / 30 µm, is 10.6 kPa, so it accepts a strength of
    // 15 kPa; the quasi-static tissue under the stroke's loads reads 26.7 kPa (20.6 at h = 2 µm).
    let flamant_kpa = 2.0 * (100.0 / 30.0) / (std::f64::consts::PI * 200.0) * 1e3;
    assert!(flamant_kpa < 15.0);
    let scene = edited(
        &dir,
        "fibrous-cap.toml",
        &cheap(&[
            ("apposition_stiffness_N_per_m =", "apposition_stiffness_N_per_m = 1.0".into()),
            ("material = \"media\"", "material = \"media\"\nstrength_kPa = 15.0".into()),
            ("[output]", format!("[output]\nsummary = {:?}", summary.to_str().expect("utf-8"))),
        ]),
    );
    let (csv, rrd) = (dir.join("steps.csv"), dir.join("run.rrd"));
    let out = run(&["simulate", scene.to_str().expect("utf-8"), "--format", "json", "--csv", csv.to_str().expect("utf-8"), "--record", rrd.to_str().expect("utf-8")]);
    assert_eq!(code(&out), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(stderr_line(&out), "check failed: the pressure on the healthy wall under a deposit exceeded its strength");
    let v = json(&out);
    let checks = &v["checks"];
    assert!(checks["wall_pressure_passed"] == false && checks["clearance_passed"] == true && checks["wall_not_cut"] == true, "{checks}");
    let (peak, strength) = (v["wall_pressure_peak_kPa"].as_f64().expect("peak"), v["wall_strength_kPa"].as_f64().expect("strength"));
    println!("wall pressure {peak:.2} kPa against {strength} kPa (loader's estimate {flamant_kpa:.2} kPa)");
    assert!(strength == 15.0 && peak > strength, "{peak} vs {strength}");
    // The run ran: every output it was asked for is there, the summary the same as stdout.
    assert!(csv.is_file() && rrd.is_file(), "outputs of a failed check");
    let written: Value = serde_json::from_str(&std::fs::read_to_string(&summary).expect("summary written")).expect("json");
    assert_eq!(written, v);
}

#[test]
fn simulate_exits_1_when_a_cut_reaches_the_healthy_wall() {
    let dir = scratch("wall-cut");
    // A 20 µm lipid layer whose surface stays where the default's is (x = 750 µm): the lumen
    // narrows from y = 450 µm (the deposit starts at 500) so that its wall lies 20 µm beyond the
    // surface. Pressed through a soft 3 N/m spring the tip push-cuts; the cut stops where the plaque
    // left is the thinnest meshable, max(2h, rows × h/2) = 10 µm here, and is flagged. The required
    // clearance is lowered to 1 µm so that only this check fails (the tip ends 4.1 µm from the wall).
    let thickness_um = 20.0;
    let d = 2.0 * (750.0 + thickness_um);
    let scene = edited(
        &dir,
        "default.toml",
        &cheap(&[
            ("shape =", format!("shape = \"polyline\"\npoints_um = [[0.0, -1000.0], [0.0, 400.0], [0.0, 450.0], [0.0, 2000.0]]\ndiameters_um = [1900.0, 1900.0, {d:?}, {d:?}]")),
            ("start_x_um =", String::new()),
            ("start_y_um =", String::new()),
            ("length_um =", String::new()),
            ("diameter_um =", String::new()),
            ("profile_um =", format!("profile_um = [[1500.0, 0.0], [1600.0, {thickness_um:?}], [1950.0, {thickness_um:?}], [2050.0, 0.0]]")),
            ("apposition_stiffness_N_per_m =", "apposition_stiffness_N_per_m = 3.0".into()),
            ("min_margin_um =", "min_margin_um = 1.0".into()),
        ]),
    );
    let csv = dir.join("steps.csv");
    let out = run(&["simulate", scene.to_str().expect("utf-8"), "--no-record", "--format", "json", "--csv", csv.to_str().expect("utf-8")]);
    assert_eq!(code(&out), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(stderr_line(&out), "check failed: a cut reached the healthy wall layer under a deposit");
    let v = json(&out);
    let checks = &v["checks"];
    assert!(checks["wall_not_cut"] == false && checks["clearance_passed"] == true && checks["wall_pressure_passed"] == true, "{checks}");
    let depth = v["depth_of_cut_um"].as_f64().expect("depth");
    println!("depth of cut {depth} µm of {thickness_um} µm; clearance {} µm", v["min_wall_clearance_um"]);
    assert!(depth >= 0.5 * thickness_um - 1e-9 && depth < thickness_um, "{depth}");
    assert!(csv.is_file(), "a run whose check failed still writes its outputs");
}

/// The paper design with every length of its linkage (and u0) multiplied by `scale`; the hinge
/// k and the beams unchanged.
fn scaled_design(scale: f64) -> String {
    let keys = ["a_um", "b_um", "c_um", "d_um", "e_um", "g_um", "h_a_um", "h_b_um", "u0_um"];
    let mut n = 0;
    let text: Vec<String> = microlancet::design::PAPER_DESIGN_TOML
        .lines()
        .map(|l| match l.split_once(" = ") {
            Some((k, v)) if keys.contains(&k) => {
                n += 1;
                format!("{k} = {:?}", scale * v.parse::<f64>().expect("a length"))
            }
            _ => l.to_string(),
        })
        .collect();
    assert_eq!(n, keys.len(), "every length of [geometry] scaled");
    text.join("\n") + "\n"
}

#[test]
fn verify_exits_1_when_the_rapier_model_misses_a_tolerance() {
    // `verify` takes no tolerance from its input (no flag, no design or scene key: they are
    // `sim::Tolerances::default()`), so the route to exit 1 is a design whose Rapier model misses
    // one. Twice the seed's size at the same k, the 20 µm stroke in the same 4 ms is 1.67 % off the
    // virtual-work force (the estimated inertial part is 0.04 %) against the 0.5 % tolerance, while
    // tip, loop, hinge angles and the force-driven run stay within theirs (1.8 s here).
    let dir = scratch("verify");
    let design = dir.join("double.toml");
    std::fs::write(&design, scaled_design(2.0)).expect("writes");
    let out = run(&["verify", "--design", design.to_str().expect("utf-8")]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert_eq!(code(&out), Some(1), "{table}{}", String::from_utf8_lossy(&out.stderr));
    let verdict = |what: &str| table.lines().find(|l| l.starts_with(what)).unwrap_or_else(|| panic!("no `{what}` line: {table}")).trim_end().to_string();
    assert!(verdict("max force error").ends_with("FAIL"), "{table}");
    for ok in ["max tip error", "max loop residual", "max hinge error", "force-driven"] {
        assert!(verdict(ok).ends_with("ok"), "{ok}: {table}");
    }
    assert_eq!(table.trim_end().lines().last(), Some("FAILED"));
    // stderr names the check that missed, in one line, and only that one.
    let err = String::from_utf8_lossy(&out.stderr);
    let line = err.lines().find(|l| l.starts_with("verification failed:")).unwrap_or_else(|| panic!("no verdict on stderr: {err}"));
    assert!(line.contains("stroke input force error") && !line.contains("tip error") && !line.contains(';'), "{line}");
    // The same run in JSON names the number that missed.
    let out = run(&["verify", "--design", design.to_str().expect("utf-8"), "--format", "json"]);
    assert_eq!(code(&out), Some(1));
    let v = json(&out);
    let (err, tol) = (v["max_force_error_rel"].as_f64().expect("error"), v["tolerances"]["force_rel"].as_f64().expect("tolerance"));
    println!("max force error {err:.4} against {tol}");
    assert!(v["passed"] == false && err > 2.0 * tol, "{err} vs {tol}");
}

#[test]
fn a_tissue_divergence_is_one_line_naming_the_material_the_time_and_the_key_to_change() {
    // The calcified nodule needs 8000 steps per stroke: at 2000 its stiff contact rings the light
    // tip up (the tissue's loads reach the lancet one Rapier step late) and the solid diverges
    // about 120 steps in (305 µs here; about 4 s), whatever the mesh.
    let dir = scratch("divergence");
    let csv = dir.join("steps.csv");
    let scene = edited(&dir, "calcified-nodule.toml", &[("strokes =", "strokes = 1".into()), ("steps_per_stroke =", "steps_per_stroke = 2000".into())]);
    let out = run(&["simulate", scene.to_str().expect("utf-8"), "--no-record", "--format", "json", "--csv", csv.to_str().expect("utf-8")]);
    let err = String::from_utf8_lossy(&out.stderr).trim_end().to_string();
    println!("{err}");
    assert_bad_input(&out, "the nodule at 2000 steps");
    assert!(out.stdout.is_empty() && !csv.exists(), "a diverged run writes nothing");
    // The material, the time (within the stroke's 5 ms), the largest stretch and the tip's Mach.
    assert!(err.contains("calcified") && err.contains("largest stretch") && err.contains("Mach"), "{err}");
    let t_us: f64 = err.split("diverged at t = ").nth(1).and_then(|r| r.split(" µs").next()).and_then(|n| n.parse().ok()).unwrap_or_else(|| panic!("no time: {err}"));
    assert!(t_us > 0.0 && t_us < 5000.0, "{t_us}");
    // No number of a diverged state spelt out in full.
    let longest = err.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
    assert!(longest <= 8, "a {longest}-digit number: {err}");
    // The key to change, whose example the loader accepts (the bundled scene runs at 8000).
    assert!(err.contains("`sim.steps_per_stroke` (now 2000, e.g. 8000)"), "{err}");
    let text = std::fs::read_to_string(&scene).expect("reads").replace("steps_per_stroke = 2000", "steps_per_stroke = 8000");
    microlancet::scene::Scene::from_toml_str(&text, &scene).expect("the suggested change loads");
}
