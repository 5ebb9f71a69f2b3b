//! The stroke loop: one Rapier step of the mechanism, one step of the deformable tissue, one step
//! of the catheter head, and the measurements, in named stages.
//!
//! Order within a step (t → t + dt):
//! 1. `Run::begin_stroke_if_due` closes the previous stroke (its open cuts become debris);
//! 2. `Run::advance_head`: the head on its spring, pushed back by the last step's contacts;
//!    the vessel body is moved to the new relative pose;
//! 3. `Run::drive_and_load`: the cable command, and the tissue's last loads on the links;
//! 4. `Run::step_mechanism`: Rapier's step plus the medium damping, with its energy;
//! 5. `Run::step_tissue`: the tissue against the device's colliders over the same interval;
//! 6. `Run::measure`: contacts, forces, equilibrium, clearance, energies → a [`StepSample`].
//!
//! The tissue's loads reach the mechanism one step late (explicit coupling); the step is chosen
//! so that the coupling stiffness is resolved (see `deformable`). The energy audit books the work
//! on the tissue twice, as the device feels it (the last step's loads over this step's motion) and
//! as the tissue receives it (this step's loads over the same motion); their difference is the
//! lag's energy (`EnergyAudit::coupling_lag_nj`).

use std::collections::BTreeSet;

use nalgebra::{Point2, Vector2};
use rapier2d_f64::prelude::*;

use crate::clearance::{ClearanceReport, ClearanceTracker, Method, PoseClearance};
use crate::cutting::contacts::{rigid_contacts_seed, to_vessel_contact, Contact, DevicePart};
use crate::cutting::deformable::{apply_loads, device_collider_poses, device_tools, DeformableTissue, TissueStep};
use crate::cutting::feed::ApposedHead;
use crate::cutting::margin::{force_margin, ForceMargin};
use crate::cutting::measure::{Ledger, StrokeAccumulator};
use crate::cutting::mechanism::MechanismState;
use crate::cutting::sample::StepSample;
use crate::cutting::summary::{
    Checks, DebrisPiece, DebrisReport, SimulationSummary, StopReason, StrokeSummary, Verdict, EQUILIBRIUM_RESIDUAL_TOLERANCE, SHORTFALL_TOLERANCE_FRACTION,
};
use crate::cutting::wall_contacts::WallContacts;
use crate::cutting::world::{build_world, SceneWorld};
use crate::cutting::{SimObserver, TissueFrame};
use crate::kinematics::JointPoints;
use crate::scene::{CutLawKind, Scene};
use crate::sim::{self, InputCommand, LancetState, SimError};
use crate::units;

/// An actuator force at or above this fraction of the limit counts as force-limited.
const FORCE_LIMIT_FRACTION: f64 = 0.999;

/// Everything a run carries from step to step.
pub(crate) struct Run<'a> {
    scene: &'a Scene,
    sw: SceneWorld,
    tissue: DeformableTissue,
    head: ApposedHead,
    margin: ForceMargin,
    tracker: ClearanceTracker,
    strokes: Vec<StrokeSummary>,
    current: StrokeAccumulator,
    debris: Vec<DebrisPiece>,
    materials_cut: BTreeSet<String>,
    ledger: Ledger,
    /// The tissue's loads of the last step, to apply in this one (vessel frame).
    pending_loads: Vec<(DevicePart, Vector2<f64>, Point2<f64>, f64)>,
    /// The loads acting in the current step (the last step's), for its virtual-work force.
    acting_loads: Vec<(DevicePart, Vector2<f64>, Point2<f64>, f64)>,
    /// Force of every contact on the device along the feed direction, last step, µN.
    last_feed_contact_un: f64,
    /// The tissue's part of it, µN (its work on the head is the device's work on the tissue).
    last_feed_tissue_un: f64,
    /// Damping of the medium and of the head so far, nJ (the tissue keeps its own).
    mechanism_damping_nj: f64,
    /// Kinetic energy of the mechanism after the medium damping, nJ.
    mechanism_kinetic_nj: f64,
    removed_um2: f64,
    peaks: Peaks,
    checks: Checks,
    stretch_warning: bool,
    /// What each part did to the bare healthy wall.
    wall_contacts: WallContacts,
}

#[derive(Default)]
struct Peaks {
    tip_mn: f64,
    blade_mn: f64,
    input_mn: f64,
    link_mn: f64,
    wall_kpa: f64,
    depth_um: f64,
}

