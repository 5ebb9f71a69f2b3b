//! What a static CM solution means in the seed's terms: axis drift, the forces and moments each
//! beam carries, its stress, and the energies U_R, U_E, U_O of eqs. (3)-(6) with the seed's
//! stiffness procedure k_FEA (section 3, Figure 20).
//!
//! * U_O (= U_FEA, section 2.5): the strain energy of the whole chain model, ½ qᵀ K q.
//! * U_R (eq. 4): ½ Σ k_n Δθ_n² with Δθ_n the relative rotations of the rigid links and k_n the
//!   eq. (1) stiffness E I/L of hinge n.
//! * U_E (eq. 5): ½ Σ F_ij · δ_ij, the seed's hybrid: δ_ij the CM's axis drift, F_ij the PRBM's
//!   inverse-static reactions (section 2.11, six hinges) at the same Δu and input force. With δ
//!   the second link's copy minus the first's, the force that works through it (Clapeyron) is the
//!   one the second link exerts on the first, F₂₁ = −F₁₂: U_E = ½ Σ F₂₁·δ, positive for a
//!   spring-like joint (the seed's δ = AB − A'B', before minus after, carries the opposite sign
//!   and its F_ij the other). Beside it the same sum with the CM's own beam forces, and U_O − U_R,
//!   so the three can be compared.
//! * Axis drift δ (issue 10): the pivot as carried by the hinge's second link minus the pivot as
//!   carried by its first, seed frame. It vanishes for an ideal pin and is blind to the rigid
//!   rotation of the hinge. The seed's Figure 3 vector AB − A'B' (A the beam's midsection
//!   centre, B the elastic centre; primes after deformation) instead contains the rotation of
//!   AB: with A' and B' carried by the midsection, AB − A'B' = (I − R(θ_A)) AB + (drift of B
//!   relative to the midsection), whose first term, of size 2|AB| sin(θ_A/2) (|AB| = R(1 − sinc φ/2)
//!   = 5.82 µm for the default arc), is there even for an ideal pivot; δ here is that vector
//!   without it.
//! * Stress: σ(s) = K_t (|N(s)|/(t w) + 6|M(s)|/(t w²)) along the deformed axis, with the beam's
//!   resultant force and bending moment from the free body of everything beyond it (exact for
//!   the chain: no load acts between a beam's ends).

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use crate::cm::chain::{ChainPose, CmModel, LINK_BODIES};
use crate::cm::statics::{external_loads, solve, CmSolution, Loads};
use crate::cm::CmError;
use crate::kinematics::{cross, Linkage};
use crate::statics::{inverse_static_stiffness, HingeSet};
use crate::units;

/// The loads beyond a hinge's beam: the beam carries their resultant.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamLoad {
    /// Resultant force the first link's side exerts on the second's through the beam, mN.
    pub force_mn: Vector2<f64>,
    /// The external loads beyond the beam: (point µm, force mN, torque mN·µm).
    beyond: Vec<(Point2<f64>, Vector2<f64>, f64)>,
}

impl BeamLoad {
    /// Bending moment the first side exerts on the second about the section through `x_um`,
    /// mN·µm: −Σ (r − x) × F − Σ τ over the loads beyond.
    pub fn moment_at(&self, x_um: Point2<f64>) -> f64 {
        -self.beyond.iter().map(|(r, f, t)| cross(r - x_um, *f) + t).sum::<f64>()
    }

    /// Tension in the beam at a section with unit tangent `t` (pointing toward the second link), mN.
    pub fn tension_mn(&self, t: Vector2<f64>) -> f64 {
        -self.force_mn.dot(&t)
    }
}

/// The load each hinge's beam carries, order [M0, M, F, A, A0, B].
pub fn beam_loads(model: &CmModel, sol: &CmSolution, pose: &ChainPose) -> [BeamLoad; 6] {
    let ext = external_loads(model, sol, pose);
    std::array::from_fn(|h| {
        let first_joint = model.hinge_joints[h][0];
        let beyond: Vec<_> = ext.iter().filter(|(b, ..)| model.beyond(first_joint, *b)).map(|&(_, p, f, t)| (p, f, t)).collect();
        let force_mn = -beyond.iter().map(|(_, f, _)| *f).sum::<Vector2<f64>>();
        BeamLoad { force_mn, beyond }
    })
}

/// Peak stress of one beam and where it sits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HingeStress {
    /// Largest K_t (|N|/A + |M| (w/2)/I) along the beam, MPa.
    pub max_mpa: f64,
    /// Arc length of the peak from the first link's end, µm.
    pub at_s_um: f64,
    /// Bending part there (without K_t), MPa.
    pub bending_mpa: f64,
    /// Axial part there (without K_t), MPa.
    pub axial_mpa: f64,
}

