//! Steady cutting in the sharp-blade regime: an edge moved at constant depth through a uniform layer
//! needs F/t = G_c along its motion (within 2e-3 at h and h/2); a ball cutting down a slope, whose
//! rear bears on the floor it leaves (N = 15.7 µN), needs G_c t + μN along its motion once the
//! floor's normal push is taken off (within 1 %), and μN more in total than without friction
//! (within 5 %); it removes (nearly) the area between the surface and its path; a
//! pressed sliding ball feels μN; the solid's energy account closes (to 2e-5 of the work while
//! cutting; the wedge, open: no leak while cutting steadily).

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
        // Measured F/t = 0.9993 (h = 1) and 0.9992 J/m² (h = 0.5): 8e-4 off G_c. 2e-3 sits just
        // outside that and inside any resistance the sharp-blade law must not add: the floor's
        // bearing adds 0.16 % even frictionless (the descending cut below), a crack booked twice
        // 100 %, the wedge's plowing (open) tens of %.
        assert!((-f[0] / THICKNESS / gc - 1.0).abs() < 2e-3, "h = {h}: F/t = {} vs G_c = {gc}", -f[0] / THICKNESS);
        // The groove is the material point under the edge: shallower than the edge's path by the elastic
        // compression the edge's bearing leaves (a few % here), never deeper.
        let path = path_area(depth, x_end);
        assert!(removed <= path * 1.005 && removed > 0.9 * path, "h = {h}: removed {removed} vs path area {path}");
        // The debris piece holds the area reported step by step plus the last groove flushed at finish_cut (< h/20 long).
        assert!(removed >= reported && removed - reported < 0.05 * h * depth + 1e-9, "debris {removed} vs reported {reported}");
        // Measured 9.0e-6 (h = 1) and 1.2e-6 (h = 0.5) of the work; 2e-5 guards a leak of the
        // fracture energy booked (a missed crack segment of one cell is 1/56 of the work here).
        assert!(e.residual_rel < 2e-5, "h = {h}: energy residual {}", e.residual_rel);
        forces.push(-f[0]);
    }
    // Measured 1e-4 apart; 2e-3 is the tolerance on each against G_c.
    assert!((forces[1] / forces[0] - 1.0).abs() < 2e-3, "F(h) = {}, F(h/2) = {}", forces[0], forces[1]);
}

