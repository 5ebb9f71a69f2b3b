//! The cut law at the edge (module docs of [`crate::plaque`], "The cut law"): engagement, the crack
//! tip following the material point at the cutting point E, the cutting resistance on the tool,
//! chip removal, release, debris.

use parry2d_f64::math::Pose;

use super::elastic::deformation_gradient;
use super::material::largest_stretch;
use super::measure::DebrisPiece;
use super::solid::{PlaqueSolid, ToolAcc};
use super::surface::interpolate;
use super::tool::PosedTool;
use super::vec2::{add, cross, dot, inv2, len, mat_vec, norm, scale, sub, V2};

/// One open cut: a crack tip at a tool's cutting point, and the groove it left.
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
    /// Energy removed with the chip and not yet spent on crack advance, µN·µm (never negative: the
    /// crack advances only as far as the chip energy and the tool pay for).
    pub credit: f64,
    /// False while the edge grips the material (stick phase), true once the crack runs.
    pub cutting: bool,
    /// Largest resistance the running crack may put on the tool, µN: what its drive can push with
    /// ([`super::Tool::push_limit_un`], at least G_c t since the crack started), at most
    /// MAX_RESISTANCE G_c t.
    pub resistance_cap: f64,
}

/// A stick-phase tie impulse of a substep, booked after the drift (see `settle_impulses`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct TieRec {
    pub nodes: [usize; 3],
    pub w: [f64; 3],
    /// Impulse on the material, µN·µs.
    pub j: V2,
    /// Velocity of the tool's material point at E, µm/µs.
    pub v_e: V2,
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
        self.holds_from(s, n, 1e-9)
    }

    /// [`Self::holds`] for a node `ahead` µm or more ahead of the last removal (negative: behind
    /// it). The quasi-static solver counts a node at the last removal as chip (−h·1e-6): its
    /// column is lowered only once the groove passes it, and a node held there until then would
    /// be snapped onto the tool from deep inside it (the explicit solver pushes such a node out
    /// over substeps instead).
    pub(crate) fn holds_from(&self, s: f64, n: f64, ahead: f64) -> bool {
        let [ds, dn] = self.dir;
        if ds.abs() > 0.2 {
            let ahead = (s - self.last_s) * ds.signum() > ahead;
            ahead && n > self.tip[1] + dn / ds * (s - self.tip[0]) - 1e-9
        } else {
            (s - self.tip[0]).abs() < self.half_spacing && n > self.tip[1]
        }
    }
}

/// Largest cutting resistance on the tool, in units of G_c t: bounds the force when the edge barely
/// moves while the tip advances (the rest of the fracture energy is borrowed from the chip).
const MAX_RESISTANCE: f64 = 2.0;

/// Stretch of the gripped cells at which a drive that can push G_c t starts the crack before its push
/// reaches G_c t (a drive that cannot slips at the material's own failure stretch, see `grip`).
/// The model's validity limit, above every preset's failure stretch (1.01-1.25, Teng et al. 2015).
/// Without it a soft, tough material gripped by a stalled edge was dragged to stretch 7-10 in the
/// surface cells, whose stiffness (≈ λ² for a nearly incompressible cell) then outran the substep
/// (the default scene diverged at h = 0.5 µm). Starting the crack there whatever the drive cut a
/// fibrous cap the cable cannot push G_c t through (244 µm² at h = 4 µm, energy books off by 2.4×).
const GRIP_FAILURE_STRETCH: f64 = super::STRETCH_LIMIT;

impl PlaqueSolid {
    /// The cutting point E of `tool` at `pose`: its outline point deepest along −N, N the wall
    /// normal at the tool origin's arc length.
    pub(super) fn cutting_point(&self, tool: &PosedTool, pose: &Pose) -> V2 {
        let (s, _) = self.wall.coords([pose.translation.x, pose.translation.y]);
        let (_, n) = self.wall.frame(s);
        tool.deepest_point(pose, [-n[0], -n[1]])
    }

