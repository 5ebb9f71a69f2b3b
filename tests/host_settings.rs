//! `insert_lancet` refuses a host world whose length unit, step, substeps or PGS iterations lie
//! outside the verified ranges, naming the setting and the range and inserting nothing; the
//! step's range scales as 1/√k with the hinge stiffness; and at the corners of the admitted box
//! the lancet still meets the host tolerances (verify stroke at the coarse corners, a
//! force-driven equilibrium at the fine ones).

use microlancet::kinematics::Linkage;
use microlancet::sim::host::{VERIFIED_LENGTH_UNIT_UM, VERIFIED_PGS_ITERATIONS, VERIFIED_SUBSTEPS};
use microlancet::sim::verify::{analytic_equilibrium_du_um, Tolerances};
use microlancet::sim::*;
use rapier2d_f64::prelude::*;

/// Loose sets of a host world with these settings (µm, µs).
struct Host {
    params: IntegrationParameters,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
}

impl Host {
    fn new(params: IntegrationParameters) -> Host {
        Host { params, bodies: RigidBodySet::new(), colliders: ColliderSet::new(), impulse_joints: ImpulseJointSet::new(), multibody_joints: MultibodyJointSet::new() }
    }

    /// Inserts the paper's lancet, or the error message.
    fn insert(&mut self) -> Result<LancetHandles, String> {
        let mut sets = HostSets::new(&self.params, &mut self.bodies, &mut self.colliders, &mut self.impulse_joints, &mut self.multibody_joints);
        insert_lancet(&mut sets, &Linkage::paper(), &LancetConfig::default(), Pose::identity()).map_err(|e| e.to_string())
    }
}

/// The settings every verified world uses, with one changed by `f`.
fn params_with(f: impl FnOnce(&mut IntegrationParameters)) -> IntegrationParameters {
    let mut p = IntegrationParameters { dt: 0.5, length_unit: 100.0, num_solver_iterations: 8, num_internal_pgs_iterations: 16, ..IntegrationParameters::default() };
    f(&mut p);
    p
}

fn dt_range_us() -> (f64, f64) {
    verified_dt_range_us(&Linkage::paper(), &LancetConfig::default()).expect("the paper's device assembles")
}

/// The first mode's period of the paper's device as Rapier rings it, µs: the zero crossings of
/// Δu after a small force step (0.05 mN, undamped, the default 0.5 µs step, 10 linear periods:
/// 660 steps, well under a second), not the linearised K/M the admitted range is computed from.
fn ringing_period_us() -> f64 {
    let (linkage, config) = (Linkage::paper(), LancetConfig::default());
    let step = StepSettings::default();
    let du = dynamics::step_response_um(&linkage, &config, step, 0.05, 330e-6).expect("rings");
    dynamics::zero_crossing_period(&du, step.dt_s).expect("oscillates") * 1e6
}

/// The `min ..= max` of a refusal message, µs.
fn printed_range_us(message: &str) -> (f64, f64) {
    let range = message.split("verified in, ").nth(1).and_then(|r| r.split(" µs").next()).unwrap_or_else(|| panic!("no range in {message}"));
    let (lo, hi) = range.split_once(" ..= ").unwrap_or_else(|| panic!("no range in {message}"));
    (lo.parse().expect("min"), hi.parse().expect("max"))
}

