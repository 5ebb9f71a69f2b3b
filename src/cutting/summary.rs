//! What `microlancet simulate` reports: per stroke and in total, as a JSON-serialisable summary
//! and a table. JSON keys carry their unit with the file convention (`_um`, `_mN`, `_kPa`,
//! `_nJ`, `_mm3_per_min`).

use serde::Serialize;

use crate::clearance::ClearanceReport;
use crate::cutting::margin::ForceMargin;

/// Equivalent diameter above which a debris piece can occlude capillaries, µm (capillaries are
/// 5-8 µm across; atherectomy studies bin particles at 10 µm).
pub const DEBRIS_SIZE_THRESHOLD_UM: f64 = 10.0;

/// One piece of plaque that broke free.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DebrisPiece {
    /// Stroke it broke free in, 0-based.
    pub stroke: u32,
    /// Area in the plane, µm².
    pub area_um2: f64,
    /// Volume, area × the cut width (the device thickness), µm³.
    pub volume_um3: f64,
    /// Diameter of the sphere of the same volume, µm.
    pub diameter_um: f64,
}

impl DebrisPiece {
    /// A piece of `area_um2` cut over `width_um`.
    pub fn new(stroke: u32, area_um2: f64, width_um: f64) -> DebrisPiece {
        let volume = area_um2 * width_um;
        DebrisPiece { stroke, area_um2, volume_um3: volume, diameter_um: (6.0 * volume / std::f64::consts::PI).cbrt() }
    }
}

/// The debris of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DebrisReport {
    /// Pieces.
    pub count: usize,
    /// Pieces above [`DEBRIS_SIZE_THRESHOLD_UM`].
    #[serde(rename = "count_over_10um")]
    pub count_over_10um: usize,
    /// Equivalent diameter of every piece, µm, in the order they broke free.
    pub diameters_um: Vec<f64>,
    /// The pieces.
    pub pieces: Vec<DebrisPiece>,
}

impl DebrisReport {
    /// The report of `pieces`.
    pub fn of(pieces: &[DebrisPiece]) -> DebrisReport {
        DebrisReport {
            count: pieces.len(),
            count_over_10um: pieces.iter().filter(|p| p.diameter_um > DEBRIS_SIZE_THRESHOLD_UM).count(),
            diameters_um: pieces.iter().map(|p| p.diameter_um).collect(),
            pieces: pieces.to_vec(),
        }
    }
}

/// The energy audit of one stroke (or of the run), nJ: inputs against where they went.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyAudit {
    /// Work of the actuator on the mechanism, ∫ F_m d(−u).
    #[serde(rename = "actuator_work_nJ")]
    pub actuator_work_nj: f64,
    /// The energy the cable put in: the positive part of that work (the pull; the springs give
    /// it back on the release).
    #[serde(rename = "actuator_gross_work_nJ")]
    pub actuator_gross_work_nj: f64,
    /// Work of the apposition spring on the head.
    #[serde(rename = "feed_spring_work_nJ")]
    pub feed_spring_work_nj: f64,
    /// Change of the hinge energy U_R.
    #[serde(rename = "hinge_energy_change_nJ")]
    pub hinge_energy_change_nj: f64,
    /// Change of the tissue's elastic energy.
    #[serde(rename = "tissue_elastic_change_nJ")]
    pub tissue_elastic_change_nj: f64,
    /// Elastic energy carried away by the removed chips.
    #[serde(rename = "removed_elastic_nJ")]
    pub removed_elastic_nj: f64,
    /// Fracture energy, G_c × crack area.
    #[serde(rename = "fracture_nJ")]
    pub fracture_nj: f64,
    /// Friction.
    #[serde(rename = "friction_nJ")]
    pub friction_nj: f64,
    /// Damping of the medium, the tissue, the head and the contacts.
    #[serde(rename = "damping_nJ")]
    pub damping_nj: f64,
    /// Change of the kinetic energy of mechanism, tissue and head.
    #[serde(rename = "kinetic_change_nJ")]
    pub kinetic_change_nj: f64,
    /// |inputs − everything else| over the energy that flowed: the cable's gross input plus the
    /// feed spring's work plus every dissipation (a stroke's net actuator work is nearly zero,
    /// the springs giving back what the pull stored).
    pub residual_rel: f64,
}

