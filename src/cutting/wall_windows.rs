//! Where the device can reach the healthy wall away from the deposits: the stretches of bare wall
//! that become deformable media windows ([`super::deformable`]) instead of rigid colliders.
//!
//! The reach is judged from the closed-form device outline ([`crate::scene::outline`]) over the
//! stroke, at the initial placement and at the largest feed the run can reach (the shaft's last
//! advance plus the slack of the apposition spring: the head can go no farther). A point of the
//! outline within [`REACH_UM`] of a wall marks its station there. A stretch the device cannot come
//! near stays rigid: nothing touches it, and a window there would only cost memory.

use crate::scene::outline::{device_outline, OutlinePart, PartShape};
use crate::scene::{Scene, WallSide};
use crate::units;

/// How near a wall (µm) a part of the closed-form outline must come for that stretch of wall to
/// be tissue. Beyond the closed form the device moves under its loads: the hinge springs let the
/// links yield by a few µm under a contact, and the head sits up to the apposition spring's
/// travel nearer the wall. 25 µm covers both on the bundled scenes (the largest deflection of a
/// link measured under the largest accepted preload is 2 µm past the closed form's contact).
pub const REACH_UM: f64 = 25.0;
/// Spacing of the points sampled along a capsule's axis or a polygon's edge, µm.
const SAMPLE_SPACING_UM: f64 = 2.0;
/// Margin of a bare window's fine zone beyond the stations reached, µm.
const FINE_MARGIN_UM: f64 = 20.0;
/// Length of wall each side of the fine zone, in media thicknesses: the window's pinned ends
/// lie this far from any contact, so they hold nothing the contact loads (a line load's stress
/// falls as 1/r: at two thicknesses it is a few per cent of the stress under it).
const APRON_THICKNESSES: f64 = 2.0;
/// Stations reached closer than this are one stretch of wall, µm.
const JOIN_UM: f64 = 2.0 * FINE_MARGIN_UM;

/// A stretch of bare wall the device can reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BareWallSpan {
    /// Which wall.
    pub side: WallSide,
    /// The window's centreline arc-length range, µm.
    pub s_um: [f64; 2],
    /// Where the device can touch it (the fine zone), µm of centreline arc length.
    pub fine_s_um: [f64; 2],
}

/// One station of wall a part comes near.
#[derive(Debug, Clone, Copy)]
struct Reached {
    side: WallSide,
    s_um: f64,
}

/// Points of a shape with the radius around each, vessel frame, µm.
fn sample_points(op: &OutlinePart) -> Vec<(nalgebra::Point2<f64>, f64)> {
    let along = |a: nalgebra::Point2<f64>, b: nalgebra::Point2<f64>, r: f64, out: &mut Vec<(nalgebra::Point2<f64>, f64)>| {
        let n = ((b - a).norm() / SAMPLE_SPACING_UM).ceil().max(1.0) as usize;
        out.extend((0..=n).map(|k| (a + (b - a) * (k as f64 / n as f64), r)));
    };
    let p = |v: parry2d_f64::math::Vector| nalgebra::Point2::new(v.x, v.y);
    let mut out = Vec::new();
    match &op.shape {
        PartShape::Ball { centre, ball } => out.push((p(*centre), ball.radius)),
        PartShape::Capsule(c) => along(p(c.segment.a), p(c.segment.b), c.radius, &mut out),
        PartShape::Polygon(poly) => {
            let pts = poly.points();
            for k in 0..pts.len() {
                along(p(pts[k]), p(pts[(k + 1) % pts.len()]), 0.0, &mut out);
            }
        }
    }
    out
}

/// The largest feed the run can reach, µm: the shaft's last advance plus the apposition spring's
/// slack under the preload (the head is held where the spring's push vanishes).
fn largest_feed_um(scene: &Scene) -> f64 {
    scene.feed.shaft_advance_um(scene.stroke.strokes) + units::mn_to_un(scene.feed.preload_mn) / units::n_per_m_to_un_per_um(scene.feed.stiffness_n_per_m)
}

