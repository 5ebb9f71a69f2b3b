//! Building the lancet in a Rapier world: bodies, colliders, the spanning tree, the loop
//! closures, the hinge springs and the prismatic input.
//!
//! Tree (reduced coordinates, `MultibodyJointSet`): frame ─M0→ 2 ─M→ 3 ─F→ 4, and from 4 two
//! branches ─A→ 6 and ─B→ slider 5. Loop closures (`ImpulseJointSet`, on a second fixed body
//! `anchor` at the frame's pose): revolute A0 (6 → anchor) and the prismatic input P
//! (anchor → slider) along the seed's y axis.
//! Why this tree: five of the six springs are then exact implicit multibody springs, only one
//! revolute (A0, the hinge with the least elastic energy) closes a loop by impulses, and the light
//! slider rides inside the multibody, so PGS does not have to push the mechanism's reflected
//! mass through a 112 ng body (with B as an impulse joint its gap reached 0.85 µm). The input
//! stays an impulse joint whose motor impulse is the actuator force.
//!
//! Every body sits at its centre of mass with the frame's rotation at the neutral pose, so a
//! revolute joint's coordinate *is* the hinge rotation Δθ from neutral and every spring's rest
//! angle is 0. Springs: `set_spring` on the five tree hinges (implicit, physical k); a
//! `ForceBased` position motor (target 0) on the closure A0, see [`closure_spring`]. Never `AccelerationBased`:
//! it would scale k by the inertia.

use nalgebra::Point2;
use rapier2d_f64::prelude::*;
use serde::Serialize;

use crate::kinematics::Linkage;
use crate::sim::bodies::{link_bodies, LinkBody, Outline};
use crate::sim::config::LancetConfig;
use crate::sim::error::SimError;
use crate::sim::host::{check_integration_parameters, HostSets, LancetHost};
use crate::units;

/// Collision-group membership of every mechanism collider.
pub const MECHANISM_GROUP: Group = Group::GROUP_1;
/// Collision-group membership scene colliders (lumen wall, plaque) must use.
pub const SCENE_GROUP: Group = Group::GROUP_2;
/// Interaction groups of the mechanism's colliders: they touch the scene, never each other.
pub const MECHANISM_INTERACTION: InteractionGroups = InteractionGroups::new(MECHANISM_GROUP, SCENE_GROUP, InteractionTestMode::And);
/// Interaction groups for scene colliders: they touch the mechanism (and each other).
pub const SCENE_INTERACTION: InteractionGroups = InteractionGroups::new(SCENE_GROUP, Group::ALL, InteractionTestMode::And);

/// Handles of the six hinges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HingeHandles {
    /// M0, frame–2 (tree).
    pub m0: MultibodyJointHandle,
    /// M, 2–3 (tree).
    pub m: MultibodyJointHandle,
    /// F, 3–4 (tree).
    pub f: MultibodyJointHandle,
    /// A, 4–6 (tree).
    pub a: MultibodyJointHandle,
    /// A0, 6–frame (loop closure).
    pub a0: ImpulseJointHandle,
    /// B, 4–slider (tree).
    pub b: MultibodyJointHandle,
}

/// Joint points in body-local coordinates, µm: where each body carries each pin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocalPoints {
    /// M0 on the frame (seed frame coordinates), µm.
    pub m0_on_frame: [f64; 2],
    /// A0 on the frame, µm.
    pub a0_on_frame: [f64; 2],
    /// B at neutral on the frame (anchor of the prismatic input), µm.
    pub b0_on_frame: [f64; 2],
    /// M0 on link 2, µm.
    pub m0_on_2: [f64; 2],
    /// M on link 2, µm.
    pub m_on_2: [f64; 2],
    /// M on link 3, µm.
    pub m_on_3: [f64; 2],
    /// F on link 3, µm.
    pub f_on_3: [f64; 2],
    /// N (tip) on link 3, µm.
    pub n_on_3: [f64; 2],
    /// F on link 4, µm.
    pub f_on_4: [f64; 2],
    /// B on link 4, µm.
    pub b_on_4: [f64; 2],
    /// A on link 4, µm.
    pub a_on_4: [f64; 2],
    /// A on link 6, µm.
    pub a_on_6: [f64; 2],
    /// A0 on link 6, µm.
    pub a0_on_6: [f64; 2],
    /// B on the slider, µm.
    pub b_on_5: [f64; 2],
}

