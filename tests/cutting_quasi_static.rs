//! The default scene cut by the quasi-static tissue solver (`[cutting] solver = "quasi-static"`)
//! against the explicit reference: the same stroke, each step an equilibrium instead of
//! mass-scaled dynamics. The tissue's energy ledger closes on the cut's own dissipation (fracture +
//! friction), with the release after each chip's removal booked; the two solvers do not yet agree
//! on the area a stroke removes (open).

use std::path::Path;

use microlancet::cutting::{self, NoObserver, SimulationSummary};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

use crate::scene_support;
use scene_support::edit_scene;

/// The default job cut by the tissue solver `solver` at plaque resolution `mesh_um`, with
/// `strokes` strokes, at the scene's stroke rate or at `rate` (strokes per second, steps per
/// stroke).
fn default_job(solver: &str, mesh_um: f64, strokes: usize, rate: Option<(f64, usize)>) -> SimulationSummary {
    edited_job(solver, mesh_um, strokes, rate, &[])
}

/// [`default_job`] with the scene's lines `extra` edited as well (prefix, replacement).
fn edited_job(solver: &str, mesh_um: f64, strokes: usize, rate: Option<(f64, usize)>, extra: &[(&str, String)]) -> SimulationSummary {
    let mut edits = vec![
        ("strokes =", format!("strokes = {strokes}")),
        ("mesh_um =", format!("mesh_um = {mesh_um}")),
        ("cut_law =", format!("cut_law = \"fracture-energy\"\nsolver = \"{solver}\"")),
    ];
    if let Some((hz, steps)) = rate {
        edits.push(("frequency_Hz =", format!("frequency_Hz = {hz}")));
        edits.push(("steps_per_stroke =", format!("steps_per_stroke = {steps}")));
    }
    edits.extend(extra.iter().cloned());
    let text = edit_scene(DEFAULT_SCENE_TOML, &edits);
    let scene = Scene::from_toml_str(&text, Path::new("default-job.toml")).unwrap_or_else(|e| panic!("{e}"));
    cutting::simulate(&scene, &mut NoObserver, &mut Vec::new()).unwrap_or_else(|e| panic!("{solver} at h = {mesh_um} µm, {strokes} strokes, rate {rate:?}: {e}"))
}

/// One default stroke at plaque resolution `mesh_um` with the tissue solver `solver`, and its
/// wall time, s.
fn one_stroke(solver: &str, mesh_um: f64) -> (SimulationSummary, f64) {
    let t0 = std::time::Instant::now();
    let s = default_job(solver, mesh_um, 1, None);
    (s, t0.elapsed().as_secs_f64())
}

/// |a − b| / |b|.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// What a stroke costs (`t`, s) and finds, on one line for the measurements: the removed area,
/// the peak tip force, the wall pressure and both ledgers, to the digits a round-off comparison needs.
fn stroke_line(s: &SimulationSummary, t: f64) -> String {
    let e = &s.energy_audit;
    format!(
        "{t:.2} s; removed {:.4} µm², peak tip {:.6} mN, wall {:.4} kPa; fracture {:.5} nJ, friction {:.5} nJ, release {:.5} nJ, tissue residual {:.3e} nJ ({:.3e} of the cut), device residual {:.3e} nJ ({:.3e}), lag {:.4} nJ; checks {:?}",
        s.removed_area_um2,
        s.peak_tip_force_mn,
        s.wall_pressure_peak_kpa,
        e.fracture_nj,
        e.friction_nj,
        e.tissue_release_nj,
        e.tissue_residual_nj,
        e.tissue_residual_rel,
        e.device_residual_nj,
        e.device_residual_rel,
        e.coupling_lag_nj,
        s.checks
    )
}

