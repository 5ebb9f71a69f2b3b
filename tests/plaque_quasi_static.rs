//! The quasi-static tissue solver ([`microlancet::plaque::QuasiStaticSolid`]) against the closed
//! forms the explicit solver is held to, each equilibrium found directly (a few load steps, no
//! ramp and hold): the flat plate on a block on rollers gives E/(1 − ν²) w t δ/H; a cylinder on a
//! thick block gives the 2-D Hertz half-width and peak pressure; a narrow load reaches the
//! interface with Flamant's half-plane stress 2P'/(π d); and on a press-then-slide path the tool's
//! work equals the change of elastic energy plus the friction dissipation, with the sliding force
//! at μ times the normal force.

use crate::plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, QuasiStaticSolid, QuasiStaticSpec, StepReport, TissueSolver, Tool, ToolShape};
use plaque_support::{hertz, material, rectangle, tool, Layer};

const THICKNESS: f64 = 30.0;

fn solver(layer: &Layer, h: f64) -> QuasiStaticSolid {
    QuasiStaticSolid::new(&layer.window(), &MeshSpec::new(h), &QuasiStaticSpec { dt_us: 1.0 }, THICKNESS).expect("valid layer")
}

/// `steps` caller steps with the tools at `tools_at(k)`.
fn drive(solid: &mut QuasiStaticSolid, steps: usize, mut tools_at: impl FnMut(usize) -> Vec<Tool>) -> Vec<StepReport> {
    (0..steps).map(|k| solid.step(&tools_at(k)).expect("equilibrium")).collect()
}

/// The plate's force and E/(1 − ν²) w t δ/H, the explicit test's block (40 × 20 µm on rollers,
/// free ends) at h = 1 µm, pressed δ = `strain` H in 4 load steps.
fn plate_force(nu: f64, strain: f64) -> (f64, f64) {
    let m = material(1.0, nu, 0.0);
    let (width, t_plaque, t_media) = (40.0, 12.0, 8.0);
    let layer =
        Layer { width, t_um: t_plaque, media_um: t_media, plaque: m, media: m, fine_x: [0.0, width], fine_depth: 4.0, bottom: BottomSupport::Rollers, ends: EndSupport::Free };
    let height = t_plaque + t_media;
    let delta = strain * height;
    let mut solid = solver(&layer, 1.0);
    let plate = rectangle(-30.0, 30.0, 0.0, 5.0);
    let steps = 4;
    let y = |k: usize| t_plaque - delta * k as f64 / steps as f64;
    let reports = drive(&mut solid, steps, |k| vec![tool(1, &plate, [20.0, y(k)], [20.0, y(k + 1)], 0.0, false)]);
    let f = reports[steps - 1].tools[0].force_un[1];
    (f, 1.0 / (1.0 - nu * nu) * width * THICKNESS * delta / height)
}

#[test]
fn quasi_static_flat_plate_gives_the_plane_strain_modulus() {
    for nu in [0.3, 0.45] {
        let (f, want) = plate_force(nu, 1e-3);
        let (f_small, want_small) = plate_force(nu, 1e-4);
        let (err, err_small) = (f / want - 1.0, f_small / want_small - 1.0);
        println!("ν = {nu}: plate force {f:.6} µN, E/(1−ν²) w t δ/H = {want:.6} µN, error {:+.4} % at δ/H = 1e-3, {:+.5} % at 1e-4", 100.0 * err, 100.0 * err_small);
        // Measured +0.064 % (ν = 0.3) and +0.123 % (ν = 0.45) at δ/H = 1e-3, as the explicit
        // solver's +0.06 / +0.12 %: the finite-strain energy's own departure from the linear closed
        // form (the linear triangles hold the uniform strain exactly), so it falls tenfold with δ.
        // The explicit solver's tolerance is 2.5e-3.
        assert!(err.abs() < 1.5e-3, "ν = {nu}: {f} vs {want}");
        assert!(err_small.abs() < 0.12 * err.abs(), "ν = {nu}: the error {err_small:+.3e} at δ/H = 1e-4 is not the finite-strain term (tenfold below {err:+.3e})");
    }
}

