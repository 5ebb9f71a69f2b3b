//! Can this design cut this plaque at this cable force? The energy balance at the tip, before
//! any simulation: the force the cable can push along the tip's path against what the cut
//! needs, and where the verdict flips.
//!
//! By virtual work the cable force at Δu with a tip force F is F_m = F_springs(Δu) + F · dN/du
//! (eq. 33 differentiated). The cut needs, opposite to the tip's motion, T = G_c·t (the cut law)
//! plus μ·N (friction under the normal load N, which the catheter's preload sets), while the
//! plaque also pushes the tip back with N. The cable caps F_m at F_limit, so the tip force the
//! cable can deliver along the path is T_avail(Δu) = (F_limit − F_springs − N·c_N) / c_T, with
//! c_T and c_N the cable force per mN of resisting and normal tip force.

use nalgebra::Vector2;
use serde::Serialize;

use crate::cutting::cut_law::CutLaw;
use crate::kinematics::Linkage;
use crate::scene::{Material, Scene};
use crate::sim::SimError;
use crate::statics::{virtual_work_input_force, HingeSet};
use crate::units;

/// Δu samples of the margin along the stroke.
const MARGIN_SAMPLES: usize = 61;

/// The cut budget of one deposit material.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaterialMargin {
    /// Material (preset name, `custom`, or a modified preset).
    pub material: String,
    /// Force the cut takes at the edge, mN (`None`: never cut).
    #[serde(rename = "cutting_force_mN")]
    pub cutting_force_mn: Option<f64>,
    /// Friction under the preload, μ·N, mN.
    #[serde(rename = "friction_force_mN")]
    pub friction_force_mn: f64,
    /// Tip force along the path the cable can deliver at Δu = 0, mN.
    #[serde(rename = "available_tip_force_mN")]
    pub available_tip_force_mn: f64,
    /// The same at full stroke, mN.
    #[serde(rename = "available_tip_force_full_stroke_mN")]
    pub available_tip_force_full_stroke_mn: f64,
    /// available / required at Δu = 0 (0 when the law never cuts).
    pub margin: f64,
    /// available / required at full stroke.
    pub margin_full_stroke: f64,
    /// The slider displacement down to which the tip can cut, µm (0 if it cannot cut at all,
    /// −amplitude if it can over the whole stroke).
    pub cuts_down_to_du_um: f64,
    /// The fracture energy at which the verdict at Δu = 0 flips, J/m² (cuts below it).
    #[serde(rename = "flip_fracture_energy_J_per_m2")]
    pub flip_fracture_energy_j_per_m2: f64,
    /// The cable force limit at which the verdict at Δu = 0 flips, mN (cuts above it;
    /// [`NO_PLAQUE_MARGIN`] when the law never cuts).
    #[serde(rename = "flip_force_limit_mN")]
    pub flip_force_limit_mn: f64,
}

/// The force margin of a scene: one entry per distinct deposit material.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceMargin {
    /// Cut law.
    pub cut_law: &'static str,
    /// Normal load of the tip on the plaque assumed by the balance: the catheter's preload, mN.
    #[serde(rename = "normal_load_mN")]
    pub normal_load_mn: f64,
    /// Per material.
    pub materials: Vec<MaterialMargin>,
    /// Smallest margin at Δu = 0 over the materials (a large finite number with no plaque:
    /// [`NO_PLAQUE_MARGIN`]).
    pub margin: f64,
    /// Smallest margin at full stroke.
    pub margin_full_stroke: f64,
}

/// The margin reported when there is no plaque to cut: finite, so JSON never holds `null`.
pub const NO_PLAQUE_MARGIN: f64 = 1.0e9;

/// Cable force per mN of tip force `direction` (seed frame), mN/mN, at Δu.
fn cable_force_per_tip_force(linkage: &Linkage, du_um: f64, direction: Vector2<f64>) -> Result<f64, SimError> {
    let k = linkage.design.hinges.k_mn_um_per_rad;
    let springs = virtual_work_input_force(linkage, du_um, k, Vector2::zeros(), HingeSet::Six)?;
    Ok(virtual_work_input_force(linkage, du_um, k, direction, HingeSet::Six)? - springs)
}

