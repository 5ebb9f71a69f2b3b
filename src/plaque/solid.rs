//! The solid: construction, the time plan, the step and its substeps, sleep.

use parry2d_f64::math::Pose;

use super::cut::Cut;
use super::elastic::{add_forces, add_viscous_forces, Elements};
use super::error::{check_positive, check_range, PlaqueError};
use super::measure::{DebrisPiece, SolidDiagnostics, SolidEnergies, StepReport, ToolLoad};
use super::mesh::{self, BuildSpec, Mesh, Profile};
use super::surface::ExactSurface;
use super::tool::{PosedTool, Tool};
use super::vec2::{cross, dot, len, scale, sub, V2};
use super::wall::WallMap;
use super::{BottomSupport, EndSupport, Layer, LayerWindow, MeshSpec, SnhParams, SolidMaterial, TimeSpec, STRETCH_LIMIT};
use crate::units;

/// Fraction of the stability limit 2/ω_max the substep may use: the margin for finite-strain
/// stiffening. A nearly incompressible cell stretched λ in one direction stiffens its volumetric
/// response by ≈ λ²; 1/S² = 8 covers λ ≈ 2.8, which a soft plaque reaches under the grip of an edge
/// that cannot cut it (the fibrous-cap scene diverged at S = 0.5).
pub(crate) const STABILITY_SAFETY: f64 = 0.35;
/// Damping ratio ζ_g of the stiffest cell's mode (ω dt_s = 2S) from the Kelvin-Voigt term:
/// τ = 2 ζ_g/ω = ζ_g dt_s/S. Grid-scale modes (excited by every contact, grip release and remap)
/// are barely touched by the mass-proportional damping (ζ = α/2ω); undamped, they held the default
/// scene's kinetic energy at ≈ 0.9 of its strain energy. The modes that carry the quasi-static
/// answer (ω ≪ ω_max) get ζ_g ω/ω_max: τ vanishes with the substep. Stability with it:
/// ω dt_s ≤ 2(√(1 + ζ²) − ζ), which keeps a margin for stretch λ ≈ 2.1 (ζ_g = 0.15).
const GRID_DAMPING_RATIO: f64 = 0.15;
/// Kinetic over strain energy below which an untouched solid may sleep.
const SLEEP_KINETIC_FRACTION: f64 = 1e-9;

/// The time plan chosen at construction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TimePlan {
    /// Caller's step, µs.
    pub dt: f64,
    /// Substeps per caller step.
    pub n_sub: usize,
    /// Largest density factor of any cell.
    pub max_scale: f64,
    /// Mass-proportional damping, 1/µs.
    pub alpha: f64,
    /// Kelvin-Voigt retardation time (stiffness-proportional damping), µs.
    pub tau_us: f64,
    /// Estimated lowest mode, rad/µs.
    pub omega1: f64,
    /// Slowest scaled shear wave speed of the cells in the fine zone, µm/µs.
    pub c_s_min: f64,
    /// Fastest scaled dilatational wave speed, µm/µs.
    pub c_p_max: f64,
    /// Expected fastest tool speed over `c_s_min`.
    pub design_mach: f64,
    /// Real (unscaled) densities of plaque and media, ng/µm³.
    pub rho_real: [f64; 2],
    /// Steps over which the quasi-static wall pressure averages the loads: the period of the
    /// window's lowest mode at the real densities.
    pub static_window_steps: usize,
}

impl TimePlan {
    /// Substep, µs.
    pub(crate) fn dt_sub(&self) -> f64 {
        self.dt / self.n_sub as f64
    }
    /// ρ ω² a cell may have for the substep to be stable with margin [`STABILITY_SAFETY`], µN/µm⁴ per ng/µm³.
    pub(crate) fn omega2_allowed(&self) -> f64 {
        (2.0 * STABILITY_SAFETY / self.dt_sub()).powi(2)
    }
}

/// Cumulative energy terms, µN·µm.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Ledger {
    pub tool_work: f64,
    pub damping: f64,
    pub contact: f64,
    pub friction: f64,
    pub fracture: f64,
    pub chip_removed: f64,
    pub credit_spent: f64,
}

/// One tool's accumulated impulses over a step (impulses on the NODES; the tool gets the opposite).
#[derive(Debug, Clone)]
pub(crate) struct ToolAcc {
    pub impulse: V2,
    pub torque: f64,
    pub normal: V2,
    pub normal_mag: f64,
    pub tangential: V2,
    pub tie: V2,
    pub work: f64,
    /// Per surface column: index into `contacts` or `u32::MAX`.
    pub slot: Vec<u32>,
    pub contacts: Vec<(V2, V2)>,
    /// A surface column this tool pressed in the current substep near its cutting point.
    pub pressed_near_edge: bool,
    /// Normal contact impulse on the solid in the current substep, µN·µs.
    pub normal_substep: V2,
    /// Tangential contact impulse on the solid in the current substep, µN·µs.
    pub tangential_substep: V2,
}

impl ToolAcc {
    pub(crate) fn new(cols: usize) -> Self {
        Self {
            impulse: [0.0; 2],
            torque: 0.0,
            normal: [0.0; 2],
            normal_mag: 0.0,
            tangential: [0.0; 2],
            tie: [0.0; 2],
            work: 0.0,
            slot: vec![u32::MAX; cols],
            contacts: Vec::new(),
            pressed_near_edge: false,
            normal_substep: [0.0; 2],
            tangential_substep: [0.0; 2],
        }
    }

