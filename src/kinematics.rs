//! Closed-form position, velocity and acceleration analysis of the Stephenson six-bar
//! (seed sections 2.8-2.9), instant centres P41 and P31, the tip N and the kinematic
//! mechanical advantage ρ_k.
//!
//! Frame of the seed: B = (0, u), A0 = (h_a, 0), M0 = (-h_b, 0); lengths in µm, angles in rad.
//! Loop I (eq. 14): `iu + d e^{iδ} + g e^{iγ} − h_a = 0`; loop II (eq. 19):
//! `a e^{iα} + b e^{iβ} + c e^{iχ} − iu − h_b = 0` with `χ = δ + ζ + π` (eq. 20).
//!
//! The half-angle forms (18) and (21) are evaluated as `tan(θ/2) = N/D` and turned into
//! `cos θ = (D² − N²)/(D² + N²)`, `sin θ = 2ND/(D² + N²)`: no trigonometric call, no
//! singularity at θ = π, and a loop the compiler can vectorise ([`Linkage::evaluate_batch`]).
//!
//! Assembly mode: the root sign chosen at u0 fixes the orientation of the dyads B-A-A0
//! (sign of sin(γ − δ)) and M0-M-F (sign of sin(β − α)). At every other u the root with the
//! same orientation is taken, so the branch is followed and never re-chosen; the orientation
//! can only change through a dead centre, where the discriminant vanishes and the mechanism
//! stops assembling.
//!
//! Typos in the seed, found by finite differences (see `tests/kinematics.rs`):
//! * eqs. (22)-(25), the loop-I rate δ̇, are missing from the printed text; derived here as
//!   δ̇ = u̇ sin γ / (d sin(δ − γ)).
//! * eqs. (27) and (28) carry `+ c δ̇ sin(δ − α + ζ)` and `+ c δ̇ sin(δ − β + ζ)`; with χ = δ + ζ + π
//!   (eq. 20) the correct terms are `− c δ̇ sin(δ + ζ − α)` and `− c δ̇ sin(δ + ζ − β)`
//!   (equivalently `+ c δ̇ sin(χ − α)` …): the printed signs give rates off by tens of percent.
//! * eqs. (15), (18), (21) with B₁…B₂₄, (26), (33)-(36) check out as printed.

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use crate::design::{locate_key, Design};
use crate::error::{InputError, KinematicsError, Location};

/// The planar cross product `p × q` (z component).
#[inline(always)]
pub fn cross(p: Vector2<f64>, q: Vector2<f64>) -> f64 {
    p.x * q.y - p.y * q.x
}

/// The vector rotated by +90°, `k × v`.
#[inline(always)]
pub fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// Solves `x e1 + y e2 = z` for the scalars x, y; `None` when e1 ∥ e2.
pub fn solve_two_directions(e1: Vector2<f64>, e2: Vector2<f64>, z: Vector2<f64>) -> Option<(f64, f64)> {
    let det = cross(e1, e2);
    (det.abs() > 1e-14).then(|| (cross(z, e2) / det, cross(e1, z) / det))
}

/// Link angles of a pose, rad (seed Figure 6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Angles {
    /// Direction of M0→M (link 2), rad.
    pub alpha: f64,
    /// Direction of M→F (link 3), rad.
    pub beta: f64,
    /// Direction of A→A0 (link 6), rad.
    pub gamma: f64,
    /// Direction of B→A (link 4), rad.
    pub delta: f64,
    /// Direction of F→B, χ = δ + ζ + π (eq. 20), rad.
    pub chi: f64,
}

/// Unit directions of the links and the loop discriminants at one slider coordinate.
#[derive(Debug, Clone, Copy)]
pub struct Directions {
    /// e^{iγ}, A→A0.
    pub gamma: Vector2<f64>,
    /// e^{iδ}, B→A.
    pub delta: Vector2<f64>,
    /// e^{iχ}, F→B.
    pub chi: Vector2<f64>,
    /// e^{iα}, M0→M.
    pub alpha: Vector2<f64>,
    /// e^{iβ}, M→F.
    pub beta: Vector2<f64>,
    /// Radicand of eq. (18), µm⁴.
    pub disc_i: f64,
    /// Radicand of eq. (21), µm⁴.
    pub disc_ii: f64,
}

/// Positions of every joint and of the tip in the seed's frame, µm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Slider displacement from u0, µm.
    pub du_um: f64,
    /// Slider coordinate u = u0 + Δu, µm.
    pub u_um: f64,
    /// Link angles, rad.
    pub angles: Angles,
    /// Frame pivot of link 2, µm.
    pub m0: Point2<f64>,
    /// Joint 2-3, µm.
    pub m: Point2<f64>,
    /// Joint 3-4, µm.
    pub f: Point2<f64>,
    /// Joint 4-5 (pin in slot), (0, u), µm.
    pub b: Point2<f64>,
    /// Joint 4-6, µm.
    pub a: Point2<f64>,
    /// Frame pivot of link 6, µm.
    pub a0: Point2<f64>,
    /// Tip on line MF at FN = p beyond F (eq. 33), µm.
    pub n: Point2<f64>,
}

