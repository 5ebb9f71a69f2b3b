//! Stage 5b: the cutting strokes of a scene in Rapier: tip contact forces on plaque cells, cell
//! removal by the scene's cut criterion, the loaded quasi-static equilibrium check, and the
//! dynamic wall clearance.
//!
//! The Rapier world is the catheter's (seed) frame: the lancet is inserted at the identity, and
//! the vessel — walls and plaque cells on one body — is placed at seed ← vessel.
//! The catheter feed is applied by moving that body, ramped over the first 5 % of each stroke, so
//! the relative motion is the one of a catheter advancing toward the plaque. Everything reported
//! is in the vessel frame, µm and mN.

use std::collections::BTreeSet;

use nalgebra::{Point2, Vector2};
use rapier2d_f64::prelude::*;
use serde::Serialize;

use crate::clearance::{ClearanceReport, ClearanceTracker, Method, Observation};
use crate::kinematics::JointPoints;
use crate::kinematics::{point_velocity_at, MovingLink};
use crate::scene::{CutCriterion, Material, Scene};
use crate::sim::{self, InputCommand, LancetConfig, LancetHandles, LancetWorld, SimError, StepSettings, SCENE_INTERACTION};
use crate::statics::{virtual_work_input_force, HingeSet};
use crate::units;

/// An actuator force at or above this fraction of the limit counts as force-limited.
const FORCE_LIMIT_FRACTION: f64 = 0.999;

/// Fraction of a stroke period over which the feed is ramped in.
const FEED_RAMP_FRACTION: f64 = 0.05;

/// One step's measurements, vessel frame.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StepSample {
    /// Simulated time, s.
    pub time_s: f64,
    /// 0-based stroke.
    pub stroke: u32,
    /// Commanded Δu, µm.
    pub du_command_um: f64,
    /// Measured Δu, µm.
    pub du_um: f64,
    /// Actuator force on B (pulling positive), mN.
    pub input_force_mn: f64,
    /// Virtual-work input force for the measured tip force and the hinge springs, mN.
    pub virtual_work_force_mn: f64,
    /// Contact force of the plaque and walls on the tip, vessel frame, mN.
    pub tip_force_mn: [f64; 2],
    /// Normal part (sum of |normal| over contacts), mN.
    pub tip_normal_mn: f64,
    /// Tangential (friction) part, mN.
    pub tip_tangential_mn: f64,
    /// Number of tip contact points.
    pub contacts: usize,
    /// Plaque area removed so far, µm².
    pub removed_area_um2: f64,
    /// Wall clearance of the device at this step, µm (`None` if no wall is in reach).
    pub clearance_um: Option<f64>,
    /// Tip position, vessel frame, µm.
    pub tip_um: [f64; 2],
    /// ρ_k at the measured Δu (eq. 36); `None` at a dead centre.
    pub rho_k: Option<f64>,
    /// Elastic energy of the six hinges at the measured hinge rotations, U_R (eq. 4), nJ.
    pub elastic_energy_nj: f64,
    /// Work done by the actuator so far, ∫ F_m d(−u), nJ.
    pub input_work_nj: f64,
}

/// A contact point on the tip, vessel frame.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TipContact {
    /// Point, µm.
    pub point_um: [f64; 2],
    /// Force of the plaque/wall on the tip there, mN.
    pub force_mn: [f64; 2],
}

/// Per-stroke results.
#[derive(Debug, Clone, Serialize)]
pub struct StrokeSummary {
    /// 0-based stroke.
    pub stroke: u32,
    /// Cells removed.
    pub removed_cells: usize,
    /// Area removed, µm².
    pub removed_area_um2: f64,
    /// Volume removed (area × device thickness), µm³.
    pub removed_volume_um3: f64,
    /// Largest |tip force|, mN.
    pub peak_tip_force_mn: f64,
    /// Largest actuator force, mN.
    pub peak_input_force_mn: f64,
    /// RMS of F_sim − F_vw over the stroke / max |F_vw|: the quasi-static equilibrium residual.
    pub equilibrium_residual_rel: f64,
    /// max |F_sim − F_vw| / max |F_vw| over the stroke (transients when cells break off).
    pub equilibrium_residual_max_rel: f64,
    /// Materials cut.
    pub materials_cut: Vec<String>,
    /// Deepest Δu the slider reached, µm (the program asks for −amplitude).
    pub du_reached_um: f64,
    /// Whether the actuator hit its force limit during the stroke (the stroke then falls short).
    pub force_limited: bool,
}

