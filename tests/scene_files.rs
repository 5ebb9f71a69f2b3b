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

/// The scenes that ship in scenes/, by file stem and scene name (a new scene file is added here).
const BUNDLED_SCENES: [&str; 5] = ["calcified-nodule", "clear-vessel", "default", "fibrous-cap", "tight-concentric-stenosis"];

#[test]
fn every_scene_file_loads() {
    let mut loaded = Vec::new();
    for entry in std::fs::read_dir(scenes_dir()).expect("scenes/ exists") {
        let path = entry.expect("dir entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        // Designs and design studies (tests/study.rs loads those) are not scenes.
        if path.extension().and_then(|e| e.to_str()) != Some("toml") || name == "paper-design.toml" || name.contains("study") {
            continue;
        }
        let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{} does not load: {e}", path.display()));
        let stem = path.file_stem().and_then(|n| n.to_str()).unwrap_or("");
        assert_eq!(scene.name, stem, "{}: the scene's name is its file's", path.display());
        let text = std::fs::read_to_string(&path).expect("readable");
        assert!(text.starts_with('#'), "{} must open with a comment block", path.display());
        loaded.push(stem.to_string());
    }
    loaded.sort();
    assert_eq!(loaded, BUNDLED_SCENES, "the scene files in scenes/ are not the bundled five");
}

#[test]
fn default_scene_places_the_tip_at_the_plaque_surface() {
    let scene = Scene::default_scene();
    assert_eq!(scene.name, "default");
    let pose = scene.device.linkage.pose(0.0).expect("assembles at u0");
    let tip = scene.device.placement.point_to_vessel(pose.n);
    // The plaque surface is at x = 950 − 200 = 750 µm on the right wall of the 1.9 mm lumen,
    // and the tip ball (radius 2 µm) at x = 462.3 + 285.64 comes within 0.1 µm of it.
    let layer = &scene.deposits[0].layers(&scene.lumen)[0];
    assert_eq!(layer.side, WallSide::Right);
    let s_tip = scene.lumen.project(tip).s_um;
    let surface = scene.lumen.wall_point(s_tip, WallSide::Right, microlancet::scene::plaque::profile_thickness_um(&layer.profile_um, s_tip));
    assert!((surface.x - 750.0).abs() < 1e-9, "surface at {}", surface.x);
    let gap = surface.x - (tip.x + scene.device.tip_radius_um);
    assert!(gap > 0.0 && gap < 0.1, "gap {gap}");
    assert_eq!(scene.lumen.wall(WallSide::Right).points_um[0].x, 950.0);
    assert_eq!(scene.deposits[0].material.display_name(), "lipid");
    assert!(scene.feed.preload_mn > 0.0 && scene.cutting.mesh_um > 0.0);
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
    let msg = error_of(|t| t.replace("material = \"lipid\"", "material = \"lipid\"\ncolour = 3"));
    assert!(msg.contains("plaque[0].colour") && msg.contains("expected one of"), "{msg}");
}

#[test]
fn non_positive_sizes_are_rejected_with_the_key() {
    let msg = error_of(|t| t.replace("tip_radius_um = 2.0", "tip_radius_um = -2.0"));
    assert!(msg.contains("device.tip_radius_um") && msg.contains("hint:"), "{msg}");
    let msg = error_of(|t| t.replace("mesh_um = 1.0", "mesh_um = 0.0"));
    assert!(msg.contains("cutting.mesh_um") && msg.contains("[0.1, 20]"), "{msg}");
    let msg = error_of(|t| t.replace("length_um = 3000.0", "length_um = nan"));
    assert!(msg.contains("lumen.length_um"), "{msg}");
}

#[test]
fn keys_of_the_cell_model_name_what_replaced_them() {
    let msg = error_of(|t| t.replace("mesh_um = 1.0", "cell_size_um = 4.0"));
    assert!(msg.contains("cutting.cell_size_um") && msg.contains("mesh_um"), "{msg}");
    let msg = error_of(|t| t.replace("strokes = 5", "strokes = 5\nfeed_per_stroke_um = 1.0"));
    assert!(msg.contains("stroke.feed_per_stroke_um") && msg.contains("preload_mN"), "{msg}");
}

#[test]
fn non_physical_materials_are_refused_with_the_range() {
    fn add(line: &'static str) -> impl Fn(&str) -> String {
        move |t: &str| t.replace("material = \"lipid\"", &format!("material = \"lipid\"\n{line}"))
    }
    for (line, key, range) in [
        ("poisson_ratio = 0.5", "plaque[0].poisson_ratio", "[0, 0.49]"),
        ("youngs_modulus_MPa = 0.0", "plaque[0].youngs_modulus_MPa", "[0.0001, 100000]"),
        ("fracture_energy_J_per_m2 = -1.0", "plaque[0].fracture_energy_J_per_m2", "[0, 100000]"),
        ("failure_strain = 5.0", "plaque[0].failure_strain", "(0, 5)"),
        ("failure_strain = 0.0", "plaque[0].failure_strain", "(0, 5)"),
    ] {
        let msg = error_of(add(line));
        let at = line_of(&add(line)(DEFAULT_SCENE_TOML), line.split(' ').next().unwrap_or(""));
        assert!(msg.contains(key) && msg.contains(range) && msg.contains(&format!(":{at}:")), "{line}: {msg}");
    }
    let msg = error_of(|t| t.replace("material = \"lipid\"", "material = \"custom\""));
    assert!(msg.contains("plaque[0].youngs_modulus_MPa") && msg.contains("custom"), "{msg}");
    let msg = error_of(|t| t.replace("material = \"media\"", "material = \"media\"\npoisson_ratio = 0.7"));
    assert!(msg.contains("wall.poisson_ratio"), "{msg}");
}

#[test]
fn a_preload_the_cable_cannot_hold_is_refused_and_one_the_wall_might_not_bear_is_left_to_the_run() {
    // By virtual work the cable force is F_springs(Δu) + P·g(Δu); with the default stroke the
    // cable's 5.4 mN limit caps P near 7.24 mN (largest_preload_the_cable_holds_mn).
    let msg = error_of(|t| t.replace("preload_mN = 0.1", "preload_mN = 8.0"));
    assert!(msg.contains("feed.preload_mN") && msg.contains("cable cannot hold") && msg.contains("≤ 7.2"), "{msg}");
    // Through 200 µm of plaque, 4.24 mN spreads to about the media's 450 kPa strength (Flamant):
    // the loader once refused more; the run now presses the wall's tissue and judges it there.
    assert!(Scene::from_toml_str(&DEFAULT_SCENE_TOML.replace("preload_mN = 0.1", "preload_mN = 6.0"), Path::new("x.toml")).is_ok());
    let msg = error_of(|t| t.replace("material = \"media\"", "material = \"media\"\nbare = \"glass\""));
    assert!(msg.contains("wall.bare") && msg.contains("\"tissue\"") && msg.contains("\"rigid\""), "{msg}");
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
    let msg = error_of(|t| t.replace("offset_x_um = 462.3", "offset_x_um = 700.0"));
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
    assert_eq!(a.deposits, b.deposits);
    assert_eq!((a.cutting, a.feed, a.friction), (b.cutting, b.feed, b.friction));
    assert_eq!(a.wall, b.wall);
    assert_eq!(a.stroke, b.stroke);
    assert_eq!(a.device.placement, b.device.placement);
}
