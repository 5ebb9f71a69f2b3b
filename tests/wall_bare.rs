//! The healthy wall where no deposit lies: the bare media is tissue wherever the device reaches
//! it, and `simulate` reports what each part does to it.
//!
//! - The pressure reading (`cutting::wall_contacts::surface_pressure_kpa`, nodal normal force
//!   over tributary length and device thickness) of a cylinder on a thick media block gives the
//!   2-D Hertz peak p₀ = 2P'/(πa), a = √(4P'R/(πE*)), within 1 % at h = 1, 0.5 and 0.25 µm, and
//!   changes by under 1 % from h/2 to h/4.
//! - A run whose link 6 meets bare wall lists one contact with its part, station and pressure; the
//!   pressure, force and stretch rise with the preload; the run fails its pressure check exactly
//!   when the peak crosses the wall's strength (set 1 % above and below the measured peak), naming
//!   the part and the place; the link indents the media and never cuts it (and, on demand, the
//!   same over a preload sweep to 1 mN).
//! - Link 6's peak pressure from the explicit run is that of the quasi-static solver's static
//!   equilibrium of the same layer under the link, within 5 %, and within 0.5 % per mN of the
//!   force each reports.

use std::path::Path;

use microlancet::cutting::wall_contacts::surface_pressure_kpa;
use microlancet::cutting::{self, NoObserver, SimulationSummary};
use microlancet::scene::{MaterialPreset, Scene, DEFAULT_SCENE_TOML};

use crate::plaque_support::{cylinder_press, hertz, material, CYLINDER_R_UM};
use crate::scene_support::edit_scene;

/// Device thickness, µm (`units::DEVICE_THICKNESS_UM`).
const THICKNESS_UM: f64 = 30.0;

/// Peak pressure, kPa, read from a cylinder (R = 100 µm) pressed 0.1 µm into a 100 µm block of
/// the media preset at element size `h`, and the 2-D Hertz peak for the force it carries, kPa.
fn hertz_on_media(h: f64) -> (f64, f64) {
    let media = MaterialPreset::parse("media").expect("the media preset").properties();
    let (e, nu) = (media.youngs_modulus_mpa, media.poisson_ratio);
    let (solid, reports) = cylinder_press(material(e, nu, 0.0), h);
    let tail = &reports[reports.len() - 100..];
    let p_line = tail.iter().map(|r| r.tools[0].force_un[1]).sum::<f64>() / tail.len() as f64 / THICKNESS_UM;
    let surface = solid.mesh_view().surface_um;
    let peak = surface_pressure_kpa(&reports[reports.len() - 1].tools[0], &surface).into_iter().fold(0.0, f64::max);
    let (_, p0_mpa) = hertz(p_line, CYLINDER_R_UM, e / (1.0 - nu * nu));
    (peak, 1e3 * p0_mpa)
}

/// Three presses at h = 1, 0.5 and 0.25 µm, about 3 s of CPU.
#[test]
fn the_wall_pressure_reading_gives_hertz_on_bare_media_and_converges() {
    let runs: Vec<(f64, f64)> = [1.0, 0.5, 0.25].into_iter().map(hertz_on_media).collect();
    for ((p, p0), h) in runs.iter().zip([1.0, 0.5, 0.25]) {
        println!("h = {h} µm: peak {p:.4} kPa, Hertz {p0:.4} kPa ({:+.2} %)", 100.0 * (p / p0 - 1.0));
    }
    // Measured −0.02 / +0.19 / +0.18 % against Hertz and changes of 0.07 % then 0.31 %: the
    // reading sits at its 0.3 % floor from h = 1 µm on (a ≈ 6 µm), so the changes need not shrink;
    // the 5 % is held at 1 %, a tributary length off by one node (h/a) would miss it.
    for ((p, p0), h) in runs.iter().zip([1.0, 0.5, 0.25]) {
        assert!((p / p0 - 1.0).abs() < 0.01, "h = {h} µm: peak {p} kPa vs Hertz {p0} kPa");
    }
    let change = (runs[2].0 / runs[1].0 - 1.0).abs();
    assert!(change < 0.01, "h/2 → h/4 changed the peak by {:.2} %", 100.0 * change);
}