/// Stress along hinge `h`'s deformed axis, sampled 16 times per element, at both ends and at
/// every joint.
pub fn hinge_stress(model: &CmModel, pose: &ChainPose, load: &BeamLoad, h: usize) -> HingeStress {
    let beam = &model.beams[h];
    let f = &beam.flexure;
    let l = beam.length_um();
    let samples = 16 * f.segments.max(1);
    let stations = model.hinge_joints[h].iter().map(|&j| model.joints[j].s_um);
    let mut best = HingeStress { max_mpa: 0.0, at_s_um: 0.0, bending_mpa: 0.0, axial_mpa: 0.0 };
    for s in (0..=samples).map(|i| l * i as f64 / samples as f64).chain(stations) {
        let body = model.body_at(h, s);
        let p = pose.carried(model, body, beam.point_um(s));
        let t = pose.bodies[body].rotation * beam.tangent(s);
        let bending = units::mn_per_um2_to_mpa(load.moment_at(p).abs() * 0.5 * f.width_um / f.second_moment_um4());
        let axial = units::mn_per_um2_to_mpa(load.tension_mn(t).abs() / f.area_um2());
        let total = f.stress_concentration * (bending + axial);
        if total > best.max_mpa {
            best = HingeStress { max_mpa: total, at_s_um: s, bending_mpa: bending, axial_mpa: axial };
        }
    }
    best
}

/// The seed's energies at one equilibrium, nJ (= mN·µm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Energies {
    /// U_O = U_FEA: the chain's strain energy.
    #[serde(rename = "U_O_nJ")]
    pub u_o_nj: f64,
    /// U_R (eq. 4) from the links' relative rotations and each beam's eq. (1) k.
    #[serde(rename = "U_R_nJ")]
    pub u_r_nj: f64,
    /// U_E (eq. 5): ½ Σ F₂₁·δ with the PRBM's inverse-static reactions (the seed's hybrid).
    #[serde(rename = "U_E_nJ")]
    pub u_e_nj: f64,
    /// ½ Σ F₂₁·δ with the CM's own beam forces.
    #[serde(rename = "U_E_cm_forces_nJ")]
    pub u_e_cm_forces_nj: f64,
    /// U_O − U_R: what the rigid-link rotations do not account for.
    #[serde(rename = "U_O_minus_U_R_nJ")]
    pub u_o_minus_u_r_nj: f64,
}

/// One equilibrium of the CM, in the seed's quantities.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CmPoint {
    /// Slider displacement, µm.
    pub du_um: f64,
    /// Actuator force on B along −y, mN.
    #[serde(rename = "input_force_mN")]
    pub input_force_mn: f64,
    /// External force on the tip, mN.
    #[serde(rename = "tip_force_mN")]
    pub tip_force_mn: [f64; 2],
    /// Tip N, seed frame, µm.
    pub tip_um: [f64; 2],
    /// N − N(0), µm.
    pub tip_disp_um: [f64; 2],
    /// Links' relative rotations [M0, M, F, A, A0, B], deg.
    pub hinge_rotations_deg: [f64; 6],
    /// Axis drift of each hinge, µm.
    pub axis_drift_um: [[f64; 2]; 6],
    /// Peak stress of each hinge, MPa.
    #[serde(rename = "stress_MPa")]
    pub stress_mpa: [f64; 6],
    /// Where and how each peak stress arises.
    pub stress_detail: [HingeStress; 6],
    /// Force each beam transmits (first link's side on the second's), mN.
    #[serde(rename = "beam_force_mN")]
    pub beam_force_mn: [[f64; 2]; 6],
    /// Energies.
    pub energies: Energies,
}

/// The PRBM's six-hinge inverse-static reactions at Δu for input force F_m and a tip force, as
/// the force each hinge's first link exerts on its second [M0, M, F, A, A0, B], mN; zero at
/// Δu = 0. (The PRBM's statics take a tip force only: further point loads are not in it.)
fn prbm_hinge_forces(linkage: &Linkage, du_um: f64, force_mn: f64, tip_force_mn: Vector2<f64>) -> Result<[Vector2<f64>; 6], CmError> {
    if du_um.abs() < 1e-9 {
        return Ok([Vector2::zeros(); 6]);
    }
    let r = inverse_static_stiffness(linkage, du_um, force_mn, tip_force_mn, HingeSet::Six)?.reactions;
    let v = |a: [f64; 2]| Vector2::new(a[0], a[1]);
    // F16 is the frame on 6 at A0 (hinge A0 runs 6 → frame); at B the slider carries the slot's
    // F14x and the cable's −F_m onto link 4.
    Ok([v(r.f12_mn), v(r.f23_mn), v(r.f34_mn), v(r.f46_mn), -v(r.f16_mn), Vector2::new(-r.f14x_mn, force_mn)])
}

