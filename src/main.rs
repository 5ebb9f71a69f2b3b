//! `microlancet` command line: a thin layer over the library.
//!
//! Exit codes: 0 success; 1 a check failed (verification tolerance, clearance margin);
//! 2 bad input or usage.

mod temporaries;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, Context as _};
use clap::{Parser, Subcommand, ValueEnum};

use microlancet::analysis::{self, AnalyzeOptions};
use microlancet::json_keys;
use microlancet::kinematics::Linkage;
use microlancet::record::{self, RecordTarget, Recorder, RecordingObserver};
use microlancet::scene::Scene;
use microlancet::units;
use microlancet::{clearance, cutting};

#[derive(Parser)]
#[command(name = "microlancet", version, about = "Compliant MEMS micro-lancet for atherectomy: PRBM analysis, Rapier simulation, plaque cutting, wall clearance")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `analyze` output formats.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum Format {
    Table,
    Json,
    Csv,
}

/// Which mechanical model `analyze` and `verify` use.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum Model {
    /// Pseudo-rigid-body model: ideal pivots with torsional springs k.
    Prbm,
    /// Compliant mechanism: the flexures as curved beams (the design's `[flexures]`).
    Cm,
}

/// Output formats of the reports of `verify`, `simulate` and `clearance`.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum ReportFormat {
    Table,
    Json,
}

#[derive(Subcommand)]
enum Command {
    /// Closed-form analysis of a design: topology, neutral pose, quasi-static path, inverse statics.
    #[command(allow_negative_numbers = true)]
    Analyze {
        /// Design file (TOML, µm and deg); default: the seed's Table 1 (scenes/paper-design.toml).
        #[arg(long, value_name = "FILE")]
        design: Option<PathBuf>,
        /// First slider displacement of the path, µm.
        #[arg(long, value_name = "UM", default_value_t = -20.0)]
        du_min: f64,
        /// Last slider displacement of the path, µm.
        #[arg(long, value_name = "UM", default_value_t = 0.0)]
        du_max: f64,
        /// Number of path samples.
        #[arg(long, value_name = "N", default_value_t = 21)]
        steps: usize,
        /// Hinge stiffness, N·m/rad (overrides the design file).
        #[arg(long, value_name = "NM_PER_RAD")]
        k: Option<f64>,
        /// Inverse static analysis pair `F_mN:du_um`, repeatable (default 1.2:-3.71, seed Table 3).
        #[arg(long, value_name = "F_mN:du_um")]
        isa: Vec<String>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Mechanical model: `prbm` (ideal pivots) or `cm` (flexures as curved beams).
        #[arg(long, value_enum, default_value_t = Model::Prbm)]
        model: Model,
        /// Rerun output of the seed's figures (8, 12, 13, 16); none unless asked for.
        #[command(flatten)]
        rec: RecordArgs,
    },
    /// Cutting strokes of a lumen scene in Rapier (default: the bundled scenes/default.toml).
    Simulate {
        /// Scene file (TOML); default: the bundled default scene.
        scene: Option<PathBuf>,
        /// Output format of the summary.
        #[arg(long, value_enum, default_value_t = ReportFormat::Table)]
        format: ReportFormat,
        /// Write the per-step time series as CSV to this file.
        #[arg(long, value_name = "FILE.csv")]
        csv: Option<PathBuf>,
        /// Write the per-step time series as Parquet to this file (the CSV's columns and names).
        #[arg(long, value_name = "FILE.parquet")]
        parquet: Option<PathBuf>,
        /// Element size of the plaque mesh where the device reaches, µm (overrides the scene's
        /// `cutting.mesh_um`: one command per resolution for a convergence study).
        #[arg(long, value_name = "UM")]
        mesh_um: Option<f64>,
        #[command(flatten)]
        rec: RecordArgs,
    },
    /// Minimum distance from the device to the lumen wall over the stroke (closed-form sweep).
    #[command(allow_negative_numbers = true)]
    Clearance {
        /// Scene file (TOML); default: the bundled default scene.
        scene: Option<PathBuf>,
        /// Required margin, µm (overrides the scene's `clearance.min_margin_um`).
        #[arg(long, value_name = "UM")]
        min_margin: Option<f64>,
        /// Also run the dynamic simulation and report its clearance beside the analytic one.
        #[arg(long)]
        dynamic: bool,
        /// Sweep lumen diameter, device offset and stroke amplitude around the scene; write the CSV here.
        #[arg(long, value_name = "FILE.csv")]
        sweep: Option<PathBuf>,
        /// Fabrication-tolerance Monte Carlo: this many devices with hinge width and link lengths drawn within tolerance.
        #[arg(long, value_name = "N")]
        monte_carlo: Option<usize>,
        /// Write the table of `--sweep` (the CSV's columns at full precision) or the draws of
        /// `--monte-carlo` (one row per device) as Parquet to this file.
        #[arg(long, value_name = "FILE.parquet")]
        parquet: Option<PathBuf>,
        /// Seed of the Monte Carlo draw.
        #[arg(long, value_name = "SEED", default_value_t = 1)]
        seed: u64,
        /// Half-width of the uniform link-length tolerance, µm.
        #[arg(long, value_name = "UM", default_value_t = 0.5)]
        length_tol: f64,
        /// Half-width of the uniform hinge-width tolerance, µm.
        #[arg(long, value_name = "UM", default_value_t = 0.2)]
        width_tol: f64,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ReportFormat::Table)]
        format: ReportFormat,
    },
    /// Design study: every case of a study file (scenes/*study*.toml), in parallel, one row per
    /// case to Parquet (and CSV); resumable; `--shard i/n` or a Slurm / Kubernetes array runs a
    /// share; `study merge` joins the shards.
    #[command(args_conflicts_with_subcommands = true)]
    Study {
        #[command(subcommand)]
        merge: Option<StudyCommand>,
        #[command(flatten)]
        run: StudyArgs,
    },
    /// Rapier multibody against the closed form: a slow 20 µm stroke and a force-driven run
    /// (tension, step and stroke time scaled to the design's k).
    Verify {
        /// Design file; default: the seed's Table 1.
        #[arg(long, value_name = "FILE")]
        design: Option<PathBuf>,
        /// Hinge stiffness, N·m/rad (overrides the design file).
        #[arg(long, value_name = "NM_PER_RAD")]
        k: Option<f64>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ReportFormat::Table)]
        format: ReportFormat,
        /// Mechanical model: `prbm` against the closed form, or `cm` against its static solve.
        #[arg(long, value_enum, default_value_t = Model::Prbm)]
        model: Model,
    },
}

