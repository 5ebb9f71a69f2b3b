//! The `analyze --record` recording: the seed's figures 8, 12, 13 and 16 from the closed-form
//! model, as one Rerun recording.

use nalgebra::Vector2;

use super::format::{fmt_qty, fmt_sig};
use super::plot::{SeriesStyle, XyPlot, XySeries};
use super::{blueprint, paths, RecordError, RecordTarget, Recorder, TimeIndex};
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

/// Links drawn per pose by [`mechanism_geometry`].
const LINKS_PER_POSE: usize = 4;

/// Named joint positions, µm.
pub type Joints = Vec<(&'static str, [f64; 2])>;
/// Named link polylines, µm.
pub type Links = Vec<(&'static str, Vec<[f64; 2]>)>;

/// Joints (M0, M, F, B, A, A0, N) and links (2 = M0-M, 3 = M-F-N with the blade F-N, 4 = the
/// plate F-B-A, 6 = A-A0) of a pose or of measured joint points (`&JointPoints::from(&pose)`),
/// µm, in the form [`Recorder::log_mechanism`] takes. The link names are short because the
/// joints carry their own labels.
pub fn mechanism_geometry(pose: &JointPoints) -> (Joints, Links) {
    let p = |q: nalgebra::Point2<f64>| [q.x, q.y];
    let joints = vec![("M0", p(pose.m0)), ("M", p(pose.m)), ("F", p(pose.f)), ("B", p(pose.b)), ("A", p(pose.a)), ("A0", p(pose.a0)), ("N", p(pose.n))];
    let links = vec![
        ("link 2", vec![p(pose.m0), p(pose.m)]),
        ("link 3 (blade F-N)", vec![p(pose.m), p(pose.f), p(pose.n)]),
        ("link 4", vec![p(pose.f), p(pose.b), p(pose.a), p(pose.f)]),
        ("link 6", vec![p(pose.a), p(pose.a0)]),
    ];
    (joints, links)
}

impl Recorder {
    /// Opens the recording of `microlancet analyze` for design `design_name` (recording id
    /// `microlancet/analyze/<design_name>`): Figures 16 and 8 as mechanism views, Figures 13
    /// and 12 as x–y figures, the series against |Δu| beside them, the time panel on
    /// `abs_du_nm`.
    ///
    /// # Errors
    /// As [`Recorder::open`].
    pub fn open_analysis(target: &RecordTarget, design_name: &str) -> Result<Self, RecordError> {
        Self::open_with_blueprint(target, &format!("analyze/{design_name}"), blueprint::analysis(ABS_DU_NM))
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
/// * Figure 13 again as a static x–y figure under `figures/fig13` (U_R and ½ F_m |Δu| in nJ
///   against |Δu| in µm), which shows whatever the timeline;
/// * the poses of Figure 8 on timeline `pose`, plus all of them at once as a static faded stack
///   `figures/fig08/poses` with the first and last tips marked (`figures/fig08/tips`) and
///   named beside them (`figures/fig08/labels/<k>`);
/// * Figure 12: for each force, Δu from [`statics::equilibrium_displacement`] at the design k
///   (six hinges), then k from [`statics::inverse_static_stiffness`] with six and five hinges,
///   beside the design k and the report's own ISA pairs, as a static x–y figure under
///   `figures/fig12` (k in N·m/rad against F_m in mN), and as series on timeline `F_m_uN`
///   (F_m in µN): `plots/k_Nm_per_rad/{isa_6_hinges,isa_5_hinges,design}`,
///   `plots/equilibrium_du_um`, `…/report_isa_<n>_hinges`. Without FEA (F_m, Δu) pairs the
///   six-hinge ISA returns the design k: it is a consistency plot (a flat line), not an
///   identification. Forces whose Δu falls outside the assembling range are left out.
///
/// Nothing is logged (and an empty summary returned) when the recorder is disabled.
///
/// # Errors
/// A pose outside the assembling range, a singular ISA, or the stream rejects the data.
pub fn record_analysis(rec: &mut Recorder, linkage: &Linkage, report: &AnalysisReport, figures: &AnalysisFigures) -> Result<AnalysisRecordSummary, RecordError> {
    if !rec.is_enabled() {
        return Ok(AnalysisRecordSummary::default());
    }
    rec.stream().reset_time();
    log_about(rec)?;
    let path_samples = record_path(rec, linkage, report)?;
    let figure8_poses = record_figure8(rec, linkage, &figures.figure8_du_um)?;
    let figure12_points = record_figure12(rec, linkage, report, &figures.figure12_forces_mn)?;
    Ok(AnalysisRecordSummary { path_samples, figure8_poses, figure12_points })
}

fn log_about(rec: &Recorder) -> Result<(), RecordError> {
    rec.log_static(
        "info/figures",
        &rerun::TextDocument::from_markdown(
            "# microlancet analyze\n\
             * **Figure 16** (mechanism and tip path): `world/**` on the `abs_du_nm` timeline (|Δu| in nm); the faded line is the whole path.\n\
             * **Figure 8** (poses): the static stack `figures/fig08`; one pose at a time on the `pose` timeline.\n\
             * **Figure 13** (U_R and ½ F_m |Δu| against |Δu|): the x–y figure `figures/fig13`; the series `plots/energy_nJ/*` on `abs_du_nm`.\n\
             * **Figure 12** (k against F_m): the x–y figure `figures/fig12`; the series `plots/k_Nm_per_rad/*` on `F_m_uN` (F_m in µN). Without FEA pairs the six-hinge ISA returns the design k (a consistency plot).\n\
             * +y of the seed frame is up. Units: µm, mN, nJ, N·m/rad, MPa.",
        ),
    )
}

/// The quasi-static path on `abs_du_nm`/`path_sample` (Figures 13 and 16); returns the number
/// of samples.
fn record_path(rec: &mut Recorder, linkage: &Linkage, report: &AnalysisReport) -> Result<usize, RecordError> {
    let path = &report.path;
    let tips: Vec<[f64; 2]> = path.iter().map(|r| r.tip_um).collect();
    rec.log_analytic_tip_path(&tips)?;
    let du_nm: Vec<i64> = path.iter().map(|r| abs_nm(r.du_um)).collect();
    let sample: Vec<i64> = (0..path.len() as i64).collect();
    let idx = [TimeIndex::Sequence(ABS_DU_NM, &du_nm), TimeIndex::Sequence(PATH_SAMPLE, &sample)];
    let col = |f: &dyn Fn(&crate::analysis::PathRow) -> f64| path.iter().map(f).collect::<Vec<f64>>();
    let external_work = col(&|r| crate::energy::clapeyron_work(r.input_force_mn, r.du_um));
    rec.send_scalar_columns(paths::DU_UM, &idx, &col(&|r| r.du_um))?;
    rec.send_scalar_columns(paths::FORCE_VIRTUAL_WORK_MN, &idx, &col(&|r| r.input_force_mn))?;
    rec.send_scalar_columns("plots/force_mN/virtual_work_5_hinges", &idx, &col(&|r| r.input_force_5_mn))?;
    rec.send_scalar_columns(paths::RHO, &idx, &col(&|r| r.rho_k))?;
    rec.send_scalar_columns(paths::ENERGY_U_R_NJ, &idx, &col(&|r| r.elastic_energy_nj))?;
    rec.send_scalar_columns(paths::ENERGY_EXTERNAL_WORK_NJ, &idx, &external_work)?;
    rec.send_scalar_columns(paths::TIP_X_UM, &idx, &col(&|r| r.tip_um[0]))?;
    rec.send_scalar_columns(paths::TIP_Y_UM, &idx, &col(&|r| r.tip_um[1]))?;
    rec.send_scalar_columns("plots/hinge_stress_MPa/max", &idx, &col(&|r| r.max_hinge_stress_mpa))?;
    let mut extent = tips.clone();
    for (i, row) in path.iter().enumerate() {
        rec.stream().set_time_sequence(ABS_DU_NM, du_nm[i]);
        rec.stream().set_time_sequence(PATH_SAMPLE, sample[i]);
        let (joints, links) = mechanism_geometry(&JointPoints::from(&linkage.pose(row.du_um).map_err(crate::error::StaticsError::from)?));
        rec.log_mechanism_now(&joints, &links)?;
        rec.push_tip_point(row.tip_um, true)?;
        extent.extend(joints.iter().map(|(_, p)| *p));
    }
    rec.stream().reset_time();
    rec.log_extent(paths::ANALYSIS_EXTENT, &extent, 0.06)?;
    log_path_figures(rec, path, &external_work)?;
    Ok(path.len())
}

/// The static x–y figures against |Δu| (µm): Figure 13 (energy) and the input force, ρ_k, tip
/// displacement and peak hinge stress.
fn log_path_figures(rec: &Recorder, path: &[crate::analysis::PathRow], external_work_nj: &[f64]) -> Result<(), RecordError> {
    let against = |f: &dyn Fn(&crate::analysis::PathRow) -> f64| path.iter().map(|r| [r.du_um.abs(), f(r)]).collect::<Vec<[f64; 2]>>();
    let line = |name: &str, color: [u8; 3], points: Vec<[f64; 2]>| XySeries { name: name.into(), color, points, style: SeriesStyle::Line };
    let plot = |y_title: &str, series: Vec<XySeries>| XyPlot { x_title: "|Δu| [µm]".into(), y_title: y_title.into(), series };
    let work: Vec<[f64; 2]> = path.iter().zip(external_work_nj).map(|(r, &w)| [r.du_um.abs(), w]).collect();
    let figures = [
        (
            paths::FIGURE_13,
            plot(
                "energy [nJ]",
                vec![
                    line("U_R, elastic energy of the six hinges (eq. 4)", [230, 90, 60], against(&|r| r.elastic_energy_nj)),
                    line("½ F_m |Δu|, Clapeyron work", [240, 180, 60], work),
                ],
            ),
        ),
        (
            paths::FIGURE_FORCE,
            plot(
                "F_m [mN]",
                vec![line("six hinges", [160, 200, 80], against(&|r| r.input_force_mn)), line("five hinges (the seed's ISA)", [90, 140, 230], against(&|r| r.input_force_5_mn))],
            ),
        ),
        (paths::FIGURE_RHO, plot("ρ_k (eq. 36)", vec![line("ρ_k", [230, 120, 70], against(&|r| r.rho_k))])),
        (
            paths::FIGURE_TIP,
            plot(
                "N − N(0) [µm]",
                vec![line("x (across the lumen)", [120, 200, 90], against(&|r| r.tip_disp_um[0])), line("y (along the wall)", [80, 190, 200], against(&|r| r.tip_disp_um[1]))],
            ),
        ),
        (paths::FIGURE_STRESS, plot("peak hinge stress [MPa]", vec![line("largest of the six hinges", [80, 180, 170], against(&|r| r.max_hinge_stress_mpa))])),
    ];
    for (root, figure) in &figures {
        rec.log_xy_plot(root, figure)?;
    }
    Ok(())
}

/// Figure 8: each pose on `pose`, and the static stack with the first and last poses named at
/// their tips; returns the number of poses.
fn record_figure8(rec: &mut Recorder, linkage: &Linkage, du_um: &[f64]) -> Result<usize, RecordError> {
    let mut stack: Vec<Vec<[f32; 2]>> = Vec::new();
    let mut tips: Vec<([f64; 2], String)> = Vec::new();
    for (i, &du) in du_um.iter().enumerate() {
        let pose = linkage.pose(du).map_err(crate::error::StaticsError::from)?;
        let (joints, links) = mechanism_geometry(&JointPoints::from(&pose));
        rec.stream().set_time_sequence(POSE, i as i64 + 1);
        rec.log_mechanism_now(&joints, &links)?;
        stack.extend(links.iter().map(|(_, p)| super::f32v(p)));
        if i == 0 || i + 1 == du_um.len() {
            tips.push(([pose.n.x, pose.n.y], format!("Δu = {}", fmt_qty(du, "µm"))));
        }
    }
    rec.stream().reset_time();
    if stack.is_empty() {
        return Ok(0);
    }
    let mut points: Vec<[f64; 2]> = stack.iter().flatten().map(|p| [f64::from(p[0]), f64::from(p[1])]).collect();
    // The tips' names go to the right of the stack, clear of the links (a label is centred on
    // its point), and the extent makes room for their text.
    let width = super::Rect::around(&points, 0.0).map_or(0.0, |r| r.size_um()[0]);
    let markers: Vec<[f32; 2]> = tips.iter().map(|(t, _)| [t[0] as f32, t[1] as f32]).collect();
    rec.log_static(&format!("{}/tips", paths::FIGURE_8), &rerun::Points2D::new(markers).with_colors([[220, 40, 40]]).with_radii([rerun::Radius::new_ui_points(3.0)]))?;
    for (tip, _) in &mut tips {
        tip[0] += 0.3 * width;
        points.push([tip[0] + 0.25 * width, tip[1]]);
    }
    rec.log_extent(&format!("{}/extent", paths::FIGURE_8), &points, 0.08)?;
    // From pale (the first pose) to deep blue (the last), so the poses read apart.
    let n = du_um.len().max(2) - 1;
    let colors: Vec<rerun::Color> = (0..du_um.len())
        .flat_map(|i| {
            let t = i as f64 / n as f64;
            let c = rerun::Color::from_rgb((170.0 - 140.0 * t) as u8, (200.0 - 120.0 * t) as u8, (250.0 - 30.0 * t) as u8);
            std::iter::repeat_n(c, LINKS_PER_POSE)
        })
        .collect();
    rec.log_static(&format!("{}/poses", paths::FIGURE_8), &rerun::LineStrips2D::new(stack).with_colors(colors).with_radii([rerun::Radius::new_ui_points(0.75)]))?;
    for (k, (tip, text)) in tips.iter().enumerate() {
        rec.log_static_label(&format!("{}/labels/{k}", paths::FIGURE_8), *tip, text, [220, 40, 40], 0.1)?;
    }
    Ok(du_um.len())
}

/// The stiffness identified back from each force's equilibrium (six and five hinges).
struct Figure12 {
    force_mn: Vec<f64>,
    du_um: Vec<f64>,
    k6_nm_per_rad: Vec<f64>,
    k5_nm_per_rad: Vec<f64>,
}

fn figure12_points(linkage: &Linkage, forces_mn: &[f64]) -> Result<Figure12, RecordError> {
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let zero = Vector2::zeros();
    let mut f12 = Figure12 { force_mn: Vec::new(), du_um: Vec::new(), k6_nm_per_rad: Vec::new(), k5_nm_per_rad: Vec::new() };
    for &force in forces_mn {
        let Some(du) = statics::equilibrium_displacement(linkage, force, k, zero, HingeSet::Six)? else {
            continue;
        };
        let six = statics::inverse_static_stiffness(linkage, du, force, zero, HingeSet::Six)?;
        let five = statics::inverse_static_stiffness(linkage, du, force, zero, HingeSet::Five)?;
        f12.force_mn.push(force);
        f12.du_um.push(du);
        f12.k6_nm_per_rad.push(units::mn_um_to_nm_per_rad(six.k_mn_um_per_rad));
        f12.k5_nm_per_rad.push(units::mn_um_to_nm_per_rad(five.k_mn_um_per_rad));
    }
    Ok(f12)
}

/// Figure 12 as series on `F_m_uN` and as a static x–y figure; returns the number of forces.
fn record_figure12(rec: &Recorder, linkage: &Linkage, report: &AnalysisReport, forces_mn: &[f64]) -> Result<usize, RecordError> {
    let f12 = figure12_points(linkage, forces_mn)?;
    let design_k = units::mn_um_to_nm_per_rad(linkage.design.hinges.k_mn_um_per_rad);
    let f_un: Vec<i64> = f12.force_mn.iter().map(|f| (f * 1000.0).round() as i64).collect();
    let idx = [TimeIndex::Sequence(F_M_UN, &f_un)];
    rec.send_scalar_columns("plots/k_Nm_per_rad/isa_6_hinges", &idx, &f12.k6_nm_per_rad)?;
    rec.send_scalar_columns("plots/k_Nm_per_rad/isa_5_hinges", &idx, &f12.k5_nm_per_rad)?;
    rec.send_scalar_columns("plots/k_Nm_per_rad/design", &idx, &vec![design_k; f_un.len()])?;
    rec.send_scalar_columns("plots/equilibrium_du_um", &idx, &f12.du_um)?;
    let mut series = vec![
        XySeries { name: "ISA, six hinges (dot: the report's pair)".into(), color: [60, 160, 230], points: pairs(&f12.force_mn, &f12.k6_nm_per_rad), style: SeriesStyle::Line },
        XySeries { name: "ISA, five hinges (dot: the report's pair)".into(), color: [230, 120, 50], points: pairs(&f12.force_mn, &f12.k5_nm_per_rad), style: SeriesStyle::Line },
        XySeries {
            name: format!("design k = {} N·m/rad", fmt_sig(design_k, 3)),
            color: [150, 150, 150],
            points: f12.force_mn.iter().map(|&f| [f, design_k]).collect(),
            style: SeriesStyle::Line,
        },
    ];
    for hinges in [5, 6] {
        let rows: Vec<_> = report.isa.iter().filter(|r| r.hinges == hinges).collect();
        if rows.is_empty() {
            continue;
        }
        let f: Vec<i64> = rows.iter().map(|r| (r.force_mn * 1000.0).round() as i64).collect();
        let v: Vec<f64> = rows.iter().map(|r| r.k_nm_per_rad).collect();
        rec.send_scalar_columns(&format!("plots/k_Nm_per_rad/report_isa_{hinges}_hinges"), &[TimeIndex::Sequence(F_M_UN, &f)], &v)?;
        series.push(XySeries {
            name: String::new(),
            color: if hinges == 6 { [60, 160, 230] } else { [230, 120, 50] },
            points: rows.iter().map(|r| [r.force_mn, r.k_nm_per_rad]).collect(),
            style: SeriesStyle::Markers,
        });
    }
    rec.log_xy_plot(paths::FIGURE_12, &XyPlot { x_title: "F_m [mN]".into(), y_title: "k [N·m/rad]".into(), series })?;
    Ok(f_un.len())
}

fn pairs(x: &[f64], y: &[f64]) -> Vec<[f64; 2]> {
    x.iter().zip(y).map(|(&a, &b)| [a, b]).collect()
}
