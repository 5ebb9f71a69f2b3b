//! Internal forces and strain energy of the linear triangles (one-point quadrature), Stable
//! Neo-Hookean in plane strain, with the mean dilatation of each quad's two triangles.
//!
//! For a triangle with reference edge matrix D_m = [X₁ − X₀ | X₂ − X₀] and deformed D_s, F = D_s D_m⁻¹;
//! the energy W Ψ(F) (W = reference area × out-of-plane thickness) gives the nodal forces
//! −W P D_m⁻ᵀ (columns on nodes 1 and 2, their negative sum on node 0).

use nalgebra::Matrix3;

use super::material::{det, largest_stretch, SnhParams};
use super::mesh::Mesh;
use super::vec2::{inv2, V2};

/// Per-triangle reference data, rebuilt for the quads an ALE remap touches.
#[derive(Debug, Clone)]
pub(crate) struct Elements {
    /// D_m⁻¹ per triangle, [a₁₁, a₁₂, a₂₁, a₂₂], 1/µm.
    pub dm_inv: Vec<[f64; 4]>,
    /// Reference area × thickness per triangle, µm³.
    pub w: Vec<f64>,
    /// ρ ω²_max of each triangle's element eigenproblem with its own lumped mass, µN/µm⁴ (divide by
    /// the density for ω², 1/µs²).
    pub rho_omega2: Vec<f64>,
    /// Material index per quad (0 plaque, 1 media).
    pub mat: Vec<u8>,
}

impl Elements {
    /// Reference data of every triangle.
    pub(crate) fn new(mesh: &Mesh, thickness: f64, lame: &[(f64, f64); 2]) -> Self {
        let nt = mesh.tri.len();
        let mut e = Self { dm_inv: vec![[0.0; 4]; nt], w: vec![0.0; nt], rho_omega2: vec![0.0; nt], mat: vec![0; nt / 2] };
        for q in 0..nt / 2 {
            let j = q % (mesh.nr - 1);
            e.mat[q] = u8::from(mesh.quad_row_is_media(j));
            e.refresh_quad(mesh, q, thickness, lame);
        }
        e
    }

    /// Recomputes the two triangles of quad `q` from the mesh's reference positions.
    pub(crate) fn refresh_quad(&mut self, mesh: &Mesh, q: usize, thickness: f64, lame: &[(f64, f64); 2]) {
        let (mu, lambda) = lame[self.mat[q] as usize];
        for t in [2 * q, 2 * q + 1] {
            let [a, b, c] = mesh.tri[t].map(|k| mesh.x_ref[k as usize]);
            let dm = [b[0] - a[0], c[0] - a[0], b[1] - a[1], c[1] - a[1]];
            let area = 0.5 * (dm[0] * dm[3] - dm[1] * dm[2]);
            let inv = inv2(dm).unwrap_or([0.0; 4]);
            self.dm_inv[t] = inv;
            self.w[t] = area.max(0.0) * thickness;
            self.rho_omega2[t] = 3.0 * cst_max_eigenvalue(inv, mu, lambda);
        }
    }
}

/// Largest eigenvalue of Bᵀ D B of a linear triangle (plane strain, 3-D Lamé μ, λ), µN/µm⁴: the
/// non-zero spectrum equals that of Lᵀ (B Bᵀ) L with D = L Lᵀ.
fn cst_max_eigenvalue(dm_inv: [f64; 4], mu: f64, lambda: f64) -> f64 {
    let g1 = [dm_inv[0], dm_inv[1]];
    let g2 = [dm_inv[2], dm_inv[3]];
    let g0 = [-g1[0] - g2[0], -g1[1] - g2[1]];
    let (mut bb, mut cc, mut bc) = (0.0, 0.0, 0.0);
    for g in [g0, g1, g2] {
        bb += g[0] * g[0];
        cc += g[1] * g[1];
        bc += g[0] * g[1];
    }
    let bbt = Matrix3::new(bb, 0.0, bc, 0.0, cc, bc, bc, bc, bb + cc);
    let d = Matrix3::new(lambda + 2.0 * mu, lambda, 0.0, lambda, lambda + 2.0 * mu, 0.0, 0.0, 0.0, mu);
    match d.cholesky() {
        Some(ch) => {
            let l = ch.l();
            let m = l.transpose() * bbt * l;
            m.symmetric_eigenvalues().max()
        }
        None => 0.0,
    }
}

