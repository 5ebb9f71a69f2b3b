//! Rapier 0.36.1 soft bodies at plaque scale: the measurements behind "why the plaque is not a Rapier soft body" (issue 9).
//!
//! Run: `cargo run --release --example soft_body_probe [-- 1,3]` (about a minute on one core; the optional list picks
//! tables). Five tables:
//! 1. elasticity: a block compressed by a dead load on a rigid plate, against the plane-strain E/(1−ν²)·w/h, versus
//!    the substep's Courant number, with and without mass scaling;
//! 2. contact: a capsule pressed onto the block by a known force, carried by a free body, by impulse joints and by
//!    multibody joints (revolute as the lancet's links in `src/sim/joints.rs`, and prismatic), each with a rigid-slab
//!    control;
//! 3. tearing: a wedge dragged through the block at fixed depth with a `tear_strain`, at mesh h and h/2;
//! 4. crack band: the per-cell failure strain a strain threshold would need, √(2 G_c/(E h)) (arithmetic, no run);
//! 5. cost: time per step against particle count, and the implied cost of one 5 ms stroke.
//!
//! Units as in `src/units.rs` for the Rapier world: µm, ng, µs; force µN, stress µN/µm² (= MPa), the 2-D Young's
//! modulus `young_modulus` = E·t in µN/µm (t = the device thickness, 30 µm), density ng/µm³.
//! Rapier's default soft-body solver (elastic constraints swept by PGS) throughout: the `fem` feature is NOT enabled,
//! so its implicit solver is not probed here. Single-threaded (no `parallel` feature).

use std::sync::mpsc;
use std::time::Instant;

use microlancet::units::{j_per_m2_to_mn_per_um, kg_per_m3_to_ng_per_um3, mn_to_un, mpa_to_mn_per_um2, DEVICE_THICKNESS_UM};
use rapier2d_f64::prelude::*;

/// Fibrous cap, the material of every run (E from the presets; density as water, assumed).
const CAP_YOUNGS_MPA: f64 = 0.5;
/// Plaque density, kg/m³ (assumed, close to water).
const PLAQUE_DENSITY_KG_PER_M3: f64 = 1000.0;
/// Compressive strain of the elasticity runs: small, so the finite-strain correction is ≪ the effects measured.
const COMPRESSION_STRAIN: f64 = 0.005;
/// Contact skin of the soft bodies, µm: far below the indentations (Rapier's default, h/2, would offset them).
const SKIN_UM: f64 = 0.01;
/// Substeps per Rapier step in every run but the one at the lancet's own step.
const SUBSTEPS: usize = 4;

fn main() {
    let start = Instant::now();
    // Optional argument: the tables to run, e.g. `-- 1,3` (default: all).
    let wanted = std::env::args().nth(1).unwrap_or_else(|| "1,2,3,4,5".into());
    let tables: [fn(); 5] = [elasticity_table, contact_table, tearing_table, crack_band_table, cost_table];
    for (k, table) in tables.iter().enumerate() {
        if wanted.split(',').any(|w| w.trim() == (k + 1).to_string()) {
            table();
        }
    }
    println!("\nTotal run time {:.0} s.", start.elapsed().as_secs_f64());
}

// ---------------------------------------------------------------------------------------------------------------
// The block and the world
// ---------------------------------------------------------------------------------------------------------------

/// A rectangular soft block on x ∈ [−w/2, w/2], y ∈ [0, h], meshed by `SoftBodyBuilder::grid` (right triangles,
/// alternating diagonals), masses lumped ρ·A·t/3 per triangle vertex.
#[derive(Clone, Copy)]
struct Block {
    width_um: f64,
    height_um: f64,
    mesh_um: f64,
    poisson: f64,
    /// Density multiplier (mass scaling); 1 = the physical density.
    mass_scale: f64,
    model: SoftBodyCellModel,
    tear_strain: Option<f64>,
    /// Pin the bottom row (a bonded support) instead of leaving it to a frictionless ground.
    pin_bottom: bool,
    /// Pin the two side columns too (far field of a cut).
    pin_sides: bool,
}

impl Block {
    fn new(width_um: f64, height_um: f64, mesh_um: f64, poisson: f64) -> Self {
        Block { width_um, height_um, mesh_um, poisson, mass_scale: 1.0, model: SoftBodyCellModel::Corotational, tear_strain: None, pin_bottom: false, pin_sides: false }
    }

    /// Particles along x and along y.
    fn counts(&self) -> (usize, usize) {
        ((self.width_um / self.mesh_um).round() as usize + 1, (self.height_um / self.mesh_um).round() as usize + 1)
    }

    /// Index of grid particle (column i, row j), as `SoftBodyBuilder::grid` numbers them.
    fn index(&self, i: usize, j: usize) -> usize {
        i * self.counts().1 + j
    }

    fn youngs_un_per_um2() -> f64 {
        mn_to_un(mpa_to_mn_per_um2(CAP_YOUNGS_MPA))
    }

    fn density_ng_per_um3(&self) -> f64 {
        kg_per_m3_to_ng_per_um3(PLAQUE_DENSITY_KG_PER_M3) * self.mass_scale
    }

    /// Bar wave speed √(E/ρ) of the (scaled) material, µm/µs.
    fn wave_speed_um_per_us(&self) -> f64 {
        (Self::youngs_un_per_um2() / self.density_ng_per_um3()).sqrt()
    }

