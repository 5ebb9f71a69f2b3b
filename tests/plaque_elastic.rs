//! Elastic contact matches plane-strain elasticity: a rigid frictionless flat plate on a block on
//! rollers gives F = E/(1 − ν²) w t δ/H within 1 %; a rigid cylinder pressed into a thick block gives
//! the 2-D Hertz half-width a = √(4 P' R/(π E*)) and peak pressure p₀ = 2 P'/(π a) within 1 % at
//! ν = 0.3 and 0.45, where plane stress would move them by 4.8 / 4.6 % and 12.0 / 10.7 %.

use crate::plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, TimeSpec};
use plaque_support::{cylinder_press, drive, hertz, material, ramp, rectangle, tool, Layer, CYLINDER_R_UM, CYLINDER_X_UM};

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
        // Measured +0.06 % (ν = 0.3) and +0.12 % (ν = 0.45); a plane-stress modulus would be 9.9 % /
        // 25 % low, a missing or doubled Poisson coupling more.
        assert!((f / want - 1.0).abs() < 2.5e-3, "ν = {nu}: {f} vs {want}");
    }
}

/// Measured half-widths (outermost contacts, and 2√(second moment of the contact forces), which for
/// Hertz's semi-ellipse is a) and peak pressure of a cylinder (R = 100 µm) pressed 0.1 µm into a thick
/// block of E = 1 MPa, Poisson ratio `nu`, with the plane-strain Hertz values: (a_edge, a_moment, a_H, p_peak, p0_H).
fn hertz_press(nu: f64) -> (f64, f64, f64, f64, f64) {
    let (e, r, h) = (1.0, CYLINDER_R_UM, 0.25);
    let (_, reports) = cylinder_press(material(e, nu, 0.0), h);
    let tail = &reports[reports.len() - 100..];
    let p_total = tail.iter().map(|r| r.tools[0].force_un[1]).sum::<f64>() / tail.len() as f64;
    let last = &reports[reports.len() - 1].tools[0];
    // Contact half-width: the outermost contact points; pressure: nodal force over its tributary length.
    let mut pts: Vec<(f64, f64)> = last.contacts.iter().map(|c| (c.point_um[0] - CYLINDER_X_UM, (c.force_un[0].powi(2) + c.force_un[1].powi(2)).sqrt())).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let a_edge = 0.5 * (pts.last().unwrap().0 - pts[0].0) + 0.5 * h;
    let (sum_f, sum_fx) = pts.iter().fold((0.0, 0.0), |(s, sx), (x, f)| (s + f, sx + f * x));
    let xc = sum_fx / sum_f;
    let a_moment = 2.0 * (pts.iter().map(|(x, f)| f * (x - xc).powi(2)).sum::<f64>() / sum_f).sqrt();
    let p_peak = pts.iter().map(|(_, f)| f / (h * THICKNESS)).fold(0.0, f64::max);
    let (a_h, p0_h) = hertz(p_total / THICKNESS, r, e / (1.0 - nu * nu));
    println!(
        "ν = {nu}: P = {p_total:.4} µN, a = {a_edge:.4} µm (edge), {a_moment:.4} µm (moment), Hertz {a_h:.4} ({:+.2} %, {:+.2} %); p_peak = {p_peak:.6} MPa, Hertz {p0_h:.6} ({:+.2} %); {} contact nodes; plane stress would give a {:+.2} %, p₀ {:+.2} %",
        100.0 * (a_edge / a_h - 1.0),
        100.0 * (a_moment / a_h - 1.0),
        100.0 * (p_peak / p0_h - 1.0),
        pts.len(),
        100.0 * ((1.0 - nu * nu).powf(-0.5) - 1.0),
        100.0 * ((1.0 - nu * nu).sqrt() - 1.0)
    );
    (a_edge, a_moment, a_h, p_peak, p0_h)
}

/// Two presses (ν = 0.3, 0.45) of 1200 steps at h = 0.25 µm, about 4 s of CPU.
#[test]
fn cylinder_on_a_thick_block_gives_the_hertz_half_width_and_peak_pressure() {
    for nu in [0.3, 0.45] {
        let (a_edge, a_moment, a_h, p_peak, p0_h) = hertz_press(nu);
        // The outermost contact node only resolves a to the mesh: within h/2 (0.125 µm, 5.5 %).
        assert!((a_edge - a_h).abs() < 0.5 * 0.25 + 0.01, "ν = {nu}: half-width {a_edge} vs Hertz {a_h}");
        assert!((a_moment / a_h - 1.0).abs() < HERTZ_TOL, "ν = {nu}: moment half-width {a_moment} vs Hertz {a_h}");
        assert!((p_peak / p0_h - 1.0).abs() < HERTZ_TOL, "ν = {nu}: peak pressure {p_peak} vs Hertz {p0_h}");
    }
}

/// Measured (moment half-width, peak pressure): +0.12 %, −0.32 % at ν = 0.3; +0.02 %, −0.00 % at
/// ν = 0.45. 1 % sits outside that and inside plane stress's shift of a (+4.8 %, +12.0 %) and of
/// p₀ (−4.6 %, −10.7 %). The outermost contact (edge) estimate is quantized by the mesh
/// (+0.08 %, +4.80 %) and is held to h/2 only.
const HERTZ_TOL: f64 = 0.01;
