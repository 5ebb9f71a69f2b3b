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

/// The fracture energy below which a stroke counts as cutting nothing and its audit's residuals are
/// taken over the gross energy flow instead of the cut's dissipation (the cable's gross input plus
/// the feed spring's work, the chips and every dissipation: [`EnergyAudit::gross_residual_rel`]'s
/// scale), nJ. 0.1 nJ is about 3 µm of crack in the default scene's lipid (G_c t = 0.03 nJ/µm) and
/// 4 % of its first stroke's fracture (2.49 nJ). Fracture, not fracture + friction: a tip pressed
/// on a fibrous cap it cannot cut rubs off 0.21 nJ of friction while the tissue stores and damps
/// 15 nJ (a 400-step stroke at h = 4 µm), and its tissue residual, 8e-3 nJ, is 5e-4 of that work
/// but 3.8 % of the friction.
pub const CUT_DISSIPATION_FLOOR_NJ: f64 = 0.1;

/// The largest per-stroke residual of the tissue ledger over the cut's dissipation
/// ([`EnergyAudit::tissue_residual_rel`]) that passes the run's energy check: 2 % (issue 22).
/// Measured on the default scene's five strokes at h = 1 µm: 5.6e-7 to 5.5e-5.
pub const ENERGY_AUDIT_TOLERANCE: f64 = 0.02;

/// The largest per-stroke residual of the device ledger over the gross energy flow
/// ([`EnergyAudit::device_residual_gross_rel`]) that passes the run's energy check.
///
/// The device's residual is the explicit Rapier step's own error, present without any tissue:
/// −0.22 nJ on a clear-vessel stroke of 49 nJ gross cable work (0.45 %; −0.14 nJ at 4000 steps),
/// −0.07 to −0.14 nJ on the default scene's five strokes (0.17-0.34 % of their ≈ 40 nJ, but 2.5-8.6 %
/// of their cut), −0.85 nJ (2.0 %) on a default stroke of 400 steps at h = 2 µm. It scales with the
/// stroke's energy and falls with the step, not with the cut, so it is held to 5 % of the gross flow
/// (a stroke of about 150 steps at the default's loads); over the cut it is reported
/// (`device_residual_rel`) and does not reach the 2 % on this solver (the open test
/// `simulate::open_the_device_ledger_closes_to_2_percent_of_the_cuts_dissipation`).
pub const DEVICE_AUDIT_TOLERANCE: f64 = 0.05;