/// What one step measured, for the observer.
pub(crate) struct StepOutput {
    pub(crate) sample: StepSample,
    pub(crate) joints: JointPoints,
    pub(crate) contacts: Vec<Contact>,
    pub(crate) clearance: Option<([f64; 2], [f64; 2])>,
    pub(crate) removed_debris: Vec<DebrisPiece>,
}

fn vessel_from_seed(scene: &Scene, advance_um: f64) -> Pose {
    scene.device.placement.fed(advance_um).vessel_from_seed()
}

impl<'a> Run<'a> {
    pub(crate) fn new(scene: &'a Scene) -> Result<Run<'a>, SimError> {
        let (tissue, spans) = DeformableTissue::build(scene)?;
        let sw = build_world(scene, &spans, vessel_from_seed(scene, 0.0).inverse())?;
        let run = Run {
            scene,
            sw,
            tissue,
            head: ApposedHead::new(&scene.feed),
            margin: force_margin(scene)?,
            tracker: ClearanceTracker::new(&scene.name, Method::Dynamic),
            strokes: Vec::new(),
            current: StrokeAccumulator::new(0, 0.0, Ledger::default()),
            debris: Vec::new(),
            materials_cut: BTreeSet::new(),
            ledger: Ledger::default(),
            pending_loads: Vec::new(),
            acting_loads: Vec::new(),
            last_feed_contact_un: 0.0,
            last_feed_tissue_un: 0.0,
            mechanism_damping_nj: 0.0,
            mechanism_kinetic_nj: 0.0,
            removed_um2: 0.0,
            peaks: Peaks::default(),
            checks: Checks::all_passed(),
            stretch_warning: false,
            wall_contacts: WallContacts::default(),
        };
        Ok(run)
    }

    /// The deformed tissue, for drawing.
    pub(crate) fn tissue_frame(&self) -> TissueFrame<'_> {
        self.tissue.frame()
    }

    /// One whole step.
    pub(crate) fn step(&mut self, step: usize) -> Result<StepOutput, SimError> {
        let dt = self.scene.sim.dt_s;
        let t_next = (step + 1) as f64 * dt;
        let stroke = self.scene.stroke.stroke_at(step as f64 * dt);
        let mut closed = self.begin_stroke_if_due(stroke, step as f64 * dt);
        let (from_before, from_after) = self.advance_head(stroke)?;
        self.drive_and_load(t_next, &from_before)?;
        let poses_start = device_collider_poses(&self.sw);
        let state = self.step_mechanism(&from_before)?;
        let poses_end = device_collider_poses(&self.sw);
        let tools = device_tools(&self.sw, &poses_start, &poses_end, &from_before, &from_after);
        let can_cut = self.scene.cutting.cut_law != CutLawKind::None;
        let push_limit_mn = self.margin.materials.iter().map(|m| m.available_tip_force_mn).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let tissue = self.tissue.step(&tools, can_cut, push_limit_mn)?;
        let mut out = self.measure(stroke, t_next, &state, &from_after, tissue)?;
        closed.append(&mut out.removed_debris);
        out.removed_debris = closed;
        Ok(out)
    }

    /// Stage 1: a new stroke closes the last one's open cuts and its summary.
    fn begin_stroke_if_due(&mut self, stroke: u32, t_s: f64) -> Vec<DebrisPiece> {
        if stroke == self.current.stroke {
            return Vec::new();
        }
        let pieces = self.close_cuts();
        let summary = self.current.finish(t_s, &self.ledger, units::DEVICE_THICKNESS_UM);
        self.strokes.push(summary);
        self.current = StrokeAccumulator::new(stroke, t_s, self.ledger);
        pieces
    }

    /// The open cuts of every window become debris of the current stroke.
    fn close_cuts(&mut self) -> Vec<DebrisPiece> {
        let pieces: Vec<DebrisPiece> = self.tissue.finish_cuts().into_iter().map(|(area, _)| DebrisPiece::new(self.current.stroke, area, units::DEVICE_THICKNESS_UM)).collect();
        self.current.debris.extend(pieces.iter().copied());
        self.debris.extend(pieces.iter().copied());
        pieces
    }

