//! `[flexures]` of a design file: the six flexure hinges of the compliant mechanism as
//! constant-curvature beams (seed sections 2.3, 2.10; issue 10).
//!
//! Each hinge is a beam of in-plane width w, out-of-plane thickness t and Young's modulus E,
//! either a circular arc (radius R, subtended angle φ, length L = R φ) or a straight beam of
//! length L. Its centre of elastic weights (the centroid of the beam axis, uniform section)
//! sits on the PRBM pivot (seed section 2.3). Eq. (1) k = E I / L, I = t w³ / 12, is then a
//! consequence of the geometry: for an arc of any φ it is exactly the beam's rotational
//! stiffness about its elastic centre in linear theory.
//!
//! Layout of the table (every key optional; a hinge table overrides the shared keys, and a
//! hinge table that names any shape key replaces the shared shape entirely):
//!
//! ```toml
//! [flexures]
//! width_um = 5.0               # default: [hinges].width_um
//! thickness_um = 30.0          # default: [hinges].thickness_um
//! youngs_modulus_MPa = 165700  # default: [hinges].youngs_modulus_MPa
//! radius_um = 58.3451          # with subtended_angle_deg: an arc; or length_um: straight
//! subtended_angle_deg = 90.0
//! segments = 3                 # elements of the discretised beam, one elastic joint each
//! discretisation = "gauss"      # joints at the Gauss nodes (or "midpoint")
//! stress_concentration = 1.0   # DRIE scallops, multiplies the beam stress (1 = none)
//! link_width_um = 20.0         # width of the rigid bar links the beams attach to
//! [flexures.B]
//! orientation_deg = 30.0       # rotate hinge B's arc about its elastic centre
//! bulge = "outside"
//! ```
//!
//! Without the table the defaults are the `[hinges]` beam (w, t, E) bent into a 90° arc whose
//! length is the one eq. (1) implies for the design's k, so eq. (1) reproduces that k.
//!
//! Orientation convention (see [`Flexure::orientation_rad`] and `cm::beam`): the beam runs
//! from the hinge's first link (s = 0) to its second (s = L); its chord points along
//! e₂ − e₁, the difference of the unit directions from the pivot into the second and the
//! first link, and the arc bulges toward the corner between the links (`bulge = "corner"`,
//! along e₁ + e₂) or away from it (`"outside"`); `orientation_deg` then rotates the beam about
//! its elastic centre, counter-clockwise.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::design::Hinges;
use crate::error::InputError;
use crate::input::{Checker, Table};
use crate::units;

/// The six hinges in the order of [`crate::kinematics::Linkage::hinge_rotations`].
pub const HINGE_NAMES: [&str; 6] = ["M0", "M", "F", "A", "A0", "B"];

/// Elements per hinge when the file gives none: with Gauss placement a 90° arc's 3×3 end
/// compliance is then within 0.5 % of Castigliano's (0.46 %, `tests/cm_beam.rs`; a half circle
/// needs 4), and Rapier's dense multibody stays affordable (its cost grows as n³).
pub const DEFAULT_SEGMENTS: usize = 3;

/// Subtended angle of the default arc, deg (an assumption: the seed shows curved beams but
/// prints no angle).
pub const DEFAULT_SUBTENDED_ANGLE_DEG: f64 = 90.0;

/// Width of the rigid bar links when the file gives none, µm (the Rapier model's default).
pub const DEFAULT_LINK_WIDTH_UM: f64 = 20.0;

/// Largest number of elements per hinge.
pub const MAX_SEGMENTS: usize = 64;

/// Admissible stress-concentration factors: 1 (none) to 3 (the seed's reference \[53\] reports
/// scallops that halve the strength, a factor ≈ 2).
pub const STRESS_CONCENTRATION_RANGE: (f64, f64) = (1.0, 3.0);

/// Which side of its chord an arc bulges to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bulge {
    /// Toward the corner between the two links (along e₁ + e₂); to the left of the chord when
    /// the links are collinear (the frame hinges).
    Corner,
    /// Away from it.
    Outside,
}

