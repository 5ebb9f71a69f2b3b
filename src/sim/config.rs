//! Configuration of the Rapier model: link outlines and material, springs, drive, damping and
//! step settings. Public units: µm, mN, N·m/rad, N/m, s.

use serde::{Deserialize, Serialize};

use crate::sim::error::SimError;
use crate::units;

/// Physical model of the lancet in Rapier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LancetConfig {
    /// In-plane width of the bar links 2, 3 and 6, µm (their outline is a rectangle from pin to pin).
    pub link_width_um: f64,
    /// Out-of-plane thickness of every link, µm.
    pub thickness_um: f64,
    /// Material density, kg/m³.
    pub density_kg_per_m3: f64,
    /// Length of the slider block 5 along the slide axis (y), µm.
    pub slider_length_um: f64,
    /// Width of the slider block 5 across the slide axis (x), µm.
    pub slider_width_um: f64,
    /// Radius of the tip collider at N, µm.
    pub tip_radius_um: f64,
    /// Hinge stiffness override, N·m/rad; `None` takes the design's k.
    pub k_nm_per_rad: Option<f64>,
    /// Viscous damping of the medium, 1/s: every link gets a drag force m·c·v and a drag torque
    /// I·c·ω, i.e. mass-proportional Rayleigh damping C = c·M, which damps every mode with ratio
    /// ζ = c / (2ω) and leaves statics untouched. Applied by [`crate::sim::step_lancet`].
    pub medium_damping_per_s: f64,
    /// Stiffness of the position-program motor on the prismatic input, N/m (= µN/µm). Soft on
    /// purpose (≈ 2.5 × the mechanism's 410 N/m): Rapier computes the motor impulse from the pose
    /// at the start of the step, so a stiff motor turns tiny position offsets into large force
    /// errors; the drive adds a force feed-forward so the slider still follows the program.
    pub drive_stiffness_n_per_m: f64,
    /// Largest force the actuator can exert on the slider, mN (position and force programs).
    pub drive_force_limit_mn: f64,
}

impl Default for LancetConfig {
    fn default() -> Self {
        LancetConfig {
            link_width_um: 20.0,
            thickness_um: units::DEVICE_THICKNESS_UM,
            density_kg_per_m3: units::SILICON_DENSITY_KG_PER_M3,
            slider_length_um: 40.0,
            slider_width_um: 40.0,
            tip_radius_um: 5.0,
            k_nm_per_rad: None,
            medium_damping_per_s: 0.0,
            drive_stiffness_n_per_m: 1.0e3,
            drive_force_limit_mn: 100.0,
        }
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidConfig { field, problem: format!("must be finite and > 0, got {v}") })
    }
}

impl LancetConfig {
    /// Checks that every size, density and stiffness is finite and positive.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("link_width_um", self.link_width_um)?;
        positive("thickness_um", self.thickness_um)?;
        positive("density_kg_per_m3", self.density_kg_per_m3)?;
        positive("slider_length_um", self.slider_length_um)?;
        positive("slider_width_um", self.slider_width_um)?;
        positive("tip_radius_um", self.tip_radius_um)?;
        positive("drive_stiffness_n_per_m", self.drive_stiffness_n_per_m)?;
        positive("drive_force_limit_mn", self.drive_force_limit_mn)?;
        if let Some(k) = self.k_nm_per_rad {
            positive("k_nm_per_rad", k)?;
        }
        if !(self.medium_damping_per_s.is_finite() && self.medium_damping_per_s >= 0.0) {
            return Err(SimError::InvalidConfig { field: "medium_damping_per_s", problem: format!("must be finite and >= 0, got {}", self.medium_damping_per_s) });
        }
        Ok(())
    }

    /// Density in Rapier units, ng/µm³.
    pub fn density_ng_per_um3(&self) -> f64 {
        units::kg_per_m3_to_ng_per_um3(self.density_kg_per_m3)
    }
}

/// Time-stepping settings of the Rapier world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepSettings {
    /// Full step, s.
    pub dt_s: f64,
    /// TGS substeps per step (Rapier's `num_solver_iterations`).
    pub substeps: usize,
    /// Rapier's `length_unit`, µm: the typical object size that scales its tolerances.
    pub length_unit_um: f64,
    /// PGS iterations per substep (Rapier's `num_internal_pgs_iterations`): the loop-closure
    /// error falls about as 1 / iterations and as substep².
    pub pgs_iterations: usize,
}

impl Default for StepSettings {
    /// dt = 0.5 µs, 8 substeps, 16 PGS iterations, length unit 100 µm: reaches the verify
    /// aims (tip and loop < 0.001 µm) and resolves the first mode (period ≈ 33 µs) with ≈ 65 steps.
    fn default() -> Self {
        StepSettings { dt_s: 0.5e-6, substeps: 8, length_unit_um: 100.0, pgs_iterations: 16 }
    }
}

impl StepSettings {
    /// Checks dt > 0, substeps ≥ 1, length unit > 0.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`].
    pub fn validate(&self) -> Result<(), SimError> {
        positive("dt_s", self.dt_s)?;
        positive("length_unit_um", self.length_unit_um)?;
        if self.pgs_iterations == 0 {
            return Err(SimError::InvalidConfig { field: "pgs_iterations", problem: "must be at least 1".into() });
        }
        if self.substeps == 0 {
            return Err(SimError::InvalidConfig { field: "substeps", problem: "must be at least 1".into() });
        }
        Ok(())
    }
}
