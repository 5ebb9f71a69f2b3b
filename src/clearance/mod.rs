//! Wall clearance (stage 6): how close the lancet comes to the healthy vessel wall.
//!
//! Clearance is the signed distance between the device outline
//! ([`crate::scene::outline::device_outline`]: tip N, blade F-N, links 2, 3, 4, 6; the frame
//! and the slider are not checked) and the lumen walls, measured with parry's `distance`,
//! `closest_points` and `contact` queries; negative when the outline crosses a wall. The wall
//! is the vessel's inner wall, under any plaque: plaque is meant to be cut and does not count.
//!
//! Two sources of poses feed the same [`ClearanceTracker`]:
//! * [`analytic_sweep`]: closed-form poses (seed eqs. 14-21, 33) at dense Δu over the stroke,
//!   at the feed of every stroke;
//! * the dynamic simulation, which calls [`ClearanceTracker::observe`] with its joint points
//!   each step (or [`clearance_of_pose`] for one pose).
//!
//! Also here: the parameter [`sweep()`] (lumen diameter × device offset × amplitude, with the
//! largest safe stroke per lumen) and the fabrication-tolerance Monte Carlo ([`tolerance`]).

mod par;
pub mod rng;
pub mod sweep;
pub mod tolerance;

use std::fmt::Write as _;

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::{self, ClosestPoints};
use serde::Serialize;

use crate::error::{KinematicsError, StaticsError};
use crate::kinematics::Linkage;
use crate::scene::outline::{device_outline_of_links, JointPoints, LinkJoints, OutlinePart, Part};
use crate::scene::{Lumen, Placement, Scene, WallMotion, WallSide};

pub use sweep::{stroke_cap, sweep, sweep_with_progress, LargestSafeStroke, StrokeCap, StrokeLimit, SweepReport, SweepRow, SweepSpec};
pub use tolerance::{monte_carlo, monte_carlo_with_progress, DeviceSample, Percentiles, ToleranceReport, ToleranceSpec};

/// `microlancet clearance`'s JSON, before the key convention of [`crate::json_keys`]: the binding
/// report's fields at top level (the analytic sweep's, or with a dynamic run the one of smaller
/// margin, `passed` for both), `analytic`, `dynamic` and `model` beside them when there is a
/// dynamic run, then `sweep` and `monte_carlo` when computed. `pulsation` is always the analytic
/// sweep's: the wall through the cardiac cycle, with the worst phase and its margin when the lumen
/// pulsates ([`ClearancePulsation`]). `model` names the scene's model the
/// dynamic run stepped (the analytic sweep is the PRBM's closed form).
///
/// # Errors
/// A report that does not serialise (a defect).
#[cfg(feature = "json")]
pub fn report_json(
    analytic: &ClearanceReport,
    dynamic: Option<&ClearanceReport>,
    sweep: Option<&SweepReport>,
    monte_carlo: Option<&ToleranceReport>,
    model: &str,
) -> Result<serde_json::Value, serde_json::Error> {
    let passed = analytic.passed && dynamic.is_none_or(|d| d.passed);
    let mut json = match dynamic {
        Some(d) => {
            let worst = if d.min_margin_um < analytic.min_margin_um { d } else { analytic };
            let mut v = serde_json::to_value(worst)?;
            v["passed"] = passed.into();
            v["analytic"] = serde_json::to_value(analytic)?;
            v["dynamic"] = serde_json::to_value(d)?;
            v["model"] = model.into();
            // The wall through the cycle is the analytic sweep's (the dynamic run holds one phase).
            v["pulsation"] = serde_json::to_value(&analytic.pulsation)?;
            v
        }
        None => serde_json::to_value(analytic)?,
    };
    if let Some(r) = sweep {
        json["sweep"] = serde_json::to_value(r)?;
    }
    if let Some(t) = monte_carlo {
        json["monte_carlo"] = serde_json::to_value(t)?;
    }
    Ok(json)
}

/// Errors of the clearance analyses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClearanceError {
    /// A sweep or Monte Carlo request that cannot be run.
    #[error("invalid clearance request: {0}")]
    InvalidSpec(String),
    /// The mechanism does not assemble somewhere on the stroke.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The spring force of the stroke cap cannot be evaluated.
    #[error(transparent)]
    Statics(#[from] StaticsError),
    /// No pose was observed (empty sweep or dynamic run).
    #[error("no pose was observed")]
    NoSamples,
}

