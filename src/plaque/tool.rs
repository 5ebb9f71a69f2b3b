//! Rigid tools: a parry2d shape with a pose at the start and the end of the caller's step.

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::ConvexPolygon;

use super::error::{check_positive, check_range, PlaqueError};
use super::vec2::{dot, len, sub, V2};

/// The outline of a tool, in the tool frame, µm.
#[derive(Debug, Clone, PartialEq)]
pub enum ToolShape {
    /// A disc of radius `radius_um` centred on the tool's pose origin (the lancet's tip N).
    Ball {
        /// Radius, µm.
        radius_um: f64,
    },
    /// A convex polygon (its convex hull is taken), vertices in the tool frame, µm.
    Convex {
        /// Vertices, µm, tool frame.
        points_um: Vec<[f64; 2]>,
    },
}

/// A rigid tool pressed on or cutting the solid during one caller step.
#[derive(Debug, Clone, PartialEq)]
pub struct Tool {
    /// Caller's id (unique per step); a cut in progress is tracked by it.
    pub id: u32,
    /// Outline.
    pub shape: ToolShape,
    /// Pose at the start of the step, vessel frame (translation µm, angle rad).
    pub pose_start: Pose,
    /// Pose at the end of the step; the substeps interpolate translation and angle linearly.
    pub pose_end: Pose,
    /// Coulomb friction coefficient against this solid (the caller applies its combine rule).
    pub friction: f64,
    /// Whether this tool's edge cuts (the cut law of [`crate::plaque`]) or only presses.
    pub cuts: bool,
    /// Largest force its drive can push the edge with along its motion, µN (`f64::INFINITY` for a
    /// prescribed motion): a crack is charged at most this resistance, so a tool that cannot push
    /// with G_c t runs a crack only as fast as it can pay for it.
    pub push_limit_un: f64,
}

impl Tool {
    /// Checks the shape, the friction coefficient and that the poses are finite.
    pub fn validate(&self) -> Result<(), PlaqueError> {
        let field = |f: &str| format!("tool[{}].{f}", self.id);
        check_range(&field("friction"), self.friction, 0.0, 10.0, false, "[0, 10]", "give a Coulomb coefficient (wet tissue on silicon 0.05-0.4)")?;
        if self.push_limit_un.is_nan() || self.push_limit_un <= 0.0 {
            return Err(PlaqueError::Invalid {
                field: field("push_limit_un"),
                problem: format!("{} is not a positive force", self.push_limit_un),
                hint: "give the drive's largest push at the edge in µN, or f64::INFINITY for a prescribed motion",
            });
        }
        if !self.pose_start.is_finite() || !self.pose_end.is_finite() {
            return Err(PlaqueError::Invalid { field: field("pose"), problem: "a pose is not finite".into(), hint: "pass the tool's vessel-frame pose from the Rapier body" });
        }
        match &self.shape {
            ToolShape::Ball { radius_um } => check_positive(&field("radius_um"), *radius_um, "give the tool radius in µm"),
            ToolShape::Convex { points_um } => {
                if posed_polygon(points_um).is_none() {
                    return Err(PlaqueError::Invalid {
                        field: field("points_um"),
                        problem: format!("{} points do not span a polygon", points_um.len()),
                        hint: "give at least 3 non-collinear vertices in µm, tool frame",
                    });
                }
                Ok(())
            }
        }
    }
}

fn posed_polygon(points: &[[f64; 2]]) -> Option<ConvexPolygon> {
    if points.iter().any(|p| !p[0].is_finite() || !p[1].is_finite()) {
        return None;
    }
    let pts: Vec<Vector> = points.iter().map(|p| Vector::new(p[0], p[1])).collect();
    ConvexPolygon::from_convex_hull(&pts)
}

/// Tool geometry resolved for one step.
#[derive(Debug, Clone)]
pub(crate) enum Outline {
    Ball(f64),
    Polygon { pts: Vec<V2>, nrm: Vec<V2> },
}

/// A tool ready for the substeps.
#[derive(Debug, Clone)]
pub(crate) struct PosedTool {
    pub id: u32,
    pub friction: f64,
    pub cuts: bool,
    pub outline: Outline,
    pub p0: Pose,
    pub p1: Pose,
    /// Largest distance of the outline from the pose origin, µm.
    pub reach: f64,
    /// [`Tool::push_limit_un`], µN.
    pub push_limit: f64,
}

/// Where a point sits relative to the tool at one pose.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Penetration {
    /// Depth inside the outline, µm (> 0).
    pub depth: f64,
    /// Closest outline point, vessel frame, µm.
    pub surface: V2,
    /// Outward unit normal of the outline there.
    pub normal: V2,
}

