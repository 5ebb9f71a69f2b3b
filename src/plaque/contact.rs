//! Node-vs-tool contact by projection, with Coulomb friction (module docs of [`crate::plaque`]).

use parry2d_f64::math::Pose;

use super::solid::{PlaqueSolid, ToolAcc};
use super::tool::PosedTool;
use super::vec2::{add, dot, len, scale, sub, V2};

/// One contact impulse of a substep, kept until the drift so that its energy can be booked with
/// the node's mean velocity v̄ = (v_old + v_new)/2 over the substep (leapfrog-consistent: a node held
/// at rest by a fixed tool does no work and dissipates nothing).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactRec {
    pub node: usize,
    /// Normal impulse on the node, µN·µs.
    pub jn: V2,
    /// Tangential (friction) impulse on the node, µN·µs.
    pub jt: V2,
    /// Velocity of the tool's material point at the contact, µm/µs.
    pub v_tool: V2,
}

/// The contact impulse of a node of mass `m` at predicted velocity `v` against a tool moving at
/// `v_tool` whose outline is `depth` away along the outward normal `n`: (normal impulse magnitude,
/// tangential impulse). The normal part puts the node on the outline at the substep's end; the
/// tangential part sticks (zero relative tangential velocity) if that needs at most μ J_n, else slips.
pub(crate) fn contact_impulse(m: f64, v: V2, v_tool: V2, n: V2, depth: f64, mu: f64, dt: f64) -> (f64, V2) {
    let jn = m * depth / dt;
    let v_n = [v[0] + n[0] * depth / dt, v[1] + n[1] * depth / dt];
    let rel = sub(v_n, v_tool);
    let rel_t = sub(rel, scale(n, dot(rel, n)));
    let stick = scale(rel_t, -m);
    let ls = len(stick);
    let jt = if ls <= mu * jn || ls == 0.0 { stick } else { scale(stick, mu * jn / ls) };
    (jn, jt)
}

/// Largest normal correction per substep, in units of h.
pub(crate) const MAX_PUSH_OUT: f64 = 0.1;

/// Fastest push-out of material found inside a tool, in units of the slowest (mass-scaled) shear
/// wave speed: material the chip rule let in returns as a subsonic motion, not as a shock that
/// outruns the cells (at 0.1 h per substep alone it moved at about Mach 3 at h = 0.5 µm, and the
/// default scene's five strokes diverged in the fourth).
const PUSH_OUT_MACH: f64 = 0.2;

impl PlaqueSolid {
    /// Largest normal correction of a substep of `dt` µs, µm.
    pub(super) fn max_push_out(&self, dt: f64) -> f64 {
        (MAX_PUSH_OUT * self.mesh.h).min(PUSH_OUT_MACH * self.plan.c_s_min * dt)
    }

    /// Projects every surface node that the tools' end-of-substep poses would contain.
    pub(super) fn contacts(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], acc: &mut [ToolAcc], dt: f64) {
        let top = self.mesh.top_row();
        for (ti, tool) in tools.iter().enumerate() {
            let (p0, p1) = poses[ti];
            let origin = [p1.translation.x, p1.translation.y];
            let chip = self.chip_line(tool);
            let mu = if self.gripping(tool.id) { f64::INFINITY } else { tool.friction };
            let edge = if tool.cuts { Some(self.cutting_point(tool, &p1)) } else { None };
            acc[ti].pressed_near_edge = false;
            acc[ti].normal_substep = [0.0; 2];
            acc[ti].tangential_substep = [0.0; 2];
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
                // A node found deep inside (material the chip rule let in) is pushed out over several
                // substeps, not in one violent jump.
                let depth = pen.depth.min(self.max_push_out(dt));
                let (jn, jt) = contact_impulse(m, v, v_tool, pen.normal, depth, mu, dt);
                let j = [jn * pen.normal[0] + jt[0], jn * pen.normal[1] + jt[1]];
                self.v[k] = [v[0] + j[0] / m, v[1] + j[1] / m];
                self.scratch.contact_log.push(ContactRec { node: k, jn: scale(pen.normal, jn), jt, v_tool });
                let a = &mut acc[ti];
                a.work += dot(j, v_tool);
                a.normal = [a.normal[0] + jn * pen.normal[0], a.normal[1] + jn * pen.normal[1]];
                a.normal_mag += jn;
                a.normal_substep = [a.normal_substep[0] + jn * pen.normal[0], a.normal_substep[1] + jn * pen.normal[1]];
                a.tangential_substep = [a.tangential_substep[0] + jt[0], a.tangential_substep[1] + jt[1]];
                a.tangential = [a.tangential[0] + jt[0], a.tangential[1] + jt[1]];
                a.add_contact(i, pen.surface, origin, j);
                if let Some(e) = edge {
                    if len(sub(pen.surface, e)) <= self.engage_radius(i).max(0.5 * tool.reach) {
                        a.pressed_near_edge = true;
                    }
                }
            }
        }
    }

    /// Books the energy of the substep's contact and tie impulses with the nodes' mean velocities
    /// (after the drift): tool work J·v_tool, friction J_t·(v_tool − v̄), inelastic normal loss
    /// J_n·(v_tool − v̄).
    pub(super) fn settle_impulses(&mut self) {
        let (v_prev, v) = (&self.v_prev, &self.v);
        let mean = |k: usize| scale(add(v_prev[k], v[k]), 0.5);
        let scratch = &mut self.scratch;
        let mut l = self.ledger;
        let n_nodes = self.x.len();
        for c in &scratch.contact_log {
            let rel = sub(c.v_tool, mean(c.node));
            l.tool_work += dot(add(c.jn, c.jt), c.v_tool);
            l.contact += dot(c.jn, rel);
            l.friction += dot(c.jt, rel);
            scratch.statics.add_impulse(n_nodes, c.node, add(c.jn, c.jt));
        }
        for t in &scratch.tie_log {
            let vb = t.nodes.iter().zip(t.w).fold([0.0; 2], |p, (k, w)| add(p, scale(mean(*k), w)));
            l.tool_work += dot(t.j, t.v_e);
            l.contact += dot(t.j, sub(t.v_e, vb));
            for (k, w) in t.nodes.iter().zip(t.w) {
                scratch.statics.add_impulse(n_nodes, *k, scale(t.j, w));
            }
        }
        self.ledger = l;
        self.scratch.contact_log.clear();
        self.scratch.tie_log.clear();
    }

    /// Distance from the cutting point within which a pressed node engages the cut law, µm (at
    /// least half the tool's size, so that the rule does not shrink with the mesh).
    pub(super) fn engage_radius(&self, col: usize) -> f64 {
        let s = &self.mesh.s;
        let l = if col > 0 { s[col] - s[col - 1] } else { s[1] - s[0] };
        let r = if col + 1 < s.len() { s[col + 1] - s[col] } else { l };
        1.5 * l.max(r)
    }
}
