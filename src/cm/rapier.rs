//! The compliant mechanism in a Rapier world: [`insert_cm_lancet`] builds the chain model
//! ([`crate::cm::chain`]) as one reduced-coordinate multibody with the links, [`read_state`]
//! reads it back, [`step_cm`] steps it. The handles play the same roles as
//! [`crate::sim::LancetHandles`] (links, tip and blade colliders, link outlines, the input) and
//! implement [`crate::sim::InputHandles`], so [`crate::sim::apply_input`] and
//! [`crate::sim::actuator_force_mn`] drive and read both models.
//!
//! Every chain joint is a multibody pin-slot joint (free: translation along the beam's tangent,
//! rotation) with two implicit springs, `set_spring(LinX, E A/(L/n))` and
//! `set_spring(AngX, E I/(L/n))`: no motor, so no `ForceBased`/`AccelerationBased` question and
//! no half-stiffness quirk of impulse-joint motors on multibody links. The closures are impulse
//! joints on the `anchor` body, as in the PRBM model: a weld (fixed joint) of the A0 beam's end
//! piece, and the prismatic input. Joint anchors are body-local; every body sits at its centre of
//! mass with the frame's rotation at neutral, so every spring rests at 0.
//!
//! Rapier units inside: µm, ng, µs (force µN, stiffness µN/µm and µN·µm/rad).

use nalgebra::{DVector, Isometry2, Point2, Vector2};
use rapier2d_f64::prelude::*;
use serde::Serialize;

use crate::cm::chain::{joint_frames, ChainBody, ChainJoint, ChainPose, CmModel, A0_END, LINK_BODIES};
use crate::cm::CmError;
use crate::design::flexures::Flexures;
use crate::kinematics::{wrap, JointPoints, Linkage};
use crate::sim::bodies::{LinkBody, MassProps};
use crate::sim::config::LancetConfig;
use crate::sim::drive::InputHandles;
use crate::sim::error::SimError;
use crate::sim::joints::{input_joint, insert_link_colliders, local_points, LocalPoints};
use crate::sim::state::{actuator_force_mn, LancetState};
use crate::sim::world::LancetWorld;
use crate::units;

/// Everything needed to drive and read the compliant lancet inserted in a world.
#[derive(Debug, Clone)]
pub struct CmHandles {
    /// The frame (link 1, fixed, the multibody's root).
    pub frame: RigidBodyHandle,
    /// A second fixed body at the frame's pose carrying the closures (weld and input).
    pub anchor: RigidBodyHandle,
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
    /// Every Rapier body of the chain model, by [`CmModel::bodies`] index (the frame included).
    pub chain_bodies: Vec<RigidBodyHandle>,
    /// The chain joints of each hinge [M0, M, F, A, A0, B], in order along the beam.
    pub chains: [Vec<MultibodyJointHandle>; 6],
    /// Every chain joint, by [`CmModel::joints`] index.
    pub joints: Vec<MultibodyJointHandle>,
    /// The weld of the A0 beam's end piece to the anchor (loop closure).
    pub weld: ImpulseJointHandle,
    /// The prismatic input (anchor → slider, axis = seed +y); its motor impulse is the actuator force.
    pub input: ImpulseJointHandle,
    /// The ball at the tip N.
    pub tip_collider: ColliderHandle,
    /// The blade of link 3 from F to N.
    pub blade_collider: ColliderHandle,
    /// Outline colliders of links 2, 3, 4, 6 and the slider.
    pub link_colliders: [ColliderHandle; 5],
    /// Where the seed frame sits in the world.
    pub placement: Pose,
    /// Pin positions on each link body (as the PRBM model's).
    pub local: LocalPoints,
    /// Neutral slider coordinate u0, µm.
    pub u0_um: f64,
    /// Outlines and mass properties of the five links (as [`crate::sim::LancetHandles::bodies`]).
    pub bodies: [LinkBody; 5],
    /// Medium damping c, 1/µs, applied by [`step_cm`].
    pub medium_damping_per_us: f64,
    /// Mass reflected to the slider at neutral (links + slider, the PRBM's), ng; sets the drive's damping.
    pub reflected_mass_ng: f64,
    /// The chain model the world was built from.
    pub model: CmModel,
}

