//! Validation of the tissue side of a scene: `[cutting]`, the materials of `[[plaque]]` and
//! `[wall]`, `[friction]` and `[feed]`, and whether the apposition can be held at all.

use super::ranges;
use nalgebra::{Point2, Vector2};

use super::file::{CuttingFile, FeedFile, FrictionFile, LumenFile, PlaqueFile, WallFile};
use super::lumen::Lumen;
use super::material::{Material, MaterialPreset, MaterialProperties, CUSTOM_MATERIAL_NAME, PROPERTY_KEYS};
use super::plaque::profile_thickness_um;
use super::pulsation::{lame_inner_displacement_um, ElasticLayer, Pulsation, DEFAULT_HEART_RATE_BPM, DEFAULT_PRESSURE_MMHG};
use super::tissue::{BareWall, CutLawKind, Cutting, FeedProgram, Friction, TissueSolverKind, WallLayer};
use super::{Ctx, Scene};
use crate::error::InputError;
use crate::input::{Checker, Table};
use crate::statics::{virtual_work_input_force, HingeSet};

/// Default element size of the plaque mesh where the device reaches, µm.
pub const DEFAULT_MESH_UM: f64 = 1.0;
/// Mach number of the tip's closed-form peak speed against the slowest mass-scaled shear wave speed
/// of the plaque cells it can reach, when `[cutting] max_tool_mach` gives none (the plaque solid's
/// own rule picks the substeps from it).
///
/// Why 0.05: the inertial part of the tissue's response to a tool at Mach M is of order M² of the
/// elastic part (kinetic over strain energy of a field carried at speed v is ρv²/μ = M²), and the
/// real tip moves up to 3× faster than the closed-form estimate when the cut breaks free (peak
/// Mach 0.12 on the default stroke). On the default scene at h = 1 µm one stroke removes 123.74 /
/// 119.17 / 120.39 µm² at 0.1 / 0.05 / 0.025 (13 / 26 / 51 substeps), with a peak tip force of
/// 0.0682 / 0.0613 / 0.0616 mN: halving 0.05 moves them by 1.0 % and 0.5 %.
pub const DEFAULT_MAX_TOOL_MACH: f64 = 0.05;
/// Smallest plaque element the loader accepts, µm (below it one stroke would take hours).
pub const MIN_MESH_UM: f64 = 0.1;
/// Largest plaque element, µm: coarser cannot resolve a tip of a few µm at all.
pub const MAX_MESH_UM: f64 = 20.0;
/// Default thickness of the deformable healthy wall layer, µm (a coronary media is ≈ 0.2 mm).
pub const DEFAULT_MEDIA_THICKNESS_UM: f64 = 200.0;
/// Default mass of the catheter head carrying the device, mg (a ≈ 1 mm³ silicon-and-polymer head).
pub const DEFAULT_CATHETER_MASS_MG: f64 = 1.0;
/// Stiffness of the catheter when the scene has no `[feed]`: held in place, N/m.
pub const HELD_CATHETER_STIFFNESS_N_PER_M: f64 = 1000.0;
/// Range of the apposition stiffness, N/m.
const APPOSITION_STIFFNESS_RANGE_N_PER_M: (f64, f64) = (0.1, 1.0e5);
/// Range of the catheter head's mass, mg.
const CATHETER_MASS_RANGE_MG: (f64, f64) = (0.01, 1000.0);
/// Δu samples of the cable-holds-the-preload check.
const PRELOAD_CHECK_SAMPLES: usize = 33;

