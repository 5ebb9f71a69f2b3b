//! Errors as values, one enum per boundary.

use std::path::PathBuf;

/// Where in an input file a problem sits.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    /// File the value came from (`<built-in>` for bundled defaults).
    pub file: PathBuf,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// Dotted key, e.g. `geometry.a_um`.
    pub key: String,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: key `{}`", self.file.display(), line, self.key),
            None => write!(f, "{}: key `{}`", self.file.display(), self.key),
        }
    }
}

/// Errors of reading and validating an input file (design or scene).
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file could not be read.
    #[error("{path}: cannot read; hint: check the path and that the file exists and is readable")]
    Io {
        /// File path.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// TOML syntax or type error reported by the parser.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// File path.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// Parser message, one line.
        message: String,
    },
    /// A value that parses but is not acceptable.
    #[error("{at}: {problem}; hint: {hint}")]
    Invalid {
        /// Where.
        at: Location,
        /// What is wrong.
        problem: String,
        /// How to fix it.
        hint: String,
    },
}

/// Errors of the analytic solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// The chain does not close at this input: the named loop's discriminant is negative.
    #[error(
        "the mechanism does not assemble at u = {u_um:.4} µm (Δu = {du_um:.4} µm): loop {loop_name} cannot close; \
         the assembling range is Δu ∈ [{du_min_um:.4}, {du_max_um:.4}] µm"
    )]
    DoesNotAssemble {
        /// Absolute slider coordinate, µm.
        u_um: f64,
        /// Slider displacement from u0, µm.
        du_um: f64,
        /// `I` or `II`.
        loop_name: &'static str,
        /// Lower end of the assembling range, µm (displacement from u0).
        du_min_um: f64,
        /// Upper end of the assembling range, µm.
        du_max_um: f64,
    },
    /// A singular (dead-centre) configuration: a rate is unbounded.
    #[error("singular configuration at Δu = {du_um:.4} µm: {what}")]
    Singular {
        /// Slider displacement from u0, µm.
        du_um: f64,
        /// Which determinant vanished.
        what: &'static str,
    },
    /// A non-finite input.
    #[error("non-finite input: {what}")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
}

/// Errors of the static solvers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticsError {
    /// Position analysis failed.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The linear free-body system is singular at this pose.
    #[error("free-body system is singular at Δu = {du_um:.4} µm ({why})")]
    SingularSystem {
        /// Slider displacement from u0, µm.
        du_um: f64,
        /// Why.
        why: &'static str,
    },
}
