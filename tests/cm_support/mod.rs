//! Shared builders of the compliant-mechanism tests.

use microlancet::cm::chain::{ChainPose, CmModel, LINK_BODIES};
use microlancet::cm::statics::{solve, CmSolution, Loads};
use microlancet::design::{BeamShape, Bulge, Discretisation, Flexure, Flexures};
use microlancet::kinematics::Linkage;
use microlancet::sim::LancetConfig;

/// Six 90° arcs of length `length_um` whose width keeps E t w³/(12 L) (eq. 1) at the design's k:
/// as L → 0 the CM tends to the PRBM at the same stiffness.
pub fn arcs_at_design_k(linkage: &Linkage, length_um: f64) -> Flexures {
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let (e, t) = (165.7, 30.0); // mN/µm², µm
    let w = (12.0 * k * length_um / (e * t)).cbrt();
    let phi = std::f64::consts::FRAC_PI_2;
    let f = Flexure {
        width_um: w,
        thickness_um: t,
        youngs_modulus_mpa: e * 1e3,
        shape: BeamShape::Arc { radius_um: length_um / phi, subtended_angle_rad: phi },
        orientation_rad: 0.0,
        bulge: Bulge::Corner,
        segments: 3,
        discretisation: Discretisation::Gauss,
        stress_concentration: 1.0,
    };
    assert!((f.eq1_stiffness_mn_um_per_rad() / k - 1.0).abs() < 1e-12);
    Flexures { link_width_um: 20.0, hinges: [f; 6], from_file: false }
}

/// The paper design and its compliant mechanism with the bundled `[flexures]`.
pub fn paper_model() -> (Linkage, CmModel) {
    let linkage = Linkage::paper();
    let model = CmModel::new(&linkage, &linkage.design.flexures, &LancetConfig::default()).expect("the paper's CM assembles");
    (linkage, model)
}

/// The input work ∫₀^Δu F_m d(−u) along the displacement-driven static path, composite Simpson over
/// `intervals` (even) intervals, nJ: the strain energy by energy balance, without ½ qᵀKq. Its error
/// falls as h⁴ (cm_energy: 5.4e-9 of U at 32 intervals over 20 µm).
pub fn input_work_nj(model: &CmModel, du_um: f64, intervals: usize) -> f64 {
    assert!(intervals >= 2 && intervals % 2 == 0);
    let h = du_um / intervals as f64;
    let mut prev: Option<CmSolution> = None;
    let mut sum = 0.0;
    for i in 0..=intervals {
        let sol = solve(model, Loads::displacement(h * i as f64), prev.as_ref()).expect("static solve");
        let w = if i == 0 || i == intervals {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * sol.input_force_mn;
        prev = Some(sol);
    }
    -sum * h / 3.0
}

/// The links' relative rotations from neutral, read off the bodies' angles, rad, order
/// [M0 frame–2, M 2–3, F 3–4, A 4–6, A0 6–frame, B 4–slider].
pub fn link_rotations_rad(pose: &ChainPose) -> [f64; 6] {
    let phi = |i: usize| pose.angle(LINK_BODIES[i]);
    let (p2, p3, p4, p6, p5) = (phi(0), phi(1), phi(2), phi(3), phi(4));
    [p2, p3 - p2, p4 - p3, p6 - p4, -p6, p4 - p5]
}

/// One sample of the seed's stiffness procedure (section 3, eq. 6).
#[derive(Debug, Clone, Copy)]
pub struct KSample {
    /// Cable force, mN.
    pub force_mn: f64,
    /// Δu it reaches, µm.
    pub du_um: f64,
    /// 2 U / Σ Δθ², N·m/rad, with U the input work.
    pub k_nm_per_rad: f64,
}

/// The seed's k_FEA at each of its 20 forces 0.1-5.4 mN (equally spaced): 2 U / Σ Δθ² with U the
/// input work up to the force-driven solve's Δu and Δθ the links' rotations there.
pub fn k_fea_by_work(model: &CmModel) -> Vec<KSample> {
    let mut prev: Option<CmSolution> = None;
    (0..20)
        .map(|i| {
            let force_mn = 0.1 + (5.4 - 0.1) * f64::from(i) / 19.0;
            let sol = solve(model, Loads::force(force_mn), prev.as_ref()).expect("force-driven solve");
            let sum_sq: f64 = link_rotations_rad(&model.forward(&sol.q)).iter().map(|t| t * t).sum();
            let u_nj = input_work_nj(model, sol.du_um, 16);
            let du_um = sol.du_um;
            prev = Some(sol);
            // mN·µm = 1e-9 N·m.
            KSample { force_mn, du_um, k_nm_per_rad: 2.0 * u_nj / sum_sq * 1e-9 }
        })
        .collect()
}

/// The mean of [`k_fea_by_work`], N·m/rad.
pub fn mean_k_nm_per_rad(samples: &[KSample]) -> f64 {
    samples.iter().map(|s| s.k_nm_per_rad).sum::<f64>() / samples.len() as f64
}

/// The Δu at which the displacement-driven static solve needs cable force `force_mn`, by
/// bisection on its multiplier (independent of the force-driven solve), µm.
pub fn du_at_force_um(model: &CmModel, force_mn: f64) -> f64 {
    let (mut lo, mut hi) = (-30.0_f64, 0.0_f64); // F(lo) > force_mn > F(hi) = 0
    let f = |du: f64| solve(model, Loads::displacement(du), None).expect("static solve").input_force_mn;
    assert!(f(lo) > force_mn);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > force_mn {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
