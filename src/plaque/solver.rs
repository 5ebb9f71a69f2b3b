//! The seam between the tissue and how it is stepped: one trait that every tissue solver
//! implements, and that the cutting loop ([`crate::cutting`]) holds.
//!
//! Two solvers stand behind it:
//! - [`PlaqueSolid`](super::PlaqueSolid), the explicit, mass-scaled dynamic solver: the reference;
//! - [`QuasiStaticSolid`](super::QuasiStaticSolid), the tissue in equilibrium under the tools at
//!   every step (Newton on the same energy, contact as constraints, a sparse direct factor).
//!
//! Both take the tools' start and end poses of one caller step and return the loads on the tools
//! ([`StepReport`]); the energies and diagnostics are the solver's account of itself.

use super::error::PlaqueError;
use super::measure::{DebrisPiece, MeshView, SolidDiagnostics, SolidEnergies, StepReport};
use super::tool::Tool;

/// A solver of one wall window's tissue under rigid tools.
pub trait TissueSolver: std::fmt::Debug + Send {
    /// The solver's name as the scene names it (`explicit`, `quasi-static`).
    fn name(&self) -> &'static str;

    /// Advances the tissue over one caller step with the tools' start and end poses.
    ///
    /// # Errors
    /// [`PlaqueError`] for an invalid tool, or when the solver cannot find the tissue's next state
    /// (a divergence, a failed factorisation or Newton solve), naming the event.
    fn step(&mut self, tools: &[Tool]) -> Result<StepReport, PlaqueError>;

    /// The energy account now, nJ.
    fn energies(&self) -> SolidEnergies;

    /// Discretisation numbers and the solver's own.
    fn diagnostics(&self) -> SolidDiagnostics;

    /// Closes every open cut (e.g. at the end of a stroke) and returns the pieces it removed.
    fn finish_cut(&mut self) -> Vec<DebrisPiece>;

    /// The deformed mesh for drawing.
    fn mesh_view(&self) -> MeshView<'_>;

    /// Simulated time, µs.
    fn time_us(&self) -> f64;

    /// The Newton solver's counters, for a solver that finds equilibria (`None`: the explicit one).
    fn equilibrium_counters(&self) -> Option<EquilibriumCounters> {
        None
    }
}

/// What finding a stroke's equilibria cost (the quasi-static solver), cumulative.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct EquilibriumCounters {
    /// Load steps solved (a caller step split in parts counts each).
    pub load_steps: usize,
    /// Newton iterations (one linear solve each).
    pub newton_iterations: usize,
    /// Active-set rounds (one Newton solve each).
    pub active_set_rounds: usize,
    /// Numeric factorisations of the tangent.
    pub factorisations: usize,
    /// Structural non-zeros of the factor.
    pub factor_nonzeros: usize,
    /// Proximal steps of the overdamped relaxation after a chip's removal, where plain Newton
    /// found no way down (a snap).
    pub relax_steps: usize,
}

impl TissueSolver for super::PlaqueSolid {
    fn name(&self) -> &'static str {
        "explicit"
    }
    fn step(&mut self, tools: &[Tool]) -> Result<StepReport, PlaqueError> {
        super::PlaqueSolid::step(self, tools)
    }
    fn energies(&self) -> SolidEnergies {
        super::PlaqueSolid::energies(self)
    }
    fn diagnostics(&self) -> SolidDiagnostics {
        super::PlaqueSolid::diagnostics(self)
    }
    fn finish_cut(&mut self) -> Vec<DebrisPiece> {
        super::PlaqueSolid::finish_cut(self)
    }
    fn mesh_view(&self) -> MeshView<'_> {
        super::PlaqueSolid::mesh_view(self)
    }
    fn time_us(&self) -> f64 {
        super::PlaqueSolid::time_us(self)
    }
}
