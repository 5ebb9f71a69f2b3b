//! The cut law at the edge: engagement, the tie (stick or energy-consistent slip), crack advance,
//! chip removal, release, debris (module docs of [`crate::plaque`]).

use parry2d_f64::math::Pose;

use super::elastic::deformation_gradient;
use super::measure::DebrisPiece;
use super::solid::{PlaqueSolid, ToolAcc};
use super::surface::interpolate;
use super::tool::PosedTool;
use super::vec2::{add, cross, dot, inv2, len, lerp, mat_vec, norm, scale, sub, V2};

/// One open cut: a crack tip tied to a tool's cutting point, and the groove it left.
#[derive(Debug, Clone)]
pub(crate) struct Cut {
    pub tool_id: u32,
    /// Crack tip X_tip, reference configuration, vessel frame, µm.
    pub tip: V2,
    /// The tip in wall coordinates (s, n), µm.
    pub tip_sn: [f64; 2],
    /// Triangle containing the tip.
    pub tri: usize,
    /// Unit direction of advance in the reference configuration.
    pub dir: V2,
    /// Unit direction of advance in (s, n).
    pub dir_sn: [f64; 2],
    /// Last groove vertex already applied to the surface, (s, n).
    pub last_sn: [f64; 2],
    /// Groove vertices (reference tip positions), µm.
    pub groove: Vec<V2>,
    /// The surface S at engagement (the removed region's top), (s, n).
    pub snapshot: Vec<[f64; 2]>,
    /// Area removed so far, µm².
    pub area: f64,
    /// Largest depth below the original surface, µm.
    pub max_depth: f64,
    /// s-range touched by the groove, µm.
    pub s_range: [f64; 2],
    /// Energy removed with the chip and not yet spent on crack advance, µN·µm.
    pub credit: f64,
}

/// Which surface nodes are chip (contact with the cutting tool not enforced).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChipLine {
    tip: [f64; 2],
    dir: [f64; 2],
    last_s: f64,
    half_spacing: f64,
}

impl ChipLine {
    /// True for a surface node at (s, n) above the groove line ahead of the last removal.
    pub(crate) fn holds(&self, s: f64, n: f64) -> bool {
        let [ds, dn] = self.dir;
        if ds.abs() > 0.2 {
            let ahead = (s - self.last_s) * ds.signum() > 1e-9;
            ahead && n > self.tip[1] + dn / ds * (s - self.tip[0]) - 1e-9
        } else {
            (s - self.tip[0]).abs() < self.half_spacing && n > self.tip[1]
        }
    }
}

/// What a tie substep decided.
enum Tie {
    Holding,
    Release,
}

/// The smaller root r ∈ [0, 1] of B r² − (A + Γ) r + Γ = 0: the impulse fraction whose dissipation
/// r A − r² B equals the fracture cost Γ (1 − r) of the slip it leaves (module docs).
fn slip_fraction(a: f64, b: f64, gamma: f64, force_rule: f64) -> f64 {
    let p = a + gamma;
    let disc = p * p - 4.0 * b * gamma;
    if disc < 0.0 || p <= 0.0 {
        return force_rule.clamp(0.0, 1.0);
    }
    (2.0 * gamma / (p + disc.sqrt())).clamp(0.0, 1.0)
}

impl PlaqueSolid {
    /// The cutting point E of `tool` at `pose`: its outline point deepest along −N, N the wall
    /// normal at the tool origin's arc length.
    pub(super) fn cutting_point(&self, tool: &PosedTool, pose: &Pose) -> V2 {
        let (s, _) = self.wall.coords([pose.translation.x, pose.translation.y]);
        let (_, n) = self.wall.frame(s);
        tool.deepest_point(pose, [-n[0], -n[1]])
    }

    /// The chip filter of `tool_id`'s open cut.
    pub(super) fn chip_line(&self, tool_id: u32) -> Option<ChipLine> {
        let c = self.cuts.iter().find(|c| c.tool_id == tool_id)?;
        let i = self.mesh.s.partition_point(|s| *s < c.tip_sn[0]).clamp(1, self.mesh.cols - 1);
        Some(ChipLine { tip: c.tip_sn, dir: c.dir_sn, last_s: c.last_sn[0], half_spacing: 0.5 * (self.mesh.s[i] - self.mesh.s[i - 1]) })
    }