/// Tip force along the path the cable can deliver at Δu under the normal load `normal_mn`, mN.
fn available_tip_force_mn(scene: &Scene, du_um: f64, normal_mn: f64) -> Result<f64, SimError> {
    let l = &scene.device.linkage;
    let springs = virtual_work_input_force(l, du_um, l.design.hinges.k_mn_um_per_rad, Vector2::zeros(), HingeSet::Six)?;
    // The tip moves along −dN/du while the cable pulls; the cut resists that motion.
    let dn_du = l.tip_velocity(du_um, 1.0)?;
    let resisting = dn_du.try_normalize(1e-12).unwrap_or(Vector2::y());
    let c_t = cable_force_per_tip_force(l, du_um, resisting)?;
    // The plaque pushes the tip back toward the lumen, the seed's −x.
    let c_n = cable_force_per_tip_force(l, du_um, Vector2::new(-1.0, 0.0))?;
    if c_t <= 0.0 {
        return Ok(0.0);
    }
    Ok(((scene.stroke.force_limit_mn - springs - normal_mn * c_n) / c_t).max(0.0))
}

fn material_margin(scene: &Scene, material: &Material, law: &dyn CutLaw) -> Result<MaterialMargin, SimError> {
    let width = units::DEVICE_THICKNESS_UM;
    let normal = scene.feed.preload_mn;
    let mu = scene.friction.device_plaque.unwrap_or(material.properties.friction_on_silicon);
    let friction = mu * normal;
    let cut = law.cutting_force_mn(&material.properties, width);
    let at = |du: f64| available_tip_force_mn(scene, du, normal);
    let available0 = at(0.0)?;
    let amplitude = scene.stroke.amplitude_um;
    let available_full = at(-amplitude)?;
    let ratio = |available: f64| cut.map_or(0.0, |c| available / (c + friction).max(1e-12));
    let mut cuts_down_to = 0.0;
    if cut.is_some() {
        for i in 0..MARGIN_SAMPLES {
            let du = -amplitude * i as f64 / (MARGIN_SAMPLES - 1) as f64;
            if ratio(at(du)?) < 1.0 {
                break;
            }
            cuts_down_to = du;
        }
    }
    let per_width = |f_mn: f64| units::mn_to_un(f_mn) / width;
    let c_t0 = cable_force_per_tip_force(&scene.device.linkage, 0.0, scene.device.linkage.tip_velocity(0.0, 1.0)?.try_normalize(1e-12).unwrap_or(Vector2::y()))?;
    Ok(MaterialMargin {
        material: material.display_name(),
        cutting_force_mn: cut,
        friction_force_mn: friction,
        available_tip_force_mn: available0,
        available_tip_force_full_stroke_mn: available_full,
        margin: ratio(available0),
        margin_full_stroke: ratio(available_full),
        cuts_down_to_du_um: cuts_down_to,
        flip_fracture_energy_j_per_m2: per_width((available0 - friction).max(0.0)),
        // At Δu = 0 the springs are relaxed: the cable force the cut needs is (cut + friction)·c_T.
        flip_force_limit_mn: cut
            .map_or(NO_PLAQUE_MARGIN, |c| (c + friction) * c_t0 + normal * cable_force_per_tip_force(&scene.device.linkage, 0.0, Vector2::new(-1.0, 0.0)).unwrap_or(0.0)),
    })
}

/// The force margin of every deposit material of the scene under its cut law.
///
/// # Errors
/// [`SimError`] when the closed form cannot be evaluated along the stroke.
pub fn force_margin(scene: &Scene) -> Result<ForceMargin, SimError> {
    let law = scene.cutting.cut_law;
    let mut materials: Vec<MaterialMargin> = Vec::new();
    for d in &scene.deposits {
        let m = material_margin(scene, &d.material, &law)?;
        if !materials.iter().any(|x| x.material == m.material) {
            materials.push(m);
        }
    }
    let min = |f: fn(&MaterialMargin) -> f64| materials.iter().map(f).fold(NO_PLAQUE_MARGIN, f64::min);
    Ok(ForceMargin { cut_law: law.name(), normal_load_mn: scene.feed.preload_mn, margin: min(|m| m.margin), margin_full_stroke: min(|m| m.margin_full_stroke), materials })
}