/// How the poses were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Closed-form poses, no dynamics.
    Analytic,
    /// Poses of the Rapier simulation under contact loads.
    Dynamic,
}

/// The nearest wall to one part (or the whole device) at one pose, vessel frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallGap {
    /// Signed distance, µm: positive gap, negative overlap.
    pub margin_um: f64,
    /// Which part.
    pub part: Part,
    /// Which wall.
    pub wall: WallSide,
    /// Closest point on the device, µm.
    pub device_point_um: [f64; 2],
    /// Closest point on the wall, µm.
    pub wall_point_um: [f64; 2],
    /// Unit tangent of the wall there, in the direction of the centreline.
    pub wall_tangent: [f64; 2],
}

/// Clearance of one pose: the nearest part overall and the tip's own nearest wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseClearance {
    /// The smallest gap of any part (ties go to the tip, then blade, link 3, 2, 4, 6).
    pub nearest: WallGap,
    /// The tip's gap.
    pub tip: WallGap,
}

fn arr(v: Vector) -> [f64; 2] {
    [v.x, v.y]
}

/// A shape-wall pair measured by distance only; points are resolved for the winners.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    margin_um: f64,
    part: Part,
    shape_index: usize,
    wall: WallSide,
    segment: u32,
}

impl Candidate {
    fn beats(&self, best: &Option<Candidate>) -> bool {
        match best {
            None => true,
            Some(b) => self.margin_um < b.margin_um || (self.margin_um == b.margin_um && self.part < b.part),
        }
    }
}

/// Outward normal of a wall segment: the right-hand normal of the tangent on the right wall.
fn outward_normal(lumen: &Lumen, side: WallSide, segment: u32) -> Vector {
    let t = lumen.wall(side).tangent(segment);
    Vector::new(t.y, -t.x) * side.sign()
}

/// How far the shape reaches past the line of a wall segment, outward, µm (≥ 0), and the
/// farthest point.
fn depth_past_wall(op: &OutlinePart, lumen: &Lumen, side: WallSide, segment: u32) -> (f64, Vector) {
    let wall = lumen.wall(side);
    let outward = outward_normal(lumen, side, segment);
    let i = (segment as usize).min(wall.points_um.len().saturating_sub(2));
    let on_line = Vector::new(wall.points_um[i].x, wall.points_um[i].y);
    let far = op.shape.support_point(outward);
    ((far - on_line).dot(outward).max(0.0), far)
}

/// Signed margin of one shape against one wall. Positive: the parry `distance` when the shape
/// lies inside the lumen. Negative, when it crosses the wall or lies beyond it: minus how far
/// its farthest point reaches past the wall segment's line.
fn candidate(op: &OutlinePart, shape_index: usize, inside: bool, lumen: &Lumen, side: WallSide) -> Option<Candidate> {
    let d = query::distance(&Pose::identity(), &lumen.wall(side).polyline, &op.shape.pose(), op.shape.shape()).ok()?;
    let margin_um = if d.distance > 0.0 && inside { d.distance } else { -depth_past_wall(op, lumen, side, d.subshape1).0 };
    margin_um.is_finite().then_some(Candidate { margin_um, part: op.part, shape_index, wall: side, segment: d.subshape1 })
}

/// Closest points and tangent of a winning candidate (parry `closest_points` for a gap).
fn resolve(c: &Candidate, outline: &[OutlinePart], lumen: &Lumen) -> WallGap {
    let op = &outline[c.shape_index];
    let wall = lumen.wall(c.wall);
    let t = wall.tangent(c.segment);
    let gap = |on_device: Vector, on_wall: Vector| WallGap {
        margin_um: c.margin_um,
        part: c.part,
        wall: c.wall,
        device_point_um: arr(on_device),
        wall_point_um: arr(on_wall),
        wall_tangent: [t.x, t.y],
    };
    if c.margin_um > 0.0 {
        let cp = query::closest_points(&Pose::identity(), &wall.polyline, &op.shape.pose(), op.shape.shape(), c.margin_um * 1.001 + 1e-6);
        if let Ok(ClosestPoints::WithinMargin(on_wall, on_device)) = cp {
            return gap(on_device, on_wall);
        }
    }
    let (depth, far) = depth_past_wall(op, lumen, c.wall, c.segment);
    gap(far, far - outward_normal(lumen, c.wall, c.segment) * depth)
}

