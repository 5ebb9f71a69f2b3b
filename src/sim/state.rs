//! Reading the lancet's state back from Rapier, in the seed frame and public units.

use nalgebra::Point2;
use rapier2d_f64::prelude::*;
use serde::Serialize;

use crate::kinematics::wrap;
use crate::sim::drive::InputHandles;
use crate::sim::error::{finite, SimError};
use crate::sim::host::{HostView, LancetHost};
use crate::sim::joints::LancetHandles;
use crate::sim::world::LancetWorld;
use crate::units;

pub use crate::kinematics::JointPoints;

/// A snapshot of the simulated lancet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LancetState {
    /// Simulated time, s.
    pub time_s: f64,
    /// Slider displacement from u0 along the seed's y, µm.
    pub du_um: f64,
    /// Slider velocity along the seed's y, µm/s.
    pub du_rate_um_per_s: f64,
    /// Joint points, seed frame.
    pub points: JointPoints,
    /// Hinge rotations from neutral, rad, order [M0, M, F, A, A0, B] as
    /// [`crate::kinematics::Linkage::hinge_rotations`].
    pub hinge_rotations_rad: [f64; 6],
    /// Force of the actuator on B along −y (pulling positive), mN.
    pub actuator_force_mn: f64,
    /// Δu at which Rapier computed `actuator_force_mn`, µm: joint constraints are built from the
    /// pose at the **start** of a step, so after a step this is the previous Δu
    /// ([`step_lancet`] records it; [`read_state`] cannot and sets `du_um`). Comparing the force
    /// with the statics at `du_um` instead biases it by K·u̇·dt.
    pub force_du_um: f64,
    /// Largest gap between the two bodies' copies of any joint point, µm.
    pub loop_residual_um: f64,
    /// Hinge stiffness in the model, mN·µm/rad.
    pub k_mn_um_per_rad: f64,
}

fn body<'a>(world: &HostView<'a>, h: RigidBodyHandle, what: &'static str) -> Result<&'a RigidBody, SimError> {
    world.bodies.get(h).ok_or(SimError::MissingHandle { what })
}

/// A body-local point in the seed frame.
fn seed_point(world: &HostView, handles: &LancetHandles, h: RigidBodyHandle, local: [f64; 2], what: &'static str) -> Result<Point2<f64>, SimError> {
    let p_world = body(world, h, what)?.position().transform_point(Vector::new(local[0], local[1]));
    let p = handles.placement.inverse().transform_point(p_world);
    let t = world.time_s;
    Ok(Point2::new(finite(p.x, what, t)?, finite(p.y, what, t)?))
}

/// Slider displacement from u0 along the seed's y, µm (the measured input).
///
/// # Errors
/// [`SimError::MissingHandle`] or [`SimError::NonFinite`].
pub fn measured_du_um<W: LancetHost + ?Sized>(world: &W, handles: &LancetHandles) -> Result<f64, SimError> {
    du_in(&world.view(), handles)
}

fn du_in(world: &HostView, handles: &LancetHandles) -> Result<f64, SimError> {
    Ok(seed_point(world, handles, handles.slider, handles.local.b_on_5, "slider")?.y - handles.u0_um)
}

/// Joint points measured in Rapier, seed frame, µm.
///
/// # Errors
/// As [`measured_du_um`].
pub fn joint_points<W: LancetHost + ?Sized>(world: &W, h: &LancetHandles) -> Result<JointPoints, SimError> {
    points_in(&world.view(), h)
}

fn points_in(world: &HostView, h: &LancetHandles) -> Result<JointPoints, SimError> {
    let l = &h.local;
    Ok(JointPoints {
        m0: seed_point(world, h, h.link2, l.m0_on_2, "link 2")?,
        m: seed_point(world, h, h.link2, l.m_on_2, "link 2")?,
        f: seed_point(world, h, h.link3, l.f_on_3, "link 3")?,
        b: seed_point(world, h, h.slider, l.b_on_5, "slider")?,
        a: seed_point(world, h, h.link4, l.a_on_4, "link 4")?,
        a0: seed_point(world, h, h.link6, l.a0_on_6, "link 6")?,
        n: seed_point(world, h, h.link3, l.n_on_3, "link 3")?,
    })
}

