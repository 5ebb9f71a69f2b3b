//! Synthesis across vessels: per lumen diameter, the design variant with the largest objective
//! (e.g. the cutting force margin) whose clearance to the healthy wall stays above the required
//! margin — the 5th percentile over the tolerance draws when the study draws them, else the
//! nominal device's. And the Pareto front of mechanical advantage (the smallest ρ_k over the
//! stroke) against that clearance: the cases no other case beats on both.

use std::fmt::Write as _;

use super::file::{Objective, Output, Parameter, Study};
use super::output::Table;
use crate::columns::Values;

/// The chosen variant for one lumen diameter.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesisRow {
    /// Lumen diameter, µm (`None` when the study does not cross it).
    pub lumen_diameter_um: Option<f64>,
    /// Chosen case (`None`: no case meets the clearance).
    pub case: Option<u64>,
    /// The chosen case's parameter values, `name=value, ...`.
    pub variant: String,
    /// Its objective value.
    pub objective: Option<f64>,
    /// Its clearance, µm.
    pub clearance_um: Option<f64>,
    /// Cases of this diameter that ran without error.
    pub evaluated: usize,
    /// Of those, the ones whose clearance meets the requirement.
    pub feasible: usize,
}

/// One case on the Pareto front.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParetoPoint {
    /// Case.
    pub case: u64,
    /// Smallest ρ_k over the stroke, dimensionless.
    pub rho_k_min: f64,
    /// Clearance, µm.
    pub clearance_um: f64,
}

fn f64_column<'a>(t: &'a Table, name: &str) -> Option<&'a [Option<f64>]> {
    match t.column(name) {
        Some(Values::F64(v)) => Some(v),
        _ => None,
    }
}

/// The clearance column synthesis uses: the tolerance draws' 5th percentile if collected.
fn clearance_column(t: &Table) -> Option<&[Option<f64>]> {
    f64_column(t, Output::ToleranceClearanceP5Um.name()).or_else(|| f64_column(t, Output::MinClearanceUm.name()))
}

fn ok_rows(t: &Table) -> Vec<bool> {
    match t.column("ok") {
        Some(Values::Bool(v)) => v.clone(),
        _ => vec![false; t.len()],
    }
}

/// `name=value` of every crossed parameter of row `r`.
fn variant(study: &Study, t: &Table, r: usize) -> String {
    let cell = |p: Parameter| match t.column(p.name()) {
        Some(Values::F64(v)) => v[r].map(|x| format!("{x}")).unwrap_or_default(),
        Some(Values::Text(v)) => v[r].clone().unwrap_or_default(),
        _ => String::new(),
    };
    study.parameters.iter().map(|(p, _)| format!("{}={}", p.name(), cell(*p))).collect::<Vec<_>>().join(", ")
}

/// Per lumen diameter (ascending), the case with the largest objective whose clearance is at
/// least the required one.
pub fn synthesis(study: &Study, t: &Table, objective: &Objective) -> Vec<SynthesisRow> {
    let (Some(clear), Some(obj)) = (clearance_column(t), f64_column(t, objective.maximize.name())) else { return Vec::new() };
    let ok = ok_rows(t);
    let cases = t.cases();
    let diameters: Vec<Option<f64>> = f64_column(t, Parameter::LumenDiameterUm.name()).map_or(vec![None; t.len()], <[_]>::to_vec);
    let mut groups: Vec<Option<f64>> = diameters.clone();
    groups.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    groups.dedup();
    groups
        .into_iter()
        .map(|d| {
            let rows: Vec<usize> = (0..t.len()).filter(|&r| ok[r] && diameters[r] == d).collect();
            let feasible: Vec<usize> = rows.iter().copied().filter(|&r| clear[r].is_some_and(|c| c >= objective.required_clearance_um) && obj[r].is_some()).collect();
            // Ties go to the lower case index, so the choice does not depend on row order.
            let best = feasible.iter().copied().max_by(|&a, &b| obj[a].partial_cmp(&obj[b]).unwrap_or(std::cmp::Ordering::Equal).then(cases[b].cmp(&cases[a])));
            SynthesisRow {
                lumen_diameter_um: d,
                case: best.map(|r| cases[r]),
                variant: best.map(|r| variant(study, t, r)).unwrap_or_else(|| "none meets the clearance".into()),
                objective: best.and_then(|r| obj[r]),
                clearance_um: best.and_then(|r| clear[r]),
                evaluated: rows.len(),
                feasible: feasible.len(),
            }
        })
        .collect()
}

/// The cases not dominated in (ρ_k_min, clearance), both to be large, by ascending ρ_k_min.
pub fn pareto_front(t: &Table) -> Vec<ParetoPoint> {
    let (Some(rho), Some(clear)) = (f64_column(t, Output::RhoKMin.name()), clearance_column(t)) else { return Vec::new() };
    let ok = ok_rows(t);
    let cases = t.cases();
    let mut points: Vec<ParetoPoint> = (0..t.len()).filter(|&r| ok[r]).filter_map(|r| Some(ParetoPoint { case: cases[r], rho_k_min: rho[r]?, clearance_um: clear[r]? })).collect();
    // Sweep by descending ρ (then descending clearance): a point is on the front when its
    // clearance beats every point of larger or equal ρ seen before it.
    points.sort_by(|a, b| b.rho_k_min.total_cmp(&a.rho_k_min).then(b.clearance_um.total_cmp(&a.clearance_um)).then(a.case.cmp(&b.case)));
    let mut front = Vec::new();
    let mut best_clearance = f64::NEG_INFINITY;
    for p in points {
        if p.clearance_um > best_clearance {
            best_clearance = p.clearance_um;
            front.push(p);
        }
    }
    front.reverse();
    front
}

/// The synthesis and the Pareto front as text tables.
pub fn report(study: &Study, t: &Table, objective: &Objective) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "synthesis: per lumen diameter, the largest {} with clearance >= {} µm", objective.maximize.name(), objective.required_clearance_um);
    let _ = writeln!(out, "{:>16} {:>7} {:>9} {:>14} {:>14}  variant", "lumen_diameter_um", "case", "feasible", objective.maximize.name(), "clearance_um");
    for s in synthesis(study, t, objective) {
        let num = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
        let _ = writeln!(
            out,
            "{:>16} {:>7} {:>4}/{:<4} {:>14} {:>14}  {}",
            num(s.lumen_diameter_um),
            s.case.map_or("-".into(), |c| c.to_string()),
            s.feasible,
            s.evaluated,
            num(s.objective),
            num(s.clearance_um),
            s.variant
        );
    }
    let front = pareto_front(t);
    let _ = writeln!(out, "\nPareto front of mechanical advantage (rho_k_min) against clearance: {} cases", front.len());
    let _ = writeln!(out, "{:>7} {:>12} {:>14}", "case", "rho_k_min", "clearance_um");
    for p in front {
        let _ = writeln!(out, "{:>7} {:>12.5} {:>14.3}", p.case, p.rho_k_min, p.clearance_um);
    }
    out
}