/// The energy audit of one stroke (or of the run), nJ: two ledgers, each closing on its own.
///
/// **Device:** cable work + feed spring work = Δ hinge energy + Δ device kinetic energy + device
/// damping + the work done on the tissue as the device feels it (the tissue's loads, which reach
/// the mechanism one Rapier step late, over the device's motion).
///
/// **Tissue:** the tools' work on the tissue as the tissue receives it = Δ elastic + Δ kinetic +
/// fracture + friction + solver damping + contact projection + unspent chip energy.
///
/// The two works on the tissue differ by the explicit coupling's one-step lag
/// ([`EnergyAudit::coupling_lag_nj`]): the tissue is stepped against the device's motion of step n
/// and returns its load of step n, which the mechanism feels in step n + 1. That difference is no
/// residual of either ledger; it is energy the explicit coupling creates or loses, Σ (F_{n−1} −
/// F_n)·Δx_n, and it falls as 1/steps per stroke.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyAudit {
    /// Work of the actuator on the mechanism, ∫ F_m d(−u): Rapier's last-substep motor force times
    /// each step's Δu (see `Run::measure`).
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
    /// Change of the kinetic energy of the mechanism and the head.
    #[serde(rename = "device_kinetic_change_nJ")]
    pub device_kinetic_change_nj: f64,
    /// Damping of the medium and of the head.
    #[serde(rename = "device_damping_nJ")]
    pub device_damping_nj: f64,
    /// Work done on the tissue as the device feels it (the tissue's loads on the links and the
    /// head, one step late, over the device's motion).
    #[serde(rename = "device_work_on_tissue_nJ")]
    pub device_work_on_tissue_nj: f64,
    /// Device inputs minus everything the device ledger books.
    #[serde(rename = "device_residual_nJ")]
    pub device_residual_nj: f64,
    /// Work of the tools on the tissue as the tissue receives it.
    #[serde(rename = "tool_work_on_tissue_nJ")]
    pub tool_work_on_tissue_nj: f64,
    /// Change of the tissue's elastic energy.
    #[serde(rename = "tissue_elastic_change_nJ")]
    pub tissue_elastic_change_nj: f64,
    /// Change of the tissue's kinetic energy (mass-scaled).
    #[serde(rename = "tissue_kinetic_change_nJ")]
    pub tissue_kinetic_change_nj: f64,
    /// Elastic and kinetic energy removed with the chips and not spent on their fracture (the
    /// unspent chip energy; an ALE remap can make it negative).
    #[serde(rename = "removed_elastic_nJ")]
    pub removed_elastic_nj: f64,
    /// Fracture energy, G_c × crack area.
    #[serde(rename = "fracture_nJ")]
    pub fracture_nj: f64,
    /// Friction.
    #[serde(rename = "friction_nJ")]
    pub friction_nj: f64,
    /// The tissue solver's damping (mass-proportional and Kelvin–Voigt): the explicit solver's
    /// regularisation, not the tissue's.
    #[serde(rename = "tissue_damping_nJ")]
    pub tissue_damping_nj: f64,
    /// The tissue's contact and tie projections beyond friction and fracture (push-out of material
    /// found inside a tool included).
    #[serde(rename = "contact_projection_nJ")]
    pub contact_projection_nj: f64,
    /// The quasi-static solver's release: the strain energy the tissue loses re-equilibrating,
    /// the tools held, after a chip's removal (its regularisation of the snap; 0 for the explicit
    /// solver, whose ringing after the same event its damping books).
    #[serde(rename = "tissue_release_nJ")]
    pub tissue_release_nj: f64,
    /// The tool work on the tissue minus everything the tissue ledger books.
    #[serde(rename = "tissue_residual_nJ")]
    pub tissue_residual_nj: f64,
    /// The work on the tissue as the device feels it minus as the tissue receives it: the explicit
    /// coupling's one-step lag, beside the ledgers and in neither.
    #[serde(rename = "coupling_lag_nJ")]
    pub coupling_lag_nj: f64,
    /// The cut's own dissipation, fracture + friction.
    #[serde(rename = "cut_dissipation_nJ")]
    pub cut_dissipation_nj: f64,
    /// What the two residuals are taken over: the cut's dissipation, or the gross energy flow when
    /// the fracture energy is below [`CUT_DISSIPATION_FLOOR_NJ`] (nothing was cut).
    #[serde(rename = "residual_scale_nJ")]
    pub residual_scale_nj: f64,
    /// Damping of the medium, the head, the tissue, its contact projections and the quasi-static
    /// release (the four terms above).
    #[serde(rename = "damping_nJ")]
    pub damping_nj: f64,
    /// Change of the kinetic energy of mechanism, head and tissue.
    #[serde(rename = "kinetic_change_nJ")]
    pub kinetic_change_nj: f64,
    /// |device residual| over the residual scale.
    pub device_residual_rel: f64,
    /// |device residual| over the gross energy flow (the scale of [`EnergyAudit::gross_residual_rel`]):
    /// what the run's check holds to [`DEVICE_AUDIT_TOLERANCE`].
    pub device_residual_gross_rel: f64,
    /// |tissue residual| over the residual scale.
    pub tissue_residual_rel: f64,
    /// The larger of the two.
    pub residual_rel: f64,
    /// The single ledger of before: |inputs − everything booked| (the coupling lag included) over
    /// the gross energy flow, the cable's gross input plus the feed spring's work plus every
    /// dissipation (a stroke's net actuator work is nearly zero, the springs giving back what the
    /// pull stored, so this cannot see the cut).
    pub gross_residual_rel: f64,
}

