//! A simulated scene recorded to .rrd and read back with Rerun's Rust decoder holds every logged
//! step of every per-step column, the mechanism at the frame rate, the walls, and the deforming
//! tissue of every window; the lipid plaque of the default scene is cut in the first stroke, and the recorded removed area rises from 0 in that
//! stroke, never falls, and ends at the summary's total, which the per-stroke areas add up to.

use std::collections::BTreeMap;
use std::path::Path;

use crate::tool_support;
use microlancet::cutting;
use microlancet::record::{
    component_f64_rows, entity_row_counts, label_box_um, labelled_points, labels_overlap, paths, scalar_values, RecordTarget, Recorder, RecordingObserver, Rect,
    DEFAULT_EVERY_N_STEPS,
};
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

/// Forwards a run to a recording, and its first `until_s` of simulated time to a second one: a
/// recording that ends mid-stroke, where the viewer opens on a cut in progress.
struct Tee<'a, 'b> {
    all: RecordingObserver<'a>,
    early: RecordingObserver<'b>,
    until_s: f64,
    now_s: f64,
}

impl cutting::SimObserver for Tee<'_, '_> {
    fn start(&mut self, scene: &Scene, path: &[[f64; 2]]) -> Result<(), microlancet::sim::SimError> {
        self.all.start(scene, path)?;
        self.early.start(scene, path)
    }
    fn step(
        &mut self,
        s: &cutting::StepSample,
        j: &microlancet::kinematics::JointPoints,
        c: &[cutting::Contact],
        cl: Option<([f64; 2], [f64; 2])>,
    ) -> Result<(), microlancet::sim::SimError> {
        self.now_s = s.time_s;
        self.all.step(s, j, c, cl)?;
        if self.now_s <= self.until_s {
            self.early.step(s, j, c, cl)?;
        }
        Ok(())
    }
    fn wants_tissue_frame(&self) -> bool {
        self.all.wants_tissue_frame() || (self.now_s <= self.until_s && self.early.wants_tissue_frame())
    }
    fn tissue(&mut self, f: &cutting::TissueFrame<'_>) -> Result<(), microlancet::sim::SimError> {
        if self.all.wants_tissue_frame() {
            self.all.tissue(f)?;
        }
        if self.now_s <= self.until_s && self.early.wants_tissue_frame() {
            self.early.tissue(f)?;
        }
        Ok(())
    }
    fn debris(&mut self, t: f64, p: &[cutting::DebrisPiece]) -> Result<(), microlancet::sim::SimError> {
        self.all.debris(t, p)?;
        if t <= self.until_s {
            self.early.debris(t, p)?;
        }
        Ok(())
    }
}

/// One stroke of the default scene (1000 steps, the plaque at 2 µm) recorded to `dir/one.rrd`,
/// and its first 2.1 ms (a cut open) to `dir/mid.rrd`, with its summary.
fn one_recorded_stroke(dir: &Path, solver: &str) -> (std::path::PathBuf, cutting::SimulationSummary, Scene) {
    let mut edits = shortened(1, 1000);
    edits.push(coarse_mesh());
    edits.push(("cut_law =", format!("cut_law = \"fracture-energy\"\nsolver = \"{solver}\"")));
    let scene = Scene::from_toml_str(&edit_scene(DEFAULT_SCENE_TOML, &edits), Path::new("one.toml")).unwrap();
    let path = dir.join("one.rrd");
    let mut rec = Recorder::open(&RecordTarget::File(path.clone()), &scene.name).unwrap();
    let mut mid = Recorder::open(&RecordTarget::File(dir.join("mid.rrd")), &scene.name).unwrap();
    let mut samples = Vec::new();
    let summary = {
        let mut obs = Tee { all: RecordingObserver::new(&mut rec, None), early: RecordingObserver::new(&mut mid, None), until_s: 2.1e-3, now_s: 0.0 };
        cutting::simulate(&scene, &mut obs, &mut samples).unwrap()
    };
    rec.finish().unwrap();
    mid.finish().unwrap();
    (path, summary, scene)
}

/// The wall as drawn against the run's reported wall pressure: the recording's largest drawn
/// pressure is the summary's peak, and each drawing's largest is that step's series value.
fn the_drawn_wall_pressure_is_the_reported(path: &Path, summary: &cutting::SimulationSummary) {
    // The wall is drawn at every step that raised the pressure above what was drawn, so the
    // recording's largest pressure is the run's peak (the summary takes it from the solver's
    // step reports, the recording from the interface nodes of the mesh view).
    let drawn = component_f64_rows(path, paths::WALL_PRESSURE, paths::PRESSURE_KPA_COMPONENT, paths::SIM_TIME).unwrap();
    let peak = drawn.iter().flat_map(|(_, v)| v.iter().copied()).fold(0.0, f64::max);
    println!("wall pressure: {} rows drawn, peak {peak} kPa; summary {} kPa", drawn.len(), summary.wall_pressure_peak_kpa);
    assert!(summary.wall_pressure_peak_kpa > 0.0, "the stroke presses the media: {summary:?}");
    assert!((peak - summary.wall_pressure_peak_kpa).abs() <= 1e-12 * summary.wall_pressure_peak_kpa, "drawn {peak} kPa vs reported {} kPa", summary.wall_pressure_peak_kpa);
    // Each drawing's largest pressure is the step's reported one (the per-step series).
    let series = scalar_values(path, "plots/wall_pressure_kPa", paths::SIM_TIME).unwrap();
    for (t, v) in &drawn {
        let at: Vec<f64> = series.iter().filter(|s| s.0 == *t).map(|s| s.1).collect();
        let row_peak = v.iter().copied().fold(0.0, f64::max);
        assert!(at.iter().any(|s| (s - row_peak).abs() <= 1e-12 * s.max(1e-12)), "at {t} ns drawn {row_peak} kPa, reported {at:?}");
        // Bare wall is part of every drawing, at 0 kPa.
        assert!(v.contains(&0.0), "the bare wall is drawn at 0 kPa: {v:?}");
    }
}