/// The explicit test's press (R = 100 µm, 0.1 µm into a 200 × 100 µm block of E = 1 MPa at
/// h = 0.25 µm) in 5 load steps: (a_moment, a_H, p_peak, p0_H).
fn hertz_press(nu: f64) -> (f64, f64, f64, f64) {
    let (e, r, h) = (1.0, 100.0, 0.25);
    let m = material(e, nu, 0.0);
    let (width, depth) = (200.0, 100.0);
    let layer = Layer { width, t_um: depth, media_um: 0.0, plaque: m, media: m, fine_x: [90.0, 110.0], fine_depth: 2.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let mut solid = solver(&layer, h);
    let ball = ToolShape::Ball { radius_um: r };
    let (press, steps) = (0.1, 5);
    let yc = |k: usize| depth + r - press * k as f64 / steps as f64;
    let reports = drive(&mut solid, steps, |k| vec![tool(1, &ball, [100.0, yc(k)], [100.0, yc(k + 1)], 0.0, false)]);
    let last = &reports[steps - 1].tools[0];
    let p_total = last.force_un[1];
    let pts: Vec<(f64, f64)> = last.contacts.iter().map(|c| (c.point_um[0] - 100.0, (c.force_un[0].powi(2) + c.force_un[1].powi(2)).sqrt())).collect();
    let (sum_f, sum_fx) = pts.iter().fold((0.0, 0.0), |(s, sx), (x, f)| (s + f, sx + f * x));
    let xc = sum_fx / sum_f;
    let a_moment = 2.0 * (pts.iter().map(|(x, f)| f * (x - xc).powi(2)).sum::<f64>() / sum_f).sqrt();
    let p_peak = pts.iter().map(|(_, f)| f / (h * THICKNESS)).fold(0.0, f64::max);
    let (a_h, p0_h) = hertz(p_total / THICKNESS, r, e / (1.0 - nu * nu));
    println!(
        "ν = {nu}: P = {p_total:.5} µN, a (moment) = {a_moment:.5} µm, Hertz {a_h:.5} ({:+.3} %); p_peak = {p_peak:.6} MPa, Hertz {p0_h:.6} ({:+.3} %); {} contact nodes; {:?}",
        100.0 * (a_moment / a_h - 1.0),
        100.0 * (p_peak / p0_h - 1.0),
        pts.len(),
        solid.stats()
    );
    (a_moment, a_h, p_peak, p0_h)
}

#[test]
fn quasi_static_cylinder_gives_the_hertz_half_width_and_peak_pressure() {
    for nu in [0.3, 0.45] {
        let (a_moment, a_h, p_peak, p0_h) = hertz_press(nu);
        assert!((a_moment / a_h - 1.0).abs() < HERTZ_A_TOL, "ν = {nu}: moment half-width {a_moment} vs Hertz {a_h}");
        assert!((p_peak / p0_h - 1.0).abs() < HERTZ_P_TOL, "ν = {nu}: peak pressure {p_peak} vs Hertz {p0_h}");
    }
}

/// Measured (moment half-width, peak pressure): −0.052 %, −0.488 % at ν = 0.3; −0.006 %, +0.001 % at
/// ν = 0.45 (the explicit solver: +0.12 %, −0.32 % and +0.02 %, −0.00 %, held to 1 %). Plane stress
/// would shift a by +4.8 / +12.0 % and p₀ by −4.6 / −10.7 %.
const HERTZ_A_TOL: f64 = 2e-3;
const HERTZ_P_TOL: f64 = 7.5e-3;

/// A cylinder (R = 20 µm) pressed 0.05 µm into 50 µm of plaque on 750 µm of media, 1600 µm wide
/// (the explicit solver's Flamant block, E = 0.5 MPa, ν = 0.45, h = 1 µm): the wall pressure of
/// the same equilibrium against Flamant's 2 P'/(π d) under the total load.
#[test]
fn quasi_static_wall_pressure_is_flamants_half_plane_stress() {
    let (d, width, below) = (50.0, 1600.0, 750.0);
    let m = material(0.5, 0.45, 0.0);
    let c = 0.5 * width;
    let layer =
        Layer { width, t_um: d, media_um: below, plaque: m, media: m, fine_x: [c - 20.0, c + 20.0], fine_depth: 5.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let mut solid = solver(&layer, 1.0);
    let ball = ToolShape::Ball { radius_um: 20.0 };
    let steps = 2;
    let yc = |k: usize| d + 20.0 - 0.05 * k as f64 / steps as f64;
    let reports = drive(&mut solid, steps, |k| vec![tool(1, &ball, [c, yc(k)], [c, yc(k + 1)], 0.0, false)]);
    let last = &reports[steps - 1];
    let p_un = last.tools[0].force_un[1];
    let wall = last.wall_pressure.expect("a media layer");
    let flamant_kpa = 1e3 * 2.0 * p_un / THICKNESS / (std::f64::consts::PI * d);
    let rel = wall.peak_kpa / flamant_kpa - 1.0;
    println!(
        "P = {p_un:.5} µN, {} contact nodes, peak {:.5} kPa at s = {:.2} µm, Flamant {flamant_kpa:.5} kPa ({:+.3} %)",
        last.tools[0].contacts.len(),
        wall.peak_kpa,
        wall.s_um,
        100.0 * rel
    );
    assert!(rel.abs() < FLAMANT_TOL, "peak {} kPa against Flamant's {flamant_kpa} kPa ({rel:+.4})", wall.peak_kpa);
}

/// Measured +0.318 % (the explicit solver's linear wall-pressure solve under a point load: +0.53 %,
/// held to 2 %).
const FLAMANT_TOL: f64 = 7.5e-3;

/// A rigid cylinder (R = 50 µm) with friction μ = 0.3 pressed 0.1 µm into a block (h = 0.5 µm) and
/// slid 3 µm along it: tool work = Δ elastic + friction, and in gross sliding the tangential
/// force is μ times the normal force (up to the tilt of the normals over the contact, a/R ≈ 6 %,
/// whose moments cancel for a symmetric pressure).
#[test]
fn quasi_static_press_and_slide_balances_the_tool_work_and_slides_at_coulombs_force() {
    let m = material(0.3, 0.45, 0.0);
    let layer =
        Layer { width: 120.0, t_um: 30.0, media_um: 20.0, plaque: m, media: m, fine_x: [45.0, 75.0], fine_depth: 3.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let mut solid = solver(&layer, 0.5);
    let r = 50.0;
    let ball = ToolShape::Ball { radius_um: r };
    let mu = 0.3;
    let (press_steps, slide_steps) = (4, 30);
    let centre = 30.0 + r;
    let at = |k: usize| -> [f64; 2] {
        if k <= press_steps {
            [58.5, centre - 0.1 * k as f64 / press_steps as f64]
        } else {
            [58.5 + 3.0 * (k - press_steps) as f64 / slide_steps as f64, centre - 0.1]
        }
    };
    let reports = drive(&mut solid, press_steps + slide_steps, |k| vec![tool(1, &ball, at(k), at(k + 1), mu, false)]);
    let e = solid.energies();
    let last = &reports[reports.len() - 1].tools[0];
    let ratio = -last.force_un[0] / last.force_un[1].abs();
    println!(
        "tool work {:.6e} nJ, elastic {:.6e} nJ, friction {:.6e} nJ, contact {:.3e} nJ, residual {:.3e} nJ ({:.2e} of the tool work, {:.2e} of the friction); F_t/F_n = {ratio:.6} (μ = {mu}), {} contacts; {:?}",
        e.tool_work_nj,
        e.elastic_nj,
        e.friction_nj,
        e.contact_nj,
        e.residual_nj,
        e.residual_rel,
        e.residual_nj.abs() / e.friction_nj,
        last.contacts.len(),
        solid.stats()
    );
    assert!(e.friction_nj > 0.0 && e.elastic_nj > 0.0);
    assert!(e.residual_nj.abs() < ENERGY_TOL * e.friction_nj, "residual {} nJ against friction {} nJ", e.residual_nj, e.friction_nj);
    assert!(e.contact_nj.abs() < CONTACT_TOL * e.friction_nj, "contact term {} nJ against friction {} nJ", e.contact_nj, e.friction_nj);
    assert!((ratio / mu - 1.0).abs() < COULOMB_TOL, "sliding force ratio {ratio} against μ = {mu}");
}

/// Measured: residual 3.8e-11 nJ, 8.9e-8 of the friction (4.28e-4 nJ): the trapezoid rule's error
/// on the elastic energy; the contact term (the normal forces' work on the motion relative to the
/// tool, where nodes enter and leave the contact) −6.9e-7 nJ, −1.6e-3 of the friction;
/// F_t/F_n = 0.29966, −0.11 %.
const ENERGY_TOL: f64 = 1e-6;
const COULOMB_TOL: f64 = 5e-3;
const CONTACT_TOL: f64 = 0.01;

/// The largest resident set of this process so far, MB (Linux; 0 elsewhere).
fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok()))
        .map_or(0.0, |kb| kb / 1e3)
}