impl EnergyAudit {
    /// Fills in the sums, the residuals and the coupling lag from the terms.
    #[must_use]
    pub fn closed(mut self) -> EnergyAudit {
        let inputs = self.actuator_work_nj + self.feed_spring_work_nj;
        let device_out = self.hinge_energy_change_nj + self.device_kinetic_change_nj + self.device_damping_nj + self.device_work_on_tissue_nj;
        self.device_residual_nj = inputs - device_out;
        let tissue_out = self.tissue_elastic_change_nj
            + self.tissue_kinetic_change_nj
            + self.fracture_nj
            + self.friction_nj
            + self.tissue_damping_nj
            + self.contact_projection_nj
            + self.tissue_release_nj
            + self.removed_elastic_nj;
        self.tissue_residual_nj = self.tool_work_on_tissue_nj - tissue_out;
        self.coupling_lag_nj = self.device_work_on_tissue_nj - self.tool_work_on_tissue_nj;
        self.damping_nj = self.device_damping_nj + self.tissue_damping_nj + self.contact_projection_nj + self.tissue_release_nj;
        self.kinetic_change_nj = self.device_kinetic_change_nj + self.tissue_kinetic_change_nj;
        self.cut_dissipation_nj = self.fracture_nj + self.friction_nj;
        let outputs =
            self.hinge_energy_change_nj + self.tissue_elastic_change_nj + self.removed_elastic_nj + self.fracture_nj + self.friction_nj + self.damping_nj + self.kinetic_change_nj;
        let gross = [self.actuator_gross_work_nj, self.feed_spring_work_nj, self.removed_elastic_nj, self.fracture_nj, self.friction_nj, self.damping_nj]
            .iter()
            .map(|v| v.abs())
            .sum::<f64>();
        let ratio = |r: f64, scale: f64| if scale > 0.0 { r.abs() / scale } else { 0.0 };
        self.gross_residual_rel = ratio(inputs - outputs, gross);
        self.residual_scale_nj = if self.fracture_nj >= CUT_DISSIPATION_FLOOR_NJ { self.cut_dissipation_nj } else { gross };
        self.device_residual_rel = ratio(self.device_residual_nj, self.residual_scale_nj);
        self.device_residual_gross_rel = ratio(self.device_residual_nj, gross);
        self.tissue_residual_rel = ratio(self.tissue_residual_nj, self.residual_scale_nj);
        self.residual_rel = self.device_residual_rel.max(self.tissue_residual_rel);
        self
    }

    /// Whether the stroke passes the run's energy check: the tissue ledger within
    /// [`ENERGY_AUDIT_TOLERANCE`] of the cut's dissipation (of the gross flow when nothing was cut), the
    /// device ledger within [`DEVICE_AUDIT_TOLERANCE`] of the gross flow.
    pub fn passes(&self) -> bool {
        self.tissue_residual_rel <= ENERGY_AUDIT_TOLERANCE && self.device_residual_gross_rel <= DEVICE_AUDIT_TOLERANCE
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
    /// No contact with bare healthy wall stretched the media beyond its injury stretch.
    pub wall_stretch_passed: bool,
    /// Every stroke's RMS equilibrium residual stayed within [`EQUILIBRIUM_RESIDUAL_TOLERANCE`].
    pub equilibrium_passed: bool,
    /// Every stroke's two energy ledgers closed ([`EnergyAudit::passes`]).
    pub energy_audit_passed: bool,
}

impl Checks {
    /// Every check passed.
    pub fn passed(&self) -> bool {
        self.clearance_passed && self.wall_pressure_passed && self.wall_not_cut && self.wall_stretch_passed && self.equilibrium_passed && self.energy_audit_passed
    }

    /// Every check passed (before the run decides).
    pub fn all_passed() -> Self {
        Checks { clearance_passed: true, wall_pressure_passed: true, wall_not_cut: true, wall_stretch_passed: true, equilibrium_passed: true, energy_audit_passed: true }
    }
}

/// How one deformable window was discretised and stepped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowReport {
    /// Deposit index (absent for a window of bare wall).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deposit: Option<usize>,
    /// Whether it is a stretch of bare healthy wall (the media alone) the device can reach.
    pub bare_wall: bool,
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
    /// The tissue solver that stepped it (`explicit` or `quasi-static`, the scene's `[cutting] solver`).
    pub solver: &'static str,
    /// The explicit solver's own numbers (absent under the quasi-static solver, which has no
    /// substeps, mass scaling or Mach number).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub explicit: Option<ExplicitWindowReport>,
    /// The quasi-static solver's own numbers (absent under the explicit solver).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quasi_static: Option<crate::plaque::EquilibriumCounters>,
    /// Largest principal stretch away from the cut tips seen in the run.
    pub max_stretch: f64,
    /// Estimated memory, MB.
    #[serde(rename = "memory_MB")]
    pub memory_mb: f64,
}

