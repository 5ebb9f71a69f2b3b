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
