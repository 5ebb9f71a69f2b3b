//! The `analyze --model cm` report: the PRBM report's sections (topology, design, neutral pose,
//! inverse statics) beside the compliant mechanism's quasi-static path, its flexures, the seed's
//! k_FEA procedure, the force-transmission cases of Table 3, the stress at 5.4 mN and the first
//! natural frequencies of both models.

use std::fmt::Write as _;

use nalgebra::Vector2;
use serde::Serialize;

use crate::analysis::{self, AnalysisReport, AnalyzeOptions, DesignReport, EnergyCheck, IsaRow, NeutralReport, PathRow, TopologyReport};
use crate::cm::chain::CmModel;
use crate::cm::energy::{evaluate, k_fea, rho_at_neutral, secant_rho, seed_kfea_forces_mn, CmPoint, KFeaSample};
use crate::cm::modes::{cm_modes_hz, prbm_modes_hz};
use crate::cm::statics::{solve, CmSolution, Loads};
use crate::cm::CmError;
use crate::design::flexures::{BeamShape, Bulge, Discretisation, HINGE_NAMES};
use crate::kinematics::Linkage;
use crate::sim::config::LancetConfig;
use crate::units;

/// One flexure as built.
#[derive(Debug, Clone, Serialize)]
pub struct FlexureReport {
    /// Hinge name.
    pub hinge: &'static str,
    /// In-plane width, µm.
    pub width_um: f64,
    /// Thickness, µm.
    pub thickness_um: f64,
    /// Young's modulus, MPa.
    #[serde(rename = "youngs_modulus_MPa")]
    pub youngs_modulus_mpa: f64,
    /// Arc radius, µm (`None`: straight).
    pub radius_um: Option<f64>,
    /// Subtended angle, deg (`None`: straight).
    pub subtended_angle_deg: Option<f64>,
    /// Axis length, µm.
    pub length_um: f64,
    /// Eq. (1) k = E I/L, N·m/rad (a consequence of the geometry).
    #[serde(rename = "eq1_k_Nm_per_rad")]
    pub eq1_k_nm_per_rad: f64,
    /// Direction of the chord (first link's end → second's), deg from x.
    pub chord_deg: f64,
    /// Direction of the symmetry axis (centre of curvature → midpoint), deg from x.
    pub axis_deg: f64,
    /// Orientation offset from the default convention, deg.
    pub orientation_deg: f64,
    /// Bulge side.
    pub bulge: Bulge,
    /// Elements of the chain.
    pub segments: usize,
    /// Joint placement.
    pub discretisation: Discretisation,
    /// Stress-concentration factor.
    pub stress_concentration: f64,
    /// Distance from the pivot to the beam's ends, µm.
    pub reach_um: f64,
}

/// One sample of the CM's quasi-static path, with the PRBM's sample at the same Δu.
#[derive(Debug, Clone, Serialize)]
pub struct CmPathRow {
    /// Slider displacement, µm.
    pub du_um: f64,
    /// Tip N, µm.
    pub tip_um: [f64; 2],
    /// N − N(0), µm.
    pub tip_disp_um: [f64; 2],
    /// |Δu|/|ΔN| (the seed's Table 3 ρ); at Δu = 0 its limit.
    pub rho: f64,
    /// Input force holding the pose, mN.
    #[serde(rename = "input_force_mN")]
    pub input_force_mn: f64,
    /// Links' relative rotations [M0, M, F, A, A0, B], deg.
    pub hinge_rotations_deg: [f64; 6],
    /// Axis drift per hinge, µm.
    pub axis_drift_um: [[f64; 2]; 6],
    /// |δ| per hinge, µm.
    pub axis_drift_magnitude_um: [f64; 6],
    /// U_E, eq. (5), nJ.
    #[serde(rename = "U_E_nJ")]
    pub u_e_nj: f64,
    /// U_O = U_FEA, nJ.
    #[serde(rename = "U_O_nJ")]
    pub u_o_nj: f64,
    /// U_R, eq. (4), nJ.
    #[serde(rename = "U_R_nJ")]
    pub u_r_nj: f64,
    /// ½ Σ F₂₁·δ with the CM's own beam forces, nJ.
    #[serde(rename = "U_E_cm_forces_nJ")]
    pub u_e_cm_forces_nj: f64,
    /// Peak stress per hinge, MPa.
    #[serde(rename = "stress_MPa")]
    pub stress_mpa: [f64; 6],
    /// The PRBM at the same Δu.
    pub prbm: PathRow,
}

