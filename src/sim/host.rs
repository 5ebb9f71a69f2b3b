//! The lancet in a host's own Rapier world: what it assumes, what it adds, and which solver
//! settings it was verified with. This is the one place that lists them.
//!
//! # Units
//!
//! The world is in **µm, ng, µs**: force µN, torque µN·µm, stiffness µN/µm (= N/m), torsional
//! stiffness µN·µm/rad (1 N·m/rad = 1e12 µN·µm/rad), velocity µm/µs (= m/s), density ng/µm³
//! (silicon: 2.329e-3), acceleration µm/µs² (Earth's 9.81 m/s² is 9.81e-6 µm/µs²: negligible at
//! this scale; the lancet's checks assume no gravity). Angles are radians. Every function of the
//! crate speaks µm, mN, N·m/rad, N/m, s and Hz, and converts with [`crate::units`].
//!
//! # What [`insert_lancet`](super::insert_lancet) adds
//!
//! * Two fixed bodies at the placement pose: `frame` (root of the multibody) and `anchor`
//!   (carrier of the loop closures). Move both together to move the device.
//! * Five dynamic bodies (links 2, 3, 4, 6 and the slider), `can_sleep(false)`, each at its
//!   centre of mass with exact mass properties given as additional mass properties; their
//!   colliders have density 0, so the colliders add no mass.
//! * A multibody tree frame–2–3–4 with branches 4–6 and 4–slider carrying implicit hinge springs,
//!   and two impulse joints: the revolute closure A0 (a `ForceBased` spring motor) and the
//!   prismatic input, whose motor impulse is the actuator force. No gravity is needed or used.
//! * Seven colliders (five link outlines, the blade F-N and the tip ball), described below.
//!
//! # Collision groups
//!
//! | collider | memberships | filter |
//! |---|---|---|
//! | every lancet collider ([`MECHANISM_INTERACTION`](super::MECHANISM_INTERACTION)) | `GROUP_1` ([`MECHANISM_GROUP`](super::MECHANISM_GROUP)) | `GROUP_2` ([`SCENE_GROUP`](super::SCENE_GROUP)) |
//! | what the lancet should touch ([`SCENE_INTERACTION`](super::SCENE_INTERACTION)) | `GROUP_2` | all |
//!
//! The lancet's links never touch each other. **A collider with Rapier's default groups
//! (memberships `GROUP_1`, filter all) does not touch the lancet**: give every body the tip
//! should meet memberships that include `GROUP_2` (e.g. `SCENE_INTERACTION`), and keep `GROUP_2`
//! out of the memberships of anything the device should pass through.
//!
//! # Solver settings
//!
//! [`insert_lancet`](super::insert_lancet) reads the host's [`IntegrationParameters`] and refuses
//! ([`SimError::UnverifiedSetting`]) any of these outside the range the tests verified:
//!
//! | setting | admissible | why |
//! |---|---|---|
//! | `length_unit` | [`VERIFIED_LENGTH_UNIT_UM`] = 10 ..= 100 µm | scales Rapier's contact slop (0.005 ×), prediction distance (0.02 ×), corrective-velocity cap and contact recycling distance (0.05 ×); Rapier's default 1 is for metres and misses contacts of a tip moving 0.02 µm per step, 1000 lets the tip sink 5 µm into a 4 µm plaque cell |
//! | `dt` | [`VERIFIED_STEPS_PER_PERIOD`] = 12 ..= 2000 steps per first-mode period of the design ([`verified_dt_range_us`]; 0.01643 ..= 2.737 µs for the seed's device, whose first mode is at 30.44 kHz) | the coarse end keeps the tip within 0.05 µm of the closed form and the actuator force within 1 % of virtual work on the verify stroke; the scenes step at 2.5 µs |
//! | `num_solver_iterations` (substeps) | [`VERIFIED_SUBSTEPS`] = 8 ..= 32 | the loop-closure error grows as the substep squared: 4 substeps at 2.5 µs put the tip 0.17 µm off |
//! | `num_internal_pgs_iterations` | [`VERIFIED_PGS_ITERATIONS`] = 16 ..= 32 | the closure error falls about as 1 / iterations; Rapier's default 1 leaves 0.08 µm at dt = 0.5 µs |
//!
//! The corners of this box are exercised by `tests/host_settings.rs` (the verify stroke at the
//! coarse corners, a force-driven equilibrium at the fine ones); the contact force at both ends
//! of the `length_unit` range by `examples/rapier_user.rs`.
//!
//! Not checked, but assumed:
//!
//! * **Contact recycling** (`contact_recycling`, on by Rapier's default) reuses a pair's contact
//!   points while its relative pose moves less than 5 % of `length_unit`: harmless for a resting
//!   contact (the calibration block of `examples/rapier_user.rs`), wrong for a tip that scrapes or
//!   cuts (it pushes on stale points microns away and jams). [`crate::cutting`] turns it off.
//! * **Contact softness** (`contact_softness`, `static_contact_softness`) stays at Rapier's
//!   defaults, 30 and 60 per time unit with damping ratio 10, i.e. 30 MHz and 60 MHz here. It is a
//!   numerical stabilisation: a contact force is set by the mechanism's equilibrium, not by the
//!   softness, and no material stiffness can be read from it.
//! * **Joint softness**: the lancet's joints keep Rapier's default (1e6 per µs, ζ = 1).
//! * **Friction**: the lancet's colliders keep Rapier's default friction 0.5 with the `Average`
//!   combine rule, so a host collider of friction μ with the default rule meets them at
//!   (0.5 + μ)/2. A host rule of higher priority wins (`Min` gives min(μ, 0.5): μ = 0 with `Min`
//!   is frictionless); see Rapier's `CoefficientCombineRule`.
//! * **CCD**: not needed (the device moves far less than a collider per step); [`super::LancetWorld`]
//!   sets `max_ccd_substeps = 0`.
//! * Every other parameter at Rapier 0.36.1's default (warm-starting, stabilisation iterations,
//!   velocity caps: 400 × `length_unit` µm/µs and π/4 rad per substep, far above the lancet's
//!   < 1 µm/µs and < 0.01 rad/µs).
//!
//! # Stepping
//!
//! Per step: [`apply_input`](super::apply_input) (re-apply the command every step: the drive's
//! feed-forward uses the last force), [`before_step`](super::before_step), your own
//! `PhysicsPipeline::step`, [`after_step`](super::after_step) (the medium damping, a velocity
//! scaling that Rapier's per-body damping cannot do on multibody links, and the state). The first
//! step after insertion computes the mass properties; [`super::LancetWorld`] takes a step of length
//! 0 for that, a host world simply takes its first step.
//!
//! A host hands the lancet its sets through [`LancetHost`]: implement it for your world struct,
//! or wrap loose sets (or a Rapier `PhysicsWorld`) in a [`HostSets`].