    /// Mass of the block, ng.
    fn mass_ng(&self) -> f64 {
        self.density_ng_per_um3() * self.width_um * self.height_um * DEVICE_THICKNESS_UM
    }

    /// Plane-strain uniaxial-stress stiffness of the whole block, E/(1−ν²)·t·w/h, µN/µm.
    fn plane_strain_stiffness_un_per_um(&self) -> f64 {
        Self::youngs_un_per_um2() * DEVICE_THICKNESS_UM / (1.0 - self.poisson * self.poisson) * self.width_um / self.height_um
    }

    /// The substep, µs, at Courant number `courant` = dt_sub·c/h.
    fn substep_us(&self, courant: f64) -> f64 {
        courant * self.mesh_um / self.wave_speed_um_per_us()
    }

    fn material(&self) -> SoftBodyMaterial {
        SoftBodyMaterial {
            // 2-D: `young_modulus` is a force per length, E·t.
            young_modulus: Self::youngs_un_per_um2() * DEVICE_THICKNESS_UM,
            poisson_ratio: self.poisson,
            tear_strain: self.tear_strain,
            ..SoftBodyMaterial::default()
        }
    }

    fn pinned(&self) -> Vec<u32> {
        let (nx, ny) = self.counts();
        let mut pins = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                let bottom = self.pin_bottom && j == 0;
                let side = self.pin_sides && (i == 0 || i == nx - 1);
                if bottom || side {
                    pins.push(self.index(i, j) as u32);
                }
            }
        }
        pins
    }

    fn builder(&self) -> SoftBodyBuilder {
        let (nx, ny) = self.counts();
        let half = Vector::new(0.5 * self.width_um, 0.5 * self.height_um);
        let grid = SoftBodyBuilder::grid(Vector::new(0.0, half.y), half, nx, ny);
        let masses = lumped_masses_ng(&grid.positions, &grid.cells, self.density_ng_per_um3());
        grid.masses(masses)
            .material(self.material())
            .cell_model(self.model)
            .particle_radius(SKIN_UM)
            .surface_collider(ColliderBuilder::ball(SKIN_UM).density(0.0).friction(0.0))
            .pinned_particles(self.pinned())
            .gravity_scale(0.0)
            .can_sleep(false)
    }

    /// Mean y of the top row minus that of the bottom row, µm.
    fn current_height_um(&self, world: &PhysicsWorld, sb: SoftBodyHandle) -> f64 {
        let (nx, ny) = self.counts();
        let body = &world.soft_bodies[sb];
        let row_mean = |j: usize| (0..nx).map(|i| body.particle_position(self.index(i, j)).y).sum::<f64>() / nx as f64;
        row_mean(ny - 1) - row_mean(0)
    }
}

/// Lumped particle masses, ng: each triangle gives a third of ρ·A·t to each of its vertices.
fn lumped_masses_ng(positions: &[Vector], cells: &[[u32; 3]], density_ng_per_um3: f64) -> Vec<f64> {
    let mut masses = vec![0.0; positions.len()];
    for cell in cells {
        let [a, b, c] = cell.map(|i| positions[i as usize]);
        let area_um2 = 0.5 * (b - a).perp_dot(c - a).abs();
        for &i in cell {
            masses[i as usize] += density_ng_per_um3 * area_um2 * DEVICE_THICKNESS_UM / 3.0;
        }
    }
    masses
}

/// An empty world without gravity: step `substeps`·`substep_us`, length unit 1 µm (tolerances: allowed contact
/// penetration 0.005 µm, far below every indentation here).
fn world(substep_us: f64, substeps: usize) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = substep_us * substeps as f64;
    world.integration_parameters.num_solver_iterations = substeps;
    world.integration_parameters.length_unit = 1.0;
    world
}

/// The force the contacts put on `collider` during the last step, µN: Σ (n·impulse + t·tangent impulse) over its
/// pairs' solver manifolds, over dt (Rapier reports a soft contact's impulse as the whole step's total).
fn contact_force_un(world: &PhysicsWorld, collider: ColliderHandle) -> Vector {
    let mut impulse = Vector::ZERO;
    for pair in world.narrow_phase.contact_pairs_with(collider) {
        // The manifold normal points from collider1 to collider2: collider1 is pushed along −n.
        let sign = if pair.collider1 == collider { -1.0 } else { 1.0 };
        for manifold in pair.solver_manifolds() {
            let n = manifold.data.normal;
            let t = Vector::new(-n.y, n.x);
            for point in &manifold.points {
                impulse += (n * point.data.impulse + t * point.data.tangent_impulse[0]) * sign;
            }
        }
    }
    impulse / world.integration_parameters.dt
}

/// The moment about `about` of the contact forces on `collider` during the last step, µN·µm (counter-clockwise
/// positive), from each manifold point's impulse at its position on `collider`.
fn contact_moment_un_um(world: &PhysicsWorld, collider: ColliderHandle, about: Vector) -> f64 {
    let pose = world.colliders[collider].position();
    let mut moment = 0.0;
    for pair in world.narrow_phase.contact_pairs_with(collider) {
        let first = pair.collider1 == collider;
        let sign = if first { -1.0 } else { 1.0 };
        for manifold in pair.solver_manifolds() {
            let n = manifold.data.normal;
            let t = Vector::new(-n.y, n.x);
            for point in &manifold.points {
                let at = pose * if first { point.local_p1 } else { point.local_p2 };
                let impulse = (n * point.data.impulse + t * point.data.tangent_impulse[0]) * sign;
                moment += (at - about).perp_dot(impulse);
            }
        }
    }
    moment / world.integration_parameters.dt
}

