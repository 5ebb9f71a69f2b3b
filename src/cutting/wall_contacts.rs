//! What the healthy wall feels where the device presses on it bare: per contact, the part, the
//! station along the wall, the peak pressure, the media's largest stretch and whether a cut
//! entered it; and the checks on them (strength, injury stretch, no cut).
//!
//! The pressure is read from the window's own contact forces. A node's contact force is the
//! pressure integrated against its shape function over the surface, so the pressure at a surface
//! node is its normal force over its tributary length (half of each neighbouring segment) and the
//! device's thickness: the consistent (row-sum) reading of a surface traction.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::cutting::contacts::DevicePart;
use crate::plaque::ToolLoad;
use crate::scene::WallSide;
use crate::units;

/// How far from a part's contact points the media's stretch is its own, µm (or two elements of
/// the window, if coarser): the strain under an indenter decays over about its contact width,
/// and the part's figure should not be another part's far away on the same window.
pub const STRETCH_NEIGHBOURHOOD_UM: f64 = 5.0;

/// One part pressing on a bare-wall window in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallTouch {
    /// The bare window (its index among the bare windows).
    pub window: usize,
    /// The part.
    pub part: DevicePart,
    /// Which wall.
    pub side: WallSide,
    /// Centreline arc length of the node of peak pressure, µm.
    pub station_um: f64,
    /// That node, deformed, vessel frame, µm.
    pub point_um: [f64; 2],
    /// The peak pressure, kPa.
    pub pressure_kpa: f64,
    /// The part's whole force on the wall, mN.
    pub force_mn: f64,
    /// The media's largest principal stretch near the part this step ([`STRETCH_NEIGHBOURHOOD_UM`]).
    pub max_stretch: f64,
    /// Whether the part cut into the media this step.
    pub entered_media: bool,
}

/// The normal pressure a tool puts on each surface column, kPa (0 where it does not touch):
/// each contact point's force is taken at its nearest surface node, along that node's normal.
pub fn surface_pressure_kpa(load: &ToolLoad, surface_um: &[[f64; 2]]) -> Vec<f64> {
    let mut out = vec![0.0; surface_um.len()];
    if surface_um.len() < 2 {
        return out;
    }
    for c in &load.contacts {
        let Some(i) = nearest(surface_um, c.point_um) else { continue };
        let (normal, tributary_um) = normal_and_tributary(surface_um, i);
        let normal_un = (c.force_un[0] * normal[0] + c.force_un[1] * normal[1]).abs();
        if tributary_um > 0.0 {
            out[i] += units::mpa_to_kpa(normal_un / (tributary_um * units::DEVICE_THICKNESS_UM));
        }
    }
    out
}

/// Index of the surface node nearest `p`.
fn nearest(surface_um: &[[f64; 2]], p: [f64; 2]) -> Option<usize> {
    let d2 = |q: &[f64; 2]| (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
    surface_um.iter().enumerate().min_by(|a, b| d2(a.1).total_cmp(&d2(b.1))).map(|(i, _)| i)
}

/// The unit normal of the surface at node `i` (perpendicular to the chord of its neighbours) and
/// its tributary length, µm.
fn normal_and_tributary(s: &[[f64; 2]], i: usize) -> ([f64; 2], f64) {
    let (a, b) = (s[i.saturating_sub(1)], s[(i + 1).min(s.len() - 1)]);
    let half = |p: [f64; 2], q: [f64; 2]| 0.5 * (q[0] - p[0]).hypot(q[1] - p[1]);
    let tributary = half(a, s[i]) + half(s[i], b);
    let (tx, ty) = (b[0] - a[0], b[1] - a[1]);
    let len = tx.hypot(ty);
    if len > 0.0 {
        ([-ty / len, tx / len], tributary)
    } else {
        ([0.0, 1.0], tributary)
    }
}

/// One contact with the healthy wall over the run: a part on one stretch of bare wall, with the
/// worst it did there. `simulate`'s JSON lists them in `wall_contacts`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallContact {
    /// The part (`tip`, `blade` or a link).
    pub part: DevicePart,
    /// Which wall.
    pub wall: WallSide,
    /// Centreline arc length of the peak pressure, µm.
    pub station_um: f64,
    /// Where it was, vessel frame, µm.
    pub point_um: [f64; 2],
    /// The largest pressure the part put on the media, kPa.
    #[serde(rename = "peak_pressure_kPa")]
    pub peak_pressure_kpa: f64,
    /// The largest force of the part on the wall, mN.
    #[serde(rename = "peak_force_mN")]
    pub peak_force_mn: f64,
    /// The media's largest principal stretch while it touched (away from a cut's tip).
    pub max_stretch: f64,
    /// Whether it cut into the media.
    pub entered_media: bool,
    /// Stroke (0-based) of the peak pressure.
    pub stroke: u32,
}