/// Where the n elastic joints of a discretised beam sit, and their springs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Discretisation {
    /// At the n Gauss-Legendre nodes of [0, L], each with the springs E I/ℓ_k, E A/ℓ_k of its
    /// weight's share ℓ_k = w_k L/2 of the length (ℓ_k = L/n for n ≤ 2): the chain's complementary
    /// energy is then exact for bending moments and axial forces that vary as polynomials up to
    /// degree n − 1 along the beam (a straight beam's end compliance is exact from n = 2).
    Gauss,
    /// At the midpoints of n equal elements, each with E I/(L/n) and E A/(L/n): the midpoint
    /// rule, whose error falls as n⁻².
    Midpoint,
}

/// Keys of one hinge's beam (`[flexures.M0]` …), all optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlexureFile {
    /// In-plane width w, µm.
    pub width_um: Option<f64>,
    /// Out-of-plane thickness t, µm.
    pub thickness_um: Option<f64>,
    /// Young's modulus, MPa.
    #[serde(rename = "youngs_modulus_MPa")]
    pub youngs_modulus_mpa: Option<f64>,
    /// Arc radius R, µm (with `subtended_angle_deg`).
    pub radius_um: Option<f64>,
    /// Arc subtended angle φ, deg, in (0, 360).
    pub subtended_angle_deg: Option<f64>,
    /// Length of a straight beam, µm (instead of radius and angle).
    pub length_um: Option<f64>,
    /// Rotation of the beam about its elastic centre from the default orientation, deg, CCW.
    pub orientation_deg: Option<f64>,
    /// Side of the chord the arc bulges to.
    pub bulge: Option<Bulge>,
    /// Elements of the discretised beam, one elastic joint each.
    pub segments: Option<usize>,
    /// Where the chain's joints sit.
    pub discretisation: Option<Discretisation>,
    /// Stress-concentration factor of the DRIE scallops.
    pub stress_concentration: Option<f64>,
}

/// The `[flexures]` table: shared keys, the links' width and one optional table per hinge.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlexuresFile {
    /// Shared in-plane width w, µm.
    pub width_um: Option<f64>,
    /// Shared thickness t, µm.
    pub thickness_um: Option<f64>,
    /// Shared Young's modulus, MPa.
    #[serde(rename = "youngs_modulus_MPa")]
    pub youngs_modulus_mpa: Option<f64>,
    /// Shared arc radius, µm.
    pub radius_um: Option<f64>,
    /// Shared subtended angle, deg.
    pub subtended_angle_deg: Option<f64>,
    /// Shared straight length, µm.
    pub length_um: Option<f64>,
    /// Shared orientation offset, deg.
    pub orientation_deg: Option<f64>,
    /// Shared bulge side.
    pub bulge: Option<Bulge>,
    /// Shared segment count.
    pub segments: Option<usize>,
    /// Shared joint placement.
    pub discretisation: Option<Discretisation>,
    /// Shared stress-concentration factor.
    pub stress_concentration: Option<f64>,
    /// In-plane width of the rigid links the beams attach to, µm: no hinge may be wider.
    pub link_width_um: Option<f64>,
    /// Hinge M0 (frame–2).
    #[serde(rename = "M0")]
    pub m0: Option<FlexureFile>,
    /// Hinge M (2–3).
    #[serde(rename = "M")]
    pub m: Option<FlexureFile>,
    /// Hinge F (3–4).
    #[serde(rename = "F")]
    pub f: Option<FlexureFile>,
    /// Hinge A (4–6).
    #[serde(rename = "A")]
    pub a: Option<FlexureFile>,
    /// Hinge A0 (6–frame).
    #[serde(rename = "A0")]
    pub a0: Option<FlexureFile>,
    /// Hinge B (4–slider).
    #[serde(rename = "B")]
    pub b: Option<FlexureFile>,
}

impl FlexuresFile {
    fn shared(&self) -> FlexureFile {
        FlexureFile {
            width_um: self.width_um,
            thickness_um: self.thickness_um,
            youngs_modulus_mpa: self.youngs_modulus_mpa,
            radius_um: self.radius_um,
            subtended_angle_deg: self.subtended_angle_deg,
            length_um: self.length_um,
            orientation_deg: self.orientation_deg,
            bulge: self.bulge,
            segments: self.segments,
            discretisation: self.discretisation,
            stress_concentration: self.stress_concentration,
        }
    }