use std::ops::RangeInclusive;

use rapier2d_f64::prelude::*;

use crate::kinematics::Linkage;
use crate::sim::config::LancetConfig;
use crate::sim::dynamics::linear_natural_frequency_hz;
use crate::sim::error::SimError;
use crate::sim::world::LancetWorld;
use crate::units;

/// `IntegrationParameters::length_unit` the lancet was verified with, µm.
pub const VERIFIED_LENGTH_UNIT_UM: RangeInclusive<f64> = 10.0..=100.0;
/// Steps per first-mode period of the design the lancet was verified with (dt = period / this).
pub const VERIFIED_STEPS_PER_PERIOD: RangeInclusive<f64> = 12.0..=2000.0;
/// `IntegrationParameters::num_solver_iterations` (TGS substeps) the lancet was verified with.
pub const VERIFIED_SUBSTEPS: RangeInclusive<usize> = 8..=32;
/// `IntegrationParameters::num_internal_pgs_iterations` the lancet was verified with.
pub const VERIFIED_PGS_ITERATIONS: RangeInclusive<usize> = 16..=32;

/// Read access to the parts of a Rapier world the lancet reads.
#[derive(Clone, Copy)]
pub struct HostView<'a> {
    /// The world's integration parameters (dt in µs).
    pub params: &'a IntegrationParameters,
    /// Rigid bodies.
    pub bodies: &'a RigidBodySet,
    /// Impulse joints (the lancet's input and loop closure).
    pub impulse_joints: &'a ImpulseJointSet,
    /// The host's simulated time, s: only reported (in states and errors), never integrated.
    pub time_s: f64,
}

