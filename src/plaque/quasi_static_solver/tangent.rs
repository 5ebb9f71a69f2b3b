//! The elastic energy of one mesh quad, its gradient and its exact Hessian (the tangent).
//!
//! The same energy as the explicit solver's ([`super::super::elastic`]): Stable Neo-Hookean in
//! plane strain on the quad's two linear triangles, with the quad's mean dilatation,
//!
//!   E_q = w₀ μ/2 (|F₀|² − 2) + w₁ μ/2 (|F₁|² − 2) + W λ'/2 ((J̄ − α)² − (1 − α)²),
//!   J̄ = (w₀ J₀ + w₁ J₁)/W,  W = w₀ + w₁,
//!
//! with F_t = Σ_a x_a ⊗ g_a (g_a the reference gradients of triangle t's shape functions). Its
//! Hessian (derived here, checked against finite differences of E_q in the unit tests):
//!
//!   shear:       w_t μ δ_ik (g_a·g_b)                       (a, b in triangle t)
//!   volumetric:  W λ' ∂J̄/∂x_ai ∂J̄/∂x_bk + λ'(J̄ − α) w_t ε_ik (g_a × g_b)   (the last for a, b in t)
//!
//! where ∂J̄/∂x_ai = (w_t/W) Σ_j cof(F_t)_ij g_aj and ε₀₁ = −ε₁₀ = 1, ε₀₀ = ε₁₁ = 0 (J is bilinear
//! in F, so its second derivative is the constant antisymmetric coupling). The volumetric term's
//! second part is not positive definite away from rest; [`project_psd`] clamps an element's
//! negative eigenvalues when the assembled tangent will not factor.

use nalgebra::{SMatrix, SVector};

use super::super::elastic::{deformation_gradient, Elements};
use super::super::material::{det, SnhParams};
use super::super::vec2::{cross, dot, V2};

/// An 8×8 quad matrix over its 4 nodes (x, y each), node order [`QuadNodes::nodes`].
pub(crate) type Mat8 = SMatrix<f64, 8, 8>;
/// An 8-vector over the quad's 4 nodes.
pub(crate) type Vec8 = SVector<f64, 8>;

/// The 4 distinct nodes of a quad and where each triangle corner sits among them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct QuadNodes {
    /// Global node indices.
    pub nodes: [usize; 4],
    /// For each of the 6 triangle corners (triangle 0's three, then triangle 1's), its index in `nodes`.
    pub slot: [usize; 6],
}

impl QuadNodes {
    /// The nodes of quad `q` (triangles 2q, 2q + 1).
    pub(crate) fn of(tri: &[[u32; 3]], q: usize) -> Self {
        let mut nodes = [usize::MAX; 4];
        let mut n = 0;
        let mut slot = [0; 6];
        for (c, k) in tri[2 * q].iter().chain(tri[2 * q + 1].iter()).enumerate() {
            let k = *k as usize;
            let at = match nodes[..n].iter().position(|m| *m == k) {
                Some(p) => p,
                None => {
                    nodes[n] = k;
                    n += 1;
                    n - 1
                }
            };
            slot[c] = at;
        }
        // A degenerate quad (fewer than 4 distinct nodes) repeats its last node; its weight is 0.
        for i in n..4 {
            nodes[i] = nodes[n.saturating_sub(1)];
        }
        Self { nodes, slot }
    }
}

/// Reference shape-function gradients [g₀, g₁, g₂] of a triangle with D_m⁻¹ = `a`.
#[inline]
fn gradients(a: [f64; 4]) -> [V2; 3] {
    let g1 = [a[0], a[1]];
    let g2 = [a[2], a[3]];
    [[-g1[0] - g2[0], -g1[1] - g2[1]], g1, g2]
}

/// cof F = ∂J/∂F of [F₁₁, F₁₂, F₂₁, F₂₂].
#[inline]
fn cofactor(f: [f64; 4]) -> [f64; 4] {
    [f[3], -f[2], -f[1], f[0]]
}

/// One quad's energy (µN·µm), gradient (µN, ∂E/∂x: minus the internal force), Hessian (µN/µm,
/// when asked for) and how many of its two cells are inverted (weight w > 0 and det F ≤ 0, the
/// solver's `cell_inverted`, from the determinants the energy needs anyway).
#[derive(Debug, Clone)]
pub(crate) struct QuadEval {
    pub energy: f64,
    pub gradient: Vec8,
    pub hessian: Option<Mat8>,
    pub inverted: usize,
}

