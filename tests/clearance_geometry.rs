//! The analytic clearance equals the distance worked out independently from the closed-form
//! poses for walls parallel to y; a hand-placed mechanism gives its hand-computed margin under
//! rotation; a margin above the clearance fails and names the binding link and its 0-based
//! stroke; the dynamic hook reproduces the analytic sweep when fed the same poses.

use std::path::Path;

use microlancet::clearance::{analytic_sweep, clearance_of_pose, ClearanceTracker, Method};
use microlancet::scene::{JointPoints, Lumen, LumenShape, Part, Scene, WallSide};
use nalgebra::{Point2, Vector2};
use parry2d_f64::math::Pose;

/// A straight clear lumen of diameter `d` with the device at `x0` and no feed.
fn straight_scene(d: f64, x0: f64, amplitude: f64, width: f64, tip_r: f64) -> Scene {
    let text = format!(
        "name = \"closed-form\"\n[lumen]\nshape = \"straight\"\nstart_y_um = -1000.0\nlength_um = 3000.0\ndiameter_um = {d}\n\
         [device]\noffset_x_um = {x0}\noffset_y_um = 0.0\nlink_width_um = {width}\ntip_radius_um = {tip_r}\n\
         [stroke]\nwaveform = \"sine\"\namplitude_um = {amplitude}\nfrequency_Hz = 1.0\nstrokes = 1\n"
    );
    Scene::from_toml_str(&text, Path::new("closed-form.toml")).expect("valid scene")
}

/// Right-most and left-most x of the outline at Δu, from the joint points alone (no parry).
fn extent_x(scene: &Scene, du: f64) -> (f64, f64) {
    let p = scene.device.linkage.pose(du).expect("assembles");
    let (w2, r) = (0.5 * scene.device.link_width_um, scene.device.tip_radius_um);
    let x0 = scene.device.placement.offset_x_um;
    let joints = [p.m0, p.m, p.f, p.b, p.a, p.a0];
    let axis = (p.n - p.f).normalize();
    let nrm = Vector2::new(-axis.y, axis.x);
    let blade = [p.f + nrm * w2, p.f - nrm * w2, p.n + nrm * r, p.n - nrm * r];
    let right = joints.iter().map(|j| j.x + w2).chain(blade.iter().map(|b| b.x)).chain([p.n.x + r]).fold(f64::NEG_INFINITY, f64::max);
    let left = joints.iter().map(|j| j.x - w2).chain(blade.iter().map(|b| b.x)).chain([p.n.x - r]).fold(f64::INFINITY, f64::min);
    (x0 + right, x0 + left)
}

#[test]
fn margin_matches_closed_form_for_straight_walls() {
    for (d, x0, amp) in [(1900.0, 462.3, 20.0), (900.0, 0.0, 10.0), (1200.0, 100.0, 120.0)] {
        let scene = straight_scene(d, x0, amp, 20.0, 2.0);
        let n = 401;
        let report = analytic_sweep(&scene, &scene.device.linkage, n).expect("sweep");
        let half = 0.5 * d;
        let expected = (0..n)
            .map(|k| {
                let (right, left) = extent_x(&scene, -amp * k as f64 / (n - 1) as f64);
                (half - right).min(left + half)
            })
            .fold(f64::INFINITY, f64::min);
        assert!((report.min_margin_um - expected).abs() < 1e-9, "d = {d}: {} vs {expected}", report.min_margin_um);
        assert_eq!(report.samples, n);
        let wall_x = if report.wall == WallSide::Right { half } else { -half };
        assert!((report.wall_point_um[0] - wall_x).abs() < 1e-9);
        assert!(((report.wall_point_um[0] - report.device_point_um[0]).abs() - report.min_margin_um).abs() < 1e-9);
        assert!(report.passed);
    }
}

#[test]
fn tip_margin_is_wall_minus_tip_x_minus_radius() {
    // The tip N is the right-most moving point and moves inward as the cable pulls (section
    // 2.8), so the tip's nearest approach is at Δu = 0: W − (x0 + x_N(0) + r).
    let scene = straight_scene(1900.0, 462.3, 20.0, 20.0, 2.0);
    let report = analytic_sweep(&scene, &scene.device.linkage, 201).expect("sweep");
    let n0 = scene.device.linkage.tip(0.0).expect("tip");
    assert!((report.tip.min_margin_um - (950.0 - 462.3 - n0.x - 2.0)).abs() < 1e-9);
    assert_eq!(report.tip.du_um, 0.0);
    assert_eq!(report.tip.wall, WallSide::Right);
    // By design (P31N ∥ x at u0) the tip velocity is parallel to the wall at Δu = 0.
    assert!(report.tip.wall_angle_deg.expect("moving") < 1e-6);
}

