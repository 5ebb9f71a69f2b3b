//! The synthesis reaches a target ρ_k at u0 while the tip velocity stays parallel to the wall,
//! checked by finite differences of the resulting design's tip path.

use microlancet::design::Design;
use microlancet::kinematics::Linkage;
use microlancet::synthesis::{synthesise_mechanical_advantage, FreeParameter};

#[test]
fn synthesis_reaches_the_target_mechanical_advantage() {
    let start = Design::paper();
    let free = [FreeParameter::A, FreeParameter::HB];
    for target in [0.28, 0.32] {
        let s = synthesise_mechanical_advantage(&start, &free, target, 50).unwrap();
        assert!(s.residual_rho.abs() < 1e-9, "ρ_k residual {}", s.residual_rho);
        assert!(s.residual_wall_angle_rad.abs() < 1e-9);
        // Independently: |du| / |dN| by central differences on the synthesised linkage.
        let l: &Linkage = &s.linkage;
        let h = 1e-4;
        let dn = l.tip(h).unwrap() - l.tip(-h).unwrap();
        assert!((2.0 * h / dn.norm() - target).abs() < 1e-6, "FD ρ_k {}", 2.0 * h / dn.norm());
        assert!(dn.x.abs() < 1e-6 * dn.y.abs(), "v_N not parallel to the wall: {dn:?}");
        // Only the free parameters moved.
        assert_eq!((l.design.c_um, l.design.d_um, l.design.g_um), (start.c_um, start.d_um, start.g_um));
    }
    assert!(FreeParameter::parse("h_a").is_some() && FreeParameter::parse("zeta").is_none());
}
