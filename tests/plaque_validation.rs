//! Bad input gives one-line errors naming the field and the admissible range: materials (ν, E,
//! G_c), the mesh budget, a window without plaque, a time plan over-specified, a degenerate tool.

use crate::plaque_support;

use microlancet::plaque::{BottomSupport, EndSupport, MeshSpec, PlaqueError, PlaqueSolid, TimeSpec, ToolShape};
use plaque_support::{material, tool, Layer};

fn layer() -> Layer {
    let m = material(1.0, 0.3, 1.0);
    Layer { width: 60.0, t_um: 10.0, media_um: 10.0, plaque: m, media: m, fine_x: [20.0, 40.0], fine_depth: 4.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned }
}

fn err(e: PlaqueError, needles: &[&str]) {
    let s = e.to_string();
    assert!(!s.contains('\n'), "one line: {s}");
    for n in needles {
        assert!(s.contains(n), "`{n}` missing from: {s}");
    }
}

#[test]
fn materials_out_of_range_are_rejected_with_the_field_and_range() {
    let time = TimeSpec::new(1.0, 0.05);
    for (nu, e, gc, needles) in [
        (0.5, 1.0, 1.0, ["plaque.poisson_ratio", "[0, 0.49]"]),
        (0.3, 0.0, 1.0, ["plaque.youngs_modulus_mpa", "(0, ∞)"]),
        (0.3, 1.0, -1.0, ["plaque.fracture_energy_j_per_m2", "[0, ∞)"]),
    ] {
        let mut l = layer();
        l.plaque = material(e, nu, gc);
        err(PlaqueSolid::new(&l.window(), &MeshSpec::new(1.0), &time, 30.0).expect_err("rejected"), &needles);
    }
    let mut l = layer();
    l.media = material(1.0, -0.2, 1.0);
    err(PlaqueSolid::new(&l.window(), &MeshSpec::new(1.0), &time, 30.0).expect_err("rejected"), &["media.poisson_ratio", "[0, 0.49]"]);
}

#[test]
fn a_mesh_above_the_cell_budget_is_rejected_before_it_is_built() {
    let spec = MeshSpec { max_cells: 500, ..MeshSpec::new(0.25) };
    err(PlaqueSolid::new(&layer().window(), &spec, &TimeSpec::new(1.0, 0.05), 30.0).expect_err("rejected"), &["cells", "budget of 500 cells", "mesh.h_um"]);
}

#[test]
fn a_window_without_plaque_is_rejected() {
    let mut l = layer();
    l.t_um = 0.2; // thinner than the meshable minimum max(2h, n h/2)
    err(PlaqueSolid::new(&l.window(), &MeshSpec::new(1.0), &TimeSpec::new(1.0, 0.05), 30.0).expect_err("rejected"), &["no plaque thicker than", "µm"]);
}

#[test]
fn over_specified_or_invalid_time_and_mesh_plans_are_rejected() {
    let both = TimeSpec { substeps: Some(10), mass_scale: Some(100.0), ..TimeSpec::new(1.0, 0.05) };
    err(PlaqueSolid::new(&layer().window(), &MeshSpec::new(1.0), &both, 30.0).expect_err("rejected"), &["time", "both"]);
    let growth = MeshSpec { growth: 2.0, ..MeshSpec::new(1.0) };
    err(PlaqueSolid::new(&layer().window(), &growth, &TimeSpec::new(1.0, 0.05), 30.0).expect_err("rejected"), &["mesh.growth", "(1, 1.4]"]);
    let dt = TimeSpec::new(-1.0, 0.05);
    err(PlaqueSolid::new(&layer().window(), &MeshSpec::new(1.0), &dt, 30.0).expect_err("rejected"), &["time.dt_us", "(0, ∞)"]);
}

#[test]
fn degenerate_tools_are_rejected_at_the_step() {
    let mut solid = layer().solid(&MeshSpec::new(1.0), &TimeSpec::new(1.0, 0.05));
    let flat = ToolShape::Convex { points_um: vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]] };
    err(solid.step(&[tool(3, &flat, [30.0, 20.0], [30.0, 20.0], 0.1, true)]).expect_err("rejected"), &["tool[3].points_um"]);
    let ball = ToolShape::Ball { radius_um: 0.0 };
    err(solid.step(&[tool(4, &ball, [30.0, 20.0], [30.0, 20.0], 0.1, true)]).expect_err("rejected"), &["tool[4].radius_um", "(0, ∞)"]);
    let ok = ToolShape::Ball { radius_um: 2.0 };
    err(solid.step(&[tool(5, &ok, [30.0, 20.0], [30.0, 20.0], -0.1, true)]).expect_err("rejected"), &["tool[5].friction", "[0, 10]"]);
}

#[test]
fn the_loader_admits_the_poisson_ratios_the_plaque_solid_does_and_names_the_key() {
    use microlancet::scene::Scene;
    let with_nu = |nu: &str| {
        let text = crate::scene_support::edit_scene(
            microlancet::scene::DEFAULT_SCENE_TOML,
            &[("profile_um =", format!("profile_um = [[1500.0, 0.0], [1600.0, 200.0], [1950.0, 200.0], [2050.0, 0.0]]\npoisson_ratio = {nu}"))],
        );
        let line = text.lines().position(|l| l.starts_with("poisson_ratio")).expect("edited") + 1;
        (Scene::from_toml_str(&text, std::path::Path::new("nu.toml")).map_err(|e| e.to_string()), line)
    };
    // 0.495 was admitted by the loader (< 0.5) and refused by the solid (> 0.49) mid-setup.
    let (err, line) = with_nu("0.495");
    let msg = err.expect_err("ν = 0.495");
    let limit = microlancet::plaque::MAX_POISSON_RATIO;
    assert!(msg.starts_with(&format!("nu.toml:{line}: key `plaque[0].poisson_ratio`")) && msg.contains(&format!("{limit}]")), "{msg}");
    assert!(!msg.contains("mesh_um") && msg.lines().count() == 1, "{msg}");
    // The solid's own limit loads, and the solid builds on it (plane strain up to ν = 0.49).
    let (ok, _) = with_nu(&limit.to_string());
    let mut scene = ok.expect("ν = 0.49 loads");
    microlancet::cutting::deformable::DeformableTissue::build(&scene).map(|_| ()).expect("the solid takes ν = 0.49");
    // A scene changed after loading is still refused by the solid, naming the material, not the
    // mesh (was: "invalid sim configuration `cutting.mesh_um`: deposit 0 (right wall wall): ...").
    scene.deposits[0].material.properties.poisson_ratio = 0.495;
    let msg = microlancet::cutting::deformable::DeformableTissue::build(&scene).map(|_| ()).expect_err("ν = 0.495").to_string();
    assert!(msg.contains("`material`") && msg.contains("plaque.poisson_ratio") && msg.contains("(right wall)"), "{msg}");
    assert!(!msg.contains("wall wall") && !msg.contains("mesh_um"), "{msg}");
}
