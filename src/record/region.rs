//! The tip region: a rectangle around the tip's contact zone whose contents are logged a second
//! time under [`super::paths::TIP_REGION`], clipped to it. The Rust SDK 0.36 cannot set a 2D
//! view's visual bounds, but a view fits its contents, so a view of that subtree alone (its
//! frame plus what lies inside) opens on the tip, the blade, the plaque nearby and the contacts.

/// An axis-aligned rectangle, µm in the vessel frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower-left corner (smallest x and y), µm.
    pub min_um: [f64; 2],
    /// Upper-right corner, µm.
    pub max_um: [f64; 2],
}

impl Rect {
    /// The bounding box of `points_um` grown by `margin_um` on every side; `None` for no points,
    /// a point that is not finite, or a negative or non-finite margin.
    ///
    /// ```
    /// use microlancet::record::Rect;
    /// let r = Rect::around(&[[0.0, 0.0], [4.0, -2.0]], 1.0).unwrap();
    /// assert_eq!((r.min_um, r.max_um), ([-1.0, -3.0], [5.0, 1.0]));
    /// ```
    pub fn around(points_um: &[[f64; 2]], margin_um: f64) -> Option<Rect> {
        if points_um.is_empty() || !(margin_um.is_finite() && margin_um >= 0.0) || points_um.iter().flatten().any(|v| !v.is_finite()) {
            return None;
        }
        let mut r = Rect { min_um: points_um[0], max_um: points_um[0] };
        for p in points_um {
            for k in 0..2 {
                r.min_um[k] = r.min_um[k].min(p[k]);
                r.max_um[k] = r.max_um[k].max(p[k]);
            }
        }
        for k in 0..2 {
            r.min_um[k] -= margin_um;
            r.max_um[k] += margin_um;
        }
        Some(r)
    }

    /// Width and height, µm.
    pub fn size_um(&self) -> [f64; 2] {
        [self.max_um[0] - self.min_um[0], self.max_um[1] - self.min_um[1]]
    }

    /// Centre, µm.
    pub fn center_um(&self) -> [f64; 2] {
        [0.5 * (self.min_um[0] + self.max_um[0]), 0.5 * (self.min_um[1] + self.max_um[1])]
    }