/// A point of a shape used to tell whether it lies inside the lumen.
fn reference_point(op: &OutlinePart) -> Point2<f64> {
    let p = op.shape.support_point(Vector::new(0.0, 1.0));
    Point2::new(p.x, p.y)
}

/// Clearance of a mechanism whose joint points are given in the **vessel** frame.
/// `None` only when every parry query was unsupported (not expected for these shapes).
pub fn clearance_of_vessel_joints(lumen: &Lumen, joints_vessel: &JointPoints, link_width_um: f64, tip_radius_um: f64) -> Option<PoseClearance> {
    clearance_of_vessel_links(lumen, &LinkJoints::rigid(*joints_vessel), link_width_um, tip_radius_um)
}

/// Clearance of a mechanism whose links carry their own joint points, **vessel** frame (the
/// compliant mechanism's bodies as Rapier has them). `None` as [`clearance_of_vessel_joints`].
pub fn clearance_of_vessel_links(lumen: &Lumen, links_vessel: &LinkJoints, link_width_um: f64, tip_radius_um: f64) -> Option<PoseClearance> {
    let outline = device_outline_of_links(links_vessel, link_width_um, tip_radius_um);
    let (mut nearest, mut tip): (Option<Candidate>, Option<Candidate>) = (None, None);
    for (i, op) in outline.iter().enumerate() {
        let inside = lumen.contains(reference_point(op));
        for side in [WallSide::Left, WallSide::Right] {
            let Some(c) = candidate(op, i, inside, lumen, side) else { continue };
            if op.part == Part::Tip && c.beats(&tip) {
                tip = Some(c);
            }
            if c.beats(&nearest) {
                nearest = Some(c);
            }
        }
    }
    Some(PoseClearance { nearest: resolve(&nearest?, &outline, lumen), tip: resolve(&tip?, &outline, lumen) })
}

/// Clearance of one pose given its joint points in the **seed** frame and the device
/// transform vessel ← seed (e.g. [`Scene::vessel_from_seed_at_stroke`]); for the dynamic
/// simulation. Widths in µm.
///
/// ```
/// use microlancet::scene::{Lumen, LumenShape, JointPoints};
/// use parry2d_f64::math::Pose;
/// use nalgebra::Point2;
/// // A lumen 200 µm wide on x = 0: the right wall is at x = 100 µm.
/// let lumen = Lumen::new(LumenShape::Straight { start_um: [0.0, 0.0], length_um: 1000.0, diameter_um: 200.0 }).unwrap();
/// let p = |x, y| Point2::new(x, y);
/// let j = JointPoints { m0: p(-20.0, 0.0), m: p(-20.0, 50.0), f: p(0.0, 80.0), b: p(0.0, 40.0), a: p(10.0, 50.0), a0: p(20.0, 0.0), n: p(60.0, 120.0) };
/// // Shifted by 10 µm in x: the tip (radius 2) reaches x = 72, 28 µm from the wall.
/// let c = microlancet::clearance::clearance_of_pose(&lumen, &j, &Pose::translation(10.0, 500.0), 4.0, 2.0).unwrap();
/// assert!((c.nearest.margin_um - 28.0).abs() < 1e-9);
/// ```
pub fn clearance_of_pose(lumen: &Lumen, joints_seed: &JointPoints, vessel_from_seed: &Pose, link_width_um: f64, tip_radius_um: f64) -> Option<PoseClearance> {
    let t = |p: Point2<f64>| {
        let q = vessel_from_seed.transform_point(Vector::new(p.x, p.y));
        Point2::new(q.x, q.y)
    };
    let j = joints_seed;
    let placed = j.map(t);
    clearance_of_vessel_joints(lumen, &placed, link_width_um, tip_radius_um)
}

/// Angle between a velocity and a wall tangent, deg in [0, 90]; `None` for a zero velocity.
pub fn angle_to_wall_deg(velocity: Vector2<f64>, tangent: [f64; 2]) -> Option<f64> {
    let t = Vector2::new(tangent[0], tangent[1]);
    let (nv, nt) = (velocity.norm(), t.norm());
    (nv > 1e-12 && nt > 1e-12 && nv.is_finite()).then(|| (velocity.dot(&t).abs() / (nv * nt)).clamp(0.0, 1.0).acos().to_degrees())
}