/// `study merge`.
#[derive(Subcommand)]
enum StudyCommand {
    /// Join shard tables into one, checking that every case is there exactly once and that all
    /// come from one study.
    Merge {
        /// Merged table (Parquet).
        out: PathBuf,
        /// Shard tables (Parquet) written by `study --shard`.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Also write the merged table as CSV.
        #[arg(long, value_name = "FILE.csv")]
        csv: Option<PathBuf>,
    },
}

/// `study FILE ...`.
#[derive(clap::Args)]
struct StudyArgs {
    /// Study file (TOML).
    file: Option<PathBuf>,
    /// Output table (Parquet); default recordings/<study>.parquet (…-shard-i-of-n.parquet for a shard).
    /// An existing table of the same study is resumed: its cases are skipped.
    #[arg(long, value_name = "FILE.parquet")]
    out: Option<PathBuf>,
    /// Also write the table as CSV.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Run shard i of n (every n-th case from case i); default: from SLURM_ARRAY_TASK_ID /
    /// SLURM_ARRAY_TASK_COUNT or JOB_COMPLETION_INDEX / MICROLANCET_SHARD_COUNT, else all cases.
    #[arg(long, value_name = "i/n")]
    shard: Option<String>,
    /// Worker threads (default: the available cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Run a study whose case count exceeds its bound.
    #[arg(long)]
    allow_large: bool,
    /// With an `[objective]`: record the synthesis (Pareto figure, chosen designs in their
    /// lumens) to this Rerun file.
    #[arg(long, value_name = "PATH.rrd")]
    record: Option<PathBuf>,
}

/// Rerun output options.
#[derive(clap::Args)]
struct RecordArgs {
    /// Write the recording here (simulate's default: the scene's `output.recording`, else
    /// recordings/<scene>.rrd; analyze records only when asked).
    #[arg(long, value_name = "PATH.rrd")]
    record: Option<PathBuf>,
    /// Start a Rerun viewer and stream to it.
    #[arg(long, conflicts_with_all = ["record", "connect", "no_record"])]
    spawn: bool,
    /// Stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL", conflicts_with_all = ["record", "no_record"])]
    connect: Option<String>,
    /// No Rerun output.
    #[arg(long, conflicts_with_all = ["record", "spawn", "connect"])]
    no_record: bool,
}

