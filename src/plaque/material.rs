//! The solid's material: Stable Neo-Hookean in plane strain, from E, ν, ρ and G_c.
//!
//! Smith, de Goes and Kim (2018), "Stable Neo-Hookean Flesh Simulation", ACM TOG 37(2):12, without
//! the log(I_C + 1) term: Ψ(F) = μ'/2 (I_C − 3) + λ'/2 (J − α)², α = 1 + μ'/λ', which is rest-stable,
//! inversion-safe (no log J) and stress-free at F = I. Plane strain: F is the in-plane 2×2 block and
//! F₃₃ = 1, so I_C = tr(FᵀF) + 1 and J = det F.
//!
//! The Lamé pair (μ', λ') is chosen so that the small-strain limit is plane-strain linear elasticity
//! with the 3-D Lamé constants μ = E/(2(1+ν)), λ = Eν/((1+ν)(1−2ν)). Expanding Ψ(I + H) to second
//! order gives μ'/2 (H₁₁ − H₂₂)² + μ'/2 (H₁₂ + H₂₁)² + λ'/2 (tr H)², while μ|ε|² + λ/2 (tr ε)² is
//! μ/2 (H₁₁ − H₂₂)² + μ/2 (H₁₂ + H₂₁)² + (λ + μ)/2 (tr H)²: hence **μ' = μ, λ' = λ + μ** (derived here;
//! the paper's 3-D reparametrisation does not apply to the plane-strain restriction).
//!
//! The volumetric term uses the mean dilatation J̄ of the two triangles of a mesh quadrilateral
//! (see [`crate::plaque`]), which keeps linear triangles free of volumetric locking up to ν = 0.49:
//! P = μ' F + λ' (J̄ − α) cof F.

use super::error::{check_positive, check_range, PlaqueError};
use crate::units;

/// One material of the window (plaque or media), in file units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidMaterial {
    /// Young's modulus E, MPa.
    pub youngs_modulus_mpa: f64,
    /// Poisson's ratio ν, dimensionless, in [0, 0.5).
    pub poisson_ratio: f64,
    /// Density, kg/m³ (before mass scaling).
    pub density_kg_per_m3: f64,
    /// Fracture energy G_c, J/m² (the cut law's toughness; 0 cuts for free).
    pub fracture_energy_j_per_m2: f64,
    /// Tensile failure strain ε_f, dimensionless, in (0, 5): the material under an edge whose drive
    /// cannot push G_c t fails at the stretch 1 + ε_f, and the edge's grip then slips.
    pub failure_strain: f64,
}

/// Largest Poisson ratio the model is documented for (linear triangles with mean dilatation).
pub const MAX_POISSON_RATIO: f64 = 0.49;

impl SolidMaterial {
    /// Checks the admissible ranges; `which` (`plaque` or `media`) prefixes the field names.
    ///
    /// E > 0 MPa, ν ∈ [0, 0.49] (a compressible model: ν → 0.5 is incompressible), ρ > 0 kg/m³,
    /// G_c ≥ 0 J/m², ε_f ∈ (0, 5).
    pub fn validate(&self, which: &str) -> Result<(), PlaqueError> {
        check_positive(&format!("{which}.youngs_modulus_mpa"), self.youngs_modulus_mpa, "give a positive Young's modulus in MPa (soft tissue 0.01-10 MPa)")?;
        check_range(
            &format!("{which}.poisson_ratio"),
            self.poisson_ratio,
            0.0,
            MAX_POISSON_RATIO,
            false,
            "[0, 0.49] (MAX_POISSON_RATIO)",
            "the plane-strain model is compressible: use ν ≤ 0.49 (soft tissue 0.45-0.49)",
        )?;
        check_positive(&format!("{which}.density_kg_per_m3"), self.density_kg_per_m3, "give a positive density in kg/m³ (tissue ≈ 1050)")?;
        check_range(
            &format!("{which}.fracture_energy_j_per_m2"),
            self.fracture_energy_j_per_m2,
            0.0,
            f64::INFINITY,
            false,
            "[0, ∞)",
            "the fracture energy G_c is a non-negative J/m² (arterial tissue 20-300 J/m²)",
        )?;
        let eps = self.failure_strain;
        if !(eps.is_finite() && eps > 0.0 && eps < 5.0) {
            return Err(PlaqueError::OutOfRange {
                field: format!("{which}.failure_strain"),
                value: eps,
                range: "(0, 5)",
                hint: "the tensile failure strain is a positive fraction (plaque 0.01-0.3)",
            });
        }
        Ok(())
    }

    /// Stretch 1 + ε_f at which the material fails in tension, capped by the model's validity
    /// ([`super::STRETCH_LIMIT`]).
    pub fn failure_stretch(&self) -> f64 {
        (1.0 + self.failure_strain).min(super::STRETCH_LIMIT)
    }

