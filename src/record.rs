//! Rerun recordings (stage 7): the lumen, the deforming tissue, the mechanism, the tip path, the
//! contacts and the wall clearance in 2D views, beside time series of the scalar results.
//!
//! The layer takes plain data (`[f64; 2]` points in µm in the vessel frame, forces in mN,
//! energies in nJ), so it depends on no simulation or scene type. Rerun stores positions as
//! `f32`; everything is logged in micrometres, which keeps the rounding below 1e-4 µm for a
//! device a few hundred µm across.
//!
//! # Outputs
//! [`RecordTarget`] selects a file, a spawned viewer, a running viewer (gRPC URL) or nothing.
//! A file is written to `<path>.tmp` and renamed to `<path>` by [`Recorder::finish`], so an
//! interrupted run never leaves a truncated file under the final name; a [`Recorder`] dropped
//! without `finish` deletes its temporary file.
//!
//! # Orientation
//! Rerun's 2D view draws +y downwards and ignores view coordinates in 2D. Each root of 2D
//! content ([`paths::FLIPPED_ROOTS`]) carries a static `Transform3D`, a half turn about the x
//! axis (x, y, z) ↦ (x, −y, −z), and every 2D view has origin `/`, so the views show +y of the
//! vessel (and seed) frame up, as the seed's figures do. The logged values stay those of the
//! vessel frame (the selection panel shows them); the hover readout of a view is in the view's
//! space and so shows −y. A half turn rather than a mirror (scale y by −1) keeps the handedness.
//!
//! # Entities (vessel frame, µm)
//! | path | archetype | when |
//! |---|---|---|
//! | `world`, `tip_region`, `figures` | `Transform3D`, the +y-up half turn | static |
//! | `world/lumen/walls` | `LineStrips2D` | static |
//! | `world/lumen/wall_pressure` | `LineStrips2D`, both walls: each interface node the tissue reads coloured by its pressure from 0 to the wall's strength, the rest grey at 0 kPa, with a `pressure_kPa` value per strip ([`Recorder::log_wall_pressure`]) | with the tissue, and at every step that raises the pressure above what was drawn |
//! | `world/lumen/wall_pressure_bar`, `…_bar_labels` | `Image` (the ramp) placed by a `Transform3D`, and its ends in kPa | static |
//! | `world/tissue/d<deposit>` | `LineStrips2D`, the edges of the deformed mesh of each deposit's window, coloured by material (class ids of the annotation context at `/`) | every other frame |
//! | `world/debris`, `world/debris/labels` | `Points2D` where each piece broke free, and its label (equivalent diameter), laid out clear of the vessel view's other labels ([`place_label`]) | when a piece breaks free; the labels again every frame |
//! | `log/debris` | `TextLog` | when a piece breaks free |
//! | `world/mechanism/links` | `LineStrips2D`, one strip per link | frames |
//! | `world/mechanism/link_labels` | `Points2D`, the link names at the midpoints of their longest sides, moved clear of the other labels | frames |
//! | `world/mechanism/joints` | `Points2D` labelled M0, M, F, B, A, A0, N | frames |
//! | `world/mechanism/actuator` | `Arrows2D`, the cable force on B; with its label `actuator/label` (F_m) beyond the head; both cleared below [`SHOWN_FORCE_MIN_MN`] | frames |
//! | `world/tip/path/s<NNNN>` | `LineStrips2D`, the growing tip path in segments of [`TIP_SEGMENT_POINTS`] points | frames |
//! | `world/tip/analytic_path` | `LineStrips2D`, faded ghost | static |
//! | `world/tip_region` | `Boxes2D`, the outline of the tip region | static, once set |
//! | `world/contacts` | `Points2D` | frames |
//! | `world/contacts/forces` | `Arrows2D`, length = force × scale | frames |
//! | `world/clearance` | `LineStrips2D`, the closest-point segment (green or red) | frames; cleared when no wall is in reach |
//! | `world/clearance/label` | `Points2D` label `wall clearance … µm ≥ … µm` at the top centre of the vessel | as the segment |
//! | `tip_region/...` | the tip region ([`Recorder::set_tip_region`]): `frame`, `scale_bar`, and clipped to it `tissue/<deposit>` (the deformed surface), `mechanism/{links,labels,joints}`, `tip_force` (the summed contact force, labelled) | as their originals |
//! | `tip_region/field/<deposit>` | `Image` + `Transform3D`: the tissue filled by its largest principal stretch, rasterised ([`Recorder::log_tissue_field`]); with `field_bar`, `field_bar_labels` (static) | with the tissue |
//! | `tip_region/cracks/<deposit>` | `LineStrips2D`, the open cuts' grooves ([`Recorder::log_cracks`]) | with the tissue |
//! | `tip_region/removed/<deposit>` | `LineStrips2D`, the outlines of the pieces removed so far, faint white ([`Recorder::log_removed`]) | with the tissue, when a piece was added |
//! | `info/force_arrow_scale` | `TextDocument` with the scale, µm per mN | when the scale changes |
//! | `info/legend` | `TextDocument` (markdown): orientation, materials and their colours, arrow scales, clearance colours | static, re-logged when it changes |
//! | `plots/...` | `Scalars` (see [`paths`]) | buffered, sent with `send_columns` |
//!
//! Timelines: `sim_time` (duration, seconds of simulated time) and `stroke` (sequence, the
//! stroke index). The analysis recording ([`record_analysis`]) uses its own timelines, see there.
//!
//! Every number in a label is printed by [`fmt_qty`] (three significant digits and the unit).
//!
//! # Cost
//! Per simulation step the loop calls [`Recorder::set_time`], which returns whether the step is
//! a *frame* (every `record_every_n_steps`-th step, default [`DEFAULT_EVERY_N_STEPS`], see
//! [`Recorder::with_every_n_steps`]).
//! Geometry (`log_mechanism`, `log_contacts`, `log_clearance_segment`, `log_actuator_force`,
//! the tip-path strip) is sent only on frames; on other steps those calls return at once.
//! Scalars ([`Recorder::log_scalar`]) are appended to in-memory columns at every step and sent
//! with `send_columns` at [`Recorder::finish`] (or every [`SERIES_FLUSH_ROWS`] rows; at every
//! frame when streaming to a viewer), which costs a `Vec` push per value. The tissue mesh, the
//! heaviest entity, is sent every other frame.
//!
//! # Determinism
//! The application id is `"microlancet"`, the recording id is `microlancet/<scene name>`, the
//! start time is the epoch, `log_time` is off and a file recording uses the `NEVER` batcher
//! (chunks are cut only on flush), so two runs carry the same content (`rerun rrd compare
//! --unordered a.rrd b.rrd` passes). The bytes still differ from run to run: Rerun's row and
//! chunk ids contain wall-clock time and random bits, chunk order varies, the footer's schema
//! comes from a `HashMap`, and the blueprint has random view ids. Compare recordings by content
//! ([`entity_row_counts`], [`scalar_values`]), not by hash.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use rerun::blueprint::Blueprint;
use rerun::{RecordingStream, RecordingStreamBuilder, Scalars, TimeColumn};

