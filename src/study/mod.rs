//! Design studies: thousands of cases crossed over a base scene and design, each loaded through
//! the normal [`crate::scene::Scene`] loader, evaluated in parallel, one row per case.
//!
//! Stages, one file each:
//! 1. [`file`](mod@file) — the study TOML (`[study]`, `[parameters]`, `[monte_carlo]`, `[outputs]`,
//!    `[objective]`) parsed and checked, every error one line naming file:line:key;
//! 2. [`cases`] — the cartesian product of the parameter lists, case `i` by mixed radix, and the
//!    edits of the base scene's TOML table values that make its scene;
//! 3. [`seed`] — the study hash (which study a row belongs to) and each case's own seed;
//! 4. [`run`] — one case: the closed form, clearance and tolerance draws, optionally the
//!    cutting simulation; a case's bad input or failure is a row with its error;
//! 5. [`output`] — rows as named [`crate::columns::Column`]s (Parquet) and CSV, and back;
//! 6. [`shard`] — `i/n` shards from flags or the batch scheduler's environment, and the merge
//!    that checks every case is there exactly once;
//! 7. [`resume`] — the cases an earlier run already wrote;
//! 8. [`pareto`] — synthesis across vessels and the Pareto front of ρ_k against clearance;
//!    `recording` (feature `record`) draws both in Rerun.

pub mod cases;
pub mod file;
pub mod output;
pub mod pareto;
#[cfg(feature = "record")]
pub mod recording;
pub mod resume;
pub mod run;
pub mod seed;
pub mod shard;

use std::path::PathBuf;

pub use cases::{Case, ParamValue};
pub use file::{Objective, Output, Parameter, Study, Tolerances, DEFAULT_MAX_CASES};
pub use output::{read_parquet_table, rows_to_columns, rows_to_csv, Row, Table};
pub use pareto::{pareto_front, report, synthesis, ParetoPoint, SynthesisRow};
pub use run::{run_case, run_cases, RunOptions};
pub use shard::{merge_tables, Shard};

use crate::columns::ColumnsError;
use crate::error::InputError;

/// Errors of a study as a whole (a single case's errors are rows, never these).
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The study file or its base scene is bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A shard request that cannot be run (`--shard`, `SLURM_ARRAY_*`, `JOB_COMPLETION_INDEX`).
    #[error("{0}")]
    Shard(String),
    /// Shards that cannot be merged, or an output file of another study.
    #[error("{0}")]
    Mismatch(String),
    /// A table that cannot be encoded.
    #[error(transparent)]
    Columns(#[from] ColumnsError),
    /// A Parquet file that cannot be read back.
    #[error("{path}: cannot read the study table: {why}")]
    Read {
        /// File.
        path: PathBuf,
        /// Cause, one line.
        why: String,
    },
    /// A scratch file (a scaled design) that cannot be written.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The caller stopped the run ([`crate::progress::Progress::stop_requested`]); its rows are
    /// dropped and its scratch removed.
    #[error("interrupted")]
    Interrupted,
    /// The worker pool could not be built.
    #[error("cannot start {threads} worker threads: {why}")]
    Pool {
        /// Threads asked for.
        threads: usize,
        /// Cause.
        why: String,
    },
}