    fn hinge_tables(&self) -> [Option<&FlexureFile>; 6] {
        [self.m0.as_ref(), self.m.as_ref(), self.f.as_ref(), self.a.as_ref(), self.a0.as_ref(), self.b.as_ref()]
    }
}

/// Shape of a beam's axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BeamShape {
    /// A circular arc.
    Arc {
        /// Radius of the axis, µm.
        radius_um: f64,
        /// Subtended angle, rad, in (0, 2π).
        subtended_angle_rad: f64,
    },
    /// A straight beam.
    Straight {
        /// Length, µm.
        length_um: f64,
    },
}

/// One flexure hinge, validated, in core units (µm, rad, MPa).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Flexure {
    /// In-plane width w (the bending dimension), µm.
    pub width_um: f64,
    /// Out-of-plane thickness t, µm.
    pub thickness_um: f64,
    /// Young's modulus E, MPa.
    pub youngs_modulus_mpa: f64,
    /// Axis shape.
    pub shape: BeamShape,
    /// Rotation of the beam about its elastic centre from the default orientation, rad, CCW
    /// (default 0; see the module docs for the convention).
    pub orientation_rad: f64,
    /// Side of the chord the arc bulges to (no effect on a straight beam).
    pub bulge: Bulge,
    /// Elements of the discretised beam, n ≥ 1: n elastic joints with n − 1 rigid segments
    /// between them (the two end pieces belong to the links).
    pub segments: usize,
    /// Where the joints sit.
    pub discretisation: Discretisation,
    /// Stress-concentration factor of the DRIE scallops, ≥ 1 (1 = none).
    pub stress_concentration: f64,
}

impl Flexure {
    /// Length of the beam axis L, µm (R φ for an arc).
    pub fn length_um(&self) -> f64 {
        match self.shape {
            BeamShape::Arc { radius_um, subtended_angle_rad } => radius_um * subtended_angle_rad,
            BeamShape::Straight { length_um } => length_um,
        }
    }

    /// Second area moment I = t w³ / 12, µm⁴.
    pub fn second_moment_um4(&self) -> f64 {
        self.thickness_um * self.width_um.powi(3) / 12.0
    }

    /// Cross-section area A = t w, µm².
    pub fn area_um2(&self) -> f64 {
        self.thickness_um * self.width_um
    }

    /// Bending rigidity E I, mN·µm².
    pub fn bending_rigidity_mn_um2(&self) -> f64 {
        units::mpa_to_mn_per_um2(self.youngs_modulus_mpa) * self.second_moment_um4()
    }

    /// Axial rigidity E A, mN.
    pub fn axial_rigidity_mn(&self) -> f64 {
        units::mpa_to_mn_per_um2(self.youngs_modulus_mpa) * self.area_um2()
    }

    /// Eq. (1), k = E I / L, mN·µm/rad: the beam's rotational stiffness about its elastic centre.
    ///
    /// ```
    /// let f = microlancet::design::Design::paper().flexures.hinges[0];
    /// // E I = 165.7 mN/µm² × 30 × 5³/12 µm⁴ = 51 781.25 mN·µm²; L = 58.3451 µm × π/2 = 91.6483 µm.
    /// assert!((f.eq1_stiffness_mn_um_per_rad() - 51_781.25 / (58.3451 * std::f64::consts::FRAC_PI_2)).abs() < 1e-9);
    /// assert!((f.eq1_stiffness_mn_um_per_rad() - 565.0).abs() < 1e-3); // 5.65e-7 N·m/rad
    /// ```
    pub fn eq1_stiffness_mn_um_per_rad(&self) -> f64 {
        self.bending_rigidity_mn_um2() / self.length_um()
    }

    /// Distance from the centre of curvature to the elastic centre, R sin(φ/2) / (φ/2), µm;
    /// `None` for a straight beam.
    pub fn elastic_centre_from_centre_um(&self) -> Option<f64> {
        match self.shape {
            BeamShape::Arc { radius_um, subtended_angle_rad } => Some(radius_um * sinc(0.5 * subtended_angle_rad)),
            BeamShape::Straight { .. } => None,
        }
    }

