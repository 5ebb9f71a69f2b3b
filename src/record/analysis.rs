//! The `analyze --record` recording: the seed's figures 8, 12, 13 and 16 from the closed-form
//! model, as one Rerun recording.

use nalgebra::Vector2;

use super::{layout, paths, RecordError, RecordTarget, Recorder, TimeIndex};
use crate::analysis::AnalysisReport;
use crate::kinematics::{JointPoints, Linkage};
use crate::statics::{self, HingeSet};
use crate::units;

/// Sequence timeline of the path samples: |Δu| in nanometres (Figures 13 and 16).
pub const ABS_DU_NM: &str = "abs_du_nm";
/// Sequence timeline: index of the path sample.
pub const PATH_SAMPLE: &str = "path_sample";
/// Sequence timeline of the Figure 8 poses: 1, 2, … (with the defaults, |Δu| in µm).
pub const POSE: &str = "pose";
/// Sequence timeline of Figure 12: the input force F_m in µN.
pub const F_M_UN: &str = "F_m_uN";

/// Which extra figures [`record_analysis`] computes beyond the report.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisFigures {
    /// Slider displacements of the Figure 8 poses, µm.
    pub figure8_du_um: Vec<f64>,
    /// Input forces of Figure 12, mN.
    pub figure12_forces_mn: Vec<f64>,
}

impl Default for AnalysisFigures {
    /// Figure 8: Δu = −1, −2, …, −20 µm. Figure 12: 20 forces evenly from 0.1 to 5.4 mN.
    fn default() -> Self {
        AnalysisFigures { figure8_du_um: (1..=20).map(|i| -f64::from(i)).collect(), figure12_forces_mn: (0..20).map(|i| 0.1 + (5.4 - 0.1) * f64::from(i) / 19.0).collect() }
    }
}

/// What [`record_analysis`] logged, for checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AnalysisRecordSummary {
    /// Path samples (rows of each path series, frames of the mechanism on `abs_du_nm`).
    pub path_samples: usize,
    /// Poses of Figure 8.
    pub figure8_poses: usize,
    /// Forces of Figure 12 whose equilibrium Δu lies in the assembling range.
    pub figure12_points: usize,
}

