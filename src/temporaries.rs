//! Temporary outputs (`<path>.tmp`) removed when SIGINT or SIGTERM ends a run: the run's
//! outputs are renamed into place only when complete, so an interrupted run leaves nothing,
//! and exits with 130 (the shell's code for a run ended by a signal).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Every temporary output this process may leave; removing a path that was already renamed
/// into place, or never created, does nothing.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Exit status of a run ended by a signal.
const INTERRUPTED: i32 = 130;

/// Adds `tmp` to the files removed on a signal.
pub fn register(tmp: &Path) {
    if let Ok(mut list) = TEMPORARIES.lock() {
        list.push(tmp.to_path_buf());
    }
}

/// Installs the handler (once, at start).
pub fn remove_on_interrupt() {
    // Without a handler the default action still ends the run; only the cleanup is lost.
    let _ = ctrlc::set_handler(|| {
        let list = TEMPORARIES.lock().map(|l| l.clone()).unwrap_or_default();
        let removed = list.iter().filter(|p| std::fs::remove_file(p).is_ok()).count();
        eprintln!("error: interrupted; {removed} temporary output(s) removed, nothing written");
        std::process::exit(INTERRUPTED);
    });
}