    /// Largest distance from the elastic centre to a point of the beam axis (an end), µm.
    ///
    /// ```
    /// let f = microlancet::design::Design::paper().flexures.hinges[0];
    /// // 90° arc: the ends sit R(cos 45° − sinc 45°) behind the centre and R sin 45° to the side.
    /// let r: f64 = 58.3451;
    /// let (c, s, sinc) = (0.5f64.sqrt(), 0.5f64.sqrt(), 0.5f64.sqrt() / std::f64::consts::FRAC_PI_4);
    /// assert!((f.reach_um() - r * ((c - sinc).powi(2) + s * s).sqrt()).abs() < 1e-9);
    /// ```
    pub fn reach_um(&self) -> f64 {
        match self.shape {
            BeamShape::Arc { radius_um, subtended_angle_rad } => {
                let half = 0.5 * subtended_angle_rad;
                let along = half.cos() - sinc(half);
                radius_um * (along * along + half.sin() * half.sin()).sqrt()
            }
            BeamShape::Straight { length_um } => 0.5 * length_um,
        }
    }
}

/// sin(x)/x, 1 at 0.
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// The six flexures, validated, order [M0, M, F, A, A0, B].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flexures {
    /// In-plane width of the rigid links, µm.
    pub link_width_um: f64,
    /// The hinges.
    pub hinges: [Flexure; 6],
    /// Whether the design file has a `[flexures]` table (else: the documented defaults).
    pub from_file: bool,
}

impl Flexures {
    /// The documented defaults for a design whose `[flexures]` table is absent: the `[hinges]`
    /// beam (w, t, E) as a 90° arc of the length eq. (1) implies for k.
    pub fn defaults_for(hinges: &Hinges) -> Self {
        let angle = DEFAULT_SUBTENDED_ANGLE_DEG.to_radians();
        let one = Flexure {
            width_um: hinges.width_um,
            thickness_um: hinges.thickness_um,
            youngs_modulus_mpa: hinges.youngs_modulus_mpa,
            shape: BeamShape::Arc { radius_um: hinges.length_um / angle, subtended_angle_rad: angle },
            orientation_rad: 0.0,
            bulge: Bulge::Corner,
            segments: DEFAULT_SEGMENTS,
            discretisation: Discretisation::Gauss,
            stress_concentration: 1.0,
        };
        Flexures { link_width_um: DEFAULT_LINK_WIDTH_UM, hinges: [one; 6], from_file: false }
    }

    /// Every hinge with `segments` joints placed by `discretisation` (for convergence studies).
    #[must_use]
    pub fn with_discretisation(mut self, segments: usize, discretisation: Discretisation) -> Self {
        for h in &mut self.hinges {
            h.segments = segments.clamp(1, MAX_SEGMENTS);
            h.discretisation = discretisation;
        }
        self
    }
}

/// Where a resolved key came from: the hinge's own table or the shared `[flexures]`.
#[derive(Clone, Copy)]
struct Source<'a> {
    hinge: Table<'a>,
    shared: Table<'a>,
}

impl<'a> Source<'a> {
    /// The value of one key and the table it was written in.
    fn pick<T: Copy>(&self, own: Option<T>, shared: Option<T>) -> Option<(T, Table<'a>)> {
        own.map(|v| (v, self.hinge)).or_else(|| shared.map(|v| (v, self.shared)))
    }
}

/// Validates the `[flexures]` table (or builds the defaults when it is absent).
///
/// `link_half_sizes_um[i]` is half the shortest pin-to-pin side of the moving links next to
/// hinge i (`None`: no limit, the frame and the slider); a beam reaching farther from its pivot
/// cannot fit between its links.
///
/// # Errors
/// [`InputError::Invalid`] naming file, line and key: a width above the link width, an arc
/// angle outside (0, 360) deg, a radius under half the width, a length under the width, a
/// beam that reaches beyond its links, a half-given or doubly-given shape, segments outside
/// 1..=64, a stress-concentration factor outside [1, 3].
pub fn validate(file: Option<&FlexuresFile>, hinges: &Hinges, link_half_sizes_um: [Option<f64>; 6], text: &str, path: &Path) -> Result<Flexures, InputError> {
    let Some(file) = file else {
        return Ok(Flexures::defaults_for(hinges));
    };
    let shared_table = Table::plain("flexures");
    let top = Checker { path, text, table: shared_table };
    let link_width = match file.link_width_um {
        Some(w) => top.positive("link_width_um", w, "µm")?,
        None => DEFAULT_LINK_WIDTH_UM,
    };
    let shared = file.shared();
    let defaults = Flexures::defaults_for(hinges).hinges[0];
    let names = HINGE_NAMES.map(|n| format!("flexures.{n}"));
    let mut out = [defaults; 6];
    for (i, own) in file.hinge_tables().into_iter().enumerate() {
        let own = own.cloned().unwrap_or_default();
        let source = Source { hinge: Table::plain(&names[i]), shared: shared_table };
        out[i] = validate_one(&own, &shared, &defaults, link_width, link_half_sizes_um[i], source, text, path)?;
    }
    Ok(Flexures { link_width_um: link_width, hinges: out, from_file: true })
}

