//! The deformable plaque's cost: one caller step (its substeps) and one 50-µm scraping pass of 2000
//! steps of 2.5 µs (the default stroke's tip path and timing) at h = 2, 1 and 0.5 µm, on a wall
//! window like the default scene's (200 µm of fibrous-like plaque on 200 µm of media, fine zone
//! 70 µm × 10 µm). Prints nodes, triangles, memory, substeps and µs per substep.

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, Criterion};
use microlancet::plaque::{BottomSupport, EndSupport, LayerWindow, MeshSpec, PlaqueSolid, SolidMaterial, TimeSpec, Tool, ToolShape};
use parry2d_f64::math::Pose;

const STEP_US: f64 = 2.5;
const STEPS: usize = 2000;
const PATH_UM: f64 = 50.0;

fn window() -> LayerWindow {
    let plaque = SolidMaterial { youngs_modulus_mpa: 0.5, poisson_ratio: 0.45, density_kg_per_m3: 1050.0, fracture_energy_j_per_m2: 1.0, failure_strain: 0.25 };
    let media = SolidMaterial { youngs_modulus_mpa: 1.0, poisson_ratio: 0.45, density_kg_per_m3: 1050.0, fracture_energy_j_per_m2: 50.0, failure_strain: 0.21 };
    LayerWindow {
        wall_um: vec![[0.0, 0.0], [600.0, 0.0]],
        inward_normals: vec![[0.0, 1.0], [0.0, 1.0]],
        s_range_um: [100.0, 500.0],
        plaque_profile_um: vec![[0.0, 200.0], [600.0, 200.0]],
        plaque,
        media,
        media_thickness_um: 200.0,
        fine_zone_s_um: [265.0, 335.0],
        fine_depth_um: 10.0,
        bottom: BottomSupport::Pinned,
        ends: EndSupport::Pinned,
    }
}

/// The tip (a 2 µm ball) on a shallow arc 1 µm deep over 50 µm, `k` of STEPS.
fn tip(k: usize) -> [f64; 2] {
    let u = k as f64 / STEPS as f64;
    let x = 275.0 + PATH_UM * u;
    [x, 200.0 + 2.0 + 0.3 - 1.3 * (std::f64::consts::PI * u).sin()]
}

fn tools(k: usize) -> Vec<Tool> {
    let (a, b) = (tip(k), tip(k + 1));
    vec![Tool {
        id: 1,
        shape: ToolShape::Ball { radius_um: 2.0 },
        pose_start: Pose::translation(a[0], a[1]),
        pose_end: Pose::translation(b[0], b[1]),
        friction: 0.1,
        cuts: true,
        push_limit_un: f64::INFINITY,
    }]
}

fn solid(h: f64) -> PlaqueSolid {
    let time = TimeSpec::new(STEP_US, PATH_UM / (STEPS as f64 * STEP_US));
    PlaqueSolid::new(&window(), &MeshSpec::new(h), &time, 30.0).expect("bench window")
}

fn plaque_bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("plaque");
    g.sample_size(10);
    for h in [2.0, 1.0, 0.5] {
        let mut s = solid(h);
        let d = s.diagnostics();
        // Warm the solid into the cut (a quarter of the pass), then time single steps there.
        for k in 0..STEPS / 4 {
            s.step(&tools(k)).expect("step");
        }
        let t0 = Instant::now();
        let n = 20;
        for k in STEPS / 4..STEPS / 4 + n {
            s.step(&tools(k)).expect("step");
        }
        let per_step = t0.elapsed().as_secs_f64() / n as f64;
        eprintln!(
            "h = {h} µm: {} nodes, {} triangles, {:.1} MB, {} substeps of {:.4} µs, max mass scale {:.0} (mean {:.1}), Mach {:.3}; {:.1} µs per substep, {:.2} s per 2000-step stroke",
            d.nodes,
            d.triangles,
            d.memory_bytes as f64 / 1e6,
            d.substeps,
            d.substep_us,
            d.mass_scale,
            d.mean_mass_scale,
            d.design_mach,
            1e6 * per_step / d.substeps as f64,
            per_step * STEPS as f64
        );
        let mut k = STEPS / 4 + n;
        g.bench_function(format!("one 2.5 µs step while cutting, h = {h} µm ({} substeps)", d.substeps), |b| {
            b.iter(|| {
                k = if k + 1 >= STEPS { STEPS / 4 } else { k + 1 };
                black_box(s.step(&tools(k)).expect("step"))
            })
        });
    }
    for h in [2.0, 1.0] {
        g.bench_function(format!("one 50 µm pass, 2000 steps, h = {h} µm"), |b| {
            b.iter(|| {
                let mut s = solid(h);
                for k in 0..STEPS {
                    black_box(s.step(&tools(k)).expect("step"));
                }
                black_box(s.finish_cut())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, plaque_bench);
