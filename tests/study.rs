//! Design studies: n shards merged equal one unsharded run row for row; a rerun resumes; the
//! table does not depend on threads or shards; bad study inputs give one-line file:line:key
//! errors; a case's bad input is a row; outputs follow the closed forms' scalings.

use std::path::{Path, PathBuf};
use std::process::Command;

use microlancet::columns::Values;
use microlancet::study::{self, resume, run_cases, RunOptions, Shard, Study, Table};

use crate::scene_support;
use scene_support::{coarse_mesh, edit_scene};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microlancet-study-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A study file over the default scene with `body` after its `[study]` table.
fn write_study(dir: &Path, file: &str, body: &str) -> PathBuf {
    write_study_over(dir, file, &scenes_dir().join("default.toml"), body)
}

/// A study file over the scene at `scene` with `body` after its `[study]` table.
fn write_study_over(dir: &Path, file: &str, scene: &Path, body: &str) -> PathBuf {
    let text = format!("[study]\nname = \"t\"\nscene = \"{}\"\nseed = 3\nclearance_samples = 51\n{body}", scene.display());
    let path = dir.join(file);
    std::fs::write(&path, text).expect("write study");
    path
}

/// 24 cases: 2 diameters × 2 scales × 3 hinge widths × 2 amplitudes, 3 tolerance draws each.
const SMALL: &str = "[parameters]\nlumen_diameter_um = [1900.0, 2500.0]\nscale = [0.95, 1.05]\nhinge_width_um = [4.0, 5.0, 6.0]\namplitude_um = [10.0, 15.0]\ntip_gap_um = 0.5\n\
[monte_carlo]\ndraws = 3\nlink_length_tol_um = 0.5\nhinge_width_tol_um = 0.2\nclearance_samples = 21\n";

fn run(study: &Study, cases: &[u64], threads: usize) -> Table {
    let options = RunOptions::new(study, threads);
    let rows = run_cases(study, cases, &options, &microlancet::progress::NoProgress, &mut |_| Ok(())).expect("run");
    study::rows_to_columns(study, &rows).sorted_by_case()
}

fn f64s<'a>(t: &'a Table, name: &str) -> &'a [Option<f64>] {
    match t.column(name) {
        Some(Values::F64(v)) => v,
        _ => panic!("no float column {name}"),
    }
}

#[test]
fn shards_merged_equal_one_unsharded_run_row_for_row() {
    let dir = scratch("shards");
    let s = Study::from_path(&write_study(&dir, "s.toml", SMALL)).expect("study");
    assert_eq!(s.case_count(), 24);
    let whole = run(&s, &Shard::ALL.cases(24), 2);
    assert!(whole.cases().iter().copied().eq(0..24));
    for n in [2u64, 3, 5] {
        let shards: Vec<(PathBuf, Table)> = (0..n).map(|i| (PathBuf::from(format!("shard{i}")), run(&s, &Shard::new(i, n, "test").unwrap().cases(24), 1))).collect();
        let merged = study::merge_tables(&shards).expect("merge");
        assert_eq!(merged, whole, "{n} shards merged differ from the unsharded run");
    }
    // Every case ran, and the tolerance draws gave a finite 5th percentile.
    assert!(matches!(whole.column("ok"), Some(Values::Bool(v)) if v.iter().all(|&b| b)), "{:?}", whole.column("error"));
    assert!(f64s(&whole, "tolerance_clearance_p5_um").iter().all(Option::is_some));
}

#[test]
fn threads_do_not_change_the_table() {
    let dir = scratch("threads");
    let s = Study::from_path(&write_study(&dir, "s.toml", SMALL)).expect("study");
    let cases: Vec<u64> = (0..24).collect();
    assert_eq!(run(&s, &cases, 1), run(&s, &cases, 2));
}