    /// Stage 2: the head advances on its spring; the vessel body moves to the new relative pose.
    /// Returns vessel ← seed before and after.
    fn advance_head(&mut self, stroke: u32) -> Result<(Pose, Pose), SimError> {
        let before = vessel_from_seed(self.scene, self.head.advance_um());
        let shaft = self.scene.feed.shaft_advance_um(stroke);
        let e0 = self.head.energy();
        let x0 = self.head.advance_um();
        self.head.step(shaft, self.last_feed_contact_un, units::s_to_us(self.scene.sim.dt_s));
        let e1 = self.head.energy();
        self.ledger.feed_spring_work += units::un_um_to_nj(e1.spring_work - e0.spring_work);
        self.mechanism_damping_nj += units::un_um_to_nj(e1.damping - e0.damping);
        // The tissue's push on the head over its advance (the head's contact work, `feed`): the
        // device does the opposite on the tissue.
        self.ledger.device_work_on_tissue -= units::un_um_to_nj(self.last_feed_tissue_un * (self.head.advance_um() - x0));
        let after = vessel_from_seed(self.scene, self.head.advance_um());
        let body = self.sw.world.bodies.get_mut(self.sw.vessel).ok_or(SimError::MissingHandle { what: "vessel body" })?;
        body.set_next_kinematic_position(after.inverse());
        Ok((before, after))
    }

    /// Stage 3: the cable command, and the tissue's loads of the last step on the links.
    fn drive_and_load(&mut self, t_next: f64, vessel_from_seed_now: &Pose) -> Result<(), SimError> {
        let p = &self.scene.stroke;
        let dt = self.scene.sim.dt_s;
        let du_cmd = p.du_at(t_next);
        let rate = (p.du_at(t_next + 0.5 * dt) - p.du_at(t_next - 0.5 * dt)) / dt;
        sim::apply_input(
            &mut self.sw.world,
            &self.sw.lancet,
            InputCommand::Displacement { du_um: du_cmd, rate_um_per_s: rate },
            self.sw.config.drive_stiffness_n_per_m,
            p.force_limit_mn,
        )?;
        let loads = std::mem::take(&mut self.pending_loads);
        apply_loads(&mut self.sw, &loads, &vessel_from_seed_now.inverse())?;
        self.acting_loads = loads;
        Ok(())
    }

    /// Stage 4: Rapier's step, then the medium damping; the energy the damping takes and the work
    /// of the tissue's loads (the last step's, applied in this one) on the links.
    fn step_mechanism(&mut self, vessel_from_seed_now: &Pose) -> Result<MechanismState, SimError> {
        let du_before = self.sw.lancet.measured_du_um(&self.sw.world)?;
        let before = body_frames(&self.sw)?;
        self.sw.world.step();
        let after = body_frames(&self.sw)?;
        let on_links = load_work_un_um(&self.sw, &self.acting_loads, &vessel_from_seed_now.inverse(), &before, &after);
        self.ledger.device_work_on_tissue -= units::un_um_to_nj(on_links);
        let kinetic_stepped = self.sw.lancet.kinetic_energy_un_um(&self.sw.world);
        self.sw.lancet.apply_medium_damping(&mut self.sw.world)?;
        // The damping scales every generalised velocity by s (the bodies' velocities follow at the
        // next step), so it takes (1 − s²) of the kinetic energy.
        let s = 1.0 / (1.0 + self.sw.lancet.medium_damping_per_us * self.sw.world.params.dt);
        let kinetic_after = kinetic_stepped * s * s;
        self.mechanism_damping_nj += units::un_um_to_nj(kinetic_stepped - kinetic_after);
        self.mechanism_kinetic_nj = units::un_um_to_nj(kinetic_after);
        let mut state = self.sw.lancet.read_state(&self.sw.world)?;
        state.lancet.force_du_um = du_before;
        Ok(state)
    }

