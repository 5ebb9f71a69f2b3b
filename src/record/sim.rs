//! The cutting simulation's recording: a [`SimObserver`] that streams the scene, the mechanism,
//! the deforming tissue, the contacts, the debris and every per-step column of
//! [`crate::cutting::COLUMNS`] to a [`Recorder`].

use rerun::{Color, LineStrips2D, Points2D, Radius, TextLog};

use crate::cutting::{sample, Contact, DebrisPiece, SimObserver, StepSample, TissueFrame};
use crate::kinematics::JointPoints;
use crate::record::{f32p, mechanism_geometry, paths, RecordError, Recorder};
use crate::scene::Scene;
use crate::sim::SimError;

/// Force arrows: µm drawn per mN of contact force.
pub const CONTACT_ARROW_UM_PER_MN: f64 = 50.0;
/// Actuator arrow: µm per mN.
pub const ACTUATOR_ARROW_UM_PER_MN: f64 = 10.0;
/// The deformed tissue is drawn every this many geometry frames (its mesh is the heaviest entity).
pub const TISSUE_EVERY_N_FRAMES: u64 = 2;

/// Colour of the plaque by material name, and of the healthy wall layer.
fn material_color(name: &str) -> [u8; 3] {
    let base = name.split(' ').next().unwrap_or(name);
    match base {
        "fibrous" => [225, 185, 70],
        "lipid" => [240, 220, 120],
        "calcified" => [200, 200, 215],
        "media" => [205, 110, 110],
        _ => [160, 200, 120],
    }
}

/// Streams a simulation into a recorder.
pub struct RecordingObserver<'a> {
    rec: &'a mut Recorder,
    /// Optional progress callback (fraction 0..1).
    progress: Option<Box<dyn FnMut(f64) + 'a>>,
    /// Frames seen, to thin out the tissue mesh.
    frames: u64,
    /// Whether the step just reported is a frame on which the tissue is drawn.
    tissue_due: bool,
    /// Last tip position, where debris is drawn.
    tip_um: [f64; 2],
    /// Pieces so far.
    pieces: usize,
}

fn rec_err(e: RecordError) -> SimError {
    SimError::Measurement { what: format!("recording: {e}") }
}

impl<'a> RecordingObserver<'a> {
    /// Records into `rec`; `progress` is called with the fraction done.
    pub fn new(rec: &'a mut Recorder, progress: Option<Box<dyn FnMut(f64) + 'a>>) -> Self {
        RecordingObserver { rec, progress, frames: 0, tissue_due: false, tip_um: [0.0; 2], pieces: 0 }
    }
}

impl SimObserver for RecordingObserver<'_> {
    fn start(&mut self, scene: &Scene, analytic_tip_path_um: &[[f64; 2]]) -> Result<(), SimError> {
        let walls: Vec<Vec<[f64; 2]>> = scene.lumen.walls().iter().map(|w| w.points_um.iter().map(|p| [p.x, p.y]).collect()).collect();
        self.rec.log_walls(&walls).map_err(rec_err)?;
        self.rec.log_analytic_tip_path(analytic_tip_path_um).map_err(rec_err)?;
        self.rec.set_time(0.0, 0);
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
        if frame {
            self.frames += 1;
            self.tissue_due = self.frames % TISSUE_EVERY_N_FRAMES == 1 || TISSUE_EVERY_N_FRAMES == 1;
            let (j, l) = mechanism_geometry(joints);
            self.rec.log_mechanism(&j, &l).map_err(rec_err)?;
            self.rec.log_actuator_force([joints.b.x, joints.b.y], [0.0, -s.input_force_mn], ACTUATOR_ARROW_UM_PER_MN).map_err(rec_err)?;
            let pts: Vec<[f64; 2]> = contacts.iter().map(|c| c.point_um).collect();
            let fs: Vec<[f64; 2]> = contacts.iter().map(|c| c.force_mn).collect();
            self.rec.log_contacts(&pts, &fs, CONTACT_ARROW_UM_PER_MN).map_err(rec_err)?;
            if let (Some((a, b)), Some(margin)) = (clearance, s.clearance_um) {
                self.rec.log_clearance_segment(a, b, margin).map_err(rec_err)?;
            }
        }
        Ok(())
    }

    fn wants_tissue_frame(&self) -> bool {
        self.tissue_due && self.rec.is_enabled()
    }

    fn tissue(&mut self, frame: &TissueFrame<'_>) -> Result<(), SimError> {
        for w in &frame.windows {
            let nodes = w.mesh.nodes_um;
            // Each interior edge belongs to two triangles: draw it once.
            let mut edges: Vec<(u32, u32)> = w.mesh.triangles.iter().flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]).map(|(a, b)| (a.min(b), a.max(b))).collect();
            edges.sort_unstable();
            edges.dedup();
            let segments: Vec<[[f32; 2]; 2]> = edges.iter().filter_map(|&(a, b)| Some([f32p(*nodes.get(a as usize)?), f32p(*nodes.get(b as usize)?)])).collect();
            let entity = format!("{}/d{}", paths::TISSUE, w.deposit);
            let color = material_color(&w.material);
            self.rec
                .log_now(&entity, &LineStrips2D::new(segments).with_colors([Color::from_rgb(color[0], color[1], color[2])]).with_radii([Radius::new_ui_points(0.4)]))
                .map_err(rec_err)?;
        }
        Ok(())
    }

    fn debris(&mut self, time_s: f64, pieces: &[DebrisPiece]) -> Result<(), SimError> {
        if pieces.is_empty() || !self.rec.is_enabled() {
            return Ok(());
        }
        let _ = time_s;
        self.pieces += pieces.len();
        let labels: Vec<String> = pieces.iter().map(|p| format!("debris {:.1} µm", p.diameter_um)).collect();
        let points = vec![f32p(self.tip_um); pieces.len()];
        self.rec.log_now(paths::DEBRIS, &Points2D::new(points).with_labels(labels.clone()).with_colors([Color::from_rgb(120, 60, 20)]).with_radii([Radius::new_ui_points(5.0)])).map_err(rec_err)?;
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
