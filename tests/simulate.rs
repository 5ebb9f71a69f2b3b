//! Cutting strokes of the deformable plaque: the default scene cuts its lipid plaque with the
//! actuator force in loaded equilibrium by virtual work, every stroke's tissue ledger closes on the
//! cut and its device ledger on the gross cable work (the clear vessel's with no tissue at all),
//! the fibrous-cap scene does not cut and says where the verdict flips, the run is
//! deterministic, bad scenes write nothing, and the CLI JSON carries the documented keys.

use std::path::Path;
#[cfg(feature = "cli")]
use std::process::Command;
use std::sync::OnceLock;

use microlancet::cutting::{self, NoObserver, SimulationSummary, StepSample};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

use crate::scene_support;
use scene_support::{coarse_mesh, edit_scene, shortened, tissue_unbooked_nj};

/// The default scene shortened to `strokes` strokes of `steps` steps of the scenes' 2.5 µs (2000
/// steps keep the default 200 Hz), with `more` replacements.
fn short_default(strokes: u32, steps: u32, more: &[(&'static str, String)]) -> String {
    let mut edits = shortened(strokes, steps);
    edits.extend_from_slice(more);
    edit_scene(DEFAULT_SCENE_TOML, &edits)
}

fn scene_from(text: &str) -> Scene {
    Scene::from_toml_str(text, Path::new("test-scene.toml")).unwrap()
}

/// The bundled scenes (`scenes/`) whose first stroke a test reads.
const BUNDLED: [&str; 5] = ["default.toml", "fibrous-cap.toml", "calcified-nodule.toml", "tight-concentric-stenosis.toml", "clear-vessel.toml"];

/// The bundled scene at `path` cut to one stroke, without its output keys.
fn one_stroke_of(path: &Path) -> Scene {
    let text = std::fs::read_to_string(path).unwrap();
    Scene::from_toml_str(&edit_scene(&text, &[("strokes =", "strokes = 1".into())]), path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The first stroke of bundled scene `file` (one of [`BUNDLED`]), simulated once for every test that
/// reads it (the nodule's 8000 steps take minutes).
fn bundled_stroke(file: &str) -> &'static (Scene, SimulationSummary) {
    static RUNS: [OnceLock<(Scene, SimulationSummary)>; 5] = [const { OnceLock::new() }; 5];
    let i = BUNDLED.iter().position(|f| *f == file).unwrap_or_else(|| panic!("{file} is not in BUNDLED"));
    RUNS[i].get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(file);
        let scene = one_stroke_of(&path);
        let s = cutting::simulate(&scene, &mut NoObserver, &mut Vec::new()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        (scene, s)
    })
}

/// Two default strokes of 2000 steps, simulated once for the tests that read them (about a third
/// of this file's run time each).
fn two_default_strokes() -> &'static (Scene, SimulationSummary, Vec<StepSample>) {
    static RUN: OnceLock<(Scene, SimulationSummary, Vec<StepSample>)> = OnceLock::new();
    RUN.get_or_init(|| {
        let scene = scene_from(&short_default(2, 2000, &[]));
        let mut samples = Vec::new();
        let s = cutting::simulate(&scene, &mut NoObserver, &mut samples).unwrap();
        (scene, s, samples)
    })
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn a_slow_stroke_cuts_lipid_and_stays_in_loaded_equilibrium() {
    let (scene, s, samples) = two_default_strokes();
    assert_eq!(samples.len(), 4000);
    assert!(s.verdict.cuts && s.removed_area_um2 > 0.0 && s.materials_cut == vec!["lipid".to_string()], "{:?} {}", s.verdict, s.removed_area_um2);
    // The actuator force equals the virtual-work force of springs plus every measured contact.
    // Measured RMS 5.4e-3 (the crack's resistance steps the tip load); leaving the 0.06 mN tip load
    // out of the virtual work would cost ≈ 0.06/ρ_k ≈ 0.2 mN of the 4.9 mN peak, 4e-2.
    assert!(s.equilibrium_residual_rel < 7e-3, "RMS residual {}", s.equilibrium_residual_rel);
    // Fracture energy is G_c × width × crack length: at least G_c·t per µm of a cut that removed
    // material, so it is positive whenever anything was removed.
    assert!(s.energy_audit.fracture_nj > 0.0);
    // At the deepest pull, U_R from the simulated hinge angles equals the closed-form U_R at that
    // Δu (eq. 4) to the accuracy of the scene's coarser step (2.5 µs, against verify's 0.5 µs).
    let deepest = samples.iter().min_by(|a, b| a.du_um.total_cmp(&b.du_um)).unwrap();
    let u_closed =
        microlancet::energy::prbm_energy_at(&scene.device.linkage, deepest.du_um, scene.device.linkage.design.hinges.k_mn_um_per_rad, microlancet::statics::HingeSet::Six).unwrap();
    assert!((deepest.hinge_energy_nj - u_closed).abs() < 5e-3 * u_closed, "{} vs {u_closed}", deepest.hinge_energy_nj);
    assert!(samples.iter().all(|p| p.input_force_mn.is_finite() && p.tip_force_mn.iter().all(|v| v.is_finite())));
}

/// What the device ledger leaves, nJ, recomputed from its terms: the cable's and the feed
/// spring's work minus the hinges, the mechanism's and the head's kinetic energy and damping, and
/// the work done on the tissue as the device feels it.
fn device_unbooked_nj(a: &cutting::EnergyAudit) -> f64 {
    a.actuator_work_nj + a.feed_spring_work_nj - (a.hinge_energy_change_nj + a.device_kinetic_change_nj + a.device_damping_nj + a.device_work_on_tissue_nj)
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn every_strokes_tissue_ledger_closes_on_the_cut_and_the_run_passes_its_energy_check() {
    // The tissue's books over the cut's own dissipation (fracture + friction, 2.52 and 1.57 nJ):
    // measured 5.5e-5 and 1.1e-5. The single ledger of before left 23 % of the cut unbooked: the
    // coupling lag (−0.46 and −0.27 nJ, beside the ledgers) and the device's step error.
    let (_, s, _) = two_default_strokes();
    for st in &s.per_stroke {
        let a = &st.energy_audit;
        let cut_nj = a.fracture_nj + a.friction_nj;
        assert!(cut_nj > 1.0, "stroke {} cut only {cut_nj} nJ", st.stroke);
        let rel = tissue_unbooked_nj(a).abs() / cut_nj;
        assert!(rel < 1e-3, "stroke {}: the tissue ledger leaves {} nJ of the cut's {cut_nj} nJ ({rel}): {a:?}", st.stroke, tissue_unbooked_nj(a));
        // The three parts of the single ledger's gap add up to it: device + tissue + lag.
        let gap = a.actuator_work_nj + a.feed_spring_work_nj
            - (a.hinge_energy_change_nj + a.tissue_elastic_change_nj + a.removed_elastic_nj + a.fracture_nj + a.friction_nj + a.damping_nj + a.kinetic_change_nj);
        assert!((gap - (device_unbooked_nj(a) + tissue_unbooked_nj(a) + a.coupling_lag_nj)).abs() < 1e-9, "stroke {}: {a:?}", st.stroke);
        // ... and that gap is what the README's gross ledger states: under 2 % of the gross cable
        // work (measured 1.29 % and 0.99 %), which it could be with no cut at all.
        assert!(gap.abs() < 0.02 * a.actuator_gross_work_nj, "stroke {}: gross ledger {gap} nJ of {} nJ", st.stroke, a.actuator_gross_work_nj);
        // The lag is energy the explicit coupling makes, 17-18 % of the cut here: the device feels
        // less work than the tissue receives.
        assert!(a.coupling_lag_nj < -0.05 * cut_nj && a.coupling_lag_nj > -0.5 * cut_nj, "stroke {}: lag {} nJ of the cut's {cut_nj} nJ", st.stroke, a.coupling_lag_nj);
    }
    assert!(s.checks.energy_audit_passed && s.checks.passed(), "{:?}", s.checks);
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn every_strokes_device_ledger_closes_to_0_6_percent_of_the_gross_cable_work() {
    // The device's residual is the Rapier step's own error (see the clear vessel below): measured
    // −0.103 and −0.136 nJ of ≈ 40 nJ gross cable work (0.26 %, 0.34 %). The bound, 0.6 %, is
    // inside the lag's 1.1 % (0.46 nJ) and the head's 0.6 % (0.25 nJ of feed spring work), either
    // of which a ledger that lost a term would leave here.
    let (_, s, _) = two_default_strokes();
    for st in &s.per_stroke {
        let a = &st.energy_audit;
        let rel = device_unbooked_nj(a).abs() / a.actuator_gross_work_nj;
        assert!(rel < 6e-3, "stroke {}: {rel} of the gross cable work {} nJ: {a:?}", st.stroke, a.actuator_gross_work_nj);
    }
}

#[test]
#[ignore = "open (issue 22): on the explicit solver the device ledger leaves 4.1 % and 8.6 % of the cut's dissipation (−0.103 and −0.136 nJ of 2.52 and 1.57 nJ, the Rapier step's own error, present without tissue); `cargo test -- --ignored open_`"]
fn open_the_device_ledger_closes_to_2_percent_of_the_cuts_dissipation() {
    let (_, s, _) = two_default_strokes();
    for st in &s.per_stroke {
        let a = &st.energy_audit;
        let cut_nj = a.fracture_nj + a.friction_nj;
        let rel = device_unbooked_nj(a).abs() / cut_nj;
        assert!(rel < 0.02, "stroke {}: {} nJ unbooked of the cut's {cut_nj} nJ ({rel})", st.stroke, device_unbooked_nj(a));
    }
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn in_the_clear_vessel_the_cable_work_is_the_hinges_and_the_damping() {
    // No tissue: nothing is done on it, and over one whole stroke (back to Δu = 0) the hinges
    // return what they stored, so the cable's net work is the damping. Measured: cable −0.164 nJ,
    // Δ U_R 3e-9 nJ, damping 0.056 nJ, residual −0.220 nJ of 48.98 nJ gross (0.45 %); −0.19 nJ
    // without the medium's damping and −0.14 nJ at 4000 steps: the mechanism step's own error.
    let (_, s) = bundled_stroke("clear-vessel.toml");
    let a = &s.per_stroke[0].energy_audit;
    assert!(a.device_work_on_tissue_nj == 0.0 && a.tool_work_on_tissue_nj == 0.0 && a.coupling_lag_nj == 0.0, "{a:?}");
    assert!(a.hinge_energy_change_nj.abs() < 1e-6 * a.actuator_gross_work_nj, "{a:?}");
    assert!(a.device_damping_nj > 0.0 && a.actuator_gross_work_nj > 40.0, "{a:?}");
    let rel = device_unbooked_nj(a).abs() / a.actuator_gross_work_nj;
    assert!(rel < 6e-3, "{rel} of the gross cable work: {a:?}");
    // Nothing is cut, so the residuals are over the gross flow (the floor), and the check passes.
    assert!(a.residual_scale_nj >= a.actuator_gross_work_nj && s.checks.energy_audit_passed, "{a:?}");
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn the_fibrous_cap_is_not_cut_and_the_verdict_says_where_it_flips() {
    let (_, s) = bundled_stroke("fibrous-cap.toml");
    // The cable cannot push G_c·t (8.7 mN) along the tip's path: where the edge stretches the cap to
    // its limit the grip slips, and nothing is cut.
    assert!(!s.verdict.cuts && s.removed_area_um2 == 0.0, "{} µm²: {:?}", s.removed_area_um2, s.verdict);
    assert!(s.force_margin.materials[0].margin < 1.0 && s.verdict.reason.contains("flips at G_c"), "{}", s.verdict.reason);
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn the_fibrous_cap_is_cut_when_the_cable_may_pull_past_the_flip_force() {
    // The verdict's flip is an energy balance at Δu = 0; the simulation is the other route. With the
    // cable's limit 1.3× the flip force (and nothing else changed) the tip must cut the cap, which
    // it cannot at the scene's 5.4 mN (the test above). At h = 2 µm: a verdict, not an area.
    let (_, s0) = bundled_stroke("fibrous-cap.toml");
    let flip_mn = s0.force_margin.materials[0].flip_force_limit_mn;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fibrous-cap.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let edits = [("strokes =", "strokes = 1".to_string()), coarse_mesh(), ("force_limit_mN =", format!("force_limit_mN = {:.3}", 1.3 * flip_mn))];
    let scene = Scene::from_toml_str(&edit_scene(&text, &edits), &path).unwrap_or_else(|e| panic!("{e}"));
    let s = cutting::simulate(&scene, &mut NoObserver, &mut Vec::new()).unwrap();
    assert!(s.removed_area_um2 > 0.0, "a {:.1} mN cable (flip at {flip_mn:.1} mN) removed nothing: {:?}", 1.3 * flip_mn, s.verdict);
}

#[test]
fn the_same_scene_gives_the_same_result() {
    let scene = scene_from(&short_default(1, 600, &[coarse_mesh()]));
    let run = || {
        let mut samples = Vec::new();
        let s = cutting::simulate(&scene, &mut NoObserver, &mut samples).unwrap();
        (serde_json::to_string(&s).unwrap(), cutting::samples_csv(&samples))
    };
    assert_eq!(run(), run());
}

#[test]
#[cfg(feature = "cli")] // runs the binary
fn a_device_inside_the_plaque_is_refused_and_nothing_is_written() {
    let dir = std::env::temp_dir().join(format!("microlancet-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rec = dir.join("bad.rrd");
    let csv = dir.join("bad.csv");
    let text = short_default(1, 100, &[("offset_x_um =", "offset_x_um = 470.0".into())]);
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_microlancet")).args(["simulate"]).arg(&path).arg("--record").arg(&rec).arg("--csv").arg(&csv).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("overlaps the plaque") && err.contains("device.offset_x_um"), "{err}");
    assert!(!rec.exists() && !rec.with_extension("rrd.tmp").exists() && !csv.exists());
}

#[test]
#[cfg(feature = "cli")] // runs the binary
fn cli_json_has_the_documented_keys() {
    let dir = std::env::temp_dir().join(format!("microlancet-simjson-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("short.toml");
    std::fs::write(&path, short_default(1, 400, &[coarse_mesh()])).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_microlancet")).args(["simulate", "--no-record", "--format", "json"]).arg(&path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys = [
        "strokes",
        "removed_area_um2",
        "removed_volume_um3",
        "depth_of_cut_um",
        "removal_rate_mm3_per_min",
        "debris",
        "wall_pressure_peak_kPa",
        "energy_audit_residual_rel",
        "mesh_um",
        "verdict",
        "peak_tip_force_mN",
        "peak_input_force_mN",
        "min_wall_clearance_um",
        "equilibrium_residual_rel",
    ];
    for key in keys {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["count", "count_over_10um", "diameters_um"] {
        assert!(v["debris"].get(key).is_some(), "missing debris.{key}");
    }
    // An undefined value is an absent key, never null.
    assert!(v.get("recording").is_none(), "--no-record writes no recording");
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn every_bundled_scene_steps_headless() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let Some(file) = path.file_name().map(|f| f.to_string_lossy().into_owned()) else { continue };
        if path.extension().is_none_or(|e| e != "toml") || file == "paper-design.toml" || file.contains("study") {
            continue;
        }
        assert!(BUNDLED.contains(&file.as_str()), "a new bundled scene {file}: add it to BUNDLED");
        if file == "calcified-nodule.toml" {
            // Its own test, which runs beside this one.
            n += 1;
            continue;
        }
        // The default scene's strokes are the two the other tests read.
        let s = if file == "default.toml" { &two_default_strokes().1 } else { &bundled_stroke(&file).1 };
        assert!(s.steps > 0 && s.min_wall_clearance_um.is_finite(), "{file}");
        n += 1;
    }
    assert_eq!(n, BUNDLED.len(), "expected the bundled scenes {BUNDLED:?}");
}

/// The calcified nodule at the 8000 steps per stroke its stiff contact needs on the explicit
/// solver: the fast tier's longest test by far (152 s of the tier's 254 s), so it is on demand.
#[test]
#[ignore = "verification tier (8000 steps per stroke, about 2.5 min): cargo test -- --ignored a_calcified_nodule"]
fn a_calcified_nodule_is_pressed_and_slid_on_without_a_cut() {
    // Its header: the cable cannot push G_c·t of calcified plaque (100 J/m²) through the linkage, so
    // the tip presses and slides on the nodule; at 8000 steps per stroke its stiff contact is stable
    // (at 2000 it diverged at 325 µs, see the scene's header).
    let (_, s) = bundled_stroke("calcified-nodule.toml");
    assert!(!s.verdict.cuts && s.removed_area_um2 == 0.0, "{} µm²: {:?}", s.removed_area_um2, s.verdict);
    assert!(s.peak_tip_force_mn > 0.0 && s.peak_tip_force_mn.is_finite(), "the tip presses on the nodule: {} mN", s.peak_tip_force_mn);
    assert!(s.min_wall_clearance_um.is_finite());
}

#[test]
#[cfg(feature = "cli")] // runs the binary
fn clearance_json_reports_the_binding_run_consistently() {
    let dir = std::env::temp_dir().join(format!("microlancet-clrjson-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("short.toml");
    std::fs::write(&path, short_default(1, 400, &[coarse_mesh()])).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_microlancet")).args(["clearance", "--dynamic", "--format", "json"]).arg(&path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (a, d) = (&v["analytic"], &v["dynamic"]);
    let binding = if d["min_margin_um"].as_f64().unwrap() < a["min_margin_um"].as_f64().unwrap() { d } else { a };
    // `where`, `du_um` and the margin at top level all come from the same run.
    for key in ["min_margin_um", "where", "du_um", "method"] {
        assert_eq!(v[key], binding[key], "{key}");
    }
    assert_eq!(v["passed"].as_bool(), Some(a["passed"].as_bool().unwrap() && d["passed"].as_bool().unwrap()));
}

/// The tight-concentric-stenosis scene's claim, that link 2's clearance to the opposite wall binds
/// and not the tip at the plaque: link 2's capsule from the closed-form pose against the analytic
/// sweep, and the dynamic stroke's binding part against both.
#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn the_tight_stenosis_binds_on_link_2_as_its_header_says() {
    let (scene, s) = bundled_stroke("tight-concentric-stenosis.toml");
    let linkage = &scene.device.linkage;
    // Walls at x = ±400 µm, a 110 µm stenosis: free lumen x ∈ [−290, 290] µm. The seed frame is the vessel frame (offset 0, no rotation).
    let (wall_um, free_um, tip_r_um, link_r_um) = (400.0, 400.0 - 110.0, 2.0, 10.0);
    let (p0, p1) = (linkage.pose(0.0).unwrap(), linkage.pose(-10.0).unwrap());
    let tip_gap_um = free_um - p0.n.x - tip_r_um;
    assert!(tip_gap_um > 0.0, "the tip starts clear of the plaque: {tip_gap_um} µm");
    // Link 2 is a capsule of radius 10 µm from M0 to M: its gap to the left wall at full pull.
    let link2_gap_um = p1.m0.x.min(p1.m.x) - link_r_um + wall_um;

    let analytic = microlancet::clearance::analytic_sweep(&scene, linkage, 201).unwrap();
    println!("link 2 gap {link2_gap_um:.3} µm; analytic: {} {:.3} µm at Δu {:.3} µm", analytic.location, analytic.min_margin_um, analytic.du_um);
    assert_eq!(analytic.location, "link 2 (M0-M)", "{analytic:?}");
    assert!((analytic.min_margin_um - link2_gap_um).abs() < 1e-6, "analytic {} µm vs capsule {link2_gap_um} µm", analytic.min_margin_um);
    assert!((analytic.du_um + 10.0).abs() < 1e-9, "the gap is smallest at full pull: {}", analytic.du_um);

    println!("dynamic: {} {:.3} µm at Δu {:.3} µm", s.clearance.location, s.clearance.min_margin_um, s.clearance.du_um);
    assert_eq!(s.clearance.location, "link 2 (M0-M)", "the binding part of the stroke is link 2, not the tip at the plaque: {:?}", s.clearance);
    assert!((s.clearance.min_margin_um - link2_gap_um).abs() < 1.0, "dynamic margin {} µm vs the closed form's {link2_gap_um} µm", s.clearance.min_margin_um);
    assert!(s.clearance.passed && s.checks.clearance_passed);
}
