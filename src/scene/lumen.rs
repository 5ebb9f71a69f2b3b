//! The vessel lumen: a centreline with a diameter along it, and the two walls as parry
//! polylines, in the vessel frame (x across, y along the axis at the start, µm).
//!
//! Straight, tapered and arc lumens start at `start_um` heading +y; an arc turns
//! counter-clockwise (toward −x) for a positive angle. The right wall is on the right of the
//! direction of travel along the centreline (+x for a vessel heading +y).

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::Vector;
use parry2d_f64::shape::Polyline;
use serde::Serialize;

/// Largest chord error of an arc centreline's polyline, µm.
const ARC_SAGITTA_UM: f64 = 0.05;
/// Cap on the number of arc segments.
const ARC_MAX_SEGMENTS: usize = 4000;
/// Cap on the miter scale at polyline corners.
const MITER_LIMIT: f64 = 4.0;

/// The centreline as given in the scene, validated.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "shape")]
pub enum LumenShape {
    /// A straight tube along +y.
    Straight {
        /// Start of the centreline, µm.
        start_um: [f64; 2],
        /// Length along +y, µm.
        length_um: f64,
        /// Diameter, µm.
        diameter_um: f64,
    },
    /// A straight tube whose diameter changes linearly.
    Tapered {
        /// Start of the centreline, µm.
        start_um: [f64; 2],
        /// Length along +y, µm.
        length_um: f64,
        /// Diameter at the start, µm.
        diameter_start_um: f64,
        /// Diameter at the end, µm.
        diameter_end_um: f64,
    },
    /// A circular arc of constant diameter.
    Arc {
        /// Start of the centreline, µm.
        start_um: [f64; 2],
        /// Centreline radius of curvature, µm.
        radius_um: f64,
        /// Turned angle, rad; positive is counter-clockwise.
        angle_rad: f64,
        /// Diameter, µm.
        diameter_um: f64,
    },
    /// A polyline centreline with a diameter at every vertex.
    Polyline {
        /// Vertices, µm.
        points_um: Vec<[f64; 2]>,
        /// Diameter at each vertex, µm.
        diameters_um: Vec<f64>,
    },
}

/// Which wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallSide {
    /// Left of the direction of travel (−x for a vessel heading +y).
    Left,
    /// Right of the direction of travel (+x for a vessel heading +y).
    Right,
}

impl WallSide {
    /// `left wall` / `right wall`.
    pub fn name(self) -> &'static str {
        match self {
            WallSide::Left => "left wall",
            WallSide::Right => "right wall",
        }
    }

    /// +1 for right, −1 for left (sign of the lateral coordinate of [`Projection`]).
    pub fn sign(self) -> f64 {
        match self {
            WallSide::Left => -1.0,
            WallSide::Right => 1.0,
        }
    }
}

/// One wall: its vertices and the parry polyline through them (vessel frame, µm).
#[derive(Debug, Clone)]
pub struct Wall {
    /// Which wall.
    pub side: WallSide,
    /// Vertices, µm.
    pub points_um: Vec<Point2<f64>>,
    /// The same vertices as a parry shape, to be used with an identity pose.
    pub polyline: Polyline,
}

impl Wall {
    /// Unit tangent of segment `segment` (clamped to the last), in the direction of travel.
    pub fn tangent(&self, segment: u32) -> Vector2<f64> {
        let i = (segment as usize).min(self.points_um.len().saturating_sub(2));
        (self.points_um[i + 1] - self.points_um[i]).try_normalize(1e-12).unwrap_or_else(Vector2::y)
    }
}

/// Where a point sits relative to the centreline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length of the closest centreline point from the start, µm.
    pub s_um: f64,
    /// Signed distance from the centreline, positive toward the right wall, µm.
    pub lateral_um: f64,
    /// Half the diameter at `s_um`, µm.
    pub radius_um: f64,
    /// Whether the point lies beyond an open end of the lumen.
    pub beyond_end: bool,
}

/// A validated lumen with its walls.
#[derive(Debug, Clone)]
pub struct Lumen {
    /// The shape it was built from.
    pub shape: LumenShape,
    centreline_um: Vec<Point2<f64>>,
    stations_um: Vec<f64>,
    diameters_um: Vec<f64>,
    walls: [Wall; 2],
}

fn to_point(p: [f64; 2]) -> Point2<f64> {
    Point2::new(p[0], p[1])
}

/// Right-hand normal of a direction.
fn right_normal(t: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(t.y, -t.x)
}

