//! Every bundled scene loads, and each kind of bad input gives a one-line error naming the
//! file, the line and the key, with a hint; a stroke beyond the assembling range suggests the
//! limit worked out by hand from the link lengths.

use std::path::Path;

use microlancet::error::InputError;
use microlancet::scene::{Scene, WallSide, DEFAULT_SCENE_TOML};
use nalgebra::{Point2, Vector2};

fn scenes_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

#[test]
fn every_scene_file_loads() {
    let mut loaded = 0;
    for entry in std::fs::read_dir(scenes_dir()).expect("scenes/ exists") {
        let path = entry.expect("dir entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") || path.file_name().and_then(|n| n.to_str()) == Some("paper-design.toml") {
            continue;
        }
        let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{} does not load: {e}", path.display()));
        assert!(!scene.name.is_empty());
        let text = std::fs::read_to_string(&path).expect("readable");
        assert!(text.starts_with('#'), "{} must open with a comment block", path.display());
        loaded += 1;
    }
    assert!(loaded >= 4, "expected at least the four shipped scenes, found {loaded}");
}

#[test]
fn default_scene_places_the_tip_at_the_plaque_surface() {
    let scene = Scene::default_scene();
    assert_eq!(scene.name, "default");
    assert!(!scene.cells.is_empty());
    let pose = scene.device.linkage.pose(0.0).expect("assembles at u0");
    let tip = scene.device.placement.point_to_vessel(pose.n);
    // The plaque surface is at x = 950 − 200 = 750 µm; its first whole cells (centres in the
    // deposit) reach half a cell beyond it, and the tip ball comes within 0.1 µm of their face.
    let face = scene.cells.iter().filter(|c| (c.centre_um[1] - tip.y).abs() < scene.cell_size_um).map(|c| c.centre_um[0] - 0.5 * c.size_um).fold(f64::INFINITY, f64::min);
    assert!((face - (750.0 - 0.5 * scene.cell_size_um)).abs() < 1e-9, "first cell face {face}");
    let gap = face - (tip.x + scene.device.tip_radius_um);
    assert!(gap > 0.0 && gap < 0.1, "gap {gap}");
    // The nearest plaque cell to the tip lies within one cell of it.
    let nearest = scene.cells.iter().map(|c| ((c.centre_um[0] - tip.x).powi(2) + (c.centre_um[1] - tip.y).powi(2)).sqrt()).fold(f64::INFINITY, f64::min);
    assert!(nearest < 2.0 + scene.cell_size_um, "nearest cell {nearest}");
    assert!(scene.cells.iter().all(|c| scene.lumen.contains(nalgebra::Point2::new(c.centre_um[0], c.centre_um[1]))));
    assert_eq!(scene.lumen.wall(WallSide::Right).points_um[0].x, 950.0);
    assert_eq!(Scene::from_toml_str(DEFAULT_SCENE_TOML, Path::new("x.toml")).expect("loads").cells.len(), scene.cells.len());
}

/// Loads a mutated default scene and returns the error message.
fn error_of(edit: impl Fn(&str) -> String) -> String {
    let text = edit(DEFAULT_SCENE_TOML);
    match Scene::from_toml_str(&text, Path::new("scenes/bad.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "not one line: {msg}");
            assert!(msg.starts_with("scenes/bad.toml:"), "no file/line: {msg}");
            assert!(matches!(e, InputError::Invalid { .. }), "not an Invalid error: {msg}");
            msg
        }
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.starts_with(needle)).expect("needle") + 1
}

#[test]
fn unknown_key_without_unit_suggests_the_suffixed_name() {
    let msg = error_of(|t| t.replace("diameter_um = 1900.0", "diameter = 1900.0"));
    let line = line_of(DEFAULT_SCENE_TOML, "diameter_um");
    assert!(msg.contains(&format!(":{line}:")) && msg.contains("lumen.diameter") && msg.contains("did you mean `diameter_um`"), "{msg}");
    let msg = error_of(|t| t.replace("frequency_Hz", "frequency"));
    assert!(msg.contains("stroke.frequency") && msg.contains("`frequency_Hz`"), "{msg}");
    let msg = error_of(|t| t.replace("link_width_um", "link_width_mm"));
    assert!(msg.contains("device.link_width_mm") && msg.contains("`link_width_um`"), "{msg}");
    let msg = error_of(|t| t.replace("material = \"fibrous\"", "material = \"fibrous\"\ncolour = 3"));
    assert!(msg.contains("plaque[0].colour") && msg.contains("expected one of"), "{msg}");
}

