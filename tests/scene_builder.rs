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
fn a_preload_is_judged_at_run_time_on_what_the_device_meets_not_at_load() {
    // Tapered 1763.88 → 1463.88 µm: at the tip's y = 800 µm (s = 1800, 60 % along) the wall is at
    // x = 791.94 µm, 42 µm beyond the tip's surface (747.94 + 2 µm). The 0.1 mN preload on the
    // 20 N/m spring is slack 5 µm on, and the shaft advances 4 µm before the last stroke: the tip
    // never gets there. Refused before for 816 kPa of Hertz pressure on that wall.
    let taper = [("shape =", "shape = \"tapered\"".to_string()), ("diameter_um =", "diameter_start_um = 1763.88\ndiameter_end_um = 1463.88".to_string())];
    bare_wall_scene(&taper).expect("the tip cannot reach the wall 42 µm away");
    // Moved 188 µm right, the tip's surface is 12 µm from the bare wall and joint A0 2.4 µm; a
    // 5 N/m spring is slack 20 µm on. The loader once refused this for the tip's 2-D Hertz
    // pressure (632 kPa for the 0.06 mN the spring keeps at 12 µm); it now leaves the wall to the
    // run, which finds what the device really meets: link 6 reaches the wall first and holds the
    // head off, the tip never touches it, and the run fails naming link 6 and where.
    let near = [
        ("offset_x_um =", format!("offset_x_um = {}", 950.0 - 12.0 - 2.0 - 285.64)),
        ("apposition_stiffness_N_per_m =", "apposition_stiffness_N_per_m = 5.0".to_string()),
        ("strokes =", "strokes = 1".to_string()),
        ("mesh_um =", "mesh_um = 2.0".to_string()),
    ];
    let scene = bare_wall_scene(&near).unwrap_or_else(|e| panic!("accepted at load: {e}"));
    let s = microlancet::cutting::simulate(&scene, &mut microlancet::cutting::NoObserver, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"));
    let parts: Vec<&str> = s.wall_contacts.iter().map(|c| c.part.name()).collect();
    assert_eq!(parts, ["link 6 (A-A0)"], "{:?}", s.wall_contacts);
    let c = &s.wall_contacts[0];
    // Joint A0 sits at the seed frame's origin, y = 0 in the vessel frame: s = 1000 µm.
    assert!((c.station_um - 1000.0).abs() < 20.0 && !c.entered_media, "{c:?}");
    let failed = microlancet::cutting::wall_contacts::wall_contact_failures(&s.wall_contacts, s.wall_strength_kpa, s.wall_injury_stretch);
    assert_eq!(failed.is_empty(), s.checks.wall_pressure_passed && s.checks.wall_stretch_passed, "{failed:?}");
    assert!(failed.iter().all(|f| f.contains("link 6") && f.contains("right wall at s = 10")), "{failed:?}");
}