/// The seven named points of the mechanism (joints and tip) in one frame, µm. Shared by the
/// closed form ([`Pose`]), the Rapier read-back and the clearance outline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointPoints {
    /// Frame pivot of link 2, µm.
    pub m0: Point2<f64>,
    /// Joint 2-3, µm.
    pub m: Point2<f64>,
    /// Joint 3-4, µm.
    pub f: Point2<f64>,
    /// Joint 4-5 (slider), µm.
    pub b: Point2<f64>,
    /// Joint 4-6, µm.
    pub a: Point2<f64>,
    /// Frame pivot of link 6, µm.
    pub a0: Point2<f64>,
    /// Tip, µm.
    pub n: Point2<f64>,
}

impl From<&Pose> for JointPoints {
    fn from(p: &Pose) -> Self {
        JointPoints { m0: p.m0, m: p.m, f: p.f, b: p.b, a: p.a, a0: p.a0, n: p.n }
    }
}

impl JointPoints {
    /// Every point mapped by `f` (e.g. a change of frame).
    #[must_use]
    pub fn map(&self, f: impl Fn(Point2<f64>) -> Point2<f64>) -> JointPoints {
        JointPoints { m0: f(self.m0), m: f(self.m), f: f(self.f), b: f(self.b), a: f(self.a), a0: f(self.a0), n: f(self.n) }
    }

    /// All seven points, in the order M0, M, F, B, A, A0, N.
    pub fn all(&self) -> [Point2<f64>; 7] {
        [self.m0, self.m, self.f, self.b, self.a, self.a0, self.n]
    }
}

/// Angular rates of the links for a slider rate u̇, rad per unit of u̇'s time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rates {
    /// α̇ (eq. 28, corrected), rad per unit of u̇'s time (rad/s for u̇ in µm/s).
    pub alpha: f64,
    /// β̇ (eq. 27, corrected), rad per unit of u̇'s time.
    pub beta: f64,
    /// γ̇ (eq. 26), rad per unit of u̇'s time.
    pub gamma: f64,
    /// δ̇ = χ̇ (loop I; the seed's eqs. 22-25), rad per unit of u̇'s time.
    pub delta: f64,
}

/// The assembling range of the slider displacement, µm, and which loop limits each end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AssemblyRange {
    /// Smallest Δu that assembles, µm.
    pub du_min_um: f64,
    /// Largest Δu that assembles, µm.
    pub du_max_um: f64,
    /// Loop whose discriminant vanishes at `du_min_um` (`"I"` or `"II"`).
    pub limit_min: &'static str,
    /// Loop whose discriminant vanishes at `du_max_um`.
    pub limit_max: &'static str,
}

/// A moving link of the mechanism (seed numbering).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MovingLink {
    /// Link 2, M0M.
    Link2,
    /// Link 3, MF with the tip N.
    Link3,
    /// Link 4, ABF.
    Link4,
    /// Link 6, AA0.
    Link6,
    /// Link 5, the slider.
    Slider,
}

/// The PRBM with its assembly mode and tip offset resolved: the object every analysis uses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Linkage {
    /// The validated design.
    pub design: Design,
    /// FN, µm: given, or synthesised (section 2.8).
    pub p_um: f64,
    /// Whether p was synthesised.
    pub p_synthesised: bool,
    /// Sign of sin(γ − δ) at u0 (orientation of dyad B-A-A0), ±1.
    pub orientation_i: f64,
    /// Sign of sin(β − α) at u0 (orientation of dyad M0-M-F), ±1.
    pub orientation_ii: f64,
    /// Angles at u0.
    pub neutral: Angles,
    /// Where the mechanism assembles.
    pub range: AssemblyRange,
    /// e^{iζ} cached.
    zeta_dir: [f64; 2],
}

/// Half-angle `tan(θ/2) = num/den` to (cos θ, sin θ) without trigonometry.
#[inline(always)]
fn half_angle_to_dir(num: f64, den: f64) -> Vector2<f64> {
    let n2 = num * num;
    let d2 = den * den;
    let s = n2 + d2;
    Vector2::new((d2 - n2) / s, 2.0 * num * den / s)
}

#[inline(always)]
fn select(cond: bool, a: Vector2<f64>, b: Vector2<f64>) -> Vector2<f64> {
    if cond {
        a
    } else {
        b
    }
}

