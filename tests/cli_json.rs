//! Every command's JSON follows one convention, recursively through nested objects and arrays: a
//! numeric key carries its unit spelt as in the files (`_mN`, `_nJ`, `_MPa`, `_kPa`, `_Hz`, …,
//! never the lower-case `_mn`) or is a count or a dimensionless ratio of the list below (a
//! statistic `min`/`p50`/… takes its parent's unit); no value is `null`, `NaN` or infinite (an
//! undefined value is an absent key, and the objects of one array carry the same keys, so that a
//! NaN, which serialises to a dropped `null`, cannot vanish unseen). `study` writes no JSON: its
//! table's columns follow the same rule.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use crate::scene_support::{edit_scene, shortened};

fn output_of(args: &[&str]) -> Vec<u8> {
    let out = Command::new(env!("CARGO_BIN_EXE_microlancet")).args(args).output().expect("runs");
    assert!(out.status.code().is_some_and(|c| c <= 1), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out.stdout
}

fn json_of(args: &[&str]) -> Value {
    // serde_json refuses the `NaN` and `inf` tokens a hand-written report could print.
    serde_json::from_slice(&output_of(args)).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

/// Unit suffixes of the JSON keys, as the files and columns spell them.
const UNITS: &[&str] = &[
    "_um",
    "_um2",
    "_um3",
    "_mN",
    "_nJ",
    "_MPa",
    "_kPa",
    "_GPa",
    "_Hz",
    "_N_per_m",
    "_Nm_per_rad",
    "_J_per_m2",
    "_MB",
    "_s",
    "_us",
    "_ms",
    "_deg",
    "_rad",
    "_rad2",
    "_per_s",
    "_mm3_per_min",
    "_mg",
    "_mmHg",
    "_bpm",
];

/// Lower-case spellings the convention replaces.
const LOWER_CASE_UNITS: &[&str] = &["_mn", "_nj", "_mpa", "_kpa", "_gpa", "_hz", "_n_per_m", "_nm_per_rad", "_j_per_m2", "_mb"];

/// Numeric keys without a unit: counts, indices, seeds and dimensionless ratios.
const UNITLESS: &[&str] = &[
    // counts and indices
    "adjacency",
    "incidence",
    "hinges",
    "independent_loops",
    "links",
    "mobility",
    "pairs",
    "intervals",
    "segments",
    "samples",
    "clearance_samples",
    "seed",
    "assembled",
    "failed_to_assemble",
    "columns",
    "rows",
    "count",
    "count_over_10um",
    "deposit",
    "mesh_elements",
    "mesh_nodes",
    "nodes",
    "triangles",
    "steps",
    "stroke",
    "strokes",
    "substeps",
    "pgs_iterations",
    "load_steps",
    "newton_iterations",
    "active_set_rounds",
    "factorisations",
    "factor_nonzeros",
    "relax_steps",
    "case",
    "cases_total",
    "study_hash",
    "case_seed",
    // ratios, relative errors, fractions, stretch and Mach numbers
    "rho",
    "rho_k",
    "rho_k_min",
    "rho_energy",
    "margin",
    "margin_full_stroke",
    "force_margin",
    "force_margin_full_stroke",
    "mass_scale",
    "mean_mass_scale",
    "max_mach",
    "max_stretch",
    "wall_injury_stretch",
    "stress_concentration",
    "pass_fraction",
    "residual_rel",
    "device_residual_rel",
    "device_residual_gross_rel",
    "tissue_residual_rel",
    "gross_residual_rel",
    "energy_audit_residual_rel",
    "equilibrium_residual_rel",
    "equilibrium_residual_max_rel",
    "force_rel",
    "force_error_rel",
    "max_force_error_rel",
    "max_inertial_bias_rel",
    "strain_error",
    "max_strain_error",
    "linear_speed_cap_fraction",
    "angular_speed_cap_fraction",
    // the lumen through the cardiac cycle: phases are fractions of the R–R interval
    "poisson_ratio",
    "cardiac_phase",
    "start_phase",
    "cycle_fraction_per_stroke",
];

/// Statistics of a quantity, under the key that carries its unit.
const STATISTICS: &[&str] = &["min", "max", "mean", "p5", "p50", "p95"];

/// Keys that may be absent from some objects of an array (documented as undefined there).
const SOMETIMES_ABSENT: &[&str] = &["rho_energy"]; // ρ at Δu = 0

fn is_number(v: &Value) -> bool {
    match v {
        Value::Number(_) => true,
        Value::Array(a) => !a.is_empty() && a.iter().all(is_number),
        _ => false,
    }
}

fn has_unit(key: &str) -> bool {
    UNITS.iter().any(|u| key.ends_with(u))
}

/// Every defect of the convention under `v`, with its path.
fn defects(v: &Value, path: &str, parent_has_unit: bool, out: &mut Vec<String>) {
    match v {
        Value::Null => out.push(format!("{path}: null")),
        Value::Number(n) if !n.as_f64().is_some_and(f64::is_finite) => out.push(format!("{path}: {n}")),
        Value::String(s) if ["nan", "inf", "-inf", "infinity"].contains(&s.to_lowercase().as_str()) => out.push(format!("{path}: \"{s}\"")),
        Value::Object(m) => {
            for (k, x) in m {
                let p = format!("{path}.{k}");
                if LOWER_CASE_UNITS.iter().any(|u| k.ends_with(u)) {
                    out.push(format!("{p}: lower-case unit"));
                }
                let named = has_unit(k) || UNITLESS.contains(&k.as_str()) || (parent_has_unit && STATISTICS.contains(&k.as_str()));
                if is_number(x) && !named {
                    out.push(format!("{p}: a number without a unit"));
                }
                defects(x, &p, has_unit(k), out);
            }
        }
        Value::Array(a) => {
            let keys = |o: &serde_json::Map<String, Value>| o.keys().filter(|k| !SOMETIMES_ABSENT.contains(&k.as_str())).cloned().collect::<Vec<_>>();
            let objects: Vec<_> = a.iter().filter_map(Value::as_object).collect();
            if let Some(first) = objects.first() {
                for (i, o) in objects.iter().enumerate() {
                    if keys(o) != keys(first) {
                        out.push(format!("{path}[{i}]: keys {:?} against {:?} in [0]", keys(o), keys(first)));
                    }
                }
            }
            for (i, x) in a.iter().enumerate() {
                defects(x, &format!("{path}[{i}]"), parent_has_unit, out);
            }
        }
        _ => {}
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microlancet-json-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// One default stroke of 400 steps on a 4 µm plaque mesh (about 1 s) with the lancet `model`,
/// written to `dir`.
fn cheap_default(dir: &Path, model: &str) -> PathBuf {
    let mut edits = shortened(1, 400);
    edits.push(("mesh_um =", "mesh_um = 4.0".into()));
    edits.push(("[device]", format!("[device]\nmodel = \"{model}\"")));
    let path = dir.join(format!("default-{model}.toml"));
    std::fs::write(&path, edit_scene(microlancet::scene::DEFAULT_SCENE_TOML, &edits)).expect("writes");
    path
}

#[test]
fn every_commands_json_carries_units_and_no_null_or_non_finite_value() {
    let dir = scratch("all");
    let (prbm, cm) = (cheap_default(&dir, "prbm"), cheap_default(&dir, "cm"));
    let (scene, cm) = (prbm.to_str().expect("utf-8"), cm.to_str().expect("utf-8"));
    let runs: [&[&str]; 9] = [
        &["analyze", "--format", "json", "--steps", "5"],
        &["analyze", "--model", "cm", "--format", "json", "--steps", "3"],
        &["clearance", "--format", "json"],
        &["clearance", "--monte-carlo", "8", "--seed", "3", "--format", "json"],
        &["clearance", scene, "--dynamic", "--format", "json"],
        &["verify", "--format", "json"],
        &["verify", "--model", "cm", "--format", "json"],
        &["simulate", scene, "--no-record", "--format", "json"],
        &["simulate", cm, "--no-record", "--format", "json"],
    ];
    for args in runs {
        let v = json_of(args);
        let mut found = Vec::new();
        defects(&v, "", false, &mut found);
        assert!(found.is_empty(), "{args:?}: {found:#?}");
        // The convention is applied, not avoided: quantities are there, spelt with their units.
        let text = v.to_string();
        assert!(text.contains("_mN\"") || text.contains("_um\""), "{args:?}: no unit keys at all");
    }
}

#[test]
fn the_study_tables_columns_follow_the_same_rule() {
    let dir = scratch("study");
    let study = dir.join("s.toml");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join("default.toml");
    std::fs::write(
        &study,
        format!("[study]\nname = \"t\"\nscene = {:?}\nseed = 3\nclearance_samples = 51\n[parameters]\namplitude_um = [10.0, 15.0]\n", scene.to_str().expect("utf-8")),
    )
    .expect("writes");
    let csv = dir.join("s.csv");
    output_of(&["study", study.to_str().expect("utf-8"), "--out", dir.join("s.parquet").to_str().expect("utf-8"), "--csv", csv.to_str().expect("utf-8")]);
    let text = std::fs::read_to_string(&csv).expect("the table");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    for (i, column) in header.iter().enumerate() {
        let numeric = rows.iter().all(|r| r[i].parse::<f64>().is_ok());
        assert!(!LOWER_CASE_UNITS.iter().any(|u| column.ends_with(u)), "{column}");
        assert!(!numeric || has_unit(column) || UNITLESS.contains(column), "column `{column}`: a number without a unit");
        assert!(rows.iter().all(|r| !["NaN", "inf", "-inf", "null"].contains(&r[i])), "column `{column}`: {rows:?}");
    }
}