/// A frictionless fixed slab whose top face is at y = `top_um` (one skin below, so the block starts in touch).
fn insert_ground(world: &mut PhysicsWorld, top_um: f64) -> ColliderHandle {
    let slab = ColliderBuilder::cuboid(200.0, 5.0).friction(0.0);
    world.insert(RigidBodyBuilder::fixed().translation(Vector::new(0.0, top_um - 5.0 - SKIN_UM)), slab).1
}

/// How far the block is from a sane state: the fastest particle (µm/µs), the particle y-range (µm), all finite.
struct Sanity {
    max_speed_um_per_us: f64,
    y_range_um: [f64; 2],
    finite: bool,
}

fn sanity(world: &PhysicsWorld) -> Sanity {
    let mut s = Sanity { max_speed_um_per_us: 0.0, y_range_um: [f64::INFINITY, f64::NEG_INFINITY], finite: true };
    for (_, body) in world.soft_bodies.iter() {
        for (p, v) in body.particle_positions().zip(body.particle_velocities()) {
            s.finite &= p.is_finite() && v.is_finite();
            s.max_speed_um_per_us = s.max_speed_um_per_us.max(v.length());
            s.y_range_um = [s.y_range_um[0].min(p.y), s.y_range_um[1].max(p.y)];
        }
    }
    s
}

// ---------------------------------------------------------------------------------------------------------------
// 1. Elasticity: uniform compression under a dead load
// ---------------------------------------------------------------------------------------------------------------

/// One compression run's result.
struct Compression {
    /// Measured stiffness F/δ over the plane-strain E/(1−ν²)·t·w/h.
    k_ratio: f64,
    /// The contact force Rapier reports on the plate, over the applied load.
    plate_report_ratio: f64,
    /// The same on the ground.
    ground_report_ratio: f64,
    substeps_run: usize,
}

/// A dynamic frictionless plate (translation along y only) resting one skin above the block, with a dead load
/// `load_un` (µN, downward) and a linear damping critical for the plate-on-block mode. Returns (body, collider).
fn insert_loaded_plate(world: &mut PhysicsWorld, block: &Block, load_un: f64, damping_per_us: f64) -> (RigidBodyHandle, ColliderHandle) {
    let plate = RigidBodyBuilder::dynamic()
        .translation(Vector::new(0.0, block.height_um + 5.0 + SKIN_UM))
        .enabled_translations(false, true)
        .lock_rotations()
        .additional_mass(block.mass_ng())
        .linear_damping(damping_per_us)
        .can_sleep(false);
    let (body, collider) = world.insert(plate, ColliderBuilder::cuboid(200.0, 5.0).friction(0.0).density(0.0));
    world.bodies[body].add_force(Vector::new(0.0, -load_un), true);
    (body, collider)
}

/// Compresses `block` between a frictionless ground and a dead-loaded plate, at substep `substep_us` with
/// `substeps` substeps per step; the load gives `COMPRESSION_STRAIN` at the plane-strain stiffness. The strain
/// is read from the particles (top row mean minus bottom row mean), so neither the contact skin nor the contact
/// softness enter it; the load is known, so no contact impulse enters K.
fn compress(block: &Block, substep_us: f64, substeps: usize) -> Compression {
    let mut world = world(substep_us, substeps);
    let sb = world.insert_soft_body(block.builder());
    let ground = insert_ground(&mut world, 0.0);
    let k_ref = block.plane_strain_stiffness_un_per_um();
    let load_un = k_ref * COMPRESSION_STRAIN * block.height_um;
    // Plate-on-block mode: the plate plus a third of the block on the block's spring.
    let omega_per_us = (k_ref / (block.mass_ng() * (1.0 + 1.0 / 3.0))).sqrt();
    let (_, plate) = insert_loaded_plate(&mut world, block, load_un, 2.0 * omega_per_us);
    let period_us = std::f64::consts::TAU / omega_per_us;
    let steps = (8.0 * period_us / world.integration_parameters.dt).ceil() as usize;
    let average_from = steps - (period_us / world.integration_parameters.dt).ceil() as usize;
    let (mut strain, mut plate_un, mut ground_un, mut n) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..steps {
        world.step();
        if k >= average_from {
            strain += 1.0 - block.current_height_um(&world, sb) / block.height_um;
            plate_un += contact_force_un(&world, plate).y;
            ground_un += contact_force_un(&world, ground).y;
            n += 1.0;
        }
    }
    let k_measured = load_un / (strain / n * block.height_um);
    Compression { k_ratio: k_measured / k_ref, plate_report_ratio: plate_un / n / load_un, ground_report_ratio: -ground_un / n / load_un, substeps_run: steps * substeps }
}

