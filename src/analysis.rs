//! The `analyze` report: topology, design, neutral pose, the quasi-static path and the inverse
//! static analysis, strung together from stages 1-3. Serialisable to JSON; printable as tables
//! and CSV.

use std::fmt::Write as _;

use nalgebra::Vector2;
use serde::Serialize;

use crate::design::StiffnessSource;
use crate::energy;
use crate::error::StaticsError;
use crate::kinematics::{instant_centre_p31, instant_centre_p41, AssemblyRange, Linkage};
use crate::statics::{self, HingeSet};
use crate::topology::{enumerate_six_link_one_dof_chains, ChainType, KinematicChain};
use crate::units;

/// What to analyse.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeOptions {
    /// First Δu of the path, µm.
    pub du_min_um: f64,
    /// Last Δu of the path, µm.
    pub du_max_um: f64,
    /// Number of path samples (≥ 2).
    pub steps: usize,
    /// (F_m in mN, Δu in µm) pairs for the inverse static analysis.
    pub isa_pairs: Vec<(f64, f64)>,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions { du_min_um: -20.0, du_max_um: 0.0, steps: 21, isa_pairs: vec![(1.2, -3.71)] }
    }
}

/// Topology section.
#[derive(Debug, Clone, Serialize)]
pub struct TopologyReport {
    /// Links ℓ.
    pub links: usize,
    /// Pairs m.
    pub pairs: usize,
    /// Grübler-Kutzbach mobility.
    pub mobility: i64,
    /// Independent loops (eq. 13).
    pub independent_loops: i64,
    /// Stephenson or Watt.
    pub chain_type: ChainType,
    /// Adjacency matrix rows.
    pub adjacency: Vec<Vec<u8>>,
    /// Incidence matrix rows (links × pairs).
    pub incidence: Vec<Vec<u8>>,
    /// Types of all six-link one-DOF chains.
    pub six_link_one_dof_chains: Vec<ChainType>,
}

/// Design section.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    /// ζ from the sides c, d, e, deg (the value used).
    pub zeta_deg: f64,
    /// ζ printed in the file, deg.
    pub zeta_listed_deg: Option<f64>,
    /// FN, µm.
    pub p_um: f64,
    /// Whether p was synthesised from P31N ∥ x.
    pub p_synthesised: bool,
    /// Hinge stiffness, N·m/rad.
    #[serde(rename = "k_Nm_per_rad")]
    pub k_nm_per_rad: f64,
    /// Where k came from.
    pub k_source: StiffnessSource,
    /// Beam length implied by k (or given), µm.
    pub hinge_length_um: f64,
    /// Assembling range of Δu.
    pub range: AssemblyRange,
}

/// The neutral pose.
#[derive(Debug, Clone, Serialize)]
pub struct NeutralReport {
    /// Tip N, µm.
    pub tip_um: [f64; 2],
    /// P31, µm.
    pub p31_um: Option<[f64; 2]>,
    /// P41, µm.
    pub p41_um: Option<[f64; 2]>,
    /// ρ_k (eq. 36), dimensionless (tip travel per slider travel).
    pub rho_k: f64,
    /// Angle of v_N from the y axis (the wall), deg.
    pub tip_velocity_wall_angle_deg: f64,
    /// Joints M0, M, F, B, A, A0, µm.
    pub joints_um: Vec<(String, [f64; 2])>,
    /// α, β, γ, δ, χ in deg.
    pub angles_deg: [f64; 5],
}

/// One sample of the quasi-static path.
#[derive(Debug, Clone, Serialize)]
pub struct PathRow {
    /// Slider displacement, µm.
    pub du_um: f64,
    /// Tip N, µm.
    pub tip_um: [f64; 2],
    /// N − N(0), µm.
    pub tip_disp_um: [f64; 2],
    /// ρ_k (eq. 36), dimensionless (tip travel per slider travel).
    pub rho_k: f64,
    /// Angle of v_N from the wall (y), deg.
    pub tip_velocity_wall_angle_deg: f64,
    /// Input force holding the pose, six hinges (the compliant device), mN.
    #[serde(rename = "input_force_mN")]
    pub input_force_mn: f64,
    /// Input force with the seed's five ISA hinges, mN.
    #[serde(rename = "input_force_5_hinges_mN")]
    pub input_force_5_mn: f64,
    /// U_R, six hinges (eq. 4), nJ (= mN·µm).
    pub elastic_energy_nj: f64,
    /// ρ with the elastic energy (eq. 30), six hinges.
    pub rho_energy: Option<f64>,
    /// Largest hinge bending stress of the beam model, MPa.
    pub max_hinge_stress_mpa: f64,
    /// Hinge rotations [M0, M, F, A, A0, B], deg.
    pub hinge_rotations_deg: [f64; 6],
}