impl RecordArgs {
    /// The Rerun target these flags ask for; `default` when none is given (`None`: no recording).
    fn target(&self, default: Option<RecordTarget>) -> RecordTarget {
        if self.no_record {
            RecordTarget::None
        } else if self.spawn {
            RecordTarget::Spawn
        } else if let Some(url) = &self.connect {
            RecordTarget::Connect(url.clone())
        } else if let Some(p) = &self.record {
            RecordTarget::File(p.clone())
        } else {
            default.unwrap_or(RecordTarget::None)
        }
    }
}

/// A failed check (exit 1) as opposed to an error (exit 2).
struct CheckFailed;

fn load_linkage(design: Option<&Path>, k_nm_per_rad: Option<f64>) -> anyhow::Result<Linkage> {
    let mut linkage = match design {
        Some(path) => Linkage::from_path(path)?,
        None => Linkage::paper(),
    };
    if let Some(k) = k_nm_per_rad {
        if !(k.is_finite() && k > 0.0) {
            return Err(anyhow!("--k: the hinge stiffness must be a positive number of N·m/rad, got {k}; hint: e.g. --k 5.65e-7"));
        }
        linkage.design.hinges = linkage.design.hinges.clone().with_stiffness(units::nm_per_rad_to_mn_um(k));
    }
    Ok(linkage)
}

fn parse_isa_pair(text: &str) -> anyhow::Result<(f64, f64)> {
    let bad = || anyhow!("--isa {text}: expected F_mN:du_um, e.g. --isa 1.2:-3.71 (force in mN, slider displacement in µm)");
    let (f, du) = text.split_once(':').ok_or_else(bad)?;
    let f: f64 = f.trim().parse().map_err(|_| bad())?;
    let du: f64 = du.trim().parse().map_err(|_| bad())?;
    if !(f.is_finite() && du.is_finite()) || du == 0.0 {
        return Err(anyhow!("--isa {text}: force and displacement must be finite and Δu non-zero (at Δu = 0 every hinge rotation vanishes and k is undetermined)"));
    }
    Ok((f, du))
}

/// Writes all of `text` to stdout at once (nothing half-written on error).
/// Writes a report to stdout, ending it with a newline if it has none (a shell prompt would
/// otherwise follow `simulate`'s table on its last line).
fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).context("writing to stdout")?;
    if !text.is_empty() && !text.ends_with('\n') {
        out.write_all(b"\n").context("writing to stdout")?;
    }
    out.flush().context("writing to stdout")
}

