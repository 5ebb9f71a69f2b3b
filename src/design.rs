//! Design parameters of the PRBM (seed Table 1) and of its flexure hinges, read from TOML.
//!
//! Layering: [`DesignFile`] mirrors the file and only parses; [`Design`] is validated, in the
//! analytic core's units (µm, rad, mN·µm/rad). Files speak µm, deg, N·m/rad, MPa.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{InputError, Location};
use crate::input::Plausible;
use crate::units;

pub mod flexures;

pub use flexures::{BeamShape, Bulge, Discretisation, Flexure, Flexures};

/// The seed's Table 1 design, as shipped in `scenes/paper-design.toml`.
pub const PAPER_DESIGN_TOML: &str = include_str!("../scenes/paper-design.toml");

/// Which root of a closed-form quadratic (eq. 18 or 21) is taken at the neutral pose u0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RootSign {
    /// The `+` sign in front of the square root.
    #[serde(rename = "+")]
    Plus,
    /// The `-` sign.
    #[serde(rename = "-")]
    Minus,
}

impl RootSign {
    /// +1 or -1.
    pub fn value(self) -> f64 {
        match self {
            RootSign::Plus => 1.0,
            RootSign::Minus => -1.0,
        }
    }
}

/// `[geometry]` table of a design file: the PRBM dimensions (seed eqs. 11-12, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryFile {
    /// M0M, µm.
    pub a_um: f64,
    /// MF, µm.
    pub b_um: f64,
    /// FB, µm.
    pub c_um: f64,
    /// BA, µm.
    pub d_um: f64,
    /// FA, µm.
    pub e_um: f64,
    /// AA0, µm.
    pub g_um: f64,
    /// x of A0 = (h_a, 0), µm.
    pub h_a_um: f64,
    /// M0 = (-h_b, 0), µm.
    pub h_b_um: f64,
    /// Neutral slider coordinate, B = (0, u0), µm.
    pub u0_um: f64,
    /// The angle FBA as printed in the seed (57.9 deg), kept only to report how far it is from
    /// the value the sides c, d, e imply; the model uses the latter.
    #[serde(default)]
    pub zeta_listed_deg: Option<f64>,
    /// FN, µm. Absent: synthesised so that P31N is parallel to x at u0 (seed section 2.8).
    #[serde(default)]
    pub p_um: Option<f64>,
    /// Root of eq. (18) at u0.
    pub assembly_loop_i: RootSign,
    /// Root of eq. (21) at u0.
    pub assembly_loop_ii: RootSign,
}

/// `[hinges]` table: flexure hinge stiffness, either given or from beam geometry (eq. 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HingesFile {
    /// Torsional stiffness, N·m/rad. Takes precedence over the beam length when both are given.
    #[serde(default, rename = "k_Nm_per_rad")]
    pub k_nm_per_rad: Option<f64>,
    /// In-plane beam width w, µm (the bending dimension).
    pub width_um: f64,
    /// Beam length L, µm; used for k = E I / L when `k_Nm_per_rad` is absent.
    #[serde(default)]
    pub length_um: Option<f64>,
    /// Out-of-plane thickness t, µm.
    pub thickness_um: f64,
    /// Young's modulus, MPa.
    #[serde(rename = "youngs_modulus_MPa")]
    pub youngs_modulus_mpa: f64,
}

/// A design file: `[geometry]`, `[hinges]` and the optional `[flexures]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignFile {
    /// PRBM dimensions.
    pub geometry: GeometryFile,
    /// Hinge stiffness.
    pub hinges: HingesFile,
    /// The flexures as beams, for the compliant-mechanism model ([`flexures`]).
    #[serde(default)]
    pub flexures: Option<flexures::FlexuresFile>,
}

/// Where the hinge stiffness came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StiffnessSource {
    /// Given directly in the file or on the command line.
    Given,
    /// From the beam geometry, k = E t w³ / (12 L) (eq. 1).
    Beam,
}

/// Flexure hinges, validated, in core units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hinges {
    /// Torsional stiffness of every hinge, mN·µm/rad.
    pub k_mn_um_per_rad: f64,
    /// Where k came from.
    pub source: StiffnessSource,
    /// Beam width w, µm.
    pub width_um: f64,
    /// Beam length L, µm: given, or implied by k = E I / L when k is given.
    pub length_um: f64,
    /// Beam thickness t, µm.
    pub thickness_um: f64,
    /// Young's modulus, MPa.
    pub youngs_modulus_mpa: f64,
}

