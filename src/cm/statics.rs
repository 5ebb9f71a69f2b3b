//! The independent static solve of the compliant mechanism: Newton's method on the
//! stationarity conditions of the strain energy over the chain coordinates, with the loop
//! closures as equality constraints (Lagrange multipliers). No Rapier here.
//!
//! Minimise Π(q) = ½ qᵀ K q + V(q) subject to g(q) = 0, where K is the diagonal of the joint
//! springs, V the potential of the given loads (−F·N for a force on the tip N; F_m y_B for a
//! cable force F_m pulling B along −y), and g the closures: the A0 end piece welded to the frame
//! (x, y, angle), the slider on its prismatic input (x, angle) and, when the input is driven by
//! displacement, y_B = u0 + Δu. Each Newton step solves the KKT system
//! [H Jᵀ; J 0] [Δq; Δλ] = −[∇Π + Jᵀλ; g] with the exact Hessian H = K + ∇²V + Σ λ_c ∇²g_c
//! (second derivatives of planar chains, [`CmModel::add_point_hessian`]).
//!
//! The multiplier of y_B is the actuator force: stationarity along the path gives
//! dU/dy_B = −λ_y, so F_m = λ_y (pulling positive), the virtual-work force of the PRBM's
//! [`crate::statics::virtual_work_input_force`].

use nalgebra::{DMatrix, DVector, Point2, Vector2};
use serde::Serialize;

use crate::cm::chain::{ChainPose, CmModel, A0_END, LINK_BODIES};
use crate::cm::CmError;

/// How the input is driven.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Drive {
    /// The slider held at Δu from u0, µm (pulling is negative).
    Displacement {
        /// Δu, µm.
        du_um: f64,
    },
    /// The cable pulling B along −y with this force, mN.
    Force {
        /// F_m, mN.
        force_mn: f64,
    },
}

/// A force on a body-fixed point of the model (e.g. a contact), dead load in the seed frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointLoad {
    /// Body index in [`CmModel::bodies`] (the links are [`LINK_BODIES`]).
    pub body: usize,
    /// The point where it sits on the body at the neutral pose, seed frame, µm
    /// ([`CmModel::point_at_neutral`] converts a point of a deformed pose).
    pub point0_um: Point2<f64>,
    /// The force on the body, seed frame, mN.
    pub force_mn: Vector2<f64>,
}

/// The loads of one static solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Loads {
    /// The input.
    pub drive: Drive,
    /// External force acting on the tip N (seed frame), mN.
    pub tip_force_mn: Vector2<f64>,
    /// Further forces on body points (contacts), mN.
    pub point_loads: Vec<PointLoad>,
}

impl Loads {
    /// The slider held at Δu, no other load.
    pub fn displacement(du_um: f64) -> Self {
        Loads { drive: Drive::Displacement { du_um }, tip_force_mn: Vector2::zeros(), point_loads: Vec::new() }
    }

    /// A cable force F_m, no other load.
    pub fn force(force_mn: f64) -> Self {
        Loads { drive: Drive::Force { force_mn }, tip_force_mn: Vector2::zeros(), point_loads: Vec::new() }
    }

    /// These loads with a force on the tip N, mN.
    #[must_use]
    pub fn with_tip_force(mut self, force_mn: Vector2<f64>) -> Self {
        self.tip_force_mn = force_mn;
        self
    }

    /// These loads with one more point load.
    #[must_use]
    pub fn with_point_load(mut self, load: PointLoad) -> Self {
        self.point_loads.push(load);
        self
    }
}

/// A static equilibrium of the chain model.
#[derive(Debug, Clone, PartialEq)]
pub struct CmSolution {
    /// Coordinates [e₀, θ₀, e₁, θ₁, …] (µm, rad).
    pub q: DVector<f64>,
    /// Multipliers of the closures [weld x (mN), weld y (mN), weld angle (mN·µm), slider x (mN),
    /// slider angle (mN·µm), slider y (mN, displacement drive only)].
    pub lambda: Vec<f64>,
    /// The loads.
    pub loads: Loads,
    /// Slider displacement from u0, µm.
    pub du_um: f64,
    /// Actuator force on B along −y (pulling positive), mN.
    pub input_force_mn: f64,
    /// Newton iterations of the last solve.
    pub iterations: usize,
}

