//! Plaque deposits: where they sit on the walls and what they are made of.
//!
//! Every deposit is a layer on a wall in the wall's coordinates (s, n): s the arc length of the
//! centreline, n the depth from the wall toward the lumen centre, so the point (s, n) of the
//! wall on `side` is [`Lumen::wall_point`]`(s, side, n)`. A stenosis gives its thickness profile
//! t(s) directly; a nodule polygon is turned into the profile of its lumen-side outline along
//! the wall it grows from ([`Deposit::layers`]). The deformable plaque (`crate::plaque`) meshes
//! these layers; nothing here is discretised.

use nalgebra::Point2;
use serde::Serialize;

use super::lumen::{Lumen, WallSide};
pub use super::material::{Material, MaterialPreset, MaterialProperties};

/// Station spacing used to turn a nodule polygon into a thickness profile, µm.
const NODULE_PROFILE_STEP_UM: f64 = 0.5;

/// Where a deposit sits.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum DepositShape {
    /// A layer on one wall with a thickness profile along the vessel.
    Eccentric {
        /// Which wall it grows on.
        wall: WallSide,
        /// `(s, thickness)` pairs, µm, increasing s.
        profile_um: Vec<[f64; 2]>,
    },
    /// A layer on both walls with a thickness profile along the vessel.
    Concentric {
        /// `(s, thickness)` pairs, µm, increasing s.
        profile_um: Vec<[f64; 2]>,
    },
    /// A polygon in the vessel frame.
    Nodule {
        /// Vertices, µm.
        polygon_um: Vec<[f64; 2]>,
    },
}

/// One plaque deposit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Deposit {
    /// Geometry.
    pub shape: DepositShape,
    /// Material.
    pub material: Material,
}

/// Piecewise-linear thickness of a profile at arc length `s_um`; zero outside it, µm.
pub fn profile_thickness_um(profile_um: &[[f64; 2]], s_um: f64) -> f64 {
    let (Some(first), Some(last)) = (profile_um.first(), profile_um.last()) else { return 0.0 };
    if s_um < first[0] || s_um > last[0] {
        return 0.0;
    }
    for w in profile_um.windows(2) {
        if s_um <= w[1][0] {
            let span = w[1][0] - w[0][0];
            let t = if span > 0.0 { (s_um - w[0][0]) / span } else { 1.0 };
            return w[0][1] + t * (w[1][1] - w[0][1]);
        }
    }
    last[1]
}