/// Energy, gradient and, with `hessian`, the Hessian of quad `q` (nodes `qn`, from
/// [`QuadNodes::of`]) at positions `x`.
pub(crate) fn quad_energy_gradient_hessian(tri: &[[u32; 3]], el: &Elements, params: &[SnhParams; 2], x: &[V2], q: usize, qn: &QuadNodes, hessian: bool) -> QuadEval {
    let p = &params[el.mat[q] as usize];
    let (t0, t1) = (2 * q, 2 * q + 1);
    let (w0, w1) = (el.w[t0], el.w[t1]);
    let wq = w0 + w1;
    let mut g = Vec8::zeros();
    if wq <= 0.0 {
        return QuadEval { energy: 0.0, gradient: g, hessian: hessian.then(Mat8::zeros), inverted: 0 };
    }
    let f = [deformation_gradient(tri[t0], el.dm_inv[t0], x), deformation_gradient(tri[t1], el.dm_inv[t1], x)];
    let w = [w0, w1];
    let grads = [gradients(el.dm_inv[t0]), gradients(el.dm_inv[t1])];
    let j = [det(f[0]), det(f[1])];
    let inverted = (0..2).filter(|&t| w[t] > 0.0 && j[t] <= 0.0).count();
    let j_bar = (w0 * j[0] + w1 * j[1]) / wq;
    let energy = w0 * p.shear_energy_density(f[0]) + w1 * p.shear_energy_density(f[1]) + wq * p.volumetric_energy_density(j_bar);
    // ∂J̄/∂x over the quad's 8 dofs, and the gradient w_t P g_a.
    let mut dj = Vec8::zeros();
    for t in 0..2 {
        let stress = p.stress(f[t], j_bar);
        let cof = cofactor(f[t]);
        for c in 0..3 {
            let ga = grads[t][c];
            let n = qn.slot[3 * t + c];
            for i in 0..2 {
                g[2 * n + i] += w[t] * (stress[2 * i] * ga[0] + stress[2 * i + 1] * ga[1]);
                dj[2 * n + i] += w[t] / wq * (cof[2 * i] * ga[0] + cof[2 * i + 1] * ga[1]);
            }
        }
    }
    if !hessian {
        return QuadEval { energy, gradient: g, hessian: None, inverted };
    }
    let mut h = (wq * p.lambda) * dj * dj.transpose();
    let k = p.lambda * (j_bar - p.alpha);
    for t in 0..2 {
        for a in 0..3 {
            let (ga, na) = (grads[t][a], qn.slot[3 * t + a]);
            for b in 0..3 {
                let (gb, nb) = (grads[t][b], qn.slot[3 * t + b]);
                let shear = w[t] * p.mu * dot(ga, gb);
                let vol = k * w[t] * cross(ga, gb);
                h[(2 * na, 2 * nb)] += shear;
                h[(2 * na + 1, 2 * nb + 1)] += shear;
                h[(2 * na, 2 * nb + 1)] += vol;
                h[(2 * na + 1, 2 * nb)] -= vol;
            }
        }
    }
    QuadEval { energy, gradient: g, hessian: Some(h), inverted }
}

