//! Energy balance and internal consistency of the compliant mechanism's static path: the input work ∫F_m d(−u) (composite Simpson over the static solves) equals the strain energy to 1e-6; the input force (a Lagrange multiplier) equals −dU/du by finite differences; every beam's moment and tension from the free body beyond it equal its joint springs; the stress follows from them; a point load at N is the tip force, and its work is the energy too; U_O − U_R is the work of the beams' forces through the drift, and the seed's hybrid U_E (PRBM reactions × CM drift) is 15 % / 12 % of U_O at −5 / −20 µm, within 7 % of U_O − U_R and 1.5 % of the CM's own forces × drift.

use microlancet::cm::chain::CmModel;
use microlancet::cm::chain::LINK_BODIES;
use microlancet::cm::energy::{beam_loads, evaluate};
use microlancet::cm::report::input_work_nj;
use microlancet::cm::statics::{solve, Loads, PointLoad};
use microlancet::kinematics::Linkage;
use microlancet::sim::LancetConfig;
use nalgebra::Vector2;

use crate::cm_support::{input_work_nj as work_nj, link_rotations_rad};

fn model() -> (Linkage, CmModel) {
    let linkage = Linkage::paper();
    let model = CmModel::new(&linkage, &linkage.design.flexures, &LancetConfig::default()).unwrap();
    (linkage, model)
}

#[test]
fn input_work_equals_strain_energy() {
    // Simpson's rule on the smooth F_m(Δu): its error falls as h⁴, so 32 → 64 intervals must cut
    // it by about 16 and 64 intervals leave far less than 1e-6.
    let (_, m) = model();
    let du = -20.0;
    let (w32, end) = input_work_nj(&m, du, 32).unwrap();
    let (w64, _) = input_work_nj(&m, du, 64).unwrap();
    let u = m.strain_energy_nj(&end.q);
    let (e32, e64) = ((w32 - u).abs() / u, (w64 - u).abs() / u);
    println!("U_O(−20 µm) = {u:.9} nJ; ∫F du: 32 intervals {e32:.2e}, 64 intervals {e64:.2e}");
    assert!(e64 < 1e-6, "{e64}");
    assert!(e32 / e64 > 8.0, "Simpson's h⁴: {e32} → {e64}");
}

#[test]
fn input_force_is_minus_the_energy_gradient() {
    let (_, m) = model();
    let h = 1e-3;
    for du in [-2.0, -12.0] {
        let sol = solve(&m, Loads::displacement(du), None).unwrap();
        let up = m.strain_energy_nj(&solve(&m, Loads::displacement(du + h), Some(&sol)).unwrap().q);
        let dn = m.strain_energy_nj(&solve(&m, Loads::displacement(du - h), Some(&sol)).unwrap().q);
        let fd = -(up - dn) / (2.0 * h);
        assert!((sol.input_force_mn / fd - 1.0).abs() < 1e-6, "Δu {du}: λ {} vs −dU/du {fd}", sol.input_force_mn);
    }
}

#[test]
fn beam_free_bodies_match_the_joint_springs() {
    let (linkage, m) = model();
    for loads in [Loads::displacement(-15.0), Loads::force(2.0).with_tip_force(Vector2::new(-0.3, 0.5))] {
        let sol = solve(&m, loads, None).unwrap();
        let pose = m.forward(&sol.q);
        let beams = beam_loads(&m, &sol, &pose);
        for (h, load) in beams.iter().enumerate() {
            for &j in &m.hinge_joints[h] {
                let jt = &m.joints[j];
                let theta = sol.q[CmModel::rotation_dof(j)];
                let e = sol.q[CmModel::axial_dof(j)];
                // The spring's torque on the child is −k θ: the moment the first side passes on.
                let moment = load.moment_at(pose.centres[j]);
                assert!((moment + jt.k_bend_mn_um_per_rad * theta).abs() < 1e-7 * (1.0 + moment.abs()), "hinge {h} joint {j}: {moment} vs {}", -jt.k_bend_mn_um_per_rad * theta);
                let tension = load.tension_mn(pose.axes[j]);
                assert!((tension - jt.k_axial_mn_per_um * e).abs() < 1e-7 * (1.0 + tension.abs()), "hinge {h} joint {j}: {tension} vs {}", jt.k_axial_mn_per_um * e);
            }
        }
        // The peak stress is at least the stress at each joint computed from its springs alone (to
        // 1e-3: at a joint the chain kinks by θ_k, and the spring's axial direction is the parent's
        // tangent while the stress samples the child's, which mixes θ_k of the shear into N).
        let p = evaluate(&linkage, &m, &sol).unwrap();
        for h in 0..6 {
            let f = &m.beams[h].flexure;
            for &j in &m.hinge_joints[h] {
                let jt = &m.joints[j];
                let sigma = (jt.k_bend_mn_um_per_rad * sol.q[CmModel::rotation_dof(j)]).abs() * 0.5 * f.width_um / f.second_moment_um4()
                    + (jt.k_axial_mn_per_um * sol.q[CmModel::axial_dof(j)]).abs() / f.area_um2();
                assert!(p.stress_mpa[h] >= 1e3 * sigma * (1.0 - 1e-3), "hinge {h}: {} < {}", p.stress_mpa[h], 1e3 * sigma);
            }
        }
        // The energy the links' rotations miss, U_O − U_R with U_R from the rotations alone, is
        // the work of the beams' own forces through the axis drift, ½ Σ F·δ, to the drift's own
        // nonlinearity (the README's 7 %).
        let en = p.energies;
        let theta = link_rotations_rad(&pose);
        let u_r: f64 = (0..6).map(|h| 0.5 * m.beams[h].flexure.eq1_stiffness_mn_um_per_rad() * theta[h] * theta[h]).sum();
        let missed = en.u_o_nj - u_r;
        println!(
            "U_O {:.5} nJ, U_O − U_R {missed:.5} nJ ({:.2} %), ½ΣF·δ (CM forces) {:.5} nJ ({:+.2} %)",
            en.u_o_nj,
            100.0 * missed / en.u_o_nj,
            en.u_e_cm_forces_nj,
            100.0 * (en.u_e_cm_forces_nj / missed - 1.0)
        );
        assert!((u_r / en.u_r_nj - 1.0).abs() < 1e-9, "U_R {u_r} vs {}", en.u_r_nj);
        // Measured −6.28 % held at −15 µm, +0.41 % under 2 mN with a tip load (where U_R is 6 % of
        // U_O: the tip load bends the beams more than it turns the links).
        assert!((en.u_e_cm_forces_nj / missed - 1.0).abs() < 0.075 && missed > 0.0, "{en:?}");
    }
}

