//! The wall pressure of the quasi-static tissue.
//!
//! The explicit solid's selective mass scaling raises the density of every cell of width h, and
//! under the fine zone the columns keep width h down to the window's bottom: the whole stack under
//! the tools is heavy, and its first mode falls to the order of the stroke rate (the real tissue's
//! is some 30 times faster). The interface stress of the dynamic solution then rings with a period
//! the solver sets, and its peak follows the Mach setting and the mesh. The tools' loads do not:
//! they are set at the edge, where the Mach rule bounds the inertia.
//!
//! So the wall pressure is taken from the tissue's quasi-static response to those loads. The real
//! tissue filters what is faster than its first mode (computed with the real densities); the loads
//! are therefore averaged over windows of that mode's period, and for each window the linear-elastic
//! window (the small-strain stiffness K₀ of the current reference mesh, with its supports) is
//! solved under them. The pressure is the normal force the plaque's bottom row of cells exerts on
//! each interface node over the node's share of the interface: the variationally consistent
//! traction, which sums exactly to the load the plaque passes down.
//!
//! The solve is direct: the structured mesh numbers its nodes column by column, so K₀ is banded
//! (half-bandwidth 2 nr + 3 unknowns), assembled by probing the stiffness operator with nine
//! colours of nodes and factored by banded Cholesky, again only when an ALE remap has changed the
//! reference mesh since the last window.

use super::elastic::{add_linear_forces, add_linear_forces_of};
use super::error::PlaqueError;
use super::measure::{wall_pressure_peak, WallPressure, WallPressureSample};
use super::vec2::{dot, len, sub, V2};
use super::PlaqueSolid;

/// Stiffness of the penalty that holds a roller node on its track, relative to the largest
/// diagonal entry of K₀.
const ROLLER_PENALTY: f64 = 1e8;

/// The loads of the current window and the last window's answer.
#[derive(Debug, Clone, Default)]
pub(crate) struct StaticState {
    /// Contact and edge impulses on each node so far in the window, µN·µs.
    impulse: Vec<V2>,
    /// Steps so far in the window.
    steps: usize,
    /// Time so far in the window, µs.
    time_us: f64,
    /// The last window's wall pressure, held until the next window closes.
    held: Option<WallPressure>,
    /// The pressure at each interface node read in the last window (its peak is `held`).
    held_profile: Vec<WallPressureSample>,
    /// K₀'s Cholesky factor, with the supports.
    band: Band,
    /// True while `band` is the factor of the current reference mesh.
    factored: bool,
}

impl StaticState {
    /// Marks the factor stale: the reference mesh changed (an ALE remap).
    pub(crate) fn mesh_changed(&mut self) {
        self.factored = false;
    }

    /// Adds impulse `j` (µN·µs) on node `k` to the window's loads.
    pub(crate) fn add_impulse(&mut self, n_nodes: usize, k: usize, j: V2) {
        self.impulse.resize(n_nodes, [0.0; 2]);
        self.impulse[k] = [self.impulse[k][0] + j[0], self.impulse[k][1] + j[1]];
    }
}

impl PlaqueSolid {
    /// Closes the step in the quasi-static window: when the window is full, solves for its mean
    /// loads. Returns the last closed window's peak interface pressure, `None` without a media layer;
    /// an error when the window's stiffness is singular (no pressure is read from it then).
    pub(super) fn quasi_static_wall_pressure(&mut self) -> Result<Option<WallPressure>, PlaqueError> {
        if self.mesh.interface_row() == 0 {
            return Ok(None);
        }
        let mut st = std::mem::take(&mut self.scratch.statics);
        st.steps += 1;
        st.time_us += self.plan.dt;
        if st.steps >= self.plan.static_window_steps {
            st.impulse.resize(self.x.len(), [0.0; 2]);
            let loads: Vec<V2> = st.impulse.iter().map(|j| [j[0] / st.time_us, j[1] / st.time_us]).collect();
            if !st.factored {
                if let Err(node) = self.factor_stiffness(&mut st.band) {
                    let time_us = self.time_us;
                    self.scratch.statics = st;
                    return Err(self.singular_window(node, time_us));
                }
                st.factored = true;
            }
            let u = self.static_displacements(&loads, &st.band);
            let read = self.columns_read(&loads);
            st.held_profile = self.interface_pressure(&u, &read);
            st.held = Some(wall_pressure_peak(&st.held_profile, self.interface_start()));
            st.impulse.iter_mut().for_each(|j| *j = [0.0; 2]);
            (st.steps, st.time_us) = (0, 0.0);
        }
        let held = st.held;
        self.scratch.statics = st;
        Ok(Some(held.unwrap_or_else(|| wall_pressure_peak(&[], self.interface_start()))))
    }