/// One observed pose with where it was on the program.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Observation {
    /// Time on the program, s.
    pub time_s: f64,
    /// Slider displacement, µm.
    pub du_um: f64,
    /// 0-based stroke.
    pub stroke: u32,
    /// Catheter feed, µm.
    pub feed_um: f64,
    /// Clearance of the pose.
    pub clearance: PoseClearance,
    /// Angle between the tip velocity and the tip's nearest wall tangent, deg.
    pub tip_wall_angle_deg: Option<f64>,
}

/// The nearest approach of the tip alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TipReport {
    /// Smallest tip margin, µm.
    pub min_margin_um: f64,
    /// Wall the tip came closest to.
    pub wall: WallSide,
    /// Δu there, µm.
    pub du_um: f64,
    /// Time there, s.
    pub time_s: f64,
    /// Angle between the tip velocity and the wall tangent there, deg.
    pub wall_angle_deg: Option<f64>,
    /// Largest such angle over all observed poses, deg (0 = exactly parallel, seed section 2.8).
    pub max_wall_angle_deg: Option<f64>,
}

/// The clearance of a whole stroke program.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClearanceReport {
    /// Scene name.
    pub scene: String,
    /// Analytic or dynamic.
    pub method: Method,
    /// Smallest signed distance between the device and a wall, µm.
    pub min_margin_um: f64,
    /// Which link or point (e.g. `tip N`, `link 2 (M0-M)`).
    #[serde(rename = "where")]
    pub location: String,
    /// The same as a value.
    pub part: Part,
    /// Which wall.
    pub wall: WallSide,
    /// Δu at the minimum, µm.
    pub du_um: f64,
    /// Time at the minimum, s (analytic: the first time the program reaches that Δu in that stroke).
    pub time_s: f64,
    /// Stroke at the minimum, 0-based.
    pub stroke: u32,
    /// Catheter feed at the minimum, µm.
    pub feed_um: f64,
    /// Closest point on the device, vessel frame, µm.
    pub device_point_um: [f64; 2],
    /// Closest point on the wall, vessel frame, µm.
    pub wall_point_um: [f64; 2],
    /// Angle between the tip velocity and the wall tangent at the tip's nearest wall point, at
    /// the minimum, deg.
    pub tip_wall_angle_deg: Option<f64>,
    /// The tip's own nearest approach.
    pub tip: TipReport,
    /// Required margin, µm.
    pub required_margin_um: f64,
    /// `min_margin_um >= required_margin_um`.
    pub passed: bool,
    /// One line naming the violating place, when not passed (the stroke 0-based, as `stroke`).
    pub violation: Option<String>,
    /// Poses observed.
    pub samples: usize,
    /// The wall through the cardiac cycle and the phase the margin above was found at (the
    /// analytic sweep's; `None` from a [`ClearanceTracker`] fed by a simulation, which holds one
    /// phase).
    pub pulsation: Option<ClearancePulsation>,
}

/// `clearance`'s `pulsation`: the wall model, and for a pulsating lumen the worst phase and the
/// margin there (the report's `min_margin_um`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClearancePulsation {
    /// The wall and pressures.
    #[serde(flatten)]
    pub wall: WallMotion,
    /// `diastole`: the narrowest lumen, where the margin is smallest (see
    /// [`crate::scene::pulsation`]); `None` for a static wall.
    pub worst_phase: Option<&'static str>,
    /// The smallest margin over the cycle, at `worst_phase`, µm.
    pub min_margin_um: Option<f64>,
}

/// Folds observations into a [`ClearanceReport`]; the dynamic simulation feeds it each step.
#[derive(Debug, Clone)]
pub struct ClearanceTracker {
    scene: String,
    method: Method,
    best: Option<Observation>,
    tip_best: Option<Observation>,
    max_angle_deg: Option<f64>,
    samples: usize,
}

impl ClearanceTracker {
    /// An empty tracker.
    pub fn new(scene_name: &str, method: Method) -> Self {
        ClearanceTracker { scene: scene_name.to_string(), method, best: None, tip_best: None, max_angle_deg: None, samples: 0 }
    }

    /// Adds an observation; ties keep the earlier one, so a fixed order gives a fixed report.
    pub fn push(&mut self, obs: Observation) {
        self.samples += 1;
        if self.best.is_none_or(|b| obs.clearance.nearest.margin_um < b.clearance.nearest.margin_um) {
            self.best = Some(obs);
        }
        if self.tip_best.is_none_or(|b| obs.clearance.tip.margin_um < b.clearance.tip.margin_um) {
            self.tip_best = Some(obs);
        }
        if let Some(a) = obs.tip_wall_angle_deg {
            self.max_angle_deg = Some(self.max_angle_deg.map_or(a, |m: f64| m.max(a)));
        }
    }

