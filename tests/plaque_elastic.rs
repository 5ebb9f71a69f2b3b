//! Elastic contact matches plane-strain elasticity: a rigid frictionless flat plate on a block on
//! rollers gives F = E/(1 − ν²) w t δ/H within 1 %; a rigid cylinder pressed into a thick block gives
//! the 2-D Hertz half-width a = √(4 P' R/(π E*)) and peak pressure p₀ = 2 P'/(π a) within 5 %.

use crate::plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, TimeSpec, ToolShape};
use plaque_support::{drive, material, ramp, rectangle, tool, Layer};

const THICKNESS: f64 = 30.0;

fn plate_force(nu: f64, h: f64) -> (f64, f64) {
    let e = 1.0;
    let m = material(e, nu, 0.0);
    let (width, t_plaque, t_media) = (40.0, 12.0, 8.0);
    let layer =
        Layer { width, t_um: t_plaque, media_um: t_media, plaque: m, media: m, fine_x: [0.0, width], fine_depth: 4.0, bottom: BottomSupport::Rollers, ends: EndSupport::Free };
    let height = t_plaque + t_media;
    let delta = 1e-3 * height;
    let time = TimeSpec { substeps: Some(20), ..TimeSpec::new(1.0, 1e-3) };
    let mut solid = layer.solid(&MeshSpec::new(h), &time);
    let plate = rectangle(-30.0, 30.0, 0.0, 5.0);
    let (ramp_steps, hold_steps) = (300, 300);
    let y = |k: usize| t_plaque - delta * ramp(k as f64 / ramp_steps as f64);
    let reports = drive(&mut solid, ramp_steps + hold_steps, |k| vec![tool(1, &plate, [20.0, y(k)], [20.0, y(k + 1)], 0.0, false)]);
    let tail = &reports[reports.len() - 100..];
    let f = tail.iter().map(|r| r.tools[0].force_un[1]).sum::<f64>() / tail.len() as f64;
    let want = e / (1.0 - nu * nu) * width * THICKNESS * delta / height;
    (f, want)
}

#[test]
fn flat_plate_on_a_block_gives_the_plane_strain_modulus() {
    for nu in [0.3, 0.45] {
        let (f, want) = plate_force(nu, 1.0);
        println!("ν = {nu}: plate force {f:.5} µN, E/(1−ν²) w t δ/H = {want:.5} µN, error {:+.3} %", 100.0 * (f / want - 1.0));
        assert!((f / want - 1.0).abs() < 0.01, "ν = {nu}: {f} vs {want}");
    }
}

/// 2-D Hertz: a cylinder of radius R pressed with P' per unit thickness on a half-plane of E*.
fn hertz(p_line: f64, r: f64, e_star: f64) -> (f64, f64) {
    let a = (4.0 * p_line * r / (std::f64::consts::PI * e_star)).sqrt();
    (a, 2.0 * p_line / (std::f64::consts::PI * a))
}

#[test]
fn cylinder_on_a_thick_block_gives_the_hertz_half_width_and_peak_pressure() {
    let (e, nu, r) = (1.0, 0.3, 100.0);
    let m = material(e, nu, 0.0);
    let (width, depth, h) = (200.0, 100.0, 0.25);
    let layer = Layer { width, t_um: depth, media_um: 0.0, plaque: m, media: m, fine_x: [90.0, 110.0], fine_depth: 2.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let time = TimeSpec { substeps: Some(10), ..TimeSpec::new(1.0, 1e-3) };
    let mut solid = layer.solid(&MeshSpec::new(h), &time);
    let ball = ToolShape::Ball { radius_um: r };
    let press = 0.1; // µm below the first touch
    let (ramp_steps, hold_steps) = (600, 600);
    let yc = |k: usize| depth + r - press * ramp(k as f64 / ramp_steps as f64);
    let reports = drive(&mut solid, ramp_steps + hold_steps, |k| vec![tool(1, &ball, [100.0, yc(k)], [100.0, yc(k + 1)], 0.0, false)]);
    let tail = &reports[reports.len() - 100..];
    let p_total = tail.iter().map(|r| r.tools[0].force_un[1]).sum::<f64>() / tail.len() as f64;
    let last = &reports[reports.len() - 1].tools[0];
    // Contact half-width: the outermost contact points; pressure: nodal force over its tributary length.
    let mut pts: Vec<(f64, f64)> = last.contacts.iter().map(|c| (c.point_um[0] - 100.0, (c.force_un[0].powi(2) + c.force_un[1].powi(2)).sqrt())).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let a_meas = 0.5 * (pts.last().unwrap().0 - pts[0].0) + 0.5 * h;
    let p_peak = pts.iter().map(|(_, f)| f / (h * THICKNESS)).fold(0.0, f64::max);
    let (a_h, p0_h) = hertz(p_total / THICKNESS, r, e / (1.0 - nu * nu));
    println!("P = {p_total:.4} µN, a = {a_meas:.3} µm (Hertz {a_h:.3}), p_peak = {p_peak:.5} MPa (Hertz {p0_h:.5}), {} contact nodes", pts.len());
    assert!((a_meas / a_h - 1.0).abs() < 0.05, "half-width {a_meas} vs Hertz {a_h}");
    assert!((p_peak / p0_h - 1.0).abs() < 0.05, "peak pressure {p_peak} vs Hertz {p0_h}");
}