/// Largest |g| accepted, µm.
const TOL_CLOSURE_UM: f64 = 1e-10;
/// Largest |∇Π + Jᵀλ| accepted, mN or mN·µm.
const TOL_FORCE: f64 = 1e-9;
/// Newton iterations before an increment is halved.
const MAX_ITERATIONS: usize = 40;
/// Largest rotation change in one Newton step, rad.
const MAX_STEP_RAD: f64 = 0.2;

/// One closure: a component of a body-fixed point, or a body's angle, held at a target.
#[derive(Debug, Clone, Copy)]
enum Closure {
    /// `dir · p(q) = target`, p the body-fixed point given at neutral.
    Point { body: usize, point0: Point2<f64>, dir: Vector2<f64>, target: f64 },
    /// Angle of the body from neutral = 0.
    Angle { body: usize },
}

fn closures(model: &CmModel, drive: Drive) -> Vec<Closure> {
    let weld = model.weld_point_um;
    let b0 = model.pose0.b;
    let slider = LINK_BODIES[4];
    let mut c = vec![
        Closure::Point { body: A0_END, point0: weld, dir: Vector2::x(), target: weld.x },
        Closure::Point { body: A0_END, point0: weld, dir: Vector2::y(), target: weld.y },
        Closure::Angle { body: A0_END },
        Closure::Point { body: slider, point0: b0, dir: Vector2::x(), target: b0.x },
        Closure::Angle { body: slider },
    ];
    if let Drive::Displacement { du_um } = drive {
        c.push(Closure::Point { body: slider, point0: b0, dir: Vector2::y(), target: b0.y + du_um });
    }
    c
}

/// Value and sparse gradient of a closure at a pose; adds w ∇²g into `hess` when given.
fn closure_terms(model: &CmModel, pose: &ChainPose, c: &Closure, w: f64, hess: Option<&mut DMatrix<f64>>) -> (f64, Vec<(usize, f64)>) {
    match *c {
        Closure::Point { body, point0, dir, target } => {
            let p = pose.carried(model, body, point0);
            if let Some(h) = hess {
                model.add_point_hessian(pose, body, p, dir * w, h);
            }
            let grad = model.point_jacobian(pose, body, p).into_iter().map(|(i, v)| (i, dir.dot(&v))).collect();
            (dir.dot(&p.coords) - target, grad)
        }
        Closure::Angle { body } => (pose.angle(body), model.ancestors[body].iter().map(|&j| (CmModel::rotation_dof(j), 1.0)).collect()),
    }
}

/// A force applied at a body-fixed point: adds its potential's gradient −F·∂p/∂q and Hessian.
fn add_point_load(model: &CmModel, pose: &ChainPose, body: usize, point0: Point2<f64>, force: Vector2<f64>, grad: &mut DVector<f64>, hess: &mut DMatrix<f64>) {
    if force == Vector2::zeros() {
        return;
    }
    let p = pose.carried(model, body, point0);
    for (i, v) in model.point_jacobian(pose, body, p) {
        grad[i] -= force.dot(&v);
    }
    model.add_point_hessian(pose, body, p, -force, hess);
}

/// The static equilibrium under `loads`, by Newton from `guess` (coordinates), continuing in
/// halved load increments from `from` when a full step does not converge.
///
/// # Errors
/// [`CmError::NoConvergence`] when even small increments fail (e.g. beyond a dead centre).
pub fn solve(model: &CmModel, loads: Loads, from: Option<&CmSolution>) -> Result<CmSolution, CmError> {
    let start = from.cloned().unwrap_or_else(|| rest(model));
    solve_increment(model, &start, &loads, 0)
}

