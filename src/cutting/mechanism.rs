//! The seam between the stroke loop and the lancet's model: the loop asks [`MechanismHandles`]
//! for the link bodies and colliders (the same names for both models), the measured Δu, the
//! state, each link's own joint points (for the clearance), the stored elastic energy, the
//! kinetic energy and the input force of the loaded equilibrium; the model answers.
//!
//! * PRBM ([`crate::sim`]): rigid links on ideal pivots, six torsion springs; the loaded
//!   equilibrium is the closed-form virtual work F_m = −dU/du + Σ F·dP/du + Σ τ dθ/du.
//! * CM ([`crate::cm`]): the design's `[flexures]` as chains of beam elements in the same
//!   multibody; its links are not at the closed-form pose under load (the tip gives sideways),
//!   the stored energy is the chain's strain energy ½ qᵀ K q, and the loaded equilibrium is the
//!   CM's own static solve ([`crate::cm::statics`], no Rapier) at the Δu Rapier computed the
//!   force from, with every acting load as a dead point load.
//!
//! Units: Rapier's inside (µm, ng, µs, µN), mN, µm, nJ outside.

use nalgebra::{Point2, Vector2};
use rapier2d_f64::prelude::*;

use crate::cm::chain::{ChainPose, CmModel, LINK_BODIES};
use crate::cm::statics::{solve, CmSolution, Loads, PointLoad};
use crate::cm::{self, CmHandles};
use crate::cutting::contacts::DevicePart;
use crate::kinematics::{point_velocity_at, JointPoints, Linkage, MovingLink, Rates};
use crate::scene::{LinkJoints, MechanismModel};
use crate::sim::{self, InputHandles, LancetConfig, LancetHandles, LancetState, LancetWorld, SimError};
use crate::statics::{virtual_work_input_force, HingeSet};
use crate::units;

/// A load on the device: the part, the force (µN) at a point (µm) and a torque (µN·µm), in the
/// frame the caller says.
pub type PartLoad = (DevicePart, Vector2<f64>, Point2<f64>, f64);

/// Which model, with its own handles.
#[derive(Debug, Clone)]
pub enum Mechanism {
    /// The pseudo-rigid-body model.
    Prbm(LancetHandles),
    /// The compliant mechanism, with the last loaded static solution (the next one's start).
    Cm(Box<CmHandles>, Option<Box<CmSolution>>),
}

/// The lancet in a scene world: the bodies and colliders every model has, by the same names,
/// and the model behind them.
#[derive(Debug, Clone)]
pub struct MechanismHandles {
    /// Link 2, M0M.
    pub link2: RigidBodyHandle,
    /// Link 3, MF with the tip N.
    pub link3: RigidBodyHandle,
    /// Link 4, the ternary plate ABF.
    pub link4: RigidBodyHandle,
    /// Link 6, AA0.
    pub link6: RigidBodyHandle,
    /// Link 5, the slider.
    pub slider: RigidBodyHandle,
    /// The ball at the tip N.
    pub tip_collider: ColliderHandle,
    /// The blade of link 3 from F to N.
    pub blade_collider: ColliderHandle,
    /// Outline colliders of links 2, 3, 4, 6 and the slider.
    pub link_colliders: [ColliderHandle; 5],
    /// Medium damping c, 1/µs.
    pub medium_damping_per_us: f64,
    /// The model.
    pub mechanism: Mechanism,
}

/// What the stroke loop reads after a step.
#[derive(Debug, Clone)]
pub struct MechanismState {
    /// The fields both models report (Δu, joint points, hinge rotations, actuator force, …).
    pub lancet: LancetState,
    /// The joint points as each link's body carries them, seed frame (the same four for the PRBM).
    pub links: LinkJoints,
    /// Elastic energy stored in the hinges, nJ: ½ k Σ Δθ² (PRBM, six hinges) or the chain's
    /// strain energy ½ qᵀ K q (CM).
    pub hinge_energy_nj: f64,
}

impl MechanismHandles {
    /// Inserts the scene's model into `world` at `placement`.
    ///
    /// # Errors
    /// [`SimError`] from [`sim::insert_lancet`] or [`cm::insert_cm_lancet`].
    pub fn insert(world: &mut LancetWorld, model: MechanismModel, linkage: &Linkage, config: &LancetConfig, placement: Pose) -> Result<Self, SimError> {
        Ok(match model {
            MechanismModel::Prbm => {
                let l = sim::insert_lancet(world, linkage, config, placement)?;
                MechanismHandles {
                    link2: l.link2,
                    link3: l.link3,
                    link4: l.link4,
                    link6: l.link6,
                    slider: l.slider,
                    tip_collider: l.tip_collider,
                    blade_collider: l.blade_collider,
                    link_colliders: l.link_colliders,
                    medium_damping_per_us: l.medium_damping_per_us,
                    mechanism: Mechanism::Prbm(l),
                }
            }
            MechanismModel::Cm => {
                let h = cm::insert_cm_lancet(world, linkage, &linkage.design.flexures, config, placement)?;
                MechanismHandles {
                    link2: h.link2,
                    link3: h.link3,
                    link4: h.link4,
                    link6: h.link6,
                    slider: h.slider,
                    tip_collider: h.tip_collider,
                    blade_collider: h.blade_collider,
                    link_colliders: h.link_colliders,
                    medium_damping_per_us: h.medium_damping_per_us,
                    mechanism: Mechanism::Cm(Box::new(h), None),
                }
            }
        })
    }