fn arc_points(start: Point2<f64>, radius: f64, angle: f64) -> Vec<Point2<f64>> {
    let sigma = if angle >= 0.0 { 1.0 } else { -1.0 };
    let centre = start + Vector2::new(-sigma * radius, 0.0);
    let step = 2.0 * (1.0 - (ARC_SAGITTA_UM / radius).min(1.0)).acos();
    let n = ((angle.abs() / step.max(1e-9)).ceil() as usize).clamp(2, ARC_MAX_SEGMENTS);
    (0..=n)
        .map(|i| {
            let phi = angle.abs() * i as f64 / n as f64;
            centre + Vector2::new(sigma * radius * phi.cos(), radius * phi.sin())
        })
        .collect()
}

/// Centreline vertices and the diameter at each.
fn centreline_of(shape: &LumenShape) -> (Vec<Point2<f64>>, Vec<f64>) {
    match shape {
        LumenShape::Straight { start_um, length_um, diameter_um } => {
            let s = to_point(*start_um);
            (vec![s, s + Vector2::new(0.0, *length_um)], vec![*diameter_um; 2])
        }
        LumenShape::Tapered { start_um, length_um, diameter_start_um, diameter_end_um } => {
            let s = to_point(*start_um);
            (vec![s, s + Vector2::new(0.0, *length_um)], vec![*diameter_start_um, *diameter_end_um])
        }
        LumenShape::Arc { start_um, radius_um, angle_rad, diameter_um } => {
            let pts = arc_points(to_point(*start_um), *radius_um, *angle_rad);
            let n = pts.len();
            (pts, vec![*diameter_um; n])
        }
        LumenShape::Polyline { points_um, diameters_um } => (points_um.iter().copied().map(to_point).collect(), diameters_um.clone()),
    }
}

/// Offset of the centreline by half the diameter toward `side`, with miter joins.
fn offset_wall(centre: &[Point2<f64>], diameters: &[f64], side: WallSide) -> Vec<Point2<f64>> {
    let seg_normal = |i: usize| right_normal((centre[i + 1] - centre[i]).normalize()) * side.sign();
    let last = centre.len() - 1;
    (0..centre.len())
        .map(|i| {
            let n_prev = if i > 0 { seg_normal(i - 1) } else { seg_normal(0) };
            let n_next = if i < last { seg_normal(i) } else { seg_normal(last - 1) };
            let bisector = (n_prev + n_next).try_normalize(1e-12).unwrap_or(n_next);
            let miter = (1.0 / bisector.dot(&n_next).max(1.0 / MITER_LIMIT)).min(MITER_LIMIT);
            centre[i] + bisector * (0.5 * diameters[i] * miter)
        })
        .collect()
}

fn make_wall(side: WallSide, points_um: Vec<Point2<f64>>) -> Wall {
    let vertices = points_um.iter().map(|p| Vector::new(p.x, p.y)).collect();
    Wall { side, polyline: Polyline::new(vertices, None), points_um }
}

impl Lumen {
    /// Builds the centreline and walls.
    ///
    /// # Errors
    /// A one-line reason when the shape is degenerate: fewer than two distinct vertices, a
    /// non-positive or non-finite size, or an arc radius not larger than half the diameter.
    pub fn new(shape: LumenShape) -> Result<Self, String> {
        check_shape(&shape)?;
        let (centreline_um, diameters_um) = centreline_of(&shape);
        let mut stations_um = vec![0.0];
        for w in centreline_um.windows(2) {
            let len = (w[1] - w[0]).norm();
            if len.is_nan() || len <= 1e-9 {
                return Err("two consecutive centreline vertices coincide".into());
            }
            stations_um.push(stations_um[stations_um.len() - 1] + len);
        }
        let left = make_wall(WallSide::Left, offset_wall(&centreline_um, &diameters_um, WallSide::Left));
        let right = make_wall(WallSide::Right, offset_wall(&centreline_um, &diameters_um, WallSide::Right));
        Ok(Lumen { shape, centreline_um, stations_um, diameters_um, walls: [left, right] })
    }

    /// The same lumen with every diameter multiplied by `factor`.
    ///
    /// # Errors
    /// As [`Lumen::new`].
    pub fn scaled_diameter(&self, factor: f64) -> Result<Self, String> {
        self.with_diameters(|d| d * factor)
    }

    /// The same centreline with every diameter of the shape `d` replaced by `new_diameter(d)`, µm
    /// (the lumen at another blood pressure, [`crate::scene::pulsation`]).
    ///
    /// # Errors
    /// As [`Lumen::new`].
    pub fn with_diameters(&self, new_diameter: impl Fn(f64) -> f64) -> Result<Self, String> {
        let f = &new_diameter;
        let shape = match self.shape.clone() {
            LumenShape::Straight { start_um, length_um, diameter_um } => LumenShape::Straight { start_um, length_um, diameter_um: f(diameter_um) },
            LumenShape::Tapered { start_um, length_um, diameter_start_um, diameter_end_um } => {
                LumenShape::Tapered { start_um, length_um, diameter_start_um: f(diameter_start_um), diameter_end_um: f(diameter_end_um) }
            }
            LumenShape::Arc { start_um, radius_um, angle_rad, diameter_um } => LumenShape::Arc { start_um, radius_um, angle_rad, diameter_um: f(diameter_um) },
            LumenShape::Polyline { points_um, diameters_um } => LumenShape::Polyline { points_um, diameters_um: diameters_um.iter().map(|d| f(*d)).collect() },
        };
        Lumen::new(shape)
    }