/// The unloaded neutral state.
pub fn rest(model: &CmModel) -> CmSolution {
    CmSolution { q: DVector::zeros(model.ndofs()), lambda: vec![0.0; 6], loads: Loads::displacement(0.0), du_um: 0.0, input_force_mn: 0.0, iterations: 0 }
}

/// The loads a fraction `t` of the way from the start's state to `b` (the start's point loads
/// scaled by 1 − t, `b`'s by t).
fn blend(from: &CmSolution, b: &Loads, t: f64) -> Loads {
    let drive = match b.drive {
        Drive::Displacement { du_um } => Drive::Displacement { du_um: from.du_um + t * (du_um - from.du_um) },
        Drive::Force { force_mn } => Drive::Force { force_mn: from.input_force_mn + t * (force_mn - from.input_force_mn) },
    };
    let scaled = |l: &PointLoad, w: f64| PointLoad { force_mn: l.force_mn * w, ..*l };
    let point_loads = from.loads.point_loads.iter().map(|l| scaled(l, 1.0 - t)).chain(b.point_loads.iter().map(|l| scaled(l, t))).collect();
    Loads { drive, tip_force_mn: from.loads.tip_force_mn + (b.tip_force_mn - from.loads.tip_force_mn) * t, point_loads }
}

fn solve_increment(model: &CmModel, from: &CmSolution, loads: &Loads, depth: usize) -> Result<CmSolution, CmError> {
    match newton(model, &from.q, &from.lambda, loads) {
        Ok(sol) => Ok(sol),
        Err(e) if depth >= 10 => Err(e),
        Err(_) => {
            let mid = solve_increment(model, from, &blend(from, loads, 0.5), depth + 1)?;
            solve_increment(model, &mid, loads, depth + 1)
        }
    }
}

/// The KKT system at coordinates q with multipliers λ: matrix, right-hand side, and the largest
/// closure error (µm) and stationarity residual (mN, mN·µm) it stands for.
struct Kkt {
    matrix: DMatrix<f64>,
    rhs: DVector<f64>,
    worst_closure_um: f64,
    worst_residual: f64,
}

fn assemble(model: &CmModel, q: &DVector<f64>, lambda: &[f64], loads: &Loads, closures: &[Closure], k: &DVector<f64>) -> Kkt {
    let (d, m) = (model.ndofs(), closures.len());
    let pose = model.forward(q);
    let mut grad = k.component_mul(q);
    let mut hess = DMatrix::from_diagonal(k);
    add_point_load(model, &pose, LINK_BODIES[1], model.pose0.n, loads.tip_force_mn, &mut grad, &mut hess);
    for l in &loads.point_loads {
        add_point_load(model, &pose, l.body, l.point0_um, l.force_mn, &mut grad, &mut hess);
    }
    if let Drive::Force { force_mn } = loads.drive {
        add_point_load(model, &pose, LINK_BODIES[4], model.pose0.b, Vector2::new(0.0, -force_mn), &mut grad, &mut hess);
    }
    let mut matrix = DMatrix::zeros(d + m, d + m);
    let mut rhs = DVector::zeros(d + m);
    let mut worst_closure_um: f64 = 0.0;
    for (c, closure) in closures.iter().enumerate() {
        let (g, jac) = closure_terms(model, &pose, closure, lambda[c], Some(&mut hess));
        worst_closure_um = worst_closure_um.max(g.abs());
        rhs[d + c] = -g;
        for (i, v) in jac {
            matrix[(d + c, i)] += v;
            matrix[(i, d + c)] += v;
            grad[i] += lambda[c] * v;
        }
    }
    matrix.view_mut((0, 0), (d, d)).copy_from(&hess);
    let worst_residual = grad.amax();
    rhs.rows_mut(0, d).copy_from(&(-grad));
    Kkt { matrix, rhs, worst_closure_um, worst_residual }
}

