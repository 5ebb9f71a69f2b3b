//! Plaque deposits, their materials, and their discretisation into square cells.
//!
//! Material presets (sources; friction coefficients are assumptions of this crate):
//!
//! | preset | ultimate strength | toughness | friction |
//! |---|---|---|---|
//! | `lipid` | 0.069 MPa, lipid core (Teng et al., J Biomech 2015) | 290 J/m² | 0.05 (assumed) |
//! | `fibrous` | 0.158 MPa, fibrous cap (Teng et al., J Biomech 2015) | 290 J/m² | 0.15 (assumed) |
//! | `calcified` | 0.179 MPa, fracture stress of calcification (Holzapfel et al., J Biomech Eng 2004) | 290 J/m² | 0.30 (assumed) |
//!
//! The toughness, 290 J/m², is the blade-cutting toughness of arterial tissue from a review
//! (Chin J Mech Eng 2022); no per-material value was found, so all presets share it.

use std::collections::HashSet;

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use super::lumen::{Lumen, WallSide};

/// Most cells a scene may hold.
pub const MAX_CELLS: usize = 2_000_000;
/// Most grid positions a deposit's bounding box may cover.
const MAX_SCANNED: u64 = 50_000_000;

/// Which preset a material came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaterialKind {
    /// Lipid core.
    Lipid,
    /// Fibrous cap.
    Fibrous,
    /// Calcification.
    Calcified,
    /// Values given in the file.
    Custom,
}

impl MaterialKind {
    /// Parses `lipid` / `fibrous` / `calcified` / `custom`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "lipid" => Some(MaterialKind::Lipid),
            "fibrous" => Some(MaterialKind::Fibrous),
            "calcified" => Some(MaterialKind::Calcified),
            "custom" => Some(MaterialKind::Custom),
            _ => None,
        }
    }
}

/// A plaque material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Material {
    /// Preset it came from (`custom` when any value was given in full).
    pub kind: MaterialKind,
    /// Ultimate (or fracture) strength, MPa.
    pub strength_mpa: f64,
    /// Blade-cutting fracture toughness, J/m².
    pub toughness_j_per_m2: f64,
    /// Coulomb friction coefficient against silicon, dimensionless.
    pub friction: f64,
}

/// Blade-cutting toughness of arterial tissue, J/m² (review, Chin J Mech Eng 2022).
pub const ARTERIAL_CUTTING_TOUGHNESS_J_PER_M2: f64 = 290.0;

impl Material {
    /// Lipid core: ultimate strength 0.069 MPa (Teng et al., J Biomech 2015); friction 0.05 is
    /// an assumption (a lubricious, near-fluid core).
    pub const LIPID: Material = Material { kind: MaterialKind::Lipid, strength_mpa: 0.069, toughness_j_per_m2: ARTERIAL_CUTTING_TOUGHNESS_J_PER_M2, friction: 0.05 };
    /// Fibrous cap: ultimate strength 0.158 MPa (Teng et al., J Biomech 2015); friction 0.15 is
    /// an assumption (wet soft tissue on silicon).
    pub const FIBROUS: Material = Material { kind: MaterialKind::Fibrous, strength_mpa: 0.158, toughness_j_per_m2: ARTERIAL_CUTTING_TOUGHNESS_J_PER_M2, friction: 0.15 };
    /// Calcification: fracture stress 0.179 MPa (Holzapfel et al., J Biomech Eng 2004); friction
    /// 0.30 is an assumption (a hard, rough mineral surface).
    pub const CALCIFIED: Material = Material { kind: MaterialKind::Calcified, strength_mpa: 0.179, toughness_j_per_m2: ARTERIAL_CUTTING_TOUGHNESS_J_PER_M2, friction: 0.30 };

    /// The preset of `kind`; `None` for [`MaterialKind::Custom`].
    pub fn preset(kind: MaterialKind) -> Option<Material> {
        match kind {
            MaterialKind::Lipid => Some(Material::LIPID),
            MaterialKind::Fibrous => Some(Material::FIBROUS),
            MaterialKind::Calcified => Some(Material::CALCIFIED),
            MaterialKind::Custom => None,
        }
    }
}

