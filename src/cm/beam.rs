//! Beam geometry: each flexure placed on the PRBM at the neutral pose, with its centre of
//! elastic weights on the pivot (seed section 2.3), and its axis as a function of arc length.
//!
//! Convention (explicit, per hinge; see [`crate::design::flexures`]): the beam runs from the
//! hinge's first link (s = 0) to its second (s = L). With e₁, e₂ the unit directions from the
//! pivot into the first and the second link at neutral, the default chord direction is
//! c = (e₂ − e₁)/|e₂ − e₁| (so each end leans toward the link it is clamped to) and the arc's
//! symmetry axis n (from its centre of curvature through its midpoint) is perpendicular to c on
//! the side of e₁ + e₂ (`bulge = "corner"`), or opposite (`"outside"`). When e₁ + e₂ vanishes
//! (the frame hinges, whose frame direction is taken as −e_link: the anchor continues the
//! link) "corner" means the left of the chord. `orientation_rad` then rotates c and n about
//! the elastic centre, counter-clockwise.
//!
//! Link directions: a bar link points to its other pin; the ternary plate 4 to its centroid;
//! the frame continues the link through the anchor; the slider points along −y, the way the
//! cable pulls.

use nalgebra::{Point2, Rotation2, Vector2};
use serde::Serialize;

use crate::design::flexures::{sinc, BeamShape, Bulge, Discretisation, Flexure, Flexures, HINGE_NAMES};
use crate::error::KinematicsError;
use crate::kinematics::{perp, Linkage, Pose};

/// One flexure placed in the seed frame at the neutral pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlacedBeam {
    /// Hinge index, order [M0, M, F, A, A0, B].
    pub hinge: usize,
    /// The beam's dimensions.
    pub flexure: Flexure,
    /// The PRBM pivot = the beam's centre of elastic weights, µm.
    pub pivot_um: Point2<f64>,
    /// Unit chord direction c, from the end on the first link to the end on the second.
    pub chord_dir: Vector2<f64>,
    /// Unit symmetry axis n, from the centre of curvature through the arc's midpoint.
    pub axis_dir: Vector2<f64>,
    /// Unit direction from the pivot into the first link, e₁.
    pub first_link_dir: Vector2<f64>,
    /// Unit direction from the pivot into the second link, e₂.
    pub second_link_dir: Vector2<f64>,
}

impl PlacedBeam {
    /// Hinge name (`"M0"` …).
    pub fn name(&self) -> &'static str {
        HINGE_NAMES[self.hinge]
    }

    /// Axis length L, µm.
    pub fn length_um(&self) -> f64 {
        self.flexure.length_um()
    }

    /// Centre of curvature of an arc, µm; `None` for a straight beam.
    pub fn centre_of_curvature_um(&self) -> Option<Point2<f64>> {
        self.flexure.elastic_centre_from_centre_um().map(|d| self.pivot_um - self.axis_dir * d)
    }

    /// Point of the beam axis at arc length `s_um` ∈ [0, L] from the first link's end, µm.
    pub fn point_um(&self, s_um: f64) -> Point2<f64> {
        match self.flexure.shape {
            BeamShape::Arc { radius_um, subtended_angle_rad } => {
                let psi = -0.5 * subtended_angle_rad + s_um / radius_um;
                let centre = self.pivot_um - self.axis_dir * (radius_um * sinc(0.5 * subtended_angle_rad));
                centre + (self.axis_dir * psi.cos() + self.chord_dir * psi.sin()) * radius_um
            }
            BeamShape::Straight { length_um } => self.pivot_um + self.chord_dir * (s_um - 0.5 * length_um),
        }
    }

    /// Unit tangent of the axis at `s_um`, pointing toward the second link.
    pub fn tangent(&self, s_um: f64) -> Vector2<f64> {
        match self.flexure.shape {
            BeamShape::Arc { radius_um, subtended_angle_rad } => {
                let psi = -0.5 * subtended_angle_rad + s_um / radius_um;
                self.chord_dir * psi.cos() - self.axis_dir * psi.sin()
            }
            BeamShape::Straight { .. } => self.chord_dir,
        }
    }

    /// Centroid of the axis by Gauss-Legendre quadrature (an independent check that the
    /// elastic centre sits on the pivot), µm.
    pub fn axis_centroid_um(&self) -> Point2<f64> {
        let l = self.length_um();
        // 64 panels of 3-point Gauss-Legendre: its error, ~(panel angle)⁶, is below 1e-12 µm for any arc.
        let nodes = [(-(0.6f64).sqrt(), 5.0 / 9.0), (0.0, 8.0 / 9.0), ((0.6f64).sqrt(), 5.0 / 9.0)];
        let panels = 64;
        let h = l / panels as f64;
        let mut sum = Vector2::zeros();
        for p in 0..panels {
            for (x, w) in nodes {
                let s = h * (p as f64 + 0.5 + 0.5 * x);
                sum += self.point_um(s).coords * (w * 0.5 * h);
            }
        }
        Point2::from(sum / l)
    }
}

/// Nodes x_k ∈ (−1, 1), ascending, and weights w_k (Σ w_k = 2) of the n-point Gauss-Legendre
/// rule, by Newton's method on the Legendre polynomial P_n (to machine precision).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let n = n.max(1);
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        let mut x = -(std::f64::consts::PI * (k as f64 - 0.25) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_n(x) and P_n'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for m in 2..=n {
                let p2 = ((2 * m - 1) as f64 * x * p1 - (m - 1) as f64 * p0) / m as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 1 { x } else { p1 };
            let pm = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * pn - pm) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// Arc lengths s_k of the n joints of a beam of length L and the share ℓ_k of the length each
