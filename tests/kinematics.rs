//! The closed-form position analysis closes both loops, follows one branch, and its rates and
//! accelerations match finite differences of the positions; the seed's printed formulas are
//! checked term by term against independent computations.

use microlancet::kinematics::{cross, instant_centre_p31, instant_centre_p41, loop_i_discriminant, wrap, Linkage, MovingLink};
use nalgebra::{Point2, Vector2};

fn interior_samples(l: &Linkage, n: usize) -> Vec<f64> {
    let (lo, hi) = (l.range.du_min_um, l.range.du_max_um);
    let pad = 1e-3 * (hi - lo);
    (0..n).map(|i| lo + pad + (hi - lo - 2.0 * pad) * i as f64 / (n - 1) as f64).collect()
}

#[test]
fn closure_residuals_vanish_over_the_assembling_range() {
    let l = Linkage::paper();
    for du in interior_samples(&l, 2001) {
        let pose = l.pose(du).unwrap();
        for r in l.closure_residuals_um(&pose) {
            assert!(r < 1e-9, "closure residual {r} µm at Δu = {du}");
        }
        assert!(((pose.m - pose.m0).norm() - l.design.a_um).abs() < 1e-9);
        assert!(((pose.f - pose.m).norm() - l.design.b_um).abs() < 1e-9);
        assert!(((pose.a - pose.b).norm() - l.design.d_um).abs() < 1e-9);
    }
}

#[test]
fn joint_a_matches_an_independent_circle_intersection() {
    // A is where the circle of radius d about B meets the circle of radius g about A0.
    let l = Linkage::paper();
    for du in [-20.0, -5.0, 0.0, 3.0] {
        let pose = l.pose(du).unwrap();
        let (c0, r0, c1, r1) = (pose.b, l.design.d_um, pose.a0, l.design.g_um);
        let dist = (c1 - c0).norm();
        let along = (r0 * r0 - r1 * r1 + dist * dist) / (2.0 * dist);
        let h = (r0 * r0 - along * along).sqrt();
        let e = (c1 - c0) / dist;
        let base = c0 + e * along;
        let cands = [base + Vector2::new(-e.y, e.x) * h, base - Vector2::new(-e.y, e.x) * h];
        let best = cands.iter().map(|p| (p - pose.a).norm()).fold(f64::INFINITY, f64::min);
        assert!(best < 1e-9, "A differs from the circle intersection by {best} µm");
    }
}

#[test]
fn the_branch_is_followed_continuously() {
    let l = Linkage::paper();
    // Away from the dead centres at the ends of the range, where the rates are unbounded.
    let (lo, hi) = (l.range.du_min_um + 2.0, l.range.du_max_um - 2.0);
    let samples: Vec<f64> = (0..4001).map(|i| lo + (hi - lo) * i as f64 / 4000.0).collect();
    let step = samples[1] - samples[0];
    let mut prev = l.pose(samples[0]).unwrap();
    for &du in &samples[1..] {
        let pose = l.pose(du).unwrap();
        // Each joint moves at most a few times the slider step (bounded velocity ratio).
        for (p, q) in [(pose.a, prev.a), (pose.f, prev.f), (pose.m, prev.m), (pose.n, prev.n)] {
            assert!((p - q).norm() < 50.0 * step, "jump of {} µm at Δu = {du}", (p - q).norm());
        }
        prev = pose;
    }
}

#[test]
fn outside_the_range_is_an_error_naming_the_limit_never_nan() {
    let l = Linkage::paper();
    for du in [l.range.du_max_um + 1.0, l.range.du_min_um - 1.0, f64::NAN, f64::INFINITY] {
        let err = l.pose(du).unwrap_err().to_string();
        assert!(err.contains("assemble") || err.contains("non-finite"), "{err}");
    }
    let msg = l.pose(l.range.du_max_um + 1.0).unwrap_err().to_string();
    assert!(msg.contains(&format!("{:.4}", l.range.du_max_um)), "{msg}");
}

fn angles_vec(l: &Linkage, du: f64) -> [f64; 4] {
    let a = l.pose(du).unwrap().angles;
    [a.alpha, a.beta, a.gamma, a.delta]
}

