//! The Rapier world of a scene: the lancet at the identity (the catheter head's frame) and the
//! vessel as a kinematic body carrying the rigid part of the walls.
//!
//! Where a deposit sits, and wherever the device can reach bare wall (`super::wall_windows`),
//! the tissue is deformable (`super::deformable`): the rigid wall there is replaced by a backstop
//! at the outer face of the media, so a device pushed through everything still meets a hard
//! wall. Only wall the device cannot reach stays a rigid collider (its contacts are Rapier's). Friction: the device's colliders carry
//! friction 0 and the wall colliders the device-wall coefficient with the `Max` combine rule,
//! so each contact uses the scene's coefficient as it is.

use nalgebra::Point2;
use rapier2d_f64::prelude::*;

use crate::cutting::contacts::{ContactTarget, DeviceCollider, DevicePart, SceneCollider};
use crate::cutting::mechanism::MechanismHandles;
use crate::input::show_number;
use crate::scene::{MechanismModel, Scene, WallSide};
use crate::sim::{self, LancetConfig, LancetWorld, SimError, StepSettings, SCENE_INTERACTION};

/// The Rapier side of a scene.
pub struct SceneWorld {
    /// The world.
    pub world: LancetWorld,
    /// The lancet, in the scene's model (`[device] model`).
    pub lancet: MechanismHandles,
    /// The configuration the lancet was inserted with (the loop reads its drive settings).
    pub config: LancetConfig,
    /// The vessel: a kinematic body at seed ← vessel, moved with the feed.
    pub vessel: RigidBodyHandle,
    /// The device's colliders and their parts.
    pub device_colliders: Vec<DeviceCollider>,
    /// The rigid scene colliders and what they are.
    pub scene_colliders: Vec<SceneCollider>,
}

/// An s-range of a wall covered by a deformable window, with the depth of its backstop, µm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowSpan {
    /// Which wall.
    pub side: WallSide,
    /// Centreline arc length where the window starts, µm.
    pub s_start_um: f64,
    /// Where it ends, µm.
    pub s_end_um: f64,
    /// Depth of the backstop behind the wall line (the wall layer's thickness), µm.
    pub backstop_depth_um: f64,
}

/// Station spacing of the rigid wall pieces, µm (the lumen's own polyline is used where it is
/// finer).
const RIGID_WALL_STEP_UM: f64 = 5.0;

/// The lancet's physical configuration in a scene.
pub fn lancet_config(scene: &Scene) -> LancetConfig {
    scene.device.lancet_config(scene.sim.medium_damping_per_s, scene.stroke.force_limit_mn)
}

/// The Rapier step of a scene: its dt, with the PRBM's substeps from `[sim]` and Rapier's 16
/// PGS iterations, or the compliant mechanism's one substep and 64 iterations
/// ([`crate::cm::CM_STEP_SETTINGS`]: its dense multibody costs per substep, its closures
/// converge with iterations).
pub fn step_settings(scene: &Scene) -> StepSettings {
    match scene.device.model {
        MechanismModel::Prbm => StepSettings { dt_s: scene.sim.dt_s, substeps: scene.sim.substeps as usize, ..StepSettings::default() },
        MechanismModel::Cm => StepSettings { dt_s: scene.sim.dt_s, ..crate::cm::CM_STEP_SETTINGS },
    }
}

/// Refuses a scene whose step lies outside the range the lancet's multibody was verified with,
/// naming the scene's key (the host check would name Rapier's `dt`). The loader checks the same
/// box ([`sim::verified_steps_per_stroke`]) with the file's line; this guards scenes changed
/// after loading.
fn check_scene_step(scene: &Scene) -> Result<(), SimError> {
    let period_s = scene.stroke.period_s();
    let (fewest, most) = sim::verified_steps_per_stroke(&scene.device.linkage, &lancet_config(scene), period_s)?;
    let steps = f64::from(scene.sim.steps_per_stroke);
    if (fewest..=most).contains(&steps) {
        return Ok(());
    }
    Err(SimError::InvalidConfig {
        field: "sim.steps_per_stroke",
        problem: format!(
            "{steps} steps per stroke are outside the {}–{} the lancet's multibody was verified with for this {} s stroke; give steps_per_stroke between them",
            show_number(fewest),
            show_number(most),
            show_number(period_s)
        ),
    })
}