/// Where a deposit sits.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum DepositShape {
    /// A layer on one wall with a thickness profile along the vessel.
    Eccentric {
        /// Which wall it grows on.
        wall: WallSide,
        /// `(s, thickness)` pairs, µm, increasing s.
        profile_um: Vec<[f64; 2]>,
    },
    /// A layer on both walls with a thickness profile along the vessel.
    Concentric {
        /// `(s, thickness)` pairs, µm, increasing s.
        profile_um: Vec<[f64; 2]>,
    },
    /// A polygon in the vessel frame.
    Nodule {
        /// Vertices, µm.
        polygon_um: Vec<[f64; 2]>,
    },
}

/// One plaque deposit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Deposit {
    /// Geometry.
    pub shape: DepositShape,
    /// Material.
    pub material: Material,
}

/// Piecewise-linear thickness of a profile at arc length `s_um`; zero outside it, µm.
pub fn profile_thickness_um(profile_um: &[[f64; 2]], s_um: f64) -> f64 {
    let (Some(first), Some(last)) = (profile_um.first(), profile_um.last()) else { return 0.0 };
    if s_um < first[0] || s_um > last[0] {
        return 0.0;
    }
    for w in profile_um.windows(2) {
        if s_um <= w[1][0] {
            let span = w[1][0] - w[0][0];
            let t = if span > 0.0 { (s_um - w[0][0]) / span } else { 1.0 };
            return w[0][1] + t * (w[1][1] - w[0][1]);
        }
    }
    last[1]
}

