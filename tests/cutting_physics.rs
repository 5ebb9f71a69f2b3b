//! The cut is decided by the plaque, not by the grid or the solver: the default scene's removed
//! area and peak tip force converge as the plaque mesh is refined (h, h/2, h/4 with the surface
//! in place), they do not move when the stroke rate is halved, the force-controlled feed settles
//! where the contact holds the apposition spring, and no preload puts the device inside the
//! healthy wall.

use std::path::Path;
use std::sync::OnceLock;

use microlancet::cutting::{self, NoObserver, SimulationSummary, StepSample};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

use crate::scene_support;
use scene_support::edit_scene;

/// The default scene with lines replaced (`key =` prefix → whole new line) and no outputs.
fn edited(replacements: &[(&str, String)]) -> Scene {
    Scene::from_toml_str(&edit_scene(DEFAULT_SCENE_TOML, replacements), Path::new("physics.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn run(scene: &Scene) -> (SimulationSummary, Vec<StepSample>) {
    let mut samples = Vec::new();
    let s = cutting::simulate(scene, &mut NoObserver, &mut samples).unwrap_or_else(|e| panic!("{e}"));
    (s, samples)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

/// Plaque resolutions of the mesh studies, µm: the default scene's h = 1 µm with h/2 and h/4 (the
/// issue's study), and 2 µm above it (the coarse study CI runs).
const MESH_UM: [f64; 4] = [2.0, 1.0, 0.5, 0.25];

/// One default stroke at plaque resolution `MESH_UM[i]`, simulated once for every test that reads it.
fn one_stroke_at(i: usize) -> &'static SimulationSummary {
    static RUNS: [OnceLock<SimulationSummary>; 4] = [const { OnceLock::new() }; 4];
    RUNS[i].get_or_init(|| run(&edited(&[("strokes =", "strokes = 1".into()), ("mesh_um =", format!("mesh_um = {}", MESH_UM[i]))])).0)
}

/// One default stroke at h = 1, 0.5 and 0.25 µm (the plaque surface is in the same place at every h).
fn mesh_study() -> [&'static SimulationSummary; 3] {
    let fine = one_stroke_at(3);
    [one_stroke_at(1), one_stroke_at(2), fine]
}

// The first default cut, on the down-stroke, is a skim about 1.4 µm deep, under a ball tip of
// radius 2 µm: h = 2 and 1 µm do not resolve it (it removes 26.0 / 38.6 / 50.2 / 51.8 µm² at
// h = 2 / 1 / 0.5 / 0.25 µm), while the return stroke's 4 µm cut removes 80.5 / 80.6 / 79.8 /
// 77.1 µm². So the study that meets the 5 % criterion starts at the default h = 1 µm and needs
// h = 0.25 µm, one stroke of which takes about 7 min here (29 min on a loaded machine): the
// verification tier runs these studies, the fast tier the strokes at h = 2 and 1 µm.

#[test]
#[ignore = "verification tier (one stroke at h = 0.25 µm, about 7 min idle here, 29 min on a loaded machine): `cargo test -- --ignored under_5_percent`; measured 0.06126 / 0.06774 / 0.06845 mN at h = 1 / 0.5 / 0.25 µm"]
fn peak_tip_force_changes_under_5_percent_from_h2_to_h4() {
    // Measured 0.06126 / 0.06774 / 0.06845 mN (changes 10.6 % then 1.0 %).
    let force: Vec<f64> = mesh_study().iter().map(|s| s.peak_tip_force_mn).collect();
    assert!(rel(force[2], force[1]) < 0.05, "peak tip force h/2 → h/4: {force:?} mN");
}

#[test]
#[ignore = "verification tier (one stroke at h = 0.25 µm, about 7 min idle here, 29 min on a loaded machine): `cargo test -- --ignored under_5_percent`; measured 119.17 / 129.92 / 128.85 µm² at h = 1 / 0.5 / 0.25 µm"]
fn removed_area_changes_under_5_percent_from_h2_to_h4() {
    // Measured 119.17 / 129.92 / 128.85 µm² (changes 9.0 % then 0.8 %).
    let area: Vec<f64> = mesh_study().iter().map(|s| s.removed_area_um2).collect();
    assert!(rel(area[2], area[1]) < 0.05, "removed area h/2 → h/4: {area:?} µm²");
    mesh_study().iter().for_each(|s| ledgers_close(s));
    assert!(rel(area[2], area[1]) <= rel(area[1], area[0]), "removed area changes grow: {area:?} µm²");
}

#[test]
#[ignore = "verification tier (one stroke at h = 0.25 µm, about 7 min idle here, 29 min on a loaded machine): `cargo test -- --ignored under_5_percent`; measured 1.291 / 0.961 / 0.994 kPa at h = 1 / 0.5 / 0.25 µm"]
fn wall_pressure_changes_under_5_percent_from_h2_to_h4() {
    // The quasi-static wall pressure follows the normal load on the plaque, which converges with
    // the skim cut: measured 1.291 / 0.961 / 0.994 kPa (changes 25.6 % then 3.5 %).
    let wall: Vec<f64> = mesh_study().iter().map(|s| s.wall_pressure_peak_kpa).collect();
    assert!(rel(wall[2], wall[1]) < 0.05, "wall pressure h/2 → h/4: {wall:?} kPa");
    assert!(rel(wall[2], wall[1]) <= rel(wall[1], wall[0]), "wall pressure changes grow: {wall:?} kPa");
}

#[test]
#[ignore = "verification tier (one stroke at h = 0.5 µm, about 75 s idle here): `cargo test -- --ignored every_mesh_cuts`; measured 106.22 / 119.17 / 129.92 µm² at h = 2 / 1 / 0.5 µm"]
fn every_mesh_cuts_and_the_area_changes_shrink_from_2_to_0_5_um() {
    // The coarse study h = 2 / 1 / 0.5 µm, cheaper than the one above: measured 106.22 /
    // 119.17 / 129.92 µm² (changes 12.2 % then 9.0 %: the first cut resolves only below 1 µm).
    let runs = [one_stroke_at(2), one_stroke_at(0), one_stroke_at(1)];
    let (fine, coarse, mid) = (runs[0], runs[1], runs[2]);
    for s in runs {
        assert!(s.removed_area_um2 > 0.0, "mesh {} µm removed nothing", s.mesh_um);
    }
    let area = [coarse.removed_area_um2, mid.removed_area_um2, fine.removed_area_um2];
    assert!(rel(area[2], area[1]) < rel(area[1], area[0]), "removed area changes grow: {area:?} µm²");
    ledgers_close(fine);
}

/// Each stroke's two ledgers close, recomputed from their terms: the tissue's within 2 % of the
/// cut's dissipation (measured 5.5e-5 at h = 1 µm), the device's within 2 % of the gross cable
/// work (0.26 % at h = 1 µm; over the cut it leaves 4.1 %, the Rapier step's own error, see
/// `simulate::open_the_device_ledger_closes_to_2_percent_of_the_cuts_dissipation`).
fn ledgers_close(s: &SimulationSummary) {
    for st in &s.per_stroke {
        let a = &st.energy_audit;
        let tissue = scene_support::tissue_unbooked_nj(a);
        let device = a.actuator_work_nj + a.feed_spring_work_nj - (a.hinge_energy_change_nj + a.device_kinetic_change_nj + a.device_damping_nj + a.device_work_on_tissue_nj);
        let cut = a.fracture_nj + a.friction_nj;
        println!(
            "h = {} µm, stroke {}: tissue {:.2e} of the cut {cut:.4} nJ, device {:.2e} of the cut, {:.2e} of the gross, lag {:.4} of the cut",
            s.mesh_um,
            st.stroke,
            tissue.abs() / cut,
            device.abs() / cut,
            device.abs() / a.actuator_gross_work_nj,
            a.coupling_lag_nj / cut
        );
        assert!(tissue.abs() < 0.02 * cut, "h = {} µm, stroke {}: the tissue ledger leaves {tissue} nJ of the cut's {cut} nJ", s.mesh_um, st.stroke);
        assert!(device.abs() < 0.02 * a.actuator_gross_work_nj, "h = {} µm, stroke {}: the device ledger leaves {device} nJ", s.mesh_um, st.stroke);
    }
}

#[test]
#[ignore = "verification tier (three default strokes at h = 2 µm, 2000 / 4000 / 8000 steps, 15 s here): `cargo test -- --ignored coupling_lag`; measured 26.9 / 6.6 / 2.0 % of the cut"]
fn the_coupling_lag_falls_at_least_as_one_over_the_steps_per_stroke() {
    // The explicit coupling: the tissue is stepped against the device's motion of step n and its
    // load reaches the mechanism in step n + 1, so the device feels Σ F_{n−1}·Δx_n where the
    // tissue received Σ F_n·Δx_n; with ΔF and Δx each of order dt the gap is of order 1/steps
    // (measured faster: 26.9 / 6.6 / 2.0 % of the cut here, ratios 0.25 and 0.30; 18.3 / 5.5 / 1.9 %
    // at h = 1 µm). The bound 0.6 sits above 1/steps' 0.5 and below the 1.0 of a lag that does not fall.
    let lag: Vec<f64> = [2000, 4000, 8000]
        .iter()
        .map(|steps| {
            let (s, _) = run(&edited(&[("strokes =", "strokes = 1".into()), ("mesh_um =", "mesh_um = 2.0".into()), ("steps_per_stroke =", format!("steps_per_stroke = {steps}"))]));
            ledgers_close(&s);
            let a = &s.per_stroke[0].energy_audit;
            a.coupling_lag_nj / (a.fracture_nj + a.friction_nj)
        })
        .collect();
    println!("coupling lag over the cut at 2000 / 4000 / 8000 steps: {lag:?}");
    assert!(lag[1].abs() < 0.6 * lag[0].abs() && lag[2].abs() < 0.6 * lag[1].abs(), "{lag:?}");
}

/// One default stroke at 200 Hz and one at 100 Hz with twice the steps.
fn fast_and_slow_strokes() -> (&'static SimulationSummary, &'static SimulationSummary) {
    // Quasi-static: the mechanism's first mode is at 30 kHz and the scaled tissue waves cross the
    // window in microseconds, so 100 strokes/s with twice the steps must cut the same.
    static SLOW: OnceLock<SimulationSummary> = OnceLock::new();
    let slow = SLOW.get_or_init(|| {
        run(&edited(&[("strokes =", "strokes = 1".into()), ("frequency_Hz =", "frequency_Hz = 100.0".into()), ("steps_per_stroke =", "steps_per_stroke = 4000".into())])).0
    });
    (one_stroke_at(1), slow)
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn halving_the_stroke_rate_does_not_change_the_removed_area() {
    // Measured 119.56 µm² at 100 Hz against 119.17 µm² at 200 Hz (0.3 %, h = 1 µm); 135.61 against 135.40 µm² before the
    // one-crack rule, and 0.19 against 41.24 µm² while one step of reversed edge motion ended a cut.
    let (fast, slow) = fast_and_slow_strokes();
    assert!(fast.removed_area_um2 > 0.0);
    assert!(rel(slow.removed_area_um2, fast.removed_area_um2) < 0.02, "{} vs {} µm²", slow.removed_area_um2, fast.removed_area_um2);
    // Both strokes' ledgers close (the gross ledger of the 100 Hz stroke leaves 4.3 %: its lag).
    ledgers_close(fast);
    ledgers_close(slow);
    // The README's account of that 4.3 %: the gross gap is the two ledgers' residuals plus the lag
    // (three separately accumulated sums), and the lag is nearly all of it (−2.47 nJ, 96 % of the
    // cut) because the 100 Hz stroke's cut load changes more per step than the 200 Hz one's.
    let a = &slow.per_stroke[0].energy_audit;
    let cut = a.fracture_nj + a.friction_nj;
    println!("100 Hz: gross {:.4}, lag {:.3} nJ = {:.3} of the cut {cut:.3} nJ", a.gross_residual_rel, a.coupling_lag_nj, a.coupling_lag_nj / cut);
    assert!((0.038..0.048).contains(&a.gross_residual_rel), "gross ledger {} (README 4.3 %)", a.gross_residual_rel);
    assert!((-1.0..-0.9).contains(&(a.coupling_lag_nj / cut)), "lag {} nJ of the cut {cut} nJ (README −2.47 nJ, 96 %)", a.coupling_lag_nj);
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn halving_the_stroke_rate_does_not_change_the_peak_tip_force() {
    // Measured 0.06247 mN at 100 Hz against 0.06126 mN at 200 Hz (+1.98 %, h = 1 µm); it was 0.0736
    // against 0.0617 mN (+19 %) before the one-crack rule and the material's end-of-cut length. The
    // bound sits just outside the measured 1.98 % (the explicit solver's rate noise: halving the
    // Mach setting moves the force 0.5 %) and far inside the 19 % it guards.
    let (fast, slow) = fast_and_slow_strokes();
    assert!(rel(slow.peak_tip_force_mn, fast.peak_tip_force_mn) < 0.025, "{} vs {} mN", slow.peak_tip_force_mn, fast.peak_tip_force_mn);
}

#[test]
#[ignore = "verification tier (a stroke at twice the substeps, about 1 min idle here): `cargo test -- --ignored halving_the_mach`; measured 120.39 µm² and 0.06158 mN against 119.17 µm² and 0.06126 mN, doubling moves them 3.8 % and 11 %"]
fn halving_the_mach_setting_does_not_change_the_cut() {
    // The plaque solid's substeps and mass scaling follow from the tool's Mach number against the
    // scaled shear wave speed; at the default 0.05 the inertia it lends the tissue must be
    // negligible: halving it (51 substeps instead of 26) moves the removed area by 1.0 % and the
    // peak tip force by 0.5 % (doubling it moves them by 3.8 % and 11 %).
    let default = one_stroke_at(1);
    let at_mach =
        |m: f64| run(&edited(&[("strokes =", "strokes = 1".into()), ("cut_law =", format!("cut_law = \"fracture-energy\"\n\n[cutting.explicit]\nmax_tool_mach = {m}"))])).0;
    let (halved, doubled) = (at_mach(0.025), at_mach(0.1));
    assert!(rel(halved.removed_area_um2, default.removed_area_um2) < 0.02, "{} vs {} µm²", halved.removed_area_um2, default.removed_area_um2);
    assert!(rel(halved.peak_tip_force_mn, default.peak_tip_force_mn) < 0.02, "{} vs {} mN", halved.peak_tip_force_mn, default.peak_tip_force_mn);
    // The inertia the mass scaling lends goes as M²: the changes shrink as M falls toward the
    // quasi-static limit (doubling measured 3.8 % and 11 %).
    assert!(
        rel(halved.removed_area_um2, default.removed_area_um2) < rel(doubled.removed_area_um2, default.removed_area_um2),
        "area at M = 0.1 / 0.05 / 0.025: {} / {} / {} µm²",
        doubled.removed_area_um2,
        default.removed_area_um2,
        halved.removed_area_um2
    );
    assert!(
        rel(halved.peak_tip_force_mn, default.peak_tip_force_mn) < rel(doubled.peak_tip_force_mn, default.peak_tip_force_mn),
        "force at M = 0.1 / 0.05 / 0.025: {} / {} / {} mN",
        doubled.peak_tip_force_mn,
        default.peak_tip_force_mn,
        halved.peak_tip_force_mn
    );
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn the_head_settles_where_the_tissue_holds_the_apposition_spring() {
    // No stroke to speak of and a preload below the push-cut threshold (0.03 mN for lipid): at
    // rest the contact force along the feed equals the spring force P − k·x at the head's advance
    // x. The catheter builds the preload up over 2 ms; pressed on at once, the head's arrival
    // overshoots the preload as a step load does, and it cut 0.19 µm². The 1 mg head on the soft
    // lipid (about 3 N/m under the tip) swings with a period of about 3 ms at a damping ratio of
    // about 0.5, so one 10 ms stroke (100 Hz, at the scenes' 2.5 µs step) leaves it at rest.
    let scene = edited(&[
        ("amplitude_um =", "amplitude_um = 0.01".into()),
        ("strokes =", "strokes = 1".into()),
        ("frequency_Hz =", "frequency_Hz = 100.0".into()),
        ("steps_per_stroke =", "steps_per_stroke = 4000".into()),
        ("preload_mN =", "preload_mN = 0.02\npreload_ramp_ms = 2.0".into()),
        ("apposition_stiffness_N_per_m =", "apposition_stiffness_N_per_m = 1.0".into()),
        ("advance_per_stroke_um =", "advance_per_stroke_um = 0.0".into()),
    ]);
    let (s, samples) = run(&scene);
    assert_eq!(s.removed_area_um2, 0.0, "0.02 mN does not cut lipid");
    let last = samples.last().unwrap();
    // The spring's force at the head's advance x, from the scene's preload and stiffness (k = 1 N/m
    // = 1e-3 mN/µm), against the contact force the tissue returns: the head's free body at rest.
    let spring_mn = 0.02 - 1.0e-3 * last.feed_um;
    let contact_along_feed = -(last.tip_force_mn[0] + last.blade_force_mn[0]);
    // Measured 0.0150677 against 0.0150695 mN (1.2e-4), the head creeping at 1.3 µm/s; at 5 ms
    // (one 200 Hz stroke) it was 2.6 % off, still swinging: the bound is 4× the one, 50× inside the other.
    assert!(rel(contact_along_feed, spring_mn) < 5e-4, "contact {contact_along_feed} mN vs spring {spring_mn} mN");
}

#[test]
#[ignore = "verification tier (about 2.5 min, 11 min when first measured: the plunge under 4 mN needs 14× the default's plaque substeps): `cargo test -- --ignored largest_accepted`"]
fn the_largest_accepted_preload_does_not_put_the_device_inside_the_wall() {
    // 4 mN is just below what the wall bears through 200 µm of plaque (4.24 mN, see the scene
    // tests): the tip cuts in, but the healthy wall keeps the device out of it.
    let scene = edited(&[("strokes =", "strokes = 1".into()), ("preload_mN =", "preload_mN = 4.0".into())]);
    let (s, samples) = run(&scene);
    eprintln!(
        "4 mN: {} µm² removed, depth {} µm, clearance {} µm, wall {} kPa, feed {} µm, {:?}",
        s.removed_area_um2,
        s.depth_of_cut_um,
        s.min_wall_clearance_um,
        s.wall_pressure_peak_kpa,
        samples.last().map_or(0.0, |p| p.feed_um),
        s.verdict
    );
    assert!(samples.iter().all(|p| p.clearance_um.is_none_or(|c| c > 0.0)), "the device crossed the wall");
    assert!(s.min_wall_clearance_um > 0.0);
}