use crate::error::StaticsError;

mod analysis;
mod blueprint;
pub(crate) mod field;
mod format;
mod geometry;
mod plot;
mod read;
pub mod region;
mod sim;
mod style;
pub use sim::{RecordingObserver, ACTUATOR_ARROW_UM_PER_MN, CONTACT_ARROW_UM_PER_MN, TIP_REGION_MARGIN_UM};

pub use analysis::{mechanism_geometry, record_analysis, AnalysisFigures, AnalysisRecordSummary, Joints, Links, ABS_DU_NM, F_M_UN, PATH_SAMPLE, POSE};
pub use blueprint::{TIP_REGION_VIEW, VESSEL_VIEW};
pub use field::{FieldRange, Raster, WallPressureRun, FIELD_PIXELS_MAX, NO_PRESSURE_COLOR};
pub use format::{fmt_qty, fmt_sig, LABEL_DIGITS};
pub use geometry::{label_box_um, labels_overlap, place_label, SHOWN_FORCE_MIN_MN};
pub use plot::{Axis, SeriesStyle, XyPlot, XySeries, PLOT_HEIGHT, PLOT_WIDTH};
pub use read::{component_f64_rows, entity_row_counts, labelled_points, scalar_values};
pub use region::Rect;
pub use style::{material_color, pressure_color, ramp_color};

