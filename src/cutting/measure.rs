//! Measurements accumulated over a stroke and over the run: peaks, removal, debris, the
//! quasi-static equilibrium residual and the energy ledger.

use crate::cutting::summary::{DebrisPiece, DebrisReport, EnergyAudit, StrokeSummary};
use crate::units;

/// Running RMS and peak of F_sim − F_vw over a stroke.
#[derive(Debug, Default, Clone)]
pub struct ResidualAccumulator {
    sum_sq: f64,
    n: usize,
    peak_residual: f64,
    peak_force: f64,
}

impl ResidualAccumulator {
    /// Adds one step: simulated and virtual-work force, mN.
    pub fn push(&mut self, sim_mn: f64, vw_mn: f64) {
        let r = sim_mn - vw_mn;
        self.sum_sq += r * r;
        self.n += 1;
        self.peak_residual = self.peak_residual.max(r.abs());
        self.peak_force = self.peak_force.max(vw_mn.abs());
    }

    /// (RMS / peak force, peak residual / peak force). The floor of 1 µN keeps an idle stroke
    /// finite.
    pub fn relative(&self) -> (f64, f64) {
        let scale = self.peak_force.max(1e-3);
        ((self.sum_sq / self.n.max(1) as f64).sqrt() / scale, self.peak_residual / scale)
    }
}

/// Cumulative energy accounts of the whole system, nJ (states are current values).
///
/// Two ledgers share it (see [`EnergyAudit`]): the device's (cable, feed spring, hinges, the
/// mechanism's and the head's kinetic energy and damping, and the work the device does on the
/// tissue as its bodies feel the tissue's loads) and the tissue's (the work its tools do on it, as
/// the tissue receives it, and where that went).
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct Ledger {
    /// ∫ F_m d(−u).
    pub actuator_work: f64,
    /// The positive part of it: the energy the cable put in.
    pub actuator_gross_work: f64,
    /// Work of the apposition spring on the head.
    pub feed_spring_work: f64,
    /// Hinge energy U_R (state).
    pub hinge_energy: f64,
    /// Kinetic energy of the mechanism and the head (state).
    pub device_kinetic: f64,
    /// Damping of the medium and of the head.
    pub device_damping: f64,
    /// Work done on the tissue as the device feels it: minus the work of the tissue's loads on the
    /// links (the loads of the last tissue step, over this Rapier step's motion) and on the head.
    pub device_work_on_tissue: f64,
    /// Work of the tools on the tissue as the tissue receives it (its loads over this step's tool
    /// motion).
    pub tool_work_on_tissue: f64,
    /// Tissue elastic energy (state).
    pub tissue_elastic: f64,
    /// Tissue kinetic energy (state).
    pub tissue_kinetic: f64,
    /// Elastic and kinetic energy removed with the chips and not spent on fracture.
    pub removed_elastic: f64,
    /// Fracture energy.
    pub fracture: f64,
    /// Friction.
    pub friction: f64,
    /// The tissue solver's damping (mass-proportional and Kelvin–Voigt).
    pub tissue_damping: f64,
    /// The tissue's contact and tie projections beyond friction and fracture.
    pub contact_projection: f64,
    /// The quasi-static solver's release after a chip's removal (its regularised snap).
    pub tissue_release: f64,
}

impl Ledger {
    /// The audit of the change from `start` to `self`.
    pub fn audit_since(&self, start: &Ledger) -> EnergyAudit {
        let d = |f: fn(&Ledger) -> f64| f(self) - f(start);
        EnergyAudit {
            actuator_work_nj: d(|l| l.actuator_work),
            actuator_gross_work_nj: d(|l| l.actuator_gross_work),
            feed_spring_work_nj: d(|l| l.feed_spring_work),
            hinge_energy_change_nj: d(|l| l.hinge_energy),
            device_kinetic_change_nj: d(|l| l.device_kinetic),
            device_damping_nj: d(|l| l.device_damping),
            device_work_on_tissue_nj: d(|l| l.device_work_on_tissue),
            tool_work_on_tissue_nj: d(|l| l.tool_work_on_tissue),
            tissue_elastic_change_nj: d(|l| l.tissue_elastic),
            tissue_kinetic_change_nj: d(|l| l.tissue_kinetic),
            removed_elastic_nj: d(|l| l.removed_elastic),
            fracture_nj: d(|l| l.fracture),
            friction_nj: d(|l| l.friction),
            tissue_damping_nj: d(|l| l.tissue_damping),
            contact_projection_nj: d(|l| l.contact_projection),
            tissue_release_nj: d(|l| l.tissue_release),
            ..EnergyAudit::default()
        }
        .closed()
    }
}

