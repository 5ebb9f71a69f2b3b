//! Driving the prismatic input: a position program (cable displacement) through a stiff
//! `ForceBased` position motor, or a force program (cable tension) as a user force on the
//! slider. Both respect the configured force limit.

use rapier2d_f64::prelude::*;

use crate::sim::error::{finite, SimError};
use crate::sim::host::LancetHost;
use crate::sim::joints::LancetHandles;
use crate::sim::state::actuator_force_mn;
use crate::units;

/// The handles through which a lancet model is driven and its actuator force read: implemented
/// by the PRBM's [`LancetHandles`] and the compliant mechanism's `cm::CmHandles`, so one drive
/// serves both.
pub trait InputHandles {
    /// The prismatic input (anchor → slider, axis = seed +y).
    fn input_joint(&self) -> ImpulseJointHandle;
    /// The slider body.
    fn slider_body(&self) -> RigidBodyHandle;
    /// Where the seed frame sits in the world.
    fn seed_placement(&self) -> Pose;
    /// Mass reflected to the slider at neutral, ng: sets the position motor's damping.
    fn drive_mass_ng(&self) -> f64;
}

impl InputHandles for LancetHandles {
    fn input_joint(&self) -> ImpulseJointHandle {
        self.input
    }
    fn slider_body(&self) -> RigidBodyHandle {
        self.slider
    }
    fn seed_placement(&self) -> Pose {
        self.placement
    }
    fn drive_mass_ng(&self) -> f64 {
        self.reflected_mass_ng
    }
}

/// What the actuator does during the next step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputCommand {
    /// Hold the slider at Δu with a feed-forward rate (the motor's target velocity, so its
    /// damping does not drag on a moving target).
    Displacement {
        /// Target Δu, µm (pulling is negative).
        du_um: f64,
        /// Target dΔu/dt, µm/s.
        rate_um_per_s: f64,
    },
    /// Pull B along −y with this force (the motor is released), mN.
    Force {
        /// Cable tension, mN (pulling positive).
        force_mn: f64,
    },
}

/// A program of input commands over time.
pub trait DriveProgram {
    /// The command at time `t_s`, s.
    fn command_at(&self, t_s: f64) -> InputCommand;
}

impl<F: Fn(f64) -> InputCommand> DriveProgram for F {
    fn command_at(&self, t_s: f64) -> InputCommand {
        self(t_s)
    }
}

/// One smooth stroke Δu(t) = −(A/2)(1 − cos 2πt/T): 0 → −A → 0 over T, then rest at 0.
/// Zero velocity at both ends, so the stroke starts and stops without a jerk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineStroke {
    /// Depth A of the stroke, µm (positive; the slider moves to −A).
    pub depth_um: f64,
    /// Duration T of the whole stroke, s.
    pub period_s: f64,
}

impl CosineStroke {
    /// Δu at time t, µm.
    pub fn du_um(&self, t_s: f64) -> f64 {
        if !(0.0..=self.period_s).contains(&t_s) {
            return 0.0;
        }
        -0.5 * self.depth_um * (1.0 - (std::f64::consts::TAU * t_s / self.period_s).cos())
    }

    /// dΔu/dt at time t, µm/s.
    pub fn rate_um_per_s(&self, t_s: f64) -> f64 {
        if !(0.0..=self.period_s).contains(&t_s) {
            return 0.0;
        }
        let w = std::f64::consts::TAU / self.period_s;
        -0.5 * self.depth_um * w * (w * t_s).sin()
    }

    /// d²Δu/dt² at time t, µm/s².
    pub fn accel_um_per_s2(&self, t_s: f64) -> f64 {
        if !(0.0..=self.period_s).contains(&t_s) {
            return 0.0;
        }
        let w = std::f64::consts::TAU / self.period_s;
        -0.5 * self.depth_um * w * w * (w * t_s).cos()
    }
}

impl DriveProgram for CosineStroke {
    fn command_at(&self, t_s: f64) -> InputCommand {
        InputCommand::Displacement { du_um: self.du_um(t_s), rate_um_per_s: self.rate_um_per_s(t_s) }
    }
}

/// Applies one command to the input for the coming steps.
///
/// `stiffness_n_per_m` is the position motor's stiffness (N/m = µN/µm); its damping is set to
/// critical for the slider's mass, `force_limit_mn` caps both programs.
///
/// # Errors
/// [`SimError::MissingHandle`], or [`SimError::NonFinite`] for a non-finite command.
pub fn apply_input<W: LancetHost + ?Sized>(world: &mut W, h: &impl InputHandles, command: InputCommand, stiffness_n_per_m: f64, force_limit_mn: f64) -> Result<(), SimError> {
    // Feed-forward: the motor is soft (see `LancetConfig::drive_stiffness_n_per_m`), so its
    // target leads the program by the last measured force / stiffness: F_m = kp (Δu − target).
    let lead_um = units::mn_to_un(actuator_force_mn(world, h)?) / stiffness_n_per_m;
    let world = world.sets();
    let t = world.time_s;
    let limit_un = units::mn_to_un(force_limit_mn);
    let axis_world = h.seed_placement().rotation * Vector::new(0.0, 1.0);
    let joint = world.impulse_joints.get_mut(h.input_joint(), true).ok_or(SimError::MissingHandle { what: "input joint" })?;
    let (user_force_un, motor) = match command {
        InputCommand::Displacement { du_um, rate_um_per_s } => {
            finite(du_um, "commanded Δu", t)?;
            finite(rate_um_per_s, "commanded rate", t)?;
            // Critical damping of the motor against the mechanism's reflected mass; the target
            // velocity is the program's rate, so the damper does not drag on a moving target.
            let damping = 2.0 * (stiffness_n_per_m * h.drive_mass_ng()).sqrt();
            (0.0, (du_um - lead_um, rate_um_per_s * 1e-6, stiffness_n_per_m, damping))
        }
        InputCommand::Force { force_mn } => {
            finite(force_mn, "commanded force", t)?;
            let f = units::mn_to_un(force_mn).clamp(-limit_un, limit_un);
            (f, (0.0, 0.0, 0.0, 0.0))
        }
    };
    joint.data.set_motor(JointAxis::LinX, motor.0, motor.1, motor.2, motor.3);
    // A motor with zero stiffness and damping is a rigid velocity lock in Rapier: release it for
    // the force program by allowing it no force at all.
    let motor_limit_un = if matches!(command, InputCommand::Force { .. }) { 0.0 } else { limit_un };
    joint.data.set_motor_max_force(JointAxis::LinX, motor_limit_un);
    let slider = world.bodies.get_mut(h.slider_body()).ok_or(SimError::MissingHandle { what: "slider" })?;
    slider.reset_forces(true);
    // The cable pulls B along −y.
    slider.add_force(-axis_world * user_force_un, true);
    Ok(())
}