    /// Stage 6: what this step measured.
    fn measure(&mut self, stroke: u32, t_next: f64, mechanism: &MechanismState, vessel_from_seed_now: &Pose, tissue: TissueStep) -> Result<StepOutput, SimError> {
        let scene = self.scene;
        let state = &mechanism.lancet;
        let linkage = &scene.device.linkage;
        let rigid: Vec<Contact> =
            rigid_contacts_seed(&self.sw.world.narrow_phase, &self.sw.world.colliders, self.sw.world.params.dt, &self.sw.device_colliders, &self.sw.scene_colliders)
                .into_iter()
                .map(|c| to_vessel_contact(vessel_from_seed_now, c.part, c.target, c.point_um, c.force_un, c.normal_un, c.tangential_un))
                .collect();
        // The virtual-work force of this step uses the loads that acted in it: the rigid
        // contacts now, and the tissue's loads of the last step (force and torque).
        let mut acting: Vec<(DevicePart, Vector2<f64>, Point2<f64>, f64)> =
            rigid.iter().map(|c| (c.part, units::mn_to_un(1.0) * Vector2::new(c.force_mn[0], c.force_mn[1]), Point2::new(c.point_um[0], c.point_um[1]), 0.0)).collect();
        acting.extend(self.acting_loads.iter().copied());
        let force_vw_mn = self.sw.lancet.loaded_input_force_mn(&self.sw.world, linkage, state, &acting, &vessel_from_seed_now.inverse())?;
        self.current.residual.push(state.actuator_force_mn, force_vw_mn);

        let mut contacts = rigid;
        contacts.extend(tissue.contacts.iter().copied());
        let sum_of = |part: DevicePart| crate::cutting::contacts::total_force_mn(&contacts, |c| c.part == part);
        let tip = sum_of(DevicePart::Tip);
        let blade = sum_of(DevicePart::Blade);
        let links = crate::cutting::contacts::total_force_mn(&contacts, |c| !c.part.cuts());
        let feed_dir = scene.device.placement.feed_direction();
        let all = crate::cutting::contacts::total_force_mn(&contacts, |_| true);
        self.last_feed_contact_un = units::mn_to_un(all.dot(&feed_dir));
        self.last_feed_tissue_un = units::mn_to_un(crate::cutting::contacts::total_force_mn(&tissue.contacts, |_| true).dot(&feed_dir));
        self.pending_loads = tissue.loads.clone();

        let removed_debris = self.account_tissue(&tissue);
        let energies = self.tissue.energies();
        self.ledger.tissue_elastic = energies.elastic_nj;
        self.ledger.tissue_kinetic = energies.kinetic_nj;
        self.ledger.tool_work_on_tissue = energies.tool_work_nj;
        self.ledger.fracture = energies.fracture_nj;
        self.ledger.friction = energies.friction_nj;
        self.ledger.removed_elastic = energies.chip_unspent_nj;
        self.ledger.tissue_damping = energies.damping_nj;
        self.ledger.contact_projection = energies.contact_nj;
        self.ledger.tissue_release = energies.release_nj;
        self.ledger.hinge_energy = mechanism.hinge_energy_nj;
        self.ledger.device_damping = self.mechanism_damping_nj;
        self.ledger.device_kinetic = self.mechanism_kinetic_nj + units::un_um_to_nj(self.head.kinetic_energy());
        // Rapier reports the motor impulse of the step's last substep; that force times the step's
        // Δu is the cable work booked. Of the estimators the reported forces allow it leaves the
        // smallest device residual: on a clear-vessel stroke (no tissue) −0.22 nJ against −0.33 nJ
        // for the trapezoid of the step's two ends and −0.44 nJ for the start force; the next
        // step's force closes that stroke (+0.003 nJ) but leaves +0.235 nJ on the default stroke
        // against this one's −0.103 nJ. What is left is the mechanism step's own error (see
        // `EnergyAudit`).
        let work = state.actuator_force_mn * (state.force_du_um - state.du_um);
        self.ledger.actuator_work += work;
        self.ledger.actuator_gross_work += work.max(0.0);

        let joints = state.points.map(|p| {
            let q = vessel_from_seed_now.transform_point(Vector::new(p.x, p.y));
            Point2::new(q.x, q.y)
        });
        let clearance = self.track_clearance(mechanism, stroke, vessel_from_seed_now);
        let tip_mn = tip.norm();
        let blade_mn = blade.norm();
        self.update_peaks(state, tip_mn, blade_mn, links.norm(), &tissue);
        let sample = StepSample {
            time_s: t_next,
            stroke,
            du_command_um: scene.stroke.du_at(t_next),
            du_um: state.du_um,
            input_force_mn: state.actuator_force_mn,
            virtual_work_force_mn: force_vw_mn,
            tip_force_mn: [tip.x, tip.y],
            tip_normal_mn: contacts.iter().filter(|c| c.part == DevicePart::Tip).map(|c| c.normal_mn).sum(),
            tip_tangential_mn: contacts.iter().filter(|c| c.part == DevicePart::Tip).map(|c| c.tangential_mn).sum(),
            blade_force_mn: [blade.x, blade.y],
            link_contact_force_mn: links.norm(),
            contacts: contacts.len(),
            cutting: tissue.cutting,
            removed_area_um2: self.removed_um2,
            removed_volume_um3: self.removed_um2 * units::DEVICE_THICKNESS_UM,
            depth_of_cut_um: tissue.depth_of_cut_um,
            wall_pressure_kpa: tissue.wall_pressure_kpa,
            clearance_um: clearance.map(|c| c.nearest.margin_um),
            tip_um: [joints.n.x, joints.n.y],
            rho_k: linkage.rho_k(state.du_um).ok(),
            hinge_energy_nj: self.ledger.hinge_energy,
            input_work_nj: self.ledger.actuator_work,
            tissue_elastic_nj: self.ledger.tissue_elastic,
            fracture_nj: self.ledger.fracture,
            friction_nj: self.ledger.friction,
            damping_nj: self.ledger.device_damping + self.ledger.tissue_damping + self.ledger.contact_projection + self.ledger.tissue_release,
            kinetic_nj: self.ledger.device_kinetic + self.ledger.tissue_kinetic,
            device_work_on_tissue_nj: self.ledger.device_work_on_tissue,
            tool_work_on_tissue_nj: self.ledger.tool_work_on_tissue,
            feed_um: self.head.advance_um(),
            feed_force_mn: units::un_to_mn(self.head.spring_force_un(scene.feed.shaft_advance_um(stroke))),
        };
        check_finite(&sample)?;
        Ok(StepOutput { sample, joints, contacts, clearance: clearance.map(|c| (c.nearest.device_point_um, c.nearest.wall_point_um)), removed_debris })
    }