impl Linkage {
    /// Builds the linkage: picks the assembly mode at u0, synthesises p if absent, finds the
    /// assembling range.
    ///
    /// # Errors
    /// [`KinematicsError::DoesNotAssemble`] when the design does not close at u0.
    pub fn new(design: Design) -> Result<Self, KinematicsError> {
        let mut linkage = Linkage {
            p_um: design.p_um.unwrap_or(0.0),
            p_synthesised: design.p_um.is_none(),
            orientation_i: 1.0,
            orientation_ii: 1.0,
            neutral: Angles { alpha: 0.0, beta: 0.0, gamma: 0.0, delta: 0.0, chi: 0.0 },
            range: AssemblyRange { du_min_um: 0.0, du_max_um: 0.0, limit_min: "I", limit_max: "I" },
            zeta_dir: [design.zeta_rad.cos(), design.zeta_rad.sin()],
            design,
        };
        let u0 = linkage.design.u0_um;
        let (o_i, o_ii) = linkage.orientations_of_roots(u0);
        let disc_i = o_i.is_some();
        match (o_i, o_ii) {
            (Some(oi), Some(oii)) => {
                linkage.orientation_i = oi;
                linkage.orientation_ii = oii;
            }
            _ => return Err(KinematicsError::DoesNotAssemble { u_um: u0, du_um: 0.0, loop_name: if !disc_i { "I" } else { "II" }, du_min_um: 0.0, du_max_um: 0.0 }),
        }
        linkage.range = linkage.find_range();
        let dirs = linkage.directions_unchecked(u0);
        linkage.neutral = angles_of(&dirs);
        if linkage.p_synthesised {
            let pose = linkage.pose_from(0.0, u0, &dirs);
            linkage.p_um = tip_offset_wall_parallel(&pose, linkage.design.b_um).unwrap_or(0.0);
        }
        Ok(linkage)
    }

