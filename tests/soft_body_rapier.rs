//! Rapier 0.36.1's soft block (corotational cells, default solver, substep at Courant 0.1) in uniform compression is plane-strain linear elastic: F/δ = E/(1−ν²)·t·w/h within 1.5 %.
//!
//! The one positive fact behind "why the plaque is not a Rapier soft body" (README; `examples/soft_body_probe.rs`
//! Table 1 measures +0.1 % at ν = 0.3 and +0.3 % at ν = 0.45 on a 40 × 20 µm block). The load is a known dead load
//! on a rigid frictionless plate and δ is read from the particles, so no contact impulse or skin enters. The
//! tolerance is well inside the 9 % (ν = 0.3) and 20 % (ν = 0.45) that separate plane strain from plane stress.

use microlancet::units::{kg_per_m3_to_ng_per_um3, mn_to_un, mpa_to_mn_per_um2, DEVICE_THICKNESS_UM};
use rapier2d_f64::prelude::*;

const WIDTH_UM: f64 = 20.0;
const HEIGHT_UM: f64 = 10.0;
const MESH_UM: f64 = 2.0;
const YOUNGS_MPA: f64 = 0.5;
const DENSITY_KG_PER_M3: f64 = 1000.0;
const STRAIN: f64 = 0.005;
const SKIN_UM: f64 = 0.01;

fn youngs_un_per_um2() -> f64 {
    mn_to_un(mpa_to_mn_per_um2(YOUNGS_MPA))
}

fn density_ng_per_um3() -> f64 {
    kg_per_m3_to_ng_per_um3(DENSITY_KG_PER_M3)
}

/// E/(1−ν²)·t·w/h, µN/µm.
fn plane_strain_stiffness_un_per_um(poisson: f64) -> f64 {
    youngs_un_per_um2() * DEVICE_THICKNESS_UM / (1.0 - poisson * poisson) * WIDTH_UM / HEIGHT_UM
}

/// Each triangle gives a third of ρ·A·t to each vertex, ng.
fn lumped_masses_ng(positions: &[Vector], cells: &[[u32; 3]]) -> Vec<f64> {
    let mut masses = vec![0.0; positions.len()];
    for cell in cells {
        let [a, b, c] = cell.map(|i| positions[i as usize]);
        let area_um2 = 0.5 * (b - a).perp_dot(c - a).abs();
        for &i in cell {
            masses[i as usize] += density_ng_per_um3() * area_um2 * DEVICE_THICKNESS_UM / 3.0;
        }
    }
    masses
}

fn block(poisson: f64) -> SoftBodyBuilder {
    let (nx, ny) = grid_counts();
    let half = Vector::new(0.5 * WIDTH_UM, 0.5 * HEIGHT_UM);
    let grid = SoftBodyBuilder::grid(Vector::new(0.0, half.y), half, nx, ny);
    let masses = lumped_masses_ng(&grid.positions, &grid.cells);
    let material = SoftBodyMaterial { young_modulus: youngs_un_per_um2() * DEVICE_THICKNESS_UM, poisson_ratio: poisson, ..SoftBodyMaterial::default() };
    grid.masses(masses)
        .material(material)
        .cell_model(SoftBodyCellModel::Corotational)
        .particle_radius(SKIN_UM)
        .surface_collider(ColliderBuilder::ball(SKIN_UM).density(0.0).friction(0.0))
        .gravity_scale(0.0)
        .can_sleep(false)
}

fn grid_counts() -> (usize, usize) {
    ((WIDTH_UM / MESH_UM).round() as usize + 1, (HEIGHT_UM / MESH_UM).round() as usize + 1)
}

/// Top-row mean y minus bottom-row mean y, µm (`grid` numbers particle (i, j) as i·ny + j).
fn height_um(world: &PhysicsWorld, handle: SoftBodyHandle) -> f64 {
    let (nx, ny) = grid_counts();
    let body = &world.soft_bodies[handle];
    let row = |j: usize| (0..nx).map(|i| body.particle_position(i * ny + j).y).sum::<f64>() / nx as f64;
    row(ny - 1) - row(0)
}

/// The measured F/δ over the plane-strain stiffness: frictionless fixed ground, a dynamic frictionless plate
/// (y only, the block's mass, linear damping critical for the plate-on-block mode) under the dead load that gives
/// `STRAIN`, 8 periods of that mode at 4 substeps of Courant 0.1 (dt_sub·c/h_mesh, c = √(E/ρ)); δ averaged over the
/// last period.
fn stiffness_ratio(poisson: f64) -> f64 {
    let c_um_per_us = (youngs_un_per_um2() / density_ng_per_um3()).sqrt();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.num_solver_iterations = 4;
    world.integration_parameters.dt = 4.0 * 0.1 * MESH_UM / c_um_per_us;
    world.integration_parameters.length_unit = 1.0;
    let handle = world.insert_soft_body(block(poisson));
    let ground = ColliderBuilder::cuboid(100.0, 5.0).friction(0.0);
    world.insert(RigidBodyBuilder::fixed().translation(Vector::new(0.0, -5.0 - SKIN_UM)), ground);

    let k_ref = plane_strain_stiffness_un_per_um(poisson);
    let load_un = k_ref * STRAIN * HEIGHT_UM;
    let block_mass_ng = density_ng_per_um3() * WIDTH_UM * HEIGHT_UM * DEVICE_THICKNESS_UM;
    let omega_per_us = (k_ref / (block_mass_ng * 4.0 / 3.0)).sqrt();
    let plate = RigidBodyBuilder::dynamic()
        .translation(Vector::new(0.0, HEIGHT_UM + 5.0 + SKIN_UM))
        .enabled_translations(false, true)
        .lock_rotations()
        .additional_mass(block_mass_ng)
        .linear_damping(2.0 * omega_per_us)
        .can_sleep(false);
    let (plate, _) = world.insert(plate, ColliderBuilder::cuboid(100.0, 5.0).friction(0.0).density(0.0));
    world.bodies[plate].add_force(Vector::new(0.0, -load_un), true);

    let period_us = std::f64::consts::TAU / omega_per_us;
    let dt = world.integration_parameters.dt;
    let steps = (8.0 * period_us / dt).ceil() as usize;
    let last = (period_us / dt).ceil() as usize;
    let mut strain_sum = 0.0;
    for k in 0..steps {
        world.step();
        if k >= steps - last {
            strain_sum += 1.0 - height_um(&world, handle) / HEIGHT_UM;
        }
    }
    let strain = strain_sum / last as f64;
    load_un / (strain * HEIGHT_UM) / k_ref
}

#[test]
fn uniform_compression_is_plane_strain_at_nu_0_3() {
    let ratio = stiffness_ratio(0.3);
    assert!((ratio - 1.0).abs() < 0.015, "K / (E/(1-nu^2) t w/h) = {ratio:.4} at nu = 0.3 (plane stress would read 0.91)");
}

#[test]
fn uniform_compression_is_plane_strain_at_nu_0_45() {
    let ratio = stiffness_ratio(0.45);
    assert!((ratio - 1.0).abs() < 0.015, "K / (E/(1-nu^2) t w/h) = {ratio:.4} at nu = 0.45 (plane stress would read 0.80)");
}