    /// Adds an impulse `j` on the solid at `point` (tool origin `origin`) from surface column `col`.
    pub(crate) fn add_contact(&mut self, col: usize, point: V2, origin: V2, j: V2) {
        self.impulse = [self.impulse[0] + j[0], self.impulse[1] + j[1]];
        self.torque += cross(sub(point, origin), scale(j, -1.0));
        let s = self.slot[col];
        if s == u32::MAX {
            self.slot[col] = self.contacts.len() as u32;
            self.contacts.push((point, j));
        } else {
            let c = &mut self.contacts[s as usize];
            c.0 = point;
            c.1 = [c.1[0] + j[0], c.1[1] + j[1]];
        }
    }
}

/// Scratch buffers reused by every substep (no allocation in the hot loop).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    pub contact_log: Vec<super::contact::ContactRec>,
    pub tie_log: Vec<super::cut::TieRec>,
    pub rows: Vec<f64>,
    pub col_n: Vec<f64>,
    pub col_u: Vec<V2>,
    pub col_v: Vec<V2>,
    pub exclude: Vec<usize>,
    pub poses: Vec<(Pose, Pose)>,
    /// Viscous forces of the current substep, µN.
    pub viscous: Vec<V2>,
    /// The quasi-static wall pressure's window of loads.
    pub statics: super::quasi_static::StaticState,
}

/// The deformable plaque and media of one wall window.
#[derive(Debug, Clone)]
pub struct PlaqueSolid {
    pub(super) wall: WallMap,
    pub(super) profile: Profile,
    pub(super) mesh: Mesh,
    pub(super) el: Elements,
    pub(super) layers: Vec<Layer>,
    pub(super) params: [SnhParams; 2],
    pub(super) lame: [(f64, f64); 2],
    pub(super) materials: [SolidMaterial; 2],
    pub(super) thickness: f64,
    /// Density of each quad after selective mass scaling, ng/µm³.
    pub(super) rho_q: Vec<f64>,
    pub(super) plan: TimePlan,
    pub(super) window_s: [f64; 2],
    pub(super) x: Vec<V2>,
    pub(super) v: Vec<V2>,
    /// Velocities before the current substep's kick, µm/µs.
    pub(super) v_prev: Vec<V2>,
    pub(super) f: Vec<V2>,
    pub(super) m: Vec<f64>,
    pub(super) inv_m: Vec<f64>,
    pub(super) pinned: Vec<bool>,
    /// Nodes on rollers: (node, allowed unit direction); their `inv_m` is 0 (the main loops skip them).
    pub(super) slide: Vec<(usize, V2)>,
    pub(super) time_us: f64,
    pub(super) surface: ExactSurface,
    pub(super) cuts: Vec<Cut>,
    pub(super) closed: Vec<DebrisPiece>,
    pub(super) removed_outlines: Vec<Vec<V2>>,
    pub(super) ledger: Ledger,
    pub(super) snapshot: SolidEnergies,
    pub(super) cut_into_media: bool,
    pub(super) depth_of_cut: f64,
    pub(super) removed_area_step: f64,
    pub(super) sleeping: bool,
    pub(super) max_stretch: f64,
    pub(super) scratch: Scratch,
    /// Columns remapped so far (a solver that holds a factor of the tangent refactors after one).
    pub(super) remaps: usize,
}

fn validate_inputs(w: &LayerWindow, m: &MeshSpec, t: &TimeSpec, thickness_um: f64) -> Result<(), PlaqueError> {
    w.plaque.validate("plaque")?;
    w.media.validate("media")?;
    check_range("window.media_thickness_um", w.media_thickness_um, 0.0, f64::INFINITY, false, "[0, ∞)", "give the healthy wall layer's thickness in µm (0 for none)")?;
    check_positive("window.fine_depth_um", w.fine_depth_um, "give the depth meshed at h below the surface, µm (e.g. max(10, 5 h))")?;
    for (field, r) in [("window.s_range_um", w.s_range_um), ("window.fine_zone_s_um", w.fine_zone_s_um)] {
        if !(r[0].is_finite() && r[1].is_finite() && r[1] > r[0]) {
            return Err(PlaqueError::Invalid {
                field: field.into(),
                problem: format!("[{}, {}] is not an increasing finite range", r[0], r[1]),
                hint: "give [start, end] in µm of wall arc length, start < end",
            });
        }
    }
    check_positive("mesh.h_um", m.h_um, "give the fine mesh spacing in µm (0.25-2)")?;
    check_range("mesh.growth", m.growth, 1.0 + 1e-6, 1.4, false, "(1, 1.4]", "the spacing ratio of neighbouring cells must be in (1, 1.4]")?;
    check_range("mesh.max_spacing_um", m.max_spacing_um, m.h_um, f64::INFINITY, false, "[h, ∞)", "the coarsest spacing must be at least h")?;
    check_range("mesh.max_cells", m.max_cells as f64, 1.0, f64::INFINITY, false, "[1, ∞)", "give a positive cell budget")?;
    check_positive("time.dt_us", t.dt_us, "give the caller's step in µs")?;
    if let Some(n) = t.substeps {
        check_range("time.substeps", n as f64, 1.0, 1e7, false, "[1, 1e7]", "give at least one substep")?;
    }
    check_range("time.max_mach", t.max_mach, 1e-6, 1.0, false, "(0, 1]", "the mass scaling keeps tools below this fraction of the shear wave speed (0.05-0.2)")?;
    if let Some(s) = t.mass_scale {
        check_positive("time.mass_scale", s, "give a positive density factor")?;
    }
    check_positive("time.tool_speed_um_per_us", t.tool_speed_um_per_us, "give the fastest expected tool speed in µm/µs (= m/s)")?;
    check_range("time.damping_ratio", t.damping_ratio, 0.0, 2.0, false, "[0, 2]", "give the lowest mode's damping ratio (0.1-1)")?;
    check_positive("thickness_um", thickness_um, "give the device's out-of-plane thickness in µm (30)")
}