/// Rotation of a body from its neutral orientation (= the frame's), rad.
fn body_rotation(world: &HostView, handles: &LancetHandles, h: RigidBodyHandle, what: &'static str) -> Result<f64, SimError> {
    let angle = body(world, h, what)?.rotation().angle() - handles.placement.rotation.angle();
    finite(wrap(angle), what, world.time_s)
}

/// Hinge rotations from neutral, rad, order [M0, M, F, A, A0, B].
///
/// # Errors
/// As [`measured_du_um`].
pub fn hinge_rotations_rad<W: LancetHost + ?Sized>(world: &W, h: &LancetHandles) -> Result<[f64; 6], SimError> {
    rotations_in(&world.view(), h)
}

fn rotations_in(world: &HostView, h: &LancetHandles) -> Result<[f64; 6], SimError> {
    let p2 = body_rotation(world, h, h.link2, "link 2")?;
    let p3 = body_rotation(world, h, h.link3, "link 3")?;
    let p4 = body_rotation(world, h, h.link4, "link 4")?;
    let p6 = body_rotation(world, h, h.link6, "link 6")?;
    let p5 = body_rotation(world, h, h.slider, "slider")?;
    Ok([p2, wrap(p3 - p2), wrap(p4 - p3), wrap(p6 - p4), -p6, wrap(p4 - p5)])
}

/// Force of the actuator on B along the seed's −y, mN (pulling the cable is positive).
///
/// Sum of the prismatic motor's force and any user force on the slider. The motor impulse
/// Rapier reports is that of the **last substep** and acts on body 1 (the frame) along the
/// axis (+y), i.e. it equals −(force on the slider along +y): divide by the substep, not dt.
///
/// # Errors
/// As [`measured_du_um`].
pub fn actuator_force_mn<W: LancetHost + ?Sized>(world: &W, h: &impl InputHandles) -> Result<f64, SimError> {
    force_in(&world.view(), h)
}

fn force_in(world: &HostView, h: &impl InputHandles) -> Result<f64, SimError> {
    let joint = world.impulse_joints.get(h.input_joint()).ok_or(SimError::MissingHandle { what: "input joint" })?;
    let motor_un = joint.data.motors[JointAxis::LinX as usize].impulse / world.substep_dt_us();
    let axis_world = h.seed_placement().rotation * Vector::new(0.0, 1.0);
    let user_un = -body(world, h.slider_body(), "slider")?.user_force().dot(axis_world);
    finite(units::un_to_mn(motor_un + user_un), "actuator force", world.time_s)
}

/// Largest gap between the two bodies' copies of any joint point, and the slider's offset from
/// the slide axis, µm. Tree joints close exactly (reduced coordinates); A0, B and the slot are
/// the impulse-joint closures whose error this measures.
///
/// # Errors
/// As [`measured_du_um`].
pub fn loop_residual_um<W: LancetHost + ?Sized>(world: &W, h: &LancetHandles) -> Result<f64, SimError> {
    residual_in(&world.view(), h)
}

fn residual_in(world: &HostView, h: &LancetHandles) -> Result<f64, SimError> {
    let l = &h.local;
    let gap = |b1, p1, b2, p2, what| -> Result<f64, SimError> { Ok((seed_point(world, h, b1, p1, what)? - seed_point(world, h, b2, p2, what)?).norm()) };
    let pairs = [
        gap(h.link2, l.m0_on_2, h.frame, l.m0_on_frame, "M0")?,
        gap(h.link2, l.m_on_2, h.link3, l.m_on_3, "M")?,
        gap(h.link3, l.f_on_3, h.link4, l.f_on_4, "F")?,
        gap(h.link4, l.a_on_4, h.link6, l.a_on_6, "A")?,
        gap(h.link6, l.a0_on_6, h.frame, l.a0_on_frame, "A0")?,
        gap(h.link4, l.b_on_4, h.slider, l.b_on_5, "B")?,
        (seed_point(world, h, h.slider, l.b_on_5, "slider")?.x - l.b0_on_frame[0]).abs(),
    ];
    Ok(pairs.into_iter().fold(0.0, f64::max))
}