#[test]
fn rates_match_central_differences() {
    let l = Linkage::paper();
    let h = 1e-5;
    for du in [-20.0, -12.5, -3.71, 0.0, 5.0, 15.0] {
        let r = l.rates(du, 1.0).unwrap();
        let (p, m) = (angles_vec(&l, du + h), angles_vec(&l, du - h));
        let fd: Vec<f64> = (0..4).map(|i| wrap(p[i] - m[i]) / (2.0 * h)).collect();
        for (got, want) in [r.alpha, r.beta, r.gamma, r.delta].iter().zip(&fd) {
            assert!((got - want).abs() < 1e-7 * want.abs().max(1e-3), "rate {got} vs FD {want} at Δu = {du}");
        }
        let v = l.tip_velocity(du, 1.0).unwrap();
        let fd_v = (l.tip(du + h).unwrap() - l.tip(du - h).unwrap()) / (2.0 * h);
        assert!((v - fd_v).norm() < 1e-6 * fd_v.norm(), "v_N {v:?} vs FD {fd_v:?}");
        // ρ_k = |du| / |dN| (eq. 32) from positions alone.
        let rho_fd = 1.0 / fd_v.norm();
        assert!((l.rho_k(du).unwrap() - rho_fd).abs() < 1e-6 * rho_fd);
        // Rates scale linearly with u̇.
        let v3 = l.tip_velocity(du, 3.0).unwrap();
        assert!((v3 - v * 3.0).norm() < 1e-12 * v3.norm());
    }
}

#[test]
fn accelerations_match_differences_of_the_rates() {
    let l = Linkage::paper();
    let h = 1e-5;
    for du in [-18.0, -3.71, 0.0, 10.0] {
        // With u̇ = 1 and ü = 0, θ̈ = d(θ̇)/du.
        let (_, acc) = l.accelerations(du, 1.0, 0.0).unwrap();
        let (rp, rm) = (l.rates(du + h, 1.0).unwrap(), l.rates(du - h, 1.0).unwrap());
        for (got, p, m) in [(acc.alpha, rp.alpha, rm.alpha), (acc.beta, rp.beta, rm.beta), (acc.gamma, rp.gamma, rm.gamma), (acc.delta, rp.delta, rm.delta)] {
            let want = (p - m) / (2.0 * h);
            assert!((got - want).abs() < 1e-6 * want.abs().max(1e-6), "θ̈ {got} vs FD {want} at Δu = {du}");
        }
        let a_n = l.tip_acceleration(du, 1.0, 0.0).unwrap();
        let fd = (l.tip_velocity(du + h, 1.0).unwrap() - l.tip_velocity(du - h, 1.0).unwrap()) / (2.0 * h);
        assert!((a_n - fd).norm() < 1e-6 * fd.norm().max(1e-6), "a_N {a_n:?} vs FD {fd:?}");
        // With ü ≠ 0 and u̇ = 0, a_N = ü · dN/du.
        let a_only = l.tip_acceleration(du, 0.0, 2.0).unwrap();
        assert!((a_only - l.tip_velocity(du, 1.0).unwrap() * 2.0).norm() < 1e-9);
    }
}

#[test]
fn printed_eqs_27_28_have_a_sign_typo() {
    // As printed: β̇ = (u̇ sin α + c δ̇ sin(δ − α + ζ)) / (b sin(α − β))                  (27)
    //             α̇ = −(u̇ sin β + c δ̇ sin(δ − β + ζ)) / (a sin(α − β))                 (28)
    // Both disagree with central differences of the closed-form angles; with the c δ̇ terms'
    // sign flipped (χ = δ + ζ + π, eq. 20) both agree. The rates here are written out from the
    // printed formulas, with the fixture's own δ̇ from central differences too, so neither side
    // uses `Linkage::rates`.
    let l = Linkage::paper();
    let (c, b, a_len, z) = (l.design.c_um, l.design.b_um, l.design.a_um, l.design.zeta_rad);
    let h = 1e-5;
    for du in [-18.0, -3.71, 0.0, 10.0] {
        let a = l.pose(du).unwrap().angles;
        let fd = |i: usize| wrap(angles_vec(&l, du + h)[i] - angles_vec(&l, du - h)[i]) / (2.0 * h);
        let (fd_alpha, fd_beta, fd_delta) = (fd(0), fd(1), fd(3));
        let den = (a.alpha - a.beta).sin();
        let beta_27 = |sign: f64| (a.alpha.sin() + sign * c * fd_delta * (a.delta - a.alpha + z).sin()) / (b * den);
        let alpha_28 = |sign: f64| -(a.beta.sin() + sign * c * fd_delta * (a.delta - a.beta + z).sin()) / (a_len * den);
        println!(
            "Δu = {du}: β̇ printed {:.6e}, corrected {:.6e}, FD {fd_beta:.6e}; α̇ printed {:.6e}, corrected {:.6e}, FD {fd_alpha:.6e}",
            beta_27(1.0),
            beta_27(-1.0),
            alpha_28(1.0),
            alpha_28(-1.0)
        );
        // Printed: off by tens of percent (measured at Δu = −3.71); corrected: to the differences'
        // own error (h² ≈ 1e-10 relative, plus rounding ~1e-11/h).
        assert!((beta_27(1.0) - fd_beta).abs() > 0.05 * fd_beta.abs(), "Δu = {du}: printed (27) unexpectedly agrees");
        assert!((alpha_28(1.0) - fd_alpha).abs() > 0.05 * fd_alpha.abs(), "Δu = {du}: printed (28) unexpectedly agrees");
        assert!((beta_27(-1.0) - fd_beta).abs() < 1e-6 * fd_beta.abs(), "Δu = {du}: corrected (27) {} vs FD {fd_beta}", beta_27(-1.0));
        assert!((alpha_28(-1.0) - fd_alpha).abs() < 1e-6 * fd_alpha.abs(), "Δu = {du}: corrected (28) {} vs FD {fd_alpha}", alpha_28(-1.0));
    }
    // Eq. (26) as printed is right.
    let a = l.pose(-3.71).unwrap().angles;
    let r = l.rates(-3.71, 1.0).unwrap();
    let printed_gamma = -(a.delta.sin()) / ((a.delta - a.gamma).sin() * l.design.g_um);
    assert!((printed_gamma - r.gamma).abs() < 1e-12);
}