/// The meshable window: [s_a, s_b] clipped to the thick plaque around the fine zone.
fn clip_window(w: &LayerWindow, wall: &WallMap, profile: &Profile, m: &MeshSpec) -> Result<([f64; 2], [f64; 2], mesh::RowCounts, f64), PlaqueError> {
    let sa = w.s_range_um[0].max(0.0);
    let sb = w.s_range_um[1].min(wall.length());
    let t_max = profile.max_on(sa, sb);
    let (rc, t_min) = mesh::row_counts(t_max, m.h_um, w.fine_depth_um, m.growth);
    let f0 = w.fine_zone_s_um[0].max(sa);
    let f1 = w.fine_zone_s_um[1].min(sb);
    let no_material = PlaqueError::NoMaterial { s_a_um: w.s_range_um[0], s_b_um: w.s_range_um[1], t_min_um: t_min };
    if sb <= sa || f1 <= f0 {
        return Err(no_material);
    }
    let Some([a, b]) = profile.thick_interval(sa, sb, 0.5 * (f0 + f1), t_min) else {
        return Err(no_material);
    };
    let fine = [f0.max(a), f1.min(b)];
    if b - a < 2.0 * m.h_um || fine[1] <= fine[0] {
        return Err(no_material);
    }
    Ok(([a, b], fine, rc, t_min))
}

/// Estimated cells of the mesh before building it (columns × rows).
fn estimate_cells(cols: usize, rows: usize) -> usize {
    cols.saturating_sub(1) * rows.saturating_sub(1)
}

impl PlaqueSolid {
    /// Builds the solid of `window` at resolution `mesh`, with the time plan `time` and the device's
    /// out-of-plane thickness `thickness_um` (µm).
    ///
    /// # Errors
    /// [`PlaqueError`] for a material, window, mesh or time value outside its range (one line naming
    /// the field and the range), a window without meshable plaque, or a mesh above the cell budget.
    pub fn new(window: &LayerWindow, mesh_spec: &MeshSpec, time: &TimeSpec, thickness_um: f64) -> Result<Self, PlaqueError> {
        validate_inputs(window, mesh_spec, time, thickness_um)?;
        let wall = WallMap::new(&window.wall_um, &window.inward_normals)?;
        let profile = Profile::new(&window.plaque_profile_um)?;
        let (win, fine, rc, t_min) = clip_window(window, &wall, &profile, mesh_spec)?;
        let spec = BuildSpec {
            wall: &wall,
            profile: &profile,
            window: win,
            fine,
            media_um: window.media_thickness_um,
            h: mesh_spec.h_um,
            growth: mesh_spec.growth,
            cap: mesh_spec.max_spacing_um,
        };
        let mut kinks: Vec<f64> = profile.kinks().collect();
        kinks.extend_from_slice(wall.vertex_s());
        let cols = mesh::column_positions(win, fine, mesh_spec.h_um, mesh_spec.growth, mesh_spec.max_spacing_um, &kinks).len();
        let media_rows_guess = if window.media_thickness_um > 0.0 { mesh::graded_rows_needed(mesh_spec.h_um, window.media_thickness_um, mesh_spec.growth, 0) } else { 0 };
        let rows = rc.n_plaque() + 1 + media_rows_guess;
        let cells = estimate_cells(cols, rows);
        if cells > mesh_spec.max_cells {
            let mb = |c: usize| MeshSpec::estimated_bytes(c, rows) as f64 / 1e6;
            return Err(PlaqueError::MeshTooLarge { cells, memory_mb: mb(cells), budget_cells: mesh_spec.max_cells, budget_mb: mb(mesh_spec.max_cells), h_um: mesh_spec.h_um });
        }
        let mesh = mesh::build(&spec, rc, t_min);
        let materials = [window.plaque, window.media];
        let lame = materials.map(|m| m.lame_un_per_um2());
        let el = Elements::new(&mesh, thickness_um, &lame);
        let plan = time_plan(time, &materials, &el, &mesh, window, fine)?;
        Ok(Self::assemble(window, wall, profile, mesh, el, materials, lame, plan, win, thickness_um))
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        window: &LayerWindow,
        wall: WallMap,
        profile: Profile,
        mesh: Mesh,
        el: Elements,
        materials: [SolidMaterial; 2],
        lame: [(f64, f64); 2],
        plan: TimePlan,
        win: [f64; 2],
        thickness: f64,
    ) -> Self {
        let n = mesh.x_ref.len();
        let layers = (0..mesh.tri.len()).map(|t| if el.mat[t / 2] == 1 { Layer::Media } else { Layer::Plaque }).collect();
        let surface = ExactSurface::new((0..mesh.cols).map(|i| [mesh.s[i], mesh.surface(i)]).collect());
        let mut s = Self {
            wall,
            profile,
            x: mesh.x_ref.clone(),
            v: vec![[0.0; 2]; n],
            v_prev: vec![[0.0; 2]; n],
            f: vec![[0.0; 2]; n],
            m: vec![0.0; n],
            inv_m: vec![0.0; n],
            pinned: vec![false; n],
            slide: Vec::new(),
            mesh,
            el,
            layers,
            params: materials.map(|m| SnhParams::of(&m)),
            lame,
            materials,
            thickness,
            rho_q: Vec::new(),
            plan,
            window_s: win,
            time_us: 0.0,
            surface,
            cuts: Vec::new(),
            closed: Vec::new(),
            removed_outlines: Vec::new(),
            ledger: Ledger::default(),
            snapshot: SolidEnergies::default(),
            cut_into_media: false,
            depth_of_cut: 0.0,
            removed_area_step: 0.0,
            sleeping: false,
            max_stretch: 1.0,
            scratch: Scratch::default(),
            remaps: 0,
        };
        s.rho_q = (0..s.el.mat.len()).map(|q| s.cell_density(q)).collect();
        s.apply_supports(window.bottom, window.ends);
        s.recompute_masses(0..s.mesh.cols);
        s
    }