/// The whole snapshot.
///
/// # Errors
/// As [`measured_du_um`].
pub fn read_state<W: LancetHost + ?Sized>(world: &W, h: &LancetHandles) -> Result<LancetState, SimError> {
    let world = world.view();
    let slider = body(&world, h.slider, "slider")?;
    let axis_world = h.placement.rotation * Vector::new(0.0, 1.0);
    let rate_um_per_us = slider.linvel().dot(axis_world);
    let du_um = du_in(&world, h)?;
    Ok(LancetState {
        time_s: world.time_s,
        du_um,
        du_rate_um_per_s: finite(rate_um_per_us * 1e6, "slider velocity", world.time_s)?,
        points: points_in(&world, h)?,
        hinge_rotations_rad: rotations_in(&world, h)?,
        actuator_force_mn: force_in(&world, h)?,
        force_du_um: du_um,
        loop_residual_um: residual_in(&world, h)?,
        k_mn_um_per_rad: h.k_un_um_per_rad * 1e-3,
    })
}

/// Largest linear (µm/µs) and angular (rad/µs) speed of the five moving bodies.
///
/// # Errors
/// [`SimError::MissingHandle`].
pub fn max_speeds<W: LancetHost + ?Sized>(world: &W, h: &LancetHandles) -> Result<(f64, f64), SimError> {
    let world = world.view();
    let mut v_max: f64 = 0.0;
    let mut w_max: f64 = 0.0;
    for b in [h.link2, h.link3, h.link4, h.link6, h.slider] {
        let rb = body(&world, b, "link")?;
        v_max = v_max.max(rb.linvel().length());
        w_max = w_max.max(rb.angvel().abs());
    }
    Ok((v_max, w_max))
}

/// Medium damping for one step: every link velocity v ← v / (1 + c·dt), which is drag m·c·v and
/// I·c·ω on every body (mass-proportional damping). Rapier's per-body damping does not act on
/// multibody links, so the multibody's generalised velocities are scaled instead: the velocity
/// field is linear in them, and the loop constraints are homogeneous, so they stay satisfied.
///
/// # Errors
/// [`SimError::MissingHandle`].
pub fn apply_medium_damping<W: LancetHost + ?Sized>(world: &mut W, h: &LancetHandles) -> Result<(), SimError> {
    if h.medium_damping_per_us == 0.0 {
        return Ok(());
    }
    let world = world.sets();
    let scale = 1.0 / (1.0 + h.medium_damping_per_us * world.params.dt);
    let (mb, _) = world.multibody_joints.get_mut(h.hinges.m0).ok_or(SimError::MissingHandle { what: "multibody" })?;
    mb.generalized_velocity_mut().scale_mut(scale);
    Ok(())
}

/// What [`after_step`] needs from before the step: the Δu Rapier computes the step's joint
/// impulses from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreStep {
    /// Δu at the start of the step, µm.
    pub du_um: f64,
}

/// Call right before your `PhysicsPipeline::step`: records the pre-step Δu (see
/// [`LancetState::force_du_um`]).
///
/// # Errors
/// As [`measured_du_um`].
pub fn before_step<W: LancetHost + ?Sized>(world: &W, h: &LancetHandles) -> Result<PreStep, SimError> {
    Ok(PreStep { du_um: measured_du_um(world, h)? })
}

/// Call right after your `PhysicsPipeline::step`: applies the medium damping
/// ([`apply_medium_damping`]) and reads the state, with `force_du_um` from `pre`.
///
/// # Errors
/// As [`read_state`]; [`SimError::NonFinite`] when the step diverged.
pub fn after_step<W: LancetHost + ?Sized>(world: &mut W, h: &LancetHandles, pre: PreStep) -> Result<LancetState, SimError> {
    apply_medium_damping(world, h)?;
    let mut state = read_state(world, h)?;
    state.force_du_um = pre.du_um;
    Ok(state)
}

/// Steps a [`LancetWorld`] once: [`before_step`], [`LancetWorld::step`], [`after_step`].
///
/// # Errors
/// As [`read_state`]; [`SimError::NonFinite`] when the step diverged.
pub fn step_lancet(world: &mut LancetWorld, h: &LancetHandles) -> Result<LancetState, SimError> {
    let pre = before_step(world, h)?;
    world.step();
    after_step(world, h, pre)
}
