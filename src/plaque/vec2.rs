//! Small 2-D vector helpers on `[f64; 2]` (the solver's flat node arrays).

/// A 2-D vector or point, µm (or µm/µs for velocities).
pub(crate) type V2 = [f64; 2];

#[inline]
pub(crate) fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
#[inline]
pub(crate) fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub(crate) fn scale(a: V2, k: f64) -> V2 {
    [a[0] * k, a[1] * k]
}
#[inline]
pub(crate) fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
#[inline]
pub(crate) fn cross(a: V2, b: V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
#[inline]
pub(crate) fn len(a: V2) -> f64 {
    dot(a, a).sqrt()
}
#[inline]
pub(crate) fn lerp(a: V2, b: V2, t: f64) -> V2 {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
}
/// Unit vector along `a` (zero stays zero).
#[inline]
pub(crate) fn norm(a: V2) -> V2 {
    let l = len(a);
    if l > 0.0 {
        scale(a, 1.0 / l)
    } else {
        a
    }
}
/// 2×2 matrix [m₁₁, m₁₂, m₂₁, m₂₂] times a vector.
#[inline]
pub(crate) fn mat_vec(m: [f64; 4], a: V2) -> V2 {
    [m[0] * a[0] + m[1] * a[1], m[2] * a[0] + m[3] * a[1]]
}
/// Inverse of a 2×2 matrix, `None` when singular.
#[inline]
pub(crate) fn inv2(m: [f64; 4]) -> Option<[f64; 4]> {
    let d = m[0] * m[3] - m[1] * m[2];
    if d.abs() < 1e-300 || !d.is_finite() {
        return None;
    }
    Some([m[3] / d, -m[1] / d, -m[2] / d, m[0] / d])
}
