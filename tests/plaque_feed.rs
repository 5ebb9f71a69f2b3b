//! A default-scene-like stroke on the plaque alone: the lancet's tip (a 2 µm ball, μ = 0.2) scrapes
//! 50 µm of lipid on media at the tip's sine speed while a 0.1 mN preload on a 20 N/m spring presses
//! it in (depth set by the force, as in `simulate`). Halving the Mach number of the mass scaling
//! (twice the substeps, a quarter of the added mass) changes the removed area and the peak tip
//! force by less than 3 % — tighter than the 30 % the old bridge rule moved the default scene; and
//! the stroke converges with the mesh (h = 2, 1, 0.5 µm: the removed area changes by less than 5 %
//! and less each time; verification tier).

use crate::plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, SolidMaterial, TimeSpec, ToolShape};
use plaque_support::{tool, Layer};

const T_PLAQUE: f64 = 20.0;
const RADIUS: f64 = 2.0;
const DT_US: f64 = 2.5;
/// The pass: x from X_START to X_START − TRAVEL over a half sine of PASS_US.
const X_START: f64 = 90.0;
const TRAVEL: f64 = 50.0;
const PASS_US: f64 = 2500.0;
/// Apposition preload, µN, and spring stiffness, µN/µm (0.1 mN, 20 N/m).
const PRELOAD_UN: f64 = 100.0;
const SPRING_UN_PER_UM: f64 = 20.0;
/// Viscous feed: the head moves at (tissue force − spring force)/C_FEED, µN·µs/µm.
const C_FEED: f64 = 2000.0;

struct Stroke {
    area_um2: f64,
    peak_force_un: f64,
    depth_um: f64,
    substeps: usize,
    mass_scale: f64,
    residual_rel: f64,
}

fn lipid() -> SolidMaterial {
    SolidMaterial { youngs_modulus_mpa: 0.28, poisson_ratio: 0.45, density_kg_per_m3: 1000.0, fracture_energy_j_per_m2: 1.0, failure_strain: 0.25 }
}

fn media() -> SolidMaterial {
    SolidMaterial { youngs_modulus_mpa: 1.0, poisson_ratio: 0.45, density_kg_per_m3: 1060.0, fracture_energy_j_per_m2: 290.0, failure_strain: 0.21 }
}

fn x_at(t_us: f64) -> f64 {
    X_START - TRAVEL * 0.5 * (1.0 - (std::f64::consts::PI * (t_us / PASS_US).min(1.0)).cos())
}

