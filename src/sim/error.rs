//! Errors of the Rapier stage.

use crate::error::{KinematicsError, StaticsError};

/// Everything that can go wrong while building, stepping or checking the Rapier model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The analytic position solver failed (e.g. the measured Δu left the assembling range).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The analytic static solver failed.
    #[error(transparent)]
    Statics(#[from] StaticsError),
    /// A configuration value is not acceptable.
    #[error("invalid sim configuration `{field}`: {problem}")]
    InvalidConfig {
        /// Field name, with its unit suffix.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The host world's integration parameters lie outside the range the lancet was verified in
    /// (see [`crate::sim::host`]): its results there would be silently inaccurate.
    #[error("IntegrationParameters::{setting} = {value} {unit} is outside the range the lancet was verified in, {min} ..= {max} {unit}: {hint}")]
    UnverifiedSetting {
        /// Field of Rapier's `IntegrationParameters`.
        setting: &'static str,
        /// Its value, in `unit`.
        value: f64,
        /// Unit of `value`, `min` and `max` (µm, µs, substeps or iterations).
        unit: &'static str,
        /// Smallest admissible value, in `unit` (4 significant digits, rounded up).
        min: f64,
        /// Largest admissible value, in `unit` (4 significant digits, rounded down).
        max: f64,
        /// Why the range, and how to fix the setting.
        hint: String,
    },
    /// A non-finite number appeared in the simulated state.
    #[error("non-finite {what} at t = {time_s:.6e} s: the simulation diverged (reduce dt or raise substeps)")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Simulated time, s.
        time_s: f64,
    },
    /// A handle does not refer to a body or joint of the world.
    #[error("the lancet's {what} is missing from the world")]
    MissingHandle {
        /// Which item.
        what: &'static str,
    },
    /// `MultibodyJointSet::insert` refused a tree joint (it would close a loop).
    #[error("the multibody refused tree joint {joint} (it would close a loop)")]
    TreeJointRejected {
        /// Hinge name.
        joint: &'static str,
    },
    /// A scene's run diverged: the step no longer resolved the motion. Names the scene's keys
    /// most likely responsible.
    #[error("{cause}; hint: {hint}")]
    SceneDiverged {
        /// What went non-finite, where and when.
        cause: String,
        /// The scene keys to change, with their values.
        hint: String,
    },
    /// The caller stopped the run ([`crate::progress::Progress::stop_requested`]).
    #[error("interrupted")]
    Interrupted,
    /// A measurement could not be made (e.g. no oscillation to time).
    #[error("measurement failed: {what}")]
    Measurement {
        /// What could not be measured and why.
        what: String,
    },
}

/// `Ok(x)` when `x` is finite, otherwise [`SimError::NonFinite`].
pub(crate) fn finite(x: f64, what: &'static str, time_s: f64) -> Result<f64, SimError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(SimError::NonFinite { what, time_s })
    }
}
