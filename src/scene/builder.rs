//! Scenes built in code, without TOML: a typed builder over the scene file's own types.
//!
//! The builder fills a [`SceneFile`] and hands it to [`Scene::from_file`], the loader's own
//! validation, so a scene built here is refused for exactly the reasons, and with exactly the
//! messages, a file would be: each names the field as the file's dotted key (`lumen.diameter_um`,
//! `plaque[0].profile_um`), its unit and admissible range. The messages carry no line (there is
//! no file); their "file" is [`SceneBuilder::SOURCE`].
//!
//! ```
//! use microlancet::scene::{MaterialPreset, SceneBuilder, WallSide, Waveform};
//!
//! let scene = SceneBuilder::new("in-code")
//!     .straight_lumen([0.0, -1000.0], 3000.0, 1900.0)
//!     .eccentric_deposit(WallSide::Right, &[[1500.0, 0.0], [1600.0, 200.0], [1950.0, 200.0], [2050.0, 0.0]], MaterialPreset::Lipid)
//!     .wall_layer(200.0, MaterialPreset::Media)
//!     .device(462.3, 0.0, 20.0, 2.0)
//!     .stroke(Waveform::Sine, 15.0, 200.0, 1)
//!     .apposition(0.1, 20.0, 1.0)
//!     .build()
//!     .expect("the bundled default scene, in code");
//! assert_eq!(scene.deposits.len(), 1);
//!
//! // The same validation as the loader: a negative diameter names its key.
//! let err = SceneBuilder::new("bad").straight_lumen([0.0, -1000.0], 3000.0, -5.0).device(0.0, 0.0, 20.0, 2.0).stroke(Waveform::Sine, 15.0, 200.0, 1).build().unwrap_err();
//! assert!(err.to_string().contains("lumen.diameter_um"), "{err}");
//! ```

use std::path::Path;

use super::file::{ClearanceFile, CuttingFile, DeviceFile, FeedFile, FrictionFile, LumenFile, PlaqueFile, SceneFile, SimFile, StrokeFile, WallFile};
use super::{CutLawKind, MaterialPreset, Scene, WallSide, Waveform};
use crate::error::InputError;

/// A scene under construction. Every setter takes the file's units (µm, mN, N/m, Hz); what it
/// does not set keeps the file's default.
#[derive(Debug, Clone)]
pub struct SceneBuilder {
    file: SceneFile,
}

impl SceneBuilder {
    /// The "file" named in a built scene's messages.
    pub const SOURCE: &'static str = "<SceneBuilder>";

    /// A scene named `name` with no lumen, device or stroke yet (`build` refuses it until they
    /// are given: the lumen's shape is empty, the stroke has no waveform).
    pub fn new(name: &str) -> Self {
        let lumen = LumenFile {
            shape: String::new(),
            start_x_um: None,
            start_y_um: None,
            length_um: None,
            diameter_um: None,
            diameter_start_um: None,
            diameter_end_um: None,
            radius_um: None,
            angle_deg: None,
            points_um: None,
            diameters_um: None,
            pressure_mmhg: None,
            heart_rate_bpm: None,
            reference_pressure_mmhg: None,
            cardiac_phase: None,
        };
        let device = DeviceFile {
            design: None,
            offset_x_um: 0.0,
            offset_y_um: 0.0,
            rotation_deg: None,
            hinge_k_nm_per_rad: None,
            hinge_width_um: None,
            hinge_length_um: None,
            link_width_um: 0.0,
            tip_radius_um: 0.0,
            model: None,
        };
        let stroke = StrokeFile { waveform: String::new(), amplitude_um: 0.0, frequency_hz: 0.0, strokes: 0, force_limit_mn: None, ramp_fraction: None };
        let file = SceneFile {
            name: name.to_string(),
            description: None,
            lumen,
            cutting: None,
            plaque: Vec::new(),
            wall: None,
            device,
            stroke,
            feed: None,
            friction: None,
            sim: None,
            output: None,
            clearance: None,
        };
        SceneBuilder { file }
    }