    /// Removal, debris and the wall checks of one tissue step.
    fn account_tissue(&mut self, tissue: &TissueStep) -> Vec<DebrisPiece> {
        self.removed_um2 += tissue.removed_area_um2;
        self.current.removed_area_um2 += tissue.removed_area_um2;
        self.current.depth_of_cut_um = self.current.depth_of_cut_um.max(tissue.depth_of_cut_um);
        for m in &tissue.materials_cut {
            self.current.cut(m);
            self.materials_cut.insert(m.clone());
        }
        let pieces: Vec<DebrisPiece> = tissue.debris.iter().map(|(area, _)| DebrisPiece::new(self.current.stroke, *area, units::DEVICE_THICKNESS_UM)).collect();
        self.current.debris.extend(pieces.iter().copied());
        self.debris.extend(pieces.iter().copied());
        if tissue.wall_pressure_kpa > self.scene.wall.material.properties.strength_kpa {
            self.checks.wall_pressure_passed = false;
        }
        if tissue.cut_into_media {
            self.checks.wall_not_cut = false;
        }
        self.stretch_warning |= tissue.stretch_warning;
        self.wall_contacts.observe(&tissue.wall_touches, self.current.stroke);
        pieces
    }

    fn track_clearance(&mut self, mechanism: &MechanismState, stroke: u32, vessel_from_seed_now: &Pose) -> Option<PoseClearance> {
        let scene = self.scene;
        let state = &mechanism.lancet;
        let tip_v = scene.device.linkage.tip_velocity(state.du_um, state.du_rate_um_per_s).ok().map(|v| {
            let q = vessel_from_seed_now.transform_vector(Vector::new(v.x, v.y));
            Vector2::new(q.x, q.y)
        });
        self.tracker.observe_links(scene, state.time_s, state.du_um, stroke, self.head.advance_um(), &mechanism.links, vessel_from_seed_now, tip_v)
    }

    fn update_peaks(&mut self, state: &LancetState, tip_mn: f64, blade_mn: f64, link_mn: f64, tissue: &TissueStep) {
        let s = &mut self.current;
        s.peak_tip_mn = s.peak_tip_mn.max(tip_mn);
        s.peak_blade_mn = s.peak_blade_mn.max(blade_mn);
        s.peak_input_mn = s.peak_input_mn.max(state.actuator_force_mn);
        s.peak_wall_kpa = s.peak_wall_kpa.max(tissue.wall_pressure_kpa);
        s.du_reached_um = s.du_reached_um.min(state.du_um);
        s.force_limited |= state.actuator_force_mn >= FORCE_LIMIT_FRACTION * self.scene.stroke.force_limit_mn;
        let p = &mut self.peaks;
        p.tip_mn = p.tip_mn.max(tip_mn);
        p.blade_mn = p.blade_mn.max(blade_mn);
        p.input_mn = p.input_mn.max(state.actuator_force_mn);
        p.link_mn = p.link_mn.max(link_mn);
        p.wall_kpa = p.wall_kpa.max(tissue.wall_pressure_kpa);
        p.depth_um = p.depth_um.max(tissue.depth_of_cut_um);
    }