#[inline]
fn v(p: V2) -> Vector {
    Vector::new(p[0], p[1])
}
#[inline]
fn a(p: Vector) -> V2 {
    [p.x, p.y]
}

impl PosedTool {
    /// Resolves a validated tool.
    pub(crate) fn new(t: &Tool) -> Option<Self> {
        let (outline, reach) = match &t.shape {
            ToolShape::Ball { radius_um } => (Outline::Ball(*radius_um), *radius_um),
            ToolShape::Convex { points_um } => {
                let poly = posed_polygon(points_um)?;
                let pts: Vec<V2> = poly.points().iter().map(|p| a(*p)).collect();
                let nrm: Vec<V2> = poly.normals().iter().map(|n| a(*n)).collect();
                let reach = pts.iter().map(|p| len(*p)).fold(0.0, f64::max);
                (Outline::Polygon { pts, nrm }, reach)
            }
        };
        Some(Self { id: t.id, friction: t.friction, cuts: t.cuts, outline, p0: t.pose_start, p1: t.pose_end, reach, push_limit: t.push_limit_un })
    }

    /// Pose at fraction `s` ∈ [0, 1] of the step.
    pub(crate) fn pose_at(&self, s: f64) -> Pose {
        self.p0.lerp(&self.p1, s)
    }

    /// Penetration of the vessel-frame point `x` at `pose`, `None` when outside or on the outline.
    pub(crate) fn penetration(&self, pose: &Pose, x: V2) -> Option<Penetration> {
        match &self.outline {
            Outline::Ball(r) => {
                let c = a(pose.translation);
                let d = sub(x, c);
                let l = len(d);
                if l >= *r {
                    return None;
                }
                let n = if l > 1e-12 { [d[0] / l, d[1] / l] } else { a(pose.rotation.transform_vector(Vector::new(0.0, -1.0))) };
                Some(Penetration { depth: r - l, surface: [c[0] + n[0] * r, c[1] + n[1] * r], normal: n })
            }
            Outline::Polygon { pts, nrm } => {
                let p = a(pose.inverse_transform_point(v(x)));
                let mut best = (f64::NEG_INFINITY, 0usize);
                for (k, (q, n)) in pts.iter().zip(nrm).enumerate() {
                    let sd = dot(sub(p, *q), *n);
                    if sd >= 0.0 {
                        return None;
                    }
                    if sd > best.0 {
                        best = (sd, k);
                    }
                }
                let (sd, k) = best;
                let n = nrm[k];
                let foot = [p[0] - sd * n[0], p[1] - sd * n[1]];
                Some(Penetration { depth: -sd, surface: a(pose.transform_point(v(foot))), normal: a(pose.rotation.transform_vector(v(n))) })
            }
        }
    }

    /// A lower bound of the distance from `x` to the outline at `pose` (negative inside), µm.
    pub(crate) fn distance_lower_bound(&self, pose: &Pose, x: V2) -> f64 {
        match &self.outline {
            Outline::Ball(r) => len(sub(x, a(pose.translation))) - r,
            Outline::Polygon { pts, nrm } => {
                let p = a(pose.inverse_transform_point(v(x)));
                pts.iter().zip(nrm).map(|(q, n)| dot(sub(p, *q), *n)).fold(f64::NEG_INFINITY, f64::max)
            }
        }
    }

    /// The outline point deepest along `down` (a unit vector, vessel frame) at `pose`: the cutting
    /// point E.
    pub(crate) fn deepest_point(&self, pose: &Pose, down: V2) -> V2 {
        match &self.outline {
            Outline::Ball(r) => {
                let c = a(pose.translation);
                [c[0] + down[0] * r, c[1] + down[1] * r]
            }
            Outline::Polygon { pts, .. } => {
                let d = a(pose.rotation.inverse().transform_vector(v(down)));
                let best = pts.iter().copied().fold((f64::NEG_INFINITY, [0.0, 0.0]), |acc, p| if dot(p, d) > acc.0 { (dot(p, d), p) } else { acc });
                a(pose.transform_point(v(best.1)))
            }
        }
    }

    /// Velocity of the tool's material point at vessel-frame `x` (at pose `p1`) over a substep from
    /// `p0` to `p1` of length `dt`, µm/µs.
    pub(crate) fn point_velocity(p0: &Pose, p1: &Pose, x: V2, dt: f64) -> V2 {
        let local = p1.inverse_transform_point(v(x));
        let before = a(p0.transform_point(local));
        [(x[0] - before[0]) / dt, (x[1] - before[1]) / dt]
    }
}
