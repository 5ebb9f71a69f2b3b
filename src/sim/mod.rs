//! Stage 4: the PRBM as a Rapier 2D multibody, checked against the analytic core.
//!
//! * [`config`] — link outlines, material, springs, drive and step settings;
//! * [`bodies`] — outlines and exact mass properties (shared with [`dynamics`]);
//! * [`host`] — **the lancet in your own Rapier world**: units, collision groups, the solver
//!   settings it needs (checked by [`insert_lancet`]), the [`LancetHost`] access trait;
//! * [`world`] — the [`LancetWorld`] bundle of Rapier sets with `step()`;
//! * [`joints`] — [`insert_lancet`]: the tree frame–2–3–4–6, the impulse closures A0, B and
//!   the prismatic input, hinge springs, collision groups;
//! * [`drive`] — position and force programs for the input;
//! * [`state`] — reading Δu, joint points, hinge angles, actuator force, loop residual;
//! * [`equilibrium`] — [`equilibrium_check`] of a measured state against the statics;
//! * [`mod@verify`] — the slow stroke and force-driven run against the analytic solver;
//! * [`dynamics`] — linearised first mode vs Rapier ringing, settling, quasi-static band.
//!
//! Units inside Rapier: µm, ng, µs (force µN, torque µN·µm, k µN·µm/rad). Public API: µm, mN,
//! N·m/rad, N/m, s, Hz.
//!
//! Pitfalls: joint anchors are body-local (every body sits at its COM with the frame's
//! rotation at neutral, so anchors are pin − COM); a multibody cannot close a loop; joint
//! impulses are per substep (force = impulse / (dt / substeps)) while contact impulses are
//! per step; mass properties exist only after the first step (we take one of length 0);
//! `MotorModel::AccelerationBased` (the default) scales stiffness by inertia.

pub mod bodies;
pub mod config;
pub mod drive;
pub mod dynamics;
pub mod equilibrium;
pub mod error;
pub mod host;
pub mod joints;
pub mod state;
pub mod verify;
pub mod world;

pub use config::{LancetConfig, StepSettings};
pub use drive::{apply_input, CosineStroke, DriveProgram, InputCommand, InputHandles};
pub use dynamics::{dynamics_report, DynamicsConfig, DynamicsReport};
pub use equilibrium::{equilibrium_check, EquilibriumReport};
pub use error::SimError;
pub use host::{check_integration_parameters, verified_dt_range_us, verified_steps_per_stroke, HostSets, HostView, LancetHost};
pub use joints::{insert_lancet, HingeHandles, LancetHandles, MECHANISM_GROUP, MECHANISM_INTERACTION, SCENE_GROUP, SCENE_INTERACTION};
pub use state::{
    actuator_force_mn, after_step, before_step, hinge_rotations_rad, joint_points, loop_residual_um, measured_du_um, read_state, step_lancet, JointPoints, LancetState, PreStep,
};
pub use verify::{verify, verify_with_progress, VerifyConfig, VerifyReport};
pub use world::LancetWorld;