/// Prints the A/B of one default stroke (`MICROLANCET_AB_H_UM`, default 2 and 1 µm).
#[test]
#[ignore = "measurement: `cargo test --features quasi-static -- --ignored --nocapture quasi_static_against_explicit_measurement`"]
fn quasi_static_against_explicit_measurement() {
    let hs: Vec<f64> = std::env::var("MICROLANCET_AB_H_UM").ok().and_then(|v| v.split(',').map(|x| x.trim().parse().ok()).collect()).unwrap_or(vec![2.0, 1.0]);
    for h in hs {
        for solver in ["quasi-static", "explicit"] {
            let (s, t) = one_stroke(solver, h);
            println!("h = {h} µm, {solver}: {}", stroke_line(&s, t));
        }
    }
}

/// The tissue ledger (tool work on the tissue = Δ elastic + fracture + friction + contact + the
/// chip's unspent energy + release) closes on the cut's dissipation at h = 2 µm. Measured 3.5e-4
/// of the cut (of 3.02 nJ), with a release of 0.21 nJ; 2e-3 sits outside it and far
/// inside the 23 % the explicit ledger missed before it was split in two. About 10 s.
#[test]
fn quasi_static_tissue_ledger_closes_on_the_cut_at_h_2() {
    let (s, _) = one_stroke("quasi-static", 2.0);
    let e = &s.energy_audit;
    assert!(e.fracture_nj > 1.0, "the stroke cuts: fracture {} nJ", e.fracture_nj);
    assert!(e.tissue_release_nj >= 0.0, "the release is a dissipation: {} nJ", e.tissue_release_nj);
    assert!(e.tissue_residual_rel < 2e-3, "tissue residual {} nJ = {} of the cut {} nJ", e.tissue_residual_nj, e.tissue_residual_rel, e.cut_dissipation_nj);
    assert!(s.checks.energy_audit_passed, "{:?}", s.checks);
    // The window reports the solver's own numbers, not the explicit solver's (no mass scaling,
    // substeps or Mach number to report).
    let w = &s.windows[0];
    assert_eq!(w.solver, "quasi-static");
    assert!(w.explicit.is_none(), "{w:?}");
    let n = w.quasi_static.expect("the equilibrium counters");
    assert!(n.load_steps >= s.steps && n.newton_iterations > 0 && n.factorisations > 0 && n.factor_nonzeros > 0, "{n:?}");
}

/// The same at the default h = 1 µm: measured 0.63 % of the cut (of 2.97 nJ), with a
/// release of 0.51 nJ (a fifth of the fracture energy: each remap under the sheared surface
/// leaves the tissue out of equilibrium). The 2 %.
#[test]
#[ignore = "verification tier (one quasi-static stroke at h = 1 µm, about 42 s idle here): `cargo test -- --ignored quasi_static_tissue_ledger_closes_on_the_cut_at_h_1`"]
fn quasi_static_tissue_ledger_closes_on_the_cut_at_h_1() {
    let (s, _) = one_stroke("quasi-static", 1.0);
    let e = &s.energy_audit;
    assert!(e.tissue_release_nj >= 0.0, "the release is a dissipation: {} nJ", e.tissue_release_nj);
    assert!(e.tissue_residual_rel < 0.02, "tissue residual {} nJ = {} of the cut {} nJ", e.tissue_residual_nj, e.tissue_residual_rel, e.cut_dissipation_nj);
}

/// The default job's five strokes at `mesh_um` with `solver`, at `hz` strokes per second in
/// `steps` steps each.
fn five_strokes(solver: &str, mesh_um: f64, hz: f64, steps: usize) -> SimulationSummary {
    default_job(solver, mesh_um, 5, Some((hz, steps)))
}