    fn apply_supports(&mut self, bottom: BottomSupport, ends: EndSupport) {
        let (cols, nr) = (self.mesh.cols, self.mesh.nr);
        for i in 0..cols {
            let k = self.mesh.node(i, 0);
            match bottom {
                BottomSupport::Pinned => self.pinned[k] = true,
                BottomSupport::Rollers => {
                    let t = [self.mesh.normal[i][1], -self.mesh.normal[i][0]];
                    self.slide.push((k, t));
                }
            }
        }
        if ends == EndSupport::Pinned {
            for j in 0..nr {
                for i in [0, cols - 1] {
                    self.pinned[self.mesh.node(i, j)] = true;
                }
            }
        }
        let pinned = self.pinned.clone();
        self.slide.retain(|(k, _)| !pinned[*k]);
    }

    /// Selective mass scaling: the real density of quad `q`, raised just enough that its two
    /// triangles meet the substep's stability limit, ng/µm³.
    pub(super) fn cell_density(&self, q: usize) -> f64 {
        let need = self.el.rho_omega2[2 * q].max(self.el.rho_omega2[2 * q + 1]) / self.plan.omega2_allowed();
        self.plan.rho_real[self.el.mat[q] as usize].max(need)
    }

    /// Lumped masses ρ W/3 of the nodes of columns `cols` (from all their triangles), ng.
    pub(super) fn recompute_masses(&mut self, cols: std::ops::Range<usize>) {
        let nr = self.mesh.nr;
        let (c0, c1) = (cols.start, cols.end.min(self.mesh.cols));
        for i in c0..c1 {
            for j in 0..nr {
                self.m[self.mesh.node(i, j)] = 0.0;
            }
        }
        let s0 = c0.saturating_sub(1);
        let s1 = c1.min(self.mesh.cols - 1);
        for strip in s0..s1 {
            for j in 0..nr - 1 {
                let q = self.mesh.quad(strip, j);
                let rho = self.rho_q[q];
                for t in [2 * q, 2 * q + 1] {
                    for k in self.mesh.tri[t] {
                        let col = k as usize / nr;
                        if col >= c0 && col < c1 {
                            self.m[k as usize] += rho * self.el.w[t] / 3.0;
                        }
                    }
                }
            }
        }
        let slide: Vec<usize> = self.slide.iter().map(|(k, _)| *k).collect();
        for i in c0..c1 {
            for j in 0..nr {
                let k = self.mesh.node(i, j);
                self.inv_m[k] = if self.pinned[k] || slide.contains(&k) || self.m[k] <= 0.0 { 0.0 } else { 1.0 / self.m[k] };
            }
        }
    }

    /// Advances the solid over one caller step with the tools' start and end poses.
    ///
    /// # Errors
    /// [`PlaqueError`] for an invalid tool or when the state stops being finite.
    pub fn step(&mut self, tools: &[Tool]) -> Result<StepReport, PlaqueError> {
        for t in tools {
            t.validate()?;
        }
        let posed: Vec<PosedTool> = tools.iter().filter_map(PosedTool::new).collect();
        self.closed.clear();
        self.removed_area_step = 0.0;
        let mut acc: Vec<ToolAcc> = posed.iter().map(|_| ToolAcc::new(self.mesh.cols)).collect();
        self.sleeping = self.can_sleep(&posed);
        let n = if self.sleeping { 0 } else { self.plan.n_sub };
        for k in 0..n {
            self.substep(&posed, &mut acc, k, n);
        }
        self.time_us += self.plan.dt;
        self.close_cuts_of_absent_tools(&posed);
        if !self.state_is_finite() {
            let mach = posed.iter().map(|t| len(sub([t.p1.translation.x, t.p1.translation.y], [t.p0.translation.x, t.p0.translation.y])) / self.plan.dt).fold(0.0, f64::max)
                / self.plan.c_s_min;
            return Err(PlaqueError::NonFinite {
                what: "node position or velocity",
                time_us: self.time_us,
                max_stretch: self.max_stretch,
                mach,
                hint: super::error::divergence_hint(self.max_stretch, mach),
            });
        }
        self.report(&posed, acc, n)
    }

