//! Shared builders of the compliant-mechanism tests.

use microlancet::design::{BeamShape, Bulge, Discretisation, Flexure, Flexures};
use microlancet::kinematics::Linkage;

/// Six 90° arcs of length `length_um` whose width keeps E t w³/(12 L) (eq. 1) at the design's k:
/// as L → 0 the CM tends to the PRBM at the same stiffness.
pub fn arcs_at_design_k(linkage: &Linkage, length_um: f64) -> Flexures {
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let (e, t) = (165.7, 30.0); // mN/µm², µm
    let w = (12.0 * k * length_um / (e * t)).cbrt();
    let phi = std::f64::consts::FRAC_PI_2;
    let f = Flexure {
        width_um: w,
        thickness_um: t,
        youngs_modulus_mpa: e * 1e3,
        shape: BeamShape::Arc { radius_um: length_um / phi, subtended_angle_rad: phi },
        orientation_rad: 0.0,
        bulge: Bulge::Corner,
        segments: 3,
        discretisation: Discretisation::Gauss,
        stress_concentration: 1.0,
    };
    assert!((f.eq1_stiffness_mn_um_per_rad() / k - 1.0).abs() < 1e-12);
    Flexures { link_width_um: 20.0, hinges: [f; 6], from_file: false }
}