/// A static load case of the seed's Table 3 or section 2.14.
#[derive(Debug, Clone, Serialize)]
pub struct LoadCase {
    /// Input force, mN.
    #[serde(rename = "input_force_mN")]
    pub input_force_mn: f64,
    /// Force on the tip, mN.
    #[serde(rename = "tip_force_mN")]
    pub tip_force_mn: [f64; 2],
    /// Slider displacement reached, µm.
    pub du_um: f64,
    /// Tip displacement, µm.
    pub tip_disp_um: [f64; 2],
    /// |Δu|/|ΔN|.
    pub rho: Option<f64>,
    /// Peak stress per hinge, MPa.
    #[serde(rename = "stress_MPa")]
    pub stress_mpa: [f64; 6],
    /// Axis drift per hinge, µm.
    pub axis_drift_um: [[f64; 2]; 6],
}

/// ∫ F_m d(−u) against U_O on the static path.
#[derive(Debug, Clone, Serialize)]
pub struct CmEnergyCheck {
    /// End of the path, µm.
    pub du_um: f64,
    /// Composite Simpson over the static path's input force, nJ.
    pub input_work_nj: f64,
    /// U_O there, nJ.
    pub strain_energy_nj: f64,
    /// Simpson intervals.
    pub intervals: usize,
}

/// The whole `analyze --model cm` report.
#[derive(Debug, Clone, Serialize)]
pub struct CmAnalysisReport {
    /// `"cm"`.
    pub model: &'static str,
    /// FN, µm.
    pub p_um: f64,
    /// Topology (as the PRBM report).
    pub topology: TopologyReport,
    /// Design (as the PRBM report).
    pub design: DesignReport,
    /// The PRBM's neutral pose.
    pub neutral: NeutralReport,
    /// The flexures as built.
    pub flexures: Vec<FlexureReport>,
    /// The CM's path, with the PRBM's rows beside.
    pub path: Vec<CmPathRow>,
    /// The PRBM's inverse static analysis.
    pub isa: Vec<IsaRow>,
    /// The PRBM's energy balance.
    pub energy_check: EnergyCheck,
    /// The CM's energy balance on its static path.
    pub energy_check_cm: CmEnergyCheck,
    /// k_FEA by the seed's procedure (section 3), N·m/rad.
    #[serde(rename = "k_fea_Nm_per_rad")]
    pub k_fea_nm_per_rad: f64,
    /// Its 20 samples.
    pub k_fea_samples: Vec<KFeaSample>,
    /// The CM's first three natural frequencies (input free), Hz.
    #[serde(rename = "first_modes_Hz")]
    pub first_modes_hz: Vec<f64>,
    /// The PRBM's (one degree of freedom: one mode), Hz.
    #[serde(rename = "prbm_first_modes_Hz")]
    pub prbm_first_modes_hz: Vec<f64>,
    /// Table 3 row 1: F_m = 1.2 mN.
    pub table3_force: LoadCase,
    /// Table 3 row 2: F_m = 1.2 mN with 0.41 mN on the tip along +y (the isometric case).
    pub table3_isometric: LoadCase,
    /// Section 2.14: F_m = 5.4 mN.
    pub stress_case: LoadCase,
    /// Yield range of silicon, MPa.
    pub silicon_strength_mpa: (f64, f64),
}

fn flexure_reports(model: &CmModel) -> Vec<FlexureReport> {
    let deg = |v: Vector2<f64>| v.y.atan2(v.x).to_degrees();
    model
        .beams
        .iter()
        .map(|b| {
            let f = &b.flexure;
            let (radius_um, subtended_angle_deg) = match f.shape {
                BeamShape::Arc { radius_um, subtended_angle_rad } => (Some(radius_um), Some(subtended_angle_rad.to_degrees())),
                BeamShape::Straight { .. } => (None, None),
            };
            FlexureReport {
                hinge: HINGE_NAMES[b.hinge],
                width_um: f.width_um,
                thickness_um: f.thickness_um,
                youngs_modulus_mpa: f.youngs_modulus_mpa,
                radius_um,
                subtended_angle_deg,
                length_um: f.length_um(),
                eq1_k_nm_per_rad: units::mn_um_to_nm_per_rad(f.eq1_stiffness_mn_um_per_rad()),
                chord_deg: deg(b.chord_dir),
                axis_deg: deg(b.axis_dir),
                orientation_deg: f.orientation_rad.to_degrees(),
                bulge: f.bulge,
                segments: f.segments,
                discretisation: f.discretisation,
                stress_concentration: f.stress_concentration,
                reach_um: f.reach_um(),
            }
        })
        .collect()
}