    /// Free text for reports.
    pub fn description(mut self, text: &str) -> Self {
        self.file.description = Some(text.to_string());
        self
    }

    /// A straight lumen along +y from `start_um` (x, y, µm), `length_um` long, of diameter `diameter_um`.
    pub fn straight_lumen(mut self, start_um: [f64; 2], length_um: f64, diameter_um: f64) -> Self {
        let l = &mut self.file.lumen;
        l.shape = "straight".into();
        (l.start_x_um, l.start_y_um, l.length_um, l.diameter_um) = (Some(start_um[0]), Some(start_um[1]), Some(length_um), Some(diameter_um));
        self
    }

    /// A lumen tapering linearly from `diameter_start_um` to `diameter_end_um` over `length_um`.
    pub fn tapered_lumen(mut self, start_um: [f64; 2], length_um: f64, diameter_start_um: f64, diameter_end_um: f64) -> Self {
        let l = &mut self.file.lumen;
        l.shape = "tapered".into();
        (l.start_x_um, l.start_y_um, l.length_um) = (Some(start_um[0]), Some(start_um[1]), Some(length_um));
        (l.diameter_start_um, l.diameter_end_um) = (Some(diameter_start_um), Some(diameter_end_um));
        self
    }

    /// The lumen pulsates between `diastolic_mmhg` and `systolic_mmhg` at `heart_rate_bpm`
    /// (`[lumen] pressure_mmHg` and `heart_rate_bpm`; the diameters are the diastolic ones).
    pub fn pulsation(mut self, diastolic_mmhg: f64, systolic_mmhg: f64, heart_rate_bpm: f64) -> Self {
        self.file.lumen.pressure_mmhg = Some(vec![diastolic_mmhg, systolic_mmhg]);
        self.file.lumen.heart_rate_bpm = Some(heart_rate_bpm);
        self
    }

    /// An eccentric deposit on one wall: thickness profile as (arc length, thickness) pairs, µm.
    pub fn eccentric_deposit(self, wall: WallSide, profile_um: &[[f64; 2]], material: MaterialPreset) -> Self {
        let side = match wall {
            WallSide::Left => "left",
            WallSide::Right => "right",
        };
        self.deposit("eccentric", Some(side), profile_um, material)
    }

    /// A concentric deposit (both walls) with a thickness profile, µm.
    pub fn concentric_deposit(self, profile_um: &[[f64; 2]], material: MaterialPreset) -> Self {
        self.deposit("concentric", None, profile_um, material)
    }

    fn deposit(mut self, kind: &str, wall: Option<&str>, profile_um: &[[f64; 2]], material: MaterialPreset) -> Self {
        self.file.plaque.push(PlaqueFile {
            kind: kind.into(),
            wall: wall.map(str::to_string),
            profile_um: Some(profile_um.to_vec()),
            polygon_um: None,
            material: material.name().into(),
            youngs_modulus_mpa: None,
            poisson_ratio: None,
            fracture_energy_j_per_m2: None,
            density_kg_per_m3: None,
            failure_strain: None,
            strength_kpa: None,
            friction: None,
        });
        self
    }

    /// The healthy wall layer (media) under the plaque: thickness, µm, and its material.
    pub fn wall_layer(mut self, media_thickness_um: f64, material: MaterialPreset) -> Self {
        self.file.wall = Some(WallFile {
            media_thickness_um: Some(media_thickness_um),
            material: Some(material.name().into()),
            bare: None,
            youngs_modulus_mpa: None,
            poisson_ratio: None,
            fracture_energy_j_per_m2: None,
            density_kg_per_m3: None,
            failure_strain: None,
            strength_kpa: None,
            friction: None,
        });
        self
    }

    /// The bundled Table 1 lancet at (`offset_x_um`, `offset_y_um`) from the lumen's start, with
    /// its link width and tip radius, µm.
    pub fn device(mut self, offset_x_um: f64, offset_y_um: f64, link_width_um: f64, tip_radius_um: f64) -> Self {
        let d = &mut self.file.device;
        (d.offset_x_um, d.offset_y_um, d.link_width_um, d.tip_radius_um) = (offset_x_um, offset_y_um, link_width_um, tip_radius_um);
        self
    }

