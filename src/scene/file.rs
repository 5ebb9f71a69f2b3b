//! The scene file as it is written: serde types that mirror the TOML and only parse.
//!
//! Every quantity carries its unit in the key (`_um`, `_mN`, `_MPa`, `_Hz`, `_deg`, `_s`,
//! `_per_s`, `_J_per_m2`, `_Nm_per_rad`, `_mmHg`, `_bpm`); a key without its unit is an unknown key. Shapes and
//! kinds are plain strings checked by [`crate::scene::Scene`], so that a misplaced key gets a
//! message naming it rather than serde's "did not match any variant".

use serde::{Deserialize, Serialize};

/// A whole scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Scene name, used in reports and default output names.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// The vessel lumen.
    pub lumen: LumenFile,
    /// Plaque discretisation and cut criterion.
    #[serde(default)]
    pub cutting: Option<CuttingFile>,
    /// Plaque deposits, `[[plaque]]`.
    #[serde(default)]
    pub plaque: Vec<PlaqueFile>,
    /// The healthy wall layer under the plaque.
    #[serde(default)]
    pub wall: Option<WallFile>,
    /// The lancet and its placement.
    pub device: DeviceFile,
    /// The stroke program.
    pub stroke: StrokeFile,
    /// The catheter's apposition: how the device is pressed toward the plaque.
    #[serde(default)]
    pub feed: Option<FeedFile>,
    /// Friction of the device against plaque and wall.
    #[serde(default)]
    pub friction: Option<FrictionFile>,
    /// Simulation settings.
    #[serde(default)]
    pub sim: Option<SimFile>,
    /// Output paths.
    #[serde(default)]
    pub output: Option<OutputFile>,
    /// Wall-clearance requirement.
    #[serde(default)]
    pub clearance: Option<ClearanceFile>,
}

/// `[lumen]`: centreline and diameter(s) in the vessel frame (x across, y along the axis).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LumenFile {
    /// `straight`, `tapered`, `arc` or `polyline`.
    pub shape: String,
    /// x of the centreline start, µm (straight, tapered, arc).
    #[serde(default)]
    pub start_x_um: Option<f64>,
    /// y of the centreline start, µm (straight, tapered, arc).
    #[serde(default)]
    pub start_y_um: Option<f64>,
    /// Centreline length along +y, µm (straight, tapered).
    #[serde(default)]
    pub length_um: Option<f64>,
    /// Constant diameter, µm (straight, arc, polyline).
    #[serde(default)]
    pub diameter_um: Option<f64>,
    /// Diameter at the start, µm (tapered).
    #[serde(default)]
    pub diameter_start_um: Option<f64>,
    /// Diameter at the end, µm (tapered).
    #[serde(default)]
    pub diameter_end_um: Option<f64>,
    /// Centreline radius of curvature, µm (arc).
    #[serde(default)]
    pub radius_um: Option<f64>,
    /// Turned angle, deg (arc); positive turns counter-clockwise (toward −x from a start heading +y).
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Centreline vertices `[[x, y], ...]`, µm (polyline).
    #[serde(default)]
    pub points_um: Option<Vec<[f64; 2]>>,
    /// Per-vertex diameters, µm (polyline; instead of `diameter_um`).
    #[serde(default)]
    pub diameters_um: Option<Vec<f64>>,
    /// Blood pressure `[diastolic, systolic]`, mmHg: the lumen pulsates (default `[80, 120]` when
    /// `heart_rate_bpm` is given; neither: a static wall). See [`crate::scene::pulsation`].
    #[serde(default, rename = "pressure_mmHg")]
    pub pressure_mmhg: Option<Vec<f64>>,
    /// Heart rate, bpm (default 60 when `pressure_mmHg` is given).
    #[serde(default)]
    pub heart_rate_bpm: Option<f64>,
    /// Pressure at which the diameters above were measured, mmHg (default: the diastolic).
    #[serde(default, rename = "reference_pressure_mmHg")]
    pub reference_pressure_mmhg: Option<f64>,
    /// Cardiac phase at the start of the run, fraction of the R–R interval in [0, 1) from the R
    /// wave (end-diastole; default 0).
    #[serde(default)]
    pub cardiac_phase: Option<f64>,
}