    /// Closes the last stroke and builds the summary.
    pub(crate) fn finish(mut self) -> Result<(SimulationSummary, Vec<DebrisPiece>), SimError> {
        let end_s = self.scene.stroke.duration_s();
        let pieces = self.close_cuts();
        let last = self.current.finish(end_s, &self.ledger, units::DEVICE_THICKNESS_UM);
        self.strokes.push(last);
        let near_dead_centre = stroke_ends_near_dead_centre(self.scene);
        for s in &mut self.strokes {
            s.shortfall_um = (self.scene.stroke.amplitude_um + s.du_reached_um).max(0.0);
            if s.shortfall_um > SHORTFALL_TOLERANCE_FRACTION * self.scene.stroke.amplitude_um {
                s.stopped_short_reason = Some(if s.force_limited {
                    StopReason::ForceLimit
                } else if near_dead_centre {
                    StopReason::LoopSingularity
                } else {
                    StopReason::Solver
                });
            }
        }
        self.checks.equilibrium_passed = self.strokes.iter().all(|s| s.equilibrium_residual_rel <= EQUILIBRIUM_RESIDUAL_TOLERANCE);
        self.checks.energy_audit_passed = self.strokes.iter().all(|s| s.energy_audit.passes());
        let clearance: ClearanceReport = self.tracker.finish(self.scene.clearance.min_margin_um).map_err(|_| SimError::MissingHandle { what: "clearance observations" })?;
        self.checks.clearance_passed = clearance.passed;
        let wall_contacts = self.wall_contacts.list();
        let injury_stretch = injury_stretch(self.scene);
        self.checks.wall_stretch_passed = wall_contacts.iter().all(|c| c.max_stretch <= injury_stretch);
        let width = units::DEVICE_THICKNESS_UM;
        let volume = self.removed_um2 * width;
        let (nodes, elements) = self.tissue.mesh_size();
        let audit = self.ledger.audit_since(&Ledger::default());
        let verdict = verdict(&self.margin, self.removed_um2, &self.strokes);
        let summary = SimulationSummary {
            scene: self.scene.name.clone(),
            model: self.sw.lancet.model(),
            strokes: self.scene.stroke.strokes,
            steps: self.scene.total_steps(),
            mesh_um: self.scene.cutting.mesh_um,
            mesh_nodes: nodes,
            mesh_elements: elements,
            windows: self.tissue.reports(),
            stretch_warning: self.stretch_warning,
            removed_area_um2: self.removed_um2,
            removed_volume_um3: volume,
            depth_of_cut_um: self.peaks.depth_um,
            removal_rate_mm3_per_min: units::um3_per_s_to_mm3_per_min(volume / end_s.max(f64::MIN_POSITIVE)),
            debris: DebrisReport::of(&self.debris),
            peak_tip_force_mn: self.peaks.tip_mn,
            peak_blade_force_mn: self.peaks.blade_mn,
            peak_input_force_mn: self.peaks.input_mn,
            peak_link_contact_force_mn: self.peaks.link_mn,
            wall_pressure_peak_kpa: self.peaks.wall_kpa,
            wall_strength_kpa: self.scene.wall.material.properties.strength_kpa,
            wall_injury_stretch: injury_stretch,
            wall_contacts,
            min_wall_clearance_um: clearance.min_margin_um,
            equilibrium_residual_rel: self.strokes.iter().map(|s| s.equilibrium_residual_rel).fold(0.0, f64::max),
            equilibrium_residual_max_rel: self.strokes.iter().map(|s| s.equilibrium_residual_max_rel).fold(0.0, f64::max),
            energy_audit_residual_rel: self.strokes.iter().map(|s| s.energy_audit.residual_rel).fold(0.0, f64::max),
            energy_audit: audit,
            force_margin: self.margin.clone(),
            verdict,
            materials_cut: self.materials_cut.iter().cloned().collect(),
            per_stroke: self.strokes,
            feed_um: self.head.advance_um(),
            clearance,
            checks: self.checks,
            recording: None,
        };
        Ok((summary, pieces))
    }
}

/// The media's injury stretch: 1 + its failure strain (the strain at which the layer tears in
/// tension, the `failure_strain` of the wall's material).
pub fn injury_stretch(scene: &Scene) -> f64 {
    1.0 + scene.wall.material.properties.failure_strain
}

/// Centre of mass (seed frame, µm) and angle (rad) of the links the tissue's loads act on, in the
/// order of [`LINKS`].
fn body_frames(sw: &SceneWorld) -> Result<[(Vector, f64); 4], SimError> {
    let l = &sw.lancet;
    let mut out = [(Vector::ZERO, 0.0); 4];
    for (o, h) in out.iter_mut().zip([l.link2, l.link3, l.link4, l.link6]) {
        let b = sw.world.bodies.get(h).ok_or(SimError::MissingHandle { what: "link body" })?;
        *o = (b.center_of_mass(), b.rotation().angle());
    }
    Ok(out)
}

