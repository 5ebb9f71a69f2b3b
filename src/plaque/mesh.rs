//! The graded, structured, mapped window mesh.
//!
//! Node columns at s_i, each with the same number of rows from n = −H_media (row 0) through the
//! interface n = 0 (row `n_media`) to the current surface h_i (the top row). Between two columns and
//! two rows lies a quadrilateral cell split into two triangles with alternating diagonals.
//!
//! * Columns: spacing h in the fine zone, growing by `growth` (≤ 1.4) per column outside it up to
//!   `max_spacing_um`; the window ends, the wall vertices and the plaque profile's kinks are columns,
//!   so the surface is the same polyline at every resolution.
//! * Plaque rows of column i (thickness T_i, top spacing δ_i = h in the fine zone, else the column's
//!   own spacing): `n_fine` rows of δ_i below the surface, then `n_graded` rows growing geometrically
//!   toward the interface with the ratio that fills T_i (≤ `growth` for the thickest column, which
//!   sets `n_graded`); a column thinner than (n_fine + n_graded) δ_i has uniform rows.
//! * Media rows: `n_media` rows from the interface (first spacing = the plaque's bottom spacing of
//!   the column) growing geometrically to n = −H_media.
//! * Window clipping rule: the window keeps the largest s-interval around the fine zone where the
//!   plaque is at least t_min = max(2h, (n_fine + n_graded) h / 2) thick, so that no plaque row is
//!   thinner than h/2 (the explicit step's size is set by the thinnest row). The same t_min is the
//!   remaining thickness at which a cut is stopped as "cut into the media".

use super::error::PlaqueError;
use super::vec2::{add, scale, V2};
use super::wall::WallMap;

/// Piecewise-linear plaque thickness t(s), µm; zero outside the given pairs.
#[derive(Debug, Clone)]
pub(crate) struct Profile {
    pts: Vec<[f64; 2]>,
}

impl Profile {
    /// Validates `(s, t)` pairs: at least two, s strictly increasing, t ≥ 0, finite.
    pub(crate) fn new(pts: &[[f64; 2]]) -> Result<Self, PlaqueError> {
        let bad = |problem: String| PlaqueError::Invalid {
            field: "window.plaque_profile_um".into(),
            problem,
            hint: "give (s, thickness) pairs in µm with s increasing and thickness ≥ 0",
        };
        if pts.len() < 2 {
            return Err(bad(format!("{} pairs; at least 2 are needed", pts.len())));
        }
        if pts.iter().any(|p| !p[0].is_finite() || !p[1].is_finite() || p[1] < 0.0) {
            return Err(bad("a value is negative or not finite".into()));
        }
        if pts.windows(2).any(|w| w[1][0] <= w[0][0]) {
            return Err(bad("s is not strictly increasing".into()));
        }
        Ok(Self { pts: pts.to_vec() })
    }

    /// t(s), µm.
    pub(crate) fn at(&self, s: f64) -> f64 {
        let p = &self.pts;
        if s < p[0][0] || s > p[p.len() - 1][0] {
            return 0.0;
        }
        let k = p.partition_point(|q| q[0] <= s).clamp(1, p.len() - 1);
        let (a, b) = (p[k - 1], p[k]);
        a[1] + (b[1] - a[1]) * (s - a[0]) / (b[0] - a[0])
    }

    /// Arc lengths of the kinks, µm.
    pub(crate) fn kinks(&self) -> impl Iterator<Item = f64> + '_ {
        self.pts.iter().map(|p| p[0])
    }

    /// Largest thickness on [a, b], µm.
    pub(crate) fn max_on(&self, a: f64, b: f64) -> f64 {
        self.kinks().filter(|s| *s > a && *s < b).chain([a, b]).map(|s| self.at(s)).fold(0.0, f64::max)
    }

    /// The largest interval within [a, b] containing `mid` on which t ≥ `t_min`, or `None`.
    pub(crate) fn thick_interval(&self, a: f64, b: f64, mid: f64, t_min: f64) -> Option<[f64; 2]> {
        if self.at(mid) < t_min {
            return None;
        }
        let crossing = |from: f64, to: f64| -> f64 {
            // Walk from `mid` toward `to` over the kinks and stop where t falls below t_min.
            let mut pts: Vec<f64> = self.kinks().filter(|s| (*s - from) * (to - from) > 0.0 && (*s - to) * (from - to) > 0.0).collect();
            pts.push(to);
            pts.sort_by(|x, y| ((x - from).abs()).total_cmp(&(y - from).abs()));
            let mut prev = from;
            for s in pts {
                let (tp, ts) = (self.at(prev), self.at(s));
                if ts < t_min {
                    return prev + (s - prev) * (tp - t_min) / (tp - ts);
                }
                prev = s;
            }
            to
        };
        Some([crossing(mid, a), crossing(mid, b)])
    }
}

