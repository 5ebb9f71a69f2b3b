//! A scene built in code is the scene its file describes, and is refused with the loader's own
//! messages: the builder adds no validation of its own and skips none.

use std::path::Path;

use microlancet::scene::{MaterialPreset, Scene, SceneBuilder, WallSide, Waveform};

const DEFAULT_PROFILE_UM: [[f64; 2]; 4] = [[1500.0, 0.0], [1600.0, 200.0], [1950.0, 200.0], [2050.0, 0.0]];

/// `scenes/default.toml`, written with the builder.
fn default_in_code() -> SceneBuilder {
    SceneBuilder::new("default")
        .straight_lumen([0.0, -1000.0], 3000.0, 1900.0)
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