/// `[cutting]`: the resolution of the deformable plaque and the cut law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CuttingFile {
    /// Element size of the plaque mesh where the device can reach, µm (default 1).
    #[serde(default)]
    pub mesh_um: Option<f64>,
    /// How material separates: `fracture-energy` (default) or `none`.
    #[serde(default)]
    pub cut_law: Option<String>,
    /// The tissue solver: `explicit` (default: mass-scaled dynamics, the reference) or
    /// `quasi-static` (each step an equilibrium).
    #[serde(default)]
    pub solver: Option<String>,
    /// Moved to `[cutting.explicit]`; kept here only to say so.
    #[serde(default)]
    pub max_tool_mach: Option<f64>,
    /// `[cutting.explicit]`: the explicit solver's own settings.
    #[serde(default)]
    pub explicit: Option<ExplicitSolverFile>,
}

/// `[cutting.explicit]`: settings of the explicit tissue solver only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplicitSolverFile {
    /// Mach number of the tool's expected fastest speed against the plaque's slowest mass-scaled
    /// shear wave speed, which sets the plaque's substeps (default 0.05; for a sensitivity study).
    #[serde(default)]
    pub max_tool_mach: Option<f64>,
}

/// One `[[plaque]]` deposit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaqueFile {
    /// `eccentric`, `concentric` or `nodule`.
    pub kind: String,
    /// Eccentric only: `left` or `right` wall (right = +x for a vessel heading +y).
    #[serde(default)]
    pub wall: Option<String>,
    /// Stenoses: `[[s, thickness], ...]`, µm: arc length along the centreline from its start and
    /// the deposit thickness there, linear in between, zero outside.
    #[serde(default)]
    pub profile_um: Option<Vec<[f64; 2]>>,
    /// Nodule: polygon `[[x, y], ...]` in the vessel frame, µm.
    #[serde(default)]
    pub polygon_um: Option<Vec<[f64; 2]>>,
    /// A preset (`fibrous`, `lipid`, `calcified`, `media`) or `custom`.
    pub material: String,
    /// Young's modulus, MPa (overrides the preset; required for `custom`).
    #[serde(default, rename = "youngs_modulus_MPa")]
    pub youngs_modulus_mpa: Option<f64>,
    /// Poisson's ratio (overrides; required for `custom`).
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Density, kg/m³ (overrides; required for `custom`).
    #[serde(default)]
    pub density_kg_per_m3: Option<f64>,
    /// Failure strain (overrides; required for `custom`).
    #[serde(default)]
    pub failure_strain: Option<f64>,
    /// Failure stress, kPa (overrides; required for `custom`).
    #[serde(default, rename = "strength_kPa")]
    pub strength_kpa: Option<f64>,
    /// Fracture energy, J/m² (overrides; required for `custom`).
    #[serde(default, rename = "fracture_energy_J_per_m2")]
    pub fracture_energy_j_per_m2: Option<f64>,
    /// Coulomb friction coefficient against silicon (overrides; required for `custom`).
    #[serde(default)]
    pub friction: Option<f64>,
}

/// `[wall]`: the healthy wall layer (media) under the plaque, deformable where the device reaches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallFile {
    /// Thickness of the deformable wall layer under the plaque, µm (default 200).
    #[serde(default)]
    pub media_thickness_um: Option<f64>,
    /// A preset (default `media`) or `custom`.
    #[serde(default)]
    pub material: Option<String>,
    /// What bare wall the device can reach is: `tissue` (default, the media deformable) or
    /// `rigid` (a Rapier collider, for a study of the mechanism alone).
    #[serde(default)]
    pub bare: Option<String>,
    /// Young's modulus, MPa (overrides the preset).
    #[serde(default, rename = "youngs_modulus_MPa")]
    pub youngs_modulus_mpa: Option<f64>,
    /// Poisson's ratio (overrides).
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Density, kg/m³ (overrides).
    #[serde(default)]
    pub density_kg_per_m3: Option<f64>,
    /// Failure strain (overrides).
    #[serde(default)]
    pub failure_strain: Option<f64>,
    /// Failure stress, kPa: the contact pressure the wall bears before the run is flagged (overrides).
    #[serde(default, rename = "strength_kPa")]
    pub strength_kpa: Option<f64>,
    /// Fracture energy, J/m² (overrides).
    #[serde(default, rename = "fracture_energy_J_per_m2")]
    pub fracture_energy_j_per_m2: Option<f64>,
    /// Coulomb friction coefficient against silicon (overrides).
    #[serde(default)]
    pub friction: Option<f64>,
}

