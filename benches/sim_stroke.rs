//! Rapier lancet throughput: steps per second under a position program, and the wall time of one
//! verified 20 µm stroke (`sim::verify`: the 4 ms stroke plus the force-driven run).

use criterion::{criterion_group, Criterion, Throughput};
use microlancet::kinematics::Linkage;
use microlancet::sim::{apply_input, insert_lancet, step_lancet, verify, InputCommand, LancetConfig, LancetWorld, StepSettings, VerifyConfig};
use rapier2d_f64::prelude::Pose;

fn steps(c: &mut Criterion) {
    let linkage = Linkage::paper();
    let cfg = LancetConfig::default();
    let mut world = LancetWorld::new(StepSettings::default()).unwrap();
    let h = insert_lancet(&mut world, &linkage, &cfg, Pose::identity()).unwrap();
    let mut group = c.benchmark_group("sim");
    group.throughput(Throughput::Elements(1));
    let mut i = 0u64;
    group.bench_function("lancet_step", |b| {
        b.iter(|| {
            i += 1;
            let du = -10.0 * (1.0 - (i as f64 * 1e-3).cos());
            apply_input(&mut world, &h, InputCommand::Displacement { du_um: du, rate_um_per_s: 0.0 }, cfg.drive_stiffness_n_per_m, cfg.drive_force_limit_mn).unwrap();
            step_lancet(&mut world, &h).unwrap()
        })
    });
    group.finish();
}

fn verified_stroke(c: &mut Criterion) {
    let linkage = Linkage::paper();
    let cfg = VerifyConfig::default();
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.bench_function("verified_stroke_20um", |b| b.iter(|| verify(&linkage, &cfg).unwrap().passed));
    group.finish();
}

criterion_group!(benches, steps, verified_stroke);
