//! Recordings read back with Rerun's Rust decoder hold the logged entity paths with the logged row counts and the logged values at their times (the
//! analysis path's tip and force agree with the closed form and virtual work at the decoded Δu), appear under their final name only after `finish`,
//! and leave no file when dropped.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::tool_support;
use microlancet::analysis::{analyze, AnalyzeOptions};
use microlancet::kinematics::Linkage;
use microlancet::record::{
    self, component_f64_rows, entity_row_counts, mechanism_geometry, paths, scalar_values, AnalysisFigures, RecordTarget, Recorder, WallPressureRun, PATH_SAMPLE,
    TIP_SEGMENT_POINTS,
};
use microlancet::statics::{free_body_input_force, HingeSet};
use nalgebra::Vector2;

fn temp_file(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microlancet-record-{}", std::process::id())).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir.join("sub").join(format!("{name}.rrd"))
}

fn tmp_of(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

fn rows(counts: &BTreeMap<String, usize>, entity: &str) -> usize {
    counts.get(&format!("/{entity}")).copied().unwrap_or(0)
}

/// `rerun rrd verify` with the pinned CLI (see `tool_support`: required on CI).
fn verify_with_cli(path: &Path) {
    let Some(cli) = tool_support::rerun_cli("`rerun rrd verify`") else { return };
    let out = std::process::Command::new(&cli).args(["rrd", "verify"]).arg(path).output().expect("run the rerun CLI");
    assert!(out.status.success(), "`{cli} rrd verify {}` failed: {}\n{}", path.display(), String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
}

#[test]
fn analysis_recording_round_trips() {
    let linkage = Linkage::paper();
    let report = analyze(&linkage, &AnalyzeOptions::default()).expect("paper design analyses");
    let path = temp_file("analysis");
    let mut rec = Recorder::open_analysis(&RecordTarget::File(path.clone()), "paper-design").expect("open");
    let summary = record::record_analysis(&mut rec, &linkage, &report, &AnalysisFigures::default()).expect("record");
    assert!(tmp_of(&path).exists(), "the recording is written to <path>.tmp while open");
    assert!(!path.exists(), "the final name appears only at finish");
    let written = rec.finish().expect("finish");
    assert_eq!(written.as_deref(), Some(path.as_path()));
    assert!(path.exists() && !tmp_of(&path).exists(), "finish renames <path>.tmp to <path>");

    assert_eq!(summary.path_samples, 21);
    assert_eq!(summary.figure8_poses, 20);
    assert_eq!(summary.figure12_points, 20, "all forces 0.1..5.4 mN balance inside the assembling range");
    let c = entity_row_counts(&path).expect("decode");
    let n = summary.path_samples;
    for series in [paths::DU_UM, paths::FORCE_VIRTUAL_WORK_MN, paths::RHO, paths::ENERGY_U_R_NJ, paths::ENERGY_EXTERNAL_WORK_NJ, paths::TIP_X_UM, paths::TIP_Y_UM] {
        assert_eq!(rows(&c, series), n, "{series}: one row per path sample; counts {c:?}");
    }
    // Growing tip path: one strip per path sample in the first segment.
    assert_eq!(rows(&c, "world/tip/path/s0000"), n, "{c:?}");
    assert_eq!(rows(&c, paths::ANALYTIC_TIP_PATH), 1);
    // Mechanism: the path samples on abs_du_nm plus the Figure 8 poses on `pose`.
    assert_eq!(rows(&c, paths::LINKS), n + 20);
    assert_eq!(rows(&c, paths::JOINTS), n + 20);
    assert_eq!(rows(&c, paths::LINK_LABELS), n + 20, "link names beside each pose");
    assert_eq!(rows(&c, &format!("{}/poses", paths::FIGURE_8)), 1);
    // Every x–y figure is static: a frame, its two axis titles, a line per series.
    for (root, series) in [(paths::FIGURE_13, 2), (paths::FIGURE_12, 5), (paths::FIGURE_FORCE, 2), (paths::FIGURE_RHO, 1), (paths::FIGURE_TIP, 2), (paths::FIGURE_STRESS, 1)] {
        assert_eq!(rows(&c, &format!("{root}/frame")), 1, "{root}");
        assert_eq!(rows(&c, &format!("{root}/titles/x")) + rows(&c, &format!("{root}/titles/y")), 2, "{root}");
        assert_eq!((0..series).filter(|k| rows(&c, &format!("{root}/series/{k}")) == 1).count(), series, "{root}: {c:?}");
    }
    // The +y-up half turn on each root of 2D content.
    for root in paths::FLIPPED_ROOTS {
        assert_eq!(rows(&c, root), 1, "{root}");
    }
    for k in ["isa_6_hinges", "isa_5_hinges", "design"] {
        assert_eq!(rows(&c, &format!("plots/k_Nm_per_rad/{k}")), 20, "{k}");
    }
    // The default report has one ISA pair, solved with 5 and with 6 hinges.
    assert_eq!(rows(&c, "plots/k_Nm_per_rad/report_isa_5_hinges"), 1);
    assert_eq!(rows(&c, "plots/k_Nm_per_rad/report_isa_6_hinges"), 1);
    path_values_match_the_closed_form(&linkage, &path, n);
    verify_with_cli(&path);
}

/// The decoded path, sample by sample on `path_sample`: Δu spans the stroke, and the tip and the six-hinge force decoded at that sample are
/// the closed-form tip (eq. 33) and the free-body force (link equilibria; the report's is by virtual work) computed here at the decoded Δu.
fn path_values_match_the_closed_form(linkage: &Linkage, path: &Path, n: usize) {
    let series = |entity: &str| scalar_values(path, entity, PATH_SAMPLE).expect("decode scalars");
    let (du, tx, ty, f) = (series(paths::DU_UM), series(paths::TIP_X_UM), series(paths::TIP_Y_UM), series(paths::FORCE_VIRTUAL_WORK_MN));
    assert_eq!((du.len(), tx.len(), ty.len(), f.len()), (n, n, n, n));
    let k = linkage.design.hinges.k_mn_um_per_rad;
    for i in 0..n {
        assert_eq!([du[i].0, tx[i].0, ty[i].0, f[i].0], [i as i64; 4], "sample {i} on its own time");
        let pose = linkage.pose(du[i].1).expect("decoded Δu assembles");
        assert!((pose.n.x - tx[i].1).abs() < 1e-9 && (pose.n.y - ty[i].1).abs() < 1e-9, "sample {i}: tip ({}, {}) vs closed form {:?}", tx[i].1, ty[i].1, pose.n);
        let fb = free_body_input_force(linkage, du[i].1, k, Vector2::zeros(), HingeSet::Six).expect("free body").input_force_mn;
        assert!((fb - f[i].1).abs() < 1e-8, "sample {i}: force {} mN vs free body {fb} mN", f[i].1);
    }
    // The default options' path spans Δu = −20 µm … 0 in 1 µm samples.
    let mut values: Vec<f64> = du.iter().map(|d| d.1).collect();
    values.sort_by(f64::total_cmp);
    for (i, v) in values.iter().enumerate() {
        assert!((v - (-20.0 + i as f64)).abs() < 1e-9, "Δu sample {i}: {v}");
    }
}

#[test]
fn simulation_recording_decimates_geometry() {
    let linkage = Linkage::paper();
    let path = temp_file("sim");
    let mut rec = Recorder::open(&RecordTarget::File(path.clone()), "roundtrip").expect("open").with_every_n_steps(5);
    rec.log_walls(&[vec![[-500.0, -100.0], [500.0, -100.0]], vec![[-500.0, 600.0], [500.0, 600.0]]]).expect("walls");
    let steps = 50u32;
    for step in 0..steps {
        let frame = rec.set_time(f64::from(step) * 1e-4, step / 25);
        assert_eq!(frame, step % 5 == 0);
        let du = -0.2 * f64::from(step);
        let pose = linkage.pose(du).expect("pose");
        let (joints, links) = mechanism_geometry(&microlancet::kinematics::JointPoints::from(&pose));
        rec.log_mechanism(&joints, &links).expect("mechanism");
        rec.log_actuator_force([pose.b.x, pose.b.y], [0.0, -0.3], 20.0).expect("actuator");
        rec.push_tip([pose.n.x, pose.n.y]).expect("tip");
        rec.log_contacts(&[[pose.n.x, pose.n.y]], &[[-0.1, 0.05]], 20.0).expect("contacts");
        rec.log_clearance_segment([pose.n.x, pose.n.y], [pose.n.x, -100.0], 10.0).expect("clearance");
        rec.log_scalar(paths::DU_UM, du);
        rec.log_scalar(paths::FORCE_ACTUATOR_MN, 0.3);
        rec.log_scalar(paths::REMOVED_AREA_UM2, 0.5 * f64::from(step));
    }
    assert!(!path.exists());
    rec.finish().expect("finish");
    assert!(path.exists() && !tmp_of(&path).exists());

    let c = entity_row_counts(&path).expect("decode");
    let frames = 10;
    assert_eq!(rows(&c, paths::WALLS), 1);
    assert_eq!(rows(&c, paths::LINKS), frames);
    assert_eq!(rows(&c, paths::JOINTS), frames);
    assert_eq!(rows(&c, paths::ACTUATOR), frames);
    assert_eq!(rows(&c, paths::CONTACTS), frames);
    assert_eq!(rows(&c, paths::CONTACT_FORCES), frames);
    assert_eq!(rows(&c, paths::CLEARANCE), frames);
    assert_eq!(rows(&c, paths::CLEARANCE_LABEL), frames);
    assert_eq!(rows(&c, paths::ACTUATOR_LABEL), frames);
    assert_eq!(rows(&c, paths::LINK_LABELS), frames);
    // Re-logged as each entry first appears: the actuator and contact scales, the margin.
    assert_eq!(rows(&c, paths::LEGEND), 3);
    assert_eq!(rows(&c, paths::FORCE_ARROW_SCALE), 1, "the scale is logged once while it does not change");
    // Every step's tip is in the series; the strip is sent on frames and once more at finish.
    assert_eq!(rows(&c, paths::TIP_X_UM), steps as usize);
    assert_eq!(rows(&c, "world/tip/path/s0000"), frames + 1);
    for s in [paths::DU_UM, paths::FORCE_ACTUATOR_MN, paths::REMOVED_AREA_UM2] {
        assert_eq!(rows(&c, s), steps as usize, "{s}");
    }
    // The values that went in come out, each at its step's sim_time (1e-4 s per step, in ns on the duration timeline: ±1 ns for the
    // seconds-to-nanoseconds rounding).
    let logged: [(&str, fn(f64) -> f64); 3] = [(paths::DU_UM, |s| -0.2 * s), (paths::FORCE_ACTUATOR_MN, |_| 0.3), (paths::REMOVED_AREA_UM2, |s| 0.5 * s)];
    for (entity, value) in logged {
        let got = scalar_values(&path, entity, paths::SIM_TIME).expect("decode scalars");
        assert_eq!(got.len(), steps as usize, "{entity}");
        for (step, (t, v)) in got.iter().enumerate() {
            assert!((t - step as i64 * 100_000).abs() <= 1, "{entity}: step {step} at {t} ns");
            assert_eq!(*v, value(step as f64), "{entity}: step {step}");
        }
    }
    let tip_x = scalar_values(&path, paths::TIP_X_UM, paths::SIM_TIME).expect("decode scalars");
    assert_eq!(tip_x.len(), steps as usize);
    for (step, (t, x)) in tip_x.iter().enumerate() {
        let pose = linkage.pose(-0.2 * step as f64).expect("pose");
        assert!((t - step as i64 * 100_000).abs() <= 1 && *x == pose.n.x, "tip x at step {step}: {x} at {t} ns vs {}", pose.n.x);
    }
    verify_with_cli(&path);
}

#[test]
fn tip_path_rolls_over_into_segments() {
    let path = temp_file("segments");
    let mut rec = Recorder::open(&RecordTarget::File(path.clone()), "segments").expect("open").with_every_n_steps(1000);
    let n = 2 * TIP_SEGMENT_POINTS + 10;
    for i in 0..n {
        rec.set_time(i as f64 * 1e-3, 0);
        rec.push_tip([i as f64, 0.0]).expect("tip");
    }
    rec.finish().expect("finish");
    let c = entity_row_counts(&path).expect("decode");
    // s0000: the frame at step 0 and its completion; s0001: completion; s0002: the rest at finish.
    assert_eq!(rows(&c, "world/tip/path/s0000"), 2, "{c:?}");
    assert_eq!(rows(&c, "world/tip/path/s0001"), 1);
    assert_eq!(rows(&c, "world/tip/path/s0002"), 1);
    assert_eq!(rows(&c, paths::TIP_X_UM), n);
}

#[test]
fn dropped_recorder_leaves_no_file() {
    let path = temp_file("dropped");
    {
        let mut rec = Recorder::open(&RecordTarget::File(path.clone()), "dropped").expect("open");
        rec.set_time(0.0, 0);
        rec.log_scalar(paths::DU_UM, -1.0);
        rec.push_tip([1.0, 2.0]).expect("tip");
        assert!(tmp_of(&path).exists());
    }
    assert!(!path.exists(), "no final file without finish");
    assert!(!tmp_of(&path).exists(), "the temporary file is removed on drop");
}

#[test]
fn disabled_recorder_writes_nothing() {
    let mut rec = Recorder::open(&RecordTarget::None, "off").expect("open");
    assert!(!rec.is_enabled());
    assert!(!rec.set_time(0.0, 0));
    rec.log_scalar(paths::DU_UM, 1.0);
    rec.push_tip([0.0, 0.0]).expect("no-op");
    assert_eq!(rec.finish().expect("finish"), None);
    assert_eq!(RecordTarget::default_file("a/b"), RecordTarget::File(PathBuf::from("recordings").join("a_b.rrd")));
}

#[test]
fn wall_pressure_is_drawn_with_its_values_and_cleared_when_gone() {
    let path = temp_file("pressure");
    let mut rec = Recorder::open(&RecordTarget::File(path.clone()), "pressure").expect("open").with_every_n_steps(2);
    rec.log_walls(&[vec![[950.0, -100.0], [950.0, 100.0]]]).expect("walls");
    let run = WallPressureRun { points_um: vec![[950.0, 0.0], [950.0, 10.0], [950.0, 20.0]], pressure_kpa: vec![2.0, 8.0, 5.0] };
    let bare = [vec![[950.0, -100.0], [950.0, 0.0]], vec![[950.0, 20.0], [950.0, 100.0]]];
    let short = WallPressureRun { pressure_kpa: vec![1.0], ..run.clone() };
    assert!(rec.log_wall_pressure(&[short], &bare, 10.0).is_err(), "one pressure per node");
    for step in 0..6u32 {
        rec.set_time(f64::from(step) * 1e-4, 0);
        // Drawn at every call (the observer decides when), cleared from step 4.
        if step < 4 {
            rec.log_wall_pressure(std::slice::from_ref(&run), &bare, 10.0).expect("pressure");
        } else {
            rec.log_wall_pressure(&[], &[], 10.0).expect("clear");
        }
    }
    rec.finish().expect("finish");
    let c = entity_row_counts(&path).expect("decode");
    assert_eq!(rows(&c, paths::WALL_PRESSURE), 6, "four drawn, two cleared: {c:?}");
    assert_eq!(rows(&c, paths::LEGEND), 1, "the legend names the pressure ramp once");
    assert_eq!(rows(&c, paths::WALL_PRESSURE_BAR), 1, "the colour bar, static");
    let values = component_f64_rows(&path, paths::WALL_PRESSURE, paths::PRESSURE_KPA_COMPONENT, paths::SIM_TIME).expect("values");
    // One value per strip: the three nodes' pressures, then the two bare stretches at 0 kPa.
    assert_eq!(values.len(), 4, "{values:?}");
    assert!(values.iter().all(|(_, v)| v == &[2.0, 8.0, 5.0, 0.0, 0.0]), "{values:?}");
}