    /// The smallest diameter along the centreline, µm (diameters are linear between vertices).
    pub fn min_diameter_um(&self) -> f64 {
        self.diameters_um.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The diameter at the start of the centreline, µm (the "nominal" diameter of sweeps).
    pub fn nominal_diameter_um(&self) -> f64 {
        self.diameters_um[0]
    }

    /// Centreline length, µm.
    pub fn length_um(&self) -> f64 {
        self.stations_um[self.stations_um.len() - 1]
    }

    /// Centreline vertices, µm.
    pub fn centreline_um(&self) -> &[Point2<f64>] {
        &self.centreline_um
    }

    /// The two walls, `[left, right]`.
    pub fn walls(&self) -> &[Wall; 2] {
        &self.walls
    }

    /// The wall on `side`.
    pub fn wall(&self, side: WallSide) -> &Wall {
        match side {
            WallSide::Left => &self.walls[0],
            WallSide::Right => &self.walls[1],
        }
    }

    /// Index of the centreline segment containing arc length `s_um` and the fraction along it.
    fn segment_at(&self, s_um: f64) -> (usize, f64) {
        let last = self.stations_um.len() - 2;
        let i = self.stations_um.windows(2).position(|w| s_um <= w[1]).unwrap_or(last).min(last);
        let len = self.stations_um[i + 1] - self.stations_um[i];
        (i, ((s_um - self.stations_um[i]) / len).clamp(0.0, 1.0))
    }

    /// Diameter at arc length `s_um` (clamped to the ends), µm.
    pub fn diameter_at(&self, s_um: f64) -> f64 {
        let (i, t) = self.segment_at(s_um);
        self.diameters_um[i] * (1.0 - t) + self.diameters_um[i + 1] * t
    }

    /// Centreline point and unit tangent at arc length `s_um` (clamped).
    pub fn centre_at(&self, s_um: f64) -> (Point2<f64>, Vector2<f64>) {
        let (i, t) = self.segment_at(s_um);
        let (a, b) = (self.centreline_um[i], self.centreline_um[i + 1]);
        (a + (b - a) * t, (b - a).normalize())
    }

    /// Point of the wall on `side` at arc length `s_um`, offset inward by `depth_um`, µm.
    pub fn wall_point(&self, s_um: f64, side: WallSide, depth_um: f64) -> Point2<f64> {
        let (c, t) = self.centre_at(s_um);
        c + right_normal(t) * side.sign() * (0.5 * self.diameter_at(s_um) - depth_um)
    }

    /// Projects a point onto the centreline.
    pub fn project(&self, p: Point2<f64>) -> Projection {
        let mut best = (f64::INFINITY, 0usize, 0.0f64, 0.0f64);
        let last = self.centreline_um.len() - 2;
        for i in 0..=last {
            let (a, b) = (self.centreline_um[i], self.centreline_um[i + 1]);
            let ab = b - a;
            let raw = (p - a).dot(&ab) / ab.norm_squared();
            let t = raw.clamp(0.0, 1.0);
            let d = (p - (a + ab * t)).norm();
            if d < best.0 {
                best = (d, i, t, raw);
            }
        }
        let (_, i, t, raw) = best;
        let (a, b) = (self.centreline_um[i], self.centreline_um[i + 1]);
        let closest = a + (b - a) * t;
        let s = self.stations_um[i] + t * (self.stations_um[i + 1] - self.stations_um[i]);
        let beyond_end = (i == 0 && raw < 0.0) || (i == last && raw > 1.0);
        let lateral = (p - closest).dot(&right_normal((b - a).normalize()));
        Projection { s_um: s, lateral_um: lateral, radius_um: 0.5 * self.diameter_at(s), beyond_end }
    }

    /// Whether a point lies strictly inside the lumen (between the walls, within its length).
    pub fn contains(&self, p: Point2<f64>) -> bool {
        let q = self.project(p);
        !q.beyond_end && q.lateral_um.abs() < q.radius_um
    }

    /// Axis-aligned box `(min, max)` of the lumen between arc lengths `s0_um` and `s1_um`, µm.
    pub fn bbox_between(&self, s0_um: f64, s1_um: f64) -> (Point2<f64>, Point2<f64>) {
        let mut pts = vec![];
        for side in [WallSide::Left, WallSide::Right] {
            pts.push(self.wall_point(s0_um, side, 0.0));
            pts.push(self.wall_point(s1_um, side, 0.0));
            let wall = self.wall(side);
            for (i, s) in self.stations_um.iter().enumerate() {
                if *s > s0_um && *s < s1_um {
                    pts.push(wall.points_um[i]);
                }
            }
        }
        let min = pts.iter().fold(Point2::new(f64::INFINITY, f64::INFINITY), |m, p| Point2::new(m.x.min(p.x), m.y.min(p.y)));
        let max = pts.iter().fold(Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |m, p| Point2::new(m.x.max(p.x), m.y.max(p.y)));
        (min, max)
    }
}

fn positive(v: f64, what: &str) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{what} must be positive and finite, got {v}"))
    }
}

