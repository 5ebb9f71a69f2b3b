//! The exact current surface n = S(s) in wall coordinates, lowered by groove segments.
//!
//! S starts as the mesh's top polyline (the plaque profile with its kinks). Cutting replaces it by
//! min(S, g) over a groove segment g; the removed region between the two piecewise-linear curves is
//! returned as polygons in (s, n), so its area is exact for the piecewise-linear geometry. The mesh
//! columns are then lowered to S(s_i) (their surface is S's interpolant at the columns).

/// A polyline (s, n), s strictly increasing, µm.
#[derive(Debug, Clone)]
pub(crate) struct ExactSurface {
    pts: Vec<[f64; 2]>,
}

/// Vertices closer than this to the chord of their neighbours are dropped, µm.
const COLLINEAR_TOL_UM: f64 = 1e-7;
/// Width of the near-vertical step the surface keeps at each end of a groove segment, µm.
const STEP_UM: f64 = 1e-6;

impl ExactSurface {
    pub(crate) fn new(pts: Vec<[f64; 2]>) -> Self {
        Self { pts }
    }

    /// Number of vertices.
    pub(crate) fn len(&self) -> usize {
        self.pts.len()
    }

    /// The vertices.
    pub(crate) fn points(&self) -> &[[f64; 2]] {
        &self.pts
    }

    /// S(s), µm (clamped at the ends).
    pub(crate) fn at(&self, s: f64) -> f64 {
        interpolate(&self.pts, s)
    }

    /// Lowers S to the segment a → b where the segment lies below it; returns the removed regions as
    /// (s, n) polygons (counter-clockwise in (s, n)).
    pub(crate) fn lower_to_segment(&mut self, a: [f64; 2], b: [f64; 2]) -> Vec<Vec<[f64; 2]>> {
        let (lo, hi) = if a[0] <= b[0] { (a, b) } else { (b, a) };
        let (s0, s1) = (lo[0].max(self.pts[0][0]), hi[0].min(self.pts[self.pts.len() - 1][0]));
        if s1 - s0 < 1e-12 {
            return Vec::new();
        }
        let g = |s: f64| lo[1] + (hi[1] - lo[1]) * (s - lo[0]) / (hi[0] - lo[0]);
        let mut breaks = vec![s0];
        let inner: Vec<f64> = self.pts.iter().map(|p| p[0]).filter(|s| *s > s0 && *s < s1).collect();
        let mut prev = s0;
        for s in inner.iter().copied().chain([s1]) {
            let (da, db) = (self.at(prev) - g(prev), self.at(s) - g(s));
            if da * db < 0.0 {
                breaks.push(prev + (s - prev) * da / (da - db));
            }
            if s < s1 {
                breaks.push(s);
            }
            prev = s;
        }
        breaks.push(s1);
        let mut removed = Vec::new();
        for w in breaks.windows(2) {
            let (p, q) = (w[0], w[1]);
            if q - p < 1e-12 {
                continue;
            }
            let mid = 0.5 * (p + q);
            if self.at(mid) - g(mid) > 0.0 {
                removed.push(vec![[p, g(p)], [q, g(q)], [q, self.at(q)], [p, self.at(p)]]);
            }
        }
        if removed.is_empty() {
            return removed;
        }
        let mut new_pts: Vec<[f64; 2]> = breaks.iter().map(|s| [*s, self.at(*s).min(g(*s))]).collect();
        // The groove's ends are steps of the surface (the chip root): keep the old surface just
        // outside them, or the next vertex would be joined to the groove by a slope.
        let (old0, old1) = (self.at(s0), self.at(s1));
        if old0 > new_pts[0][1] + 1e-12 && s0 - STEP_UM > self.pts[0][0] {
            new_pts.insert(0, [s0 - STEP_UM, old0]);
        }
        if old1 > new_pts[new_pts.len() - 1][1] + 1e-12 && s1 + STEP_UM < self.pts[self.pts.len() - 1][0] {
            new_pts.push([s1 + STEP_UM, old1]);
        }
        let (s0, s1) = (new_pts[0][0], new_pts[new_pts.len() - 1][0]);
        let keep_lo = self.pts.iter().copied().filter(|p| p[0] < s0);
        let keep_hi = self.pts.iter().copied().filter(|p| p[0] > s1);
        let mut pts: Vec<[f64; 2]> = keep_lo.chain(new_pts).chain(keep_hi).collect();
        pts.dedup_by(|x, y| (x[0] - y[0]).abs() < 1e-12);
        self.pts = simplify(pts);
        removed
    }
}

/// Linear interpolation on an (s, n) polyline with increasing s, clamped at the ends.
pub(crate) fn interpolate(p: &[[f64; 2]], s: f64) -> f64 {
    if s <= p[0][0] {
        return p[0][1];
    }
    if s >= p[p.len() - 1][0] {
        return p[p.len() - 1][1];
    }
    let k = p.partition_point(|q| q[0] <= s).clamp(1, p.len() - 1);
    let (a, b) = (p[k - 1], p[k]);
    a[1] + (b[1] - a[1]) * (s - a[0]) / (b[0] - a[0])
}

/// Drops interior vertices within [`COLLINEAR_TOL_UM`] of their neighbours' chord.
fn simplify(pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(pts.len());
    for (k, p) in pts.iter().enumerate() {
        if out.len() >= 1 && k + 1 < pts.len() {
            let a = out[out.len() - 1];
            let b = pts[k + 1];
            let t = (p[0] - a[0]) / (b[0] - a[0]);
            let chord = a[1] + (b[1] - a[1]) * t;
            if (p[1] - chord).abs() < COLLINEAR_TOL_UM {
                continue;
            }
        }
        out.push(*p);
    }
    out
}
