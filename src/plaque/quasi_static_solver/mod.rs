//! The quasi-static tissue solver: at the end of every caller step the tissue is in equilibrium
//! under the tools.
//!
//! The tools move the tissue at Mach 0.003 of its shear wave speed and its first mode is 70 times
//! shorter than a stroke (issue 22): inertia is about 10⁻⁵ of the elastic forces, so the tissue's
//! state is a sequence of equilibria. This solver finds them directly, with no mass scaling, no
//! substep rule and no damping:
//!
//! - **Energy**: the explicit solver's own (Stable Neo-Hookean in plane strain, the quad's mean
//!   dilatation, `tangent.rs`), minimised by Newton with its exact tangent. A tangent that does not
//!   factor (an unstable state) is retried once with each element's Hessian projected to its
//!   positive part (the step is then a descent step, not Newton's).
//! - **Supports**: the window's own (pinned, rollers). A block on rollers with free ends has a free
//!   translation along the wall, which the explicit solver's dynamics leave to the loads; here it
//!   is held at the middle bottom node (it carries no load when the loads balance).
//! - **Contact**: node-to-surface as the explicit solver's (the top node of each column against
//!   each tool at its end pose), as constraints by an active set: a node inside a tool is put on its
//!   outline and held there (stick: at a point of the tool; slip: free to slide on the outline's
//!   tangent plane for the round, put back on the outline at the round's end); a node the tool
//!   pulls (normal reaction < 0), or that slid past a polygon's corner, is released.
//! - **Coulomb friction by return mapping**: a sticking node whose tangential reaction exceeds μ
//!   times its normal reaction slips, with the friction force μ λ_n opposing its slip; a slipping
//!   node whose slip over the step would run along the friction force sticks again. λ_n is the
//!   state's own normal reaction inside Newton, whose Jacobian then has one unsymmetric row per
//!   slipping node, solved with the symmetric factor by the Woodbury identity (`friction.rs`).
//!   Friction is not conservative, so a step with slipping friction is accepted on the residual's
//!   norm first, and only if no step length shrinks it on the potential along the symmetric step
//!   (a step without slipping friction, on either at once).
//! - **The cut** (`cut.rs`): the explicit solver's cut law on each step's converged state, and the
//!   release after a remap booked; a release that plain Newton cannot find (a snap) is reached by
//!   an overdamped relaxation, proximal steps with the tools held (`relax.rs`).
//! - **Linear algebra**: each node's two unknowns in its own frame (tangent, normal), constrained
//!   ones decoupled, so the pattern never changes and faer's symbolic analysis (AMD, supernodal
//!   LLᵀ) is done once (`system.rs`). The numeric factor is reused across Newton iterations and
//!   steps while the iteration contracts by at least `REFACTOR_RATIO` per iteration, and
//!   refactored when it does not.
//! - **Load steps**: one per caller step, started from the linear predictor (the last step's
//!   motion again) when the contacts did not change; a step that fails is split in halves, up to
//!   `MAX_SPLITS` times, before the solver returns [`PlaqueError::NoEquilibrium`] naming the
//!   event, the material and what to change. No pivot is ever clamped.
//! - **Energy account**: tool work (the trapezoid rule on the converged reactions along each
//!   contact's tool point, plus the cut's resistance over the edge's travel) = Δ elastic + fracture
//!   + friction (the tangential reactions on a slipping node's slip) + contact (the rest of the
//!   reactions' work on the nodes' motion relative to the tool, where a node enters or leaves the
//!   contact within a step) + the chip's unspent energy + the release. Nothing else dissipates:
//!   the residual is the trapezoid rule's error on the elastic energy.
//! - **Active set**: found at 1e3 × the tolerance, then checked at the full one; a node that
//!   changed status three times in one load step keeps its status (it sits at the contact's edge,
//!   where both statuses are within the tolerance), so the set cannot cycle.
//! - **Wall pressure**: the consistent traction of the plaque's bottom row of cells on the
//!   interface nodes at the equilibrium itself (the same rule of which columns are read as the
//!   explicit solver's separate linear solve).
//!
//! Not yet: the condensed far field (design (c) of the solver design note: the whole window is
//! solved), implicit coupling to the mechanism.

mod contact;
mod cut;
mod friction;
mod relax;
mod system;
pub(crate) mod tangent;

use parry2d_f64::math::Pose;

use self::contact::{Contact, Mode};
use self::friction::{apply_friction_jacobian, normal_reaction, WoodburyCache};
use self::system::{FactorError, Tangent};
use self::tangent::{project_psd, quad_energy_gradient_hessian, QuadEval, QuadNodes};
use super::elastic::deformation_gradient;
use super::error::PlaqueError;
use super::material::det;
use super::measure::{wall_pressure_peak, ContactPoint, DebrisPiece, MeshView, SolidDiagnostics, SolidEnergies, StepReport, ToolLoad, WallPressure, WallPressureSample};
use super::solid::ToolAcc;
use super::tool::{PosedTool, Tool};
use super::vec2::{add, cross, dot, len, scale, sub, V2};
use super::{BottomSupport, EndSupport, LayerWindow, MeshSpec, PlaqueSolid, TimeSpec, STRETCH_LIMIT};
use crate::units;

/// Largest Newton iterations of one active-set round. A cell crushed to the edge of inversion
/// between the edge and the crack slows Newton to linear convergence: the default stroke at h = 1 µm
/// needed more than 40 at one step.
const MAX_NEWTON: usize = 100;
/// Largest active-set rounds of one load step. A node slipping on the 2 µm ball under a few µN
/// finds its place by rounds on the ball's tangent plane that contract by only about 0.73 a round
/// (the plane leaves the ball by κ s²/2, and the tip's push λ κ is, by that rate, near the
/// tissue's tangential stiffness there). In the default scene's second stroke at h = 2 µm
/// (t = 5967.5 µs) the node's distance from the ball shrank from 2.4e-2 to 4e-8 µm in 40 rounds,
/// against the 2e-9 µm (`OUTLINE_TOL` h) it must reach, and the stroke failed after six splits. A
/// load step that settles in 40 rounds is solved exactly as before (raising it left the default
/// stroke's counters as they were).
const MAX_ACTIVE_SET_ROUNDS: usize = 150;
/// Times a failed load step is split in halves before the solver gives up.
pub(crate) const MAX_SPLITS: usize = 6;
/// A held factor is kept while each iteration shrinks the residual at least this much.
pub(crate) const REFACTOR_RATIO: f64 = 0.5;
/// Residual tolerance relative to the force scale E h t of the stiffest material.
const RESIDUAL_TOL: f64 = 1e-8;
/// A slipping node sticks again when it slips along its friction force by more than this many h
/// over a load step (a reversal; below it is the solve's own noise).
const SLIP_REVERSAL: f64 = 1e-6;
/// Status changes of one node in one load step after which it keeps its status.
const MAX_FLIPS: u8 = 3;
/// The tolerance of the active-set rounds before the last, over the full one.
const LOOSE_FACTOR: f64 = 1e3;
/// A slipping node this far from the outline (in h) after a round on its tangent plane is put back
/// on it for another round. The rounds are a fixed-point iteration on the face's curvature, which
/// contracts slowly where the tip's push λ κ nears the tissue's tangential stiffness: at
/// t = 16562.5 µs of the 100 strokes/s default job at h = 2 µm a node 1.8e-7 µm off the 2 µm ball
/// came 0.5 % closer a round. At 1e-6 h (2 pm at h = 2 µm) the gap's work λ δ is 1e-11 nJ, against
/// the 3 nJ a stroke's cut dissipates; at 1e-9 h that step ran out of rounds.
const OUTLINE_TOL: f64 = 1e-6;
/// Backtracking halvings of one Newton step.
const MAX_HALVINGS: usize = 12;