#[allow(clippy::too_many_arguments)]
fn validate_one(
    own: &FlexureFile,
    shared: &FlexureFile,
    defaults: &Flexure,
    link_width_um: f64,
    half_size_um: Option<f64>,
    src: Source<'_>,
    text: &str,
    path: &Path,
) -> Result<Flexure, InputError> {
    fn check<'t>(path: &'t Path, text: &'t str, table: Table<'t>) -> Checker<'t> {
        Checker { path, text, table }
    }
    let check = |table| check(path, text, table);
    let positive = |own: Option<f64>, shared: Option<f64>, key: &str, unit: &str, default: f64| -> Result<f64, InputError> {
        match src.pick(own, shared) {
            Some((v, t)) => check(t).positive(key, v, unit),
            None => Ok(default),
        }
    };
    let width = positive(own.width_um, shared.width_um, "width_um", "µm", defaults.width_um)?;
    let width_table = src.pick(own.width_um, shared.width_um).map_or(src.shared, |(_, t)| t);
    if width > link_width_um {
        return Err(check(width_table).invalid(
            "width_um",
            format!("the hinge is {width} µm wide, wider than the links it joins (link_width_um = {link_width_um} µm); admissible: (0, {link_width_um}] µm"),
            "narrow the hinge, or widen the links with `flexures.link_width_um`",
        ));
    }
    let thickness = positive(own.thickness_um, shared.thickness_um, "thickness_um", "µm", defaults.thickness_um)?;
    let modulus = positive(own.youngs_modulus_mpa, shared.youngs_modulus_mpa, "youngs_modulus_MPa", "MPa", defaults.youngs_modulus_mpa)?;
    let shape = validate_shape(own, shared, defaults, width, src, text, path)?;
    let orientation = match src.pick(own.orientation_deg, shared.orientation_deg) {
        Some((v, t)) if !(v.is_finite() && v.abs() <= 360.0) => {
            return Err(check(t).invalid("orientation_deg", format!("must lie in [-360, 360] deg, got {v}"), "give the rotation of the beam about its elastic centre in degrees"));
        }
        Some((v, _)) => v.to_radians(),
        None => 0.0,
    };
    let bulge = src.pick(own.bulge, shared.bulge).map_or(Bulge::Corner, |(b, _)| b);
    let segments = match src.pick(own.segments, shared.segments) {
        Some((n, t)) if !(1..=MAX_SEGMENTS).contains(&n) => {
            return Err(check(t).invalid("segments", format!("must lie in 1..={MAX_SEGMENTS}, got {n}"), "3 Gauss-placed joints keep a 90° arc's compliance within 0.5 %"));
        }
        Some((n, _)) => n,
        None => DEFAULT_SEGMENTS,
    };
    let (lo, hi) = STRESS_CONCENTRATION_RANGE;
    let kt = match src.pick(own.stress_concentration, shared.stress_concentration) {
        Some((v, t)) if !(v.is_finite() && (lo..=hi).contains(&v)) => {
            return Err(check(t).invalid(
                "stress_concentration",
                format!("must lie in [{lo}, {hi}], got {v}"),
                "1 means no scallops; DRIE scallops that halve the strength are a factor 2",
            ));
        }
        Some((v, _)) => v,
        None => 1.0,
    };
    let discretisation = src.pick(own.discretisation, shared.discretisation).map_or(Discretisation::Gauss, |(d, _)| d);
    let flexure = Flexure {
        width_um: width,
        thickness_um: thickness,
        youngs_modulus_mpa: modulus,
        shape,
        orientation_rad: orientation,
        bulge,
        segments,
        discretisation,
        stress_concentration: kt,
    };
    check_fit(&flexure, half_size_um, own, shared, src, text, path)?;
    Ok(flexure)
}