    /// Barycentric coordinates of reference point `p` in triangle `t`.
    fn bary(&self, t: usize, p: V2) -> [f64; 3] {
        let a = self.mesh.x_ref[self.mesh.tri[t][0] as usize];
        let [b, c] = mat_vec(self.el.dm_inv[t], sub(p, a));
        [1.0 - b - c, b, c]
    }

    /// The triangle containing reference point `p` and its barycentric coordinates, walking the
    /// structured grid from quad `hint`; `None` outside the mesh.
    pub(super) fn locate(&self, p: V2, hint: usize) -> Option<(usize, [f64; 3])> {
        let nr1 = self.mesh.nr - 1;
        let (mut i, mut j) = ((hint / nr1).min(self.mesh.cols - 2), hint % nr1);
        let xr = |i: usize, j: usize| self.mesh.x_ref[self.mesh.node(i, j)];
        for _ in 0..4 * (self.mesh.cols + self.mesh.nr) {
            let q = self.mesh.quad(i, j);
            let mut best = (f64::NEG_INFINITY, 0, [0.0; 3]);
            for t in [2 * q, 2 * q + 1] {
                let b = self.bary(t, p);
                let worst = b[0].min(b[1]).min(b[2]);
                if worst >= -1e-9 {
                    return Some((t, b));
                }
                if worst > best.0 {
                    best = (worst, t, b);
                }
            }
            let (a, b, c, d) = (xr(i, j), xr(i + 1, j), xr(i + 1, j + 1), xr(i, j + 1));
            let sg = cross(sub(b, a), sub(d, a)).signum();
            if sg * cross(sub(b, a), sub(p, a)) < 0.0 {
                j = j.checked_sub(1)?;
            } else if sg * cross(sub(d, c), sub(p, c)) < 0.0 {
                j += 1;
                if j >= nr1 {
                    return None;
                }
            } else if sg * cross(sub(c, b), sub(p, b)) < 0.0 {
                i += 1;
                if i + 1 >= self.mesh.cols {
                    return None;
                }
            } else if sg * cross(sub(a, d), sub(p, d)) < 0.0 {
                i = i.checked_sub(1)?;
            } else {
                return (best.0 > -1e-6).then_some((best.1, best.2));
            }
        }
        None
    }

    /// (s, n) of a reference point in triangle `t` with barycentric `w`.
    fn wall_coords_of(&self, t: usize, w: [f64; 3]) -> [f64; 2] {
        let nr = self.mesh.nr;
        let mut sn = [0.0; 2];
        for (k, wk) in self.mesh.tri[t].iter().zip(w) {
            sn[0] += wk * self.mesh.s[*k as usize / nr];
            sn[1] += wk * self.mesh.n_ref[*k as usize];
        }
        sn
    }

    /// Σ w_a (x_a + dt v_a): the material point's position predicted at the substep's end.
    fn predicted_point(&self, t: usize, w: [f64; 3], dt: f64) -> V2 {
        let mut p = [0.0; 2];
        for (k, wk) in self.mesh.tri[t].iter().zip(w) {
            let (x, v) = (self.x[*k as usize], self.v[*k as usize]);
            p[0] += wk * (x[0] + dt * v[0]);
            p[1] += wk * (x[1] + dt * v[1]);
        }
        p
    }

    fn predicted_gradient(&self, t: usize, dt: f64) -> [f64; 4] {
        let tri = self.mesh.tri[t];
        let pts = tri.map(|k| {
            let (x, v) = (self.x[k as usize], self.v[k as usize]);
            [x[0] + dt * v[0], x[1] + dt * v[1]]
        });
        deformation_gradient([0, 1, 2], self.el.dm_inv[t], &pts)
    }

    /// G_c × thickness of the material at triangle `t`, µN.
    fn toughness_force(&self, t: usize) -> f64 {
        self.materials[self.el.mat[t / 2] as usize].fracture_energy_un_per_um() * self.thickness
    }