    /// Reads a design file and builds its linkage; a design that does not assemble at u0 is
    /// reported against the file's `geometry.u0_um` key.
    ///
    /// # Errors
    /// [`InputError`] naming file, line and key.
    pub fn from_path(path: &std::path::Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Io { path: path.to_path_buf(), source })?;
        let design = Design::from_toml_str(&text, path)?;
        let linkage = Self::new(design).map_err(|e| InputError::Invalid {
            at: Location { file: path.to_path_buf(), line: locate_key(&text, "geometry", "u0_um"), key: "geometry.u0_um".into() },
            problem: e.to_string(),
            hint: "check the link lengths and u0: loop I needs |d - g| <= |B - A0| <= d + g at u0".into(),
        })?;
        if linkage.p_synthesised && !(linkage.p_um > 0.0) {
            return Err(InputError::Invalid {
                at: Location { file: path.to_path_buf(), line: locate_key(&text, "geometry", "assembly_loop_ii"), key: "geometry.assembly_loop_ii".into() },
                problem: format!("in this assembly mode the wall-parallel tip would sit at FN = {:.3} µm, behind F", linkage.p_um),
                hint: "choose the other root sign of eq. (18) or (21), or give p_um".into(),
            });
        }
        Ok(linkage)
    }

    /// The paper's Table 1 linkage.
    pub fn paper() -> Self {
        Self::new(Design::paper()).expect("the bundled design assembles at u0")
    }

    /// Orientations of the roots selected by the design's signs at `u` (used once, at u0).
    fn orientations_of_roots(&self, u: f64) -> (Option<f64>, Option<f64>) {
        let s_i = self.design.assembly_loop_i.value();
        let s_ii = self.design.assembly_loop_ii.value();
        let (gamma, delta, disc_i) = self.loop_i_root(u, s_i);
        if disc_i < 0.0 {
            return (None, None);
        }
        let o_i = cross(delta, gamma).signum();
        let chi = self.chi_dir(delta);
        let (alpha, beta, disc_ii) = self.loop_ii_root(u, chi, s_ii);
        if disc_ii < 0.0 {
            return (Some(o_i), None);
        }
        (Some(o_i), Some(cross(alpha, beta).signum()))
    }

    /// One root of loop I (eqs. 15-18): (e^{iγ}, e^{iδ}, radicand).
    #[inline(always)]
    fn loop_i_root(&self, u: f64, sign: f64) -> (Vector2<f64>, Vector2<f64>, f64) {
        let Design { d_um: d, g_um: g, h_a_um: h_a, .. } = self.design;
        let k = d * d - g * g - h_a * h_a - u * u;
        let disc = loop_i_discriminant(d, g, h_a, u);
        let root = disc.max(0.0).sqrt();
        let gamma = half_angle_to_dir(2.0 * g * u + sign * root, k - 2.0 * g * h_a);
        let delta = Vector2::new(h_a - g * gamma.x, -u - g * gamma.y) / d;
        (gamma, delta, disc)
    }

    /// e^{iχ} = −e^{iδ} e^{iζ} (eq. 20).
    #[inline(always)]
    fn chi_dir(&self, delta: Vector2<f64>) -> Vector2<f64> {
        let [cz, sz] = self.zeta_dir;
        Vector2::new(-(delta.x * cz - delta.y * sz), -(delta.y * cz + delta.x * sz))
    }

    /// One root of loop II (eq. 21): (e^{iα}, e^{iβ}, radicand).
    #[inline(always)]
    fn loop_ii_root(&self, u: f64, chi: Vector2<f64>, sign: f64) -> (Vector2<f64>, Vector2<f64>, f64) {
        let Design { a_um: a, b_um: b, c_um: c, h_b_um: h_b, .. } = self.design;
        let wx = h_b - c * chi.x;
        let wy = u - c * chi.y;
        let w2 = wx * wx + wy * wy;
        let disc = 4.0 * b * b * w2 - (a * a - b * b - w2).powi(2);
        let root = disc.max(0.0).sqrt();
        let beta = half_angle_to_dir(-2.0 * b * wy + sign * root, a * a - w2 - b * b - 2.0 * b * wx);
        let alpha = Vector2::new(wx - b * beta.x, wy - b * beta.y) / a;
        (alpha, beta, disc)
    }

    /// Link directions at slider coordinate `u` (µm) on the followed branch, without checking
    /// assembly (the radicands are returned for the caller to check). Branch-free.
    #[inline(always)]
    pub fn directions_unchecked(&self, u: f64) -> Directions {
        let (g_p, d_p, disc_i) = self.loop_i_root(u, 1.0);
        let (g_m, d_m, _) = self.loop_i_root(u, -1.0);
        let plus_i = cross(d_p, g_p) * self.orientation_i > 0.0;
        let gamma = select(plus_i, g_p, g_m);
        let delta = select(plus_i, d_p, d_m);
        let chi = self.chi_dir(delta);
        let (a_p, b_p, disc_ii) = self.loop_ii_root(u, chi, 1.0);
        let (a_m, b_m, _) = self.loop_ii_root(u, chi, -1.0);
        let plus_ii = cross(a_p, b_p) * self.orientation_ii > 0.0;
        Directions { gamma, delta, chi, alpha: select(plus_ii, a_p, a_m), beta: select(plus_ii, b_p, b_m), disc_i, disc_ii }
    }

    fn check_finite(du_um: f64) -> Result<(), KinematicsError> {
        if du_um.is_finite() {
            Ok(())
        } else {
            Err(KinematicsError::NonFinite { what: "slider displacement Δu" })
        }
    }

    /// Link directions at slider displacement Δu (µm from u0).
    ///
    /// # Errors
    /// [`KinematicsError::DoesNotAssemble`] outside [`Linkage::range`].
    pub fn directions(&self, du_um: f64) -> Result<Directions, KinematicsError> {
        Self::check_finite(du_um)?;
        let u = self.design.u0_um + du_um;
        let dirs = self.directions_unchecked(u);
        let outside = du_um < self.range.du_min_um - 1e-9 || du_um > self.range.du_max_um + 1e-9;
        if dirs.disc_i < 0.0 || dirs.disc_ii < 0.0 || outside {
            return Err(KinematicsError::DoesNotAssemble {
                u_um: u,
                du_um,
                loop_name: if dirs.disc_i < 0.0 {
                    "I"
                } else if dirs.disc_ii < 0.0 {
                    "II"
                } else if du_um < 0.0 {
                    self.range.limit_min
                } else {
                    self.range.limit_max
                },
                du_min_um: self.range.du_min_um,
                du_max_um: self.range.du_max_um,
            });
        }
        Ok(dirs)
    }

    /// Scans outward from u0 for the first Δu where a radicand turns negative, then bisects.
    fn find_range(&self) -> AssemblyRange {
        let u0 = self.design.u0_um;
        let span = 2.0 * (self.design.a_um + self.design.b_um + self.design.c_um + self.design.g_um + self.design.d_um);
        let limit = |dir: f64| -> (f64, &'static str) {
            let failing = |du: f64| {
                let d = self.directions_unchecked(u0 + du);
                // A change of orientation also ends the branch (only possible through a dead centre).
                let oi = cross(d.delta, d.gamma) * self.orientation_i;
                let oii = cross(d.alpha, d.beta) * self.orientation_ii;
                if d.disc_i < 0.0 || oi <= 0.0 {
                    Some("I")
                } else if d.disc_ii < 0.0 || oii <= 0.0 {
                    Some("II")
                } else {
                    None
                }
            };
            let step = 0.25;
            let mut inside: f64 = 0.0;
            let mut n = 1;
            while inside.abs() < span {
                let trial = dir * step * n as f64;
                if let Some(which) = failing(trial) {
                    let (mut lo, mut hi) = (inside, trial);
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        if failing(mid).is_some() {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    return (lo, which);
                }
                inside = trial;
                n += 1;
            }
            (inside, "none (search span)")
        };
        let (du_min, lmin) = limit(-1.0);
        let (du_max, lmax) = limit(1.0);
        AssemblyRange { du_min_um: du_min, du_max_um: du_max, limit_min: lmin, limit_max: lmax }
    }

    fn pose_from(&self, du_um: f64, u: f64, d: &Directions) -> Pose {
        let dz = &self.design;
        let m0 = Point2::new(-dz.h_b_um, 0.0);
        let b = Point2::new(0.0, u);
        let m = m0 + d.alpha * dz.a_um;
        let f = m + d.beta * dz.b_um;
        Pose { du_um, u_um: u, angles: angles_of(d), m0, m, f, b, a: b + d.delta * dz.d_um, a0: Point2::new(dz.h_a_um, 0.0), n: m + d.beta * (dz.b_um + self.p_um) }
    }

    /// Positions of all joints and of the tip at Δu (eqs. 14-21, 33).
    ///
    /// # Errors
    /// [`KinematicsError::DoesNotAssemble`] outside the assembling range.
    ///
    /// ```
    /// let linkage = microlancet::kinematics::Linkage::paper();
    /// let pose = linkage.pose(0.0).unwrap();
    /// // B sits on the y axis at u0 = 192.5 µm.
    /// assert!((pose.b.y - 192.5).abs() < 1e-12 && pose.b.x == 0.0);
    /// // Loop I closes: |A − A0| = g.
    /// assert!(((pose.a - pose.a0).norm() - 339.6).abs() < 1e-9);
    /// ```
    pub fn pose(&self, du_um: f64) -> Result<Pose, KinematicsError> {
        let d = self.directions(du_um)?;
        Ok(self.pose_from(du_um, self.design.u0_um + du_um, &d))
    }

    /// Loop-closure residuals of a pose, µm: loop I |A + g e^{iγ} − A0| and loop II
    /// |F + c e^{iχ} − B|, plus the rigid-plate check ||F − A| − e|.
    pub fn closure_residuals_um(&self, pose: &Pose) -> [f64; 3] {
        let dz = &self.design;
        let e_gamma = Vector2::new(pose.angles.gamma.cos(), pose.angles.gamma.sin());
        let e_chi = Vector2::new(pose.angles.chi.cos(), pose.angles.chi.sin());
        [(pose.a + e_gamma * dz.g_um - pose.a0).norm(), (pose.f + e_chi * dz.c_um - pose.b).norm(), ((pose.f - pose.a).norm() - dz.e_um).abs()]
    }

    /// Angular rates for slider rate `u_dot` (any time unit), rad per that unit.
    /// δ̇ from loop I (the seed's missing eqs. 22-25), γ̇ eq. (26), β̇ eq. (27) and α̇ eq. (28)
    /// with the sign of the c δ̇ term corrected.
    ///
    /// # Errors
    /// Outside the range, or [`KinematicsError::Singular`] at a dead centre.
    pub fn rates(&self, du_um: f64, u_dot: f64) -> Result<Rates, KinematicsError> {
        let d = self.directions(du_um)?;
        self.rates_from(du_um, &d, u_dot)
    }

    fn rates_from(&self, du_um: f64, d: &Directions, u_dot: f64) -> Result<Rates, KinematicsError> {
        let dz = &self.design;
        let sin_delta_minus_gamma = cross(d.gamma, d.delta);
        let sin_alpha_minus_beta = cross(d.beta, d.alpha);
        if sin_delta_minus_gamma.abs() < 1e-12 {
            return Err(KinematicsError::Singular { du_um, what: "loop I dead centre, sin(δ − γ) = 0" });
        }
        if sin_alpha_minus_beta.abs() < 1e-12 {
            return Err(KinematicsError::Singular { du_um, what: "loop II dead centre, sin(α − β) = 0" });
        }
        let delta_dot = u_dot * d.gamma.y / (dz.d_um * sin_delta_minus_gamma);
        let gamma_dot = -u_dot * d.delta.y / (sin_delta_minus_gamma * dz.g_um);
        // e^{i(δ+ζ)} = −e^{iχ}; sin(δ + ζ − α) = cross(e^{iα}, e^{i(δ+ζ)}).
        let bf = -d.chi;
        let sin_dz_alpha = cross(d.alpha, bf);
        let sin_dz_beta = cross(d.beta, bf);
        let beta_dot = (u_dot * d.alpha.y - dz.c_um * delta_dot * sin_dz_alpha) / (dz.b_um * sin_alpha_minus_beta);
        let alpha_dot = -(u_dot * d.beta.y - dz.c_um * delta_dot * sin_dz_beta) / (dz.a_um * sin_alpha_minus_beta);
        Ok(Rates { alpha: alpha_dot, beta: beta_dot, gamma: gamma_dot, delta: delta_dot })
    }

    /// Angular rates and accelerations for slider rate `u_dot` (µm per any time unit) and
    /// acceleration `u_ddot` (µm per that unit squared), rad per unit and per unit squared, from
    /// the second time derivatives of loops (14) and (19).
    ///
    /// # Errors
    /// As [`Linkage::rates`].
    pub fn accelerations(&self, du_um: f64, u_dot: f64, u_ddot: f64) -> Result<(Rates, Rates), KinematicsError> {
        let d = self.directions(du_um)?;
        let r = self.rates_from(du_um, &d, u_dot)?;
        let dz = &self.design;
        // Loop I: d δ̈ e⊥_δ + g γ̈ e⊥_γ = −(0, ü) + d δ̇² e_δ + g γ̇² e_γ.
        let z_i = Vector2::new(0.0, -u_ddot) + d.delta * (dz.d_um * r.delta * r.delta) + d.gamma * (dz.g_um * r.gamma * r.gamma);
        let (x, y) = solve_two_directions(perp(d.delta), perp(d.gamma), z_i).ok_or(KinematicsError::Singular { du_um, what: "loop I dead centre" })?;
        let (delta_dd, gamma_dd) = (x / dz.d_um, y / dz.g_um);
        // Loop II: a α̈ e⊥_α + b β̈ e⊥_β = (0, ü) + a α̇² e_α + b β̇² e_β − c δ̈ e⊥_χ + c δ̇² e_χ.
        let z_ii = Vector2::new(0.0, u_ddot) + d.alpha * (dz.a_um * r.alpha * r.alpha) + d.beta * (dz.b_um * r.beta * r.beta) - perp(d.chi) * (dz.c_um * delta_dd)
            + d.chi * (dz.c_um * r.delta * r.delta);
        let (x, y) = solve_two_directions(perp(d.alpha), perp(d.beta), z_ii).ok_or(KinematicsError::Singular { du_um, what: "loop II dead centre" })?;
        Ok((r, Rates { alpha: x / dz.a_um, beta: y / dz.b_um, gamma: gamma_dd, delta: delta_dd }))
    }

    /// Tip position N = M0 + a e^{iα} + (b + p) e^{iβ} (eq. 33), µm.
    ///
    /// # Errors
    /// Outside the assembling range.
    pub fn tip(&self, du_um: f64) -> Result<Point2<f64>, KinematicsError> {
        Ok(self.pose(du_um)?.n)
    }

    /// Tip velocity v_N = i a α̇ e^{iα} + i (b + p) β̇ e^{iβ} (eq. 34), µm per unit of u̇'s time.
    ///
    /// # Errors
    /// As [`Linkage::rates`].
    pub fn tip_velocity(&self, du_um: f64, u_dot: f64) -> Result<Vector2<f64>, KinematicsError> {
        let d = self.directions(du_um)?;
        let r = self.rates_from(du_um, &d, u_dot)?;
        Ok(perp(d.alpha) * (self.design.a_um * r.alpha) + perp(d.beta) * ((self.design.b_um + self.p_um) * r.beta))
    }

    /// Tip acceleration (eq. 35), µm per unit time squared.
    ///
    /// # Errors
    /// As [`Linkage::rates`].
    pub fn tip_acceleration(&self, du_um: f64, u_dot: f64, u_ddot: f64) -> Result<Vector2<f64>, KinematicsError> {
        let d = self.directions(du_um)?;
        let (r, acc) = self.accelerations(du_um, u_dot, u_ddot)?;
        let a = self.design.a_um;
        let bp = self.design.b_um + self.p_um;
        Ok(perp(d.alpha) * (a * acc.alpha) - d.alpha * (a * r.alpha * r.alpha) + perp(d.beta) * (bp * acc.beta) - d.beta * (bp * r.beta * r.beta))
    }

    /// Kinematic mechanical advantage ρ_k = |u̇| / |v_N| (eqs. 32, 36), dimensionless.
    ///
    /// # Errors
    /// As [`Linkage::rates`].
    pub fn rho_k(&self, du_um: f64) -> Result<f64, KinematicsError> {
        let d = self.directions(du_um)?;
        let r = self.rates_from(du_um, &d, 1.0)?;
        Ok(self.rho_k_from(&d, &r))
    }

    /// Eq. (36) from directions and unit-u̇ rates.
    #[inline(always)]
    fn rho_k_from(&self, d: &Directions, r: &Rates) -> f64 {
        let a = self.design.a_um;
        let bp = self.design.b_um + self.p_um;
        let cos_ab = d.alpha.dot(&d.beta);
        let denom = 2.0 * a * bp * r.alpha * r.beta * cos_ab + a * a * r.alpha * r.alpha + bp * bp * r.beta * r.beta;
        (1.0 / denom).sqrt()
    }

    /// Tip position (µm) and ρ_k (dimensionless) for many Δu (µm) at once, into caller-owned
    /// slices of equal length.
    /// The inner loop is branch-free so the compiler can vectorise it.
    ///
    /// # Errors
    /// [`KinematicsError::DoesNotAssemble`] naming the first Δu outside the range; the output
    /// slices are then zero-filled, never NaN.
    pub fn evaluate_batch(&self, du_um: &[f64], tip_x_um: &mut [f64], tip_y_um: &mut [f64], rho_k: &mut [f64]) -> Result<(), KinematicsError> {
        let n = du_um.len().min(tip_x_um.len()).min(tip_y_um.len()).min(rho_k.len());
        let dz = &self.design;
        let (a, b, c, dd) = (dz.a_um, dz.b_um, dz.c_um, dz.d_um);
        let bp = b + self.p_um;
        let (lo, hi) = (self.range.du_min_um, self.range.du_max_um);
        let mut bad = 0u32;
        for i in 0..n {
            let du = du_um[i];
            let d = self.directions_unchecked(dz.u0_um + du);
            bad += u32::from(!(du >= lo && du <= hi));
            let s_dg = cross(d.gamma, d.delta);
            let s_ab = cross(d.beta, d.alpha);
            let delta_dot = d.gamma.y / (dd * s_dg);
            let bf = -d.chi;
            let beta_dot = (d.alpha.y - c * delta_dot * cross(d.alpha, bf)) / (b * s_ab);
            let alpha_dot = -(d.beta.y - c * delta_dot * cross(d.beta, bf)) / (a * s_ab);
            let denom = 2.0 * a * bp * alpha_dot * beta_dot * d.alpha.dot(&d.beta) + a * a * alpha_dot * alpha_dot + bp * bp * beta_dot * beta_dot;
            tip_x_um[i] = -dz.h_b_um + a * d.alpha.x + bp * d.beta.x;
            tip_y_um[i] = a * d.alpha.y + bp * d.beta.y;
            rho_k[i] = (1.0 / denom).sqrt();
        }
        if bad > 0 {
            let first = du_um[..n].iter().position(|&du| !(du >= lo && du <= hi)).unwrap_or(0);
            tip_x_um[..n].fill(0.0);
            tip_y_um[..n].fill(0.0);
            rho_k[..n].fill(0.0);
            self.directions(du_um[first])?;
            return Err(KinematicsError::NonFinite { what: "slider displacement Δu" });
        }
        Ok(())
    }

    /// Velocity of a point `p_um` fixed on a moving link at Δu, for slider rate `u_dot`
    /// (µm per unit of u̇'s time): the Jacobian that turns a contact force anywhere on the
    /// mechanism into a generalised force on the slider (virtual work).
    ///
    /// # Errors
    /// As [`Linkage::rates`].
    pub fn point_velocity(&self, du_um: f64, link: MovingLink, p_um: Point2<f64>, u_dot: f64) -> Result<Vector2<f64>, KinematicsError> {
        Ok(point_velocity_at(&self.pose(du_um)?, &self.rates(du_um, u_dot)?, link, p_um, u_dot))
    }

    /// Relative rotations of the six hinges from the neutral pose, rad, in the order
    /// [M0 (1-2), M (2-3), F (3-4), A (4-6), A0 (6-1), B (4-5)] (seed section 2.11).
    pub fn hinge_rotations(&self, angles: &Angles) -> [f64; 6] {
        let n = &self.neutral;
        let phi2 = wrap(angles.alpha - n.alpha);
        let phi3 = wrap(angles.beta - n.beta);
        let phi4 = wrap(angles.delta - n.delta);
        let phi6 = wrap(angles.gamma - n.gamma);
        [phi2, phi3 - phi2, phi4 - phi3, phi6 - phi4, -phi6, phi4]
    }

    /// Rates of the six hinge rotations for unit u̇, rad/µm, same order as
    /// [`Linkage::hinge_rotations`].
    pub fn hinge_rates(r: &Rates) -> [f64; 6] {
        [r.alpha, r.beta - r.alpha, r.delta - r.beta, r.gamma - r.delta, -r.gamma, r.delta]
    }
}