    /// Measures one simulated pose and adds it: joint points in the seed frame, the device
    /// transform vessel ← seed, the head's feed actually applied (µm), and the tip velocity in
    /// the vessel frame (any time unit). Returns the pose's clearance (`None`: no wall in reach).
    #[allow(clippy::too_many_arguments)]
    pub fn observe(
        &mut self,
        scene: &Scene,
        time_s: f64,
        du_um: f64,
        stroke: u32,
        feed_um: f64,
        joints_seed: &JointPoints,
        vessel_from_seed: &Pose,
        tip_velocity_vessel: Option<Vector2<f64>>,
    ) -> Option<PoseClearance> {
        self.observe_links(scene, time_s, du_um, stroke, feed_um, &LinkJoints::rigid(*joints_seed), vessel_from_seed, tip_velocity_vessel)
    }

    /// As [`ClearanceTracker::observe`], with each link's own joint points (seed frame): the
    /// compliant mechanism's links as its Rapier bodies place them.
    #[allow(clippy::too_many_arguments)]
    pub fn observe_links(
        &mut self,
        scene: &Scene,
        time_s: f64,
        du_um: f64,
        stroke: u32,
        feed_um: f64,
        links_seed: &LinkJoints,
        vessel_from_seed: &Pose,
        tip_velocity_vessel: Option<Vector2<f64>>,
    ) -> Option<PoseClearance> {
        let placed = links_seed.map(|p| {
            let q = vessel_from_seed.transform_point(Vector::new(p.x, p.y));
            Point2::new(q.x, q.y)
        });
        let clearance = clearance_of_vessel_links(&scene.lumen, &placed, scene.device.link_width_um, scene.device.tip_radius_um)?;
        let tip_wall_angle_deg = tip_velocity_vessel.and_then(|v| angle_to_wall_deg(v, clearance.tip.wall_tangent));
        self.push(Observation { time_s, du_um, stroke, feed_um, clearance, tip_wall_angle_deg });
        Some(clearance)
    }

    /// The report against `required_margin_um`.
    ///
    /// # Errors
    /// [`ClearanceError::NoSamples`] when nothing was observed.
    pub fn finish(&self, required_margin_um: f64) -> Result<ClearanceReport, ClearanceError> {
        let (Some(b), Some(t)) = (self.best, self.tip_best) else { return Err(ClearanceError::NoSamples) };
        let n = b.clearance.nearest;
        let tip = TipReport {
            min_margin_um: t.clearance.tip.margin_um,
            wall: t.clearance.tip.wall,
            du_um: t.du_um,
            time_s: t.time_s,
            wall_angle_deg: t.tip_wall_angle_deg,
            max_wall_angle_deg: self.max_angle_deg,
        };
        let report = ClearanceReport {
            scene: self.scene.clone(),
            method: self.method,
            min_margin_um: n.margin_um,
            location: n.part.name().to_string(),
            part: n.part,
            wall: n.wall,
            du_um: b.du_um,
            time_s: b.time_s,
            stroke: b.stroke,
            feed_um: b.feed_um,
            device_point_um: n.device_point_um,
            wall_point_um: n.wall_point_um,
            tip_wall_angle_deg: b.tip_wall_angle_deg,
            tip,
            required_margin_um,
            passed: true,
            violation: None,
            samples: self.samples,
            pulsation: None,
        };
        Ok(report.with_required_margin(required_margin_um))
    }
}

/// Strokes whose feed differs: all of them when the catheter shaft advances, else only the first.
fn feed_strokes(scene: &Scene) -> u32 {
    if scene.feed.advance_per_stroke_um > 0.0 {
        scene.stroke.strokes.max(1)
    } else {
        1
    }
}

/// Observation of the closed-form pose at Δu in stroke `stroke` against `lumen`.
fn analytic_observation(scene: &Scene, lumen: &Lumen, linkage: &Linkage, placement: &Placement, du_um: f64, stroke: u32) -> Result<Option<Observation>, KinematicsError> {
    let pose = linkage.pose(du_um)?;
    let joints = placement.place(&JointPoints::from(&pose));
    let Some(clearance) = clearance_of_vessel_joints(lumen, &joints, scene.device.link_width_um, scene.device.tip_radius_um) else { return Ok(None) };
    let velocity = linkage.tip_velocity(du_um, -1.0).ok().map(|v| placement.vector_to_vessel(v));
    Ok(Some(Observation {
        time_s: scene.stroke.first_time_at(du_um, stroke),
        du_um,
        stroke,
        feed_um: scene.feed.shaft_advance_um(stroke),
        clearance,
        tip_wall_angle_deg: velocity.and_then(|v| angle_to_wall_deg(v, clearance.tip.wall_tangent)),
    }))
}