    /// Which model this is.
    pub fn model(&self) -> MechanismModel {
        match self.mechanism {
            Mechanism::Prbm(_) => MechanismModel::Prbm,
            Mechanism::Cm(..) => MechanismModel::Cm,
        }
    }

    fn input(&self) -> &dyn InputHandles {
        match &self.mechanism {
            Mechanism::Prbm(l) => l,
            Mechanism::Cm(h, _) => h.as_ref(),
        }
    }

    /// Slider displacement from u0 along the seed's y, µm.
    ///
    /// # Errors
    /// [`SimError::MissingHandle`] or [`SimError::NonFinite`].
    pub fn measured_du_um(&self, world: &LancetWorld) -> Result<f64, SimError> {
        match &self.mechanism {
            Mechanism::Prbm(l) => sim::measured_du_um(world, l),
            Mechanism::Cm(h, _) => Ok(cm::read_state(world, h)?.lancet.du_um),
        }
    }

    /// Kinetic energy of every moving body (links, slider and, for the CM, the beam segments), µN·µm.
    pub fn kinetic_energy_un_um(&self, world: &LancetWorld) -> f64 {
        let kinetic = |h: &RigidBodyHandle, mass_ng: f64, inertia_ng_um2: f64| {
            world.bodies.get(*h).map_or(0.0, |rb| 0.5 * mass_ng * rb.linvel().length_squared() + 0.5 * inertia_ng_um2 * rb.angvel() * rb.angvel())
        };
        match &self.mechanism {
            Mechanism::Prbm(l) => [l.link2, l.link3, l.link4, l.link6, l.slider].iter().zip(l.bodies.iter()).map(|(h, b)| kinetic(h, b.mass.mass_ng, b.mass.inertia_ng_um2)).sum(),
            Mechanism::Cm(h, _) => h.chain_bodies.iter().zip(h.model.bodies.iter()).map(|(rb, b)| kinetic(rb, b.mass.mass_ng, b.mass.inertia_ng_um2)).sum(),
        }
    }

    /// The medium damping of one step (every generalised velocity scaled by 1/(1 + c dt)).
    ///
    /// # Errors
    /// [`SimError::MissingHandle`].
    pub fn apply_medium_damping(&self, world: &mut LancetWorld) -> Result<(), SimError> {
        match &self.mechanism {
            Mechanism::Prbm(l) => sim::state::apply_medium_damping(world, l),
            Mechanism::Cm(h, _) => cm::apply_medium_damping(world, h),
        }
    }

    /// The state after a step.
    ///
    /// # Errors
    /// [`SimError::MissingHandle`] or [`SimError::NonFinite`].
    pub fn read_state(&self, world: &LancetWorld) -> Result<MechanismState, SimError> {
        match &self.mechanism {
            Mechanism::Prbm(l) => {
                let lancet = sim::read_state(world, l)?;
                let hinge_energy_nj = crate::energy::prbm_energy(&lancet.hinge_rotations_rad, lancet.k_mn_um_per_rad, HingeSet::Six);
                Ok(MechanismState { lancet, links: LinkJoints::rigid(lancet.points), hinge_energy_nj })
            }
            Mechanism::Cm(h, _) => {
                let s = cm::read_state(world, h)?;
                let pose = chain_pose(world, h)?;
                Ok(MechanismState { lancet: s.lancet, links: cm_link_joints(&h.model, &pose), hinge_energy_nj: h.model.strain_energy_nj(&s.q) })
            }
        }
    }

    /// The input force of the loaded equilibrium at `state.force_du_um` (the Δu Rapier computed
    /// the actuator force from) under `loads` (vessel frame), mN: the actuator force should
    /// equal it in a quasi-static stroke.
    ///
    /// # Errors
    /// [`SimError`] outside the assembling range, or when the CM's static solve fails.
    pub fn loaded_input_force_mn(&mut self, world: &LancetWorld, linkage: &Linkage, state: &LancetState, loads: &[PartLoad], seed_from_vessel: &Pose) -> Result<f64, SimError> {
        match &mut self.mechanism {
            Mechanism::Prbm(_) => virtual_work_force_with_loads(linkage, state.force_du_um, state.k_mn_um_per_rad, loads, seed_from_vessel),
            Mechanism::Cm(h, last) => {
                let pose = chain_pose(world, h)?;
                let mut l = Loads::displacement(state.force_du_um);
                for &load in loads {
                    l.point_loads.extend(cm_point_loads(&h.model, &pose, load, seed_from_vessel));
                }
                let sol = solve(&h.model, l, last.as_deref()).map_err(|e| SimError::Measurement { what: format!("the CM's loaded static solve: {e}") })?;
                let f = sol.input_force_mn;
                *last = Some(Box::new(sol));
                Ok(f)
            }
        }
    }
}