/// One inverse-static result.
#[derive(Debug, Clone, Serialize)]
pub struct IsaRow {
    /// Input force, mN.
    #[serde(rename = "force_mN")]
    pub force_mn: f64,
    /// Slider displacement, µm.
    pub du_um: f64,
    /// 5 or 6.
    pub hinges: usize,
    /// Identified stiffness, N·m/rad.
    #[serde(rename = "k_Nm_per_rad")]
    pub k_nm_per_rad: f64,
    /// Reactions.
    pub reactions: statics::Reactions,
}

/// Energy balance over the path.
#[derive(Debug, Clone, Serialize)]
pub struct EnergyCheck {
    /// Δu at the end of the integration, µm.
    pub du_um: f64,
    /// ∫ F_m d(−u) by Simpson, nJ.
    pub input_work_nj: f64,
    /// U_R at that Δu, nJ.
    pub elastic_energy_nj: f64,
    /// ½ F_m |Δu| (seed Figure 13), nJ.
    pub clapeyron_work_nj: f64,
}

/// The whole `analyze` report.
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisReport {
    /// `"prbm"` (the compliant mechanism's report, [`crate::cm::CmAnalysisReport`], says `"cm"`).
    pub model: &'static str,
    /// FN, µm (also in `design`).
    pub p_um: f64,
    /// Topology.
    pub topology: TopologyReport,
    /// Design.
    pub design: DesignReport,
    /// Neutral pose.
    pub neutral: NeutralReport,
    /// Path.
    pub path: Vec<PathRow>,
    /// Inverse static analysis.
    pub isa: Vec<IsaRow>,
    /// Energy balance at the far end of the path.
    pub energy_check: EnergyCheck,
    /// Yield range of silicon for the stress column, MPa.
    pub silicon_strength_mpa: (f64, f64),
}

fn pt(p: nalgebra::Point2<f64>) -> [f64; 2] {
    [p.x, p.y]
}

fn wall_angle_deg(v: Vector2<f64>) -> f64 {
    v.x.atan2(v.y.abs()).to_degrees()
}