/// What the quasi-static solver needs beyond the window and the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticSpec {
    /// The caller's (Rapier) step, µs: the time between two equilibria.
    pub dt_us: f64,
}

/// The solver's own counters, cumulative.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QuasiStaticStats {
    /// Caller steps taken.
    pub steps: usize,
    /// Caller steps skipped (no tool near the tissue, nothing in contact).
    pub skipped_steps: usize,
    /// Load steps solved (a caller step split in parts counts each).
    pub load_steps: usize,
    /// Load steps that failed and were split.
    pub splits: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Active-set rounds (one Newton solve each).
    pub active_set_rounds: usize,
    /// Numeric factorisations.
    pub factorisations: usize,
    /// Factorisations retried with projected element Hessians.
    pub projected_factorisations: usize,
    /// Structural non-zeros of the factor.
    pub factor_nonzeros: usize,
    /// Load steps started from the linear predictor.
    pub predicted_steps: usize,
    /// Active-set changes: contacts added, released, stick → slip, slip → stick.
    pub contacts_added: usize,
    /// Contacts released (pulled).
    pub contacts_released: usize,
    /// Sticking contacts that slipped.
    pub stick_to_slip: usize,
    /// Slipping contacts that stuck.
    pub slip_to_stick: usize,
    /// The most inverted cells of any converged state.
    pub inverted_cells_max: usize,
    /// Proximal steps of the relaxation after a chip's removal where plain Newton failed
    /// (`relax.rs`).
    pub relax_steps: usize,
}

/// How a node is held apart from the contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Support {
    Free,
    Pinned,
    /// On a track along the unit vector.
    Roller(V2),
}

/// A node's frame for the linear system: unknown 0 along `t`, unknown 1 along `n`, and which of
/// the two are free.
#[derive(Debug, Clone, Copy)]
struct Frame {
    t: V2,
    n: V2,
    active: [bool; 2],
}

const FREE_FRAME: Frame = Frame { t: [1.0, 0.0], n: [0.0, 1.0], active: [true, true] };

/// Cumulative energy terms, µN·µm.
#[derive(Debug, Clone, Copy, Default)]
struct Ledger {
    tool_work: f64,
    friction: f64,
    /// The normal contact forces' work on the nodes' motion relative to the tool: zero for a node
    /// that stays on a flat face, second order in the step where it slides over a curved one or
    /// snaps onto the outline as it enters.
    contact: f64,
    /// The strain energy lost re-equilibrating, tools held, after a remap (see `cut.rs`).
    release: f64,
}

/// The positions, contacts, ledger and predictor a failed attempt is rolled back to.
type Snapshot = (Vec<V2>, Vec<Contact>, Ledger, Option<Vec<V2>>);

/// Why one load step failed (the caller splits it or reports it).
#[derive(Debug, Clone)]
struct Failure {
    problem: String,
    node: Option<usize>,
    /// Which load step of how many failed (set by the caller step).
    part: Option<(usize, usize)>,
}

/// The tissue of one wall window in equilibrium under rigid tools.
#[derive(Debug)]
pub struct QuasiStaticSolid {
    /// The model (mesh, elements, materials, supports, surface) and the positions `model.x`.
    model: PlaqueSolid,
    supports: Vec<Support>,
    quads: Vec<QuadNodes>,
    /// The quads each node belongs to.
    node_quads: Vec<Vec<usize>>,
    /// Each quad's 16 node-pair blocks' places in the tangent ([`Tangent::block_slots`], pair
    /// (a, b) at 4a + b).
    quad_slots: Vec<[[usize; 2]; 16]>,
    contacts: Vec<Contact>,
    tangent: Tangent,
    /// The friction rows' solves with the held factor (`friction.rs`).
    woodbury: WoodburyCache,
    /// Scale of a constrained unknown's diagonal, µN/µm.
    diagonal_scale: f64,
    /// Residual tolerance, µN.
    tol_un: f64,
    dt_us: f64,
    time_us: f64,
    ledger: Ledger,
    /// The last load step's motion, for the predictor; `None` when it cannot be used.
    last_motion: Option<Vec<V2>>,
    stats: QuasiStaticStats,
    last_load_steps: usize,
    max_stretch: f64,
    /// True when the held factor should be replaced before the next solve.
    refactor_needed: bool,
    /// True while the held factor is of the projected tangent (the exact one was not positive
    /// definite: an unstable state, a snap under way).
    factor_projected: bool,
    /// Work of each tool over the current caller step, µN·µm.
    step_work: Vec<(u32, f64)>,
    /// The proximal term of a relaxation step (`relax.rs`): its drag c (µN/µm) and anchor.
    proximal: Option<(f64, Vec<V2>)>,
    /// The positions, energy, gradient and inverted cells of the last Newton solution.
    last_eval: Option<(Vec<V2>, f64, Vec<V2>, usize)>,
    /// Status changes of each node in the current load step (a node that changed three times keeps its
    /// status: it sits at the contact's edge, where either status is within the tolerance).
    flips: Vec<u8>,
}

impl QuasiStaticSolid {
    /// Builds the solver for `window` at resolution `mesh` with the device's out-of-plane
    /// thickness `thickness_um` (µm).
    ///
    /// # Errors
    /// As [`PlaqueSolid::new`] for the window, mesh and materials; `time.dt_us` for a step that is
    /// not positive; [`PlaqueError::NoEquilibrium`] if the sparse analysis fails.
    pub fn new(window: &LayerWindow, mesh: &MeshSpec, spec: &QuasiStaticSpec, thickness_um: f64) -> Result<Self, PlaqueError> {
        super::error::check_positive("time.dt_us", spec.dt_us, "give the caller's step in µs")?;
        // The explicit solver's construction validates and builds the model; its time plan is
        // not used (one substep, nominal speed).
        let time = TimeSpec { substeps: Some(1), ..TimeSpec::new(spec.dt_us, 1e-3) };
        let model = PlaqueSolid::new(window, mesh, &time, thickness_um)?;
        let supports = supports_of(&model, window);
        let quads: Vec<QuadNodes> = (0..model.el.mat.len()).map(|q| QuadNodes::of(&model.mesh.tri, q)).collect();
        let node_quads = node_quads(model.x.len(), &quads);
        let tangent = Tangent::new(&neighbours(model.x.len(), &quads)).map_err(|e| PlaqueError::NoEquilibrium {
            event: "the sparse analysis".into(),
            time_us: 0.0,
            material: "plaque",
            problem: format!("{e:?}"),
            hint: "coarsen `mesh.h_um`",
        })?;
        let e_max = model.materials.iter().map(|m| m.plane_strain_modulus_un_per_um2()).fold(0.0, f64::max);
        let scale = e_max * thickness_um;
        let tol_un = RESIDUAL_TOL * scale * model.mesh.h;
        let mut stats = QuasiStaticStats { factor_nonzeros: tangent.factor_nonzeros(), ..Default::default() };
        stats.factor_nonzeros = tangent.factor_nonzeros();
        Ok(Self {
            model,
            supports,
            node_quads,
            quad_slots: quads.iter().map(|qn| std::array::from_fn(|p| tangent.block_slots(qn.nodes[p / 4], qn.nodes[p % 4]))).collect(),
            quads,
            contacts: Vec::new(),
            tangent,
            woodbury: WoodburyCache::default(),
            diagonal_scale: scale,
            tol_un,
            dt_us: spec.dt_us,
            time_us: 0.0,
            ledger: Ledger::default(),
            last_motion: None,
            stats,
            last_load_steps: 0,
            max_stretch: 1.0,
            refactor_needed: true,
            factor_projected: false,
            step_work: Vec::new(),
            flips: Vec::new(),
            last_eval: None,
            proximal: None,
        })
    }

