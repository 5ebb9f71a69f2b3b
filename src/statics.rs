//! Statics of the PRBM: the free-body system of section 2.11 (inverse static analysis for k,
//! or the input force for a given k) and, independently, the input force by virtual work.
//!
//! Units: µm, mN, mN·µm/rad. Sign conventions:
//! * the input force F_m acts on link 4 at B along −y (the cable pulls B toward the anchors), so a
//!   pulled stroke has Δu < 0 and F_m > 0;
//! * `tip_force_mn` is the external force acting **on** the tip N (e.g. the plaque's reaction);
//! * a hinge joining links i → j with relative rotation Δθ = θ_j − θ_i exerts −kΔθ on j and
//!   +kΔθ on i (eq. 2).
//!
//! The seed's printed system (37) is not used: its {b} has 13 entries for 12 unknowns, row 9 puts
//! F_m (a force) into what its coefficients make a moment equation about B, and row 10 sums
//! F_34y with F_46y where the force balance of link 6 needs F_46 with F_16. The equations below are
//! written from the free bodies of links 2, 3, 4 and 6 (three each), with reactions named as the
//! seed does: F12 (1 on 2 at M0), F23 (2 on 3 at M), F34 (3 on 4 at F), F46 (4 on 6 at A),
//! F16 (1 on 6 at A0), F14x (slot on 4 at B).

use nalgebra::{Point2, SMatrix, SVector, Vector2};
use serde::Serialize;

use crate::error::StaticsError;
use crate::kinematics::{cross, Linkage, Pose};

/// Which hinges carry springs in the statics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum HingeSet {
    /// M0, M, F, A, A0: the seed's inverse static analysis (hinge B is the pin in the slot).
    Five,
    /// All six, B included (the compliant mechanism has a flexure at B too).
    Six,
}

impl HingeSet {
    /// 5 or 6.
    pub fn count(self) -> usize {
        match self {
            HingeSet::Five => 5,
            HingeSet::Six => 6,
        }
    }

    /// From 5 or 6.
    pub fn from_count(n: usize) -> Option<Self> {
        match n {
            5 => Some(HingeSet::Five),
            6 => Some(HingeSet::Six),
            _ => None,
        }
    }

    /// Weight of hinge B (0 or 1).
    fn b_weight(self) -> f64 {
        match self {
            HingeSet::Five => 0.0,
            HingeSet::Six => 1.0,
        }
    }
}

/// Joint reactions of a free-body solution, mN.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reactions {
    /// Frame on link 2 at M0.
    pub f12_mn: [f64; 2],
    /// Link 2 on link 3 at M.
    pub f23_mn: [f64; 2],
    /// Link 3 on link 4 at F.
    pub f34_mn: [f64; 2],
    /// Link 4 on link 6 at A.
    pub f46_mn: [f64; 2],
    /// Frame on link 6 at A0.
    pub f16_mn: [f64; 2],
    /// Slot on link 4 at B, x only.
    pub f14x_mn: f64,
}

/// The free-body solution: reactions and the unknown that was solved for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FreeBody {
    /// Reactions.
    pub reactions: Reactions,
    /// Hinge stiffness, mN·µm/rad.
    pub k_mn_um_per_rad: f64,
    /// Input force on B along −y, mN.
    pub input_force_mn: f64,
}

type Mat12 = SMatrix<f64, 12, 12>;
type Vec12 = SVector<f64, 12>;

/// Moment of force `f` applied at `p` about `o`, mN·µm.
fn moment(o: Point2<f64>, p: Point2<f64>, f: Vector2<f64>) -> f64 {
    cross(p - o, f)
}

/// Hinge rotations and the free-body system at a pose: coefficient rows for the 11 reactions,
/// the spring-torque column per unit k, and the F_m column; right-hand side from the tip force.
struct System {
    reactions: SMatrix<f64, 12, 11>,
    per_k: Vec12,
    per_fm: Vec12,
    rhs_tip: Vec12,
}

