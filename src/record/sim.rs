//! The cutting simulation's recording: a [`SimObserver`] that streams the scene, the mechanism,
//! the deforming tissue, the contacts, the debris and every per-step column of
//! [`crate::cutting::COLUMNS`] to a [`Recorder`].

use rerun::TextLog;

use crate::cutting::{sample, Contact, DebrisPiece, SimObserver, StepSample, TissueFrame};
use crate::kinematics::JointPoints;
use crate::record::field::{arc_of, polyline_outside, FieldRange, WallPressureRun};
use crate::record::{format::fmt_qty, mechanism_geometry, paths, RecordError, Recorder, Rect};
use crate::scene::Scene;
use crate::scene::WallSide;
use crate::sim::SimError;
use crate::units;

/// Force arrows: µm drawn per mN of contact force.
pub const CONTACT_ARROW_UM_PER_MN: f64 = 50.0;
/// Actuator arrow: µm per mN (the seed's 5.4 mN cable limit draws 216 µm, a third of the
/// device, long enough to see in the whole-vessel view).
pub const ACTUATOR_ARROW_UM_PER_MN: f64 = 40.0;
/// The tip region is the box of the analytic tip path grown by this much (plus the largest feed
/// of the catheter over the run) on every side, µm: it holds the blade's last stretch, the
/// plaque the tip reaches and its contacts, at several pixels per µm in the tip-region view.
pub const TIP_REGION_MARGIN_UM: f64 = 40.0;
/// The deformed tissue is drawn every this many geometry frames (its mesh is the heaviest entity).
pub const TISSUE_EVERY_N_FRAMES: u64 = 2;

/// Streams a simulation into a recorder.
pub struct RecordingObserver<'a> {
    rec: &'a mut Recorder,
    /// Optional progress callback (fraction 0..1).
    progress: Option<Box<dyn FnMut(f64) + 'a>>,
    /// The scene's required wall clearance, µm (the clearance segment's colour and label).
    required_margin_um: f64,
    /// Frames seen, to thin out the tissue mesh.
    frames: u64,
    /// Whether the step just reported is a frame on which the tissue is drawn.
    tissue_due: bool,
    /// Last tip position, where debris is drawn.
    tip_um: [f64; 2],
    /// Pieces so far.
    pieces: usize,
    /// The walls (left, right), µm: the healthy wall the pressure is drawn along.
    walls: [Vec<[f64; 2]>; 2],
    /// The wall's strength, kPa: the pressure ramp's full scale.
    wall_strength_kpa: f64,
    /// The wall pressure of the step just reported, kPa.
    step_wall_kpa: f64,
    /// The largest wall pressure drawn so far, kPa.
    drawn_wall_peak_kpa: f64,
    /// Removed pieces drawn so far, per deposit.
    removed_drawn: std::collections::BTreeMap<crate::cutting::deformable::WindowKind, usize>,
}

/// The field the tip region fills the tissue with: the largest principal stretch λ₁. It is the
/// solver's own validity measure (the run warns above [`crate::plaque::STRETCH_LIMIT`], which is
/// the ramp's red) and is dimensionless, so one fixed range serves plaque and media alike; a
/// stress would span the lipid's kPa to the calcium's MPa on one ramp.
pub fn tissue_field_range() -> FieldRange {
    FieldRange { name: "max principal stretch λ₁".into(), symbol: "λ₁".into(), range: [1.0, crate::plaque::STRETCH_LIMIT], unit: String::new() }
}

fn side_index(side: WallSide) -> usize {
    match side {
        WallSide::Left => 0,
        WallSide::Right => 1,
    }
}

fn rec_err(e: RecordError) -> SimError {
    SimError::Measurement { what: format!("recording: {e}") }
}

impl<'a> RecordingObserver<'a> {
    /// Records into `rec`; `progress` is called with the fraction done.
    pub fn new(rec: &'a mut Recorder, progress: Option<Box<dyn FnMut(f64) + 'a>>) -> Self {
        RecordingObserver {
            rec,
            progress,
            required_margin_um: 0.0,
            frames: 0,
            tissue_due: false,
            tip_um: [0.0; 2],
            pieces: 0,
            walls: [Vec::new(), Vec::new()],
            wall_strength_kpa: 0.0,
            step_wall_kpa: 0.0,
            drawn_wall_peak_kpa: f64::NEG_INFINITY,
            removed_drawn: std::collections::BTreeMap::new(),
        }
    }
}

