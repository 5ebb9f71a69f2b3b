//! The synthesis as a Rerun recording (feature `record`): the Pareto figure — every variant's
//! worst case, the front, and the designs chosen per lumen diameter — and each chosen design
//! drawn in its lumen at its binding scenario, at Δu = 0 and at full stroke, the lumens side by
//! side along x.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView, TimePanel};
use rerun::{Color, LineStrips2D, Points2D, Radius, TextDocument};

use super::cases::{case_at, case_scene, CaseBuilder};
use super::file::{Objective, Study};
use super::output::Table;
use super::pareto::{pareto_front, synthesis, variant_worst_cases};
use crate::record::{mechanism_geometry, RecordError, RecordTarget, Recorder, SeriesStyle, XyPlot, XySeries};
use crate::scene::Scene;

/// Gap between two lumens drawn side by side, µm.
const LUMEN_GAP_UM: f64 = 600.0;

fn blueprint() -> Blueprint {
    let pareto = Spatial2DView::new("Pareto: worst-case ρ_k_min against worst-case clearance").with_origin("/").with_contents(["/figures/**"]);
    let designs = Spatial2DView::new("Chosen designs in their lumens (µm, +y up)").with_origin("/").with_contents(["/world/**"]);
    Blueprint::new(Horizontal::new([pareto.into(), designs.into()]))
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_state(PanelState::Collapsed))
}

/// Records the synthesis of `table` to `target`; the chosen designs' scenes are rebuilt with
/// design variants written under `scratch` (removed afterwards).
///
/// # Errors
/// The recording cannot be opened or rejects the data.
pub fn record_synthesis(target: &RecordTarget, study: &Study, table: &Table, objective: &Objective, scratch: &std::path::Path) -> Result<Option<std::path::PathBuf>, RecordError> {
    let rec = Recorder::open_with_blueprint(target, &format!("{}-synthesis", study.name), blueprint())?;
    let chosen = synthesis(study, table, objective);
    let builder = CaseBuilder::new(study, scratch).ok();
    let scenes: Vec<(f64, &str, Scene)> = chosen
        .iter()
        .filter_map(|s| {
            let case = case_at(study, s.case?)?;
            Some((s.lumen_diameter_um.unwrap_or(0.0), s.variant.as_str(), case_scene(study, &case, builder.as_ref()?).ok()?))
        })
        .collect();
    let _ = std::fs::remove_dir_all(scratch);
    let all = variant_worst_cases(study, table);
    let front = pareto_front(study, table);
    let chosen_names: Vec<&str> = chosen.iter().map(|s| s.variant.as_str()).collect();
    let pick = |f: &dyn Fn(&str) -> bool| all.iter().filter(|p| f(&p.variant)).map(|p| [p.rho_k_min, p.clearance_um]).collect::<Vec<_>>();
    let plot = XyPlot {
        x_title: "worst-case ρ_k_min [-]".into(),
        y_title: "worst-case clearance [µm]".into(),
        series: vec![
            XySeries { name: "design variants".into(), color: [120, 160, 220], points: pick(&|_| true), style: SeriesStyle::Markers },
            XySeries { name: "Pareto front".into(), color: [240, 180, 60], points: front.iter().map(|p| [p.rho_k_min, p.clearance_um]).collect(), style: SeriesStyle::Line },
            XySeries { name: "chosen per lumen".into(), color: [90, 220, 120], points: pick(&|v| chosen_names.contains(&v)), style: SeriesStyle::Markers },
        ],
    };
    rec.log_xy_plot("figures/pareto", &plot)?;
    let mut shift = 0.0;
    for (diameter, variant, scene) in &scenes {
        log_design(&rec, scene, *diameter, variant, shift)?;
        shift += diameter + LUMEN_GAP_UM;
    }
    rec.log_now("world/designs/legend", &TextDocument::new(super::pareto::report(study, table, objective)))?;
    rec.finish()
}

fn log_design(rec: &Recorder, scene: &Scene, diameter_um: f64, variant: &str, shift_um: f64) -> Result<(), RecordError> {
    let root = format!("world/designs/D{diameter_um:.0}um");
    let at = |x: f64, y: f64| [(x + shift_um) as f32, y as f32];
    let walls: Vec<Vec<[f32; 2]>> = scene.lumen.walls().iter().map(|w| w.points_um.iter().map(|p| at(p.x, p.y)).collect()).collect();
    rec.log_now(&format!("{root}/walls"), &LineStrips2D::new(walls).with_colors([Color::from_rgb(200, 120, 120)]).with_radii([Radius::new_ui_points(1.5)]))?;
    let plaque: Vec<Vec<[f32; 2]>> = scene
        .deposits
        .iter()
        .flat_map(|d| d.layers(&scene.lumen))
        .map(|layer| layer.profile_um.iter().map(|[s, t]| scene.lumen.wall_point(*s, layer.side, *t)).map(|p| at(p.x, p.y)).collect())
        .collect();
    rec.log_now(&format!("{root}/plaque"), &LineStrips2D::new(plaque).with_colors([Color::from_rgb(230, 200, 90)]).with_radii([Radius::new_ui_points(1.5)]))?;
    for (name, du) in [("neutral", 0.0), ("full_stroke", -scene.stroke.amplitude_um)] {
        let Ok(joints) = scene.joints_in_vessel(du, &scene.device.placement) else { continue };
        let (points, links) = mechanism_geometry(&joints);
        let strips: Vec<Vec<[f32; 2]>> = links.iter().map(|(_, p)| p.iter().map(|q| at(q[0], q[1])).collect()).collect();
        let color = if du == 0.0 { Color::from_rgb(120, 200, 255) } else { Color::from_rgb(90, 120, 200) };
        rec.log_now(&format!("{root}/device/{name}"), &LineStrips2D::new(strips).with_colors([color]).with_radii([Radius::new_ui_points(1.0)]))?;
        if du == 0.0 {
            let tip = points.iter().find(|(n, _)| *n == "N").map(|(_, p)| at(p[0], p[1]));
            let label = format!("D = {diameter_um:.0} µm: {variant}");
            rec.log_now(&format!("{root}/label"), &Points2D::new(tip).with_labels([label]).with_radii([Radius::new_ui_points(3.0)]))?;
        }
    }
    Ok(())
}