impl Ctx<'_> {
    pub(super) fn cutting(&self, f: Option<&CuttingFile>) -> Result<Cutting, InputError> {
        let c = self.at(Table::plain("cutting"));
        let mesh_um = c.finite("mesh_um", f.and_then(|f| f.mesh_um).unwrap_or(DEFAULT_MESH_UM), "µm")?;
        if !(MIN_MESH_UM..=MAX_MESH_UM).contains(&mesh_um) {
            return Err(c.invalid(
                "mesh_um",
                format!("{mesh_um} µm is outside the admissible [{MIN_MESH_UM}, {MAX_MESH_UM}] µm"),
                "give the plaque element size near the tip, e.g. 1.0 (a few elements across the tip radius)",
            ));
        }
        let name = f.and_then(|f| f.cut_law.as_deref()).unwrap_or(CutLawKind::FractureEnergy.name());
        let cut_law = CutLawKind::parse(name).ok_or_else(|| c.invalid("cut_law", format!("unknown cut law `{name}`"), format!("use {}", CutLawKind::names_for_hint())))?;
        if f.is_some_and(|f| f.max_tool_mach.is_some()) {
            return Err(c.invalid("max_tool_mach", "is a setting of the explicit solver alone", "move it to a `[cutting.explicit]` table"));
        }
        let solver_name = f.and_then(|f| f.solver.as_deref()).unwrap_or(TissueSolverKind::Explicit.name());
        let solver = TissueSolverKind::parse(solver_name).ok_or_else(|| c.invalid("solver", format!("unknown tissue solver `{solver_name}`"), "use explicit or quasi-static"))?;
        let explicit = f.and_then(|f| f.explicit.as_ref());
        let e = self.at(Table::plain("cutting.explicit"));
        if solver == TissueSolverKind::QuasiStatic && explicit.is_some_and(|x| x.max_tool_mach.is_some()) {
            return Err(e.invalid(
                "max_tool_mach",
                "sets the explicit solver's substeps, but `[cutting] solver` is quasi-static (no substeps, no mass scaling)",
                "remove it, or set `[cutting] solver = \"explicit\"`",
            ));
        }
        if solver == TissueSolverKind::QuasiStatic && !cfg!(feature = "quasi-static") {
            return Err(c.invalid("solver", "this build has no quasi-static solver", "rebuild with `--features quasi-static`, or use explicit"));
        }
        let max_tool_mach = e.within("max_tool_mach", explicit.and_then(|x| x.max_tool_mach).unwrap_or(DEFAULT_MAX_TOOL_MACH), &ranges::MAX_TOOL_MACH)?;
        Ok(Cutting { mesh_um, cut_law, solver, max_tool_mach })
    }

    pub(super) fn plaque_material(&self, c: &Checker<'_>, f: &PlaqueFile) -> Result<Material, InputError> {
        let given = [f.youngs_modulus_mpa, f.poisson_ratio, f.density_kg_per_m3, f.failure_strain, f.strength_kpa, f.fracture_energy_j_per_m2, f.friction];
        material(c, &f.material, given)
    }

    /// `[wall]`: the media layer and its material. Its thickness must span at least one plaque
    /// element (`cutting.mesh_um`) and at most the lumen's smallest radius (a wall-to-lumen ratio
    /// above one is no artery the device can enter, and the pulsation's Lamé cylinder is built on it).
    pub(super) fn wall(&self, f: Option<&WallFile>, lumen: &Lumen, cutting: &Cutting) -> Result<WallLayer, InputError> {
        let c = self.at(Table::plain("wall"));
        let thickness = match f.and_then(|f| f.media_thickness_um) {
            Some(t) => c.within("media_thickness_um", t, &ranges::MEDIA_THICKNESS_UM)?,
            None => DEFAULT_MEDIA_THICKNESS_UM,
        };
        let given = if f.and_then(|f| f.media_thickness_um).is_some() { "" } else { " (the default)" };
        if thickness < cutting.mesh_um {
            return Err(c.invalid(
                "media_thickness_um",
                format!(
                    "{thickness} µm{given} is thinner than one plaque element (cutting.mesh_um = {} µm): the admissible range here is {}–{} µm",
                    cutting.mesh_um,
                    cutting.mesh_um,
                    ranges::MEDIA_THICKNESS_UM.max
                ),
                format!("give media_thickness_um ≥ {} µm, or a finer cutting.mesh_um", cutting.mesh_um),
            ));
        }
        let radius = 0.5 * lumen.min_diameter_um();
        if thickness > radius {
            return Err(c.invalid(
                "media_thickness_um",
                format!(
                    "{thickness} µm{given} is thicker than the lumen's smallest radius, {radius} µm: the admissible range here is {}–{radius} µm",
                    cutting.mesh_um.max(ranges::MEDIA_THICKNESS_UM.min)
                ),
                format!("give media_thickness_um ≤ {radius} µm (a coronary media is about a tenth of the lumen's radius)"),
            ));
        }
        let name = f.and_then(|f| f.material.clone()).unwrap_or_else(|| MaterialPreset::Media.name().to_string());
        let given = f.map_or([None; 7], |f| [f.youngs_modulus_mpa, f.poisson_ratio, f.density_kg_per_m3, f.failure_strain, f.strength_kpa, f.fracture_energy_j_per_m2, f.friction]);
        let bare_name = f.and_then(|f| f.bare.as_deref()).unwrap_or("tissue");
        let bare = BareWall::parse(bare_name)
            .ok_or_else(|| c.invalid("bare", format!("unknown bare wall `{bare_name}`"), "use \"tissue\" (the media deformable where the device reaches it) or \"rigid\""))?;
        Ok(WallLayer { media_thickness_um: thickness, material: material(&c, &name, given)?, bare })
    }

    /// `[lumen] pressure_mmHg`, `heart_rate_bpm`, `reference_pressure_mmHg`, `cardiac_phase`:
    /// the pulsation, on when either of the first two is given (the other then takes its default);
    /// the last two are refused without them. The wall's layer gives the Lamé cylinder.
    pub(super) fn pulsation(&self, f: &LumenFile, wall: &WallLayer, reference: Lumen) -> Result<Option<Pulsation>, InputError> {
        let c = self.at(Table::plain("lumen"));
        if f.pressure_mmhg.is_none() && f.heart_rate_bpm.is_none() {
            let why = "without pressure_mmHg or heart_rate_bpm (the wall is static); add pressure_mmHg = [80.0, 120.0] to make the lumen pulsate";
            c.unused("reference_pressure_mmHg", f.reference_pressure_mmhg.is_some(), why)?;
            c.unused("cardiac_phase", f.cardiac_phase.is_some(), why)?;
            return Ok(None);
        }
        let pressure = match f.pressure_mmhg.as_deref() {
            None => DEFAULT_PRESSURE_MMHG,
            Some(&[d, s]) => [c.within("pressure_mmHg", d, &ranges::PRESSURE_MMHG)?, c.within("pressure_mmHg", s, &ranges::PRESSURE_MMHG)?],
            Some(other) => {
                return Err(c.invalid("pressure_mmHg", format!("{} values given, not two", other.len()), "give [diastolic, systolic] in mmHg, e.g. [80.0, 120.0]"));
            }
        };
        if pressure[0] > pressure[1] {
            return Err(c.invalid(
                "pressure_mmHg",
                format!("the diastolic pressure {} mmHg is above the systolic {} mmHg", pressure[0], pressure[1]),
                format!("give [diastolic, systolic], the lower first, each within {}–{} mmHg", ranges::PRESSURE_MMHG.min, ranges::PRESSURE_MMHG.max),
            ));
        }
        let heart_rate = c.within("heart_rate_bpm", f.heart_rate_bpm.unwrap_or(DEFAULT_HEART_RATE_BPM), &ranges::HEART_RATE_BPM)?;
        let reference = match f.reference_pressure_mmhg {
            None => (pressure[0], reference),
            Some(p) if p.is_finite() && p >= pressure[0] && p <= pressure[1] => (p, reference),
            Some(p) => {
                return Err(c.invalid(
                    "reference_pressure_mmHg",
                    format!("{} mmHg is outside the cycle's {}–{} mmHg (pressure_mmHg)", crate::input::show_number(p), pressure[0], pressure[1]),
                    "give the pressure the diameters were measured at, between the diastolic and the systolic (the linear wall is expanded about a state of the cycle)",
                ));
            }
        };
        let phase = c.finite("cardiac_phase", f.cardiac_phase.unwrap_or(0.0), "")?;
        if !(0.0..1.0).contains(&phase) {
            return Err(c.invalid(
                "cardiac_phase",
                format!("{phase} is outside [0, 1)"),
                "give the fraction of the R–R interval from the R wave (0 end-diastole, 0.5 peak systole)",
            ));
        }
        let m = &wall.material.properties;
        let layer = ElasticLayer { thickness_um: wall.media_thickness_um, youngs_modulus_mpa: m.youngs_modulus_mpa, poisson_ratio: m.poisson_ratio };
        if lame_inner_displacement_um(0.5 * reference.1.min_diameter_um(), &[layer], 1.0).is_none() {
            return Err(self.at(Table::plain("wall")).invalid(
                "material",
                "the wall's E and ν give no thick-walled cylinder",
                "give youngs_modulus_MPa > 0 and poisson_ratio in [0, 0.5)",
            ));
        }
        Ok(Some(Pulsation::new(reference.1, pressure, heart_rate, reference.0, phase, vec![layer])))
    }

    pub(super) fn friction(&self, f: Option<&FrictionFile>, wall: &WallLayer) -> Result<Friction, InputError> {
        let c = self.at(Table::plain("friction"));
        let coefficient = |key: &str, v: Option<f64>| -> Result<Option<f64>, InputError> {
            let Some(v) = v else { return Ok(None) };
            let range = &PROPERTY_KEYS[6];
            if range.admits(v) {
                Ok(Some(v))
            } else {
                Err(c.invalid(key, format!("{v} is outside the admissible {}", range.range_text()), range.why))
            }
        };
        Ok(Friction {
            device_plaque: coefficient("device_plaque", f.and_then(|f| f.device_plaque))?,
            device_wall: coefficient("device_wall", f.and_then(|f| f.device_wall))?.unwrap_or(wall.material.properties.friction_on_silicon),
        })
    }

    pub(super) fn feed(&self, f: Option<&FeedFile>) -> Result<FeedProgram, InputError> {
        let Some(f) = f else {
            return Ok(FeedProgram {
                preload_mn: 0.0,
                stiffness_n_per_m: HELD_CATHETER_STIFFNESS_N_PER_M,
                advance_per_stroke_um: 0.0,
                catheter_mass_mg: DEFAULT_CATHETER_MASS_MG,
                damping_ratio: 1.0,
                preload_ramp_ms: 0.0,
            });
        };
        let c = self.at(Table::plain("feed"));
        let in_range = |key: &str, v: f64, (lo, hi): (f64, f64), unit: &str, why: &str| -> Result<f64, InputError> {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(v)
            } else {
                Err(c.invalid(key, format!("{} {unit} is outside the admissible [{lo}, {hi}] {unit}", crate::input::show_number(v)), why))
            }
        };
        let stiffness = in_range(
            "apposition_stiffness_N_per_m",
            f.apposition_stiffness_n_per_m,
            APPOSITION_STIFFNESS_RANGE_N_PER_M,
            "N/m",
            "the catheter's spring toward the plaque: soft balloons ≈ 1-100 N/m, a held catheter ≈ 1e3 N/m",
        )?;
        let mass = in_range("catheter_mass_mg", f.catheter_mass_mg.unwrap_or(DEFAULT_CATHETER_MASS_MG), CATHETER_MASS_RANGE_MG, "mg", "the head carrying the device")?;
        let damping = in_range("damping_ratio", f.damping_ratio.unwrap_or(1.0), (0.05, 10.0), "", "1 is critical damping of the head on its spring")?;
        Ok(FeedProgram {
            preload_mn: c.within("preload_mN", f.preload_mn, &ranges::PRELOAD_MN)?,
            stiffness_n_per_m: stiffness,
            advance_per_stroke_um: c.within("advance_per_stroke_um", f.advance_per_stroke_um.unwrap_or(0.0), &ranges::ADVANCE_PER_STROKE_UM)?,
            catheter_mass_mg: mass,
            damping_ratio: damping,
            preload_ramp_ms: c.within("preload_ramp_ms", f.preload_ramp_ms.unwrap_or(0.0), &ranges::PRELOAD_RAMP_MS)?,
        })
    }

    /// Refuses a preload that the cable cannot hold over the stroke. What the healthy wall bears
    /// is not judged here: the run presses the wall's tissue wherever the device reaches it and
    /// fails its pressure and stretch checks there (`cutting::wall_contacts`), so a wall the head
    /// never reaches is not held against the preload.
    pub(super) fn check_apposition(&self, scene: &Scene) -> Result<(), InputError> {
        let c = self.at(Table::plain("feed"));
        let preload = scene.feed.preload_mn;
        if preload == 0.0 {
            return Ok(());
        }
        let cable_max = largest_preload_the_cable_holds_mn(scene);
        if preload > cable_max {
            return Err(c.invalid(
                "preload_mN",
                format!(
                    "the cable cannot hold this preload over the stroke: with the tip pressed by {preload} mN the cable force would leave [0, {}] mN (a cable cannot push, and stroke.force_limit_mN caps its pull)",
                    scene.stroke.force_limit_mn
                ),
                format!("use preload_mN ≤ {cable_max:.4} mN, a shorter stroke, or a larger stroke.force_limit_mN"),
            ));
        }
        Ok(())
    }
}