/// Entity paths of the time series. Series that belong in one plot share a root.
pub mod paths {
    /// Slider displacement Δu, µm.
    pub const DU_UM: &str = "plots/du_um";
    /// Actuator (cable) force measured in the simulation, mN.
    pub const FORCE_ACTUATOR_MN: &str = "plots/force_mN/actuator";
    /// Input force predicted by virtual work, mN.
    pub const FORCE_VIRTUAL_WORK_MN: &str = "plots/force_mN/virtual_work";
    /// Tip force normal to the wall, mN.
    pub const TIP_FORCE_NORMAL_MN: &str = "plots/tip_force_mN/normal";
    /// Tip force tangential to the wall, mN.
    pub const TIP_FORCE_TANGENTIAL_MN: &str = "plots/tip_force_mN/tangential";
    /// Mechanical advantage ρ.
    pub const RHO: &str = "plots/rho";
    /// Elastic energy U_R, nJ.
    pub const ENERGY_U_R_NJ: &str = "plots/energy_nJ/U_R";
    /// External (input) work, nJ.
    pub const ENERGY_EXTERNAL_WORK_NJ: &str = "plots/energy_nJ/external_work";
    /// Distance from the device to the healthy wall, µm.
    pub const CLEARANCE_UM: &str = "plots/clearance_um";
    /// Plaque area removed so far, µm².
    pub const REMOVED_AREA_UM2: &str = "plots/removed_area_um2";
    /// Tip x, µm (one row per [`super::Recorder::push_tip`]).
    pub const TIP_X_UM: &str = "plots/tip_um/x";
    /// Tip y, µm (one row per [`super::Recorder::push_tip`]).
    pub const TIP_Y_UM: &str = "plots/tip_um/y";

    /// Lumen walls.
    pub const WALLS: &str = "world/lumen/walls";
    /// Parent of the deformed tissue windows, `world/tissue/d<deposit>` (mesh edges).
    pub const TISSUE: &str = "world/tissue";
    /// Debris pieces, drawn where they broke free.
    pub const DEBRIS: &str = "world/debris";
    /// The debris' labels, laid out clear of the mechanism's.
    pub const DEBRIS_LABELS: &str = "world/debris/labels";
    /// A text log of the debris.
    pub const DEBRIS_LOG: &str = "log/debris";
    /// Links of the mechanism.
    pub const LINKS: &str = "world/mechanism/links";
    /// Joints of the mechanism.
    pub const JOINTS: &str = "world/mechanism/joints";
    /// Actuator force arrow.
    pub const ACTUATOR: &str = "world/mechanism/actuator";
    /// Parent of the tip-path segments `world/tip/path/s<NNNN>`.
    pub const TIP_PATH: &str = "world/tip/path";
    /// Analytic tip path (ghost).
    pub const ANALYTIC_TIP_PATH: &str = "world/tip/analytic_path";
    /// Contact points.
    pub const CONTACTS: &str = "world/contacts";
    /// Contact force arrows.
    pub const CONTACT_FORCES: &str = "world/contacts/forces";
    /// Text with the force-arrow scale.
    pub const FORCE_ARROW_SCALE: &str = "info/force_arrow_scale";
    /// Closest-point segment of the wall clearance.
    pub const CLEARANCE: &str = "world/clearance";
    /// The clearance's label, at the top of the vessel.
    pub const CLEARANCE_LABEL: &str = "world/clearance/label";
    /// The actuator force's label, beyond the arrow.
    pub const ACTUATOR_LABEL: &str = "world/mechanism/actuator/label";
    /// Link names, placed apart from the joint labels.
    pub const LINK_LABELS: &str = "world/mechanism/link_labels";
    /// The healthy wall coloured by contact pressure.
    pub const WALL_PRESSURE: &str = "world/lumen/wall_pressure";
    /// The wall pressure's colour bar (an image) and its end labels (`…_labels`), static.
    pub const WALL_PRESSURE_BAR: &str = "world/lumen/wall_pressure_bar";
    /// The component of [`WALL_PRESSURE`] holding each strip's pressure, kPa.
    pub const PRESSURE_KPA_COMPONENT: &str = "pressure_kPa";
    /// Parent of the tissue's field images in the tip region, `tip_region/field/d<deposit>`.
    pub const TIP_REGION_FIELD: &str = "tip_region/field";
    /// The field's colour bar in the tip region and its end labels (`…_labels`), static.
    pub const TIP_REGION_FIELD_BAR: &str = "tip_region/field_bar";
    /// Parent of the open cuts' crack paths in the tip region, `tip_region/cracks/d<deposit>`.
    pub const TIP_REGION_CRACKS: &str = "tip_region/cracks";
    /// Parent of the removed pieces' outlines in the tip region, `tip_region/removed/d<deposit>`.
    pub const TIP_REGION_REMOVED: &str = "tip_region/removed";
    /// Outline of the tip region in the vessel view.
    pub const TIP_REGION_OUTLINE: &str = "world/tip_region";
    /// Root of the tip region's own entities (the tip-region view shows this subtree).
    pub const TIP_REGION: &str = "tip_region";
    /// The summed contact force on the tip, labelled, in the tip region.
    pub const TIP_FORCE: &str = "tip_region/tip_force";
    /// The legend (markdown).
    pub const LEGEND: &str = "info/legend";
    /// Root of the analysis recording's static figures.
    pub const FIGURES: &str = "figures";
    /// Figure 8: the poses.
    pub const FIGURE_8: &str = "figures/fig08";
    /// Figure 12: k against F_m.
    pub const FIGURE_12: &str = "figures/fig12";
    /// Figure 13: energy against |Δu|.
    pub const FIGURE_13: &str = "figures/fig13";
    /// The analysis recording's faint box around the mechanism over the whole path.
    pub const ANALYSIS_EXTENT: &str = "world/extent";
    /// The input force against |Δu|.
    pub const FIGURE_FORCE: &str = "figures/force";
    /// ρ_k against |Δu|.
    pub const FIGURE_RHO: &str = "figures/rho";
    /// The tip displacement against |Δu|.
    pub const FIGURE_TIP: &str = "figures/tip";
    /// The peak hinge stress against |Δu|.
    pub const FIGURE_STRESS: &str = "figures/hinge_stress";
    /// Roots that carry the +y-up transform.
    pub const FLIPPED_ROOTS: [&str; 3] = ["world", TIP_REGION, FIGURES];

