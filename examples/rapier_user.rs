//! A Rapier user's own world with the lancet in it: their own `PhysicsPipeline` and sets (not
//! `LancetWorld`), the lancet inserted at a pose of their choosing, a calibration block of their
//! own that the tip presses on, their own stepping loop, and the equilibrium check through the
//! library.
//!
//! The cable pulls with a constant 3 mN; the tip stops on the block's face, and the block's
//! contact force must be what virtual work predicts from the cable force alone:
//! F_m = −dU/du + F_c · dN/du with F_c = −λ n (n the face normal into the block), so
//! λ = (F_m + dU/du) / (−n · dN/du).
//!
//! `cargo run --example rapier_user`; `cargo test` runs its test.

use microlancet::kinematics::Linkage;
use microlancet::sim::{self, HostSets, HostView, InputCommand, LancetConfig, LancetHost, SCENE_INTERACTION};
use microlancet::statics::{virtual_work_input_force, HingeSet};
use nalgebra::Vector2;
use rapier2d_f64::prelude::*;

/// The user's world, in the lancet's units: µm, ng, µs (force µN).
struct Bench {
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    /// Simulated time, s.
    time_s: f64,
}

impl Bench {
    /// An empty world stepping at `dt_us` with the given length unit (µm), inside the ranges the
    /// lancet accepts (`microlancet::sim::host`).
    fn new(dt_us: f64, length_unit_um: f64) -> Bench {
        Bench {
            params: IntegrationParameters { dt: dt_us, length_unit: length_unit_um, num_solver_iterations: 8, num_internal_pgs_iterations: 16, ..IntegrationParameters::default() },
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            time_s: 0.0,
        }
    }

    /// The user's own step: no gravity (9.81 m/s² is 1e-5 µm/µs², nothing at this scale).
    fn step(&mut self) {
        self.pipeline.step(
            Vector::ZERO,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        self.time_s += self.params.dt * 1e-6;
    }
}

/// How the lancet reaches into the user's sets.
impl LancetHost for Bench {
    fn view(&self) -> HostView<'_> {
        HostView { params: &self.params, bodies: &self.bodies, impulse_joints: &self.impulse_joints, time_s: self.time_s }
    }

    fn sets(&mut self) -> HostSets<'_> {
        HostSets::new(&self.params, &mut self.bodies, &mut self.colliders, &mut self.impulse_joints, &mut self.multibody_joints).at_time_s(self.time_s)
    }
}

/// What the calibration measured.
#[derive(Debug)]
struct Calibration {
    /// Settled Δu, µm.
    du_um: f64,
    /// Δu at which the tip ball first touches the block face (by construction), µm.
    du_contact_um: f64,
    /// Normal force of the tip on the block from Rapier's contact impulses, mN.
    block_force_mn: f64,
    /// The same force predicted by virtual work from the cable force and the closed form, mN.
    block_force_virtual_work_mn: f64,
    /// Angle between the measured contact force and the block face normal, rad.
    force_angle_rad: f64,
    /// Whether the tip ball is the lancet's only collider pushing on the block (others may lie
    /// within Rapier's prediction distance, with zero impulse).
    only_the_tip_touches: bool,
    /// The library's equilibrium check with the measured block force on the tip.
    equilibrium: sim::EquilibriumReport,
}

/// Cable tension, mN: well above the springs' 1.3 mN at the contact, so the tip presses.
const CABLE_FORCE_MN: f64 = 3.0;
/// Where the tip meets the block, µm of slider travel.
const DU_CONTACT_UM: f64 = -4.0;