impl EnergyAudit {
    /// Fills in the residual from the terms.
    #[must_use]
    pub fn closed(mut self) -> EnergyAudit {
        let outputs =
            self.hinge_energy_change_nj + self.tissue_elastic_change_nj + self.removed_elastic_nj + self.fracture_nj + self.friction_nj + self.damping_nj + self.kinetic_change_nj;
        let inputs = self.actuator_work_nj + self.feed_spring_work_nj;
        let scale = [self.actuator_gross_work_nj, self.feed_spring_work_nj, self.removed_elastic_nj, self.fracture_nj, self.friction_nj, self.damping_nj]
            .iter()
            .map(|v| v.abs())
            .sum::<f64>();
        self.residual_rel = if scale > 0.0 { (inputs - outputs).abs() / scale } else { 0.0 };
        self
    }
}

/// Per-stroke results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrokeSummary {
    /// 0-based stroke.
    pub stroke: u32,
    /// Area removed, µm².
    pub removed_area_um2: f64,
    /// Volume removed (area × cut width), µm³.
    pub removed_volume_um3: f64,
    /// Deepest cut below the original surface, µm.
    pub depth_of_cut_um: f64,
    /// Removal rate over the stroke, mm³/min.
    pub removal_rate_mm3_per_min: f64,
    /// Pieces that broke free.
    pub debris: DebrisReport,
    /// Largest |force| on the tip, mN.
    #[serde(rename = "peak_tip_force_mN")]
    pub peak_tip_force_mn: f64,
    /// Largest |force| on the blade, mN.
    #[serde(rename = "peak_blade_force_mN")]
    pub peak_blade_force_mn: f64,
    /// Largest actuator force, mN.
    #[serde(rename = "peak_input_force_mN")]
    pub peak_input_force_mn: f64,
    /// Largest pressure on the healthy wall, kPa.
    #[serde(rename = "wall_pressure_peak_kPa")]
    pub wall_pressure_peak_kpa: f64,
    /// RMS of F_sim − F_vw over the stroke / max |F_vw|: the quasi-static equilibrium residual.
    pub equilibrium_residual_rel: f64,
    /// max |F_sim − F_vw| / max |F_vw| over the stroke.
    pub equilibrium_residual_max_rel: f64,
    /// Energy audit of the stroke.
    pub energy_audit: EnergyAudit,
    /// Materials cut.
    pub materials_cut: Vec<String>,
    /// Deepest Δu the slider reached, µm (the program asks for −amplitude).
    pub du_reached_um: f64,
    /// Whether the actuator hit its force limit (the stroke then falls short).
    pub force_limited: bool,
    /// How far the slider stopped short of the programmed −amplitude, µm (0 when it got there).
    pub shortfall_um: f64,
    /// Why the stroke stopped short, when it fell short by more than
    /// [`SHORTFALL_TOLERANCE_FRACTION`] of its amplitude; absent otherwise.
    pub stopped_short_reason: Option<StopReason>,
}

/// A stroke counts as stopped short when the slider ends farther than this fraction of the
/// amplitude from −amplitude. The position motor's feed-forward leaves 0.001 µm of a 17 µm
/// plaque-free stroke and 0.15 µm of a 150 µm one (0.1 %); near loop II's dead centre a 204 µm
/// stroke stops 2.40 µm short (1.2 %), where the input stiffness has risen about 18-fold.
pub const SHORTFALL_TOLERANCE_FRACTION: f64 = 0.01;

/// The largest RMS equilibrium residual of a stroke (F_sim − F_vw over the stroke's peak F_vw)
/// that passes the run's equilibrium check. Measured: 4.8e-4 on a 17 µm plaque-free stroke,
/// 2.2e-3 on the default scene, 5.4e-3 on a slow stroke, 1.4e-3 on the calcified nodule; 4.7e-2
/// on a 204 µm stroke 0.66 µm from loop II's dead centre, whose peak residual is 21.5 %.
pub const EQUILIBRIUM_RESIDUAL_TOLERANCE: f64 = 0.02;

/// Why a stroke stopped short of its amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The cable reached its force limit (`stroke.force_limit_mN`).
    ForceLimit,
    /// The stroke ends near a loop's dead centre, where the input stiffness of the hinge springs
    /// rises without bound and the position motor lags the program.
    LoopSingularity,
    /// Neither: the solver did not follow the program (a step too coarse for the loads).
    Solver,
}

