//! Outline of the mechanism as parry shapes in the vessel frame: the tip N as a ball, links
//! 2, 3 and 6 as capsules of radius `link_width/2`, the ternary link 4 as the three capsules of
//! its sides, and the lancet blade F→N as a convex quadrilateral tapering from the link width
//! to the tip diameter. The frame (catheter head) and the slider are not part of it.

use nalgebra::Point2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, Capsule, ConvexPolygon, Shape};
use serde::Serialize;

use super::device::Placement;
use super::lumen::{Lumen, WallSide};

/// A named part of the device outline. Order is priority on ties (the tip first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Part {
    /// The tip N (ball of the tip radius).
    #[serde(rename = "tip N")]
    Tip,
    /// The lancet blade from F to N.
    #[serde(rename = "blade F-N")]
    Blade,
    /// Link 3 between M and F.
    #[serde(rename = "link 3 (M-F)")]
    Link3,
    /// Link 2, M0-M.
    #[serde(rename = "link 2 (M0-M)")]
    Link2,
    /// Link 4, the ternary plate A-B-F.
    #[serde(rename = "link 4 (A-B-F)")]
    Link4,
    /// Link 6, A-A0.
    #[serde(rename = "link 6 (A-A0)")]
    Link6,
}

impl Part {
    /// Every part, in priority order.
    pub const ALL: [Part; 6] = [Part::Tip, Part::Blade, Part::Link3, Part::Link2, Part::Link4, Part::Link6];

    /// Display name, as in reports.
    pub fn name(self) -> &'static str {
        match self {
            Part::Tip => "tip N",
            Part::Blade => "blade F-N",
            Part::Link3 => "link 3 (M-F)",
            Part::Link2 => "link 2 (M0-M)",
            Part::Link4 => "link 4 (A-B-F)",
            Part::Link6 => "link 6 (A-A0)",
        }
    }
}

pub use crate::kinematics::JointPoints;

impl Placement {
    /// Joint points mapped seed → vessel.
    pub fn place(&self, j: &JointPoints) -> JointPoints {
        j.map(|p| self.point_to_vessel(p))
    }
}

/// A parry shape placed in the vessel frame.
#[derive(Debug, Clone)]
pub enum PartShape {
    /// A ball at a centre.
    Ball {
        /// Centre, µm.
        centre: Vector,
        /// The ball.
        ball: Ball,
    },
    /// A capsule with world endpoints.
    Capsule(Capsule),
    /// A convex polygon with world vertices.
    Polygon(ConvexPolygon),
}

impl PartShape {
    /// Pose to use with [`PartShape::shape`].
    pub fn pose(&self) -> Pose {
        match self {
            PartShape::Ball { centre, .. } => Pose::from_translation(*centre),
            _ => Pose::identity(),
        }
    }

    /// The point of the shape farthest along the unit direction `dir`, vessel frame, µm.
    pub fn support_point(&self, dir: Vector) -> Vector {
        match self {
            PartShape::Ball { centre, ball } => *centre + dir * ball.radius,
            PartShape::Capsule(c) => {
                let end = if c.segment.a.dot(dir) >= c.segment.b.dot(dir) { c.segment.a } else { c.segment.b };
                end + dir * c.radius
            }
            PartShape::Polygon(p) => p.points().iter().copied().fold(p.points()[0], |best, q| if q.dot(dir) > best.dot(dir) { q } else { best }),
        }
    }

    /// The shape.
    pub fn shape(&self) -> &dyn Shape {
        match self {
            PartShape::Ball { ball, .. } => ball,
            PartShape::Capsule(c) => c,
            PartShape::Polygon(p) => p,
        }
    }
}

/// One shape of a part.
#[derive(Debug, Clone)]
pub struct OutlinePart {
    /// Which part.
    pub part: Part,
    /// Its shape in the vessel frame.
    pub shape: PartShape,
}

fn v(p: Point2<f64>) -> Vector {
    Vector::new(p.x, p.y)
}

/// The joint points as each moving link's body carries them (one frame for all four). In a
/// rigid-link model (the PRBM) every link carries the same points; in the compliant mechanism
/// the beams bend and stretch, so a pivot carried by its two links lies in two places (the axis
/// drift) and each link's outline must come from its own copy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkJoints {
    /// As link 2 (M0-M) carries them.
    pub link2: JointPoints,
    /// As link 3 (M-F, blade, tip N) carries them.
    pub link3: JointPoints,
    /// As link 4 (A-B-F) carries them.
    pub link4: JointPoints,
    /// As link 6 (A-A0) carries them.
    pub link6: JointPoints,
}

