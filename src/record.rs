//! Rerun recordings (stage 7): the lumen, the plaque cells, the mechanism, the tip path, the
//! contacts and the wall clearance in the 2D view, beside time series of the scalar results.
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
//! # Entities (vessel frame, µm)
//! | path | archetype | when |
//! |---|---|---|
//! | `world/lumen/walls` | `LineStrips2D` | static |
//! | `world/tissue/d<deposit>` | `LineStrips2D`, the edges of the deformed mesh of each deposit's window, coloured by material | every other frame |
//! | `world/debris` | `Points2D` labelled with each piece's equivalent diameter, where it broke free | when a piece breaks free |
//! | `log/debris` | `TextLog` | when a piece breaks free |
//! | `world/mechanism/links` | `LineStrips2D`, one labelled strip per link | frames |
//! | `world/mechanism/joints` | `Points2D` labelled M0, M, F, B, A, A0, N | frames |
//! | `world/mechanism/actuator` | `Arrows2D`, the cable force on B | frames |
//! | `world/tip/path/s<NNNN>` | `LineStrips2D`, the growing tip path in segments of [`TIP_SEGMENT_POINTS`] points | frames |
//! | `world/tip/analytic_path` | `LineStrips2D`, faded ghost | static |
//! | `world/contacts` | `Points2D` | frames |
//! | `world/contacts/forces` | `Arrows2D`, length = force × scale | frames |
//! | `info/force_arrow_scale` | `TextDocument` with the scale, µm per mN | when the scale changes |
//! | `world/clearance` | `LineStrips2D`, the closest-point segment | frames |
//! | `plots/...` | `Scalars` (see [`paths`]) | buffered, sent with `send_columns` |
//!
//! Timelines: `sim_time` (duration, seconds of simulated time) and `stroke` (sequence, the
//! stroke index). The analysis recording ([`record_analysis`]) uses its own timelines, see there.
//!
//! The Rerun 2D view draws +y downwards (image convention); the recording keeps the vessel
//! frame as it is, so the picture is mirrored top-to-bottom against the seed's figures.
//!
//! # Cost
//! Per simulation step the loop calls [`Recorder::set_time`], which returns whether the step is
//! a *frame* (every `record_every_n_steps`-th step, default [`DEFAULT_EVERY_N_STEPS`], see
//! [`Recorder::with_every_n_steps`]).
//! Geometry (`log_mechanism`, `log_contacts`, `log_clearance_segment`, `log_actuator_force`,
//! the tip-path strip) is sent only on frames; on other steps those calls return at once.
//! Scalars ([`Recorder::log_scalar`]) are appended to in-memory columns at every step and sent
//! with `send_columns` at [`Recorder::finish`] (or every [`SERIES_FLUSH_ROWS`] rows; at every
//! frame when streaming to a viewer), which costs a `Vec` push per value. Plaque removals are
//! always logged at the time of the cut: only the tiles that lost cells are re-sent.
//!
//! # Determinism
//! The application id is `"microlancet"`, the recording id is `microlancet/<scene name>`, the
//! start time is the epoch, `log_time` is off and a file recording uses the `NEVER` batcher
//! (chunks are cut only on flush), so two runs carry the same content (`rerun rrd compare
//! --unordered a.rrd b.rrd` passes). The bytes still differ from run to run: Rerun's row and
//! chunk ids contain wall-clock time and random bits, chunk order varies, the footer's schema
//! comes from a `HashMap`, and the blueprint has random view ids. Compare recordings by content
//! ([`entity_row_counts`]), not by hash.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use rerun::blueprint::{Blueprint, Horizontal, Spatial2DView, TimePanel, TimeSeriesView, Vertical};
use rerun::{Arrows2D, Clear, Color, LineStrips2D, Points2D, Radius, RecordingStream, RecordingStreamBuilder, Scalars, TextDocument, TimeColumn};

use crate::error::StaticsError;

mod analysis;
mod read;
mod sim;
pub use sim::{RecordingObserver, ACTUATOR_ARROW_UM_PER_MN, CONTACT_ARROW_UM_PER_MN};

pub use analysis::{mechanism_geometry, record_analysis, AnalysisFigures, AnalysisRecordSummary, Joints, Links, ABS_DU_NM, F_M_UN, PATH_SAMPLE, POSE};
pub use read::entity_row_counts;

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

const WALL_COLOR: [u8; 3] = [170, 170, 170];
const LINK_COLOR: [u8; 3] = [40, 110, 220];
const JOINT_COLOR: [u8; 3] = [20, 20, 20];
const TIP_COLOR: [u8; 3] = [220, 40, 40];
const CONTACT_COLOR: [u8; 3] = [255, 140, 0];
const FORCE_COLOR: [u8; 3] = [200, 0, 200];
const ACTUATOR_COLOR: [u8; 3] = [0, 150, 90];
const CLEAR_OK_COLOR: [u8; 3] = [30, 170, 60];
const CLEAR_BAD_COLOR: [u8; 3] = [230, 20, 20];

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