fn free_body_system(pose: &Pose, rot: &[f64; 6], hinges: HingeSet, tip_force_mn: Vector2<f64>) -> System {
    let [m0, m, f, a, a0, b] = *rot;
    let b = b * hinges.b_weight();
    let mut r = SMatrix::<f64, 12, 11>::zeros();
    let mut per_k = Vec12::zeros();
    let mut per_fm = Vec12::zeros();
    let mut rhs = Vec12::zeros();
    // Unknown columns: 0,1 F12; 2,3 F23; 4,5 F34; 6,7 F46; 8,9 F16; 10 F14x.
    let ex = Vector2::x();
    let ey = Vector2::y();
    // Link 2: F12 at M0, −F23 at M.
    r[(0, 0)] = 1.0;
    r[(0, 2)] = -1.0;
    r[(1, 1)] = 1.0;
    r[(1, 3)] = -1.0;
    r[(2, 2)] = -moment(pose.m0, pose.m, ex);
    r[(2, 3)] = -moment(pose.m0, pose.m, ey);
    per_k[2] = m - m0;
    // Link 3: F23 at M, −F34 at F, tip force at N.
    r[(3, 2)] = 1.0;
    r[(3, 4)] = -1.0;
    r[(4, 3)] = 1.0;
    r[(4, 5)] = -1.0;
    r[(5, 4)] = -moment(pose.m, pose.f, ex);
    r[(5, 5)] = -moment(pose.m, pose.f, ey);
    per_k[5] = f - m;
    rhs[3] = -tip_force_mn.x;
    rhs[4] = -tip_force_mn.y;
    rhs[5] = -moment(pose.m, pose.n, tip_force_mn);
    // Link 4: F34 at F, −F46 at A, F14x and −F_m at B.
    r[(6, 4)] = 1.0;
    r[(6, 6)] = -1.0;
    r[(6, 10)] = 1.0;
    r[(7, 5)] = 1.0;
    r[(7, 7)] = -1.0;
    per_fm[7] = -1.0;
    r[(8, 4)] = moment(pose.b, pose.f, ex);
    r[(8, 5)] = moment(pose.b, pose.f, ey);
    r[(8, 6)] = -moment(pose.b, pose.a, ex);
    r[(8, 7)] = -moment(pose.b, pose.a, ey);
    per_k[8] = a - f - b;
    // Link 6: F46 at A, F16 at A0.
    r[(9, 6)] = 1.0;
    r[(9, 8)] = 1.0;
    r[(10, 7)] = 1.0;
    r[(10, 9)] = 1.0;
    r[(11, 6)] = moment(pose.a0, pose.a, ex);
    r[(11, 7)] = moment(pose.a0, pose.a, ey);
    per_k[11] = a0 - a;
    System { reactions: r, per_k, per_fm, rhs_tip: rhs }
}

fn lu_solve(mat: Mat12, rhs: Vec12, du_um: f64, why: &'static str) -> Result<Vec12, StaticsError> {
    let x = mat.lu().solve(&rhs).ok_or(StaticsError::SingularSystem { du_um, why })?;
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(StaticsError::SingularSystem { du_um, why })
    }
}

fn unpack(x: &Vec12) -> Reactions {
    Reactions { f12_mn: [x[0], x[1]], f23_mn: [x[2], x[3]], f34_mn: [x[4], x[5]], f46_mn: [x[6], x[7]], f16_mn: [x[8], x[9]], f14x_mn: x[10] }
}

/// Which of k and F_m the free-body system solves for; the other is given.
#[derive(Clone, Copy)]
enum Unknown {
    /// Solve for k with this input force, mN.
    Stiffness { input_force_mn: f64 },
    /// Solve for F_m with this stiffness, mN·µm/rad.
    InputForce { k_mn_um_per_rad: f64 },
}

/// The 12 × 12 free-body system at Δu with the 12th column for the unknown.
fn solve_free_body(linkage: &Linkage, du_um: f64, tip_force_mn: Vector2<f64>, hinges: HingeSet, unknown: Unknown) -> Result<FreeBody, StaticsError> {
    let pose = linkage.pose(du_um)?;
    let rot = linkage.hinge_rotations(&pose.angles);
    let sys = free_body_system(&pose, &rot, hinges, tip_force_mn);
    let mut mat = Mat12::zeros();
    mat.fixed_view_mut::<12, 11>(0, 0).copy_from(&sys.reactions);
    let (column, rhs, why) = match unknown {
        Unknown::Stiffness { input_force_mn } => (sys.per_k, sys.rhs_tip - sys.per_fm * input_force_mn, "all hinge rotations vanish (neutral pose?)"),
        Unknown::InputForce { k_mn_um_per_rad } => (sys.per_fm, sys.rhs_tip - sys.per_k * k_mn_um_per_rad, "dead-centre pose"),
    };
    mat.set_column(11, &column);
    let x = lu_solve(mat, rhs, du_um, why)?;
    Ok(match unknown {
        Unknown::Stiffness { input_force_mn } => FreeBody { reactions: unpack(&x), k_mn_um_per_rad: x[11], input_force_mn },
        Unknown::InputForce { k_mn_um_per_rad } => FreeBody { reactions: unpack(&x), k_mn_um_per_rad, input_force_mn: x[11] },
    })
}