    /// Simulated-time timeline (duration, s).
    pub const SIM_TIME: &str = "sim_time";
    /// Stroke-index timeline (sequence).
    pub const STROKE: &str = "stroke";
}

/// Points per tip-path segment entity: a frame re-sends at most this many points.
pub const TIP_SEGMENT_POINTS: usize = 256;

/// Buffered rows per series after which the series is sent early (bounds memory for long runs).
pub const SERIES_FLUSH_ROWS: usize = 1 << 16;

/// Default `record_every_n_steps` of [`Recorder::open`]: geometry every 10th step. Measured
/// (release, 20 000 steps, 10 000 plaque cells, a cut every 10 steps, 10 series): about 6 µs per
/// step at 10, 3 µs at 50 and 50 µs at 1, plus the encoding at `finish`.
pub const DEFAULT_EVERY_N_STEPS: u64 = 10;

/// How long [`Recorder::finish`] waits for a viewer to take the data.
const LIVE_FLUSH_TIMEOUT: Duration = Duration::from_secs(10);

const APP_ID: &str = "microlancet";

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum RecordTarget {
    /// No recording: every call is a no-op (`--no-record`).
    #[default]
    None,
    /// An `.rrd` file, written to `<path>.tmp` and renamed when complete (`--record PATH`).
    File(PathBuf),
    /// Spawn a viewer (the `rerun` binary on `PATH`) and stream to it (`--spawn`).
    Spawn,
    /// Stream to a running viewer, e.g. `rerun+http://127.0.0.1:9876/proxy` (`--connect URL`).
    Connect(String),
}

impl RecordTarget {
    /// The default file of a simulation, `recordings/<scene name>.rrd` (path separators in the
    /// name replaced by `_`).
    ///
    /// ```
    /// use microlancet::record::RecordTarget;
    /// assert_eq!(RecordTarget::default_file("default"), RecordTarget::File("recordings/default.rrd".into()));
    /// ```
    pub fn default_file(scene_name: &str) -> Self {
        let name: String = scene_name.chars().map(|c| if c == '/' || c == '\\' { '_' } else { c }).collect();
        RecordTarget::File(PathBuf::from("recordings").join(format!("{name}.rrd")))
    }