/// Builds the bench, inserts the lancet and the block, pulls the cable and settles.
fn calibrate(dt_us: f64, length_unit_um: f64) -> Result<Calibration, Box<dyn std::error::Error>> {
    let linkage = Linkage::paper();
    let (_, _, f1_hz) = sim::dynamics::linear_natural_frequency_hz(&linkage, &LancetConfig::default())?;
    // Medium damping for ζ = 1 on the first mode, so the tip comes to rest on the block.
    let config = LancetConfig { medium_damping_per_s: 2.0 * std::f64::consts::TAU * f1_hz, ..LancetConfig::default() };
    let mut bench = Bench::new(dt_us, length_unit_um);
    // The seed frame anywhere in the user's world: here 250 µm left, 400 µm up, turned 0.6 rad.
    let placement = Pose::new(Vector::new(-250.0, 400.0), 0.6);
    let lancet = sim::insert_lancet(&mut bench, &linkage, &config, placement)?;

    // The block face: through the point the tip ball reaches at DU_CONTACT_UM, facing the tip.
    // The tip moves along m = −dN/du, partly back along its own blade e = (N − F)/|N − F|, so a
    // face square to m would meet the blade first; a face normal between m and e meets the ball
    // first (its nose reaches past the blade's flat end) and still stops the motion.
    let at_contact = linkage.pose(DU_CONTACT_UM)?;
    let m = -linkage.tip_velocity(DU_CONTACT_UM, 1.0)?.normalize();
    let n = (m + (at_contact.n - at_contact.f).normalize()).normalize();
    let half_um = [30.0, 20.0];
    let centre_seed = at_contact.n + n * (config.tip_radius_um + half_um[1]);
    let block_in_seed = Pose::new(Vector::new(centre_seed.x, centre_seed.y), n.y.atan2(n.x) - std::f64::consts::FRAC_PI_2);
    let block = bench.bodies.insert(RigidBodyBuilder::fixed().pose(placement * block_in_seed));
    // SCENE_INTERACTION: Rapier's default groups would not touch the lancet. Friction 0 with the
    // `Min` rule (it outranks the lancet's `Average`): a frictionless face.
    let face = ColliderBuilder::cuboid(half_um[0], half_um[1]).collision_groups(SCENE_INTERACTION).friction(0.0).friction_combine_rule(CoefficientCombineRule::Min);
    let face = bench.colliders.insert_with_parent(face, block, &mut bench.bodies);

    // The user's loop: command, before_step, their own step, after_step.
    let steps = (12.0 / f1_hz / (dt_us * 1e-6)).ceil() as usize;
    let mut state = sim::read_state(&bench, &lancet)?;
    for _ in 0..steps {
        sim::apply_input(&mut bench, &lancet, InputCommand::Force { force_mn: CABLE_FORCE_MN }, config.drive_stiffness_n_per_m, config.drive_force_limit_mn)?;
        let pre = sim::before_step(&bench, &lancet)?;
        bench.step();
        state = sim::after_step(&mut bench, &lancet, pre)?;
    }

    // The tip's force on the block, from the contact impulses (per step, on collider2's body).
    let mut on_block_un = Vector::ZERO;
    let mut touching = Vec::new();
    for pair in bench.narrow_phase.contact_pairs_with(face) {
        let sign = if pair.collider2 == face { 1.0 } else { -1.0 };
        for manifold in pair.manifolds() {
            let impulse: f64 = manifold.points.iter().map(|p| p.data.impulse).sum();
            on_block_un += manifold.data.normal * (sign * impulse / bench.params.dt);
            if impulse != 0.0 {
                touching.push(if pair.collider1 == face { pair.collider2 } else { pair.collider1 });
            }
        }
    }
    let on_block_seed = placement.rotation.inverse() * on_block_un * 1e-3;
    let on_block_seed = Vector2::new(on_block_seed.x, on_block_seed.y);
    let block_force_mn = on_block_seed.dot(&n);

    // Virtual work at the settled Δu: the springs' force plus λ times the force per unit load −n.
    let k = state.k_mn_um_per_rad;
    let springs = virtual_work_input_force(&linkage, state.du_um, k, Vector2::zeros(), HingeSet::Six)?;
    let per_unit_load = virtual_work_input_force(&linkage, state.du_um, k, -n, HingeSet::Six)? - springs;
    let equilibrium = sim::equilibrium_check(&linkage, &state, -on_block_seed)?;
    Ok(Calibration {
        du_um: state.du_um,
        du_contact_um: DU_CONTACT_UM,
        block_force_mn,
        block_force_virtual_work_mn: (CABLE_FORCE_MN - springs) / per_unit_load,
        force_angle_rad: (on_block_seed.perp(&n) / on_block_seed.norm()).asin(),
        only_the_tip_touches: touching == [lancet.tip_collider],
        equilibrium,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let c = calibrate(0.5, 100.0)?;
    println!("tip on the block at Δu = {:.4} µm (face at {:.1} µm)", c.du_um, c.du_contact_um);
    println!("block force {:.5} mN from Rapier's contacts, {:.5} mN by virtual work", c.block_force_mn, c.block_force_virtual_work_mn);
    println!("force {:.1e} rad off the face normal; only the tip ball pushes: {}", c.force_angle_rad, c.only_the_tip_touches);
    let e = &c.equilibrium;
    println!(
        "equilibrium check: actuator {:.5} mN vs {:.5} mN by virtual work with that load; tip {:.2e} µm off the closed form",
        e.force_sim_mn, e.force_analytic_mn, e.tip_error_um
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_block_carries_the_force_virtual_work_predicts() {
        for length_unit_um in [10.0, 100.0] {
            let c = calibrate(0.5, length_unit_um).expect("calibration runs");
            println!("length unit {length_unit_um} µm: {c:?}");
            // The tip rests on the face: within the contact slop (0.005 length units) past it.
            assert!(c.du_um < c.du_contact_um + 0.01 && c.du_um > c.du_contact_um - 0.1, "{c:?}");
            let rel = (c.block_force_mn - c.block_force_virtual_work_mn).abs() / c.block_force_virtual_work_mn;
            assert!(c.block_force_mn > 0.3 && rel < 5e-4, "{c:?}");
            assert!(c.force_angle_rad.abs() < 1e-3 && c.only_the_tip_touches, "{c:?}");
            assert!(c.equilibrium.force_error_rel < 1e-3 && c.equilibrium.tip_error_um < 0.01, "{c:?}");
        }
    }

    #[test]
    fn rapier_default_parameters_are_refused() {
        let mut world = PhysicsWorld::new();
        let e = sim::insert_lancet(&mut HostSets::of_physics_world(&mut world), &Linkage::paper(), &LancetConfig::default(), Pose::identity()).unwrap_err();
        assert!(e.to_string().contains("length_unit = 1 µm") && e.to_string().contains("10 ..= 100 µm"), "{e}");
        assert!(world.bodies.is_empty(), "nothing inserted");
    }
}
