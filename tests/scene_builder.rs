//! A scene built in code is the scene its file describes, and is refused with the loader's own
//! messages: the builder adds no validation of its own and skips none.

use std::path::Path;

use microlancet::scene::{MaterialPreset, Scene, SceneBuilder, WallSide, Waveform};

const DEFAULT_PROFILE_UM: [[f64; 2]; 4] = [[1500.0, 0.0], [1600.0, 200.0], [1950.0, 200.0], [2050.0, 0.0]];

/// `scenes/default.toml`, written with the builder.
fn default_in_code() -> SceneBuilder {
    SceneBuilder::new("default")
        .straight_lumen([0.0, -1000.0], 3000.0, 1900.0)
        .pulsation(80.0, 120.0, 60.0)
        .cutting(1.0, microlancet::scene::CutLawKind::FractureEnergy)
        .eccentric_deposit(WallSide::Right, &DEFAULT_PROFILE_UM, MaterialPreset::Lipid)
        .wall_layer(200.0, MaterialPreset::Media)
        .device(462.3, 0.0, 20.0, 2.0)
        .rotation_deg(0.0)
        .stroke(Waveform::Sine, 15.0, 200.0, 5)
        .force_limit_mn(5.4)
        .apposition(0.1, 20.0, 1.0)
        .steps(2000, 8)
        .medium_damping_per_s(20000.0)
        .min_margin_um(20.0)
}

fn file_scene() -> Scene {
    Scene::from_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml")).expect("bundled default scene")
}

#[test]
fn the_default_scene_built_in_code_equals_the_bundled_file() {
    let from_file = file_scene();
    let mut built = default_in_code().build().expect("valid in code");
    // Only what the file adds beside the physics: its description, source and output paths.
    built.description = from_file.description.clone();
    built.source = from_file.source.clone();
    built.outputs = from_file.outputs.clone();
    assert_eq!(format!("{built:?}"), format!("{from_file:?}"));
}

#[test]
fn a_bad_field_is_refused_with_the_loaders_message_for_its_key() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/default.toml")).expect("reads");
    let cases: [(SceneBuilder, &str, &str); 4] = [
        (default_in_code().straight_lumen([0.0, -1000.0], 3000.0, -1900.0), "diameter_um = 1900.0", "diameter_um = -1900.0"),
        (default_in_code().apposition(-0.1, 20.0, 1.0), "preload_mN = 0.1", "preload_mN = -0.1"),
        (default_in_code().stroke(Waveform::Sine, 15.0, 200.0, 0), "strokes = 5", "strokes = 0"),
        (default_in_code().wall_layer(-5.0, MaterialPreset::Media), "media_thickness_um = 200.0", "media_thickness_um = -5.0"),
    ];
    for (builder, from, to) in cases {
        let built = builder.build().expect_err("refused in code").to_string();
        let bad_text = text.replacen(from, to, 1);
        assert_ne!(bad_text, text, "{from} is in the default scene");
        let filed = Scene::from_toml_str(&bad_text, Path::new("default.toml")).expect_err("refused in the file").to_string();
        // Same key, problem and hint; the file's message adds its line.
        let tail = |m: &str| m.split_once(": ").map(|(_, rest)| rest.to_string()).unwrap_or_default();
        assert_eq!(tail(&built), tail(&filed), "\nbuilt: {built}\nfiled: {filed}");
        assert!(built.starts_with(SceneBuilder::SOURCE), "{built}");
    }
}

#[test]
fn a_builder_without_lumen_device_or_stroke_is_refused() {
    let err = SceneBuilder::new("empty").build().expect_err("nothing given").to_string();
    assert!(err.contains("lumen.shape"), "{err}");
}

/// The default scene with its deposit moved upstream (s = 100-250 µm), so that the tip faces
/// bare wall, and `more` edits.
fn bare_wall_scene(more: &[(&str, String)]) -> Result<Scene, String> {
    let mut edits = vec![("profile_um =", "profile_um = [[100.0, 0.0], [150.0, 50.0], [200.0, 50.0], [250.0, 0.0]]".to_string())];
    edits.extend(more.iter().map(|(k, v)| (*k, v.clone())));
    let text = crate::scene_support::edit_scene(microlancet::scene::DEFAULT_SCENE_TOML, &edits);
    Scene::from_toml_str(&text, Path::new("bare-wall.toml")).map_err(|e| e.to_string())
}

#[test]
fn a_preload_is_judged_on_the_wall_the_tip_reaches_not_on_one_beyond_the_slack_spring() {
    // Tapered 1763.88 → 1463.88 µm: at the tip's y = 800 µm (s = 1800, 60 % along) the wall is at
    // x = 791.94 µm, 42 µm beyond the tip's surface (747.94 + 2 µm). The 0.1 mN preload on the
    // 20 N/m spring is slack 5 µm on, and the shaft advances 4 µm before the last stroke: the tip
    // never gets there. Refused before for 816 kPa of Hertz pressure on that wall.
    let taper = [("shape =", "shape = \"tapered\"".to_string()), ("diameter_um =", "diameter_start_um = 1763.88\ndiameter_end_um = 1463.88".to_string())];
    bare_wall_scene(&taper).expect("the tip cannot reach the wall 42 µm away");
    // Where the tip does reach bare wall it is judged with what the spring still pushes there.
    // Moved 188 µm right (its joint A0 then clears the wall by 2.4 µm) the tip's surface is 12 µm
    // from it; a 5 N/m spring, slack 20 µm on, arrives with P − k (12 − 4 µm of shaft advance) =
    // 0.06 mN: 2-D Hertz, p0 = √(P' E* / (π R)) with P' = 0.06 mN / 30 µm and the media's
    // E* = 1 MPa / (1 − 0.45²), is 632 kPa against its 450 kPa strength.
    let force_mn = 0.1 - 5e-3 * (12.0 - 4.0);
    let e_star_mpa = 1.0 / (1.0 - 0.45_f64 * 0.45);
    let p0_kpa = 1e3 * (1e3 * force_mn / 30.0 * e_star_mpa / (std::f64::consts::PI * 2.0)).sqrt();
    assert!((p0_kpa - 632.0).abs() < 1.0, "{p0_kpa}");
    let near = [("offset_x_um =", format!("offset_x_um = {}", 950.0 - 12.0 - 2.0 - 285.64)), ("apposition_stiffness_N_per_m =", "apposition_stiffness_N_per_m = 5.0".to_string())];
    let msg = bare_wall_scene(&near).expect_err("the tip reaches the bare wall 12 µm away");
    assert!(msg.contains("key `feed.preload_mN`") && msg.contains("bare wall 12.00 µm away") && msg.contains("0.0600 mN"), "{msg}");
    assert!(msg.contains(&format!("{p0_kpa:.0} kPa")), "{p0_kpa}: {msg}");
    // p0 ∝ √F: the spring may arrive with 0.06 (450/632)² mN, the preload 0.04 mN more.
    // (The tip's x, 285.64 µm, is the scene's 5-digit figure: the hint is compared to 1e-4 mN.)
    let fits = force_mn * (450.0 / p0_kpa).powi(2) + (0.1 - force_mn);
    let hint: f64 = msg.split("preload_mN ≤ ").nth(1).and_then(|r| r.split(' ').next()).and_then(|n| n.parse().ok()).unwrap_or_else(|| panic!("{msg}"));
    assert!((hint - fits).abs() < 1.5e-4, "{fits}: {msg}");
}
