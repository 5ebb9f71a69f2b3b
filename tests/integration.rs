//! The integration tests, one module per behaviour, in one test binary: each file under `tests/`
//! would otherwise be its own binary, linked against the whole dependency tree (with the default
//! features, Rerun and Arrow), which cost CI more time than running the tests.
//!
//! `cargo test` runs the fast tier; `cargo test --release -- --ignored` the verification tier
//! (see the README's Tests section). One module: `cargo test --test integration simulate::`.

mod cm_support;
mod fuzz_support;
mod plaque_support;
mod scene_support;
mod tool_support;

mod clearance_geometry;
mod clearance_sweep;
#[cfg(feature = "cli")]
mod cli_analyze;
#[cfg(feature = "cli")]
mod cli_cm;
#[cfg(feature = "cli")]
mod cli_exit_codes;
#[cfg(feature = "cli")]
mod cli_inputs;
#[cfg(feature = "cli")]
mod cli_json;
#[cfg(feature = "cli")]
mod cli_signals;
mod cm_beam;
mod cm_design;
mod cm_energy;
mod cm_prbm_limit;
mod cm_seed_table;
mod cm_static_vs_rapier;
mod cutting_physics;
#[cfg(feature = "quasi-static")]
mod cutting_quasi_static;
mod host_settings;
mod input_ranges;
mod kinematics;
#[cfg(feature = "cli")]
mod parquet_output;
mod plaque_cutting;
mod plaque_elastic;
mod plaque_energy;
mod plaque_feed;
mod plaque_material;
mod plaque_pushcut;
#[cfg(feature = "quasi-static")]
mod plaque_quasi_static;
mod plaque_scraping;
mod plaque_validation;
mod pulsation;
mod readme_claims;
#[cfg(feature = "record")]
mod record_roundtrip;
#[cfg(feature = "record")]
mod record_simulate;
#[cfg(feature = "cli")]
mod record_viewer;
mod scene_builder;
mod scene_files;
mod scene_fuzz;
mod sim_dynamics;
mod sim_force_driven;
mod sim_hinge;
mod sim_verify;
mod simulate;
mod simulate_cm;
mod soft_body_rapier;
mod statics;
#[cfg(feature = "cli")]
mod study;
mod synthesis;
mod topology;
mod wall_bare;