/// The run's wall contacts, one per part and stretch of bare wall.
#[derive(Debug, Default)]
pub struct WallContacts {
    by_part: BTreeMap<(usize, DevicePart), WallContact>,
}

impl WallContacts {
    /// Books one step's touches.
    pub fn observe(&mut self, touches: &[WallTouch], stroke: u32) {
        for t in touches {
            let c = self.by_part.entry((t.window, t.part)).or_insert(WallContact {
                part: t.part,
                wall: t.side,
                station_um: t.station_um,
                point_um: t.point_um,
                peak_pressure_kpa: 0.0,
                peak_force_mn: 0.0,
                max_stretch: 1.0,
                entered_media: false,
                stroke,
            });
            if t.pressure_kpa > c.peak_pressure_kpa {
                c.peak_pressure_kpa = t.pressure_kpa;
                c.station_um = t.station_um;
                c.point_um = t.point_um;
                c.stroke = stroke;
            }
            c.peak_force_mn = c.peak_force_mn.max(t.force_mn);
            c.max_stretch = c.max_stretch.max(t.max_stretch);
            c.entered_media |= t.entered_media;
        }
    }

    /// Every contact, in the order of the windows and the parts.
    pub fn list(&self) -> Vec<WallContact> {
        self.by_part.values().cloned().collect()
    }
}

/// What the contacts with the bare wall failed, one clause each naming the part and the place
/// (empty when every contact is within the wall's strength, the injury stretch and uncut).
pub fn wall_contact_failures(contacts: &[WallContact], strength_kpa: f64, injury_stretch: f64) -> Vec<String> {
    let mut out = Vec::new();
    for c in contacts {
        let mut what = Vec::new();
        if c.peak_pressure_kpa > strength_kpa {
            what.push(format!("{:.1} kPa on the media, above its strength of {strength_kpa:.0} kPa", c.peak_pressure_kpa));
        }
        if c.max_stretch > injury_stretch {
            what.push(format!("the media stretched to {:.3}, beyond its injury stretch {injury_stretch:.3} (1 + its failure_strain)", c.max_stretch));
        }
        if c.entered_media {
            what.push("the part cut into the media".to_owned());
        }
        if !what.is_empty() {
            out.push(format!("{} on the {} at s = {:.1} µm (stroke {}): {}", c.part.name(), c.wall.name(), c.station_um, c.stroke, what.join(", ")));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plaque::ContactPoint;

    fn load(contacts: Vec<ContactPoint>) -> ToolLoad {
        ToolLoad {
            id: 0,
            force_un: [0.0; 2],
            torque_un_um: 0.0,
            normal_force_un: [0.0; 2],
            normal_force_magnitude_un: 0.0,
            tangential_force_un: [0.0; 2],
            cutting_force_un: [0.0; 2],
            contacts,
            cutting: false,
            work_nj: 0.0,
        }
    }

    #[test]
    fn a_uniform_traction_reads_as_itself_at_every_interior_node() {
        // A flat surface of 2 µm spacing under 10 kPa: each interior node carries 10 kPa × 2 µm ×
        // the device's thickness, normal to the surface; tangential forces (friction) read nothing.
        let surface: Vec<[f64; 2]> = (0..11).map(|i| [2.0 * i as f64, 0.0]).collect();
        let per_node_un = 10e-3 * 2.0 * units::DEVICE_THICKNESS_UM;
        let contacts = (1..10).map(|i| ContactPoint { point_um: [2.0 * i as f64, 0.01], force_un: [0.3 * per_node_un, -per_node_un] }).collect();
        let p = surface_pressure_kpa(&load(contacts), &surface);
        for (i, v) in p.iter().enumerate() {
            let expected = if (1..10).contains(&i) { 10.0 } else { 0.0 };
            assert!((v - expected).abs() < 1e-9, "node {i}: {v} kPa");
        }
    }

    #[test]
    fn a_failed_contact_names_the_part_and_the_place() {
        let c = WallContact {
            part: DevicePart::Link6,
            wall: WallSide::Right,
            station_um: 1234.5,
            point_um: [0.0; 2],
            peak_pressure_kpa: 654.0,
            peak_force_mn: 1.0,
            max_stretch: 1.1,
            entered_media: false,
            stroke: 2,
        };
        let f = wall_contact_failures(&[c], 450.0, 1.21);
        assert_eq!(f.len(), 1);
        assert!(f[0].contains("link 6") && f[0].contains("on the right wall at") && f[0].contains("1234.5 µm") && f[0].contains("654.0 kPa"), "{}", f[0]);
    }
}
