//! The contacts of the scene on the mechanism: which part of the device, what it touches, where
//! and with what force. Rigid contacts (the healthy wall outside the deformable windows and its
//! backstop behind them) come from Rapier's narrow phase; deformable ones from the plaque windows.

use nalgebra::{Point2, Vector2};
use rapier2d_f64::prelude::*;
use serde::Serialize;

use crate::kinematics::MovingLink;
use crate::scene::{Part, WallSide};
use crate::units;

/// A part of the device that can touch the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DevicePart {
    /// The tip N (ball of the tip radius).
    Tip,
    /// The blade edge from F to N.
    Blade,
    /// Link 3 between M and F.
    Link3,
    /// Link 2, M0-M.
    Link2,
    /// Link 4, the ternary plate A-B-F.
    Link4,
    /// Link 6, A-A0.
    Link6,
    /// The slider (link 5).
    Slider,
}

impl DevicePart {
    /// Every part.
    pub const ALL: [DevicePart; 7] = [DevicePart::Tip, DevicePart::Blade, DevicePart::Link3, DevicePart::Link2, DevicePart::Link4, DevicePart::Link6, DevicePart::Slider];

    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            DevicePart::Tip => Part::Tip.name(),
            DevicePart::Blade => Part::Blade.name(),
            DevicePart::Link3 => Part::Link3.name(),
            DevicePart::Link2 => Part::Link2.name(),
            DevicePart::Link4 => Part::Link4.name(),
            DevicePart::Link6 => Part::Link6.name(),
            DevicePart::Slider => "slider (link 5)",
        }
    }

    /// The rigid link it moves with.
    pub fn moving_link(self) -> MovingLink {
        match self {
            DevicePart::Tip | DevicePart::Blade | DevicePart::Link3 => MovingLink::Link3,
            DevicePart::Link2 => MovingLink::Link2,
            DevicePart::Link4 => MovingLink::Link4,
            DevicePart::Link6 => MovingLink::Link6,
            DevicePart::Slider => MovingLink::Slider,
        }
    }

    /// Whether it is the cutting edge (the tip or the blade).
    pub fn cuts(self) -> bool {
        matches!(self, DevicePart::Tip | DevicePart::Blade)
    }
}

/// What a contact touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum ContactTarget {
    /// A plaque deposit (index in the scene's list).
    Plaque {
        /// Deposit index.
        deposit: usize,
    },
    /// The healthy wall (bare, the media under a window, or the backstop behind it).
    Wall {
        /// Which wall.
        side: WallSide,
    },
}

/// One contact point on the device, vessel frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contact {
    /// Device part.
    pub part: DevicePart,
    /// What it touches.
    pub target: ContactTarget,
    /// Contact point, µm.
    pub point_um: [f64; 2],
    /// Force of the scene on the device there, mN.
    #[serde(rename = "force_mN")]
    pub force_mn: [f64; 2],
    /// Normal part |F_n|, mN.
    #[serde(rename = "normal_mN")]
    pub normal_mn: f64,
    /// Tangential (friction or cutting) part |F_t|, mN.
    #[serde(rename = "tangential_mN")]
    pub tangential_mn: f64,
}

/// A Rapier collider of the device, and which part it is.
#[derive(Debug, Clone, Copy)]
pub struct DeviceCollider {
    /// Collider.
    pub handle: ColliderHandle,
    /// Part.
    pub part: DevicePart,
}

/// A rigid scene collider, and what it is.
#[derive(Debug, Clone, Copy)]
pub struct SceneCollider {
    /// Collider.
    pub handle: ColliderHandle,
    /// What it is.
    pub target: ContactTarget,
}

/// A rigid contact as Rapier reports it, seed frame (the Rapier world's), µm and µN.
#[derive(Debug, Clone, Copy)]
pub struct RawContact {
    /// Device part.
    pub part: DevicePart,
    /// What it touches.
    pub target: ContactTarget,
    /// Point, µm.
    pub point_um: Vector,
    /// Force of the scene on the device, µN.
    pub force_un: Vector,
    /// |normal part|, µN.
    pub normal_un: f64,
    /// |tangential part|, µN.
    pub tangential_un: f64,
}

/// Every active rigid contact on the device's colliders after a step. Impulses are per step
/// and act on collider 2's body.
pub fn rigid_contacts_seed(narrow_phase: &NarrowPhase, colliders: &ColliderSet, dt_us: f64, device: &[DeviceCollider], scene: &[SceneCollider]) -> Vec<RawContact> {
    let mut out = Vec::new();
    for d in device {
        for pair in narrow_phase.contact_pairs_with(d.handle) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == d.handle { pair.collider2 } else { pair.collider1 };
            let Some(target) = scene.iter().find(|s| s.handle == other).map(|s| s.target) else { continue };
            let sign = if pair.collider2 == d.handle { 1.0 } else { -1.0 };
            let Some(c1) = colliders.get(pair.collider1) else { continue };
            for manifold in pair.manifolds().iter() {
                let n = manifold.data.normal;
                let t = Vector::new(-n.y, n.x);
                for c in manifold.points.iter() {
                    let f_n = n * (sign * c.data.impulse / dt_us);
                    let f_t = t * (sign * c.data.tangent_impulse[0] / dt_us);
                    out.push(RawContact {
                        part: d.part,
                        target,
                        point_um: c1.position().transform_point(c.local_p1),
                        force_un: f_n + f_t,
                        normal_un: f_n.length(),
                        tangential_un: f_t.length(),
                    });
                }
            }
        }
    }
    out
}

/// A contact measured in the seed frame (µm, µN), expressed in the vessel frame (µm, mN).
pub fn to_vessel_contact(
    vessel_from_seed: &Pose,
    part: DevicePart,
    target: ContactTarget,
    point_seed_um: Vector,
    force_seed_un: Vector,
    normal_un: f64,
    tangential_un: f64,
) -> Contact {
    let p = vessel_from_seed.transform_point(point_seed_um);
    let f = vessel_from_seed.transform_vector(force_seed_un);
    Contact {
        part,
        target,
        point_um: [p.x, p.y],
        force_mn: [units::un_to_mn(f.x), units::un_to_mn(f.y)],
        normal_mn: units::un_to_mn(normal_un),
        tangential_mn: units::un_to_mn(tangential_un),
    }
}

/// Sum of the contact forces on the parts `keep` selects, vessel frame, mN.
pub fn total_force_mn(contacts: &[Contact], keep: impl Fn(&Contact) -> bool) -> Vector2<f64> {
    contacts.iter().filter(|c| keep(c)).fold(Vector2::zeros(), |acc, c| acc + Vector2::new(c.force_mn[0], c.force_mn[1]))
}

/// A point of a contact as a nalgebra point.
pub fn point_of(c: &Contact) -> Point2<f64> {
    Point2::new(c.point_um[0], c.point_um[1])
}
