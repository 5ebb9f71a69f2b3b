//! Link outlines and their exact mass properties (silicon plate of given thickness), in the
//! seed frame at the neutral pose. The same numbers feed Rapier ([`crate::sim::insert_lancet`])
//! and the linearised dynamics ([`crate::sim::dynamics`]), so the two models share one inertia.
//!
//! Rapier units: µm, ng (mass), ng·µm² (inertia).

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use crate::kinematics::{cross, Linkage, Pose};
use crate::sim::config::LancetConfig;

/// Which body of the mechanism (seed numbering).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LinkId {
    /// Link 2, M0M.
    Link2,
    /// Link 3, MF carrying the tip N.
    Link3,
    /// Link 4, the ternary plate ABF.
    Link4,
    /// Link 6, AA0.
    Link6,
    /// Link 5, the slider at B.
    Slider,
}

/// Planar outline of a link in the seed frame, µm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Outline {
    /// A rectangle of the given width whose centre line runs from `from` to `to`.
    Bar {
        /// One end of the centre line.
        from: Point2<f64>,
        /// Other end.
        to: Point2<f64>,
        /// In-plane width, µm.
        width_um: f64,
    },
    /// A triangular plate.
    Triangle {
        /// Vertices.
        vertices: [Point2<f64>; 3],
    },
    /// An axis-aligned block.
    Block {
        /// Centre.
        centre: Point2<f64>,
        /// Half extents along x and y, µm.
        half_extents_um: [f64; 2],
    },
}

/// Mass, centre of mass and moment of inertia about the centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MassProps {
    /// Mass, ng.
    pub mass_ng: f64,
    /// Centre of mass in the seed frame at the neutral pose, µm.
    pub com_um: Point2<f64>,
    /// Polar moment about the centre of mass, ng·µm².
    pub inertia_ng_um2: f64,
}

/// A link's outline and mass properties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinkBody {
    /// Which link.
    pub id: LinkId,
    /// Outline at the neutral pose.
    pub outline: Outline,
    /// Mass properties from density × thickness × outline.
    pub mass: MassProps,
}

impl Outline {
    /// Area of the outline, µm².
    pub fn area_um2(&self) -> f64 {
        match *self {
            Outline::Bar { from, to, width_um } => (to - from).norm() * width_um,
            Outline::Triangle { vertices: [p, q, r] } => 0.5 * cross(q - p, r - p).abs(),
            Outline::Block { half_extents_um: [hx, hy], .. } => 4.0 * hx * hy,
        }
    }

    /// Centroid, µm.
    pub fn centroid_um(&self) -> Point2<f64> {
        match *self {
            Outline::Bar { from, to, .. } => nalgebra::center(&from, &to),
            Outline::Triangle { vertices: [p, q, r] } => Point2::from((p.coords + q.coords + r.coords) / 3.0),
            Outline::Block { centre, .. } => centre,
        }
    }

    /// Polar second moment of area about the centroid per unit area, µm²: (L² + w²)/12 for a
    /// rectangle, (a² + b² + c²)/36 for a triangle with sides a, b, c.
    pub fn radius_of_gyration_sq_um2(&self) -> f64 {
        match *self {
            Outline::Bar { from, to, width_um } => ((to - from).norm_squared() + width_um * width_um) / 12.0,
            Outline::Triangle { vertices: [p, q, r] } => ((q - p).norm_squared() + (r - q).norm_squared() + (p - r).norm_squared()) / 36.0,
            Outline::Block { half_extents_um: [hx, hy], .. } => (4.0 * hx * hx + 4.0 * hy * hy) / 12.0,
        }
    }

    /// Mass properties of a uniform plate with this outline.
    pub fn mass_props(&self, density_ng_per_um3: f64, thickness_um: f64) -> MassProps {
        let mass_ng = density_ng_per_um3 * thickness_um * self.area_um2();
        MassProps { mass_ng, com_um: self.centroid_um(), inertia_ng_um2: mass_ng * self.radius_of_gyration_sq_um2() }
    }
}

/// The five moving bodies at the neutral pose `pose0` (Δu = 0), in the order
/// [link 2, link 3, link 4, link 6, slider].
///
/// Link 3's bar runs from M to the tip N (it carries the tip); link 4 is the triangle A-B-F.
pub fn link_bodies(linkage: &Linkage, pose0: &Pose, config: &LancetConfig) -> [LinkBody; 5] {
    let w = config.link_width_um;
    let rho = config.density_ng_per_um3();
    let t = config.thickness_um;
    let _ = linkage;
    let outlines = [
        (LinkId::Link2, Outline::Bar { from: pose0.m0, to: pose0.m, width_um: w }),
        (LinkId::Link3, Outline::Bar { from: pose0.m, to: pose0.n, width_um: w }),
        (LinkId::Link4, Outline::Triangle { vertices: [pose0.a, pose0.b, pose0.f] }),
        (LinkId::Link6, Outline::Bar { from: pose0.a0, to: pose0.a, width_um: w }),
        (LinkId::Slider, Outline::Block { centre: pose0.b, half_extents_um: [0.5 * config.slider_width_um, 0.5 * config.slider_length_um] }),
    ];
    outlines.map(|(id, outline)| LinkBody { id, outline, mass: outline.mass_props(rho, t) })
}

/// Kinetic energy of a rigid body per ½: m|v_c|² + I ω², given the velocity `v_p` of a point `p`
/// on it and its angular velocity `omega`, in consistent units.
pub fn twice_kinetic_energy(mass: &MassProps, com: Point2<f64>, p: Point2<f64>, v_p: Vector2<f64>, omega: f64) -> f64 {
    let r = com - p;
    let v_c = v_p + Vector2::new(-r.y, r.x) * omega;
    mass.mass_ng * v_c.norm_squared() + mass.inertia_ng_um2 * omega * omega
}