fn topology_report() -> TopologyReport {
    let chain = KinematicChain::lancet();
    let rows = |m: nalgebra::DMatrix<u8>| (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect();
    TopologyReport {
        links: chain.link_count(),
        pairs: chain.pair_count(),
        mobility: chain.mobility(),
        independent_loops: chain.independent_loops(),
        chain_type: chain.classify(),
        adjacency: rows(chain.adjacency_matrix()),
        incidence: rows(chain.incidence_matrix()),
        six_link_one_dof_chains: enumerate_six_link_one_dof_chains().iter().map(KinematicChain::classify).collect(),
    }
}

/// One path sample.
///
/// # Errors
/// Outside the assembling range.
pub fn path_row(linkage: &Linkage, du_um: f64, tip0: nalgebra::Point2<f64>) -> Result<PathRow, StaticsError> {
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let zero = Vector2::zeros();
    let pose = linkage.pose(du_um)?;
    let rot = linkage.hinge_rotations(&pose.angles);
    let rho_k = linkage.rho_k(du_um)?;
    let f6 = statics::virtual_work_input_force(linkage, du_um, k, zero, HingeSet::Six)?;
    let f5 = statics::virtual_work_input_force(linkage, du_um, k, zero, HingeSet::Five)?;
    let u_r = energy::prbm_energy(&rot, k, HingeSet::Six);
    let disp = pose.n - tip0;
    let stress = rot.iter().map(|&r| energy::hinge_bending_stress_mpa(&linkage.design.hinges, r)).fold(0.0, f64::max);
    Ok(PathRow {
        du_um,
        tip_um: pt(pose.n),
        tip_disp_um: [disp.x, disp.y],
        rho_k,
        tip_velocity_wall_angle_deg: wall_angle_deg(linkage.tip_velocity(du_um, 1.0)?),
        input_force_mn: f6,
        input_force_5_mn: f5,
        elastic_energy_nj: u_r,
        rho_energy: energy::rho_with_energy(rho_k, u_r, f6, disp.norm()),
        max_hinge_stress_mpa: stress,
        hinge_rotations_deg: rot.map(f64::to_degrees),
    })
}

/// Runs the whole analysis.
///
/// # Errors
/// A path sample or ISA pair outside the assembling range, or a singular ISA (Δu = 0).
pub fn analyze(linkage: &Linkage, opts: &AnalyzeOptions) -> Result<AnalysisReport, StaticsError> {
    let d = &linkage.design;
    let k = d.hinges.k_mn_um_per_rad;
    let neutral_pose = linkage.pose(0.0)?;
    let a = &neutral_pose.angles;
    let neutral = NeutralReport {
        tip_um: pt(neutral_pose.n),
        p31_um: instant_centre_p31(&neutral_pose).map(pt),
        p41_um: instant_centre_p41(&neutral_pose).map(pt),
        rho_k: linkage.rho_k(0.0)?,
        tip_velocity_wall_angle_deg: wall_angle_deg(linkage.tip_velocity(0.0, 1.0)?),
        joints_um: [
            ("M0", neutral_pose.m0),
            ("M", neutral_pose.m),
            ("F", neutral_pose.f),
            ("B", neutral_pose.b),
            ("A", neutral_pose.a),
            ("A0", neutral_pose.a0),
            ("N", neutral_pose.n),
        ]
        .iter()
        .map(|(n, p)| (n.to_string(), pt(*p)))
        .collect(),
        angles_deg: [a.alpha, a.beta, a.gamma, a.delta, a.chi].map(f64::to_degrees),
    };
    let steps = opts.steps.max(2);
    let path = (0..steps)
        .map(|i| {
            let du = opts.du_max_um + (opts.du_min_um - opts.du_max_um) * i as f64 / (steps - 1) as f64;
            path_row(linkage, du, neutral_pose.n)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut isa = Vec::new();
    for &(force, du) in &opts.isa_pairs {
        for hinges in [HingeSet::Five, HingeSet::Six] {
            let fb = statics::inverse_static_stiffness(linkage, du, force, Vector2::zeros(), hinges)?;
            isa.push(IsaRow { force_mn: force, du_um: du, hinges: hinges.count(), k_nm_per_rad: units::mn_um_to_nm_per_rad(fb.k_mn_um_per_rad), reactions: fb.reactions });
        }
    }
    let du_end = if opts.du_min_um.abs() >= opts.du_max_um.abs() { opts.du_min_um } else { opts.du_max_um };
    let f_end = statics::virtual_work_input_force(linkage, du_end, k, Vector2::zeros(), HingeSet::Six)?;
    let energy_check = EnergyCheck {
        du_um: du_end,
        input_work_nj: energy::input_work(linkage, du_end, k, Vector2::zeros(), HingeSet::Six, 200)?,
        elastic_energy_nj: energy::prbm_energy_at(linkage, du_end, k, HingeSet::Six)?,
        clapeyron_work_nj: energy::clapeyron_work(f_end, du_end),
    };
    Ok(AnalysisReport {
        model: "prbm",
        p_um: linkage.p_um,
        topology: topology_report(),
        design: DesignReport {
            zeta_deg: d.zeta_rad.to_degrees(),
            zeta_listed_deg: d.zeta_listed_rad.map(f64::to_degrees),
            p_um: linkage.p_um,
            p_synthesised: linkage.p_synthesised,
            k_nm_per_rad: units::mn_um_to_nm_per_rad(k),
            k_source: d.hinges.source,
            hinge_length_um: d.hinges.length_um,
            range: linkage.range,
        },
        neutral,
        path,
        isa,
        energy_check,
        silicon_strength_mpa: energy::SILICON_STRENGTH_RANGE_MPA,
    })
}

impl AnalysisReport {
    /// Human-readable tables, every number with its unit.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let t = &self.topology;
        let _ = writeln!(
            s,
            "Topology: {} links, {} pairs, mobility {}, {} independent loops, {:?} chain (six-link one-DOF chains: {:?})",
            t.links, t.pairs, t.mobility, t.independent_loops, t.chain_type, t.six_link_one_dof_chains
        );
        let d = &self.design;
        let _ = writeln!(
            s,
            "Design: ζ = {:.4} deg from c, d, e (printed {}), p = FN = {:.3} µm ({}), k = {:.4e} N·m/rad ({:?}, hinge length {:.2} µm)",
            d.zeta_deg,
            d.zeta_listed_deg.map_or("-".into(), |z| format!("{z:.1} deg")),
            d.p_um,
            if d.p_synthesised { "synthesised: P31N ∥ x" } else { "given" },
            d.k_nm_per_rad,
            d.k_source,
            d.hinge_length_um
        );
        let _ = writeln!(
            s,
            "Assembles for Δu ∈ [{:.3}, {:.3}] µm (limited by loop {} below, loop {} above)",
            d.range.du_min_um, d.range.du_max_um, d.range.limit_min, d.range.limit_max
        );
        let n = &self.neutral;
        let fmt = |p: Option<[f64; 2]>| p.map_or("at infinity".to_string(), |p| format!("({:.3}, {:.3}) µm", p[0], p[1]));
        let _ = writeln!(
            s,
            "Neutral: tip N = ({:.3}, {:.3}) µm, P31 = {}, P41 = {}, ρ_k = {:.4}, v_N is {:.2e} deg from the wall",
            n.tip_um[0],
            n.tip_um[1],
            fmt(n.p31_um),
            fmt(n.p41_um),
            n.rho_k,
            n.tip_velocity_wall_angle_deg
        );
        let _ = writeln!(
            s,
            "\n{:>9} {:>11} {:>11} {:>10} {:>10} {:>7} {:>9} {:>11} {:>11} {:>10} {:>11}",
            "Δu [µm]", "N_x [µm]", "N_y [µm]", "ΔN_x [µm]", "ΔN_y [µm]", "ρ_k", "wall[deg]", "F_m6 [mN]", "F_m5 [mN]", "U_R [nJ]", "σmax [MPa]"
        );
        for r in &self.path {
            let _ = writeln!(
                s,
                "{:>9.3} {:>11.4} {:>11.4} {:>10.4} {:>10.4} {:>7.4} {:>9.3} {:>11.5} {:>11.5} {:>10.5} {:>11.1}",
                r.du_um,
                r.tip_um[0],
                r.tip_um[1],
                r.tip_disp_um[0],
                r.tip_disp_um[1],
                r.rho_k,
                r.tip_velocity_wall_angle_deg,
                r.input_force_mn,
                r.input_force_5_mn,
                r.elastic_energy_nj,
                r.max_hinge_stress_mpa
            );
        }
        if !self.isa.is_empty() {
            let _ = writeln!(s, "\nInverse static analysis (section 2.11):\n{:>10} {:>9} {:>7} {:>16}", "F_m [mN]", "Δu [µm]", "hinges", "k [N·m/rad]");
            for r in &self.isa {
                let _ = writeln!(s, "{:>10.4} {:>9.3} {:>7} {:>16.4e}", r.force_mn, r.du_um, r.hinges, r.k_nm_per_rad);
            }
        }
        let e = &self.energy_check;
        let _ = writeln!(
            s,
            "\nEnergy at Δu = {:.3} µm: ∫F_m d(−u) = {:.6} nJ, U_R = {:.6} nJ, ½F_m|Δu| = {:.6} nJ",
            e.du_um, e.input_work_nj, e.elastic_energy_nj, e.clapeyron_work_nj
        );
        s
    }

    /// The path as CSV with a unit in every header.
    pub fn path_csv(&self) -> String {
        let mut s = String::from("du_um,tip_x_um,tip_y_um,tip_disp_x_um,tip_disp_y_um,rho_k,tip_velocity_wall_angle_deg,input_force_mN,input_force_5_hinges_mN,elastic_energy_nJ,rho_energy,max_hinge_stress_MPa\n");
        for r in &self.path {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                r.du_um,
                r.tip_um[0],
                r.tip_um[1],
                r.tip_disp_um[0],
                r.tip_disp_um[1],
                r.rho_k,
                r.tip_velocity_wall_angle_deg,
                r.input_force_mn,
                r.input_force_5_mn,
                r.elastic_energy_nj,
                r.rho_energy.map_or(String::new(), |v| v.to_string()),
                r.max_hinge_stress_mpa
            );
        }
        s
    }
}