/// Station spacing of the plaque surface polylines of the overlap check, µm.
const SURFACE_STATION_UM: f64 = 0.5;
/// Largest overlap of the device and the plaque accepted at the start, µm.
const INITIAL_OVERLAP_TOLERANCE_UM: f64 = 0.01;

impl Ctx<'_> {
    /// Refuses a device that starts inside the plaque: the deformable tissue would be thrown off
    /// the device in the first step.
    pub(super) fn check_device_clear_of_plaque(&self, scene: &Scene) -> Result<(), InputError> {
        let Ok(pose) = scene.device.linkage.pose(0.0) else { return Ok(()) };
        let joints = scene.device.placement.place(&super::outline::JointPoints::from(&pose));
        let outline = super::outline::device_outline(&joints, scene.device.link_width_um, scene.device.tip_radius_um);
        let mut deepest: Option<(f64, &'static str)> = None;
        for surface in plaque_surfaces(scene) {
            let polyline = parry2d_f64::shape::Polyline::new(surface.iter().map(|p| parry2d_f64::math::Vector::new(p.x, p.y)).collect(), None);
            for op in &outline {
                let Ok(Some(contact)) = parry2d_f64::query::contact(&parry2d_f64::math::Pose::identity(), &polyline, &op.shape.pose(), op.shape.shape(), 0.0) else { continue };
                let depth = -contact.dist;
                if depth > INITIAL_OVERLAP_TOLERANCE_UM && deepest.is_none_or(|(d, _)| depth > d) {
                    deepest = Some((depth, op.part.name()));
                }
            }
        }
        if let Some((depth, part)) = deepest {
            return Err(self.at(Table::plain("device")).invalid(
                "offset_x_um",
                format!("the {part} overlaps the plaque by {depth:.3} µm at the neutral pose"),
                "move the device away from the plaque by at least that much (offset_x_um, offset_y_um, rotation_deg): the catheter's preload presses it on",
            ));
        }
        Ok(())
    }
}