impl InputHandles for MechanismHandles {
    fn input_joint(&self) -> ImpulseJointHandle {
        self.input().input_joint()
    }
    fn slider_body(&self) -> RigidBodyHandle {
        self.input().slider_body()
    }
    fn seed_placement(&self) -> Pose {
        self.input().seed_placement()
    }
    fn drive_mass_ng(&self) -> f64 {
        self.input().drive_mass_ng()
    }
}

/// Every body's pose as Rapier has it, as a [`ChainPose`] (seed frame).
fn chain_pose(world: &LancetWorld, h: &CmHandles) -> Result<ChainPose, SimError> {
    Ok(ChainPose { bodies: cm::rapier::body_poses(world, h)?, centres: Vec::new(), axes: Vec::new() })
}

/// The seven joint points as each link body carries them.
fn cm_link_joints(model: &CmModel, pose: &ChainPose) -> LinkJoints {
    let p0 = JointPoints::from(&model.pose0);
    let carried = |link: usize| p0.map(|p| pose.carried(model, LINK_BODIES[link], p));
    LinkJoints { link2: carried(0), link3: carried(1), link4: carried(2), link6: carried(3) }
}

/// The chain body a part's loads act on.
fn cm_body(part: DevicePart) -> usize {
    LINK_BODIES[match part.moving_link() {
        MovingLink::Link2 => 0,
        MovingLink::Link3 => 1,
        MovingLink::Link4 => 2,
        MovingLink::Link6 => 3,
        MovingLink::Slider => 4,
    }]
}

/// Lever of the force couple that stands for a torque, µm (any length: a couple's moment does
/// not depend on it).
const COUPLE_LEVER_UM: f64 = 1.0;

/// One load (µN, µm, µN·µm, vessel frame) as the static solve's dead point loads (mN, seed
/// frame, body-fixed points): the force at its point, and a torque as a couple of two opposite
/// forces τ/ℓ a lever ℓ apart.
fn cm_point_loads(model: &CmModel, pose: &ChainPose, (part, force_un, point_um, torque_un_um): PartLoad, seed_from_vessel: &Pose) -> Vec<PointLoad> {
    let body = cm_body(part);
    let p = seed_from_vessel.transform_point(Vector::new(point_um.x, point_um.y));
    let f = seed_from_vessel.transform_vector(Vector::new(force_un.x, force_un.y));
    let at = |x: f64, y: f64| model.point_at_neutral(pose, body, Point2::new(x, y));
    let mut out = vec![PointLoad { body, point0_um: at(p.x, p.y), force_mn: Vector2::new(units::un_to_mn(f.x), units::un_to_mn(f.y)) }];
    if torque_un_um != 0.0 {
        let half = 0.5 * COUPLE_LEVER_UM;
        let fy = units::un_to_mn(torque_un_um / COUPLE_LEVER_UM);
        out.push(PointLoad { body, point0_um: at(p.x + half, p.y), force_mn: Vector2::new(0.0, fy) });
        out.push(PointLoad { body, point0_um: at(p.x - half, p.y), force_mn: Vector2::new(0.0, -fy) });
    }
    out
}

/// Rotation rate of a link per unit Δu, rad/µm (eqs. 26-28 and loop I).
fn link_angular_rate(rates: &Rates, link: MovingLink) -> f64 {
    match link {
        MovingLink::Link2 => rates.alpha,
        MovingLink::Link3 => rates.beta,
        MovingLink::Link4 => rates.delta,
        MovingLink::Link6 => rates.gamma,
        MovingLink::Slider => 0.0,
    }
}

/// Input force by virtual work with every acting load (force µN at a point, torque µN·µm, vessel
/// frame): F_m = −dU/du + Σ F · dP/du + Σ τ · dθ/du, mN (the PRBM's closed form).
fn virtual_work_force_with_loads(linkage: &Linkage, du_um: f64, k_mn_um_per_rad: f64, loads: &[PartLoad], seed_from_vessel: &Pose) -> Result<f64, SimError> {
    let mut f = virtual_work_input_force(linkage, du_um, k_mn_um_per_rad, Vector2::zeros(), HingeSet::Six)?;
    if loads.is_empty() {
        return Ok(f);
    }
    let (pose, rates) = (linkage.pose(du_um)?, linkage.rates(du_um, 1.0)?);
    for &(part, force_un, point, torque_un_um) in loads {
        let p = seed_from_vessel.transform_point(Vector::new(point.x, point.y));
        let force = seed_from_vessel.transform_vector(Vector::new(force_un.x, force_un.y));
        let v = point_velocity_at(&pose, &rates, part.moving_link(), Point2::new(p.x, p.y), 1.0);
        f += units::un_to_mn(force.x * v.x + force.y * v.y + torque_un_um * link_angular_rate(&rates, part.moving_link()));
    }
    Ok(f)
}
