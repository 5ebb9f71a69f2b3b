//! Node-vs-tool contact by projection, with Coulomb friction (module docs of [`crate::plaque`]).

use parry2d_f64::math::Pose;

use super::solid::{PlaqueSolid, ToolAcc};
use super::tool::PosedTool;
use super::vec2::{dot, len, scale, sub, V2};

/// Energy bookkeeping of one contact impulse, µN·µm.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ImpulseEnergy {
    pub work: f64,
    pub normal_loss: f64,
    pub friction_loss: f64,
}

/// The contact impulse of a node of mass `m` at predicted velocity `v` against a tool moving at
/// `v_tool` whose outline is `depth` away along the outward normal `n`: (normal impulse, tangential
/// impulse, energies). The normal part puts the node on the outline at the substep's end; the
/// tangential part sticks (zero relative tangential velocity) if that needs at most μ J_n, else slips.
pub(crate) fn contact_impulse(m: f64, v: V2, v_tool: V2, n: V2, depth: f64, mu: f64, dt: f64) -> (f64, V2, ImpulseEnergy) {
    let jn = m * depth / dt;
    let v_n = [v[0] + n[0] * depth / dt, v[1] + n[1] * depth / dt];
    let rel = sub(v_n, v_tool);
    let rel_t = sub(rel, scale(n, dot(rel, n)));
    let stick = scale(rel_t, -m);
    let ls = len(stick);
    let jt = if ls <= mu * jn || ls == 0.0 { stick } else { scale(stick, mu * jn / ls) };
    let dv_tool = sub(v_tool, v);
    let e = ImpulseEnergy {
        work: jn * dot(n, v_tool) + dot(jt, v_tool),
        normal_loss: jn * dot(dv_tool, n) - jn * jn / (2.0 * m),
        friction_loss: dot(jt, dv_tool) - dot(jt, jt) / (2.0 * m),
    };
    (jn, jt, e)
}

impl PlaqueSolid {
    /// Projects every surface node that the tools' end-of-substep poses would contain.
    pub(super) fn contacts(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], acc: &mut [ToolAcc], dt: f64) {
        let top = self.mesh.top_row();
        for (ti, tool) in tools.iter().enumerate() {
            let (p0, p1) = poses[ti];
            let origin = [p1.translation.x, p1.translation.y];
            let chip = self.chip_line(tool.id);
            let edge = if tool.cuts { Some(self.cutting_point(tool, &p1)) } else { None };
            acc[ti].pressed_near_edge = false;
            for i in 0..self.mesh.cols {
                let k = self.mesh.node(i, top);
                if self.inv_m[k] == 0.0 {
                    continue;
                }
                let (x, v) = (self.x[k], self.v[k]);
                let xp = [x[0] + dt * v[0], x[1] + dt * v[1]];
                let Some(pen) = tool.penetration(&p1, xp) else { continue };
                if chip.is_some_and(|c| c.holds(self.mesh.s[i], self.mesh.surface(i))) {
                    continue;
                }
                let m = self.m[k];
                let v_tool = PosedTool::point_velocity(&p0, &p1, pen.surface, dt);
                let (jn, jt, e) = contact_impulse(m, v, v_tool, pen.normal, pen.depth, tool.friction, dt);
                let j = [jn * pen.normal[0] + jt[0], jn * pen.normal[1] + jt[1]];
                self.v[k] = [v[0] + j[0] / m, v[1] + j[1] / m];
                self.ledger.tool_work += e.work;
                self.ledger.contact += e.normal_loss;
                self.ledger.friction += e.friction_loss;
                let a = &mut acc[ti];
                a.work += e.work;
                a.normal = [a.normal[0] + jn * pen.normal[0], a.normal[1] + jn * pen.normal[1]];
                a.normal_mag += jn;
                a.tangential = [a.tangential[0] + jt[0], a.tangential[1] + jt[1]];
                a.add_contact(i, pen.surface, origin, j);
                if let Some(e) = edge {
                    if len(sub(pen.surface, e)) <= self.engage_radius(i) {
                        a.pressed_near_edge = true;
                    }
                }
            }
        }
    }

    /// Distance from the cutting point within which a pressed node engages the cut law, µm.
    pub(super) fn engage_radius(&self, col: usize) -> f64 {
        let s = &self.mesh.s;
        let l = if col > 0 { s[col] - s[col - 1] } else { s[1] - s[0] };
        let r = if col + 1 < s.len() { s[col + 1] - s[col] } else { l };
        1.5 * l.max(r)
    }
}
