//! Cutting simulation speed: one stroke of the default scene (recording off and on) and one
//! stroke of a scene with about 10,000 plaque cells.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use microlancet::cutting::{self, NoObserver};
use microlancet::record::{RecordTarget, Recorder, RecordingObserver};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};

fn one_stroke(text: &str, cell_size: Option<f64>) -> Scene {
    let mut out = String::new();
    for line in text.lines() {
        let l = line.trim_start();
        if l.starts_with("strokes =") {
            out.push_str("strokes = 1\n");
        } else if let (true, Some(size)) = (l.starts_with("cell_size_um ="), cell_size) {
            out.push_str(&format!("cell_size_um = {size}\n"));
        } else if let (true, Some(size)) = (l.starts_with("offset_x_um ="), cell_size) {
            // Keep the tip 0.06 µm from the first cell face, which lies half a cell inside the surface.
            out.push_str(&format!("offset_x_um = {}\n", 460.3 + 0.5 * (4.0 - size)));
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
    let default = one_stroke(DEFAULT_SCENE_TOML, None);
    g.bench_function(format!("default scene, one stroke, {} cells, no recording", default.cells.len()), |b| {
        b.iter(|| {
            let mut s = Vec::new();
            black_box(cutting::simulate(&default, &mut NoObserver, &mut s).expect("runs"))
        })
    });
    let dir = std::env::temp_dir().join("microlancet-bench");
    g.bench_function(format!("default scene, one stroke, {} cells, recording to file", default.cells.len()), |b| {
        b.iter(|| {
            let mut rec = Recorder::open(&RecordTarget::File(dir.join("bench.rrd")), "bench").expect("recorder");
            let mut s = Vec::new();
            let out = {
                let mut obs = RecordingObserver::new(&mut rec, None);
                cutting::simulate(&default, &mut obs, &mut s).expect("runs")
            };
            rec.finish().expect("finish");
            black_box(out)
        })
    });
    // A finer grid: about 10,000 cells in the same deposit.
    let fine = one_stroke(DEFAULT_SCENE_TOML, Some(3.0));
    g.bench_function(format!("default scene, one stroke, {} cells", fine.cells.len()), |b| {
        b.iter(|| {
            let mut s = Vec::new();
            black_box(cutting::simulate(&fine, &mut NoObserver, &mut s).expect("runs"))
        })
    });
    g.finish();
}

criterion_group!(benches, cutting_bench);
criterion_main!(benches);