#[test]
fn printed_radicands_of_eqs_18_and_21_equal_the_compact_forms() {
    let l = Linkage::paper();
    let dz = &l.design;
    for du in [-30.0, -3.71, 0.0, 12.0] {
        let u = dz.u0_um + du;
        let (d, g, h) = (dz.d_um, dz.g_um, dz.h_a_um);
        let printed18 = -d.powi(4) + 2.0 * d * d * g * g + 2.0 * d * d * h * h + 2.0 * d * d * u * u - g.powi(4) + 2.0 * g * g * h * h + 2.0 * g * g * u * u
            - h.powi(4)
            - 2.0 * h * h * u * u
            - u.powi(4);
        let compact = loop_i_discriminant(d, g, h, u);
        assert!((printed18 - compact).abs() < 1e-9 * printed18.abs());
        let chi = l.pose(du).unwrap().angles.chi;
        let (a, b, c, hb) = (dz.a_um, dz.b_um, dz.c_um, dz.h_b_um);
        let (cx, sx) = (chi.cos(), chi.sin());
        let b21 = 4.0 * c * c * cx * cx * u * u - a.powi(4) - b.powi(4) - c.powi(4) - hb.powi(4) - u.powi(4)
            + 2.0 * a * a * b * b
            + 2.0 * a * a * c * c
            + 2.0 * a * a * hb * hb
            + 2.0 * a * a * u * u;
        let b22 = 2.0 * b * b * c * c + 2.0 * b * b * hb * hb + 2.0 * b * b * u * u
            - 2.0 * c * c * hb * hb
            - 6.0 * c * c * u * u
            - 2.0 * hb * hb * u * u
            - 8.0 * cx * sx * c * c * hb * u;
        let b23 = -4.0 * cx * cx * c * c * hb * hb + 4.0 * cx * c.powi(3) * hb + 4.0 * cx * c * hb.powi(3) + 4.0 * sx * c.powi(3) * u + 4.0 * sx * c * u.powi(3);
        let b24 =
            4.0 * sx * c * hb * hb * u - 4.0 * cx * a * a * c * hb - 4.0 * cx * b * b * c * hb + 4.0 * cx * c * hb * u * u - 4.0 * sx * a * a * c * u - 4.0 * sx * b * b * c * u;
        let (wx, wy) = (hb - c * cx, u - c * sx);
        let w2 = wx * wx + wy * wy;
        let compact21 = 4.0 * b * b * w2 - (a * a - b * b - w2).powi(2);
        let printed21 = b21 + b22 + b23 + b24;
        assert!((printed21 - compact21).abs() < 1e-7 * printed21.abs().max(1.0), "{printed21} vs {compact21}");
    }
}

#[test]
fn instant_centres_reproduce_the_velocities() {
    let l = Linkage::paper();
    for du in [-15.0, 0.0, 8.0] {
        let pose = l.pose(du).unwrap();
        let r = l.rates(du, 1.0).unwrap();
        let p41 = instant_centre_p41(&pose).unwrap();
        let p31 = instant_centre_p31(&pose).unwrap();
        let omega_cross = |w: f64, p: Point2<f64>, c: Point2<f64>| Vector2::new(-(p - c).y, (p - c).x) * w;
        // Link 4 rotates at δ̇ about P41: B moves with the slider.
        assert!((omega_cross(r.delta, pose.b, p41) - Vector2::new(0.0, 1.0)).norm() < 1e-9);
        // Link 3 rotates at β̇ about P31: N moves at v_N (eq. 10).
        let v = l.tip_velocity(du, 1.0).unwrap();
        assert!((omega_cross(r.beta, pose.n, p31) - v).norm() < 1e-9 * v.norm());
    }
}