#[test]
fn outputs_follow_the_closed_forms_scalings() {
    let dir = scratch("scalings");
    let s = Study::from_path(&write_study(&dir, "s.toml", SMALL)).expect("study");
    let t = run(&s, &(0..24).collect::<Vec<_>>(), 2);
    let (w, scale, amp, dia) = (f64s(&t, "hinge_width_um"), f64s(&t, "scale"), f64s(&t, "amplitude_um"), f64s(&t, "lumen_diameter_um"));
    // Mixed radix, last parameter fastest: case 13 = diameter 1 (2500), scale 0 (0.95),
    // hinge width 0 (4.0), amplitude 1 (15.0): 13 = ((1·2 + 0)·3 + 0)·2 + 1.
    assert_eq!((dia[13], scale[13], w[13], amp[13]), (Some(2500.0), Some(0.95), Some(4.0), Some(15.0)));
    let (rho, stress) = (f64s(&t, "rho_k"), f64s(&t, "max_hinge_stress_MPa"));
    for r in 0..t.len() {
        for q in 0..t.len() {
            // Uniform scaling of every length leaves ρ_k = |u̇|/|v_N| unchanged (eq. 36 is
            // homogeneous of degree 0 in the lengths).
            if w[r] == w[q] && amp[r] == amp[q] {
                assert!((rho[r].unwrap() - rho[q].unwrap()).abs() < 1e-9 * rho[r].unwrap(), "ρ_k depends on scale: rows {r}, {q}");
            }
            // σ = 6 k Δθ / (t w²) with k ∝ w³ at fixed beam length: σ ∝ w at equal rotations.
            if scale[r] == scale[q] && amp[r] == amp[q] {
                let expected = w[r].unwrap() / w[q].unwrap();
                let got = stress[r].unwrap() / stress[q].unwrap();
                assert!((got - expected).abs() < 1e-9, "stress ratio {got} vs w ratio {expected}, rows {r}, {q}");
            }
        }
    }
}

#[test]
fn a_case_with_bad_input_is_a_row_with_its_error() {
    let dir = scratch("badcase");
    // 400 µm is narrower than the device: the scene loader refuses that case, not the study.
    let s = Study::from_path(&write_study(&dir, "s.toml", "[parameters]\nlumen_diameter_um = [400.0, 1900.0]\n")).expect("study");
    let t = run(&s, &[0, 1], 1);
    let Some(Values::Text(errors)) = t.column("error") else { panic!("no error column") };
    let e = errors[0].as_deref().expect("case 0 fails");
    assert!(e.starts_with("default.toml#case0:") && !e.contains('\n'), "{e}");
    assert!(errors[1].is_none(), "{:?}", errors[1]);
    assert!(f64s(&t, "min_clearance_um")[0].is_none() && f64s(&t, "min_clearance_um")[1].is_some());
}

#[test]
fn bad_study_inputs_give_one_line_errors_naming_file_line_key() {
    let dir = scratch("bad");
    let unknown = write_study(&dir, "unknown.toml", "[parameters]\nlumen_diameter_um = [1900.0]\ndiameter_um = [1.0]\n");
    let e = Study::from_path(&unknown).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}:8: key `parameters.diameter_um`", unknown.display())), "{e}");
    assert!(!e.contains('\n'));

    let large = write_study(&dir, "large.toml", "max_cases = 10\n[parameters]\nlumen_diameter_um = { from = 1500.0, to = 4000.0, steps = 11 }\n");
    let s = Study::from_path(&large).expect("parses");
    let e = s.check_size(false).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}:7: key `parameters`", large.display())) && e.contains("11 cases exceed the bound of 10") && e.contains("--allow-large"), "{e}");
    assert!(s.check_size(true).is_ok());

    let output = write_study(&dir, "output.toml", "[outputs]\ncollect = [\"rho_k\", \"depth_of_cut_um\"]\n");
    let e = Study::from_path(&output).unwrap_err().to_string();
    assert!(e.contains("key `outputs.collect`") && e.contains("simulate = true"), "{e}");

    for (text, needle) in [("5/4", "at or past the count 4"), ("1/0", "at least 1"), ("a/b", "expected i/n")] {
        let e = Shard::parse(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
    }
}