/// The lumen-side surface of every deposit layer as a polyline, vessel frame.
fn plaque_surfaces(scene: &Scene) -> Vec<Vec<Point2<f64>>> {
    let mut out = Vec::new();
    for d in &scene.deposits {
        for layer in d.layers(&scene.lumen) {
            let (Some(first), Some(last)) = (layer.profile_um.first(), layer.profile_um.last()) else { continue };
            let n = ((last[0] - first[0]) / SURFACE_STATION_UM).ceil().max(1.0) as usize;
            out.push(
                (0..=n)
                    .map(|k| first[0] + (last[0] - first[0]) * k as f64 / n as f64)
                    .map(|s| scene.lumen.wall_point(s, layer.side, profile_thickness_um(&layer.profile_um, s)))
                    .collect(),
            );
        }
    }
    out
}

/// A material from a preset name (or `custom`) and the values given over it, in
/// [`PROPERTY_KEYS`] order; every value is checked against its physical range.
fn material(c: &Checker<'_>, name: &str, given: [Option<f64>; 7]) -> Result<Material, InputError> {
    let preset = if name == CUSTOM_MATERIAL_NAME {
        None
    } else {
        Some(MaterialPreset::parse(name).ok_or_else(|| {
            c.invalid(
                "material",
                format!("unknown material `{name}`"),
                format!("use {} or \"{CUSTOM_MATERIAL_NAME}\" (with every property given)", MaterialPreset::names_for_hint()),
            )
        })?)
    };
    let mut properties = preset.map_or(
        MaterialProperties {
            youngs_modulus_mpa: 0.0,
            poisson_ratio: 0.0,
            density_kg_per_m3: 0.0,
            failure_strain: 0.0,
            strength_kpa: 0.0,
            fracture_energy_j_per_m2: 0.0,
            friction_on_silicon: 0.0,
        },
        |p| p.properties(),
    );
    let mut overridden = Vec::new();
    for (key, value) in PROPERTY_KEYS.iter().zip(given) {
        match (value, preset) {
            (Some(v), _) => {
                if !key.admits(v) {
                    let unit = if key.unit.is_empty() { String::new() } else { format!(" {}", key.unit) };
                    return Err(c.invalid(key.key, format!("{}{unit} is outside the admissible {}{unit}", crate::input::show_number(v), key.range_text()), key.why));
                }
                (key.set)(&mut properties, v);
                overridden.push(key.key);
            }
            (None, None) => return Err(c.invalid(key.key, format!("missing: a {CUSTOM_MATERIAL_NAME} material needs every property"), format!("add `{} = ...`", key.key))),
            (None, Some(_)) => {}
        }
    }
    Ok(Material { preset, overridden: if preset.is_some() { overridden } else { Vec::new() }, properties })
}