/// Builds the world: the lancet, and the rigid walls outside `windows` with backstops behind
/// them.
///
/// # Errors
/// [`SimError`] when the lancet cannot be inserted.
pub fn build_world(scene: &Scene, windows: &[WindowSpan], vessel_pose: Pose) -> Result<SceneWorld, SimError> {
    let settings = step_settings(scene);
    check_scene_step(scene)?;
    let mut world = LancetWorld::new(settings)?;
    // Contact recycling reuses a pair's contact points while the relative pose moves less than
    // 5 % of length_unit: a scraping part then pushes on stale points and jams.
    world.params.contact_recycling = false;
    let config = lancet_config(scene);
    let lancet = MechanismHandles::insert(&mut world, scene.device.model, &scene.device.linkage, &config, Pose::identity())?;
    let device_colliders = device_colliders(&mut world, &lancet);
    let vessel = world.bodies.insert(RigidBodyBuilder::kinematic_position_based().pose(vessel_pose).build());
    let mut scene_colliders = Vec::new();
    for side in [WallSide::Left, WallSide::Right] {
        for piece in rigid_wall_pieces(scene, side, windows) {
            if piece.len() < 2 {
                continue;
            }
            let pts: Vec<Vector> = piece.iter().map(|p| Vector::new(p.x, p.y)).collect();
            let c = ColliderBuilder::polyline(pts, None)
                .collision_groups(SCENE_INTERACTION)
                .friction(scene.friction.device_wall)
                .friction_combine_rule(CoefficientCombineRule::Max)
                .build();
            let handle = world.colliders.insert_with_parent(c, vessel, &mut world.bodies);
            scene_colliders.push(SceneCollider { handle, target: ContactTarget::Wall { side } });
        }
    }
    world.settle_setup();
    Ok(SceneWorld { world, lancet, config, vessel, device_colliders, scene_colliders })
}

/// The device's colliders with their parts; friction 0 so the scene's coefficient rules.
fn device_colliders(world: &mut LancetWorld, l: &MechanismHandles) -> Vec<DeviceCollider> {
    let links = [DevicePart::Link2, DevicePart::Link3, DevicePart::Link4, DevicePart::Link6, DevicePart::Slider];
    let mut out: Vec<DeviceCollider> = l.link_colliders.iter().zip(links).map(|(&handle, part)| DeviceCollider { handle, part }).collect();
    out.push(DeviceCollider { handle: l.blade_collider, part: DevicePart::Blade });
    out.push(DeviceCollider { handle: l.tip_collider, part: DevicePart::Tip });
    for d in &out {
        if let Some(c) = world.colliders.get_mut(d.handle) {
            c.set_friction(0.0);
            c.set_friction_combine_rule(CoefficientCombineRule::Max);
        }
    }
    out
}

/// Polylines of the rigid wall on `side`: the lumen wall outside the windows, and the backstop
/// at the window's depth inside each, vessel frame.
fn rigid_wall_pieces(scene: &Scene, side: WallSide, windows: &[WindowSpan]) -> Vec<Vec<Point2<f64>>> {
    let length = scene.lumen.length_um();
    let n = (length / RIGID_WALL_STEP_UM).ceil().max(1.0) as usize;
    let mut stations: Vec<f64> = (0..=n).map(|i| length * i as f64 / n as f64).collect();
    for w in windows.iter().filter(|w| w.side == side) {
        stations.push(w.s_start_um);
        stations.push(w.s_end_um);
    }
    stations.sort_by(f64::total_cmp);
    stations.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let depth_at = |s: f64| windows.iter().filter(|w| w.side == side && s >= w.s_start_um && s < w.s_end_um).map(|w| w.backstop_depth_um).fold(0.0, f64::max);
    // One continuous polyline: at a window's ends it steps between the wall line and the backstop.
    let mut pts = Vec::with_capacity(stations.len() + 4);
    let mut last_depth: Option<f64> = None;
    for &s in &stations {
        let depth = depth_at(s);
        if let Some(prev) = last_depth {
            if prev != depth {
                pts.push(scene.lumen.wall_point(s, side, -prev));
            }
        }
        pts.push(scene.lumen.wall_point(s, side, -depth));
        last_depth = Some(depth);
    }
    vec![pts]
}
