//! A simulated scene recorded to .rrd and read back with Rerun's Rust decoder holds every logged
//! step of every per-step column, the mechanism at the frame rate, the walls, and the deforming
//! tissue of every window.

use std::collections::BTreeMap;
use std::path::Path;

use microlancet::cutting;
use microlancet::record::{entity_row_counts, paths, RecordTarget, Recorder, RecordingObserver, DEFAULT_EVERY_N_STEPS};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

fn rows(c: &BTreeMap<String, usize>, entity: &str) -> usize {
    c.get(&format!("/{entity}")).copied().unwrap_or(0)
}

#[test]
fn a_simulated_scene_round_trips_through_the_decoder() {
    let text: String = DEFAULT_SCENE_TOML
        .lines()
        .map(|l| {
            if l.starts_with("strokes =") {
                "strokes = 2".to_string()
            } else if l.starts_with("steps_per_stroke =") {
                "steps_per_stroke = 1000".to_string()
            } else if l.starts_with("frequency_Hz =") {
                // Half the stroke period, so the step stays at the scenes' 2.5 µs (inside the range the lancet was verified in).
                "frequency_Hz = 400.0".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let scene = Scene::from_toml_str(&text, Path::new("short.toml")).unwrap();
    let path = std::env::temp_dir().join(format!("microlancet-recsim-{}", std::process::id())).join("short.rrd");
    let mut rec = Recorder::open(&RecordTarget::File(path.clone()), &scene.name).unwrap();
    let mut samples = Vec::new();
    let summary = {
        let mut obs = RecordingObserver::new(&mut rec, None);
        cutting::simulate(&scene, &mut obs, &mut samples).unwrap()
    };
    assert_eq!(rec.finish().unwrap().as_deref(), Some(path.as_path()));
    let c = entity_row_counts(&path).unwrap();
    let steps = samples.len();
    assert_eq!(steps, 2000);
    for column in cutting::sample::recorded_columns() {
        let defined = samples.iter().filter(|s| (column.get)(s).is_some()).count();
        assert_eq!(rows(&c, column.path), defined, "{}: {c:?}", column.path);
    }
    assert_eq!(rows(&c, cutting::COLUMNS.iter().find(|c| c.name == "input_force_mN").unwrap().path), steps);
    let frames = steps.div_ceil(DEFAULT_EVERY_N_STEPS as usize);
    assert!(rows(&c, paths::LINKS) >= frames - 1 && rows(&c, paths::LINKS) <= frames + 1, "links {} vs {frames} frames", rows(&c, paths::LINKS));
    assert_eq!(rows(&c, paths::WALLS), 1);
    assert_eq!(rows(&c, paths::ANALYTIC_TIP_PATH), 1);
    let tissue = rows(&c, &format!("{}/d0", paths::TISSUE));
    assert!(tissue > 0, "the deforming tissue is recorded: {c:?}");
    let _ = summary;
    if let Ok(cli) = std::env::var("MICROLANCET_RERUN_CLI") {
        let out = std::process::Command::new(&cli).args(["rrd", "verify"]).arg(&path).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
}
