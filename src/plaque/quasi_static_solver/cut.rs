//! The cut law in the quasi-static solver: the explicit solver's law (module docs of
//! [`crate::plaque`], "The cut law"), applied once per caller step to the converged equilibrium.
//!
//! - **Grip**: while an edge grips, its contacts stick whatever the friction (the solve holds
//!   them); the crack starts when the contacts' converged push along the cutting point's motion
//!   reaches G_c t, or at the grip's failure stretch ([`PlaqueSolid::grip_push`], shared with the
//!   explicit solver).
//! - **Advance and removal**: the crack tip moves to the material point at the cutting point E,
//!   paid for by the chip's released energy and by the tool's resistance; the columns behind it
//!   are lowered and remapped (the explicit solver's `cut_geometry`, which uses positions only).
//!   The resistance acts on the tool alone: its force is the energy paid over E's travel, as in
//!   the explicit solver, with the step's impulse read as force × step.
//! - **The chip** (surface nodes above the groove line ahead of the tip) is not held against the
//!   cutting tool.
//! - **Release**: a remap leaves the tissue out of equilibrium; it is solved again with the tools
//!   held where they are, and the strain energy it loses on the way is booked as the release (the
//!   dynamic solver's ringing after the same event, damped). Tools that do not move do no work, so
//!   the release is the energy drop less the friction and contact terms of that solve.

use parry2d_f64::math::Pose;

use super::contact::Mode;
use super::QuasiStaticSolid;
use crate::plaque::solid::ToolAcc;
use crate::plaque::tool::PosedTool;
use crate::plaque::vec2::{len, sub};

impl QuasiStaticSolid {
    /// The cut law on the converged state of a caller step whose tools went from `p0` to `p1`:
    /// returns each tool's accumulator (the resistance, as an impulse on the tissue's side over
    /// the step) and whether a column was remapped.
    pub(super) fn apply_cut_law(&mut self, tools: &[PosedTool]) -> (Vec<ToolAcc>, bool) {
        let dt = self.dt_us;
        let poses: Vec<(Pose, Pose)> = tools.iter().map(|t| (t.p0, t.p1)).collect();
        let mut acc: Vec<ToolAcc> = tools.iter().map(|_| ToolAcc::new(self.model.mesh.cols)).collect();
        let remaps = self.model.remaps;
        self.grip_phase(tools, &poses, dt);
        self.model.cut_geometry(tools, &poses, &mut acc, dt);
        self.mark_pressed_near_edge(tools, &mut acc);
        self.model.engage(tools, &poses, &acc, dt);
        self.hold_gripped_contacts(tools);
        (acc, self.model.remaps != remaps)
    }

    /// The stick phase of every gripping cut: release when its tool has no contact left, else the
    /// shared decision on the tool's converged push.
    fn grip_phase(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], dt: f64) {
        let mut release = Vec::new();
        for c in 0..self.model.cuts.len() {
            if self.model.cuts[c].cutting {
                continue;
            }
            let id = self.model.cuts[c].tool_id;
            let Some(ti) = tools.iter().position(|t| t.id == id) else { continue };
            let mut push = [0.0; 2];
            let mut touching = false;
            for k in self.contacts.iter().filter(|k| k.tool == id) {
                push = [push[0] + k.force[0], push[1] + k.force[1]];
                touching = true;
            }
            let (p0, p1) = poses[ti];
            if !touching || !self.model.grip_push(c, &tools[ti], &p0, &p1, [push[0] * dt, push[1] * dt], dt) {
                release.push(id);
            }
        }
        for id in release {
            self.model.release(id);
        }
    }

    /// Marks each cutting tool that holds a contact near its cutting point (the edge grips what it
    /// touches there), with the explicit solver's radius.
    fn mark_pressed_near_edge(&self, tools: &[PosedTool], acc: &mut [ToolAcc]) {
        let nr = self.model.mesh.nr;
        for (ti, tool) in tools.iter().enumerate() {
            if !tool.cuts {
                continue;
            }
            let e = self.model.cutting_point(tool, &tool.p1);
            acc[ti].pressed_near_edge = self.contacts.iter().filter(|c| c.tool == tool.id).any(|c| {
                let col = c.node / nr;
                len(sub(self.model.x[c.node], e)) <= self.model.engage_radius(col).max(0.5 * tool.reach)
            });
        }
    }

    /// A tool that grips holds its slipping contacts where they are.
    fn hold_gripped_contacts(&mut self, tools: &[PosedTool]) {
        for c in &mut self.contacts {
            if !matches!(c.mode, Mode::Slip { .. }) || !self.model.gripping(c.tool) {
                continue;
            }
            let Some(tool) = tools.iter().find(|t| t.id == c.tool) else { continue };
            c.mode = Mode::Stick { local: super::contact::to_local(&tool.p1, self.model.x[c.node]) };
        }
    }

    /// True when surface node `k` is chip of `tool`'s running cut (not held against that tool).
    pub(super) fn is_chip(&self, tool: &PosedTool, k: usize) -> bool {
        let nr = self.model.mesh.nr;
        let i = k / nr;
        self.model.chip_line(tool).is_some_and(|line| line.holds_from(self.model.mesh.s[i], self.model.mesh.surface(i), -1e-6 * self.model.mesh.h))
    }

    /// The open cut's phase for a message: ", the edge gripping" or ", a crack running", or "".
    pub(super) fn cut_state(&self) -> &'static str {
        match self.model.cuts.first() {
            Some(c) if c.cutting => ", a crack running",
            Some(_) => ", the edge gripping",
            None => "",
        }
    }
}
