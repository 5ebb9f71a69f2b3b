//! The bridge to the deformable plaque ([`crate::plaque`]): one window per deposit layer, built
//! from the scene; the device's colliders as rigid tools; the loads the tissue returns, applied
//! to the Rapier bodies one step later.
//!
//! A window spans the deposit's extent along its wall, plaque on the healthy wall layer. Its fine
//! zone (element size `cutting.mesh_um`) covers the stretch of wall the tip can reach over the
//! stroke at any feed the scene can produce; a window the tip never faces is meshed 4× coarser
//! (only links can touch it).

use nalgebra::{Point2, Vector2};
use rapier2d_f64::prelude::*;

use crate::cutting::contacts::{Contact, ContactTarget, DevicePart};
use crate::cutting::cut_law::CutLaw;
use crate::cutting::wall_contacts::{surface_pressure_kpa, WallTouch, STRETCH_NEIGHBOURHOOD_UM};
use crate::cutting::world::{SceneWorld, WindowSpan};
use crate::plaque::{BottomSupport, EndSupport, LayerWindow, MeshSpec, PlaqueSolid, SolidEnergies, SolidMaterial, TimeSpec, TissueSolver, Tool, ToolShape};
use crate::scene::{MaterialProperties, Scene, TissueSolverKind, WallSide};
use crate::sim::SimError;
use crate::units;

/// Element size of a window the tip never faces, as a multiple of `cutting.mesh_um`.
const COARSE_WINDOW_FACTOR: f64 = 4.0;
/// Growth of the element size away from the fine zone, per element.
const MESH_GROWTH: f64 = 1.3;
/// Damping ratio of a window's lowest mode.
const WINDOW_DAMPING_RATIO: f64 = 0.3;
/// Margin of the fine zone beyond the tip's reach, µm.
const FINE_ZONE_MARGIN_UM: f64 = 20.0;

/// What a window is: a deposit's layer on the media, or a stretch of bare media the device can
/// reach ([`super::wall_windows`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum WindowKind {
    /// Plaque of the deposit with this index, on the media.
    Deposit(usize),
    /// The k-th stretch of bare healthy wall: the media alone.
    BareWall(usize),
}

impl WindowKind {
    /// The short name the recording's entities carry (`d0`, `w0`).
    pub fn key(self) -> String {
        match self {
            WindowKind::Deposit(k) => format!("d{k}"),
            WindowKind::BareWall(k) => format!("w{k}"),
        }
    }

    /// How a message names it (`deposit 0`, `bare wall 0`).
    pub fn name(self) -> String {
        match self {
            WindowKind::Deposit(k) => format!("deposit {k}"),
            WindowKind::BareWall(k) => format!("bare wall {k}"),
        }
    }

    /// The deposit's index, `None` for bare wall.
    pub fn deposit(self) -> Option<usize> {
        match self {
            WindowKind::Deposit(k) => Some(k),
            WindowKind::BareWall(_) => None,
        }
    }
}

/// One deformable window.
struct Window {
    /// The window's tissue, behind the solver seam ([`crate::plaque::TissueSolver`]).
    solid: Box<dyn TissueSolver>,
    side: WallSide,
    max_mach: f64,
    max_stretch: f64,
    kind: WindowKind,
    /// Element size where the device reaches it, µm.
    h_um: f64,
    /// Centreline arc length of each surface column of a bare window, µm (where its contacts are
    /// reported); empty for a deposit's.
    stations_um: Vec<f64>,
    /// A bare window's contact pressure on each surface column at the last step, for drawing.
    surface_pressure: Vec<crate::plaque::WallPressureSample>,
    material_name: String,
    /// The deposit's material (for a divergence's hint).
    material: MaterialProperties,
    friction: f64,
}

/// Every deformable window of a scene.
pub struct DeformableTissue {
    windows: Vec<Window>,
    /// `cutting.mesh_um`, µm.
    mesh_um: f64,
    /// `sim.steps_per_stroke`.
    steps_per_stroke: u32,
}

/// What the tissue did in one step, vessel frame.
#[derive(Debug, Clone, Default)]
pub struct TissueStep {
    /// Contacts on the device (forces of the tissue on the device), mN.
    pub contacts: Vec<Contact>,
    /// Loads to apply to the Rapier bodies in the next step: part, force (µN) and point (µm),
    /// both in the vessel frame, and a torque about that point (µN·µm).
    pub loads: Vec<(DevicePart, Vector2<f64>, Point2<f64>, f64)>,
    /// Area removed this step, µm².
    pub removed_area_um2: f64,
    /// Areas of the pieces that broke free this step, µm², with the material's name.
    pub debris: Vec<(f64, String)>,
    /// Depth of the deepest open cut, µm.
    pub depth_of_cut_um: f64,
    /// Whether an edge is cutting.
    pub cutting: bool,
    /// Materials cut this step.
    pub materials_cut: Vec<String>,
    /// Largest pressure on the healthy wall (the plaque solids' quasi-static reading), kPa.
    pub wall_pressure_kpa: f64,
    /// Whether a cut reached the healthy wall layer.
    pub cut_into_media: bool,
    /// Largest principal stretch of the tissue away from the cut tips.
    pub max_stretch: f64,
    /// Whether that stretch is beyond the model's validity ([`crate::plaque::STRETCH_LIMIT`]).
    pub stretch_warning: bool,
    /// The parts pressing on bare healthy wall this step.
    pub wall_touches: Vec<WallTouch>,
}

