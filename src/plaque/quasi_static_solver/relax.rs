//! The release after a chip's removal, regularised where plain Newton finds no way down.
//!
//! A remap (the crack passing a column) leaves the tissue out of equilibrium, often far: at
//! h = 0.5 µm the residual after one was 5.3 µN, with two cells inverted where the chip left,
//! and no step length of the Newton step (symmetric or not) decreased it. That is a snap: the
//! tissue jumps to a new equilibrium. It is regularised as an overdamped relaxation, a sequence of
//! proximal steps
//!
//!   x_{k+1} = argmin E(x) + c/2 |x − x_k|²,
//!
//! each a load step with the tools held, whose tangent K + c I stays positive definite where K is
//! not, until the plain equilibrium (c = 0) is found from where they lead. This is the gradient
//! flow of the tissue under a viscous drag c per unit of rate and step: it picks the equilibrium
//! an overdamped snap reaches, and the strain energy it drops on the way is the release the
//! caller books (`release_after_remap`: the energy before, less after, less the friction and
//! contact work booked on the way), whatever path the relaxation took.

use parry2d_f64::math::Pose;

use super::{rotate, Failure, Frame, QuasiStaticSolid};
use crate::plaque::tool::PosedTool;
use crate::plaque::vec2::{dot, sub, V2};

/// The drag of a proximal step over the stiffest material's E t, µN/µm per (µN/µm): a tenth of
/// a node's own stiffness, so each step moves the stiff modes most of the way and the soft ones
/// a step at a time.
const RELAX_DRAG: f64 = 0.1;
/// Proximal steps before the relaxation gives up (each followed by an attempt at the plain
/// equilibrium).
const MAX_RELAX_STEPS: usize = 40;

impl QuasiStaticSolid {
    /// The proximal term's energy c/2 |x − a|² and gradient c (x − a), added to `e` and `g`.
    pub(super) fn add_proximal_gradient(&self, x: &[V2], e: &mut f64, g: &mut [V2]) {
        let Some((c, anchor)) = &self.proximal else { return };
        for ((gk, xk), ak) in g.iter_mut().zip(x).zip(anchor) {
            let d = sub(*xk, *ak);
            *e += 0.5 * c * dot(d, d);
            gk[0] += c * d[0];
            gk[1] += c * d[1];
        }
    }

    /// The proximal term's Hessian c I on every free unknown of the tangent.
    pub(super) fn add_proximal_tangent(&mut self, frames: &[Frame]) {
        let Some((c, _)) = &self.proximal else { return };
        let c = *c;
        for (k, fr) in frames.iter().enumerate() {
            let slots = self.tangent.block_slots(k, k);
            self.tangent.add_block_at(slots, k, k, rotate([[c, 0.0], [0.0, c]], *fr, *fr));
        }
    }

    /// The equilibrium with the tools held at `end` after a remap whose plain load step failed
    /// with `first`: proximal steps, each followed by an attempt at the plain equilibrium from
    /// where it led. `first` is returned when neither settles.
    pub(super) fn relax_after_snap(&mut self, tools: &[PosedTool], end: &[Pose], first: Failure) -> Result<(), Failure> {
        let drag = RELAX_DRAG * self.diagonal_scale;
        for _ in 0..MAX_RELAX_STEPS {
            self.stats.relax_steps += 1;
            self.proximal = Some((drag, self.model.x.clone()));
            self.refactor_needed = true;
            let step = self.load_step(tools, end, end);
            self.proximal = None;
            self.refactor_needed = true;
            if let Err(f) = step {
                return Err(Failure { problem: format!("{} (and relaxing from it: {})", first.problem, f.problem), ..first });
            }
            let saved = self.state_snapshot();
            if self.load_step(tools, end, end).is_ok() {
                return Ok(());
            }
            self.restore(saved);
            self.refactor_needed = true;
        }
        Err(Failure { problem: format!("{} (and {MAX_RELAX_STEPS} relaxation steps did not reach an equilibrium)", first.problem), ..first })
    }
}
