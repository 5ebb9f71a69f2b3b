//! `microlancet` command line: a thin layer over the library.
//!
//! Exit codes: 0 success; 1 a check failed (verification tolerance, clearance margin);
//! 2 bad input or usage.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, Context as _};
use clap::{Parser, Subcommand, ValueEnum};

use microlancet::analysis::{self, AnalyzeOptions};
use microlancet::kinematics::Linkage;
use microlancet::units;

#[derive(Parser)]
#[command(name = "microlancet", version, about = "Compliant MEMS micro-lancet for atherectomy: PRBM analysis, Rapier simulation, plaque cutting, wall clearance")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum Format {
    Table,
    Json,
    Csv,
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
    },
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
fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).context("writing to stdout")?;
    out.flush().context("writing to stdout")
}

fn run(cli: Cli) -> anyhow::Result<Result<(), CheckFailed>> {
    match cli.command {
        Command::Analyze { design, du_min, du_max, steps, k, isa, format } => {
            let linkage = load_linkage(design.as_deref(), k)?;
            if !(du_min.is_finite() && du_max.is_finite()) || du_min > du_max {
                return Err(anyhow!("--du-min {du_min} --du-max {du_max}: need finite values with du-min <= du-max (µm)"));
            }
            if steps < 2 {
                return Err(anyhow!("--steps {steps}: need at least 2 samples"));
            }
            let isa_pairs = if isa.is_empty() { AnalyzeOptions::default().isa_pairs } else { isa.iter().map(|s| parse_isa_pair(s)).collect::<anyhow::Result<_>>()? };
            let opts = AnalyzeOptions { du_min_um: du_min, du_max_um: du_max, steps, isa_pairs };
            let report = analysis::analyze(&linkage, &opts)?;
            let text = match format {
                Format::Table => report.table(),
                Format::Json => serde_json::to_string_pretty(&report)? + "\n",
                Format::Csv => report.path_csv(),
            };
            emit(&text)?;
            Ok(Ok(()))
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(CheckFailed)) => ExitCode::from(1),
        Err(e) => {
            let msg = format!("{e:#}").replace('\n', " ");
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}