/// `[device]`: which lancet and where it sits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceFile {
    /// Design file, relative to the scene file; absent: the built-in Table 1 design.
    #[serde(default)]
    pub design: Option<String>,
    /// x of the seed-frame origin in the vessel frame, µm.
    pub offset_x_um: f64,
    /// y of the seed-frame origin in the vessel frame, µm.
    pub offset_y_um: f64,
    /// Rotation of the seed frame in the vessel frame, deg (default 0: seed y ∥ vessel axis).
    #[serde(default)]
    pub rotation_deg: Option<f64>,
    /// Hinge stiffness, N·m/rad (overrides the design).
    #[serde(default, rename = "hinge_k_Nm_per_rad")]
    pub hinge_k_nm_per_rad: Option<f64>,
    /// Hinge beam width, µm (beam geometry, with `hinge_length_um`).
    #[serde(default)]
    pub hinge_width_um: Option<f64>,
    /// Hinge beam length, µm (beam geometry, k = E t w³ / (12 L)).
    #[serde(default)]
    pub hinge_length_um: Option<f64>,
    /// In-plane width of the links, µm.
    pub link_width_um: f64,
    /// Radius of the rounded tip N, µm.
    pub tip_radius_um: f64,
    /// Model of the lancet in the simulation: `prbm` (default) or `cm` (the design's flexures
    /// as beams).
    #[serde(default)]
    pub model: Option<String>,
}

/// `[stroke]`: the cable program.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrokeFile {
    /// `ramp`, `sine` or `trapezoid`.
    pub waveform: String,
    /// Cable pull per stroke (slider Δu from 0 to −amplitude), µm.
    pub amplitude_um: f64,
    /// Strokes per second, Hz.
    #[serde(rename = "frequency_Hz")]
    pub frequency_hz: f64,
    /// Number of strokes.
    pub strokes: u32,
    /// Cable force limit, mN (default 5.4, the seed's maximum input force).
    #[serde(default, rename = "force_limit_mN")]
    pub force_limit_mn: Option<f64>,
    /// Trapezoid only: fraction of the period spent on each of the pull and release ramps.
    #[serde(default)]
    pub ramp_fraction: Option<f64>,
}

/// `[feed]`: the catheter presses the device toward the plaque through a spring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedFile {
    /// Force of the apposition spring at the start, mN (toward the plaque, along the seed's +x).
    #[serde(rename = "preload_mN")]
    pub preload_mn: f64,
    /// Stiffness of the apposition spring, N/m.
    #[serde(rename = "apposition_stiffness_N_per_m")]
    pub apposition_stiffness_n_per_m: f64,
    /// Advance of the spring's far end (the catheter shaft) after each stroke, µm (default 0).
    #[serde(default)]
    pub advance_per_stroke_um: Option<f64>,
    /// Mass of the catheter head carrying the device, mg (default 1).
    #[serde(default, rename = "catheter_mass_mg")]
    pub catheter_mass_mg: Option<f64>,
    /// Damping ratio of the head on its spring (default 1, critical).
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// Time over which the preload builds up from zero, ms (default 0: pressed on at once).
    #[serde(default, rename = "preload_ramp_ms")]
    pub preload_ramp_ms: Option<f64>,
}

/// `[friction]`: Coulomb coefficients of the device (silicon) against the tissues.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionFile {
    /// Device against plaque, for every deposit (default: each deposit material's `friction`).
    #[serde(default)]
    pub device_plaque: Option<f64>,
    /// Device against the healthy wall (default: the wall material's `friction`).
    #[serde(default)]
    pub device_wall: Option<f64>,
}

/// `[sim]`: integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimFile {
    /// Time step, s (alternative to `steps_per_stroke`).
    #[serde(default)]
    pub dt_s: Option<f64>,
    /// Steps per stroke period (default 2000).
    #[serde(default)]
    pub steps_per_stroke: Option<u32>,
    /// Solver substeps per step of the PRBM, 8 to 32 (default 8); the compliant mechanism (`[device] model = "cm"`) steps with one substep and 64 PGS iterations whatever this says (`cm::CM_STEP_SETTINGS`).
    #[serde(default)]
    pub substeps: Option<u32>,
    /// Viscous damping of the medium (blood), 1/s, as a body damping rate.
    #[serde(default)]
    pub medium_damping_per_s: Option<f64>,
}

/// `[output]`: where results go.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputFile {
    /// Rerun recording (.rrd).
    #[serde(default)]
    pub recording: Option<String>,
    /// JSON summary.
    #[serde(default)]
    pub summary: Option<String>,
    /// CSV time series.
    #[serde(default)]
    pub csv: Option<String>,
}

/// `[clearance]`: the wall-clearance requirement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClearanceFile {
    /// Required distance between the device and the healthy wall, µm.
    pub min_margin_um: f64,
    /// Δu samples of the analytic sweep (default 1001).
    #[serde(default)]
    pub samples: Option<u32>,
}