/// Whether this design can cut this plaque at this cable force.
#[derive(Debug, Clone, Serialize)]
pub struct ForceMargin {
    /// Criterion.
    pub criterion: CutCriterion,
    /// Largest force the tip can exert along its path with the cable at its limit, at the start of
    /// the stroke (Δu = 0, no spring load): ρ_k(0) · F_limit, mN.
    pub available_tip_force_mn: f64,
    /// The same at full stroke, ρ_k(−A) (F_limit − F_springs(−A)), mN: what is left once the
    /// hinges are wound up.
    pub available_tip_force_full_stroke_mn: f64,
    /// Force needed per material present (name, mN).
    pub required_force_mn: Vec<(String, f64)>,
    /// Smallest available / required over the materials present, at Δu = 0 (∞ with no plaque).
    pub margin: f64,
    /// The same at full stroke.
    pub margin_full_stroke: f64,
}

/// The summary of `microlancet simulate`.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationSummary {
    /// Scene name.
    pub scene: String,
    /// Strokes simulated.
    pub strokes: u32,
    /// Steps simulated.
    pub steps: usize,
    /// Plaque cells at the start.
    pub cells: usize,
    /// Total area removed, µm².
    pub removed_area_um2: f64,
    /// Total volume removed, µm³.
    pub removed_volume_um3: f64,
    /// Largest |tip contact force|, mN.
    #[serde(rename = "peak_tip_force_mN")]
    pub peak_tip_force_mn: f64,
    /// Largest actuator force, mN.
    #[serde(rename = "peak_input_force_mN")]
    pub peak_input_force_mn: f64,
    /// Largest contact force on the links other than the cutting edge (the device binding in
    /// the lumen), mN.
    #[serde(rename = "peak_link_contact_force_mN")]
    pub peak_link_contact_force_mn: f64,
    /// Smallest wall clearance under the contact loads, µm.
    pub min_wall_clearance_um: f64,
    /// Largest per-stroke RMS equilibrium residual (relative to the stroke's peak force).
    pub equilibrium_residual_rel: f64,
    /// Largest per-stroke peak equilibrium residual.
    pub equilibrium_residual_max_rel: f64,
    /// Force margin of the cut criterion.
    pub force_margin: ForceMargin,
    /// Materials cut.
    pub materials_cut: Vec<String>,
    /// Per stroke.
    pub per_stroke: Vec<StrokeSummary>,
    /// Catheter feed reached at the end, µm (less than strokes × feed when the tip was blocked).
    pub feed_um: f64,
    /// Dynamic clearance report.
    pub clearance: ClearanceReport,
    /// Recording written, if any (set by the caller).
    pub recording: Option<String>,
}

/// What a simulation reports as it goes (a recorder, a progress bar).
pub trait SimObserver {
    /// Before the first step: walls (vessel frame polylines), cells, the analytic tip path.
    fn start(&mut self, _scene: &Scene, _analytic_tip_path_um: &[[f64; 2]]) -> Result<(), SimError> {
        Ok(())
    }
    /// After each step: the sample, joint points in the vessel frame, tip contacts, clearance segment.
    fn step(&mut self, _sample: &StepSample, _joints: &JointPoints, _contacts: &[TipContact], _clearance: Option<([f64; 2], [f64; 2])>) -> Result<(), SimError> {
        Ok(())
    }
    /// Cells removed at this time (indices into `scene.cells`).
    fn cells_removed(&mut self, _time_s: f64, _cells: &[usize]) -> Result<(), SimError> {
        Ok(())
    }
    /// Fraction of the run done, 0..1.
    fn progress(&mut self, _fraction: f64) {}
}

/// An observer that does nothing.
pub struct NoObserver;
impl SimObserver for NoObserver {}

/// The force one cell needs for the criterion, mN.
pub fn required_cut_force_mn(criterion: CutCriterion, material: &Material, cell_size_um: f64, thickness_um: f64) -> f64 {
    match criterion {
        // Contact stress over the cell face (cell edge × device thickness) reaches the strength.
        CutCriterion::Strength => units::mpa_to_mn_per_um2(material.strength_mpa) * cell_size_um * thickness_um,
        // Tip force reaches toughness × cut width (the device thickness).
        CutCriterion::Toughness => units::j_per_m2_to_mn_per_um(material.toughness_j_per_m2) * thickness_um,
    }
}

/// The tip force the cable can deliver along the tip path at Δu by virtual work:
/// ρ_k(Δu) (F_limit − F_springs(Δu)), mN (zero when the springs alone take the whole limit).
pub fn available_tip_force_mn(scene: &Scene, du_um: f64) -> Result<f64, SimError> {
    let l = &scene.device.linkage;
    let springs = virtual_work_input_force(l, du_um, l.design.hinges.k_mn_um_per_rad, Vector2::zeros(), HingeSet::Six)?;
    Ok(l.rho_k(du_um)? * (scene.stroke.force_limit_mn - springs).max(0.0))
}