#[test]
fn a_point_load_at_the_tip_is_the_tip_force_and_does_its_work() {
    let (_, m) = model();
    let f = Vector2::new(0.2, -0.4);
    let by_tip = solve(&m, Loads::displacement(-6.0).with_tip_force(f), None).unwrap();
    let by_point = solve(&m, Loads::displacement(-6.0).with_point_load(PointLoad { body: LINK_BODIES[1], point0_um: m.pose0.n, force_mn: f }), None).unwrap();
    assert!((&by_tip.q - &by_point.q).amax() < 1e-12 && (by_tip.input_force_mn - by_point.input_force_mn).abs() < 1e-12);
    // A point given on the deformed pose maps back to where it sat at neutral.
    let pose = m.forward(&by_tip.q);
    let n_now = pose.carried(&m, LINK_BODIES[1], m.pose0.n);
    assert!((m.point_at_neutral(&pose, LINK_BODIES[1], n_now) - m.pose0.n).norm() < 1e-12);
    // Slider held at 0, a tip load alone: its work ∫F·dN is U_O.
    let steps = 128;
    let mut work = 0.0;
    let mut prev_tip = m.pose0.n;
    let mut prev_sol = None;
    let mut last = None;
    for i in 1..=steps {
        // The midpoint load times each displacement increment: exact for a linear response, O(h²)
        // in the geometric nonlinearity (1.3e-6 with 32 steps, so 128 leave < 1e-7).
        let t = i as f64 / steps as f64;
        let sol = solve(&m, Loads::displacement(0.0).with_tip_force(f * t), prev_sol.as_ref()).unwrap();
        let tip = m.forward(&sol.q).carried(&m, LINK_BODIES[1], m.pose0.n);
        work += (f * (t - 0.5 / steps as f64)).dot(&(tip - prev_tip));
        prev_tip = tip;
        last = Some(sol.clone());
        prev_sol = Some(sol);
    }
    let u = m.strain_energy_nj(&last.unwrap().q);
    assert!((work / u - 1.0).abs() < 1e-6, "work {work} nJ vs U_O {u} nJ");
}

/// `value` within half a unit of the last digit the README prints (`printed` with `decimals`).
fn as_printed(value: f64, printed: f64, decimals: i32) -> bool {
    (value - printed).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12
}

#[test]
fn the_drift_energy_share_and_the_seeds_hybrid_u_e() {
    let (linkage, m) = model();
    for (du, printed_share) in [(-5.0, 0.15), (-20.0, 0.12)] {
        let sol = solve(&m, Loads::displacement(du), None).unwrap();
        let e = evaluate(&linkage, &m, &sol).unwrap().energies;
        // U_O by energy balance; U_R (eq. 4) from the links' rotations and each beam's eq. (1) k.
        let u_o = work_nj(&m, du, 32);
        let theta = link_rotations_rad(&m.forward(&sol.q));
        let u_r: f64 = (0..6).map(|h| 0.5 * m.beams[h].flexure.eq1_stiffness_mn_um_per_rad() * theta[h] * theta[h]).sum();
        let (share, vs_drift, vs_own) = (e.u_e_nj / u_o, e.u_e_nj / (u_o - u_r) - 1.0, e.u_e_nj / e.u_e_cm_forces_nj - 1.0);
        println!(
            "Δu {du}: U_O {u_o:.5} nJ (½qᵀKq {:.5}), U_R {u_r:.5}, U_E {:.5} = {:.2} % of U_O; vs U_O − U_R {:+.2} %, vs the CM's own forces {:+.2} %",
            e.u_o_nj,
            e.u_e_nj,
            100.0 * share,
            100.0 * vs_drift,
            100.0 * vs_own
        );
        assert!((u_o / e.u_o_nj - 1.0).abs() < 1e-6, "work {u_o} vs strain energy {}", e.u_o_nj);
        // README: 15 % at −5 µm, 12 % at −20 µm; the hybrid agrees with U_O − U_R to 7 % and with
        // the CM's own forces × drift to 1 %.
        assert!(as_printed(share, printed_share, 2), "U_E/U_O at {du}: {share}");
        assert!(vs_drift.abs() <= 0.075 && vs_own.abs() <= 0.015, "Δu {du}: {vs_drift} {vs_own}");
    }
}
