//! Steady cutting in the sharp-blade regime: an edge moved at constant depth through a uniform layer
//! needs F/t = G_c along its motion (within 10 %; G_c + μN/t when pressed with friction), the same
//! at h and h/2 (within 5 %); it removes the area between the surface and its path; the solid's
//! energy account closes to 1e-3.

mod plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, PlaqueSolid, StepReport, TimeSpec, ToolShape};
use plaque_support::{material, ramp, tool, wedge, Layer};

const THICKNESS: f64 = 30.0;
const T_PLAQUE: f64 = 20.0;
const X0: f64 = 30.0;
const DIVE: f64 = 6.0;
const SPEED: f64 = 0.05;

fn layer(gc: f64) -> Layer {
    let m = material(1.0, 0.3, gc);
    Layer { width: 120.0, t_um: T_PLAQUE, media_um: 20.0, plaque: m, media: m, fine_x: [20.0, 100.0], fine_depth: 6.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned }
}

/// The cutting point's height: from 0.3 µm above the surface at X0 down to `depth` below it over DIVE µm.
fn edge_height(x: f64, depth: f64) -> f64 {
    T_PLAQUE + 0.3 - (depth + 0.3) * ramp((x - X0) / DIVE)
}

struct Run {
    reports: Vec<StepReport>,
    xs: Vec<f64>,
    solid: PlaqueSolid,
}