/// What the default job (the README's main command) removes over its five strokes does not move
/// with the solver, the stroke rate or the mesh, where one stroke's share does. The two solvers part by 27 %
/// on the first stroke at h = 1 µm (151.32 against 119.17 µm²), and the quasi-static strokes split
/// 151.79 / 0 / 92.69 / 40.01 / 41.03 µm² at h = 2 µm and 151.32 / 0 / 58.46 / 76.90 / 39.39 at
/// h = 1, but the five strokes remove 326.07 µm² (quasi-static, h = 1 µm), 327.76 (explicit,
/// h = 1 µm: 119.17 / 69.45 / 47.55 / 31.81 / 59.78), 327.15 (explicit at 100 strokes/s:
/// 119.74 / 70.57 / 46.67 / 44.91 / 45.25) and 325.53 (quasi-static, h = 2 µm): 0.5 % between
/// the solvers, 0.19 % between the rates, 0.17 % between the meshes. (Before friction was solved
/// inside Newton, `friction.rs`, the quasi-static strokes split 151.19 / 0 / 59.02 / 47.33 /
/// 72.63 at h = 1 µm, in all 330.16 µm²: the same total, another split.) What one stroke leaves, the
/// next takes: the shaft advances 1 µm a stroke and the tip cuts down to the surface the last one
/// left. (The explicit solver at h = 2 µm removes 301.75 µm²: its first skim is unresolved there.)
///
/// The quasi-static job ran out of active-set rounds in the second stroke before this test
/// (t = 5967.5 µs at h = 2 µm, a node slipping on the tip's ball, see `MAX_ACTIVE_SET_ROUNDS`);
/// each of its strokes' tissue ledgers closes on that stroke's cut to the 2 %, and every
/// check of each run passes. (At 100 strokes/s the quasi-static job at h = 2 µm now runs, but removes
/// 289.32 µm², 11 % less, with one stroke's tissue ledger at 2.3 % of its small cut: README.)
#[test]
#[ignore = "verification tier (four five-stroke jobs, about 5 min on two cores in the test build): `cargo test -- --ignored five_strokes_remove_the_same_area`"]
fn five_strokes_remove_the_same_area_with_either_solver_at_either_rate_and_from_h_2_to_1() {
    let (qs1, (ex1, ex1_slow), qs2) = std::thread::scope(|sc| {
        let a = sc.spawn(|| five_strokes("quasi-static", 1.0, 200.0, 2000));
        let b = sc.spawn(|| (five_strokes("explicit", 1.0, 200.0, 2000), five_strokes("explicit", 1.0, 100.0, 4000)));
        let c = five_strokes("quasi-static", 2.0, 200.0, 2000);
        (a.join().expect("quasi-static h = 1"), b.join().expect("explicit h = 1"), c)
    });
    let per = |s: &SimulationSummary| s.per_stroke.iter().map(|p| format!("{:.2}", p.removed_area_um2)).collect::<Vec<_>>().join(" / ");
    for (name, s) in [("quasi-static h = 1", &qs1), ("explicit h = 1", &ex1), ("explicit h = 1, 100 strokes/s", &ex1_slow), ("quasi-static h = 2", &qs2)] {
        println!("{name}: {:.2} µm² ({})", s.removed_area_um2, per(s));
        assert_eq!(s.per_stroke.len(), 5, "{name}");
        assert!(s.checks.passed(), "{name}: {:?}", s.checks);
    }
    for (name, s) in [("quasi-static h = 1", &qs1), ("quasi-static h = 2", &qs2)] {
        for (k, st) in s.per_stroke.iter().enumerate() {
            let e = &st.energy_audit;
            assert!(e.tissue_release_nj >= 0.0, "{name}, stroke {k}: the release is a dissipation: {} nJ", e.tissue_release_nj);
            assert!(
                e.tissue_residual_rel < 0.02,
                "{name}, stroke {k}: tissue residual {} nJ = {} of the cut {} nJ",
                e.tissue_residual_nj,
                e.tissue_residual_rel,
                e.cut_dissipation_nj
            );
        }
    }
    assert!(rel(qs1.removed_area_um2, ex1.removed_area_um2) < 0.02, "the solvers: {} against {} µm²", qs1.removed_area_um2, ex1.removed_area_um2);
    assert!(rel(ex1_slow.removed_area_um2, ex1.removed_area_um2) < 0.02, "the rates: {} against {} µm²", ex1_slow.removed_area_um2, ex1.removed_area_um2);
    assert!(rel(qs2.removed_area_um2, qs1.removed_area_um2) < 0.02, "the meshes: {} against {} µm²", qs2.removed_area_um2, qs1.removed_area_um2);
}