    fn state_is_finite(&self) -> bool {
        self.x.iter().chain(&self.v).all(|p| p[0].is_finite() && p[1].is_finite())
    }

    fn substep(&mut self, tools: &[PosedTool], acc: &mut [ToolAcc], k: usize, n: usize) {
        let dt = self.plan.dt / n as f64;
        let (a0, a1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        let mut poses = std::mem::take(&mut self.scratch.poses);
        poses.clear();
        poses.extend(tools.iter().map(|t| (t.pose_at(a0), t.pose_at(a1))));
        let last = k + 1 == n;
        self.internal_forces(last);
        self.kick(dt);
        self.contacts(tools, &poses, acc, dt);
        self.ties(tools, &poses, acc, dt);
        self.drift(dt);
        self.settle_impulses();
        self.cut_geometry(tools, &poses, acc, dt);
        self.engage(tools, &poses, acc, dt);
        self.scratch.poses = poses;
    }

    fn internal_forces(&mut self, measure: bool) {
        for f in self.f.iter_mut() {
            *f = [0.0; 2];
        }
        self.viscous_forces();
        if measure {
            let mut exclude = std::mem::take(&mut self.scratch.exclude);
            self.tip_quads(&mut exclude);
            let m = add_forces::<true>(&self.mesh.tri, &self.el, &self.params, &self.x, &mut self.f, &exclude);
            self.scratch.exclude = exclude;
            if m.max_stretch_away.is_finite() {
                // A diverging step keeps the last finite stretch, for the error's hint.
                self.max_stretch = m.max_stretch_away;
            }
            let ke = self.leapfrog_kinetic(&self.f);
            self.snapshot = self.energies_with(m.energy, ke);
        } else {
            add_forces::<false>(&self.mesh.tri, &self.el, &self.params, &self.x, &mut self.f, &[]);
        }
    }

    /// The Kelvin-Voigt forces at the current velocities into `scratch.viscous`, added to `f`.
    fn viscous_forces(&mut self) {
        let mut fv = std::mem::take(&mut self.scratch.viscous);
        fv.clear();
        fv.resize(self.x.len(), [0.0; 2]);
        if self.plan.tau_us > 0.0 {
            add_viscous_forces(&self.mesh.tri, &self.el, &self.lame, self.plan.tau_us, &self.v, &mut fv);
        }
        for (f, g) in self.f.iter_mut().zip(&fv) {
            f[0] += g[0];
            f[1] += g[1];
        }
        self.scratch.viscous = fv;
    }

    /// v* = (1 − α dt) v + dt f/m (explicit damping: a node held at rest by a contact feels no
    /// drag, so the contact force equals the elastic force). The old velocity is kept for the
    /// substep's energy bookkeeping.
    fn kick(&mut self, dt: f64) {
        let c1 = 1.0 - self.plan.alpha * dt;
        self.v_prev.copy_from_slice(&self.v);
        for k in 0..self.v.len() {
            let im = self.inv_m[k];
            if im == 0.0 {
                continue;
            }
            let (v0, f) = (self.v[k], self.f[k]);
            self.v[k] = [c1 * v0[0] + dt * f[0] * im, c1 * v0[1] + dt * f[1] * im];
        }
        for &(k, t) in &self.slide {
            let m = self.m[k];
            if m <= 0.0 {
                continue;
            }
            let v0 = dot(self.v[k], t);
            self.v[k] = scale(t, c1 * v0 + dt * dot(self.f[k], t) / m);
        }
    }

    /// x += dt v; books the damping work α dt m v_old·v̄ (v̄ the substep's mean velocity, after
    /// every impulse).
    fn drift(&mut self, dt: f64) {
        let (mut diss, mut visc) = (0.0, 0.0);
        let fv = &self.scratch.viscous;
        for k in 0..self.x.len() {
            let (v0, v1) = (self.v_prev[k], self.v[k]);
            self.x[k][0] += dt * v1[0];
            self.x[k][1] += dt * v1[1];
            diss += self.m[k] * 0.5 * (dot(v0, v0) + dot(v0, v1));
            // Pinned nodes do not move; roller nodes move along their track, which the kick's
            // projected force and this product both see.
            visc -= 0.5 * (dot(fv[k], v0) + dot(fv[k], v1));
        }
        self.ledger.damping += self.plan.alpha * dt * diss + dt * visc;
    }

    /// True when no tool can reach the surface this step, no cut is open and the solid is at rest.
    fn can_sleep(&self, tools: &[PosedTool]) -> bool {
        if !self.cuts.is_empty() {
            return false;
        }
        let ke = self.kinetic_energy();
        if ke > SLEEP_KINETIC_FRACTION * self.snapshot.elastic_nj.max(0.0) * 1e3 && ke > 0.0 {
            return false;
        }
        let top = self.mesh.top_row();
        tools.iter().all(|t| {
            let travel = len(sub([t.p1.translation.x, t.p1.translation.y], [t.p0.translation.x, t.p0.translation.y])) + t.reach * t.p0.rotation.angle_between(&t.p1.rotation).abs();
            let margin = 2.0 * self.mesh.h + travel;
            (0..self.mesh.cols).all(|i| {
                let x = self.x[self.mesh.node(i, top)];
                t.distance_lower_bound(&t.p0, x) > margin && t.distance_lower_bound(&t.p1, x) > margin
            })
        })
    }

    /// Kinetic energy ½ Σ m |v|², µN·µm.
    pub(super) fn kinetic_energy(&self) -> f64 {
        0.5 * self.m.iter().zip(&self.v).map(|(m, v)| m * dot(*v, *v)).sum::<f64>()
    }

    /// The leapfrog kinetic energy ½ Σ m v_(k−1/2)·v_(k+1/2) with the next half-step velocity
    /// predicted from the forces `f` at x_k (before impulses), µN·µm. Leapfrog conserves this plus
    /// U(x_k) exactly for a linear solid, and the impulses' work J·v̄ is booked in the same form; ½ m |v|²
    /// would be off by O((ω dt)²) of the element-scale ringing, which the cut's grip excites.
    pub(super) fn leapfrog_kinetic(&self, f: &[V2]) -> f64 {
        let dt = self.plan.dt_sub();
        let c1 = 1.0 - self.plan.alpha * dt;
        let mut ke = 0.0;
        for k in 0..self.v.len() {
            let im = self.inv_m[k];
            if im == 0.0 {
                continue;
            }
            let v = self.v[k];
            ke += self.m[k] * dot(v, [c1 * v[0] + dt * f[k][0] * im, c1 * v[1] + dt * f[k][1] * im]);
        }
        for &(k, t) in &self.slide {
            let v = dot(self.v[k], t);
            if self.m[k] > 0.0 {
                ke += self.m[k] * v * (c1 * v + dt * dot(f[k], t) / self.m[k]);
            }
        }
        0.5 * ke
    }

    /// Strain energy (µN·µm) and internal forces at the current positions (one element pass).
    pub(super) fn strain_energy_and_forces(&self) -> (f64, Vec<V2>) {
        let mut f = vec![[0.0; 2]; self.x.len()];
        if self.plan.tau_us > 0.0 {
            add_viscous_forces(&self.mesh.tri, &self.el, &self.lame, self.plan.tau_us, &self.v, &mut f);
        }
        let e = add_forces::<true>(&self.mesh.tri, &self.el, &self.params, &self.x, &mut f, &[]).energy;
        (e, f)
    }

    /// The energy account with the strain energy `se` and kinetic energy `ke` (µN·µm).
    pub(super) fn energies_with(&self, se: f64, ke: f64) -> SolidEnergies {
        let l = &self.ledger;
        let unspent = l.chip_removed - l.credit_spent;
        let residual = l.tool_work - (se + ke + l.fracture + l.friction + l.damping + l.contact + unspent);
        let nj = units::un_um_to_nj;
        SolidEnergies {
            elastic_nj: nj(se),
            kinetic_nj: nj(ke),
            tool_work_nj: nj(l.tool_work),
            fracture_nj: nj(l.fracture),
            friction_nj: nj(l.friction),
            damping_nj: nj(l.damping),
            contact_nj: nj(l.contact),
            chip_removed_nj: nj(l.chip_removed),
            chip_unspent_nj: nj(unspent),
            release_nj: 0.0,
            residual_nj: nj(residual),
            residual_rel: residual.abs() / l.tool_work.abs().max(1e-30),
        }
    }

    /// The energy account now, nJ (strain energy at the current positions, leapfrog kinetic energy).
    pub fn energies(&self) -> SolidEnergies {
        let (se, f) = self.strain_energy_and_forces();
        self.energies_with(se, self.leapfrog_kinetic(&f))
    }

    fn report(&mut self, tools: &[PosedTool], acc: Vec<ToolAcc>, n: usize) -> Result<StepReport, PlaqueError> {
        let dt = self.plan.dt;
        let wall_pressure = self.quasi_static_wall_pressure()?;
        let loads = tools.iter().zip(acc).map(|(t, a)| self.tool_load(t, a, dt)).collect();
        let mach = tools.iter().map(|t| len(sub([t.p1.translation.x, t.p1.translation.y], [t.p0.translation.x, t.p0.translation.y])) / dt).fold(0.0, f64::max) / self.plan.c_s_min;
        let area = self.removed_area_step;
        Ok(StepReport {
            time_us: self.time_us,
            tools: loads,
            removed_area_um2: area,
            removed_volume_um3: area * self.thickness,
            debris: std::mem::take(&mut self.closed),
            depth_of_cut_um: self.depth_of_cut,
            cut_into_media: self.cut_into_media,
            wall_pressure,
            energies: self.snapshot,
            substeps: n,
            sleeping: self.sleeping,
            mach,
            max_stretch: self.max_stretch,
            stretch_warning: self.max_stretch > STRETCH_LIMIT,
            grooves_um: self.grooves_deformed(),
        })
    }

    fn tool_load(&self, t: &PosedTool, a: ToolAcc, dt: f64) -> ToolLoad {
        let on_tool = |j: V2| [-j[0] / dt, -j[1] / dt];
        let total = [a.impulse[0] + a.tie[0], a.impulse[1] + a.tie[1]];
        ToolLoad {
            id: t.id,
            force_un: on_tool(total),
            torque_un_um: a.torque / dt,
            normal_force_un: on_tool(a.normal),
            normal_force_magnitude_un: a.normal_mag / dt,
            tangential_force_un: on_tool(a.tangential),
            cutting_force_un: on_tool(a.tie),
            contacts: a.contacts.iter().map(|(p, j)| super::ContactPoint { point_um: *p, force_un: on_tool(*j) }).collect(),
            cutting: self.cuts.iter().any(|c| c.tool_id == t.id),
            work_nj: units::un_um_to_nj(a.work),
        }
    }

    /// Discretisation and time-plan numbers.
    pub fn diagnostics(&self) -> SolidDiagnostics {
        let p = &self.plan;
        let nq = self.mesh.quads();
        SolidDiagnostics {
            nodes: self.x.len(),
            triangles: self.mesh.tri.len(),
            columns: self.mesh.cols,
            rows: self.mesh.nr,
            memory_bytes: self.memory_bytes(),
            h_um: self.mesh.h,
            min_plaque_um: self.mesh.t_min,
            window_s_um: self.window_s,
            mass_scale: p.max_scale,
            mean_mass_scale: self.mean_mass_scale(),
            shear_wave_speed_um_per_us: p.c_s_min,
            dilatational_wave_speed_um_per_us: p.c_p_max,
            design_mach: p.design_mach,
            substeps: p.n_sub,
            substep_us: p.dt / p.n_sub as f64,
            critical_substep_us: self.critical_substep(),
            lowest_mode_rad_per_us: p.omega1,
            damping_per_us: p.alpha,
            max_stretch: self.max_stretch,
            sleeping: self.sleeping && nq > 0,
        }
    }

    /// Total scaled mass over total real mass.
    fn mean_mass_scale(&self) -> f64 {
        let (mut scaled, mut real) = (0.0, 0.0);
        for q in 0..self.rho_q.len() {
            let w = self.el.w[2 * q] + self.el.w[2 * q + 1];
            scaled += self.rho_q[q] * w;
            real += self.plan.rho_real[self.el.mat[q] as usize] * w;
        }
        scaled / real.max(1e-300)
    }

    /// 2/ω_max over all cells at their scaled densities, µs.
    fn critical_substep(&self) -> f64 {
        let w2 = (0..self.rho_q.len()).map(|q| self.el.rho_omega2[2 * q].max(self.el.rho_omega2[2 * q + 1]) / self.rho_q[q]).fold(0.0, f64::max);
        2.0 / w2.sqrt().max(1e-300)
    }

    fn memory_bytes(&self) -> usize {
        let f = std::mem::size_of::<f64>();
        let nodes = self.x.len() * (2 * 2 + 2 + 2 + 2) * f + self.x.len() * (f + 1);
        let tris = self.mesh.tri.len() * (12 + 4 * f + 2 * f + 1);
        let quads = self.el.mat.len();
        nodes + tris + quads + self.surface.len() * 2 * f + self.x.len() * MeshSpec::static_solve_bytes_per_node(self.mesh.nr)
    }

    /// Simulated time, µs.
    pub fn time_us(&self) -> f64 {
        self.time_us
    }

    /// Closes every open cut (e.g. at the end of a stroke) and returns the pieces it removed.
    pub fn finish_cut(&mut self) -> Vec<DebrisPiece> {
        let ids: Vec<u32> = self.cuts.iter().map(|c| c.tool_id).collect();
        for id in ids {
            self.release(id);
        }
        std::mem::take(&mut self.closed)
    }

    pub(super) fn close_cuts_of_absent_tools(&mut self, tools: &[PosedTool]) {
        let absent: Vec<u32> = self.cuts.iter().map(|c| c.tool_id).filter(|id| !tools.iter().any(|t| t.id == *id)).collect();
        for id in absent {
            self.release(id);
        }
    }

    /// The deformed mesh for drawing.
    pub fn mesh_view(&self) -> super::MeshView<'_> {
        let top = self.mesh.top_row();
        super::MeshView {
            nodes_um: &self.x,
            reference_um: &self.mesh.x_ref,
            triangles: &self.mesh.tri,
            layers: &self.layers,
            surface_um: (0..self.mesh.cols).map(|i| self.x[self.mesh.node(i, top)]).collect(),
            grooves_um: self.grooves_deformed(),
            removed_um: &self.removed_outlines,
            wall_pressure: self.wall_pressure_profile(),
        }
    }
}