impl InputHandles for CmHandles {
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

fn rapier_pose(iso: &Isometry2<f64>) -> Pose {
    Pose::new(Vector::new(iso.translation.x, iso.translation.y), iso.rotation.angle())
}

/// A dynamic body at `placement` · (its COM), with the given mass properties and no sleeping.
pub fn dynamic(world: &mut LancetWorld, placement: &Pose, mass: &MassProps) -> RigidBodyHandle {
    let rb = RigidBodyBuilder::dynamic()
        .pose(*placement * Pose::from_translation(Vector::new(mass.com_um.x, mass.com_um.y)))
        .additional_mass_properties(MassProperties::new(Vector::ZERO, mass.mass_ng, mass.inertia_ng_um2))
        .can_sleep(false)
        .build();
    world.bodies.insert(rb)
}

fn from_cm(e: CmError) -> SimError {
    match e {
        CmError::Kinematics(k) => SimError::Kinematics(k),
        CmError::Statics(s) => SimError::Statics(s),
        other => SimError::InvalidConfig { field: "flexures", problem: other.to_string() },
    }
}

/// Inserts the compliant lancet into `world` with the seed frame at `placement`, at the neutral
/// pose, the input's position motor holding Δu = 0.
///
/// # Errors
/// [`SimError::InvalidConfig`] for a bad config or a beam wider than the links,
/// [`SimError::Kinematics`] if the neutral pose fails, [`SimError::TreeJointRejected`] if
/// Rapier refuses a chain joint.
pub fn insert_cm_lancet(world: &mut LancetWorld, linkage: &Linkage, flexures: &Flexures, config: &LancetConfig, placement: Pose) -> Result<CmHandles, SimError> {
    config.validate()?;
    let model = CmModel::new(linkage, flexures, config).map_err(from_cm)?;
    let frame = world.bodies.insert(RigidBodyBuilder::fixed().pose(placement).build());
    let mut chain_bodies = vec![frame];
    for b in &model.bodies[1..] {
        chain_bodies.push(dynamic(world, &placement, &b.mass));
    }
    let link = |i: usize| chain_bodies[LINK_BODIES[i]];
    let (link2, link3, link4, link6, slider) = (link(0), link(1), link(2), link(3), link(4));
    let (link_colliders, blade_collider, tip_collider) =
        insert_link_colliders(&mut world.colliders, &mut world.bodies, &model.pose0, &model.links, [link2, link3, link4, link6, slider], config)?;
    let joints = insert_chain_joints(world, &model.bodies, &model.joints, &chain_bodies)?;
    let chains = std::array::from_fn(|h| model.hinge_joints[h].iter().map(|&j| joints[j]).collect());
    let anchor = world.bodies.insert(RigidBodyBuilder::fixed().pose(placement).build());
    let weld_local = model.weld_point_um.coords - model.body_origin(A0_END);
    let weld_joint = FixedJointBuilder::new()
        .local_frame1(Pose::from_translation(Vector::new(weld_local.x, weld_local.y)))
        .local_frame2(Pose::from_translation(Vector::new(model.weld_point_um.x, model.weld_point_um.y)))
        .contacts_enabled(false);
    let weld = world.impulse_joints.insert(chain_bodies[A0_END], anchor, weld_joint, true);
    let local = local_points(&model.pose0, &model.links);
    let input = world.impulse_joints.insert(anchor, slider, input_joint(&local, config), true);
    let reflected_mass_ng = crate::sim::dynamics::reflected_mass_ng(linkage, &model.links, 0.0)?;
    let handles = CmHandles {
        frame,
        anchor,
        link2,
        link3,
        link4,
        link6,
        slider,
        chain_bodies,
        chains,
        joints,
        weld,
        input,
        tip_collider,
        blade_collider,
        link_colliders,
        placement,
        local,
        u0_um: linkage.design.u0_um,
        bodies: model.links,
        medium_damping_per_us: config.medium_damping_per_s * 1e-6,
        reflected_mass_ng,
        model,
    };
    world.settle_setup();
    Ok(handles)
}

/// Chain joints as multibody pin-slot joints with their two implicit springs, between the Rapier
/// bodies `handles` (one per model body, same order); returns the joint handles in order.
///
/// # Errors
/// [`SimError::TreeJointRejected`] if Rapier refuses a joint.
pub fn insert_chain_joints(world: &mut LancetWorld, bodies: &[ChainBody], joints: &[ChainJoint], handles: &[RigidBodyHandle]) -> Result<Vec<MultibodyJointHandle>, SimError> {
    let mut out = Vec::with_capacity(joints.len());
    for jt in joints {
        let (f1, f2) = joint_frames(bodies, jt);
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PIN_SLOT_AXES).local_frame1(rapier_pose(&f1)).local_frame2(rapier_pose(&f2)).contacts_enabled(false);
        let name = crate::design::flexures::HINGE_NAMES[jt.hinge];
        let h = world.multibody_joints.insert(handles[jt.parent], handles[jt.child], joint, true).ok_or(SimError::TreeJointRejected { joint: name })?;
        let (mb, link_id) = world.multibody_joints.get_mut(h).ok_or(SimError::MissingHandle { what: "chain joint" })?;
        let link = mb.link_mut(link_id).ok_or(SimError::MissingHandle { what: "chain link" })?;
        link.joint.set_spring(JointAxis::LinX as usize, units::mn_to_un(jt.k_axial_mn_per_um), 0.0);
        link.joint.set_spring(JointAxis::AngX as usize, units::mn_to_un(jt.k_bend_mn_um_per_rad), 0.0);
        out.push(h);
    }
    Ok(out)
}