/// Newton iterations on the KKT system from coordinates `q0`, each step limited to
/// [`MAX_STEP_RAD`] of joint rotation.
fn newton(model: &CmModel, q0: &DVector<f64>, lambda0: &[f64], loads: &Loads) -> Result<CmSolution, CmError> {
    let cs = closures(model, loads.drive);
    let (d, m) = (model.ndofs(), cs.len());
    let k = model.stiffness_diagonal();
    let mut q = q0.clone();
    let mut lambda: Vec<f64> = (0..m).map(|i| lambda0.get(i).copied().unwrap_or(0.0)).collect();
    for it in 0..MAX_ITERATIONS {
        let kkt = assemble(model, &q, &lambda, loads, &cs, &k);
        if kkt.worst_closure_um < TOL_CLOSURE_UM && kkt.worst_residual < TOL_FORCE {
            return finish(model, q, lambda, loads.clone(), it);
        }
        let step = kkt.matrix.lu().solve(&kkt.rhs).ok_or(CmError::NoConvergence { what: "singular KKT system (a dead centre?)".into() })?;
        if !step.iter().all(|v| v.is_finite()) {
            return Err(CmError::NoConvergence { what: "non-finite Newton step".into() });
        }
        let biggest_turn = (0..d / 2).map(|j| step[CmModel::rotation_dof(j)].abs()).fold(0.0, f64::max);
        let scale = if biggest_turn > MAX_STEP_RAD { MAX_STEP_RAD / biggest_turn } else { 1.0 };
        q += step.rows(0, d) * scale;
        for (c, l) in lambda.iter_mut().enumerate() {
            *l += scale * step[d + c];
        }
    }
    Err(CmError::NoConvergence { what: format!("Newton did not converge in {MAX_ITERATIONS} iterations") })
}

fn finish(model: &CmModel, q: DVector<f64>, mut lambda: Vec<f64>, loads: Loads, iterations: usize) -> Result<CmSolution, CmError> {
    // A held slider sits at its target to the closure tolerance: report the target itself.
    let du_um = match loads.drive {
        Drive::Displacement { du_um } => du_um,
        Drive::Force { .. } => model.forward(&q).carried(model, LINK_BODIES[4], model.pose0.b).y - model.pose0.b.y,
    };
    let input_force_mn = match loads.drive {
        Drive::Displacement { .. } => lambda[5],
        Drive::Force { force_mn } => force_mn,
    };
    lambda.resize(6, 0.0);
    if !(du_um.is_finite() && input_force_mn.is_finite()) {
        return Err(CmError::NoConvergence { what: "non-finite equilibrium".into() });
    }
    Ok(CmSolution { q, lambda, loads, du_um, input_force_mn, iterations })
}

/// The closure reactions of a solution as loads on the bodies: (body, point, force mN,
/// torque mN·µm), plus the applied tip, point and cable forces; the set of external loads on
/// the mechanism's moving bodies.
pub fn external_loads(model: &CmModel, sol: &CmSolution, pose: &ChainPose) -> Vec<(usize, Point2<f64>, Vector2<f64>, f64)> {
    let l = &sol.lambda;
    let slider = LINK_BODIES[4];
    let weld = pose.carried(model, A0_END, model.weld_point_um);
    let b = pose.carried(model, slider, model.pose0.b);
    let n = pose.carried(model, LINK_BODIES[1], model.pose0.n);
    // A multiplier λ on g(q) = 0 is the generalised force −λ ∇g: a force −λ along the held direction.
    let slider_y = match sol.loads.drive {
        Drive::Displacement { .. } => -l[5],
        Drive::Force { force_mn } => -force_mn,
    };
    vec![(A0_END, weld, Vector2::new(-l[0], -l[1]), -l[2]), (slider, b, Vector2::new(-l[3], slider_y), -l[4]), (LINK_BODIES[1], n, sol.loads.tip_force_mn, 0.0)]
}

/// Convenience: the pose of a solution.
pub fn pose_of(model: &CmModel, sol: &CmSolution) -> ChainPose {
    model.forward(&sol.q)
}

/// The tip N of a solution, seed frame, µm.
pub fn tip_um(model: &CmModel, pose: &ChainPose) -> Point2<f64> {
    pose.carried(model, LINK_BODIES[1], model.pose0.n)
}
