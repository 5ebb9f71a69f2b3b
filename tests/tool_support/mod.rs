//! The external tools a few tests need: the Rerun CLI and viewer pinned to the `rerun` crate's
//! version, and Xvfb with Mesa's Vulkan for the headless screenshot. `.ci/run` installs them. On CI
//! (`CI` set, as `.ci/run` runs) a missing tool fails the test that needs it, so a green CI means the
//! stream, the screenshot and `rerun rrd verify` did run; on a developer's machine the test says
//! what it skips and why.
#![allow(dead_code)] // each test module uses the helpers it needs

/// The pinned Rerun CLI named by `MICROLANCET_RERUN_CLI`, or `None` (with a note) off CI.
///
/// # Panics
/// On CI when the variable is unset: `.ci/run` failed to install rerun-sdk.
pub fn rerun_cli(test: &str) -> Option<String> {
    match std::env::var("MICROLANCET_RERUN_CLI") {
        Ok(cli) => Some(cli),
        Err(_) => missing(test, "the rerun 0.36.3 CLI (`pip install rerun-sdk==0.36.3`, then MICROLANCET_RERUN_CLI=path/to/rerun)"),
    }
}

/// Whether the headless viewer can render here: `MICROLANCET_SCREENSHOT=1` and `xvfb-run` on PATH.
///
/// # Panics
/// On CI when either is missing.
pub fn screenshot_possible(test: &str) -> bool {
    if std::env::var_os("MICROLANCET_SCREENSHOT").is_some() && on_path("xvfb-run") {
        return true;
    }
    missing::<()>(test, "xvfb-run and Mesa's Vulkan (Debian's xvfb, mesa-vulkan-drivers), with MICROLANCET_SCREENSHOT=1").is_some()
}

/// Whether `tool` is an executable file in a directory of PATH.
pub fn on_path(tool: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(tool).is_file()))
}

fn missing<T>(test: &str, what: &str) -> Option<T> {
    assert!(std::env::var_os("CI").is_none(), "{test} needs {what}, which is missing on CI: .ci/run must install it");
    eprintln!("note: skipping {test} here: it needs {what} (.ci/run installs it; on CI the test fails instead)");
    None
}