    /// The solver's counters.
    pub fn stats(&self) -> QuasiStaticStats {
        QuasiStaticStats { factorisations: self.tangent.factorisations, ..self.stats }
    }

    /// Strain energy at the current positions, µN·µm.
    fn strain_energy(&self) -> f64 {
        super::elastic::add_forces::<true>(&self.model.mesh.tri, &self.model.el, &self.model.params, &self.model.x, &mut vec![[0.0; 2]; self.model.x.len()], &[]).energy
    }

    /// Energy (µN·µm), gradient ∂E/∂x (µN) and the number of inverted cells at `x`; `None` when a
    /// value is not finite.
    ///
    /// The Stable Neo-Hookean energy is smooth through inversion (Smith et al. 2018), so an
    /// inverted cell has an energy and a gradient: a remap can leave one (it re-grades a column's
    /// reference rows under a sheared surface), and a cell crushed between the edge and the crack
    /// can sit at the edge of inversion, where a barrier on the count stalled the line search at
    /// every step length. The count is reported (`QuasiStaticStats::inverted_cells_max`).
    fn energy_gradient(&self, x: &[V2]) -> Option<(f64, Vec<V2>, usize)> {
        let m = &self.model;
        let mut g = vec![[0.0; 2]; x.len()];
        let mut e = 0.0;
        let mut inverted = 0;
        for (q, qn) in self.quads.iter().enumerate() {
            let QuadEval { energy: eq, gradient: gq, inverted: iq, .. } = quad_energy_gradient_hessian(&m.mesh.tri, &m.el, &m.params, x, q, qn, false);
            inverted += iq;
            e += eq;
            for a in 0..4 {
                let k = qn.nodes[a];
                g[k][0] += gq[2 * a];
                g[k][1] += gq[2 * a + 1];
            }
        }
        self.add_proximal_gradient(x, &mut e, &mut g);
        (e.is_finite() && g.iter().all(|v| v[0].is_finite() && v[1].is_finite())).then_some((e, g, inverted))
    }

    /// The friction force on every slipping node: μ λ_n along its slip direction, λ_n its
    /// normal reaction at the gradient `g`.
    fn friction_loads(&self, g: &[V2]) -> Vec<(usize, V2)> {
        self.contacts
            .iter()
            .filter_map(|c| match c.mode {
                Mode::Slip { dir, mu } if mu > 0.0 => Some((c.node, scale([c.normal[1], -c.normal[0]], mu * normal_reaction(g, c.node, c.normal) * dir))),
                _ => None,
            })
            .collect()
    }

    /// An equilibrium may hold an inverted cell only where a tool crushes the tissue: in a cell
    /// with a node the tool holds, or within the cutting tool's size (its reach) plus two cells of
    /// its crack tip, reference configuration. Anywhere else the tools drove the tissue through
    /// itself, and there is no equilibrium. (Two cells of the tip alone shrank with the mesh: at
    /// h = 0.5 µm a cell under the 2 µm tip, three rows down, was refused.)
    fn check_inversions_at_the_edge(&self, tools: &[PosedTool]) -> Result<(), Failure> {
        let m = &self.model;
        let tips: Vec<(V2, f64)> = m.cuts.iter().map(|c| (c.tip, tools.iter().find(|t| t.id == c.tool_id).map_or(0.0, |t| t.reach) + 2.0 * m.mesh.h)).collect();
        let nr1 = m.mesh.nr - 1;
        for (q, qn) in self.quads.iter().enumerate() {
            if ![2 * q, 2 * q + 1].iter().any(|&t| self.cell_inverted(t, &m.x)) {
                continue;
            }
            let held = qn.nodes.iter().any(|k| self.contacts.iter().any(|c| c.node == *k));
            let near_tip = qn.nodes.iter().any(|&k| tips.iter().any(|(tip, r)| len(sub(m.mesh.x_ref[k], *tip)) <= *r));
            if !held && !near_tip {
                return Err(Failure {
                    problem: format!("a cell inverted away from the tools (column {}, row {} of {})", q / nr1, q % nr1, nr1),
                    node: Some(qn.nodes[0]),
                    part: None,
                });
            }
        }
        Ok(())
    }

    /// True when triangle `t` (a cell with material) is inverted at `x`.
    fn cell_inverted(&self, t: usize, x: &[V2]) -> bool {
        let m = &self.model;
        m.el.w[t] > 0.0 && det(deformation_gradient(m.mesh.tri[t], m.el.dm_inv[t], x)) <= 0.0
    }

    /// The number of inverted cells at `x`.
    fn inverted_cells(&self, x: &[V2]) -> usize {
        (0..self.model.mesh.tri.len()).filter(|&t| self.cell_inverted(t, x)).count()
    }

    /// Each node's frame: supports, then contacts (a contact overrides a free node's frame; a
    /// pinned node never enters contact).
    fn frames(&self) -> Vec<Frame> {
        let mut f: Vec<Frame> = self
            .supports
            .iter()
            .map(|s| match s {
                Support::Free => FREE_FRAME,
                Support::Pinned => Frame { active: [false, false], ..FREE_FRAME },
                Support::Roller(t) => Frame { t: *t, n: [-t[1], t[0]], active: [true, false] },
            })
            .collect();
        for c in &self.contacts {
            let n = c.normal;
            f[c.node] = match c.mode {
                Mode::Stick { .. } => Frame { t: [n[1], -n[0]], n, active: [false, false] },
                Mode::Slip { .. } => Frame { t: [n[1], -n[0]], n, active: [true, false] },
            };
        }
        f
    }

    /// The residual in the nodes' frames (zero on constrained unknowns) from the gradient `g`:
    /// r = ∂E/∂x − friction forces. Returns it and its largest entry.
    fn residual(&self, g: &[V2], frames: &[Frame]) -> (Vec<f64>, f64) {
        let mut r = vec![0.0; 2 * g.len()];
        for (k, fr) in frames.iter().enumerate() {
            if fr.active[0] {
                r[2 * k] = dot(g[k], fr.t);
            }
            if fr.active[1] {
                r[2 * k + 1] = dot(g[k], fr.n);
            }
        }
        for c in &self.contacts {
            if let Mode::Slip { dir, mu } = c.mode {
                r[2 * c.node] -= mu * normal_reaction(g, c.node, c.normal) * dir;
            }
        }
        let worst = r.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        (r, worst)
    }