/// Times one stroke of 2000 caller steps of both solvers on a window shaped as the default scene's
/// (200 µm of lipid over 200 µm of media, 550 µm long, the fine zone 88 µm wide and max(10, 5h)
/// deep) under the default tip (a 2 µm disc, friction 0.2): pressed 0.5 µm in 20 steps, held 100,
/// slid 45.6 µm at the default stroke's rate (0.024 µm per 2.5 µs step). Prints; asserts nothing
/// about time.
#[test]
#[ignore = "measurement (about 5 min): `cargo test --test integration -- --ignored --nocapture quasi_static_step_time`"]
fn quasi_static_step_time() {
    use microlancet::plaque::{PlaqueSolid, TimeSpec, TissueSolver};
    let hs: Vec<f64> = std::env::var("MICROLANCET_QS_H_UM").ok().and_then(|v| v.split(',').map(|x| x.trim().parse().ok()).collect()).unwrap_or(vec![1.0, 0.5]);
    for h in hs {
        let lipid =
            microlancet::plaque::SolidMaterial { youngs_modulus_mpa: 0.28, poisson_ratio: 0.45, density_kg_per_m3: 1000.0, fracture_energy_j_per_m2: 1.0, failure_strain: 0.25 };
        let media =
            microlancet::plaque::SolidMaterial { youngs_modulus_mpa: 1.0, poisson_ratio: 0.45, density_kg_per_m3: 1060.0, fracture_energy_j_per_m2: 290.0, failure_strain: 0.21 };
        let (width, c) = (550.0, 275.0);
        let layer = Layer {
            width,
            t_um: 200.0,
            media_um: 200.0,
            plaque: lipid,
            media,
            fine_x: [c - 44.0, c + 44.0],
            fine_depth: (5.0 * h).max(10.0),
            bottom: BottomSupport::Pinned,
            ends: EndSupport::Pinned,
        };
        let mesh = MeshSpec { growth: 1.3, ..MeshSpec::new(h) };
        let dt = 2.5;
        let ball = ToolShape::Ball { radius_um: 2.0 };
        let (press_steps, hold_steps, slide_steps, rate) = (20, 100, 1880, 0.024);
        let at = |k: usize| -> [f64; 2] {
            let y0 = 200.0 + 2.0;
            if k <= press_steps {
                [c + 20.0, y0 - 0.5 * k as f64 / press_steps as f64]
            } else if k <= press_steps + hold_steps {
                [c + 20.0, y0 - 0.5]
            } else {
                [c + 20.0 - rate * (k - press_steps - hold_steps) as f64, y0 - 0.5]
            }
        };
        let rss0 = peak_rss_mb();
        let mut qs = QuasiStaticSolid::new(&layer.window(), &mesh, &QuasiStaticSpec { dt_us: dt }, THICKNESS).expect("window");
        let rss_qs = peak_rss_mb();
        let mut ex = PlaqueSolid::new(&layer.window(), &mesh, &TimeSpec { max_mach: 0.05, ..TimeSpec::new(dt, rate / dt) }, THICKNESS).expect("window");
        let run = |solid: &mut dyn TissueSolver| -> (f64, [f64; 2], [f64; 2]) {
            let t0 = std::time::Instant::now();
            let mut last = None;
            let mut held = [0.0; 2];
            for k in 0..press_steps + hold_steps + slide_steps {
                let r = solid.step(&[tool(1, &ball, at(k), at(k + 1), 0.2, false)]).expect("step");
                if k + 1 == press_steps + hold_steps {
                    held = r.tools[0].force_un;
                }
                last = Some(r);
            }
            (t0.elapsed().as_secs_f64(), held, last.expect("steps").tools[0].force_un)
        };
        let (t_qs, h_qs, f_qs) = run(&mut qs);
        let (t_ex, h_ex, f_ex) = run(&mut ex);
        println!("h = {h} µm: held tip force quasi-static ({:.4}, {:.4}) µN, explicit ({:.4}, {:.4}) µN", h_qs[0], h_qs[1], h_ex[0], h_ex[1]);
        let (times, forces) = ([t_qs, t_ex], [f_qs, f_ex]);
        let d = qs.diagnostics();
        let (eq, ee) = (qs.energies(), TissueSolver::energies(&ex));
        println!(
            "h = {h} µm: energy, quasi-static: tool work {:.5e} nJ = elastic {:.5e} + friction {:.5e} + contact {:.3e} + residual {:.2e} ({:.2e} of the friction); explicit: tool work {:.5e} nJ, elastic {:.5e}, kinetic {:.2e}, friction {:.5e}, damping {:.3e}, contact {:.3e}, residual {:.2e}",
            eq.tool_work_nj,
            eq.elastic_nj,
            eq.friction_nj,
            eq.contact_nj,
            eq.residual_nj,
            eq.residual_nj.abs() / eq.friction_nj.max(1e-300),
            ee.tool_work_nj,
            ee.elastic_nj,
            ee.kinetic_nj,
            ee.friction_nj,
            ee.damping_nj,
            ee.contact_nj,
            ee.residual_nj
        );
        println!(
            "h = {h} µm: {} nodes; one stroke quasi-static {:.1} s ({:.2} ms/step), explicit {:.1} s ({:.2} ms/step); tip force quasi-static ({:.4}, {:.4}) µN, explicit ({:.4}, {:.4}) µN; quasi-static memory estimate {:.1} MB, peak RSS {rss0:.0} → {rss_qs:.0} MB after building it, {:.0} MB at the end; {:?}",
            d.nodes,
            times[0],
            times[0] / 2.0,
            times[1],
            times[1] / 2.0,
            forces[0][0],
            forces[0][1],
            forces[1][0],
            forces[1][1],
            d.memory_bytes as f64 / 1e6,
            peak_rss_mb(),
            qs.stats()
        );
    }
}