/// True for quad `q` of a column pair inside the fine zone `fine` (the tools' reach), where the
/// Mach rule is enforced.
fn in_reach(mesh: &Mesh, q: usize, fine: [f64; 2]) -> bool {
    let i = q / (mesh.nr - 1);
    let mid = 0.5 * (mesh.s[i] + mesh.s[i + 1]);
    mid >= fine[0] - 1e-9 && mid <= fine[1] + 1e-9
}

/// Substeps per caller step that keep the tool at `max_mach` of the scaled shear wave speed of every
/// cell in reach: cell q (real ω_q, real c_s) gets the factor max(1, (ω_q dt_s / 2S)²), so
/// c_s/√factor ≥ v/M needs dt_s ≤ 2S c_s M/(v ω_q).
fn substeps_for_mach(t: &TimeSpec, mats: &[SolidMaterial; 2], el: &Elements, mesh: &Mesh, rho_real: [f64; 2], fine: [f64; 2]) -> usize {
    let mut need: f64 = 1.0;
    for q in (0..el.mat.len()).filter(|q| in_reach(mesh, *q, fine)) {
        let mat = el.mat[q] as usize;
        let omega = (el.rho_omega2[2 * q].max(el.rho_omega2[2 * q + 1]) / rho_real[mat]).sqrt();
        let c_s = mats[mat].shear_wave_speed_um_per_us(1.0);
        need = need.max(t.dt_us * t.tool_speed_um_per_us * omega / (2.0 * STABILITY_SAFETY * c_s * t.max_mach));
    }
    need.ceil().min(1e7) as usize
}

