//! The compliant mechanism's column of the README's table "The seed's numbers beside ours", derived
//! from static solves: k_FEA = 2U/ΣΔθ² with U the input work and Δθ the links' rotations (and not
//! eq. (1)'s k), Δu at 1.2 mN by bisection on the displacement-driven solve, ρ, u_OUT, the isometric
//! case, the Figure 17 deviation and the hinge stresses at 5.4 mN from the joint
//! springs' moments carried along each beam, in the order B > M > F > M0 > A > A0.

use nalgebra::{Matrix3, Vector2, Vector3};

use microlancet::cm::chain::{CmModel, LINK_BODIES};
use microlancet::cm::energy::evaluate;
use microlancet::cm::statics::{solve, CmSolution, Loads};
use microlancet::design::flexures::HINGE_NAMES;

use crate::cm_support::{du_at_force_um, k_fea_by_work, mean_k_nm_per_rad, paper_model};

/// `value` within half a unit of the last digit the README prints (`printed` with `decimals`).
fn as_printed(value: f64, printed: f64, decimals: i32) -> bool {
    (value - printed).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12
}

/// Tip displacement N − N(0) of a solution, seed frame, µm (the tip carried by link 3).
fn tip_disp_um(model: &CmModel, sol: &CmSolution) -> Vector2<f64> {
    model.forward(&sol.q).carried(model, LINK_BODIES[1], model.pose0.n) - model.pose0.n
}

#[test]
fn k_fea_is_the_seeds_procedure_on_the_strain_energy_and_not_eq1() {
    let (linkage, model) = paper_model();
    let samples = k_fea_by_work(&model);
    let k = mean_k_nm_per_rad(&samples);
    let k_eq1 = linkage.design.flexures.hinges[0].eq1_stiffness_mn_um_per_rad() * 1e-9;
    let (first, last) = (samples[0].k_nm_per_rad, samples[19].k_nm_per_rad);
    let (s0, s19) = (samples[0], samples[19]);
    println!(
        "k_FEA = {k:.4e} N·m/rad ({} mN, Δu {:.3} µm: {first:.4e}; {} mN, Δu {:.3} µm: {last:.4e}); eq. (1) {k_eq1:.4e}; ratio {:.4}",
        s0.force_mn,
        s0.du_um,
        s19.force_mn,
        s19.du_um,
        k / k_eq1
    );
    // The README's 6.64e-7 (6.78 at 0.1 mN → 6.53 at 5.4 mN), to its printed digits: ±0.08 %,
    // inside the 17 % by which the drift's energy lifts k_FEA above eq. (1)'s 5.65e-7.
    assert!(as_printed(k * 1e7, 6.64, 2) && as_printed(first * 1e7, 6.78, 2) && as_printed(last * 1e7, 6.53, 2), "{k:e} {first:e} {last:e}");
    assert!(as_printed(k_eq1 * 1e7, 5.65, 2) && k / k_eq1 - 1.0 > 0.15, "k_FEA {k:e} against eq. (1) {k_eq1:e}");
    // The share falls as the load grows (the drift's energy is a smaller part of a larger U).
    assert!(samples.windows(2).all(|w| w[1].k_nm_per_rad < w[0].k_nm_per_rad));
}

#[test]
fn table3_row1_force_driven_displacement_rho_and_tip() {
    let (_, model) = paper_model();
    let du = du_at_force_um(&model, 1.2);
    let by_force = solve(&model, Loads::force(1.2), None).unwrap();
    // Two routes to one equilibrium: the multiplier of the held slider, and the cable force as a load.
    assert!((by_force.du_um - du).abs() < 1e-8, "{} vs {du}", by_force.du_um);
    let d = tip_disp_um(&model, &by_force);
    let rho = du.abs() / d.norm();
    let tiny = solve(&model, Loads::displacement(-1e-4), None).unwrap();
    let rho0 = 1e-4 / tip_disp_um(&model, &tiny).norm();
    println!("Δu(1.2 mN) = {du:.5} µm; u_OUT = ({:.4}, {:.4}) µm; ρ = {rho:.4}, at u0 {rho0:.4}", d.x, d.y);
    // README: −3.679 µm, u_OUT −10.38 µm (−0.53 along x), ρ 0.354 (0.355 at u0); the PRBM's
    // −3.115 µm and ρ_k 0.296 lie far outside these digits.
    assert!(as_printed(du, -3.679, 3), "{du}");
    assert!(as_printed(d.y, -10.38, 2) && as_printed(d.x, -0.53, 2), "{d}");
    assert!(as_printed(rho, 0.354, 3) && as_printed(rho0, 0.355, 3), "{rho} {rho0}");
}

#[test]
fn table3_row2_the_isometric_tip_moves_by_the_beams_compliance() {
    let (_, model) = paper_model();
    let sol = solve(&model, Loads::force(1.2).with_tip_force(Vector2::new(0.0, 0.41)), None).unwrap();
    let d = tip_disp_um(&model, &sol);
    println!("1.2 mN + 0.41 mN on the tip: Δu = {:.4} µm, u_OUT = {:.4} µm", sol.du_um, d.y);
    // README: u = −0.12, u_OUT = +2.73 µm (the PRBM's tip can only move with its slider: +1.83).
    assert!(as_printed(sol.du_um, -0.12, 2) && as_printed(d.y, 2.73, 2), "{} {}", sol.du_um, d.y);
}

