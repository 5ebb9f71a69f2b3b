//! Lumen scenes (stage 5): the vessel, its plaque, the device placed in it, the stroke program,
//! simulation settings and outputs, read from TOML.
//!
//! Layers, as in rapier's URDF loader: [`file::SceneFile`] mirrors the TOML and only parses;
//! [`Scene`] is validated, with every error one line naming file, line, key and a hint
//! ([`InputError::Invalid`]). Frames: the **vessel frame** has x across the vessel and y along
//! its axis at the start of the centreline; the **seed frame** is the frame of the kinematics
//! (B = (0, u), tip N ≈ (285.6, 800) µm at u0), placed in the vessel frame by
//! [`device::Placement`] (`p_vessel = R p_seed + offset`). With rotation 0 the seed's y, along
//! which the tip moves, is parallel to a straight vessel's wall (seed section 2.8).
//!
//! Geometry for the simulation: [`Scene::vessel_from_seed`] (a parry `Pose`), the wall
//! polylines [`lumen::Wall::polyline`] via [`Scene::lumen`], and the plaque deposits as layers
//! on the walls ([`plaque::Deposit::layers`]), meshed by the deformable plaque of
//! [`crate::plaque`] at the resolution [`tissue::Cutting::mesh_um`].
//!
//! The tissue side (materials, cut law, the healthy wall layer, friction, the catheter's
//! apposition) is validated in `check_tissue.rs`; materials are presets of [`material`].

pub mod builder;
pub mod check_tissue;
pub mod device;
pub mod file;
pub mod lumen;
pub mod material;
pub mod outline;
pub mod plaque;
pub mod pulsation;
pub mod ranges;
pub mod tissue;

use std::path::{Path, PathBuf};

use parry2d_f64::math::Pose;
use serde::Serialize;

use crate::design::Hinges;
use crate::error::InputError;
use crate::kinematics::Linkage;
use crate::units;

use crate::input::{from_toml_error, show_number, Checker, Table};
pub use builder::SceneBuilder;
pub use device::{Device, MechanismModel, Outputs, Placement, SimSettings, StrokeProgram, Waveform, DEFAULT_FORCE_LIMIT_MN};
use file::{ClearanceFile, DeviceFile, LumenFile, OutputFile, PlaqueFile, SceneFile, SimFile, StrokeFile};
pub use lumen::{Lumen, LumenShape, Wall, WallSide};
pub use material::{Material, MaterialPreset, MaterialProperties};
pub use outline::{device_outline, device_outline_of_links, JointPoints, LinkJoints, OutlinePart, Part};
pub use plaque::{Deposit, DepositShape, Layer};
pub use pulsation::{Pulsation, RunPulsation, WallMotion};
pub use tissue::{BareWall, CutLawKind, Cutting, FeedProgram, Friction, TissueSolverKind, WallLayer};

/// The bundled default scene: the paper's device in a distal coronary lumen with an eccentric
/// fibrous plaque at the tip (`scenes/default.toml`).
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../scenes/default.toml");

/// Default steps per stroke period.
pub const DEFAULT_STEPS_PER_STROKE: u32 = 2000;
/// Default solver substeps.
pub const DEFAULT_SUBSTEPS: u32 = 8;
/// Default number of Δu samples of the analytic clearance sweep.
pub const DEFAULT_CLEARANCE_SAMPLES: usize = 1001;
/// Δu samples used to check that the device fits the lumen.
const FIT_SAMPLES: usize = 65;

/// The wall-clearance requirement of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClearanceRequirement {
    /// Required distance between device and wall, µm (default 0: must not touch).
    pub min_margin_um: f64,
    /// Δu samples of the analytic sweep.
    pub samples: usize,
}

/// A validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// File it was read from (`<built-in …>` for the bundled one).
    pub source: PathBuf,
    /// The lumen and its walls, at the run's start phase when the lumen pulsates (the walls the
    /// simulation holds); the file's diameters otherwise.
    pub lumen: Lumen,
    /// The lumen's pulsation through the cardiac cycle; `None`: a static wall (the file gives
    /// neither `[lumen] pressure_mmHg` nor `heart_rate_bpm`).
    pub pulsation: Option<Pulsation>,
    /// Plaque deposits, in file order.
    pub deposits: Vec<Deposit>,
    /// Plaque resolution and cut law.
    pub cutting: Cutting,
    /// The healthy wall layer under the plaque.
    pub wall: WallLayer,
    /// Friction of the device against plaque and wall.
    pub friction: Friction,
    /// The lancet.
    pub device: Device,
    /// The cable program.
    pub stroke: StrokeProgram,
    /// The catheter's apposition.
    pub feed: FeedProgram,
    /// Integration settings.
    pub sim: SimSettings,
    /// Output paths.
    pub outputs: Outputs,
    /// Wall-clearance requirement.
    pub clearance: ClearanceRequirement,
}

