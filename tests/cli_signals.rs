//! A run ended by SIGTERM or SIGINT removes its temporary outputs, writes nothing, and exits
//! non-zero (130).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn wait_for(path: &Path, limit: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if path.exists() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

fn interrupted_run_leaves_nothing(signal: &str) {
    let dir = std::env::temp_dir().join(format!("microlancet-signal-{signal}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let rrd = dir.join("run.rrd");
    let tmp = dir.join("run.rrd.tmp");
    let csv = dir.join("run.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_microlancet"))
        .args(["simulate", "--record"])
        .arg(&rrd)
        .arg("--csv")
        .arg(&csv)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    assert!(wait_for(&tmp, Duration::from_secs(120)), "the recording's temporary file never appeared");
    let status = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().expect("kill runs");
    assert!(status.success());
    let out = child.wait_with_output().expect("ends");
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"), "{}", String::from_utf8_lossy(&out.stderr));
    let left: Vec<_> = std::fs::read_dir(&dir).expect("lists").flatten().map(|e| e.file_name()).collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_removes_the_temporary_recording() {
    interrupted_run_leaves_nothing("TERM");
}

#[test]
fn sigint_removes_the_temporary_recording() {
    interrupted_run_leaves_nothing("INT");
}