fn elasticity_table() {
    println!("Table 1. Uniform compression, dead load on a rigid frictionless plate, frictionless ground, 40 x 20 um block,");
    println!("         mesh 2 um, E = {CAP_YOUNGS_MPA} MPa, t = {DEVICE_THICKNESS_UM} um, strain {:.1} %. K = load / (strain h) from the particles.", 100.0 * COMPRESSION_STRAIN);
    println!("         Courant C = dt_sub c / h_mesh, c = sqrt(E/rho_scaled). Reference: plane strain E/(1-nu^2) t w/h.");
    println!("{:>5} {:>12} {:>6} {:>9} {:>8} {:>14} {:>10} {:>10} {:>9}", "nu", "model", "scale", "dt_sub_us", "C", "K/K_plane_strain", "plate_rep", "ground_rep", "substeps");
    for &poisson in &[0.3, 0.45] {
        let plane_stress_ratio = 1.0 - poisson * poisson;
        for &mass_scale in &[1.0, 100.0] {
            for &courant in &[0.05, 0.1, 0.25, 0.5, 1.0] {
                let block = Block { mass_scale, ..Block::new(40.0, 20.0, 2.0, poisson) };
                compression_row(&block, block.substep_us(courant), SUBSTEPS);
            }
        }
        // The scaling Table 5 would need (Mach 0.1 for the lancet's tip speed), at the Courant number it uses.
        let heavy = Block { mass_scale: 50_000.0, ..Block::new(40.0, 20.0, 2.0, poisson) };
        compression_row(&heavy, heavy.substep_us(0.25), SUBSTEPS);
        let neo = Block { model: SoftBodyCellModel::NeoHookean, ..Block::new(40.0, 20.0, 2.0, poisson) };
        compression_row(&neo, neo.substep_us(0.05), SUBSTEPS);
        // The lancet's own step (src/sim/config.rs: dt 0.5 us, 8 substeps).
        compression_row(&Block::new(40.0, 20.0, 2.0, poisson), 0.5 / 8.0, 8);
        println!("      (plane stress E t w/h would read K/K_plane_strain = {plane_stress_ratio:.4})");
    }
}

fn compression_row(block: &Block, substep_us: f64, substeps: usize) {
    let r = compress(block, substep_us, substeps);
    let courant = substep_us * block.wave_speed_um_per_us() / block.mesh_um;
    let model = if block.model == SoftBodyCellModel::NeoHookean { "NeoHookean" } else { "Corotational" };
    println!(
        "{:>5.2} {:>12} {:>6.0} {:>9.4} {:>8.3} {:>14.4} {:>10.4} {:>10.4} {:>9}",
        block.poisson, model, block.mass_scale, substep_us, courant, r.k_ratio, r.plate_report_ratio, r.ground_report_ratio, r.substeps_run
    );
}

// ---------------------------------------------------------------------------------------------------------------
// 2. Contact against impulse-jointed bodies and multibody links
// ---------------------------------------------------------------------------------------------------------------

/// How the pressing tip is carried: no joint (y only), or a joint to a fixed body 30 µm to its left.
#[derive(Clone, Copy, PartialEq)]
enum Carrier {
    /// A dynamic body free to move along y only (the reference).
    FreeY,
    /// A revolute impulse joint.
    ImpulseRevolute,
    /// A prismatic impulse joint along y (the joint holds the rotation).
    ImpulsePrismatic,
    /// A revolute multibody joint from a fixed root (as the lancet's links).
    MultibodyRevolute,
    /// A prismatic multibody joint along y.
    MultibodyPrismatic,
}

impl Carrier {
    fn name(self) -> &'static str {
        match self {
            Carrier::FreeY => "free body, y only",
            Carrier::ImpulseRevolute => "impulse revolute",
            Carrier::ImpulsePrismatic => "impulse prismatic",
            Carrier::MultibodyRevolute => "multibody revolute",
            Carrier::MultibodyPrismatic => "multibody prismatic",
        }
    }

    fn rotates(self) -> bool {
        matches!(self, Carrier::ImpulseRevolute | Carrier::MultibodyRevolute)
    }
}

/// Lever from the joint to the tip, µm; the tip is a capsule (half-length 3 µm, radius 2 µm), flat side down.
const LEVER_UM: f64 = 30.0;
const CAPSULE_RADIUS_UM: f64 = 2.0;

/// What Rapier reports on the pressing capsule.
struct PressReading {
    /// Mean contact force on the capsule over the last quarter of the run, µN (upward positive).
    contact_un: f64,
    /// Mean moment of the reported contact forces about the joint over that of the load (1 in equilibrium; `None`
    /// without a joint, where the moment is held by the locked rotation).
    moment_ratio: Option<f64>,
    /// Capsule centre's drop, µm.
    capsule_drop_um: f64,
}

/// One press on the soft block: the reading and what the block did.
struct Press {
    reading: PressReading,
    /// Drop of the block's top-centre particle, µm.
    surface_drop_um: f64,
    sanity: Sanity,
    /// Contact over load for the same carrier pressed on a fixed rigid slab instead (the control).
    rigid_ratio: f64,
}

/// A 30 × 4 × 30 µm silicon bar, ng.
fn link_mass_ng() -> f64 {
    kg_per_m3_to_ng_per_um3(microlancet::units::SILICON_DENSITY_KG_PER_M3) * LEVER_UM * 4.0 * DEVICE_THICKNESS_UM
}

