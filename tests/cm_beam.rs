//! One clamped circular arc, discretised as the compliant mechanism's hinges and stepped by Rapier to rest: its 3×3 end compliance matches Castigliano's closed form (bending + axial) within 0.5 %, with the error falling at the stated rate as n grows, and under a large end moment its tip follows the exact elastica (a circle) within 0.5 %.

use microlancet::cm::beam::PlacedBeam;
use microlancet::cm::chain::{add_chain, bar_mass, BodyRole, ChainBody};
use microlancet::cm::rapier::{dynamic, insert_chain_joints};
use microlancet::design::{BeamShape, Bulge, Discretisation, Flexure};
use microlancet::sim::{LancetWorld, StepSettings};
use nalgebra::{Matrix3, Point2, Vector2, Vector3};
use rapier2d_f64::prelude::*;

const R_UM: f64 = 58.3451;
const W_UM: f64 = 5.0;
const T_UM: f64 = 30.0;
/// Young's modulus, mN/µm² (165.7 GPa).
const E: f64 = 165.7;

fn arc(phi_deg: f64, n: usize, d: Discretisation) -> PlacedBeam {
    let flexure = Flexure {
        width_um: W_UM,
        thickness_um: T_UM,
        youngs_modulus_mpa: E * 1e3,
        shape: BeamShape::Arc { radius_um: R_UM, subtended_angle_rad: phi_deg.to_radians() },
        orientation_rad: 0.0,
        bulge: Bulge::Corner,
        segments: n,
        discretisation: d,
        stress_concentration: 1.0,
    };
    // Chord along x, symmetry axis along y, elastic centre at the origin.
    PlacedBeam { hinge: 0, flexure, pivot_um: Point2::origin(), chord_dir: Vector2::x(), axis_dir: Vector2::y(), first_link_dir: -Vector2::x(), second_link_dir: Vector2::x() }
}

/// Castigliano's end compliance of a circular arc clamped at ψ = −φ/2 and loaded at ψ = +φ/2
/// (ψ from the symmetry axis, x along the chord): C_ij = ∫ (m_i m_j/EI + n_i n_j/EA) R dψ with
/// M = M_end + (P − p) × F and N = F·t, every integral of sines and cosines in closed form.
/// Order (F_x, F_y, M) → (u_x, u_y, θ); µm/mN, 1/mN, rad/(mN·µm).
fn castigliano(phi_deg: f64) -> Matrix3<f64> {
    let r = R_UM;
    let ei = E * T_UM * W_UM.powi(3) / 12.0;
    let ea = E * T_UM * W_UM;
    let (a, b) = (-0.5 * phi_deg.to_radians(), 0.5 * phi_deg.to_radians());
    let i1 = b - a;
    let ic = b.sin() - a.sin();
    let is = a.cos() - b.cos();
    let icc = 0.5 * i1 + 0.25 * ((2.0 * b).sin() - (2.0 * a).sin());
    let iss = 0.5 * i1 - 0.25 * ((2.0 * b).sin() - (2.0 * a).sin());
    let isc = 0.5 * (b.sin().powi(2) - a.sin().powi(2));
    let (cb, sb) = (b.cos(), b.sin());
    let cxx = r.powi(3) / ei * (cb * cb * i1 - 2.0 * cb * ic + icc) + r * icc / ea;
    let cyy = r.powi(3) / ei * (sb * sb * i1 - 2.0 * sb * is + iss) + r * iss / ea;
    let cxy = -r.powi(3) / ei * (cb * sb * i1 - cb * is - sb * ic + isc) - r * isc / ea;
    let cxm = -r * r / ei * (cb * i1 - ic);
    let cym = r * r / ei * (sb * i1 - is);
    let cmm = r * i1 / ei;
    Matrix3::new(cxx, cxy, cxm, cxy, cyy, cym, cxm, cym, cmm)
}

/// Largest |ΔC_ij| / √(C_ii C_jj): every entry against the scale of its row and column, unit-free.
fn compliance_error(c: &Matrix3<f64>, exact: &Matrix3<f64>) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            worst = worst.max((c[(i, j)] - exact[(i, j)]).abs() / (exact[(i, i)] * exact[(j, j)]).sqrt());
        }
    }
    worst
}