    /// Where a reading with no pressure is reported: the interface's first node (arc length, µm;
    /// deformed point, vessel frame, µm).
    fn interface_start(&self) -> (f64, V2) {
        (self.mesh.s[0], self.x[self.mesh.node(0, self.mesh.interface_row())])
    }

    /// The error of a window whose linear stiffness is singular at `node`.
    fn singular_window(&self, node: usize, time_us: f64) -> PlaqueError {
        let (s_um, n_um) = self.wall.coords(self.x[node.min(self.x.len() - 1)]);
        PlaqueError::NoEquilibrium {
            event: "the wall pressure's static solve".into(),
            time_us,
            material: if node % self.mesh.nr < self.mesh.interface_row() { "media" } else { "plaque" },
            problem: format!("the window's stiffness is singular at node {node} (s = {s_um:.2} µm, n = {n_um:.2} µm): a part of the tissue that nothing holds"),
            hint: "coarsen `cutting.mesh_um`, or report the scene: a cut that leaves a piece of tissue attached to nothing should have removed it",
        }
    }

    /// Which columns' interface pressure is read under `loads` (µN per node): all but those nearer
    /// to a window end than their plaque is thick. The window's ends are pinned, an artificial
    /// support where the real plaque thins out, and the clamped corner it makes with the bonded
    /// interface concentrates stress over about that length (on the default stroke at h = 2 µm the
    /// peak, 1.36 kPa, was 28 µm from the end, where the plaque is 73.5 µm thick, with every load
    /// 250 µm away and 1.22 kPa under them). A load inside that zone keeps it read: a tool pressing
    /// a deposit's thin edge is what the wall feels there.
    pub(super) fn columns_read(&self, loads: &[V2]) -> Vec<bool> {
        let (cols, top) = (self.mesh.cols, self.mesh.top_row());
        let (s0, s1) = (self.mesh.s[0], self.mesh.s[cols - 1]);
        let in_end_zone = |i: usize| -> Option<bool> {
            let t = self.mesh.surface(i);
            if self.mesh.s[i] - s0 < t {
                Some(false)
            } else if s1 - self.mesh.s[i] < t {
                Some(true)
            } else {
                None
            }
        };
        let loaded = |right: bool| (0..cols).any(|i| in_end_zone(i) == Some(right) && loads[self.mesh.node(i, top)] != [0.0; 2]);
        let (left_loaded, right_loaded) = (loaded(false), loaded(true));
        (0..cols)
            .map(|i| match in_end_zone(i) {
                None => true,
                Some(true) => right_loaded,
                Some(false) => left_loaded,
            })
            .collect()
    }

    /// The last closed window's pressure at each interface node read (empty before the first).
    pub(super) fn wall_pressure_profile(&self) -> Vec<WallPressureSample> {
        self.scratch.statics.held_profile.clone()
    }

    /// The compressive traction the plaque exerts on the media at displacements `u`, at each
    /// interface node of the columns `read` (pinned nodes left out), kPa.
    pub(super) fn interface_pressure(&self, u: &[V2], read: &[bool]) -> Vec<WallPressureSample> {
        let ji = self.mesh.interface_row();
        let mut f = vec![[0.0; 2]; u.len()];
        let quads = (0..self.mesh.cols - 1).map(|i| self.mesh.quad(i, ji));
        add_linear_forces_of(&self.mesh.tri, &self.el, &self.lame, u, quads, &mut f);
        let mut out = Vec::new();
        for i in 0..self.mesh.cols {
            let share = self.interface_share(i, ji);
            let k = self.mesh.node(i, ji);
            if share <= 0.0 || self.pinned[k] || !read[i] {
                continue;
            }
            let pressure = -dot(f[k], self.mesh.normal[i]) / (share * self.thickness);
            out.push(WallPressureSample { s_um: self.mesh.s[i], point_um: self.x[k], kpa: crate::units::un_per_um2_to_kpa(pressure.max(0.0)) });
        }
        out
    }

    /// The largest of [`Self::interface_pressure`] (as the step reports it).
    #[cfg(test)]
    fn interface_pressure_peak(&self, u: &[V2], read: &[bool]) -> WallPressure {
        wall_pressure_peak(&self.interface_pressure(u, read), self.interface_start())
    }

