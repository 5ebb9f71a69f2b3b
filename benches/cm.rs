//! The compliant mechanism beside the PRBM: one static path of 20 points (0 → −20 µm) and one
//! dynamic stroke (0 → −20 µm → 0 over 4 ms, 8000 steps of 0.5 µs), each model at its own step
//! settings (PRBM: 8 substeps × 16 PGS iterations; CM: 1 substep × 64, `cm::CM_STEP_SETTINGS`).

use criterion::{criterion_group, Criterion};
use microlancet::cm::statics::{solve, Loads};
use microlancet::cm::{insert_cm_lancet, step_cm, CmModel, CM_STEP_SETTINGS};
use microlancet::kinematics::Linkage;
use microlancet::sim::{apply_input, insert_lancet, step_lancet, CosineStroke, DriveProgram, LancetConfig, LancetWorld, StepSettings};
use microlancet::statics::{virtual_work_input_force, HingeSet};
use nalgebra::Vector2;
use rapier2d_f64::prelude::Pose;
use std::hint::black_box;

const POINTS: usize = 20;
const STROKE: CosineStroke = CosineStroke { depth_um: 20.0, period_s: 4.0e-3 };

fn static_paths(c: &mut Criterion) {
    let linkage = Linkage::paper();
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let mut g = c.benchmark_group("cm_static_path_20");
    g.bench_function("prbm", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for i in 1..=POINTS {
                let du = -20.0 * i as f64 / POINTS as f64;
                acc += linkage.tip(du).unwrap().y + virtual_work_input_force(&linkage, du, k, Vector2::zeros(), HingeSet::Six).unwrap();
            }
            black_box(acc)
        })
    });
    g.bench_function("cm", |b| {
        b.iter(|| {
            let model = CmModel::new(&linkage, &linkage.design.flexures, &LancetConfig::default()).unwrap();
            let mut prev = None;
            for i in 1..=POINTS {
                prev = Some(solve(&model, Loads::displacement(-20.0 * i as f64 / POINTS as f64), prev.as_ref()).unwrap());
            }
            black_box(prev.map(|s| s.input_force_mn))
        })
    });
    g.finish();
}

fn strokes(c: &mut Criterion) {
    let linkage = Linkage::paper();
    let cfg = LancetConfig::default();
    let steps = (STROKE.period_s / 0.5e-6).round() as usize;
    let mut g = c.benchmark_group("cm_dynamic_stroke_8000_steps");
    g.sample_size(10);
    g.bench_function("prbm", |b| {
        b.iter(|| {
            let mut world = LancetWorld::new(StepSettings::default()).unwrap();
            let h = insert_lancet(&mut world, &linkage, &cfg, Pose::identity()).unwrap();
            for i in 1..=steps {
                apply_input(&mut world, &h, STROKE.command_at(i as f64 * 0.5e-6), cfg.drive_stiffness_n_per_m, cfg.drive_force_limit_mn).unwrap();
                step_lancet(&mut world, &h).unwrap();
            }
            black_box(world.time_us)
        })
    });
    g.bench_function("cm", |b| {
        b.iter(|| {
            let mut world = LancetWorld::new(CM_STEP_SETTINGS).unwrap();
            let h = insert_cm_lancet(&mut world, &linkage, &linkage.design.flexures, &cfg, Pose::identity()).unwrap();
            for i in 1..=steps {
                apply_input(&mut world, &h, STROKE.command_at(i as f64 * 0.5e-6), cfg.drive_stiffness_n_per_m, cfg.drive_force_limit_mn).unwrap();
                step_cm(&mut world, &h).unwrap();
            }
            black_box(world.time_us)
        })
    });
    g.finish();
}

criterion_group!(benches, static_paths, strokes);