    /// The tie substep of every open cut (after the contacts, before the drift).
    pub(super) fn ties(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], acc: &mut [ToolAcc], dt: f64) {
        let mut release = Vec::new();
        for c in 0..self.cuts.len() {
            let id = self.cuts[c].tool_id;
            let Some(ti) = tools.iter().position(|t| t.id == id) else { continue };
            let (p0, p1) = poses[ti];
            if let Tie::Release = self.tie_substep(c, &tools[ti], &p0, &p1, &mut acc[ti], dt) {
                release.push(id);
            }
        }
        for id in release {
            self.release(id);
        }
    }

    fn tie_substep(&mut self, c: usize, tool: &PosedTool, p0: &Pose, p1: &Pose, acc: &mut ToolAcc, dt: f64) -> Tie {
        let e1 = self.cutting_point(tool, p1);
        let v_e = PosedTool::point_velocity(p0, p1, e1, dt);
        if !self.spend_credit(c, e1, dt) {
            return Tie::Release;
        }
        let (t, w) = (self.cuts[c].tri, self.bary(self.cuts[c].tri, self.cuts[c].tip));
        let nodes = self.mesh.tri[t].map(|k| k as usize);
        let inv_meff: f64 = nodes.iter().zip(w).map(|(k, wk)| wk * wk * self.inv_m[*k]).sum();
        if inv_meff <= 0.0 {
            return Tie::Holding;
        }
        let u = sub(e1, self.predicted_point(t, w, dt));
        let js = scale(u, 1.0 / (inv_meff * dt));
        let fe = self.predicted_gradient(t, dt);
        let Some(fe_inv) = inv2(fe) else { return Tie::Release };
        if dot(js, mat_vec(fe, self.cuts[c].dir)) < 0.0 {
            return Tie::Release;
        }
        let du_ref = mat_vec(fe_inv, u);
        let gamma = self.toughness_force(t) * len(du_ref);
        let f_s = len(js) / dt;
        let f_y = if len(u) > 0.0 { gamma / len(u) } else { f64::INFINITY };
        let v_pt = nodes.iter().zip(w).fold([0.0; 2], |p, (k, wk)| add(p, scale(self.v[*k], wk)));
        let r = if f_s <= f_y { 1.0 } else { slip_fraction(dot(js, sub(v_e, v_pt)), 0.5 * dot(js, js) * inv_meff, gamma, f_y / f_s) };
        let j = scale(js, r);
        let mut dke = 0.0;
        for (k, wk) in nodes.iter().zip(w) {
            let dv = scale(j, wk * self.inv_m[*k]);
            dke += self.m[*k] * dot(add(self.v[*k], scale(dv, 0.5)), dv);
            self.v[*k] = add(self.v[*k], dv);
        }
        let work = dot(j, v_e);
        self.ledger.tool_work += work;
        acc.work += work;
        acc.tie = add(acc.tie, j);
        acc.torque += cross(sub(e1, [p1.translation.x, p1.translation.y]), scale(j, -1.0));
        let dissipated = work - dke;
        if r >= 1.0 {
            self.ledger.contact += dissipated;
            return Tie::Holding;
        }
        let Some(moved) = self.move_tip_to(c, e1, dt) else {
            self.ledger.contact += dissipated;
            return Tie::Release;
        };
        let fracture = self.toughness_force(t) * moved;
        self.ledger.fracture += fracture;
        self.ledger.contact += dissipated - fracture;
        self.after_advance(c)
    }

    /// Lets the crack tip run toward E on the chip energy released so far (module docs); false when
    /// the tip left the mesh.
    fn spend_credit(&mut self, c: usize, e1: V2, dt: f64) -> bool {
        let t = self.cuts[c].tri;
        let gct = self.toughness_force(t);
        if self.cuts[c].credit <= 0.0 && gct > 0.0 {
            return true;
        }
        let w = self.bary(t, self.cuts[c].tip);
        let u = sub(e1, self.predicted_point(t, w, dt));
        let Some(fe_inv) = inv2(self.predicted_gradient(t, dt)) else { return false };
        let du = mat_vec(fe_inv, u);
        if dot(du, self.cuts[c].dir) <= 0.0 {
            return true;
        }
        let full = len(du);
        let free = if gct > 0.0 { (self.cuts[c].credit / gct).min(full) } else { full };
        if free <= 1e-12 {
            return true;
        }
        let target = add(self.cuts[c].tip, scale(du, free / full));
        let Some(moved) = self.set_tip(c, target) else { return false };
        let cost = gct * moved;
        self.cuts[c].credit -= cost;
        self.ledger.fracture += cost;
        self.ledger.credit_spent += cost;
        matches!(self.after_advance(c), Tie::Holding)
    }

    /// Moves the tip in the reference configuration until φ(X_tip) = E at the predicted positions
    /// (Newton on the piecewise-linear map, across triangles); returns the reference distance moved,
    /// `None` when the tip would leave the mesh.
    fn move_tip_to(&mut self, c: usize, e1: V2, dt: f64) -> Option<f64> {
        let mut target = self.cuts[c].tip;
        let mut tri = self.cuts[c].tri;
        for _ in 0..6 {
            let w = self.bary(tri, target);
            let res = sub(e1, self.predicted_point(tri, w, dt));
            let Some(fi) = inv2(self.predicted_gradient(tri, dt)) else { break };
            let step = mat_vec(fi, res);
            target = add(target, step);
            tri = self.locate(target, tri / 2)?.0;
            if len(step) < 1e-10 {
                break;
            }
        }
        self.set_tip(c, target)
    }

    /// Puts the tip at reference `target` (located in the mesh); returns the distance moved, `None`
    /// when `target` is outside the mesh.
    fn set_tip(&mut self, c: usize, target: V2) -> Option<f64> {
        let (t, w) = self.locate(target, self.cuts[c].tri / 2)?;
        let sn = self.wall_coords_of(t, w);
        let cut = &mut self.cuts[c];
        let d = sub(target, cut.tip);
        let moved = len(d);
        if moved > 1e-12 {
            cut.dir = norm(d);
            let dsn = [sn[0] - cut.tip_sn[0], sn[1] - cut.tip_sn[1]];
            let l = (dsn[0] * dsn[0] + dsn[1] * dsn[1]).sqrt();
            if l > 1e-12 {
                cut.dir_sn = [dsn[0] / l, dsn[1] / l];
            }
        }
        cut.tip = target;
        cut.tri = t;
        cut.tip_sn = sn;
        Some(moved)
    }

    /// Removal behind the new tip; release when the tip is back at the surface or cut through.
    fn after_advance(&mut self, c: usize) -> Tie {
        self.advance_groove(c, false);
        let cut = &self.cuts[c];
        let surface = self.surface.at(cut.tip_sn[0]);
        let travelled = len(sub(cut.tip, cut.groove[0]));
        if (cut.tip_sn[1] >= surface - 1e-9 && travelled > 0.05 * self.mesh.h) || cut.tip_sn[1] <= self.mesh.t_min {
            return Tie::Release;
        }
        Tie::Holding
    }

    /// Applies the groove from the last applied vertex to the tip (when it is at least h/20 long or
    /// `flush`): lowers S, books the exact removed area, lowers the mesh columns passed.
    fn advance_groove(&mut self, c: usize, flush: bool) {
        let (a, mut b) = (self.cuts[c].last_sn, self.cuts[c].tip_sn);
        let step = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        if step < 1e-12 || (!flush && step < self.mesh.h / 20.0) {
            return;
        }
        if b[1] <= self.mesh.t_min {
            b[1] = self.mesh.t_min;
            self.cut_into_media = true;
        }
        let pieces = self.surface.lower_to_segment(a, b);
        let area: f64 = pieces.iter().map(|p| self.mapped_area(p)).sum();
        let depth = self.profile.at(b[0]) - b[1];
        let tip = self.cuts[c].tip;
        {
            let cut = &mut self.cuts[c];
            cut.area += area;
            cut.max_depth = cut.max_depth.max(depth);
            cut.s_range = [cut.s_range[0].min(b[0]), cut.s_range[1].max(b[0])];
            cut.groove.push(tip);
            cut.last_sn = b;
        }
        self.depth_of_cut = self.depth_of_cut.max(depth);
        self.removed_area_step += area;
        if area > 0.0 {
            self.lower_columns_between(c, a[0].min(b[0]), a[0].max(b[0]));
        }
    }

    /// Lowers the columns with s in [s0, s1] to the surface S; the removed energy is credited to cut `c`.
    fn lower_columns_between(&mut self, c: usize, s0: f64, s1: f64) {
        let top = self.mesh.top_row();
        let first = self.mesh.s.partition_point(|s| *s < s0 - 1e-12);
        let mut changed = false;
        for i in first..self.mesh.cols {
            if self.mesh.s[i] > s1 + 1e-12 {
                break;
            }
            let target = self.surface.at(self.mesh.s[i]);
            if self.pinned[self.mesh.node(i, top)] || target >= self.mesh.surface(i) - 1e-12 {
                continue;
            }
            let e = self.lower_column(i, target);
            self.ledger.chip_removed += e;
            self.cuts[c].credit += e;
            changed = true;
        }
        if changed {
            self.relocate_tips();
        }
    }

    /// Re-finds the triangle of every tip after a remap moved reference nodes.
    fn relocate_tips(&mut self) {
        for c in 0..self.cuts.len() {
            let tip = self.cuts[c].tip;
            if let Some((t, w)) = self.locate(tip, self.cuts[c].tri / 2) {
                self.cuts[c].tri = t;
                self.cuts[c].tip_sn = self.wall_coords_of(t, w);
            }
        }
    }

    /// Area of an (s, n) polygon mapped to the vessel frame (shoelace), µm².
    fn mapped_area(&self, poly: &[[f64; 2]]) -> f64 {
        let pts: Vec<V2> = poly.iter().map(|p| self.wall.point(p[0], p[1])).collect();
        let mut a = 0.0;
        for k in 0..pts.len() {
            a += cross(pts[k], pts[(k + 1) % pts.len()]);
        }
        0.5 * a.abs()
    }

    /// Engages a tie for every cutting tool that pressed the surface near its cutting point.
    pub(super) fn engage(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], acc: &[ToolAcc], dt: f64) {
        for (ti, tool) in tools.iter().enumerate() {
            if !tool.cuts || !acc[ti].pressed_near_edge || self.cuts.iter().any(|c| c.tool_id == tool.id) {
                continue;
            }
            let (p0, p1) = poses[ti];
            let e1 = self.cutting_point(tool, &p1);
            if let Some(cut) = self.new_cut(tool.id, e1, PosedTool::point_velocity(&p0, &p1, e1, dt)) {
                self.cuts.push(cut);
            }
        }
    }

    /// A cut starting at the surface point closest to E (deformed), `None` where the plaque is too
    /// thin to cut or the point is not in the mesh.
    fn new_cut(&self, tool_id: u32, e1: V2, v_e: V2) -> Option<Cut> {
        let top = self.mesh.top_row();
        let mut best = (f64::INFINITY, 0, 0.0);
        for i in 0..self.mesh.cols - 1 {
            let (a, b) = (self.x[self.mesh.node(i, top)], self.x[self.mesh.node(i + 1, top)]);
            let d = sub(b, a);
            let t = (dot(sub(e1, a), d) / dot(d, d)).clamp(0.0, 1.0);
            let dist = len(sub(e1, lerp(a, b, t)));
            if dist < best.0 {
                best = (dist, i, t);
            }
        }
        let (_, i, t) = best;
        if self.mesh.surface(i).min(self.mesh.surface(i + 1)) <= self.mesh.t_min + self.mesh.h {
            return None;
        }
        let tip = lerp(self.mesh.x_ref[self.mesh.node(i, top)], self.mesh.x_ref[self.mesh.node(i + 1, top)], t);
        let (tri, w) = self.locate(tip, self.mesh.quad(i, self.mesh.nr - 2))?;
        let v_mat = self.mesh.tri[tri].iter().zip(w).fold([0.0; 2], |p, (k, wk)| add(p, scale(self.v[*k as usize], wk)));
        let f = deformation_gradient(self.mesh.tri[tri], self.el.dm_inv[tri], &self.x);
        let rel = sub(v_e, v_mat);
        let down = scale(self.mesh.normal[i], -1.0);
        let dir = match inv2(f) {
            Some(fi) if len(rel) > 1e-12 => norm(mat_vec(fi, rel)),
            _ => down,
        };
        let sn = self.wall_coords_of(tri, w);
        let tangent = norm(sub(self.mesh.wall[i + 1], self.mesh.wall[i]));
        let dir_sn = norm([dot(dir, tangent), dot(dir, self.mesh.normal[i])]);
        Some(Cut {
            tool_id,
            tip,
            tip_sn: sn,
            tri,
            dir,
            dir_sn,
            last_sn: sn,
            groove: vec![tip],
            snapshot: self.surface.points().to_vec(),
            area: 0.0,
            max_depth: 0.0,
            s_range: [sn[0], sn[0]],
            credit: 0.0,
        })
    }

    /// Closes `tool_id`'s cut: flushes the groove, emits its debris piece (if it removed anything).
    pub(super) fn release(&mut self, tool_id: u32) {
        let Some(c) = self.cuts.iter().position(|c| c.tool_id == tool_id) else { return };
        self.advance_groove(c, true);
        let cut = self.cuts.remove(c);
        if cut.area <= 1e-12 {
            return;
        }
        let outline = self.outline(&cut);
        self.removed_outlines.push(outline.clone());
        self.closed.push(DebrisPiece::new(cut.tool_id, cut.area, self.thickness, cut.max_depth, cut.s_range, outline));
    }

    /// The removed region of `cut`: the surface at engagement over its s-range, back along the
    /// current surface (reference configuration, vessel frame).
    fn outline(&self, cut: &Cut) -> Vec<V2> {
        let [s0, s1] = cut.s_range;
        let at = |pts: &[[f64; 2]], s: f64| interpolate(pts, s);
        let mut top: Vec<[f64; 2]> = vec![[s0, at(&cut.snapshot, s0)]];
        top.extend(cut.snapshot.iter().copied().filter(|p| p[0] > s0 && p[0] < s1));
        top.push([s1, at(&cut.snapshot, s1)]);
        let now = self.surface.points();
        let mut bottom: Vec<[f64; 2]> = vec![[s0, self.surface.at(s0)]];
        bottom.extend(now.iter().copied().filter(|p| p[0] > s0 && p[0] < s1));
        bottom.push([s1, self.surface.at(s1)]);
        bottom.reverse();
        top.into_iter().chain(bottom).map(|p| self.wall.point(p[0], p[1])).collect()
    }

    /// Quads around every crack tip (left out of the stretch check: the tie's point load is singular).
    pub(super) fn tip_quads(&self, out: &mut Vec<usize>) {
        out.clear();
        let nr1 = self.mesh.nr - 1;
        for c in &self.cuts {
            let (qi, qj) = ((c.tri / 2) / nr1, (c.tri / 2) % nr1);
            for i in qi.saturating_sub(2)..(qi + 3).min(self.mesh.cols - 1) {
                for j in qj.saturating_sub(2)..(qj + 3).min(nr1) {
                    out.push(self.mesh.quad(i, j));
                }
            }
        }
    }

    /// The open cuts' grooves in the deformed configuration, vessel frame, µm.
    pub(super) fn grooves_deformed(&self) -> Vec<Vec<V2>> {
        self.cuts
            .iter()
            .map(|c| {
                c.groove
                    .iter()
                    .chain([&c.tip])
                    .filter_map(|p| {
                        let (t, w) = self.locate(*p, c.tri / 2)?;
                        Some(self.mesh.tri[t].iter().zip(w).fold([0.0; 2], |acc, (k, wk)| add(acc, scale(self.x[*k as usize], wk))))
                    })
                    .collect()
            })
            .collect()
    }
}