fn force_margin(scene: &Scene) -> Result<ForceMargin, SimError> {
    let available = available_tip_force_mn(scene, 0.0)?;
    let available_full = available_tip_force_mn(scene, -scene.stroke.amplitude_um)?;
    let mut required: Vec<(String, f64)> = Vec::new();
    for d in &scene.deposits {
        let name = format!("{:?}", d.material.kind).to_lowercase();
        let f = required_cut_force_mn(scene.criterion, &d.material, scene.cell_size_um, units::DEVICE_THICKNESS_UM);
        if !required.iter().any(|(n, _)| *n == name) {
            required.push((name, f));
        }
    }
    let margin = required.iter().map(|(_, f)| available / f).fold(f64::INFINITY, f64::min);
    let margin_full = required.iter().map(|(_, f)| available_full / f).fold(f64::INFINITY, f64::min);
    Ok(ForceMargin {
        criterion: scene.criterion,
        available_tip_force_mn: available,
        available_tip_force_full_stroke_mn: available_full,
        required_force_mn: required,
        margin,
        margin_full_stroke: margin_full,
    })
}

fn seed_from_vessel(scene: &Scene, feed_um: f64) -> Pose {
    scene.device.placement.fed(feed_um).vessel_from_seed().inverse()
}

fn feed_at(scene: &Scene, t_s: f64) -> f64 {
    let p = &scene.stroke;
    let k = p.stroke_at(t_s);
    let x = ((t_s - f64::from(k) * p.period_s()) / (FEED_RAMP_FRACTION * p.period_s())).clamp(0.0, 1.0);
    p.feed_per_stroke_um * (f64::from(k.saturating_sub(1)) + if k == 0 { 0.0 } else { x * x * (3.0 - 2.0 * x) })
}

/// The Rapier world of a scene: lancet at the identity, vessel body with walls and cells.
pub struct SceneWorld {
    /// The world.
    pub world: LancetWorld,
    /// The lancet.
    pub lancet: LancetHandles,
    /// The vessel body (fixed, moved by the feed) carrying walls and plaque.
    pub vessel: RigidBodyHandle,
    /// Collider of each cell, by cell index (`None` once removed).
    pub cell_colliders: Vec<Option<ColliderHandle>>,
}

/// Refuses a scene whose step lies outside the range the lancet's multibody was verified with,
/// naming the scene's key (the host check would name Rapier's `dt`). Checked here, not at load:
/// quasi-static uses of a scene (clearance) never step the multibody.
fn check_scene_step(scene: &Scene) -> Result<(), SimError> {
    let config = LancetConfig { link_width_um: scene.device.link_width_um, tip_radius_um: scene.device.tip_radius_um, ..LancetConfig::default() };
    let (dt_min_us, dt_max_us) = sim::verified_dt_range_us(&scene.device.linkage, &config)?;
    let dt_us = units::s_to_us(scene.sim.dt_s);
    if (dt_min_us..=dt_max_us).contains(&dt_us) {
        return Ok(());
    }
    let period_s = scene.stroke.period_s();
    let (fewest, most) = ((period_s / units::us_to_s(dt_max_us)).ceil(), (period_s / units::us_to_s(dt_min_us)).floor());
    Err(SimError::InvalidConfig {
        field: "sim.steps_per_stroke",
        problem: format!(
            "{}: a step of {dt_us:.4} µs is outside the {dt_min_us:.4}–{dt_max_us:.4} µs the lancet's multibody was verified with; give steps_per_stroke between {fewest} and {most} for this {period_s} s stroke",
            scene.source.display()
        ),
    })
}

/// Builds the scene's Rapier world.
///
/// # Errors
/// [`SimError`] when the lancet cannot be inserted.
pub fn build_world(scene: &Scene) -> Result<SceneWorld, SimError> {
    let settings = StepSettings { dt_s: scene.sim.dt_s, substeps: scene.sim.substeps as usize, ..StepSettings::default() };
    check_scene_step(scene)?;
    let mut world = LancetWorld::new(settings)?;
    // Contact recycling reuses a pair's contact points while the relative pose moves less than
    // 5 % of length_unit (5 µm here): a scraping tip then pushes on stale points that are
    // already microns away, and jams. Recompute contacts every step.
    world.params.contact_recycling = false;
    let config = LancetConfig {
        link_width_um: scene.device.link_width_um,
        tip_radius_um: scene.device.tip_radius_um,
        medium_damping_per_s: scene.sim.medium_damping_per_s,
        drive_force_limit_mn: scene.stroke.force_limit_mn,
        ..LancetConfig::default()
    };
    let lancet = sim::insert_lancet(&mut world, &scene.device.linkage, &config, Pose::identity())?;
    // A fixed body, moved only while the feed ramps: Rapier refreshes every collider of a
    // kinematic body in the broad phase at every step, which would cost O(cells) per step.
    let vessel = world.bodies.insert(RigidBodyBuilder::fixed().pose(seed_from_vessel(scene, 0.0)).build());
    for wall in scene.lumen.walls() {
        let pts: Vec<Vector> = wall.points_um.iter().map(|p| Vector::new(p.x, p.y)).collect();
        let c = ColliderBuilder::polyline(pts, None).collision_groups(SCENE_INTERACTION).friction(0.0).build();
        world.colliders.insert_with_parent(c, vessel, &mut world.bodies);
    }
    let mut cell_colliders = Vec::with_capacity(scene.cells.len());
    for (i, cell) in scene.cells.iter().enumerate() {
        let h = 0.5 * cell.size_um;
        let c = ColliderBuilder::cuboid(h, h)
            .translation(Vector::new(cell.centre_um[0], cell.centre_um[1]))
            .collision_groups(SCENE_INTERACTION)
            .friction(cell.material.friction)
            .user_data(i as u128 + 1)
            .build();
        cell_colliders.push(Some(world.colliders.insert_with_parent(c, vessel, &mut world.bodies)));
    }
    world.settle_setup();
    let sw = SceneWorld { world, lancet, vessel, cell_colliders };
    check_initial_overlap(&sw)?;
    Ok(sw)
}

