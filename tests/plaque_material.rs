//! The Stable Neo-Hookean plane-strain law reduces to plane-strain linear elasticity at small strain:
//! the full stiffness (σ = λ tr ε I + 2μ ε) and the uniaxial modulus E/(1 − ν²) to 0.5 %.

use microlancet::plaque::{SnhParams, SolidMaterial};

fn mat(e: f64, nu: f64) -> SolidMaterial {
    SolidMaterial { youngs_modulus_mpa: e, poisson_ratio: nu, density_kg_per_m3: 1000.0, fracture_energy_j_per_m2: 1.0, failure_strain: 0.2 }
}

/// Linear plane-strain stress of the small displacement gradient `h`, from E and ν directly.
fn linear_stress(e: f64, nu: f64, h: [f64; 4]) -> [f64; 4] {
    let mu = e / (2.0 * (1.0 + nu));
    let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let (e11, e22, e12) = (h[0], h[3], 0.5 * (h[1] + h[2]));
    let tr = e11 + e22;
    [lambda * tr + 2.0 * mu * e11, 2.0 * mu * e12, 2.0 * mu * e12, lambda * tr + 2.0 * mu * e22]
}

#[test]
fn small_strain_stiffness_is_plane_strain_linear_elasticity() {
    let eps = 1e-5;
    for nu in [0.0, 0.3, 0.45, 0.49] {
        let p = SnhParams::of(&mat(0.7, nu));
        for h in [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0], [0.3, -0.7, 0.2, 0.5], [-0.4, 0.1, 0.9, 0.2]] {
            let hs = h.map(|x| x * eps);
            let f = [1.0 + hs[0], hs[1], hs[2], 1.0 + hs[3]];
            let got = p.stress(f, f[0] * f[3] - f[1] * f[2]);
            let want = linear_stress(0.7, nu, hs);
            let scale = want.iter().map(|x| x.abs()).fold(0.0, f64::max);
            for k in 0..4 {
                assert!((got[k] - want[k]).abs() <= 5e-3 * scale, "ν = {nu}, H = {h:?}: P = {got:?}, linear {want:?}");
            }
        }
    }
}

#[test]
fn uniaxial_plane_strain_modulus_is_e_over_one_minus_nu_squared() {
    // Stretch ε along 1 with σ₂₂ = 0 (free) and ε₃₃ = 0 (plane strain): σ₁₁/ε = E/(1 − ν²).
    for nu in [0.0, 0.3, 0.45, 0.49] {
        let p = SnhParams::of(&mat(1.3, nu));
        let eps = 1e-5;
        // Find F₂₂ with P₂₂ = 0 by secant iteration.
        let p22 = |f22: f64| {
            let f = [1.0 + eps, 0.0, 0.0, f22];
            p.stress(f, f[0] * f[3])[3]
        };
        let (mut a, mut b) = (1.0, 1.0 - eps);
        for _ in 0..50 {
            let (fa, fb) = (p22(a), p22(b));
            if (fb - fa).abs() < 1e-30 {
                break;
            }
            let c = b - fb * (b - a) / (fb - fa);
            a = b;
            b = c;
        }
        let f = [1.0 + eps, 0.0, 0.0, b];
        let sigma = p.stress(f, f[0] * f[3])[0] * f[0] / (f[0] * f[3]);
        let want = 1.3 / (1.0 - nu * nu);
        assert!((sigma / eps - want).abs() <= 5e-3 * want, "ν = {nu}: σ/ε = {} MPa, E/(1−ν²) = {want} MPa", sigma / eps);
    }
}

#[test]
fn energy_is_zero_at_rest_and_stress_free() {
    let p = SnhParams::of(&mat(0.5, 0.45));
    assert!(p.energy_density([1.0, 0.0, 0.0, 1.0]).abs() < 1e-15);
    assert!(p.stress([1.0, 0.0, 0.0, 1.0], 1.0).iter().all(|x| x.abs() < 1e-15));
}

#[test]
fn stress_is_the_energy_gradient() {
    // Finite differences of Ψ against P at a large, rotated, sheared F.
    let p = SnhParams::of(&mat(0.5, 0.45));
    let f = [1.3, 0.4, -0.2, 0.8];
    let pf = p.stress(f, f[0] * f[3] - f[1] * f[2]);
    for k in 0..4 {
        let d = 1e-6;
        let (mut a, mut b) = (f, f);
        a[k] += d;
        b[k] -= d;
        let fd = (p.energy_density(a) - p.energy_density(b)) / (2.0 * d);
        assert!((fd - pf[k]).abs() < 1e-6 * pf[k].abs().max(1.0), "component {k}: FD {fd} vs P {}", pf[k]);
    }
}

#[test]
fn invalid_materials_give_one_line_errors_naming_the_field_and_range() {
    for (m, field, range) in [
        (SolidMaterial { poisson_ratio: 0.5, ..mat(1.0, 0.3) }, "plaque.poisson_ratio", "[0, 0.49]"),
        (SolidMaterial { poisson_ratio: -0.1, ..mat(1.0, 0.3) }, "plaque.poisson_ratio", "[0, 0.49]"),
        (SolidMaterial { youngs_modulus_mpa: 0.0, ..mat(1.0, 0.3) }, "plaque.youngs_modulus_mpa", "(0, ∞)"),
        (SolidMaterial { youngs_modulus_mpa: -2.0, ..mat(1.0, 0.3) }, "plaque.youngs_modulus_mpa", "(0, ∞)"),
        (SolidMaterial { fracture_energy_j_per_m2: -1.0, ..mat(1.0, 0.3) }, "plaque.fracture_energy_j_per_m2", "[0, ∞)"),
        (SolidMaterial { density_kg_per_m3: f64::NAN, ..mat(1.0, 0.3) }, "plaque.density_kg_per_m3", "(0, ∞)"),
        (SolidMaterial { failure_strain: 0.0, ..mat(1.0, 0.3) }, "plaque.failure_strain", "(0, 5)"),
        (SolidMaterial { failure_strain: 5.0, ..mat(1.0, 0.3) }, "plaque.failure_strain", "(0, 5)"),
    ] {
        let e = m.validate("plaque").expect_err("must be rejected").to_string();
        assert!(e.contains(field) && e.contains(range) && !e.contains('\n') && e.contains("hint"), "{e}");
    }
}