/// The largest preload the cable can hold with the tip pressed against plaque over the whole
/// stroke, mN. By virtual work the cable force at Δu is F_m = F_springs(Δu) + P·g(Δu), with g
/// the cable force per mN of the plaque's push on the tip (along the seed's −x): a cable only
/// pulls, so F_m must stay in [0, F_limit] (g < 0: the push helps the pull, and too much of it
/// leaves the cable slack; g > 0: it adds to the pull).
fn largest_preload_the_cable_holds_mn(scene: &Scene) -> f64 {
    let l = &scene.device.linkage;
    let k = l.design.hinges.k_mn_um_per_rad;
    let unit_push = Vector2::new(-1.0, 0.0);
    let mut best = f64::INFINITY;
    for i in 1..PRELOAD_CHECK_SAMPLES {
        let du = -scene.stroke.amplitude_um * i as f64 / (PRELOAD_CHECK_SAMPLES - 1) as f64;
        let (Ok(springs), Ok(with_unit)) = (virtual_work_input_force(l, du, k, Vector2::zeros(), HingeSet::Six), virtual_work_input_force(l, du, k, unit_push, HingeSet::Six))
        else {
            continue;
        };
        let g = with_unit - springs;
        if g < 0.0 {
            best = best.min(springs.max(0.0) / -g);
        } else if g > 0.0 {
            best = best.min((scene.stroke.force_limit_mn - springs).max(0.0) / g);
        }
    }
    best
}
