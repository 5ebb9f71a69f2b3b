//! # microlancet
//!
//! Simulation of the compliant MEMS micro-lancet for atherectomy of Ursi, Rossi, Botta and
//! Belfiore: the pseudo-rigid-body model (PRBM) of a Stephenson six-bar with six flexure hinges
//! of stiffness k and a cable-driven slider.
//!
//! The pipeline, one module per stage, data flowing forward:
//!
//! 1. [`topology`] — the kinematic chain as a graph: mobility, loops, Stephenson vs Watt.
//! 2. [`design`] → [`kinematics`] → [`synthesis`] — dimensions, closed-form position, velocity,
//!    acceleration, instant centres, tip path, ρ_k; synthesis of FN and of a target ρ_k.
//! 3. [`statics`] → [`energy`] — free-body inverse static analysis, virtual work, elastic
//!    energies, hinge stress.
//! 4. [`sim`] — the PRBM as a Rapier 2D multibody with torsional-spring hinges and a prismatic
//!    input, verified quasi-statically against stages 2-3.
//!    [`cm`] — beyond the PRBM, the compliant mechanism itself: the flexures as curved beams,
//!    discretised into the same kind of Rapier multibody and verified against its own static solve.
//! 5. [`scene`] — lumen, plaque and stroke program from TOML; the cutting strokes.
//! 6. [`clearance`] — distance from the device to the healthy wall.
//! 7. [`record`] — Rerun recordings of all of the above.
//!
//! [`analysis`] strings stages 1-3 together for `microlancet analyze`.
//!
//! Units: see [`units`]. Errors: see [`error`].
#![warn(missing_docs)]

pub mod analysis;
pub mod clearance;
pub mod cm;
pub mod cutting;
pub mod design;
pub mod energy;
pub mod error;
pub mod input;
pub mod kinematics;
pub mod record;
pub mod scene;
pub mod sim;
pub mod statics;
pub mod synthesis;
pub mod topology;
pub mod units;