/// Write access to the sets the lancet inserts into and drives.
pub struct HostSets<'a> {
    /// The world's integration parameters (dt in µs).
    pub params: &'a IntegrationParameters,
    /// Rigid bodies.
    pub bodies: &'a mut RigidBodySet,
    /// Colliders.
    pub colliders: &'a mut ColliderSet,
    /// Impulse joints.
    pub impulse_joints: &'a mut ImpulseJointSet,
    /// Multibody joints.
    pub multibody_joints: &'a mut MultibodyJointSet,
    /// The host's simulated time, s: only reported, never integrated.
    pub time_s: f64,
}

impl<'a> HostSets<'a> {
    /// Loose sets of a host world, at simulated time 0 (see [`HostSets::at_time_s`]).
    pub fn new(
        params: &'a IntegrationParameters,
        bodies: &'a mut RigidBodySet,
        colliders: &'a mut ColliderSet,
        impulse_joints: &'a mut ImpulseJointSet,
        multibody_joints: &'a mut MultibodyJointSet,
    ) -> Self {
        HostSets { params, bodies, colliders, impulse_joints, multibody_joints, time_s: 0.0 }
    }

    /// The sets of a Rapier [`PhysicsWorld`], at simulated time 0.
    pub fn of_physics_world(world: &'a mut PhysicsWorld) -> Self {
        HostSets::new(&world.integration_parameters, &mut world.bodies, &mut world.colliders, &mut world.impulse_joints, &mut world.multibody_joints)
    }

    /// The same sets, reporting the host's simulated time `time_s`, s.
    #[must_use]
    pub fn at_time_s(self, time_s: f64) -> Self {
        HostSets { time_s, ..self }
    }
}

/// A Rapier world the lancet can live in (µm, ng, µs). Implemented by [`LancetWorld`] and
/// [`HostSets`]; implement it for your own world struct with two one-line methods.
pub trait LancetHost {
    /// Read access.
    fn view(&self) -> HostView<'_>;
    /// Write access.
    fn sets(&mut self) -> HostSets<'_>;
    /// Called by [`insert_lancet`](super::insert_lancet) once the lancet is in. The default does
    /// nothing (the host's next step computes the mass properties); [`LancetWorld`] takes a step
    /// of length 0 ([`LancetWorld::settle_setup`]) so that its state is complete at t = 0.
    fn after_insertion(&mut self) {}
}

impl LancetHost for HostSets<'_> {
    fn view(&self) -> HostView<'_> {
        HostView { params: self.params, bodies: &*self.bodies, impulse_joints: &*self.impulse_joints, time_s: self.time_s }
    }

    fn sets(&mut self) -> HostSets<'_> {
        HostSets {
            params: self.params,
            bodies: &mut *self.bodies,
            colliders: &mut *self.colliders,
            impulse_joints: &mut *self.impulse_joints,
            multibody_joints: &mut *self.multibody_joints,
            time_s: self.time_s,
        }
    }
}

impl LancetHost for LancetWorld {
    fn view(&self) -> HostView<'_> {
        HostView { params: &self.params, bodies: &self.bodies, impulse_joints: &self.impulse_joints, time_s: self.time_s() }
    }

    fn sets(&mut self) -> HostSets<'_> {
        let time_s = self.time_s();
        HostSets::new(&self.params, &mut self.bodies, &mut self.colliders, &mut self.impulse_joints, &mut self.multibody_joints).at_time_s(time_s)
    }

    fn after_insertion(&mut self) {
        self.settle_setup();
    }
}

impl HostView<'_> {
    /// Substep length, µs: joint impulses are per substep, so force = impulse / this.
    pub fn substep_dt_us(&self) -> f64 {
        self.params.dt / self.params.num_solver_iterations.max(1) as f64
    }
}

