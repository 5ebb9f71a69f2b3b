//! Progress of a long computation, reported to whoever shows it (the CLI's progress bar), and
//! the way its caller stops it early (the Python bindings' Ctrl-C). The library draws nothing
//! itself and installs no signal handler.

/// Receives progress from a computation, possibly from several worker threads at once.
pub trait Progress: Sync {
    /// `n` more units of the computation's `total` are done.
    fn advance(&self, n: u64, total: u64);

    /// Whether the caller asks the computation to stop (its user pressed Ctrl-C). Polled between
    /// units of work (a Rapier step of `verify`, a study case): a computation that sees `true`
    /// returns its "interrupted" error, writing nothing and removing its scratch. The CLI never
    /// asks (its Ctrl-C handler exits the process), hence the default.
    fn stop_requested(&self) -> bool {
        false
    }
}

/// Reports to no one.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn advance(&self, _n: u64, _total: u64) {}
}