/// Largest penetration of scene colliders into the device allowed at the start, µm.
const INITIAL_OVERLAP_TOLERANCE_UM: f64 = 0.01;

/// A device that starts inside the plaque would be blown out of it by Rapier's penetration
/// recovery on the first step: refuse it with the depth to move by.
fn check_initial_overlap(sw: &SceneWorld) -> Result<(), SimError> {
    let l = &sw.lancet;
    let mut deepest = 0.0_f64;
    for mine in l.link_colliders.iter().chain([&l.blade_collider, &l.tip_collider]) {
        for pair in sw.world.narrow_phase.contact_pairs_with(*mine) {
            for m in pair.manifolds() {
                for c in m.points.iter() {
                    deepest = deepest.max(-c.dist);
                }
            }
        }
    }
    if deepest > INITIAL_OVERLAP_TOLERANCE_UM {
        return Err(SimError::InvalidConfig {
            field: "device.offset_x_um",
            problem: format!("the device overlaps the plaque or wall by {deepest:.3} µm at the neutral pose (cells are whole squares of cutting.cell_size_um whose centres lie in the deposit); move the device away by at least that much"),
        });
    }
    Ok(())
}

/// Running RMS and peak of F_sim − F_vw over a stroke.
#[derive(Default)]
struct ResidualAccumulator {
    sum_sq: f64,
    n: usize,
    peak_residual: f64,
    peak_force: f64,
}

impl ResidualAccumulator {
    fn push(&mut self, sim_mn: f64, vw_mn: f64) {
        let r = sim_mn - vw_mn;
        self.sum_sq += r * r;
        self.n += 1;
        self.peak_residual = self.peak_residual.max(r.abs());
        self.peak_force = self.peak_force.max(vw_mn.abs());
    }

    /// (RMS / peak force, peak residual / peak force), and reset. The floor of 1 µN keeps an
    /// idle stroke finite.
    fn take(&mut self) -> (f64, f64) {
        let scale = self.peak_force.max(1e-3);
        let out = ((self.sum_sq / self.n.max(1) as f64).sqrt() / scale, self.peak_residual / scale);
        *self = ResidualAccumulator::default();
        out
    }
}

/// A contact on the mechanism after a step, seed frame.
struct MechContact {
    /// Which link the collider belongs to.
    link: MovingLink,
    /// Whether it is the cutting edge (the blade F-N or the tip ball).
    cutting: bool,
    /// Contact point, µm.
    point: Vector,
    /// Force of the scene on the mechanism there, µN.
    force_un: Vector,
    /// |normal force|, µN.
    normal_un: f64,
    /// |tangential force|, µN.
    tangential_un: f64,
    /// The plaque cell touched, if any.
    cell: Option<usize>,
}