/// Everything a user needs to drive and read the lancet inserted in a world.
#[derive(Debug, Clone, PartialEq)]
pub struct LancetHandles {
    /// The frame (link 1, fixed): the seed frame sits at its pose.
    pub frame: RigidBodyHandle,
    /// A second fixed body at the frame's pose carrying the loop closures A0 and P (not part of
    /// the multibody; move it together with `frame`).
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
    /// The six hinges.
    pub hinges: HingeHandles,
    /// The prismatic input (frame → slider, axis = seed +y); its motor impulse is the actuator force.
    pub input: ImpulseJointHandle,
    /// The ball at the tip N (in [`MECHANISM_INTERACTION`]).
    pub tip_collider: ColliderHandle,
    /// The blade of link 3 from F to N (in [`MECHANISM_INTERACTION`]).
    pub blade_collider: ColliderHandle,
    /// Outline colliders of links 2, 3, 4, 6 and the slider.
    pub link_colliders: [ColliderHandle; 5],
    /// Where the seed frame sits in the world.
    pub placement: Pose,
    /// Pin positions on each body.
    pub local: LocalPoints,
    /// Neutral slider coordinate u0, µm.
    pub u0_um: f64,
    /// Hinge stiffness used in Rapier, µN·µm/rad.
    pub k_un_um_per_rad: f64,
    /// Outlines and mass properties of the moving bodies.
    pub bodies: [LinkBody; 5],
    /// Medium damping c, 1/µs, applied by [`crate::sim::step_lancet`].
    pub medium_damping_per_us: f64,
    /// Mass reflected to the slider at neutral (links + slider), ng; sets the drive's damping.
    pub reflected_mass_ng: f64,
}

fn v(p: Point2<f64>) -> Vector {
    Vector::new(p.x, p.y)
}

fn arr(p: Vector) -> [f64; 2] {
    [p.x, p.y]
}

/// Hinge stiffness in Rapier units (µN·µm/rad) for this linkage and config.
pub fn rapier_stiffness_un_um(linkage: &Linkage, config: &LancetConfig) -> f64 {
    match config.k_nm_per_rad {
        Some(k) => units::nm_per_rad_to_un_um(k),
        // mN·µm/rad → µN·µm/rad.
        None => units::mn_to_un(linkage.design.hinges.k_mn_um_per_rad),
    }
}

/// A dynamic body at `com` (seed frame) with exact mass properties and the frame's rotation.
fn dynamic_body(bodies: &mut RigidBodySet, placement: &Pose, body: &LinkBody) -> RigidBodyHandle {
    let com = v(body.mass.com_um);
    let rb = RigidBodyBuilder::dynamic()
        .pose(*placement * Pose::from_translation(com))
        .additional_mass_properties(MassProperties::new(Vector::ZERO, body.mass.mass_ng, body.mass.inertia_ng_um2))
        .can_sleep(false)
        .build();
    bodies.insert(rb)
}

/// The outline as a massless collider, positioned relative to the body's COM.
fn outline_collider(outline: &Outline, com: Vector) -> Collider {
    let builder = match *outline {
        Outline::Bar { from, to, width_um } => {
            let d = v(to) - v(from);
            let mid = (v(from) + v(to)) * 0.5 - com;
            ColliderBuilder::cuboid(0.5 * d.length(), 0.5 * width_um).position(Pose::new(mid, d.y.atan2(d.x)))
        }
        Outline::Triangle { vertices: [p, q, r] } => ColliderBuilder::triangle(v(p) - com, v(q) - com, v(r) - com),
        Outline::Block { centre, half_extents_um: [hx, hy] } => ColliderBuilder::cuboid(hx, hy).translation(v(centre) - com),
    };
    builder.density(0.0).collision_groups(MECHANISM_INTERACTION).build()
}

/// Rapier 0.36.1 applies only half the stiffness of a `ForceBased` motor in an impulse joint
/// attached to a multibody link (the generic-constraint path): measured, not documented. The
/// closure springs are built with this factor; `tests/sim_hinge.rs` checks the result against
/// √(k/I) and τ/k.
pub const MULTIBODY_IMPULSE_MOTOR_FACTOR: f64 = 2.0;

/// A revolute impulse joint carrying a torsional spring of physical stiffness `k_un_um_per_rad`
/// (µN·µm/rad) about its neutral angle, for a joint whose first body is a multibody link.
pub fn closure_spring(joint: RevoluteJointBuilder, k_un_um_per_rad: f64) -> RevoluteJointBuilder {
    joint.motor_model(MotorModel::ForceBased).motor_position(0.0, MULTIBODY_IMPULSE_MOTOR_FACTOR * k_un_um_per_rad, 0.0)
}

fn revolute(anchor1: Vector, anchor2: Vector) -> RevoluteJointBuilder {
    RevoluteJointBuilder::new().local_anchor1(anchor1).local_anchor2(anchor2).contacts_enabled(false)
}