/// The largest advance of the catheter head the run can reach, µm: the shaft's programmed
/// advance plus the spring's stroke under its preload.
fn largest_feed_um(scene: &Scene) -> f64 {
    scene.feed.shaft_advance_um(scene.stroke.strokes) + units::mn_to_un(scene.feed.preload_mn) / units::n_per_m_to_un_per_um(scene.feed.stiffness_n_per_m)
}

impl RecordingObserver<'_> {
    /// Whether the step just reported raised the wall pressure above all that was drawn: the
    /// wall is then drawn at that step too, frame or not, so the recording holds the worst state
    /// the summary reports (`wall_pressure_peak_kPa`).
    fn wall_peak_due(&self) -> bool {
        self.step_wall_kpa > self.drawn_wall_peak_kpa
    }

    /// The healthy wall along the whole vessel: each window's pressure where it reads one, the
    /// rest of both walls (bare, or a window's unread ends) at no pressure.
    fn log_wall_pressure(&mut self, frame: &TissueFrame<'_>) -> Result<(), SimError> {
        let mut runs = Vec::new();
        let mut covered: [Vec<[f64; 2]>; 2] = [Vec::new(), Vec::new()];
        for w in &frame.windows {
            let samples = &w.mesh.wall_pressure;
            let (Some(first), Some(last)) = (samples.first(), samples.last()) else { continue };
            let wall = &self.walls[side_index(w.side)];
            covered[side_index(w.side)].push([arc_of(wall, first.point_um), arc_of(wall, last.point_um)]);
            runs.push(WallPressureRun { points_um: samples.iter().map(|p| p.point_um).collect(), pressure_kpa: samples.iter().map(|p| p.kpa).collect() });
        }
        let bare: Vec<Vec<[f64; 2]>> = (0..2).flat_map(|k| polyline_outside(&self.walls[k], &covered[k])).collect();
        self.rec.log_wall_pressure(&runs, &bare, self.wall_strength_kpa).map_err(rec_err)?;
        self.drawn_wall_peak_kpa = self.drawn_wall_peak_kpa.max(self.step_wall_kpa);
        Ok(())
    }
}