/// The lumen the analytic sweep measures against: a pulsating lumen's at its worst phase
/// (diastole: the margin only grows with the radius, see [`crate::scene::pulsation`]), else the
/// scene's.
fn sweep_lumen(scene: &Scene) -> Result<std::borrow::Cow<'_, Lumen>, ClearanceError> {
    match &scene.pulsation {
        Some(p) => p.worst_lumen().map(std::borrow::Cow::Owned).map_err(|why| ClearanceError::InvalidSpec(format!("the lumen at {}: {why}", p.worst_phase().name()))),
        None => Ok(std::borrow::Cow::Borrowed(&scene.lumen)),
    }
}

/// The analytic sweep: closed-form poses of `linkage` at `samples` evenly spaced Δu from 0 to
/// −amplitude, at the feed of every stroke, against the scene's lumen (a pulsating lumen's at its
/// worst phase, diastole, named in the report's `pulsation`); parallel over samples (feature
/// `parallel`), folded in a fixed order. Required margin: the scene's (see
/// [`ClearanceReport::with_required_margin`] to override).
///
/// # Errors
/// [`ClearanceError::Kinematics`] when the linkage does not assemble over the stroke;
/// [`ClearanceError::InvalidSpec`] for fewer than two samples.
pub fn analytic_sweep(scene: &Scene, linkage: &Linkage, samples: usize) -> Result<ClearanceReport, ClearanceError> {
    if samples < 2 {
        return Err(ClearanceError::InvalidSpec(format!("the analytic sweep needs at least 2 samples, got {samples}")));
    }
    let lumen = sweep_lumen(scene)?;
    let lumen = lumen.as_ref();
    let strokes = feed_strokes(scene);
    let amplitude = scene.stroke.amplitude_um;
    let total = strokes as usize * samples;
    let observations: Vec<Option<Observation>> = par::try_map_indices(total, |i| {
        let stroke = (i / samples) as u32;
        // `+ 0.0` turns the −0.0 of the first sample into 0.0 for printing.
        let du = -amplitude * (i % samples) as f64 / (samples - 1) as f64 + 0.0;
        let placement = scene.device.placement.fed(scene.feed.shaft_advance_um(stroke));
        analytic_observation(scene, lumen, linkage, &placement, du, stroke)
    })?;
    let mut tracker = ClearanceTracker::new(&scene.name, Method::Analytic);
    observations.into_iter().flatten().for_each(|o| tracker.push(o));
    let mut report = tracker.finish(scene.clearance.min_margin_um)?;
    let worst_phase = scene.pulsation.as_ref().map(|p| p.worst_phase().name());
    report.pulsation = Some(ClearancePulsation { wall: scene.wall_motion(), worst_phase, min_margin_um: worst_phase.map(|_| report.min_margin_um) });
    // The violation names the phase now that it is known.
    Ok(report.with_required_margin(scene.clearance.min_margin_um))
}

fn fmt_opt_deg(a: Option<f64>) -> String {
    a.map_or("n/a".to_string(), |a| format!("{a:.3} deg"))
}

impl ClearanceReport {
    /// The same report judged against another required margin (e.g. `--min-margin`), µm.
    #[must_use]
    pub fn with_required_margin(mut self, required_margin_um: f64) -> Self {
        self.required_margin_um = required_margin_um;
        self.passed = self.min_margin_um >= required_margin_um;
        let phase = self.worst_phase().map_or(String::new(), |p| format!(" at {p}"));
        self.violation = (!self.passed).then(|| {
            format!(
                "{} comes within {:.3} µm of the {}{phase} (required {:.3} µm) at Δu = {:.3} µm, stroke {}, t = {:.4} s; device point ({:.2}, {:.2}) µm, wall point ({:.2}, {:.2}) µm",
                self.location,
                self.min_margin_um,
                self.wall.name(),
                required_margin_um,
                self.du_um,
                self.stroke,
                self.time_s,
                self.device_point_um[0],
                self.device_point_um[1],
                self.wall_point_um[0],
                self.wall_point_um[1]
            )
        });
        self
    }