#[test]
fn the_recorded_wall_pressure_is_the_runs_and_the_tissue_is_filled_by_its_stretch() {
    let dir = std::env::temp_dir().join(format!("microlancet-recfield-{}", std::process::id()));
    let (path, summary, scene) = one_recorded_stroke(&dir, "explicit");
    the_drawn_wall_pressure_is_the_reported(&path, &summary);
    let c = entity_row_counts(&path).unwrap();
    assert_eq!(rows(&c, paths::WALL_PRESSURE_BAR), 1, "{c:?}");
    let field = rows(&c, &format!("{}/d0", paths::TIP_REGION_FIELD));
    let tissue = rows(&c, &format!("{}/d0", paths::TISSUE));
    assert!(field > 0 && field == tissue, "the field is drawn with every tissue frame: {field} vs {tissue}");
    assert_eq!(rows(&c, paths::TIP_REGION_FIELD_BAR), 1, "{c:?}");
    assert_eq!(rows(&c, &format!("{}_labels", paths::TIP_REGION_FIELD_BAR)), 1, "the range's two labels, static: {c:?}");
    assert!(rows(&c, &format!("{}/d0", paths::TIP_REGION_CRACKS)) > 0, "the crack path is drawn: {c:?}");
    let removed = rows(&c, &format!("{}/d0", paths::TIP_REGION_REMOVED));
    assert!(removed > 0 && removed < tissue, "the removed pieces are drawn when one is added: {removed} of {tissue} tissue frames");
    println!("largest stretch of the window: {:?}", summary.windows.iter().map(|w| w.max_stretch).collect::<Vec<_>>());
    let wall_points: Vec<[f64; 2]> = scene.lumen.walls().iter().flat_map(|w| w.points_um.iter().map(|p| [p.x, p.y])).collect();
    labels_in_the_vessel_view_stand_apart(&path, Rect::around(&wall_points, 0.0).unwrap());
    println!("kept {} and mid.rrd beside it for the viewer", path.display());
}

/// At every frame, no two labels of the vessel view overlap as the layout sizes them (text
/// height from the walls' box): the joints', the links', the cable force's and the debris'.
fn labels_in_the_vessel_view_stand_apart(path: &Path, walls: Rect) {
    let h = 0.06 * walls.size_um()[0].min(walls.size_um()[1]);
    let read = |e: &str| labelled_points(path, e, paths::SIM_TIME).unwrap();
    let (joints, links, force, debris) = (read(paths::JOINTS), read(paths::LINK_LABELS), read(paths::ACTUATOR_LABEL), read(paths::DEBRIS_LABELS));
    assert!(!links.is_empty() && !force.is_empty(), "labels are recorded");
    let (mut frames, mut closest) = (0, f64::INFINITY);
    for (t, link_row) in &links {
        let mut labels: Vec<([f32; 2], String)> = link_row.clone();
        labels.extend(joints.iter().filter(|r| r.0 == *t).flat_map(|r| r.1.clone()));
        labels.extend(force.iter().filter(|r| r.0 == *t).flat_map(|r| r.1.clone()));
        labels.extend(debris.iter().filter(|r| r.0 <= *t).last().map(|r| r.1.clone()).unwrap_or_default());
        let boxes: Vec<(Rect, &str)> = labels.iter().map(|(p, s)| (label_box_um([f64::from(p[0]), f64::from(p[1])], s, h), s.as_str())).collect();
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert!(!labels_overlap(&a.0, &b.0), "at {t} ns `{}` {:?} overlaps `{}` {:?} (text height {h} µm)", a.1, a.0, b.1, b.0);
                // How far apart the closest pair is, in text heights, on either axis.
                let gap = (0..2).map(|k| (a.0.min_um[k] - b.0.max_um[k]).max(b.0.min_um[k] - a.0.max_um[k])).fold(f64::NEG_INFINITY, f64::max);
                closest = closest.min(gap / h);
            }
        }
        frames += 1;
    }
    println!("labels apart at {frames} frames; the closest pair {closest:.3} text heights apart ({h} µm text)");
}

#[test]
fn the_quasi_static_solvers_wall_pressure_is_drawn_as_reported() {
    // The same through the other solver behind the TissueSolver seam: its profile is the
    // equilibrium's interface traction, recomputed for the mesh view.
    let dir = std::env::temp_dir().join(format!("microlancet-recfield-qs-{}", std::process::id()));
    let (path, summary, _) = one_recorded_stroke(&dir, "quasi-static");
    the_drawn_wall_pressure_is_the_reported(&path, &summary);
}