/// Named joint positions, µm.
pub type Joints = Vec<(&'static str, [f64; 2])>;
/// Named link polylines, µm.
pub type Links = Vec<(&'static str, Vec<[f64; 2]>)>;

/// Joints (M0, M, F, B, A, A0, N) and links (2 = M0-M, 3 = M-F-N, 4 = the plate F-B-A, 6 =
/// A-A0) of a pose or of measured joint points (`&JointPoints::from(&pose)`), µm, in the form
/// [`Recorder::log_mechanism`] takes.
pub fn mechanism_geometry(pose: &JointPoints) -> (Joints, Links) {
    let p = |q: nalgebra::Point2<f64>| [q.x, q.y];
    let joints = vec![("M0", p(pose.m0)), ("M", p(pose.m)), ("F", p(pose.f)), ("B", p(pose.b)), ("A", p(pose.a)), ("A0", p(pose.a0)), ("N", p(pose.n))];
    let links = vec![
        ("2 (M0-M)", vec![p(pose.m0), p(pose.m)]),
        ("3 (M-F-N)", vec![p(pose.m), p(pose.f), p(pose.n)]),
        ("4 (F-B-A)", vec![p(pose.f), p(pose.b), p(pose.a), p(pose.f)]),
        ("6 (A-A0)", vec![p(pose.a), p(pose.a0)]),
    ];
    (joints, links)
}

impl Recorder {
    /// Opens the recording of `microlancet analyze` for design `design_name` (recording id
    /// `microlancet/analyze/<design_name>`), with the 2D view beside the plots of the figures and
    /// the time panel on `abs_du_nm`.
    ///
    /// # Errors
    /// As [`Recorder::open`].
    pub fn open_analysis(target: &RecordTarget, design_name: &str) -> Result<Self, RecordError> {
        let plots = [
            ("Figure 13: energy [nJ] vs |Δu| (abs_du_nm)", "/plots/energy_nJ"),
            ("Input force [mN] vs |Δu| (abs_du_nm)", "/plots/force_mN"),
            ("Figure 12: k [N·m/rad] vs F_m (F_m_uN)", "/plots/k_Nm_per_rad"),
            ("ρ_k vs |Δu| (abs_du_nm)", "/plots/rho"),
            ("Tip [µm] vs |Δu| (abs_du_nm)", "/plots/tip_um"),
        ];
        Self::open_with_blueprint(target, &format!("analyze/{design_name}"), layout("PRBM (µm)", &plots, ABS_DU_NM))
    }
}

fn abs_nm(du_um: f64) -> i64 {
    (du_um.abs() * 1000.0).round() as i64
}

/// Records the seed's figures from the closed-form model:
///
/// * the quasi-static path of `report` on timelines `abs_du_nm` (|Δu| in nm) and `path_sample`:
///   the mechanism (`world/mechanism/*`) and the growing tip path (`world/tip/path/*`,
///   Figure 16) at each sample, the analytic tip path as a static ghost, and the series
///   `plots/du_um`, `plots/force_mN/virtual_work` (six hinges) and `…/virtual_work_5_hinges`,
///   `plots/rho` (ρ_k), `plots/energy_nJ/U_R` and `plots/energy_nJ/external_work` = ½ F_m |Δu|
///   (Figure 13), `plots/tip_um/{x,y}`, `plots/hinge_stress_MPa/max`;
/// * the poses of Figure 8 on timeline `pose`, plus all of them at once as a static faded stack
///   `world/figure8/poses`;
/// * Figure 12 on timeline `F_m_uN` (F_m in µN): for each force, Δu from
///   [`statics::equilibrium_displacement`] at the design k (six hinges), then k from
///   [`statics::inverse_static_stiffness`] with six (`plots/k_Nm_per_rad/isa_6_hinges`) and five
///   hinges (`…/isa_5_hinges`), beside the design k (`…/design`) and Δu
///   (`plots/equilibrium_du_um`); the report's own ISA pairs as `…/report_isa_<n>_hinges`.
///   Without FEA (F_m, Δu) pairs the six-hinge ISA returns the design k: it is a consistency
///   plot (a flat line), not an identification. Forces whose Δu falls outside the assembling
///   range are left out.
///
/// Nothing is logged (and an empty summary returned) when the recorder is disabled.
///
/// # Errors
/// A pose outside the assembling range, a singular ISA, or the stream rejects the data.
pub fn record_analysis(rec: &mut Recorder, linkage: &Linkage, report: &AnalysisReport, figures: &AnalysisFigures) -> Result<AnalysisRecordSummary, RecordError> {
    if !rec.is_enabled() {
        return Ok(AnalysisRecordSummary::default());
    }
    let mut summary = AnalysisRecordSummary::default();
    rec.stream().reset_time();
    rec.log_static(
        "info/figures",
        &rerun::TextDocument::from_markdown(
            "# microlancet analyze\n\
             * Figure 8 (poses): timeline `pose`, and the static stack `world/figure8/poses`.\n\
             * Figure 12 (k against F_m): timeline `F_m_uN` (force in µN), plots `plots/k_Nm_per_rad/*`. Without FEA pairs the six-hinge ISA returns the design k (consistency plot).\n\
             * Figure 13 (U_R and ½F_m|Δu| against |Δu|): timeline `abs_du_nm` (|Δu| in nm), plots `plots/energy_nJ/*`.\n\
             * Figure 16 (tip path): `world/tip/path/*` growing on `abs_du_nm`, ghost `world/tip/analytic_path`.\n\
             Units: µm, mN, nJ, N·m/rad.",
        ),
    )?;

    // Path: Figures 13 and 16.
    let path = &report.path;
    summary.path_samples = path.len();
    let tips: Vec<[f64; 2]> = path.iter().map(|r| r.tip_um).collect();
    rec.log_analytic_tip_path(&tips)?;
    let du_nm: Vec<i64> = path.iter().map(|r| abs_nm(r.du_um)).collect();
    let sample: Vec<i64> = (0..path.len() as i64).collect();
    let idx = [TimeIndex::Sequence(ABS_DU_NM, &du_nm), TimeIndex::Sequence(PATH_SAMPLE, &sample)];
    let col = |f: &dyn Fn(&crate::analysis::PathRow) -> f64| path.iter().map(f).collect::<Vec<f64>>();
    rec.send_scalar_columns(paths::DU_UM, &idx, &col(&|r| r.du_um))?;
    rec.send_scalar_columns(paths::FORCE_VIRTUAL_WORK_MN, &idx, &col(&|r| r.input_force_mn))?;
    rec.send_scalar_columns("plots/force_mN/virtual_work_5_hinges", &idx, &col(&|r| r.input_force_5_mn))?;
    rec.send_scalar_columns(paths::RHO, &idx, &col(&|r| r.rho_k))?;
    rec.send_scalar_columns(paths::ENERGY_U_R_NJ, &idx, &col(&|r| r.elastic_energy_nj))?;
    rec.send_scalar_columns(paths::ENERGY_EXTERNAL_WORK_NJ, &idx, &col(&|r| crate::energy::clapeyron_work(r.input_force_mn, r.du_um)))?;
    rec.send_scalar_columns(paths::TIP_X_UM, &idx, &col(&|r| r.tip_um[0]))?;
    rec.send_scalar_columns(paths::TIP_Y_UM, &idx, &col(&|r| r.tip_um[1]))?;
    rec.send_scalar_columns("plots/hinge_stress_MPa/max", &idx, &col(&|r| r.max_hinge_stress_mpa))?;
    for (i, row) in path.iter().enumerate() {
        rec.stream().set_time_sequence(ABS_DU_NM, du_nm[i]);
        rec.stream().set_time_sequence(PATH_SAMPLE, sample[i]);
        let (joints, links) = mechanism_geometry(&JointPoints::from(&linkage.pose(row.du_um).map_err(crate::error::StaticsError::from)?));
        rec.log_mechanism_now(&joints, &links)?;
        rec.push_tip_point(row.tip_um, true)?;
    }
    rec.stream().reset_time();

    // Figure 8: poses.
    let mut stack: Vec<Vec<[f32; 2]>> = Vec::new();
    for (i, &du) in figures.figure8_du_um.iter().enumerate() {
        let (joints, links) = mechanism_geometry(&JointPoints::from(&linkage.pose(du).map_err(crate::error::StaticsError::from)?));
        rec.stream().set_time_sequence(POSE, i as i64 + 1);
        let labelled: Vec<(String, Vec<[f64; 2]>)> = links.iter().map(|(n, p)| (format!("{n} Δu = {du} µm"), p.clone())).collect();
        let labelled: Vec<(&str, Vec<[f64; 2]>)> = labelled.iter().map(|(n, p)| (n.as_str(), p.clone())).collect();
        rec.log_mechanism_now(&joints, &labelled)?;
        stack.extend(links.iter().map(|(_, p)| super::f32v(p)));
        summary.figure8_poses += 1;
    }
    rec.stream().reset_time();
    if !stack.is_empty() {
        rec.log_static(
            "world/figure8/poses",
            &rerun::LineStrips2D::new(stack).with_colors([rerun::Color::from_unmultiplied_rgba(40, 110, 220, 60)]).with_radii([rerun::Radius::new_ui_points(1.0)]),
        )?;
    }

    // Figure 12: k against F_m.
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let zero = Vector2::zeros();
    let (mut f_un, mut k6, mut k5, mut kd, mut dus) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &force in &figures.figure12_forces_mn {
        let Some(du) = statics::equilibrium_displacement(linkage, force, k, zero, HingeSet::Six)? else {
            continue;
        };
        let six = statics::inverse_static_stiffness(linkage, du, force, zero, HingeSet::Six)?;
        let five = statics::inverse_static_stiffness(linkage, du, force, zero, HingeSet::Five)?;
        f_un.push((force * 1000.0).round() as i64);
        k6.push(units::mn_um_to_nm_per_rad(six.k_mn_um_per_rad));
        k5.push(units::mn_um_to_nm_per_rad(five.k_mn_um_per_rad));
        kd.push(units::mn_um_to_nm_per_rad(k));
        dus.push(du);
    }
    summary.figure12_points = f_un.len();
    let idx = [TimeIndex::Sequence(F_M_UN, &f_un)];
    rec.send_scalar_columns("plots/k_Nm_per_rad/isa_6_hinges", &idx, &k6)?;
    rec.send_scalar_columns("plots/k_Nm_per_rad/isa_5_hinges", &idx, &k5)?;
    rec.send_scalar_columns("plots/k_Nm_per_rad/design", &idx, &kd)?;
    rec.send_scalar_columns("plots/equilibrium_du_um", &idx, &dus)?;
    for hinges in [5, 6] {
        let rows: Vec<_> = report.isa.iter().filter(|r| r.hinges == hinges).collect();
        if rows.is_empty() {
            continue;
        }
        let f: Vec<i64> = rows.iter().map(|r| (r.force_mn * 1000.0).round() as i64).collect();
        let v: Vec<f64> = rows.iter().map(|r| r.k_nm_per_rad).collect();
        rec.send_scalar_columns(&format!("plots/k_Nm_per_rad/report_isa_{hinges}_hinges"), &[TimeIndex::Sequence(F_M_UN, &f)], &v)?;
    }
    Ok(summary)
}