    fn describe(&self) -> String {
        match self {
            RecordTarget::None => "no recording".into(),
            RecordTarget::File(p) => p.display().to_string(),
            RecordTarget::Spawn => "spawned viewer".into(),
            RecordTarget::Connect(url) => url.clone(),
        }
    }
}

/// Errors of recording and of reading recordings back.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The directory of the recording could not be created.
    #[error("{path}: cannot create the recording directory: {source}")]
    CreateDir {
        /// Directory.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// `--spawn` found no viewer executable on `PATH`.
    #[error("cannot spawn a Rerun viewer: no `{executable}` executable on PATH; hint: install the 0.36.3 viewer with `pip install rerun-sdk==0.36.3`, or record to a file (--record PATH.rrd) and open it later")]
    NoViewer {
        /// Executable searched for.
        executable: String,
    },
    /// The recording stream could not be opened.
    #[error("{target}: cannot open the Rerun recording: {source}")]
    Open {
        /// File, URL or viewer.
        target: String,
        /// Cause.
        source: rerun::RecordingStreamError,
    },
    /// A log call failed.
    #[error("{entity}: cannot log to Rerun: {source}")]
    Log {
        /// Entity path.
        entity: String,
        /// Cause.
        source: rerun::RecordingStreamError,
    },
    /// A batch of components could not be serialised.
    #[error("{entity}: cannot serialise a Rerun column: {source}")]
    Serialize {
        /// Entity path.
        entity: String,
        /// Cause.
        source: rerun::SerializationError,
    },
    /// Time and value columns of a batch differ in length.
    #[error("{entity}: {values} values but {times} times on timeline `{timeline}`")]
    LengthMismatch {
        /// Entity path.
        entity: String,
        /// Timeline.
        timeline: String,
        /// Number of values.
        values: usize,
        /// Number of times.
        times: usize,
    },
    /// Flushing to the file or viewer failed or timed out.
    #[error("{target}: cannot flush the Rerun recording: {source}")]
    Flush {
        /// File, URL or viewer.
        target: String,
        /// Cause.
        source: rerun::sink::SinkFlushError,
    },
    /// The complete temporary file could not be renamed to its final name.
    #[error("cannot rename {from} to {to}: {source}")]
    Rename {
        /// Temporary file.
        from: PathBuf,
        /// Final file.
        to: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A recording could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A recording could not be decoded.
    #[error("{path}: not a readable Rerun 0.36 recording: {message}")]
    Decode {
        /// File.
        path: PathBuf,
        /// Decoder message.
        message: String,
    },
    /// The analytic model failed while computing a figure.
    #[error(transparent)]
    Statics(#[from] StaticsError),
}

/// One time index column of a batch: a name and one time per row.
#[derive(Debug, Clone, Copy)]
pub enum TimeIndex<'a> {
    /// A duration timeline (name, seconds per row).
    DurationSecs(&'static str, &'a [f64]),
    /// A sequence timeline (name, an integer per row).
    Sequence(&'static str, &'a [i64]),
}

impl TimeIndex<'_> {
    fn name(&self) -> &'static str {
        match self {
            TimeIndex::DurationSecs(n, _) | TimeIndex::Sequence(n, _) => n,
        }
    }

    fn len(&self) -> usize {
        match self {
            TimeIndex::DurationSecs(_, t) => t.len(),
            TimeIndex::Sequence(_, t) => t.len(),
        }
    }

    fn column(&self) -> TimeColumn {
        match self {
            TimeIndex::DurationSecs(n, t) => TimeColumn::new_duration_secs(*n, t.iter().copied()),
            TimeIndex::Sequence(n, t) => TimeColumn::new_sequence(*n, t.iter().copied()),
        }
    }
}

/// A scalar series buffered at the (sim_time, stroke) of each row.
#[derive(Debug, Default)]
struct SeriesBuffer {
    sim_time_s: Vec<f64>,
    stroke: Vec<i64>,
    values: Vec<f64>,
}

/// The growing tip path: the current segment and its index.
#[derive(Debug, Default)]
struct TipPath {
    segment: Vec<[f32; 2]>,
    index: usize,
    unsent: bool,
}

