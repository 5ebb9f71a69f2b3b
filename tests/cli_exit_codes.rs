//! One exit-code policy for every command: 0 ran and every check passed, 1 ran and a check
//! failed, 2 bad input with a one-line message and nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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
    let bad = mutant(&dir, "default.toml", "strokes = 5", "strokes = 0");
    let bad_csv = dir.join("bad.csv");
    let out = run(&["simulate", bad.to_str().expect("utf-8"), "--record", dir.join("bad.rrd").to_str().expect("utf-8"), "--csv", bad_csv.to_str().expect("utf-8")]);
    assert_bad_input(&out, "simulate");
    let written: Vec<_> = std::fs::read_dir(&dir).expect("lists").flatten().map(|e| e.file_name().to_string_lossy().into_owned()).filter(|n| n.starts_with("bad.")).collect();
    assert!(written.is_empty(), "bad input wrote {written:?}");
}