/// Inverse static analysis (section 2.11): the stiffness k and the reactions for which the PRBM
/// is in equilibrium at Δu under input force F_m (and an optional tip force).
///
/// # Errors
/// Outside the assembling range, or at the neutral pose where every Δθ vanishes and k is
/// undetermined.
pub fn inverse_static_stiffness(linkage: &Linkage, du_um: f64, input_force_mn: f64, tip_force_mn: Vector2<f64>, hinges: HingeSet) -> Result<FreeBody, StaticsError> {
    solve_free_body(linkage, du_um, tip_force_mn, hinges, Unknown::Stiffness { input_force_mn })
}

/// The input force F_m (and reactions) holding the PRBM at Δu for hinge stiffness k, by the
/// free-body system.
///
/// # Errors
/// Outside the assembling range or at a singular pose.
pub fn free_body_input_force(linkage: &Linkage, du_um: f64, k_mn_um_per_rad: f64, tip_force_mn: Vector2<f64>, hinges: HingeSet) -> Result<FreeBody, StaticsError> {
    solve_free_body(linkage, du_um, tip_force_mn, hinges, Unknown::InputForce { k_mn_um_per_rad })
}

/// Elastic-energy gradient dU/du = k Σ Δθ_n dΔθ_n/du, mN (mN·µm per µm).
///
/// # Errors
/// Outside the assembling range or at a dead centre.
pub fn elastic_energy_gradient(linkage: &Linkage, du_um: f64, k_mn_um_per_rad: f64, hinges: HingeSet) -> Result<f64, StaticsError> {
    let pose = linkage.pose(du_um)?;
    let rot = linkage.hinge_rotations(&pose.angles);
    let rates = Linkage::hinge_rates(&linkage.rates(du_um, 1.0)?);
    Ok(k_mn_um_per_rad * rot.iter().zip(rates.iter()).take(hinges.count()).map(|(r, w)| r * w).sum::<f64>())
}

/// Input force by virtual work: F_m (−δu) + F_tip · δN = δU, so
/// F_m = −dU/du + F_tip · dN/du, mN. Independent of the free-body system.
///
/// # Errors
/// Outside the assembling range or at a dead centre.
pub fn virtual_work_input_force(linkage: &Linkage, du_um: f64, k_mn_um_per_rad: f64, tip_force_mn: Vector2<f64>, hinges: HingeSet) -> Result<f64, StaticsError> {
    let du_du = elastic_energy_gradient(linkage, du_um, k_mn_um_per_rad, hinges)?;
    let dn_du = linkage.tip_velocity(du_um, 1.0)?;
    Ok(-du_du + tip_force_mn.dot(&dn_du))
}

/// The quasi-static slider displacement Δu at which the input force F_m (mN, on B along −y)
/// balances the hinge springs k and the tip force, by bracketing and bisection on the
/// virtual-work force; searched within the assembling range. `Ok(None)` when no Δu in the range
/// balances F_m (e.g. a force beyond what the range can hold).
///
/// # Errors
/// When the virtual-work force cannot be evaluated.
pub fn equilibrium_displacement(linkage: &Linkage, input_force_mn: f64, k_mn_um_per_rad: f64, tip_force_mn: Vector2<f64>, hinges: HingeSet) -> Result<Option<f64>, StaticsError> {
    let residual = |du: f64| virtual_work_input_force(linkage, du, k_mn_um_per_rad, tip_force_mn, hinges).map(|f| f - input_force_mn);
    let r0 = residual(0.0)?;
    if r0 == 0.0 {
        return Ok(Some(0.0));
    }
    // F_m grows as the slider is pulled (Δu < 0); search toward the side where the residual changes sign.
    let margin = 1e-6;
    for end in [linkage.range.du_min_um + margin, linkage.range.du_max_um - margin] {
        let steps = 400;
        let mut prev = (0.0, r0);
        for i in 1..=steps {
            let du = end * i as f64 / steps as f64;
            let r = residual(du)?;
            if r.signum() != prev.1.signum() {
                let (mut lo, mut hi) = (prev.0, du);
                let r_lo = prev.1;
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    let rm = residual(mid)?;
                    if rm.signum() == r_lo.signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Ok(Some(0.5 * (lo + hi)));
            }
            prev = (du, r);
        }
    }
    Ok(None)
}