/// Moves a cutting tool (cutting point `edge_offset` below its origin) along +x at SPEED for
/// `length` µm past X0 at depth `depth`; `press` replaces the prescribed height by a force servo.
fn cut(shape: &ToolShape, edge_offset: f64, h: f64, gc: f64, mu: f64, depth: f64, length: f64, press: Option<f64>) -> Run {
    let time = TimeSpec { max_mach: 0.05, ..TimeSpec::new(1.0, SPEED) };
    let mut solid = layer(gc).solid(&MeshSpec::new(h), &time);
    let steps = (length / SPEED) as usize;
    let (mut reports, mut xs): (Vec<StepReport>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut y = edge_height(X0, depth) + edge_offset;
    for k in 0..steps {
        let x = X0 + SPEED * k as f64;
        let y_next = match (press, reports.last()) {
            // Force servo on the height: move down while the solid pushes up less than the target.
            (Some(p), Some(r)) => y - 2e-3 * (p - r.tools[0].force_un[1]).clamp(-20.0, 20.0),
            (Some(_), None) => y,
            (None, _) => edge_height(x + SPEED, depth) + edge_offset,
        };
        reports.push(solid.step(&[tool(1, shape, [x, y], [x + SPEED, y_next], mu, true)]).expect("step"));
        xs.push(x + SPEED);
        y = y_next;
    }
    Run { reports, xs, solid }
}

/// Mean force on the tool (x, y) and normal-force magnitude over the steps with x in [a, b].
fn mean_load(run: &Run, a: f64, b: f64) -> ([f64; 2], f64) {
    let sel: Vec<&StepReport> = run.reports.iter().zip(&run.xs).filter(|(_, x)| **x >= a && **x <= b).map(|(r, _)| r).collect();
    let n = sel.len() as f64;
    let f = sel.iter().fold([0.0, 0.0], |s, r| [s[0] + r.tools[0].force_un[0] / n, s[1] + r.tools[0].force_un[1] / n]);
    (f, sel.iter().map(|r| r.tools[0].normal_force_magnitude_un).sum::<f64>() / n)
}

/// Area between the flat surface and the edge's prescribed path from X0 to `x_end`, µm² (trapezoids).
fn path_area(depth: f64, x_end: f64) -> f64 {
    let n = 20_000;
    let dx = (x_end - X0) / n as f64;
    (0..n).map(|k| (T_PLAQUE - edge_height(X0 + (k as f64 + 0.5) * dx, depth)).max(0.0) * dx).sum()
}

#[test]
fn a_ball_tip_cuts_at_g_c_per_unit_thickness_at_h_and_h_over_2() {
    let (gc, depth) = (1.0, 2.0);
    let ball = ToolShape::Ball { radius_um: 2.0 };
    let mut forces = Vec::new();
    for h in [1.0, 0.5] {
        let mut run = cut(&ball, 2.0, h, gc, 0.0, depth, 56.0, None);
        let (f, n) = mean_load(&run, 45.0, 85.0);
        let x_end = *run.xs.last().unwrap();
        let debris = run.solid.finish_cut();
        let reported: f64 = run.reports.iter().map(|r| r.removed_area_um2).sum::<f64>();
        let removed: f64 = debris.iter().map(|d| d.area_um2).sum();
        let e = run.solid.energies();
        println!(
            "h = {h}: F/t = {:.4} J/m² (G_c = {gc}), N = {n:.3} µN, removed {removed:.3} µm² (path {:.3}), debris {:?}, energy residual {:.2e}",
            -f[0] / THICKNESS,
            path_area(depth, x_end),
            debris.iter().map(|d| d.area_um2).collect::<Vec<_>>(),
            e.residual_rel
        );
        assert!((-f[0] / THICKNESS / gc - 1.0).abs() < 0.10, "h = {h}: F/t = {} vs G_c = {gc}", -f[0] / THICKNESS);
        assert!((removed / path_area(depth, x_end) - 1.0).abs() < 0.03, "h = {h}: removed {removed} vs path area {}", path_area(depth, x_end));
        // The debris piece holds the area reported step by step plus the last groove flushed at finish_cut (< h/20 long).
        assert!(removed >= reported && removed - reported < 0.05 * h * depth + 1e-9, "debris {removed} vs reported {reported}");
        assert!(e.residual_rel < 1e-3, "h = {h}: energy residual {}", e.residual_rel);
        forces.push(-f[0]);
    }
    assert!((forces[1] / forces[0] - 1.0).abs() < 0.05, "F(h) = {}, F(h/2) = {}", forces[0], forces[1]);
}

#[test]
fn a_wedge_blade_cuts_at_the_same_force() {
    let (gc, depth) = (2.0, 1.5);
    let blade = wedge(15.0, 8.0);
    let run = cut(&blade, 0.0, 1.0, gc, 0.0, depth, 40.0, None);
    let (f, _) = mean_load(&run, 45.0, 70.0);
    println!("wedge: F/t = {:.4} J/m² (G_c = {gc}), residual {:.2e}", -f[0] / THICKNESS, run.solid.energies().residual_rel);
    assert!((-f[0] / THICKNESS / gc - 1.0).abs() < 0.10);
    assert!(run.solid.energies().residual_rel < 1e-3);
}

#[test]
fn a_pressed_tool_adds_coulomb_friction() {
    // A ball pressed on the layer with 40 µN while it cuts along x: F/t = G_c + μ N/t.
    let (gc, mu, press) = (1.0, 0.3, 40.0);
    let ball = ToolShape::Ball { radius_um: 2.0 };
    let run = cut(&ball, 2.0, 1.0, gc, mu, 0.3, 56.0, Some(press));
    let (f, n) = mean_load(&run, 50.0, 85.0);
    let want = gc + mu * n / THICKNESS;
    println!("pressed: F/t = {:.4} J/m², G_c + μN/t = {want:.4} J/m² (N = {n:.3} µN, F_y = {:.3} µN), residual {:.2e}", -f[0] / THICKNESS, f[1], run.solid.energies().residual_rel);
    assert!(n > 0.5 * press, "the tool must bear on the cut surface: N = {n}");
    assert!((-f[0] / THICKNESS / want - 1.0).abs() < 0.10, "F/t = {} vs {want}", -f[0] / THICKNESS);
    assert!(run.solid.energies().residual_rel < 1e-3);
}
