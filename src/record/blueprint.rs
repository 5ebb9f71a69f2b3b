//! The layouts the recordings open with. Every 2D view has origin `/` and lists its contents,
//! so the +y-up flip logged on each root ([`super::paths::FLIPPED_ROOTS`]) applies to it; each
//! view's contents are chosen so that the view, which fits what it shows, opens on its subject.
//! The blueprint and selection panels start collapsed to leave the window to the views.

use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical};

use super::paths;

/// Title of the simulation's whole-vessel view.
pub const VESSEL_VIEW: &str = "Vessel (µm, +y up)";
/// Title of the simulation's tip-region view.
pub const TIP_REGION_VIEW: &str = "Tip region (µm, +y up)";

fn spatial(title: &str, contents: &[&str]) -> ContainerLike {
    Spatial2DView::new(title).with_origin("/").with_contents(contents.iter().copied()).into()
}

fn time_series(plots: &[(&str, &str)]) -> Vec<ContainerLike> {
    plots.iter().map(|(name, origin)| TimeSeriesView::new(*name).with_origin(*origin).into()).collect()
}

fn finish(root: Horizontal, timeline: &str) -> Blueprint {
    Blueprint::new(root)
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(timeline).with_play_state(PlayState::Following).with_state(PanelState::Collapsed))
}

/// The simulation: the whole vessel, beside it the tip region over the legend, and a column of
/// time series, all on `sim_time`.
pub(crate) fn simulation() -> Blueprint {
    let vessel = spatial(VESSEL_VIEW, &["/world/**"]);
    let region = spatial(TIP_REGION_VIEW, &[&format!("/{}/**", paths::TIP_REGION), "/world/tip/**", "/world/contacts/**"]);
    let legend: ContainerLike = TextDocumentView::new("Legend").with_origin(format!("/{}", paths::LEGEND)).into();
    // The plots are the per-step column table's (one per parent path of the shown columns).
    let roots = crate::cutting::sample::plot_roots();
    let origins: Vec<String> = roots.iter().map(|(root, _)| format!("/{root}")).collect();
    let named: Vec<(&str, &str)> = roots.iter().zip(&origins).map(|((_, title), origin)| (title.as_str(), origin.as_str())).collect();
    let plots = time_series(&named);
    let middle = Vertical::new([region, legend]).with_row_shares([3.0, 1.0]);
    finish(Horizontal::new([vessel, middle.into(), Vertical::new(plots).into()]).with_column_shares([1.0, 1.2, 1.0]), paths::SIM_TIME)
}

/// The analysis: Figures 16 and 8 (mechanism views), Figures 13 and 12 and the path against
/// |Δu| as x–y figures (static, so each shows its data whatever the timeline), the time panel on
/// `abs_du_nm` (Figure 16 grows along it).
pub(crate) fn analysis(abs_du_timeline: &str) -> Blueprint {
    let figure = |title: &str, root: &str| spatial(title, &[&format!("/{root}/**")]);
    let mechanism = Vertical::new([
        spatial("Figure 16: mechanism and tip path over |Δu| (µm, +y up)", &["/world/**"]),
        figure("Figure 8: poses at Δu = −1 … −20 µm (µm, +y up)", paths::FIGURE_8),
    ]);
    let figures =
        Vertical::new([figure("Figure 13: U_R and ½ F_m |Δu| [nJ] against |Δu| [µm]", paths::FIGURE_13), figure("Figure 12: k [N·m/rad] against F_m [mN]", paths::FIGURE_12)]);
    // Three more figures share a tab group: four stacked views would leave each too short for
    // its tick labels at 1000 px of window height.
    let more = Tabs::new([
        figure("ρ_k against |Δu| [µm]", paths::FIGURE_RHO),
        figure("Tip displacement [µm] against |Δu| [µm]", paths::FIGURE_TIP),
        figure("Peak hinge stress [MPa] against |Δu| [µm]", paths::FIGURE_STRESS),
    ]);
    let path = Vertical::new([figure("Input force F_m [mN] against |Δu| [µm]", paths::FIGURE_FORCE), more.into()]);
    finish(Horizontal::new([mechanism.into(), figures.into(), path.into()]).with_column_shares([1.0, 1.1, 1.0]), abs_du_timeline)
}