/// The shape from the hinge's own shape keys if it names any, else from the shared ones, else
/// the default arc.
fn validate_shape(own: &FlexureFile, shared: &FlexureFile, defaults: &Flexure, width_um: f64, src: Source<'_>, text: &str, path: &Path) -> Result<BeamShape, InputError> {
    let names_shape = |f: &FlexureFile| f.radius_um.is_some() || f.subtended_angle_deg.is_some() || f.length_um.is_some();
    let (keys, table) = if names_shape(own) {
        (own, src.hinge)
    } else if names_shape(shared) {
        (shared, src.shared)
    } else {
        return Ok(defaults.shape);
    };
    let c = Checker { path, text, table };
    let either = "give either `radius_um` and `subtended_angle_deg` (an arc) or `length_um` (a straight beam)";
    match (keys.radius_um, keys.subtended_angle_deg, keys.length_um) {
        (None, None, Some(len)) => {
            let len = c.positive("length_um", len, "µm")?;
            if len < width_um {
                return Err(c.invalid(
                    "length_um",
                    format!("a straight beam of {len} µm is shorter than its width {width_um} µm; admissible: length ≥ width"),
                    "lengthen the beam or narrow it",
                ));
            }
            Ok(BeamShape::Straight { length_um: len })
        }
        (Some(r), Some(phi), None) => {
            let r = c.positive("radius_um", r, "µm")?;
            if !(phi.is_finite() && phi > 0.0 && phi < 360.0) {
                return Err(c.invalid(
                    "subtended_angle_deg",
                    format!("must lie in (0, 360) deg, got {phi}"),
                    "give the arc's subtended angle in degrees; use `length_um` for a straight beam",
                ));
            }
            if r < 0.5 * width_um {
                return Err(c.invalid(
                    "radius_um",
                    format!("radius {r} µm is smaller than half the width ({} µm): the inner edge would fold over", 0.5 * width_um),
                    "enlarge the radius or narrow the hinge",
                ));
            }
            let len = r * phi.to_radians();
            if len < width_um {
                return Err(c.invalid(
                    "subtended_angle_deg",
                    format!("the arc is {len:.3} µm long (R φ), shorter than its width {width_um} µm; admissible: R φ ≥ width"),
                    "enlarge the radius or the subtended angle",
                ));
            }
            Ok(BeamShape::Arc { radius_um: r, subtended_angle_rad: phi.to_radians() })
        }
        (_, _, Some(_)) => Err(c.invalid("length_um", "a straight length together with an arc radius or angle".to_string(), either)),
        (Some(_), None, None) => Err(c.invalid("radius_um", "an arc radius without `subtended_angle_deg`".to_string(), either)),
        (None, Some(_), None) => Err(c.invalid("subtended_angle_deg", "an arc angle without `radius_um`".to_string(), either)),
        (None, None, None) => Ok(defaults.shape),
    }
}

/// A beam must stay within half the shortest side of the links next to it, so both links
/// reach its ends.
fn check_fit(flexure: &Flexure, half_size_um: Option<f64>, own: &FlexureFile, shared: &FlexureFile, src: Source<'_>, text: &str, path: &Path) -> Result<(), InputError> {
    let Some(limit) = half_size_um else { return Ok(()) };
    let reach = flexure.reach_um();
    if reach < limit {
        return Ok(());
    }
    let (key, table) = match (own.length_um, own.radius_um, shared.length_um, shared.radius_um) {
        (Some(_), _, _, _) => ("length_um", src.hinge),
        (_, Some(_), _, _) => ("radius_um", src.hinge),
        (_, _, Some(_), _) => ("length_um", src.shared),
        (_, _, _, Some(_)) => ("radius_um", src.shared),
        _ => ("radius_um", src.shared),
    };
    Err(Checker { path, text, table }.invalid(
        key,
        format!("the beam's ends lie {reach:.2} µm from its pivot, beyond half the shortest side of the adjacent links ({limit:.2} µm): it cannot fit between them"),
        "shorten the beam (smaller radius or length) or bend it further (larger subtended angle)",
    ))
}