/// Even-odd point-in-polygon test.
pub fn polygon_contains(polygon_um: &[[f64; 2]], p: Point2<f64>) -> bool {
    let n = polygon_um.len();
    let mut inside = false;
    for i in 0..n {
        let a = polygon_um[i];
        let b = polygon_um[(i + 1) % n];
        if (a[1] > p.y) != (b[1] > p.y) {
            let x = a[0] + (p.y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

impl Deposit {
    /// Whether point `p` (vessel frame) lies in this deposit and inside the lumen.
    pub fn contains(&self, lumen: &Lumen, p: Point2<f64>) -> bool {
        let q = lumen.project(p);
        if q.beyond_end || q.lateral_um.abs() >= q.radius_um {
            return false;
        }
        match &self.shape {
            DepositShape::Eccentric { wall, profile_um } => {
                let t = profile_thickness_um(profile_um, q.s_um);
                t > 0.0 && q.lateral_um * wall.sign() >= q.radius_um - t
            }
            DepositShape::Concentric { profile_um } => {
                let t = profile_thickness_um(profile_um, q.s_um);
                t > 0.0 && q.lateral_um.abs() >= q.radius_um - t
            }
            DepositShape::Nodule { polygon_um } => polygon_contains(polygon_um, p),
        }
    }

    /// Axis-aligned box `(min, max)` that holds the deposit, µm.
    pub fn bbox(&self, lumen: &Lumen) -> (Point2<f64>, Point2<f64>) {
        match &self.shape {
            DepositShape::Eccentric { profile_um, .. } | DepositShape::Concentric { profile_um } => {
                let s0 = profile_um.first().map_or(0.0, |p| p[0]);
                let s1 = profile_um.last().map_or(0.0, |p| p[0]);
                lumen.bbox_between(s0, s1)
            }
            DepositShape::Nodule { polygon_um } => {
                let min = polygon_um.iter().fold(Point2::new(f64::INFINITY, f64::INFINITY), |m, p| Point2::new(m.x.min(p[0]), m.y.min(p[1])));
                let max = polygon_um.iter().fold(Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |m, p| Point2::new(m.x.max(p[0]), m.y.max(p[1])));
                (min, max)
            }
        }
    }
}

/// One deposit as a layer on one wall: the thickness profile t(s) in µm at centreline stations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Layer {
    /// The wall it grows on.
    pub side: WallSide,
    /// `(s, thickness)` pairs, µm, increasing s, zero outside.
    pub profile_um: Vec<[f64; 2]>,
}

impl Deposit {
    /// The deposit as layers on the walls: one for an eccentric stenosis or a nodule, two for a
    /// concentric stenosis.
    pub fn layers(&self, lumen: &Lumen) -> Vec<Layer> {
        match &self.shape {
            DepositShape::Eccentric { wall, profile_um } => vec![Layer { side: *wall, profile_um: profile_um.clone() }],
            DepositShape::Concentric { profile_um } => [WallSide::Left, WallSide::Right].into_iter().map(|side| Layer { side, profile_um: profile_um.clone() }).collect(),
            DepositShape::Nodule { polygon_um } => vec![nodule_layer(lumen, polygon_um)],
        }
    }
}

/// The wall a nodule grows from: the one nearer to its centroid.
fn nodule_wall(lumen: &Lumen, polygon_um: &[[f64; 2]]) -> WallSide {
    let n = polygon_um.len().max(1) as f64;
    let c = polygon_um.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    if lumen.project(Point2::new(c[0], c[1])).lateral_um >= 0.0 {
        WallSide::Right
    } else {
        WallSide::Left
    }
}

/// Thickness of a polygon along the inward normal of the wall at station s: the largest depth n
/// such that the segment from the wall (n = 0) to n lies inside the polygon, µm (0 if the wall
/// point itself is outside).
fn polygon_depth_at(lumen: &Lumen, polygon_um: &[[f64; 2]], side: WallSide, s_um: f64) -> f64 {
    let reach = 0.5 * lumen.diameter_at(s_um);
    let steps = (reach / NODULE_PROFILE_STEP_UM).ceil() as usize;
    let inside = |n: f64| {
        let p = lumen.wall_point(s_um, side, n);
        polygon_contains(polygon_um, p)
    };
    if !inside(0.0) {
        return 0.0;
    }
    let mut depth = 0.0;
    for k in 1..=steps {
        let n = k as f64 * NODULE_PROFILE_STEP_UM;
        if !inside(n) {
            // Refine the crossing between the last inside and this outside station.
            let (mut lo, mut hi) = (depth, n);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if inside(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return lo;
        }
        depth = n;
    }
    depth
}

/// A nodule polygon as a thickness profile on the wall it grows from.
fn nodule_layer(lumen: &Lumen, polygon_um: &[[f64; 2]]) -> Layer {
    let side = nodule_wall(lumen, polygon_um);
    let stations: Vec<f64> = polygon_um.iter().map(|p| lumen.project(Point2::new(p[0], p[1])).s_um).collect();
    let (s0, s1) = stations.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| (a.min(s), b.max(s)));
    let n = ((s1 - s0) / NODULE_PROFILE_STEP_UM).ceil().max(1.0) as usize;
    let profile_um = (0..=n)
        .map(|k| {
            let s = s0 + (s1 - s0) * k as f64 / n as f64;
            [s, polygon_depth_at(lumen, polygon_um, side, s)]
        })
        .collect();
    Layer { side, profile_um }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::lumen::LumenShape;

    #[test]
    fn a_nodule_becomes_the_profile_of_its_outline() {
        // A right-wall lumen of radius 100: a 20 µm deep, 40 µm long rectangle rooted in the wall.
        let lumen = Lumen::new(LumenShape::Straight { start_um: [0.0, 0.0], length_um: 200.0, diameter_um: 200.0 }).unwrap();
        let polygon = vec![[110.0, 80.0], [80.0, 80.0], [80.0, 120.0], [110.0, 120.0]];
        let layer = nodule_layer(&lumen, &polygon);
        assert_eq!(layer.side, WallSide::Right);
        let mid = profile_thickness_um(&layer.profile_um, 100.0);
        assert!((mid - 20.0).abs() < 1e-6, "depth {mid}");
        assert_eq!(profile_thickness_um(&layer.profile_um, 60.0), 0.0);
    }

    #[test]
    fn profile_interpolates() {
        let p = [[0.0, 0.0], [10.0, 20.0], [20.0, 20.0]];
        assert_eq!(profile_thickness_um(&p, 5.0), 10.0);
        assert_eq!(profile_thickness_um(&p, 25.0), 0.0);
    }
}
