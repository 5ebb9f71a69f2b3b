//! Discretisation of the six beams into chains of rigid segments (issue 10): the model both
//! the Rapier multibody ([`crate::cm::insert_cm_lancet`]) and the independent static solver
//! ([`crate::cm::statics`]) are built from.
//!
//! A beam of length L with n elements gets n elastic joints at stations s_k, each a revolute +
//! prismatic pair whose prismatic axis is the beam's tangent at s_k, with a bending spring
//! E I/ℓ_k and an axial spring E A/ℓ_k, ℓ_k the share of the length joint k stands for. The
//! chain's complementary energy Σ (M_k² ℓ_k/(2EI) + N_k² ℓ_k/(2EA)) is then a quadrature of the
//! beam's ∫ (M²/(2EI) + N²/(2EA)) ds: with [`Midpoint`](crate::design::Discretisation::Midpoint) (s_k = (k − ½) L/n,
//! ℓ_k = L/n, the literal springs E I/(L/n)) the midpoint rule, error O(n⁻²); with
//! [`Gauss`](crate::design::Discretisation::Gauss) (Gauss-Legendre nodes and weights; ℓ_k = L/2 for n = 2, again
//! E I/(L/n)) exact for moments and forces varying as polynomials of degree ≤ n − 1, so a
//! straight beam's end compliance is exact from n = 2 and an arc's converges exponentially.
//! Between two joints sits a rigid segment (a chord bar of the beam's width and thickness); the
//! end pieces belong to the links they are clamped to. Shear is rigid (the beam is slender:
//! w/L ≈ 0.05).
//!
//! Tree (reduced coordinates, root = the frame): frame ─M0─ 2 ─M─ 3 ─F─ 4, 4 ─A─ 6 ─A0─ end,
//! 4 ─B─ slider. The loop closures are the A0 beam's frame-side end piece welded to the frame
//! and the slider on its prismatic input, as in the PRBM model; every spring is an implicit
//! multibody spring. Coordinates per joint: [e (axial extension, µm), θ (rotation, rad)], in
//! the order Rapier uses (linear first). Joint kinematics as Rapier's `body_to_parent`:
//! child = parent · frame1 · T(e, 0) · R(θ) · frame2⁻¹, so the axis is fixed in the parent
//! and the rotation is about the translated point.
//!
//! Units: µm, rad, mN (stiffness mN·µm/rad and mN/µm), masses in ng (Rapier's).

use nalgebra::{DVector, Isometry2, Point2, Vector2};
use serde::Serialize;

use crate::cm::beam::{joint_stations_um, place_beams, PlacedBeam};
use crate::cm::CmError;
use crate::design::flexures::Flexures;
use crate::kinematics::{perp, Linkage, Pose};
use crate::sim::bodies::{link_bodies, LinkBody, MassProps, Outline};
use crate::sim::config::LancetConfig;

/// Body indices of the five links in [`CmModel::bodies`], order [link 2, link 3, link 4, link 6, slider].
pub const LINK_BODIES: [usize; 5] = [1, 2, 3, 4, 5];
/// Body index of the frame (the fixed root).
pub const FRAME: usize = 0;
/// Body index of the A0 beam's end piece, welded to the frame.
pub const A0_END: usize = 6;

/// The first and second body of each hinge's chain, order [M0, M, F, A, A0, B].
pub const HINGE_BODIES: [(usize, usize); 6] = [(FRAME, 1), (1, 2), (2, 3), (3, 4), (4, A0_END), (3, 5)];

/// What a body of the chain model is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum BodyRole {
    /// The frame, link 1 (fixed).
    Frame,
    /// One of the five links, index into [`LINK_BODIES`].
    Link(usize),
    /// The A0 beam's last half element, welded to the frame.
    A0End,
    /// Segment `index` (1-based, between joints `index` and `index + 1`) of hinge `hinge`.
    Segment {
        /// Hinge index.
        hinge: usize,
        /// Segment number along the beam, 1 ..= n − 1.
        index: usize,
    },
}