/// How the explicit solver stepped a window: its mass scaling and substeps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExplicitWindowReport {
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
    /// The media's injury stretch (1 + its failure strain), the limit of `wall_contacts`' stretch.
    pub wall_injury_stretch: f64,
    /// Every contact of a part with bare healthy wall (the media the device reaches away from the
    /// deposits), with the worst it did there.
    pub wall_contacts: Vec<crate::cutting::wall_contacts::WallContact>,
    /// Smallest wall clearance under the contact loads, µm.
    pub min_wall_clearance_um: f64,
    /// Largest per-stroke RMS equilibrium residual.
    pub equilibrium_residual_rel: f64,
    /// Largest per-stroke peak equilibrium residual.
    pub equilibrium_residual_max_rel: f64,
    /// Largest per-stroke energy-audit residual: the larger of the device's and the tissue's ledger,
    /// over the cut's dissipation ([`EnergyAudit::residual_rel`]).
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
        for c in &self.wall_contacts {
            let _ = writeln!(
                s,
                "  bare wall         {} on the {} at s = {:.1} µm (stroke {}): {:.1} kPa, {:.4} mN, stretch {:.3} (injury {:.3}){}",
                c.part.name(),
                c.wall.name(),
                c.station_um,
                c.stroke,
                c.peak_pressure_kpa,
                c.peak_force_mn,
                c.max_stretch,
                self.wall_injury_stretch,
                if c.entered_media { ", cut into the media" } else { "" }
            );
        }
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
        let worst = |f: fn(&EnergyAudit) -> f64| self.per_stroke.iter().map(|p| f(&p.energy_audit)).fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "energy: device      cable {:.3} + feed spring {:.3} = hinges {:.3} + kinetic {:.3} + damping {:.3} + work on the tissue {:.3} nJ (residual {:.3} nJ)",
            e.actuator_work_nj, e.feed_spring_work_nj, e.hinge_energy_change_nj, e.device_kinetic_change_nj, e.device_damping_nj, e.device_work_on_tissue_nj, e.device_residual_nj
        );
        let _ = writeln!(
            s,
            "energy: tissue      tool work {:.3} = elastic {:.3} + kinetic {:.3} + fracture {:.3} + friction {:.3} + solver damping {:.3} + contact projection {:.3} + release {:.3} + unspent chips {:.3} nJ (residual {:.2e} nJ)",
            e.tool_work_on_tissue_nj,
            e.tissue_elastic_change_nj,
            e.tissue_kinetic_change_nj,
            e.fracture_nj,
            e.friction_nj,
            e.tissue_damping_nj,
            e.contact_projection_nj,
            e.tissue_release_nj,
            e.removed_elastic_nj,
            e.tissue_residual_nj
        );
        let _ = writeln!(
            s,
            "energy: coupling    the explicit coupling's one-step lag {:.3} nJ ({:.1} % of the cut's {:.3} nJ), in neither ledger",
            e.coupling_lag_nj,
            100.0 * e.coupling_lag_nj / e.cut_dissipation_nj.max(f64::MIN_POSITIVE),
            e.cut_dissipation_nj
        );
        let _ = writeln!(
            s,
            "energy audit        worst stroke: tissue {:.2e} of the cut (tolerance {}), device {:.2e} of the cut, {:.2e} of the gross flow (tolerance {}): {}",
            worst(|a| a.tissue_residual_rel),
            ENERGY_AUDIT_TOLERANCE,
            worst(|a| a.device_residual_rel),
            worst(|a| a.device_residual_gross_rel),
            DEVICE_AUDIT_TOLERANCE,
            if self.checks.energy_audit_passed { "pass" } else { "FAIL" }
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
    fn the_ledgers_close_over_the_cut_and_the_lag_sits_beside_them() {
        // Device: 40 in (gross), 2.0 net = 1.0 hinges + 0.3 damping + 0.6 on the tissue, 0.1 left.
        // Tissue: 0.9 received = 0.85 fracture + 0.05 friction exactly; the lag 0.6 − 0.9 = −0.3.
        let a = EnergyAudit {
            actuator_work_nj: 2.0,
            actuator_gross_work_nj: 40.0,
            hinge_energy_change_nj: 1.0,
            device_damping_nj: 0.3,
            device_work_on_tissue_nj: 0.6,
            tool_work_on_tissue_nj: 0.9,
            fracture_nj: 0.85,
            friction_nj: 0.05,
            ..EnergyAudit::default()
        }
        .closed();
        assert!((a.device_residual_nj - 0.1).abs() < 1e-12 && a.tissue_residual_nj.abs() < 1e-12, "{a:?}");
        assert!((a.coupling_lag_nj + 0.3).abs() < 1e-12, "{a:?}");
        // Over the cut's 0.9 nJ, not over the 40 nJ that moved.
        assert!((a.device_residual_rel - 0.1 / 0.9).abs() < 1e-12 && (a.residual_rel - a.device_residual_rel).abs() < 1e-15, "{a:?}");
        // The single ledger of before sees device + tissue + lag = −0.2 over 40 + 0.9 + 0.3.
        assert!((a.gross_residual_rel - 0.2 / 41.2).abs() < 1e-12, "{}", a.gross_residual_rel);
        assert!((a.device_residual_gross_rel - 0.1 / 41.2).abs() < 1e-12 && a.passes(), "{a:?}");
    }

    #[test]
    fn a_device_ledger_beyond_5_percent_of_the_gross_flow_or_a_tissue_ledger_beyond_2_percent_of_the_cut_fails_the_run() {
        // 40 nJ gross, a 1 nJ cut: 2.1 nJ unbooked on the device side is 5.1 % of the gross flow.
        let device = EnergyAudit {
            actuator_work_nj: 3.1,
            actuator_gross_work_nj: 40.0,
            device_work_on_tissue_nj: 1.0,
            tool_work_on_tissue_nj: 1.0,
            fracture_nj: 1.0,
            ..EnergyAudit::default()
        }
        .closed();
        assert!(device.device_residual_gross_rel > DEVICE_AUDIT_TOLERANCE && !device.passes(), "{device:?}");
        // 0.03 nJ of a 1 nJ cut unbooked on the tissue side: 3 %, though only 0.07 % of the gross.
        let tissue = EnergyAudit {
            actuator_work_nj: 1.0,
            actuator_gross_work_nj: 40.0,
            device_work_on_tissue_nj: 1.0,
            tool_work_on_tissue_nj: 1.03,
            fracture_nj: 1.0,
            ..EnergyAudit::default()
        }
        .closed();
        assert!(tissue.device_residual_nj.abs() < 1e-12 && (tissue.tissue_residual_rel - 0.03).abs() < 1e-9 && !tissue.passes(), "{tissue:?}");
        let checks = Checks { energy_audit_passed: tissue.passes(), ..Checks::all_passed() };
        assert!(!checks.passed());
    }

    #[test]
    fn below_the_floor_the_residuals_are_taken_over_the_gross_flow() {
        let a = EnergyAudit {
            actuator_work_nj: 0.1,
            actuator_gross_work_nj: 40.0,
            device_damping_nj: 0.05,
            fracture_nj: 0.5 * CUT_DISSIPATION_FLOOR_NJ,
            tool_work_on_tissue_nj: 0.05,
            ..EnergyAudit::default()
        }
        .closed();
        let gross = 40.0 + 0.05 + 0.05;
        assert!((a.residual_scale_nj - gross).abs() < 1e-12, "{a:?}");
        assert!((a.device_residual_rel - 0.05 / gross).abs() < 1e-12, "{a:?}");
    }
}