/// Every station of either wall the closed-form outline comes within [`REACH_UM`] of.
fn stations_reached(scene: &Scene) -> Vec<Reached> {
    let l = &scene.device.linkage;
    let steps = 40;
    let mut out = Vec::new();
    for i in 0..=steps {
        let Ok(pose) = l.pose(-scene.stroke.amplitude_um * i as f64 / steps as f64) else { continue };
        let joints = crate::kinematics::JointPoints::from(&pose);
        for feed in [0.0, largest_feed_um(scene)] {
            let placed = scene.device.placement.fed(feed).place(&joints);
            for op in device_outline(&placed, scene.device.link_width_um, scene.device.tip_radius_um) {
                for (pt, r) in sample_points(&op) {
                    let q = scene.lumen.project(pt);
                    if q.beyond_end {
                        continue;
                    }
                    for (side, gap) in [(WallSide::Right, q.radius_um - q.lateral_um - r), (WallSide::Left, q.radius_um + q.lateral_um - r)] {
                        if gap < REACH_UM {
                            out.push(Reached { side, s_um: q.s_um });
                        }
                    }
                }
            }
        }
    }
    out
}

/// The stretches of bare wall the device can reach, as windows clear of the deposits' windows
/// (`deposit_spans`: side and centreline range of each) and of the lumen's ends.
pub fn bare_wall_spans(scene: &Scene, deposit_spans: &[(WallSide, [f64; 2])]) -> Vec<BareWallSpan> {
    let reached = stations_reached(scene);
    let apron = APRON_THICKNESSES * scene.wall.media_thickness_um;
    let length = scene.lumen.length_um();
    let mut out = Vec::new();
    for side in [WallSide::Left, WallSide::Right] {
        let mut here: Vec<Reached> = reached.iter().copied().filter(|r| r.side == side && !covered(deposit_spans, side, r.s_um)).collect();
        here.sort_by(|a, b| a.s_um.total_cmp(&b.s_um));
        for cluster in here.chunk_by(|a, b| b.s_um - a.s_um < JOIN_UM) {
            let (a, b) = (cluster[0].s_um, cluster[cluster.len() - 1].s_um);
            let fine = [(a - FINE_MARGIN_UM).max(0.0), (b + FINE_MARGIN_UM).min(length)];
            let span = clear_of(deposit_spans, side, [(fine[0] - apron).max(0.0), (fine[1] + apron).min(length)], 0.5 * (a + b));
            let fine = [fine[0].max(span[0]), fine[1].min(span[1])];
            if fine[1] > fine[0] && span[1] > span[0] {
                out.push(BareWallSpan { side, s_um: span, fine_s_um: fine });
            }
        }
    }
    merge_overlaps(out)
}

/// Whether a deposit's window covers station `s` of `side`.
fn covered(deposit_spans: &[(WallSide, [f64; 2])], side: WallSide, s: f64) -> bool {
    deposit_spans.iter().any(|(d, r)| *d == side && s >= r[0] && s <= r[1])
}

/// `span` shortened to end at the deposit windows on either side of `mid`.
fn clear_of(deposit_spans: &[(WallSide, [f64; 2])], side: WallSide, span: [f64; 2], mid: f64) -> [f64; 2] {
    let mut out = span;
    for (_, r) in deposit_spans.iter().filter(|(d, _)| *d == side) {
        if r[1] <= mid {
            out[0] = out[0].max(r[1]);
        } else if r[0] >= mid {
            out[1] = out[1].min(r[0]);
        }
    }
    out
}

/// Two windows of one wall whose spans overlap become one (their fine zones joined).
fn merge_overlaps(mut spans: Vec<BareWallSpan>) -> Vec<BareWallSpan> {
    spans.sort_by(|a, b| (a.side as u8).cmp(&(b.side as u8)).then(a.s_um[0].total_cmp(&b.s_um[0])));
    let mut out: Vec<BareWallSpan> = Vec::with_capacity(spans.len());
    for s in spans {
        match out.last_mut() {
            Some(last) if last.side == s.side && s.s_um[0] <= last.s_um[1] => {
                last.s_um[1] = last.s_um[1].max(s.s_um[1]);
                last.fine_s_um = [last.fine_s_um[0].min(s.fine_s_um[0]), last.fine_s_um[1].max(s.fine_s_um[1])];
            }
            _ => out.push(s),
        }
    }
    out
}
