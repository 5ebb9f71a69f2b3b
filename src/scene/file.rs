//! The scene file as it is written: serde types that mirror the TOML and only parse.
//!
//! Every quantity carries its unit in the key (`_um`, `_mN`, `_MPa`, `_Hz`, `_deg`, `_s`,
//! `_per_s`, `_J_per_m2`, `_Nm_per_rad`); a key without its unit is an unknown key. Shapes and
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
    /// The lancet and its placement.
    pub device: DeviceFile,
    /// The stroke program.
    pub stroke: StrokeFile,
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
}

/// `[cutting]`: how plaque is discretised and which cut criterion the simulation applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CuttingFile {
    /// Edge of a square plaque cell, µm (default 4).
    #[serde(default)]
    pub cell_size_um: Option<f64>,
    /// `strength` (contact stress vs ultimate strength) or `toughness` (force vs toughness × width).
    #[serde(default)]
    pub criterion: Option<String>,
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
    /// `lipid`, `fibrous`, `calcified` or `custom`.
    pub material: String,
    /// Ultimate strength, MPa (overrides the preset; required for `custom`).
    #[serde(default, rename = "strength_MPa")]
    pub strength_mpa: Option<f64>,
    /// Fracture toughness for blade cutting, J/m² (overrides; required for `custom`).
    #[serde(default, rename = "toughness_J_per_m2")]
    pub toughness_j_per_m2: Option<f64>,
    /// Coulomb friction coefficient against silicon, dimensionless (overrides; required for `custom`).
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
    /// Catheter advance toward the tip side (+x of the seed frame) after each stroke, µm.
    #[serde(default)]
    pub feed_per_stroke_um: Option<f64>,
    /// Cable force limit, mN (default 5.4, the seed's maximum input force).
    #[serde(default, rename = "force_limit_mN")]
    pub force_limit_mn: Option<f64>,
    /// Trapezoid only: fraction of the period spent on each of the pull and release ramps.
    #[serde(default)]
    pub ramp_fraction: Option<f64>,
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
    /// Solver substeps per step, 8 to 32 (default 8).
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
