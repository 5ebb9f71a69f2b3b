//! ALE column remap: a column whose surface was lowered by a cut gets its plaque rows redistributed
//! between n = 0 and the new surface (the grading rule of [`super::mesh`]), with displacement and
//! velocity interpolated linearly along the column to the new reference positions.

use super::elastic::strip_energy;
use super::solid::PlaqueSolid;
use super::vec2::{add, dot, lerp, sub, V2};

/// Linear interpolation of (u, v) at height `n` on a column sampled at increasing `ns`.
fn column_sample(ns: &[f64], us: &[V2], vs: &[V2], n: f64) -> (V2, V2) {
    let k = ns.partition_point(|x| *x <= n).clamp(1, ns.len() - 1);
    let (a, b) = (ns[k - 1], ns[k]);
    let t = if b > a { ((n - a) / (b - a)).clamp(0.0, 1.0) } else { 0.0 };
    (lerp(us[k - 1], us[k], t), lerp(vs[k - 1], vs[k], t))
}

impl PlaqueSolid {
    /// Lowers column `i`'s surface to `h_new` (not below the minimum plaque thickness) and remaps it;
    /// returns the strain and kinetic energy that left with the removed material and the remap,
    /// µN·µm.
    pub(super) fn lower_column(&mut self, i: usize, h_new: f64) -> f64 {
        let h_new = h_new.max(self.mesh.t_min);
        if h_new >= self.mesh.surface(i) - 1e-12 {
            return 0.0;
        }
        let cols = self.mesh.cols;
        let strips = i.saturating_sub(1)..(i + 1).min(cols - 1);
        let node_cols = i.saturating_sub(1)..(i + 2).min(cols);
        let before = strip_energy(&self.mesh, &self.el, &self.params, &self.x, strips.clone()) + self.columns_kinetic(node_cols.clone());
        self.remap_column(i, h_new);
        self.remaps += 1;
        self.scratch.statics.mesh_changed();
        for strip in strips.clone() {
            for j in 0..self.mesh.nr - 1 {
                let q = self.mesh.quad(strip, j);
                self.el.refresh_quad(&self.mesh, q, self.thickness, &self.lame);
            }
        }
        self.update_stability(strips.clone());
        self.recompute_masses(node_cols.clone());
        let after = strip_energy(&self.mesh, &self.el, &self.params, &self.x, strips) + self.columns_kinetic(node_cols);
        before - after
    }

    fn remap_column(&mut self, i: usize, h_new: f64) {
        let np = self.mesh.rc.n_plaque() + 1;
        let base = self.mesh.node(i, self.mesh.interface_row());
        let mut ns = std::mem::take(&mut self.scratch.col_n);
        let mut us = std::mem::take(&mut self.scratch.col_u);
        let mut vs = std::mem::take(&mut self.scratch.col_v);
        ns.clear();
        us.clear();
        vs.clear();
        for k in base..base + np {
            ns.push(self.mesh.n_ref[k]);
            us.push(sub(self.x[k], self.mesh.x_ref[k]));
            vs.push(self.v[k]);
        }
        let mut rows = std::mem::take(&mut self.scratch.rows);
        self.mesh.set_plaque_rows(i, h_new, &mut rows);
        self.scratch.rows = rows;
        for k in base..base + np {
            let (u, v) = column_sample(&ns, &us, &vs, self.mesh.n_ref[k]);
            self.x[k] = add(self.mesh.x_ref[k], u);
            if self.inv_m[k] > 0.0 {
                self.v[k] = v;
            }
        }
        self.scratch.col_n = ns;
        self.scratch.col_u = us;
        self.scratch.col_v = vs;
    }

    fn columns_kinetic(&self, cols: std::ops::Range<usize>) -> f64 {
        let nr = self.mesh.nr;
        (cols.start * nr..cols.end * nr).map(|k| 0.5 * self.m[k] * dot(self.v[k], self.v[k])).sum()
    }

    /// Selective mass scaling of the remapped cells: each gets the density its new shape needs.
    fn update_stability(&mut self, strips: std::ops::Range<usize>) {
        for strip in strips {
            for j in 0..self.mesh.nr - 1 {
                let q = self.mesh.quad(strip, j);
                self.rho_q[q] = self.cell_density(q);
            }
        }
    }
}