/// Even-odd point-in-polygon test.
pub fn polygon_contains(polygon_um: &[[f64; 2]], p: Point2<f64>) -> bool {
    let n = polygon_um.len();
    let mut inside = false;
    for i in 0..n {
        let a = polygon_um[i];
        let b = polygon_um[(i + 1) % n];
        if (a[1] > p.y) != (b[1] > p.y) {
            let x = a[0] + (p.y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

impl Deposit {
    /// Whether point `p` (vessel frame) lies in this deposit and inside the lumen.
    pub fn contains(&self, lumen: &Lumen, p: Point2<f64>) -> bool {
        let q = lumen.project(p);
        if q.beyond_end || q.lateral_um.abs() >= q.radius_um {
            return false;
        }
        match &self.shape {
            DepositShape::Eccentric { wall, profile_um } => {
                let t = profile_thickness_um(profile_um, q.s_um);
                t > 0.0 && q.lateral_um * wall.sign() >= q.radius_um - t
            }
            DepositShape::Concentric { profile_um } => {
                let t = profile_thickness_um(profile_um, q.s_um);
                t > 0.0 && q.lateral_um.abs() >= q.radius_um - t
            }
            DepositShape::Nodule { polygon_um } => polygon_contains(polygon_um, p),
        }
    }

    /// Axis-aligned box `(min, max)` that holds the deposit, µm.
    pub fn bbox(&self, lumen: &Lumen) -> (Point2<f64>, Point2<f64>) {
        match &self.shape {
            DepositShape::Eccentric { profile_um, .. } | DepositShape::Concentric { profile_um } => {
                let s0 = profile_um.first().map_or(0.0, |p| p[0]);
                let s1 = profile_um.last().map_or(0.0, |p| p[0]);
                lumen.bbox_between(s0, s1)
            }
            DepositShape::Nodule { polygon_um } => {
                let min = polygon_um.iter().fold(Point2::new(f64::INFINITY, f64::INFINITY), |m, p| Point2::new(m.x.min(p[0]), m.y.min(p[1])));
                let max = polygon_um.iter().fold(Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |m, p| Point2::new(m.x.max(p[0]), m.y.max(p[1])));
                (min, max)
            }
        }
    }
}

/// One square plaque cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cell {
    /// Centre in the vessel frame, µm.
    pub centre_um: [f64; 2],
    /// Edge length, µm.
    pub size_um: f64,
    /// Material.
    pub material: Material,
    /// Index of the deposit in the scene's list.
    pub deposit: usize,
}

/// Why a deposit could not be discretised.
#[derive(Debug, Clone, PartialEq)]
pub enum CellError {
    /// The deposit has no cell inside the lumen.
    Empty {
        /// Deposit index.
        deposit: usize,
    },
    /// Too many cells for the chosen size.
    TooMany {
        /// Deposit index.
        deposit: usize,
        /// Cells (or grid positions) it would need.
        count: u64,
    },
}

/// Cells of every deposit on a grid of `size_um` squares aligned with the vessel axes (origin
/// at the vessel-frame origin). A cell belongs to the first deposit that contains its centre,
/// and only centres inside the lumen count. Order: deposit, then row (y), then column (x).
///
/// # Errors
/// [`CellError`] when a deposit has no cell, or when the count exceeds [`MAX_CELLS`].
pub fn discretise(lumen: &Lumen, deposits: &[Deposit], size_um: f64) -> Result<Vec<Cell>, CellError> {
    let mut claimed: HashSet<(i64, i64)> = HashSet::new();
    let mut cells = Vec::new();
    for (index, deposit) in deposits.iter().enumerate() {
        let (min, max) = deposit.bbox(lumen);
        // Count in floating point first, so that a huge box cannot overflow the grid indices.
        let span = |lo: f64, hi: f64| (hi / size_um).ceil() - (lo / size_um).floor() + 1.0;
        let scanned = span(min.x, max.x) * span(min.y, max.y);
        if !(scanned.is_finite() && scanned <= MAX_SCANNED as f64) {
            return Err(CellError::TooMany { deposit: index, count: if scanned.is_finite() { scanned as u64 } else { u64::MAX } });
        }
        let (i0, i1) = ((min.x / size_um).floor() as i64, (max.x / size_um).ceil() as i64);
        let (j0, j1) = ((min.y / size_um).floor() as i64, (max.y / size_um).ceil() as i64);
        let before = cells.len();
        for j in j0..=j1 {
            for i in i0..=i1 {
                let centre = Point2::new((i as f64 + 0.5) * size_um, (j as f64 + 0.5) * size_um);
                if deposit.contains(lumen, centre) && claimed.insert((i, j)) {
                    cells.push(Cell { centre_um: [centre.x, centre.y], size_um, material: deposit.material, deposit: index });
                }
            }
            if cells.len() > MAX_CELLS {
                return Err(CellError::TooMany { deposit: index, count: cells.len() as u64 });
            }
        }
        if cells.len() == before {
            return Err(CellError::Empty { deposit: index });
        }
    }
    Ok(cells)
}

/// Unit vector from a wall point toward the lumen centre (used to place deposits), vessel frame.
pub fn inward_normal(lumen: &Lumen, s_um: f64, wall: WallSide) -> Vector2<f64> {
    let (_, t) = lumen.centre_at(s_um);
    Vector2::new(t.y, -t.x) * (-wall.sign())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::lumen::LumenShape;

    #[test]
    fn eccentric_cells_lie_in_the_band() {
        let lumen = Lumen::new(LumenShape::Straight { start_um: [0.0, 0.0], length_um: 100.0, diameter_um: 100.0 }).unwrap();
        let d = Deposit { shape: DepositShape::Eccentric { wall: WallSide::Right, profile_um: vec![[20.0, 10.0], [60.0, 10.0]] }, material: Material::FIBROUS };
        let cells = discretise(&lumen, &[d], 2.0).unwrap();
        // Band x ∈ [40, 50), y ∈ [20, 60]: centres at x = 41..49 (5), y = 21..59 (20).
        assert_eq!(cells.len(), 100);
        assert!(cells.iter().all(|c| c.centre_um[0] > 40.0 && c.centre_um[0] < 50.0));
    }

    #[test]
    fn profile_interpolates() {
        let p = [[0.0, 0.0], [10.0, 20.0], [20.0, 20.0]];
        assert_eq!(profile_thickness_um(&p, 5.0), 10.0);
        assert_eq!(profile_thickness_um(&p, 25.0), 0.0);
    }
}
