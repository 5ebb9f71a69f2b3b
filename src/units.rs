//! Units at the boundaries and inside.
//!
//! Files and the command line speak µm, mN, N·m/rad, MPa, Hz, deg. Two internal unit systems:
//!
//! * the analytic core (topology → kinematics → statics → energy) works in **µm, mN, rad**, so a
//!   torsional stiffness is in mN·µm/rad (1 mN·µm/rad = 1e-9 N·m/rad) and an energy in
//!   mN·µm = nJ;
//! * the Rapier world works in **µm, ng, µs**: force in ng·µm/µs² = µN, torque in µN·µm,
//!   stiffness in µN·µm/rad (1 µN·µm/rad = 1e-12 N·m/rad), density in ng/µm³.
//!
//! Every conversion goes through a named function here, so that no bare factor appears elsewhere.

/// N·m/rad → mN·µm/rad (analytic core stiffness).
pub const fn nm_per_rad_to_mn_um(k_nm_per_rad: f64) -> f64 {
    k_nm_per_rad * 1e9
}

/// mN·µm/rad → N·m/rad.
pub const fn mn_um_to_nm_per_rad(k_mn_um: f64) -> f64 {
    k_mn_um * 1e-9
}

/// N·m/rad → µN·µm/rad (Rapier stiffness).
pub const fn nm_per_rad_to_un_um(k_nm_per_rad: f64) -> f64 {
    k_nm_per_rad * 1e12
}

/// mN → µN (Rapier force).
pub const fn mn_to_un(f_mn: f64) -> f64 {
    f_mn * 1e3
}

/// µN → mN.
pub const fn un_to_mn(f_un: f64) -> f64 {
    f_un * 1e-3
}

/// MPa → mN/µm² (1 MPa = 1 N/mm² = 1e-3 mN/µm²).
pub const fn mpa_to_mn_per_um2(s_mpa: f64) -> f64 {
    s_mpa * 1e-3
}

/// mN/µm² → MPa.
pub const fn mn_per_um2_to_mpa(s: f64) -> f64 {
    s * 1e3
}

/// MPa → kPa.
pub const fn mpa_to_kpa(s_mpa: f64) -> f64 {
    s_mpa * 1e3
}

/// kPa per mmHg: 1 mmHg = 101.325 kPa / 760 (the conventional millimetre of mercury).
pub const KPA_PER_MMHG: f64 = 101.325 / 760.0;

/// mmHg → kPa.
pub const fn mmhg_to_kpa(p_mmhg: f64) -> f64 {
    p_mmhg * KPA_PER_MMHG
}

/// kPa → MPa.
pub const fn kpa_to_mpa(s_kpa: f64) -> f64 {
    s_kpa * 1e-3
}

/// Beats per minute → beats per second (Hz).
pub const fn bpm_to_hz(rate_bpm: f64) -> f64 {
    rate_bpm / 60.0
}

/// mg → ng.
pub const fn mg_to_ng(m_mg: f64) -> f64 {
    m_mg * 1e6
}

/// N/m → µN/µm (the same number: 1 N/m = 1e6 µN / 1e6 µm).
pub const fn n_per_m_to_un_per_um(k_n_per_m: f64) -> f64 {
    k_n_per_m
}

/// mm³ per minute from µm³ per second (1 mm³ = 1e9 µm³).
pub const fn um3_per_s_to_mm3_per_min(rate: f64) -> f64 {
    rate * 60.0 * 1e-9
}

/// J/m² → mN/µm (toughness times a width gives a force: 1 J/m² = 1 N/m = 1e-3 mN/µm).
pub const fn j_per_m2_to_mn_per_um(g_j_per_m2: f64) -> f64 {
    g_j_per_m2 * 1e-3
}

/// kg/m³ → ng/µm³ (1 kg/m³ = 1e12 ng / 1e18 µm³).
pub const fn kg_per_m3_to_ng_per_um3(rho: f64) -> f64 {
    rho * 1e-6
}

/// s → µs.
pub const fn s_to_us(t_s: f64) -> f64 {
    t_s * 1e6
}

/// µs → s.
pub const fn us_to_s(t_us: f64) -> f64 {
    t_us * 1e-6
}

// --- The deformable plaque (`crate::plaque`): µm, ng, µs, µN inside. ---

/// MPa → µN/µm² (1 MPa = 1 N/mm² = 1 µN/µm²), the plaque solid's stress unit.
pub const fn mpa_to_un_per_um2(s_mpa: f64) -> f64 {
    s_mpa
}

/// µN/µm² → kPa (1 µN/µm² = 1 MPa = 1000 kPa).
pub const fn un_per_um2_to_kpa(s: f64) -> f64 {
    s * 1e3
}

/// J/m² → µN/µm (a fracture energy is a force per unit crack front: 1 J/m² = 1 N/m = 1 µN/µm).
pub const fn j_per_m2_to_un_per_um(g_j_per_m2: f64) -> f64 {
    g_j_per_m2
}

/// µN·µm (the energy unit of Rapier and of the plaque solid, 1e-12 J = 1 pJ) → nJ.
pub const fn un_um_to_nj(e_un_um: f64) -> f64 {
    e_un_um * 1e-3
}

/// nJ → µN·µm.
pub const fn nj_to_un_um(e_nj: f64) -> f64 {
    e_nj * 1e3
}

/// µN·µm (torque) → mN·µm.
pub const fn un_um_to_mn_um(t_un_um: f64) -> f64 {
    t_un_um * 1e-3
}

/// Silicon density used for the link masses, kg/m³ (seed, Table 2).
pub const SILICON_DENSITY_KG_PER_M3: f64 = 2329.0;

/// Out-of-plane thickness of the device layer, µm (seed, section 2.13).
pub const DEVICE_THICKNESS_UM: f64 = 30.0;

/// Young's modulus E11 of Si \[100\] used for beam stiffness, MPa (seed, Table 2: 165.7 GPa).
pub const SILICON_YOUNGS_MODULUS_MPA: f64 = 165_700.0;