impl StopReason {
    /// The name in JSON and in the table.
    pub const fn name(self) -> &'static str {
        match self {
            StopReason::ForceLimit => "force_limit",
            StopReason::LoopSingularity => "loop_singularity",
            StopReason::Solver => "solver",
        }
    }

    /// Why, in words.
    pub const fn explanation(self) -> &'static str {
        match self {
            StopReason::ForceLimit => "the cable hit its force limit (raise stroke.force_limit_mN or shorten the stroke)",
            StopReason::LoopSingularity => {
                "the stroke ends near a loop's dead centre, where the hinge springs' input stiffness rises without bound and the position motor lags (shorten stroke.amplitude_um)"
            }
            StopReason::Solver => "the solver did not follow the program (try more sim.steps_per_stroke)",
        }
    }
}

/// The cut/no-cut verdict, with its reason.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// Whether the device removed plaque.
    pub cuts: bool,
    /// One sentence: why, with the numbers.
    pub reason: String,
}

/// Checks of the run that decide the exit status.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Checks {
    /// The device kept its clearance to the healthy wall.
    pub clearance_passed: bool,
    /// The healthy wall's pressure stayed below its strength.
    pub wall_pressure_passed: bool,
    /// No cut reached the healthy wall layer.
    pub wall_not_cut: bool,
    /// Every stroke's RMS equilibrium residual stayed within [`EQUILIBRIUM_RESIDUAL_TOLERANCE`].
    pub equilibrium_passed: bool,
}

impl Checks {
    /// Every check passed.
    pub fn passed(&self) -> bool {
        self.clearance_passed && self.wall_pressure_passed && self.wall_not_cut && self.equilibrium_passed
    }
}

/// How one deformable window was discretised and stepped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowReport {
    /// Deposit index.
    pub deposit: usize,
    /// Which wall.
    pub wall: crate::scene::WallSide,
    /// Nodes.
    pub nodes: usize,
    /// Triangles.
    pub triangles: usize,
    /// Node columns × nodes per column.
    pub columns: usize,
    /// Nodes per column.
    pub rows: usize,
    /// Fine element size, µm.
    pub h_um: f64,
    /// Largest density factor of the selective mass scaling.
    pub mass_scale: f64,
    /// Total scaled mass over real mass.
    pub mean_mass_scale: f64,
    /// Substeps per Rapier step.
    pub substeps: usize,
    /// Substep, µs.
    pub substep_us: f64,
    /// Largest Mach number of a tool against the scaled shear wave speed seen in the run.
    pub max_mach: f64,
    /// Largest principal stretch away from the cut tips seen in the run.
    pub max_stretch: f64,
    /// Estimated memory, MB.
    #[serde(rename = "memory_MB")]
    pub memory_mb: f64,
}

/// The summary of `microlancet simulate`.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationSummary {
    /// Scene name.
    pub scene: String,
    /// The lancet's model that ran (`prbm` or `cm`, the scene's `[device] model`).
    pub model: crate::scene::MechanismModel,
    /// Strokes simulated.
    pub strokes: u32,
    /// Steps simulated.
    pub steps: usize,
    /// Element size of the plaque mesh where the device reaches, µm.
    pub mesh_um: f64,
    /// Nodes and elements of the deformable tissue.
    pub mesh_nodes: usize,
    /// Triangles of the deformable tissue.
    pub mesh_elements: usize,
    /// Every deformable window.
    pub windows: Vec<WindowReport>,
    /// Whether the tissue was stretched beyond the model's validity somewhere (away from cut tips).
    pub stretch_warning: bool,
    /// Total area removed, µm².
    pub removed_area_um2: f64,
    /// Total volume removed, µm³.
    pub removed_volume_um3: f64,
    /// Deepest cut below the original surface, µm.
    pub depth_of_cut_um: f64,
    /// Removal rate over the run, mm³/min.
    pub removal_rate_mm3_per_min: f64,
    /// Pieces that broke free.
    pub debris: DebrisReport,
    /// Largest |force| on the tip, mN.
    #[serde(rename = "peak_tip_force_mN")]
    pub peak_tip_force_mn: f64,
    /// Largest |force| on the blade, mN.
    #[serde(rename = "peak_blade_force_mN")]
    pub peak_blade_force_mn: f64,
    /// Largest actuator force, mN.
    #[serde(rename = "peak_input_force_mN")]
    pub peak_input_force_mn: f64,
    /// Largest |force| on the links other than the tip and blade, mN.
    #[serde(rename = "peak_link_contact_force_mN")]
    pub peak_link_contact_force_mn: f64,
    /// Largest pressure on the healthy wall, kPa.
    #[serde(rename = "wall_pressure_peak_kPa")]
    pub wall_pressure_peak_kpa: f64,
    /// The healthy wall's strength, kPa.
    #[serde(rename = "wall_strength_kPa")]
    pub wall_strength_kpa: f64,
    /// Smallest wall clearance under the contact loads, µm.
    pub min_wall_clearance_um: f64,
    /// Largest per-stroke RMS equilibrium residual.
    pub equilibrium_residual_rel: f64,
    /// Largest per-stroke peak equilibrium residual.
    pub equilibrium_residual_max_rel: f64,
    /// Largest per-stroke energy-audit residual.
    pub energy_audit_residual_rel: f64,
    /// Energy audit of the whole run.
    pub energy_audit: EnergyAudit,
    /// The energy-balance margin of the cut.
    pub force_margin: ForceMargin,
    /// Cut or no cut, and why.
    pub verdict: Verdict,
    /// Materials cut.
    pub materials_cut: Vec<String>,
    /// Per stroke.
    pub per_stroke: Vec<StrokeSummary>,
    /// Advance of the catheter head at the end, µm.
    pub feed_um: f64,
    /// Dynamic clearance report.
    pub clearance: ClearanceReport,
    /// The checks that decide the exit status.
    pub checks: Checks,
    /// Recording written, if any (set by the caller).
    pub recording: Option<String>,
}

