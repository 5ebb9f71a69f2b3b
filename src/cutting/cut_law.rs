//! The cut laws: how a tissue separates under the cutting edge, and what force that takes.
//!
//! A law is a variant of [`CutLawKind`] (declared once, in `scene/tissue.rs`, with its file
//! name) and the arms of the exhaustive matches below; the compiler flags a law that is missing
//! one. The per-edge state of a cut (the crack tip, its tie to the edge) lives in the deformable
//! plaque ([`crate::plaque`]), which asks the law for the force at which the crack advances.

use crate::scene::{CutLawKind, MaterialProperties};
use crate::units;

/// What a cut law decides.
pub trait CutLaw {
    /// The force per unit width of the cutting edge at which the crack advances, N/m (= µN/µm);
    /// `None`: the tissue is never cut.
    fn cutting_force_per_width_n_per_m(&self, material: &MaterialProperties) -> Option<f64>;

    /// The force a cut of width `width_um` takes at the edge, mN; `None`: never.
    fn cutting_force_mn(&self, material: &MaterialProperties, width_um: f64) -> Option<f64> {
        self.cutting_force_per_width_n_per_m(material).map(|f| units::un_to_mn(f * width_um))
    }

    /// One line saying what the cut costs, for reports.
    fn requirement_text(&self, material: &MaterialProperties, width_um: f64) -> String;
}

impl CutLaw for CutLawKind {
    fn cutting_force_per_width_n_per_m(&self, material: &MaterialProperties) -> Option<f64> {
        match self {
            // Atkins' sharp-blade regime: the steady cutting force per unit width is the fracture
            // energy (J/m² = N/m); friction comes on top, from the contacts.
            CutLawKind::FractureEnergy => Some(material.fracture_energy_j_per_m2),
            CutLawKind::None => None,
        }
    }

    fn requirement_text(&self, material: &MaterialProperties, width_um: f64) -> String {
        match self {
            CutLawKind::FractureEnergy => format!(
                "G_c × width = {} J/m² × {width_um} µm = {:.4} mN at the edge, plus friction",
                material.fracture_energy_j_per_m2,
                self.cutting_force_mn(material, width_um).unwrap_or(f64::NAN)
            ),
            CutLawKind::None => "never cut (cut_law = \"none\")".to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::MaterialPreset;

    #[test]
    fn the_fracture_energy_law_takes_g_c_times_the_width() {
        let m = MaterialPreset::Lipid.properties();
        // 1 J/m² = 1 µN/µm over 30 µm = 30 µN = 0.03 mN.
        let f = CutLawKind::FractureEnergy.cutting_force_mn(&m, 30.0).unwrap();
        assert!((f - 0.03).abs() < 1e-12, "{f}");
        assert_eq!(CutLawKind::None.cutting_force_mn(&m, 30.0), None);
        for &law in CutLawKind::ALL {
            assert_eq!(CutLawKind::parse(law.name()), Some(law));
        }
    }
}