#[test]
#[ignore = "open: with the sticky-edge grip the sharp wedge (few surface nodes on its flanks) plows and never reaches G_c t = 60 µN: measured at 98c1baa F/t = 0.276 J/m² (8.3 µN) against G_c = 2, energy residual 9.2e-4; the point-tie grip of commit 0545655 cut it at F/t = 2.00 J/m² but inverts cells when G_c/(E h) > 1"]
fn open_a_wedge_blade_cuts_at_the_same_force() {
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

/// A ball of radius `r` that dives to 1 µm and then cuts down a straight path of slope `slope`
/// (depth grows `slope` µm per µm): its rear bears on the groove floor it has just cut, which rises
/// behind it, by up to r·slope²/2 (a level cut leaves the floor at the ball's lowest point, N ≈ 0).
/// Returns the run, the mean force on the tool, the mean normal-force magnitude N and the mean
/// normal part of the contact forces over x ∈ [X1 + 5, X1 + 25], and the motion's direction.
fn descending_cut(r: f64, slope: f64, mu: f64, h: f64) -> (Run, [f64; 2], f64, [f64; 2], [f64; 2]) {
    const X1: f64 = X0 + DIVE + 4.0;
    let ball = ToolShape::Ball { radius_um: r };
    let time = TimeSpec { max_mach: 0.05, ..TimeSpec::new(1.0, SPEED) };
    let m = material(1.0, 0.3, 1.0);
    let deep = Layer {
        width: 120.0,
        t_um: T_PLAQUE,
        media_um: 20.0,
        plaque: m,
        media: m,
        fine_x: [20.0, 100.0],
        fine_depth: 10.0,
        bottom: BottomSupport::Pinned,
        ends: EndSupport::Pinned,
    };
    let mut solid = deep.solid(&MeshSpec::new(h), &time);
    let edge = |x: f64| edge_height(x, 1.0) - slope * (x - X1).max(0.0);
    let length = X1 + 27.0 - X0;
    let steps = (length / SPEED) as usize;
    let (mut reports, mut xs) = (Vec::new(), Vec::new());
    for k in 0..steps {
        let x = X0 + SPEED * k as f64;
        reports.push(solid.step(&[tool(1, &ball, [x, edge(x) + r], [x + SPEED, edge(x + SPEED) + r], mu, true)]).expect("step"));
        xs.push(x + SPEED);
    }
    let run = Run { reports, xs, solid };
    let (a, b) = (X1 + 5.0, X1 + 25.0);
    let (f, n) = mean_load(&run, a, b);
    let sel: Vec<&StepReport> = run.reports.iter().zip(&run.xs).filter(|(_, x)| **x >= a && **x <= b).map(|(r, _)| r).collect();
    let k = sel.len() as f64;
    let fnorm = sel.iter().fold([0.0, 0.0], |s, r| [s[0] + r.tools[0].normal_force_un[0] / k, s[1] + r.tools[0].normal_force_un[1] / k]);
    let l = (1.0 + slope * slope).sqrt();
    (run, f, n, fnorm, [1.0 / l, -slope / l])
}

/// Two 37 µm passes at h = 1 µm (μ = 0 and 0.3: a 6 µm dive, 4 µm level, 27 µm down a slope of
/// 0.3), about 3 s of CPU.
#[test]
fn friction_adds_mu_n_to_the_cutting_force() {
    let (gc, mu) = (1.0, 0.3);
    let (run0, f0, n0, fn0, m) = descending_cut(CUT_R_UM, CUT_SLOPE, 0.0, 1.0);
    let (run, f, n, fnm, _) = descending_cut(CUT_R_UM, CUT_SLOPE, mu, 1.0);
    // Along the motion: the cut law's G_c t (Atkins) plus Coulomb's μN on the sliding rear, once
    // the normal part of the contacts (the floor's push, friction aside) is taken off the total.
    let resist = |f: [f64; 2], fnm: [f64; 2]| -((f[0] - fnm[0]) * m[0] + (f[1] - fnm[1]) * m[1]) / THICKNESS;
    let want = gc + mu * n / THICKNESS;
    let (e0, e) = (run0.solid.energies(), run.solid.energies());
    println!(
        "R = {CUT_R_UM} µm, slope {CUT_SLOPE}: μ = 0: (F − F_n)·m/t = {:.5} J/m², N = {n0:.4} µN, residual {:.2e}; μ = {mu}: (F − F_n)·m/t = {:.5} J/m², N = {n:.4} µN, G_c + μN/t = {want:.5} J/m² ({:+.3} %), μN/(G_c t) = {:.4}, friction {:.4e} nJ, residual {:.2e}; F·m: {:.4} / {:.4} µN",
        resist(f0, fn0),
        e0.residual_rel,
        resist(f, fnm),
        100.0 * (resist(f, fnm) / want - 1.0),
        mu * n / (gc * THICKNESS),
        e.friction_nj,
        e.residual_rel,
        -(f0[0] * m[0] + f0[1] * m[1]),
        -(f[0] * m[0] + f[1] * m[1])
    );
    assert!((resist(f0, fn0) / gc - 1.0).abs() < FRICTION_TOL, "μ = 0: {} vs G_c", resist(f0, fn0));
    assert!(mu * n > 0.1 * gc * THICKNESS, "the floor bears too little: N = {n} µN");
    assert!((resist(f, fnm) / want - 1.0).abs() < FRICTION_TOL, "{} vs {want}", resist(f, fnm));
    // The totals alone, no split into normal and tangential parts: friction adds μN along the
    // motion. Measured 4.530 µN against μN = 4.712 µN (−3.8 %: the floor's push and the cut's
    // own share move a little with μ); friction off would be −100 %, booked twice +100 %.
    let added = -((f[0] - f0[0]) * m[0] + (f[1] - f0[1]) * m[1]);
    assert!((added / (mu * n) - 1.0).abs() < 0.05, "friction added {added} µN along the motion vs μN = {} µN", mu * n);
    // Measured 1.17e-5 (μ = 0) and 4.6e-6 (μ = 0.3).
    assert!(e.residual_rel < 2e-5 && e0.residual_rel < 2e-5, "residual {} / {}", e.residual_rel, e0.residual_rel);
}

/// A 5 µm ball down a slope of 0.3 bears N = 15.7 µN on the floor (μN = 0.157 G_c t at μ = 0.3);
/// 2 µm down 0.3 or 5 µm down 0.2 bear only 6.4 / 6.3 µN.
const CUT_R_UM: f64 = 5.0;
const CUT_SLOPE: f64 = 0.3;
/// Measured: (F − F_n)·m/t = 1.0016 G_c at μ = 0 (+0.16 %) and 1.15287 against G_c + μN/t =
/// 1.15705 at μ = 0.3 (−0.36 %). With friction off the μ = 0.3 run would read G_c: −13.6 %, and
/// μN booked along the normal (or twice) ±13.6 %; 1 % sits just outside the measured scatter.
const FRICTION_TOL: f64 = 0.01;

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
    assert!(e.residual_rel < 2e-6, "residual {}", e.residual_rel);
}
