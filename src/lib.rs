//! # microlancet
//!
//! The compliant MEMS micro-lancet for atherectomy of Ursi, Rossi, Botta and Belfiore as a
//! Rapier 2D plugin and a closed-form model: the pseudo-rigid-body model (PRBM) of a Stephenson
//! six-bar with six flexure hinges of stiffness k and a cable-driven slider.
//!
//! ## The plugin: insert, step, check
//!
//! Into your own Rapier world (here Rapier's `PhysicsWorld`; any set of sets works through
//! [`sim::LancetHost`]), in the lancet's units µm, ng, µs and with solver settings inside the
//! range it was verified in ([`sim::host`] lists them, with the collision groups):
//!
//! ```
//! use microlancet::kinematics::Linkage;
//! use microlancet::sim::{self, HostSets, InputCommand, LancetConfig};
//! use rapier2d_f64::prelude::*;
//!
//! # fn main() -> Result<(), sim::SimError> {
//! let mut world = PhysicsWorld::new();
//! world.gravity = Vector::ZERO; // 9.81 m/s² is 1e-5 µm/µs²: nothing at this scale
//! world.integration_parameters =
//!     IntegrationParameters { dt: 0.5, length_unit: 100.0, num_solver_iterations: 8, num_internal_pgs_iterations: 16, ..Default::default() };
//!
//! // 1. Insert the paper's device with its seed frame at a pose of your choosing (µm, rad).
//! let linkage = Linkage::paper();
//! // Medium damping 3.8e5 /s: ζ ≈ 1 on the 30.4 kHz first mode, so it settles in a few periods.
//! let config = LancetConfig { medium_damping_per_s: 3.8e5, ..LancetConfig::default() };
//! let placement = Pose::new(Vector::new(100.0, -50.0), 0.2);
//! let lancet = sim::insert_lancet(&mut HostSets::of_physics_world(&mut world), &linkage, &config, placement)?;
//!
//! // 2. Step: pull the cable with 1.2 mN, your own step between before_step and after_step.
//! let pull = InputCommand::Force { force_mn: 1.2 };
//! let mut state = sim::read_state(&HostSets::of_physics_world(&mut world), &lancet)?;
//! for _ in 0..800 {
//!     let mut host = HostSets::of_physics_world(&mut world);
//!     sim::apply_input(&mut host, &lancet, pull, config.drive_stiffness_n_per_m, config.drive_force_limit_mn)?;
//!     let pre = sim::before_step(&host, &lancet)?;
//!     world.step();
//!     state = sim::after_step(&mut HostSets::of_physics_world(&mut world), &lancet, pre)?;
//! }
//!
//! // 3. Check the measured state against the closed form and virtual work (no tip load).
//! let eq = sim::equilibrium_check(&linkage, &state, nalgebra::Vector2::zeros())?;
//! assert!(eq.force_error_rel < 1e-3 && eq.tip_error_um < 0.01);
//! // The seed's Table 3: 1.2 mN pulls the slider by about 3.7 µm (3.115 µm with six springy hinges).
//! assert!((state.du_um + 3.115).abs() < 0.01, "{}", state.du_um);
//! # Ok(())
//! # }
//! ```
//!
//! [`sim::LancetWorld`] is the same thing bundled (ordinary Rapier sets with public fields and a
//! `step()`); `examples/rapier_user.rs` is a complete host world with a calibration block of its
//! own, whose contact force it checks against virtual work; [`cutting::world::build_world`] inserts a
//! whole lumen scene.
//!
//! ## Features
//!
//! * `record` (default): the `record` module, Rerun recordings of everything below (brings
//!   the `rerun` crate).
//! * `parallel` (enabled by `cli`): clearance sweeps and the fabrication Monte Carlo on rayon;
//!   without it they run sequentially with identical results.
//! * `parquet` (enabled by `cli`): [`columns`] tables as Parquet bytes (the `parquet` and
//!   `arrow` crates).
//! * `study` (enabled by `cli`): design studies, cases in parallel, Parquet tables, shards and
//!   their merge (needs `parallel` and `parquet`).
//! * `json` (enabled by `cli`): `json_keys`, the one JSON convention of every report (serde_json).
//! * `cli` (default): the `microlancet` command line (clap, anyhow, serde_json, indicatif; needs
//!   `record`, `parallel` and `parquet`).
//!
//! With `default-features = false` the crate is the plugin alone, on rapier2d-f64, parry2d-f64,
//! nalgebra, serde, toml and thiserror.
//!
//! ## The pipeline
//!
//! One module per stage, data flowing forward:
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
//! 5. [`scene`] → [`cutting`] — lumen, plaque and stroke program from TOML; the cutting strokes;
//!    [`plaque`] — the deformable, fracturing plaque and media of the wall window the tools cut.
//! 6. [`clearance`] — distance from the device to the healthy wall.
//! 7. `record` (feature `record`) — Rerun recordings of all of the above.
//!
//! [`analysis`] strings stages 1-3 together for `microlancet analyze`; `study` (feature
//! `study`) crosses thousands of scenes over stages 2-6 for `microlancet study`.
//!
//! Units: see [`units`] (and [`sim::host`] for the Rapier world). Errors: see [`error`].
#![warn(missing_docs)]

pub mod analysis;
pub mod clearance;
pub mod cm;
pub mod columns;
pub mod cutting;
pub mod design;
pub mod energy;
pub mod error;
pub mod input;
#[cfg(feature = "json")]
pub mod json_keys;
pub mod kinematics;
pub mod plaque;
pub mod progress;
#[cfg(feature = "record")]
pub mod record;
pub mod scene;
pub mod sim;
pub mod statics;
#[cfg(feature = "study")]
pub mod study;
pub mod synthesis;
pub mod topology;
pub mod units;

/// The README's Rust snippets, compiled and run as doctests so that they cannot rot.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