/// joint's springs stand for (E I/ℓ_k, E A/ℓ_k), µm; Σ ℓ_k = L.
pub fn joint_stations_um(length_um: f64, n: usize, discretisation: Discretisation) -> Vec<(f64, f64)> {
    let n = n.max(1);
    match discretisation {
        Discretisation::Midpoint => (1..=n).map(|k| ((k as f64 - 0.5) * length_um / n as f64, length_um / n as f64)).collect(),
        Discretisation::Gauss => gauss_legendre(n).into_iter().map(|(x, w)| (0.5 * length_um * (1.0 + x), 0.5 * w * length_um)).collect(),
    }
}

/// The unit directions (e₁, e₂) from each pivot into the hinge's first and second link at the
/// neutral pose, order [M0, M, F, A, A0, B]; see the module docs.
pub fn link_directions(pose0: &Pose) -> [(Vector2<f64>, Vector2<f64>); 6] {
    let unit = |from: Point2<f64>, to: Point2<f64>| (to - from).normalize();
    let plate = Point2::from((pose0.a.coords + pose0.b.coords + pose0.f.coords) / 3.0);
    let e2_at_m0 = unit(pose0.m0, pose0.m);
    let e6_at_a0 = unit(pose0.a0, pose0.a);
    [
        (-e2_at_m0, e2_at_m0),
        (unit(pose0.m, pose0.m0), unit(pose0.m, pose0.f)),
        (unit(pose0.f, pose0.m), unit(pose0.f, plate)),
        (unit(pose0.a, plate), unit(pose0.a, pose0.a0)),
        (e6_at_a0, -e6_at_a0),
        (unit(pose0.b, plate), -Vector2::y()),
    ]
}

/// The default chord and symmetry axis for a hinge whose links point along e₁, e₂, then
/// the bulge side and the orientation offset applied.
pub fn beam_axes(e1: Vector2<f64>, e2: Vector2<f64>, flexure: &Flexure) -> (Vector2<f64>, Vector2<f64>) {
    let chord = (e2 - e1).normalize();
    let left = perp(chord);
    let corner = e1 + e2;
    let toward_corner = if corner.norm() < 1e-9 || corner.dot(&left) >= 0.0 { left } else { -left };
    let axis = match flexure.bulge {
        Bulge::Corner => toward_corner,
        Bulge::Outside => -toward_corner,
    };
    let rot = Rotation2::new(flexure.orientation_rad);
    (rot * chord, rot * axis)
}

/// The six beams placed on the linkage's neutral pose.
///
/// # Errors
/// [`KinematicsError`] if the neutral pose fails.
pub fn place_beams(linkage: &Linkage, flexures: &Flexures) -> Result<[PlacedBeam; 6], KinematicsError> {
    let pose0 = linkage.pose(0.0)?;
    let pivots = [pose0.m0, pose0.m, pose0.f, pose0.a, pose0.a0, pose0.b];
    let dirs = link_directions(&pose0);
    Ok(std::array::from_fn(|i| {
        let flexure = flexures.hinges[i];
        let (e1, e2) = dirs[i];
        let (chord_dir, axis_dir) = beam_axes(e1, e2, &flexure);
        PlacedBeam { hinge: i, flexure, pivot_um: pivots[i], chord_dir, axis_dir, first_link_dir: e1, second_link_dir: e2 }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::flexures::DEFAULT_SEGMENTS;

    fn arc(phi_deg: f64) -> Flexure {
        Flexure {
            width_um: 5.0,
            thickness_um: 30.0,
            youngs_modulus_mpa: 165_700.0,
            shape: BeamShape::Arc { radius_um: 40.0, subtended_angle_rad: phi_deg.to_radians() },
            orientation_rad: 0.3,
            bulge: Bulge::Corner,
            segments: DEFAULT_SEGMENTS,
            discretisation: Discretisation::Gauss,
            stress_concentration: 1.0,
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_to_degree_2n_minus_1() {
        for n in 1..=12 {
            let rule = gauss_legendre(n);
            assert!((rule.iter().map(|(_, w)| w).sum::<f64>() - 2.0).abs() < 1e-13);
            for deg in 0..2 * n {
                let exact = if deg % 2 == 1 { 0.0 } else { 2.0 / (deg as f64 + 1.0) };
                let q: f64 = rule.iter().map(|(x, w)| w * x.powi(deg as i32)).sum();
                assert!((q - exact).abs() < 1e-12, "n {n} deg {deg}");
            }
        }
    }

    #[test]
    fn elastic_centre_is_the_pivot_and_the_ends_are_where_the_formulas_say() {
        for phi in [10.0, 90.0, 180.0, 300.0] {
            let f = arc(phi);
            let (c, n) = beam_axes(Vector2::new(1.0, 0.2).normalize(), Vector2::new(-0.3, 1.0).normalize(), &f);
            let b = PlacedBeam { hinge: 1, flexure: f, pivot_um: Point2::new(3.0, -7.0), chord_dir: c, axis_dir: n, first_link_dir: Vector2::x(), second_link_dir: Vector2::y() };
            assert!((b.axis_centroid_um() - b.pivot_um).norm() < 1e-9, "φ = {phi}");
            // Both ends at the reach; end-to-end chord 2 R sin(φ/2) along c.
            let (p0, p1) = (b.point_um(0.0), b.point_um(b.length_um()));
            assert!(((p0 - b.pivot_um).norm() - f.reach_um()).abs() < 1e-9);
            assert!(((p1 - p0) - c * (2.0 * 40.0 * (0.5 * phi.to_radians()).sin())).norm() < 1e-9);
            // The tangent is the derivative of the point.
            let s = 0.37 * b.length_um();
            let fd = (b.point_um(s + 1e-6) - b.point_um(s - 1e-6)) / 2e-6;
            assert!((fd - b.tangent(s)).norm() < 1e-6);
        }
    }
}