#[test]
fn non_positive_sizes_are_rejected_with_the_key() {
    let msg = error_of(|t| t.replace("tip_radius_um = 2.0", "tip_radius_um = -2.0"));
    assert!(msg.contains("device.tip_radius_um") && msg.contains("hint:"), "{msg}");
    let msg = error_of(|t| t.replace("cell_size_um = 4.0", "cell_size_um = 0.0"));
    assert!(msg.contains("cutting.cell_size_um"), "{msg}");
    let msg = error_of(|t| t.replace("length_um = 3000.0", "length_um = nan"));
    assert!(msg.contains("lumen.length_um"), "{msg}");
}

#[test]
fn plaque_outside_the_lumen_is_rejected() {
    let msg = error_of(|t| t.replace("[2050.0, 0.0]", "[5050.0, 0.0]"));
    assert!(msg.contains("plaque[0].profile_um") && msg.contains("outside the lumen"), "{msg}");
    let msg = error_of(|t| {
        t.replace(
            "kind = \"eccentric\"\nwall = \"right\"\nprofile_um = [[1500.0, 0.0], [1600.0, 200.0], [1950.0, 200.0], [2050.0, 0.0]]",
            "kind = \"nodule\"\npolygon_um = [[1000.0, 0.0], [1100.0, 0.0], [1100.0, 100.0]]",
        )
    });
    assert!(msg.contains("plaque[0].polygon_um") && msg.contains("outside the lumen"), "{msg}");
}

#[test]
fn a_device_that_does_not_fit_is_rejected() {
    let msg = error_of(|t| t.replace("offset_x_um = 460.3", "offset_x_um = 700.0"));
    let line = line_of(DEFAULT_SCENE_TOML, "offset_x_um");
    assert!(msg.contains(&format!(":{line}:")) && msg.contains("device.offset_x_um") && msg.contains("does not fit"), "{msg}");
    let msg = error_of(|t| t.replace("diameter_um = 1900.0", "diameter_um = 1200.0"));
    assert!(msg.contains("does not fit"), "{msg}");
}

/// The two intersections of the circles about `p` (radius `r`) and `q` (radius `s`), or
/// `None` when the circles do not meet.
fn circle_intersections(p: Point2<f64>, r: f64, q: Point2<f64>, s: f64) -> Option<[Point2<f64>; 2]> {
    let dist = (q - p).norm();
    if dist > r + s || dist < (r - s).abs() || dist == 0.0 {
        return None;
    }
    let along = (r * r - s * s + dist * dist) / (2.0 * dist);
    let across = (r * r - along * along).max(0.0).sqrt();
    let x = (q - p) / dist;
    let y = Vector2::new(-x.y, x.x);
    Some([p + x * along + y * across, p + x * along - y * across])
}

/// Loop I and the rigid triangle ABF at slider coordinate `u`, by plain geometry on the
/// design's lengths alone: A on the circles about B (d) and A0 (g), the branch nearest the
/// previous A; F at |BF| = c, |AF| = e on side `f_side` of line BA. `None` when loop I opens.
fn a_and_f_by_hand(design: &microlancet::design::Design, u: f64, previous_a: Point2<f64>, f_side: f64) -> Option<(Point2<f64>, Point2<f64>)> {
    let b = Point2::new(0.0, u);
    let a0 = Point2::new(design.h_a_um, 0.0);
    let a = circle_intersections(b, design.d_um, a0, design.g_um)?.into_iter().min_by(|p, q| (p - previous_a).norm().total_cmp(&(q - previous_a).norm()))?;
    let f = circle_intersections(b, design.c_um, a, design.e_um)?.into_iter().find(|f| (a - b).perp(&(f - b)).signum() == f_side)?;
    Some((a, f))
}

/// |F − M0|, the span loop II's dyad M0-M-F (lengths a, b) must bridge.
fn span_by_hand(design: &microlancet::design::Design, f: Point2<f64>) -> f64 {
    (f - Point2::new(-design.h_b_um, 0.0)).norm()
}

