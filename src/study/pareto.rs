//! Synthesis across vessels: per lumen diameter, the design variant (the values of every crossed
//! parameter that is not a scenario — scale, tip offset, hinge width, placement, drive) with the
//! largest objective (e.g. the cutting force margin) whose clearance to the healthy wall stays
//! above the required margin — the 5th percentile over the tolerance draws when the study draws
//! them, else the nominal device's — in every scenario of that vessel (plaque material and
//! thickness): a variant is judged by its worst scenario, and one that fails in any scenario is
//! out. And the Pareto front of mechanical advantage (the smallest ρ_k over the stroke) against
//! that clearance, both in each variant's worst case over every vessel and scenario: the
//! variants no other variant beats on both.

use std::fmt::Write as _;

use super::file::{Objective, Output, Parameter, Study};
use super::output::Table;
use crate::columns::Values;

/// The chosen variant for one lumen diameter.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesisRow {
    /// Lumen diameter, µm (`None` when the study does not cross it).
    pub lumen_diameter_um: Option<f64>,
    /// The chosen variant's case with the smallest objective, its binding scenario (`None`: no
    /// variant meets the clearance in every scenario).
    pub case: Option<u64>,
    /// The chosen variant's design parameters, `name=value, ...`.
    pub variant: String,
    /// Its objective in its worst scenario.
    pub objective: Option<f64>,
    /// Its clearance in its worst scenario, µm.
    pub clearance_um: Option<f64>,
    /// Variants of this diameter.
    pub variants: usize,
    /// Of those, the ones that ran and meet the clearance in every scenario.
    pub feasible: usize,
}

/// One design variant on the Pareto front, in its worst case.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// The variant's design parameters, `name=value, ...`.
    pub variant: String,
    /// The case of its smallest clearance.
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

/// `name=value` of the crossed design parameters (not scenarios, not the diameter) of row `r`.
fn variant(study: &Study, t: &Table, r: usize) -> String {
    let cell = |p: Parameter| match t.column(p.name()) {
        Some(Values::F64(v)) => v[r].map(|x| format!("{x}")).unwrap_or_default(),
        Some(Values::Text(v)) => v[r].clone().unwrap_or_default(),
        _ => String::new(),
    };
    study.parameters.iter().filter(|(p, _)| !p.is_scenario()).map(|(p, _)| format!("{}={}", p.name(), cell(*p))).collect::<Vec<_>>().join(", ")
}

/// A variant judged by its worst scenario: `(binding case, objective, clearance)`, `None` when
/// a scenario failed or misses the clearance.
fn worst_scenario(rows: &[usize], ok: &[bool], obj: &[Option<f64>], clear: &[Option<f64>], cases: &[u64], required_um: f64) -> Option<(u64, f64, f64)> {
    let mut worst: Option<(u64, f64, f64)> = None;
    for &r in rows {
        let (o, c) = (obj[r].filter(|_| ok[r])?, clear[r].filter(|_| ok[r])?);
        if c < required_um {
            return None;
        }
        worst = Some(match worst {
            None => (cases[r], o, c),
            Some((case, wo, wc)) => (if o < wo { cases[r] } else { case }, wo.min(o), wc.min(c)),
        });
    }
    worst
}

/// Per lumen diameter (ascending), the variant whose worst scenario has the largest objective
/// among those that meet the required clearance in every scenario.
pub fn synthesis(study: &Study, t: &Table, objective: &Objective) -> Vec<SynthesisRow> {
    let (Some(clear), Some(obj)) = (clearance_column(t), f64_column(t, objective.maximize.name())) else { return Vec::new() };
    let ok = ok_rows(t);
    let cases = t.cases();
    let diameters: Vec<Option<f64>> = f64_column(t, Parameter::LumenDiameterUm.name()).map_or(vec![None; t.len()], <[_]>::to_vec);
    let variants: Vec<String> = (0..t.len()).map(|r| variant(study, t, r)).collect();
    let mut groups: Vec<Option<f64>> = diameters.clone();
    groups.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    groups.dedup();
    groups
        .into_iter()
        .map(|d| {
            let mut names: Vec<&String> = (0..t.len()).filter(|&r| diameters[r] == d).map(|r| &variants[r]).collect();
            names.sort();
            names.dedup();
            let judged: Vec<(&String, (u64, f64, f64))> = names
                .iter()
                .filter_map(|name| {
                    let rows: Vec<usize> = (0..t.len()).filter(|&r| diameters[r] == d && &variants[r] == *name).collect();
                    worst_scenario(&rows, &ok, obj, clear, &cases, objective.required_clearance_um).map(|w| (*name, w))
                })
                .collect();
            // Ties go to the lower binding case, so the choice does not depend on row order.
            let best = judged.iter().max_by(|a, b| a.1 .1.total_cmp(&b.1 .1).then(b.1 .0.cmp(&a.1 .0)));
            SynthesisRow {
                lumen_diameter_um: d,
                case: best.map(|b| b.1 .0),
                variant: best.map_or_else(|| "none meets the clearance in every scenario".into(), |b| b.0.clone()),
                objective: best.map(|b| b.1 .1),
                clearance_um: best.map(|b| b.1 .2),
                variants: names.len(),
                feasible: judged.len(),
            }
        })
        .collect()
}

