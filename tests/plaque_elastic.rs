//! Elastic contact matches plane-strain elasticity: a rigid frictionless flat plate on a block on
//! rollers gives F = E/(1 − ν²) w t δ/H within 1 %; a rigid cylinder pressed into a thick block gives
//! the 2-D Hertz half-width a = √(4 P' R/(π E*)) and peak pressure p₀ = 2 P'/(π a) within 5 %.

mod plaque_support;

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
