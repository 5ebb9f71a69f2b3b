//! Coulomb friction inside Newton.
//!
//! A slipping node k carries the friction force μ λ_n against its slip, with λ_n = n·∂E/∂x_k its
//! normal reaction at the current state. So the tangential row of that node's residual is
//! r_t = t·g_k − μ dir n·g_k, and its Jacobian is the symmetric tangent K plus one unsymmetric row
//! per slipping node:
//!
//!   J = K + Σ_c e_c w_cᵀ,  w_c = −μ dir ∂(n·g_k)/∂u,
//!
//! e_c the unit vector of the node's tangential unknown. The held Cholesky factor of K solves J by
//! the Woodbury identity, J⁻¹b = y − Z (I + WᵀZ)⁻¹ Wᵀy with y = K⁻¹b and Z = K⁻¹E: m more solves
//! for each factor and set of slipping nodes (kept while both are), and an m × m dense solve per
//! Newton step.
//!
//! Why: with λ_n frozen over an active-set round (the earlier scheme) every round was one step of
//! a fixed-point iteration on λ_n, which near a pinch stops contracting (the default job at 100
//! strokes/s and h = 2 µm ran out of rounds at t = 17217.5 µs, each round moving λ_n by as much
//! as the last), and λ_n's change was 2 256 of the 3 242 active-set changes that made the default
//! stroke at h = 2 µm solve a round again.

use nalgebra::{DMatrix, DVector};

use super::contact::Mode;
use super::system::Tangent;
use super::tangent::quad_energy_gradient_hessian;
use super::{Frame, QuasiStaticSolid};
use crate::plaque::vec2::{dot, V2};

/// One slipping node's unsymmetric Jacobian row: the tangential unknown `dof` and the sparse
/// w_c = −μ dir ∂(n·g_k)/∂u over the free unknowns, µN/µm.
#[derive(Debug, Clone)]
pub(crate) struct FrictionRow {
    dof: usize,
    w: Vec<(usize, f64)>,
}

/// Z = K⁻¹E for the factor it was computed with and the slipping nodes' unknowns.
#[derive(Debug, Default)]
pub(crate) struct WoodburyCache {
    factorisation: usize,
    dofs: Vec<usize>,
    z: Vec<Vec<f64>>,
}

/// The normal reaction λ_n = n·g_k (µN) of node `node` on a tool face of outward normal
/// `normal`, clamped at 0 (a pulled node leaves the contact at the round's end).
pub(super) fn normal_reaction(g: &[V2], node: usize, normal: V2) -> f64 {
    dot(g[node], normal).max(0.0)
}

impl QuasiStaticSolid {
    /// The unsymmetric rows of every slipping node with friction and a positive normal reaction
    /// at `x` (gradient `g`), in the nodes' `frames`.
    pub(super) fn friction_rows(&self, x: &[V2], g: &[V2], frames: &[Frame]) -> Vec<FrictionRow> {
        let m = &self.model;
        let mut rows = Vec::new();
        for c in &self.contacts {
            let Mode::Slip { dir, mu } = c.mode else { continue };
            if mu <= 0.0 || normal_reaction(g, c.node, c.normal) <= 0.0 {
                continue;
            }
            let mut w: Vec<(usize, f64)> = Vec::new();
            for &q in &self.node_quads[c.node] {
                let qn = &self.quads[q];
                let Some(h) = quad_energy_gradient_hessian(&m.mesh.tri, &m.el, &m.params, x, q, qn, true).hessian else { continue };
                for a in (0..4).filter(|&a| qn.nodes[a] == c.node) {
                    for b in 0..4 {
                        let nb = qn.nodes[b];
                        let fb = frames[nb];
                        // n·H_ab: the row of ∂(n·g_k)/∂x_b, then along b's frame axes.
                        let nh =
                            [c.normal[0] * h[(2 * a, 2 * b)] + c.normal[1] * h[(2 * a + 1, 2 * b)], c.normal[0] * h[(2 * a, 2 * b + 1)] + c.normal[1] * h[(2 * a + 1, 2 * b + 1)]];
                        for (d, axis) in [fb.t, fb.n].iter().enumerate() {
                            if fb.active[d] {
                                add_entry(&mut w, 2 * nb + d, -mu * dir * dot(nh, *axis));
                            }
                        }
                    }
                }
            }
            rows.push(FrictionRow { dof: 2 * c.node, w });
        }
        rows
    }
}