/// Every contact of the scene on the mechanism's colliders after a step.
fn mechanism_contacts(sw: &SceneWorld) -> Vec<MechContact> {
    let w = &sw.world;
    let l = &sw.lancet;
    let links = [MovingLink::Link2, MovingLink::Link3, MovingLink::Link4, MovingLink::Link6, MovingLink::Slider];
    let mut colliders: Vec<(ColliderHandle, MovingLink, bool)> = l.link_colliders.iter().zip(links).map(|(&c, k)| (c, k, false)).collect();
    colliders.push((l.blade_collider, MovingLink::Link3, true));
    colliders.push((l.tip_collider, MovingLink::Link3, true));
    let mut out = Vec::new();
    for (mine, link, cutting) in colliders {
        for pair in w.narrow_phase.contact_pairs_with(mine) {
            if !pair.has_any_active_contact() {
                continue;
            }
            // Impulses act on collider2's body; we want the force on the mechanism.
            let sign = if pair.collider2 == mine { 1.0 } else { -1.0 };
            let other = if pair.collider1 == mine { pair.collider2 } else { pair.collider1 };
            let cell = w.colliders.get(other).map(|c| c.user_data).filter(|&u| u > 0).map(|u| (u - 1) as usize);
            let Some(c1) = w.colliders.get(pair.collider1) else { continue };
            for manifold in pair.manifolds().iter() {
                let n = manifold.data.normal;
                let t = Vector::new(-n.y, n.x);
                for c in manifold.points.iter() {
                    let f_n = n * (sign * c.data.impulse / w.params.dt);
                    let f_t = t * (sign * c.data.tangent_impulse[0] / w.params.dt);
                    out.push(MechContact {
                        link,
                        cutting,
                        point: c1.position().transform_point(c.local_p1),
                        force_un: f_n + f_t,
                        normal_un: f_n.length(),
                        tangential_un: f_t.length(),
                        cell,
                    });
                }
            }
        }
    }
    out
}

/// Input force by virtual work with the contact forces where they act:
/// F_m = −dU/du + Σ F_c · dP_c/du, mN.
fn virtual_work_force_with_contacts(linkage: &crate::kinematics::Linkage, du_um: f64, k_mn_um_per_rad: f64, contacts: &[MechContact]) -> Result<f64, SimError> {
    let mut f = virtual_work_input_force(linkage, du_um, k_mn_um_per_rad, Vector2::zeros(), HingeSet::Six)?;
    if contacts.is_empty() {
        return Ok(f);
    }
    let (pose, rates) = (linkage.pose(du_um)?, linkage.rates(du_um, 1.0)?);
    for c in contacts {
        let v = point_velocity_at(&pose, &rates, c.link, Point2::new(c.point.x, c.point.y), 1.0);
        f += units::un_to_mn(c.force_un.x * v.x + c.force_un.y * v.y);
    }
    Ok(f)
}

fn to_vessel(pose: &Pose, p: Vector) -> [f64; 2] {
    let q = pose.transform_point(p);
    [q.x, q.y]
}