fn path_row(linkage: &Linkage, p: &CmPoint, rho: f64, tip0: nalgebra::Point2<f64>) -> Result<CmPathRow, CmError> {
    let e = &p.energies;
    Ok(CmPathRow {
        du_um: p.du_um,
        tip_um: p.tip_um,
        tip_disp_um: p.tip_disp_um,
        rho,
        input_force_mn: p.input_force_mn,
        hinge_rotations_deg: p.hinge_rotations_deg,
        axis_drift_um: p.axis_drift_um,
        axis_drift_magnitude_um: p.axis_drift_um.map(|d| d[0].hypot(d[1])),
        u_e_nj: e.u_e_nj,
        u_o_nj: e.u_o_nj,
        u_r_nj: e.u_r_nj,
        u_e_cm_forces_nj: e.u_e_cm_forces_nj,
        stress_mpa: p.stress_mpa,
        prbm: analysis::path_row(linkage, p.du_um, tip0)?,
    })
}

/// A static load case by force.
fn load_case(linkage: &Linkage, model: &CmModel, force_mn: f64, tip_force_mn: Vector2<f64>) -> Result<LoadCase, CmError> {
    let sol = solve(model, Loads::force(force_mn).with_tip_force(tip_force_mn), None)?;
    let p = evaluate(linkage, model, &sol)?;
    Ok(LoadCase {
        input_force_mn: force_mn,
        tip_force_mn: [tip_force_mn.x, tip_force_mn.y],
        du_um: p.du_um,
        tip_disp_um: p.tip_disp_um,
        rho: secant_rho(&p),
        stress_mpa: p.stress_mpa,
        axis_drift_um: p.axis_drift_um,
    })
}

/// ∫ F_m d(−u) from 0 to `du_end` over the static path by composite Simpson with `intervals`
/// (made even) intervals, nJ; and the path's end solution.
///
/// # Errors
/// As [`solve`].
pub fn input_work_nj(model: &CmModel, du_end_um: f64, intervals: usize) -> Result<(f64, CmSolution), CmError> {
    let n = intervals.max(2).div_ceil(2) * 2;
    let h = du_end_um / n as f64;
    let mut sum = 0.0;
    let mut prev: Option<CmSolution> = None;
    for i in 0..=n {
        let sol = solve(model, Loads::displacement(h * i as f64), prev.as_ref())?;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * sol.input_force_mn;
        prev = Some(sol);
    }
    let end = prev.ok_or(CmError::NoConvergence { what: "empty path".into() })?;
    // `+ 0.0` turns the −0.0 of an empty path into 0.0.
    Ok((-sum * h / 3.0 + 0.0, end))
}

