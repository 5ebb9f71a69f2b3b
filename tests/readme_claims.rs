//! The README's closed-form numbers hold when derived a second way: p = 469.28 µm from a wall-parallel tip velocity by finite differences, the
//! assembly limits −204.66 / +23.29 µm as dead points of the M0-M-F dyad, the ISA k from virtual work, the 1.27 GPa hinge stress and the 17.20 µm
//! cable limit from beam bending and free-body statics, eq. (30) from its parts, eqs. (27)-(28) printed and corrected against finite
//! differences, the "+/+" assembly mode against the other three, the default scene's 9.96° tip turn and its binding part (link 6 at its
//! pivot A0, 190.5 / 186.5 µm), the fibrous cap's cut budget and its verdict at h = 4 and 2 µm, what a host collider meets (which
//! groups touch the lancet, friction 0.5 `Average`) and what a scene's device colliders carry (0, `Max`), the plausible ranges of the lumen,
//! the stroke rate and the cable force, the 10⁷ steps per stroke, the PRBM's hinge keys refused with `model = "cm"`, the step box of
//! `simulate` (exit 2), the bundled study's 1000 cases, the default arc's |AB| by quadrature, the CM column of the seed table (Δu,
//! u_OUT, ρ at 1.2 mN; the tip at −20 µm) from Rapier's settled CM, and the CM's drift energy by three routes.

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
    // The README's "at most 9.96°".
    assert!((largest - 9.96).abs() < 0.005, "largest turn {largest}°");
    // Away from the wall: the plaque is on the +x wall, so the pulling tip (velocity −dN/du, along −y) turns toward −x.
    let v15 = -tip_velocity_fd(linkage, -15.0);
    assert!(v15.y < 0.0 && v15.x < 0.0, "pulling velocity at −15 µm {v15:?}");

    // Link 6's pivot A0 is fixed in the frame, which the shaft advances 1 µm per stroke toward the plaque's wall (+x, no rotation): its
    // capsule end (radius 10 µm, half the 20 µm link width) against the nearer of the walls at x = ±950 µm, at the last stroke's feed.
    // README: 190.5 µm from the wall before any feed and 186.5 µm at the fifth stroke, after 4 µm of shaft advance.
    let last = scene.stroke.strokes - 1;
    let gap_at = |stroke: u32| {
        let placement = scene.device.placement.fed(scene.feed.shaft_advance_um(stroke));
        let a0_x = placement.offset_x_um + linkage.pose(0.0).unwrap().a0.x;
        (a0_x, (950.0 - a0_x).min(a0_x + 950.0) - 0.5 * 20.0)
    };
    let (a0_x, gap) = gap_at(last);
    assert!((scene.feed.shaft_advance_um(last) - 4.0).abs() < 1e-12, "the fifth stroke's feed");
    assert!((gap_at(0).1 - 190.5).abs() < 0.05 && (gap - 186.5).abs() < 0.05, "A0 gaps {} / {gap} µm", gap_at(0).1);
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

/// Angles α, β, δ at Δu (rad).
fn alpha_beta_delta(linkage: &Linkage, du_um: f64) -> [f64; 3] {
    let a = linkage.pose(du_um).unwrap().angles;
    [a.alpha, a.beta, a.delta]
}