    /// The cardiac phase the margin was found at (`diastole`), for a pulsating lumen.
    pub fn worst_phase(&self) -> Option<&'static str> {
        self.pulsation.as_ref().and_then(|p| p.worst_phase)
    }

    /// The line that says which wall the margin was measured against: static, or pulsating with
    /// its diameters and the worst phase.
    pub fn wall_line(&self) -> Option<String> {
        let p = self.pulsation.as_ref()?;
        Some(match p.worst_phase {
            Some(phase) => format!("{}; the minimum margin is at {phase}, the narrowest lumen", p.wall.line()),
            None => p.wall.line(),
        })
    }

    /// A human-readable table.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let method = match self.method {
            Method::Analytic => "analytic sweep (closed-form poses)",
            Method::Dynamic => "dynamic simulation",
        };
        let _ = writeln!(s, "Wall clearance of scene `{}` — {method}, {} poses", self.scene, self.samples);
        let rows: [(&str, String); 12] = [
            ("minimum margin", format!("{:.3} µm", self.min_margin_um)),
            ("where", format!("{}, {}", self.location, self.wall.name())),
            ("Δu", format!("{:.3} µm", self.du_um)),
            ("time", format!("{:.4} s (stroke {}, feed {:.2} µm)", self.time_s, self.stroke, self.feed_um)),
            ("device point", format!("({:.2}, {:.2}) µm", self.device_point_um[0], self.device_point_um[1])),
            ("wall point", format!("({:.2}, {:.2}) µm", self.wall_point_um[0], self.wall_point_um[1])),
            ("tip velocity vs wall", fmt_opt_deg(self.tip_wall_angle_deg)),
            ("tip minimum margin", format!("{:.3} µm to the {} at Δu = {:.3} µm", self.tip.min_margin_um, self.tip.wall.name(), self.tip.du_um)),
            ("tip angle there", fmt_opt_deg(self.tip.wall_angle_deg)),
            ("tip angle, largest", fmt_opt_deg(self.tip.max_wall_angle_deg)),
            ("required margin", format!("{:.3} µm", self.required_margin_um)),
            ("result", if self.passed { "PASS".to_string() } else { "FAIL".to_string() }),
        ];
        for (k, v) in rows {
            let _ = writeln!(s, "  {k:<22} {v}");
        }
        if let Some(w) = self.wall_line() {
            let _ = writeln!(s, "  lumen wall: {w}");
        }
        if let Some(v) = &self.violation {
            let _ = writeln!(s, "  violation: {v}");
        }
        s
    }
}

/// A column formatter of [`side_by_side`].
type Column = dyn Fn(&ClearanceReport) -> String;

/// The analytic and (when run) dynamic reports side by side.
pub fn side_by_side(analytic: &ClearanceReport, dynamic: Option<&ClearanceReport>) -> String {
    let mut s = String::new();
    let col = |r: Option<&ClearanceReport>, f: &dyn Fn(&ClearanceReport) -> String| r.map_or("—".to_string(), f);
    let _ = writeln!(s, "{:<22} {:>28} {:>28}", "", "analytic", "dynamic");
    let lines: [(&str, &Column); 9] = [
        ("minimum margin (µm)", &|r| format!("{:.3}", r.min_margin_um)),
        ("where", &|r| r.location.clone()),
        ("Δu (µm)", &|r| format!("{:.3}", r.du_um)),
        ("time (s)", &|r| format!("{:.4}", r.time_s)),
        ("stroke", &|r| r.stroke.to_string()),
        ("device point (µm)", &|r| format!("({:.2}, {:.2})", r.device_point_um[0], r.device_point_um[1])),
        ("wall point (µm)", &|r| format!("({:.2}, {:.2})", r.wall_point_um[0], r.wall_point_um[1])),
        ("tip vs wall (deg)", &|r| r.tip_wall_angle_deg.map_or("n/a".into(), |a| format!("{a:.3}"))),
        ("passed", &|r| r.passed.to_string()),
    ];
    for (k, f) in lines {
        let _ = writeln!(s, "{k:<22} {:>28} {:>28}", col(Some(analytic), f), col(dynamic, f));
    }
    if let Some(w) = analytic.wall_line() {
        let _ = writeln!(s, "lumen wall: {w}");
    }
    s
}