/// Velocity of a point fixed on `link`, from a pose and its rates for slider rate `u_dot`
/// (see [`Linkage::point_velocity`]), µm per unit of u̇'s time.
pub fn point_velocity_at(pose: &Pose, r: &Rates, link: MovingLink, p_um: Point2<f64>, u_dot: f64) -> Vector2<f64> {
    let spin = |w: f64, about: Point2<f64>| perp(p_um - about) * w;
    match link {
        MovingLink::Link2 => spin(r.alpha, pose.m0),
        MovingLink::Link3 => perp(pose.m - pose.m0) * r.alpha + spin(r.beta, pose.m),
        MovingLink::Link4 => Vector2::new(0.0, u_dot) + spin(r.delta, pose.b),
        MovingLink::Link6 => spin(r.gamma, pose.a0),
        MovingLink::Slider => Vector2::new(0.0, u_dot),
    }
}

/// Wraps an angle difference to (−π, π].
pub fn wrap(angle: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let a = angle.rem_euclid(two_pi);
    if a > std::f64::consts::PI {
        a - two_pi
    } else {
        a
    }
}

fn angles_of(d: &Directions) -> Angles {
    Angles { alpha: d.alpha.y.atan2(d.alpha.x), beta: d.beta.y.atan2(d.beta.x), gamma: d.gamma.y.atan2(d.gamma.x), delta: d.delta.y.atan2(d.delta.x), chi: d.chi.y.atan2(d.chi.x) }
}