/// The quasi-static stroke's removed area does not depend on the mesh where the explicit one's
/// does: measured 151.79 / 151.32 µm² at h = 2 / 1 µm (0.31 %; 152.03 / 151.19 before friction
/// was solved inside Newton; 151.21 at h = 1 µm before the active-set changes of
/// `MAX_ACTIVE_SET_ROUNDS`; 151.26 at h = 2 µm with the simplicial factor, whose round-off took
/// the active set another way), where the explicit solver
/// removes 106.2 / 119.2 µm² (its first skim unresolved below h = 0.5 µm). Peak tip force 0.06012
/// / 0.06003 mN (0.15 %). The 2 %.
#[test]
#[ignore = "verification tier (quasi-static strokes at h = 2 and 1 µm, about 1 min idle here): `cargo test -- --ignored quasi_static_removed_area_is_mesh_converged`"]
fn quasi_static_removed_area_is_mesh_converged_from_h_2_to_1() {
    let (coarse, _) = one_stroke("quasi-static", 2.0);
    let (fine, _) = one_stroke("quasi-static", 1.0);
    assert!(rel(coarse.removed_area_um2, fine.removed_area_um2) < 0.02, "{} vs {} µm²", coarse.removed_area_um2, fine.removed_area_um2);
    assert!(rel(coarse.peak_tip_force_mn, fine.peak_tip_force_mn) < 0.02, "{} vs {} mN", coarse.peak_tip_force_mn, fine.peak_tip_force_mn);
}

/// Open: the two solvers should agree on the default stroke within the explicit solver's
/// measured Mach sensitivity (halving its Mach setting moves the area 1.0 % and the tip force
/// 0.5 %; doubling it 3.8 % and 11 %). Measured at h = 1 µm: 151.32 against 119.17 µm² (+27 %;
/// the explicit solver's converged area is 129.9 µm² at h = 0.5 µm, still 16 % below), 0.06003
/// against 0.06126 mN (−2.0 %), wall pressure 1.388 against 1.291 kPa (+7.5 %). An earlier build
/// of the quasi-static solver, whose line search refused any step that inverted a cell, removed
/// 98.1 µm² at h = 1 µm: the area hangs on events (when a grip starts its crack, when a cut
/// ends) that the two solvers decide differently, and that is what is open.
#[test]
#[ignore = "open: the quasi-static stroke removes 27 % more than the explicit one at h = 1 µm (151.32 against 119.17 µm²)"]
fn open_quasi_static_and_explicit_agree_on_the_default_stroke() {
    let (qs, _) = one_stroke("quasi-static", 1.0);
    let (ex, _) = one_stroke("explicit", 1.0);
    assert!(rel(qs.removed_area_um2, ex.removed_area_um2) < 0.04, "{} vs {} µm²", qs.removed_area_um2, ex.removed_area_um2);
    assert!(rel(qs.peak_tip_force_mn, ex.peak_tip_force_mn) < 0.04, "{} vs {} mN", qs.peak_tip_force_mn, ex.peak_tip_force_mn);
    assert!(rel(qs.wall_pressure_peak_kpa, ex.wall_pressure_peak_kpa) < 0.04, "{} vs {} kPa", qs.wall_pressure_peak_kpa, ex.wall_pressure_peak_kpa);
}

