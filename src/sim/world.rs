//! The bundle of Rapier sets, pipeline and parameters: one struct with public fields, so scene
//! code can insert its own bodies and colliders into the same world.

use rapier2d_f64::prelude::*;

use crate::sim::config::StepSettings;
use crate::sim::error::SimError;
use crate::units;

/// Everything Rapier needs to step one 2D world, in µm, ng, µs (force µN). No gravity.
pub struct LancetWorld {
    /// Integration parameters (dt in µs).
    pub params: IntegrationParameters,
    /// The physics pipeline.
    pub pipeline: PhysicsPipeline,
    /// Island manager.
    pub islands: IslandManager,
    /// Broad phase.
    pub broad_phase: BroadPhaseBvh,
    /// Narrow phase (contact pairs, for the scene's contact forces).
    pub narrow_phase: NarrowPhase,
    /// Rigid bodies.
    pub bodies: RigidBodySet,
    /// Colliders.
    pub colliders: ColliderSet,
    /// Impulse joints (loop closures and the prismatic input).
    pub impulse_joints: ImpulseJointSet,
    /// Multibody joints (the spanning tree).
    pub multibody_joints: MultibodyJointSet,
    /// Soft bodies (unused, required by `step`).
    pub soft_bodies: SoftBodySet,
    /// CCD solver (CCD is off: the mechanism moves far less than a collider per step).
    pub ccd: CCDSolver,
    /// Simulated time, µs.
    pub time_us: f64,
}

impl LancetWorld {
    /// An empty world with the given step settings.
    ///
    /// Velocity caps: Rapier clamps |v| per substep to 400 × `length_unit` µm/µs (4e4 µm/µs for
    /// 100 µm) and |ω| to (π/4)/dt rad/µs (1.6 rad/µs at dt = 0.5 µs); the lancet moves at
    /// < 1 µm/µs and < 0.01 rad/µs, so neither can clip (checked in `verify`, see
    /// [`LancetWorld::velocity_caps`]).
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a non-positive dt, length unit, or zero substeps.
    pub fn new(settings: StepSettings) -> Result<Self, SimError> {
        settings.validate()?;
        let params = IntegrationParameters {
            dt: units::s_to_us(settings.dt_s),
            num_solver_iterations: settings.substeps,
            length_unit: settings.length_unit_um,
            num_internal_pgs_iterations: settings.pgs_iterations,
            // No CCD: nothing in the mechanism is fast or thin compared to its motion per step.
            max_ccd_substeps: 0,
            ..IntegrationParameters::default()
        };
        Ok(LancetWorld {
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            time_us: 0.0,
        })
    }

    /// Advances the world by one step of `params.dt` µs with no gravity.
    pub fn step(&mut self) {
        self.pipeline.step(
            Vector::ZERO,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        self.time_us += self.params.dt;
    }

    /// A step of zero length: Rapier computes mass properties and removes the fixed root's
    /// free dofs only when stepping, so this makes impulses and velocities usable at t = 0.
    pub fn settle_setup(&mut self) {
        let dt = self.params.dt;
        self.params.dt = 0.0;
        self.step();
        self.params.dt = dt;
    }

    /// Full step, s.
    pub fn dt_s(&self) -> f64 {
        units::us_to_s(self.params.dt)
    }

    /// Substep length, µs: joint impulses are per substep, so force = impulse / this.
    pub fn substep_dt_us(&self) -> f64 {
        self.params.dt / self.params.num_solver_iterations.max(1) as f64
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        units::us_to_s(self.time_us)
    }

    /// The per-substep velocity caps (linear µm/µs, angular rad/µs) Rapier applies to bodies
    /// that do not allow fast rotation.
    pub fn velocity_caps(&self) -> (f64, f64) {
        (self.params.max_linear_velocity(), std::f64::consts::FRAC_PI_4 / self.params.dt.max(f64::MIN_POSITIVE))
    }
}