/// A rigid body of the model at the neutral pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChainBody {
    /// What it is.
    pub role: BodyRole,
    /// Mass properties (centre of mass in the seed frame at neutral), ng and ng·µm².
    pub mass: MassProps,
    /// The joint that carries it (`None` for the frame).
    pub parent_joint: Option<usize>,
}

/// An elastic joint: revolute + prismatic along the beam's tangent, both springy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChainJoint {
    /// Hinge index.
    pub hinge: usize,
    /// Joint number along the beam, 1 ..= n.
    pub index: usize,
    /// Parent body.
    pub parent: usize,
    /// Child body.
    pub child: usize,
    /// Arc length of the joint from the beam's first end, µm.
    pub s_um: f64,
    /// Joint point in the seed frame at neutral, µm.
    pub point0_um: Point2<f64>,
    /// Direction of the prismatic axis (the tangent) at neutral, rad.
    pub axis_angle_rad: f64,
    /// The share of the beam's length the joint's springs stand for (L/n for midpoints, w_k L/2
    /// for Gauss nodes), µm.
    pub element_um: f64,
    /// Bending spring E I/ℓ_k, mN·µm/rad.
    pub k_bend_mn_um_per_rad: f64,
    /// Axial spring E A/ℓ_k, mN/µm.
    pub k_axial_mn_per_um: f64,
}

/// The discretised compliant mechanism.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CmModel {
    /// Bodies; [`FRAME`], [`LINK_BODIES`], [`A0_END`] first, then the segments.
    pub bodies: Vec<ChainBody>,
    /// Joints in tree order (a joint's parent body is the frame or the child of an earlier joint).
    pub joints: Vec<ChainJoint>,
    /// The placed beams.
    pub beams: [PlacedBeam; 6],
    /// Joint indices of each hinge, in order along the beam.
    pub hinge_joints: [Vec<usize>; 6],
    /// The A0 beam's frame-side end (s = L), where the end piece is welded to the frame, µm.
    pub weld_point_um: Point2<f64>,
    /// The PRBM's neutral pose (joints and tip).
    pub pose0: Pose,
    /// Outlines and mass properties of the five links (the PRBM's).
    pub links: [LinkBody; 5],
    /// Ancestor joints of every body, root first.
    pub ancestors: Vec<Vec<usize>>,
    /// Neutral slider coordinate u0, µm.
    pub u0_um: f64,
}

/// Poses of every body and the joints' rotation centres and axes for one set of coordinates,
/// seed frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainPose {
    /// World pose of every body (at its centre of mass; rotation from neutral), µm and rad.
    pub bodies: Vec<Isometry2<f64>>,
    /// Rotation centre of every joint (its frame 2 origin), µm.
    pub centres: Vec<Point2<f64>>,
    /// Prismatic axis of every joint (frame 1's x), unit.
    pub axes: Vec<Vector2<f64>>,
}

impl ChainPose {
    /// A body-fixed point, given at the neutral pose (seed frame), at this pose, µm.
    pub fn carried(&self, model: &CmModel, body: usize, point0_um: Point2<f64>) -> Point2<f64> {
        self.bodies[body] * Point2::from(point0_um - model.bodies[body].mass.com_um)
    }

    /// Rotation of a body from neutral, rad.
    pub fn angle(&self, body: usize) -> f64 {
        self.bodies[body].rotation.angle()
    }
}

/// Mass properties of a bar of the given width and thickness from `from` to `to`.
pub fn bar_mass(from: Point2<f64>, to: Point2<f64>, width_um: f64, thickness_um: f64, density_ng_per_um3: f64) -> MassProps {
    Outline::Bar { from, to, width_um }.mass_props(density_ng_per_um3, thickness_um)
}