impl Hinges {
    /// Second area moment I = t w³ / 12 of the hinge cross-section, µm⁴ (below eq. 1).
    pub fn second_moment_um4(&self) -> f64 {
        self.thickness_um * self.width_um.powi(3) / 12.0
    }

    /// Stiffness of a straight beam k = E I / L (eq. 1), mN·µm/rad.
    pub fn beam_stiffness_mn_um(youngs_modulus_mpa: f64, thickness_um: f64, width_um: f64, length_um: f64) -> f64 {
        let e_mn_per_um2 = units::mpa_to_mn_per_um2(youngs_modulus_mpa);
        e_mn_per_um2 * thickness_um * width_um.powi(3) / (12.0 * length_um)
    }

    /// This hinge set with another stiffness (e.g. `--k` on the command line), mN·µm/rad.
    #[must_use]
    pub fn with_stiffness(mut self, k_mn_um_per_rad: f64) -> Self {
        let e = units::mpa_to_mn_per_um2(self.youngs_modulus_mpa);
        self.k_mn_um_per_rad = k_mn_um_per_rad;
        self.source = StiffnessSource::Given;
        self.length_um = e * self.second_moment_um4() / k_mn_um_per_rad;
        self
    }
}

/// A validated design: PRBM geometry in µm and rad, hinges in mN·µm/rad.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// M0M, µm.
    pub a_um: f64,
    /// MF, µm.
    pub b_um: f64,
    /// FB, µm.
    pub c_um: f64,
    /// BA, µm.
    pub d_um: f64,
    /// FA, µm.
    pub e_um: f64,
    /// AA0, µm.
    pub g_um: f64,
    /// A0 = (h_a, 0), µm.
    pub h_a_um: f64,
    /// M0 = (-h_b, 0), µm.
    pub h_b_um: f64,
    /// Neutral slider coordinate, µm.
    pub u0_um: f64,
    /// Angle FBA from the sides c, d, e by the law of cosines, rad.
    pub zeta_rad: f64,
    /// The printed ζ, rad, if the file gave one.
    pub zeta_listed_rad: Option<f64>,
    /// FN, µm, if given; `None` means "synthesise".
    pub p_um: Option<f64>,
    /// Root of eq. (18) at u0.
    pub assembly_loop_i: RootSign,
    /// Root of eq. (21) at u0.
    pub assembly_loop_ii: RootSign,
    /// Flexure hinges.
    pub hinges: Hinges,
    /// The flexures as beams (the compliant-mechanism model); the documented defaults when
    /// the file has no `[flexures]` table.
    pub flexures: Flexures,
}

/// Angle opposite side `opposite` in a triangle with sides `s1`, `s2` adjacent to it (law of
/// cosines), rad; `None` when the three sides cannot close a triangle.
pub fn triangle_angle(s1: f64, s2: f64, opposite: f64) -> Option<f64> {
    let closes = s1 + s2 > opposite && s1 + opposite > s2 && s2 + opposite > s1;
    closes.then(|| ((s1 * s1 + s2 * s2 - opposite * opposite) / (2.0 * s1 * s2)).acos())
}

/// 1-based line of `key = ...` inside `[table]` of a TOML text, if found.
pub fn locate_key(text: &str, table: &str, key: &str) -> Option<usize> {
    let mut current = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('[') {
            current = line.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            continue;
        }
        let name = line.split('=').next().unwrap_or("").trim();
        if (table.is_empty() || current == table) && name == key && line.contains('=') {
            return Some(i + 1);
        }
    }
    None
}

struct Checker<'a> {
    path: &'a Path,
    text: &'a str,
    table: &'a str,
}

impl Checker<'_> {
    fn invalid(&self, key: &str, problem: String, hint: &str) -> InputError {
        InputError::Invalid {
            at: Location { file: self.path.to_path_buf(), line: locate_key(self.text, self.table, key), key: format!("{}.{}", self.table, key) },
            problem,
            hint: hint.to_string(),
        }
    }

    /// A value inside its plausible range, the range and its reason in the message.
    fn within(&self, key: &str, value: f64, range: &Plausible) -> Result<f64, InputError> {
        range.admit(key, value).map_err(|(problem, hint)| self.invalid(key, problem, &hint))
    }
}