    /// The chip filter of `tool_id`'s open cut.
    pub(super) fn chip_line(&self, tool: &PosedTool) -> Option<ChipLine> {
        let c = self.cuts.iter().find(|c| c.tool_id == tool.id && c.cutting)?;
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
                if worst >= -1e-7 {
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

    /// G_c × thickness of the material at triangle `t`, µN.
    fn toughness_force(&self, t: usize) -> f64 {
        self.materials[self.el.mat[t / 2] as usize].fracture_energy_un_per_um() * self.thickness
    }

    /// Distance from `p` to the deformed surface polyline (the top nodes), µm.
    fn distance_to_surface(&self, p: V2) -> f64 {
        let top = self.mesh.top_row();
        (0..self.mesh.cols - 1)
            .map(|i| {
                let (a, b) = (self.x[self.mesh.node(i, top)], self.x[self.mesh.node(i + 1, top)]);
                let d = sub(b, a);
                let t = (dot(sub(p, a), d) / dot(d, d)).clamp(0.0, 1.0);
                len(sub(p, add(a, scale(d, t))))
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Puts cut `c`'s tip at reference `target` in triangle `t` (barycentric `w`).
    fn set_tip_located(&mut self, c: usize, target: V2, t: usize, w: [f64; 3]) {
        let sn = self.wall_coords_of(t, w);
        let cut = &mut self.cuts[c];
        cut.tip = target;
        cut.tri = t;
        cut.tip_sn = sn;
    }

    /// The unit direction of a vessel-frame motion `d` at arc length `s`: (as a reference-frame
    /// vector along the column frame, in (s, n)). The cut advances along its edge's motion, which is
    /// smooth, not along the tip's increments, which ring.
    fn direction_of(&self, d: V2, s: f64) -> (V2, [f64; 2]) {
        let i = self.mesh.s.partition_point(|x| *x < s).clamp(1, self.mesh.cols - 1) - 1;
        let tangent = norm(sub(self.mesh.wall[i + 1], self.mesh.wall[i]));
        let n = self.mesh.normal[i];
        let sn = norm([dot(d, tangent), dot(d, n)]);
        (norm(add(scale(tangent, sn[0]), scale(n, sn[1]))), sn)
    }

    /// Locates the deformed point `p` (vessel frame): triangle and barycentric coordinates, walking
    /// the deformed grid from quad `hint`, then searching the strips around it; `None` when `p` is
    /// not inside the deformed material.
    pub(super) fn locate_deformed(&self, p: V2, hint: usize) -> Option<(usize, [f64; 3])> {
        let inside = |t: usize| -> Option<[f64; 3]> {
            let [a, b, c] = self.mesh.tri[t].map(|k| self.x[k as usize]);
            let m = inv2([b[0] - a[0], c[0] - a[0], b[1] - a[1], c[1] - a[1]])?;
            let [u, v] = mat_vec(m, sub(p, a));
            let w = [1.0 - u - v, u, v];
            (w.iter().all(|x| *x >= -1e-7)).then_some(w)
        };
        let nr1 = self.mesh.nr - 1;
        let (hi, hj) = ((hint / nr1).min(self.mesh.cols - 2), hint % nr1);
        let rows = |j0: usize| j0.saturating_sub(3)..nr1;
        for radius in [1usize, 4, 12] {
            for i in hi.saturating_sub(radius)..(hi + radius + 1).min(self.mesh.cols - 1) {
                for j in rows(hj.min(self.mesh.top_row().saturating_sub(self.mesh.rc.n_fine + 3))) {
                    let q = self.mesh.quad(i, j);
                    for t in [2 * q, 2 * q + 1] {
                        if let Some(w) = inside(t) {
                            return Some((t, w));
                        }
                    }
                }
            }
        }
        None
    }

    /// Reference point (and its triangle) of the material at deformed point `p`.
    fn material_point_at(&self, p: V2, hint: usize) -> Option<(usize, [f64; 3], V2)> {
        let (t, w) = self.locate_deformed(p, hint)?;
        let x = self.mesh.tri[t].iter().zip(w).fold([0.0; 2], |acc, (k, wk)| add(acc, scale(self.mesh.x_ref[*k as usize], wk)));
        Some((t, w, x))
    }

    /// Velocity of the material at triangle `t`, barycentric `w`, µm/µs.
    fn material_velocity(&self, t: usize, w: [f64; 3]) -> V2 {
        self.mesh.tri[t].iter().zip(w).fold([0.0; 2], |acc, (k, wk)| add(acc, scale(self.v[*k as usize], wk)))
    }

    /// Catches the material at E for the first cutting tool that pressed the surface near its
    /// cutting point this substep (the sharp edge grips what it touches), unless a cut is open.
    pub(super) fn engage(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], acc: &[ToolAcc], dt: f64) {
        for (ti, tool) in tools.iter().enumerate() {
            // One crack per window: the lancet has one edge, where the blade F-N meets the tip N,
            // and both tools reach its cutting point. Each ran its own crack there before, so the
            // same advance was charged twice (the default stroke booked 3.50 nJ of fracture for
            // 129.8 µm², its energy audit left 4.2 %, 1.9 % with one crack).
            if !tool.cuts || !acc[ti].pressed_near_edge || !self.cuts.is_empty() {
                continue;
            }
            let (p0, p1) = poses[ti];
            let e1 = self.cutting_point(tool, &p1);
            let Some((t, w, tip)) = self.caught_point(e1) else { continue };
            let rel = sub(PosedTool::point_velocity(&p0, &p1, e1, dt), self.material_velocity(t, w));
            if let Some(cut) = self.new_cut(tool.id, t, w, tip, rel) {
                self.cuts.push(cut);
            }
        }
    }

    /// The material point the edge catches: the one at E if E is inside the deformed material, else
    /// the deformed surface point closest to E.
    fn caught_point(&self, e1: V2) -> Option<(usize, [f64; 3], V2)> {
        let top = self.mesh.top_row();
        let mut best = (f64::INFINITY, 0, 0.0);
        for i in 0..self.mesh.cols - 1 {
            let (a, b) = (self.x[self.mesh.node(i, top)], self.x[self.mesh.node(i + 1, top)]);
            let d = sub(b, a);
            let t = (dot(sub(e1, a), d) / dot(d, d)).clamp(0.0, 1.0);
            let dist = len(sub(e1, add(a, scale(d, t))));
            if dist < best.0 {
                best = (dist, i, t);
            }
        }
        let (_, i, t) = best;
        let hint = self.mesh.quad(i, self.mesh.nr - 2);
        if let Some(found) = self.material_point_at(e1, hint) {
            return Some(found);
        }
        let (ra, rb) = (self.mesh.x_ref[self.mesh.node(i, top)], self.mesh.x_ref[self.mesh.node(i + 1, top)]);
        let tip = add(ra, scale(sub(rb, ra), t));
        let (tri, w) = self.locate(tip, hint)?;
        Some((tri, w, tip))
    }

    /// A cut whose tip is the material point `tip` (triangle `t`, barycentric `w`) at E, advancing
    /// along the relative motion `rel` (deformed; into the wall if E is at rest); `None` where the
    /// plaque is too thin to cut.
    fn new_cut(&self, tool_id: u32, t: usize, w: [f64; 3], tip: V2, rel: V2) -> Option<Cut> {
        let sn = self.wall_coords_of(t, w);
        let i = self.mesh.s.partition_point(|s| *s < sn[0]).clamp(1, self.mesh.cols - 1) - 1;
        if self.mesh.surface(i).min(self.mesh.surface(i + 1)) <= self.mesh.t_min + self.mesh.h {
            return None;
        }
        let (dir, dir_sn) = if len(rel) > 1e-12 { self.direction_of(rel, sn[0]) } else { self.direction_of(scale(self.mesh.normal[i], -1.0), sn[0]) };
        Some(Cut {
            tool_id,
            tip,
            tip_sn: sn,
            tri: t,
            dir,
            dir_sn,
            last_sn: sn,
            groove: vec![tip],
            snapshot: self.surface.points().to_vec(),
            area: 0.0,
            max_depth: 0.0,
            s_range: [sn[0], sn[0]],
            credit: 0.0,
            cutting: false,
            resistance_cap: 0.0,
        })
    }

    /// The stick phase of every gripping cut (after the contacts, before the drift): the impulse that
    /// keeps the caught material point at E, up to the force G_c t; beyond it the crack runs.
    pub(super) fn ties(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], acc: &mut [ToolAcc], dt: f64) {
        let mut release = Vec::new();
        for c in 0..self.cuts.len() {
            let id = self.cuts[c].tool_id;
            let Some(ti) = tools.iter().position(|t| t.id == id) else { continue };
            let (p0, p1) = poses[ti];
            if self.cuts[c].cutting {
                self.bear(c, &tools[ti], &p0, &p1, &mut acc[ti], dt);
            } else if !self.grip(c, &tools[ti], &p0, &p1, &mut acc[ti], dt) {
                release.push(id);
            }
        }
        for id in release {
            self.release(id);
        }
    }

    /// The edge bears on the material at the crack tip: a unilateral constraint normal to the cut
    /// (the material at the tip may not pass E toward the tool), frictionless; along the cut the
    /// material is free (the fracture resistance acts on the tool only). Skipped for a cut running
    /// along the wall normal (push-cut: the flanks bear through the surface contacts).
    fn bear(&mut self, c: usize, tool: &PosedTool, p0: &Pose, p1: &Pose, acc: &mut ToolAcc, dt: f64) {
        if self.cuts[c].dir_sn[0].abs() < 0.2 {
            return;
        }
        let e1 = self.cutting_point(tool, p1);
        let (t, w) = (self.cuts[c].tri, self.bary(self.cuts[c].tri, self.cuts[c].tip));
        let nodes = self.mesh.tri[t].map(|k| k as usize);
        let inv_meff: f64 = nodes.iter().zip(w).map(|(k, wk)| wk * wk * self.inv_m[*k]).sum();
        if inv_meff <= 0.0 {
            return;
        }
        let i = self.mesh.s.partition_point(|x| *x < self.cuts[c].tip_sn[0]).clamp(1, self.mesh.cols - 1) - 1;
        let d = self.cuts[c].dir;
        let mut up = [-d[1], d[0]];
        if dot(up, self.mesh.normal[i]) < 0.0 {
            up = scale(up, -1.0);
        }
        let predicted = nodes.iter().zip(w).fold([0.0; 2], |p, (k, wk)| add(p, scale(add(self.x[*k], scale(self.v[*k], dt)), wk)));
        // At most the contacts' push-out per substep (a tip jump must not launch the nodes).
        let gap = dot(sub(predicted, e1), up).min(self.max_push_out(dt));
        if gap <= 0.0 {
            return;
        }
        let j = scale(up, -gap / (inv_meff * dt));
        for (k, wk) in nodes.iter().zip(w) {
            self.v[*k] = add(self.v[*k], scale(j, wk * self.inv_m[*k]));
        }
        let v_e = PosedTool::point_velocity(p0, p1, e1, dt);
        acc.work += dot(j, v_e);
        acc.tie = add(acc.tie, j);
        acc.torque += cross(sub(e1, [p1.translation.x, p1.translation.y]), scale(j, -1.0));
        self.scratch.tie_log.push(TieRec { nodes, w, j, v_e });
    }

    /// One stick-phase substep of cut `c` (its tool's contacts stick: the edge grips the material
    /// over its contact patch); false to release (the tool has no contact left). Once the
    /// tool pushes along its cutting point's motion with G_c t (Atkins), the crack starts at the
    /// material point under E.
    fn grip(&mut self, c: usize, tool: &PosedTool, p0: &Pose, p1: &Pose, acc: &mut ToolAcc, dt: f64) -> bool {
        if acc.normal_substep == [0.0, 0.0] {
            // The tool left the material before the crack started.
            return false;
        }
        let impulse = add(acc.normal_substep, acc.tangential_substep);
        self.grip_push(c, tool, p0, p1, impulse, dt)
    }

    /// The stick phase's decision for cut `c` whose tool pushed the gripped material with `impulse`
    /// (µN·µs on the material) while its poses went from `p0` to `p1` over `dt` µs: hold,
    /// slip (false: release), or start the crack (Atkins: once the push along the cutting point's
    /// motion reaches G_c t). Both solvers decide here: the explicit one with the substep's contact
    /// impulses over the substep, the quasi-static one with its converged contact reactions over the
    /// caller step.
    pub(super) fn grip_push(&mut self, c: usize, tool: &PosedTool, p0: &Pose, p1: &Pose, impulse: V2, dt: f64) -> bool {
        let e1 = self.cutting_point(tool, p1);
        let motion = PosedTool::point_velocity(p0, p1, e1, dt);
        if len(motion) <= 1e-12 {
            return true;
        }
        let g = norm(motion);
        // A drive pushes at most its limit: a transient above it (the contact's inertia) is not a
        // push the tool can sustain.
        let along = (dot(impulse, g) / dt).min(tool.push_limit);
        let Some((t, w, tip)) = self.caught_point(e1) else { return true };
        if along < self.toughness_force(t) {
            let can_pay = tool.push_limit >= self.toughness_force(t);
            // A drive that cannot push with G_c t cannot run a crack (Atkins): once the material
            // under the edge fails in tension, its grip slips (the edge slides on, the material
            // springs back and is caught again), and no cut is opened that it could not pay for.
            // The material's own failure stretch, not the model's validity limit, is where it fails.
            let limit = if can_pay { GRIP_FAILURE_STRETCH } else { self.materials[self.el.mat[t / 2] as usize].failure_stretch() };
            if self.grip_stretch(t / 2) < limit {
                return true;
            }
            if !can_pay {
                return false;
            }
        }
        let (dir, dir_sn) = self.direction_of(motion, self.wall_coords_of(t, w)[0]);
        let sn = self.wall_coords_of(t, w);
        // The crack is charged at most what the drive can push with (it reaches G_c t here).
        let most = MAX_RESISTANCE * self.toughness_force(t);
        let cap = along.max(tool.push_limit.min(most)).clamp(0.0, most);
        let cut = &mut self.cuts[c];
        cut.tip = tip;
        cut.tri = t;
        cut.tip_sn = sn;
        cut.dir = dir;
        cut.dir_sn = dir_sn;
        cut.last_sn = sn;
        cut.groove = vec![tip];
        cut.s_range = [sn[0], sn[0]];
        cut.cutting = true;
        cut.resistance_cap = cap;
        true
    }

    /// Largest principal stretch of the cells within two cells of quad `q` (the gripped patch).
    fn grip_stretch(&self, q: usize) -> f64 {
        let nr1 = self.mesh.nr - 1;
        let (qi, qj) = (q / nr1, q % nr1);
        let mut st: f64 = 1.0;
        for i in qi.saturating_sub(2)..(qi + 3).min(self.mesh.cols - 1) {
            for j in qj.saturating_sub(2)..(qj + 3).min(nr1) {
                let qq = self.mesh.quad(i, j);
                for t in [2 * qq, 2 * qq + 1] {
                    st = st.max(largest_stretch(deformation_gradient(self.mesh.tri[t], self.el.dm_inv[t], &self.x)));
                }
            }
        }
        st
    }

    /// True while `tool_id` grips (stick phase): its contacts stick.
    pub(super) fn gripping(&self, tool_id: u32) -> bool {
        self.cuts.iter().any(|c| c.tool_id == tool_id && !c.cutting)
    }

    /// After the drift: every open cut's tip moves to the material point now at E; the fracture
    /// energy G_c t |ΔX| of the advance is paid first by the chip energy released so far, the rest by
    /// the tool as a resistance opposing E's motion (force · E's displacement = the energy paid);
    /// then removal behind the tip and the release checks.
    pub(super) fn cut_geometry(&mut self, tools: &[PosedTool], poses: &[(Pose, Pose)], acc: &mut [ToolAcc], dt: f64) {
        let mut release = Vec::new();
        for c in 0..self.cuts.len() {
            if !self.cuts[c].cutting {
                continue;
            }
            let id = self.cuts[c].tool_id;
            let Some(ti) = tools.iter().position(|t| t.id == id) else { continue };
            let (p0, p1) = poses[ti];
            if !self.advance_tip(c, &tools[ti], &p0, &p1, &mut acc[ti], dt) {
                release.push(id);
                continue;
            }
            self.advance_groove(c, false);
            let cut = &self.cuts[c];
            if self.tip_emerged(cut) || cut.tip_sn[1] <= self.mesh.t_min {
                release.push(id);
            }
        }
        for id in release {
            self.release(id);
        }
    }

    /// Moves cut `c`'s tip to the material point at E and books its fracture energy; false when the
    /// cut ends (E left the material, or the edge backs away from the tip).
    fn advance_tip(&mut self, c: usize, tool: &PosedTool, p0: &Pose, p1: &Pose, acc: &mut ToolAcc, dt: f64) -> bool {
        let e1 = self.cutting_point(tool, p1);
        let edge_move = scale(PosedTool::point_velocity(p0, p1, e1, dt), dt);
        if len(edge_move) > 1e-12 {
            let moving = self.direction_of(edge_move, self.cuts[c].tip_sn[0]);
            if dot(moving.0, self.cuts[c].dir) < 0.0 {
                // The edge moves back along the cut (the mechanism rings, or the stroke returns): the
                // crack stays where it is, and the cut ends only once the edge has left it.
                return !self.edge_left_tip(c, tool, e1);
            }
            (self.cuts[c].dir, self.cuts[c].dir_sn) = moving;
        }
        let Some((t, w, target)) = self.material_point_at(e1, self.cuts[c].tri / 2) else {
            // E outside the material: the cut ends once E is further from the surface than the
            // material there springs back (`lag_limit`), a length of the material and the tool. It
            // was h/4: the first default cut, a skim about 1.4 µm deep, then ended wherever the
            // edge rose h/4 out of its groove, a little earlier at every refinement.
            return self.distance_to_surface(e1) < self.lag_limit(c, tool);
        };
        let dx = sub(target, self.cuts[c].tip);
        let step = len(dx);
        if step <= 1e-12 || dot(dx, self.cuts[c].dir) < 0.0 {
            // The tip only runs forward; material swinging back past the edge is not uncut.
            return true;
        }
        let gct = self.toughness_force(t);
        let travel = len(edge_move);
        // The crack runs only as far as it is paid for: by the energy the chip released so far and by
        // the tool's resistance (at most its cap over E's travel). Material ahead of a lagging tip is
        // still chip (not enforced against the tool) and is cut as the tool pays.
        let credit = self.cuts[c].credit.max(0.0);
        let payable = credit + self.cuts[c].resistance_cap.min(MAX_RESISTANCE * gct) * travel;
        let (t, w, target, step) = if gct * step <= payable {
            (t, w, target, step)
        } else {
            let short = add(self.cuts[c].tip, scale(dx, payable / (gct * step)));
            match self.locate(short, self.cuts[c].tri / 2) {
                Some((ts, ws)) => (ts, ws, short, payable / gct),
                None => return true,
            }
        };
        let cost = gct * step;
        let from_chip = credit.min(cost);
        let by_tool = cost - from_chip;
        if travel > 0.0 && by_tool > 0.0 {
            // Resistance on the tool −(by_tool/travel) along its motion, booked as the equivalent
            // impulse on the solid's side (the tool load reports its opposite).
            let j = scale(edge_move, by_tool / (travel * travel) * dt);
            acc.tie = add(acc.tie, j);
            acc.torque += cross(sub(e1, [p1.translation.x, p1.translation.y]), scale(j, -1.0));
            acc.work += by_tool;
            self.ledger.tool_work += by_tool;
        }
        self.cuts[c].credit -= from_chip;
        self.ledger.credit_spent += from_chip;
        self.ledger.fracture += cost;
        self.set_tip_located(c, target, t, w);
        true
    }

    /// True when the cutting point `e1` is further behind cut `c`'s deformed crack tip, along the
    /// cut, than the material springs back after the edge: the edge no longer loads the crack (the
    /// same length ends a cut whose edge has risen out of the material, see `advance_tip`).
    ///
    /// The material at the tip was pushed ahead by the cutting force G_c t over a contact of the
    /// edge's size, so it recovers by about G_c/E* as the edge retreats, following it; an edge that
    /// retreats less than that (a ringing mechanism reverses for a few steps by ≪ 1 µm) still bears on
    /// the crack, and the cut goes on when it moves forward again. Capped by the tool's size (an edge
    /// that backs off by its own size has left), and at least h/4 (the contact resolves the tip to
    /// h/10 per substep).
    fn edge_left_tip(&self, c: usize, tool: &PosedTool, e1: V2) -> bool {
        let cut = &self.cuts[c];
        let (t, w) = (cut.tri, self.bary(cut.tri, cut.tip));
        let tip = self.mesh.tri[t].iter().zip(w).fold([0.0; 2], |acc, (k, wk)| add(acc, scale(self.x[*k as usize], wk)));
        dot(sub(tip, e1), cut.dir) > self.lag_limit(c, tool)
    }

    /// How far the edge may be from cut `c`'s crack tip along the cut and still load it, µm: the
    /// spring-back G_c/E* of the material at the tip, capped by the tool's size, at least h/4 (see
    /// `edge_left_tip`).
    fn lag_limit(&self, c: usize, tool: &PosedTool) -> f64 {
        let t = self.cuts[c].tri;
        let mat = &self.materials[self.el.mat[t / 2] as usize];
        let recovery = mat.fracture_energy_un_per_um() / mat.plane_strain_modulus_un_per_um2();
        recovery.min(tool.reach).max(0.25 * self.mesh.h)
    }

    /// True when the tip is back at the uncut surface (the surface at engagement) moving out of the
    /// material: the chip is off. Needs at least h/2 of crack.
    fn tip_emerged(&self, cut: &Cut) -> bool {
        let [s, n] = cut.tip_sn;
        let ds = 1e-3 * self.mesh.h;
        let uncut = |x: f64| interpolate(&cut.snapshot, x);
        let slope = (uncut(s + ds) - uncut(s - ds)) / (2.0 * ds);
        let outward = cut.dir_sn[1] - slope * cut.dir_sn[0] > 0.0;
        let travelled = len(sub(cut.tip, cut.groove[0]));
        n >= uncut(s) - 1e-9 && outward && travelled > 0.5 * self.mesh.h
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
        self.lower_columns_between(c, a[0].min(b[0]), a[0].max(b[0]));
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