/// Work of the tissue's loads on the links over one Rapier step, µN·µm.
///
/// `apply_loads` hands Rapier each load as a force at a point and a torque; Rapier turns the point
/// into a torque about the centre of mass at the step's start and holds both over every substep,
/// and its symplectic substeps move the centre by Σ v_{k+1} dt_k: the work of a constant force and
/// torque is then exactly F·Δc + τ·Δθ, whatever the substeps did.
fn load_work_un_um(
    sw: &SceneWorld,
    loads: &[(DevicePart, Vector2<f64>, Point2<f64>, f64)],
    seed_from_vessel: &Pose,
    before: &[(Vector, f64); 4],
    after: &[(Vector, f64); 4],
) -> f64 {
    let l = &sw.lancet;
    let links = [l.link2, l.link3, l.link4, l.link6];
    loads
        .iter()
        .filter_map(|&(part, force, point, torque)| {
            let k = links.iter().position(|h| *h == crate::cutting::deformable::body_of(sw, part))?;
            let f = seed_from_vessel.transform_vector(Vector::new(force.x, force.y));
            let p = seed_from_vessel.transform_point(Vector::new(point.x, point.y));
            let (c0, a0) = before[k];
            let (c1, a1) = after[k];
            let r = p - c0;
            let tau = r.x * f.y - r.y * f.x + torque;
            Some(f.dot(c1 - c0) + tau * crate::kinematics::wrap(a1 - a0))
        })
        .sum()
}

/// How much stiffer the hinge springs' input force is at the end of the stroke than at neutral
/// before the end counts as near a loop's dead centre: the stiffness diverges there. For the
/// seed's design the secants of the plaque-free strokes' peak input forces (5.3 / 18.9 / 28.8 /
/// 44.2 / 59.5 / 82.4 mN at 17 / 100 / 180 / 195 / 200 / 204 µm) rise from 0.31 mN/µm near
/// neutral to 1.0, 3.1 and 5.7 mN/µm over the last three intervals (3×, 10×, 18×); loop II's
/// dead centre is at Δu = −204.66 µm.
const DEAD_CENTRE_STIFFENING: f64 = 5.0;

/// Whether the stroke's deepest target lies where the closed-form input stiffness of the hinge
/// springs (dF/dΔu of the virtual-work force, by finite differences inside the range) exceeds
/// [`DEAD_CENTRE_STIFFENING`] times its neutral value.
fn stroke_ends_near_dead_centre(scene: &Scene) -> bool {
    let l = &scene.device.linkage;
    let k = l.design.hinges.k_mn_um_per_rad;
    let force = |du: f64| crate::statics::virtual_work_input_force(l, du, k, Vector2::zeros(), crate::statics::HingeSet::Six).ok();
    let a = scene.stroke.amplitude_um;
    let h = (1e-3 * a).max(1e-4);
    let slope = |du: f64| Some(((force(du)? - force(du + h)?) / h).abs());
    match (slope(-h), slope(-a)) {
        (Some(neutral), Some(end)) => end > DEAD_CENTRE_STIFFENING * neutral.max(f64::MIN_POSITIVE),
        // The closed form fails at the end of the stroke: the target is at a dead centre.
        (Some(_), None) => true,
        _ => false,
    }
}

/// The cut/no-cut verdict from what the run removed and what the energy balance allowed.
fn verdict(margin: &ForceMargin, removed_um2: f64, strokes: &[StrokeSummary]) -> Verdict {
    let worst = margin.materials.iter().min_by(|a, b| a.margin.total_cmp(&b.margin));
    let balance = worst.map(|m| {
        format!(
            "{}: the cut needs {} + {:.4} mN friction at the edge, the cable can push {:.4} mN along the tip's path at Δu = 0 (margin {:.2}); it flips at G_c = {:.1} J/m² or a cable limit of {:.2} mN",
            m.material,
            m.cutting_force_mn.map_or("an impossible force (cut law \"none\")".to_string(), |f| format!("{f:.4} mN")),
            m.friction_force_mn,
            m.available_tip_force_mn,
            m.margin,
            m.flip_fracture_energy_j_per_m2,
            m.flip_force_limit_mn
        )
    });
    let limited = strokes.iter().filter(|s| s.force_limited).count();
    match (removed_um2 > 0.0, balance) {
        (_, None) => Verdict { cuts: false, reason: "no plaque in the scene".to_string() },
        (true, Some(b)) => Verdict { cuts: true, reason: format!("removed {removed_um2:.2} µm²; {b}") },
        (false, Some(b)) => Verdict {
            cuts: false,
            reason: format!("nothing was removed{}; {b}", if limited > 0 { format!(" and the cable hit its limit in {limited} stroke(s)") } else { String::new() }),
        },
    }
}

