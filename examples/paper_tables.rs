//! The seed's Tables 1, 3 and 4 beside this model's values. Run: `cargo run --example paper_tables`.
//!
//! The FEA numbers are the paper's; ours come from the PRBM alone. No parameter is tuned to an
//! FEA number: k is either the seed's eq. (1) value or identified by the ISA from the one
//! (F_m, u) pair the seed prints.

use microlancet::kinematics::Linkage;
use microlancet::statics::{equilibrium_displacement, inverse_static_stiffness, HingeSet};
use microlancet::units::{mn_um_to_nm_per_rad, nm_per_rad_to_mn_um};
use nalgebra::Vector2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let l = Linkage::paper();
    let d = &l.design;
    println!("Table 1 (geometry): zeta from sides = {:.3} deg (printed 57.9 deg); p synthesised = {:.3} um", d.zeta_rad.to_degrees(), l.p_um);

    // Table 3, row 1: F_m = 1.2 mN, u = -3.71 um (FEA), u_OUT = -11.06 um, rho = 0.34.
    let (f_m, du) = (1.2, -3.71);
    let tip0 = l.tip(0.0)?;
    let disp = l.tip(du)? - tip0;
    let rho_k = du.abs() / disp.norm();
    println!("\nTable 3, row 1 (F_m = 1.2 mN, FEA u = -3.71 um):");
    println!("  u_OUT  : seed FEA -11.06 um | PRBM at du = -3.71 um: {:+.3} um along y ({:+.3} um along x)", disp.y, disp.x);
    println!("  rho    : seed FEA 0.34      | PRBM |du|/|dN| = {:.4}, rho_k(0) = {:.4}", rho_k, l.rho_k(0.0)?);

    // Table 4: k from eq. (1), ISA, FEA.
    let isa5 = inverse_static_stiffness(&l, du, f_m, Vector2::zeros(), HingeSet::Five)?;
    let isa6 = inverse_static_stiffness(&l, du, f_m, Vector2::zeros(), HingeSet::Six)?;
    println!(
        "\nTable 4 (k, 1e-7 N m/rad): eq.(1) 5.65 (input) | seed ISA 6.07 | ours ISA, 5 hinges {:.3}, 6 hinges {:.3} | seed FEA 6.80",
        mn_um_to_nm_per_rad(isa5.k_mn_um_per_rad) * 1e7,
        mn_um_to_nm_per_rad(isa6.k_mn_um_per_rad) * 1e7
    );

    // Table 3, row 2: F_m = 1.2 mN with F_OUT = 0.41 mN on the tip along +y; FEA u = 0.06 um, u_OUT = 2.46 um.
    let k = isa5.k_mn_um_per_rad;
    let du2 = equilibrium_displacement(&l, f_m, k, Vector2::new(0.0, 0.41), HingeSet::Five)?.ok_or("no equilibrium")?;
    let disp2 = l.tip(du2)? - tip0;
    println!("\nTable 3, row 2 (F_m = 1.2 mN, F_OUT = 0.41 mN along +y, k = ISA 5-hinge value):");
    println!("  u      : seed FEA 0.06 um  | PRBM {du2:+.3} um");
    println!("  u_OUT  : seed FEA 2.46 um  | PRBM {:+.3} um (rigid links: the tip can only move with the slider)", disp2.y);

    // Figure 17: 0.8 % path deviation at du = -20 um, relative to |M0N|.
    let p20 = l.pose(-20.0)?;
    println!(
        "\nFigure 17: at du = -20 um the PRBM tip moved by ({:+.3}, {:+.3}) um; |M0N| = {:.2} um, so the seed's 0.8 % deviation is {:.2} um of FEA-vs-PRBM difference.",
        (p20.n - tip0).x,
        (p20.n - tip0).y,
        (p20.n - p20.m0).norm(),
        0.008 * (p20.n - p20.m0).norm()
    );
    println!("\nWith k = 5.65e-7 N m/rad: eq.(1) k in core units = {:.1} mN um/rad", nm_per_rad_to_mn_um(5.65e-7));
    Ok(())
}
