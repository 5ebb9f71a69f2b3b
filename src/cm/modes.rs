//! Natural frequencies of the compliant mechanism and of the PRBM, linearised about the unloaded
//! neutral pose, input free (the cable applies a force, not a displacement), as the PRBM's
//! [`crate::sim::dynamics::linear_natural_frequency_hz`].
//!
//! CM: the chain coordinates q with the mass matrix M = Σ_b (m_b J_bᵀ J_b + I_b j_bᵀ j_b) (J_b the
//! Jacobian of body b's centre of mass, j_b of its angle; links and segments) and the stiffness K
//! (the joint springs; no preload at neutral, so the closures add no geometric stiffness),
//! restricted to the null space Z of the closures' Jacobian (weld x, y, angle; slider x, angle):
//! Zᵀ K Z x = ω² Zᵀ M Z x, solved by Cholesky of Zᵀ M Z and a symmetric eigen-decomposition.
//! The PRBM is a one-degree-of-freedom mechanism: it has a single mode.

use nalgebra::{DMatrix, DVector, SymmetricEigen, Vector2};

use crate::cm::chain::{CmModel, A0_END, FRAME, LINK_BODIES};
use crate::cm::CmError;
use crate::kinematics::Linkage;
use crate::sim::config::LancetConfig;
use crate::sim::dynamics::linear_natural_frequency_hz;
use crate::sim::error::SimError;
use crate::units;

/// Generalised mass matrix of the chain model at coordinates q, ng (ng·µm² for rotations).
pub fn mass_matrix(model: &CmModel, q: &DVector<f64>) -> DMatrix<f64> {
    let d = model.ndofs();
    let pose = model.forward(q);
    let mut m = DMatrix::zeros(d, d);
    for (b, body) in model.bodies.iter().enumerate() {
        if b == FRAME {
            continue;
        }
        let com = pose.carried(model, b, body.mass.com_um);
        let jp = model.point_jacobian(&pose, b, com);
        for &(i, vi) in &jp {
            for &(j, vj) in &jp {
                m[(i, j)] += body.mass.mass_ng * vi.dot(&vj);
            }
        }
        let rot: Vec<usize> = model.ancestors[b].iter().map(|&j| CmModel::rotation_dof(j)).collect();
        for &i in &rot {
            for &j in &rot {
                m[(i, j)] += body.mass.inertia_ng_um2;
            }
        }
    }
    m
}

/// Jacobian of the closures with the input free (weld x, y, angle; slider x, angle) at q.
fn closure_jacobian(model: &CmModel, q: &DVector<f64>) -> DMatrix<f64> {
    let pose = model.forward(q);
    let d = model.ndofs();
    let mut j = DMatrix::zeros(5, d);
    let slider = LINK_BODIES[4];
    let rows = [
        (A0_END, model.weld_point_um, Some(Vector2::x())),
        (A0_END, model.weld_point_um, Some(Vector2::y())),
        (A0_END, model.weld_point_um, None),
        (slider, model.pose0.b, Some(Vector2::x())),
        (slider, model.pose0.b, None),
    ];
    for (r, (body, point0, dir)) in rows.into_iter().enumerate() {
        match dir {
            Some(u) => {
                let p = pose.carried(model, body, point0);
                for (i, v) in model.point_jacobian(&pose, body, p) {
                    j[(r, i)] += u.dot(&v);
                }
            }
            None => {
                for &jt in &model.ancestors[body] {
                    j[(r, CmModel::rotation_dof(jt))] += 1.0;
                }
            }
        }
    }
    j
}

/// An orthonormal basis of the null space of `j` (rows independent), as columns.
fn null_space(j: &DMatrix<f64>) -> DMatrix<f64> {
    let d = j.ncols();
    // The projector onto the null space has eigenvalue 1 there and 0 on the row space.
    let jjt = j * j.transpose();
    let inv = jjt.try_inverse().unwrap_or_else(|| DMatrix::zeros(j.nrows(), j.nrows()));
    let p = DMatrix::identity(d, d) - j.transpose() * inv * j;
    let eig = SymmetricEigen::new(p);
    let cols: Vec<DVector<f64>> = (0..d).filter(|&i| eig.eigenvalues[i] > 0.5).map(|i| eig.eigenvectors.column(i).into_owned()).collect();
    DMatrix::from_columns(&cols)
}

/// The lowest `count` natural frequencies of the CM about neutral, input free, Hz, ascending.
///
/// # Errors
/// [`CmError::NoConvergence`] if the reduced mass matrix is not positive definite.
pub fn cm_modes_hz(model: &CmModel, count: usize) -> Result<Vec<f64>, CmError> {
    let q = DVector::zeros(model.ndofs());
    let z = null_space(&closure_jacobian(model, &q));
    let k = DMatrix::from_diagonal(&model.stiffness_diagonal());
    let kr = z.transpose() * k * &z;
    let mr = z.transpose() * mass_matrix(model, &q) * &z;
    let chol = mr.cholesky().ok_or(CmError::NoConvergence { what: "the reduced mass matrix is not positive definite".into() })?;
    let l_inv = chol.l().try_inverse().ok_or(CmError::NoConvergence { what: "singular mass factor".into() })?;
    let a = &l_inv * kr * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut eig: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
    eig.sort_by(f64::total_cmp);
    // K in mN/µm over M in ng: ω² = 1e3 K/M per µs².
    Ok(eig.into_iter().take(count).map(|l| (units::mn_to_un(l.max(0.0))).sqrt() * 1e6 / std::f64::consts::TAU).collect())
}

/// The PRBM's natural frequencies about neutral, input free, Hz: its single mode.
///
/// # Errors
/// As [`linear_natural_frequency_hz`].
pub fn prbm_modes_hz(linkage: &Linkage, config: &LancetConfig) -> Result<Vec<f64>, SimError> {
    Ok(vec![linear_natural_frequency_hz(linkage, config)?.2])
}