/// Whether the whole mechanism closes at `u`: loop I, and a dyad with |a − b| ≤ |F − M0| ≤ a + b.
fn closes_by_hand(design: &microlancet::design::Design, u: f64, previous_a: Point2<f64>, f_side: f64) -> Option<Point2<f64>> {
    let (a, f) = a_and_f_by_hand(design, u, previous_a, f_side)?;
    let span = span_by_hand(design, f);
    ((design.a_um - design.b_um).abs() <= span && span <= design.a_um + design.b_um).then_some(a)
}

#[test]
fn a_stroke_beyond_the_assembling_range_is_rejected() {
    let msg = error_of(|t| t.replace("amplitude_um = 15.0", "amplitude_um = 250.0"));
    assert!(msg.contains("stroke.amplitude_um") && msg.contains("cannot assemble"), "{msg}");
    // The limit the message suggests, worked out here from the design's lengths by circle
    // intersections (not from the scene validator nor the kinematics' discriminants).
    let scene = Scene::default_scene();
    let design = &scene.device.linkage.design;
    let at_u0 = scene.device.linkage.pose(0.0).expect("assembles at u0");
    // The pose at u0 only picks the assembly mode; check it is the triangle used here.
    assert!(((at_u0.f - at_u0.b).norm() - design.c_um).abs() < 1e-9 && ((at_u0.f - at_u0.a).norm() - design.e_um).abs() < 1e-9);
    let f_side = (at_u0.a - at_u0.b).perp(&(at_u0.f - at_u0.b)).signum();
    let (mut inside, mut a) = (0.0_f64, at_u0.a);
    let mut outside = None;
    for i in 1..=4000 {
        let du = -0.25 * f64::from(i);
        match closes_by_hand(design, design.u0_um + du, a, f_side) {
            Some(next) => (inside, a) = (du, next),
            None => {
                outside = Some(du);
                break;
            }
        }
    }
    let mut outside = outside.expect("the stroke ends within 1 mm");
    for _ in 0..60 {
        let mid = 0.5 * (inside + outside);
        match closes_by_hand(design, design.u0_um + mid, a, f_side) {
            Some(next) => (inside, a) = (mid, next),
            None => outside = mid,
        }
    }
    let limit_um = -inside;
    // Just inside, the dyad M0-M-F bridges F; just beyond, loop I still closes but F comes
    // closer to M0 than |a − b| = 63.8 µm and the dyad, folded flat, cannot: loop II ends the stroke.
    let span_at = |du: f64| span_by_hand(design, a_and_f_by_hand(design, design.u0_um + du, a, f_side).expect("loop I closes").1);
    let (short, long) = ((design.a_um - design.b_um).abs(), design.a_um + design.b_um);
    let (before, after) = (span_at(-limit_um + 1e-3), span_at(-limit_um - 1e-3));
    assert!(before >= short && before <= long && after < short, "|F − M0| = {before} then {after}, dyad [{short}, {long}]");
    assert!((limit_um - 204.66).abs() < 0.01, "hand-computed limit {limit_um} (README: −204.66 µm)");
    assert!((limit_um + scene.device.linkage.range.du_min_um).abs() < 1e-6, "{limit_um} vs the linkage's range {:?}", scene.device.linkage.range);
    let printed: f64 =
        msg.split("amplitude_um ≤ ").nth(1).and_then(|t| t.split(|c: char| !(c.is_ascii_digit() || c == '.')).next()).and_then(|n| n.parse().ok()).expect("a suggested limit");
    assert!((printed - limit_um).abs() <= 0.005 + 1e-9, "suggested {printed}, hand-computed {limit_um}: {msg}");
}

#[test]
fn missing_keys_name_the_key() {
    let msg = error_of(|t| t.replace("amplitude_um = 15.0\n", ""));
    assert!(msg.contains("stroke.amplitude_um") && msg.contains("add `amplitude_um"), "{msg}");
}

#[test]
fn scene_file_round_trips_through_serde() {
    let file: microlancet::scene::file::SceneFile = toml::from_str(DEFAULT_SCENE_TOML).expect("parses");
    let again = toml::to_string(&file).expect("serialises");
    let a = Scene::from_toml_str(DEFAULT_SCENE_TOML, Path::new("a.toml")).expect("a");
    let b = Scene::from_toml_str(&again, Path::new("b.toml")).expect("b");
    assert_eq!(a.cells, b.cells);
    assert_eq!(a.stroke, b.stroke);
    assert_eq!(a.device.placement, b.device.placement);
}