/// A tool's whole load as one contact at its origin (the tool's own contact points carry the
/// tissue's per-node forces, but the load applied to the body is the tool's resultant and torque).
fn tool_contact(part: DevicePart, target: ContactTarget, load: &crate::plaque::ToolLoad, origin: Point2<f64>) -> Contact {
    let t = Vector2::new(load.tangential_force_un[0] + load.cutting_force_un[0], load.tangential_force_un[1] + load.cutting_force_un[1]);
    Contact {
        part,
        target,
        point_um: where_it_touches(load).unwrap_or([origin.x, origin.y]),
        force_mn: [units::un_to_mn(load.force_un[0]), units::un_to_mn(load.force_un[1])],
        normal_mn: units::un_to_mn(load.normal_force_magnitude_un),
        tangential_mn: units::un_to_mn(t.norm()),
    }
}

/// Where a tool touches the tissue: the centroid of its contact points weighted by their forces
/// (their plain mean if none carries force), `None` without one. It was the tool body's origin,
/// which for a link lies hundreds of µm from the touch: the tip view, fitted to the contacts, zoomed
/// out to it.
fn where_it_touches(load: &crate::plaque::ToolLoad) -> Option<[f64; 2]> {
    let points = &load.contacts;
    if points.is_empty() {
        return None;
    }
    let weight = |c: &crate::plaque::ContactPoint| c.force_un[0].hypot(c.force_un[1]);
    let total: f64 = points.iter().map(weight).sum();
    let w = |c: &crate::plaque::ContactPoint| if total > 0.0 { weight(c) / total } else { 1.0 / points.len() as f64 };
    Some(points.iter().fold([0.0, 0.0], |acc, c| [acc[0] + w(c) * c.point_um[0], acc[1] + w(c) * c.point_um[1]]))
}

fn solid_material(m: &MaterialProperties, law: &dyn CutLaw) -> SolidMaterial {
    SolidMaterial {
        youngs_modulus_mpa: m.youngs_modulus_mpa,
        poisson_ratio: m.poisson_ratio,
        density_kg_per_m3: m.density_kg_per_m3,
        // The solid ties a crack tip to the edge up to G_c × width; a law that never cuts gives
        // no tool the right to cut (see `tools`), so the value is then irrelevant.
        fracture_energy_j_per_m2: law.cutting_force_per_width_n_per_m(m).unwrap_or(m.fracture_energy_j_per_m2),
        failure_strain: m.failure_strain,
    }
}

/// The s-range of the wall the tip can reach: the closed-form tip path over the stroke at the
/// initial placement and advanced by the largest feed the run can reach, projected on the lumen.
fn tip_reach_s_um(scene: &Scene) -> Option<(f64, f64, WallSide)> {
    let l = &scene.device.linkage;
    let steps = 40;
    let feed_max = scene.feed.shaft_advance_um(scene.stroke.strokes) + units::mn_to_un(scene.feed.preload_mn) / units::n_per_m_to_un_per_um(scene.feed.stiffness_n_per_m);
    let mut range: Option<(f64, f64)> = None;
    let mut lateral = 0.0;
    for i in 0..=steps {
        let du = -scene.stroke.amplitude_um * i as f64 / steps as f64;
        let tip = l.pose(du).ok()?.n;
        for feed in [0.0, feed_max] {
            let q = scene.lumen.project(scene.device.placement.fed(feed).point_to_vessel(tip));
            lateral = q.lateral_um;
            range = Some(range.map_or((q.s_um, q.s_um), |(a, b)| (a.min(q.s_um), b.max(q.s_um))));
        }
    }
    let side = if lateral >= 0.0 { WallSide::Right } else { WallSide::Left };
    range.map(|(a, b)| (a - FINE_ZONE_MARGIN_UM, b + FINE_ZONE_MARGIN_UM, side))
}

/// The tip's fastest speed along its closed-form path over the stroke program, µm/µs: the
/// largest |dN/du| times the largest cable rate.
fn tip_speed_um_per_us(scene: &Scene) -> f64 {
    let l = &scene.device.linkage;
    let p = &scene.stroke;
    let steps = 40;
    let gain = (0..=steps).filter_map(|i| l.tip_velocity(-p.amplitude_um * i as f64 / steps as f64, 1.0).ok()).map(|v| v.norm()).fold(0.0, f64::max);
    // Sine: peak rate π A f; ramp: 2 A f; trapezoid: A f / r — bounded by the sine's and the ramp's
    // largest, times the ramp factor.
    let rate_um_per_s = match p.waveform {
        crate::scene::Waveform::Sine => std::f64::consts::PI * p.amplitude_um * p.frequency_hz,
        crate::scene::Waveform::Ramp => 2.0 * p.amplitude_um * p.frequency_hz,
        crate::scene::Waveform::Trapezoid { ramp_fraction } => p.amplitude_um * p.frequency_hz / ramp_fraction,
    };
    (gain * rate_um_per_s * 1e-6).max(1e-6)
}