impl CmModel {
    /// Builds the chains for `flexures` on the linkage's neutral pose; link masses as the PRBM
    /// model's ([`crate::sim::bodies::link_bodies`]), segment masses from the beam's width,
    /// thickness and the config's density.
    ///
    /// # Errors
    /// [`CmError::Kinematics`] if the neutral pose fails; [`CmError::InvalidGeometry`] for a
    /// hinge wider than the config's links.
    pub fn new(linkage: &Linkage, flexures: &Flexures, config: &LancetConfig) -> Result<Self, CmError> {
        let pose0 = linkage.pose(0.0)?;
        let beams = place_beams(linkage, flexures)?;
        for b in &beams {
            if b.flexure.width_um > config.link_width_um {
                return Err(CmError::InvalidGeometry {
                    hinge: b.name(),
                    problem: format!("the hinge is {} µm wide, wider than the {} µm links", b.flexure.width_um, config.link_width_um),
                });
            }
        }
        let links = link_bodies(linkage, &pose0, config);
        let rho = config.density_ng_per_um3();
        let mut bodies = vec![ChainBody { role: BodyRole::Frame, mass: MassProps { mass_ng: 0.0, com_um: Point2::origin(), inertia_ng_um2: 0.0 }, parent_joint: None }];
        bodies.extend(links.iter().enumerate().map(|(i, l)| ChainBody { role: BodyRole::Link(i), mass: l.mass, parent_joint: None }));
        let a0 = &beams[4];
        let s_last = joint_stations_um(a0.length_um(), a0.flexure.segments, a0.flexure.discretisation).last().map_or(0.5 * a0.length_um(), |s| s.0);
        let weld_point_um = a0.point_um(a0.length_um());
        bodies.push(ChainBody { role: BodyRole::A0End, mass: bar_mass(a0.point_um(s_last), weld_point_um, a0.flexure.width_um, a0.flexure.thickness_um, rho), parent_joint: None });
        let mut joints = Vec::new();
        let mut hinge_joints: [Vec<usize>; 6] = Default::default();
        for (h, &(first, second)) in HINGE_BODIES.iter().enumerate() {
            hinge_joints[h] = add_chain(&beams[h], first, second, rho, &mut bodies, &mut joints);
        }
        let ancestors = (0..bodies.len()).map(|b| ancestors_of(&bodies, &joints, b)).collect();
        Ok(CmModel { bodies, joints, beams, hinge_joints, weld_point_um, pose0, links, ancestors, u0_um: linkage.design.u0_um })
    }

    /// Number of generalised coordinates (2 per joint).
    pub fn ndofs(&self) -> usize {
        2 * self.joints.len()
    }

    /// Index of joint j's axial coordinate e_j (its rotation θ_j follows).
    pub fn axial_dof(j: usize) -> usize {
        2 * j
    }

    /// Index of joint j's rotation θ_j.
    pub fn rotation_dof(j: usize) -> usize {
        2 * j + 1
    }

    /// The diagonal stiffness of the coordinates [k_axial, k_bend, …], mN/µm and mN·µm/rad.
    pub fn stiffness_diagonal(&self) -> DVector<f64> {
        DVector::from_iterator(self.ndofs(), self.joints.iter().flat_map(|j| [j.k_axial_mn_per_um, j.k_bend_mn_um_per_rad]))
    }

    /// Strain energy ½ qᵀ K q, mN·µm = nJ.
    pub fn strain_energy_nj(&self, q: &DVector<f64>) -> f64 {
        0.5 * self.stiffness_diagonal().iter().zip(q.iter()).map(|(k, x)| k * x * x).sum::<f64>()
    }

    /// Where a point of `body` at `pose` (seed frame, µm) sits on that body at the neutral pose:
    /// the body-fixed coordinates [`crate::cm::statics::PointLoad`] takes, µm.
    pub fn point_at_neutral(&self, pose: &ChainPose, body: usize, p_um: Point2<f64>) -> Point2<f64> {
        Point2::from(self.body_origin(body)) + (pose.bodies[body].inverse() * p_um).coords
    }

