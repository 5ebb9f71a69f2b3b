//! The contact constraints of the quasi-static solver: a surface node held on a tool's outline,
//! sticking at a point of the tool or slipping along it, and the geometry they need.

use parry2d_f64::math::{Pose, Vector};

use super::super::tool::{Outline, PosedTool};
use super::super::vec2::{dot, len, scale, sub, V2};

/// How a contact node is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Mode {
    /// At a fixed point of the tool (tool frame, µm).
    Stick { local: V2 },
    /// On the outline, free along it, with the friction force μ λ_n `dir` along the tangent
    /// (n_y, −n_x) (`dir` ±1; 0 without friction).
    Slip { dir: f64, mu: f64 },
}

/// One surface node in contact with one tool.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Contact {
    pub node: usize,
    pub tool: u32,
    pub mode: Mode,
    /// The tool's outward normal at the node, vessel frame.
    pub normal: V2,
    /// For a node slipping on a polygon: a point of the face's plane, vessel frame, fixed over an
    /// active-set round (see `place_contacts`).
    pub plane: Option<V2>,
    /// The tool's force on the node at the last converged state, µN.
    pub force: V2,
    /// True while the contact began in the current load step (its slip over the step includes
    /// the approach, so the slip-reversal test skips it).
    pub new_this_step: bool,
}

/// The point with tool-frame coordinates `local` at `pose`, vessel frame.
pub(crate) fn from_local(pose: &Pose, local: V2) -> V2 {
    let p = pose.transform_point(Vector::new(local[0], local[1]));
    [p.x, p.y]
}

/// Tool-frame coordinates of the vessel-frame point `x` at `pose`.
pub(crate) fn to_local(pose: &Pose, x: V2) -> V2 {
    let p = pose.inverse_transform_point(Vector::new(x[0], x[1]));
    [p.x, p.y]
}

/// The point of a tool's outline nearest to a point, and the outward normal there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OutlinePoint {
    pub point: V2,
    pub normal: V2,
    /// True when the nearest point is a polygon's vertex and the point lies outside the tool.
    pub at_corner: bool,
}

/// The outline point of `tool` at `pose` nearest to `x` (inside or outside).
pub(crate) fn closest_on_outline(tool: &PosedTool, pose: &Pose, x: V2) -> OutlinePoint {
    match &tool.outline {
        Outline::Ball(r) => {
            let c = [pose.translation.x, pose.translation.y];
            let d = sub(x, c);
            let l = len(d);
            let n = if l > 1e-12 { scale(d, 1.0 / l) } else { [0.0, 1.0] };
            OutlinePoint { point: [c[0] + r * n[0], c[1] + r * n[1]], normal: n, at_corner: false }
        }
        Outline::Polygon { pts, nrm } => {
            let p = to_local(pose, x);
            let inside = pts.iter().zip(nrm).all(|(q, n)| dot(sub(p, *q), *n) < 0.0);
            let (foot, n, at_corner) = if inside {
                let (k, sd) = pts.iter().zip(nrm).map(|(q, n)| dot(sub(p, *q), *n)).enumerate().fold((0, f64::NEG_INFINITY), |b, (k, sd)| if sd > b.1 { (k, sd) } else { b });
                (sub(p, scale(nrm[k], sd)), nrm[k], false)
            } else {
                let mut best = (f64::INFINITY, [0.0; 2], [0.0; 2], false);
                for k in 0..pts.len() {
                    let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                    let ab = sub(b, a);
                    let t = (dot(sub(p, a), ab) / dot(ab, ab).max(1e-300)).clamp(0.0, 1.0);
                    let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
                    let d = len(sub(p, q));
                    if d < best.0 {
                        // On an edge's interior the face normal; at a corner the direction to the point.
                        let on_face = t > 0.0 && t < 1.0 || d < 1e-12;
                        let n = if on_face { nrm[k] } else { scale(sub(p, q), 1.0 / d) };
                        best = (d, q, n, !on_face);
                    }
                }
                (best.1, best.2, best.3)
            };
            let n_w = pose.rotation.transform_vector(Vector::new(n[0], n[1]));
            OutlinePoint { point: from_local(pose, foot), normal: [n_w.x, n_w.y], at_corner }
        }
    }
}