impl Scene {
    /// The bundled default scene.
    pub fn default_scene() -> Scene {
        // Covered by tests/scene_files.rs: a failure here is a build defect, not bad input.
        Scene::from_toml_str(DEFAULT_SCENE_TOML, Path::new("<built-in default.toml>")).expect("bundled default scene is valid")
    }

    /// Reads and validates a scene file. A relative `device.design` path is resolved against the
    /// scene file's directory.
    ///
    /// # Errors
    /// [`InputError`], one line naming file, line, key and a hint: unreadable file, TOML syntax,
    /// unknown keys (a key without its unit suffix is unknown; the hint names the suffixed key),
    /// missing keys, non-positive sizes, plaque outside the lumen, a device that does not fit the
    /// lumen over the stroke, a stroke beyond the design's assembling range.
    pub fn from_path(path: &Path) -> Result<Scene, InputError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Io { path: path.to_path_buf(), source })?;
        Scene::from_toml_str(&text, path)
    }

    /// Parses and validates scene text; `path` is used in messages and to resolve the design.
    ///
    /// # Errors
    /// See [`Scene::from_path`].
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Scene, InputError> {
        let file: SceneFile = toml::from_str(text).map_err(|e| from_toml_error(path, text, &e))?;
        Scene::from_file(&file, text, path)
    }

    /// Validates a parsed file; `text` and `path` locate keys in messages.
    ///
    /// # Errors
    /// See [`Scene::from_path`].
    pub fn from_file(file: &SceneFile, text: &str, path: &Path) -> Result<Scene, InputError> {
        let ctx = Ctx { path, text };
        if file.name.trim().is_empty() {
            return Err(ctx.at(Table::plain("")).invalid("name", "must not be empty", "give the scene a name"));
        }
        let reference_lumen = ctx.lumen(&file.lumen)?;
        let cutting = ctx.cutting(file.cutting.as_ref())?;
        let wall = ctx.wall(file.wall.as_ref(), &reference_lumen, &cutting)?;
        let pulsation = ctx.pulsation(&file.lumen, &wall, reference_lumen.clone())?;
        let lumen = match &pulsation {
            Some(p) => p
                .lumen_at_phase(p.start_phase)
                .map_err(|why| ctx.at(Table::plain("lumen")).invalid("pressure_mmHg", format!("degenerate lumen at the start phase: {why}"), "check the pressures and the wall"))?,
            None => reference_lumen,
        };
        let deposits = file.plaque.iter().enumerate().map(|(i, p)| ctx.deposit(i, p, &lumen)).collect::<Result<Vec<_>, _>>()?;
        let friction = ctx.friction(file.friction.as_ref(), &wall)?;
        let device = ctx.device(&file.device)?;
        let stroke = ctx.stroke(&file.stroke, &device.linkage)?;
        let feed = ctx.feed(file.feed.as_ref())?;
        ctx.check_fit(&device, &stroke, &lumen)?;
        let sim = ctx.sim(file.sim.as_ref(), &stroke, &device)?;
        let outputs = ctx.outputs(file.output.as_ref());
        let clearance = ctx.clearance(file.clearance.as_ref())?;
        let scene = Scene {
            name: file.name.clone(),
            description: file.description.clone(),
            source: path.to_path_buf(),
            lumen,
            pulsation,
            deposits,
            cutting,
            wall,
            friction,
            device,
            stroke,
            feed,
            sim,
            outputs,
            clearance,
        };
        ctx.check_apposition(&scene)?;
        ctx.check_device_clear_of_plaque(&scene)?;
        Ok(scene)
    }

    /// The same scene with the lumen's diameters as the file gives them (at the reference
    /// pressure when it pulsates) scaled so that the nominal one is `diameter_um` (the clearance
    /// sweep's lumens); the run's lumen and the pulsation follow.
    ///
    /// # Errors
    /// A degenerate lumen (see [`Lumen::new`]).
    pub fn with_reference_diameter_um(&self, diameter_um: f64) -> Result<Scene, String> {
        let mut s = self.clone();
        match &self.pulsation {
            Some(p) => {
                let reference = p.reference_lumen();
                let scaled = p.with_reference(reference.scaled_diameter(diameter_um / reference.nominal_diameter_um())?);
                s.lumen = scaled.lumen_at_phase(scaled.start_phase)?;
                s.pulsation = Some(scaled);
            }
            None => s.lumen = self.lumen.scaled_diameter(diameter_um / self.lumen.nominal_diameter_um())?,
        }
        Ok(s)
    }

    /// The nominal diameter as the file gives it (at the reference pressure when the lumen
    /// pulsates), µm.
    pub fn reference_diameter_um(&self) -> f64 {
        self.pulsation.as_ref().map_or(self.lumen.nominal_diameter_um(), |p| p.reference_lumen().nominal_diameter_um())
    }

    /// What the reports say about the wall through the cardiac cycle.
    pub fn wall_motion(&self) -> WallMotion {
        WallMotion::of(self.pulsation.as_ref())
    }

    /// Steps of the whole program.
    pub fn total_steps(&self) -> usize {
        self.stroke.strokes as usize * self.sim.steps_per_stroke as usize
    }

    /// The transform vessel ← seed of the device at its initial placement.
    pub fn vessel_from_seed(&self) -> Pose {
        self.device.placement.vessel_from_seed()
    }

    /// The device transform vessel ← seed during stroke `stroke` with the catheter shaft's
    /// programmed advance (the head's actual place depends on the contact loads).
    pub fn vessel_from_seed_at_stroke(&self, stroke: u32) -> Pose {
        self.device.placement.fed(self.feed.shaft_advance_um(stroke)).vessel_from_seed()
    }

    /// Joint points of the device in the vessel frame at Δu, with placement `placement`.
    ///
    /// # Errors
    /// [`crate::error::KinematicsError`] outside the assembling range.
    pub fn joints_in_vessel(&self, du_um: f64, placement: &Placement) -> Result<JointPoints, crate::error::KinematicsError> {
        Ok(placement.place(&JointPoints::from(&self.device.linkage.pose(du_um)?)))
    }
}

