//! The seed's Tables 1, 3 and 4 beside this model's values. Run: `cargo run --example paper_tables`.
//!
//! The FEA numbers are the paper's; ours come from the PRBM and from the compliant mechanism (CM,
//! the flexures as curved beams). No parameter is tuned to an FEA number: k is either the seed's
//! eq. (1) value or identified by the ISA from the one (F_m, u) pair the seed prints, and the CM's
//! beams are documented assumptions with eq. (1) k = 5.65e-7 N·m/rad. The last table runs several
//! plausible beam geometries with that same k, to show how much each CM number depends on them.

use std::path::Path;

use microlancet::cm::energy::{evaluate, k_fea, secant_rho, seed_kfea_forces_mn};
use microlancet::cm::modes::cm_modes_hz;
use microlancet::cm::statics::{solve, Loads};
use microlancet::cm::CmModel;
use microlancet::design::{Design, PAPER_DESIGN_TOML};
use microlancet::kinematics::Linkage;
use microlancet::sim::LancetConfig;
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
    cm_tables()
}

/// The CM's numbers for one beam geometry.
struct CmNumbers {
    rho: f64,
    tip_y_um: f64,
    du_um: f64,
    iso_du_um: f64,
    iso_tip_y_um: f64,
    k_fea: f64,
    stress_mpa: f64,
    stress_hinge: &'static str,
    modes_hz: Vec<f64>,
}

fn cm_numbers(design: Design) -> Result<CmNumbers, Box<dyn std::error::Error>> {
    let l = Linkage::new(design)?;
    let m = CmModel::new(&l, &l.design.flexures, &LancetConfig::default())?;
    let row1 = evaluate(&l, &m, &solve(&m, Loads::force(1.2), None)?)?;
    let iso = evaluate(&l, &m, &solve(&m, Loads::force(1.2).with_tip_force(Vector2::new(0.0, 0.41)), None)?)?;
    let st = evaluate(&l, &m, &solve(&m, Loads::force(5.4), None)?)?;
    let (h, stress) = st.stress_mpa.iter().enumerate().fold((0, 0.0f64), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
    Ok(CmNumbers {
        rho: secant_rho(&row1).unwrap_or(0.0),
        tip_y_um: row1.tip_disp_um[1],
        du_um: row1.du_um,
        iso_du_um: iso.du_um,
        iso_tip_y_um: iso.tip_disp_um[1],
        k_fea: k_fea(&m, &seed_kfea_forces_mn())?.0,
        stress_mpa: stress,
        stress_hinge: microlancet::design::flexures::HINGE_NAMES[h],
        modes_hz: cm_modes_hz(&m, 3)?,
    })
}

/// The paper design with its `[flexures]` table replaced.
fn with_flexures(table: &str) -> Result<Design, Box<dyn std::error::Error>> {
    let base = PAPER_DESIGN_TOML.split("\n[flexures]").next().ok_or("no [flexures] table")?;
    Ok(Design::from_toml_str(&format!("{base}\n[flexures]\n{table}\n"), Path::new("<paper_tables>"))?)
}

fn cm_tables() -> Result<(), Box<dyn std::error::Error>> {
    // The PRBM under the same forces, for the CM column's neighbour.
    let l = Linkage::paper();
    let k = l.design.hinges.k_mn_um_per_rad;
    let du_prbm = equilibrium_displacement(&l, 1.2, k, Vector2::zeros(), HingeSet::Six)?.ok_or("no equilibrium")?;
    let tip_prbm = (l.tip(du_prbm)? - l.tip(0.0)?).y;
    let cm = cm_numbers(Design::paper())?;
    println!("\nCompliant mechanism (default beams: 90 deg arcs, R = 58.3451 um, w = 5 um, eq.(1) k = 5.65e-7 N m/rad), force-driven as the FEA:");
    println!("  Table 3 row 1, F_m = 1.2 mN: seed FEA u = -3.71 um, u_OUT = -11.06 um, rho 0.34 | PRBM (6 hinges) u = {du_prbm:+.3}, u_OUT = {tip_prbm:+.3} um | CM u = {:+.3} um, u_OUT = {:+.3} um, rho = |du|/|dN| = {:.3}", cm.du_um, cm.tip_y_um, cm.rho);
    println!("  Table 3 row 2, + 0.41 mN on the tip: seed FEA u = 0.06, u_OUT = +2.46 um | CM u = {:+.3} um, u_OUT = {:+.3} um", cm.iso_du_um, cm.iso_tip_y_um);
    println!("  k_FEA (section 3, 20 forces 0.1-5.4 mN): seed 6.80e-7 | CM {:.3e} N m/rad", cm.k_fea);
    println!("  peak stress at 5.4 mN: seed FEA up to 2 GPa | CM {:.0} MPa at hinge {} (no stress concentration; x2 with DRIE scallops)", cm.stress_mpa, cm.stress_hinge);
    println!("  first modes: CM {:.0?} Hz; PRBM one mode", cm.modes_hz);
    // Sensitivity: plausible beams with the same eq. (1) k = E t w^3 / (12 L) = 5.65e-7 N m/rad.
    let common = "thickness_um = 30.0\nyoungs_modulus_MPa = 165700.0\nlink_width_um = 20.0";
    let cases: [(&str, String); 6] = [
        ("90 deg arc, w 5 (default)", format!("{common}\nwidth_um = 5.0\nradius_um = 58.3451\nsubtended_angle_deg = 90.0\nsegments = 3")),
        ("180 deg arc, w 5", format!("{common}\nwidth_um = 5.0\nradius_um = 29.17254\nsubtended_angle_deg = 180.0\nsegments = 4")),
        ("straight, w 5", format!("{common}\nwidth_um = 5.0\nlength_um = 91.6482\nsegments = 3")),
        ("90 deg arc, w 4", format!("{common}\nwidth_um = 4.0\nradius_um = 29.8728\nsubtended_angle_deg = 90.0\nsegments = 3")),
        ("90 deg arc, bulge outside", format!("{common}\nwidth_um = 5.0\nradius_um = 58.3451\nsubtended_angle_deg = 90.0\nsegments = 3\nbulge = \"outside\"")),
        ("90 deg arc, turned 90 deg", format!("{common}\nwidth_um = 5.0\nradius_um = 58.3451\nsubtended_angle_deg = 90.0\nsegments = 3\norientation_deg = 90.0")),
    ];
    println!("\nSensitivity to the assumed beams (all with eq.(1) k = 5.65e-7 N m/rad):");
    println!("  {:<28} {:>7} {:>11} {:>11} {:>12} {:>15} {:>10}", "geometry", "rho", "u_OUT [um]", "iso [um]", "k_FEA", "sigma max", "f1 [kHz]");
    for (name, table) in cases {
        let d = with_flexures(&table)?;
        let k1 = d.flexures.hinges[0].eq1_stiffness_mn_um_per_rad();
        let c = cm_numbers(d)?;
        println!(
            "  {:<28} {:>7.3} {:>11.3} {:>11.3} {:>12.3e} {:>9.0} MPa {:<2} {:>9.2}  (eq.1 k {:.4e})",
            name,
            c.rho,
            c.tip_y_um,
            c.iso_tip_y_um,
            c.k_fea,
            c.stress_mpa,
            c.stress_hinge,
            c.modes_hz[0] * 1e-3,
            mn_um_to_nm_per_rad(k1)
        );
    }
    Ok(())
}