    /// Half the reference interface length on either side of column `i`, µm.
    fn interface_share(&self, i: usize, ji: usize) -> f64 {
        let at = |k: usize| self.mesh.x_ref[self.mesh.node(k, ji)];
        let left = if i > 0 { len(sub(at(i), at(i - 1))) } else { 0.0 };
        let right = if i + 1 < self.mesh.cols { len(sub(at(i + 1), at(i))) } else { 0.0 };
        0.5 * (left + right)
    }

    /// Assembles K₀ with the supports (pinned nodes fixed, roller nodes on their track) into `band`
    /// and factors it.
    /// `Err(node)` when K₀ is singular there (see [`Band::factor`]).
    pub(super) fn factor_stiffness(&self, band: &mut Band) -> Result<(), usize> {
        self.assemble_stiffness(band);
        band.factor().map_err(|dof| dof / 2)
    }

    /// The solution u of K₀ u = f, µm, for nodal forces `f` (µN), with `band` from
    /// [`Self::factor_stiffness`].
    pub(super) fn static_displacements(&self, f: &[V2], band: &Band) -> Vec<V2> {
        let mut rhs: Vec<f64> = f.iter().flat_map(|v| [v[0], v[1]]).collect();
        for (k, pinned) in self.pinned.iter().enumerate() {
            if *pinned {
                rhs[2 * k] = 0.0;
                rhs[2 * k + 1] = 0.0;
            }
        }
        band.solve(&mut rhs);
        rhs.chunks_exact(2).map(|c| [c[0], c[1]]).collect()
    }

    /// K₀ in band form, probed with the nine node colours (i mod 3, j mod 3) in both directions:
    /// two nodes of one colour never share a quad's neighbour, so each probe's response at a node
    /// is one column entry.
    fn assemble_stiffness(&self, band: &mut Band) {
        let (nr, nodes) = (self.mesh.nr, self.x.len());
        band.reset(2 * nodes, 2 * nr + 3);
        let mut e = vec![[0.0; 2]; nodes];
        let mut y = vec![[0.0; 2]; nodes];
        for colour in 0..9 {
            let (column_mod, row_mod) = (colour / 3, colour % 3);
            // The one node index of this colour among x − 1, x, x + 1, if any.
            let near = |x: usize, m: usize| (x.saturating_sub(1)..=x + 1).find(|c| c % 3 == m);
            for d in 0..2 {
                for (k, v) in e.iter_mut().enumerate() {
                    *v = [0.0; 2];
                    if (k / nr) % 3 == column_mod && (k % nr) % 3 == row_mod {
                        v[d] = 1.0;
                    }
                }
                y.iter_mut().for_each(|v| *v = [0.0; 2]);
                add_linear_forces(&self.mesh.tri, &self.el, &self.lame, &e, &mut y);
                for (row, yv) in y.iter().enumerate() {
                    let (Some(ci), Some(cj)) = (near(row / nr, column_mod), near(row % nr, row_mod)) else { continue };
                    if cj >= nr || ci * nr + cj >= nodes {
                        continue;
                    }
                    let col = 2 * (ci * nr + cj) + d;
                    for (dr, value) in yv.iter().enumerate() {
                        // add_linear_forces gives −K₀ e.
                        band.set(2 * row + dr, col, -value);
                    }
                }
            }
        }
        self.apply_supports_to(band);
    }

    fn apply_supports_to(&self, band: &mut Band) {
        for (k, pinned) in self.pinned.iter().enumerate() {
            if *pinned {
                band.fix(2 * k);
                band.fix(2 * k + 1);
            }
        }
        let penalty = ROLLER_PENALTY * band.max_diagonal();
        for &(k, t) in &self.slide {
            add_along(band, k, [-t[1], t[0]], penalty);
        }
        // A window held by rollers alone may slide along them as a whole (free ends on a flat
        // wall): K₀ is singular there. The middle roller is held along its track as well, which
        // fixes that rigid motion and nothing else (the loads the pressure is read under are the
        // tools', balanced by the rollers' normal reactions and this one).
        if !self.pinned.iter().any(|p| *p) {
            if let Some(&(k, t)) = self.slide.get(self.slide.len() / 2) {
                add_along(band, k, t, penalty);
            }
        }
    }
}