/// Substeps and selective mass scaling from the caller's [`TimeSpec`] (rule in the module docs).
fn time_plan(t: &TimeSpec, mats: &[SolidMaterial; 2], el: &Elements, mesh: &Mesh, w: &LayerWindow, fine: [f64; 2]) -> Result<TimePlan, PlaqueError> {
    let rho_real = mats.map(|m| m.density_ng_per_um3(1.0));
    let omega2 = (0..el.w.len()).map(|tr| el.rho_omega2[tr] / rho_real[el.mat[tr / 2] as usize]).fold(0.0, f64::max);
    let dt_crit_real = 2.0 * STABILITY_SAFETY / omega2.sqrt();
    let n_for = |scale: f64| (t.dt_us / (dt_crit_real * scale.max(1.0).sqrt())).ceil().max(1.0) as usize;
    let n_sub = match (t.mass_scale, t.substeps) {
        (Some(_), Some(_)) => {
            return Err(PlaqueError::Invalid {
                field: "time".into(),
                problem: "both `substeps` and `mass_scale` are given".into(),
                hint: "give one of them (or neither: the Mach rule chooses)",
            });
        }
        (None, Some(n)) => n,
        (Some(s), None) => n_for(s),
        (None, None) => substeps_for_mach(t, mats, el, mesh, rho_real, fine),
    };
    let mut plan = TimePlan {
        dt: t.dt_us,
        n_sub,
        max_scale: 1.0,
        alpha: 0.0,
        tau_us: 0.0,
        omega1: 0.0,
        c_s_min: f64::INFINITY,
        c_p_max: 0.0,
        design_mach: 0.0,
        rho_real,
        static_window_steps: 1,
    };
    let allowed = plan.omega2_allowed();
    let mut c_p_max: f64 = 0.0;
    for q in 0..el.mat.len() {
        let m = &mats[el.mat[q] as usize];
        let rho = rho_real[el.mat[q] as usize].max(el.rho_omega2[2 * q].max(el.rho_omega2[2 * q + 1]) / allowed);
        let scale = rho / rho_real[el.mat[q] as usize];
        plan.max_scale = plan.max_scale.max(scale);
        if in_reach(mesh, q, fine) {
            plan.c_s_min = plan.c_s_min.min(m.shear_wave_speed_um_per_us(scale));
        }
        c_p_max = c_p_max.max(m.dilatational_wave_speed_um_per_us(scale));
    }
    if !plan.c_s_min.is_finite() {
        plan.c_s_min = mats.iter().map(|m| m.shear_wave_speed_um_per_us(plan.max_scale)).fold(f64::INFINITY, f64::min);
    }
    plan.c_p_max = c_p_max;
    plan.design_mach = t.tool_speed_um_per_us / plan.c_s_min;
    plan.omega1 = lowest_mode(mats, mesh, el, w, &plan, true);
    let real_period_us = 2.0 * std::f64::consts::PI / lowest_mode(mats, mesh, el, w, &plan, false);
    plan.static_window_steps = ((real_period_us / t.dt_us).floor() as usize).max(1);
    plan.alpha = 2.0 * t.damping_ratio * plan.omega1;
    plan.tau_us = GRID_DAMPING_RATIO * plan.dt_sub() / STABILITY_SAFETY;
    Ok(plan)
}