fn run(cli: Cli) -> anyhow::Result<Result<(), CheckFailed>> {
    match cli.command {
        Command::Analyze { design, du_min, du_max, steps, k, isa, format, model, rec } => {
            reject_k_for_cm(model, k)?;
            let linkage = load_linkage(design.as_deref(), k)?;
            if !(du_min.is_finite() && du_max.is_finite()) || du_min > du_max {
                return Err(anyhow!("--du-min {du_min} --du-max {du_max}: need finite values with du-min <= du-max (µm)"));
            }
            if steps < 2 {
                return Err(anyhow!("--steps {steps}: need at least 2 samples"));
            }
            let range = linkage.range;
            let outside = |du: f64| du < range.du_min_um || du > range.du_max_um;
            let hint = format!("this design assembles for Δu ∈ [{:.3}, {:.3}] µm; hint: choose a slider displacement inside it", range.du_min_um, range.du_max_um);
            for (flag, du) in [("--du-min", du_min), ("--du-max", du_max)] {
                if outside(du) {
                    return Err(anyhow!("{flag} {du}: outside the assembling range: {hint}"));
                }
            }
            let isa_pairs: Vec<(f64, f64)> =
                if isa.is_empty() { AnalyzeOptions::default().isa_pairs } else { isa.iter().map(|s| parse_isa_pair(s)).collect::<anyhow::Result<_>>()? };
            if let Some((f, du)) = isa_pairs.iter().find(|(_, du)| outside(*du)) {
                return Err(anyhow!("--isa {f}:{du}: Δu outside the assembling range: {hint}"));
            }
            let opts = AnalyzeOptions { du_min_um: du_min, du_max_um: du_max, steps, isa_pairs };
            if model == Model::Cm {
                if rec.target(None) != RecordTarget::None {
                    return Err(anyhow!("--record, --spawn and --connect record the PRBM's figures: not available with --model cm; hint: drop the flag, or use --model prbm"));
                }
                let report = microlancet::cm::analyze_cm(&linkage, &opts, &microlancet::sim::LancetConfig::default())?;
                emit(&match format {
                    Format::Table => report.table(),
                    Format::Json => json_keys::to_text(&report)?,
                    Format::Csv => report.path_csv(),
                })?;
                return Ok(Ok(()));
            }
            let report = analysis::analyze(&linkage, &opts)?;
            let text = match format {
                Format::Table => report.table(),
                Format::Json => json_keys::to_text(&report)?,
                Format::Csv => report.path_csv(),
            };
            let target = rec.target(None);
            if target != RecordTarget::None {
                let name = design.as_deref().and_then(|p| p.file_stem()).map_or("paper-design".to_string(), |s| s.to_string_lossy().into_owned());
                remove_on_signal(&target);
                let mut recorder = Recorder::open_analysis(&target, &name)?;
                record::record_analysis(&mut recorder, &linkage, &report, &record::AnalysisFigures::default())?;
                recorder.finish()?;
            }
            emit(&text)?;
            Ok(Ok(()))
        }
        Command::Simulate { scene, format, csv, parquet, mesh_um, rec } => simulate(scene.as_deref(), format, SimulateOutputs { csv, parquet }, mesh_um, rec),
        Command::Clearance { scene, min_margin, dynamic, sweep, monte_carlo, parquet, seed, length_tol, width_tol, format } => {
            let mc = monte_carlo.map(|samples| clearance::ToleranceSpec {
                samples,
                seed,
                link_length_tol_um: length_tol,
                hinge_width_tol_um: width_tol,
                ..clearance::ToleranceSpec::default()
            });
            clearance(scene.as_deref(), min_margin, dynamic, ClearanceOutputs { sweep, monte_carlo: mc, parquet }, format)
        }
        Command::Study { merge: Some(StudyCommand::Merge { out, shards, csv }), .. } => study_merge(&out, &shards, csv.as_deref()),
        Command::Study { merge: None, run } => study(run),
        Command::Verify { design, k, format, model } => {
            reject_k_for_cm(model, k)?;
            match model {
                Model::Prbm => verify(design.as_deref(), k, format),
                Model::Cm => verify_cm(design.as_deref(), format),
            }
        }
    }
}

/// A file recording's `<path>.tmp` is removed if a signal ends the run.
fn remove_on_signal(target: &RecordTarget) {
    if let RecordTarget::File(p) = target {
        temporaries::register(&record::tmp_path(p));
    }
}

fn load_scene(path: Option<&Path>) -> anyhow::Result<Scene> {
    Ok(match path {
        Some(p) => Scene::from_path(p)?,
        None => Scene::default_scene(),
    })
}

/// An output written under `<path>.tmp`, renamed into place by [`Staged::commit`] once every
/// output of a run has been written; dropped uncommitted, it removes the temporary file, so a
/// failed run leaves nothing half-written.
struct Staged {
    tmp: PathBuf,
    path: PathBuf,
    committed: bool,
}

impl Staged {
    fn write(path: &Path, text: &str) -> anyhow::Result<Self> {
        Self::write_bytes(path, text.as_bytes())
    }