    /// Whether `body` lies in the subtree carried by `joint` (beyond it, away from the root).
    pub fn beyond(&self, joint: usize, body: usize) -> bool {
        self.ancestors[body].contains(&joint)
    }

    /// Forward kinematics: every body's pose, every joint's centre and axis, for coordinates q.
    pub fn forward(&self, q: &DVector<f64>) -> ChainPose {
        // The frame is the seed frame; every other body is the child of exactly one joint, and the
        // joints come in tree order, so each parent is placed before its children.
        let mut bodies = vec![Isometry2::identity(); self.bodies.len()];
        let mut centres = vec![Point2::origin(); self.joints.len()];
        let mut axes = vec![Vector2::zeros(); self.joints.len()];
        for (j, jt) in self.joints.iter().enumerate() {
            let (f1, f2) = self.joint_frames(j);
            let parent = bodies[jt.parent];
            let e = q[Self::axial_dof(j)];
            let theta = q[Self::rotation_dof(j)];
            let child = parent * f1 * Isometry2::translation(e, 0.0) * Isometry2::rotation(theta) * f2.inverse();
            bodies[jt.child] = child;
            centres[j] = child * Point2::from(f2.translation.vector);
            axes[j] = (parent.rotation * f1.rotation) * Vector2::x();
        }
        ChainPose { bodies, centres, axes }
    }

    /// Joint j's frames in its parent's and its child's body coordinates: see [`joint_frames`].
    pub fn joint_frames(&self, j: usize) -> (Isometry2<f64>, Isometry2<f64>) {
        joint_frames(&self.bodies, &self.joints[j])
    }

    /// Where a body's coordinate origin sits at neutral: see [`body_origin`].
    pub fn body_origin(&self, body: usize) -> Vector2<f64> {
        body_origin(&self.bodies[body])
    }

    /// Sparse Jacobian of a world point `p_um` carried by `body`: (dof, ∂p/∂q_dof) over its ancestors.
    pub fn point_jacobian(&self, pose: &ChainPose, body: usize, p_um: Point2<f64>) -> Vec<(usize, Vector2<f64>)> {
        self.ancestors[body].iter().flat_map(|&j| [(Self::axial_dof(j), pose.axes[j]), (Self::rotation_dof(j), perp(p_um - pose.centres[j]))]).collect()
    }

    /// Adds w · ∂²(u·p)/∂q² of a point `p_um` carried by `body` into `hess` (d × d), for a fixed
    /// vector `u`: rotations i ≤ j give −u·(p − c_j); a rotation i before a translation j gives
    /// u·⊥a_j; translations alone are linear.
    pub fn add_point_hessian(&self, pose: &ChainPose, body: usize, p_um: Point2<f64>, u: Vector2<f64>, hess: &mut nalgebra::DMatrix<f64>) {
        let path = &self.ancestors[body];
        for (a, &i) in path.iter().enumerate() {
            for &j in &path[a..] {
                let tt = -u.dot(&(p_um - pose.centres[j]));
                let (ti, tj) = (Self::rotation_dof(i), Self::rotation_dof(j));
                hess[(ti, tj)] += tt;
                if ti != tj {
                    hess[(tj, ti)] += tt;
                    let te = u.dot(&perp(pose.axes[j]));
                    let ej = Self::axial_dof(j);
                    hess[(ti, ej)] += te;
                    hess[(ej, ti)] += te;
                }
            }
        }
    }

    /// Relative rotations of the six hinges from neutral (the links' rotations, as the PRBM's
    /// [`Linkage::hinge_rotations`]), rad, order [M0, M, F, A, A0, B].
    pub fn hinge_rotations(&self, pose: &ChainPose) -> [f64; 6] {
        let phi = |i: usize| pose.angle(LINK_BODIES[i]);
        let (p2, p3, p4, p6, p5) = (phi(0), phi(1), phi(2), phi(3), phi(4));
        [p2, p3 - p2, p4 - p3, p6 - p4, -p6, p4 - p5]
    }

