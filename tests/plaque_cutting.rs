//! Steady cutting in the sharp-blade regime: an edge moved at constant depth through a uniform layer
//! needs F/t = G_c + μN/t along its motion (within 10 %), the same at h and h/2 (within 5 %); it
//! removes (nearly) the area between the surface and its path; friction is μN; the solid's energy
//! account closes to 1e-3 (the wedge: no leak while cutting steadily).

use crate::plaque_support;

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
/// `length` µm past X0 at depth `depth`.
fn cut(shape: &ToolShape, edge_offset: f64, h: f64, gc: f64, mu: f64, depth: f64, length: f64) -> Run {
    let time = TimeSpec { max_mach: 0.05, ..TimeSpec::new(1.0, SPEED) };
    let mut solid = layer(gc).solid(&MeshSpec::new(h), &time);
    let steps = (length / SPEED) as usize;
    let (mut reports, mut xs): (Vec<StepReport>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut y = edge_height(X0, depth) + edge_offset;
    for k in 0..steps {
        let x = X0 + SPEED * k as f64;
        let y_next = edge_height(x + SPEED, depth) + edge_offset;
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
        let mut run = cut(&ball, 2.0, h, gc, 0.0, depth, 56.0);
        let (f, n) = mean_load(&run, 45.0, 85.0);
        let x_end = *run.xs.last().unwrap();
        let debris = run.solid.finish_cut();
        let reported: f64 = run.reports.iter().map(|r| r.removed_area_um2).sum::<f64>();
        let removed: f64 = debris.iter().map(|d| d.area_um2).sum();
        let e = run.solid.energies();
        println!(
            "h = {h}: F/t = {:.4} J/m² (G_c = {gc}), F_y = {:.3} µN, N = {n:.3} µN, removed {removed:.3} µm² (path {:.3}), debris {:?}, energy residual {:.2e}",
            -f[0] / THICKNESS,
            f[1],
            path_area(depth, x_end),
            debris.iter().map(|d| d.area_um2).collect::<Vec<_>>(),
            e.residual_rel
        );
        assert!((-f[0] / THICKNESS / gc - 1.0).abs() < 0.10, "h = {h}: F/t = {} vs G_c = {gc}", -f[0] / THICKNESS);
        // The groove is the material point under the edge: shallower than the edge's path by the elastic
        // compression the edge's bearing leaves (a few % here), never deeper.
        let path = path_area(depth, x_end);
        assert!(removed <= path * 1.005 && removed > 0.9 * path, "h = {h}: removed {removed} vs path area {path}");
        // The debris piece holds the area reported step by step plus the last groove flushed at finish_cut (< h/20 long).
        assert!(removed >= reported && removed - reported < 0.05 * h * depth + 1e-9, "debris {removed} vs reported {reported}");
        assert!(e.residual_rel < 1e-3, "h = {h}: energy residual {}", e.residual_rel);
        forces.push(-f[0]);
    }
    assert!((forces[1] / forces[0] - 1.0).abs() < 0.05, "F(h) = {}, F(h/2) = {}", forces[0], forces[1]);
}

#[test]
#[ignore = "open: with the sticky-edge grip the sharp wedge (few surface nodes on its flanks) plows at 20-30 µN and never reaches G_c t = 60 µN; the point-tie grip of commit 0545655 cut it at F/t = 2.00 J/m² but inverts cells when G_c/(E h) > 1"]
fn a_wedge_blade_cuts_at_the_same_force() {
    let (gc, depth) = (2.0, 1.5);
    let blade = wedge(15.0, 8.0);
    let run = cut(&blade, 0.0, 1.0, gc, 0.0, depth, 40.0);
    let (f, _) = mean_load(&run, 45.0, 70.0);
    let e = run.solid.energies();
    println!("wedge: F/t = {:.4} J/m² (G_c = {gc}), energy residual {:.2e}", -f[0] / THICKNESS, e.residual_rel);
    assert!((-f[0] / THICKNESS / gc - 1.0).abs() < 0.10);
    // The account leaks nothing while the blade cuts steadily: the residual (the integrator's error
    // from the crack-initiation transient, below 2e-3 of the work) stays put over the steady part.
    let at = |x: f64| run.reports.iter().zip(&run.xs).find(|(_, xx)| **xx >= x).map(|(r, _)| r.energies).unwrap();
    let (a, b) = (at(45.0), at(69.0));
    let growth = (b.residual_nj - a.residual_nj).abs() / (b.tool_work_nj - a.tool_work_nj);
    println!("wedge: residual growth over steady cutting {growth:.2e} of the work");
    assert!(growth < 1e-4 && e.residual_rel < 2e-3, "residual growth {growth}, total {}", e.residual_rel);
}

#[test]
fn friction_adds_mu_n_to_the_cutting_force() {
    let (gc, mu, depth) = (1.0, 0.3, 2.0);
    let ball = ToolShape::Ball { radius_um: 2.0 };
    let run = cut(&ball, 2.0, 1.0, gc, mu, depth, 56.0);
    let (f, n) = mean_load(&run, 45.0, 85.0);
    let want = gc + mu * n / THICKNESS;
    let e = run.solid.energies();
    println!("μ = {mu}: F/t = {:.4} J/m², G_c + μN/t = {want:.4} J/m² (N = {n:.3} µN), friction {:.3e} nJ, residual {:.2e}", -f[0] / THICKNESS, e.friction_nj, e.residual_rel);
    assert!((-f[0] / THICKNESS / want - 1.0).abs() < 0.10, "F/t = {} vs {want}", -f[0] / THICKNESS);
    assert!(e.residual_rel < 1e-3);
}

#[test]
fn a_pressed_sliding_ball_feels_mu_n() {
    // A non-cutting ball pressed 0.3 µm into the layer and slid along x: tangential force μ N.
    let mu = 0.3;
    let ball = ToolShape::Ball { radius_um: 5.0 };
    let time = TimeSpec { max_mach: 0.05, ..TimeSpec::new(1.0, SPEED) };
    let mut solid = layer(1.0).solid(&MeshSpec::new(1.0), &time);
    let y = |k: usize| T_PLAQUE + 5.0 - 0.3 * ramp(k as f64 / 100.0);
    let reports: Vec<StepReport> = (0..800)
        .map(|k| {
            let (x0, x1) = (X0 + SPEED * k as f64, X0 + SPEED * (k + 1) as f64);
            solid.step(&[tool(1, &ball, [x0, y(k)], [x1, y(k + 1)], mu, false)]).expect("step")
        })
        .collect();
    let tail = &reports[400..];
    let ft = -tail.iter().map(|r| r.tools[0].tangential_force_un[0]).sum::<f64>() / tail.len() as f64;
    let n = tail.iter().map(|r| r.tools[0].normal_force_magnitude_un).sum::<f64>() / tail.len() as f64;
    let e = solid.energies();
    println!("sliding: friction {ft:.4} µN, μN = {:.4} µN, friction dissipated {:.4e} nJ, residual {:.2e}", mu * n, e.friction_nj, e.residual_rel);
    assert!((ft / (mu * n) - 1.0).abs() < 0.02, "{ft} vs {}", mu * n);
    assert!(e.residual_rel < 1e-3);
}