/// Row counts shared by every column.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowCounts {
    /// Rows of the top spacing below the surface.
    pub n_fine: usize,
    /// Geometrically graded plaque rows below them.
    pub n_graded: usize,
    /// Media rows.
    pub n_media: usize,
}

impl RowCounts {
    /// Plaque rows.
    pub(crate) fn n_plaque(&self) -> usize {
        self.n_fine + self.n_graded
    }
}

/// Sum of `delta q^k` for k = first..first+m, µm.
fn geometric_sum(delta: f64, q: f64, first: usize, m: usize) -> f64 {
    let mut s = 0.0;
    let mut d = delta * q.powi(first as i32);
    for _ in 0..m {
        s += d;
        d *= q;
    }
    s
}

/// The ratio q ≥ 1 with Σ_{k=first}^{first+m−1} δ q^k = `total` (bisection, 80 halvings).
fn solve_ratio(delta: f64, first: usize, m: usize, total: f64) -> f64 {
    let (mut lo, mut hi) = (1.0, 2.0);
    while geometric_sum(delta, hi, first, m) < total && hi < 1e6 {
        hi *= 2.0;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if geometric_sum(delta, mid, first, m) < total {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Plaque row heights of a column of thickness `t` with top spacing `delta`, from the interface (0)
/// to the surface (`t`): `n_fine + n_graded + 1` values written into `out`.
pub(crate) fn plaque_rows(t: f64, delta: f64, rc: &RowCounts, out: &mut [f64]) {
    let np = rc.n_plaque();
    debug_assert_eq!(out.len(), np + 1);
    if t <= np as f64 * delta || rc.n_graded == 0 {
        for (j, o) in out.iter_mut().enumerate() {
            *o = t * j as f64 / np as f64;
        }
        return;
    }
    let rest = t - rc.n_fine as f64 * delta;
    let q = solve_ratio(delta, 1, rc.n_graded, rest);
    // From the top down: n_fine spacings of δ, then δ q, δ q², ...
    out[np] = t;
    let mut n = t;
    let mut d = delta;
    for k in 0..np {
        if k >= rc.n_fine {
            d *= q;
        }
        n -= d;
        out[np - 1 - k] = n;
    }
    out[0] = 0.0;
}

/// Media row heights from n = −`hm` (row 0) to the interface (0): `n_media + 1` values.
pub(crate) fn media_rows(hm: f64, delta_m: f64, rc: &RowCounts, out: &mut [f64]) {
    let nm = rc.n_media;
    debug_assert_eq!(out.len(), nm + 1);
    if nm == 0 {
        out[0] = 0.0;
        return;
    }
    if hm <= nm as f64 * delta_m {
        for (j, o) in out.iter_mut().enumerate() {
            *o = -hm + hm * j as f64 / nm as f64;
        }
        return;
    }
    let q = solve_ratio(delta_m, 0, nm, hm);
    out[nm] = 0.0;
    let mut n = 0.0;
    let mut d = delta_m;
    for k in 0..nm {
        n -= d;
        out[nm - 1 - k] = n;
        d *= q;
    }
    out[0] = -hm;
}

/// Fewest graded rows with ratio ≤ `growth` that fill `rest` below top spacing `delta`.
pub(crate) fn graded_rows_needed(delta: f64, rest: f64, growth: f64, first: usize) -> usize {
    let mut m = 0;
    while geometric_sum(delta, growth, first, m) < rest - 1e-9 && m < 10_000 {
        m += 1;
    }
    m
}

/// Column arc lengths: uniform h on the fine zone, graded outside, kinks inserted.
pub(crate) fn column_positions(window: [f64; 2], fine: [f64; 2], h: f64, growth: f64, cap: f64, kinks: &[f64]) -> Vec<f64> {
    let [sa, sb] = window;
    let [f0, f1] = fine;
    let nf = ((f1 - f0) / h).round().max(1.0) as usize;
    let mut s: Vec<f64> = (0..=nf).map(|k| f0 + (f1 - f0) * k as f64 / nf as f64).collect();
    let grade = |from: f64, to: f64| -> Vec<f64> {
        let dir = (to - from).signum();
        let (mut out, mut cur, mut d) = (Vec::new(), from, h);
        while (to - cur) * dir > 1e-9 {
            d = (d * growth).min(cap.max(h));
            let next = cur + dir * d;
            if (to - next) * dir <= 0.5 * d {
                out.push(to);
                break;
            }
            out.push(next);
            cur = next;
        }
        out
    };
    let mut left = grade(f0, sa);
    left.reverse();
    let right = grade(f1, sb);
    left.append(&mut s);
    left.extend(right);
    insert_kinks(left, kinks, window)
}

fn insert_kinks(mut s: Vec<f64>, kinks: &[f64], [sa, sb]: [f64; 2]) -> Vec<f64> {
    let mut fixed: Vec<f64> = vec![sa, sb];
    for &k in kinks.iter().filter(|k| **k > sa + 1e-9 && **k < sb - 1e-9) {
        let i = s.partition_point(|v| *v < k);
        if (i < s.len() && (s[i] - k).abs() < 1e-9) || (i > 0 && (s[i - 1] - k).abs() < 1e-9) {
            fixed.push(k);
            continue;
        }
        let spacing = s[i.min(s.len() - 1)] - s[i.saturating_sub(1)];
        s.insert(i, k);
        fixed.push(k);
        let is_fixed = |v: f64, fixed: &[f64]| fixed.iter().any(|f| (f - v).abs() < 1e-9);
        // Drop a neighbour that ends up closer than 0.35 of the spacing (keeps the grading smooth).
        if i + 1 < s.len() - 1 && s[i + 1] - k < 0.35 * spacing && !is_fixed(s[i + 1], &fixed) {
            s.remove(i + 1);
        }
        if i > 1 && k - s[i - 1] < 0.35 * spacing && !is_fixed(s[i - 1], &fixed) {
            s.remove(i - 1);
        }
    }
    s.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    s
}

/// The mesh: columns, rows, nodes and triangles in the reference configuration.
#[derive(Debug, Clone)]
pub(crate) struct Mesh {
    /// Number of node columns.
    pub cols: usize,
    /// Nodes per column.
    pub nr: usize,
    /// Row counts.
    pub rc: RowCounts,
    /// Column arc lengths, µm.
    pub s: Vec<f64>,
    /// Wall point per column, vessel frame, µm.
    pub wall: Vec<V2>,
    /// Inward unit normal per column.
    pub normal: Vec<V2>,
    /// Top-row spacing target per column, µm.
    pub delta_top: Vec<f64>,
    /// First media spacing per column (fixed at build), µm.
    pub delta_media: Vec<f64>,
    /// Original surface height (plaque thickness) per column, µm.
    pub h0: Vec<f64>,
    /// Reference n of every node, µm (node `i * nr + j`).
    pub n_ref: Vec<f64>,
    /// Reference position of every node, vessel frame, µm.
    pub x_ref: Vec<V2>,
    /// Triangles (two per quad `i * (nr − 1) + j`, counter-clockwise in the reference).
    pub tri: Vec<[u32; 3]>,
    /// Fine resolution h, µm.
    pub h: f64,
    /// Thinnest plaque a column may keep, µm (module docs).
    pub t_min: f64,
}

impl Mesh {
    /// Node index of column `i`, row `j`.
    #[inline]
    pub(crate) fn node(&self, i: usize, j: usize) -> usize {
        i * self.nr + j
    }
    /// Quad index of the cell right of column `i`, above row `j`.
    #[inline]
    pub(crate) fn quad(&self, i: usize, j: usize) -> usize {
        i * (self.nr - 1) + j
    }
    /// Number of quads.
    pub(crate) fn quads(&self) -> usize {
        (self.cols - 1) * (self.nr - 1)
    }
    /// Row of the interface n = 0.
    pub(crate) fn interface_row(&self) -> usize {
        self.rc.n_media
    }
    /// Top row.
    pub(crate) fn top_row(&self) -> usize {
        self.nr - 1
    }
    /// True when quad row `j` lies in the media.
    #[inline]
    pub(crate) fn quad_row_is_media(&self, j: usize) -> bool {
        j < self.rc.n_media
    }
    /// Current surface height of column `i`, µm.
    pub(crate) fn surface(&self, i: usize) -> f64 {
        self.n_ref[self.node(i, self.top_row())]
    }

    /// Writes the plaque rows of column `i` for a surface at `t` into `n_ref` and `x_ref`.
    pub(crate) fn set_plaque_rows(&mut self, i: usize, t: f64, buf: &mut Vec<f64>) {
        buf.resize(self.rc.n_plaque() + 1, 0.0);
        plaque_rows(t, self.delta_top[i], &self.rc, buf);
        let base = self.node(i, self.interface_row());
        for (k, n) in buf.iter().enumerate() {
            self.n_ref[base + k] = *n;
            self.x_ref[base + k] = add(self.wall[i], scale(self.normal[i], *n));
        }
    }
}

/// Inputs of [`build`].
pub(crate) struct BuildSpec<'a> {
    pub wall: &'a WallMap,
    pub profile: &'a Profile,
    pub window: [f64; 2],
    pub fine: [f64; 2],
    pub media_um: f64,
    pub h: f64,
    pub growth: f64,
    pub cap: f64,
}

/// Row counts and the thinnest meshable plaque for a thickest column `t_max`.
pub(crate) fn row_counts(t_max: f64, h: f64, fine_depth: f64, growth: f64) -> (RowCounts, f64) {
    let mut n_fine = ((fine_depth / h) - 1e-9).ceil().max(1.0) as usize;
    let n_graded = if t_max <= n_fine as f64 * h {
        n_fine = ((t_max / h).round() as usize).max(1);
        0
    } else {
        graded_rows_needed(h, t_max - n_fine as f64 * h, growth, 1).max(1)
    };
    let rc = RowCounts { n_fine, n_graded, n_media: 0 };
    let t_min = (2.0 * h).max(rc.n_plaque() as f64 * h * 0.5);
    (rc, t_min)
}

/// Builds the mesh on the already clipped window.
pub(crate) fn build(b: &BuildSpec, mut rc: RowCounts, t_min: f64) -> Mesh {
    let mut kinks: Vec<f64> = b.profile.kinks().collect();
    kinks.extend_from_slice(b.wall.vertex_s());
    let s = column_positions(b.window, b.fine, b.h, b.growth, b.cap, &kinks);
    let cols = s.len();
    let spacing = |i: usize| {
        let l = if i > 0 { s[i] - s[i - 1] } else { s[1] - s[0] };
        let r = if i + 1 < cols { s[i + 1] - s[i] } else { l };
        0.5 * (l + r)
    };
    let in_fine = |v: f64| v >= b.fine[0] - 1e-9 && v <= b.fine[1] + 1e-9;
    let delta_top: Vec<f64> = (0..cols).map(|i| if in_fine(s[i]) { b.h } else { spacing(i).clamp(b.h, b.cap.max(b.h)) }).collect();
    let h0: Vec<f64> = s.iter().map(|v| b.profile.at(*v)).collect();
    // Bottom plaque spacing of each column sets its first media spacing.
    let mut buf = vec![0.0; rc.n_plaque() + 1];
    let delta_media: Vec<f64> = (0..cols)
        .map(|i| {
            plaque_rows(h0[i], delta_top[i], &rc, &mut buf);
            buf[1] - buf[0]
        })
        .collect();
    rc.n_media = if b.media_um > 0.0 { delta_media.iter().map(|d| graded_rows_needed(*d, b.media_um, b.growth, 0).max(1)).max().unwrap_or(1) } else { 0 };
    let nr = rc.n_media + rc.n_plaque() + 1;
    let (mut wall, mut normal) = (Vec::with_capacity(cols), Vec::with_capacity(cols));
    for v in &s {
        let (w, n) = b.wall.frame(*v);
        wall.push(w);
        normal.push(n);
    }
    let mut m = Mesh { cols, nr, rc, s, wall, normal, delta_top, delta_media, h0, n_ref: vec![0.0; cols * nr], x_ref: vec![[0.0; 2]; cols * nr], tri: Vec::new(), h: b.h, t_min };
    let mut mbuf = vec![0.0; rc.n_media + 1];
    for i in 0..cols {
        media_rows(b.media_um, m.delta_media[i], &rc, &mut mbuf);
        for (j, n) in mbuf.iter().enumerate().take(rc.n_media) {
            let k = m.node(i, j);
            m.n_ref[k] = *n;
            m.x_ref[k] = add(m.wall[i], scale(m.normal[i], *n));
        }
        let t = m.h0[i];
        m.set_plaque_rows(i, t, &mut buf);
    }
    m.tri = triangles(&m);
    m
}

/// Two triangles per quad, alternating diagonals, counter-clockwise in the reference.
fn triangles(m: &Mesh) -> Vec<[u32; 3]> {
    let mut tri = Vec::with_capacity(2 * m.quads());
    for i in 0..m.cols - 1 {
        for j in 0..m.nr - 1 {
            let (a, b, c, d) = (m.node(i, j) as u32, m.node(i + 1, j) as u32, m.node(i + 1, j + 1) as u32, m.node(i, j + 1) as u32);
            // The first triangle holds the bottom edge (a, b), the second the top edge (d, c).
            let pair = if (i + j) % 2 == 0 { [[a, b, c], [a, c, d]] } else { [[a, b, d], [b, c, d]] };
            for t in pair {
                tri.push(orient(m, t));
            }
        }
    }
    tri
}

fn orient(m: &Mesh, t: [u32; 3]) -> [u32; 3] {
    let p = |k: u32| m.x_ref[k as usize];
    let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
    let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if area2 < 0.0 {
        [t[0], t[2], t[1]]
    } else {
        t
    }
}