/// The speed the plaque solid's Mach rule is given, µm/µs: the faster of the tip's closed-form
/// stroke speed and the head's terminal rate under the preload. A large preload drives the head
/// into the plaque far faster than the stroke moves the tip (4 mN: 0.45 against 0.03 µm/µs), and
/// a solid planned for the stroke alone diverged in that plunge. The larger, not the sum: the
/// head runs at its terminal rate only in a free approach, and the rule's Mach number already
/// leaves room for the tip outrunning its estimate (see
/// [`DEFAULT_MAX_TOOL_MACH`](crate::scene::check_tissue::DEFAULT_MAX_TOOL_MACH)).
fn tool_speed_um_per_us(scene: &Scene) -> f64 {
    let head = crate::cutting::feed::ApposedHead::new(&scene.feed);
    tip_speed_um_per_us(scene).max(head.terminal_rate_um_per_us(scene.feed.shaft_advance_um(scene.stroke.strokes)))
}

/// A deposit layer's extent along the centreline: where its thickness is positive.
fn layer_extent(profile_um: &[[f64; 2]]) -> Option<(f64, f64)> {
    let first = profile_um.windows(2).find(|w| w[0][1] > 0.0 || w[1][1] > 0.0).map(|w| if w[0][1] > 0.0 { w[0][0] } else { w[0][0] })?;
    let last = profile_um.windows(2).rev().find(|w| w[0][1] > 0.0 || w[1][1] > 0.0).map(|w| w[1][0])?;
    Some((first, last))
}

/// The wall polyline, inward normals and profile of a window, in the window's own arc length.
/// The polyline lies `outward_um` behind the lumen wall: 0 for a deposit, whose profile rises
/// from the wall line, and the media's thickness for bare wall, whose one layer is the media.
///
/// The polyline holds the window's ends and the lumen wall's own vertices between them (the plaque
/// solid puts a node column at every wall vertex, so no extra points are added); the profile holds
/// the deposit's stations and the vertices, mapped from centreline arc length to the polyline's.
fn window_geometry(scene: &Scene, side: WallSide, profile_um: &[[f64; 2]], s0: f64, s1: f64, outward_um: f64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let mut stations: Vec<f64> = vec![s0, s1];
    stations.extend(scene.lumen.wall(side).points_um.iter().map(|p| scene.lumen.project(*p).s_um).filter(|s| *s > s0 && *s < s1));
    stations.sort_by(f64::total_cmp);
    stations.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let mut wall = Vec::with_capacity(stations.len());
    let mut normals = Vec::with_capacity(stations.len());
    let mut arc_at: Vec<(f64, f64)> = Vec::with_capacity(stations.len());
    let mut arc = 0.0;
    let mut last: Option<Point2<f64>> = None;
    for &s in &stations {
        let w = scene.lumen.wall_point(s, side, -outward_um);
        let inward = (scene.lumen.wall_point(s, side, 1.0 - outward_um) - w).try_normalize(1e-12).unwrap_or(Vector2::x());
        if let Some(prev) = last {
            arc += (w - prev).norm();
        }
        last = Some(w);
        wall.push([w.x, w.y]);
        normals.push([inward.x, inward.y]);
        arc_at.push((s, arc));
    }
    // Centreline s → window arc, linear between the vertices (exact for straight and tapered walls).
    let arc_of = |s: f64| -> f64 {
        let k = arc_at.windows(2).position(|w| s <= w[1].0).unwrap_or(arc_at.len().saturating_sub(2));
        let (a, b) = (arc_at[k], arc_at[(k + 1).min(arc_at.len() - 1)]);
        if b.0 > a.0 {
            a.1 + (s - a.0) / (b.0 - a.0) * (b.1 - a.1)
        } else {
            a.1
        }
    };
    let mut profile_stations: Vec<f64> = stations.clone();
    profile_stations.extend(profile_um.iter().map(|p| p[0]).filter(|s| *s > s0 && *s < s1));
    profile_stations.sort_by(f64::total_cmp);
    profile_stations.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let profile = profile_stations.iter().map(|&s| [arc_of(s), crate::scene::plaque::profile_thickness_um(profile_um, s)]).collect();
    (wall, normals, profile)
}

