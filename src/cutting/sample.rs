//! The per-step record of a simulation and the one table of its columns ([`COLUMNS`]): name
//! with unit, unit, recording path and accessor. The CSV, the recording's time series and the
//! blueprint's plots are all generated from it, so a new per-step output is one struct field
//! and one row here.

use serde::Serialize;

/// One step's measurements, vessel frame, file units.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StepSample {
    /// Simulated time, s.
    pub time_s: f64,
    /// 0-based stroke.
    pub stroke: u32,
    /// Commanded Δu, µm.
    pub du_command_um: f64,
    /// Measured Δu, µm.
    pub du_um: f64,
    /// Actuator force on B (pulling positive), mN.
    pub input_force_mn: f64,
    /// Input force by virtual work from the hinge springs and every measured contact force at
    /// its point, mN.
    pub virtual_work_force_mn: f64,
    /// Force of the scene on the tip N, vessel frame, mN.
    pub tip_force_mn: [f64; 2],
    /// Its normal part (sum over the tip's contacts of |F_n|), mN.
    pub tip_normal_mn: f64,
    /// Its tangential part (friction and cutting), mN.
    pub tip_tangential_mn: f64,
    /// Force of the scene on the blade F-N, vessel frame, mN.
    pub blade_force_mn: [f64; 2],
    /// |force| of the scene on the links other than the tip and blade, mN.
    pub link_contact_force_mn: f64,
    /// Contact points on the device.
    pub contacts: usize,
    /// Whether an edge is cutting (a crack tip is tied to it).
    pub cutting: bool,
    /// Plaque area removed so far, µm².
    pub removed_area_um2: f64,
    /// Plaque volume removed so far (area × cut width), µm³.
    pub removed_volume_um3: f64,
    /// Depth of the current cut below the original plaque surface, µm (0 when not cutting).
    pub depth_of_cut_um: f64,
    /// Largest pressure on the healthy wall of the last closed quasi-static window (the real
    /// tissue's first-mode period, held until the next closes), kPa.
    pub wall_pressure_kpa: f64,
    /// Wall clearance of the device, µm (`None` if no wall is in reach).
    pub clearance_um: Option<f64>,
    /// Tip position, µm.
    pub tip_um: [f64; 2],
    /// ρ_k at the measured Δu (eq. 36); `None` at a dead centre.
    pub rho_k: Option<f64>,
    /// Hinge energy U_R at the measured rotations (eq. 4), nJ.
    pub hinge_energy_nj: f64,
    /// Work of the actuator so far, ∫ F_m d(−u), nJ.
    pub input_work_nj: f64,
    /// Elastic energy stored in the plaque and wall, nJ.
    pub tissue_elastic_nj: f64,
    /// Fracture energy spent so far, nJ.
    pub fracture_nj: f64,
    /// Energy dissipated by friction so far, nJ.
    pub friction_nj: f64,
    /// Energy dissipated by damping (medium, tissue, head, contacts) so far, nJ.
    pub damping_nj: f64,
    /// Kinetic energy of mechanism, tissue and head, nJ.
    pub kinetic_nj: f64,
    /// Work done on the tissue so far as the device feels it (the tissue's loads one step late), nJ.
    pub device_work_on_tissue_nj: f64,
    /// Work of the tools on the tissue so far as the tissue receives it, nJ.
    pub tool_work_on_tissue_nj: f64,
    /// Advance of the catheter head toward the plaque, µm.
    pub feed_um: f64,
    /// Force of the apposition spring on the head, mN.
    pub feed_force_mn: f64,
}

/// One per-step output: how it is named, in what unit, where it is recorded, and how it is read.
#[derive(Clone, Copy)]
pub struct Column {
    /// CSV header, unit suffix included (`input_force_mN`).
    pub name: &'static str,
    /// Unit as displayed.
    pub unit: &'static str,
    /// Recording entity path; series sharing the parent path share a plot.
    pub path: &'static str,
    /// Title of the plot the default blueprint shows it in (`None`: recorded, not shown).
    pub plot: Option<&'static str>,
    /// The value, `None` when undefined at this step.
    pub get: fn(&StepSample) -> Option<f64>,
}

impl std::fmt::Debug for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Column({} [{}] → {})", self.name, self.unit, self.path)
    }
}