    /// Axis drift of every hinge (issue 10's definition): the pivot as carried by the second link
    /// minus the pivot as carried by the first, seed frame, µm; zero for an ideal pin.
    pub fn axis_drift_um(&self, pose: &ChainPose) -> [Vector2<f64>; 6] {
        std::array::from_fn(|h| {
            let (first, second) = HINGE_BODIES[h];
            let o = self.beams[h].pivot_um;
            pose.carried(self, second, o) - pose.carried(self, first, o)
        })
    }

    /// Which body carries the beam's material point at arc length `s_um` of hinge `h`.
    pub fn body_at(&self, h: usize, s_um: f64) -> usize {
        let js = &self.hinge_joints[h];
        match js.iter().rposition(|&j| self.joints[j].s_um <= s_um) {
            None => self.joints[js[0]].parent,
            Some(k) => self.joints[js[k]].child,
        }
    }
}

/// Where a body's coordinate origin sits at neutral, seed frame: its centre of mass, or 0 for
/// the fixed frame (whose coordinates are the seed frame's), µm.
pub fn body_origin(body: &ChainBody) -> Vector2<f64> {
    match body.role {
        BodyRole::Frame => Vector2::zeros(),
        _ => body.mass.com_um.coords,
    }
}

/// A joint's frames in its parent's and its child's body coordinates (origin at the joint point,
/// x along the beam's tangent): Rapier's `local_frame1`, `local_frame2`.
pub fn joint_frames(bodies: &[ChainBody], jt: &ChainJoint) -> (Isometry2<f64>, Isometry2<f64>) {
    let frame = |body: usize| Isometry2::new(jt.point0_um.coords - body_origin(&bodies[body]), jt.axis_angle_rad);
    (frame(jt.parent), frame(jt.child))
}

/// Appends the segments and joints of one beam from body `first` (at s = 0) to body `second`
/// (at s = L), segment masses from `density_ng_per_um3`; returns the new joints' indices. The
/// mechanism's chains are built with it, and so can a single clamped beam.
pub fn add_chain(beam: &PlacedBeam, first: usize, second: usize, density_ng_per_um3: f64, bodies: &mut Vec<ChainBody>, joints: &mut Vec<ChainJoint>) -> Vec<usize> {
    let f = &beam.flexure;
    let stations = joint_stations_um(beam.length_um(), f.segments, f.discretisation);
    let n = stations.len();
    let mut parent = first;
    let mut out = Vec::with_capacity(n);
    for (k, &(s_um, share_um)) in stations.iter().enumerate() {
        let child = if k + 1 == n {
            second
        } else {
            let mass = bar_mass(beam.point_um(s_um), beam.point_um(stations[k + 1].0), f.width_um, f.thickness_um, density_ng_per_um3);
            bodies.push(ChainBody { role: BodyRole::Segment { hinge: beam.hinge, index: k + 1 }, mass, parent_joint: None });
            bodies.len() - 1
        };
        let t = beam.tangent(s_um);
        joints.push(ChainJoint {
            hinge: beam.hinge,
            index: k + 1,
            parent,
            child,
            s_um,
            point0_um: beam.point_um(s_um),
            axis_angle_rad: t.y.atan2(t.x),
            element_um: share_um,
            k_bend_mn_um_per_rad: f.bending_rigidity_mn_um2() / share_um,
            k_axial_mn_per_um: f.axial_rigidity_mn() / share_um,
        });
        bodies[child].parent_joint = Some(joints.len() - 1);
        out.push(joints.len() - 1);
        parent = child;
    }
    out
}

fn ancestors_of(bodies: &[ChainBody], joints: &[ChainJoint], body: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut b = body;
    while let Some(j) = bodies[b].parent_joint {
        out.push(j);
        b = joints[j].parent;
    }
    out.reverse();
    out
}