/// Adds the stiffness `k` of a spring along the unit vector `d` at node `k` to `band`.
fn add_along(band: &mut Band, node: usize, d: V2, k: f64) {
    for a in 0..2 {
        for b in 0..=a {
            band.add(2 * node + a, 2 * node + b, k * d[a] * d[b]);
        }
    }
}

/// Σ aᵢ bᵢ with four partial sums, which the compiler can keep in vector registers (a single
/// running sum is a chain it may not reorder).
#[inline]
fn dot_slices(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// A symmetric banded matrix (lower band stored row by row) and its Cholesky factor in place.
#[derive(Debug, Clone, Default)]
pub(crate) struct Band {
    n: usize,
    /// Half-bandwidth: entries (r, c) with r − b ≤ c ≤ r.
    b: usize,
    a: Vec<f64>,
}

impl Band {
    fn reset(&mut self, n: usize, b: usize) {
        (self.n, self.b) = (n, b.min(n.saturating_sub(1)));
        self.a.clear();
        self.a.resize(n * (self.b + 1), 0.0);
    }

    #[inline]
    fn at(&self, r: usize, c: usize) -> usize {
        r * (self.b + 1) + self.b + c - r
    }

    /// Sets (r, c) of the lower triangle (an upper entry is the symmetric one and is skipped).
    fn set(&mut self, r: usize, c: usize, v: f64) {
        if c <= r && r - c <= self.b {
            let i = self.at(r, c);
            self.a[i] = v;
        }
    }

    fn add(&mut self, r: usize, c: usize, v: f64) {
        let i = self.at(r, c);
        self.a[i] += v;
    }

    fn max_diagonal(&self) -> f64 {
        (0..self.n).map(|r| self.a[self.at(r, r)]).fold(0.0, f64::max)
    }

    /// Makes unknown `r` decoupled with a unit diagonal.
    fn fix(&mut self, r: usize) {
        for c in r.saturating_sub(self.b)..r {
            let i = self.at(r, c);
            self.a[i] = 0.0;
        }
        for rr in r + 1..(r + self.b + 1).min(self.n) {
            let i = self.at(rr, r);
            self.a[i] = 0.0;
        }
        let i = self.at(r, r);
        self.a[i] = 1.0;
    }

    /// A = L Lᵀ in place; `Err(r)` at the first non-positive pivot r (a singular or indefinite
    /// matrix: a part of the window that nothing holds). It was replaced by 1 before, which
    /// silently left that unknown at zero and the pressure read from the rest.
    fn factor(&mut self) -> Result<(), usize> {
        let n = self.n;
        for r in 0..n {
            let lo = r.saturating_sub(self.b);
            for c in lo..=r {
                // Row r holds columns r − b ..= r contiguously, row c columns c − b ..= c: the
                // common columns lo ..< c are a slice of each.
                let (ra, ca) = (self.at(r, lo), self.at(c, lo));
                let m = c - lo;
                let dot = dot_slices(&self.a[ra..ra + m], &self.a[ca..ca + m]);
                let i = self.at(r, c);
                let s = self.a[i] - dot;
                self.a[i] = if r != c {
                    s / self.a[self.at(c, c)]
                } else if s > 0.0 {
                    s.sqrt()
                } else {
                    return Err(r);
                };
            }
        }
        Ok(())
    }

    /// Solves L Lᵀ x = y in place.
    fn solve(&self, y: &mut [f64]) {
        let n = self.n;
        for r in 0..n {
            let lo = r.saturating_sub(self.b);
            let ra = self.at(r, lo);
            let dot: f64 = self.a[ra..ra + (r - lo)].iter().zip(&y[lo..r]).map(|(x, y)| x * y).sum();
            y[r] = (y[r] - dot) / self.a[self.at(r, r)];
        }
        for r in (0..n).rev() {
            let d = self.a[self.at(r, r)];
            y[r] /= d;
            let lo = r.saturating_sub(self.b);
            let ra = self.at(r, lo);
            let yr = y[r];
            for (yk, l) in y[lo..r].iter_mut().zip(&self.a[ra..ra + (r - lo)]) {
                *yk -= l * yr;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plaque::{BottomSupport, EndSupport, LayerWindow, MeshSpec, SolidMaterial, TimeSpec};

    const THICKNESS_UM: f64 = 30.0;

    /// The band factor solves a positive definite system and refuses an indefinite one at its
    /// first bad pivot, where it used to put 1 and solve on.
    #[test]
    fn the_band_factor_refuses_a_non_positive_pivot() {
        let mut band = Band::default();
        band.reset(3, 1);
        // [[4, 2, 0], [2, 5, 1], [0, 1, 3]] x = [6, 8, 4] has x = [1, 1, 1].
        for (r, c, v) in [(0, 0, 4.0), (1, 0, 2.0), (1, 1, 5.0), (2, 1, 1.0), (2, 2, 3.0)] {
            band.set(r, c, v);
        }
        band.factor().expect("positive definite");
        let mut y = [6.0, 8.0, 4.0];
        band.solve(&mut y);
        assert!(y.iter().all(|v| (v - 1.0).abs() < 1e-12), "{y:?}");
        // [[1, 2], [2, 1]] has the eigenvalue −1: its second pivot is 1 − 4 = −3.
        band.reset(2, 1);
        for (r, c, v) in [(0, 0, 1.0), (1, 0, 2.0), (1, 1, 1.0)] {
            band.set(r, c, v);
        }
        assert_eq!(band.factor(), Err(1));
    }

    fn tissue(e_mpa: f64, nu: f64) -> SolidMaterial {
        SolidMaterial { youngs_modulus_mpa: e_mpa, poisson_ratio: nu, density_kg_per_m3: 1050.0, fracture_energy_j_per_m2: 1.0, failure_strain: 0.2 }
    }

    /// A flat block on the wall y = 0 from x = 0 to `width`, plaque `plaque_um` on media `media_um`,
    /// fine (spacing `h`) within 20 µm of the centre.
    fn block(width: f64, plaque_um: f64, media_um: f64, h: f64, plaque: SolidMaterial, media: SolidMaterial, ends: EndSupport) -> PlaqueSolid {
        let c = 0.5 * width;
        let window = LayerWindow {
            wall_um: vec![[-10.0, 0.0], [width + 10.0, 0.0]],
            inward_normals: vec![[0.0, 1.0], [0.0, 1.0]],
            s_range_um: [10.0, width + 10.0],
            plaque_profile_um: vec![[0.0, plaque_um], [width + 20.0, plaque_um]],
            plaque,
            media,
            media_thickness_um: media_um,
            fine_zone_s_um: [c - 10.0, c + 30.0],
            fine_depth_um: 5.0 * h,
            bottom: BottomSupport::Pinned,
            ends,
        };
        PlaqueSolid::new(&window, &MeshSpec::new(h), &TimeSpec::new(1.0, 1e-3), THICKNESS_UM).expect("valid block")
    }

    /// Nodal forces: `force` (µN) on the surface node nearest to x = `x_um`.
    fn surface_load(solid: &PlaqueSolid, x_um: f64, force: V2) -> Vec<V2> {
        let top = solid.mesh.top_row();
        let i = (0..solid.mesh.cols)
            .min_by(|a, b| (solid.x[solid.mesh.node(*a, top)][0] - x_um).abs().total_cmp(&(solid.x[solid.mesh.node(*b, top)][0] - x_um).abs()))
            .expect("columns");
        let mut f = vec![[0.0; 2]; solid.x.len()];
        f[solid.mesh.node(i, top)] = force;
        f
    }

    fn interface_force_sum(solid: &PlaqueSolid, u: &[V2]) -> V2 {
        let ji = solid.mesh.interface_row();
        let mut f = vec![[0.0; 2]; u.len()];
        add_linear_forces_of(&solid.mesh.tri, &solid.el, &solid.lame, u, (0..solid.mesh.cols - 1).map(|i| solid.mesh.quad(i, ji)), &mut f);
        (0..solid.mesh.cols).fold([0.0; 2], |s, i| {
            let g = f[solid.mesh.node(i, ji)];
            [s[0] + g[0], s[1] + g[1]]
        })
    }

    /// Free body of the plaque (free ends): whatever the mesh and the materials, the forces its
    /// bottom row exerts on the interface nodes add up to the load on its surface.
    #[test]
    fn the_interface_carries_the_whole_load_on_the_plaque() {
        let solid = block(300.0, 60.0, 80.0, 2.0, tissue(0.28, 0.45), tissue(1.0, 0.45), EndSupport::Free);
        let mut f = surface_load(&solid, 150.0, [0.7, -2.0]);
        let g = surface_load(&solid, 90.0, [-0.3, -0.5]);
        for (a, b) in f.iter_mut().zip(g) {
            *a = [a[0] + b[0], a[1] + b[1]];
        }
        let mut band = Band::default();
        solid.factor_stiffness(&mut band).expect("the block is held");
        let u = solid.static_displacements(&f, &band);
        let sum = interface_force_sum(&solid, &u);
        assert!((sum[0] - 0.4).abs() < 1e-9 && (sum[1] + 2.5).abs() < 1e-9, "interface forces {sum:?} µN against the applied (0.4, -2.5) µN");
    }

    /// A load in the middle of a window with thin, pinned ends: read everywhere, the peak sits at the
    /// clamped corner of an end; read by the rule, it sits under the load. Pressed at an end, the
    /// end is read.
    #[test]
    fn the_pinned_ends_make_no_peak_away_from_the_loads() {
        let solid = ramped_block();
        let mut band = Band::default();
        solid.factor_stiffness(&mut band).expect("the block is held");
        // Mostly along the wall, as a cutting edge's load is.
        let f = surface_load(&solid, 150.0, [3.0, -0.5]);
        let u = solid.static_displacements(&f, &band);
        let all = solid.interface_pressure_peak(&u, &vec![true; solid.mesh.cols]);
        let read = solid.interface_pressure_peak(&u, &solid.columns_read(&f));
        // Measured: 0.474 kPa at s = 291 µm (20 µm from the end) read everywhere; 0.434 kPa at
        // s = 210 µm by the rule, 50 µm ahead of the load (a load along the wall presses the
        // interface ahead of it, at about the plaque's depth).
        assert!(all.s_um > 280.0, "the clamped corner's peak {all:?} should show read everywhere");
        assert!((read.s_um - 160.0).abs() < 100.0, "{read:?} is not within the plaque's depth of the load");
        let f = surface_load(&solid, 15.0, [0.0, -2.0]);
        let u = solid.static_displacements(&f, &band);
        let end = solid.interface_pressure_peak(&u, &solid.columns_read(&f));
        // Measured: 1.47 kPa at s = 29.2 µm.
        assert!(end.s_um < 40.0 && end.peak_kpa > all.peak_kpa, "pressed at the thin end, the end is read: {end:?}");
    }

    /// 300 µm of plaque ramping from 20 µm at both ends to 100 µm over 80 µm of media.
    fn ramped_block() -> PlaqueSolid {
        let window = LayerWindow {
            wall_um: vec![[-10.0, 0.0], [310.0, 0.0]],
            inward_normals: vec![[0.0, 1.0], [0.0, 1.0]],
            s_range_um: [10.0, 310.0],
            plaque_profile_um: vec![[10.0, 20.0], [110.0, 100.0], [210.0, 100.0], [310.0, 20.0]],
            plaque: tissue(0.28, 0.45),
            media: tissue(1.0, 0.45),
            media_thickness_um: 80.0,
            fine_zone_s_um: [140.0, 180.0],
            fine_depth_um: 10.0,
            bottom: BottomSupport::Pinned,
            ends: EndSupport::Pinned,
        };
        PlaqueSolid::new(&window, &MeshSpec::new(2.0), &TimeSpec::new(1.0, 1e-3), THICKNESS_UM).expect("valid block")
    }

    /// A line load P' on a uniform block deep and wide against the depth d of the interface: the
    /// interface pressure under the load is Flamant's half-plane value 2 P'/(π d).
    #[test]
    fn a_line_load_reaches_the_interface_with_flamants_half_plane_stress() {
        let (d, width, below) = (50.0, 1600.0, 750.0);
        let mat = tissue(0.5, 0.45);
        let solid = block(width, d, below, 1.0, mat, mat, EndSupport::Pinned);
        let p_un = 3.0;
        let f = surface_load(&solid, 0.5 * width, [0.0, -p_un]);
        let mut band = Band::default();
        solid.factor_stiffness(&mut band).expect("the block is held");
        let u = solid.static_displacements(&f, &band);
        let peak = solid.interface_pressure_peak(&u, &solid.columns_read(&f));
        let flamant_kpa = crate::units::un_per_um2_to_kpa(2.0 * p_un / THICKNESS_UM / (std::f64::consts::PI * d));
        let rel = peak.peak_kpa / flamant_kpa - 1.0;
        // Measured +0.53 % (h = 1 µm, the rigid base 15 d below the interface).
        assert!(rel.abs() < 0.02, "peak {} kPa at s = {} µm against Flamant's {flamant_kpa} kPa ({rel:+.4})", peak.peak_kpa, peak.s_um);
    }
}