    /// 3-D Lamé constants (μ, λ), µN/µm².
    pub fn lame_un_per_um2(&self) -> (f64, f64) {
        let e = units::mpa_to_un_per_um2(self.youngs_modulus_mpa);
        let nu = self.poisson_ratio;
        (e / (2.0 * (1.0 + nu)), e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)))
    }

    /// Plane-strain modulus E* = E/(1 − ν²), µN/µm².
    pub fn plane_strain_modulus_un_per_um2(&self) -> f64 {
        units::mpa_to_un_per_um2(self.youngs_modulus_mpa) / (1.0 - self.poisson_ratio * self.poisson_ratio)
    }

    /// Density, ng/µm³, times `mass_scale`.
    pub fn density_ng_per_um3(&self, mass_scale: f64) -> f64 {
        units::kg_per_m3_to_ng_per_um3(self.density_kg_per_m3) * mass_scale
    }

    /// Shear wave speed √(μ/ρ), µm/µs (= m/s), at a density raised by `mass_scale`.
    pub fn shear_wave_speed_um_per_us(&self, mass_scale: f64) -> f64 {
        (self.lame_un_per_um2().0 / self.density_ng_per_um3(mass_scale)).sqrt()
    }

    /// Plane-strain dilatational wave speed √((λ + 2μ)/ρ), µm/µs, at a density raised by `mass_scale`.
    pub fn dilatational_wave_speed_um_per_us(&self, mass_scale: f64) -> f64 {
        let (mu, lambda) = self.lame_un_per_um2();
        ((lambda + 2.0 * mu) / self.density_ng_per_um3(mass_scale)).sqrt()
    }

    /// Fracture energy, µN/µm.
    pub fn fracture_energy_un_per_um(&self) -> f64 {
        units::j_per_m2_to_un_per_um(self.fracture_energy_j_per_m2)
    }
}

/// The Stable Neo-Hookean constants of one material in solver units (µN/µm²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnhParams {
    /// μ' = μ, µN/µm².
    pub mu: f64,
    /// λ' = λ + μ, µN/µm².
    pub lambda: f64,
    /// α = 1 + μ'/λ'.
    pub alpha: f64,
    /// Ψ(I) = μ'²/(2λ'), µN/µm², subtracted so that the strain energy is zero at rest.
    pub rest_energy: f64,
}

impl SnhParams {
    /// The plane-strain constants of `m` (module docs: μ' = μ, λ' = λ + μ).
    pub fn of(m: &SolidMaterial) -> Self {
        let (mu, lambda3) = m.lame_un_per_um2();
        let lambda = lambda3 + mu;
        Self { mu, lambda, alpha: 1.0 + mu / lambda, rest_energy: mu * mu / (2.0 * lambda) }
    }

    /// First Piola-Kirchhoff stress P = μ' F + λ' (J̄ − α) cof F, µN/µm², of the in-plane
    /// deformation gradient `f` = [F₁₁, F₁₂, F₂₁, F₂₂] with the (mean) dilatation `j_bar`.
    #[inline]
    pub fn stress(&self, f: [f64; 4], j_bar: f64) -> [f64; 4] {
        let k = self.lambda * (j_bar - self.alpha);
        [self.mu * f[0] + k * f[3], self.mu * f[1] - k * f[2], self.mu * f[2] - k * f[1], self.mu * f[3] + k * f[0]]
    }

    /// Deviatoric-part energy density μ'/2 (I_C − 3), µN/µm² (I_C includes F₃₃² = 1).
    #[inline]
    pub fn shear_energy_density(&self, f: [f64; 4]) -> f64 {
        0.5 * self.mu * (f[0] * f[0] + f[1] * f[1] + f[2] * f[2] + f[3] * f[3] - 2.0)
    }

    /// Volumetric energy density λ'/2 ((J̄ − α)² − (1 − α)²), µN/µm², zero at rest.
    #[inline]
    pub fn volumetric_energy_density(&self, j_bar: f64) -> f64 {
        0.5 * self.lambda * ((j_bar - self.alpha).powi(2) - (1.0 - self.alpha).powi(2))
    }

    /// Total energy density of a single triangle (J̄ = J), µN/µm², zero at rest.
    pub fn energy_density(&self, f: [f64; 4]) -> f64 {
        self.shear_energy_density(f) + self.volumetric_energy_density(det(f))
    }
}

/// det F of [F₁₁, F₁₂, F₂₁, F₂₂].
#[inline]
pub fn det(f: [f64; 4]) -> f64 {
    f[0] * f[3] - f[1] * f[2]
}

/// Cauchy stress σ = P Fᵀ / J (in-plane block), µN/µm², as [σ₁₁, σ₁₂, σ₂₁, σ₂₂].
pub fn cauchy(p: [f64; 4], f: [f64; 4]) -> [f64; 4] {
    let j = det(f);
    let inv = if j.abs() > 1e-12 { 1.0 / j } else { 0.0 };
    [(p[0] * f[0] + p[1] * f[1]) * inv, (p[0] * f[2] + p[1] * f[3]) * inv, (p[2] * f[0] + p[3] * f[1]) * inv, (p[2] * f[2] + p[3] * f[3]) * inv]
}

/// Largest principal stretch √λ_max(FᵀF).
pub fn largest_stretch(f: [f64; 4]) -> f64 {
    let c11 = f[0] * f[0] + f[2] * f[2];
    let c22 = f[1] * f[1] + f[3] * f[3];
    let c12 = f[0] * f[1] + f[2] * f[3];
    let mean = 0.5 * (c11 + c22);
    let dev = (0.25 * (c11 - c22).powi(2) + c12 * c12).sqrt();
    (mean + dev).max(0.0).sqrt()
}