/// The window's lowest mode, rad/µs: the quarter-wave mode of a fine-zone column,
/// ω₁ = (π/2) √(k_eff/(T M)) √(1 + 4T²/L²) with k_eff the series shear (rollers: P-wave) modulus,
/// T the column height, M its mass per unit area (`scaled`: after the mass scaling, else real) and L
/// the window length (pinned ends).
fn lowest_mode(mats: &[SolidMaterial; 2], mesh: &Mesh, el: &Elements, w: &LayerWindow, plan: &TimePlan, scaled: bool) -> f64 {
    let allowed = plan.omega2_allowed();
    let modulus = |m: &SolidMaterial| {
        let (mu, lambda) = m.lame_un_per_um2();
        if w.bottom == BottomSupport::Rollers {
            lambda + 2.0 * mu
        } else {
            mu
        }
    };
    let len = mesh.s[mesh.cols - 1] - mesh.s[0];
    let mut best = f64::INFINITY;
    for i in 0..mesh.cols - 1 {
        let (mut height, mut compliance, mut mass) = (0.0, 0.0, 0.0);
        for j in 0..mesh.nr - 1 {
            let q = mesh.quad(i, j);
            let dn = mesh.n_ref[mesh.node(i, j + 1)] - mesh.n_ref[mesh.node(i, j)];
            let mat = el.mat[q] as usize;
            let rho = if scaled { plan.rho_real[mat].max(el.rho_omega2[2 * q].max(el.rho_omega2[2 * q + 1]) / allowed) } else { plan.rho_real[mat] };
            height += dn;
            compliance += dn / modulus(&mats[mat]);
            mass += rho * dn;
        }
        let ends = if w.ends == EndSupport::Pinned { 1.0 + 4.0 * height * height / (len * len) } else { 1.0 };
        best = best.min(0.5 * std::f64::consts::PI * (1.0 / (compliance * mass)).sqrt() * ends.sqrt());
    }
    best
}
