//! Asking the analytic solver whether a measured Rapier state is a quasi-static equilibrium.

use nalgebra::Vector2;
use serde::Serialize;

use crate::kinematics::Linkage;
use crate::sim::error::SimError;
use crate::sim::state::LancetState;
use crate::statics::{virtual_work_input_force, HingeSet};

/// How far a measured state is from the analytic equilibrium at the same Δu.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EquilibriumReport {
    /// Measured Δu, µm.
    pub du_um: f64,
    /// Actuator force measured in Rapier, mN.
    pub force_sim_mn: f64,
    /// Virtual-work input force at the Δu the force was computed for (`force_du_um`), mN.
    pub force_analytic_mn: f64,
    /// |sim − analytic| / max(|analytic|, 1 µN), dimensionless.
    pub force_error_rel: f64,
    /// |N_sim − N(Δu)|, µm.
    pub tip_error_um: f64,
    /// Largest |Δθ_sim − Δθ(Δu)| over the six hinges, rad.
    pub hinge_error_rad: f64,
    /// The state's loop-closure residual, µm.
    pub loop_residual_um: f64,
}

/// Compares a measured state with the closed form and the virtual-work force at its measured Δu
/// (eqs. 14-21, 33; statics by virtual work with all six hinges springy, as in Rapier). The
/// force is compared at `state.force_du_um`, the pose Rapier computed it from.
///
/// `tip_force_mn` is the external force acting on the tip N (seed frame), mN. The relative
/// force error is taken against max(|F_analytic|, 1 µN) so that it stays finite at Δu = 0.
///
/// # Errors
/// [`SimError::Kinematics`] / [`SimError::Statics`] when the measured Δu is outside the
/// assembling range or at a dead centre.
pub fn equilibrium_check(linkage: &Linkage, state: &LancetState, tip_force_mn: Vector2<f64>) -> Result<EquilibriumReport, SimError> {
    let pose = linkage.pose(state.du_um)?;
    let rot = linkage.hinge_rotations(&pose.angles);
    let force_analytic_mn = virtual_work_input_force(linkage, state.force_du_um, state.k_mn_um_per_rad, tip_force_mn, HingeSet::Six)?;
    let hinge_error_rad = rot.iter().zip(state.hinge_rotations_rad.iter()).map(|(a, s)| (a - s).abs()).fold(0.0, f64::max);
    Ok(EquilibriumReport {
        du_um: state.du_um,
        force_sim_mn: state.actuator_force_mn,
        force_analytic_mn,
        force_error_rel: (state.actuator_force_mn - force_analytic_mn).abs() / force_analytic_mn.abs().max(1e-3),
        tip_error_um: (state.points.n - pose.n).norm(),
        hinge_error_rad,
        loop_residual_um: state.loop_residual_um,
    })
}