impl SimObserver for RecordingObserver<'_> {
    fn start(&mut self, scene: &Scene, analytic_tip_path_um: &[[f64; 2]]) -> Result<(), SimError> {
        let walls: Vec<Vec<[f64; 2]>> = scene.lumen.walls().iter().map(|w| w.points_um.iter().map(|p| [p.x, p.y]).collect()).collect();
        self.rec.log_walls(&walls).map_err(rec_err)?;
        for side in [WallSide::Left, WallSide::Right] {
            self.walls[side_index(side)] = scene.lumen.wall(side).points_um.iter().map(|p| [p.x, p.y]).collect();
        }
        self.wall_strength_kpa = scene.wall.material.properties.strength_kpa;
        self.rec.log_analytic_tip_path(analytic_tip_path_um).map_err(rec_err)?;
        self.rec.set_time(0.0, 0);
        self.required_margin_um = scene.clearance.min_margin_um;
        if let Some(region) = Rect::around(analytic_tip_path_um, TIP_REGION_MARGIN_UM + largest_feed_um(scene)) {
            self.rec.set_tip_region(region).map_err(rec_err)?;
        }
        Ok(())
    }

    fn step(&mut self, s: &StepSample, joints: &JointPoints, contacts: &[Contact], clearance: Option<([f64; 2], [f64; 2])>) -> Result<(), SimError> {
        let frame = self.rec.set_time(s.time_s, s.stroke);
        self.tip_um = s.tip_um;
        self.rec.push_tip(s.tip_um).map_err(rec_err)?;
        for c in sample::recorded_columns() {
            if let Some(v) = (c.get)(s) {
                self.rec.log_scalar(c.path, v);
            }
        }
        self.tissue_due = false;
        self.step_wall_kpa = s.wall_pressure_kpa;
        if frame {
            self.frames += 1;
            self.tissue_due = TISSUE_EVERY_N_FRAMES <= 1 || self.frames % TISSUE_EVERY_N_FRAMES == 1;
            let (j, l) = mechanism_geometry(joints);
            self.rec.log_mechanism(&j, &l).map_err(rec_err)?;
            self.rec.log_actuator_force([joints.b.x, joints.b.y], [0.0, -s.input_force_mn], ACTUATOR_ARROW_UM_PER_MN).map_err(rec_err)?;
            let pts: Vec<[f64; 2]> = contacts.iter().map(|c| c.point_um).collect();
            let fs: Vec<[f64; 2]> = contacts.iter().map(|c| c.force_mn).collect();
            self.rec.log_contacts(&pts, &fs, CONTACT_ARROW_UM_PER_MN).map_err(rec_err)?;
            match clearance {
                Some((a, b)) => self.rec.log_clearance_segment(a, b, self.required_margin_um).map_err(rec_err)?,
                None => self.rec.clear_clearance_segment().map_err(rec_err)?,
            }
        }
        Ok(())
    }

    fn wants_tissue_frame(&self) -> bool {
        (self.tissue_due || self.wall_peak_due()) && self.rec.is_enabled()
    }

    fn tissue(&mut self, frame: &TissueFrame<'_>) -> Result<(), SimError> {
        self.log_wall_pressure(frame)?;
        if !self.tissue_due {
            return Ok(());
        }
        let field = tissue_field_range();
        for w in &frame.windows {
            let nodes = w.mesh.nodes_um;
            // Each interior edge belongs to two triangles: draw it once.
            let mut edges: Vec<(u32, u32)> = w.mesh.triangles.iter().flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]).map(|(a, b)| (a.min(b), a.max(b))).collect();
            edges.sort_unstable();
            edges.dedup();
            let segments: Vec<[[f64; 2]; 2]> = edges.iter().filter_map(|&(a, b)| Some([*nodes.get(a as usize)?, *nodes.get(b as usize)?])).collect();
            let material = w.material.split(' ').next().unwrap_or(&w.material);
            let name = w.window.key();
            self.rec.log_tissue(&name, material, &segments, &w.mesh.surface_um).map_err(rec_err)?;
            let triangles: Vec<[[f64; 2]; 3]> = w.mesh.triangles.iter().map(|t| t.map(|k| nodes.get(k as usize).copied().unwrap_or([0.0; 2]))).collect();
            self.rec.log_tissue_field(&name, &triangles, &w.mesh.triangle_stretches(), &field).map_err(rec_err)?;
            self.rec.log_cracks(&name, &w.mesh.grooves_um).map_err(rec_err)?;
            if self.removed_drawn.get(&w.window).copied().unwrap_or(0) != w.mesh.removed_um.len() {
                self.rec.log_removed(&name, w.mesh.removed_um).map_err(rec_err)?;
                self.removed_drawn.insert(w.window, w.mesh.removed_um.len());
            }
        }
        Ok(())
    }

    fn debris(&mut self, _time_s: f64, pieces: &[DebrisPiece]) -> Result<(), SimError> {
        if pieces.is_empty() || !self.rec.is_enabled() {
            return Ok(());
        }
        self.pieces += pieces.len();
        let labels: Vec<String> = pieces.iter().map(|p| format!("debris {}", fmt_qty(p.diameter_um, "µm"))).collect();
        self.rec.log_debris(&vec![self.tip_um; pieces.len()], &labels).map_err(rec_err)?;
        for l in labels {
            self.rec.log_now(paths::DEBRIS_LOG, &TextLog::new(format!("{l} broke free ({} pieces so far)", self.pieces))).map_err(rec_err)?;
        }
        Ok(())
    }

    fn progress(&mut self, fraction: f64) {
        if let Some(p) = self.progress.as_mut() {
            p(fraction);
        }
    }
}
