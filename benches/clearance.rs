//! Clearance checks per second: one pose against the walls of the default scene, the whole
//! analytic sweep of the default scene, and a small parameter sweep (rayon over all cores).

use criterion::{criterion_group, Criterion, Throughput};
use microlancet::clearance::{analytic_sweep, clearance_of_pose, sweep, SweepSpec};
use microlancet::scene::{JointPoints, Scene};
use std::hint::black_box;

fn clearance(c: &mut Criterion) {
    let scene = Scene::default_scene();
    let linkage = &scene.device.linkage;
    let transform = scene.vessel_from_seed();
    // Seeded inputs: 64 poses evenly over the stroke.
    let poses: Vec<JointPoints> = (0..64).map(|k| JointPoints::from(&linkage.pose(-scene.stroke.amplitude_um * k as f64 / 63.0).expect("pose"))).collect();
    let mut g = c.benchmark_group("clearance");
    g.throughput(Throughput::Elements(poses.len() as u64));
    g.bench_function("clearance_of_pose, 64 poses", |b| {
        b.iter(|| {
            for j in &poses {
                black_box(clearance_of_pose(&scene.lumen, j, &transform, scene.device.link_width_um, scene.device.tip_radius_um));
            }
        })
    });
    let samples = 1001;
    g.throughput(Throughput::Elements((samples * scene.stroke.strokes as usize) as u64));
    g.bench_function("analytic_sweep default scene, 1001 du x 5 feeds", |b| b.iter(|| black_box(analytic_sweep(&scene, linkage, samples).expect("sweep"))));
    let spec = SweepSpec { diameters_um: vec![1700.0, 1900.0, 2100.0], offsets_x_um: vec![400.0, 462.3], amplitudes_um: vec![10.0, 17.0], samples: 101, required_margin_um: 20.0 };
    g.throughput(Throughput::Elements(12));
    g.sample_size(10);
    g.bench_function("sweep 3 diameters x 2 offsets x 2 amplitudes + largest safe stroke", |b| b.iter(|| black_box(sweep(&scene, &spec).expect("sweep"))));
    g.finish();
}

criterion_group!(benches, clearance);