/// Deformation gradient of triangle `t` at positions `x`.
#[inline]
pub(crate) fn deformation_gradient(tri: [u32; 3], dm_inv: [f64; 4], x: &[V2]) -> [f64; 4] {
    let [a, b, c] = tri.map(|k| x[k as usize]);
    let ds = [b[0] - a[0], c[0] - a[0], b[1] - a[1], c[1] - a[1]];
    [ds[0] * dm_inv[0] + ds[1] * dm_inv[2], ds[0] * dm_inv[1] + ds[1] * dm_inv[3], ds[2] * dm_inv[0] + ds[3] * dm_inv[2], ds[2] * dm_inv[1] + ds[3] * dm_inv[3]]
}

/// What the measuring pass returns.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ElasticMeasure {
    /// Strain energy, µN·µm.
    pub energy: f64,
    /// Largest principal stretch over all triangles.
    pub max_stretch: f64,
    /// Largest principal stretch over triangles not in an excluded quad (the cut tips).
    pub max_stretch_away: f64,
}

/// Adds the internal forces at `x` to `f` (which the caller zeroes); with `MEASURE`, also returns the
/// strain energy and stretches (quads in `exclude` are left out of `max_stretch_away`).
pub(crate) fn add_forces<const MEASURE: bool>(tri: &[[u32; 3]], el: &Elements, params: &[SnhParams; 2], x: &[V2], f: &mut [V2], exclude: &[usize]) -> ElasticMeasure {
    let mut out = ElasticMeasure::default();
    for q in 0..el.mat.len() {
        let p = &params[el.mat[q] as usize];
        let (t0, t1) = (2 * q, 2 * q + 1);
        let f0 = deformation_gradient(tri[t0], el.dm_inv[t0], x);
        let f1 = deformation_gradient(tri[t1], el.dm_inv[t1], x);
        let (w0, w1) = (el.w[t0], el.w[t1]);
        let wq = w0 + w1;
        if wq <= 0.0 {
            continue;
        }
        let j_bar = (w0 * det(f0) + w1 * det(f1)) / wq;
        scatter(tri[t0], el.dm_inv[t0], w0, p.stress(f0, j_bar), f);
        scatter(tri[t1], el.dm_inv[t1], w1, p.stress(f1, j_bar), f);
        if MEASURE {
            out.energy += w0 * p.shear_energy_density(f0) + w1 * p.shear_energy_density(f1) + wq * p.volumetric_energy_density(j_bar);
            let st = largest_stretch(f0).max(largest_stretch(f1));
            out.max_stretch = out.max_stretch.max(st);
            if st > out.max_stretch_away && !exclude.contains(&q) {
                out.max_stretch_away = st;
            }
        }
    }
    out
}

/// f_a −= W P D_m⁻ᵀ columns (nodes 1, 2), node 0 gets their sum.
#[inline]
fn scatter(t: [u32; 3], dm_inv: [f64; 4], w: f64, p: [f64; 4], f: &mut [V2]) {
    // H = W P D_m⁻ᵀ: H_ik = W Σ_j P_ij (D_m⁻¹)_kj.
    let h00 = w * (p[0] * dm_inv[0] + p[1] * dm_inv[1]);
    let h01 = w * (p[0] * dm_inv[2] + p[1] * dm_inv[3]);
    let h10 = w * (p[2] * dm_inv[0] + p[3] * dm_inv[1]);
    let h11 = w * (p[2] * dm_inv[2] + p[3] * dm_inv[3]);
    let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
    f[b][0] -= h00;
    f[b][1] -= h10;
    f[c][0] -= h01;
    f[c][1] -= h11;
    f[a][0] += h00 + h01;
    f[a][1] += h10 + h11;
}

