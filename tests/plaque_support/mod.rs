//! Shared builders of the plaque verification tests: flat layers on a straight wall, tools, drives.
#![allow(dead_code)]

use microlancet::plaque::{BottomSupport, EndSupport, LayerWindow, MeshSpec, PlaqueSolid, SolidMaterial, StepReport, TimeSpec, Tool, ToolShape};
use parry2d_f64::math::{Pose, Vector};

/// A material with tissue density.
pub fn material(e_mpa: f64, nu: f64, gc_j_per_m2: f64) -> SolidMaterial {
    SolidMaterial { youngs_modulus_mpa: e_mpa, poisson_ratio: nu, density_kg_per_m3: 1050.0, fracture_energy_j_per_m2: gc_j_per_m2, failure_strain: 0.2 }
}

/// A flat layer on the wall y = 0 (inward normal +y), the window spanning x ∈ [0, width]:
/// plaque of thickness `t_um` on media of `media_um`, the fine zone `fine_x` (x-range) to depth `fine_depth`.
pub struct Layer {
    pub width: f64,
    pub t_um: f64,
    pub media_um: f64,
    pub plaque: SolidMaterial,
    pub media: SolidMaterial,
    pub fine_x: [f64; 2],
    pub fine_depth: f64,
    pub bottom: BottomSupport,
    pub ends: EndSupport,
}

/// Margin of wall beyond the window on each side, µm.
pub const MARGIN: f64 = 10.0;

impl Layer {
    pub fn window(&self) -> LayerWindow {
        let w = self.width;
        LayerWindow {
            wall_um: vec![[-MARGIN, 0.0], [w + MARGIN, 0.0]],
            inward_normals: vec![[0.0, 1.0], [0.0, 1.0]],
            s_range_um: [MARGIN, MARGIN + w],
            plaque_profile_um: vec![[0.0, self.t_um], [w + 2.0 * MARGIN, self.t_um]],
            plaque: self.plaque,
            media: self.media,
            media_thickness_um: self.media_um,
            fine_zone_s_um: [self.fine_x[0] + MARGIN, self.fine_x[1] + MARGIN],
            fine_depth_um: self.fine_depth,
            bottom: self.bottom,
            ends: self.ends,
        }
    }

    pub fn solid(&self, mesh: &MeshSpec, time: &TimeSpec) -> PlaqueSolid {
        PlaqueSolid::new(&self.window(), mesh, time, 30.0).expect("valid layer")
    }
}

/// A tool at vessel-frame position `p` (no rotation) moving to `q` in one step.
pub fn tool(id: u32, shape: &ToolShape, p: [f64; 2], q: [f64; 2], friction: f64, cuts: bool) -> Tool {
    Tool { id, shape: shape.clone(), pose_start: Pose::translation(p[0], p[1]), pose_end: Pose::translation(q[0], q[1]), friction, cuts, push_limit_un: f64::INFINITY }
}

/// A rectangle [x0, x1] × [y0, y1] in the tool frame.
pub fn rectangle(x0: f64, x1: f64, y0: f64, y1: f64) -> ToolShape {
    ToolShape::Convex { points_um: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]] }
}

/// A symmetric wedge with its edge at the tool origin pointing −y, half-angle `half_deg`, height `h`.
pub fn wedge(half_deg: f64, h: f64) -> ToolShape {
    let w = h * half_deg.to_radians().tan();
    ToolShape::Convex { points_um: vec![[0.0, 0.0], [w, h], [-w, h]] }
}

/// Runs `steps` caller steps with one tool at `path(k)` (start of step k) and returns the reports.
pub fn drive(solid: &mut PlaqueSolid, steps: usize, mut tools_at: impl FnMut(usize) -> Vec<Tool>) -> Vec<StepReport> {
    (0..steps).map(|k| solid.step(&tools_at(k)).expect("step")).collect()
}

/// 2-D Hertz: a cylinder of radius R pressed with P' per unit thickness on a half-plane of E*:
/// the half-width a = √(4 P' R/(π E*)) and the peak pressure p₀ = 2 P'/(π a).
pub fn hertz(p_line: f64, r: f64, e_star: f64) -> (f64, f64) {
    let a = (4.0 * p_line * r / (std::f64::consts::PI * e_star)).sqrt();
    (a, 2.0 * p_line / (std::f64::consts::PI * a))
}

/// Radius of [`cylinder_press`]'s cylinder, µm; its axis is at x = [`CYLINDER_X_UM`].
pub const CYLINDER_R_UM: f64 = 100.0;
/// Where [`cylinder_press`]'s cylinder presses, µm.
pub const CYLINDER_X_UM: f64 = 100.0;

/// A rigid frictionless cylinder (R = [`CYLINDER_R_UM`]) pressed 0.1 µm into a thick block of `m`
/// (200 µm wide, 100 µm deep, base and ends pinned, fine zone x ∈ [90, 110] µm to 2 µm deep) at
/// element size `h`, over a 600-step ramp and a 600-step hold: the solid and every step's report.
/// A 2-D Hertz contact: the half-width a ≈ 6 µm is far below R and the depth.
pub fn cylinder_press(m: SolidMaterial, h: f64) -> (PlaqueSolid, Vec<StepReport>) {
    let (width, depth, r) = (200.0, 100.0, CYLINDER_R_UM);
    let layer = Layer { width, t_um: depth, media_um: 0.0, plaque: m, media: m, fine_x: [90.0, 110.0], fine_depth: 2.0, bottom: BottomSupport::Pinned, ends: EndSupport::Pinned };
    let time = TimeSpec { substeps: Some(10), ..TimeSpec::new(1.0, 1e-3) };
    let mut solid = layer.solid(&MeshSpec::new(h), &time);
    let ball = ToolShape::Ball { radius_um: r };
    let press = 0.1; // µm below the first touch
    let (ramp_steps, hold_steps) = (600, 600);
    let yc = |k: usize| depth + r - press * ramp(k as f64 / ramp_steps as f64);
    let x = CYLINDER_X_UM;
    let reports = drive(&mut solid, ramp_steps + hold_steps, |k| vec![tool(1, &ball, [x, yc(k)], [x, yc(k + 1)], 0.0, false)]);
    (solid, reports)
}

/// Smooth 0 → 1 ramp over [0, 1] (half cosine).
pub fn ramp(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    0.5 - 0.5 * (std::f64::consts::PI * x).cos()
}

pub fn v(x: f64, y: f64) -> Vector {
    Vector::new(x, y)
}