    /// The device turned by `rotation_deg` about its frame origin.
    pub fn rotation_deg(mut self, rotation_deg: f64) -> Self {
        self.file.device.rotation_deg = Some(rotation_deg);
        self
    }

    /// The cable program: waveform, amplitude (µm), frequency (Hz) and number of strokes.
    pub fn stroke(mut self, waveform: Waveform, amplitude_um: f64, frequency_hz: f64, strokes: u32) -> Self {
        let (name, ramp) = match waveform {
            Waveform::Ramp => ("ramp", None),
            Waveform::Sine => ("sine", None),
            Waveform::Trapezoid { ramp_fraction } => ("trapezoid", Some(ramp_fraction)),
        };
        let s = &mut self.file.stroke;
        (s.waveform, s.ramp_fraction, s.amplitude_um, s.frequency_hz, s.strokes) = (name.into(), ramp, amplitude_um, frequency_hz, strokes);
        self
    }

    /// The cable's force limit, mN.
    pub fn force_limit_mn(mut self, force_limit_mn: f64) -> Self {
        self.file.stroke.force_limit_mn = Some(force_limit_mn);
        self
    }

    /// The force-controlled feed: preload (mN) through the apposition spring (N/m), the shaft
    /// advancing `advance_per_stroke_um` per stroke.
    pub fn apposition(mut self, preload_mn: f64, stiffness_n_per_m: f64, advance_per_stroke_um: f64) -> Self {
        self.file.feed = Some(FeedFile {
            preload_mn,
            apposition_stiffness_n_per_m: stiffness_n_per_m,
            advance_per_stroke_um: Some(advance_per_stroke_um),
            catheter_mass_mg: None,
            damping_ratio: None,
            preload_ramp_ms: None,
        });
        self
    }

    /// Device–plaque and device–wall friction coefficients.
    pub fn friction(mut self, device_plaque: f64, device_wall: f64) -> Self {
        self.file.friction = Some(FrictionFile { device_plaque: Some(device_plaque), device_wall: Some(device_wall) });
        self
    }

    /// The plaque's mesh size (µm) and cut law.
    pub fn cutting(mut self, mesh_um: f64, cut_law: CutLawKind) -> Self {
        self.file.cutting = Some(CuttingFile { mesh_um: Some(mesh_um), cut_law: Some(cut_law.name().into()), solver: None, max_tool_mach: None, explicit: None });
        self
    }

    /// Rapier steps per stroke period and solver substeps per step.
    pub fn steps(mut self, steps_per_stroke: u32, substeps: u32) -> Self {
        let sim = self.file.sim.get_or_insert(SimFile { dt_s: None, steps_per_stroke: None, substeps: None, medium_damping_per_s: None });
        (sim.steps_per_stroke, sim.substeps) = (Some(steps_per_stroke), Some(substeps));
        self
    }

    /// Viscous damping of the lancet by the surrounding blood, 1/s.
    pub fn medium_damping_per_s(mut self, damping_per_s: f64) -> Self {
        self.file.sim.get_or_insert(SimFile { dt_s: None, steps_per_stroke: None, substeps: None, medium_damping_per_s: None }).medium_damping_per_s = Some(damping_per_s);
        self
    }

    /// The margin to the healthy wall that clearance requires, µm.
    pub fn min_margin_um(mut self, min_margin_um: f64) -> Self {
        self.file.clearance = Some(ClearanceFile { min_margin_um, samples: None });
        self
    }

    /// The scene file this builder has filled (to save it, or to edit a field it has no setter for).
    pub fn file(&self) -> &SceneFile {
        &self.file
    }

    /// Validates the scene exactly as the file loader does.
    ///
    /// # Errors
    /// [`InputError`] naming the field as the file's dotted key, with the range and a fix.
    pub fn build(self) -> Result<Scene, InputError> {
        Scene::from_file(&self.file, "", Path::new(Self::SOURCE))
    }
}
