//! A simulated scene recorded to .rrd and read back with Rerun's Rust decoder holds every logged
//! step of every per-step column, the mechanism at the frame rate, the walls, and the deforming
//! tissue of every window; the lipid plaque of the default scene is cut in the first stroke, and the recorded removed area rises from 0 in that
//! stroke, never falls, and ends at the summary's total, which the per-stroke areas add up to.

use std::collections::BTreeMap;
use std::path::Path;

use crate::tool_support;
use microlancet::cutting;
use microlancet::record::{entity_row_counts, paths, scalar_values, RecordTarget, Recorder, RecordingObserver, DEFAULT_EVERY_N_STEPS};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

use crate::scene_support;
use scene_support::{coarse_mesh, edit_scene, shortened};

fn rows(c: &BTreeMap<String, usize>, entity: &str) -> usize {
    c.get(&format!("/{entity}")).copied().unwrap_or(0)
}

/// The removed-area series decoded from the recording against the summary's removal, stroke by stroke.
fn removal_shows_in_the_recording(path: &Path, summary: &cutting::SimulationSummary, stroke_period_s: f64) {
    let removed = scalar_values(path, paths::REMOVED_AREA_UM2, paths::SIM_TIME).unwrap();
    assert!(summary.removed_area_um2 > 0.0, "the default scene's lipid is cut: {summary:?}");
    assert!(summary.per_stroke[0].removed_area_um2 > 0.0, "the first stroke cuts: {:?}", summary.per_stroke[0]);
    let per_stroke: f64 = summary.per_stroke.iter().map(|p| p.removed_area_um2).sum();
    assert!((per_stroke - summary.removed_area_um2).abs() < 1e-9 * summary.removed_area_um2, "strokes {per_stroke} µm² vs total {} µm²", summary.removed_area_um2);
    assert_eq!(removed.first().map(|r| r.1), Some(0.0), "nothing is removed before the tip moves");
    assert!(removed.windows(2).all(|w| w[1].1 >= w[0].1), "the removed area never falls");
    assert_eq!(removed.last().map(|r| r.1), Some(summary.removed_area_um2), "the last recorded area is the summary's");
    let first_cut_s = removed.iter().find(|r| r.1 > 0.0).map(|r| r.0 as f64 * 1e-9).unwrap();
    assert!(first_cut_s < stroke_period_s, "first removal at {first_cut_s} s, after the first stroke ({stroke_period_s} s)");
    let end_of_first = removed.iter().filter(|r| (r.0 as f64) * 1e-9 <= stroke_period_s).map(|r| r.1).fold(0.0, f64::max);
    assert!(
        (end_of_first - summary.per_stroke[0].removed_area_um2).abs() < 1e-6 * summary.removed_area_um2,
        "recorded {end_of_first} µm² at the end of stroke 0 vs {:?}",
        summary.per_stroke[0]
    );
    println!("removed: {} µm² in total, {} µm² in stroke 0, first removal at {:.1} µs", summary.removed_area_um2, summary.per_stroke[0].removed_area_um2, first_cut_s * 1e6);
}

#[test]
fn a_simulated_scene_round_trips_through_the_decoder() {
    // Two strokes of 1000 steps (400 Hz, the step stays at the scenes' 2.5 µs), the plaque at
    // 2 µm: what reaches the recording does not depend on the resolution.
    let mut edits = shortened(2, 1000);
    edits.push(coarse_mesh());
    let text = edit_scene(DEFAULT_SCENE_TOML, &edits);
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
    removal_shows_in_the_recording(&path, &summary, scene.stroke.period_s());
    if let Some(cli) = tool_support::rerun_cli("`rerun rrd verify` of a simulated recording") {
        let out = std::process::Command::new(&cli).args(["rrd", "verify"]).arg(&path).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
}
