//! The compliant mechanism (CM): the six flexure hinges as constant-curvature beams, beyond the
//! pseudo-rigid-body model (seed sections 2.3-2.6, 2.10, 2.13, 3, 4; issue 10).
//!
//! * [`beam`] — each flexure placed on the PRBM with its centre of elastic weights on the pivot;
//! * [`chain`] — the discretisation into rigid segments with bending and axial springs, the
//!   model shared by Rapier and the static solver;
//! * [`statics`] — the independent static solve (Newton on the constrained energy);
//! * [`energy`] — axis drift, internal forces, stress, U_R, U_E, U_O (eqs. 3-6), k_FEA;
//! * [`modes`] — natural frequencies of the CM and of the PRBM;
//! * [`rapier`] — [`insert_cm_lancet`] into a [`crate::sim::LancetWorld`], state read-back, stepping;
//! * [`verify`] — the Rapier CM against its static solve;
//! * [`report`] — the `analyze --model cm` report.
//!
//! Units as the analytic core (µm, mN, rad, nJ) outside Rapier, and Rapier's (µm, ng, µs, µN)
//! inside it; conversions in [`crate::units`].

pub mod beam;
pub mod chain;
pub mod energy;
pub mod modes;
pub mod rapier;
pub mod report;
pub mod statics;
pub mod verify;

pub use chain::CmModel;
pub use rapier::{apply_medium_damping, insert_cm_lancet, read_state, step_cm, ChainState, CmHandles, CmState};
pub use report::{analyze_cm, CmAnalysisReport};
pub use statics::{solve, CmSolution, Drive, Loads};
pub use verify::{verify_cm, verify_cm_with_progress, CmVerifyConfig, CmVerifyReport, CM_STEP_SETTINGS};

use crate::error::{KinematicsError, StaticsError};

/// Errors of the compliant-mechanism model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CmError {
    /// The PRBM's position analysis failed (e.g. outside the assembling range).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The PRBM's statics failed (e.g. its inverse static analysis at Δu = 0).
    #[error(transparent)]
    Statics(#[from] StaticsError),
    /// A beam does not fit the Rapier model's links.
    #[error("flexure {hinge}: {problem}")]
    InvalidGeometry {
        /// Hinge name.
        hinge: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The static solve did not converge.
    #[error("the CM static solve failed: {what}")]
    NoConvergence {
        /// Why.
        what: String,
    },
}
