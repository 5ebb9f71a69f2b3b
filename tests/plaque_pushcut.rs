//! Push-cut threshold: a wedge pressed into the surface with 0.9 G_c t only indents (no crack, no
//! removal); with 1.2 G_c t it cuts in (the groove deepens below the surface).

use crate::plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, TimeSpec, Tool};
use plaque_support::{material, tool, wedge, Layer};

const T_PLAQUE: f64 = 10.0;

/// Presses a 20° wedge on the surface at x = 40 µm with a force servo holding `load` µN; returns
/// (mean force over the last 200 steps, deepest reference groove below the surface, cut flag).
fn press(load: f64) -> (f64, f64, bool) {
    let m = material(1.0, 0.3, 1.0);
    let layer =
        Layer { width: 80.0, t_um: T_PLAQUE, media_um: 10.0, plaque: m, media: m, fine_x: [30.0, 50.0], fine_depth: 4.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let time = TimeSpec { max_mach: 0.05, ..TimeSpec::new(1.0, 0.02) };
    let mut solid = layer.solid(&MeshSpec::new(0.5), &time);
    let blade = wedge(20.0, 6.0);
    let mut y = T_PLAQUE + 0.05;
    let mut reports = Vec::new();
    for _ in 0..1200 {
        let pushed = reports.last().map(|r: &microlancet::plaque::StepReport| r.tools[0].force_un[1]).unwrap_or(0.0);
        let next = y - (5e-4 * (load - pushed)).clamp(-0.02, 0.02);
        // The servo pushes with `load` at most: that is its drive's limit.
        let servo = Tool { push_limit_un: load, ..tool(1, &blade, [40.0, y], [40.0, next], 0.0, true) };
        reports.push(solid.step(&[servo]).expect("step"));
        y = next;
    }
    let tail = &reports[reports.len() - 200..];
    let f = tail.iter().map(|r| r.tools[0].force_un[1]).sum::<f64>() / tail.len() as f64;
    let cutting = reports.iter().any(|r| r.tools[0].cutting && r.tools[0].cutting_force_un != [0.0, 0.0]) || reports.last().is_some_and(|r| r.depth_of_cut_um > 0.0);
    (f, reports.last().map(|r| r.depth_of_cut_um).unwrap_or(0.0), cutting)
}

#[test]
fn below_g_c_t_a_pressed_wedge_indents_above_it_cuts_in() {
    let fc = 1.0 * 30.0; // G_c t, µN
    let (f_low, depth_low, cut_low) = press(0.9 * fc);
    let (f_high, depth_high, cut_high) = press(1.2 * fc);
    println!("0.9 F_c: force {f_low:.3} µN, depth of cut {depth_low:.4} µm, cut {cut_low}; 1.2 F_c: force {f_high:.3} µN, depth of cut {depth_high:.4} µm, cut {cut_high}");
    assert!((f_low / (0.9 * fc) - 1.0).abs() < 0.05, "the servo holds 0.9 F_c: {f_low}");
    assert!(depth_low == 0.0 && !cut_low, "no cut below F_c");
    assert!(depth_high > 0.05, "the wedge cuts in above F_c: depth {depth_high}");
}
