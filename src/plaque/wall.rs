//! Wall coordinates: a polyline W(s) in the vessel frame with an inward unit normal N(s).
//!
//! A point of the window is x(s, n) = W(s) + n N(s), n > 0 toward the lumen. W is linear on each
//! wall segment; N is interpolated linearly between the given per-point normals and renormalised.

use super::error::PlaqueError;
use super::vec2::{add, dot, len, lerp, norm, scale, sub, V2};

/// The wall polyline with cumulative arc length.
#[derive(Debug, Clone)]
pub(crate) struct WallMap {
    pts: Vec<V2>,
    nrm: Vec<V2>,
    s: Vec<f64>,
}

impl WallMap {
    /// Validates and builds the map: at least two distinct points, one unit normal per point.
    pub(crate) fn new(points: &[[f64; 2]], normals: &[[f64; 2]]) -> Result<Self, PlaqueError> {
        let bad = |problem: String, hint: &'static str| PlaqueError::Invalid { field: "window.wall_um".into(), problem, hint };
        if points.len() < 2 {
            return Err(bad(format!("{} points; at least 2 are needed", points.len()), "give the wall polyline in the vessel frame, µm, ordered along s"));
        }
        if normals.len() != points.len() {
            return Err(PlaqueError::Invalid {
                field: "window.inward_normals".into(),
                problem: format!("{} normals for {} wall points", normals.len(), points.len()),
                hint: "give one inward unit normal per wall point",
            });
        }
        if points.iter().chain(normals).any(|p| !p[0].is_finite() || !p[1].is_finite()) {
            return Err(bad("a coordinate is not finite".into(), "use finite numbers"));
        }
        let mut s = vec![0.0];
        for w in points.windows(2) {
            let d = len(sub(w[1], w[0]));
            if d <= 1e-9 {
                return Err(bad("two consecutive points coincide".into(), "remove repeated wall points"));
            }
            s.push(s.last().copied().unwrap_or(0.0) + d);
        }
        let mut nrm = Vec::with_capacity(normals.len());
        for n in normals {
            let l = len(*n);
            if (l - 1.0).abs() > 1e-3 {
                return Err(PlaqueError::Invalid { field: "window.inward_normals".into(), problem: format!("a normal has length {l:.4}"), hint: "give unit normals" });
            }
            nrm.push(scale(*n, 1.0 / l));
        }
        Ok(Self { pts: points.to_vec(), nrm, s })
    }

    /// Total arc length, µm.
    pub(crate) fn length(&self) -> f64 {
        self.s.last().copied().unwrap_or(0.0)
    }

    /// Arc lengths of the wall vertices, µm.
    pub(crate) fn vertex_s(&self) -> &[f64] {
        &self.s
    }

    fn segment(&self, s: f64) -> (usize, f64) {
        let k = match self.s.binary_search_by(|v| v.total_cmp(&s)) {
            Ok(k) => k.min(self.s.len() - 2),
            Err(k) => k.clamp(1, self.s.len() - 1) - 1,
        };
        let t = ((s - self.s[k]) / (self.s[k + 1] - self.s[k])).clamp(0.0, 1.0);
        (k, t)
    }

    /// (W(s), N(s)) in the vessel frame, µm and unit.
    pub(crate) fn frame(&self, s: f64) -> (V2, V2) {
        let (k, t) = self.segment(s);
        (lerp(self.pts[k], self.pts[k + 1], t), norm(lerp(self.nrm[k], self.nrm[k + 1], t)))
    }

    /// x(s, n) = W(s) + n N(s), µm.
    pub(crate) fn point(&self, s: f64, n: f64) -> V2 {
        let (w, nn) = self.frame(s);
        add(w, scale(nn, n))
    }

    /// Wall coordinates (s, n) of the closest wall point to `p` (n measured along that point's N).
    pub(crate) fn coords(&self, p: V2) -> (f64, f64) {
        let mut best = (f64::INFINITY, 0.0);
        for k in 0..self.pts.len() - 1 {
            let d = sub(self.pts[k + 1], self.pts[k]);
            let t = (dot(sub(p, self.pts[k]), d) / dot(d, d)).clamp(0.0, 1.0);
            let q = lerp(self.pts[k], self.pts[k + 1], t);
            let dist = len(sub(p, q));
            if dist < best.0 {
                best = (dist, self.s[k] + t * (self.s[k + 1] - self.s[k]));
            }
        }
        let (w, n) = self.frame(best.1);
        (best.1, dot(sub(p, w), n))
    }
}