    /// Whether `p` lies inside or on the border.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (0..2).all(|k| p[k] >= self.min_um[k] && p[k] <= self.max_um[k])
    }

    /// Whether the box of centre `c` and half extents `h` overlaps the rectangle.
    pub fn overlaps_box(&self, c: [f64; 2], h: [f64; 2]) -> bool {
        (0..2).all(|k| c[k] + h[k] >= self.min_um[k] && c[k] - h[k] <= self.max_um[k])
    }

    /// The part of segment `a`–`b` inside the rectangle (Liang–Barsky), `None` when it misses.
    ///
    /// ```
    /// use microlancet::record::Rect;
    /// let r = Rect { min_um: [0.0, 0.0], max_um: [10.0, 10.0] };
    /// assert_eq!(r.clip_segment([-5.0, 5.0], [5.0, 5.0]), Some(([0.0, 5.0], [5.0, 5.0])));
    /// assert_eq!(r.clip_segment([-5.0, 20.0], [5.0, 20.0]), None);
    /// ```
    pub fn clip_segment(&self, a: [f64; 2], b: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
        let d = [b[0] - a[0], b[1] - a[1]];
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for k in 0..2 {
            for (p, q) in [(-d[k], a[k] - self.min_um[k]), (d[k], self.max_um[k] - a[k])] {
                if p == 0.0 {
                    if q < 0.0 {
                        return None;
                    }
                    continue;
                }
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        if t0 > t1 {
            return None;
        }
        let at = |t: f64| [a[0] + t * d[0], a[1] + t * d[1]];
        Some((at(t0), at(t1)))
    }

    /// The pieces of polyline `points_um` inside the rectangle, each a polyline of at least two
    /// points; consecutive inside segments join into one piece.
    pub fn clip_polyline(&self, points_um: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
        let mut pieces: Vec<Vec<[f64; 2]>> = Vec::new();
        let mut open = false;
        for w in points_um.windows(2) {
            match self.clip_segment(w[0], w[1]) {
                Some((p, q)) => {
                    let joins = open && pieces.last().and_then(|piece| piece.last()).is_some_and(|last| *last == p);
                    if joins {
                        if let Some(piece) = pieces.last_mut() {
                            piece.push(q);
                        }
                    } else {
                        pieces.push(vec![p, q]);
                    }
                    // The piece stays open only when the segment ended inside (was not cut).
                    open = q == w[1];
                }
                None => open = false,
            }
        }
        pieces
    }

    /// The four corners counter-clockwise from the lower left, closed (five points).
    pub fn outline_um(&self) -> [[f64; 2]; 5] {
        let (a, b) = (self.min_um, self.max_um);
        [a, [b[0], a[1]], b, [a[0], b[1]], a]
    }
}

/// A round length near `fraction` of `extent_um` (1, 2 or 5 × 10ⁿ µm) for a scale bar.
///
/// ```
/// use microlancet::record::region::scale_bar_um;
/// assert_eq!(scale_bar_um(85.0, 0.25), 20.0);
/// assert_eq!(scale_bar_um(1900.0, 0.25), 500.0);
/// ```
pub fn scale_bar_um(extent_um: f64, fraction: f64) -> f64 {
    let target = (extent_um * fraction).max(1e-9);
    let decade = 10f64.powf(target.log10().floor());
    let m = target / decade;
    let step = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    step * decade
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: Rect = Rect { min_um: [0.0, 0.0], max_um: [10.0, 10.0] };

    #[test]
    fn a_segment_through_the_corner_region_is_cut_at_both_sides() {
        // The diagonal y = x from (-5,-5) to (15,15) enters at (0,0) and leaves at (10,10).
        assert_eq!(R.clip_segment([-5.0, -5.0], [15.0, 15.0]), Some(([0.0, 0.0], [10.0, 10.0])));
        // A vertical segment on the border is kept.
        assert_eq!(R.clip_segment([10.0, -1.0], [10.0, 3.0]), Some(([10.0, 0.0], [10.0, 3.0])));
        // Parallel to an edge, outside.
        assert_eq!(R.clip_segment([11.0, 0.0], [11.0, 5.0]), None);
        // Misses the corner: x + y = 25 never enters the square.
        assert_eq!(R.clip_segment([15.0, 10.0], [10.0, 15.0]), None);
    }

    #[test]
    fn a_polyline_leaving_and_entering_gives_two_pieces() {
        let line = [[2.0, 2.0], [5.0, 5.0], [5.0, 20.0], [8.0, 20.0], [8.0, 5.0]];
        let pieces = R.clip_polyline(&line);
        assert_eq!(pieces, vec![vec![[2.0, 2.0], [5.0, 5.0], [5.0, 10.0]], vec![[8.0, 10.0], [8.0, 5.0]]]);
        assert!(R.clip_polyline(&[[20.0, 20.0], [30.0, 30.0]]).is_empty());
    }

    #[test]
    fn rectangles_around_points() {
        assert!(Rect::around(&[], 1.0).is_none());
        assert!(Rect::around(&[[0.0, f64::NAN]], 1.0).is_none());
        assert!(Rect::around(&[[0.0, 0.0]], -1.0).is_none());
        let r = Rect::around(&[[1.0, 2.0]], 3.0).unwrap();
        assert_eq!(r.size_um(), [6.0, 6.0]);
        assert_eq!(r.center_um(), [1.0, 2.0]);
        assert!(r.overlaps_box([5.0, 2.0], [1.0, 1.0]) && !r.overlaps_box([5.1, 2.0], [1.0, 1.0]));
    }
}