/// What one stroke accumulates as it runs.
#[derive(Debug, Clone)]
pub struct StrokeAccumulator {
    /// 0-based stroke.
    pub stroke: u32,
    /// Simulated time at its start, s.
    pub start_time_s: f64,
    /// Ledger at its start.
    pub start_ledger: Ledger,
    /// Area removed, µm².
    pub removed_area_um2: f64,
    /// Deepest cut, µm.
    pub depth_of_cut_um: f64,
    /// Pieces that broke free.
    pub debris: Vec<DebrisPiece>,
    /// Peaks, mN and kPa.
    pub peak_tip_mn: f64,
    /// Peak blade force, mN.
    pub peak_blade_mn: f64,
    /// Peak actuator force, mN.
    pub peak_input_mn: f64,
    /// Peak wall pressure, kPa.
    pub peak_wall_kpa: f64,
    /// Equilibrium residual.
    pub residual: ResidualAccumulator,
    /// Materials cut.
    pub materials_cut: Vec<String>,
    /// Deepest Δu reached, µm.
    pub du_reached_um: f64,
    /// Whether the cable hit its limit.
    pub force_limited: bool,
}

impl StrokeAccumulator {
    /// A stroke starting at `time_s` with the ledger at `ledger`.
    pub fn new(stroke: u32, time_s: f64, ledger: Ledger) -> StrokeAccumulator {
        StrokeAccumulator {
            stroke,
            start_time_s: time_s,
            start_ledger: ledger,
            removed_area_um2: 0.0,
            depth_of_cut_um: 0.0,
            debris: Vec::new(),
            peak_tip_mn: 0.0,
            peak_blade_mn: 0.0,
            peak_input_mn: 0.0,
            peak_wall_kpa: 0.0,
            residual: ResidualAccumulator::default(),
            materials_cut: Vec::new(),
            du_reached_um: 0.0,
            force_limited: false,
        }
    }

    /// Notes that `material` was cut.
    pub fn cut(&mut self, material: &str) {
        if !self.materials_cut.iter().any(|m| m == material) {
            self.materials_cut.push(material.to_string());
        }
    }

    /// The stroke's summary, closed at `time_s` with the ledger at `ledger`.
    pub fn finish(&self, time_s: f64, ledger: &Ledger, width_um: f64) -> StrokeSummary {
        let (rms, max) = self.residual.relative();
        let duration_s = (time_s - self.start_time_s).max(f64::MIN_POSITIVE);
        let volume = self.removed_area_um2 * width_um;
        StrokeSummary {
            stroke: self.stroke,
            removed_area_um2: self.removed_area_um2,
            removed_volume_um3: volume,
            depth_of_cut_um: self.depth_of_cut_um,
            removal_rate_mm3_per_min: units::um3_per_s_to_mm3_per_min(volume / duration_s),
            debris: DebrisReport::of(&self.debris),
            peak_tip_force_mn: self.peak_tip_mn,
            peak_blade_force_mn: self.peak_blade_mn,
            peak_input_force_mn: self.peak_input_mn,
            wall_pressure_peak_kpa: self.peak_wall_kpa,
            equilibrium_residual_rel: rms,
            equilibrium_residual_max_rel: max,
            energy_audit: ledger.audit_since(&self.start_ledger),
            materials_cut: self.materials_cut.clone(),
            du_reached_um: self.du_reached_um,
            force_limited: self.force_limited,
            shortfall_um: 0.0,
            stopped_short_reason: None,
        }
    }
}