/// Rotations and axial strains of one hinge's chain joints, in order along the beam.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainState {
    /// Joint rotations θ_k, rad.
    pub rotations_rad: Vec<f64>,
    /// Axial strains e_k / (L/n), dimensionless.
    pub axial_strains: Vec<f64>,
}

/// A snapshot of the simulated compliant lancet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CmState {
    /// What the PRBM model reports too: Δu, joint points (each pivot as carried by the link the
    /// PRBM read-back uses: M0, M by link 2, F, N by link 3, A by link 4, A0 by link 6, B by the
    /// slider), link relative rotations, actuator force, loop residual (weld gap and slider
    /// offset), k (the mean eq. 1 stiffness of the six beams).
    pub lancet: LancetState,
    /// Per hinge [M0, M, F, A, A0, B].
    pub chains: [ChainState; 6],
    /// Axis drift of each hinge (second link's copy of the pivot minus the first's), µm.
    pub axis_drift_um: [[f64; 2]; 6],
    /// All chain coordinates [e₀ (µm), θ₀ (rad), …] as [`CmModel`] orders them.
    #[serde(skip)]
    pub q: DVector<f64>,
}

fn finite(x: f64, what: &'static str, t: f64) -> Result<f64, SimError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(SimError::NonFinite { what, time_s: t })
    }
}

/// The chain coordinates read from the multibody, [`CmModel`] order.
///
/// # Errors
/// [`SimError::MissingHandle`] or [`SimError::NonFinite`].
pub fn chain_coordinates(world: &LancetWorld, h: &CmHandles) -> Result<DVector<f64>, SimError> {
    let mut q = DVector::zeros(h.model.ndofs());
    for (j, &jh) in h.joints.iter().enumerate() {
        let (mb, link_id) = world.multibody_joints.get(jh).ok_or(SimError::MissingHandle { what: "chain joint" })?;
        let c = mb.link(link_id).ok_or(SimError::MissingHandle { what: "chain link" })?.joint.coords();
        q[CmModel::axial_dof(j)] = finite(c[0], "chain axial coordinate", world.time_s())?;
        q[CmModel::rotation_dof(j)] = finite(c[2], "chain rotation", world.time_s())?;
    }
    Ok(q)
}

/// Every body's pose as Rapier has it, in the seed frame (the form [`CmModel::forward`] returns).
///
/// # Errors
/// [`SimError::MissingHandle`] or [`SimError::NonFinite`].
pub fn body_poses(world: &LancetWorld, h: &CmHandles) -> Result<Vec<Isometry2<f64>>, SimError> {
    let inv = h.placement.inverse();
    h.chain_bodies
        .iter()
        .enumerate()
        .map(|(i, &b)| {
            let rb = world.bodies.get(b).ok_or(SimError::MissingHandle { what: "chain body" })?;
            let p = inv * *rb.position();
            let (x, y, a) = (p.translation.x, p.translation.y, p.rotation.angle());
            let t = world.time_s();
            let _ = i;
            Ok(Isometry2::new(Vector2::new(finite(x, "body position", t)?, finite(y, "body position", t)?), finite(a, "body angle", t)?))
        })
        .collect()
}

