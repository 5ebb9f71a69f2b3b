//! A curved scraping pass (a ball tip on a shallow arc into and out of the surface, like the lancet
//! tip's path) converges with the mesh: successive changes of the removed area and of the peak tool
//! force shrink from h to h/2 to h/4 and the last is under 5 %; halving the mass scaling or the tool
//! speed changes both by less than 2 %; the solid's energy account closes to 1e-3. Both tests are
//! open (known failures, with their measured numbers in the ignore reasons).

use crate::plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, SolidEnergies, TimeSpec, ToolShape};
use plaque_support::{material, tool, Layer};

const T_PLAQUE: f64 = 10.0;
const XC: f64 = 40.0;
const HALF: f64 = 15.0;
const DEPTH: f64 = 1.5;
const LIFT: f64 = 0.5;

/// Height of the cutting point at x: a parabola LIFT above the surface at XC ± HALF, DEPTH below at XC.
fn edge_height(x: f64) -> f64 {
    let u = (x - XC) / HALF;
    T_PLAQUE + LIFT - (DEPTH + LIFT) * (1.0 - u * u)
}

struct Pass {
    area_um2: f64,
    peak_force_un: f64,
    energies: SolidEnergies,
    pieces: usize,
    mass_scale: f64,
}

/// One pass at resolution `h`, tool speed `speed` (µm/µs) and Mach `mach` (sets the mass scaling
/// unless `scale` fixes it).
fn pass(h: f64, speed: f64, mach: f64, scale: Option<f64>) -> Pass {
    let m = material(1.0, 0.3, 1.0);
    let layer =
        Layer { width: 80.0, t_um: T_PLAQUE, media_um: 10.0, plaque: m, media: m, fine_x: [20.0, 60.0], fine_depth: 4.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let time = TimeSpec { max_mach: mach, mass_scale: scale, ..TimeSpec::new(1.0, speed) };
    let mut solid = layer.solid(&MeshSpec::new(h), &time);
    let mass_scale = solid.diagnostics().mass_scale;
    let ball = ToolShape::Ball { radius_um: 2.0 };
    let (x_start, x_end) = (XC - HALF - 1.0, XC + HALF + 1.0);
    let steps = ((x_end - x_start) / speed).round() as usize;
    let at = |k: usize| {
        let x = x_start + speed * k as f64;
        [x, edge_height(x) + 2.0]
    };
    let mut forces = Vec::with_capacity(steps);
    let mut pieces = 0;
    let mut area = 0.0;
    for k in 0..steps {
        let r = solid.step(&[tool(1, &ball, at(k), at(k + 1), 0.0, true)]).expect("step");
        forces.push(r.tools[0].force_un);
        pieces += r.debris.len();
        area += r.debris.iter().map(|d| d.area_um2).sum::<f64>();
    }
    let last = solid.finish_cut();
    pieces += last.len();
    area += last.iter().map(|d| d.area_um2).sum::<f64>();
    // Peak of the force averaged over 1 µm of travel (single substep spikes are not the answer).
    let window = (1.0 / speed).round() as usize;
    let peak = forces.windows(window).map(|w| {
        let s = w.iter().fold([0.0, 0.0], |a, f| [a[0] + f[0], a[1] + f[1]]);
        (s[0] * s[0] + s[1] * s[1]).sqrt() / window as f64
    });
    Pass { area_um2: area, peak_force_un: peak.fold(0.0, f64::max), energies: solid.energies(), pieces, mass_scale }
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
#[ignore = "open: measured at 98c1baa (27 s here), at h = 1/0.5/0.25 µm the removed area converges, 24.84/25.23/24.96 µm² (changes 1.6 % then 1.1 %), but the peak force falls at h/4, 60.00/59.93/46.73 µN (0.12 % then 22.0 %, criterion 5 % and shrinking); it was the area that failed before (24.89/24.53/17.27 µm², the grip initiating later at h/4)"]
fn open_the_pass_converges_with_the_mesh() {
    let runs: Vec<(f64, Pass)> = [1.0, 0.5, 0.25].iter().map(|h| (*h, pass(*h, 0.05, 0.05, None))).collect();
    for (h, p) in &runs {
        println!("h = {h}: removed {:.4} µm² in {} piece(s), peak force {:.4} µN, energy residual {:.2e}", p.area_um2, p.pieces, p.peak_force_un, p.energies.residual_rel);
    }
    let (a, f): (Vec<f64>, Vec<f64>) = runs.iter().map(|(_, p)| (p.area_um2, p.peak_force_un)).unzip();
    let (da1, da2) = (rel(a[1], a[0]), rel(a[2], a[1]));
    let (df1, df2) = (rel(f[1], f[0]), rel(f[2], f[1]));
    println!("area changes {da1:.4} then {da2:.4}; peak-force changes {df1:.4} then {df2:.4}");
    assert!(da2 < 0.05 && df2 < 0.05, "h/2 → h/4 changes: area {da2}, force {df2}");
    assert!(da2 <= da1 + 0.005 && df2 <= df1 + 0.005, "changes must shrink: area {da1} → {da2}, force {df1} → {df2}");
    for (h, p) in &runs {
        assert!(p.energies.residual_rel < 1e-3, "h = {h}: energy residual {}", p.energies.residual_rel);
        assert_eq!(p.pieces, 1, "h = {h}: one cut, one piece");
    }
}

#[test]
#[ignore = "open: since the grip also starts the crack at the stretch limit 1.5, half the tool speed moves the peak force 59.93 → 58.39 µN (2.56 %, criterion 2 %; half the mass scaling 59.27 µN, 1.09 %; areas 25.234 / 25.232 / 25.229 µm², measured at 98c1baa); passes with that initiation off"]
fn open_halving_the_mass_scaling_or_the_speed_changes_nothing() {
    // Measured: 24.531 / 24.514 / 24.603 µm² and 60.057 / 60.047 / 60.052 µN (base, half mass
    // scaling 1848 → 921, half speed); before the crack was paid for, the peak force moved 8.8 % and
    // 17 %. The peak is the 2 G_c t cap of a crack lagging its edge, so it does not guard the
    // grip's transient itself.
    let base = pass(0.5, 0.05, 0.05, None);
    let lighter = pass(0.5, 0.05, 0.05, Some(0.5 * base.mass_scale));
    // Same mass scaling at half the speed (under the Mach rule a slower tool would only get heavier
    // cells, which is the same run in a stretched time).
    let slower = pass(0.5, 0.025, 0.05, Some(base.mass_scale));
    for (name, p) in [("base", &base), ("half mass scaling", &lighter), ("half speed", &slower)] {
        println!("{name}: mass scale {:.1}, removed {:.4} µm², peak force {:.4} µN, residual {:.2e}", p.mass_scale, p.area_um2, p.peak_force_un, p.energies.residual_rel);
    }
    for (name, p) in [("half mass scaling", &lighter), ("half speed", &slower)] {
        assert!(rel(p.area_um2, base.area_um2) < 0.02, "{name}: area {} vs {}", p.area_um2, base.area_um2);
        assert!(rel(p.peak_force_un, base.peak_force_un) < 0.02, "{name}: peak force {} vs {}", p.peak_force_un, base.peak_force_un);
    }
}