/// The `.tmp` sibling of a file: `name.rrd` → `name.rrd.tmp`.
fn tmp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

fn simulation_blueprint() -> Blueprint {
    let roots = crate::cutting::sample::plot_roots();
    let plots: Vec<(&str, String)> = roots.iter().map(|(root, title)| (title.as_str(), format!("/{root}"))).collect();
    let plots: Vec<(&str, &str)> = plots.iter().map(|(t, o)| (*t, o.as_str())).collect();
    layout("Vessel (µm)", &plots, paths::SIM_TIME)
}

/// The 2D view of `world/**` (two thirds of the width) beside a column of time-series views.
pub(crate) fn layout(title: &str, plots: &[(&str, &str)], timeline: &str) -> Blueprint {
    let views: Vec<rerun::blueprint::ContainerLike> = plots.iter().map(|(name, origin)| TimeSeriesView::new(*name).with_origin(*origin).into()).collect();
    Blueprint::new(Horizontal::new([Spatial2DView::new(title).with_origin("/world").into(), Vertical::new(views).into()]).with_column_shares([2.0, 1.0]))
        .with_auto_views(false)
        .with_time_panel(TimePanel::new().with_timeline(timeline))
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
        Self::open_with_blueprint(target, scene_name, simulation_blueprint())
    }

    /// Opens a recording with a blueprint of the caller's (see [`Recorder::open`]).
    ///
    /// # Errors
    /// As [`Recorder::open`].
    pub fn open_with_blueprint(target: &RecordTarget, scene_name: &str, blueprint: Blueprint) -> Result<Self, RecordError> {
        let open_err = |source| RecordError::Open { target: target.describe(), source };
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
            RecordTarget::Spawn => (builder().spawn().map_err(open_err)?, None),
            RecordTarget::Connect(url) => (builder().connect_grpc_opts(url.clone()).map_err(open_err)?, None),
        };
        stream.set_log_time_enabled(false);
        Ok(Self::from_stream(stream, target.clone(), file))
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

    /// Logs the lumen walls as static line strips, one per wall polyline, µm.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_walls(&self, walls_um: &[Vec<[f64; 2]>]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        let strips: Vec<Vec<[f32; 2]>> = walls_um.iter().map(|w| f32v(w)).collect();
        self.log_static(paths::WALLS, &LineStrips2D::new(strips).with_colors([WALL_COLOR]).with_radii([Radius::new_ui_points(1.5)]))
    }

    /// Logs the mechanism on frames: `links` as labelled line strips (e.g. `("3 (M-F-N)",
    /// vec![m, f, n])`) and `joints` as labelled points (M0, M, F, B, A, A0, N), µm.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_mechanism(&self, joints: &[(&str, [f64; 2])], links: &[(&str, Vec<[f64; 2]>)]) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        self.log_mechanism_now(joints, links)
    }

    pub(crate) fn log_mechanism_now(&self, joints: &[(&str, [f64; 2])], links: &[(&str, Vec<[f64; 2]>)]) -> Result<(), RecordError> {
        let strips: Vec<Vec<[f32; 2]>> = links.iter().map(|(_, p)| f32v(p)).collect();
        self.log(paths::LINKS, &LineStrips2D::new(strips).with_labels(links.iter().map(|(n, _)| *n)).with_colors([LINK_COLOR]).with_radii([Radius::new_ui_points(2.5)]))?;
        let points: Vec<[f32; 2]> = joints.iter().map(|(_, p)| f32p(*p)).collect();
        self.log(paths::JOINTS, &Points2D::new(points).with_labels(joints.iter().map(|(n, _)| *n)).with_colors([JOINT_COLOR]).with_radii([Radius::new_ui_points(4.0)]))
    }

    /// Logs the actuator (cable) force on frames as an arrow at `at_um` (joint B): vector =
    /// `force_mn` × `scale_um_per_mn`, labelled with |F| in mN.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_actuator_force(&self, at_um: [f64; 2], force_mn: [f64; 2], scale_um_per_mn: f64) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        let v = [force_mn[0] * scale_um_per_mn, force_mn[1] * scale_um_per_mn];
        let label = format!("F_m = {:.3} mN", force_mn[0].hypot(force_mn[1]));
        self.log(paths::ACTUATOR, &Arrows2D::from_vectors([f32p(v)]).with_origins([f32p(at_um)]).with_labels([label]).with_colors([ACTUATOR_COLOR]))
    }

    /// Appends a tip position (µm) to the growing tip path. The point is always kept and the
    /// tip coordinates are buffered as [`paths::TIP_X_UM`] / [`paths::TIP_Y_UM`] (one row per
    /// call); the strip `world/tip/path/s<NNNN>` is sent on frames and whenever a segment of
    /// [`TIP_SEGMENT_POINTS`] points completes.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn push_tip(&mut self, tip_um: [f64; 2]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        self.log_scalar(paths::TIP_X_UM, tip_um[0]);
        self.log_scalar(paths::TIP_Y_UM, tip_um[1]);
        let frame = self.frame;
        self.push_tip_point(tip_um, frame)
    }

    pub(crate) fn push_tip_point(&mut self, tip_um: [f64; 2], send: bool) -> Result<(), RecordError> {
        self.tip.segment.push(f32p(tip_um));
        self.tip.unsent = true;
        let full = self.tip.segment.len() >= TIP_SEGMENT_POINTS;
        if send || full {
            self.send_tip_segment()?;
        }
        if full {
            let last = self.tip.segment[self.tip.segment.len() - 1];
            self.tip.index += 1;
            self.tip.segment.clear();
            self.tip.segment.push(last);
        }
        Ok(())
    }

    fn send_tip_segment(&mut self) -> Result<(), RecordError> {
        let entity = format!("{}/s{:04}", paths::TIP_PATH, self.tip.index);
        self.log(&entity, &LineStrips2D::new([self.tip.segment.as_slice()]).with_colors([TIP_COLOR]).with_radii([Radius::new_ui_points(1.5)]))?;
        self.tip.unsent = false;
        Ok(())
    }

    /// Logs the analytic tip path as a static, faded ghost strip, µm.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_analytic_tip_path(&self, points_um: &[[f64; 2]]) -> Result<(), RecordError> {
        if !self.is_enabled() {
            return Ok(());
        }
        self.log_static(
            paths::ANALYTIC_TIP_PATH,
            &LineStrips2D::new([f32v(points_um)])
                .with_colors([Color::from_unmultiplied_rgba(220, 40, 40, 70)])
                .with_radii([Radius::new_ui_points(3.0)])
                .with_labels(["analytic tip path"]),
        )
    }

    /// Logs contact points (µm) and, at each, the force on the device (mN) as an arrow of length
    /// |F| × `scale_um_per_mn`, labelled with |F|, on frames. An empty set clears the previous
    /// contacts. The scale is written to [`paths::FORCE_ARROW_SCALE`] whenever it changes.
    ///
    /// # Errors
    /// Different numbers of points and forces, or the stream rejects the data.
    pub fn log_contacts(&mut self, points_um: &[[f64; 2]], forces_mn: &[[f64; 2]], scale_um_per_mn: f64) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        if points_um.len() != forces_mn.len() {
            return Err(RecordError::LengthMismatch { entity: paths::CONTACT_FORCES.into(), timeline: "-".into(), values: forces_mn.len(), times: points_um.len() });
        }
        if self.force_scale_um_per_mn != Some(scale_um_per_mn) {
            self.force_scale_um_per_mn = Some(scale_um_per_mn);
            let text = format!("Contact and actuator force arrows: {scale_um_per_mn} µm of arrow per mN of force (1 mN ↦ {scale_um_per_mn} µm).");
            self.log(paths::FORCE_ARROW_SCALE, &TextDocument::new(text))?;
        }
        if points_um.is_empty() {
            return self.log(paths::CONTACTS, &Clear::recursive());
        }
        let origins = f32v(points_um);
        self.log(paths::CONTACTS, &Points2D::new(origins.iter().copied()).with_colors([CONTACT_COLOR]).with_radii([Radius::new_ui_points(3.0)]))?;
        let vectors: Vec<[f32; 2]> = forces_mn.iter().map(|f| f32p([f[0] * scale_um_per_mn, f[1] * scale_um_per_mn])).collect();
        let labels: Vec<String> = forces_mn.iter().map(|f| format!("{:.3} mN", f[0].hypot(f[1]))).collect();
        self.log(paths::CONTACT_FORCES, &Arrows2D::from_vectors(vectors).with_origins(origins).with_labels(labels).with_colors([FORCE_COLOR]))
    }

    /// Logs the closest-point segment of the wall clearance from `a_um` (device) to `b_um`
    /// (wall) on frames, green when its length is at least `margin_um` and red below, labelled
    /// with the length. The scalar [`paths::CLEARANCE_UM`] is not logged here.
    ///
    /// # Errors
    /// The stream rejects the data.
    pub fn log_clearance_segment(&self, a_um: [f64; 2], b_um: [f64; 2], margin_um: f64) -> Result<(), RecordError> {
        if !self.is_frame() {
            return Ok(());
        }
        let d = (b_um[0] - a_um[0]).hypot(b_um[1] - a_um[1]);
        let color = if d >= margin_um { CLEAR_OK_COLOR } else { CLEAR_BAD_COLOR };
        let label = format!("clearance {d:.2} µm (margin {margin_um} µm)");
        self.log(paths::CLEARANCE, &LineStrips2D::new([[f32p(a_um), f32p(b_um)]]).with_colors([color]).with_radii([Radius::new_ui_points(1.5)]).with_labels([label]))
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