/// The quasi-static stroke runs at h = 0.5 µm, where it stopped before the release after a chip's
/// removal was regularised (`relax.rs`): at t = 625 µs, then, with friction inside Newton, at
/// 592.5 µs and 692.5 µs, each time re-equilibrating after a remap with no step length of the
/// Newton step decreasing the residual (5.3 µN, 2 cells inverted). Measured: 134.92 µm² removed
/// (the explicit solver's 129.9 at this mesh, +3.9 %; 151.32 µm² at h = 1 µm: one stroke's area is
/// decided at its events, see the five-stroke test), peak tip force 0.06097 mN, wall pressure
/// 1.176 kPa, the tissue ledger at 2.6e-3 of the cut (0.64 nJ of release), one relaxation step,
/// every check passing. About 8.5 min in release here, the other core busy.
#[test]
#[ignore = "verification tier (one quasi-static stroke at h = 0.5 µm, about 8.5 min in release here): `cargo test -- --ignored quasi_static_default_stroke_runs_at_h_0_5`"]
fn quasi_static_default_stroke_runs_at_h_0_5_and_its_ledger_closes() {
    let (s, _) = one_stroke("quasi-static", 0.5);
    let e = &s.energy_audit;
    assert!(e.fracture_nj > 1.0, "the stroke cuts: fracture {} nJ", e.fracture_nj);
    assert!(e.tissue_release_nj >= 0.0, "the release is a dissipation: {} nJ", e.tissue_release_nj);
    assert!(e.tissue_residual_rel < 0.02, "tissue residual {} nJ = {} of the cut {} nJ", e.tissue_residual_nj, e.tissue_residual_rel, e.cut_dissipation_nj);
    assert!(s.checks.passed(), "{:?}", s.checks);
}