fn check_finite(s: &StepSample) -> Result<(), SimError> {
    for v in [s.input_force_mn, s.virtual_work_force_mn, s.tip_force_mn[0], s.tip_force_mn[1], s.du_um, s.removed_area_um2, s.wall_pressure_kpa, s.tissue_elastic_nj, s.feed_um] {
        if !v.is_finite() {
            return Err(SimError::NonFinite { what: "cutting step value", time_s: s.time_s });
        }
    }
    Ok(())
}

/// Runs every stroke of the scene, reporting to `observer` and collecting the time series.
///
/// # Errors
/// [`SimError`] when the simulation leaves the assembling range or produces a non-finite value.
pub fn simulate(scene: &Scene, observer: &mut dyn SimObserver, samples: &mut Vec<StepSample>) -> Result<SimulationSummary, SimError> {
    simulate_steps(scene, observer, samples).map_err(|e| name_the_divergence(scene, e))
}

/// A divergence, as the scene's keys most likely responsible: the Rapier step against the
/// lancet's first mode and the stroke rate, or the plaque's explicit step against its stiffest,
/// finest cells.
fn name_the_divergence(scene: &Scene, e: SimError) -> SimError {
    let text = e.to_string();
    let in_plaque = text.contains("deformable plaque");
    if !(matches!(e, SimError::NonFinite { .. }) || text.contains("diverged")) {
        return e;
    }
    let hint = if in_plaque {
        let stiffest = scene.deposits.iter().map(|d| d.material.properties.youngs_modulus_mpa).fold(scene.wall.material.properties.youngs_modulus_mpa, f64::max);
        format!(
            "the plaque's explicit step: coarsen cutting.mesh_um (now {} µm), lower stroke.frequency_Hz (now {} Hz), or check the stiffest material's youngs_modulus_MPa (now {stiffest} MPa)",
            scene.cutting.mesh_um, scene.stroke.frequency_hz
        )
    } else {
        format!(
            "the lancet's Rapier step: raise sim.steps_per_stroke (now {}), lower stroke.frequency_Hz (now {} Hz), or lower device.hinge_k_Nm_per_rad",
            scene.sim.steps_per_stroke, scene.stroke.frequency_hz
        )
    };
    // The inner hint names solver settings; the scene's keys replace it.
    let cause = text.split("; hint:").next().unwrap_or(&text).trim_end_matches(" (reduce dt or raise substeps)");
    SimError::SceneDiverged { cause: format!("{}: {cause}", scene.source.display()), hint }
}

fn simulate_steps(scene: &Scene, observer: &mut dyn SimObserver, samples: &mut Vec<StepSample>) -> Result<SimulationSummary, SimError> {
    let mut run = Run::new(scene)?;
    let analytic = analytic_tip_path_um(scene)?;
    observer.start(scene, &analytic)?;
    let total = scene.total_steps();
    for step in 0..total {
        let out = run.step(step)?;
        observer.step(&out.sample, &out.joints, &out.contacts, out.clearance)?;
        if observer.wants_tissue_frame() {
            observer.tissue(&run.tissue_frame())?;
        }
        if !out.removed_debris.is_empty() {
            observer.debris(out.sample.time_s, &out.removed_debris)?;
        }
        samples.push(out.sample);
        if step % 64 == 0 {
            observer.progress(step as f64 / total.max(1) as f64);
        }
    }
    let (summary, last_pieces) = run.finish()?;
    if !last_pieces.is_empty() {
        observer.debris(scene.stroke.duration_s(), &last_pieces)?;
    }
    observer.progress(1.0);
    Ok(summary)
}

/// Builds the scene's worlds and runs its first `steps` steps, without observers or a summary:
/// a cheap check that a scene can be simulated at all.
///
/// # Errors
/// As [`simulate`].
pub fn run_steps(scene: &Scene, steps: usize) -> Result<StepSample, SimError> {
    let mut run = Run::new(scene)?;
    let mut last = StepSample::default();
    for step in 0..steps.min(scene.total_steps()) {
        last = run.step(step)?.sample;
    }
    Ok(last)
}

/// The closed-form tip path over one stroke at the initial placement, vessel frame, µm.
fn analytic_tip_path_um(scene: &Scene) -> Result<Vec<[f64; 2]>, SimError> {
    let linkage = &scene.device.linkage;
    (0..=200)
        .map(|i| -scene.stroke.amplitude_um * f64::from(i) / 200.0)
        .map(|du| {
            linkage.pose(du).map(|p| {
                let q = scene.device.placement.point_to_vessel(p.n);
                [q.x, q.y]
            })
        })
        .collect::<Result<_, _>>()
        .map_err(SimError::from)
}
