//! Tissue materials of the plaque deposits and of the healthy wall layer under them.
//!
//! A preset is one line of `presets!`: its file name, its documentation and its values live
//! there and nowhere else, so a new preset is one place, and [`MaterialPreset::properties`] is
//! an exhaustive match the compiler checks. Values and their sources: see the table in
//! [`MaterialPreset`]'s documentation; every value says whether it was measured on that tissue
//! or is an assumption.

use serde::Serialize;

/// What the simulation needs to know about one tissue (file units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MaterialProperties {
    /// Small-strain Young's modulus, MPa.
    #[serde(rename = "youngs_modulus_MPa")]
    pub youngs_modulus_mpa: f64,
    /// Poisson's ratio (plane strain), dimensionless, in [0, 0.5).
    pub poisson_ratio: f64,
    /// Density, kg/m³.
    pub density_kg_per_m3: f64,
    /// Failure strain (engineering, = failure stretch − 1), dimensionless.
    pub failure_strain: f64,
    /// Ultimate (failure) stress, kPa: for the healthy media, the contact pressure it can bear.
    #[serde(rename = "strength_kPa")]
    pub strength_kpa: f64,
    /// Fracture energy G_c, J/m² (= N/m): the energy a cut costs per unit of new crack area.
    #[serde(rename = "fracture_energy_J_per_m2")]
    pub fracture_energy_j_per_m2: f64,
    /// Coulomb friction coefficient against silicon (wet), dimensionless.
    pub friction_on_silicon: f64,
}