/// Radicand of eq. (18) in compact form, 4g²(u² + h_a²) − (d² − g² − h_a² − u²)², µm⁴, for the
/// lengths d, g, h_a and the slider coordinate u in µm.
pub fn loop_i_discriminant(d: f64, g: f64, h_a: f64, u: f64) -> f64 {
    let k = d * d - g * g - h_a * h_a - u * u;
    4.0 * g * g * (u * u + h_a * h_a) - k * k
}

/// Why a design's loops do not close at u0: the geometry key to change, the problem and the fix.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosureFailure {
    /// Key of `[geometry]` the message is filed under.
    pub key: &'static str,
    /// One line: which loop, at which u0, with the link lengths involved.
    pub problem: String,
    /// How to make it close.
    pub hint: String,
}

/// Checks that both loops close at u0 on the design's root signs (what [`Linkage::new`]
/// requires), and says why not: loop I is the triangle A0-A-B (links g = AA0 and d = BA over the
/// span |A0B|), loop II the triangle M0-M-F (a = M0M, b = MF over |M0F|, F placed by loop I). A
/// triangle closes when its longest side is at most the sum of the other two; the key blamed is
/// that longest side when it is a link, or else `u0_um` when some u0 would close loop I, or else
/// the shorter link.
pub fn closure_failure_at_u0(design: &Design) -> Option<ClosureFailure> {
    let linkage = Linkage {
        p_um: 0.0,
        p_synthesised: true,
        orientation_i: 1.0,
        orientation_ii: 1.0,
        neutral: Angles { alpha: 0.0, beta: 0.0, gamma: 0.0, delta: 0.0, chi: 0.0 },
        range: AssemblyRange { du_min_um: 0.0, du_max_um: 0.0, limit_min: "I", limit_max: "I" },
        zeta_dir: [design.zeta_rad.cos(), design.zeta_rad.sin()],
        design: design.clone(),
    };
    let u0 = design.u0_um;
    let (_, delta, disc_i) = linkage.loop_i_root(u0, design.assembly_loop_i.value());
    if disc_i < 0.0 {
        let span = design.h_a_um.hypot(u0);
        let mut failure = triangle_failure("I (A0-A-B)", u0, ("g_um", "AA0", design.g_um), ("d_um", "BA", design.d_um), ("|A0B|", span), "h_a_um, u0_um");
        // A span too long that the slider's place alone would shorten enough (|A0B| ≥ h_a at
        // u0 = 0) is u0's fault; one that no u0 closes, the links'.
        if span > design.d_um + design.g_um && design.h_a_um <= design.d_um + design.g_um {
            failure.key = "u0_um";
        }
        return Some(failure);
    }
    let chi = linkage.chi_dir(delta);
    let (_, _, disc_ii) = linkage.loop_ii_root(u0, chi, design.assembly_loop_ii.value());
    if disc_ii < 0.0 {
        let span = (design.h_b_um - design.c_um * chi.x).hypot(u0 - design.c_um * chi.y);
        return Some(triangle_failure("II (M0-M-F)", u0, ("a_um", "M0M", design.a_um), ("b_um", "MF", design.b_um), ("|M0F|", span), "c_um, h_b_um, u0_um"));
    }
    None
}