#[test]
fn shard_comes_from_the_scheduler_environment() {
    let env = |pairs: &'static [(&'static str, &'static str)]| move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string());
    assert_eq!(Shard::from_env(&env(&[("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap(), Some(Shard { index: 2, count: 4 }));
    // An array 1-4 is shards 0..3.
    assert_eq!(Shard::from_env(&env(&[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_MIN", "1")])).unwrap(), Some(Shard { index: 3, count: 4 }));
    assert_eq!(Shard::from_env(&env(&[("JOB_COMPLETION_INDEX", "1"), ("MICROLANCET_SHARD_COUNT", "3")])).unwrap(), Some(Shard { index: 1, count: 3 }));
    assert!(Shard::from_env(&env(&[("JOB_COMPLETION_INDEX", "1")])).is_err());
    assert!(Shard::from_env(&env(&[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_COUNT", "4")])).is_err());
    assert_eq!(Shard::from_env(&env(&[])).unwrap(), None);
    assert_eq!(Shard { index: 1, count: 3 }.cases(8), vec![1, 4, 7]);
}

#[test]
fn merge_refuses_other_studies_and_missing_or_repeated_cases() {
    let dir = scratch("merge");
    let a = Study::from_path(&write_study(&dir, "a.toml", "[parameters]\namplitude_um = [10.0, 15.0]\n")).expect("a");
    let b = Study::from_path(&write_study(&dir, "b.toml", "[parameters]\namplitude_um = [10.0, 14.0]\n")).expect("b");
    let (a0, a1, b1) = (run(&a, &[0], 1), run(&a, &[1], 1), run(&b, &[1], 1));
    let e = study::merge_tables(&[("a0".into(), a0.clone()), ("b1".into(), b1)]).unwrap_err().to_string();
    assert!(e.contains("a0 and b1 are shards of different studies"), "{e}");
    let e = study::merge_tables(&[("a0".into(), a0.clone())]).unwrap_err().to_string();
    assert!(e.contains("1 of 2 cases are missing (first: 1)"), "{e}");
    let e = study::merge_tables(&[("x".into(), a0.clone()), ("y".into(), a0.clone()), ("z".into(), a1.clone())]).unwrap_err().to_string();
    assert!(e.contains("case 0 is there more than once (in x, y)"), "{e}");
    assert_eq!(study::merge_tables(&[("z".into(), a1), ("x".into(), a0)]).unwrap().cases(), vec![0, 1]);
}

#[test]
fn parquet_round_trip_and_resume_skip_done_cases() {
    let dir = scratch("resume");
    let s = Study::from_path(&write_study(&dir, "s.toml", SMALL)).expect("study");
    let out = dir.join("out.parquet");
    let first_half: Vec<u64> = (0..10).collect();
    resume::save(&run(&s, &first_half, 2), &out, None).expect("save");
    let existing = resume::existing_rows(&s, &out).expect("read").expect("rows");
    assert_eq!(existing, run(&s, &first_half, 1), "Parquet does not read back what was written");
    let todo = resume::remaining(&Shard::ALL.cases(24), Some(&existing));
    assert_eq!(todo, (10..24).collect::<Vec<_>>());
    let resumed = existing.concat(&run(&s, &todo, 2)).unwrap().sorted_by_case();
    assert_eq!(resumed, run(&s, &(0..24).collect::<Vec<_>>(), 2));
    // The file of another study is refused, not overwritten.
    let other = Study::from_path(&write_study(&dir, "o.toml", "[parameters]\namplitude_um = [10.0]\n")).expect("other");
    let e = resume::existing_rows(&other, &out).unwrap_err().to_string();
    assert!(e.contains("holds rows of another study"), "{e}");
}

#[test]
fn cli_study_resumes_and_merges_shards() {
    let dir = scratch("cli");
    let file = write_study(
        &dir,
        "s.toml",
        "[parameters]\nlumen_diameter_um = [1900.0, 2500.0]\namplitude_um = [10.0, 12.0, 15.0]\n[objective]\nmaximize = \"force_margin\"\nrequired_clearance_um = 20.0\n",
    );
    let bin = env!("CARGO_BIN_EXE_microlancet");
    let study_run = |extra: &[&str]| {
        let o = Command::new(bin).arg("study").arg(&file).args(extra).output().expect("run");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let whole = dir.join("whole.parquet");
    let text = study_run(&["--out", whole.to_str().unwrap(), "--threads", "2", "--csv", dir.join("whole.csv").to_str().unwrap()]);
    assert!(text.contains("ran 6 (0 already in the table)") && text.contains("synthesis: per lumen diameter"), "{text}");
    let again = study_run(&["--out", whole.to_str().unwrap()]);
    assert!(again.contains("ran 0 (6 already in the table)"), "{again}");
    let mut shards = Vec::new();
    for i in 0..4 {
        let p = dir.join(format!("shard{i}.parquet"));
        study_run(&["--out", p.to_str().unwrap(), "--shard", &format!("{i}/4"), "--threads", "1"]);
        shards.push(p);
    }
    let merged = dir.join("merged.parquet");
    let o = Command::new(bin).args(["study", "merge"]).arg(&merged).args(&shards).output().expect("merge");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(study::read_parquet_table(&merged).unwrap(), study::read_parquet_table(&whole).unwrap());
    let csv = std::fs::read_to_string(dir.join("whole.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    assert!(csv.starts_with("case,cases_total,study_hash,case_seed,lumen_diameter_um,amplitude_um,ok,error,rho_k,"), "{csv}");
    // A shard past the count: exit 2, one line.
    let o = Command::new(bin).arg("study").arg(&file).args(["--shard", "4/4"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
}

#[test]
fn every_bundled_study_loads() {
    let mut n = 0;
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.contains("study") && n.ends_with(".toml")) {
            let s = Study::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
            s.check_size(false).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 1);
}

#[test]
fn synthesis_judges_variants_by_their_worst_scenario_and_the_front_drops_dominated_ones() {
    use microlancet::columns::Column;
    let dir = scratch("pareto");
    let s = Study::from_path(&write_study(
        &dir,
        "s.toml",
        "[parameters]\nlumen_diameter_um = [1900.0]\nplaque_thickness_um = [100.0, 200.0]\nhinge_width_um = [4.0, 5.0, 6.0]\n[objective]\nmaximize = \"force_margin\"\nrequired_clearance_um = 20.0\n",
    ))
    .expect("study");
    // A hand-made table: rows = (thickness, width) in case order; variant w=4 has the best
    // margin but misses the clearance at 100 µm; w=5 beats w=6 in its worst scenario.
    let margin = [9.0, 9.0, 3.0, 5.0, 4.0, 2.5];
    let clearance = [15.0, 30.0, 25.0, 40.0, 26.0, 41.0];
    let rho = [0.30, 0.30, 0.29, 0.29, 0.31, 0.31];
    let t = Table {
        columns: vec![
            Column::i64("case", 0..6),
            Column::f64("lumen_diameter_um", [1900.0; 6]),
            Column::f64("plaque_thickness_um", [100.0, 100.0, 100.0, 200.0, 200.0, 200.0]),
            Column::f64("hinge_width_um", [4.0, 5.0, 6.0, 4.0, 5.0, 6.0]),
            Column::bool("ok", [true; 6]),
            Column::f64("force_margin", [margin[0], margin[2], margin[4], margin[1], margin[3], margin[5]]),
            Column::f64("min_clearance_um", [clearance[0], clearance[2], clearance[4], clearance[1], clearance[3], clearance[5]]),
            Column::f64("rho_k_min", [rho[0], rho[2], rho[4], rho[1], rho[3], rho[5]]),
        ],
    };
    let objective = s.objective.expect("objective");
    let chosen = study::synthesis(&s, &t, &objective);
    assert_eq!(chosen.len(), 1);
    // w=5: scenarios (margin 3, clearance 25) and (5, 40) → worst 3, 25; w=6: (4, 26), (2.5, 41) → 2.5.
    assert_eq!((chosen[0].variant.as_str(), chosen[0].objective, chosen[0].clearance_um, chosen[0].feasible), ("hinge_width_um=5", Some(3.0), Some(25.0), 2));
    // Worst cases (ρ, clearance): w=4 (0.30, 15), w=5 (0.29, 25), w=6 (0.31, 26): w=6 dominates both.
    let front = study::pareto_front(&s, &t);
    assert_eq!(front.iter().map(|p| p.variant.as_str()).collect::<Vec<_>>(), vec!["hinge_width_um=6"]);
}

#[test]
fn a_simulated_case_equals_the_simulation_of_its_scene_edited_by_hand() {
    let dir = scratch("simulate");
    // The default scene with its plaque meshed at 2 µm: the study must reproduce the simulation at
    // any resolution, and 2 µm costs a fifth of the default's 1 µm.
    let coarse = edit_scene(microlancet::scene::DEFAULT_SCENE_TOML, &[coarse_mesh()]);
    let scene_path = dir.join("coarse.toml");
    std::fs::write(&scene_path, &coarse).unwrap();
    let file = write_study_over(&dir, "s.toml", &scene_path, "[parameters]\nstrokes = [1]\npreload_mN = [0.1]\n");
    let text = std::fs::read_to_string(&file).unwrap().replace("clearance_samples = 51\n", "clearance_samples = 51\nsimulate = true\n");
    std::fs::write(&file, text).unwrap();
    let s = Study::from_path(&file).expect("study");
    let t = run(&s, &[0], 1);
    assert!(matches!(t.column("ok"), Some(Values::Bool(v)) if v[0]), "{:?}", t.column("error"));
    // The same scene written by hand: the default scene with one stroke.
    let scene = microlancet::scene::Scene::from_toml_str(&edit_scene(&coarse, &[("strokes =", "strokes = 1".into())]), Path::new("hand.toml")).expect("scene");
    let summary = microlancet::cutting::simulate(&scene, &mut microlancet::cutting::NoObserver, &mut Vec::new()).expect("simulate");
    assert_eq!(f64s(&t, "removed_volume_per_stroke_um3")[0], Some(summary.removed_volume_um3));
    assert_eq!(f64s(&t, "depth_of_cut_um")[0], Some(summary.depth_of_cut_um));
    assert_eq!(f64s(&t, "peak_tip_force_mN")[0], Some(summary.peak_tip_force_mn));
    assert_eq!(f64s(&t, "wall_pressure_peak_kPa")[0], Some(summary.wall_pressure_peak_kpa));
    assert_eq!(f64s(&t, "debris_count")[0], Some(summary.debris.count as f64));
    assert!(summary.removed_volume_um3 > 0.0, "the default scene cuts lipid in its first stroke");
}

#[test]
fn the_model_parameter_is_checked_at_load_and_reaches_each_case_scene() {
    let dir = scratch("model");
    let bad = write_study(&dir, "bad.toml", "[parameters]\nmodel = [\"prbm\", \"beams\"]\n");
    let e = Study::from_path(&bad).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}:7: key `parameters.model`", bad.display())) && e.contains("unknown model `beams`") && !e.contains('\n'), "{e}");
    let s = Study::from_path(&write_study(&dir, "s.toml", "[parameters]\nmodel = [\"prbm\", \"cm\"]\n")).expect("study");
    let builder = study::cases::CaseBuilder::new(&s, &dir).expect("builder");
    let models: Vec<_> = (0..2).map(|i| study::cases::case_scene(&s, &study::cases::case_at(&s, i).unwrap(), &builder).expect("scene").device.model.name()).collect();
    assert_eq!(models, ["prbm", "cm"]);
    let t = run(&s, &[0, 1], 1);
    let Some(Values::Text(names)) = t.column("model") else { panic!("no model column") };
    assert_eq!(names, &[Some("prbm".to_string()), Some("cm".to_string())]);
}

#[test]
fn the_cardiac_phase_parameter_holds_each_cases_walls_at_its_phase_and_keeps_the_worst_phase_clearance() {
    let dir = scratch("phase");
    let s = Study::from_path(&write_study(&dir, "s.toml", "[parameters]\ncardiac_phase = [0.0, 0.5]\n")).expect("study");
    let builder = study::cases::CaseBuilder::new(&s, &dir).expect("builder");
    let diameters: Vec<f64> = (0..2).map(|i| study::cases::case_scene(&s, &study::cases::case_at(&s, i).unwrap(), &builder).expect("scene").lumen.nominal_diameter_um()).collect();
    // Lamé, plane strain, the default wall (a = 950 µm, b = 1150 µm, E = 1 MPa, ν = 0.45) from 80
    // to 120 mmHg: Δr = (1 + ν) Δp a ((1 − 2ν) a² + b²) / (E (b² − a²)) = 24.710 µm.
    let (a, b, dp) = (950.0_f64, 1150.0_f64, 40.0 * 101.325 / 760.0 * 1e-3);
    let dr = 1.45 * dp * a * (0.1 * a * a + b * b) / (b * b - a * a);
    assert!((diameters[0] - 1900.0).abs() < 1e-9 && (diameters[1] - (1900.0 + 2.0 * dr)).abs() < 1e-9, "{diameters:?}");
    let t = run(&s, &[0, 1], 1);
    let clearance = f64s(&t, "min_clearance_um");
    assert!(clearance[0].is_some() && clearance[0] == clearance[1], "the clearance is the worst phase's: {clearance:?}");
    assert_eq!(f64s(&t, "cardiac_phase"), &[Some(0.0), Some(0.5)]);
    // A base scene whose lumen does not pulsate refuses the parameter in every case.
    let clear = write_study_over(&dir, "c.toml", &scenes_dir().join("clear-vessel.toml"), "[parameters]\ncardiac_phase = [0.5]\n");
    let s = Study::from_path(&clear).expect("study");
    let builder = study::cases::CaseBuilder::new(&s, &dir).expect("builder");
    let e = study::cases::case_scene(&s, &study::cases::case_at(&s, 0).unwrap(), &builder).expect_err("static wall");
    assert!(e.contains("lumen.cardiac_phase") && e.contains("static"), "{e}");
}

/// Asks a run to stop once `after` cases are done (the Python bindings' Ctrl-C sets the same flag).
struct StopAfterCases(u64, std::sync::atomic::AtomicU64);

impl microlancet::progress::Progress for StopAfterCases {
    fn advance(&self, n: u64, _total: u64) {
        self.1.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    }
    fn stop_requested(&self) -> bool {
        self.1.load(std::sync::atomic::Ordering::Relaxed) >= self.0
    }
}

#[test]
fn a_stopped_run_returns_interrupted_before_its_checkpoint_and_removes_its_scratch() {
    let dir = scratch("stop");
    let study = Study::from_path(&write_study(&dir, "s.toml", SMALL)).expect("loads");
    let options = RunOptions { scratch: dir.join("scratch"), ..RunOptions::new(&study, 1) };
    let stop = StopAfterCases(3, 0.into());
    let mut checkpoints = 0;
    let cases: Vec<u64> = (0..24).collect();
    let result = run_cases(&study, &cases, &options, &stop, &mut |_| {
        checkpoints += 1;
        Ok(())
    });
    assert!(matches!(result, Err(study::StudyError::Interrupted)), "{result:?}");
    // One thread: the cases after the third are skipped, none is checkpointed, and the run's
    // scratch folder (the scaled designs) is gone.
    assert_eq!((stop.1.load(std::sync::atomic::Ordering::Relaxed), checkpoints), (3, 0));
    let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").map(|e| e.expect("entry").file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("s.toml")], "only the study file is left");
}