fn stroke(h: f64, mach: f64) -> Stroke {
    let layer = Layer {
        width: 120.0,
        t_um: T_PLAQUE,
        media_um: 20.0,
        plaque: lipid(),
        media: media(),
        fine_x: [25.0, 105.0],
        fine_depth: 6.0,
        bottom: BottomSupport::Pinned,
        ends: EndSupport::Pinned,
    };
    let peak_speed = std::f64::consts::PI * TRAVEL / (2.0 * PASS_US);
    let mut solid = layer.solid(&MeshSpec::new(h), &TimeSpec { max_mach: mach, ..TimeSpec::new(DT_US, peak_speed) });
    let d = solid.diagnostics();
    let ball = ToolShape::Ball { radius_um: RADIUS };
    let y0 = T_PLAQUE + RADIUS + 0.06;
    let steps = (PASS_US / DT_US).round() as usize;
    let (mut y, mut area, mut depth) = (y0, 0.0, 0.0f64);
    let mut forces = Vec::with_capacity(steps);
    for k in 0..steps {
        let (xa, xb) = (x_at(k as f64 * DT_US), x_at((k + 1) as f64 * DT_US));
        let r = solid.step(&[tool(1, &ball, [xa, y], [xb, y], 0.2, true)]).expect("step");
        let f = r.tools[0].force_un;
        forces.push(f);
        area += r.removed_area_um2;
        depth = depth.max(r.depth_of_cut_um);
        // Head: the spring pushes the tip toward the wall (−y) with P − k·(advance), the tissue back.
        let spring = PRELOAD_UN - SPRING_UN_PER_UM * (y0 - y);
        y += DT_US * (f[1] - spring) / C_FEED;
    }
    solid.finish_cut();
    // Peak of the force averaged over 40 steps (≈ 1 µm of travel at the peak speed).
    let peak = forces
        .windows(40)
        .map(|w| {
            let s = w.iter().fold([0.0, 0.0], |a, f| [a[0] + f[0], a[1] + f[1]]);
            (s[0] * s[0] + s[1] * s[1]).sqrt() / 40.0
        })
        .fold(0.0, f64::max);
    Stroke { area_um2: area, peak_force_un: peak, depth_um: depth, substeps: d.substeps, mass_scale: d.mass_scale, residual_rel: solid.energies().residual_rel }
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn halving_the_mach_number_of_the_mass_scaling_changes_neither_area_nor_force() {
    let runs: Vec<(f64, Stroke)> = [0.1, 0.05, 0.025].iter().map(|m| (*m, stroke(1.0, *m))).collect();
    for (m, s) in &runs {
        println!(
            "Mach {m}: {} substeps, mass scale {:.0}, removed {:.3} µm², depth {:.3} µm, peak force {:.3} µN, residual {:.2e}",
            s.substeps, s.mass_scale, s.area_um2, s.depth_um, s.peak_force_un, s.residual_rel
        );
    }
    let (base, fine) = (&runs[1].1, &runs[2].1);
    assert!(base.area_um2 > 1.0, "the stroke cut nothing");
    // Measured at 98c1baa: 205.87 / 202.56 / 199.57 µm² and 58.33 / 58.45 / 58.53 µN at Mach 0.1 /
    // 0.05 / 0.025 (Mach 0.05 → 0.025: 1.5 % and 0.13 %). Three strokes at h = 1 µm, about 8 s of CPU.
    assert!(rel(fine.area_um2, base.area_um2) < 0.03, "removed area {} vs {} µm²", fine.area_um2, base.area_um2);
    assert!(rel(fine.peak_force_un, base.peak_force_un) < 0.03, "peak force {} vs {} µN", fine.peak_force_un, base.peak_force_un);
}

#[test]
#[ignore = "verification tier: three 50 µm strokes at h = 2, 1, 0.5 µm, 38 s here (18 s of CPU); measured at 98c1baa removed area 190.27 / 202.56 / 196.08 µm² (changes 6.5 % then 3.2 %, criterion 5 %), peak force 59.52 / 58.45 / 57.40 µN (1.80 % then 1.80 %); it was open at 178.44 / 201.18 / 190.74 µm² (5.2 %)"]
fn the_stroke_converges_with_the_mesh() {
    let runs: Vec<(f64, Stroke)> = [2.0, 1.0, 0.5].iter().map(|h| (*h, stroke(*h, 0.05))).collect();
    for (h, s) in &runs {
        println!(
            "h = {h}: {} substeps, removed {:.3} µm², depth {:.3} µm, peak force {:.3} µN, residual {:.2e}",
            s.substeps, s.area_um2, s.depth_um, s.peak_force_un, s.residual_rel
        );
    }
    let a: Vec<f64> = runs.iter().map(|(_, s)| s.area_um2).collect();
    let f: Vec<f64> = runs.iter().map(|(_, s)| s.peak_force_un).collect();
    let (da1, da2, df1, df2) = (rel(a[1], a[0]), rel(a[2], a[1]), rel(f[1], f[0]), rel(f[2], f[1]));
    println!("area changes {da1:.4} then {da2:.4}; force changes {df1:.4} then {df2:.4}");
    assert!(da2 <= da1 && da2 < 0.05, "removed area {a:?} µm²");
    assert!(df2 <= df1 + 0.005 && df2 < 0.05, "peak force {f:?} µN");
}