/// A plate driven below the block's pinned bottom has no equilibrium (every column would invert):
/// the step fails with one line naming the event, the material and what to change, and leaves the
/// state as it was. (The plate is tall and wide enough that the surface nodes' nearest face is its
/// bottom: node-to-surface contact sees only the surface nodes inside the tool at the end pose.)
#[test]
fn quasi_static_no_equilibrium_is_an_error_that_names_the_event_and_changes_nothing() {
    let m = material(1.0, 0.45, 0.0);
    let layer =
        Layer { width: 40.0, t_um: 12.0, media_um: 8.0, plaque: m, media: m, fine_x: [0.0, 40.0], fine_depth: 4.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let mut solid = solver(&layer, 2.0);
    let plate = rectangle(-100.0, 100.0, 0.0, 100.0);
    let before = solid.energies();
    let err = solid.step(&[tool(1, &plate, [20.0, 12.0], [20.0, -10.0], 0.0, false)]).expect_err("no equilibrium through the whole block");
    let msg = err.to_string();
    println!("{msg}");
    assert!(matches!(err, microlancet::plaque::PlaqueError::NoEquilibrium { .. }), "{err:?}");
    assert!(!msg.contains('\n') && msg.contains(" of 64 of the caller step") && msg.contains("plaque") && msg.contains("hint:") && msg.contains("mesh.h_um"), "{msg}");
    assert_eq!(solid.energies(), before, "a failed step changed the state");
    assert_eq!(microlancet::plaque::TissueSolver::time_us(&solid), 0.0);
}

/// Steady cutting, quasi-static: the explicit solver's steady cut (`plaque_cutting.rs`: a 2 µm
/// ball, its cutting point diving from 0.3 µm above a 20 µm layer of E = 1 MPa, ν = 0.3,
/// G_c = 1 J/m² to 2 µm below it over 6 µm, then along +x at 0.05 µm per step), each step an
/// equilibrium. Atkins' sharp-blade law: the force along the motion is G_c t; the groove follows the
/// cutting point, so the area removed is the area between the surface and its path less the
/// elastic compression under the edge; the tissue's energy account (tool work = Δ elastic +
/// fracture + friction + contact + the chip's unspent energy + release) closes on the fracture
/// energy.
#[test]
fn quasi_static_ball_cuts_at_g_c_per_unit_thickness() {
    let (gc, depth, speed, x0, dive, t_plaque) = (1.0, 2.0, 0.05, 30.0, 6.0, 20.0);
    let m = material(1.0, 0.3, gc);
    let layer = Layer {
        width: 120.0,
        t_um: t_plaque,
        media_um: 20.0,
        plaque: m,
        media: m,
        fine_x: [20.0, 100.0],
        fine_depth: 6.0,
        bottom: BottomSupport::Pinned,
        ends: EndSupport::Pinned,
    };
    let edge = |x: f64| t_plaque + 0.3 - (depth + 0.3) * plaque_support::ramp((x - x0) / dive);
    let ball = ToolShape::Ball { radius_um: 2.0 };
    let mut solid = solver(&layer, 1.0);
    let steps = (56.0 / speed) as usize;
    let t0 = std::time::Instant::now();
    let mut along = Vec::new();
    let mut reports = Vec::new();
    for k in 0..steps {
        let x = x0 + speed * k as f64;
        let r = solid.step(&[tool(1, &ball, [x, edge(x) + 2.0], [x + speed, edge(x + speed) + 2.0], 0.0, true)]).expect("equilibrium");
        if x + speed >= 45.0 && x + speed <= 85.0 {
            along.push(-r.tools[0].force_un[0]);
        }
        reports.push(r);
    }
    let f = along.iter().sum::<f64>() / along.len() as f64;
    let debris = TissueSolver::finish_cut(&mut solid);
    let removed: f64 = debris.iter().map(|d| d.area_um2).sum();
    let e = solid.energies();
    println!(
        "quasi-static steady cut: F/t = {:.5} J/m² (G_c = {gc}), removed {removed:.3} µm², fracture {:.4e} nJ, release {:.3e} nJ, residual {:.3e} nJ ({:.2e} of the fracture), {:.1} s, {:?}",
        f / THICKNESS,
        e.fracture_nj,
        e.release_nj,
        e.residual_nj,
        e.residual_nj.abs() / e.fracture_nj,
        t0.elapsed().as_secs_f64(),
        solid.stats()
    );
    // Measured F/t = 1.0000 J/m²: in steady cutting the crack tip keeps up with the edge, so the
    // tool pays G_c t per unit advance, and the ball's flanks touch nothing that would add to it.
    // 1e-3 is the explicit solver's tolerance halved; a crack booked twice is 100 %.
    assert!((f / THICKNESS / gc - 1.0).abs() < 1e-3, "F/t = {} vs G_c = {gc}", f / THICKNESS);
    // The groove is the cutting point's path, less the elastic compression under the edge.
    let x_end = x0 + speed * steps as f64;
    let n = 20_000;
    let dx = (x_end - x0) / n as f64;
    let path: f64 = (0..n).map(|k| (t_plaque - edge(x0 + (k as f64 + 0.5) * dx)).max(0.0) * dx).sum();
    assert!(removed <= path * 1.005 && removed > 0.9 * path, "removed {removed} µm² against the path's {path} µm²");
    // Measured 1.9e-4 of the fracture energy (the trapezoid rule on the contacts' work); 2e-3 is
    // the 2 % tightened to what is measured, and a missed cell of crack is 1/56.
    assert!(e.residual_nj.abs() < 2e-3 * e.fracture_nj, "residual {} nJ against the fracture {} nJ", e.residual_nj, e.fracture_nj);
}