fn bool_value(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// Every per-step output.
pub const COLUMNS: &[Column] = &[
    Column { name: "time_s", unit: "s", path: "plots/time_s", plot: None, get: |s| Some(s.time_s) },
    Column { name: "stroke", unit: "", path: "plots/stroke", plot: None, get: |s| Some(f64::from(s.stroke)) },
    Column { name: "du_command_um", unit: "µm", path: "plots/du_um/command", plot: Some("Δu [µm]"), get: |s| Some(s.du_command_um) },
    Column { name: "du_um", unit: "µm", path: "plots/du_um/measured", plot: Some("Δu [µm]"), get: |s| Some(s.du_um) },
    Column { name: "input_force_mN", unit: "mN", path: "plots/force_mN/actuator", plot: Some("Actuator force [mN]"), get: |s| Some(s.input_force_mn) },
    Column { name: "virtual_work_force_mN", unit: "mN", path: "plots/force_mN/virtual_work", plot: Some("Actuator force [mN]"), get: |s| Some(s.virtual_work_force_mn) },
    Column { name: "tip_force_x_mN", unit: "mN", path: "plots/tip_force_mN/x", plot: Some("Tip force [mN]"), get: |s| Some(s.tip_force_mn[0]) },
    Column { name: "tip_force_y_mN", unit: "mN", path: "plots/tip_force_mN/y", plot: Some("Tip force [mN]"), get: |s| Some(s.tip_force_mn[1]) },
    Column { name: "tip_normal_mN", unit: "mN", path: "plots/tip_force_mN/normal_sum", plot: None, get: |s| Some(s.tip_normal_mn) },
    Column { name: "tip_tangential_mN", unit: "mN", path: "plots/tip_force_mN/tangential_sum", plot: None, get: |s| Some(s.tip_tangential_mn) },
    Column { name: "blade_force_x_mN", unit: "mN", path: "plots/blade_force_mN/x", plot: Some("Blade force [mN]"), get: |s| Some(s.blade_force_mn[0]) },
    Column { name: "blade_force_y_mN", unit: "mN", path: "plots/blade_force_mN/y", plot: Some("Blade force [mN]"), get: |s| Some(s.blade_force_mn[1]) },
    Column { name: "link_contact_force_mN", unit: "mN", path: "plots/link_contact_force_mN", plot: None, get: |s| Some(s.link_contact_force_mn) },
    Column { name: "contacts", unit: "", path: "plots/contacts", plot: None, get: |s| Some(s.contacts as f64) },
    Column { name: "cutting", unit: "", path: "plots/cutting", plot: None, get: |s| Some(bool_value(s.cutting)) },
    Column { name: "removed_area_um2", unit: "µm²", path: "plots/removed_area_um2", plot: Some("Removed area [µm²]"), get: |s| Some(s.removed_area_um2) },
    Column { name: "removed_volume_um3", unit: "µm³", path: "plots/removed_volume_um3", plot: None, get: |s| Some(s.removed_volume_um3) },
    Column { name: "depth_of_cut_um", unit: "µm", path: "plots/depth_of_cut_um", plot: Some("Depth of cut [µm]"), get: |s| Some(s.depth_of_cut_um) },
    Column { name: "wall_pressure_kPa", unit: "kPa", path: "plots/wall_pressure_kPa", plot: Some("Wall pressure [kPa]"), get: |s| Some(s.wall_pressure_kpa) },
    Column { name: "clearance_um", unit: "µm", path: "plots/clearance_um", plot: Some("Wall clearance [µm]"), get: |s| s.clearance_um },
    Column { name: "tip_x_um", unit: "µm", path: "plots/tip_position_um/x", plot: None, get: |s| Some(s.tip_um[0]) },
    Column { name: "tip_y_um", unit: "µm", path: "plots/tip_position_um/y", plot: None, get: |s| Some(s.tip_um[1]) },
    Column { name: "rho_k", unit: "", path: "plots/rho_k", plot: None, get: |s| s.rho_k },
    Column { name: "hinge_energy_nJ", unit: "nJ", path: "plots/energy_nJ/hinges_U_R", plot: Some("Energy [nJ]"), get: |s| Some(s.hinge_energy_nj) },
    Column { name: "input_work_nJ", unit: "nJ", path: "plots/energy_nJ/actuator_work", plot: Some("Energy [nJ]"), get: |s| Some(s.input_work_nj) },
    Column { name: "tissue_elastic_nJ", unit: "nJ", path: "plots/energy_nJ/tissue_elastic", plot: Some("Energy [nJ]"), get: |s| Some(s.tissue_elastic_nj) },
    Column { name: "fracture_nJ", unit: "nJ", path: "plots/energy_nJ/fracture", plot: Some("Energy [nJ]"), get: |s| Some(s.fracture_nj) },
    Column { name: "friction_nJ", unit: "nJ", path: "plots/energy_nJ/friction", plot: Some("Energy [nJ]"), get: |s| Some(s.friction_nj) },
    Column { name: "damping_nJ", unit: "nJ", path: "plots/energy_nJ/damping", plot: Some("Energy [nJ]"), get: |s| Some(s.damping_nj) },
    Column { name: "kinetic_nJ", unit: "nJ", path: "plots/energy_nJ/kinetic", plot: Some("Energy [nJ]"), get: |s| Some(s.kinetic_nj) },
    Column {
        name: "device_work_on_tissue_nJ",
        unit: "nJ",
        path: "plots/energy_nJ/work_on_tissue_device",
        plot: Some("Work on the tissue [nJ]"),
        get: |s| Some(s.device_work_on_tissue_nj),
    },
    Column {
        name: "tool_work_on_tissue_nJ",
        unit: "nJ",
        path: "plots/energy_nJ/work_on_tissue_received",
        plot: Some("Work on the tissue [nJ]"),
        get: |s| Some(s.tool_work_on_tissue_nj),
    },
    Column {
        name: "coupling_lag_nJ",
        unit: "nJ",
        path: "plots/energy_nJ/coupling_lag",
        plot: Some("Work on the tissue [nJ]"),
        get: |s| Some(s.device_work_on_tissue_nj - s.tool_work_on_tissue_nj),
    },
    Column { name: "feed_um", unit: "µm", path: "plots/feed_um", plot: Some("Head advance [µm]"), get: |s| Some(s.feed_um) },
    Column { name: "feed_force_mN", unit: "mN", path: "plots/feed_force_mN", plot: None, get: |s| Some(s.feed_force_mn) },
];

/// The columns recorded as time series (the time and stroke are the recording's timelines).
pub fn recorded_columns() -> impl Iterator<Item = &'static Column> {
    COLUMNS.iter().filter(|c| c.name != "time_s" && c.name != "stroke")
}