/// The scene's tissue solver for one window.
fn tissue_solver(scene: &Scene, window: &LayerWindow, mesh: &MeshSpec) -> Result<Box<dyn TissueSolver>, crate::plaque::PlaqueError> {
    let dt_us = units::s_to_us(scene.sim.dt_s);
    match scene.cutting.solver {
        TissueSolverKind::Explicit => {
            let time = TimeSpec {
                substeps: None,
                max_mach: scene.cutting.max_tool_mach,
                mass_scale: None,
                damping_ratio: WINDOW_DAMPING_RATIO,
                ..TimeSpec::new(dt_us, tool_speed_um_per_us(scene))
            };
            Ok(Box::new(PlaqueSolid::new(window, mesh, &time, units::DEVICE_THICKNESS_UM)?))
        }
        #[cfg(feature = "quasi-static")]
        TissueSolverKind::QuasiStatic => Ok(Box::new(crate::plaque::QuasiStaticSolid::new(window, mesh, &crate::plaque::QuasiStaticSpec { dt_us }, units::DEVICE_THICKNESS_UM)?)),
        // The loader refuses the key in a build without the solver.
        #[cfg(not(feature = "quasi-static"))]
        TissueSolverKind::QuasiStatic => Err(crate::plaque::PlaqueError::Invalid {
            field: "cutting.solver".into(),
            problem: "this build has no quasi-static solver".into(),
            hint: "rebuild with `--features quasi-static`",
        }),
    }
}

/// The scene key a window's refusal names: a material out of the solid's range is the
/// material's (the loader checks the same limits, so this is a guard), anything else the mesh's.
fn window_error_field(e: &crate::plaque::PlaqueError) -> &'static str {
    match e {
        crate::plaque::PlaqueError::OutOfRange { field, .. } if field.starts_with("plaque.") || field.starts_with("media.") => "material",
        _ => "cutting.mesh_um",
    }
}

/// Centreline arc length `s` as the window's own arc length (the window starts at `s0`).
fn window_arc(scene: &Scene, side: WallSide, s0: f64, s: f64) -> f64 {
    (scene.lumen.wall_point(s, side, 0.0) - scene.lumen.wall_point(s0, side, 0.0)).norm()
}

/// One window of a deposit's layer: its plaque on the media.
fn deposit_windows(scene: &Scene) -> Result<Vec<(Window, WindowSpan)>, SimError> {
    let law = scene.cutting.cut_law;
    let reach = tip_reach_s_um(scene);
    let media = solid_material(&scene.wall.material.properties, &law);
    let mut out = Vec::new();
    for (deposit, d) in scene.deposits.iter().enumerate() {
        for layer in d.layers(&scene.lumen) {
            let Some((s0, s1)) = layer_extent(&layer.profile_um) else { continue };
            let faces_tip = reach.is_some_and(|(a, b, side)| side == layer.side && b > s0 && a < s1);
            let h = if faces_tip { scene.cutting.mesh_um } else { COARSE_WINDOW_FACTOR * scene.cutting.mesh_um };
            let (wall_um, inward_normals, plaque_profile_um) = window_geometry(scene, layer.side, &layer.profile_um, s0, s1, 0.0);
            let fine = match reach {
                Some((a, b, _)) if faces_tip => [window_arc(scene, layer.side, s0, a.clamp(s0, s1)), window_arc(scene, layer.side, s0, b.clamp(s0, s1))],
                _ => [0.0, plaque_profile_um.last().map_or(0.0, |p| p[0])],
            };
            let window = LayerWindow {
                wall_um,
                inward_normals,
                s_range_um: [0.0, plaque_profile_um.last().map_or(0.0, |p| p[0])],
                plaque_profile_um,
                plaque: solid_material(&d.material.properties, &law),
                media,
                media_thickness_um: scene.wall.media_thickness_um,
                fine_zone_s_um: fine,
                fine_depth_um: (5.0 * h).max(10.0),
                bottom: BottomSupport::Pinned,
                ends: EndSupport::Pinned,
            };
            let kind = WindowKind::Deposit(deposit);
            let friction = scene.friction.device_plaque.unwrap_or(d.material.properties.friction_on_silicon);
            let w = new_window(scene, &window, h, kind, layer.side, (d.material.display_name(), d.material.properties), friction)?;
            out.push((w, WindowSpan { side: layer.side, s_start_um: s0, s_end_um: s1, backstop_depth_um: scene.wall.media_thickness_um }));
        }
    }
    Ok(out)
}