/// The link body (origin at the capsule centre) and its capsule. Its mass is the bar's, with the centre of mass
/// at the capsule (`com_mid_bar` false) or half way to the joint (a real link: the lancet's tip is far from its
/// link's centre of mass); inertia m L²/12 about it.
fn insert_link(world: &mut PhysicsWorld, carrier: Carrier, com_mid_bar: bool, capsule_centre: Vector) -> (RigidBodyHandle, ColliderHandle) {
    let com = if com_mid_bar { Vector::new(-0.5 * LEVER_UM, 0.0) } else { Vector::ZERO };
    let mass = MassProperties::new(com, link_mass_ng(), link_mass_ng() * LEVER_UM * LEVER_UM / 12.0);
    let mut body = RigidBodyBuilder::dynamic().translation(capsule_centre).additional_mass_properties(mass).can_sleep(false);
    if carrier == Carrier::FreeY {
        body = body.enabled_translations(false, true).lock_rotations();
    }
    let capsule = ColliderBuilder::capsule_x(3.0, CAPSULE_RADIUS_UM).friction(0.0).density(0.0);
    world.insert(body, capsule)
}

/// The joint from a fixed body at `pivot` to the link (anchor 30 µm left of the capsule centre).
fn insert_carrier_joint(world: &mut PhysicsWorld, carrier: Carrier, link: RigidBodyHandle, pivot: Vector) {
    let root = world.insert_body(RigidBodyBuilder::fixed().translation(pivot));
    let anchor2 = Vector::new(-LEVER_UM, 0.0);
    let revolute = RevoluteJointBuilder::new().local_anchor2(anchor2).contacts_enabled(false);
    let prismatic = PrismaticJointBuilder::new(Vector::new(0.0, 1.0)).local_anchor2(anchor2).contacts_enabled(false);
    match carrier {
        Carrier::FreeY => {}
        Carrier::ImpulseRevolute => {
            world.impulse_joints.insert(root, link, revolute, true);
        }
        Carrier::ImpulsePrismatic => {
            world.impulse_joints.insert(root, link, prismatic, true);
        }
        Carrier::MultibodyRevolute => {
            world.multibody_joints.insert(root, link, revolute, true);
        }
        Carrier::MultibodyPrismatic => {
            world.multibody_joints.insert(root, link, prismatic, true);
        }
    }
}

/// Presses the capsule, resting one skin above y = `surface_um` with its centre at x = 0, on whatever `world` holds
/// below, with a downward force `load_un` at the capsule centre, damped by an explicit force −c·v there (c critical
/// for the tip's mass on the block's local stiffness ≈ E·t), for 20 such periods. Static equilibrium (moments about
/// the joint) gives contact = load for every carrier, to the tilt of the contact resultant.
fn run_press(world: &mut PhysicsWorld, carrier: Carrier, com_mid_bar: bool, load_un: f64, surface_um: f64) -> PressReading {
    let centre0 = Vector::new(0.0, surface_um + CAPSULE_RADIUS_UM + SKIN_UM);
    let pivot = centre0 - Vector::new(LEVER_UM, 0.0);
    let (link, capsule) = insert_link(world, carrier, com_mid_bar, centre0);
    insert_carrier_joint(world, carrier, link, pivot);
    let k_local = Block::youngs_un_per_um2() * DEVICE_THICKNESS_UM;
    // Near-critical damping is all that is needed: the tip of a bar hinged at its other end reflects about a third of
    // its mass (more with the mass at the tip).
    let m_tip = if carrier.rotates() { link_mass_ng() / 3.0 } else { link_mass_ng() };
    let damping = 2.0 * (k_local * m_tip).sqrt();
    let steps = (20.0 * std::f64::consts::TAU * (m_tip / k_local).sqrt() / world.integration_parameters.dt).ceil() as usize;
    let (mut contact, mut moment, mut n) = (0.0, 0.0, 0.0);
    for k in 0..steps {
        load_capsule(world, link, capsule, load_un, damping);
        world.step();
        if 4 * k >= 3 * steps {
            contact += contact_force_un(world, capsule).y;
            moment += contact_moment_un_um(world, capsule, pivot);
            n += 1.0;
        }
    }
    let centre = world.colliders[capsule].position().translation;
    let load_moment = (centre - pivot).perp_dot(Vector::new(0.0, -load_un));
    PressReading { contact_un: contact / n, moment_ratio: (carrier != Carrier::FreeY).then(|| -moment / n / load_moment), capsule_drop_um: centre0.y - centre.y }
}

/// The press on the top centre of a 40 × 20 µm block (mesh 2 µm, ν = 0.3, bottom row pinned) at Courant number 0.1,
/// and the same press on a fixed rigid slab.
fn press(carrier: Carrier, com_mid_bar: bool, load_un: f64) -> Press {
    let block = Block { pin_bottom: true, ..Block::new(40.0, 20.0, 2.0, 0.3) };
    let mut world = world(block.substep_us(0.1), SUBSTEPS);
    let sb = world.insert_soft_body(block.builder());
    let reading = run_press(&mut world, carrier, com_mid_bar, load_un, block.height_um);
    let top_centre = block.index(block.counts().0 / 2, block.counts().1 - 1);
    let surface_drop_um = block.height_um - world.soft_bodies[sb].particle_position(top_centre).y;
    let mut control = self::world(block.substep_us(0.1), SUBSTEPS);
    insert_ground(&mut control, block.height_um);
    let rigid = run_press(&mut control, carrier, com_mid_bar, load_un, block.height_um);
    Press { reading, surface_drop_um, sanity: sanity(&world), rigid_ratio: rigid.contact_un / load_un }
}