#[test]
fn figure17_path_deviation_at_minus_20um() {
    let (linkage, model) = paper_model();
    let cm = tip_disp_um(&model, &solve(&model, Loads::displacement(-20.0), None).unwrap());
    let prbm = linkage.tip(-20.0).unwrap() - linkage.tip(0.0).unwrap();
    let pose = linkage.pose(-20.0).unwrap();
    let m0n = (pose.n - pose.m0).norm();
    let dev = (cm - prbm).norm();
    println!("CM tip ({:.3}, {:.3}) µm, PRBM ({:.3}, {:.3}) µm: {dev:.3} µm apart, {:.3} % of |M0N| = {m0n:.2} µm", cm.x, cm.y, prbm.x, prbm.y, 100.0 * dev / m0n);
    // README: CM (−6.53, −56.57) µm, 7.5 µm from the PRBM's, 0.81 % (the seed's FEA: 0.8 %).
    assert!(as_printed(cm.x, -6.53, 2) && as_printed(cm.y, -56.57, 2), "{cm}");
    assert!(as_printed(dev, 7.5, 1) && as_printed(100.0 * dev / m0n, 0.81, 2), "{dev}");
}

/// Peak stress along hinge `h`'s deformed beam, MPa, and where it sits (arc length over L): the
/// bending moment is linear in position along a beam that carries no load between its ends, so
/// the joint springs' moments −k θ at its three joints fix it (M(x) = a + x × F, F the force
/// beyond), and the axial force is F along the tangent. Sampled at 2000 stations.
fn peak_stress_mpa(model: &CmModel, sol: &CmSolution, h: usize) -> (f64, f64) {
    let pose = model.forward(&sol.q);
    let joints = &model.hinge_joints[h];
    assert_eq!(joints.len(), 3, "the default three elements per beam");
    let mut a = Matrix3::zeros();
    let mut m = Vector3::zeros();
    for (r, &j) in joints.iter().enumerate() {
        let x = pose.centres[j];
        a.set_row(r, &nalgebra::RowVector3::new(1.0, x.x, -x.y));
        m[r] = -model.joints[j].k_bend_mn_um_per_rad * sol.q[CmModel::rotation_dof(j)];
    }
    let c = a.lu().solve(&m).expect("three joints not on a line");
    let force_beyond = Vector2::new(c[2], c[1]);
    let beam = &model.beams[h];
    let f = &beam.flexure;
    let l = beam.length_um();
    (0..=2000)
        .map(|i| {
            let s = l * f64::from(i) / 2000.0;
            let body = model.body_at(h, s);
            let p = pose.carried(model, body, beam.point_um(s));
            let t = pose.bodies[body].rotation * beam.tangent(s);
            let moment = c[0] + p.x * force_beyond.y - p.y * force_beyond.x;
            // mN/µm² = GPa.
            let sigma =
                1e3 * f.stress_concentration * (6.0 * moment.abs() / (f.thickness_um * f.width_um * f.width_um) + force_beyond.dot(&t).abs() / (f.thickness_um * f.width_um));
            (sigma, s / l)
        })
        .fold((0.0, 0.0), |best, x| if x.0 > best.0 { x } else { best })
}

#[test]
fn hinge_stresses_at_5_4_mn_lead_with_b_then_m_f_m0_a_a0() {
    let (linkage, model) = paper_model();
    let sol = solve(&model, Loads::force(5.4), None).unwrap();
    let peaks: Vec<(f64, f64)> = (0..6).map(|h| peak_stress_mpa(&model, &sol, h)).collect();
    let sigma: Vec<f64> = peaks.iter().map(|p| p.0).collect();
    let sampled = evaluate(&linkage, &model, &sol).unwrap().stress_mpa;
    println!(
        "5.4 mN, Δu = {:.3} µm: peak stresses {:?} MPa at s/L {:?}; the report's {:?} MPa",
        sol.du_um,
        sigma.iter().map(|s| s.round()).collect::<Vec<_>>(),
        peaks.iter().map(|p| (p.1 * 1e3).round() / 1e3).collect::<Vec<_>>(),
        sampled.map(f64::round)
    );
    // The report's stress (from each beam's free body, sampled 16 times per element) agrees, to
    // the 1e-3 by which the joint's axial direction, the parent's tangent, mixes shear into N.
    for h in 0..6 {
        assert!((sampled[h] / sigma[h] - 1.0).abs() < 2e-3, "{}: report {} vs springs {}", HINGE_NAMES[h], sampled[h], sigma[h]);
    }
    // README: B 1.68, M 1.45, F 1.44, M0 1.33, A 1.15, A0 0.45 GPa, at Δu = −19.4 µm.
    let order = ["B", "M", "F", "M0", "A", "A0"];
    let at = |name: &str| sigma[HINGE_NAMES.iter().position(|n| *n == name).unwrap()];
    assert!(order.windows(2).all(|w| at(w[0]) > at(w[1])), "{sigma:?}");
    for (name, gpa) in order.iter().zip([1.68, 1.45, 1.44, 1.33, 1.15, 0.45]) {
        assert!(as_printed(at(name) * 1e-3, gpa, 2), "{name}: {} MPa", at(name));
    }
    assert!(as_printed(sol.du_um, -19.4, 1), "{}", sol.du_um);
}