impl SimulationSummary {
    /// The summary table, every number with its unit.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Scene `{}` ({} model): {} strokes, {} steps, plaque mesh {} µm ({} nodes, {} elements)",
            self.scene,
            self.model.name(),
            self.strokes,
            self.steps,
            self.mesh_um,
            self.mesh_nodes,
            self.mesh_elements
        );
        let _ = writeln!(
            s,
            "{:>6} {:>13} {:>10} {:>14} {:>7} {:>13} {:>14} {:>13} {:>11} {:>11} {:>10}",
            "stroke", "removed [µm²]", "depth [µm]", "rate [mm³/min]", "debris", "peak tip [mN]", "peak input [mN]", "wall [kPa]", "Δu min [µm]", "eq. res.", "energy res."
        );
        for p in &self.per_stroke {
            let _ = writeln!(
                s,
                "{:>6} {:>13.2} {:>10.3} {:>14.3e} {:>7} {:>13.4} {:>14.4} {:>13.1} {:>11.3} {:>11.2e} {:>10.2e}{}",
                p.stroke,
                p.removed_area_um2,
                p.depth_of_cut_um,
                p.removal_rate_mm3_per_min,
                p.debris.count,
                p.peak_tip_force_mn,
                p.peak_input_force_mn,
                p.wall_pressure_peak_kpa,
                p.du_reached_um,
                p.equilibrium_residual_rel,
                p.energy_audit.residual_rel,
                match p.stopped_short_reason {
                    Some(r) => format!("  stopped {:.3} µm short: {}", p.shortfall_um, r.name()),
                    None if p.force_limited => "  force-limited".to_string(),
                    None => String::new(),
                }
            );
        }
        for p in &self.per_stroke {
            if let Some(r) = p.stopped_short_reason {
                let _ = writeln!(s, "warning: stroke {} stopped {:.3} µm short of its amplitude: {}", p.stroke, p.shortfall_um, r.explanation());
            }
        }
        let short: Vec<String> = self.per_stroke.iter().filter(|p| p.force_limited && p.stopped_short_reason.is_none()).map(|p| p.stroke.to_string()).collect();
        if !short.is_empty() {
            let _ = writeln!(s, "warning: the cable hit its force limit in stroke(s) {}", short.join(", "));
        }
        let _ = writeln!(s, "verdict             {}: {}", if self.verdict.cuts { "CUTS" } else { "DOES NOT CUT" }, self.verdict.reason);
        let _ = writeln!(
            s,
            "removed             {:.2} µm² ({:.1} µm³), depth {:.3} µm, {:.3e} mm³/min; materials cut: {}",
            self.removed_area_um2,
            self.removed_volume_um3,
            self.depth_of_cut_um,
            self.removal_rate_mm3_per_min,
            if self.materials_cut.is_empty() { "none".into() } else { self.materials_cut.join(", ") }
        );
        let sizes: Vec<String> = self.debris.diameters_um.iter().map(|d| format!("{d:.1}")).collect();
        let _ = writeln!(
            s,
            "debris              {} pieces, {} above {DEBRIS_SIZE_THRESHOLD_UM} µm (equivalent diameters {} µm)",
            self.debris.count,
            self.debris.count_over_10um,
            if sizes.is_empty() { "—".into() } else { sizes.join(", ") }
        );
        let _ = writeln!(
            s,
            "peak forces         tip {:.4} mN, blade {:.4} mN, input {:.4} mN, other links {:.4} mN",
            self.peak_tip_force_mn, self.peak_blade_force_mn, self.peak_input_force_mn, self.peak_link_contact_force_mn
        );
        let _ = writeln!(
            s,
            "healthy wall        peak pressure {:.1} kPa (strength {:.0} kPa: {}){}",
            self.wall_pressure_peak_kpa,
            self.wall_strength_kpa,
            if self.checks.wall_pressure_passed { "pass" } else { "FAIL" },
            if self.checks.wall_not_cut { "" } else { "; a cut reached the wall layer: FAIL" }
        );
        let _ = writeln!(
            s,
            "min wall clearance  {:.3} µm at {} (required {:.1} µm: {})",
            self.min_wall_clearance_um,
            self.clearance.location,
            self.clearance.required_margin_um,
            if self.checks.clearance_passed { "pass" } else { "FAIL" }
        );
        let _ = writeln!(s, "catheter feed       head advanced {:.3} µm", self.feed_um);
        let _ = writeln!(
            s,
            "equilibrium resid.  {:.2e} RMS, {:.2e} peak (of F_sim − F_vw, relative to the stroke's peak F_vw; RMS tolerance {:.0e}: {})",
            self.equilibrium_residual_rel,
            self.equilibrium_residual_max_rel,
            EQUILIBRIUM_RESIDUAL_TOLERANCE,
            if self.checks.equilibrium_passed { "pass" } else { "FAIL" }
        );
        let e = &self.energy_audit;
        let _ = writeln!(
            s,
            "energy audit        actuator {:.3} + feed spring {:.3} = hinges {:.3} + tissue {:.3} + chips {:.3} + fracture {:.3} + friction {:.3} + damping {:.3} + kinetic {:.3} nJ (residual {:.2e})",
            e.actuator_work_nj,
            e.feed_spring_work_nj,
            e.hinge_energy_change_nj,
            e.tissue_elastic_change_nj,
            e.removed_elastic_nj,
            e.fracture_nj,
            e.friction_nj,
            e.damping_nj,
            e.kinetic_change_nj,
            e.residual_rel
        );
        for m in &self.force_margin.materials {
            let _ = writeln!(
                s,
                "force margin        {}: {:.3} at Δu = 0, {:.3} at full stroke (cut {} + friction {:.4} mN needed; the cable delivers {:.4} mN along the path at Δu = 0, {:.4} mN at full stroke); flips at G_c = {:.1} J/m² or a cable limit of {:.3} mN",
                m.material,
                m.margin,
                m.margin_full_stroke,
                m.cutting_force_mn.map_or("never".to_string(), |f| format!("{f:.4} mN")),
                m.friction_force_mn,
                m.available_tip_force_mn,
                m.available_tip_force_full_stroke_mn,
                m.flip_fracture_energy_j_per_m2,
                m.flip_force_limit_mn
            );
        }
        if let Some(r) = &self.recording {
            let _ = writeln!(s, "recording           {r}");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_piece_of_the_volume_of_a_10_um_sphere_has_a_10_um_diameter() {
        let volume = std::f64::consts::PI / 6.0 * 1000.0;
        let p = DebrisPiece::new(0, volume / 30.0, 30.0);
        assert!((p.diameter_um - 10.0).abs() < 1e-9, "{}", p.diameter_um);
        let r = DebrisReport::of(&[p, DebrisPiece::new(1, 2.0 * volume / 30.0, 30.0)]);
        assert_eq!((r.count, r.count_over_10um), (2, 1));
    }

    #[test]
    fn the_audit_residual_is_relative_to_the_energy_that_moved() {
        let a = EnergyAudit { actuator_work_nj: 10.0, actuator_gross_work_nj: 40.0, hinge_energy_change_nj: 6.0, fracture_nj: 3.9, ..EnergyAudit::default() }.closed();
        assert!((a.residual_rel - 0.1 / 43.9).abs() < 1e-12, "{}", a.residual_rel);
    }
}