/// The load and the damping force at the capsule centre, set afresh each step (world frame).
fn load_capsule(world: &mut PhysicsWorld, link: RigidBodyHandle, capsule: ColliderHandle, load_un: f64, damping: f64) {
    let centre = world.colliders[capsule].position().translation;
    let body = &mut world.bodies[link];
    let velocity = body.velocity_at_point(centre);
    // Rapier keeps user forces and torques until reset, each by its own call.
    body.reset_forces(true);
    body.reset_torques(true);
    body.add_force_at_point(Vector::new(0.0, -load_un) - velocity * damping, centre, true);
}

fn contact_table() {
    println!("\nTable 2. A capsule tip (half-length 3 um, r = 2 um) pressed on a 40 x 20 um block (mesh 2 um, nu 0.3, bottom pinned) by a");
    println!("         known force at its centre; joints 30 um to the left, so contact = load in equilibrium. Courant 0.1.");
    println!("         'com' = where the carrying body's centre of mass is: at the tip, or mid-bar (15 um from the tip, as on a real link).");
    println!("         'moment' = moment of the reported contact forces about the joint over the load's (the lever's own balance);");
    println!("         'rigid_ratio' = contact/load for the same carrier on a fixed rigid slab (the control: the carrier works; a hinged");
    println!("         capsule tilts onto its far end there, so moments give 30/33 = 0.909).");
    println!(
        "{:>20} {:>5} {:>8} {:>11} {:>9} {:>9} {:>12} {:>12} {:>11} {:>15} {:>7} {:>11}",
        "carrier", "com", "load_uN", "contact_uN", "ratio", "moment", "capsule_drop", "surface_drop", "max_v_um/us", "particle_y_um", "finite", "rigid_ratio"
    );
    let cases = [
        (Carrier::FreeY, false),
        (Carrier::ImpulsePrismatic, true),
        (Carrier::ImpulseRevolute, false),
        (Carrier::ImpulseRevolute, true),
        (Carrier::MultibodyPrismatic, false),
        (Carrier::MultibodyRevolute, false),
        (Carrier::MultibodyRevolute, true),
    ];
    for &load_un in &[2.0, 20.0] {
        for &(carrier, com_mid_bar) in &cases {
            let p = press(carrier, com_mid_bar, load_un);
            println!(
                "{:>20} {:>5} {:>8.1} {:>11.3} {:>9.3} {:>9} {:>12.4} {:>12.4} {:>11.2e} {:>7.1}..{:<7.1} {:>7} {:>11.3}",
                carrier.name(),
                if com_mid_bar { "mid" } else { "tip" },
                load_un,
                p.reading.contact_un,
                p.reading.contact_un / load_un,
                p.reading.moment_ratio.map_or("-".to_string(), |m| format!("{m:.3}")),
                p.reading.capsule_drop_um,
                p.surface_drop_um,
                p.sanity.max_speed_um_per_us,
                p.sanity.y_range_um[0],
                p.sanity.y_range_um[1],
                p.sanity.finite,
                p.rigid_ratio
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------------------------
// ---------------------------------------------------------------------------------------------------------------
// 3. Tearing: a wedge dragged at fixed depth
// ---------------------------------------------------------------------------------------------------------------

/// Wedge: 15° included angle, 1 µm tip radius, 12 µm tall, tip down.
fn wedge_collider() -> ColliderBuilder {
    let (half_angle, tip_r, height) = (7.5f64.to_radians(), 1.0, 12.0);
    let mut points: Vec<Vector> = (0..=8)
        .map(|k| {
            let a = -std::f64::consts::FRAC_PI_2 - (std::f64::consts::FRAC_PI_2 - half_angle) + k as f64 / 8.0 * (std::f64::consts::PI - 2.0 * half_angle);
            Vector::new(tip_r * a.cos(), tip_r + tip_r * a.sin())
        })
        .collect();
    let spread = height * half_angle.tan();
    points.push(Vector::new(spread + tip_r, height));
    points.push(Vector::new(-spread - tip_r, height));
    ColliderBuilder::convex_hull(&points).unwrap_or_else(|| ColliderBuilder::ball(tip_r)).friction(0.0).density(0.0)
}

/// Depth of the dragged wedge tip below the surface, and the drag length, µm; tool speed, µm/µs.
const DRAG_DEPTH_UM: f64 = 6.0;
const DRAG_LENGTH_UM: f64 = 20.0;
const TOOL_SPEED_UM_PER_US: f64 = 1.0;

/// One drag's result.
struct Drag {
    tear_events: usize,
    torn_cells: usize,
    /// Soft bodies at the end (1 = nothing split off) and the particle count of the smallest.
    bodies: usize,
    smallest_piece: usize,
    /// Mean horizontal contact force against the motion over the second half of the drag, µN.
    drag_un: f64,
    particles: usize,
    /// CPU time of the run, s.
    seconds: f64,
}

/// Plunges the kinematic wedge from the surface at x = −10 µm to `DRAG_DEPTH_UM`, then drags it `DRAG_LENGTH_UM`
/// along +x at `TOOL_SPEED_UM_PER_US` (Mach 0.045 against c = 22 µm/µs), through a 60 × 20 µm block pinned on its
/// bottom and sides, at Courant number 0.1.
fn drag(mesh_um: f64, tear_strain: f64) -> Drag {
    let block = Block { tear_strain: Some(tear_strain), pin_bottom: true, pin_sides: true, ..Block::new(60.0, 20.0, mesh_um, 0.45) };
    let mut world = world(block.substep_us(0.1), SUBSTEPS);
    world.insert_soft_body(block.builder());
    let start = Vector::new(-10.0, block.height_um + SKIN_UM);
    let (tool, wedge) = world.insert(RigidBodyBuilder::kinematic_velocity_based().translation(start), wedge_collider());
    let (tear_tx, tear_rx) = mpsc::channel();
    let (collision_tx, _c) = mpsc::channel();
    let (force_tx, _f) = mpsc::channel();
    let events = ChannelEventCollector::new(collision_tx, force_tx, tear_tx);
    let dt = world.integration_parameters.dt;
    let plunge_steps = (DRAG_DEPTH_UM / TOOL_SPEED_UM_PER_US / dt).ceil() as usize;
    let drag_steps = (DRAG_LENGTH_UM / TOOL_SPEED_UM_PER_US / dt).ceil() as usize;
    let origin = Instant::now();
    let cpu0 = thread_seconds(origin);
    let (mut drag_sum, mut n, mut tear_events, mut torn_cells) = (0.0, 0.0, 0, 0);
    for k in 0..plunge_steps + drag_steps {
        let velocity = if k < plunge_steps { Vector::new(0.0, -TOOL_SPEED_UM_PER_US) } else { Vector::new(TOOL_SPEED_UM_PER_US, 0.0) };
        world.bodies[tool].set_linvel(velocity, true);
        world.step_with_events(&(), &events);
        while let Ok(event) = tear_rx.try_recv() {
            tear_events += 1;
            torn_cells += event.torn_cells.len();
        }
        if 2 * k >= 2 * plunge_steps + drag_steps {
            drag_sum -= contact_force_un(&world, wedge).x;
            n += 1.0;
        }
    }
    let sizes: Vec<usize> = world.soft_bodies.iter().map(|(_, b)| b.num_particles()).collect();
    Drag {
        tear_events,
        torn_cells,
        bodies: sizes.len(),
        smallest_piece: sizes.iter().copied().min().unwrap_or(0),
        drag_un: drag_sum / n.max(1.0),
        particles: block.counts().0 * block.counts().1,
        seconds: thread_seconds(origin) - cpu0,
    }
}

fn tearing_table() {
    println!("\nTable 3. A 15 deg wedge (tip radius 1 um) plunged {DRAG_DEPTH_UM} um and dragged {DRAG_LENGTH_UM} um at {TOOL_SPEED_UM_PER_US} um/us through a");
    println!("         60 x 20 um block (nu 0.45, pinned bottom and sides, frictionless), Courant 0.1, default min_piece.");
    let g_c_t = |g: f64| mn_to_un(j_per_m2_to_mn_per_um(g)) * DEVICE_THICKNESS_UM;
    println!("         Atkins' sharp-blade force G_c t for comparison: {:.0} uN (G_c = 20 J/m2), {:.0} uN (290 J/m2).", g_c_t(20.0), g_c_t(290.0));
    println!(
        "{:>8} {:>11} {:>8} {:>9} {:>11} {:>10} {:>7} {:>14} {:>9} {:>8}",
        "mesh_um", "tear_strain", "source", "particles", "tear_events", "torn_cells", "bodies", "smallest_piece", "drag_uN", "cpu_s"
    );
    let crack_band = |h: f64| crack_band_strain(20.0, h);
    let rows: [(f64, f64, &str); 6] =
        [(2.0, 0.2, "0.2"), (1.0, 0.2, "0.2"), (2.0, 1.5, "1.5"), (1.0, 1.5, "1.5"), (2.0, crack_band(2.0), "band(20)"), (1.0, crack_band(1.0), "band(20)")];
    for (mesh_um, tear_strain, label) in rows {
        let d = drag(mesh_um, tear_strain);
        println!(
            "{:>8.1} {:>11.2} {:>8} {:>9} {:>11} {:>10} {:>7} {:>14} {:>9.2} {:>8.1}",
            mesh_um, tear_strain, label, d.particles, d.tear_events, d.torn_cells, d.bodies, d.smallest_piece, d.drag_un, d.seconds
        );
    }
    println!("         band(20): the crack-band strain of Table 4 for G_c = 20 J/m2 at that mesh.");
}

// ---------------------------------------------------------------------------------------------------------------
// 4. Crack band arithmetic
// ---------------------------------------------------------------------------------------------------------------

/// The crack-band failure strain √(2 G_c/(E h)) of a fibrous-cap cell of size `h_um` (Bažant & Oh 1983, linear
/// elastic up to failure, one cell wide band).
fn crack_band_strain(g_c_j_per_m2: f64, h_um: f64) -> f64 {
    (2.0 * mn_to_un(j_per_m2_to_mn_per_um(g_c_j_per_m2)) / (Block::youngs_un_per_um2() * h_um)).sqrt()
}

fn crack_band_table() {
    println!("\nTable 4. Crack band (arithmetic, no simulation): the failure strain a cell of size h needs so that a band one cell");
    println!("         wide dissipates G_c, eps_f = sqrt(2 G_c / (E h)), E = {CAP_YOUNGS_MPA} MPa (fibrous cap); and the G the physical");
    println!("         failure strain 0.2 (Teng et al. 2015: stretch 1.18-1.25) dissipates in one band, G = E eps^2 h / 2.");
    println!("{:>10} {:>6} {:>12} {:>16}", "G_c_J/m2", "h_um", "eps_f", "G(0.2)/G_c");
    let e = Block::youngs_un_per_um2();
    for &g_c in &[20.0, 290.0] {
        let g_un_per_um = mn_to_un(j_per_m2_to_mn_per_um(g_c));
        for &h in &[2.0, 1.0, 0.5] {
            let eps_f = crack_band_strain(g_c, h);
            let g_band = 0.5 * e * 0.2 * 0.2 * h;
            println!("{:>10.0} {:>6.1} {:>11.0}% {:>16.1e}", g_c, h, 100.0 * eps_f, g_band / g_un_per_um);
        }
    }
    println!("         (From the source, soft_elastic_constraint.rs: the strain error that drives a non-inverted cell is clamped at");
    println!("         max(100 %, its cap), so a cell cannot carry the stress E eps_f that such a threshold presumes.)");
}

// ---------------------------------------------------------------------------------------------------------------
// 5. Cost
// ---------------------------------------------------------------------------------------------------------------

/// Seconds this thread has run on a CPU (Linux `/proc/thread-self/schedstat`, first field, ns), so that the other
/// processes of a shared machine do not count; wall-clock time where that file is unreadable.
fn thread_seconds(wall_origin: Instant) -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|ns| ns.parse::<f64>().ok()))
        .map_or_else(|| wall_origin.elapsed().as_secs_f64(), |ns| ns * 1e-9)
}

/// CPU time per Rapier step, ms, with `substeps` substeps, of a 62 × 31 µm block at `mesh_um` (bottom pinned) under
/// a kinematic capsule held 0.5 µm into its top, after 20 warm-up steps: the fastest of 5 batches of 10 steps.
/// Also the particle count.
fn step_cost_ms(mesh_um: f64, substeps: usize) -> (usize, f64) {
    let block = Block { pin_bottom: true, ..Block::new(62.0, 31.0, mesh_um, 0.45) };
    let mut world = world(block.substep_us(0.25), substeps);
    world.insert_soft_body(block.builder());
    let centre = Vector::new(0.0, block.height_um + CAPSULE_RADIUS_UM + SKIN_UM);
    let (tool, _) = world.insert(RigidBodyBuilder::kinematic_velocity_based().translation(centre), ColliderBuilder::capsule_x(3.0, CAPSULE_RADIUS_UM).friction(0.0));
    let dt = world.integration_parameters.dt;
    world.bodies[tool].set_linvel(Vector::new(0.0, -0.5 / (20.0 * dt)), true);
    for _ in 0..20 {
        world.step();
    }
    world.bodies[tool].set_linvel(Vector::ZERO, true);
    let (batch, origin) = (10, Instant::now());
    let fastest_s = (0..5)
        .map(|_| {
            let t0 = thread_seconds(origin);
            for _ in 0..batch {
                world.step();
            }
            thread_seconds(origin) - t0
        })
        .fold(f64::INFINITY, f64::min);
    (block.counts().0 * block.counts().1, fastest_s * 1e3 / batch as f64)
}

/// One stroke's length, µs, and the tip's path along it, µm (the lead's budget: 2000 steps of 2.5 µs, ≈ 50 µm).
const STROKE_US: f64 = 5000.0;
const STROKE_PATH_UM: f64 = 50.0;

fn cost_table() {
    let tip_speed_um_per_us = STROKE_PATH_UM / STROKE_US;
    let c_phys = Block::new(1.0, 1.0, 1.0, 0.3).wave_speed_um_per_us();
    let c_min = tip_speed_um_per_us / 0.1;
    println!("\nTable 5. CPU time per step (one core, release, fastest of 5 batches), 62 x 31 um block (bottom pinned) under a pressed capsule,");
    println!("         at Courant 0.25 (the stiffness within 2 %, Table 1), and one {STROKE_US:.0} us stroke at that substep, 16 substeps a step:");
    println!(
        "         'physical': rho = {PLAQUE_DENSITY_KG_PER_M3} kg/m3, c = {c_phys:.1} um/us; 'scaled': mass scaling {:.0}, the largest with Mach = v_tip/c <= 0.1",
        (c_phys / c_min).powi(2)
    );
    println!("         for v_tip = {STROKE_PATH_UM} um per stroke = {tip_speed_um_per_us} um/us (c = {c_min:.2} um/us).");
    println!("{:>8} {:>9} {:>11} {:>12} {:>13} {:>15} {:>17}", "mesh_um", "particles", "ms/step(4)", "ms/step(16)", "us/substep", "stroke_phys_s", "stroke_scaled_s");
    for &mesh_um in &[2.0, 1.0, 0.5] {
        let (particles, ms4) = step_cost_ms(mesh_um, 4);
        let (_, ms16) = step_cost_ms(mesh_um, 16);
        let stroke_s = |c: f64| {
            let substeps = STROKE_US / (0.25 * mesh_um / c);
            substeps / 16.0 * ms16 * 1e-3
        };
        println!("{:>8.1} {:>9} {:>11.3} {:>12.3} {:>13.1} {:>15.0} {:>17.2}", mesh_um, particles, ms4, ms16, ms16 / 16.0 * 1e3, stroke_s(c_phys), stroke_s(c_min));
    }
}