/// Pin-to-pin link lengths and the tip offset p, µm.
const LINK_LENGTH_UM: Plausible = Plausible::new(1.0, 20_000.0, "µm", "links of a MEMS lancet, the seed's are 120-340 µm");
/// The slider's neutral coordinate u0, µm.
const SLIDER_COORDINATE_UM: Plausible = Plausible::new(-20_000.0, 20_000.0, "µm", "within the device, the seed's is 192.5 µm");
/// Hinge (flexure) width, µm.
const HINGE_WIDTH_UM: Plausible = Plausible::new(0.1, 200.0, "µm", "etched flexures, the seed's are 5 µm");
/// Hinge length, µm.
const HINGE_LENGTH_UM: Plausible = Plausible::new(0.5, 5000.0, "µm", "flexures of a MEMS device, the seed's are 92 µm");
/// Out-of-plane thickness, µm.
const THICKNESS_UM: Plausible = Plausible::new(0.5, 1000.0, "µm", "device layers, the seed's is 30 µm");
/// Young's modulus of the structural material, MPa.
const STRUCTURAL_MODULUS_MPA: Plausible = Plausible::new(100.0, 1.2e6, "MPa", "from polymers (SU-8, 2 GPa) to diamond (1.1 TPa); silicon is 165.7 GPa");
/// Hinge stiffness, N·m/rad.
const HINGE_K_NM_PER_RAD: Plausible = Plausible::new(1.0e-12, 1.0e-3, "N·m/rad", "flexures of a MEMS device, the seed's is 5.65e-7");

impl Design {
    /// The seed's Table 1 design with k from Table 4 (eq. 1 row).
    pub fn paper() -> Self {
        // The bundled file is part of the crate and covered by a test; failing here is a build defect.
        Self::from_toml_str(PAPER_DESIGN_TOML, Path::new("<built-in paper-design.toml>")).expect("bundled design is valid")
    }

    /// Reads and validates a design file.
    ///
    /// # Errors
    /// [`InputError`] naming file, line and key for unreadable files, syntax errors, unknown
    /// keys, non-positive sizes, a triangle ABF that does not close, and a loop that does not
    /// close at u0 (named on the link to change, [`crate::kinematics::closure_failure_at_u0`]).
    pub fn from_path(path: &Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Io { path: PathBuf::from(path), source })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates a design from TOML text; `path` is used in messages only.
    ///
    /// # Errors
    /// See [`Design::from_path`].
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, InputError> {
        let file: DesignFile = toml::from_str(text).map_err(|e| crate::input::from_toml_error(path, text, &e))?;
        Self::from_file(&file, text, path)
    }