/// Validation context: the file's path and text.
struct Ctx<'a> {
    path: &'a Path,
    text: &'a str,
}

fn opt<T>(v: &Option<T>) -> bool {
    v.is_some()
}

impl<'a> Ctx<'a> {
    fn at(&self, table: Table<'a>) -> Checker<'a> {
        Checker { path: self.path, text: self.text, table }
    }

    fn lumen(&self, f: &LumenFile) -> Result<Lumen, InputError> {
        let c = self.at(Table::plain("lumen"));
        let start = [c.within("start_x_um", f.start_x_um.unwrap_or(0.0), &ranges::COORDINATE_UM)?, c.within("start_y_um", f.start_y_um.unwrap_or(0.0), &ranges::COORDINATE_UM)?];
        let shape = match f.shape.as_str() {
            "straight" => {
                self.unused_lumen(&c, f, &["diameter_start_um", "diameter_end_um", "radius_um", "angle_deg", "points_um", "diameters_um"], "by a straight lumen")?;
                LumenShape::Straight {
                    start_um: start,
                    length_um: c.within("length_um", c.required("length_um", f.length_um, "a straight lumen needs its length")?, &ranges::LUMEN_LENGTH_UM)?,
                    diameter_um: c.within("diameter_um", c.required("diameter_um", f.diameter_um, "a straight lumen needs its diameter")?, &ranges::LUMEN_DIAMETER_UM)?,
                }
            }
            "tapered" => {
                self.unused_lumen(
                    &c,
                    f,
                    &["diameter_um", "radius_um", "angle_deg", "points_um", "diameters_um"],
                    "by a tapered lumen (give diameter_start_um and diameter_end_um)",
                )?;
                LumenShape::Tapered {
                    start_um: start,
                    length_um: c.within("length_um", c.required("length_um", f.length_um, "a tapered lumen needs its length")?, &ranges::LUMEN_LENGTH_UM)?,
                    diameter_start_um: c.within(
                        "diameter_start_um",
                        c.required("diameter_start_um", f.diameter_start_um, "a tapered lumen needs both diameters")?,
                        &ranges::LUMEN_DIAMETER_UM,
                    )?,
                    diameter_end_um: c.within(
                        "diameter_end_um",
                        c.required("diameter_end_um", f.diameter_end_um, "a tapered lumen needs both diameters")?,
                        &ranges::LUMEN_DIAMETER_UM,
                    )?,
                }
            }
            "arc" => {
                self.unused_lumen(&c, f, &["length_um", "diameter_start_um", "diameter_end_um", "points_um", "diameters_um"], "by an arc lumen (its length is radius × angle)")?;
                let diameter = c.within("diameter_um", c.required("diameter_um", f.diameter_um, "an arc lumen needs its diameter")?, &ranges::LUMEN_DIAMETER_UM)?;
                let radius = c.within("radius_um", c.required("radius_um", f.radius_um, "an arc lumen needs its centreline radius")?, &ranges::ARC_RADIUS_UM)?;
                let angle = c.within("angle_deg", c.required("angle_deg", f.angle_deg, "an arc lumen needs its turned angle")?, &ranges::ARC_ANGLE_DEG)?;
                if angle == 0.0 || angle.abs() >= 360.0 {
                    return Err(c.invalid("angle_deg", format!("must be non-zero and within ±360 deg, got {angle}"), "use shape = \"straight\" for a straight vessel"));
                }
                if radius <= 0.5 * diameter {
                    return Err(c.invalid(
                        "radius_um",
                        format!("{radius} µm is not larger than half the diameter ({} µm)", 0.5 * diameter),
                        "the centreline radius must exceed the lumen radius",
                    ));
                }
                LumenShape::Arc { start_um: start, radius_um: radius, angle_rad: angle.to_radians(), diameter_um: diameter }
            }
            "polyline" => self.polyline_lumen(&c, f)?,
            other => return Err(c.invalid("shape", format!("unknown lumen shape `{other}`"), "use \"straight\", \"tapered\", \"arc\" or \"polyline\"")),
        };
        Lumen::new(shape).map_err(|why| c.invalid("shape", format!("degenerate lumen: {why}"), "check the centreline and diameters"))
    }

    fn polyline_lumen(&self, c: &Checker<'_>, f: &LumenFile) -> Result<LumenShape, InputError> {
        self.unused_lumen(
            c,
            f,
            &["start_x_um", "start_y_um", "length_um", "diameter_start_um", "diameter_end_um", "radius_um", "angle_deg"],
            "by a polyline lumen (its vertices are given)",
        )?;
        let points = f.points_um.clone().ok_or_else(|| c.invalid("points_um", "missing: a polyline lumen needs its centreline vertices", "add `points_um = [[x, y], ...]`"))?;
        for v in points.iter().flatten() {
            c.within("points_um", *v, &ranges::COORDINATE_UM)?;
        }
        if points.len() < 2 {
            return Err(c.invalid("points_um", format!("needs at least two finite vertices, got {}", points.len()), "give the centreline as [[x, y], ...] in µm"));
        }
        let diameters = match (&f.diameter_um, &f.diameters_um) {
            (Some(d), None) => vec![c.within("diameter_um", *d, &ranges::LUMEN_DIAMETER_UM)?; points.len()],
            (None, Some(ds)) if ds.len() == points.len() => ds.iter().map(|d| c.within("diameters_um", *d, &ranges::LUMEN_DIAMETER_UM)).collect::<Result<_, _>>()?,
            (None, Some(ds)) => return Err(c.invalid("diameters_um", format!("{} diameters for {} vertices", ds.len(), points.len()), "give one diameter per vertex")),
            (Some(_), Some(_)) => return Err(c.invalid("diameters_um", "both `diameter_um` and `diameters_um` are given", "keep one of them")),
            (None, None) => return Err(c.invalid("diameter_um", "missing: a polyline lumen needs `diameter_um` or `diameters_um`", "add `diameter_um = ...`")),
        };
        Ok(LumenShape::Polyline { points_um: points, diameters_um: diameters })
    }

    fn unused_lumen(&self, c: &Checker<'_>, f: &LumenFile, keys: &[&str], why: &str) -> Result<(), InputError> {
        for key in keys {
            let present = match *key {
                "start_x_um" => opt(&f.start_x_um),
                "start_y_um" => opt(&f.start_y_um),
                "length_um" => opt(&f.length_um),
                "diameter_um" => opt(&f.diameter_um),
                "diameter_start_um" => opt(&f.diameter_start_um),
                "diameter_end_um" => opt(&f.diameter_end_um),
                "radius_um" => opt(&f.radius_um),
                "angle_deg" => opt(&f.angle_deg),
                "points_um" => opt(&f.points_um),
                "diameters_um" => opt(&f.diameters_um),
                _ => false,
            };
            c.unused(key, present, why)?;
        }
        Ok(())
    }

    fn deposit(&self, index: usize, f: &PlaqueFile, lumen: &Lumen) -> Result<Deposit, InputError> {
        let c = self.at(Table::array("plaque", index));
        let shape = match f.kind.as_str() {
            "eccentric" => {
                c.unused("polygon_um", f.polygon_um.is_some(), "by a stenosis (a nodule takes the polygon)")?;
                let wall = match f.wall.as_deref() {
                    Some("left") => WallSide::Left,
                    Some("right") => WallSide::Right,
                    Some(other) => return Err(c.invalid("wall", format!("unknown wall `{other}`"), "use \"left\" or \"right\"")),
                    None => return Err(c.invalid("wall", "missing: an eccentric stenosis grows on one wall", "add `wall = \"left\"` or `wall = \"right\"`")),
                };
                DepositShape::Eccentric { wall, profile_um: self.profile(&c, f, lumen, 2.0)? }
            }
            "concentric" => {
                c.unused("polygon_um", f.polygon_um.is_some(), "by a stenosis (a nodule takes the polygon)")?;
                c.unused("wall", f.wall.is_some(), "by a concentric stenosis (it lines both walls)")?;
                DepositShape::Concentric { profile_um: self.profile(&c, f, lumen, 1.0)? }
            }
            "nodule" => {
                c.unused("profile_um", f.profile_um.is_some(), "by a nodule (a stenosis takes the profile)")?;
                c.unused("wall", f.wall.is_some(), "by a nodule (its polygon places it)")?;
                DepositShape::Nodule { polygon_um: self.polygon(&c, f, lumen)? }
            }
            other => return Err(c.invalid("kind", format!("unknown plaque kind `{other}`"), "use \"eccentric\", \"concentric\" or \"nodule\"")),
        };
        let deposit = Deposit { shape, material: self.plaque_material(&c, f)? };
        if deposit.layers(lumen).iter().all(|l| l.profile_um.iter().all(|p| p[1] <= 0.0)) {
            let key = if matches!(deposit.shape, DepositShape::Nodule { .. }) { "polygon_um" } else { "profile_um" };
            return Err(c.invalid(
                key,
                "plaque outside the lumen: no part of it lies on the lumen side of the wall",
                "move the deposit so that it grows from a wall into the lumen",
            ));
        }
        Ok(deposit)
    }

    /// A stenosis profile: stations increasing within the lumen, thickness below `1/share` of the diameter.
    fn profile(&self, c: &Checker<'_>, f: &PlaqueFile, lumen: &Lumen, share: f64) -> Result<Vec<[f64; 2]>, InputError> {
        let profile = f
            .profile_um
            .clone()
            .ok_or_else(|| c.invalid("profile_um", "missing: a stenosis needs its thickness profile", "add `profile_um = [[s_um, thickness_um], ...]` (s along the centreline)"))?;
        if profile.len() < 2 {
            return Err(c.invalid("profile_um", format!("needs at least two stations, got {}", profile.len()), "give [[s_um, thickness_um], ...] with s increasing"));
        }
        let length = lumen.length_um();
        let mut last_s = f64::NEG_INFINITY;
        for [s, t] in &profile {
            if !(s.is_finite() && t.is_finite()) || *t < 0.0 {
                return Err(c.invalid(
                    "profile_um",
                    format!("station ({s}, {t}) µm: values must be finite and thicknesses zero or positive"),
                    "give [[s_um, thickness_um], ...] in µm",
                ));
            }
            if *s < 0.0 || *s > length {
                return Err(c.invalid(
                    "profile_um",
                    format!("plaque outside the lumen: station s = {s} µm is beyond the centreline [0, {length:.1}] µm"),
                    "s is the arc length along the centreline from its start",
                ));
            }
            if *s < last_s {
                return Err(c.invalid("profile_um", format!("stations must not decrease (s = {s} µm after {last_s} µm)"), "sort the stations by s"));
            }
            let limit = lumen.diameter_at(*s) / share;
            if *t >= limit {
                return Err(c.invalid("profile_um", format!("thickness {t} µm at s = {s} µm closes the lumen (limit {limit:.1} µm)"), "a stenosis must leave a free lumen"));
            }
            last_s = *s;
        }
        if profile.iter().all(|p| p[1] == 0.0) {
            return Err(c.invalid("profile_um", "every thickness is zero", "give a positive thickness somewhere, or remove the deposit"));
        }
        Ok(profile)
    }

    fn polygon(&self, c: &Checker<'_>, f: &PlaqueFile, lumen: &Lumen) -> Result<Vec<[f64; 2]>, InputError> {
        let polygon = f.polygon_um.clone().ok_or_else(|| c.invalid("polygon_um", "missing: a nodule needs its polygon", "add `polygon_um = [[x, y], ...]` in the vessel frame"))?;
        if polygon.len() < 3 || !polygon.iter().flatten().all(|v| v.is_finite()) {
            return Err(c.invalid("polygon_um", format!("needs at least three finite vertices, got {}", polygon.len()), "give [[x, y], ...] in µm"));
        }
        if let Some(p) = polygon.iter().find(|p| lumen.project(nalgebra::Point2::new(p[0], p[1])).beyond_end) {
            return Err(c.invalid(
                "polygon_um",
                format!("plaque outside the lumen: vertex ({}, {}) µm lies beyond the end of the vessel", p[0], p[1]),
                "keep the nodule between the lumen's ends",
            ));
        }
        Ok(polygon)
    }

    fn linkage(&self, c: &Checker<'_>, f: &DeviceFile) -> Result<(Linkage, Option<PathBuf>), InputError> {
        let Some(rel) = &f.design else { return Ok((Linkage::paper(), None)) };
        let path = self.path.parent().map(|d| d.join(rel)).unwrap_or_else(|| PathBuf::from(rel));
        match Linkage::from_path(&path) {
            Ok(l) => Ok((l, Some(path))),
            Err(InputError::Io { source, .. }) => Err(c.invalid(
                "design",
                format!("cannot read design file {}: {source}", path.display()),
                "the path is relative to the scene file; remove the key for the built-in Table 1 design",
            )),
            Err(other) => Err(other),
        }
    }

    fn device(&self, f: &DeviceFile) -> Result<Device, InputError> {
        let c = self.at(Table::plain("device"));
        let (mut linkage, design_path) = self.linkage(&c, f)?;
        linkage.design.hinges = self.hinges(&c, f, &linkage.design.hinges)?;
        let placement = Placement {
            offset_x_um: c.within("offset_x_um", f.offset_x_um, &ranges::COORDINATE_UM)?,
            offset_y_um: c.within("offset_y_um", f.offset_y_um, &ranges::COORDINATE_UM)?,
            rotation_rad: c.within("rotation_deg", f.rotation_deg.unwrap_or(0.0), &ranges::ROTATION_DEG)?.to_radians(),
        };
        let link_width_um = c.within("link_width_um", f.link_width_um, &ranges::LINK_WIDTH_UM)?;
        let tip_radius_um = c.within("tip_radius_um", f.tip_radius_um, &ranges::TIP_RADIUS_UM)?;
        let model = self.model(&c, f)?;
        Ok(Device { linkage, design_path, placement, link_width_um, tip_radius_um, model })
    }

    /// `[device] model`; the compliant mechanism takes its hinges from the design's
    /// `[flexures]`, so the scene's hinge overrides (which change only the PRBM's k) are refused.
    fn model(&self, c: &Checker<'_>, f: &DeviceFile) -> Result<MechanismModel, InputError> {
        let Some(name) = f.model.as_deref() else { return Ok(MechanismModel::default()) };
        let Some(model) = MechanismModel::parse(name) else {
            let names: Vec<String> = MechanismModel::ALL.iter().map(|m| format!("\"{}\"", m.name())).collect();
            return Err(c.invalid("model", format!("unknown model `{name}`"), format!("use {}", names.join(" or "))));
        };
        if model == MechanismModel::Cm {
            let why = "by model = \"cm\" (its hinges are the design file's [flexures] beams; set them there)";
            c.unused("hinge_k_Nm_per_rad", f.hinge_k_nm_per_rad.is_some(), why)?;
            c.unused("hinge_width_um", f.hinge_width_um.is_some(), why)?;
            c.unused("hinge_length_um", f.hinge_length_um.is_some(), why)?;
        }
        Ok(model)
    }

    fn hinges(&self, c: &Checker<'_>, f: &DeviceFile, base: &Hinges) -> Result<Hinges, InputError> {
        match (f.hinge_k_nm_per_rad, f.hinge_width_um, f.hinge_length_um) {
            (None, None, None) => Ok(base.clone()),
            (Some(k), None, None) => Ok(base.clone().with_stiffness(units::nm_per_rad_to_mn_um(c.within("hinge_k_Nm_per_rad", k, &ranges::HINGE_K_NM_PER_RAD)?))),
            (Some(_), _, _) => {
                Err(c.invalid("hinge_k_Nm_per_rad", "both a stiffness and a beam geometry are given", "keep either hinge_k_Nm_per_rad or hinge_width_um + hinge_length_um"))
            }
            (None, Some(w), Some(len)) => {
                let w = c.within("hinge_width_um", w, &ranges::HINGE_DIMENSION_UM)?;
                let len = c.within("hinge_length_um", len, &ranges::HINGE_DIMENSION_UM)?;
                let mut h = base.clone();
                h.k_mn_um_per_rad = Hinges::beam_stiffness_mn_um(h.youngs_modulus_mpa, h.thickness_um, w, len);
                h.source = crate::design::StiffnessSource::Beam;
                h.width_um = w;
                h.length_um = len;
                Ok(h)
            }
            (None, Some(_), None) => Err(c.invalid("hinge_length_um", "missing: a beam geometry needs the hinge length too", "add `hinge_length_um = ...`")),
            (None, None, Some(_)) => Err(c.invalid("hinge_width_um", "missing: a beam geometry needs the hinge width too", "add `hinge_width_um = ...`")),
        }
    }

    fn stroke(&self, f: &StrokeFile, linkage: &Linkage) -> Result<StrokeProgram, InputError> {
        let c = self.at(Table::plain("stroke"));
        let waveform = match f.waveform.as_str() {
            "ramp" | "sine" => {
                c.unused("ramp_fraction", f.ramp_fraction.is_some(), "by this waveform (only by trapezoid)")?;
                if f.waveform == "ramp" {
                    Waveform::Ramp
                } else {
                    Waveform::Sine
                }
            }
            "trapezoid" => {
                let r = c.finite("ramp_fraction", f.ramp_fraction.unwrap_or(0.2), "")?;
                if !(r > 0.0 && r <= 0.5) {
                    return Err(c.invalid("ramp_fraction", format!("must lie in (0, 0.5], got {r}"), "the pull and the release ramps share one period"));
                }
                Waveform::Trapezoid { ramp_fraction: r }
            }
            other => return Err(c.invalid("waveform", format!("unknown waveform `{other}`"), "use \"ramp\", \"sine\" or \"trapezoid\"")),
        };
        let amplitude = c.within("amplitude_um", f.amplitude_um, &ranges::AMPLITUDE_UM)?;
        let reach = -linkage.range.du_min_um;
        if amplitude > reach {
            return Err(c.invalid(
                "amplitude_um",
                format!(
                    "the design cannot assemble through this stroke: Δu = −{amplitude} µm is beyond the assembling range [{:.2}, {:.2}] µm (loop {} closes no more)",
                    linkage.range.du_min_um, linkage.range.du_max_um, linkage.range.limit_min
                ),
                format!("use amplitude_um ≤ {:.2}", reach),
            ));
        }
        c.count("strokes", u64::from(f.strokes), 1, ranges::MAX_STROKES, "strokes of one run")?;
        Ok(StrokeProgram {
            waveform,
            amplitude_um: amplitude,
            frequency_hz: c.within("frequency_Hz", f.frequency_hz, &ranges::FREQUENCY_HZ)?,
            strokes: f.strokes,
            force_limit_mn: c.within("force_limit_mN", f.force_limit_mn.unwrap_or(DEFAULT_FORCE_LIMIT_MN), &ranges::FORCE_LIMIT_MN)?,
        })
    }

    /// The device must lie inside the lumen over the whole stroke at its initial placement.
    fn check_fit(&self, device: &Device, stroke: &StrokeProgram, lumen: &Lumen) -> Result<(), InputError> {
        let c = self.at(Table::plain("device"));
        for k in 0..FIT_SAMPLES {
            let du = -stroke.amplitude_um * k as f64 / (FIT_SAMPLES - 1) as f64;
            let pose = device.linkage.pose(du).map_err(|e| self.at(Table::plain("stroke")).invalid("amplitude_um", e.to_string(), "reduce the amplitude"))?;
            let joints = device.placement.place(&JointPoints::from(&pose));
            if let Err((part, wall)) = outline::fits_inside(&joints, lumen, device.link_width_um, device.tip_radius_um) {
                let place = match wall {
                    Some(w) => format!("{} touches the {}", part.name(), w.name()),
                    None => format!("{} lies outside the lumen", part.name()),
                };
                return Err(c.invalid(
                    "offset_x_um",
                    format!("the device does not fit the lumen: {place} at Δu = {du:.2} µm"),
                    "move the device (offset_x_um, offset_y_um, rotation_deg), widen the lumen, or reduce stroke.amplitude_um",
                ));
            }
        }
        Ok(())
    }

    fn sim(&self, f: Option<&SimFile>, stroke: &StrokeProgram, device: &Device) -> Result<SimSettings, InputError> {
        let c = self.at(Table::plain("sim"));
        let period = stroke.period_s();
        let dt_given = f.and_then(|f| f.dt_s).is_some();
        let step_key = if dt_given { "dt_s" } else { "steps_per_stroke" };
        let damping = c.within("medium_damping_per_s", f.and_then(|f| f.medium_damping_per_s).unwrap_or(0.0), &ranges::MEDIUM_DAMPING_PER_S)?;
        let (fewest, most) = self.step_box(stroke, device, damping)?;
        let (dt_s, steps) = match (f.and_then(|f| f.dt_s), f.and_then(|f| f.steps_per_stroke)) {
            (Some(_), Some(_)) => return Err(c.invalid("dt_s", "both dt_s and steps_per_stroke are given", "keep one of them")),
            (Some(dt), None) => {
                let dt = c.positive("dt_s", dt, "s")?;
                let steps = (period / dt).round();
                if !(1.0..=ranges::MAX_STEPS_PER_STROKE as f64).contains(&steps) {
                    let max = ranges::MAX_STEPS_PER_STROKE;
                    return Err(c.invalid(
                        "dt_s",
                        format!("{} s gives {} steps of a {} s stroke, outside 1–{}", show_number(dt), show_number(steps), show_number(period), show_number(max as f64)),
                        format!("give dt_s between {} and {} s", show_number(period / max as f64), show_number(period)),
                    ));
                }
                (dt, steps as u32)
            }
            (None, steps) => {
                // Without a step count the default is brought into the verified box, so that a
                // scene without [sim] loads at any frequency that can run.
                let steps = steps.unwrap_or_else(|| f64::from(DEFAULT_STEPS_PER_STROKE).max(fewest).min(most) as u32);
                c.count("steps_per_stroke", u64::from(steps), 1, ranges::MAX_STEPS_PER_STROKE, "Rapier steps per stroke period")?;
                (period / f64::from(steps), steps)
            }
        };
        let total = u64::from(steps) * u64::from(stroke.strokes);
        if total > ranges::MAX_TOTAL_STEPS {
            let most = ranges::MAX_TOTAL_STEPS / u64::from(stroke.strokes);
            return Err(c.invalid(
                step_key,
                format!("{steps} steps × {} strokes = {total} steps, over the {} a run may take", stroke.strokes, ranges::MAX_TOTAL_STEPS),
                format!("give at most {most} steps per stroke, or fewer strokes"),
            ));
        }
        self.check_step_box(step_key, steps, stroke, (fewest, most))?;
        let substeps = f.and_then(|f| f.substeps).unwrap_or(DEFAULT_SUBSTEPS);
        let verified = &crate::sim::host::VERIFIED_SUBSTEPS;
        if !verified.contains(&(substeps as usize)) {
            return Err(c.invalid(
                "substeps",
                format!("{substeps} is outside {}..={}, the substeps the lancet's multibody was verified with", verified.start(), verified.end()),
                "with fewer the tip leaves the closed form as the substep squared; give 8 to 32",
            ));
        }
        Ok(SimSettings { dt_s, steps_per_stroke: steps, substeps, medium_damping_per_s: damping })
    }

    /// The steps per stroke whose step lies in the box the lancet's multibody was verified with
    /// ([`crate::sim::verified_steps_per_stroke`], the same function the cutting world checks),
    /// capped by what a stroke of this run may take; a frequency whose stroke needs more is
    /// refused on `stroke.frequency_Hz` with the slowest stroke this design can run. A step count
    /// outside the box is refused by [`Ctx::check_step_box`] on the key the file gave
    /// (`steps_per_stroke` or `dt_s`) with the range that fits.
    fn step_box(&self, stroke: &StrokeProgram, device: &Device, damping_per_s: f64) -> Result<(f64, f64), InputError> {
        let config = device.lancet_config(damping_per_s, stroke.force_limit_mn);
        let period = stroke.period_s();
        let (fewest, most) = crate::sim::verified_steps_per_stroke(&device.linkage, &config, period)
            .map_err(|e| self.at(Table::plain("device")).invalid("design", format!("the design's first mode cannot be found: {e}"), "check the design's geometry and hinges"))?;
        // The most steps a stroke of this run may take: the per-stroke bound and the run's share.
        let cap = ranges::MAX_STEPS_PER_STROKE.min(ranges::MAX_TOTAL_STEPS / u64::from(stroke.strokes.max(1))) as f64;
        if fewest > cap {
            // period / fewest_steps = the longest verified step: the slowest stroke takes `cap` of them.
            let dt_max_s = period / fewest.max(1.0);
            let f_min = 1.0 / (cap * dt_max_s);
            let hint = format!("give frequency_Hz ≥ {} Hz (or fewer strokes: the run may take {} steps)", show_number(round_up_3(f_min)), ranges::MAX_TOTAL_STEPS);
            return Err(self.at(Table::plain("stroke")).invalid(
                "frequency_Hz",
                format!(
                    "a stroke of {} s needs at least {} steps of the verified {} µs or shorter, over the {} a stroke of {} strokes may take",
                    show_number(period),
                    show_number(fewest),
                    show_number(units::s_to_us(dt_max_s)),
                    show_number(cap),
                    stroke.strokes
                ),
                hint,
            ));
        }
        Ok((fewest, most.min(cap)))
    }

    /// `steps` inside the box of [`Ctx::step_box`], or the refusal on `step_key`.
    fn check_step_box(&self, step_key: &str, steps: u32, stroke: &StrokeProgram, (fewest, most): (f64, f64)) -> Result<(), InputError> {
        let period = stroke.period_s();
        if !(fewest..=most).contains(&f64::from(steps)) {
            let dt_us = units::s_to_us(period / f64::from(steps));
            let hint = if step_key == "dt_s" {
                format!("give dt_s between {} and {} s for this {} Hz stroke", show_number(period / most), show_number(period / fewest), show_number(stroke.frequency_hz))
            } else {
                format!("give steps_per_stroke between {} and {} for this {} Hz stroke", show_number(fewest), show_number(most), show_number(stroke.frequency_hz))
            };
            return Err(self.at(Table::plain("sim")).invalid(
                step_key,
                format!(
                    "{steps} steps per stroke (a step of {} µs) are outside the {}–{} the lancet's multibody was verified with at {} Hz ({}–{} steps per period of its first mode)",
                    show_number(dt_us),
                    show_number(fewest),
                    show_number(most),
                    show_number(stroke.frequency_hz),
                    crate::sim::host::VERIFIED_STEPS_PER_PERIOD.start(),
                    crate::sim::host::VERIFIED_STEPS_PER_PERIOD.end()
                ),
                hint,
            ));
        }
        Ok(())
    }

    fn outputs(&self, f: Option<&OutputFile>) -> Outputs {
        let p = |s: &Option<String>| s.as_ref().map(PathBuf::from);
        f.map(|f| Outputs { recording: p(&f.recording), summary: p(&f.summary), csv: p(&f.csv) }).unwrap_or_default()
    }

    fn clearance(&self, f: Option<&ClearanceFile>) -> Result<ClearanceRequirement, InputError> {
        let c = self.at(Table::plain("clearance"));
        let margin = c.within("min_margin_um", f.map_or(0.0, |f| f.min_margin_um), &ranges::MIN_MARGIN_UM)?;
        let samples = f.and_then(|f| f.samples).map_or(DEFAULT_CLEARANCE_SAMPLES as u64, u64::from);
        let samples = c.count("samples", samples, 2, ranges::MAX_CLEARANCE_SAMPLES, "Δu samples of the sweep")? as usize;
        Ok(ClearanceRequirement { min_margin_um: margin, samples })
    }
}

/// `x` rounded up to 3 significant digits, so that the value a message suggests is admitted.
fn round_up_3(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let scale = 10f64.powi(2 - x.log10().floor() as i32);
    (x * scale).ceil() / scale
}