/// Runs every stroke of the scene.
///
/// # Errors
/// [`SimError`] when the simulation leaves the assembling range or produces a non-finite value.
pub fn simulate(scene: &Scene, observer: &mut dyn SimObserver, samples: &mut Vec<StepSample>) -> Result<SimulationSummary, SimError> {
    let linkage = &scene.device.linkage;
    let mut sw = build_world(scene)?;
    let analytic: Vec<[f64; 2]> = (0..=200)
        .map(|i| -scene.stroke.amplitude_um * f64::from(i) / 200.0)
        .map(|du| {
            linkage.pose(du).map(|p| {
                let q = scene.device.placement.point_to_vessel(p.n);
                [q.x, q.y]
            })
        })
        .collect::<Result<_, _>>()?;
    observer.start(scene, &analytic)?;
    let dt = scene.sim.dt_s;
    let total_steps = (f64::from(scene.stroke.strokes) * f64::from(scene.sim.steps_per_stroke)) as usize;
    let margin = force_margin(scene)?;
    let thickness = units::DEVICE_THICKNESS_UM;
    let mut tracker = ClearanceTracker::new(&scene.name, Method::Dynamic);
    let mut per_stroke: Vec<StrokeSummary> = Vec::new();
    let mut removed_total = 0.0;
    let mut all_materials: BTreeSet<String> = BTreeSet::new();
    let mut acc = ResidualAccumulator::default();
    let mut feed_applied = 0.0_f64;
    let (mut input_work_nj, mut last_du_um, mut last_input_force_mn) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut feed_moved = 0.0_f64;
    let mut last_tip_force_mn = 0.0_f64;
    // Largest feed increment per step: the ramp's steepest slope (smoothstep: 1.5 × mean).
    let feed_step_um = 1.5 * scene.stroke.feed_per_stroke_um * dt / (FEED_RAMP_FRACTION * scene.stroke.period_s());
    let (mut peak_tip, mut peak_in, mut peak_link) = (0.0_f64, 0.0_f64, 0.0_f64);
    for step in 0..total_steps {
        let t = step as f64 * dt;
        let stroke = scene.stroke.stroke_at(t);
        if per_stroke.len() <= stroke as usize {
            if let Some(last) = per_stroke.last_mut() {
                (last.equilibrium_residual_rel, last.equilibrium_residual_max_rel) = acc.take();
            }
            per_stroke.push(StrokeSummary {
                stroke,
                removed_cells: 0,
                removed_area_um2: 0.0,
                removed_volume_um3: 0.0,
                peak_tip_force_mn: 0.0,
                peak_input_force_mn: 0.0,
                equilibrium_residual_rel: 0.0,
                equilibrium_residual_max_rel: 0.0,
                materials_cut: Vec::new(),
                du_reached_um: 0.0,
                force_limited: false,
            });
        }
        let t_next = t + dt;
        let du_cmd = scene.stroke.du_at(t_next);
        let rate = (scene.stroke.du_at(t_next + 0.5 * dt) - scene.stroke.du_at(t_next - 0.5 * dt)) / dt;
        // The catheter advances only while the tip load stays below what the cable could push
        // through the linkage (ρ_k F_limit): a blocked tip stalls the feed instead of being
        // driven into uncuttable plaque by a vessel body moved with unlimited force.
        let feed_target = feed_at(scene, t_next);
        if last_tip_force_mn < margin.available_tip_force_mn {
            feed_applied = feed_applied.max(feed_target.min(feed_applied + feed_step_um));
        }
        let vessel_pose = seed_from_vessel(scene, feed_applied);
        // Moving the vessel body re-inserts every plaque collider in the broad phase: only do it
        // while the feed changes.
        if feed_applied != feed_moved {
            if let Some(b) = sw.world.bodies.get_mut(sw.vessel) {
                b.set_position(vessel_pose, true);
            }
            feed_moved = feed_applied;
        }
        sim::apply_input(
            &mut sw.world,
            &sw.lancet,
            InputCommand::Displacement { du_um: du_cmd, rate_um_per_s: rate },
            LancetConfig::default().drive_stiffness_n_per_m,
            scene.stroke.force_limit_mn,
        )?;
        let state = sim::step_lancet(&mut sw.world, &sw.lancet)?;
        let all = mechanism_contacts(&sw);
        let edge: Vec<&MechContact> = all.iter().filter(|c| c.cutting).collect();
        let tip_force_un = edge.iter().fold(Vector::ZERO, |acc, c| acc + c.force_un);
        let tip_total_mn = units::un_to_mn(tip_force_un.length());
        last_tip_force_mn = tip_total_mn;
        // Tip velocity of the closed form at the measured Δu and rate, seed frame (None at a dead centre).
        let tip_velocity_seed = linkage.tip_velocity(state.du_um, state.du_rate_um_per_s).ok();
        let tip_resisting_mn = match tip_velocity_seed {
            Some(v) if v.norm() > 0.0 => units::un_to_mn((-(tip_force_un.x * v.x + tip_force_un.y * v.y) / v.norm()).max(0.0)),
            _ => 0.0,
        };
        let link_force_un = all.iter().filter(|c| !c.cutting).fold(Vector::ZERO, |acc, c| acc + c.force_un);
        peak_link = peak_link.max(units::un_to_mn(link_force_un.length()));
        let force_vw_mn = virtual_work_force_with_contacts(linkage, state.force_du_um, state.k_mn_um_per_rad, &all)?;
        // Normal load of the cutting edge on each touched cell.
        let mut per_cell: Vec<(usize, f64)> = Vec::new();
        for c in &edge {
            if let Some(i) = c.cell {
                match per_cell.iter_mut().find(|(j, _)| *j == i) {
                    Some((_, f)) => *f += c.normal_un,
                    None => per_cell.push((i, c.normal_un)),
                }
            }
        }
        // Cells whose load exceeds the criterion.
        let mut cut: Vec<usize> = Vec::new();
        for &(i, normal_un) in &per_cell {
            let cell = &scene.cells[i];
            let need = required_cut_force_mn(scene.criterion, &cell.material, cell.size_um, thickness);
            let load = match scene.criterion {
                CutCriterion::Strength => units::un_to_mn(normal_un),
                // The part of the tip load that resists the tip's motion does the cutting; the
                // wall-normal part is carried by the structure.
                CutCriterion::Toughness => tip_resisting_mn,
            };
            if load >= need {
                cut.push(i);
            }
        }
        cut.sort_unstable();
        cut.dedup();
        let s = per_stroke.last_mut().ok_or(SimError::MissingHandle { what: "stroke summary" })?;
        for &i in &cut {
            if let Some(h) = sw.cell_colliders[i].take() {
                sw.world.colliders.remove(h, &mut sw.world.islands, &mut sw.world.bodies, &mut sw.world.soft_bodies, true);
                let cell = &scene.cells[i];
                let area = cell.size_um * cell.size_um;
                removed_total += area;
                s.removed_cells += 1;
                s.removed_area_um2 += area;
                s.removed_volume_um3 += area * thickness;
                let name = format!("{:?}", cell.material.kind).to_lowercase();
                if !s.materials_cut.contains(&name) {
                    s.materials_cut.push(name.clone());
                }
                all_materials.insert(name);
            }
        }
        let to_v = |p: Point2<f64>| {
            let q = vessel_pose.inverse().transform_point(Vector::new(p.x, p.y));
            Point2::new(q.x, q.y)
        };
        let joints = state.points.map(to_v);
        let vfs = vessel_pose.inverse();
        let tip_v = tip_velocity_seed.map(|v| {
            let q = vfs.transform_vector(Vector::new(v.x, v.y));
            Vector2::new(q.x, q.y)
        });
        let seed_joints = state.points;
        let clearance = crate::clearance::clearance_of_pose(&scene.lumen, &seed_joints, &vfs, scene.device.link_width_um, scene.device.tip_radius_um);
        if let Some(c) = clearance {
            // The feed actually applied, which falls short of the program when the tip is blocked.
            let tip_wall_angle_deg = tip_v.and_then(|v| crate::clearance::angle_to_wall_deg(v, c.tip.wall_tangent));
            tracker.push(Observation { time_s: state.time_s, du_um: state.du_um, stroke, feed_um: feed_applied, clearance: c, tip_wall_angle_deg });
        }
        let tip_world = vfs.transform_vector(tip_force_un);
        input_work_nj += 0.5 * (state.actuator_force_mn + last_input_force_mn) * (last_du_um - state.du_um);
        (last_du_um, last_input_force_mn) = (state.du_um, state.actuator_force_mn);
        let sample = StepSample {
            time_s: state.time_s,
            stroke,
            du_command_um: du_cmd,
            du_um: state.du_um,
            input_force_mn: state.actuator_force_mn,
            virtual_work_force_mn: force_vw_mn,
            tip_force_mn: [units::un_to_mn(tip_world.x), units::un_to_mn(tip_world.y)],
            tip_normal_mn: units::un_to_mn(edge.iter().map(|c| c.normal_un).sum::<f64>()),
            tip_tangential_mn: units::un_to_mn(edge.iter().map(|c| c.tangential_un).sum::<f64>()),
            contacts: edge.len(),
            removed_area_um2: removed_total,
            clearance_um: clearance.map(|c| c.nearest.margin_um),
            tip_um: [joints.n.x, joints.n.y],
            rho_k: linkage.rho_k(state.du_um).ok(),
            elastic_energy_nj: crate::energy::prbm_energy(&state.hinge_rotations_rad, state.k_mn_um_per_rad, HingeSet::Six),
            input_work_nj,
        };
        for v in [sample.input_force_mn, sample.virtual_work_force_mn, sample.tip_force_mn[0], sample.tip_force_mn[1], sample.du_um] {
            if !v.is_finite() {
                return Err(SimError::NonFinite { what: "cutting step value", time_s: sample.time_s });
            }
        }
        acc.push(state.actuator_force_mn, force_vw_mn);
        s.peak_tip_force_mn = s.peak_tip_force_mn.max(tip_total_mn);
        s.peak_input_force_mn = s.peak_input_force_mn.max(state.actuator_force_mn);
        s.du_reached_um = s.du_reached_um.min(state.du_um);
        s.force_limited |= state.actuator_force_mn >= FORCE_LIMIT_FRACTION * scene.stroke.force_limit_mn;
        peak_tip = peak_tip.max(tip_total_mn);
        peak_in = peak_in.max(state.actuator_force_mn);
        let contacts_v: Vec<TipContact> = all
            .iter()
            .map(|c| {
                let f = vfs.transform_vector(c.force_un);
                TipContact { point_um: to_vessel(&vfs, c.point), force_mn: [units::un_to_mn(f.x), units::un_to_mn(f.y)] }
            })
            .collect();
        observer.step(&sample, &joints, &contacts_v, clearance.map(|c| (c.nearest.device_point_um, c.nearest.wall_point_um)))?;
        if !cut.is_empty() {
            observer.cells_removed(sample.time_s, &cut)?;
        }
        samples.push(sample);
        if step % 64 == 0 {
            observer.progress(step as f64 / total_steps.max(1) as f64);
        }
    }
    if let Some(last) = per_stroke.last_mut() {
        (last.equilibrium_residual_rel, last.equilibrium_residual_max_rel) = acc.take();
    }
    observer.progress(1.0);
    let clearance = tracker.finish(scene.clearance.min_margin_um).map_err(|_| SimError::MissingHandle { what: "clearance observations" })?;
    Ok(SimulationSummary {
        scene: scene.name.clone(),
        strokes: scene.stroke.strokes,
        steps: total_steps,
        cells: scene.cells.len(),
        removed_area_um2: removed_total,
        removed_volume_um3: removed_total * thickness,
        peak_tip_force_mn: peak_tip,
        peak_input_force_mn: peak_in,
        peak_link_contact_force_mn: peak_link,
        min_wall_clearance_um: clearance.min_margin_um,
        equilibrium_residual_rel: per_stroke.iter().map(|s| s.equilibrium_residual_rel).fold(0.0, f64::max),
        equilibrium_residual_max_rel: per_stroke.iter().map(|s| s.equilibrium_residual_max_rel).fold(0.0, f64::max),
        force_margin: margin,
        materials_cut: all_materials.into_iter().collect(),
        per_stroke,
        feed_um: feed_applied,
        clearance,
        recording: None,
    })
}

