//! Cutting simulation speed: one stroke of the default scene at the plaque resolutions of the
//! convergence study (mesh 2, 1 and 0.5 µm), recording off, and at the default resolution with
//! a recording to file; the same strokes at 2 and 1 µm with the quasi-static tissue solver, in the
//! same run (`cargo bench -- cutting`).

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, Criterion};
use microlancet::cutting::{self, NoObserver};
use microlancet::record::{RecordTarget, Recorder, RecordingObserver};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

/// The default scene cut to one stroke, with no outputs, at plaque resolution `mesh_um`.
fn one_stroke(mesh_um: f64) -> Scene {
    one_stroke_with(mesh_um, "explicit")
}

/// The same with the tissue solver `solver`.
fn one_stroke_with(mesh_um: f64, solver: &str) -> Scene {
    let mut out = String::new();
    for line in DEFAULT_SCENE_TOML.lines() {
        let l = line.trim_start();
        if l.starts_with("strokes =") {
            out.push_str("strokes = 1\n");
        } else if l.starts_with("mesh_um =") {
            out.push_str(&format!("mesh_um = {mesh_um}\nsolver = \"{solver}\"\n"));
        } else if !(l.starts_with("recording =") || l.starts_with("summary =") || l.starts_with("csv =")) {
            out.push_str(line);
            out.push('\n');
        }
    }
    Scene::from_toml_str(&out, Path::new("bench.toml")).expect("bench scene")
}

fn cutting_bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("cutting");
    g.sample_size(10);
    for mesh in [2.0, 1.0, 0.5] {
        let scene = one_stroke(mesh);
        g.bench_function(format!("default scene, one stroke, plaque mesh {mesh} µm, no recording"), |b| {
            b.iter(|| {
                let mut s = Vec::new();
                black_box(cutting::simulate(&scene, &mut NoObserver, &mut s).expect("runs"))
            })
        });
    }
    for mesh in [2.0, 1.0] {
        let scene = one_stroke_with(mesh, "quasi-static");
        g.bench_function(format!("default scene, one stroke, plaque mesh {mesh} µm, quasi-static solver, no recording"), |b| {
            b.iter(|| {
                let mut s = Vec::new();
                black_box(cutting::simulate(&scene, &mut NoObserver, &mut s).expect("runs"))
            })
        });
    }
    let scene = one_stroke(1.0);
    let dir = std::env::temp_dir().join("microlancet-bench");
    g.bench_function("default scene, one stroke, plaque mesh 1 µm, recording to file", |b| {
        b.iter(|| {
            let mut rec = Recorder::open(&RecordTarget::File(dir.join("bench.rrd")), "bench").expect("recorder");
            let mut s = Vec::new();
            let out = {
                let mut obs = RecordingObserver::new(&mut rec, None);
                cutting::simulate(&scene, &mut obs, &mut s).expect("runs")
            };
            rec.finish().expect("finish");
            black_box(out)
        })
    });
    g.finish();
}

criterion_group!(benches, cutting_bench);