    /// Assembles the tangent at `x` in the nodes' frames (element Hessians projected when
    /// `projected`) and factors it.
    fn factor_at(&mut self, x: &[V2], frames: &[Frame], projected: bool) -> Result<(), FactorError> {
        let m = &self.model;
        self.tangent.clear();
        for (q, qn) in self.quads.iter().enumerate() {
            let Some(mut h) = quad_energy_gradient_hessian(&m.mesh.tri, &m.el, &m.params, x, q, qn, true).hessian else { continue };
            if projected {
                h = project_psd(&h);
            }
            for a in 0..4 {
                let fa = frames[qn.nodes[a]];
                for b in 0..4 {
                    let fb = frames[qn.nodes[b]];
                    let blk = [[h[(2 * a, 2 * b)], h[(2 * a, 2 * b + 1)]], [h[(2 * a + 1, 2 * b)], h[(2 * a + 1, 2 * b + 1)]]];
                    self.tangent.add_block_at(self.quad_slots[q][4 * a + b], qn.nodes[a], qn.nodes[b], rotate(blk, fa, fb));
                }
            }
        }
        self.add_proximal_tangent(frames);
        for (k, fr) in frames.iter().enumerate() {
            for d in 0..2 {
                if !fr.active[d] {
                    self.tangent.set_diagonal(2 * k + d, self.diagonal_scale);
                }
            }
        }
        self.tangent.factor()
    }

    /// Places the constrained nodes for the tools at `poses` (end of the load step): a sticking
    /// node at its point of the tool, a slipping one on the outline nearest to it. With
    /// `on_face_planes`, a slipping node stays on the tangent plane of the outline where it was
    /// put at the start of the active-set round, so that every constraint of a Newton solve is
    /// linear: a polygon's normal turns abruptly at a corner, and Newton on a constraint that
    /// turns under it did not converge. The round's end puts the node back on the outline (the
    /// gap is second order on a curved face), and a node that slid past a corner leaves the
    /// contact.
    fn place_contacts(&mut self, tools: &[PosedTool], poses: &[Pose], on_face_planes: bool) {
        for c in &mut self.contacts {
            let Some(ti) = tools.iter().position(|t| t.id == c.tool) else { continue };
            match c.mode {
                Mode::Stick { local } => {
                    self.model.x[c.node] = contact::from_local(&poses[ti], local);
                }
                Mode::Slip { .. } => match c.plane {
                    Some(q) if on_face_planes => {
                        let x = self.model.x[c.node];
                        self.model.x[c.node] = sub(x, scale(c.normal, dot(sub(x, q), c.normal)));
                    }
                    _ => {
                        let p = contact::closest_on_outline(&tools[ti], &poses[ti], self.model.x[c.node]);
                        self.model.x[c.node] = p.point;
                        c.normal = p.normal;
                        c.plane = Some(p.point);
                    }
                },
            }
        }
    }

    /// Newton on the current contact set: returns the gradient at the solution.
    fn newton(&mut self, tools: &[PosedTool], poses: &[Pose], tol: f64) -> Result<Vec<V2>, Failure> {
        // The last round's solution, when the active-set update moved no node, is where this round
        // starts: its energy and gradient are kept rather than evaluated again.
        let kept = self.last_eval.take().filter(|(x, ..)| *x == self.model.x).map(|(_, e, g, inv)| (e, g, inv));
        let Some((mut e, mut g, mut inverted)) = kept.or_else(|| self.energy_gradient(&self.model.x)) else {
            return Err(Failure { problem: "the state is not finite at the start of the load step".into(), node: None, part: None });
        };
        let mut frames = self.frames();
        let (mut r, mut worst) = self.residual(&g, &frames);
        let mut norm = norm2(&r);
        for _ in 0..MAX_NEWTON {
            if worst <= tol {
                if inverted > 0 {
                    self.check_inversions_at_the_edge(tools)?;
                }
                self.stats.inverted_cells_max = self.stats.inverted_cells_max.max(inverted);
                self.last_eval = Some((self.model.x.clone(), e, g.clone(), inverted));
                return Ok(g);
            }
            self.stats.newton_iterations += 1;
            let mut fresh = false;
            if !self.tangent.has_factor() || self.refactor_needed {
                self.factor_now(&frames)?;
                fresh = true;
            }
            // The friction force at this iterate's normal reactions, held as a load, makes
            // E − f·x a potential: one merit of the line search (the residual's norm the other).
            let friction_load = self.friction_loads(&g);
            let rows = self.friction_rows(&self.model.x, &g, &frames);
            let merit = |e: f64, x: &[V2]| e - friction_load.iter().map(|(k, f)| dot(*f, x[*k])).sum::<f64>();
            let pi0 = merit(e, &self.model.x);
            let mut accepted = false;
            loop {
                let mut d: Vec<f64> = r.iter().map(|v| -v).collect();
                self.tangent.solve(&mut d);
                // The symmetric step descends the frozen-friction potential (the tangent is
                // positive definite); the Woodbury one is Newton's on the residual.
                let symmetric = frame_step(&frames, &d);
                apply_friction_jacobian(&mut d, &rows, &mut self.woodbury, &mut self.tangent);
                let newton_step = frame_step(&frames, &d);
                let x0 = self.model.x.clone();
                // First without letting a cell invert; only if no step length will, with it. With
                // slipping friction, which has no potential, first on the residual alone (a
                // frozen-friction potential accepted both legs of a two-cycle at t = 1145 µs of the
                // 100 strokes/s job at h = 2 µm); only if that fails, on the potential as well (at
                // a projected tangent, the step descends the potential, not the residual: at
                // t = 737.5 µs of the default stroke at h = 1 µm no step length shrank it), along
                // the symmetric step, which descends it.
                let criteria: &[(bool, bool)] = if rows.is_empty() { &[(false, true), (true, true)] } else { &[(false, false), (true, false), (false, true), (true, true)] };
                for &(may_invert, by_potential) in criteria {
                    let step = if by_potential { &symmetric } else { &newton_step };
                    let mut alpha = 1.0;
                    for _ in 0..MAX_HALVINGS {
                        for (k, s) in step.iter().enumerate() {
                            self.model.x[k] = add(x0[k], scale(*s, alpha));
                        }
                        self.place_contacts(tools, poses, true);
                        if let Some((e1, g1, inv1)) = self.energy_gradient(&self.model.x).filter(|t| may_invert || t.2 <= inverted) {
                            let f1 = self.frames();
                            let (r1, w1) = self.residual(&g1, &f1);
                            let n1 = norm2(&r1);
                            // The potential falls, or the residual's 2-norm (Armijo, c = 1e-4; near
                            // the solution the potential's change is below round-off).
                            let descends = (by_potential && merit(e1, &self.model.x) < pi0) || n1 < (1.0 - 1e-4 * alpha) * norm;
                            if descends {
                                // A held factor that contracts too slowly is replaced at the next iteration.
                                self.refactor_needed = w1 > REFACTOR_RATIO * worst || self.factor_projected;
                                (e, g, frames, r, worst, norm, inverted) = (e1, g1, f1, r1, w1, n1, inv1);
                                accepted = true;
                                break;
                            }
                        }
                        alpha *= 0.5;
                    }
                    if accepted {
                        break;
                    }
                }
                if accepted {
                    break;
                }
                self.model.x = x0;
                self.place_contacts(tools, poses, true);
                if fresh {
                    break;
                }
                // A held factor that gives no decrease: refactor here and try once more.
                self.factor_now(&frames)?;
                fresh = true;
            }
            if !accepted {
                return Err(Failure { problem: format!("the Newton step found no decrease ({})", self.solve_state(worst, inverted)), node: None, part: None });
            }
        }
        Err(Failure { problem: format!("Newton did not converge in {MAX_NEWTON} iterations ({})", self.solve_state(worst, inverted)), node: None, part: None })
    }

    /// Where a failed Newton solve stood, for its message: the residual against the tolerance, the
    /// contacts, the inverted cells and the cut's phase.
    fn solve_state(&self, worst: f64, inverted: usize) -> String {
        format!("residual {worst:.3e} µN against the tolerance {:.1e} µN; {} contacts, {inverted} inverted cells{}", self.tol_un, self.contacts.len(), self.cut_state())
    }