/// One window per stretch of bare wall the device can reach ([`super::wall_windows`]): the media
/// alone, its outer face pinned, meshed at `cutting.mesh_um`.
fn bare_windows(scene: &Scene, deposit_spans: &[(WallSide, [f64; 2])]) -> Result<Vec<(Window, WindowSpan)>, SimError> {
    let law = scene.cutting.cut_law;
    let media = solid_material(&scene.wall.material.properties, &law);
    let thickness = scene.wall.media_thickness_um;
    let mut out = Vec::new();
    for (k, span) in super::wall_windows::bare_wall_spans(scene, deposit_spans).into_iter().enumerate() {
        let [s0, s1] = span.s_um;
        // Meshed at `cutting.mesh_um` even where only a link reaches: contact is node on tool, so
        // a link's corner between surface nodes 4 µm apart went into the wall unseen.
        let h = scene.cutting.mesh_um;
        // The media is the window's one layer: a "plaque" of the media's thickness on a wall line
        // at its outer face, with no layer under it, so the solid meshes and cuts it as it does
        // any tissue and its surface is the lumen's.
        let layer = [[s0, thickness], [s1, thickness]];
        let (wall_um, inward_normals, profile_um) = window_geometry(scene, span.side, &layer, s0, s1, thickness);
        let length = profile_um.last().map_or(0.0, |p| p[0]);
        let window = LayerWindow {
            wall_um,
            inward_normals,
            s_range_um: [0.0, length],
            plaque_profile_um: profile_um,
            plaque: media,
            media,
            media_thickness_um: 0.0,
            fine_zone_s_um: [window_arc(scene, span.side, s0, span.fine_s_um[0]), window_arc(scene, span.side, s0, span.fine_s_um[1])],
            fine_depth_um: (5.0 * h).max(10.0),
            bottom: BottomSupport::Pinned,
            ends: EndSupport::Pinned,
        };
        let props = scene.wall.material.properties;
        let mut w = new_window(scene, &window, h, WindowKind::BareWall(k), span.side, (scene.wall.material.display_name(), props), scene.friction.device_wall)?;
        w.stations_um = w.solid.mesh_view().surface_um.iter().map(|p| scene.lumen.project(Point2::new(p[0], p[1])).s_um).collect();
        out.push((w, WindowSpan { side: span.side, s_start_um: s0, s_end_um: s1, backstop_depth_um: thickness }));
    }
    Ok(out)
}

/// A window's solid built by the scene's tissue solver.
fn new_window(
    scene: &Scene,
    window: &LayerWindow,
    h: f64,
    kind: WindowKind,
    side: WallSide,
    (material_name, material): (String, MaterialProperties),
    friction: f64,
) -> Result<Window, SimError> {
    let mesh = MeshSpec { growth: MESH_GROWTH, ..MeshSpec::new(h) };
    let solid =
        tissue_solver(scene, window, &mesh).map_err(|e| SimError::InvalidConfig { field: window_error_field(&e), problem: format!("{} ({}): {e}", kind.name(), side.name()) })?;
    Ok(Window { solid, side, max_mach: 0.0, max_stretch: 1.0, kind, h_um: h, stations_um: Vec::new(), surface_pressure: Vec::new(), material_name, material, friction })
}

impl DeformableTissue {
    /// The windows of every deposit layer of the scene and of the bare wall the device can reach,
    /// and their spans for the rigid world.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] naming `cutting.mesh_um` when a window cannot be meshed
    /// within the budget, or the plaque solid's own validation error.
    pub fn build(scene: &Scene) -> Result<(DeformableTissue, Vec<WindowSpan>), SimError> {
        let mut windows = deposit_windows(scene)?;
        let deposit_spans: Vec<(WallSide, [f64; 2])> = windows.iter().map(|(w, span)| (w.side, [span.s_start_um, span.s_end_um])).collect();
        if scene.wall.bare == crate::scene::BareWall::Tissue {
            windows.extend(bare_windows(scene, &deposit_spans)?);
        }
        let (windows, spans) = windows.into_iter().unzip();
        Ok((DeformableTissue { windows, mesh_um: scene.cutting.mesh_um, steps_per_stroke: scene.sim.steps_per_stroke }, spans))
    }