#[test]
fn hand_placed_mechanism_under_rotation() {
    // Lumen 200 µm wide along y: walls at x = ±100. Seed frame rotated by +90° about its origin
    // placed at (0, 500): seed (x, y) → vessel (−y, x + 500). The tip at seed (0, 70) lands at
    // vessel (−70, 500); with radius 3 it reaches x = −73: 27 µm from the left wall. Every other
    // point sits within |x| ≤ 40 with a 4 µm link radius.
    let lumen = Lumen::new(LumenShape::Straight { start_um: [0.0, 0.0], length_um: 1000.0, diameter_um: 200.0 }).expect("lumen");
    let p = Point2::new;
    let j = JointPoints { m0: p(-10.0, 0.0), m: p(-10.0, 30.0), f: p(0.0, 40.0), b: p(0.0, 10.0), a: p(10.0, 20.0), a0: p(10.0, 0.0), n: p(0.0, 70.0) };
    let pose = Pose::new(parry2d_f64::math::Vector::new(0.0, 500.0), std::f64::consts::FRAC_PI_2);
    let c = clearance_of_pose(&lumen, &j, &pose, 8.0, 3.0).expect("clearance");
    assert!((c.nearest.margin_um - 27.0).abs() < 1e-9, "{}", c.nearest.margin_um);
    assert_eq!(c.nearest.part, Part::Tip);
    assert_eq!(c.nearest.wall, WallSide::Left);
    assert!((c.nearest.device_point_um[0] + 73.0).abs() < 1e-9 && (c.nearest.device_point_um[1] - 500.0).abs() < 1e-9);
    // Pushed 40 µm further toward −x the tip overlaps the wall by 13 µm: a negative margin.
    let pushed = Pose::new(parry2d_f64::math::Vector::new(-40.0, 500.0), std::f64::consts::FRAC_PI_2);
    let c = clearance_of_pose(&lumen, &j, &pushed, 8.0, 3.0).expect("clearance");
    assert!((c.nearest.margin_um + 13.0).abs() < 1e-6, "{}", c.nearest.margin_um);
}

#[test]
fn a_margin_above_the_clearance_fails_and_names_the_binding_link() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/tight-concentric-stenosis.toml");
    let scene = Scene::from_path(&path).expect("scene");
    let report = analytic_sweep(&scene, &scene.device.linkage, 501).expect("sweep");
    assert!(report.passed, "{}", report.table());
    // Joint M swings toward −x as the cable pulls: link 2 at full stroke binds, on the left wall,
    // at x_M(−A) − w/2 − (−400) µm.
    let m = scene.device.linkage.pose(-scene.stroke.amplitude_um).expect("pose").m;
    assert!((report.min_margin_um - (m.x - 10.0 + 400.0)).abs() < 1e-9);
    let failed = report.clone().with_required_margin(report.min_margin_um + 5.0);
    assert!(!failed.passed);
    assert_eq!(failed.location, "link 2 (M0-M)");
    assert_eq!(failed.wall, WallSide::Left);
    assert_eq!(failed.du_um, -scene.stroke.amplitude_um);
    let why = failed.violation.clone().expect("violation text");
    assert!(why.contains("link 2 (M0-M)") && why.contains("left wall") && !why.contains('\n'), "{why}");
    let json = serde_json::to_value(&failed).expect("json");
    for key in ["min_margin_um", "where", "du_um", "passed", "device_point_um", "wall_point_um", "tip_wall_angle_deg"] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    assert_eq!(json["where"], "link 2 (M0-M)");
    assert!(failed.table().contains("FAIL"));
    // The text, the table and the JSON all count strokes from 0.
    let stroke = failed.stroke;
    assert_eq!(json["stroke"], stroke);
    assert!(why.contains(&format!(", stroke {stroke}, t =")), "{why}");
    assert!(failed.table().contains(&format!("(stroke {stroke}, feed")), "{}", failed.table());
}

#[test]
fn printed_strokes_count_from_zero() {
    // No feed: every sample belongs to the first stroke, which is stroke 0 everywhere.
    let scene = straight_scene(1900.0, 462.3, 20.0, 20.0, 2.0);
    let report = analytic_sweep(&scene, &scene.device.linkage, 51).expect("sweep").with_required_margin(1e6);
    assert_eq!(report.stroke, 0);
    let why = report.violation.clone().expect("violation");
    assert!(why.contains(", stroke 0, ") && !why.contains("stroke 1"), "{why}");
    assert!(report.table().contains("(stroke 0, feed") && !report.table().contains("stroke 1"), "{}", report.table());
    // A tracker whose closest pose is in the third stroke prints stroke 2.
    let mut tracker = ClearanceTracker::new("t", Method::Dynamic);
    let transform = scene.vessel_from_seed();
    for (stroke, shift) in [(0, 0.0), (1, 10.0), (2, 30.0)] {
        let joints = JointPoints::from(&scene.device.linkage.pose(0.0).expect("pose"));
        let moved = Pose::translation(shift, 0.0) * transform;
        tracker.observe(&scene, f64::from(stroke), 0.0, stroke, shift, &joints, &moved, None);
    }
    let r = tracker.finish(1e6).expect("report");
    assert_eq!(r.stroke, 2);
    assert!(r.violation.clone().expect("violation").contains(", stroke 2, "));
    assert!(r.table().contains("(stroke 2, feed"));
}

#[test]
fn dynamic_hook_reproduces_the_analytic_sweep_on_the_same_poses() {
    let scene = Scene::default_scene();
    let n = 101;
    let analytic = analytic_sweep(&scene, &scene.device.linkage, n).expect("sweep");
    let mut tracker = ClearanceTracker::new(&scene.name, Method::Dynamic);
    for stroke in 0..scene.stroke.strokes {
        let pose = scene.vessel_from_seed_at_stroke(stroke);
        for k in 0..n {
            let du = -scene.stroke.amplitude_um * k as f64 / (n - 1) as f64;
            let joints = JointPoints::from(&scene.device.linkage.pose(du).expect("pose"));
            let v = scene.device.linkage.tip_velocity(du, -1.0).ok();
            tracker.observe(&scene, scene.stroke.first_time_at(du, stroke), du, stroke, scene.feed.shaft_advance_um(stroke), &joints, &pose, v);
        }
    }
    let dynamic = tracker.finish(scene.clearance.min_margin_um).expect("report");
    assert!((dynamic.min_margin_um - analytic.min_margin_um).abs() < 1e-9);
    assert_eq!(dynamic.location, analytic.location);
    assert_eq!(dynamic.stroke, analytic.stroke);
    assert_eq!(dynamic.method, Method::Dynamic);
    assert!(microlancet::clearance::side_by_side(&analytic, Some(&dynamic)).contains("dynamic"));
}