/// Declares the presets: variant, file name, documentation, values.
macro_rules! presets {
    ($( $(#[$doc:meta])* $variant:ident = $name:literal { $($field:ident: $value:expr),* $(,)? } )*) => {
        /// A tissue preset of the scene file (`material = "…"`). Each variant documents its
        /// values, their sources, and which are measured, derived, proxies or assumed;
        /// [`MaterialPreset::markdown_table`] prints them all.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
        #[serde(rename_all = "kebab-case")]
        pub enum MaterialPreset {
            $( $(#[$doc])* $variant, )*
        }

        impl MaterialPreset {
            /// Every preset, in file order of `presets!`.
            pub const ALL: &'static [MaterialPreset] = &[$(MaterialPreset::$variant),*];

            /// The name used in scene files.
            pub const fn name(self) -> &'static str {
                match self {
                    $(MaterialPreset::$variant => $name,)*
                }
            }

            /// The preset's values.
            pub const fn properties(self) -> MaterialProperties {
                match self {
                    $(MaterialPreset::$variant => MaterialProperties { $($field: $value),* },)*
                }
            }
        }
    };
}

presets! {
    /// Fibrous cap.
    /// - E = 0.9 MPa, derived: the secant modulus at failure in uniaxial tension of human carotid
    ///   caps, 158 kPa at a stretch of 1.18 (Teng et al., J Biomech 48:3859, 2015). Indentation
    ///   gives 10-30× less at small strain (shear modulus 7-100 kPa, median 11 kPa; Barrett et al.,
    ///   J Biomech 42:1650, 2009): the tissue stiffens, and under a tip of a few µm the strains are
    ///   large, where the secant value applies.
    /// - ν = 0.45, assumed (tissue is nearly incompressible, 0.49 in FE studies; linear triangles
    ///   lock there).
    /// - ρ = 1060 kg/m³, assumed (water-rich soft tissue).
    /// - failure strain 0.18 and strength 158 kPa, measured (Teng et al. 2015, medians).
    /// - G_c = 290 J/m², proxy: blade cutting of porcine aorta, 290 ± 110 J/m² (review by Liu et
    ///   al., Chin J Mech Eng 2022, Table 2); no cap-specific cutting value exists. (The cap-to-wall
    ///   delamination energy is far lower, median 19.3 J/m² in apoE mice: Wang et al., J Biomech
    ///   2011; it is not the energy of cutting through the cap.)
    /// - μ = 0.2 on silicon, assumed (exposed collagen, wet; no measured value found).
    Fibrous = "fibrous" {
        youngs_modulus_mpa: 0.9, poisson_ratio: 0.45, density_kg_per_m3: 1060.0, failure_strain: 0.18,
        strength_kpa: 158.0, fracture_energy_j_per_m2: 290.0, friction_on_silicon: 0.2,
    }
    /// Lipid (necrotic) core, exposed (a ruptured or eroded cap).
    /// - E = 0.28 MPa, derived: the tension secant at failure, 68.8 kPa at a stretch of 1.25
    ///   (Teng et al. 2015), the same method as the cap; AFM on mouse lipid-rich regions gives
    ///   5.5 ± 3.5 kPa at small strain (Tracqui et al., J Struct Biol 2011).
    /// - ν = 0.45 and ρ = 1000 kg/m³, assumed.
    /// - failure strain 0.25 and strength 69 kPa, measured (Teng et al. 2015, medians).
    /// - G_c = 1 J/m², assumed (no data): a near-fluid, friable core, like the softest gels and
    ///   brain tissue (≈ 1 J/m²), well below the plaque-wall interface's 19 J/m² (Wang et al.,
    ///   J Biomech 2011) and soft organs such as liver (76-225 J/m²).
    /// - μ = 0.2 on silicon, assumed.
    Lipid = "lipid" {
        youngs_modulus_mpa: 0.28, poisson_ratio: 0.45, density_kg_per_m3: 1000.0, failure_strain: 0.25,
        strength_kpa: 69.0, fracture_energy_j_per_m2: 1.0, friction_on_silicon: 0.2,
    }
    /// Calcified plaque (a porous mineral-collagen composite).
    /// - E = 100 MPa, assumed: between collagenous tissue and the mineral (hydroxyapatite
    ///   ≈ 110 GPa, de With et al., J Mater Sci 1981); tissue-level values were not found. Far
    ///   below silicon's 130-169 GPa, so the lancet is always the harder body.
    /// - ν = 0.3, assumed (bone-like); ρ = 2000 kg/m³, proxy (cortical bone 1920-2020 kg/m³).
    /// - failure strain 0.01 and strength 5 MPa, assumed (brittle; one strip in Holzapfel et al.,
    ///   J Biomech Eng 2004, gives no usable statistics).
    /// - G_c = 100 J/m², proxy: between hydroxyapatite (K_Ic²/E ≈ 12 J/m²) and cortical bone
    ///   (≈ 200-1150 J/m², Nalla et al., Biomaterials 2005).
    /// - μ = 0.3 on silicon, assumed (rough mineral).
    Calcified = "calcified" {
        youngs_modulus_mpa: 100.0, poisson_ratio: 0.3, density_kg_per_m3: 2000.0, failure_strain: 0.01,
        strength_kpa: 5000.0, fracture_energy_j_per_m2: 100.0, friction_on_silicon: 0.3,
    }
    /// Healthy arterial media, the wall layer under the plaque.
    /// - E = 1.0 MPa, derived: the tension secant of plaque-adjacent human carotid media,
    ///   247.6 kPa at a stretch of 1.21 (Teng et al. 2015).
    /// - ν = 0.45 and ρ = 1060 kg/m³, assumed.
    /// - failure strain 0.21, measured (Teng et al. 2015); strength 450 kPa, measured: human
    ///   coronary media in circumferential tension (Holzapfel et al., Am J Physiol 2005; carotid
    ///   media 1230 kPa circumferential, 519 kPa axial, Teng et al. 2009).
    /// - G_c = 290 J/m², proxy: blade cutting of porcine aorta (Liu et al. 2022); dissection of
    ///   the human aortic media costs 51-76 J/m² (Sommer et al., J Biomech Eng 2008).
    /// - μ = 0.05 on silicon, assumed (intact wet intima on polished silicon; range 0.01-0.3).
    Media = "media" {
        youngs_modulus_mpa: 1.0, poisson_ratio: 0.45, density_kg_per_m3: 1060.0, failure_strain: 0.21,
        strength_kpa: 450.0, fracture_energy_j_per_m2: 290.0, friction_on_silicon: 0.05,
    }
}

impl MaterialPreset {
    /// The preset called `name` in a scene file.
    pub fn parse(name: &str) -> Option<MaterialPreset> {
        MaterialPreset::ALL.iter().copied().find(|p| p.name() == name)
    }

    /// The presets' values as a Markdown table (the README's).
    pub fn markdown_table() -> String {
        let mut out = String::from("| preset | E [MPa] | ν | ρ [kg/m³] | failure strain | strength [kPa] | G_c [J/m²] | μ on Si |\n|---|---|---|---|---|---|---|---|\n");
        for p in MaterialPreset::ALL {
            let m = p.properties();
            out.push_str(&format!(
                "| `{}` | {} | {} | {} | {} | {} | {} | {} |\n",
                p.name(),
                m.youngs_modulus_mpa,
                m.poisson_ratio,
                m.density_kg_per_m3,
                m.failure_strain,
                m.strength_kpa,
                m.fracture_energy_j_per_m2,
                m.friction_on_silicon
            ));
        }
        out
    }

    /// `"a", "b" or "c"` for hints.
    pub fn names_for_hint() -> String {
        let names: Vec<String> = MaterialPreset::ALL.iter().map(|p| format!("\"{}\"", p.name())).collect();
        match names.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => names.join(""),
        }
    }
}

/// The name of a material in a scene file that is not a preset: every value given.
pub const CUSTOM_MATERIAL_NAME: &str = "custom";

/// A material as the scene uses it: the values, and where they came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Material {
    /// The preset the values start from; `None` for `custom`.
    pub preset: Option<MaterialPreset>,
    /// Keys given in the file over the preset's values (file key names).
    pub overridden: Vec<&'static str>,
    /// The values used.
    pub properties: MaterialProperties,
}

impl Material {
    /// An unmodified preset.
    pub fn preset(preset: MaterialPreset) -> Material {
        Material { preset: Some(preset), overridden: Vec::new(), properties: preset.properties() }
    }

    /// How reports name it: the preset's name, `custom`, or `fibrous (modified: …)`.
    pub fn display_name(&self) -> String {
        match (self.preset, self.overridden.is_empty()) {
            (Some(p), true) => p.name().to_string(),
            (Some(p), false) => format!("{} (modified: {})", p.name(), self.overridden.join(", ")),
            (None, _) => CUSTOM_MATERIAL_NAME.to_string(),
        }
    }
}

/// A property of [`MaterialProperties`] as it appears in a scene file, with its admissible
/// range: the one list the file loader, its hints and the validation read.
#[derive(Debug, Clone, Copy)]
pub struct PropertyKey {
    /// Key in the scene file.
    pub key: &'static str,
    /// Unit, for messages.
    pub unit: &'static str,
    /// Smallest admissible value (inclusive unless `min_exclusive`).
    pub min: f64,
    /// Whether `min` itself is excluded.
    pub min_exclusive: bool,
    /// Largest admissible value (inclusive unless `max_exclusive`).
    pub max: f64,
    /// Whether `max` itself is excluded.
    pub max_exclusive: bool,
    /// Why the range is what it is.
    pub why: &'static str,
    /// Reads the property.
    pub get: fn(&MaterialProperties) -> f64,
    /// Writes the property.
    pub set: fn(&mut MaterialProperties, f64),
}

impl PropertyKey {
    /// Whether `v` lies in the admissible range.
    pub fn admits(&self, v: f64) -> bool {
        let above = if self.min_exclusive { v > self.min } else { v >= self.min };
        let below = if self.max_exclusive { v < self.max } else { v <= self.max };
        v.is_finite() && above && below
    }

    /// The range as text, e.g. `(0, 0.5)`.
    pub fn range_text(&self) -> String {
        format!("{}{}, {}{}", if self.min_exclusive { "(" } else { "[" }, self.min, self.max, if self.max_exclusive { ")" } else { "]" })
    }
}

/// Every material property a scene file may set, with its plausible physical range.
pub const PROPERTY_KEYS: [PropertyKey; 7] = [
    PropertyKey {
        key: "youngs_modulus_MPa",
        unit: "MPa",
        min: 1e-4,
        min_exclusive: false,
        max: 1e5,
        max_exclusive: false,
        why: "soft tissue lies between 0.1 kPa and bone's tens of GPa",
        get: |m| m.youngs_modulus_mpa,
        set: |m, v| m.youngs_modulus_mpa = v,
    },
    PropertyKey {
        key: "poisson_ratio",
        unit: "",
        min: 0.0,
        min_exclusive: false,
        max: crate::plaque::MAX_POISSON_RATIO,
        max_exclusive: false,
        why: "the plaque solid (linear triangles with mean dilatation) is documented up to ν = 0.49: tissue is nearly incompressible, 0.5 is incompressible",
        get: |m| m.poisson_ratio,
        set: |m, v| m.poisson_ratio = v,
    },
    PropertyKey {
        key: "density_kg_per_m3",
        unit: "kg/m³",
        min: 500.0,
        min_exclusive: false,
        max: 3000.0,
        max_exclusive: false,
        why: "tissues and mineral deposits lie between fat and hydroxyapatite",
        get: |m| m.density_kg_per_m3,
        set: |m, v| m.density_kg_per_m3 = v,
    },
    PropertyKey {
        key: "failure_strain",
        unit: "",
        min: 0.0,
        min_exclusive: true,
        max: 5.0,
        max_exclusive: true,
        why: "an engineering strain at failure, positive and below 500 %",
        get: |m| m.failure_strain,
        set: |m, v| m.failure_strain = v,
    },
    PropertyKey {
        key: "strength_kPa",
        unit: "kPa",
        min: 0.0,
        min_exclusive: true,
        max: 1e6,
        max_exclusive: false,
        why: "a failure stress, positive and below 1 GPa",
        get: |m| m.strength_kpa,
        set: |m, v| m.strength_kpa = v,
    },
    PropertyKey {
        key: "fracture_energy_J_per_m2",
        unit: "J/m²",
        min: 0.0,
        min_exclusive: false,
        max: 1e5,
        max_exclusive: false,
        why: "a fracture energy is zero or positive; soft tissues lie below 10 kJ/m²",
        get: |m| m.fracture_energy_j_per_m2,
        set: |m, v| m.fracture_energy_j_per_m2 = v,
    },
    PropertyKey {
        key: "friction",
        unit: "",
        min: 0.0,
        min_exclusive: false,
        max: 2.0,
        max_exclusive: false,
        why: "a Coulomb coefficient, zero or positive; wet tissue on silicon is below 1",
        get: |m| m.friction_on_silicon,
        set: |m, v| m.friction_on_silicon = v,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_by_its_name_and_lies_in_range() {
        for &p in MaterialPreset::ALL {
            assert_eq!(MaterialPreset::parse(p.name()), Some(p));
            let props = p.properties();
            for k in &PROPERTY_KEYS {
                assert!(k.admits((k.get)(&props)), "{} {} = {}", p.name(), k.key, (k.get)(&props));
            }
        }
        assert_eq!(MaterialPreset::parse("steel"), None);
    }

    #[test]
    fn property_keys_read_back_what_they_write() {
        for k in &PROPERTY_KEYS {
            let mut m = MaterialPreset::Fibrous.properties();
            (k.set)(&mut m, 0.125);
            assert_eq!((k.get)(&m), 0.125, "{}", k.key);
        }
    }
}