/// Runs the CM analysis beside the PRBM's: the path at `opts`' Δu samples, the seed's k_FEA,
/// Table 3's two force cases, the stress at 5.4 mN, the modes. Masses and link width from `config`.
///
/// # Errors
/// [`CmError`] from the PRBM analysis, the static solves or the modes.
pub fn analyze_cm(linkage: &Linkage, opts: &AnalyzeOptions, config: &LancetConfig) -> Result<CmAnalysisReport, CmError> {
    let prbm: AnalysisReport = analysis::analyze(linkage, opts)?;
    let model = CmModel::new(linkage, &linkage.design.flexures, config)?;
    let tip0 = model.pose0.n;
    let steps = opts.steps.max(2);
    let mut prev: Option<CmSolution> = None;
    let mut path = Vec::with_capacity(steps);
    for i in 0..steps {
        let du = opts.du_max_um + (opts.du_min_um - opts.du_max_um) * i as f64 / (steps - 1) as f64;
        let sol = solve(&model, Loads::displacement(du), prev.as_ref())?;
        let p = evaluate(linkage, &model, &sol)?;
        let rho = match secant_rho(&p) {
            Some(r) if du.abs() > 1e-9 => r,
            _ => rho_at_neutral(linkage, &model)?,
        };
        path.push(path_row(linkage, &p, rho, tip0)?);
        prev = Some(sol);
    }
    let du_end = if opts.du_min_um.abs() >= opts.du_max_um.abs() { opts.du_min_um } else { opts.du_max_um };
    let intervals = 64;
    let (work, end) = input_work_nj(&model, du_end, intervals)?;
    let (k_fea_mean, k_fea_samples) = k_fea(&model, &seed_kfea_forces_mn())?;
    Ok(CmAnalysisReport {
        model: "cm",
        p_um: prbm.p_um,
        topology: prbm.topology,
        design: prbm.design,
        neutral: prbm.neutral,
        flexures: flexure_reports(&model),
        path,
        isa: prbm.isa,
        energy_check: prbm.energy_check,
        energy_check_cm: CmEnergyCheck { du_um: du_end, input_work_nj: work, strain_energy_nj: model.strain_energy_nj(&end.q), intervals },
        k_fea_nm_per_rad: k_fea_mean,
        k_fea_samples,
        first_modes_hz: cm_modes_hz(&model, 3)?,
        prbm_first_modes_hz: prbm_modes_hz(linkage, config).map_err(|e| CmError::NoConvergence { what: e.to_string() })?,
        table3_force: load_case(linkage, &model, 1.2, Vector2::zeros())?,
        table3_isometric: load_case(linkage, &model, 1.2, Vector2::new(0.0, 0.41))?,
        stress_case: load_case(linkage, &model, 5.4, Vector2::zeros())?,
        silicon_strength_mpa: prbm.silicon_strength_mpa,
    })
}