    /// Factors the tangent at the current positions (the projected one if the exact one will not
    /// factor).
    fn factor_now(&mut self, frames: &[Frame]) -> Result<(), Failure> {
        let x = self.model.x.clone();
        self.factor_projected = false;
        let result = match self.factor_at(&x, frames, false) {
            Ok(()) => Ok(()),
            Err(FactorError::NotPositive { .. }) => {
                self.stats.projected_factorisations += 1;
                self.factor_projected = true;
                self.factor_at(&x, frames, true)
            }
            Err(e) => Err(e),
        };
        self.refactor_needed = result.is_err();
        result.map_err(|e| match e {
            FactorError::NotPositive { dof } => Failure {
                problem: format!("the tangent is singular at unknown {dof} (a part of the tissue that nothing holds, or an unstable state)"),
                node: Some(dof / 2),
                part: None,
            },
            FactorError::Other(s) => Failure { problem: format!("the sparse factorisation failed: {s}"), node: None, part: None },
        })
    }

    /// One load step: the tissue's equilibrium with the tools at `end` (from `start`).
    fn load_step(&mut self, tools: &[PosedTool], start: &[Pose], end: &[Pose]) -> Result<(), Failure> {
        let x_start = self.model.x.clone();
        let forces_start: Vec<(usize, u32, V2)> = self.contacts.iter().map(|c| (c.node, c.tool, c.force)).collect();
        let contacts_before: Vec<(usize, u32)> = self.contacts.iter().map(|c| (c.node, c.tool)).collect();
        if let Some(motion) = &self.last_motion {
            let inverted_before = self.inverted_cells(&self.model.x);
            for (x, d) in self.model.x.iter_mut().zip(motion) {
                *x = add(*x, *d);
            }
            self.stats.predicted_steps += 1;
            if self.inverted_cells(&self.model.x) > inverted_before {
                self.model.x.clone_from(&x_start);
            }
        }
        self.stats.load_steps += 1;
        // Kept only across one load step's rounds: a remap between steps changes the elements.
        self.last_eval = None;
        self.flips.clear();
        self.flips.resize(self.model.x.len(), 0);
        let mut settled = false;
        // The active set is found at a loose tolerance, then the equilibrium at the full one (and
        // the set checked again there).
        let mut loose = true;
        for _ in 0..MAX_ACTIVE_SET_ROUNDS {
            self.stats.active_set_rounds += 1;
            self.place_contacts(tools, end, false);
            let tol = if loose { LOOSE_FACTOR * self.tol_un } else { self.tol_un };
            let g = self.newton(tools, end, tol)?;
            if !self.update_active_set(tools, start, end, &g, &x_start) {
                if loose {
                    loose = false;
                    continue;
                }
                settled = true;
                break;
            }
        }
        if !settled {
            return Err(Failure { problem: format!("the contact set did not settle in {MAX_ACTIVE_SET_ROUNDS} rounds"), node: self.contacts.first().map(|c| c.node), part: None });
        }
        self.book_energy(tools, start, end, &x_start, &forces_start);
        let contacts_after: Vec<(usize, u32)> = self.contacts.iter().map(|c| (c.node, c.tool)).collect();
        let moved = tools.iter().zip(start.iter().zip(end)).any(|(_, (a, b))| a != b);
        self.last_motion = (contacts_after == contacts_before && moved && !self.contacts.is_empty()).then(|| self.model.x.iter().zip(&x_start).map(|(a, b)| sub(*a, *b)).collect());
        Ok(())
    }

    /// The return mapping and the active set after a converged Newton solve with gradient `g`:
    /// releases pulled nodes, turns sticking nodes beyond the friction cone into slipping ones and
    /// slipping ones whose slip runs along their friction force into sticking ones, and adds the
    /// surface nodes inside a tool. Records each contact's force. True if anything changed.
    fn update_active_set(&mut self, tools: &[PosedTool], start: &[Pose], end: &[Pose], g: &[V2], x_start: &[V2]) -> bool {
        let mut changed = false;
        let tol = self.tol_un * 10.0;
        let mut keep = Vec::with_capacity(self.contacts.len());
        for mut c in std::mem::take(&mut self.contacts) {
            let Some(ti) = tools.iter().position(|t| t.id == c.tool) else {
                changed = true;
                continue;
            };
            if self.is_chip(&tools[ti], c.node) {
                changed = true;
                continue;
            }
            let f = g[c.node];
            let lambda = dot(f, c.normal);
            let frozen = self.flips[c.node] >= MAX_FLIPS;
            if matches!(c.mode, Mode::Slip { .. }) && !frozen && contact::closest_on_outline(&tools[ti], &end[ti], self.model.x[c.node]).at_corner {
                // Slid past the face's end on its plane: the node has left the tool.
                self.flips[c.node] += 1;
                self.stats.contacts_released += 1;
                changed = true;
                continue;
            }
            // A pulled node leaves even when its status is frozen: the freeze stops a node cycling
            // between in and out, and a node that left is not taken back in this load step. (Held
            // frozen, a node the tip's tangent plane had carried 2.4 µm off the ball under a pull
            // of 17 µN was put back on the ball every round, and the 100 strokes/s default job
            // at h = 2 µm ran out of rounds at t = 14872.5 µs.)
            if lambda < -tol {
                self.flips[c.node] += 1;
                self.stats.contacts_released += 1;
                changed = true;
                continue;
            }
            let ft = sub(f, scale(c.normal, lambda));
            let t = [c.normal[1], -c.normal[0]];
            match c.mode {
                Mode::Stick { .. } => {
                    // An edge that grips holds what it touches until the crack starts or the grip slips.
                    let mu = if self.model.gripping(c.tool) { f64::INFINITY } else { tools[ti].friction };
                    if len(ft) > mu * lambda.max(0.0) + tol && !frozen {
                        self.flips[c.node] += 1;
                        c.mode = Mode::Slip { dir: dot(ft, t).signum(), mu };
                        self.stats.stick_to_slip += 1;
                        changed = true;
                    }
                }
                Mode::Slip { dir, mu } => {
                    // The tangent plane the node was held on: another round until the node sits on
                    // the outline (the friction's normal reaction is the state's own, `friction.rs`).
                    let off_outline =
                        len(sub(contact::closest_on_outline(&tools[ti], &end[ti], self.model.x[c.node]).point, self.model.x[c.node])) > OUTLINE_TOL * self.model.mesh.h;
                    changed |= off_outline;
                    // The node's motion relative to the tool over the step, along the tangent.
                    let traced = contact::from_local(&end[ti], contact::to_local(&start[ti], x_start[c.node]));
                    let slip = dot(sub(self.model.x[c.node], traced), t);
                    if mu > 0.0 && !c.new_this_step && dir * slip > SLIP_REVERSAL * self.model.mesh.h && !frozen {
                        self.flips[c.node] += 1;
                        c.mode = Mode::Stick { local: contact::to_local(&end[ti], self.model.x[c.node]) };
                        self.stats.slip_to_stick += 1;
                        changed = true;
                    }
                }
            }
            c.force = f;
            keep.push(c);
        }
        self.contacts = keep;
        let top = self.model.mesh.top_row();
        for (ti, tool) in tools.iter().enumerate() {
            for i in 0..self.model.mesh.cols {
                let k = self.model.mesh.node(i, top);
                if self.supports[k] == Support::Pinned || self.flips[k] >= MAX_FLIPS || self.contacts.iter().any(|c| c.node == k) || self.is_chip(tool, k) {
                    continue;
                }
                let Some(pen) = tool.penetration(&end[ti], self.model.x[k]) else { continue };
                let mode = if tool.friction > 0.0 || self.model.gripping(tool.id) {
                    Mode::Stick { local: contact::to_local(&end[ti], pen.surface) }
                } else {
                    Mode::Slip { dir: 0.0, mu: 0.0 }
                };
                self.contacts.push(Contact { node: k, tool: tool.id, mode, normal: pen.normal, plane: None, force: [0.0; 2], new_this_step: true });
                self.stats.contacts_added += 1;
                self.flips[k] += 1;
                changed = true;
            }
        }
        changed
    }