/// The recording of one run: a Rerun stream (or nothing) plus the buffers that keep per-step
/// logging cheap. Create with [`Recorder::open`] (simulation) or [`Recorder::open_analysis`],
/// log, then call [`Recorder::finish`].
pub struct Recorder {
    stream: RecordingStream,
    target: RecordTarget,
    /// `(tmp, final)` while a file recording is open.
    file: Option<(PathBuf, PathBuf)>,
    every_n_steps: u64,
    steps_seen: u64,
    frame: bool,
    sim_time_s: f64,
    stroke: i64,
    series: BTreeMap<String, SeriesBuffer>,
    tip: TipPath,
    force_scale_um_per_mn: Option<f64>,
    /// The tip region, once [`Recorder::set_tip_region`] set it.
    region: Option<Rect>,
    /// What the legend lists; re-logged when it changes.
    legend: geometry::Legend,
    /// Bounding box of the walls, once logged (where the clearance label goes).
    vessel_bounds: Option<Rect>,
    /// The vessel view's label boxes of the last frame (the debris' first, then the joints',
    /// the links' and the cable force's), µm.
    frame_label_boxes: Vec<Rect>,
    /// How many of `frame_label_boxes` are the debris'.
    frame_debris_boxes: usize,
    /// The last pieces that broke free: where, and their labels.
    debris: Vec<([f64; 2], String)>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").field("target", &self.target).field("every_n_steps", &self.every_n_steps).field("steps_seen", &self.steps_seen).finish_non_exhaustive()
    }
}

pub(crate) fn f32p(p: [f64; 2]) -> [f32; 2] {
    [p[0] as f32, p[1] as f32]
}

pub(crate) fn f32v(points: &[[f64; 2]]) -> Vec<[f32; 2]> {
    points.iter().copied().map(f32p).collect()
}

/// The `.tmp` sibling a file recording (or any staged output) is written to: `name.rrd` →
/// `name.rrd.tmp`.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

impl Recorder {
    /// A recorder that records nothing (all calls are no-ops).
    pub fn disabled() -> Self {
        Self::from_stream(RecordingStream::disabled(), RecordTarget::None, None)
    }

    /// Opens a simulation recording of scene `scene_name` with the simulation blueprint (the 2D
    /// view beside the plots of [`paths`]); recording id `microlancet/<scene_name>`.
    ///
    /// # Errors
    /// The parent directory of a file cannot be created, the viewer cannot be spawned, or the
    /// URL is malformed.
    pub fn open(target: &RecordTarget, scene_name: &str) -> Result<Self, RecordError> {
        Self::open_with_blueprint(target, scene_name, blueprint::simulation())
    }