    /// The deformed windows, for drawing.
    pub fn frame(&self) -> crate::cutting::TissueFrame<'_> {
        crate::cutting::TissueFrame {
            windows: self
                .windows
                .iter()
                .map(|w| {
                    let mut mesh = w.solid.mesh_view();
                    if matches!(w.kind, WindowKind::BareWall(_)) {
                        mesh.wall_pressure.clone_from(&w.surface_pressure);
                    }
                    crate::cutting::TissueWindowView { window: w.kind, material: w.material_name.clone(), side: w.side, mesh }
                })
                .collect(),
        }
    }

    /// How every window was discretised and stepped.
    pub fn reports(&self) -> Vec<crate::cutting::summary::WindowReport> {
        self.windows
            .iter()
            .map(|w| {
                let d = w.solid.diagnostics();
                let counters = w.solid.equilibrium_counters();
                crate::cutting::summary::WindowReport {
                    deposit: w.kind.deposit(),
                    bare_wall: matches!(w.kind, WindowKind::BareWall(_)),
                    wall: w.side,
                    nodes: d.nodes,
                    triangles: d.triangles,
                    columns: d.columns,
                    rows: d.rows,
                    h_um: d.h_um,
                    solver: w.solid.name(),
                    quasi_static: counters,
                    explicit: counters.is_none().then_some(crate::cutting::summary::ExplicitWindowReport {
                        mass_scale: d.mass_scale,
                        mean_mass_scale: d.mean_mass_scale,
                        substeps: d.substeps,
                        substep_us: d.substep_us,
                        max_mach: w.max_mach,
                    }),
                    max_stretch: w.max_stretch,
                    memory_mb: d.memory_bytes as f64 / 1e6,
                }
            })
            .collect()
    }

    /// Number of windows.
    pub fn len(&self) -> usize {
        self.windows.len()
    }

    /// Whether there is no window.
    pub fn is_empty(&self) -> bool {
        self.windows.is_empty()
    }

    /// Nodes and elements of every window.
    pub fn mesh_size(&self) -> (usize, usize) {
        self.windows.iter().map(|w| w.solid.diagnostics()).fold((0, 0), |(n, e), d| (n + d.nodes, e + d.triangles))
    }

    /// The sum of the windows' energy accounts, nJ.
    pub fn energies(&self) -> SolidEnergies {
        self.windows.iter().map(|w| w.solid.energies()).fold(SolidEnergies::default(), |a, e| SolidEnergies {
            elastic_nj: a.elastic_nj + e.elastic_nj,
            kinetic_nj: a.kinetic_nj + e.kinetic_nj,
            fracture_nj: a.fracture_nj + e.fracture_nj,
            friction_nj: a.friction_nj + e.friction_nj,
            damping_nj: a.damping_nj + e.damping_nj,
            tool_work_nj: a.tool_work_nj + e.tool_work_nj,
            contact_nj: a.contact_nj + e.contact_nj,
            chip_removed_nj: a.chip_removed_nj + e.chip_removed_nj,
            chip_unspent_nj: a.chip_unspent_nj + e.chip_unspent_nj,
            release_nj: a.release_nj + e.release_nj,
            residual_nj: a.residual_nj + e.residual_nj,
            residual_rel: a.residual_rel.max(e.residual_rel),
        })
    }

    /// Closes every open cut (at the end of a stroke): the areas of the pieces that broke free, µm².
    pub fn finish_cuts(&mut self) -> Vec<(f64, String)> {
        let mut out = Vec::new();
        for w in &mut self.windows {
            for piece in w.solid.finish_cut() {
                out.push((piece.area_um2, w.material_name.clone()));
            }
        }
        out
    }

    /// One step of every window against the device's tools.
    ///
    /// # Errors
    /// [`SimError::Measurement`] when a window refuses a tool (a non-finite pose).
    /// `push_limit_mn` is the most the cable can push the edge with along the tip's path (the force
    /// margin's available tip force).
    pub fn step(&mut self, tools: &[DeviceTool], can_cut: bool, push_limit_mn: f64) -> Result<TissueStep, SimError> {
        let mut out = TissueStep::default();
        for w in &mut self.windows {
            let plaque_tools: Vec<Tool> = tools
                .iter()
                .enumerate()
                .map(|(i, t)| Tool {
                    id: i as u32,
                    shape: t.shape.clone(),
                    pose_start: t.pose_start,
                    pose_end: t.pose_end,
                    friction: w.friction,
                    cuts: can_cut && t.part.cuts(),
                    push_limit_un: crate::units::mn_to_un(push_limit_mn),
                })
                .collect();
            let report = w.solid.step(&plaque_tools).map_err(|e| step_error(w, &e, self.mesh_um, self.steps_per_stroke))?;
            for load in &report.tools {
                let Some(tool) = tools.get(load.id as usize) else { continue };
                if load.contacts.is_empty() && !load.cutting && load.force_un == [0.0, 0.0] {
                    continue;
                }
                let force = Vector2::new(load.force_un[0], load.force_un[1]);
                let origin = Point2::new(tool.pose_end.translation.x, tool.pose_end.translation.y);
                out.loads.push((tool.part, force, origin, load.torque_un_um));
                let target = match w.kind {
                    WindowKind::Deposit(deposit) => ContactTarget::Plaque { deposit },
                    WindowKind::BareWall(_) => ContactTarget::Wall { side: w.side },
                };
                out.contacts.push(tool_contact(tool.part, target, load, origin));
                out.cutting |= load.cutting;
            }
            if report.removed_area_um2 > 0.0 {
                out.removed_area_um2 += report.removed_area_um2;
                if !out.materials_cut.contains(&w.material_name) {
                    out.materials_cut.push(w.material_name.clone());
                }
            }
            out.debris.extend(report.debris.iter().map(|p| (p.area_um2, w.material_name.clone())));
            out.depth_of_cut_um = out.depth_of_cut_um.max(report.depth_of_cut_um);
            out.wall_pressure_kpa = out.wall_pressure_kpa.max(report.wall_pressure.map_or(0.0, |p| p.peak_kpa));
            out.cut_into_media |= report.cut_into_media;
            out.max_stretch = out.max_stretch.max(report.max_stretch);
            w.max_mach = w.max_mach.max(report.mach);
            w.max_stretch = w.max_stretch.max(report.max_stretch);
            out.stretch_warning |= report.stretch_warning;
            if let WindowKind::BareWall(k) = w.kind {
                let touches = bare_wall_touches(w, k, &report, tools);
                out.wall_pressure_kpa = touches.iter().map(|t| t.pressure_kpa).fold(out.wall_pressure_kpa, f64::max);
                out.cut_into_media |= touches.iter().any(|t| t.entered_media);
                out.wall_touches.extend(touches);
            }
        }
        Ok(out)
    }
}