    /// Books the load step's tool work and friction by the trapezoid rule on the reactions at its
    /// start and end, and resets the contacts' new-this-step flags.
    fn book_energy(&mut self, tools: &[PosedTool], start: &[Pose], end: &[Pose], x_start: &[V2], forces_start: &[(usize, u32, V2)]) {
        let mut nodes: Vec<(usize, u32)> = forces_start.iter().map(|(k, t, _)| (*k, *t)).collect();
        for c in &self.contacts {
            if !nodes.contains(&(c.node, c.tool)) {
                nodes.push((c.node, c.tool));
            }
        }
        for (k, id) in nodes {
            let Some(ti) = tools.iter().position(|t| t.id == id) else { continue };
            let f0 = forces_start.iter().find(|(n, t, _)| *n == k && *t == id).map_or([0.0; 2], |e| e.2);
            let now = self.contacts.iter().find(|c| c.node == k && c.tool == id);
            let f1 = now.map_or([0.0; 2], |c| c.force);
            // The tool's material point under the node: where the node ends (in contact) or starts.
            let p1 = if now.is_some() { self.model.x[k] } else { contact::from_local(&end[ti], contact::to_local(&start[ti], x_start[k])) };
            let p0 = contact::from_local(&start[ti], contact::to_local(&end[ti], p1));
            let dp = sub(p1, p0);
            let dx = sub(self.model.x[k], x_start[k]);
            let fm = scale(add(f0, f1), 0.5);
            let w = dot(fm, dp);
            self.ledger.tool_work += w;
            match self.step_work.iter_mut().find(|(t, _)| *t == id) {
                Some(e) => e.1 += w,
                None => self.step_work.push((id, w)),
            }
            // The contact forces' work on the motion relative to the tool: friction (the tangential
            // part on a slipping node) and the rest (normal, and a node entering or leaving).
            let relative = dot(fm, sub(dp, dx));
            let friction = match now {
                Some(c) if matches!(c.mode, Mode::Slip { .. }) => dot(sub(fm, scale(c.normal, dot(fm, c.normal))), sub(dp, dx)),
                _ => 0.0,
            };
            self.ledger.friction += friction;
            self.ledger.contact += relative - friction;
        }
        for c in &mut self.contacts {
            c.new_this_step = false;
        }
    }