/// The message of a loop triangle that does not close: two links (key, name, length) over a span.
fn triangle_failure(loop_name: &str, u0: f64, one: (&'static str, &str, f64), two: (&'static str, &str, f64), (span_name, span): (&str, f64), span_keys: &str) -> ClosureFailure {
    let lengths = format!("{} = {} = {:.2} µm, {} = {} = {:.2} µm, span {span_name} = {span:.2} µm", one.1, one.0, one.2, two.1, two.0, two.2);
    let (long, short) = if one.2 >= two.2 { (one, two) } else { (two, one) };
    if span > long.2 {
        ClosureFailure {
            key: short.0,
            problem: format!("loop {loop_name} cannot close at u0 = {u0} µm: the span {span_name} is longer than {} + {} ({lengths})", one.1, two.1),
            hint: format!("lengthen {} or {} to {} + {} ≥ {span:.2} µm, or shorten the span ({span_keys})", short.0, long.0, one.0, two.0),
        }
    } else {
        ClosureFailure {
            key: long.0,
            problem: format!("loop {loop_name} cannot close at u0 = {u0} µm: {} is longer than {} + {span_name} ({lengths})", long.1, short.1),
            hint: format!("shorten {} to at most {:.2} µm ({} + the span), or lengthen {}", long.0, short.2 + span, short.0, short.0),
        }
    }
}