/// Largest closure error, µm: the weld's gap and its angle times the end piece's length, and the
/// slider's offset from its axis (the tree joints close exactly).
fn loop_residual_um(h: &CmHandles, poses: &[Isometry2<f64>]) -> f64 {
    let m = &h.model;
    let weld = poses[A0_END] * Point2::from(m.weld_point_um - m.bodies[A0_END].mass.com_um);
    let piece = (m.weld_point_um - m.bodies[A0_END].mass.com_um).norm();
    let b = poses[LINK_BODIES[4]] * Point2::from(m.pose0.b - m.bodies[LINK_BODIES[4]].mass.com_um);
    let gaps = [(weld - m.weld_point_um).norm(), wrap(poses[A0_END].rotation.angle()).abs() * piece, (b.x - m.pose0.b.x).abs()];
    gaps.into_iter().fold(0.0, f64::max)
}

/// The whole snapshot.
///
/// # Errors
/// [`SimError::MissingHandle`] or [`SimError::NonFinite`].
pub fn read_state(world: &LancetWorld, h: &CmHandles) -> Result<CmState, SimError> {
    let poses = body_poses(world, h)?;
    let q = chain_coordinates(world, h)?;
    let m = &h.model;
    let pose = ChainPose { bodies: poses.clone(), centres: Vec::new(), axes: Vec::new() };
    let at = |body: usize, p: Point2<f64>| pose.carried(m, body, p);
    let p0 = &m.pose0;
    let [l2, l3, l4, l6, l5] = LINK_BODIES;
    let points = JointPoints { m0: at(l2, p0.m0), m: at(l2, p0.m), f: at(l3, p0.f), b: at(l5, p0.b), a: at(l4, p0.a), a0: at(l6, p0.a0), n: at(l3, p0.n) };
    let slider = world.bodies.get(h.slider).ok_or(SimError::MissingHandle { what: "slider" })?;
    let axis_world = h.placement.rotation * Vector::new(0.0, 1.0);
    let du_um = points.b.y - h.u0_um;
    let k_mean = m.beams.iter().map(|b| b.flexure.eq1_stiffness_mn_um_per_rad()).sum::<f64>() / 6.0;
    let lancet = LancetState {
        time_s: world.time_s(),
        du_um,
        du_rate_um_per_s: finite(slider.linvel().dot(axis_world) * 1e6, "slider velocity", world.time_s())?,
        points,
        hinge_rotations_rad: m.hinge_rotations(&pose).map(wrap),
        actuator_force_mn: actuator_force_mn(world, h)?,
        force_du_um: du_um,
        loop_residual_um: loop_residual_um(h, &poses),
        k_mn_um_per_rad: k_mean,
    };
    let chains = std::array::from_fn(|hinge| {
        let js = &m.hinge_joints[hinge];
        ChainState {
            rotations_rad: js.iter().map(|&j| q[CmModel::rotation_dof(j)]).collect(),
            axial_strains: js.iter().map(|&j| q[CmModel::axial_dof(j)] / m.joints[j].element_um).collect(),
        }
    });
    let axis_drift_um = m.axis_drift_um(&pose).map(|d| [d.x, d.y]);
    Ok(CmState { lancet, chains, axis_drift_um, q })
}

/// Medium damping for one step: the multibody's generalised velocities scaled by 1/(1 + c·dt),
/// mass-proportional damping of every body, links and segments (as [`crate::sim::state::apply_medium_damping`]).
///
/// # Errors
/// [`SimError::MissingHandle`].
pub fn apply_medium_damping(world: &mut LancetWorld, h: &CmHandles) -> Result<(), SimError> {
    if h.medium_damping_per_us == 0.0 {
        return Ok(());
    }
    let scale = 1.0 / (1.0 + h.medium_damping_per_us * world.params.dt);
    let first = *h.joints.first().ok_or(SimError::MissingHandle { what: "chain joint" })?;
    let (mb, _) = world.multibody_joints.get_mut(first).ok_or(SimError::MissingHandle { what: "multibody" })?;
    mb.generalized_velocity_mut().scale_mut(scale);
    Ok(())
}

/// Steps the world once (with the medium damping) and reads the state, recording the pre-step
/// Δu as `force_du_um` (Rapier's joint impulses come from the pose at the start of the step).
///
/// # Errors
/// As [`read_state`]; [`SimError::NonFinite`] when the step diverged.
pub fn step_cm(world: &mut LancetWorld, h: &CmHandles) -> Result<CmState, SimError> {
    let before = body_poses(world, h)?;
    let b0 = h.model.pose0.b;
    let slider = LINK_BODIES[4];
    let du_before = (before[slider] * Point2::from(b0 - h.model.bodies[slider].mass.com_um)).y - h.u0_um;
    world.step();
    apply_medium_damping(world, h)?;
    let mut state = read_state(world, h)?;
    state.lancet.force_du_um = du_before;
    Ok(state)
}