/// The arc as the mechanism builds it (production `add_chain` and `insert_chain_joints`), its first
/// end on a fixed body, an end piece at the free end; returns (world, end body, end point at rest).
fn clamped_chain(beam: &PlacedBeam) -> (LancetWorld, RigidBodyHandle, Point2<f64>) {
    let step = StepSettings { dt_s: 0.1e-6, substeps: 1, length_unit_um: 100.0, pgs_iterations: 4 };
    let mut world = LancetWorld::new(step).unwrap();
    let rho = 2.329e-3;
    let end = beam.point_um(beam.length_um());
    let stations = microlancet::cm::beam::joint_stations_um(beam.length_um(), beam.flexure.segments, beam.flexure.discretisation);
    let last = beam.point_um(stations.last().unwrap().0);
    let mut bodies = vec![
        ChainBody { role: BodyRole::Frame, mass: bar_mass(Point2::origin(), Point2::new(1.0, 0.0), 1.0, 1.0, 0.0), parent_joint: None },
        ChainBody { role: BodyRole::A0End, mass: bar_mass(last, end, W_UM, T_UM, rho), parent_joint: None },
    ];
    let mut joints = Vec::new();
    add_chain(beam, 0, 1, rho, &mut bodies, &mut joints);
    let ground = world.bodies.insert(RigidBodyBuilder::fixed().build());
    let handles: Vec<RigidBodyHandle> = std::iter::once(ground).chain(bodies[1..].iter().map(|b| dynamic(&mut world, &Pose::identity(), &b.mass))).collect();
    insert_chain_joints(&mut world, &bodies, &joints, &handles).unwrap();
    world.settle_setup();
    (world, handles[1], end)
}

/// Steps the chain under a force (µN) at its end point and a torque (µN·µm) with heavy velocity
/// damping until at rest; returns the end point's displacement (µm) and the end's rotation (rad).
fn rest_under(beam: &PlacedBeam, force_un: Vector2<f64>, torque_un_um: f64) -> (Vector2<f64>, f64) {
    let (mut world, end_body, end) = clamped_chain(beam);
    let com = world.bodies[end_body].position().translation;
    let lever = Vector::new(end.x, end.y) - com;
    let mb_handle = world.multibody_joints.iter().next().unwrap().0;
    for _ in 0..3000 {
        let rb = world.bodies.get_mut(end_body).unwrap();
        rb.reset_forces(true);
        rb.reset_torques(true);
        // A force at the end point is that force at the COM plus its moment about the COM.
        rb.add_force(Vector::new(force_un.x, force_un.y), true);
        rb.add_torque(torque_un_um + lever.perp_dot(Vector::new(force_un.x, force_un.y)), true);
        world.step();
        let (mb, _) = world.multibody_joints.get_mut(mb_handle).unwrap();
        mb.generalized_velocity_mut().scale_mut(0.5);
    }
    let p = *world.bodies[end_body].position();
    let moved = p.transform_point(Vector::new(end.x, end.y) - com);
    (Vector2::new(moved.x - end.x, moved.y - end.y), p.rotation.angle())
}

/// The chain's 3×3 end compliance by central differences of three small load cases, µm/mN,
/// 1/mN, rad/(mN·µm): ±1e-3 mN rotates the end by ~1e-4 rad, whose first-order change of the
/// lever arms (a 1e-4 relative effect) cancels between the two signs.
fn chain_compliance(beam: &PlacedBeam) -> Matrix3<f64> {
    let f_mn = 1e-3;
    let m_mn_um = f_mn * beam.length_um();
    let cases = [(Vector2::new(f_mn, 0.0), 0.0, f_mn), (Vector2::new(0.0, f_mn), 0.0, f_mn), (Vector2::zeros(), m_mn_um, m_mn_um)];
    let mut c = Matrix3::zeros();
    for (col, (f, m, scale)) in cases.into_iter().enumerate() {
        // mN → µN for Rapier.
        let (up, tp) = rest_under(beam, f * 1e3, m * 1e3);
        let (um, tm) = rest_under(beam, -f * 1e3, -m * 1e3);
        c.set_column(col, &(Vector3::new(up.x - um.x, up.y - um.y, tp - tm) / (2.0 * scale)));
    }
    c
}