#[test]
fn synthesised_p_makes_the_neutral_tip_velocity_parallel_to_the_wall() {
    let l = Linkage::paper();
    assert!(l.p_synthesised && l.p_um > 0.0);
    let h = 1e-3;
    let dn = l.tip(h).unwrap() - l.tip(-h).unwrap();
    assert!(dn.x.abs() < 1e-6 * dn.y.abs(), "v_N not parallel to y: {dn:?}");
    let pose = l.pose(0.0).unwrap();
    assert!((instant_centre_p31(&pose).unwrap().y - pose.n.y).abs() < 1e-9);
}

#[test]
fn zeta_from_the_sides_closes_the_ternary_plate() {
    let l = Linkage::paper();
    let pose = l.pose(0.0).unwrap();
    let (bf, ba) = (pose.f - pose.b, pose.a - pose.b);
    let angle = cross(ba, bf).atan2(ba.dot(&bf));
    assert!((angle - l.design.zeta_rad).abs() < 1e-12);
    // Law of cosines by hand: cos ζ = (c² + d² − e²)/(2cd) = 37701.64 / 70802.68.
    assert!((l.design.zeta_rad.cos() - 37701.64 / 70802.68).abs() < 1e-12);
    // So ζ = acos(37701.64 / 70802.68) = 57.8262°, not Table 1's 57.9° (0.074° away: the sides
    // are kept, README); 5e-4° is the hand computation's rounding of the sides to 0.01 µm².
    assert!((l.design.zeta_rad.to_degrees() - 57.8262).abs() < 5e-4, "ζ = {}°", l.design.zeta_rad.to_degrees());
}

#[test]
fn batch_evaluation_matches_the_scalar_path_and_rejects_out_of_range() {
    let l = Linkage::paper();
    let du: Vec<f64> = (0..257).map(|i| -20.0 + 25.0 * i as f64 / 256.0).collect();
    let (mut x, mut y, mut r) = (vec![0.0; du.len()], vec![0.0; du.len()], vec![0.0; du.len()]);
    l.evaluate_batch(&du, &mut x, &mut y, &mut r).unwrap();
    for i in 0..du.len() {
        let n = l.tip(du[i]).unwrap();
        assert!((n.x - x[i]).abs() < 1e-9 && (n.y - y[i]).abs() < 1e-9);
        assert!((l.rho_k(du[i]).unwrap() - r[i]).abs() < 1e-12);
    }
    let mut bad = du.clone();
    bad[100] = l.range.du_max_um + 5.0;
    let err = l.evaluate_batch(&bad, &mut x, &mut y, &mut r).unwrap_err();
    assert!(err.to_string().contains("assemble"));
    assert!(x.iter().chain(&y).chain(&r).all(|v| v.is_finite()));
}

#[test]
fn point_velocities_agree_at_shared_joints_and_the_tip() {
    let l = Linkage::paper();
    let du = -6.0;
    let pose = l.pose(du).unwrap();
    let v = |link, p| l.point_velocity(du, link, p, 1.0).unwrap();
    assert!((v(MovingLink::Link3, pose.n) - l.tip_velocity(du, 1.0).unwrap()).norm() < 1e-12);
    assert!((v(MovingLink::Link3, pose.f) - v(MovingLink::Link4, pose.f)).norm() < 1e-9);
    assert!((v(MovingLink::Link2, pose.m) - v(MovingLink::Link3, pose.m)).norm() < 1e-9);
    assert!((v(MovingLink::Link4, pose.a) - v(MovingLink::Link6, pose.a)).norm() < 1e-9);
    assert!((v(MovingLink::Link4, pose.b) - v(MovingLink::Slider, pose.b)).norm() < 1e-12);
    // A point of link 3 by finite differences of its position in the link frame.
    let h = 1e-5;
    let q = |d: f64| {
        let p = l.pose(d).unwrap();
        let e = (p.f - p.m).normalize();
        p.m + e * 100.0 + Vector2::new(-e.y, e.x) * 7.0
    };
    let fd = (q(du + h) - q(du - h)) / (2.0 * h);
    let e = (pose.f - pose.m).normalize();
    let got = v(MovingLink::Link3, pose.m + e * 100.0 + Vector2::new(-e.y, e.x) * 7.0);
    assert!((got - fd).norm() < 1e-6 * fd.norm());
}