/// The nearest positive semi-definite matrix (negative eigenvalues set to zero).
pub(crate) fn project_psd(h: &Mat8) -> Mat8 {
    let sym = 0.5 * (h + h.transpose());
    // Only cells near inversion are indefinite; the rest pass a Cholesky test (a few hundred flops
    // against the eigen-decomposition's thousands: that was 9 % of a stroke at h = 1 µm). The
    // shift, 1e-12 of the largest diagonal entry, lets the rigid modes' zero eigenvalues through;
    // it leaves unclamped eigenvalues down to −1e-12 of the element's stiffness.
    let shift = 1e-12 * sym.diagonal().amax();
    if (sym + Mat8::identity() * shift).cholesky().is_some() {
        return sym;
    }
    let mut e = sym.symmetric_eigen();
    if e.eigenvalues.iter().all(|l| *l >= 0.0) {
        return sym;
    }
    e.eigenvalues.iter_mut().for_each(|l| *l = l.max(0.0));
    e.recompose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plaque::mesh::{self, BuildSpec};
    use crate::plaque::wall::WallMap;
    use crate::plaque::SolidMaterial;

    /// A small flat mesh (h = 1 µm) and its elements.
    fn small() -> (mesh::Mesh, Elements, [SnhParams; 2]) {
        let wall = WallMap::new(&[[0.0, 0.0], [20.0, 0.0]], &[[0.0, 1.0], [0.0, 1.0]]).expect("wall");
        let profile = mesh::Profile::new(&[[0.0, 6.0], [20.0, 6.0]]).expect("profile");
        let (rc, t_min) = mesh::row_counts(6.0, 1.0, 3.0, 1.3);
        let spec = BuildSpec { wall: &wall, profile: &profile, window: [0.0, 20.0], fine: [5.0, 15.0], media_um: 4.0, h: 1.0, growth: 1.3, cap: 4.0 };
        let m = mesh::build(&spec, rc, t_min);
        let plaque = SolidMaterial { youngs_modulus_mpa: 0.3, poisson_ratio: 0.45, density_kg_per_m3: 1050.0, fracture_energy_j_per_m2: 1.0, failure_strain: 0.2 };
        let media = SolidMaterial { youngs_modulus_mpa: 1.0, poisson_ratio: 0.3, ..plaque };
        let lame = [plaque.lame_un_per_um2(), media.lame_un_per_um2()];
        let el = Elements::new(&m, 30.0, &lame);
        (m, el, [SnhParams::of(&plaque), SnhParams::of(&media)])
    }

    /// A smooth finite deformation (stretch, shear, rotation) of the reference positions.
    fn deformed(m: &mesh::Mesh) -> Vec<V2> {
        m.x_ref.iter().map(|p| [p[0] + 0.15 * p[1] + 0.02 * p[0] * p[1] * 0.1, 0.9 * p[1] - 0.1 * p[0] + 0.03 * (p[0] * 0.3).sin()]).collect()
    }

    /// The analytic gradient and Hessian against central differences of the quad energy and of the
    /// analytic gradient, at a deformation with stretches of 10-20 % and a rotation.
    #[test]
    fn the_tangent_matches_finite_differences_of_the_element_energy() {
        let (m, el, params) = small();
        let x0 = deformed(&m);
        let eps = 1e-6;
        let (mut worst_g, mut worst_h) = (0.0_f64, 0.0_f64);
        for q in (0..el.mat.len()).step_by(7) {
            let qn = QuadNodes::of(&m.tri, q);
            let QuadEval { gradient: g, hessian: h, .. } = quad_energy_gradient_hessian(&m.tri, &el, &params, &x0, q, &qn, true);
            let h = h.expect("hessian");
            let scale_g = g.amax().max(1e-30);
            let scale_h = h.amax().max(1e-30);
            for d in 0..8 {
                let (n, i) = (qn.nodes[d / 2], d % 2);
                let mut xp = x0.clone();
                let mut xm = x0.clone();
                xp[n][i] += eps;
                xm[n][i] -= eps;
                let QuadEval { energy: ep, gradient: gp, .. } = quad_energy_gradient_hessian(&m.tri, &el, &params, &xp, q, &qn, false);
                let QuadEval { energy: em, gradient: gm, .. } = quad_energy_gradient_hessian(&m.tri, &el, &params, &xm, q, &qn, false);
                worst_g = worst_g.max(((ep - em) / (2.0 * eps) - g[d]).abs() / scale_g);
                for r in 0..8 {
                    worst_h = worst_h.max(((gp[r] - gm[r]) / (2.0 * eps) - h[(r, d)]).abs() / scale_h);
                }
            }
        }
        println!("gradient error {worst_g:.2e}, Hessian error {worst_h:.2e} of the largest entry");
        // Measured: 7.8e-10 (gradient) and 6.9e-10 (Hessian) of the largest entry, the central
        // differences' own rounding at ε = 1e-6 µm.
        assert!(worst_g < 1e-7 && worst_h < 1e-7, "gradient error {worst_g:.2e}, Hessian error {worst_h:.2e} of the largest entry");
    }

    /// The gradient is minus the explicit solver's internal force, node by node.
    #[test]
    fn the_gradient_is_the_explicit_solvers_internal_force() {
        let (m, el, params) = small();
        let x = deformed(&m);
        let mut f = vec![[0.0; 2]; x.len()];
        crate::plaque::elastic::add_forces::<false>(&m.tri, &el, &params, &x, &mut f, &[]);
        let mut g = vec![[0.0; 2]; x.len()];
        for q in 0..el.mat.len() {
            let qn = QuadNodes::of(&m.tri, q);
            let gq = quad_energy_gradient_hessian(&m.tri, &el, &params, &x, q, &qn, false).gradient;
            for a in 0..4 {
                g[qn.nodes[a]][0] += gq[2 * a];
                g[qn.nodes[a]][1] += gq[2 * a + 1];
            }
        }
        let worst = f.iter().zip(&g).map(|(a, b)| (a[0] + b[0]).abs().max((a[1] + b[1]).abs())).fold(0.0, f64::max);
        let scale = f.iter().map(|a| a[0].abs().max(a[1].abs())).fold(0.0, f64::max);
        assert!(worst <= 1e-12 * scale, "largest difference {worst:.3e} µN of {scale:.3e} µN");
    }
}