#[test]
fn end_compliance_matches_castigliano_and_converges() {
    // Gauss placement (the default): the error falls faster than any power of n; at n = 2 it
    // is the 2-point rule's on the arc's sines and cosines, at n = 3 below 0.5 % for a 90° arc.
    let exact90 = castigliano(90.0);
    let gauss: Vec<(usize, f64)> = [1, 2, 3, 4, 6].iter().map(|&n| (n, compliance_error(&chain_compliance(&arc(90.0, n, Discretisation::Gauss)), &exact90))).collect();
    println!("Gauss, 90° arc: {gauss:?}");
    let err = |n: usize| gauss.iter().find(|(m, _)| *m == n).unwrap().1;
    assert!(err(3) < 5e-3, "n = 3 Gauss: {}", err(3));
    assert!(err(4) < 1e-3 && err(6) < 2e-4, "{gauss:?}");
    // Spectral convergence: each added node cuts the error by more than 5×.
    assert!(err(2) / err(3) > 5.0 && err(3) / err(4) > 5.0, "{gauss:?}");
    // Midpoint placement (the literal E I/(L/n) at element midpoints): O(n⁻²), the error
    // quartering when n doubles (ratio within [3.5, 4.5] from n = 4 on).
    let mid: Vec<(usize, f64)> = [4, 8, 16].iter().map(|&n| (n, compliance_error(&chain_compliance(&arc(90.0, n, Discretisation::Midpoint)), &exact90))).collect();
    println!("midpoint, 90° arc: {mid:?}");
    for w in mid.windows(2) {
        let ratio = w[0].1 / w[1].1;
        assert!((3.5..4.5).contains(&ratio), "midpoint rate {ratio} from {mid:?}");
    }
    assert!(mid[2].1 < 5e-3, "{mid:?}");
    // A half circle needs one node more for the same 0.5 %.
    let exact180 = castigliano(180.0);
    let e180 = compliance_error(&chain_compliance(&arc(180.0, 4, Discretisation::Gauss)), &exact180);
    assert!(e180 < 5e-3, "180° arc, n = 4: {e180}");
}

/// Tip error of the chain under the end couple that turns its end by `turn_rad`, relative to the
/// exact elastica's tip displacement.
fn elastica_error(phi_deg: f64, n: usize, turn_rad: f64) -> f64 {
    // A pure end couple M keeps N = 0 and adds M/(EI) to every section's curvature: the bent
    // beam is again a circular arc. Its tangent turns as α(s) = α₀ + κ s with κ = −1/R + M/(EI)
    // (the arc runs clockwise from its first end), so its tip sits at
    // p(0) + [sin(α₀ + κL) − sin α₀, cos α₀ − cos(α₀ + κL)]/κ.
    let ei = E * T_UM * W_UM.powi(3) / 12.0;
    let beam = arc(phi_deg, n, Discretisation::Gauss);
    let l = beam.length_um();
    let m_mn_um = turn_rad * ei / l;
    let kappa = -1.0 / R_UM + m_mn_um / ei;
    let t0 = beam.tangent(0.0);
    let alpha0 = t0.y.atan2(t0.x);
    let p0 = beam.point_um(0.0);
    let exact = p0 + Vector2::new((alpha0 + kappa * l).sin() - alpha0.sin(), alpha0.cos() - (alpha0 + kappa * l).cos()) / kappa;
    let exact_disp = exact - beam.point_um(l);
    let (u, th) = rest_under(&beam, Vector2::zeros(), m_mn_um * 1e3);
    assert!((th - turn_rad).abs() < 1e-6, "the end turns by M L/(EI) exactly: {th}");
    (u - exact_disp).norm() / exact_disp.norm()
}

#[test]
fn end_moment_bends_the_arc_into_the_exact_circle() {
    // A large deflection: a further 1 rad of bending (57°). The chain's rigid segments cut the
    // circle's corners, an O(n⁻²) error (the error quarters when n doubles, ratio in [3.3, 4.5]).
    let (e6, e12) = (elastica_error(90.0, 6, 1.0), elastica_error(90.0, 12, 1.0));
    println!("90° arc turned 1 rad: n = 6 {e6:.2e}, n = 12 {e12:.2e}");
    assert!(e6 < 5e-3 && (3.3..4.5).contains(&(e6 / e12)), "{e6} {e12}");
    let e180 = elastica_error(180.0, 6, 1.0);
    assert!(e180 < 5e-3, "180° arc: {e180}");
    // The mechanism's hinges turn by ≤ 0.3 rad at F_m = 5.4 mN: there the default three Gauss
    // joints are within 0.5 % too (their linear error, 0.46 %, dominates).
    let e3 = elastica_error(90.0, 3, 0.3);
    println!("90° arc turned 0.3 rad, n = 3: {e3:.2e}");
    assert!(e3 < 5e-3, "{e3}");
}