/// Strain energy of the quads in strips `strips` (all rows), µN·µm, at `x`.
pub(crate) fn strip_energy(mesh: &Mesh, el: &Elements, params: &[SnhParams; 2], x: &[V2], strips: std::ops::Range<usize>) -> f64 {
    let mut e = 0.0;
    for i in strips {
        for j in 0..mesh.nr - 1 {
            e += quad_energy(mesh, el, params, x, mesh.quad(i, j));
        }
    }
    e
}

/// Strain energy of quad `q`, µN·µm.
pub(crate) fn quad_energy(mesh: &Mesh, el: &Elements, params: &[SnhParams; 2], x: &[V2], q: usize) -> f64 {
    let p = &params[el.mat[q] as usize];
    let (t0, t1) = (2 * q, 2 * q + 1);
    let f0 = deformation_gradient(mesh.tri[t0], el.dm_inv[t0], x);
    let f1 = deformation_gradient(mesh.tri[t1], el.dm_inv[t1], x);
    let (w0, w1) = (el.w[t0], el.w[t1]);
    if w0 + w1 <= 0.0 {
        return 0.0;
    }
    let j_bar = (w0 * det(f0) + w1 * det(f1)) / (w0 + w1);
    w0 * p.shear_energy_density(f0) + w1 * p.shear_energy_density(f1) + (w0 + w1) * p.volumetric_energy_density(j_bar)
}

/// Adds the Kelvin-Voigt viscous forces −τ K₀ v to `f` (K₀ the small-strain plane-strain stiffness,
/// τ = `tau_us` the retardation time, µs): the rate stress τ (μ (L + Lᵀ) + λ tr L̄ I) with L = V D_m⁻¹
/// the velocity gradient and tr L̄ the quad pair's mean (as the elastic mean dilatation). Its
/// dissipation τ ∫ L:C:L is never negative.
pub(crate) fn add_viscous_forces(tri: &[[u32; 3]], el: &Elements, lame: &[(f64, f64); 2], tau_us: f64, v: &[V2], f: &mut [V2]) {
    for q in 0..el.mat.len() {
        add_quad_rate_forces(tri, el, lame, tau_us, v, q, f);
    }
}

/// −K₀ u of the small-strain plane-strain stiffness (with the quads' mean dilatation) at
/// displacements `u`, added to `f`, µN: the Kelvin-Voigt operator with τ = 1.
pub(crate) fn add_linear_forces(tri: &[[u32; 3]], el: &Elements, lame: &[(f64, f64); 2], u: &[V2], f: &mut [V2]) {
    add_viscous_forces(tri, el, lame, 1.0, u, f);
}

/// −K₀ u of the quads `quads` only, added to `f`, µN.
pub(crate) fn add_linear_forces_of(tri: &[[u32; 3]], el: &Elements, lame: &[(f64, f64); 2], u: &[V2], quads: impl Iterator<Item = usize>, f: &mut [V2]) {
    for q in quads {
        add_quad_rate_forces(tri, el, lame, 1.0, u, q, f);
    }
}

/// The rate-stress forces of quad `q` (see [`add_viscous_forces`]). Always inlined: the
/// Kelvin-Voigt pass over every quad is a third of a stroke.
#[inline(always)]
fn add_quad_rate_forces(tri: &[[u32; 3]], el: &Elements, lame: &[(f64, f64); 2], tau_us: f64, v: &[V2], q: usize, f: &mut [V2]) {
    let (mu, lambda) = lame[el.mat[q] as usize];
    let (t0, t1) = (2 * q, 2 * q + 1);
    let (w0, w1) = (el.w[t0], el.w[t1]);
    if w0 + w1 <= 0.0 {
        return;
    }
    let l0 = deformation_gradient(tri[t0], el.dm_inv[t0], v);
    let l1 = deformation_gradient(tri[t1], el.dm_inv[t1], v);
    let tr = (w0 * (l0[0] + l0[3]) + w1 * (l1[0] + l1[3])) / (w0 + w1);
    for (t, l, w) in [(t0, l0, w0), (t1, l1, w1)] {
        let shear = l[1] + l[2];
        let p = [tau_us * (2.0 * mu * l[0] + lambda * tr), tau_us * mu * shear, tau_us * mu * shear, tau_us * (2.0 * mu * l[3] + lambda * tr)];
        scatter(tri[t], el.dm_inv[t], w, p, f);
    }
}