impl CmAnalysisReport {
    /// Human-readable tables, every number with its unit.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Compliant mechanism (model = cm): six flexures as curved beams, centre of elastic weights on the PRBM pivots");
        let _ = writeln!(
            s,
            "{:>5} {:>7} {:>7} {:>9} {:>9} {:>9} {:>14} {:>9} {:>9} {:>8} {:>4} {:>8}",
            "hinge", "w [µm]", "t [µm]", "R [µm]", "φ [deg]", "L [µm]", "k eq.1 [N·m/rad]", "chord[°]", "axis[°]", "bulge", "n", "K_t"
        );
        for f in &self.flexures {
            let _ = writeln!(
                s,
                "{:>5} {:>7.3} {:>7.2} {:>9} {:>9} {:>9.3} {:>16.4e} {:>9.2} {:>9.2} {:>8} {:>4} {:>8.2}",
                f.hinge,
                f.width_um,
                f.thickness_um,
                f.radius_um.map_or("straight".into(), |r| format!("{r:.4}")),
                f.subtended_angle_deg.map_or("-".into(), |a| format!("{a:.2}")),
                f.length_um,
                f.eq1_k_nm_per_rad,
                f.chord_deg,
                f.axis_deg,
                format!("{:?}", f.bulge).to_lowercase(),
                f.segments,
                f.stress_concentration
            );
        }
        let _ = writeln!(
            s,
            "\n{:>9} {:>10} {:>10} {:>7} {:>10} {:>10} {:>9} {:>9} {:>9} {:>10} {:>11}",
            "Δu [µm]", "ΔN_x [µm]", "ΔN_y [µm]", "ρ", "F_m [mN]", "F_PRBM[mN]", "U_O [nJ]", "U_R [nJ]", "U_E [nJ]", "|δ|max[µm]", "σmax [MPa]"
        );
        for r in &self.path {
            let _ = writeln!(
                s,
                "{:>9.3} {:>10.4} {:>10.4} {:>7.4} {:>10.5} {:>10.5} {:>9.4} {:>9.4} {:>9.4} {:>10.4} {:>11.1}",
                r.du_um,
                r.tip_disp_um[0],
                r.tip_disp_um[1],
                r.rho,
                r.input_force_mn,
                r.prbm.input_force_mn,
                r.u_o_nj,
                r.u_r_nj,
                r.u_e_nj,
                r.axis_drift_magnitude_um.iter().fold(0.0f64, |a, &b| a.max(b)),
                r.stress_mpa.iter().fold(0.0f64, |a, &b| a.max(b))
            );
        }
        let last = self.path.last();
        if let Some(r) = last {
            let _ = writeln!(s, "\nAxis drift δ at Δu = {:.3} µm (second link's copy of the pivot minus the first's), µm:", r.du_um);
            for (h, name) in HINGE_NAMES.iter().enumerate() {
                let d = r.axis_drift_um[h];
                let _ = writeln!(s, "  {name:>3}: ({:+.4}, {:+.4}) |δ| = {:.4}   σ = {:.1} MPa", d[0], d[1], r.axis_drift_magnitude_um[h], r.stress_mpa[h]);
            }
        }
        let case = |s: &mut String, name: &str, c: &LoadCase| {
            let _ = writeln!(
                s,
                "{name}: F_m = {:.2} mN, tip force ({:.2}, {:.2}) mN → Δu = {:+.4} µm, tip moves ({:+.4}, {:+.4}) µm{}",
                c.input_force_mn,
                c.tip_force_mn[0],
                c.tip_force_mn[1],
                c.du_um,
                c.tip_disp_um[0],
                c.tip_disp_um[1],
                c.rho.map_or(String::new(), |r| format!(", ρ = |Δu|/|ΔN| = {r:.4}"))
            );
        };
        let _ = writeln!(s);
        case(&mut s, "Table 3 row 1", &self.table3_force);
        case(&mut s, "Table 3 row 2 (isometric)", &self.table3_isometric);
        let st = &self.stress_case;
        let peak = st.stress_mpa.iter().fold(0.0f64, |a, &b| a.max(b));
        let _ = writeln!(
            s,
            "Section 2.14: at F_m = {:.1} mN (Δu = {:.3} µm) peak stress {:.0} MPa; per hinge [M0, M, F, A, A0, B] {:?} MPa (Si strength {:.0}-{:.0} MPa)",
            st.input_force_mn,
            st.du_um,
            peak,
            st.stress_mpa.map(|v| v.round()),
            self.silicon_strength_mpa.0,
            self.silicon_strength_mpa.1
        );
        let _ = writeln!(s, "k_FEA (seed section 3: 2 U_O / Σ Δθ² at 20 forces 0.1-5.4 mN, mean) = {:.4e} N·m/rad", self.k_fea_nm_per_rad);
        let hz = |v: &[f64]| v.iter().map(|f| format!("{:.0}", f)).collect::<Vec<_>>().join(", ");
        let _ = writeln!(s, "Natural frequencies (input free): CM [{}] Hz; PRBM [{}] Hz (one degree of freedom)", hz(&self.first_modes_hz), hz(&self.prbm_first_modes_hz));
        let e = &self.energy_check_cm;
        let _ = writeln!(s, "Energy at Δu = {:.3} µm: ∫F_m d(−u) = {:.9} nJ (Simpson, {} intervals), U_O = {:.9} nJ", e.du_um, e.input_work_nj, e.intervals, e.strain_energy_nj);
        s
    }

    /// The path as CSV with a unit in every header (per-hinge drift and stress columns).
    pub fn path_csv(&self) -> String {
        let mut s = String::from("du_um,tip_x_um,tip_y_um,tip_disp_x_um,tip_disp_y_um,rho,input_force_mN,prbm_input_force_mN,U_O_nJ,U_R_nJ,U_E_nJ,U_E_cm_forces_nJ");
        for n in HINGE_NAMES {
            let _ = write!(s, ",drift_{n}_x_um,drift_{n}_y_um");
        }
        for n in HINGE_NAMES {
            let _ = write!(s, ",stress_{n}_MPa");
        }
        s.push('\n');
        for r in &self.path {
            let _ = write!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                r.du_um,
                r.tip_um[0],
                r.tip_um[1],
                r.tip_disp_um[0],
                r.tip_disp_um[1],
                r.rho,
                r.input_force_mn,
                r.prbm.input_force_mn,
                r.u_o_nj,
                r.u_r_nj,
                r.u_e_nj,
                r.u_e_cm_forces_nj
            );
            for d in r.axis_drift_um {
                let _ = write!(s, ",{},{}", d[0], d[1]);
            }
            for v in r.stress_mpa {
                let _ = write!(s, ",{v}");
            }
            s.push('\n');
        }
        s
    }
}