/// Inserts the lancet into `world` with the seed frame at `placement` (world frame, µm and rad),
/// at the neutral pose (Δu = 0), the input's position motor holding Δu = 0.
///
/// `world` is a [`crate::sim::LancetWorld`] or any host world ([`LancetHost`]); what is added,
/// the collision groups and the solver settings it needs are in [`crate::sim::host`]. Masses
/// come from `config` (density × thickness × outline), every collider has density 0. In a
/// `LancetWorld` a zero-length step is taken at the end so mass properties and multibody dofs
/// exist; a host world computes them in its next step.
///
/// # Errors
/// [`SimError::UnverifiedSetting`] when the world's length unit, dt, substeps or PGS iterations
/// lie outside the verified range (nothing is inserted then); [`SimError::InvalidConfig`] for a
/// bad config, [`SimError::Kinematics`] if the neutral pose fails, [`SimError::TreeJointRejected`]
/// if Rapier refuses a tree joint.
pub fn insert_lancet<W: LancetHost + ?Sized>(world: &mut W, linkage: &Linkage, config: &LancetConfig, placement: Pose) -> Result<LancetHandles, SimError> {
    config.validate()?;
    check_integration_parameters(world.view().params, linkage, config)?;
    let pose0 = linkage.pose(0.0)?;
    let bodies = link_bodies(linkage, &pose0, config);
    let reflected_mass_ng = crate::sim::dynamics::reflected_mass_ng(linkage, &bodies, 0.0)?;
    let lancet = insert_bodies_and_joints(&mut world.sets(), linkage, config, placement, &pose0, bodies, reflected_mass_ng)?;
    world.after_insertion();
    Ok(lancet)
}

/// The bodies, colliders and joints of [`insert_lancet`], once its inputs are checked.
fn insert_bodies_and_joints(
    world: &mut HostSets,
    linkage: &Linkage,
    config: &LancetConfig,
    placement: Pose,
    pose0: &crate::kinematics::Pose,
    bodies: [LinkBody; 5],
    reflected_mass_ng: f64,
) -> Result<LancetHandles, SimError> {
    let k = rapier_stiffness_un_um(linkage, config);
    let frame = world.bodies.insert(RigidBodyBuilder::fixed().pose(placement).build());
    let handles: Vec<RigidBodyHandle> = bodies.iter().map(|b| dynamic_body(world.bodies, &placement, b)).collect();
    let [link2, link3, link4, link6, slider] = [handles[0], handles[1], handles[2], handles[3], handles[4]];
    let (link_colliders, blade_collider, tip_collider) = insert_link_colliders(world.colliders, world.bodies, &pose0, &bodies, [link2, link3, link4, link6, slider], config)?;
    let local = local_points(&pose0, &bodies);
    let vv = |p: [f64; 2]| Vector::new(p[0], p[1]);
    let multibody_joints = &mut *world.multibody_joints;
    let mut tree = |b1, b2, a1: [f64; 2], a2: [f64; 2], name: &'static str| -> Result<MultibodyJointHandle, SimError> {
        let h = multibody_joints.insert(b1, b2, revolute(vv(a1), vv(a2)), true).ok_or(SimError::TreeJointRejected { joint: name })?;
        if let Some((mb, link_id)) = multibody_joints.get_mut(h) {
            if let Some(link) = mb.link_mut(link_id) {
                link.joint.set_spring(JointAxis::AngX as usize, k, 0.0);
            }
        }
        Ok(h)
    };
    let spring = |j: RevoluteJointBuilder| closure_spring(j, k);
    let m0 = tree(frame, link2, local.m0_on_frame, local.m0_on_2, "M0")?;
    let m = tree(link2, link3, local.m_on_2, local.m_on_3, "M")?;
    let f = tree(link3, link4, local.f_on_3, local.f_on_4, "F")?;
    let a = tree(link4, link6, local.a_on_4, local.a_on_6, "A")?;
    let b = tree(link4, slider, local.b_on_4, local.b_on_5, "B")?;
    // The closures attach to `anchor`, a second fixed body at the frame's pose that is not the
    // multibody's root: a ForceBased motor in an impulse joint whose two bodies belong to the
    // same multibody delivers only half its stiffness (measured in Rapier 0.36.1).
    let anchor = world.bodies.insert(RigidBodyBuilder::fixed().pose(placement).build());
    let a0 = world.impulse_joints.insert(link6, anchor, spring(revolute(vv(local.a0_on_6), vv(local.a0_on_frame))), true);
    let input = world.impulse_joints.insert(anchor, slider, input_joint(&local, config), true);
    Ok(LancetHandles {
        frame,
        anchor,
        link2,
        link3,
        link4,
        link6,
        slider,
        hinges: HingeHandles { m0, m, f, a, a0, b },
        input,
        tip_collider,
        blade_collider,
        link_colliders,
        placement,
        local,
        u0_um: linkage.design.u0_um,
        k_un_um_per_rad: k,
        bodies,
        medium_damping_per_us: config.medium_damping_per_s * 1e-6,
        reflected_mass_ng,
    })
}