    /// The material of node `k` (the layer of its row), for an error message.
    fn material_of(&self, k: usize) -> &'static str {
        let j = k % self.model.mesh.nr;
        if j < self.model.mesh.interface_row() {
            "media"
        } else {
            "plaque"
        }
    }

    /// The caller's step split in `parts` load steps.
    fn try_step(&mut self, tools: &[PosedTool], parts: usize) -> Result<(), Failure> {
        for p in 0..parts {
            let (a0, a1) = (p as f64 / parts as f64, (p + 1) as f64 / parts as f64);
            let start: Vec<Pose> = tools.iter().map(|t| t.pose_at(a0)).collect();
            let end: Vec<Pose> = tools.iter().map(|t| t.pose_at(a1)).collect();
            self.load_step(tools, &start, &end).map_err(|f| Failure { part: Some((p + 1, parts)), ..f })?;
        }
        Ok(())
    }

    /// True when no tool can reach the surface this step and nothing is in contact.
    fn can_skip(&self, tools: &[PosedTool]) -> bool {
        if !self.contacts.is_empty() || !self.model.cuts.is_empty() {
            return false;
        }
        let top = self.model.mesh.top_row();
        tools.iter().all(|t| {
            let travel = len(sub([t.p1.translation.x, t.p1.translation.y], [t.p0.translation.x, t.p0.translation.y])) + t.reach * t.p0.rotation.angle_between(&t.p1.rotation).abs();
            let margin = 2.0 * self.model.mesh.h + travel;
            (0..self.model.mesh.cols).all(|i| {
                let x = self.model.x[self.model.mesh.node(i, top)];
                t.distance_lower_bound(&t.p0, x) > margin && t.distance_lower_bound(&t.p1, x) > margin
            })
        })
    }

    fn state_snapshot(&self) -> Snapshot {
        (self.model.x.clone(), self.contacts.clone(), self.ledger, self.last_motion.clone())
    }

    /// Puts back the state of a [`Self::state_snapshot`].
    fn restore(&mut self, saved: Snapshot) {
        (self.model.x, self.contacts, self.ledger, self.last_motion) = saved;
    }

    /// Advances to the equilibrium at the tools' end poses.
    ///
    /// # Errors
    /// [`PlaqueError`] for an invalid tool, and
    /// [`PlaqueError::NoEquilibrium`] when no equilibrium is found after six splits in halves;
    /// the state is then left as it was before the step. When the equilibrium after a chip's
    /// removal fails instead, the removal (a remap of the mesh) has happened and stays.
    pub fn step(&mut self, tools: &[Tool]) -> Result<StepReport, PlaqueError> {
        for t in tools {
            t.validate()?;
        }
        let posed: Vec<PosedTool> = tools.iter().filter_map(PosedTool::new).collect();
        self.contacts.retain(|c| posed.iter().any(|t| t.id == c.tool));
        self.stats.steps += 1;
        self.step_work.clear();
        self.model.closed.clear();
        self.model.removed_area_step = 0.0;
        self.model.close_cuts_of_absent_tools(&posed);
        if self.can_skip(&posed) {
            self.stats.skipped_steps += 1;
            self.last_load_steps = 0;
            self.time_us += self.dt_us;
            let no_cut: Vec<ToolAcc> = posed.iter().map(|_| ToolAcc::new(self.model.mesh.cols)).collect();
            return Ok(self.report(&posed, &no_cut));
        }
        let saved = self.state_snapshot();
        let mut parts = 1;
        let mut last: Option<Failure> = None;
        for split in 0..=MAX_SPLITS {
            match self.try_step(&posed, parts) {
                Ok(()) => {
                    last = None;
                    break;
                }
                Err(f) => {
                    self.restore(saved.clone());
                    self.last_motion = None;
                    self.refactor_needed = true;
                    self.step_work.clear();
                    last = Some(f);
                    if split < MAX_SPLITS {
                        self.stats.splits += 1;
                        parts *= 2;
                    }
                }
            }
        }
        if let Some(f) = last {
            return Err(self.no_equilibrium(f, self.time_us + self.dt_us));
        }
        // Only an open cut remaps (its advance, or its release's last groove).
        let x_before_cut = if self.model.cuts.is_empty() { Vec::new() } else { self.model.x.clone() };
        let (acc, remapped) = self.apply_cut_law(&posed);
        if remapped {
            self.release_after_remap(&posed, &x_before_cut)
                .map_err(|f| self.no_equilibrium(Failure { problem: format!("after a chip's removal: {}", f.problem), ..f }, self.time_us + self.dt_us))?;
        }
        self.time_us += self.dt_us;
        self.last_load_steps = parts;
        Ok(self.report(&posed, &acc))
    }

    /// The error of a failed load step at `time_us`.
    fn no_equilibrium(&self, f: Failure, time_us: f64) -> PlaqueError {
        PlaqueError::NoEquilibrium {
            event: match f.part {
                Some((k, n)) => format!("load step {k} of {n} of the caller step ending at {time_us:.3} µs"),
                None => format!("the caller step ending at {time_us:.3} µs"),
            },
            time_us,
            material: f.node.map_or("plaque", |k| self.material_of(k)),
            problem: f.problem,
            hint: "give the tools a shorter step (more caller steps over the same motion), or coarsen `mesh.h_um`; a tissue part that nothing holds needs `window.bottom`/`window.ends` supports",
        }
    }

    /// Re-equilibrates the tissue with the tools held at their end poses after a remap, and books
    /// the strain energy it loses beyond the friction and contact terms as the release.
    fn release_after_remap(&mut self, tools: &[PosedTool], x_before: &[V2]) -> Result<(), Failure> {
        self.refactor_needed = true;
        self.last_motion = None;
        // A node the remap moved (a lowered column's) no longer sits where its contact held it, and
        // chip is not held: both leave the set, and the solve takes back what lies inside a tool.
        let dropped: Vec<usize> = self
            .contacts
            .iter()
            .filter(|c| x_before.get(c.node) != Some(&self.model.x[c.node]) || tools.iter().any(|t| t.id == c.tool && self.is_chip(t, c.node)))
            .map(|c| c.node)
            .collect();
        self.contacts.retain(|c| !dropped.contains(&c.node));
        let before = (self.strain_energy(), self.ledger);
        let end: Vec<Pose> = tools.iter().map(|t| t.p1).collect();
        // The tools do not move: the load step books no tool work and leaves no predictor.
        let saved = self.state_snapshot();
        if let Err(first) = self.load_step(tools, &end, &end) {
            self.restore(saved);
            self.relax_after_snap(tools, &end, first)?;
        }
        let after = self.strain_energy();
        let booked = (self.ledger.friction - before.1.friction) + (self.ledger.contact - before.1.contact);
        self.ledger.release += before.0 - after - booked;
        Ok(())
    }

    fn report(&mut self, tools: &[PosedTool], acc: &[ToolAcc]) -> StepReport {
        let loads: Vec<ToolLoad> = tools.iter().zip(acc).map(|(t, a)| self.tool_load(t, a)).collect();
        self.max_stretch = self.largest_stretch();
        let area = self.model.removed_area_step;
        StepReport {
            time_us: self.time_us,
            tools: loads,
            removed_area_um2: area,
            removed_volume_um3: area * self.model.thickness,
            debris: std::mem::take(&mut self.model.closed),
            depth_of_cut_um: self.model.depth_of_cut,
            cut_into_media: self.model.cut_into_media,
            wall_pressure: self.wall_pressure(),
            energies: self.energies(),
            substeps: self.last_load_steps,
            sleeping: self.last_load_steps == 0,
            mach: 0.0,
            max_stretch: self.max_stretch,
            stretch_warning: self.max_stretch > STRETCH_LIMIT,
            grooves_um: self.model.grooves_deformed(),
        }
    }

    fn largest_stretch(&self) -> f64 {
        let m = &self.model;
        (0..m.mesh.tri.len()).filter(|t| m.el.w[*t] > 0.0).map(|t| super::material::largest_stretch(deformation_gradient(m.mesh.tri[t], m.el.dm_inv[t], &m.x))).fold(1.0, f64::max)
    }

    /// The load on tool `t` (forces on the tool, the opposite of the contacts' on the nodes), with
    /// the cut's resistance from `acc` (an impulse on the tissue's side over the step).
    fn tool_load(&self, t: &PosedTool, acc: &ToolAcc) -> ToolLoad {
        let origin = [t.p1.translation.x, t.p1.translation.y];
        let (mut force, mut normal, mut tangential, mut torque, mut nmag) = ([0.0; 2], [0.0; 2], [0.0; 2], 0.0, 0.0);
        let mut contacts = Vec::new();
        for c in self.contacts.iter().filter(|c| c.tool == t.id) {
            let on_tool = scale(c.force, -1.0);
            let lambda = dot(c.force, c.normal);
            let fn_ = scale(c.normal, -lambda);
            force = add(force, on_tool);
            normal = add(normal, fn_);
            tangential = add(tangential, sub(on_tool, fn_));
            nmag += lambda.max(0.0);
            let p = self.model.x[c.node];
            torque += cross(sub(p, origin), on_tool);
            contacts.push(ContactPoint { point_um: p, force_un: on_tool });
        }
        let work = self.step_work.iter().find(|(id, _)| *id == t.id).map_or(0.0, |e| e.1) + acc.work;
        let cutting_force = scale(acc.tie, -1.0 / self.dt_us);
        ToolLoad {
            id: t.id,
            force_un: add(force, cutting_force),
            torque_un_um: torque + acc.torque / self.dt_us,
            normal_force_un: normal,
            normal_force_magnitude_un: nmag,
            tangential_force_un: tangential,
            cutting_force_un: cutting_force,
            contacts,
            cutting: self.model.cuts.iter().any(|c| c.tool_id == t.id),
            work_nj: units::un_um_to_nj(work),
        }
    }

    /// The peak of [`Self::wall_pressure_profile`], `None` without a media layer.
    fn wall_pressure(&self) -> Option<WallPressure> {
        let m = &self.model;
        let ji = m.mesh.interface_row();
        if ji == 0 {
            return None;
        }
        Some(wall_pressure_peak(&self.wall_pressure_profile(), (m.mesh.s[0], m.x[m.mesh.node(0, ji)])))
    }

    /// The consistent traction of the plaque's bottom row of cells on the interface nodes at the
    /// equilibrium, read as the explicit solver's wall pressure is: one sample per interface node
    /// read (empty without a media layer).
    fn wall_pressure_profile(&self) -> Vec<WallPressureSample> {
        let m = &self.model;
        let ji = m.mesh.interface_row();
        if ji == 0 {
            return Vec::new();
        }
        let mut loads = vec![[0.0; 2]; m.x.len()];
        for c in &self.contacts {
            loads[c.node] = c.force;
        }
        let read = m.columns_read(&loads);
        let mut g = vec![[0.0; 2]; m.x.len()];
        for i in 0..m.mesh.cols - 1 {
            let q = m.mesh.quad(i, ji);
            let qn = &self.quads[q];
            let gq = quad_energy_gradient_hessian(&m.mesh.tri, &m.el, &m.params, &m.x, q, qn, false).gradient;
            for a in 0..4 {
                g[qn.nodes[a]][0] += gq[2 * a];
                g[qn.nodes[a]][1] += gq[2 * a + 1];
            }
        }
        let mut out = Vec::new();
        for i in 0..m.mesh.cols {
            let k = m.mesh.node(i, ji);
            let share = interface_share(m, i, ji);
            if share <= 0.0 || m.pinned[k] || !read[i] {
                continue;
            }
            // The plaque's cells push the interface node with −g (their internal force on it).
            let pressure = dot(g[k], m.mesh.normal[i]) / (share * m.thickness);
            out.push(WallPressureSample { s_um: m.mesh.s[i], point_um: m.x[k], kpa: units::un_per_um2_to_kpa(pressure.max(0.0)) });
        }
        out
    }

    /// The energy account now, nJ: tool work (the contacts' and the cut's resistance) = elastic +
    /// fracture + friction + contact + the chip's unspent energy + release + residual (the
    /// residual is the trapezoid rule's error on the elastic energy along the path).
    pub fn energies(&self) -> SolidEnergies {
        let se = self.strain_energy();
        let l = self.ledger;
        let cut = &self.model.ledger;
        let tool_work = l.tool_work + cut.tool_work;
        let unspent = cut.chip_removed - cut.credit_spent;
        let residual = tool_work - se - cut.fracture - l.friction - l.contact - unspent - l.release;
        let nj = units::un_um_to_nj;
        SolidEnergies {
            elastic_nj: nj(se),
            tool_work_nj: nj(tool_work),
            fracture_nj: nj(cut.fracture),
            friction_nj: nj(l.friction),
            contact_nj: nj(l.contact),
            chip_removed_nj: nj(cut.chip_removed),
            chip_unspent_nj: nj(unspent),
            release_nj: nj(l.release),
            residual_nj: nj(residual),
            residual_rel: residual.abs() / tool_work.abs().max(1e-30),
            ..SolidEnergies::default()
        }
    }

    /// Discretisation numbers; the explicit solver's time-plan fields read as neutral values
    /// (mass scale 1, no damping), `substeps` as the last caller step's load steps.
    pub fn diagnostics(&self) -> SolidDiagnostics {
        let mut d = self.model.diagnostics();
        d.memory_bytes = self.memory_bytes();
        d.mass_scale = 1.0;
        d.mean_mass_scale = 1.0;
        d.design_mach = 0.0;
        d.substeps = self.last_load_steps;
        d.substep_us = self.dt_us / self.last_load_steps.max(1) as f64;
        d.critical_substep_us = f64::INFINITY;
        d.lowest_mode_rad_per_us = 0.0;
        d.damping_per_us = 0.0;
        d.max_stretch = self.max_stretch;
        d.sleeping = self.last_load_steps == 0;
        d
    }

    fn memory_bytes(&self) -> usize {
        let n = self.model.x.len();
        // Positions, reference data (as the explicit model's estimate) and the factor.
        self.model.diagnostics().memory_bytes + self.tangent.memory_bytes() + n * 16 * 3 + self.quads.len() * std::mem::size_of::<QuadNodes>()
    }

    /// The deformed mesh for drawing.
    pub fn mesh_view(&self) -> MeshView<'_> {
        MeshView { wall_pressure: self.wall_pressure_profile(), ..self.model.mesh_view() }
    }
}