/// The difference of two angles wrapped to (−π, π].
fn wrapped(d: f64) -> f64 {
    (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

#[test]
fn printed_eqs_27_and_28_have_a_sign_typo_and_the_corrected_sign_matches_finite_differences() {
    // Every rate here is a central difference of the closed-form angles (u̇ = 1), not the code's rates: eq. (27) gives β̇, eq. (28) α̇,
    // printed with "+ c δ̇ sin(δ − α + ζ)" and "+ c δ̇ sin(δ − β + ζ)"; with χ = δ + ζ + π the README's corrected terms are
    // "− c δ̇ sin(δ + ζ − α)" and "− c δ̇ sin(δ + ζ − β)".
    let l = Linkage::paper();
    let (a_um, b_um, c_um, z) = (l.design.a_um, l.design.b_um, l.design.c_um, l.design.zeta_rad);
    let h = 1e-5;
    for du in [-20.0, -10.0, -3.71, 5.0] {
        let [al, be, de] = alpha_beta_delta(&l, du);
        let (p, m) = (alpha_beta_delta(&l, du + h), alpha_beta_delta(&l, du - h));
        let fd = |i: usize| wrapped(p[i] - m[i]) / (2.0 * h);
        let (alpha_dot, beta_dot, delta_dot) = (fd(0), fd(1), fd(2));
        let s_ab = (al - be).sin();
        let beta_27 = |sign: f64| (al.sin() + sign * c_um * delta_dot * (de + z - al).sin()) / (b_um * s_ab);
        let alpha_28 = |sign: f64| -(be.sin() + sign * c_um * delta_dot * (de + z - be).sin()) / (a_um * s_ab);
        let off = |got: f64, want: f64| (got - want).abs() / want.abs();
        println!(
            "Δu {du}: α̇ fd {alpha_dot:.6e}, printed (28) off {:.3}, corrected off {:.2e}; β̇ fd {beta_dot:.6e}, printed (27) off {:.3}, corrected off {:.2e}",
            off(alpha_28(1.0), alpha_dot),
            off(alpha_28(-1.0), alpha_dot),
            off(beta_27(1.0), beta_dot),
            off(beta_27(-1.0), beta_dot)
        );
        // Central differences at h = 1e-5 µm are good to about 1e-9 relative here; the typo moves the rates by tens of percent.
        assert!(off(alpha_28(-1.0), alpha_dot) < 1e-6 && off(beta_27(-1.0), beta_dot) < 1e-6, "corrected (27)/(28) at Δu {du}");
        assert!(off(alpha_28(1.0), alpha_dot) > 0.1 && off(beta_27(1.0), beta_dot) > 0.1, "printed (27)/(28) at Δu {du}");
    }
}

#[test]
fn the_plus_plus_mode_is_the_one_above_the_anchors_with_p_positive_and_rho_k_nearest_the_fea() {
    use microlancet::design::{Design, RootSign};
    // The four root combinations of (18) and (21) at u0, each with its own synthesised p (wall-parallel tip) and ρ_k(u0) = 1/|v_N| by
    // finite differences. "Above the anchors": every moving joint (M, F, A) and the tip at y > 0, the anchors M0 and A0 being at y = 0.
    let mut modes = Vec::new();
    for (si, sii) in [(RootSign::Plus, RootSign::Plus), (RootSign::Plus, RootSign::Minus), (RootSign::Minus, RootSign::Plus), (RootSign::Minus, RootSign::Minus)] {
        let mut d = Design::paper();
        d.assembly_loop_i = si;
        d.assembly_loop_ii = sii;
        d.p_um = None;
        let Ok(l) = Linkage::new(d) else {
            println!("{si:?}/{sii:?}: does not assemble");
            continue;
        };
        let pose = l.pose(0.0).unwrap();
        let above = [pose.m, pose.f, pose.a, pose.n].iter().all(|q| q.y > 0.0);
        let rho_k = 1.0 / tip_velocity_fd(&l, 0.0).norm();
        println!("{si:?}/{sii:?}: p = {:.3} µm, joints above the anchors {above}, ρ_k(u0) = {rho_k:.4}", l.p_um);
        modes.push((si, sii, l.p_um > 0.0 && above, rho_k));
    }
    let admissible: Vec<_> = modes.iter().filter(|m| m.2).collect();
    assert_eq!(admissible.len(), 1, "exactly one mode has every link above the anchors and p > 0: {modes:?}");
    assert_eq!((admissible[0].0, admissible[0].1), (RootSign::Plus, RootSign::Plus), "{modes:?}");
    assert!((admissible[0].3 - 0.30).abs() < 0.005, "ρ_k of +/+ {}", admissible[0].3);
    let nearest = modes.iter().min_by(|x, y| (x.3 - 0.34).abs().total_cmp(&(y.3 - 0.34).abs())).unwrap();
    assert_eq!((nearest.0, nearest.1), (RootSign::Plus, RootSign::Plus), "ρ_k nearest the FEA's 0.34: {modes:?}");
}

#[test]
fn what_a_host_collider_meets_groups_and_friction_0_5_average() {
    use microlancet::sim::{self, LancetConfig, LancetWorld, StepSettings, SCENE_INTERACTION};
    use rapier2d_f64::prelude::*;
    let linkage = Linkage::paper();
    let mut world = LancetWorld::new(StepSettings::default()).unwrap();
    let h = sim::insert_lancet(&mut world, &linkage, &LancetConfig::default(), Pose::identity()).unwrap();
    let n = linkage.pose(0.0).unwrap().n;
    // Host balls of radius 1 µm centred on the tip ball (radius 2 µm), friction 0.1 with Rapier's default rule. Rapier has two
    // "default" groups: `InteractionGroups::default()` (membership GROUP_1 only, filter all), which must not touch the lancet (its
    // filter is GROUP_2), and `ColliderBuilder`'s own default, `InteractionGroups::all()`, whose membership includes GROUP_2 and which
    // therefore does touch it, as SCENE_INTERACTION does. Averaged with the lancet's 0.5 a contact's friction is (0.5 + 0.1)/2 = 0.3;
    // had the lancet the host's coefficient or the `Max` rule it would read 0.1 or 0.5.
    let mut host_ball = |groups: Option<InteractionGroups>| {
        let body = world.bodies.insert(RigidBodyBuilder::fixed().translation(Vector::new(n.x, n.y)));
        let mut c = ColliderBuilder::ball(1.0).friction(0.1);
        if let Some(g) = groups {
            c = c.collision_groups(g);
        }
        world.colliders.insert_with_parent(c, body, &mut world.bodies)
    };
    let group_1 = host_ball(Some(InteractionGroups::default()));
    let builder_default = host_ball(None);
    let scene_groups = host_ball(Some(SCENE_INTERACTION));
    sim::step_lancet(&mut world, &h).unwrap();
    let touches = |c| world.narrow_phase.contact_pair(h.tip_collider, c).is_some_and(|p| p.has_any_active_contact());
    assert!(!touches(group_1), "a collider in InteractionGroups::default() (GROUP_1) touched the tip");
    assert!(touches(builder_default), "ColliderBuilder's default groups (all) include GROUP_2: they touch the tip");
    assert!(touches(scene_groups), "a SCENE_INTERACTION collider overlapping the tip must touch it");
    for c in [builder_default, scene_groups] {
        let pair = world.narrow_phase.contact_pair(h.tip_collider, c).unwrap();
        let friction: Vec<f64> = pair.manifolds().iter().filter(|m| !m.points.is_empty()).map(|m| m.data.friction).collect();
        println!("effective friction of the tip against a μ = 0.1 host collider: {friction:?}");
        assert!(!friction.is_empty() && friction.iter().all(|f| (f - 0.3).abs() < 1e-12), "{friction:?}");
    }
    // Every lancet collider: Rapier's default 0.5 and `Average`.
    for c in [h.tip_collider, h.blade_collider].into_iter().chain(h.link_colliders) {
        let c = &world.colliders[c];
        assert!(c.friction() == 0.5 && c.friction_combine_rule() == CoefficientCombineRule::Average, "{} {:?}", c.friction(), c.friction_combine_rule());
    }
}

#[test]
fn the_plausible_ranges_of_the_lumen_the_stroke_rate_and_the_cable_force() {
    // README: "lumen 100–30 000 µm, stroke frequency 0.01 Hz–100 kHz, cable force 0.001–100 mN", checked at load with file, line and key.
    let default = microlancet::scene::DEFAULT_SCENE_TOML;
    let load = |from: &str, to: &str| {
        let text = default.replacen(from, to, 1);
        assert_ne!(text, default, "`{from}` is in the default scene");
        Scene::from_toml_str(&text, std::path::Path::new("ranges.toml")).map(|_| ()).map_err(|e| e.to_string())
    };
    let refused = [
        ("diameter_um = 1900.0", "diameter_um = 99.0", "lumen.diameter_um", "ranges.toml:"),
        ("diameter_um = 1900.0", "diameter_um = 30001.0", "lumen.diameter_um", "ranges.toml:"),
        ("frequency_Hz = 200.0", "frequency_Hz = 0.0099", "stroke.frequency_Hz", "ranges.toml:"),
        ("frequency_Hz = 200.0", "frequency_Hz = 100001.0", "stroke.frequency_Hz", "ranges.toml:"),
        ("force_limit_mN = 5.4", "force_limit_mN = 0.00099", "stroke.force_limit_mN", "0.001–100 mN"),
        ("force_limit_mN = 5.4", "force_limit_mN = 100.1", "stroke.force_limit_mN", "0.001–100 mN"),
    ];
    for (from, to, key, also) in refused {
        let msg = load(from, to).expect_err(to);
        assert!(msg.contains(key) && msg.contains(also) && msg.lines().count() == 1, "{to}: {msg}");
    }
    assert!(load("diameter_um = 1900.0", "diameter_um = 99.0").unwrap_err().contains("100–30000 µm"));
    assert!(load("frequency_Hz = 200.0", "frequency_Hz = 0.0099").unwrap_err().contains("0.01–100000 Hz"));
    // The cable force's edges themselves are accepted (nothing else in the default scene binds there).
    for ok in ["force_limit_mN = 0.001", "force_limit_mN = 100.0"] {
        load("force_limit_mN = 5.4", ok).unwrap_or_else(|e| panic!("{ok}: {e}"));
    }
}

/// The fibrous-cap scene at one stroke, with `mesh_um` replaced.
fn fibrous_cap_at(mesh_um: f64) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fibrous-cap.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = crate::scene_support::edit_scene(&text, &[("strokes =", "strokes = 1".into()), ("mesh_um =", format!("mesh_um = {mesh_um}"))]);
    Scene::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_fibrous_caps_cut_budget_by_virtual_work() {
    // README: the cut needs 8.7 mN, the cable has 1.6 mN at Δu = 0, and the verdict flips at G_c ≈ 53 J/m² or a 29 mN cable limit. By
    // virtual work at Δu = 0 (springs relaxed) the cable pushes ρ_k(0)·F_limit along the tip's path, ρ_k by finite differences; the cut
    // takes G_c·t (290 J/m² × 30 µm) plus μ·P at the edge (μ = 0.2 on silicon, P the preload).
    let scene = fibrous_cap_at(1.0);
    let rho_k = 1.0 / tip_velocity_fd(&scene.device.linkage, 0.0).norm();
    let (gc_j_per_m2, t_um, mu) = (290.0, 30.0, 0.2);
    let (f_limit_mn, preload_mn) = (scene.stroke.force_limit_mn, scene.feed.preload_mn);
    let needs_mn = gc_j_per_m2 * t_um * 1e-3;
    let has_mn = rho_k * f_limit_mn;
    let flip_gc = (has_mn - mu * preload_mn) / (t_um * 1e-3);
    let flip_cable_mn = (needs_mn + mu * preload_mn) / rho_k;
    println!("needs {needs_mn:.4} mN + {:.4} friction, has {has_mn:.4} mN; flips at G_c {flip_gc:.2} J/m² or {flip_cable_mn:.2} mN", mu * preload_mn);
    assert!((needs_mn - 8.7).abs() < 1e-9 && (has_mn - 1.6).abs() < 0.005 && (flip_gc - 53.0).abs() < 0.5 && (flip_cable_mn - 29.0).abs() < 0.5);
    let m = &microlancet::cutting::force_margin(&scene).unwrap().materials[0];
    let close = |got: f64, want: f64| (got - want).abs() < 1e-3 * want;
    assert!(close(m.cutting_force_mn.unwrap(), needs_mn) && close(m.friction_force_mn, mu * preload_mn) && close(m.available_tip_force_mn, has_mn), "{m:?}");
    assert!(close(m.flip_fracture_energy_j_per_m2, flip_gc) && close(m.flip_force_limit_mn, flip_cable_mn), "{m:?}");
}

/// One stroke of the fibrous cap at `mesh_um`: the cable cannot push G_c·t (above), so the grip must slip at the stretch limit and
/// nothing may be removed; started regardless, the cap was "cut" by 244 µm² at h = 4 µm.
fn assert_the_fibrous_cap_removes_nothing_at(mesh_um: f64) {
    let scene = fibrous_cap_at(mesh_um);
    let s = microlancet::cutting::simulate(&scene, &mut microlancet::cutting::NoObserver, &mut Vec::new()).unwrap_or_else(|e| panic!("h = {mesh_um}: {e}"));
    assert!(s.mesh_um == mesh_um && s.removed_area_um2 == 0.0 && !s.verdict.cuts, "h = {mesh_um}: {} µm², {:?}", s.removed_area_um2, s.verdict);
}

// README: "exactly nothing at h = 4, 2 and 1 µm"; h = 1 µm is `simulate::the_fibrous_cap_is_not_cut_and_the_verdict_says_where_it_flips`.
#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn the_fibrous_cap_removes_nothing_at_h_4_um() {
    assert_the_fibrous_cap_removes_nothing_at(4.0);
}

#[test]
#[ignore = "verification tier: one fibrous-cap stroke at h = 2 µm, about 9 s here under load; measured 0 µm² removed, verdict: no cut"]
fn the_fibrous_cap_removes_nothing_at_h_2_um() {
    assert_the_fibrous_cap_removes_nothing_at(2.0);
}

#[test]
#[cfg(feature = "cli")] // runs the binary
fn a_scene_whose_step_is_above_the_verified_box_exits_2_writing_nothing() {
    // The box's coarse end is 12 steps per first-mode period: 1/(12 × 30.44 kHz) = 2.7376 µs. The default 5 ms stroke then needs at least
    // 5000 / 2.7376 = 1826.4, i.e. 1827 steps; 1826 steps (2.738 µs) must be refused before anything runs.
    let dt_max_us: f64 = 1e6 / (12.0 * 30.44e3);
    assert!((5000.0 / dt_max_us).ceil() == 1827.0);
    let dir = std::env::temp_dir().join(format!("microlancet-stepbox-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("coarse-step.toml");
    std::fs::write(&path, crate::scene_support::edit_scene(microlancet::scene::DEFAULT_SCENE_TOML, &[("steps_per_stroke =", "steps_per_stroke = 1826".into())])).unwrap();
    let rec = dir.join("coarse-step.rrd");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_microlancet")).arg("simulate").arg(&path).arg("--record").arg(&rec).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty() && err.trim_end().lines().count() == 1 && err.contains("steps_per_stroke"), "{err}");
    assert!(!rec.exists() && !rec.with_extension("rrd.tmp").exists(), "a refused scene wrote its recording");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn model_cm_refuses_the_prbms_hinge_keys() {
    // README: `device.hinge_k_Nm_per_rad`, `hinge_width_um` and `hinge_length_um` are refused with `model = "cm"` (its hinges are the
    // design's [flexures]); the same keys are accepted with the PRBM.
    let default = microlancet::scene::DEFAULT_SCENE_TOML;
    for key in ["hinge_k_Nm_per_rad = 5.65e-7", "hinge_width_um = 5.0\nhinge_length_um = 91.65"] {
        let prbm = default.replacen("[device]\n", &format!("[device]\n{key}\n"), 1);
        assert_ne!(prbm, default);
        Scene::from_toml_str(&prbm, std::path::Path::new("prbm.toml")).unwrap_or_else(|e| panic!("{key} with the PRBM: {e}"));
        let cm = default.replacen("[device]\n", &format!("[device]\nmodel = \"cm\"\n{key}\n"), 1);
        let msg = Scene::from_toml_str(&cm, std::path::Path::new("cm.toml")).expect_err(key).to_string();
        let named = key.split(" =").next().unwrap();
        assert!(msg.contains(&format!("device.{named}")) && msg.contains("cm.toml:") && msg.lines().count() == 1, "{key}: {msg}");
    }
}

#[test]
fn the_scenes_device_colliders_carry_friction_0_and_the_max_rule() {
    use rapier2d_f64::prelude::{CoefficientCombineRule, Pose};
    // README: friction is set per pair, "with the device's own colliders at 0 and the `Max` rule, so the scene's coefficient is the one
    // used": max(0, μ) = μ for every wall collider of coefficient μ. The clear vessel has no deposit, so every wall is rigid.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/clear-vessel.toml");
    let scene = Scene::from_path(&path).unwrap();
    let sw = microlancet::cutting::world::build_world(&scene, &[], Pose::identity()).unwrap();
    assert_eq!(sw.device_colliders.len(), 7, "five link outlines, the blade and the tip");
    for d in &sw.device_colliders {
        let c = &sw.world.colliders[d.handle];
        assert!(c.friction() == 0.0 && c.friction_combine_rule() == CoefficientCombineRule::Max, "{:?}: {} {:?}", d.part, c.friction(), c.friction_combine_rule());
    }
    assert!(!sw.scene_colliders.is_empty());
    for s in &sw.scene_colliders {
        let c = &sw.world.colliders[s.handle];
        assert!(c.friction() == scene.friction.device_wall && c.friction_combine_rule() == CoefficientCombineRule::Max, "{} {:?}", c.friction(), c.friction_combine_rule());
    }
    println!("clear vessel: device-wall μ = {}", scene.friction.device_wall);
}

#[test]
fn the_step_count_bound_is_ten_million_per_stroke() {
    // README: at most 10⁷ steps per stroke. At 0.1 Hz, 10⁷ steps are 1 µs each (inside the lancet's step box), one stroke (under the
    // run's 5·10⁷); one step more is refused by key.
    let default = microlancet::scene::DEFAULT_SCENE_TOML;
    let with = |steps: u64| {
        let text = crate::scene_support::edit_scene(
            default,
            &[("strokes =", "strokes = 1".into()), ("frequency_Hz =", "frequency_Hz = 0.1".into()), ("steps_per_stroke =", format!("steps_per_stroke = {steps}"))],
        );
        Scene::from_toml_str(&text, std::path::Path::new("steps.toml")).map(|_| ()).map_err(|e| e.to_string())
    };
    with(10_000_000).unwrap_or_else(|e| panic!("10⁷ steps: {e}"));
    let msg = with(10_000_001).expect_err("10⁷ + 1 steps");
    assert!(msg.contains("sim.steps_per_stroke") && msg.contains("steps.toml:") && msg.lines().count() == 1, "{msg}");
}

#[test]
#[cfg(feature = "study")]
fn the_bundled_study_has_1000_cases_of_8_draws() {
    // README: five lumen diameters × lipid and fibrous × five plaque thicknesses × five blade lengths × two scales × two hinge widths
    // (× one tip gap) = 1000 cases, each with 8 fabrication-tolerance draws.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lumen-study.toml");
    let study = microlancet::study::Study::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(study.case_count(), 5 * 2 * 5 * 5 * 2 * 2);
    let text = std::fs::read_to_string(&path).unwrap();
    let draws: Vec<&str> = text.lines().filter(|l| l.trim_start().starts_with("draws =")).collect();
    assert_eq!(draws.len(), 1, "{draws:?}");
    assert_eq!(draws[0].split('=').nth(1).unwrap().split('#').next().unwrap().trim(), "8");
}

#[test]
fn the_default_arcs_midsection_sits_5_82_um_from_its_elastic_centre() {
    // README: |AB| = R(1 − sinc φ/2) = 5.82 µm for the default arc, so that a rotation of 0.1 rad alone moves A'B' by 0.58 µm. Here B,
    // the elastic centre of a uniform arc (the centroid of its 1/EI weights along s), by quadrature, not by the closed form.
    let linkage = Linkage::paper();
    for f in &linkage.design.flexures.hinges {
        let microlancet::design::flexures::BeamShape::Arc { radius_um: r, subtended_angle_rad: phi } = f.shape else { panic!("the bundled beams are arcs") };
        assert!((r - 58.3451).abs() < 1e-4 && (phi - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "R {r}, φ {phi}");
        let n = 100_000;
        // Arc of the circle of radius r about the origin, from −φ/2 to φ/2 about +x: A = (r, 0); B = mean of the points.
        let bx = (0..n).map(|i| (-phi / 2.0 + phi * (f64::from(i) + 0.5) / f64::from(n)).cos() * r).sum::<f64>() / f64::from(n);
        let ab = r - bx;
        let rotation_alone = 2.0 * (0.1_f64 / 2.0).sin() * ab; // |(I − R(θ)) AB|
        assert!((ab - 5.82).abs() < 0.005 && (rotation_alone - 0.58).abs() < 0.005, "|AB| {ab} µm, at 0.1 rad {rotation_alone} µm");
    }
}

/// The bundled CM in Rapier (critically damped on its first mode), driven by `command` for 2000 steps of 0.5 µs: (Δu, tip − neutral tip), µm.
fn settled_cm(command: impl Fn(usize) -> microlancet::sim::InputCommand) -> (f64, Vector2<f64>) {
    use microlancet::cm::{self, CmModel, CM_STEP_SETTINGS};
    use microlancet::sim::{self, LancetConfig, LancetWorld};
    let linkage = Linkage::paper();
    let model = CmModel::new(&linkage, &linkage.design.flexures, &LancetConfig::default()).unwrap();
    let config = LancetConfig { medium_damping_per_s: 2.0 * std::f64::consts::TAU * cm::modes::cm_modes_hz(&model, 1).unwrap()[0], ..LancetConfig::default() };
    let mut world = LancetWorld::new(CM_STEP_SETTINGS).unwrap();
    let h = cm::insert_cm_lancet(&mut world, &linkage, &linkage.design.flexures, &config, rapier2d_f64::prelude::Pose::identity()).unwrap();
    let n0 = cm::read_state(&world, &h).unwrap().lancet.points.n;
    let mut state = None;
    for i in 0..2000 {
        sim::apply_input(&mut world, &h, command(i), config.drive_stiffness_n_per_m, config.drive_force_limit_mn).unwrap();
        state = Some(cm::step_cm(&mut world, &h).unwrap());
    }
    let s = state.unwrap().lancet;
    (s.du_um, s.points.n - n0)
}

#[test]
fn the_cm_column_of_the_seed_table_from_rapier() {
    // The CM column of README's seed table comes from the static solve (`paper_tables`); here from Rapier's settled CM instead (a
    // second route: the dynamics, not the Newton solve; the two agree to 1e-8 µm in `cm_static_vs_rapier`), to the README's digits.
    use microlancet::sim::InputCommand;
    // Table 3 row 1: F_m = 1.2 mN force-driven: Δu −3.679 µm, u_OUT = (−0.53, −10.38) µm, ρ = |Δu|/|ΔN| = 0.354.
    // Measured Δu −3.67887 µm, u_OUT (−0.5343, −10.3777) µm, ρ 0.3540; the tolerances are the README's last digit.
    let (du, out) = settled_cm(|_| InputCommand::Force { force_mn: 1.2 });
    let rho = du.abs() / out.norm();
    println!("CM at 1.2 mN: Δu {du:.5} µm, u_OUT ({:.4}, {:.4}) µm, ρ {rho:.4}", out.x, out.y);
    assert!((du + 3.679).abs() < 5e-4 && (out.x + 0.53).abs() < 5e-3 && (out.y + 10.38).abs() < 5e-3 && (rho - 0.354).abs() < 5e-4, "Δu {du}, {out:?}, ρ {rho}");
    // Figure 17: at Δu = −20 µm (a smooth ramp over 0.2 ms, then held) the CM tip is at (−6.53, −56.57) µm, 7.5 µm from the PRBM's
    // closed-form tip, 0.81 % of |M0N|. Measured (−6.5295, −56.5732) µm, 7.536 µm, 0.812 %.
    let dt_s = microlancet::cm::CM_STEP_SETTINGS.dt_s;
    let (du, tip) = settled_cm(|i| {
        let t = (i as f64 * dt_s / 2e-4).min(1.0);
        InputCommand::Displacement { du_um: -20.0 * (0.5 - 0.5 * (std::f64::consts::PI * t).cos()), rate_um_per_s: 0.0 }
    });
    let linkage = Linkage::paper();
    let (p0, p20) = (linkage.pose(0.0).unwrap(), linkage.pose(du).unwrap());
    let off = (tip - (p20.n - p0.n)).norm();
    let share = off / (p20.n - p20.m0).norm();
    println!("CM at Δu {du:.4} µm: tip ({:.4}, {:.4}) µm, {off:.3} µm from the PRBM's, {:.3} %", tip.x, tip.y, 100.0 * share);
    assert!((du + 20.0).abs() < 0.01, "held at {du} µm");
    assert!((tip.x + 6.53).abs() < 5e-3 && (tip.y + 56.57).abs() < 5e-3 && (off - 7.5).abs() < 0.05 && (share - 0.0081).abs() < 5e-5, "{tip:?}, {off} µm, {share}");
}

#[test]
fn the_cm_drift_energy_by_three_routes() {
    use microlancet::cm::{
        energy::evaluate,
        statics::{solve, Loads},
        CmModel,
    };
    // README (Figure 21): the seed's hybrid U_E (PRBM reactions × CM drift, eq. 5) is 15 % of U_O at −5 µm and 12 % at −20 µm, and agrees
    // with U_O − U_R of the CM to 7 % and with the CM's own beam forces × drift to 1 %: three routes to the drift's energy.
    let linkage = Linkage::paper();
    let model = CmModel::new(&linkage, &linkage.design.flexures, &microlancet::sim::LancetConfig::default()).unwrap();
    for (du, share) in [(-5.0, 0.15), (-20.0, 0.12)] {
        let sol = solve(&model, Loads::displacement(du), None).unwrap();
        let e = evaluate(&linkage, &model, &sol).unwrap().energies;
        let by_rotation = e.u_o_nj - e.u_r_nj;
        println!(
            "Δu {du}: U_E {:.4e}, U_O {:.4e} ({:.2} %), U_O − U_R {:.4e} (hybrid off {:.2} %), CM forces × drift {:.4e} (hybrid off {:.2} %)",
            e.u_e_nj,
            e.u_o_nj,
            100.0 * e.u_e_nj / e.u_o_nj,
            by_rotation,
            100.0 * (e.u_e_nj / by_rotation - 1.0),
            e.u_e_cm_forces_nj,
            100.0 * (e.u_e_nj / e.u_e_cm_forces_nj - 1.0)
        );
        assert!((e.u_o_minus_u_r_nj - by_rotation).abs() < 1e-12 * e.u_o_nj);
        // Measured 15.24 % and 12.43 %.
        assert!((e.u_e_nj / e.u_o_nj - share).abs() < 0.005, "Δu {du}: U_E/U_O {}", e.u_e_nj / e.u_o_nj);
        // Measured: against U_O − U_R −1.8 % / −7.2 %, against the CM's forces × drift +0.4 % / +1.0 % (at −5 / −20 µm); a hybrid with
        // the PRBM's reactions at the wrong Δu or without the drift would be off by tens of percent.
        assert!((e.u_e_nj / by_rotation - 1.0).abs() < 0.075 && (e.u_e_nj / e.u_e_cm_forces_nj - 1.0).abs() < 0.015, "Δu {du}: {e:?}");
    }
}

#[test]
#[cfg(feature = "study")]
#[ignore = "verification tier: the bundled 1000-case study on 2 threads, 89 s here under load (23 s of CPU in release); measured 40 error rows, every one FN = 420 µm over 30 µm of plaque"]
fn the_bundled_studys_error_rows_are_the_shortest_blade_over_the_thinnest_plaque() {
    use microlancet::study::{run_cases, ParamValue, Parameter, RunOptions, Study};
    // README: 40 of the 1000 cases are rows with an error: with the shortest blade, FN = 420 µm, over 30 µm of plaque the device sits so
    // close to the wall that link 6 crosses it, in every lumen, and the scene loader says so. Those cases are 1000 / (5 blades × 5
    // thicknesses) = 40: every lumen, material, scale and hinge width.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lumen-study.toml");
    let study = Study::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let cases: Vec<u64> = (0..study.case_count()).collect();
    let rows = run_cases(&study, &cases, &RunOptions::new(&study, 2), &microlancet::progress::NoProgress, &mut |_| Ok(())).expect("runs");
    let number = |row: &microlancet::study::Row, p: Parameter| {
        row.values.iter().find(|(q, _)| *q == p).and_then(|(_, v): &(Parameter, ParamValue)| v.number()).unwrap_or_else(|| panic!("{p:?} of case {}", row.case))
    };
    let errors: Vec<_> = rows.iter().filter(|r| r.error.is_some()).collect();
    println!("{} error rows; the first: {:?}", errors.len(), errors.first().and_then(|r| r.error.as_deref()));
    assert_eq!(errors.len(), 40);
    let mut lumens: Vec<f64> = Vec::new();
    for r in &errors {
        assert!(number(r, Parameter::TipOffsetUm) == 420.0 && number(r, Parameter::PlaqueThicknessUm) == 30.0, "case {}: {:?}", r.case, r.values);
        assert!(r.error.as_deref().is_some_and(|e| e.contains("link 6")), "case {}: {:?}", r.case, r.error);
        let d = number(r, Parameter::LumenDiameterUm);
        if !lumens.contains(&d) {
            lumens.push(d);
        }
    }
    assert_eq!(lumens.len(), 5, "in every lumen: {lumens:?}");
}

#[test]
fn a_2_ms_verify_stroke_misses_the_force_tolerance() {
    use microlancet::sim::verify::{verify, VerifyConfig};
    // README: a 0 → −20 µm → 0 stroke of 4 ms meets the 0.5 % force tolerance (0.21 %, `sim_verify`), one of 2 ms does not (0.58 %):
    // the inertial force grows as the stroke rate squared. Measured 0.58 % here.
    let report = verify(&Linkage::paper(), &VerifyConfig { stroke_period_s: 2.0e-3, ..VerifyConfig::default() }).unwrap();
    println!("2 ms stroke: force error {:.3} %", 100.0 * report.max_force_error_rel);
    assert!(report.max_force_error_rel > 0.005 && report.max_force_error_rel < 0.0065, "{}", report.max_force_error_rel);
    assert!(!report.passed);
}

#[test]
#[cfg(feature = "cli")] // runs the binary
fn simulate_mesh_um_sets_the_resolution_and_a_pipe_gets_no_progress_bar() {
    // README: `simulate SCENE --mesh-um H` sets the resolution (the summary's `mesh_um`); when stderr is a pipe, nothing extra is printed.
    let dir = std::env::temp_dir().join(format!("microlancet-meshum-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("short.toml");
    let mut edits = crate::scene_support::shortened(1, 400);
    edits.push(("mesh_um =", "mesh_um = 1.0".into()));
    std::fs::write(&path, crate::scene_support::edit_scene(microlancet::scene::DEFAULT_SCENE_TOML, &edits)).unwrap();
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_microlancet")).arg("simulate").arg(&path).args(["--mesh-um", "4", "--no-record", "--format", "json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "stderr is a pipe: nothing extra: {:?}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["mesh_um"].as_f64(), Some(4.0), "the file says 1 µm, the flag 4 µm");
    std::fs::remove_dir_all(&dir).ok();
}

/// The default scene as bundled (five strokes at h = 1 µm) with `more` replacements, simulated.
fn default_scene_run(more: &[(&str, String)]) -> microlancet::cutting::SimulationSummary {
    let text = crate::scene_support::edit_scene(microlancet::scene::DEFAULT_SCENE_TOML, more);
    let scene = Scene::from_toml_str(&text, std::path::Path::new("default.toml")).unwrap_or_else(|e| panic!("{e}"));
    microlancet::cutting::simulate(&scene, &mut microlancet::cutting::NoObserver, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
#[ignore = "verification tier: the default scene's five strokes at h = 1 µm, 90-170 s here in the test profile; measured 119.17 / 69.45 / 47.55 / 31.81 / 59.78 µm² (327.76 µm²), tissue ledgers 5.6e-7 to 5.5e-5 of the cut, device ledgers 0.17-0.34 % of the gross flow"]
fn five_default_strokes_each_cut_and_each_audit_closes_to_2_percent() {
    // README: five default strokes remove 119.17 / 69.45 / 47.55 / 31.81 / 59.78 µm² at h = 1 µm, 327.8 µm² in all, every stroke's
    // ledgers closing (the 2 % of `simulate::every_strokes_tissue_ledger_closes_on_the_cut_and_the_run_passes_its_energy_check` and
    // `simulate::every_strokes_device_ledger_closes_to_2_percent_of_the_gross_cable_work`, held here over all five, where the fourth
    // diverged before the push-out rule). The total is the sum of the strokes, and the area is the volume over the 30 µm thickness.
    let s = default_scene_run(&[]);
    let areas: Vec<f64> = s.per_stroke.iter().map(|p| p.removed_area_um2).collect();
    // The tissue ledger over the cut (5.6e-7 to 5.5e-5) and the device ledger over the gross flow (0.17-0.34 %); the device ledger over
    // the cut (2.5-8.6 %) is reported, not asserted (open on the explicit solver).
    let audits: Vec<f64> = s.per_stroke.iter().map(|p| p.energy_audit.tissue_residual_rel.max(p.energy_audit.device_residual_gross_rel)).collect();
    println!("five strokes: {areas:?} µm², total {} µm²; audits {audits:?}", s.removed_area_um2);
    assert_eq!(areas.len(), 5);
    assert!(areas.iter().all(|a| *a > 0.0), "every stroke cuts: {areas:?}");
    assert!((areas.iter().sum::<f64>() - s.removed_area_um2).abs() < 1e-9 * s.removed_area_um2, "{areas:?} vs {}", s.removed_area_um2);
    assert!(audits.iter().all(|r| *r < 0.02) && s.checks.energy_audit_passed, "{audits:?}");
    // "Two orders of magnitude below the media's 450 kPa": every stroke's quasi-static wall pressure under 4.5 kPa (1.29 kPa measured
    // on the first).
    let walls: Vec<f64> = s.per_stroke.iter().map(|p| p.wall_pressure_peak_kpa).collect();
    assert!(walls.iter().all(|w| *w > 0.0 && *w < 4.5), "{walls:?} kPa");
}

#[test]
#[ignore = "verification tier: one default stroke at h = 1 µm with the CM and one with the PRBM, about 1 min in release (2 min here in the test profile under load); measured 43.26 against 119.17 µm², CM equilibrium residual 5.8e-3"]
fn the_cm_gives_way_where_the_prbm_bites_on_the_default_stroke() {
    // README: on the default scene (one stroke, h = 1 µm) the CM removed 43.26 µm² against the PRBM's 119.17 µm²: its tip gives way
    // sideways under the contact instead of biting, so it must cut, and cut less; its loaded equilibrium holds as the PRBM's (< 7e-3).
    let one = ("strokes =", "strokes = 1".to_string());
    let prbm = default_scene_run(std::slice::from_ref(&one));
    let cm = default_scene_run(&[one, ("offset_x_um =", "model = \"cm\"\noffset_x_um = 462.3".into())]);
    println!(
        "CM {} µm² (audit {}, equilibrium {}), PRBM {} µm² (audit {}, equilibrium {})",
        cm.removed_area_um2, cm.energy_audit.residual_rel, cm.equilibrium_residual_rel, prbm.removed_area_um2, prbm.energy_audit.residual_rel, prbm.equilibrium_residual_rel
    );
    assert_eq!(serde_json::to_value(&cm).unwrap()["model"], "cm");
    assert!(cm.removed_area_um2 > 0.0 && cm.removed_area_um2 < 0.5 * prbm.removed_area_um2, "CM {} vs PRBM {} µm²", cm.removed_area_um2, prbm.removed_area_um2);
    assert!(cm.equilibrium_residual_rel < 7e-3, "{}", cm.equilibrium_residual_rel);
    // The PRBM's stroke: the wall pressure two orders of magnitude below the media's 450 kPa (1.29 kPa measured).
    assert!(prbm.wall_pressure_peak_kpa > 0.0 && prbm.wall_pressure_peak_kpa < 4.5, "{} kPa", prbm.wall_pressure_peak_kpa);
}

#[test]
fn the_readmes_material_table_is_the_presets() {
    use microlancet::scene::MaterialPreset;
    // README's table (preset | E, MPa | ν | G_c, J/m² | strength, kPa | μ on silicon) read from the README itself, against the presets.
    let readme = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let mut seen = Vec::new();
    for line in readme.lines().filter(|l| l.starts_with("| ")) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let Some(preset) = MaterialPreset::parse(cells[0]) else { continue };
        assert_eq!(cells.len(), 6, "{line}");
        let first_number = |c: &str| c.split_whitespace().next().unwrap().parse::<f64>().unwrap_or_else(|e| panic!("{c}: {e}"));
        let m = preset.properties();
        let row = [first_number(cells[1]), first_number(cells[2]), first_number(cells[3]), first_number(cells[4]), first_number(cells[5])];
        let want = [m.youngs_modulus_mpa, m.poisson_ratio, m.fracture_energy_j_per_m2, m.strength_kpa, m.friction_on_silicon];
        assert_eq!(row, want, "{}: README {row:?} vs preset {want:?}", cells[0]);
        seen.push(cells[0].to_string());
    }
    assert_eq!(seen, ["fibrous", "lipid", "calcified", "media"], "the README's table lists every preset once, in order");
    assert_eq!(MaterialPreset::ALL.len(), 4);
}

#[test]
fn the_drie_scallop_factor_doubles_the_cm_hinge_stress_to_3_4_gpa() {
    use microlancet::cm::{energy::evaluate, statics::solve, statics::Loads, CmModel};
    // README: at F_m = 5.4 mN the CM's largest stress is at hinge B (Δu = −19.4 µm); with `stress_concentration = 2` it is 3.4 GPa.
    // σ = K_t (|N|/(t w) + 6|M|/(t w²)) is linear in K_t and K_t does not change the equilibrium: exactly twice, 2 × 1.68 GPa.
    let linkage = Linkage::paper();
    let stress = |kt: f64| {
        let mut flexures = linkage.design.flexures.clone();
        for f in &mut flexures.hinges {
            f.stress_concentration = kt;
        }
        let model = CmModel::new(&linkage, &flexures, &microlancet::sim::LancetConfig::default()).unwrap();
        let sol = solve(&model, Loads::force(5.4), None).unwrap();
        (sol.du_um, evaluate(&linkage, &model, &sol).unwrap().stress_mpa)
    };
    let ((du1, s1), (du2, s2)) = (stress(1.0), stress(2.0));
    let (max1, max2) = (s1.iter().fold(0.0_f64, |m, v| m.max(*v)), s2.iter().fold(0.0_f64, |m, v| m.max(*v)));
    println!("5.4 mN: Δu {du1:.3} µm, σ {s1:?} MPa; K_t = 2: {max2:.1} MPa");
    assert!((du1 - du2).abs() < 1e-9 && (du1 + 19.4).abs() < 0.05, "Δu {du1} / {du2}");
    assert!(s1.iter().zip(&s2).all(|(a, b)| (b - 2.0 * a).abs() < 1e-9 * b), "{s1:?} {s2:?}");
    assert!(s1[5] == max1 && (max2 * 1e-3 - 3.4).abs() < 0.05, "B {} of {s1:?}; K_t = 2 gives {max2} MPa", s1[5]);
}

#[test]
#[cfg_attr(not(feature = "cli"), ignore = "a whole-scene study: `cargo test` runs it with the default features (see .ci/run)")]
fn the_clear_vessel_is_curved_without_plaque_and_its_stroke_keeps_the_closed_form_clearance() {
    use microlancet::scene::lumen::LumenShape;
    // README: `clear-vessel.toml` (curved, no plaque). With nothing to touch, the Rapier stroke's dynamic clearance is the closed form's
    // (the verify stroke's tip is within 8.2e-4 µm of it), so the two sweeps' minima agree to 1e-3 µm (measured 1.1e-5 µm, both at the
    // tip N); a contact or a wrong placement would move it by microns.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/clear-vessel.toml");
    let text = crate::scene_support::edit_scene(&std::fs::read_to_string(&path).unwrap(), &[("strokes =", "strokes = 1".into())]);
    let scene = Scene::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.deposits.is_empty() && matches!(scene.lumen.shape, LumenShape::Arc { .. }), "{:?}", scene.lumen.shape);
    let s = microlancet::cutting::simulate(&scene, &mut microlancet::cutting::NoObserver, &mut Vec::new()).unwrap();
    let analytic = microlancet::clearance::analytic_sweep(&scene, &scene.device.linkage, 1001).unwrap();
    println!("clear vessel: dynamic {} µm at {}, analytic {} µm at {}", s.clearance.min_margin_um, s.clearance.location, analytic.min_margin_um, analytic.location);
    assert!(s.removed_area_um2 == 0.0 && s.peak_tip_force_mn == 0.0, "nothing to touch: {} µm², {} mN", s.removed_area_um2, s.peak_tip_force_mn);
    assert_eq!(s.clearance.location, analytic.location);
    assert!((s.clearance.min_margin_um - analytic.min_margin_um).abs() < 1e-3, "dynamic {} vs analytic {} µm", s.clearance.min_margin_um, analytic.min_margin_um);
}

/// `scenes/paper-design.toml` is the seed's Table 1: the file's lengths and angle against the
/// values printed in the seed (typed here from its Table 1, not from the file), and its hinge k
/// against Table 4's eq. (1) row.
#[test]
fn the_bundled_design_file_is_the_seeds_table_1() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/paper-design.toml");
    let text = std::fs::read_to_string(&path).expect("the bundled design");
    let d = microlancet::design::Design::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    // Table 1: a, b, c, d, e, g, h_a, h_b, u0 in µm; ζ = 57.9°.
    let table_1_um = [256.5, 320.3, 289.7, 122.2, 247.3, 339.6, 287.2, 287.5, 192.5];
    let file_um = [d.a_um, d.b_um, d.c_um, d.d_um, d.e_um, d.g_um, d.h_a_um, d.h_b_um, d.u0_um];
    assert_eq!(file_um, table_1_um, "the file's lengths against Table 1");
    let listed_deg = d.zeta_listed_rad.map(f64::to_degrees).expect("the file lists ζ");
    assert!((listed_deg - 57.9).abs() < 1e-12, "ζ listed {listed_deg}°");
    // Table 4, eq. (1): k = E I / L = 5.65e-7 N·m/rad = 565 mN·µm/rad (1 N·m = 1e9 mN·µm).
    assert!((d.hinges.k_mn_um_per_rad - 565.0).abs() < 1e-9, "k {} mN·µm/rad", d.hinges.k_mn_um_per_rad);
}
