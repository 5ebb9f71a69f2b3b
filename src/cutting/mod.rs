//! Stage 5b: the cutting strokes of a scene. The lancet is the Rapier multibody of [`crate::sim`]
//! in the catheter head's frame; the plaque and the healthy wall layer under it are the
//! deformable tissue of [`crate::plaque`]; the head is pressed toward the plaque by the
//! catheter's apposition spring; cutting follows the scene's cut law.
//!
//! One file per concern:
//! * [`stroke`] — the loop, one step in named stages (head, drive and loads, mechanism, tissue,
//!   measurements);
//! * [`world`] — the Rapier world: the lancet and the rigid part of the walls;
//! * [`mechanism`] — the lancet's model (PRBM or compliant mechanism) behind one set of
//!   handles: what the loop asks of it;
//! * [`deformable`] — the bridge to the tissue windows: building them from the scene, the
//!   device's colliders as tools, the tissue's loads on the bodies;
//! * [`feed`] — the force-controlled feed (the head on its spring);
//! * [`wall_windows`] — where the device can reach bare healthy wall, made tissue there;
//! * [`wall_contacts`] — what the bare wall feels: pressure, stretch, cut, and their checks;
//! * [`contacts`] — every contact on the device: which part, what it touches, the force;
//! * [`cut_law`] — how tissue separates, one trait every cut law implements;
//! * [`margin`] — the energy-balance force margin and where the verdict flips;
//! * [`measure`] — per-stroke accumulators and the energy ledger;
//! * [`sample`] — the per-step record and the one table of its columns (CSV, recording, plots);
//! * [`summary`] — what `simulate` reports.
//!
//! Everything reported is in the vessel frame, µm, mN, kPa, nJ.

pub mod contacts;
pub mod cut_law;
pub mod deformable;
pub mod feed;
pub mod margin;
pub mod measure;
pub mod mechanism;
pub mod sample;
pub mod stroke;
pub mod summary;
pub mod wall_contacts;
pub mod wall_windows;
pub mod world;

pub use contacts::{Contact, ContactTarget, DevicePart};
pub use cut_law::CutLaw;
pub use margin::{force_margin, ForceMargin, MaterialMargin};
pub use mechanism::{Mechanism, MechanismHandles, MechanismState};
pub use sample::{samples_columns, samples_csv, Column, StepSample, COLUMNS};
pub use stroke::{run_steps, simulate};
pub use summary::{DebrisPiece, DebrisReport, EnergyAudit, SimulationSummary, StrokeSummary, Verdict};

use crate::kinematics::JointPoints;
use crate::scene::Scene;
use crate::sim::SimError;

/// One deformable window as the recorder draws it.
pub struct TissueWindowView<'a> {
    /// Which window: a deposit's or a stretch of bare wall.
    pub window: deformable::WindowKind,
    /// Its material's name.
    pub material: String,
    /// The wall it lines.
    pub side: crate::scene::WallSide,
    /// The deformed mesh.
    pub mesh: crate::plaque::MeshView<'a>,
}

/// The deformed tissue at one step.
pub struct TissueFrame<'a> {
    /// Every window.
    pub windows: Vec<TissueWindowView<'a>>,
}

/// What a simulation reports as it goes (a recorder, a progress bar).
pub trait SimObserver {
    /// Before the first step: the scene and the closed-form tip path (vessel frame, µm).
    fn start(&mut self, _scene: &Scene, _analytic_tip_path_um: &[[f64; 2]]) -> Result<(), SimError> {
        Ok(())
    }
    /// After each step: the sample, joint points and contacts (vessel frame), and the clearance
    /// segment (device point, wall point).
    fn step(&mut self, _sample: &StepSample, _joints: &JointPoints, _contacts: &[Contact], _clearance: Option<([f64; 2], [f64; 2])>) -> Result<(), SimError> {
        Ok(())
    }
    /// Whether the observer wants the deformed tissue of the step just reported.
    fn wants_tissue_frame(&self) -> bool {
        false
    }
    /// The deformed tissue (only when [`SimObserver::wants_tissue_frame`] said so).
    fn tissue(&mut self, _frame: &TissueFrame<'_>) -> Result<(), SimError> {
        Ok(())
    }
    /// Pieces of plaque that broke free at this time.
    fn debris(&mut self, _time_s: f64, _pieces: &[DebrisPiece]) -> Result<(), SimError> {
        Ok(())
    }
    /// Fraction of the run done, 0..1.
    fn progress(&mut self, _fraction: f64) {}
}

/// An observer that does nothing.
pub struct NoObserver;
impl SimObserver for NoObserver {}