/// The plots of the blueprint: the distinct parents of the shown series, in table order, with
/// their titles (unit included).
pub fn plot_roots() -> Vec<(&'static str, String)> {
    let mut roots: Vec<(&'static str, String)> = Vec::new();
    for c in recorded_columns() {
        let Some(title) = c.plot else { continue };
        let root = parent_plot(c.path);
        if !roots.iter().any(|(r, _)| *r == root) {
            roots.push((root, title.to_string()));
        }
    }
    roots
}

/// The plot a series belongs to: its parent path under `plots/`, or itself if it is top-level.
fn parent_plot(path: &'static str) -> &'static str {
    match path.rsplit_once('/') {
        Some((parent, _)) if parent != "plots" => parent,
        _ => path,
    }
}

/// The time series as CSV: one header with units, one row per step; undefined values empty.
pub fn samples_csv(samples: &[StepSample]) -> String {
    use std::fmt::Write as _;
    let header: Vec<&str> = COLUMNS.iter().map(|c| c.name).collect();
    let mut s = header.join(",");
    s.push('\n');
    for sample in samples {
        let row: Vec<String> = COLUMNS.iter().map(|c| (c.get)(sample).map_or(String::new(), |v| v.to_string())).collect();
        let _ = writeln!(s, "{}", row.join(","));
    }
    s
}

/// The time series as named columns (the same names and values as the CSV), for Parquet.
pub fn samples_columns(samples: &[StepSample]) -> Vec<crate::columns::Column> {
    COLUMNS
        .iter()
        .map(|c| match c.name {
            "stroke" => crate::columns::Column::i64(c.name, samples.iter().map(|s| i64::from(s.stroke))),
            "contacts" => crate::columns::Column::i64(c.name, samples.iter().map(|s| s.contacts as i64)),
            "cutting" => crate::columns::Column::bool(c.name, samples.iter().map(|s| s.cutting)),
            _ => crate::columns::Column::opt_f64(c.name, samples.iter().map(|s| (c.get)(s))),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_column_has_a_unit_suffix_or_is_dimensionless_and_a_unique_path() {
        for (i, c) in COLUMNS.iter().enumerate() {
            if !c.unit.is_empty() {
                let suffix = c.name.rsplit('_').next().unwrap_or("");
                assert!(!suffix.is_empty() && c.name.contains('_'), "{} has no unit suffix", c.name);
            }
            assert!(COLUMNS.iter().skip(i + 1).all(|d| d.path != c.path && d.name != c.name), "{} duplicated", c.name);
        }
        assert!(plot_roots().iter().any(|(r, _)| *r == "plots/energy_nJ"));
    }

    #[test]
    fn the_csv_round_trips_a_value_per_column() {
        let s = StepSample { time_s: 0.25, stroke: 3, input_force_mn: 1.5, clearance_um: None, rho_k: Some(0.3), cutting: true, ..StepSample::default() };
        let csv = samples_csv(&[s]);
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        let at = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
        assert_eq!(at("time_s"), "0.25");
        assert_eq!(at("stroke"), "3");
        assert_eq!(at("input_force_mN"), "1.5");
        assert_eq!(at("clearance_um"), "");
        assert_eq!(at("rho_k"), "0.3");
        assert_eq!(at("cutting"), "1");
    }
}