    fn write_bytes(path: &Path, bytes: &[u8]) -> anyhow::Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create directory", dir.display()))?;
        }
        let tmp = record::tmp_path(path);
        temporaries::register(&tmp);
        std::fs::write(&tmp, bytes).with_context(|| format!("{}: cannot write", tmp.display()))?;
        Ok(Staged { tmp, path: path.to_path_buf(), committed: false })
    }

    fn commit(mut self) -> anyhow::Result<()> {
        std::fs::rename(&self.tmp, &self.path).with_context(|| format!("{}: cannot rename into place", self.path.display()))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// A progress bar on stderr when stderr is a terminal; `None` (nothing drawn, nothing printed)
/// when it is a pipe or a file, so scripts and CI logs stay clean.
fn progress_bar(what: &'static str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal as _;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let style = indicatif::ProgressStyle::with_template("{msg:>12} [{bar:40}] {percent:>3} % ({elapsed} elapsed, about {eta} left)")
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    Some(indicatif::ProgressBar::new(0).with_style(style).with_message(what))
}

/// A progress bar fed by a computation's worker threads.
struct Bar(Option<indicatif::ProgressBar>);

impl microlancet::progress::Progress for Bar {
    fn advance(&self, n: u64, total: u64) {
        if let Some(bar) = &self.0 {
            bar.set_length(total);
            bar.inc(n);
        }
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

/// The simulation's progress callback (fraction done) on a bar, per mille.
fn simulation_progress(bar: &Option<indicatif::ProgressBar>) -> Option<Box<dyn FnMut(f64) + '_>> {
    let bar = bar.as_ref()?;
    bar.set_length(1000);
    Some(Box::new(move |f: f64| bar.set_position((f.clamp(0.0, 1.0) * 1000.0).round() as u64)))
}

/// The files `simulate` may write beside its summary and recording.
struct SimulateOutputs {
    /// `--csv FILE`.
    csv: Option<PathBuf>,
    /// `--parquet FILE`.
    parquet: Option<PathBuf>,
}

fn simulate(scene_path: Option<&Path>, format: ReportFormat, outputs: SimulateOutputs, mesh_um: Option<f64>, rec_args: RecordArgs) -> anyhow::Result<Result<(), CheckFailed>> {
    let mut scene = load_scene(scene_path)?;
    if let Some(h) = mesh_um {
        scene.cutting = scene.cutting.with_mesh_um(h).map_err(|why| anyhow!("--mesh-um {h}: {why}"))?;
        if h > scene.wall.media_thickness_um {
            return Err(anyhow!(
                "--mesh-um {h}: coarser than the wall layer is thick ({} µm, wall.media_thickness_um); hint: give --mesh-um ≤ {}",
                scene.wall.media_thickness_um,
                scene.wall.media_thickness_um
            ));
        }
    }
    let target = rec_args.target(Some(scene.outputs.recording.clone().map_or_else(|| RecordTarget::default_file(&scene.name), RecordTarget::File)));
    // 100 frames of geometry per 2000-step stroke; every step of the time series is kept.
    // Registered before the file exists, so that a signal during the opening finds it.
    remove_on_signal(&target);
    let mut rec = Recorder::open(&target, &scene.name)?.with_every_n_steps(20);
    let mut samples = Vec::new();
    let bar = progress_bar("simulate");
    let mut summary = {
        let mut observer = RecordingObserver::new(&mut rec, simulation_progress(&bar));
        cutting::simulate(&scene, &mut observer, &mut samples).with_context(|| scene.source.display().to_string())?
    };
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    summary.recording = match &target {
        RecordTarget::None => None,
        RecordTarget::File(p) => Some(p.display().to_string()),
        RecordTarget::Spawn => Some("spawned Rerun viewer".into()),
        RecordTarget::Connect(url) => Some(url.clone()),
    };
    // Stage every file, then finish the recording, then rename: an error anywhere leaves none.
    let mut staged = Vec::new();
    if let Some(path) = outputs.csv.or_else(|| scene.outputs.csv.clone()) {
        staged.push(Staged::write(&path, &cutting::samples_csv(&samples))?);
    }
    if let Some(path) = &outputs.parquet {
        let bytes = microlancet::columns::write_parquet(&cutting::samples_columns(&samples)).with_context(|| path.display().to_string())?;
        staged.push(Staged::write_bytes(path, &bytes)?);
    }
    let json = json_keys::simulate_json(&summary, &scene)?;
    if let Some(path) = &scene.outputs.summary {
        staged.push(Staged::write(path, &json)?);
    }
    rec.finish()?;
    for s in staged {
        s.commit()?;
    }
    emit(&match format {
        ReportFormat::Json => json,
        ReportFormat::Table => summary.table() + &microlancet::scene::RunPulsation::of(scene.pulsation.as_ref(), scene.stroke.strokes, scene.stroke.frequency_hz).table(),
    })?;
    if summary.checks.passed() {
        Ok(Ok(()))
    } else {
        eprintln!("check failed: {}", failed_checks(&summary));
        Ok(Err(CheckFailed))
    }
}

/// The failed checks of a simulation, for the one-line message: the contacts with bare wall that
/// failed name their part and place.
fn failed_checks(summary: &cutting::SimulationSummary) -> String {
    let c = &summary.checks;
    let contacts = &summary.wall_contacts;
    let mut out: Vec<String> = cutting::wall_contacts::wall_contact_failures(contacts, summary.wall_strength_kpa, summary.wall_injury_stretch);
    // A bare-wall contact's clause already says what the shared pressure and cut checks failed on.
    let pressure_named = contacts.iter().any(|w| w.peak_pressure_kpa > summary.wall_strength_kpa);
    let cut_named = contacts.iter().any(|w| w.entered_media);
    if !c.clearance_passed {
        out.push("the device came closer to the healthy wall than the required clearance".into());
    }
    if !c.wall_pressure_passed && !pressure_named {
        out.push("the pressure on the healthy wall under a deposit exceeded its strength".into());
    }
    if !c.wall_not_cut && !cut_named {
        out.push("a cut reached the healthy wall layer under a deposit".into());
    }
    if !c.equilibrium_passed {
        out.push("a stroke's RMS equilibrium residual exceeded its tolerance (the run did not follow the quasi-static statics; see the per-stroke table)".into());
    }
    if !c.energy_audit_passed {
        out.push("a stroke's energy ledgers did not close (the tissue's beyond 2 % of the cut's dissipation, or the device's beyond 5 % of the gross energy flow; see `energy_audit` in the JSON)".into());
    }
    out.join("; ")
}

/// What `clearance` computes and writes beyond the analytic sweep.
struct ClearanceOutputs {
    /// `--sweep FILE.csv`.
    sweep: Option<PathBuf>,
    /// `--monte-carlo N` and its tolerances.
    monte_carlo: Option<clearance::ToleranceSpec>,
    /// `--parquet FILE`: the sweep's table or the draws.
    parquet: Option<PathBuf>,
}

fn clearance(scene_path: Option<&Path>, min_margin: Option<f64>, dynamic: bool, outputs: ClearanceOutputs, format: ReportFormat) -> anyhow::Result<Result<(), CheckFailed>> {
    let ClearanceOutputs { sweep, monte_carlo, parquet } = outputs;
    if let Some(path) = &parquet {
        match (&sweep, &monte_carlo) {
            (None, None) => return Err(anyhow!("--parquet {}: there is no table to write; hint: add --sweep FILE.csv or --monte-carlo N", path.display())),
            (Some(_), Some(_)) => {
                return Err(anyhow!("--parquet {}: both --sweep and --monte-carlo make a table; hint: run once with each to get both as Parquet", path.display()));
            }
            _ => {}
        }
    }
    let mut scene = load_scene(scene_path)?;
    if let Some(m) = min_margin {
        if !(m.is_finite() && m >= 0.0) {
            return Err(anyhow!("--min-margin {m}: give the required distance to the wall as a finite number of µm, zero or more"));
        }
    }
    let required = min_margin.unwrap_or(scene.clearance.min_margin_um);
    scene.clearance.min_margin_um = required;
    let analytic = clearance::analytic_sweep(&scene, &scene.device.linkage, scene.clearance.samples)?.with_required_margin(required);
    let dynamic_report = if dynamic {
        let mut samples = Vec::new();
        Some(cutting::simulate(&scene, &mut cutting::NoObserver, &mut samples).with_context(|| scene.source.display().to_string())?.clearance.with_required_margin(required))
    } else {
        None
    };
    let sweep_report = match &sweep {
        Some(_) => Some(clearance::sweep_with_progress(&scene, &clearance::SweepSpec::around(&scene), &Bar(progress_bar("sweep")))?),
        None => None,
    };
    let tolerance = match &monte_carlo {
        Some(spec) => Some(clearance::monte_carlo_with_progress(&scene, spec, &Bar(progress_bar("Monte Carlo")))?),
        None => None,
    };
    let passed = analytic.passed && dynamic_report.as_ref().is_none_or(|d| d.passed);
    let json = clearance::report_json(&analytic, dynamic_report.as_ref(), sweep_report.as_ref(), tolerance.as_ref(), scene.device.model.name())?;
    let mut table = clearance::side_by_side(&analytic, dynamic_report.as_ref());
    if dynamic_report.is_some() {
        table.push_str(&format!("(analytic: the PRBM closed form; dynamic: the {} model in Rapier)\n", scene.device.model.name()));
        if let Some(p) = &scene.pulsation {
            // The dynamic run holds its walls at its start phase; the analytic sweep is the worst phase's.
            table.push_str(&format!(
                "(dynamic: the walls held at the run's start phase {:.3}, Ø {:.2} µm; analytic: at {})\n",
                p.start_phase,
                scene.lumen.nominal_diameter_um(),
                p.worst_phase().name()
            ));
        }
    }
    if let Some(r) = &sweep_report {
        table.push_str(&format!("\n{}", r.table()));
    }
    if let Some(t) = &tolerance {
        table.push_str(&format!("\n{}", t.table()));
    }
    let text = match format {
        ReportFormat::Json => json_keys::to_text(&json)?,
        ReportFormat::Table => table,
    };
    // Stage every file, then rename: an error anywhere leaves none of them.
    let mut staged = Vec::new();
    if let (Some(path), Some(r)) = (&sweep, &sweep_report) {
        staged.push(Staged::write(path, &r.to_csv())?);
    }
    if let Some(path) = &parquet {
        let columns = match (&sweep_report, &tolerance) {
            (Some(r), _) => r.columns(),
            (None, Some(t)) => t.draw_columns(),
            (None, None) => Vec::new(),
        };
        let bytes = microlancet::columns::write_parquet(&columns).with_context(|| path.display().to_string())?;
        staged.push(Staged::write_bytes(path, &bytes)?);
    }
    for s in staged {
        s.commit()?;
    }
    emit(&text)?;
    if !passed {
        let v = analytic.violation.clone().or_else(|| dynamic_report.and_then(|d| d.violation)).unwrap_or_default();
        eprintln!("clearance violation: {v}");
    }
    Ok(if passed { Ok(()) } else { Err(CheckFailed) })
}

fn verify(design: Option<&Path>, k: Option<f64>, format: ReportFormat) -> anyhow::Result<Result<(), CheckFailed>> {
    let linkage = load_linkage(design, k)?;
    let report = microlancet::sim::verify(&linkage, &microlancet::sim::VerifyConfig::scaled_to(&linkage))?;
    let text = match format {
        ReportFormat::Json => json_keys::to_text(&report)?,
        ReportFormat::Table => report.table(),
    };
    emit(&text)?;
    if !report.passed {
        eprintln!("verification failed: {}", report.failed_checks().join("; "));
    }
    Ok(if report.passed { Ok(()) } else { Err(CheckFailed) })
}

/// `--k` sets the PRBM's pivot stiffness; the CM's follows from the beam geometry (eq. 1).
fn reject_k_for_cm(model: Model, k: Option<f64>) -> anyhow::Result<()> {
    if model == Model::Cm && k.is_some() {
        return Err(anyhow!(
            "--k with --model cm: the compliant mechanism's stiffness follows from its beams (eq. 1, k = E I / L); hint: edit the design's [flexures] table instead"
        ));
    }
    Ok(())
}

/// The CM's verification, scaled to the design's beams as the PRBM's is.
fn verify_cm(design: Option<&Path>, format: ReportFormat) -> anyhow::Result<Result<(), CheckFailed>> {
    let linkage = load_linkage(design, None)?;
    let flexures = &linkage.design.flexures;
    let cfg = microlancet::cm::CmVerifyConfig::scaled_to(flexures);
    let report = microlancet::cm::verify_cm(&linkage, flexures, &cfg)?;
    let text = match format {
        ReportFormat::Json => json_keys::to_text(&report)?,
        ReportFormat::Table => report.table(),
    };
    emit(&text)?;
    if !report.passed {
        eprintln!("verification failed: {}", report.failed_checks().join("; "));
    }
    Ok(if report.passed { Ok(()) } else { Err(CheckFailed) })
}

/// What `study FILE` runs: the checked study, its shard, output table and worker threads.
struct StudyPlan {
    spec: microlancet::study::Study,
    shard: microlancet::study::Shard,
    out: PathBuf,
    threads: usize,
}

/// Reads and checks the study and the flags, before any case runs.
fn study_plan(args: &StudyArgs) -> anyhow::Result<StudyPlan> {
    use microlancet::study::{Shard, Study};
    let file = args.file.as_ref().ok_or_else(|| anyhow!("study: give a study file, e.g. `microlancet study scenes/lumen-study.toml`, or `study merge OUT SHARD...`"))?;
    let spec = Study::from_path(file)?;
    spec.check_size(args.allow_large)?;
    let shard = match &args.shard {
        Some(text) => Shard::parse(text)?,
        None => Shard::from_env(&|k| std::env::var(k).ok())?.unwrap_or(Shard::ALL),
    };
    if args.record.is_some() && (spec.objective.is_none() || shard != Shard::ALL) {
        return Err(anyhow!(
            "--record: the synthesis needs the study's [objective] and every case (no shard); hint: after `study merge`, run `microlancet study FILE --out MERGED.parquet --record FILE.rrd`: every case is done, so it only synthesises"
        ));
    }
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = if shard == Shard::ALL { spec.name.clone() } else { format!("{}-shard-{}-of-{}", spec.name, shard.index, shard.count) };
        PathBuf::from("recordings").join(format!("{stem}.parquet"))
    });
    let threads = match args.threads {
        Some(0) => return Err(anyhow!("--threads 0: give at least 1 worker thread")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    Ok(StudyPlan { spec, shard, out, threads })
}

/// `microlancet study FILE`: the shard's remaining cases, checkpointed into the output table,
/// then the synthesis when the study has an objective and this run holds every case.
fn study(args: StudyArgs) -> anyhow::Result<Result<(), CheckFailed>> {
    use microlancet::study::{self, resume, Shard};
    let StudyPlan { spec, shard, out, threads } = study_plan(&args)?;
    let existing = resume::existing_rows(&spec, &out)?;
    let mine = shard.cases(spec.case_count());
    let todo = resume::remaining(&mine, existing.as_ref());
    let base = existing.unwrap_or_else(|| study::rows_to_columns(&spec, &[]));
    let table_of = |rows: &[study::Row]| base.concat(&study::rows_to_columns(&spec, rows)).map(|t| t.sorted_by_case());
    let started = std::time::Instant::now();
    let options = study::RunOptions::new(&spec, threads);
    let rows = {
        let bar = Bar(progress_bar("study"));
        let mut checkpoint = |rows: &[study::Row]| table_of(rows).and_then(|t| resume::save(&t, &out, args.csv.as_deref()));
        study::run_cases(&spec, &todo, &options, &bar, &mut checkpoint)?
    };
    let elapsed_s = started.elapsed().as_secs_f64();
    let table = table_of(&rows)?;
    resume::save(&table, &out, args.csv.as_deref())?;
    let written = format!("{}{}", out.display(), args.csv.as_ref().map_or(String::new(), |c| format!(" and {}", c.display())));
    let mut text = format!(
        "study {}: shard {}/{} holds {} of {} cases; ran {} ({} already in the table), {} with an error; {elapsed_s:.2} s on {threads} threads ({:.1} cases/s)\nwrote {written}\n",
        spec.name,
        shard.index,
        shard.count,
        mine.len(),
        spec.case_count(),
        todo.len(),
        mine.len() - todo.len(),
        rows.iter().filter(|r| r.error.is_some()).count(),
        if elapsed_s > 0.0 { todo.len() as f64 / elapsed_s } else { 0.0 },
    );
    if let Some((case, e)) = rows.iter().find_map(|r| r.error.as_ref().map(|e| (r.case, e))) {
        text.push_str(&format!("first error: case {case}: {e}\n"));
    }
    if let (Some(objective), true) = (&spec.objective, shard == Shard::ALL) {
        text.push('\n');
        text.push_str(&study::report(&spec, &table, objective));
        if let Some(path) = &args.record {
            let mut scratch = options.scratch.clone().into_os_string();
            scratch.push("-record");
            study::recording::record_synthesis(&RecordTarget::File(path.clone()), &spec, &table, objective, Path::new(&scratch))?;
            text.push_str(&format!("recorded the synthesis to {}\n", path.display()));
        }
    }
    emit(&text)?;
    Ok(Ok(()))
}

/// `microlancet study merge OUT SHARD...`.
fn study_merge(out: &Path, shards: &[PathBuf], csv: Option<&Path>) -> anyhow::Result<Result<(), CheckFailed>> {
    use microlancet::study::{self, resume};
    let tables = shards.iter().map(|p| study::read_parquet_table(p).map(|t| (p.clone(), t))).collect::<Result<Vec<_>, _>>()?;
    let merged = study::merge_tables(&tables)?;
    resume::save(&merged, out, csv)?;
    emit(&format!("merged {} shards: {} cases of study {}; wrote {}\n", shards.len(), merged.len(), merged.study_hash().unwrap_or_default(), out.display()))?;
    Ok(Ok(()))
}

/// The error and its causes on one line, skipping a cause its parent already quotes.
fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string().replace('\n', " ");
        if !out.contains(&text) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&text);
        }
    }
    out
}

fn main() -> ExitCode {
    temporaries::remove_on_interrupt();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) =>
        {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // Usage errors on one line too, with the way to more help.
            let first = e.to_string().lines().next().unwrap_or("invalid arguments").trim_start_matches("error: ").to_string();
            let values = e.to_string().lines().find(|l| l.trim_start().starts_with("[possible values")).map(|l| format!(" {}", l.trim())).unwrap_or_default();
            eprintln!("error: {first}{values}; hint: see `microlancet --help`");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(CheckFailed)) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}