/// Half the reference interface length on either side of column `i`, µm.
fn interface_share(m: &PlaqueSolid, i: usize, ji: usize) -> f64 {
    let at = |k: usize| m.mesh.x_ref[m.mesh.node(k, ji)];
    let left = if i > 0 { len(sub(at(i), at(i - 1))) } else { 0.0 };
    let right = if i + 1 < m.mesh.cols { len(sub(at(i + 1), at(i))) } else { 0.0 };
    0.5 * (left + right)
}

/// B' = R_aᵀ B R_b with R = [t n] (the block in the two nodes' frames), constrained unknowns zeroed.
fn rotate(b: [[f64; 2]; 2], fa: Frame, fb: Frame) -> [[f64; 2]; 2] {
    let ra = [fa.t, fa.n];
    let rb = [fb.t, fb.n];
    let mut out = [[0.0; 2]; 2];
    for e in 0..2 {
        for d in 0..2 {
            if !(fa.active[e] && fb.active[d]) {
                continue;
            }
            // (R_aᵀ B R_b)_ed = ra[e]ᵀ B rb[d].
            let bv = [b[0][0] * rb[d][0] + b[0][1] * rb[d][1], b[1][0] * rb[d][0] + b[1][1] * rb[d][1]];
            out[e][d] = ra[e][0] * bv[0] + ra[e][1] * bv[1];
        }
    }
    out
}

/// The 2-norm of `r`.
fn norm2(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The step of every node from the solution `d` of the frames' unknowns (constrained ones zero).
fn frame_step(frames: &[Frame], d: &[f64]) -> Vec<V2> {
    frames.iter().enumerate().map(|(k, fr)| to_global(fr, [if fr.active[0] { d[2 * k] } else { 0.0 }, if fr.active[1] { d[2 * k + 1] } else { 0.0 }])).collect()
}

/// A node's unknowns `u` (along t, n) as a vector.
fn to_global(f: &Frame, u: [f64; 2]) -> V2 {
    add(scale(f.t, u[0]), scale(f.n, u[1]))
}

/// The quads of each node.
fn node_quads(nodes: usize, quads: &[QuadNodes]) -> Vec<Vec<usize>> {
    let mut nq: Vec<Vec<usize>> = vec![Vec::new(); nodes];
    for (q, qn) in quads.iter().enumerate() {
        for a in 0..4 {
            if !nq[qn.nodes[a]].contains(&q) {
                nq[qn.nodes[a]].push(q);
            }
        }
    }
    nq
}

/// Every node's neighbours (nodes sharing a quad, itself included), sorted.
fn neighbours(nodes: usize, quads: &[QuadNodes]) -> Vec<Vec<usize>> {
    let mut nb: Vec<Vec<usize>> = (0..nodes).map(|k| vec![k]).collect();
    for qn in quads {
        for a in qn.nodes {
            for b in qn.nodes {
                nb[a].push(b);
            }
        }
    }
    for l in &mut nb {
        l.sort_unstable();
        l.dedup();
    }
    nb
}

/// The window's supports as constraints; a block on rollers with free ends gets its middle bottom
/// node pinned (the free translation along the wall).
fn supports_of(model: &PlaqueSolid, window: &LayerWindow) -> Vec<Support> {
    let mut s: Vec<Support> = model.pinned.iter().map(|p| if *p { Support::Pinned } else { Support::Free }).collect();
    for &(k, t) in &model.slide {
        s[k] = Support::Roller(t);
    }
    if window.bottom == BottomSupport::Rollers && window.ends == EndSupport::Free {
        let mid = model.mesh.node(model.mesh.cols / 2, 0);
        s[mid] = Support::Pinned;
    }
    s
}

impl super::TissueSolver for QuasiStaticSolid {
    fn name(&self) -> &'static str {
        "quasi-static"
    }
    fn step(&mut self, tools: &[Tool]) -> Result<StepReport, PlaqueError> {
        QuasiStaticSolid::step(self, tools)
    }
    fn energies(&self) -> SolidEnergies {
        QuasiStaticSolid::energies(self)
    }
    fn diagnostics(&self) -> SolidDiagnostics {
        QuasiStaticSolid::diagnostics(self)
    }
    fn finish_cut(&mut self) -> Vec<DebrisPiece> {
        let remaps = self.model.remaps;
        let pieces = self.model.finish_cut();
        if self.model.remaps != remaps {
            self.refactor_needed = true;
            self.last_motion = None;
        }
        pieces
    }
    fn mesh_view(&self) -> MeshView<'_> {
        QuasiStaticSolid::mesh_view(self)
    }
    fn time_us(&self) -> f64 {
        self.time_us
    }
    fn equilibrium_counters(&self) -> Option<crate::plaque::EquilibriumCounters> {
        let s = self.stats();
        Some(crate::plaque::EquilibriumCounters {
            load_steps: s.load_steps,
            newton_iterations: s.newton_iterations,
            active_set_rounds: s.active_set_rounds,
            factorisations: s.factorisations,
            factor_nonzeros: s.factor_nonzeros,
            relax_steps: s.relax_steps,
        })
    }
}
