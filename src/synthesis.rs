//! Kinematic synthesis (seed section 2.8): adjust chosen free dimensions so that the tip reaches a
//! target mechanical advantage ρ_k at the neutral pose while its velocity stays parallel to the
//! lumen wall (y axis). FN = p is re-synthesised from the P31N ∥ x condition at every iterate.

use serde::Serialize;

use crate::design::Design;
use crate::error::KinematicsError;
use crate::kinematics::Linkage;

/// A dimension the synthesis may change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FreeParameter {
    /// M0M.
    A,
    /// MF.
    B,
    /// AA0.
    G,
    /// A0 = (h_a, 0).
    HA,
    /// M0 = (−h_b, 0).
    HB,
    /// Neutral slider coordinate.
    U0,
}

impl FreeParameter {
    /// Parses `a`, `b`, `g`, `h_a`, `h_b`, `u0`.
    pub fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "a" => Self::A,
            "b" => Self::B,
            "g" => Self::G,
            "h_a" => Self::HA,
            "h_b" => Self::HB,
            "u0" => Self::U0,
            _ => return None,
        })
    }

    fn slot(self, d: &mut Design) -> &mut f64 {
        match self {
            Self::A => &mut d.a_um,
            Self::B => &mut d.b_um,
            Self::G => &mut d.g_um,
            Self::HA => &mut d.h_a_um,
            Self::HB => &mut d.h_b_um,
            Self::U0 => &mut d.u0_um,
        }
    }
}

/// Outcome of [`synthesise_mechanical_advantage`].
#[derive(Debug, Clone, Serialize)]
pub struct Synthesis {
    /// The adjusted design (p synthesised).
    pub linkage: Linkage,
    /// ρ_k reached at u0, dimensionless.
    pub rho_k: f64,
    /// ρ_k − target, dimensionless.
    pub residual_rho: f64,
    /// Angle between v_N and the y axis at u0, rad.
    pub residual_wall_angle_rad: f64,
    /// Gauss-Newton iterations used.
    pub iterations: usize,
}

/// ρ_k at u0 and the wall-angle of v_N (rad) for a design, with p synthesised.
fn objectives(design: &Design) -> Result<(Linkage, f64, f64), KinematicsError> {
    let mut d = design.clone();
    d.p_um = None;
    let linkage = Linkage::new(d)?;
    let rho = linkage.rho_k(0.0)?;
    let v = linkage.tip_velocity(0.0, 1.0)?;
    Ok((linkage, rho, v.x.atan2(v.y.abs())))
}

/// Damped Gauss-Newton on the free parameters to reach `target_rho_k` with v_N ∥ y at u0.
///
/// # Errors
/// When the starting design does not assemble; iterates that do not assemble are rejected by
/// halving the step.
pub fn synthesise_mechanical_advantage(start: &Design, free: &[FreeParameter], target_rho_k: f64, max_iterations: usize) -> Result<Synthesis, KinematicsError> {
    let mut design = start.clone();
    let (mut linkage, mut rho, mut angle) = objectives(&design)?;
    let mut iterations = 0;
    let cost = |r: f64, a: f64| (r - target_rho_k).powi(2) + a * a;
    while iterations < max_iterations && (rho - target_rho_k).abs() > 1e-12 {
        iterations += 1;
        let h = 1e-4;
        let mut jac = nalgebra::DMatrix::<f64>::zeros(2, free.len());
        for (j, p) in free.iter().enumerate() {
            let mut dp = design.clone();
            *p.slot(&mut dp) += h;
            let (_, r2, a2) = objectives(&dp)?;
            jac[(0, j)] = (r2 - rho) / h;
            jac[(1, j)] = (a2 - angle) / h;
        }
        let res = nalgebra::DVector::from_vec(vec![rho - target_rho_k, angle]);
        let step = jac.svd(true, true).solve(&(-res), 1e-12).map_err(|_| KinematicsError::Singular { du_um: 0.0, what: "synthesis Jacobian" })?;
        let mut scale = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let mut trial = design.clone();
            for (j, p) in free.iter().enumerate() {
                *p.slot(&mut trial) += scale * step[j];
            }
            if let Ok((l, r, a)) = objectives(&trial) {
                if cost(r, a) < cost(rho, angle) {
                    design = trial;
                    (linkage, rho, angle) = (l, r, a);
                    accepted = true;
                    break;
                }
            }
            scale *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    Ok(Synthesis { linkage, rho_k: rho, residual_rho: rho - target_rho_k, residual_wall_angle_rad: angle, iterations })
}