fn check_shape(shape: &LumenShape) -> Result<(), String> {
    let finite_start = |s: &[f64; 2]| if s.iter().all(|v| v.is_finite()) { Ok(()) } else { Err("the start point must be finite".to_string()) };
    match shape {
        LumenShape::Straight { start_um, length_um, diameter_um } => {
            finite_start(start_um)?;
            positive(*length_um, "the length")?;
            positive(*diameter_um, "the diameter")
        }
        LumenShape::Tapered { start_um, length_um, diameter_start_um, diameter_end_um } => {
            finite_start(start_um)?;
            positive(*length_um, "the length")?;
            positive(*diameter_start_um, "the start diameter")?;
            positive(*diameter_end_um, "the end diameter")
        }
        LumenShape::Arc { start_um, radius_um, angle_rad, diameter_um } => {
            finite_start(start_um)?;
            positive(*radius_um, "the radius")?;
            positive(*diameter_um, "the diameter")?;
            positive(angle_rad.abs(), "the angle")?;
            if angle_rad.abs() >= std::f64::consts::TAU {
                return Err("the arc must turn less than 360 deg".into());
            }
            if *radius_um <= 0.5 * diameter_um {
                return Err(format!("the radius {radius_um} µm must exceed half the diameter ({} µm)", 0.5 * diameter_um));
            }
            Ok(())
        }
        LumenShape::Polyline { points_um, diameters_um } => {
            if points_um.len() < 2 {
                return Err("a polyline centreline needs at least two points".into());
            }
            if diameters_um.len() != points_um.len() {
                return Err(format!("{} diameters for {} points", diameters_um.len(), points_um.len()));
            }
            if !points_um.iter().flatten().all(|v| v.is_finite()) {
                return Err("every point must be finite".into());
            }
            diameters_um.iter().try_for_each(|d| positive(*d, "every diameter"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(d: f64) -> Lumen {
        Lumen::new(LumenShape::Straight { start_um: [0.0, 0.0], length_um: 1000.0, diameter_um: d }).unwrap()
    }

    #[test]
    fn straight_walls_sit_at_half_diameter() {
        let l = straight(200.0);
        assert_eq!(l.wall(WallSide::Right).points_um[0], Point2::new(100.0, 0.0));
        assert_eq!(l.wall(WallSide::Left).points_um[1], Point2::new(-100.0, 1000.0));
        let q = l.project(Point2::new(30.0, 500.0));
        assert!((q.s_um - 500.0).abs() < 1e-12 && (q.lateral_um - 30.0).abs() < 1e-12);
        assert!(l.contains(Point2::new(99.0, 10.0)) && !l.contains(Point2::new(101.0, 10.0)) && !l.contains(Point2::new(0.0, -1.0)));
    }

    #[test]
    fn arc_turns_counter_clockwise_for_positive_angle() {
        let l = Lumen::new(LumenShape::Arc { start_um: [0.0, 0.0], radius_um: 1000.0, angle_rad: std::f64::consts::FRAC_PI_2, diameter_um: 100.0 }).unwrap();
        let end = *l.centreline_um().last().unwrap();
        assert!((end - Point2::new(-1000.0, 1000.0)).norm() < 1e-9);
        assert!((l.length_um() - 1000.0 * std::f64::consts::FRAC_PI_2).abs() < 0.05);
        // The right wall is the outer one, at radius 1050 from the centre (-1000, 0).
        let p = l.wall(WallSide::Right).points_um[10];
        assert!(((p - Point2::new(-1000.0, 0.0)).norm() - 1050.0).abs() < 0.01);
    }

    #[test]
    fn tapered_diameter_is_linear() {
        let l = Lumen::new(LumenShape::Tapered { start_um: [0.0, 0.0], length_um: 100.0, diameter_start_um: 200.0, diameter_end_um: 100.0 }).unwrap();
        assert!((l.diameter_at(50.0) - 150.0).abs() < 1e-12);
    }
}