/// What each part did to a bare window this step, and the window's surface pressure for drawing
/// (the largest of the tools' on each column).
fn bare_wall_touches(w: &mut Window, k: usize, report: &crate::plaque::StepReport, tools: &[DeviceTool]) -> Vec<WallTouch> {
    let view = w.solid.mesh_view();
    let surface = &view.surface_um;
    let mut drawn = vec![0.0_f64; surface.len()];
    let mut out = Vec::new();
    let mut stretches: Option<Vec<f64>> = None;
    for load in &report.tools {
        let Some(tool) = tools.get(load.id as usize) else { continue };
        if load.contacts.is_empty() && !load.cutting {
            continue;
        }
        let p = surface_pressure_kpa(load, surface);
        for (d, v) in drawn.iter_mut().zip(&p) {
            *d = d.max(*v);
        }
        let Some((i, peak)) = p.iter().copied().enumerate().max_by(|a, b| a.1.total_cmp(&b.1)) else { continue };
        let stretch = stretches.get_or_insert_with(|| view.triangle_stretches());
        out.push(WallTouch {
            window: k,
            part: tool.part,
            side: w.side,
            station_um: w.stations_um.get(i).copied().unwrap_or(0.0),
            point_um: surface[i],
            pressure_kpa: peak,
            force_mn: units::un_to_mn(load.force_un[0].hypot(load.force_un[1])),
            max_stretch: stretch_near(&view, stretch, load, (2.0 * w.h_um).max(STRETCH_NEIGHBOURHOOD_UM)),
            entered_media: load.cutting || (report.removed_area_um2 > 0.0 && tool.part.cuts()),
        });
    }
    w.surface_pressure = surface.iter().zip(&w.stations_um).zip(&drawn).map(|((p, s), kpa)| crate::plaque::WallPressureSample { s_um: *s, point_um: *p, kpa: *kpa }).collect();
    out
}

/// The largest stretch of the triangles whose deformed centroid lies within `radius_um` of the
/// box around a tool's contact points (1 when none does).
fn stretch_near(view: &crate::plaque::MeshView<'_>, stretches: &[f64], load: &crate::plaque::ToolLoad, radius_um: f64) -> f64 {
    let Some(first) = load.contacts.first() else { return 1.0 };
    let (mut lo, mut hi) = (first.point_um, first.point_um);
    for c in &load.contacts {
        for a in 0..2 {
            lo[a] = lo[a].min(c.point_um[a]);
            hi[a] = hi[a].max(c.point_um[a]);
        }
    }
    let inside = |t: &[u32; 3]| {
        (0..2).all(|a| {
            let c = t.iter().map(|&n| view.nodes_um[n as usize][a]).sum::<f64>() / 3.0;
            c >= lo[a] - radius_um && c <= hi[a] + radius_um
        })
    };
    view.triangles.iter().zip(stretches).filter(|(t, _)| inside(t)).map(|(_, &s)| s).fold(1.0, f64::max)
}

/// The tissue's step error in the scene's terms, on one line: the material, the time, the largest
/// stretch and the tip's Mach, and the scene key likeliest to cure it (the plaque solid's own hint
/// names its library fields). A tip faster than the Mach rule planned for (4× its default 0.05)
/// is a tip ringing against loads that reach it one Rapier step late (the calcified nodule at 2000
/// steps per stroke, cured by 8000): a shorter step, not a slower stroke at the same step count,
/// whose longer step the loader refuses.
fn step_error(w: &Window, e: &crate::plaque::PlaqueError, mesh_um: f64, steps_per_stroke: u32) -> SimError {
    if let crate::plaque::PlaqueError::NoEquilibrium { event, time_us, problem, .. } = e {
        // The solver's own hint names its library fields; the scene's keys are these.
        return SimError::Measurement {
            what: format!(
                "the quasi-static {} of {} found no equilibrium at t = {time_us:.1} µs ({event}): {problem}; raise `sim.steps_per_stroke` (now {steps_per_stroke}, e.g. {}) for shorter load steps, give a coarser `cutting.mesh_um` (now {mesh_um} µm), or set `[cutting] solver = \"explicit\"`",
                w.material_name,
                w.kind.name(),
                (2 * u64::from(steps_per_stroke)).min(crate::scene::ranges::MAX_STEPS_PER_STROKE)
            ),
        };
    }
    let crate::plaque::PlaqueError::NonFinite { time_us, max_stretch, mach, .. } = *e else {
        return SimError::Measurement { what: format!("deformable tissue of {}: {e}", w.kind.name()) };
    };
    // A diverged state reads any size: exponent form beyond 1e6.
    let num = |x: f64| if x.is_finite() && x.abs() < 1e6 { format!("{x:.2}") } else { format!("{x:.2e}") };
    let m = &w.material;
    let hint = if mach > 0.2 {
        format!(
            "the tip outran the tissue's mass-scaled wave speed: raise `sim.steps_per_stroke` (now {steps_per_stroke}, e.g. {}) so that the tissue's loads reach the lancet sooner",
            (4 * u64::from(steps_per_stroke)).min(crate::scene::ranges::MAX_STEPS_PER_STROKE)
        )
    } else if max_stretch > crate::plaque::STRETCH_LIMIT {
        format!(
            "the {} under the edge was stretched beyond the validity {}: give a coarser `cutting.mesh_um` (now {mesh_um} µm, e.g. {}), or check its `youngs_modulus_MPa` ({} MPa) against its `fracture_energy_J_per_m2` ({} J/m²)",
            w.material_name,
            crate::plaque::STRETCH_LIMIT,
            2.0 * mesh_um,
            m.youngs_modulus_mpa,
            m.fracture_energy_j_per_m2
        )
    } else {
        format!("give a coarser `cutting.mesh_um` (now {mesh_um} µm, e.g. {})", 2.0 * mesh_um)
    };
    SimError::Measurement {
        what: format!(
            "the deformable {} of {} diverged at t = {time_us:.1} µs (explicit step; largest stretch {}, tip Mach {}); {hint}",
            w.material_name,
            w.kind.name(),
            num(max_stretch),
            num(mach)
        ),
    }
}