fn add_entry(w: &mut Vec<(usize, f64)>, dof: usize, v: f64) {
    match w.iter_mut().find(|e| e.0 == dof) {
        Some(e) => e.1 += v,
        None => w.push((dof, v)),
    }
}

fn dot_sparse(w: &[(usize, f64)], y: &[f64]) -> f64 {
    w.iter().map(|(i, v)| v * y[*i]).sum()
}

/// Turns `d` = K⁻¹b (the held factor's solve) into J⁻¹b for J = K + Σ e_c w_cᵀ (the module's
/// Woodbury identity). Leaves `d` as it is when there are no rows or the capacitance matrix
/// I + WᵀZ is singular (then the step is the symmetric one, and the line search judges it).
pub(crate) fn apply_friction_jacobian(d: &mut [f64], rows: &[FrictionRow], cache: &mut WoodburyCache, tangent: &mut Tangent) {
    if rows.is_empty() {
        return;
    }
    let dofs: Vec<usize> = rows.iter().map(|r| r.dof).collect();
    if cache.factorisation != tangent.factorisations || cache.dofs != dofs {
        cache.z = dofs
            .iter()
            .map(|&dof| {
                let mut e = vec![0.0; d.len()];
                e[dof] = 1.0;
                tangent.solve(&mut e);
                e
            })
            .collect();
        cache.factorisation = tangent.factorisations;
        cache.dofs = dofs;
    }
    let m = rows.len();
    let capacitance = DMatrix::from_fn(m, m, |a, b| f64::from(u8::from(a == b)) + dot_sparse(&rows[a].w, &cache.z[b]));
    let s = DVector::from_fn(m, |a, _| dot_sparse(&rows[a].w, d));
    let Some(zeta) = capacitance.lu().solve(&s).filter(|z| z.iter().all(|v| v.is_finite())) else { return };
    for (zb, k) in cache.z.iter().zip(zeta.iter()) {
        for (di, zi) in d.iter_mut().zip(zb) {
            *di -= zi * k;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Woodbury step equals a dense LU solve of K + Σ e_c w_cᵀ, for an SPD K over three nodes
    /// (all coupled) and two unsymmetric rows.
    #[test]
    fn the_woodbury_step_solves_the_unsymmetric_jacobian() {
        let nb: Vec<Vec<usize>> = (0..3).map(|_| vec![0, 1, 2]).collect();
        let mut t = Tangent::new(&nb).expect("pattern");
        // K = A Aᵀ + 6 I with a fixed A: symmetric positive definite.
        let a = DMatrix::from_fn(6, 6, |i, j| ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.5);
        let k = &a * a.transpose() + DMatrix::identity(6, 6) * 6.0;
        for p in 0..3 {
            for q in 0..3 {
                t.add_block_at(t.block_slots(p, q), p, q, [[k[(2 * p, 2 * q)], k[(2 * p, 2 * q + 1)]], [k[(2 * p + 1, 2 * q)], k[(2 * p + 1, 2 * q + 1)]]]);
            }
        }
        t.factor().expect("SPD");
        let rows = vec![FrictionRow { dof: 0, w: vec![(1, 0.8), (2, -1.1), (5, 0.4)] }, FrictionRow { dof: 4, w: vec![(4, -0.7), (3, 0.9)] }];
        let mut j = k.clone();
        for r in &rows {
            for &(c, v) in &r.w {
                j[(r.dof, c)] += v;
            }
        }
        let b = DVector::from_fn(6, |i, _| (i as f64 - 2.5) * 0.7);
        let want = j.lu().solve(&b).expect("J is regular");
        let mut d: Vec<f64> = b.iter().copied().collect();
        t.solve(&mut d);
        let mut cache = WoodburyCache::default();
        apply_friction_jacobian(&mut d, &rows, &mut cache, &mut t);
        for i in 0..6 {
            assert!((d[i] - want[i]).abs() < 1e-12 * want.amax(), "unknown {i}: {} against {}", d[i], want[i]);
        }
        // The cached K⁻¹E serves a second right-hand side with the same factor and rows.
        let mut d2: Vec<f64> = b.iter().map(|v| 2.0 * v).collect();
        t.solve(&mut d2);
        apply_friction_jacobian(&mut d2, &rows, &mut cache, &mut t);
        assert!((0..6).all(|i| (d2[i] - 2.0 * want[i]).abs() < 1e-12 * want.amax()));
    }
}
