//! Elastic energies of the PRBM (seed sections 2.5, 2.6, 2.12, 3) and the hinge bending-stress
//! estimate (section 2.14). Units: mN·µm = nJ for energy, MPa for stress.

use nalgebra::Vector2;

use crate::design::Hinges;
use crate::error::StaticsError;
use crate::kinematics::Linkage;
use crate::statics::{virtual_work_input_force, HingeSet};
use crate::units;

/// U_R = U_PRBM = (k/2) Σ Δθ_n² over the chosen hinges (eq. 4), mN·µm.
pub fn prbm_energy(rotations: &[f64; 6], k_mn_um_per_rad: f64, hinges: HingeSet) -> f64 {
    0.5 * k_mn_um_per_rad * rotations.iter().take(hinges.count()).map(|t| t * t).sum::<f64>()
}

/// U_R at slider displacement Δu, mN·µm.
///
/// # Errors
/// Outside the assembling range.
pub fn prbm_energy_at(linkage: &Linkage, du_um: f64, k_mn_um_per_rad: f64, hinges: HingeSet) -> Result<f64, StaticsError> {
    let pose = linkage.pose(du_um)?;
    Ok(prbm_energy(&linkage.hinge_rotations(&pose.angles), k_mn_um_per_rad, hinges))
}

/// Input work ∫ F_m d(−u) from 0 to Δu along the quasi-static path, by composite Simpson's rule
/// with `intervals` (made even) intervals, mN·µm. Equals U_R when there is no tip force.
///
/// # Errors
/// Outside the assembling range.
pub fn input_work(linkage: &Linkage, du_um: f64, k_mn_um_per_rad: f64, tip_force_mn: Vector2<f64>, hinges: HingeSet, intervals: usize) -> Result<f64, StaticsError> {
    let n = intervals.max(2).div_ceil(2) * 2;
    let h = du_um / n as f64;
    let mut sum = 0.0;
    for i in 0..=n {
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * virtual_work_input_force(linkage, h * i as f64, k_mn_um_per_rad, tip_force_mn, hinges)?;
    }
    Ok(-sum * h / 3.0)
}

/// The seed's external-work figure W_E = ½ F_m |Δu| (Figure 13; Clapeyron), mN·µm.
pub fn clapeyron_work(input_force_mn: f64, du_um: f64) -> f64 {
    0.5 * input_force_mn * du_um.abs()
}

/// Complementary energy of the axis drift U_E = ½ Σ (F_x δ_x + F_y δ_y) over the joints (eq. 5),
/// mN·µm, from the joint reactions (mN) and drift vectors (µm), paired by index.
pub fn drift_energy(reactions_mn: &[Vector2<f64>], drifts_um: &[Vector2<f64>]) -> f64 {
    0.5 * reactions_mn.iter().zip(drifts_um).map(|(f, d)| f.dot(d)).sum::<f64>()
}

/// k_FEA = 2 U_FEA / Σ Δθ_n² (eq. 6), mN·µm/rad, from an energy (mN·µm) and hinge rotations
/// (rad); `None` when every rotation is zero.
pub fn stiffness_from_energy(energy_mn_um: f64, rotations: &[f64]) -> Option<f64> {
    let s: f64 = rotations.iter().map(|t| t * t).sum();
    (s > 0.0).then(|| 2.0 * energy_mn_um / s)
}

/// Mechanical advantage with the elastic energy, ρ = ρ_k − U_O / (f_IN δ_OUT) (eq. 30, as printed),
/// with f_IN in mN, δ_OUT in µm and U_O in mN·µm; `None` when f_IN δ_OUT vanishes.
pub fn rho_with_energy(rho_k: f64, energy_mn_um: f64, input_force_mn: f64, output_disp_um: f64) -> Option<f64> {
    let denom = input_force_mn * output_disp_um.abs();
    (denom.abs() > 0.0).then(|| rho_k - energy_mn_um / denom)
}

/// Peak bending stress in a hinge of the beam model, σ = M (w/2) / I = 6 k |Δθ| / (t w²), MPa.
pub fn hinge_bending_stress_mpa(hinges: &Hinges, rotation_rad: f64) -> f64 {
    let moment = hinges.k_mn_um_per_rad * rotation_rad.abs();
    units::mn_per_um2_to_mpa(6.0 * moment / (hinges.thickness_um * hinges.width_um * hinges.width_um))
}

/// The ultimate tensile strength range of Si (100) quoted in section 2.14, MPa.
pub const SILICON_STRENGTH_RANGE_MPA: (f64, f64) = (1000.0, 4000.0);