/// Body-local pin positions of the five links (every body at its centre of mass with the frame's
/// rotation at neutral, so a local point is the seed-frame point minus the body's COM).
pub(crate) fn local_points(pose0: &crate::kinematics::Pose, bodies: &[LinkBody; 5]) -> LocalPoints {
    let rel = |p: Point2<f64>, i: usize| v(p) - v(bodies[i].mass.com_um);
    LocalPoints {
        m0_on_frame: arr(v(pose0.m0)),
        a0_on_frame: arr(v(pose0.a0)),
        b0_on_frame: arr(v(pose0.b)),
        m0_on_2: arr(rel(pose0.m0, 0)),
        m_on_2: arr(rel(pose0.m, 0)),
        m_on_3: arr(rel(pose0.m, 1)),
        f_on_3: arr(rel(pose0.f, 1)),
        n_on_3: arr(rel(pose0.n, 1)),
        f_on_4: arr(rel(pose0.f, 2)),
        b_on_4: arr(rel(pose0.b, 2)),
        a_on_4: arr(rel(pose0.a, 2)),
        a_on_6: arr(rel(pose0.a, 3)),
        a0_on_6: arr(rel(pose0.a0, 3)),
        b_on_5: arr(rel(pose0.b, 4)),
    }
}

/// The outline colliders of the five links, the blade F-N and the tip ball, on the given bodies
/// [link 2, link 3, link 4, link 6, slider]; returns (outlines, blade, tip).
pub(crate) fn insert_link_colliders(
    colliders: &mut ColliderSet,
    rigid_bodies: &mut RigidBodySet,
    pose0: &crate::kinematics::Pose,
    bodies: &[LinkBody; 5],
    handles: [RigidBodyHandle; 5],
    config: &LancetConfig,
) -> Result<([ColliderHandle; 5], ColliderHandle, ColliderHandle), SimError> {
    let link3 = handles[1];
    let mut link_colliders = [ColliderHandle::invalid(); 5];
    let com = |i: usize| v(bodies[i].mass.com_um);
    let rel = |p: Point2<f64>, i: usize| v(p) - com(i);
    for (i, b) in bodies.iter().enumerate() {
        // Link 3's mass is its whole bar M-N, but its contact outline is the bar M-F and a blade
        // tapering from the link width at F to the tip radius at N (as in the clearance outline),
        // so that the tip, not a blunt bar end, meets the plaque.
        let outline = if i == 1 { Outline::Bar { from: pose0.m, to: pose0.f, width_um: config.link_width_um } } else { b.outline };
        let c = outline_collider(&outline, v(b.mass.com_um));
        link_colliders[i] = colliders.insert_with_parent(c, handles[i], rigid_bodies);
    }
    let blade_collider = {
        let dir = (pose0.n - pose0.f).normalize();
        let nrm = nalgebra::Vector2::new(-dir.y, dir.x);
        let (hw, r) = (0.5 * config.link_width_um, config.tip_radius_um);
        let pts = [rel(pose0.f + nrm * hw, 1), rel(pose0.f - nrm * hw, 1), rel(pose0.n - nrm * r, 1), rel(pose0.n + nrm * r, 1)];
        let c = ColliderBuilder::convex_hull(&pts).ok_or(SimError::InvalidConfig { field: "tip_radius_um", problem: "the blade F-N is degenerate".into() })?;
        colliders.insert_with_parent(c.density(0.0).collision_groups(MECHANISM_INTERACTION).build(), link3, rigid_bodies)
    };
    let tip = ColliderBuilder::ball(config.tip_radius_um).translation(rel(pose0.n, 1)).density(0.0).collision_groups(MECHANISM_INTERACTION).build();
    let tip_collider = colliders.insert_with_parent(tip, link3, rigid_bodies);
    Ok((link_colliders, blade_collider, tip_collider))
}

/// The prismatic input along the seed's +y through B0, holding Δu = 0 with the configured
/// stiffness, critical-ish damping per unit stiffness, and force limit.
pub(crate) fn input_joint(local: &LocalPoints, config: &LancetConfig) -> PrismaticJointBuilder {
    let kp = config.drive_stiffness_n_per_m; // N/m = µN/µm
    PrismaticJointBuilder::new(Vector::new(0.0, 1.0))
        .local_anchor1(Vector::new(local.b0_on_frame[0], local.b0_on_frame[1]))
        .local_anchor2(Vector::new(local.b_on_5[0], local.b_on_5[1]))
        .motor_model(MotorModel::ForceBased)
        .motor_position(0.0, kp, 0.0)
        .motor_max_force(units::mn_to_un(config.drive_force_limit_mn))
        .contacts_enabled(false)
}
