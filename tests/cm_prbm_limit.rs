//! PRBM limit of the compliant mechanism: shrinking every beam at fixed eq. (1) stiffness k = E I/L (w ∝ L^(1/3)), the CM's tip path and input force converge to the PRBM's closed form (`kinematics`, `statics`), the error falling at least as fast as L^(2/3).

use crate::cm_support;

use microlancet::cm::chain::CmModel;
use microlancet::cm::statics::{solve, tip_um, Loads};
use microlancet::kinematics::Linkage;
use microlancet::sim::LancetConfig;
use microlancet::statics::{virtual_work_input_force, HingeSet};
use nalgebra::Vector2;

/// Largest tip error (µm) and relative input-force error against the PRBM over Δu ∈ {−2, −10, −20} µm.
fn errors(linkage: &Linkage, length_um: f64) -> (f64, f64) {
    let model = CmModel::new(linkage, &cm_support::arcs_at_design_k(linkage, length_um), &LancetConfig::default()).unwrap();
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let (mut tip_err, mut force_err) = (0.0f64, 0.0f64);
    let mut prev = None;
    for du in [-2.0, -10.0, -20.0] {
        let sol = solve(&model, Loads::displacement(du), prev.as_ref()).unwrap();
        let tip = tip_um(&model, &model.forward(&sol.q));
        tip_err = tip_err.max((tip - linkage.tip(du).unwrap()).norm());
        let f_prbm = virtual_work_input_force(linkage, du, k, Vector2::zeros(), HingeSet::Six).unwrap();
        force_err = force_err.max((sol.input_force_mn / f_prbm - 1.0).abs());
        prev = Some(sol);
    }
    (tip_err, force_err)
}

#[test]
fn cm_converges_to_the_prbm_as_the_beams_shrink() {
    let linkage = Linkage::paper();
    let lengths = [91.65, 30.0, 10.0, 3.0];
    let errs: Vec<(f64, f64)> = lengths.iter().map(|&l| errors(&linkage, l)).collect();
    for (l, (t, f)) in lengths.iter().zip(&errs) {
        println!("L = {l:>6} µm: tip error {t:.4e} µm, force error {f:.4e}");
    }
    // The beam's own compliance goes as L²/k laterally and L/(E t w) ∝ L^(2/3) axially; the
    // drift under pure bending as L θ². Each threefold shortening must cut both errors by at
    // least 3^(2/3) ≈ 2.08.
    for w in errs.windows(2) {
        assert!(w[0].0 / w[1].0 > 2.08 && w[0].1 / w[1].1 > 2.08, "{errs:?}");
    }
    let (tip, force) = errs[3];
    assert!(tip < 0.05 && force < 2e-3, "at L = 3 µm: tip {tip} µm, force {force}");
}