/// Each variant that ran in every case, with its smallest ρ_k_min and smallest clearance.
pub(crate) fn variant_worst_cases(study: &Study, t: &Table) -> Vec<ParetoPoint> {
    let (Some(rho), Some(clear)) = (f64_column(t, Output::RhoKMin.name()), clearance_column(t)) else { return Vec::new() };
    let ok = ok_rows(t);
    let cases = t.cases();
    let variants: Vec<String> = (0..t.len()).map(|r| variant(study, t, r)).collect();
    let mut names: Vec<&String> = variants.iter().collect();
    names.sort();
    names.dedup();
    names
        .into_iter()
        .filter_map(|name| {
            let rows: Vec<usize> = (0..t.len()).filter(|&r| &variants[r] == name).collect();
            let mut worst: Option<ParetoPoint> = None;
            for r in rows {
                let (rk, c) = (rho[r].filter(|_| ok[r])?, clear[r].filter(|_| ok[r])?);
                let w = worst.get_or_insert(ParetoPoint { variant: name.clone(), case: cases[r], rho_k_min: rk, clearance_um: c });
                w.rho_k_min = w.rho_k_min.min(rk);
                if c < w.clearance_um {
                    (w.case, w.clearance_um) = (cases[r], c);
                }
            }
            worst
        })
        .collect()
}

/// The variants not dominated in (worst ρ_k_min, worst clearance), both to be large, by
/// ascending ρ_k_min.
pub fn pareto_front(study: &Study, t: &Table) -> Vec<ParetoPoint> {
    let mut points = variant_worst_cases(study, t);
    // Sweep by descending ρ (then descending clearance): a point is on the front when its
    // clearance beats every point of larger or equal ρ seen before it.
    points.sort_by(|a, b| b.rho_k_min.total_cmp(&a.rho_k_min).then(b.clearance_um.total_cmp(&a.clearance_um)).then(a.case.cmp(&b.case)));
    let mut front = Vec::new();
    let mut best_clearance = f64::NEG_INFINITY;
    for p in points {
        if p.clearance_um > best_clearance {
            best_clearance = p.clearance_um;
            // ρ_k of variants that differ only in scale agree to rounding (ρ_k is scale-free):
            // equal within 1e-9, the one with more clearance dominates.
            if front.last().is_some_and(|q: &ParetoPoint| (q.rho_k_min - p.rho_k_min).abs() <= 1e-9 * p.rho_k_min.abs()) {
                front.pop();
            }
            front.push(p);
        }
    }
    front.reverse();
    front
}

/// The synthesis and the Pareto front as text tables.
pub fn report(study: &Study, t: &Table, objective: &Objective) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "synthesis: per lumen diameter, the variant with the largest worst-scenario {} whose clearance stays >= {} µm in every scenario",
        objective.maximize.name(),
        objective.required_clearance_um
    );
    let _ = writeln!(out, "{:>17} {:>12} {:>10} {:>14} {:>14}  variant", "lumen_diameter_um", "binding_case", "feasible", objective.maximize.name(), "clearance_um");
    for s in synthesis(study, t, objective) {
        let num = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
        let _ = writeln!(
            out,
            "{:>17} {:>12} {:>5}/{:<4} {:>14} {:>14}  {}",
            num(s.lumen_diameter_um),
            s.case.map_or("-".into(), |c| c.to_string()),
            s.feasible,
            s.variants,
            num(s.objective),
            num(s.clearance_um),
            s.variant
        );
    }
    let front = pareto_front(study, t);
    let _ = writeln!(out, "\nPareto front of mechanical advantage against clearance, each variant in its worst case over every vessel and scenario: {} variants", front.len());
    let _ = writeln!(out, "{:>12} {:>14} {:>12}  variant", "rho_k_min", "clearance_um", "binding_case");
    for p in front {
        let _ = writeln!(out, "{:>12.5} {:>14.3} {:>12}  {}", p.rho_k_min, p.clearance_um, p.case, p.variant);
    }
    out
}