#[test]
fn settings_outside_the_verified_ranges_are_refused_by_name() {
    let cases: [(IntegrationParameters, &str, &str); 6] = [
        (params_with(|p| p.length_unit = 1.0), "length_unit = 1 µm", "10 ..= 100 µm"),
        (params_with(|p| p.length_unit = 1000.0), "length_unit = 1000 µm", "10 ..= 100 µm"),
        (params_with(|p| p.num_solver_iterations = 4), "num_solver_iterations = 4 substeps", "8 ..= 32 substeps"),
        (params_with(|p| p.num_solver_iterations = 64), "num_solver_iterations = 64 substeps", "8 ..= 32 substeps"),
        (params_with(|p| p.num_internal_pgs_iterations = 1), "num_internal_pgs_iterations = 1 iterations", "16 ..= 32 iterations"),
        (IntegrationParameters::default(), "length_unit = 1 µm", "10 ..= 100 µm"),
    ];
    let refusal = |params: IntegrationParameters, named: &str, range: &str| {
        let mut host = Host::new(params);
        let e = host.insert().expect_err("refused");
        assert!(e.starts_with("IntegrationParameters::") && e.contains(named) && e.contains(range) && !e.contains('\n'), "{e}");
        assert!(host.bodies.is_empty() && host.colliders.is_empty() && host.impulse_joints.is_empty(), "nothing is inserted: {e}");
        e
    };
    for (params, named, range) in cases {
        refusal(params, named, range);
    }
    // The step's range: 12 to 2000 steps per first-mode period (the module docs), here of the
    // period Rapier rings at, against the printed ends (4 significant digits, rounded inward).
    let period_us = ringing_period_us();
    let (lo, hi) = printed_range_us(&refusal(params_with(|p| p.dt = 5.0), "dt = 5 µs", " µs"));
    assert_eq!(printed_range_us(&refusal(params_with(|p| p.dt = 0.5e-6), "dt = 0.0000005 µs", " µs")), (lo, hi));
    println!("ringing period {period_us:.4} µs: /2000 = {:.6} µs, /12 = {:.5} µs; printed {lo} ..= {hi} µs", period_us / 2000.0, period_us / 12.0);
    assert!((lo / (period_us / 2000.0) - 1.0).abs() < RING_TOL && (hi / (period_us / 12.0) - 1.0).abs() < RING_TOL, "printed {lo} ..= {hi} µs, ringing period {period_us} µs");
    let (dt_min, dt_max) = dt_range_us();
    assert!(lo >= dt_min && lo - dt_min < 1e-3 * dt_min && hi <= dt_max && dt_max - hi < 1e-3 * dt_max, "printed {lo} ..= {hi} vs {dt_min} ..= {dt_max}");
    // The printed range is admitted.
    for (p, what) in [
        (params_with(|p| p.dt = hi), "dt at the printed maximum"),
        (params_with(|p| p.dt = lo), "dt at the printed minimum"),
        (params_with(|p| p.length_unit = *VERIFIED_LENGTH_UNIT_UM.start()), "length unit 10"),
        (params_with(|p| p.num_solver_iterations = *VERIFIED_SUBSTEPS.end()), "32 substeps"),
        (params_with(|p| p.num_internal_pgs_iterations = *VERIFIED_PGS_ITERATIONS.end()), "32 PGS iterations"),
    ] {
        assert!(Host::new(p).insert().is_ok(), "{what} is admitted");
    }
}

/// Rapier rings at 32.921 µs against the linearised 32.85 µs: the printed ends are 0.18 % (min)
/// and 0.23 % (max) inside the ringing period's /2000 and /12. 0.5 % guards the mass or stiffness
/// the range is computed from (a link's mass left out moves the period by several %) and the
/// steps-per-period ends (10 instead of 12 steps is 20 %).
const RING_TOL: f64 = 5e-3;

#[test]
fn the_step_range_scales_as_one_over_root_k() {
    // The reflected mass does not depend on k and the stiffness at the slider is ∝ k, so the
    // first mode's period, and with it both ends of the admitted dt, go as 1/√k.
    let linkage = Linkage::paper();
    let k = microlancet::units::mn_um_to_nm_per_rad(linkage.design.hinges.k_mn_um_per_rad);
    let stiff = LancetConfig { k_nm_per_rad: Some(4.0 * k), ..LancetConfig::default() };
    let (lo, hi) = dt_range_us();
    let (lo4, hi4) = verified_dt_range_us(&linkage, &stiff).unwrap();
    assert!((lo4 / lo - 0.5).abs() < 1e-12 && (hi4 / hi - 0.5).abs() < 1e-12, "{lo4}/{lo}, {hi4}/{hi}");
    // So the scenes' 2.5 µs step is refused for a four times stiffer device.
    let e = check_integration_parameters(&params_with(|p| p.dt = 2.5), &linkage, &stiff).unwrap_err();
    assert!(matches!(e, SimError::UnverifiedSetting { setting: "dt", .. }), "{e}");
}