/// The seed's quantities at one static solution.
///
/// # Errors
/// [`CmError::Statics`] if the PRBM's inverse static analysis fails at this Δu.
pub fn evaluate(linkage: &Linkage, model: &CmModel, sol: &CmSolution) -> Result<CmPoint, CmError> {
    let pose = model.forward(&sol.q);
    let tip = pose.carried(model, LINK_BODIES[1], model.pose0.n);
    let disp = tip - model.pose0.n;
    let rotations = model.hinge_rotations(&pose);
    let drift = model.axis_drift_um(&pose);
    let loads = beam_loads(model, sol, &pose);
    let stress: [HingeStress; 6] = std::array::from_fn(|h| hinge_stress(model, &pose, &loads[h], h));
    let u_o = model.strain_energy_nj(&sol.q);
    let u_r = 0.5 * (0..6).map(|h| model.beams[h].flexure.eq1_stiffness_mn_um_per_rad() * rotations[h] * rotations[h]).sum::<f64>();
    let prbm = prbm_hinge_forces(linkage, sol.du_um, sol.input_force_mn, sol.loads.tip_force_mn)?;
    // F₂₁ = −(force of the first link on the second).
    let u_e = -0.5 * (0..6).map(|h| prbm[h].dot(&drift[h])).sum::<f64>();
    let u_e_own = -0.5 * (0..6).map(|h| loads[h].force_mn.dot(&drift[h])).sum::<f64>();
    Ok(CmPoint {
        du_um: sol.du_um,
        input_force_mn: sol.input_force_mn,
        tip_force_mn: [sol.loads.tip_force_mn.x, sol.loads.tip_force_mn.y],
        tip_um: [tip.x, tip.y],
        tip_disp_um: [disp.x, disp.y],
        hinge_rotations_deg: rotations.map(f64::to_degrees),
        axis_drift_um: drift.map(|d| [d.x, d.y]),
        stress_mpa: stress.map(|s| s.max_mpa),
        stress_detail: stress,
        beam_force_mn: std::array::from_fn(|h| [loads[h].force_mn.x, loads[h].force_mn.y]),
        // `+ 0.0` turns the −0.0 of an unloaded state into 0.0.
        energies: Energies { u_o_nj: u_o, u_r_nj: u_r, u_e_nj: u_e + 0.0, u_e_cm_forces_nj: u_e_own + 0.0, u_o_minus_u_r_nj: u_o - u_r },
    })
}

/// The secant mechanical advantage |Δu| / |ΔN| of a solution (the seed's Table 3 ρ = u/u_OUT).
pub fn secant_rho(point: &CmPoint) -> Option<f64> {
    let d = Vector2::new(point.tip_disp_um[0], point.tip_disp_um[1]).norm();
    (d > 0.0).then(|| point.du_um.abs() / d)
}

/// The limit of |Δu|/|ΔN| as Δu → 0 (the CM's ρ at u0), from the linear response at Δu = −1e-4 µm.
///
/// # Errors
/// As [`solve`].
pub fn rho_at_neutral(linkage: &Linkage, model: &CmModel) -> Result<f64, CmError> {
    let sol = solve(model, Loads::displacement(-1e-4), None)?;
    let p = evaluate(linkage, model, &sol)?;
    secant_rho(&p).ok_or(CmError::NoConvergence { what: "the tip does not move".into() })
}

/// One sample of the seed's k_FEA procedure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KFeaSample {
    /// Input force, mN.
    #[serde(rename = "force_mN")]
    pub force_mn: f64,
    /// Slider displacement reached, µm.
    pub du_um: f64,
    /// U_FEA = U_O, nJ.
    #[serde(rename = "U_O_nJ")]
    pub u_o_nj: f64,
    /// Σ Δθ² over the six hinges, rad².
    pub sum_rotation_sq_rad2: f64,
    /// 2 U_O / Σ Δθ² (eq. 6), N·m/rad.
    #[serde(rename = "k_Nm_per_rad")]
    pub k_nm_per_rad: f64,
}

/// The seed's 20 input forces of section 3: 0.1 to 5.4 mN, equally spaced, mN.
pub fn seed_kfea_forces_mn() -> Vec<f64> {
    (0..20).map(|i| 0.1 + (5.4 - 0.1) * i as f64 / 19.0).collect()
}

/// k_FEA by the seed's procedure (section 3, Figure 20): at each input force the strain energy
/// over Σ Δθ² of the six hinges (eq. 6); returns the mean (N·m/rad) and the samples.
///
/// # Errors
/// As [`solve`].
pub fn k_fea(model: &CmModel, forces_mn: &[f64]) -> Result<(f64, Vec<KFeaSample>), CmError> {
    let mut prev: Option<CmSolution> = None;
    let mut out = Vec::with_capacity(forces_mn.len());
    for &f in forces_mn {
        let sol = solve(model, Loads::force(f), prev.as_ref())?;
        let pose = model.forward(&sol.q);
        let sum_sq: f64 = model.hinge_rotations(&pose).iter().map(|t| t * t).sum();
        let u = model.strain_energy_nj(&sol.q);
        out.push(KFeaSample { force_mn: f, du_um: sol.du_um, u_o_nj: u, sum_rotation_sq_rad2: sum_sq, k_nm_per_rad: units::mn_um_to_nm_per_rad(2.0 * u / sum_sq) });
        prev = Some(sol);
    }
    let mean = out.iter().map(|s| s.k_nm_per_rad).sum::<f64>() / out.len().max(1) as f64;
    Ok((mean, out))
}
