//! The README's closed-form numbers hold when derived a second way: p = 469.28 µm from a wall-parallel tip velocity by finite differences, the
//! assembly limits −204.66 / +23.29 µm as dead points of the M0-M-F dyad, the ISA k from virtual work, the 1.27 GPa hinge stress and the 17.20 µm
//! cable limit from beam bending and free-body statics, eq. (30) from its parts, and the default scene's 10° tip turn and
//! its binding part, link 6 at its pivot A0.

use microlancet::analysis::{analyze, AnalyzeOptions};
use microlancet::kinematics::Linkage;
use microlancet::scene::Scene;
use microlancet::statics::{elastic_energy_gradient, free_body_input_force, HingeSet};
use nalgebra::Vector2;

/// Tip velocity direction per unit slider pull at Δu by central differences of the closed-form tip, µm/µm.
fn tip_velocity_fd(linkage: &Linkage, du_um: f64) -> Vector2<f64> {
    let h = 1e-4;
    (linkage.pose(du_um + h).unwrap().n - linkage.pose(du_um - h).unwrap().n) / (2.0 * h)
}

/// The Δu where the free-body input force (link equilibria, not virtual work) reaches `force_mn`, by bisection on [−100, 0] µm.
fn free_body_du_at(linkage: &Linkage, force_mn: f64) -> f64 {
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let f = |du: f64| free_body_input_force(linkage, du, k, Vector2::zeros(), HingeSet::Six).unwrap().input_force_mn - force_mn;
    let (mut lo, mut hi) = (-100.0, 0.0);
    assert!(f(lo) > 0.0 && f(hi) < 0.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn p_is_469_28_um_and_makes_the_tip_velocity_wall_parallel_at_u0() {
    let linkage = Linkage::paper();
    let pose = linkage.pose(0.0).unwrap();
    let fn_um = (pose.n - pose.f).norm();
    assert!((fn_um - 469.28).abs() < 0.005, "|FN| = {fn_um} µm");
    // P31N ∥ x means v_N ⊥ P31N, i.e. along y: the x part of the finite-difference tip velocity vanishes.
    let v = tip_velocity_fd(&linkage, 0.0);
    assert!(v.x.abs() < 1e-6 * v.y.abs(), "v_N at u0 = {v:?}");
    // The same design with p 1 µm longer turns v_N by a measurable amount (the guard is sharp).
    let pose_p = |dp: f64| {
        let mut d = linkage.design.clone();
        d.p_um = Some(fn_um + dp);
        let l = Linkage::new(d).unwrap();
        let v = tip_velocity_fd(&l, 0.0);
        (v.x / v.y).abs()
    };
    assert!(pose_p(1.0) > 1e-4, "1 µm on p shows: {}", pose_p(1.0));
}

#[test]
fn the_assembly_limits_are_dead_points_of_the_m0_m_f_dyad() {
    let linkage = Linkage::paper();
    let (lo, hi) = (linkage.range.du_min_um, linkage.range.du_max_um);
    println!("assembly range [{lo}, {hi}] µm");
    assert!((lo + 204.66).abs() < 0.005 && (hi - 23.29).abs() < 0.005, "[{lo}, {hi}]");
    let (a, b) = (linkage.design.a_um, linkage.design.b_um);
    for (du, outward) in [(lo, -1.0), (hi, 1.0)] {
        // Just inside, |M0F| is a + b or |a − b| (M0, M, F collinear: the dyad's dead point, eq. 21's radicand at zero).
        let inside = linkage.pose(du - outward * 1e-7).unwrap();
        let m0f = (inside.f - inside.m0).norm();
        let gap = (m0f - (a + b)).abs().min((m0f - (a - b).abs()).abs());
        assert!(gap < 1e-3, "Δu = {du}: |M0F| = {m0f} µm vs a + b = {} or |a − b| = {}", a + b, (a - b).abs());
        assert!(linkage.pose(du + outward * 1e-3).is_err(), "Δu = {du} + {}: must not assemble", outward * 1e-3);
    }
}

#[test]
fn isa_k_from_the_seed_pair_by_virtual_work() {
    // F_m = −dU/du = −k Σ Δθ dΔθ/du (no tip load): k = F_m / (−dU/du at k = 1). mN·µm/rad × 1e-9 = N·m/rad.
    let linkage = Linkage::paper();
    let (force_mn, du_um) = (1.2, -3.71);
    let k = |set| force_mn / -elastic_energy_gradient(&linkage, du_um, 1.0, set).unwrap() * 1e-9;
    let (k5, k6) = (k(HingeSet::Five), k(HingeSet::Six));
    println!("ISA by virtual work: k5 = {k5:.4e}, k6 = {k6:.4e} N·m/rad");
    assert!((k5 - 5.14e-7).abs() < 0.005e-7 && (k6 - 4.80e-7).abs() < 0.005e-7, "k5 {k5:e}, k6 {k6:e}");
    // The report's ISA (the free-body system solved for k) gives the same k.
    let report = analyze(&linkage, &AnalyzeOptions::default()).unwrap();
    for (hinges, want) in [(5, k5), (6, k6)] {
        let row = report.isa.iter().find(|r| r.hinges == hinges && r.force_mn == force_mn && r.du_um == du_um).expect("the seed's pair in the report");
        assert!((row.k_nm_per_rad - want).abs() < 1e-6 * want, "{hinges} hinges: ISA {} vs virtual work {want}", row.k_nm_per_rad);
    }
}

#[test]
fn the_cable_limit_and_the_hinge_stress_at_5_4_mn() {
    let linkage = Linkage::paper();
    let du = free_body_du_at(&linkage, 5.4);
    let pose = linkage.pose(du).unwrap();
    let max_rot = linkage.hinge_rotations(&pose.angles).iter().fold(0.0_f64, |m, r| m.max(r.abs()));
    // Beam bending from E, w and L (not from k): σ = E (w/2) κ with κ = Δθ / L; MPa → GPa.
    let h = &linkage.design.hinges;
    let sigma_gpa = h.youngs_modulus_mpa * 0.5 * h.width_um * max_rot / h.length_um * 1e-3;
    println!("F_m = 5.4 mN at Δu = {du:.4} µm; largest hinge rotation {:.3}°; σ = {sigma_gpa:.4} GPa", max_rot.to_degrees());
    assert!((du + 17.20).abs() < 0.005, "the cable pulls to {du} µm");
    assert!((sigma_gpa - 1.27).abs() < 0.005, "σ = {sigma_gpa} GPa");
    // k of eq. (1) is the same beam: E t w³ / (12 L).
    let k_eq1 = h.youngs_modulus_mpa * 1e-3 * h.thickness_um * h.width_um.powi(3) / (12.0 * h.length_um);
    assert!((k_eq1 - h.k_mn_um_per_rad).abs() < 1e-3 * h.k_mn_um_per_rad, "eq. (1) {k_eq1} vs k {}", h.k_mn_um_per_rad);
}

#[test]
fn eq_30_from_its_parts() {
    let linkage = Linkage::paper();
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let report = analyze(&linkage, &AnalyzeOptions::default()).unwrap();
    let n0 = linkage.pose(0.0).unwrap().n;
    let mut checked = 0;
    for row in report.path.iter().filter(|r| r.du_um < -0.5) {
        let pose = linkage.pose(row.du_um).unwrap();
        // ρ_k = |u̇| / |v_N| by finite differences; U_O = ½ k Σ Δθ² (six hinges); f_IN from the free bodies; δ_OUT = |N − N0|.
        let rho_k = 1.0 / tip_velocity_fd(&linkage, row.du_um).norm();
        let u_o = 0.5 * k * linkage.hinge_rotations(&pose.angles).iter().map(|t| t * t).sum::<f64>();
        let f_in = free_body_input_force(&linkage, row.du_um, k, Vector2::zeros(), HingeSet::Six).unwrap().input_force_mn;
        let rho = rho_k - u_o / (f_in * (pose.n - n0).norm());
        let got = row.rho_energy.expect("ρ of eq. (30) away from neutral");
        assert!((got - rho).abs() < 1e-6, "Δu {}: ρ {got} vs {rho} from the parts", row.du_um);
        checked += 1;
    }
    assert!(checked >= 19, "{checked} rows");
    // ρ_k at u0, the README's 0.296.
    let rho_k0 = 1.0 / tip_velocity_fd(&linkage, 0.0).norm();
    assert!((rho_k0 - 0.296).abs() < 5e-4, "ρ_k(u0) = {rho_k0}");
}

#[test]
fn default_scene_tip_turn_and_binding_part() {
    let scene = Scene::default_scene();
    let linkage = &scene.device.linkage;
    // The wall is along y (no rotation): the angle of v_N from y, by finite differences, over the 15 µm stroke.
    let angle_deg = |du: f64| {
        let v = tip_velocity_fd(linkage, du);
        v.x.abs().atan2(v.y.abs()).to_degrees()
    };
    let turns: Vec<f64> = (0..=150).map(|i| angle_deg(-0.1 * f64::from(i))).collect();
    let largest = turns.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    println!("tip velocity from the wall: {:.4}° at u0, {:.4}° at −15 µm, largest {largest:.4}°", turns[0], turns[150]);
    assert!(turns[0].abs() < 1e-4, "parallel at u0: {}", turns[0]);
    assert!((largest - 10.0).abs() < 0.05, "largest turn {largest}°");
    // Away from the wall: the plaque is on the +x wall, so the pulling tip (velocity −dN/du, along −y) turns toward −x.
    let v15 = -tip_velocity_fd(linkage, -15.0);
    assert!(v15.y < 0.0 && v15.x < 0.0, "pulling velocity at −15 µm {v15:?}");

    // Link 6's pivot A0 is fixed in the frame, which the shaft advances 1 µm per stroke toward the plaque's wall (+x, no rotation): its
    // capsule end (radius 10 µm, half the 20 µm link width) against the nearer of the walls at x = ±950 µm, at the last stroke's feed.
    // README: "188.5 µm from the wall"; the closed form gives 190.5 µm before any feed and 186.5 µm at the fifth stroke's 4 µm (reported).
    let last = scene.stroke.strokes - 1;
    let placement = scene.device.placement.fed(scene.feed.shaft_advance_um(last));
    let a0_x = placement.offset_x_um + linkage.pose(0.0).unwrap().a0.x;
    let gap = (950.0 - a0_x).min(a0_x + 950.0) - 0.5 * 20.0;
    let sweep = microlancet::clearance::analytic_sweep(&scene, linkage, 201).unwrap();
    println!(
        "A0 at x = {a0_x:.3} µm at stroke {last}, gap {gap:.3} µm; sweep: {} {:.3} µm at Δu {} stroke {} feed {} µm",
        sweep.location, sweep.min_margin_um, sweep.du_um, sweep.stroke, sweep.feed_um
    );
    assert_eq!(sweep.location, "link 6 (A-A0)", "the binding part");
    assert!((sweep.device_point_um[0] - (a0_x + 10.0)).abs() < 1e-6, "at the pivot A0: {:?}", sweep.device_point_um);
    assert!((sweep.min_margin_um - gap).abs() < 1e-6, "sweep {} vs the pivot's {gap}", sweep.min_margin_um);
}

#[test]
fn prbm_column_of_the_seed_table_from_free_bodies_and_the_closed_form() {
    let linkage = Linkage::paper();
    let n0 = linkage.pose(0.0).unwrap().n;
    let tip = |du: f64| linkage.pose(du).unwrap().n - n0;
    // Table 3 row 1, force-driven: the free-body force reaches 1.2 mN at Δu = −3.115 µm, where the tip has moved −10.40 µm along y.
    let du = free_body_du_at(&linkage, 1.2);
    let out = tip(du);
    println!("1.2 mN: Δu {du:.5} µm, u_OUT ({:.3}, {:.3}) µm; at −3.71 µm: {:?}; at −20 µm: {:?}", out.x, out.y, tip(-3.71), tip(-20.0));
    assert!((du + 3.115).abs() < 5e-4 && (out.y + 10.40).abs() < 5e-3, "Δu {du}, u_OUT {out:?}");
    // At the FEA's Δu = −3.71 µm: u_OUT = −12.36 µm (−0.36 along x), |Δu|/|ΔN| = 0.300.
    let at = tip(-3.71);
    assert!((at.y + 12.36).abs() < 5e-3 && (at.x + 0.36).abs() < 5e-3, "{at:?}");
    assert!((3.71 / at.norm() - 0.300).abs() < 5e-4, "ρ at −3.71 µm {}", 3.71 / at.norm());
    // Figure 17: |M0N| = 928.1 µm at −20 µm, 0.8 % of it 7.4 µm; the tip at −20 µm is at (−7.75, −64.01) µm from neutral.
    let p20 = linkage.pose(-20.0).unwrap();
    let m0n = (p20.n - p20.m0).norm();
    assert!((m0n - 928.1).abs() < 0.05 && (0.008 * m0n - 7.4).abs() < 0.05, "|M0N| {m0n}");
    let t20 = tip(-20.0);
    assert!((t20.x + 7.75).abs() < 5e-3 && (t20.y + 64.01).abs() < 5e-3, "{t20:?}");
    // Table 1: the printed ζ = 57.9° would make FA = √(c² + d² − 2cd cos ζ) = 247.5 µm; the sides give ζ = 57.83°.
    let d = &linkage.design;
    let fa = (d.c_um.powi(2) + d.d_um.powi(2) - 2.0 * d.c_um * d.d_um * 57.9_f64.to_radians().cos()).sqrt();
    assert!((fa - 247.5).abs() < 0.05 && (d.zeta_rad.to_degrees() - 57.83).abs() < 0.005, "FA {fa}, ζ {}", d.zeta_rad.to_degrees());
}