    /// Validates a parsed [`DesignFile`]; `text` and `path` locate keys in messages.
    ///
    /// # Errors
    /// See [`Design::from_path`].
    pub fn from_file(file: &DesignFile, text: &str, path: &Path) -> Result<Self, InputError> {
        let g = &file.geometry;
        let geo = Checker { path, text, table: "geometry" };
        let a = geo.within("a_um", g.a_um, &LINK_LENGTH_UM)?;
        let b = geo.within("b_um", g.b_um, &LINK_LENGTH_UM)?;
        let c = geo.within("c_um", g.c_um, &LINK_LENGTH_UM)?;
        let d = geo.within("d_um", g.d_um, &LINK_LENGTH_UM)?;
        let e = geo.within("e_um", g.e_um, &LINK_LENGTH_UM)?;
        let gg = geo.within("g_um", g.g_um, &LINK_LENGTH_UM)?;
        let h_a = geo.within("h_a_um", g.h_a_um, &LINK_LENGTH_UM)?;
        let h_b = geo.within("h_b_um", g.h_b_um, &LINK_LENGTH_UM)?;
        geo.within("u0_um", g.u0_um, &SLIDER_COORDINATE_UM)?;
        let zeta = triangle_angle(c, d, e).ok_or_else(|| {
            geo.invalid(
                "e_um",
                format!("triangle ABF with FB = {c} µm, BA = {d} µm, FA = {e} µm cannot close"),
                "each side of link 4 must be shorter than the sum of the other two",
            )
        })?;
        let zeta_listed = match g.zeta_listed_deg {
            Some(z) if !(z.is_finite() && z > 0.0 && z < 180.0) => {
                return Err(geo.invalid("zeta_listed_deg", format!("must lie in (0, 180) deg, got {z}"), "give the printed angle FBA in degrees, or remove the key"));
            }
            Some(z) => Some(z.to_radians()),
            None => None,
        };
        let p = match g.p_um {
            Some(p) => Some(geo.within("p_um", p, &LINK_LENGTH_UM)?),
            None => None,
        };
        let h = &file.hinges;
        let hin = Checker { path, text, table: "hinges" };
        let width = hin.within("width_um", h.width_um, &HINGE_WIDTH_UM)?;
        let thickness = hin.within("thickness_um", h.thickness_um, &THICKNESS_UM)?;
        let modulus = hin.within("youngs_modulus_MPa", h.youngs_modulus_mpa, &STRUCTURAL_MODULUS_MPA)?;
        let hinges = match (h.k_nm_per_rad, h.length_um) {
            (Some(k), _) => {
                let k = hin.within("k_Nm_per_rad", k, &HINGE_K_NM_PER_RAD)?;
                let base = Hinges { k_mn_um_per_rad: 0.0, source: StiffnessSource::Given, width_um: width, length_um: 0.0, thickness_um: thickness, youngs_modulus_mpa: modulus };
                let hinges = base.with_stiffness(units::nm_per_rad_to_mn_um(k));
                // k = E t w³ / (12 L): a stiffness whose implied beam is shorter than it is wide is
                // no flexure (and no bending-stress estimate holds for it).
                if !(hinges.length_um > width) {
                    return Err(hin.invalid(
                        "k_Nm_per_rad",
                        format!("{k:e} N·m/rad implies a beam {:.3} µm long for a {width} µm wide hinge (k = E t w³ / 12 L): shorter than it is wide", hinges.length_um),
                        &format!("give k_Nm_per_rad below {:.3e}, or narrow the hinge", units::mn_um_to_nm_per_rad(Hinges::beam_stiffness_mn_um(modulus, thickness, width, width))),
                    ));
                }
                hinges
            }
            (None, Some(len)) => {
                let len = hin.within("length_um", len, &HINGE_LENGTH_UM)?;
                Hinges {
                    k_mn_um_per_rad: Hinges::beam_stiffness_mn_um(modulus, thickness, width, len),
                    source: StiffnessSource::Beam,
                    width_um: width,
                    length_um: len,
                    thickness_um: thickness,
                    youngs_modulus_mpa: modulus,
                }
            }
            (None, None) => {
                return Err(hin.invalid(
                    "k_Nm_per_rad",
                    "neither `k_Nm_per_rad` nor `length_um` is given".into(),
                    "give the hinge stiffness in N·m/rad, or the beam length in µm for k = E I / L",
                ));
            }
        };
        // Half the shortest pin-to-pin side of the moving links next to each hinge [M0, M, F, A, A0, B]:
        // link 2 = a, link 3 = b, link 4 = the triangle c, d, e, link 6 = g; the frame and the slider do not limit.
        let plate = c.min(d).min(e);
        let half_sizes = [Some(0.5 * a), Some(0.5 * a.min(b)), Some(0.5 * b.min(plate)), Some(0.5 * plate.min(gg)), Some(0.5 * gg), Some(0.5 * plate)];
        let mut design = Design {
            a_um: a,
            b_um: b,
            c_um: c,
            d_um: d,
            e_um: e,
            g_um: gg,
            h_a_um: h_a,
            h_b_um: h_b,
            u0_um: g.u0_um,
            zeta_rad: zeta,
            zeta_listed_rad: zeta_listed,
            p_um: p,
            assembly_loop_i: g.assembly_loop_i,
            assembly_loop_ii: g.assembly_loop_ii,
            flexures: Flexures::defaults_for(&hinges),
            hinges,
        };
        // A loop that cannot close is the link lengths' fault, named before the flexures (whose
        // fit between the links would otherwise be blamed for it).
        if let Some(f) = crate::kinematics::closure_failure_at_u0(&design) {
            return Err(geo.invalid(f.key, f.problem, &f.hint));
        }
        design.flexures = flexures::validate(file.flexures.as_ref(), &design.hinges, half_sizes, text, path)?;
        Ok(design)
    }
}