    /// Opens a recording with a blueprint of the caller's (see [`Recorder::open`]).
    ///
    /// # Errors
    /// As [`Recorder::open`].
    pub fn open_with_blueprint(target: &RecordTarget, scene_name: &str, blueprint: Blueprint) -> Result<Self, RecordError> {
        let open_err = |source| RecordError::Open { target: target.describe(), source };
        // The SDK's own message spans many lines of install tips; say it in one.
        let spawn_err = |source| match source {
            rerun::RecordingStreamError::SpawnViewer(rerun::SpawnError::ExecutableNotFoundInPath { executable_name, .. }) => RecordError::NoViewer { executable: executable_name },
            source => RecordError::Open { target: target.describe(), source },
        };
        let builder = || RecordingStreamBuilder::new(APP_ID).enabled(true).recording_id(format!("{APP_ID}/{scene_name}")).recording_started(0i64).with_blueprint(blueprint);
        let (stream, file) = match target {
            RecordTarget::None => return Ok(Self::disabled()),
            RecordTarget::File(path) => {
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).map_err(|source| RecordError::CreateDir { path: dir.to_path_buf(), source })?;
                }
                let tmp = tmp_path(path);
                let stream = builder().batcher_config(rerun::log::ChunkBatcherConfig::NEVER).save(&tmp).map_err(open_err)?;
                (stream, Some((tmp, path.clone())))
            }
            RecordTarget::Spawn => (builder().spawn().map_err(spawn_err)?, None),
            RecordTarget::Connect(url) => (builder().connect_grpc_opts(url.clone()).map_err(open_err)?, None),
        };
        stream.set_log_time_enabled(false);
        let rec = Self::from_stream(stream, target.clone(), file);
        rec.log_orientation()?;
        Ok(rec)
    }

    /// The +y-up half turn on every root of 2D content (see the module's *Orientation*).
    fn log_orientation(&self) -> Result<(), RecordError> {
        let half_turn_about_x = rerun::Transform3D::from_mat3x3([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]);
        for root in paths::FLIPPED_ROOTS {
            self.log_static(root, &half_turn_about_x)?;
        }
        Ok(())
    }

    fn from_stream(stream: RecordingStream, target: RecordTarget, file: Option<(PathBuf, PathBuf)>) -> Self {
        Recorder {
            stream,
            target,
            file,
            every_n_steps: DEFAULT_EVERY_N_STEPS,
            steps_seen: 0,
            frame: true,
            sim_time_s: 0.0,
            stroke: 0,
            series: BTreeMap::new(),
            tip: TipPath::default(),
            force_scale_um_per_mn: None,
            region: None,
            legend: geometry::Legend::default(),
            vessel_bounds: None,
            frame_label_boxes: Vec::new(),
            frame_debris_boxes: 0,
            debris: Vec::new(),
        }
    }

    /// Sends geometry only on every `n`-th call of [`Recorder::set_time`] (`record_every_n_steps`,
    /// default [`DEFAULT_EVERY_N_STEPS`]; 0 is taken as 1). Scalars and plaque removals are
    /// recorded at every step regardless.
    #[must_use]
    pub fn with_every_n_steps(mut self, n: u64) -> Self {
        self.every_n_steps = n.max(1);
        self
    }

    /// Whether anything is recorded.
    pub fn is_enabled(&self) -> bool {
        self.stream.is_enabled()
    }

    /// Whether the current step is a frame (geometry is sent). Check it before building costly
    /// geometry.
    pub fn is_frame(&self) -> bool {
        self.frame && self.is_enabled()
    }

    /// The underlying stream, for logging beyond this API. Do not keep clones past
    /// [`Recorder::finish`]: the file is complete only when every handle is dropped.
    pub fn stream(&self) -> &RecordingStream {
        &self.stream
    }

    /// Sets the time of what follows: `sim_time` = `sim_time_s` (simulated seconds, ≥ 0;
    /// Rerun rejects negative durations, so they are clamped to 0) and `stroke` = `stroke`.
    /// Call once per simulation step; returns whether the step is a frame (see
    /// [`Recorder::with_every_n_steps`]).
    pub fn set_time(&mut self, sim_time_s: f64, stroke: u32) -> bool {
        if !self.is_enabled() {
            return false;
        }
        self.sim_time_s = sim_time_s.max(0.0);
        self.stroke = i64::from(stroke);
        self.frame = self.steps_seen.is_multiple_of(self.every_n_steps);
        self.steps_seen += 1;
        self.stream.set_duration_secs(paths::SIM_TIME, self.sim_time_s);
        self.stream.set_time_sequence(paths::STROKE, self.stroke);
        if self.frame && self.is_live() {
            // Errors surface at finish; a viewer that falls behind must not stop the run.
            let _ = self.flush_series(1);
        }
        self.frame
    }

    fn is_live(&self) -> bool {
        matches!(self.target, RecordTarget::Spawn | RecordTarget::Connect(_))
    }

    /// Logs `arch` at `entity` at the current time, frame or not (nothing when disabled).
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_now(&self, entity: &str, arch: &impl rerun::AsComponents) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        self.log(entity, arch)
    }

    fn log(&self, entity: &str, arch: &impl rerun::AsComponents) -> Result<(), RecordError> {
        self.stream.log(entity, arch).map_err(|source| RecordError::Log { entity: entity.to_string(), source })
    }

    pub(crate) fn log_static(&self, entity: &str, arch: &impl rerun::AsComponents) -> Result<(), RecordError> {
        self.stream.log_static(entity, arch).map_err(|source| RecordError::Log { entity: entity.to_string(), source })
    }

    /// Buffers one scalar of series `path` (e.g. [`paths::FORCE_ACTUATOR_MN`]) at the current
    /// (`sim_time`, `stroke`). Costs a `Vec` push; sent with `send_columns` later.
    pub fn log_scalar(&mut self, path: &str, value: f64) {
        if !self.is_enabled() {
            return;
        }
        let (t, s) = (self.sim_time_s, self.stroke);
        if !self.series.contains_key(path) {
            self.series.insert(path.to_string(), SeriesBuffer::default());
        }
        let Some(buf) = self.series.get_mut(path) else {
            return;
        };
        buf.sim_time_s.push(t);
        buf.stroke.push(s);
        buf.values.push(value);
        if buf.values.len() >= SERIES_FLUSH_ROWS {
            let buf = std::mem::take(buf);
            // Sending can only fail on a closed stream; the error surfaces again at finish.
            let _ = self.send_series(path, &buf);
        }
    }

    /// Sends a whole series at once with `send_columns`: one row per value, each index column
    /// giving one time per row on its timeline.
    ///
    /// # Errors
    /// An index column whose length differs from `values`, or the stream rejects the data.
    pub fn send_scalar_columns(&self, path: &str, times: &[TimeIndex<'_>], values: &[f64]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        if let Some(bad) = times.iter().find(|t| t.len() != values.len()) {
            return Err(RecordError::LengthMismatch { entity: path.to_string(), timeline: bad.name().to_string(), values: values.len(), times: bad.len() });
        }
        let columns = Scalars::new(values.iter().copied()).columns_of_unit_batches().map_err(|source| RecordError::Serialize { entity: path.to_string(), source })?;
        self.stream.send_columns(path, times.iter().map(TimeIndex::column), columns).map_err(|source| RecordError::Log { entity: path.to_string(), source })
    }

    fn send_series(&self, path: &str, buf: &SeriesBuffer) -> Result<(), RecordError> {
        self.send_scalar_columns(path, &[TimeIndex::DurationSecs(paths::SIM_TIME, &buf.sim_time_s), TimeIndex::Sequence(paths::STROKE, &buf.stroke)], &buf.values)
    }

    /// Sends every buffered series that holds at least `min_rows` rows.
    fn flush_series(&mut self, min_rows: usize) -> Result<(), RecordError> {
        let names: Vec<String> = self.series.iter().filter(|(_, b)| b.values.len() >= min_rows.max(1)).map(|(n, _)| n.clone()).collect();
        for name in names {
            if let Some(buf) = self.series.get_mut(&name).map(std::mem::take) {
                self.send_series(&name, &buf)?;
            }
        }
        Ok(())
    }

    /// Completes the recording: sends the buffered series and the last tip segment, flushes,
    /// closes the stream and, for a file, renames `<path>.tmp` to `<path>`. Returns the final
    /// file for a file target, `None` otherwise.
    ///
    /// # Errors
    /// Sending or flushing fails (a viewer that does not take the data within 10 s), or the
    /// rename fails; the temporary file is then removed.
    pub fn finish(mut self) -> Result<Option<PathBuf>, RecordError> {
        if !self.is_enabled() {
            return Ok(None);
        }
        let result = self.complete();
        let stream = std::mem::replace(&mut self.stream, RecordingStream::disabled());
        drop(stream); // the last handle: closes the file (writes the footer) or the connection
        result?;
        match self.file.take() {
            Some((tmp, path)) => {
                if let Err(source) = std::fs::rename(&tmp, &path) {
                    let _ = std::fs::remove_file(&tmp);
                    return Err(RecordError::Rename { from: tmp, to: path, source });
                }
                Ok(Some(path))
            }
            None => Ok(None),
        }
    }

    fn complete(&mut self) -> Result<(), RecordError> {
        self.flush_series(1)?;
        if self.tip.unsent {
            self.send_tip_segment()?;
        }
        let target = self.target.describe();
        let flushed = if self.is_live() { self.stream.flush_with_timeout(LIVE_FLUSH_TIMEOUT) } else { self.stream.flush_blocking() };
        flushed.map_err(|source| RecordError::Flush { target, source })
    }
}

impl Drop for Recorder {
    /// An unfinished file recording is discarded: the stream is closed and `<path>.tmp` removed.
    fn drop(&mut self) {
        if let Some((tmp, _)) = self.file.take() {
            drop(std::mem::replace(&mut self.stream, RecordingStream::disabled()));
            let _ = std::fs::remove_file(tmp);
        }
    }
}