/// A device collider as a rigid tool for the tissue, vessel frame.
#[derive(Debug, Clone)]
pub struct DeviceTool {
    /// Part.
    pub part: DevicePart,
    /// Shape in its own frame.
    pub shape: ToolShape,
    /// Pose at the start of the step.
    pub pose_start: Pose,
    /// Pose at the end of the step.
    pub pose_end: Pose,
}

/// The shape of a device collider as a tool shape.
fn tool_shape(collider: &Collider) -> Option<ToolShape> {
    let shape = collider.shape();
    if let Some(b) = shape.as_ball() {
        return Some(ToolShape::Ball { radius_um: b.radius });
    }
    if let Some(c) = shape.as_cuboid() {
        let h = c.half_extents;
        return Some(ToolShape::Convex { points_um: vec![[-h.x, -h.y], [h.x, -h.y], [h.x, h.y], [-h.x, h.y]] });
    }
    if let Some(t) = shape.as_triangle() {
        return Some(ToolShape::Convex { points_um: vec![[t.a.x, t.a.y], [t.b.x, t.b.y], [t.c.x, t.c.y]] });
    }
    shape.as_convex_polygon().map(|p| ToolShape::Convex { points_um: p.points().iter().map(|q| [q.x, q.y]).collect() })
}

/// World (seed-frame) poses of the device's colliders now.
pub fn device_collider_poses(sw: &SceneWorld) -> Vec<Pose> {
    sw.device_colliders.iter().map(|d| sw.world.colliders.get(d.handle).map_or(Pose::identity(), |c| *c.position())).collect()
}

/// The device's tools for a step whose colliders moved from `start` to `end` (seed frame) while
/// the vessel moved from `vessel_from_seed_start` to `vessel_from_seed_end`.
pub fn device_tools(sw: &SceneWorld, start: &[Pose], end: &[Pose], vessel_from_seed_start: &Pose, vessel_from_seed_end: &Pose) -> Vec<DeviceTool> {
    sw.device_colliders
        .iter()
        .zip(start.iter().zip(end))
        // The slider rides inside the catheter head; its forces are the drive's (see `apply_loads`).
        .filter(|(d, _)| d.part != DevicePart::Slider)
        .filter_map(|(d, (s, e))| {
            let shape = tool_shape(sw.world.colliders.get(d.handle)?)?;
            Some(DeviceTool { part: d.part, shape, pose_start: *vessel_from_seed_start * *s, pose_end: *vessel_from_seed_end * *e })
        })
        .collect()
}

/// The body a part's loads act on.
pub fn body_of(sw: &SceneWorld, part: DevicePart) -> RigidBodyHandle {
    let l = &sw.lancet;
    match part {
        DevicePart::Tip | DevicePart::Blade | DevicePart::Link3 => l.link3,
        DevicePart::Link2 => l.link2,
        DevicePart::Link4 => l.link4,
        DevicePart::Link6 => l.link6,
        DevicePart::Slider => l.slider,
    }
}

/// Applies the tissue's loads (vessel frame) to the mechanism's bodies for the next step.
/// Forces on the links other than the slider are reset first (the drive owns the slider's).
///
/// # Errors
/// [`SimError::MissingHandle`] for a body that is gone.
pub fn apply_loads(sw: &mut SceneWorld, loads: &[(DevicePart, Vector2<f64>, Point2<f64>, f64)], seed_from_vessel: &Pose) -> Result<(), SimError> {
    let l = &sw.lancet;
    for b in [l.link2, l.link3, l.link4, l.link6] {
        let rb = sw.world.bodies.get_mut(b).ok_or(SimError::MissingHandle { what: "link body" })?;
        // `reset_forces` leaves user torques in place: both must go.
        rb.reset_forces(true);
        rb.reset_torques(true);
    }
    for &(part, force, point, torque) in loads {
        let f = seed_from_vessel.transform_vector(Vector::new(force.x, force.y));
        let p = seed_from_vessel.transform_point(Vector::new(point.x, point.y));
        let body = body_of(sw, part);
        let rb = sw.world.bodies.get_mut(body).ok_or(SimError::MissingHandle { what: "link body" })?;
        rb.add_force_at_point(f, p, true);
        rb.add_torque(torque, true);
    }
    Ok(())
}