/// The admissible step, µs: the design's first-mode period (linearised at neutral, with this
/// config's masses and k) divided by the ends of [`VERIFIED_STEPS_PER_PERIOD`], as (min, max).
///
/// # Errors
/// [`SimError::Kinematics`] when the design does not assemble at neutral.
pub fn verified_dt_range_us(linkage: &Linkage, config: &LancetConfig) -> Result<(f64, f64), SimError> {
    let period_us = first_mode_period_us(linkage, config)?;
    Ok((period_us / VERIFIED_STEPS_PER_PERIOD.end(), period_us / VERIFIED_STEPS_PER_PERIOD.start()))
}

/// The verified step box of one stroke of `period_s`: the fewest and the most steps per stroke
/// whose step lies in [`verified_dt_range_us`] (the fewest rounded up, the most down, so that
/// both ends are admitted). The scene loader and the cutting world both check a scene's
/// `steps_per_stroke` with this one function.
///
/// # Errors
/// [`SimError::Kinematics`] when the design does not assemble at neutral.
pub fn verified_steps_per_stroke(linkage: &Linkage, config: &LancetConfig, period_s: f64) -> Result<(f64, f64), SimError> {
    let (dt_min_us, dt_max_us) = verified_dt_range_us(linkage, config)?;
    let period_us = units::s_to_us(period_s);
    Ok(((period_us / dt_max_us).ceil(), (period_us / dt_min_us).floor()))
}

fn first_mode_period_us(linkage: &Linkage, config: &LancetConfig) -> Result<f64, SimError> {
    let (_, _, f_hz) = linear_natural_frequency_hz(linkage, config)?;
    Ok(units::s_to_us(1.0 / f_hz))
}

/// Checks that the host's integration parameters lie in the verified ranges (see the module
/// docs), in the order length unit, dt, substeps, PGS iterations.
///
/// # Errors
/// [`SimError::UnverifiedSetting`] naming the first setting outside its range, with the range;
/// [`SimError::Kinematics`] when the design does not assemble at neutral.
pub fn check_integration_parameters(params: &IntegrationParameters, linkage: &Linkage, config: &LancetConfig) -> Result<(), SimError> {
    let lu = &VERIFIED_LENGTH_UNIT_UM;
    if !lu.contains(&params.length_unit) {
        let hint = "the world's length unit is the µm: set it to the lancet's size scale, 100 (Rapier's default 1 is meant for metres)";
        return Err(unverified("length_unit", params.length_unit, "µm", (*lu.start(), *lu.end()), hint.into()));
    }
    let period_us = first_mode_period_us(linkage, config)?;
    let (dt_min, dt_max) = verified_dt_range_us(linkage, config)?;
    if !(dt_min..=dt_max).contains(&params.dt) {
        let (lo, hi) = (VERIFIED_STEPS_PER_PERIOD.start(), VERIFIED_STEPS_PER_PERIOD.end());
        let hint = format!("the world's time unit is the µs; this design's first mode has a period of {period_us:.2} µs, verified with {lo} to {hi} steps per period");
        return Err(unverified("dt", params.dt, "µs", (dt_min, dt_max), hint));
    }
    let counts = [
        ("num_solver_iterations", params.num_solver_iterations, &VERIFIED_SUBSTEPS, "substeps", "with fewer the tip leaves the closed form as the substep squared"),
        ("num_internal_pgs_iterations", params.num_internal_pgs_iterations, &VERIFIED_PGS_ITERATIONS, "iterations", "with fewer the loop-closure error grows as 1 / iterations"),
    ];
    for (setting, value, range, unit, why) in counts {
        if !range.contains(&value) {
            return Err(unverified(setting, value as f64, unit, (*range.start() as f64, *range.end() as f64), why.into()));
        }
    }
    Ok(())
}

/// The refusal, its range shown to 4 significant digits and rounded inwards (what is shown is
/// admitted).
fn unverified(setting: &'static str, value: f64, unit: &'static str, (min, max): (f64, f64), hint: String) -> SimError {
    let round = |x: f64, up: bool| {
        let scale = 10f64.powi(3 - x.abs().log10().floor() as i32);
        let y = x * scale;
        (if up { y.ceil() } else { y.floor() }) / scale
    };
    SimError::UnverifiedSetting { setting, value, unit, min: round(min, true), max: round(max, false), hint }
}