impl LinkJoints {
    /// Every link carrying the same points (rigid links on ideal pivots).
    pub fn rigid(j: JointPoints) -> Self {
        LinkJoints { link2: j, link3: j, link4: j, link6: j }
    }

    /// Each link's points mapped by `f` (e.g. seed → vessel).
    #[must_use]
    pub fn map(&self, f: impl Fn(Point2<f64>) -> Point2<f64>) -> Self {
        LinkJoints { link2: self.link2.map(&f), link3: self.link3.map(&f), link4: self.link4.map(&f), link6: self.link6.map(&f) }
    }
}

/// The outline shapes of a mechanism from its joint points in the vessel frame.
pub fn device_outline(j: &JointPoints, link_width_um: f64, tip_radius_um: f64) -> Vec<OutlinePart> {
    device_outline_of_links(&LinkJoints::rigid(*j), link_width_um, tip_radius_um)
}

/// The outline shapes of a mechanism whose links carry their own joint points (vessel frame):
/// tip, blade and link 3 from link 3's points, each other link from its own.
pub fn device_outline_of_links(links: &LinkJoints, link_width_um: f64, tip_radius_um: f64) -> Vec<OutlinePart> {
    let r = 0.5 * link_width_um;
    let capsule = |part, a, b| OutlinePart { part, shape: PartShape::Capsule(Capsule::new(v(a), v(b), r)) };
    let j3 = &links.link3;
    let mut parts = vec![OutlinePart { part: Part::Tip, shape: PartShape::Ball { centre: v(j3.n), ball: Ball::new(tip_radius_um) } }];
    let axis = j3.n - j3.f;
    if let Some(dir) = axis.try_normalize(1e-9) {
        let nrm = nalgebra::Vector2::new(-dir.y, dir.x);
        let pts = [v(j3.f + nrm * r), v(j3.f - nrm * r), v(j3.n - nrm * tip_radius_um), v(j3.n + nrm * tip_radius_um)];
        if let Some(poly) = ConvexPolygon::from_convex_hull(&pts) {
            parts.push(OutlinePart { part: Part::Blade, shape: PartShape::Polygon(poly) });
        }
    }
    let (j2, j4, j6) = (&links.link2, &links.link4, &links.link6);
    parts.push(capsule(Part::Link3, j3.m, j3.f));
    parts.push(capsule(Part::Link2, j2.m0, j2.m));
    parts.push(capsule(Part::Link4, j4.a, j4.b));
    parts.push(capsule(Part::Link4, j4.b, j4.f));
    parts.push(capsule(Part::Link4, j4.f, j4.a));
    parts.push(capsule(Part::Link6, j6.a, j6.a0));
    parts
}

/// Distance from one outline shape to one wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallDistance {
    /// Part.
    pub part: Part,
    /// Index of the shape in the outline list.
    pub shape_index: usize,
    /// Wall.
    pub wall: WallSide,
    /// Unsigned distance (0 when touching or overlapping), µm.
    pub distance_um: f64,
    /// Wall segment the distance was measured to.
    pub segment: u32,
}

/// The smallest distance between the outline and the walls, with ties going to the earlier part
/// and then the left wall. `None` only for an empty outline or an unsupported shape pair.
pub fn nearest_wall(outline: &[OutlinePart], lumen: &Lumen) -> Option<WallDistance> {
    let mut best: Option<WallDistance> = None;
    for (shape_index, op) in outline.iter().enumerate() {
        for wall in lumen.walls() {
            let Ok(d) = query::distance(&Pose::identity(), &wall.polyline, &op.shape.pose(), op.shape.shape()) else { continue };
            let better = match best {
                None => true,
                Some(b) => d.distance < b.distance_um || (d.distance == b.distance_um && op.part < b.part),
            };
            if better && d.distance.is_finite() {
                best = Some(WallDistance { part: op.part, shape_index, wall: wall.side, distance_um: d.distance, segment: d.subshape1 });
            }
        }
    }
    best
}

/// Whether a placed mechanism lies inside the lumen: every joint point inside and no outline
/// shape touching a wall. Returns the offending part and wall when it does not.
pub fn fits_inside(joints_vessel: &JointPoints, lumen: &Lumen, link_width_um: f64, tip_radius_um: f64) -> Result<(), (Part, Option<WallSide>)> {
    if let Some(i) = joints_vessel.all().iter().position(|p| !lumen.contains(*p)) {
        let part = [Part::Link2, Part::Link2, Part::Link3, Part::Link4, Part::Link4, Part::Link6, Part::Tip][i];
        return Err((part, None));
    }
    match nearest_wall(&device_outline(joints_vessel, link_width_um, tip_radius_um), lumen) {
        Some(d) if d.distance_um <= 0.0 => Err((d.part, Some(d.wall))),
        _ => Ok(()),
    }
}