/// Intersection of the lines p1 + s·d1 and p2 + t·d2 (points in µm, directions of any length),
/// µm; `None` when parallel.
pub fn line_intersection(p1: Point2<f64>, d1: Vector2<f64>, p2: Point2<f64>, d2: Vector2<f64>) -> Option<Point2<f64>> {
    let det = cross(d1, d2);
    if det.abs() < 1e-12 * d1.norm() * d2.norm() {
        return None;
    }
    let s = cross(p2 - p1, d2) / det;
    Some(p1 + d1 * s)
}

/// Instant centre P41 of link 4 relative to the frame (seed eq. 8, Figure 7): on the normal to
/// v_B through B (the horizontal y = u) and on line A0A. `None` when link 6 is horizontal.
pub fn instant_centre_p41(pose: &Pose) -> Option<Point2<f64>> {
    line_intersection(pose.b, Vector2::x(), pose.a0, pose.a - pose.a0)
}

/// Instant centre P31 of link 3 relative to the frame (seed eq. 9): on line M0M and, by
/// Kennedy's theorem, on line P41-F (F = P34). `None` when the lines are parallel.
pub fn instant_centre_p31(pose: &Pose) -> Option<Point2<f64>> {
    let p41 = instant_centre_p41(pose)?;
    line_intersection(pose.m0, pose.m - pose.m0, p41, pose.f - p41)
}

/// Tip offset FN = p that puts N on the horizontal through P31, so that v_N = ω₃ × P31N is
/// parallel to y, the lumen wall (design condition of section 2.8), µm. `None` when MF is
/// horizontal or P31 does not exist.
pub fn tip_offset_wall_parallel(pose: &Pose, b_um: f64) -> Option<f64> {
    let p31 = instant_centre_p31(pose)?;
    let e_beta = (pose.f - pose.m) / b_um;
    (e_beta.y.abs() > 1e-12).then(|| (p31.y - pose.m.y) / e_beta.y - b_um)
}
