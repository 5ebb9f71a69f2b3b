//! Progress of a long computation, reported to whoever shows it (the CLI's progress bar). The
//! library draws nothing itself.

/// Receives progress from a computation, possibly from several worker threads at once.
pub trait Progress: Sync {
    /// `n` more units of the computation's `total` are done.
    fn advance(&self, n: u64, total: u64);
}

/// Reports to no one.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn advance(&self, _n: u64, _total: u64) {}
}