/// The host tolerances the admitted box is held to: tip 0.05 µm, actuator force 1 %, loop 0.05 µm.
const HOST_TOLERANCES: Tolerances = Tolerances { tip_um: 0.05, force_rel: 0.01, loop_um: 0.05, hinge_rad: 1e-3 };

#[test]
fn the_coarse_corners_pass_the_verify_stroke() {
    let (_, dt_max) = dt_range_us();
    let linkage = Linkage::paper();
    for substeps in [*VERIFIED_SUBSTEPS.start(), *VERIFIED_SUBSTEPS.end()] {
        for pgs in [*VERIFIED_PGS_ITERATIONS.start(), *VERIFIED_PGS_ITERATIONS.end()] {
            // A hair inside: the step goes through seconds and back.
            let step = StepSettings { dt_s: dt_max * (1.0 - 1e-9) * 1e-6, substeps, length_unit_um: 100.0, pgs_iterations: pgs };
            let cfg = VerifyConfig { step, tolerances: HOST_TOLERANCES, ..VerifyConfig::default() };
            let r = verify(&linkage, &cfg).expect("verify runs");
            assert!(r.passed, "{substeps} substeps, {pgs} PGS: {}", r.table());
        }
    }
}

#[test]
fn the_fine_corners_settle_at_the_analytic_equilibrium() {
    let (dt_min, _) = dt_range_us();
    let linkage = Linkage::paper();
    let (_, _, f1_hz) = dynamics::linear_natural_frequency_hz(&linkage, &LancetConfig::default()).unwrap();
    // ζ = 1 on the first mode: settled to < 1e-4 of the deflection in four periods.
    let cfg = LancetConfig { medium_damping_per_s: 2.0 * std::f64::consts::TAU * f1_hz, ..LancetConfig::default() };
    let force_mn = 3.0;
    let du_analytic = analytic_equilibrium_du_um(&linkage, force_mn, linkage.design.hinges.k_mn_um_per_rad).unwrap();
    for (substeps, pgs) in [(*VERIFIED_SUBSTEPS.start(), *VERIFIED_PGS_ITERATIONS.start()), (*VERIFIED_SUBSTEPS.end(), *VERIFIED_PGS_ITERATIONS.end())] {
        let step = StepSettings { dt_s: dt_min * (1.0 + 1e-9) * 1e-6, substeps, length_unit_um: 100.0, pgs_iterations: pgs };
        let mut world = LancetWorld::new(step).unwrap();
        let h = insert_lancet(&mut world, &linkage, &cfg, Pose::identity()).unwrap();
        apply_input(&mut world, &h, InputCommand::Force { force_mn }, cfg.drive_stiffness_n_per_m, cfg.drive_force_limit_mn).unwrap();
        let steps = (4.0 / f1_hz / step.dt_s).ceil() as usize;
        let mut state = step_lancet(&mut world, &h).unwrap();
        for _ in 1..steps {
            state = step_lancet(&mut world, &h).unwrap();
        }
        assert!((state.du_um - du_analytic).abs() < 1e-3, "{substeps}/{pgs}: Δu {} vs {du_analytic}", state.du_um);
        let eq = equilibrium_check(&linkage, &state, nalgebra::Vector2::zeros()).unwrap();
        assert!(eq.force_error_rel < 1e-3 && eq.tip_error_um < 0.01 && eq.loop_residual_um < 0.01, "{substeps}/{pgs}: {eq:?}");
    }
}