/// The default scene without its plaque, the device turned 3° and moved 187.7 µm toward the
/// right wall: link 6 (A-A0) comes within 3.2 µm of the bare wall, which the feed of the preload
/// on the 20 N/m apposition spring (10 µm at 0.2 mN) closes; the tip stays 58 µm away. One stroke
/// at h = 2 µm. `wall` adds lines to `[wall]`.
fn link6_on_bare_wall(preload_mn: f64, wall: &str) -> SimulationSummary {
    link6_on_bare_wall_with(preload_mn, wall, "explicit")
}

/// [`link6_on_bare_wall`] with the tissue solver `solver`.
fn link6_on_bare_wall_with(preload_mn: f64, wall: &str, solver: &str) -> SimulationSummary {
    let start = DEFAULT_SCENE_TOML.find("[[plaque]]").expect("the default scene has a plaque");
    let end = start + DEFAULT_SCENE_TOML[start..].find("\n\n").expect("a blank line after the plaque");
    let bare = format!("{}{}", &DEFAULT_SCENE_TOML[..start], &DEFAULT_SCENE_TOML[end + 2..]);
    let text = edit_scene(
        &bare,
        &[
            ("strokes =", "strokes = 1".into()),
            ("mesh_um =", "mesh_um = 2.0".into()),
            ("offset_x_um =", "offset_x_um = 650.0".into()),
            ("rotation_deg =", "rotation_deg = 3.0".into()),
            ("preload_mN =", format!("preload_mN = {preload_mn}")),
            ("material = \"media\"", format!("material = \"media\"\n{wall}")),
            ("cut_law =", format!("cut_law = \"fracture-energy\"\nsolver = \"{solver}\"")),
        ],
    );
    let scene = Scene::from_toml_str(&text, Path::new("bare.toml")).unwrap_or_else(|e| panic!("{e}"));
    cutting::simulate(&scene, &mut NoObserver, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"))
}

/// Four strokes of link 6 on bare wall at h = 2 µm, about 5 s of CPU.
#[test]
fn a_link_on_bare_wall_is_reported_and_fails_its_check_exactly_above_the_strength() {
    let light = link6_on_bare_wall(0.2, "");
    assert_eq!(light.wall_contacts.len(), 1, "{:?}", light.wall_contacts);
    let c = &light.wall_contacts[0];
    println!("0.2 mN: {c:?}");
    assert_eq!(c.part.name(), "link 6 (A-A0)");
    // The station is the wall's arc length at the contact (the centreline starts at y = −1000 µm).
    assert!((c.station_um - (c.point_um[1] + 1000.0)).abs() < 1.0, "station {} µm at {:?}", c.station_um, c.point_um);
    assert!(c.peak_pressure_kpa > 1.0 && c.max_stretch > 1.0 && !c.entered_media, "{c:?}");
    assert!(light.checks.wall_pressure_passed && light.checks.wall_not_cut);
    // The pressed surface lies behind the wall line x = 950 µm, by a few µm of its 200 µm media.
    assert!(c.point_um[0] > 950.0 && c.point_um[0] < 950.0 + 10.0, "{:?}", c.point_um);

    let firm = link6_on_bare_wall(0.3, "");
    let f = &firm.wall_contacts[0];
    println!("0.3 mN: {f:?}");
    assert!(f.peak_pressure_kpa > c.peak_pressure_kpa && f.peak_force_mn > c.peak_force_mn && f.max_stretch > c.max_stretch, "0.2 mN: {c:?}; 0.3 mN: {f:?}");
    assert!(!f.entered_media && firm.checks.wall_not_cut);

    for (factor, passes) in [(1.01, true), (0.99, false)] {
        let strength = factor * c.peak_pressure_kpa;
        let s = link6_on_bare_wall(0.2, &format!("strength_kPa = {strength}"));
        // The strength is the check's alone: the mechanics are the same to the last bit.
        assert_eq!(s.wall_contacts[0].peak_pressure_kpa, c.peak_pressure_kpa);
        assert_eq!(s.wall_strength_kpa, strength);
        assert_eq!(s.checks.wall_pressure_passed, passes, "strength {strength} kPa, peak {} kPa", c.peak_pressure_kpa);
        let failed: Vec<String> = cutting::wall_contacts::wall_contact_failures(&s.wall_contacts, strength, f64::INFINITY);
        assert_eq!(failed.is_empty(), passes, "{failed:?}");
        if !passes {
            assert!(failed[0].contains("link 6") && failed[0].contains("on the right wall at s = 10") && failed[0].contains("above its strength"), "{}", failed[0]);
        }
    }
}

/// The peak pressure under link 6 against a static solve of the same layer: the quasi-static
/// solver finds the media's equilibrium under the link's pose at every step (Newton with exact
/// contact, no mass), the explicit run integrates it dynamically (projection contact). Measured
/// 284.01 against 279.39 kPa (1.6 %) for 0.027205 against 0.026757 mN: 10 440 against
/// 10 442 kPa per mN of the reported force (0.02 %). One stroke of each, about 5 s of CPU.
#[test]
#[cfg(feature = "quasi-static")]
fn a_links_pressure_on_bare_wall_is_that_of_a_static_solve_under_its_force() {
    let dynamic = link6_on_bare_wall(0.2, "");
    let statics = link6_on_bare_wall_with(0.2, "", "quasi-static");
    let (d, q) = (&dynamic.wall_contacts[0], &statics.wall_contacts[0]);
    println!("explicit {d:?}\nquasi-static {q:?}");
    assert_eq!(d.part, q.part);
    assert!((d.peak_pressure_kpa / q.peak_pressure_kpa - 1.0).abs() < 0.05, "{} vs {} kPa", d.peak_pressure_kpa, q.peak_pressure_kpa);
    // Under the same contact patch the pressure is proportional to the force; 0.5 % is a quarter
    // of the two runs' own 1.6 % difference in force.
    let per_force = (d.peak_pressure_kpa / d.peak_force_mn) / (q.peak_pressure_kpa / q.peak_force_mn);
    assert!((per_force - 1.0).abs() < 0.005, "per mN of the reported force: {:.3} %", 100.0 * (per_force - 1.0));
}

/// The preload sweep on the link-6 scene: pressure, force and stretch rise with the preload while
/// link 6 alone meets the wall (0.2, 0.3, 0.5, 1 mN), and the link never cuts it; from 1 mN the
/// wall fails (pressure and stretch) and says so. Measured at h = 2 µm: 284 / 441 / 886 / 6098 kPa,
/// 0.027 / 0.062 / 0.134 / 0.329 mN; at 2 mN the head's 88 µm of feed brings the tip and the blade
/// onto the wall too and they cut into the media (the run fails on that as well).
#[test]
#[ignore = "verification tier (about 80 s: at 1 mN the device lies along 900 µm of wall): `cargo test -- --ignored preload_sweep`"]
fn preload_sweep_on_bare_wall_rises_and_fails_loudly() {
    let mut last: Option<cutting::wall_contacts::WallContact> = None;
    for preload in [0.2, 0.3, 0.5, 1.0] {
        let s = link6_on_bare_wall(preload, "");
        let parts: Vec<&str> = s.wall_contacts.iter().map(|c| c.part.name()).collect();
        assert_eq!(parts, ["link 6 (A-A0)"], "{preload} mN");
        let c = s.wall_contacts[0].clone();
        println!("{preload} mN: {c:?}");
        assert!(!c.entered_media && s.checks.wall_not_cut, "{preload} mN: {c:?}");
        if let Some(p) = &last {
            assert!(c.peak_pressure_kpa > p.peak_pressure_kpa && c.peak_force_mn > p.peak_force_mn && c.max_stretch > p.max_stretch, "{preload} mN: {c:?} after {p:?}");
        }
        assert_eq!(s.checks.wall_pressure_passed, c.peak_pressure_kpa <= s.wall_strength_kpa);
        last = Some(c);
    }
}