impl SimulationSummary {
    /// The summary table, every number with its unit.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(s, "Scene `{}`: {} strokes, {} steps, {} plaque cells", self.scene, self.strokes, self.steps, self.cells);
        let _ = writeln!(
            s,
            "{:>7} {:>8} {:>14} {:>15} {:>15} {:>16} {:>12} {:>13} {:>13}",
            "stroke", "cells", "removed [µm²]", "removed [µm³]", "peak tip [mN]", "peak input [mN]", "Δu min [µm]", "eq. res. RMS", "eq. res. max"
        );
        for p in &self.per_stroke {
            let _ = writeln!(
                s,
                "{:>7} {:>8} {:>14.1} {:>15.1} {:>15.4} {:>16.4} {:>12.3} {:>13.2e} {:>13.2e}{}",
                p.stroke,
                p.removed_cells,
                p.removed_area_um2,
                p.removed_volume_um3,
                p.peak_tip_force_mn,
                p.peak_input_force_mn,
                p.du_reached_um,
                p.equilibrium_residual_rel,
                p.equilibrium_residual_max_rel,
                if p.force_limited { "  force-limited" } else { "" }
            );
        }
        let short: Vec<String> = self.per_stroke.iter().filter(|p| p.force_limited).map(|p| p.stroke.to_string()).collect();
        if !short.is_empty() {
            let _ = writeln!(s, "warning: the cable hit its force limit in stroke(s) {}: the slider fell short of the programmed stroke", short.join(", "));
        }
        let _ = writeln!(
            s,
            "removed area        {:.1} µm² ({:.1} µm³), materials cut: {}",
            self.removed_area_um2,
            self.removed_volume_um3,
            if self.materials_cut.is_empty() { "none".into() } else { self.materials_cut.join(", ") }
        );
        let _ = writeln!(s, "peak tip force      {:.4} mN", self.peak_tip_force_mn);
        let _ = writeln!(s, "catheter feed       {:.3} µm", self.feed_um);
        let _ = writeln!(s, "peak input force    {:.4} mN", self.peak_input_force_mn);
        let _ = writeln!(s, "peak link contact   {:.4} mN (links other than the blade and tip touching plaque or wall)", self.peak_link_contact_force_mn);
        let _ = writeln!(
            s,
            "min wall clearance  {:.3} µm at {} (required {:.1} µm: {})",
            self.min_wall_clearance_um,
            self.clearance.location,
            self.clearance.required_margin_um,
            if self.clearance.passed { "pass" } else { "FAIL" }
        );
        let _ = writeln!(
            s,
            "equilibrium resid.  {:.2e} RMS, {:.2e} peak (of F_sim − F_vw, relative to the stroke's peak F_vw)",
            self.equilibrium_residual_rel, self.equilibrium_residual_max_rel
        );
        let m = &self.force_margin;
        let req: Vec<String> = m.required_force_mn.iter().map(|(n, f)| format!("{n} {f:.4} mN")).collect();
        let _ = writeln!(
            s,
            "force margin        {:.3} at Δu = 0, {:.3} at full stroke ({:?}: available tip force {:.3} mN at Δu = 0, {:.3} mN at full stroke; needed {})",
            m.margin,
            m.margin_full_stroke,
            m.criterion,
            m.available_tip_force_mn,
            m.available_tip_force_full_stroke_mn,
            if req.is_empty() { "nothing (no plaque)".into() } else { req.join(", ") }
        );
        if let Some(r) = &self.recording {
            let _ = writeln!(s, "recording           {r}");
        }
        s
    }
}

/// The time series as CSV, a unit in every header.
pub fn samples_csv(samples: &[StepSample]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("time_s,stroke,du_command_um,du_um,input_force_mN,virtual_work_force_mN,tip_force_x_mN,tip_force_y_mN,tip_normal_mN,tip_tangential_mN,contacts,removed_area_um2,clearance_um,tip_x_um,tip_y_um,rho_k,elastic_energy_nJ,input_work_nJ\n");
    for p in samples {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            p.time_s,
            p.stroke,
            p.du_command_um,
            p.du_um,
            p.input_force_mn,
            p.virtual_work_force_mn,
            p.tip_force_mn[0],
            p.tip_force_mn[1],
            p.tip_normal_mn,
            p.tip_tangential_mn,
            p.contacts,
            p.removed_area_um2,
            p.clearance_um.map_or(String::new(), |v| v.to_string()),
            p.tip_um[0],
            p.tip_um[1],
            p.rho_k.map_or(String::new(), |v| v.to_string()),
            p.elastic_energy_nj,
            p.input_work_nj
        );
    }
    s
}
