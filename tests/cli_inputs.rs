//! A stroke that stops short of its amplitude says why in the JSON, and a run whose equilibrium
//! residual exceeds its tolerance exits 1 (0 ran and every check passed; 2 bad input).

use std::process::Command;

use crate::scene_support::edit_scene;

#[test]
fn a_stroke_stopped_near_the_dead_centre_exits_1_with_its_reason_in_the_json() {
    let dir = std::env::temp_dir().join(format!("microlancet-cli-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    // One plaque-free 204 µm stroke, 0.66 µm from loop II's dead centre (under a second).
    let text =
        edit_scene(include_str!("../scenes/clear-vessel.toml"), &[("amplitude_um =", "amplitude_um = 204.0\nforce_limit_mN = 100.0".into()), ("strokes =", "strokes = 1".into())]);
    let path = dir.join("near-limit.toml");
    std::fs::write(&path, text).expect("writes");
    let out = Command::new(env!("CARGO_BIN_EXE_microlancet")).current_dir(&dir).args(["simulate", "--format", "json"]).arg(&path).output().expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("equilibrium residual"), "{stderr}");
    assert!(stdout.contains("\"stopped_short_reason\": \"loop_singularity\"") && stdout.contains("\"shortfall_um\""), "{stdout}");
    assert!(stdout.contains("\"equilibrium_passed\": false"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// kPa per mmHg (101.325 kPa / 760 mmHg).
const KPA_PER_MMHG: f64 = 0.133_322_368_421;

fn microlancet(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_microlancet")).current_dir(dir).args(args).output().expect("runs")
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("microlancet-cli-inputs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn clearance_json_names_the_worst_phase_and_the_wall_of_the_pulsating_default_scene() {
    let dir = scratch("pulsation");
    let out = microlancet(&dir, &["clearance", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let p = &v["pulsation"];
    // Lamé, plane strain, one layer: Δr = (1 + ν) Δp a ((1 − 2ν) a² + b²) / (E (b² − a²)) with
    // a = 950 µm, b = 1150 µm, E = 1 MPa, ν = 0.45, Δp = 40 mmHg: 24.710 µm.
    let (a, b, dp) = (950.0_f64, 1150.0_f64, 40.0 * KPA_PER_MMHG * 1e-3);
    let dr = 1.45 * dp * a * (0.1 * a * a + b * b) / (b * b - a * a);
    let num = |key: &str| p[key].as_f64().unwrap_or_else(|| panic!("pulsation.{key}: {p}"));
    assert!((num("diastolic_diameter_um") - 1900.0).abs() < 1e-9 && (num("systolic_diameter_um") - (1900.0 + 2.0 * dr)).abs() < 1e-6, "{p}");
    assert_eq!(p["worst_phase"], "diastole");
    assert_eq!(p["min_margin_um"], v["min_margin_um"], "the report's margin is the worst phase's");
    assert_eq!((num("E_MPa"), num("poisson_ratio"), num("thickness_um")), (1.0, 0.45, 200.0));
    assert_eq!(p["pressure_mmHg"], serde_json::json!([80.0, 120.0]));
    assert_eq!((num("heart_rate_bpm"), num("reference_pressure_mmHg")), (60.0, 80.0));
    // A scene without pressures keeps the static wall and says so.
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/clear-vessel.toml");
    let out = microlancet(&dir, &["clearance", scene.to_str().expect("utf-8"), "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["pulsation"]["model"], "static", "{v}");
    assert!(v["pulsation"]["note"].as_str().is_some_and(|n| n.contains("static wall")) && v["pulsation"].get("worst_phase").is_none(), "{v}");
    let table = String::from_utf8_lossy(&microlancet(&dir, &["clearance", scene.to_str().expect("utf-8")]).stdout).into_owned();
    assert!(table.contains("lumen wall: static wall"), "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_pulsation_and_wall_inputs_exit_2_with_one_line_naming_file_line_key_and_range_writing_nothing() {
    let dir = scratch("bad-pulsation");
    let scene = microlancet::scene::DEFAULT_SCENE_TOML;
    let cases: [(&str, &str, &str, &str); 6] = [
        ("pressure_mmHg = [80.0, 120.0]", "pressure_mmHg = [125.0, 120.0]", "lumen.pressure_mmHg", "20–300 mmHg"),
        ("pressure_mmHg = [80.0, 120.0]", "pressure_mmHg = [80.0, 310.0]", "lumen.pressure_mmHg", "20–300 mmHg"),
        ("heart_rate_bpm = 60.0", "heart_rate_bpm = 19.0", "lumen.heart_rate_bpm", "20–250 bpm"),
        ("heart_rate_bpm = 60.0", "heart_rate_bpm = 251.0", "lumen.heart_rate_bpm", "20–250 bpm"),
        ("media_thickness_um = 200.0", "media_thickness_um = 12.0", "wall.media_thickness_um", "20–3000 µm"),
        ("media_thickness_um = 200.0", "media_thickness_um = 951.0", "wall.media_thickness_um", "10–950 µm"),
    ];
    for (i, (from, to, key, range)) in cases.into_iter().enumerate() {
        let mut text = scene.replacen(from, to, 1);
        if to == "media_thickness_um = 12.0" {
            text = text.replacen("mesh_um = 1.0", "mesh_um = 20.0", 1);
        }
        assert_ne!(text, scene);
        let path = dir.join(format!("bad-{i}.toml"));
        std::fs::write(&path, &text).expect("writes");
        let line = text.lines().position(|l| l.starts_with(to.split(' ').next().unwrap_or(to))).map(|n| n + 1).expect("the key's line");
        let csv = dir.join(format!("bad-{i}.csv"));
        let out = microlancet(&dir, &["clearance", path.to_str().expect("utf-8"), "--sweep", csv.to_str().expect("utf-8")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{to}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{to}: one line: {err}");
        assert!(err.contains(&format!("{}:{line}: key `{key}`", path.display())) && err.contains(range), "{to}: {err}");
        assert!(!csv.exists(), "{to}: bad input wrote {}", csv.display());
    }
    // `simulate --mesh-um` coarser than the wall layer is refused before anything runs or is written.
    let thin = dir.join("thin-wall.toml");
    std::fs::write(&thin, edit_scene(scene, &[("media_thickness_um =", "media_thickness_um = 15.0".into())])).expect("writes");
    let csv = dir.join("thin.csv");
    let out = microlancet(&dir, &["simulate", thin.to_str().expect("utf-8"), "--mesh-um", "16", "--no-record", "--csv", csv.to_str().expect("utf-8")]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.trim_end().lines().count() == 1 && err.contains("--mesh-um 16") && err.contains("wall.media_thickness_um") && err.contains("≤ 15"), "{err}");
    assert!(!csv.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_reports_each_strokes_cardiac_phase_from_its_start_time_and_the_heart_rate() {
    let dir = scratch("phases");
    // Two strokes of 400 steps of 2.5 µs (1 ms each) on a 4 µm plaque mesh, starting a quarter
    // into the cycle at 72 bpm.
    let mut edits = crate::scene_support::shortened(2, 400);
    edits.push(("mesh_um =", "mesh_um = 4.0".into()));
    edits.push(("heart_rate_bpm =", "heart_rate_bpm = 72.0\ncardiac_phase = 0.25".into()));
    let path = dir.join("phases.toml");
    std::fs::write(&path, edit_scene(microlancet::scene::DEFAULT_SCENE_TOML, &edits)).expect("writes");
    let out = microlancet(&dir, &["simulate", path.to_str().expect("utf-8"), "--no-record", "--format", "json"]);
    assert!(out.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let p = &v["pulsation"];
    let strokes = p["strokes"].as_array().expect("strokes");
    assert_eq!(strokes.len(), 2, "{p}");
    for (k, s) in strokes.iter().enumerate() {
        let t = k as f64 * 1e-3;
        let phase = 0.25 + t * 72.0 / 60.0;
        let pressure = 80.0 + 40.0 * (std::f64::consts::PI * phase).sin().powi(2);
        assert!((s["start_time_s"].as_f64().unwrap() - t).abs() < 1e-12, "{s}");
        assert!((s["cardiac_phase"].as_f64().unwrap() - phase).abs() < 1e-12, "{s}");
        assert!((s["pressure_mmHg"].as_f64().unwrap() - pressure).abs() < 1e-9, "{s}");
    }
    // The walls are held at the start phase's diameter: stroke 0's.
    assert_eq!(p["held_diameter_um"], strokes[0]["diameter_um"]);
    assert_eq!(p["model"], "lame-plane-strain");
    let _ = std::fs::remove_dir_all(&dir);
}