/// Prints, for each solver, each step at which the cut changes phase or the removed area grows by
/// 0.5 µm², with the depth of cut and the tip: where the two solvers' strokes part. Environment:
/// `MICROLANCET_AB_H_UM` (default 2 µm), `MICROLANCET_AB_SOLVERS` (default
/// `quasi-static,explicit`), `MICROLANCET_AB_APPEND` (TOML appended to the scene, `\n` for a new
/// line, e.g. `\n[friction]\ndevice_plaque = 0.0\n`).
///
/// What it showed at h = 2 µm: the return stroke's 4 µm cut is the same in both (75 against 80
/// µm²); the down-stroke's first cut is not (76 against 26 µm², 52 µm² for the explicit solver at
/// h = 0.25 µm). Both start the crack at the grip's failure stretch (1.5) with the cutting point E
/// at the same place, 3 µm below the surface. The explicit solver's E then lies inside the
/// deformed material (its contact holds only the surface nodes, and the ball dips between them),
/// so the crack starts at the material point there, 1.0 µm deep, and stays near 1.3 µm. The
/// quasi-static solver's exact contact leaves E outside the material, so the crack starts at the
/// surface 4.9 µm behind E, and runs down to the material under E (2.1 µm deep, in the released
/// chip) and on to the 4.1 µm the tip's arc reaches. Without friction the two areas are 151.8 and
/// 103.9 µm², and with the explicit solver's damping ratio at 0.1 or 1.0 its first cut is 24.8 or
/// 25.6 µm² (25.7 at 0.3): neither friction nor damping is the difference.
#[test]
#[ignore = "measurement: `cargo test -- --ignored --nocapture quasi_static_against_explicit_timeline`"]
fn quasi_static_against_explicit_timeline() {
    use microlancet::cutting::{Contact, SimObserver, StepSample};
    use microlancet::kinematics::JointPoints;
    use microlancet::sim::SimError;
    struct Timeline(Vec<String>, bool, f64);
    impl SimObserver for Timeline {
        fn step(&mut self, s: &StepSample, _j: &JointPoints, _c: &[Contact], _cl: Option<([f64; 2], [f64; 2])>) -> Result<(), SimError> {
            if s.cutting != self.1 || s.removed_area_um2 > self.2 + 0.5 {
                self.0.push(format!(
                    "t {:7.1} µs du {:6.2} µm cutting {} area {:8.3} µm² depth {:6.3} µm tip ({:8.3}, {:8.3}) µm force {:.5} mN",
                    s.time_s * 1e6,
                    s.du_um,
                    s.cutting,
                    s.removed_area_um2,
                    s.depth_of_cut_um,
                    s.tip_um[0],
                    s.tip_um[1],
                    s.tip_force_mn[0].hypot(s.tip_force_mn[1])
                ));
                self.1 = s.cutting;
                self.2 = s.removed_area_um2;
            }
            Ok(())
        }
    }
    let h: f64 = std::env::var("MICROLANCET_AB_H_UM").ok().and_then(|v| v.parse().ok()).unwrap_or(2.0);
    let solvers = std::env::var("MICROLANCET_AB_SOLVERS").unwrap_or("quasi-static,explicit".into());
    for solver in solvers.split(',') {
        let text = edit_scene(
            DEFAULT_SCENE_TOML,
            &[("strokes =", "strokes = 1".into()), ("mesh_um =", format!("mesh_um = {h}")), ("cut_law =", format!("cut_law = \"fracture-energy\"\nsolver = \"{solver}\""))],
        );
        let text = text + &std::env::var("MICROLANCET_AB_APPEND").unwrap_or_default().replace("\\n", "\n");
        let scene = Scene::from_toml_str(&text, Path::new("ab.toml")).unwrap_or_else(|e| panic!("{e}"));
        let mut tl = Timeline(Vec::new(), false, 0.0);
        let s = cutting::simulate(&scene, &mut tl, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"));
        println!("== {solver}, h = {h} µm: removed {:.3} µm²", s.removed_area_um2);
        for l in tl.0 {
            println!("{l}");
        }
    }
}

/// One quasi-static default stroke at h = 2 µm at `hz` strokes per second in `steps` steps.
fn quasi_static_stroke_at_rate(hz: f64, steps: usize) -> SimulationSummary {
    default_job("quasi-static", 2.0, 1, Some((hz, steps)))
}

/// Open: below the mechanism's band (its first mode is at 30 kHz) the tissue's answer should not
/// depend on the stroke rate, as the explicit solver's does not (119.56 against 119.17 µm² at
/// h = 1 µm, `cutting_physics::halving_the_stroke_rate_does_not_change_the_removed_area`). The
/// quasi-static stroke at h = 2 µm removes 151.79 µm² at 200 strokes/s in 2000 steps and 111.32 µm²
/// at 100 strokes/s in 4000 (the same step length); the peak tip force (0.06012 / 0.06000 mN) and
/// the wall pressure (1.926 / 1.899 kPa) agree, and both ledgers close (3.5e-4 / 5.7e-3 of the
/// cut). (152.03 against 97.19 µm² before friction was solved inside Newton.) The area is the sum of the down-stroke's and the return stroke's cuts. At 100 strokes/s the
/// down-stroke's cut never ends at the reversal (it is released only at t = 9905 µs, its edge out of
/// the material), so the return stroke cannot start its own: the cut law ends a cut when the edge
/// moves back against the crack's direction, and that direction is the last step's, so in a slow
/// reversal the edge's motion turns a little each step, never against the step before, and the
/// crack turns round with it. Taking the crack's direction over its last tool's size of groove
/// instead leaves the explicit stroke as it is (106.221 µm² at h = 2 µm) but the 100 strokes/s
/// quasi-static stroke then fails its active set (see the README). The comparison also includes
/// the catheter head's settling (1 mg on 20 N/m, critically damped), which runs in time, not in
/// stroke: its feed is 3.61 µm at t = 620 µs at both rates, when the tip has travelled
/// Δu = −2.17 µm at 200 strokes/s and −0.56 µm at 100, so the first cut starts at another depth
/// whatever the tissue solver. A test of the tissue alone needs a settled head (with
/// `catheter_mass_mg = 0.01` the explicit stroke removes 118.50 / 123.92 µm², and the
/// quasi-static one 88.78 / 87.99: the next test).
#[test]
#[ignore = "open: the quasi-static stroke removes 151.79 µm² at 200 strokes/s and 111.32 µm² at 100 (h = 2 µm, about 40 s)"]
fn open_the_quasi_static_stroke_does_not_depend_on_the_stroke_rate() {
    let (fast, slow) = (quasi_static_stroke_at_rate(200.0, 2000), quasi_static_stroke_at_rate(100.0, 4000));
    assert!(rel(slow.removed_area_um2, fast.removed_area_um2) < 0.02, "{} vs {} µm²", slow.removed_area_um2, fast.removed_area_um2);
    assert!(rel(slow.peak_tip_force_mn, fast.peak_tip_force_mn) < 0.02, "{} vs {} mN", slow.peak_tip_force_mn, fast.peak_tip_force_mn);
}

/// With the catheter head settled (`[feed] catheter_mass_mg = 0.01`, settling in about 0.02 ms
/// instead of 0.2 ms, see the open test above), the quasi-static stroke removes the same area at
/// 200 and 100 strokes/s, the step length kept: measured 88.78 / 87.99 µm² (0.9 %) at h = 2 µm,
/// both ledgers closed (1.7e-3 / 1.6e-3 of the cut), every check passing; the explicit solver's
/// light-head strokes differ by 4.6 % (118.50 / 123.92 µm²). Before friction was solved inside
/// Newton the 100 strokes/s stroke failed its active set at t = 8565 µs. One stroke's area is
/// decided at its events (the default head's 151.79 µm² against this 88.78), so this is one
/// scene's measurement that the rate does not tip them, not a proof that nothing can.
#[test]
#[ignore = "verification tier (two quasi-static strokes at h = 2 µm, about 30 s): `cargo test -- --ignored quasi_static_stroke_with_a_settled_head`"]
fn quasi_static_stroke_with_a_settled_head_does_not_depend_on_the_stroke_rate() {
    let light = [("[feed]", "[feed]\ncatheter_mass_mg = 0.01".to_string())];
    let (fast, slow) = (edited_job("quasi-static", 2.0, 1, Some((200.0, 2000)), &light), edited_job("quasi-static", 2.0, 1, Some((100.0, 4000)), &light));
    for (name, s) in [("200 strokes/s", &fast), ("100 strokes/s", &slow)] {
        assert!(s.checks.passed(), "{name}: {:?}", s.checks);
        assert!(s.energy_audit.tissue_residual_rel < 0.02, "{name}: tissue residual {} of the cut", s.energy_audit.tissue_residual_rel);
    }
    assert!(rel(slow.removed_area_um2, fast.removed_area_um2) < 0.02, "{} vs {} µm²", slow.removed_area_um2, fast.removed_area_um2);
    assert!(rel(slow.peak_tip_force_mn, fast.peak_tip_force_mn) < 0.02, "{} vs {} mN", slow.peak_tip_force_mn, fast.peak_tip_force_mn);
}

/// Prints what one quasi-static default stroke costs and what it finds (`MICROLANCET_AB_H_UM`,
/// default 2 µm): the equilibrium counters, the removed area, the peak tip force, the wall
/// pressure and both ledgers ([`stroke_line`]) and the equilibrium counters, without the A/B's explicit stroke:
/// a change to the solver's speed alone should move its physics by round-off only (the removed
/// area hangs on events that round-off can decide: see the mesh-convergence test's note).
#[test]
#[ignore = "measurement: `cargo test -- --ignored --nocapture quasi_static_stroke_counters`"]
fn quasi_static_stroke_counters() {
    let h: f64 = std::env::var("MICROLANCET_AB_H_UM").ok().and_then(|v| v.parse().ok()).unwrap_or(2.0);
    let (s, t) = one_stroke("quasi-static", h);
    println!("h = {h} µm: {}", stroke_line(&s, t));
    for w in &s.windows {
        println!("{:?}", w.quasi_static);
    }
}
