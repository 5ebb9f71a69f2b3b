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

/// Smooth 0 → 1 ramp over [0, 1] (half cosine).
pub fn ramp(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    0.5 - 0.5 * (std::f64::consts::PI * x).cos()
}

pub fn v(x: f64, y: f64) -> Vector {
    Vector::new(x, y)
}
