//! The tissue side of a scene: how the plaque is resolved and cut, the healthy wall layer under
//! it, the friction of the device against both, and the catheter's apposition.

use serde::Serialize;

use super::material::Material;

/// Declares the cut laws: variant, file name, documentation.
macro_rules! cut_laws {
    ($( $(#[$doc:meta])* $variant:ident = $name:literal, )*) => {
        /// How material separates from a deposit (`[cutting] cut_law = "…"`). The behaviour of each
        /// law lives in [`crate::cutting::cut_law`], behind an exhaustive match.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
        #[serde(rename_all = "kebab-case")]
        pub enum CutLawKind {
            $( $(#[$doc])* $variant, )*
        }

        impl CutLawKind {
            /// Every cut law.
            pub const ALL: &'static [CutLawKind] = &[$(CutLawKind::$variant),*];

            /// The name used in scene files.
            pub const fn name(self) -> &'static str {
                match self {
                    $(CutLawKind::$variant => $name,)*
                }
            }
        }
    };
}

cut_laws! {
    /// Atkins' sharp-blade cut: the edge cuts when it pushes the crack tip with G_c × the cut
    /// width, and every micrometre of new crack costs G_c × width of energy.
    FractureEnergy = "fracture-energy",
    /// Nothing is ever cut: the plaque only deforms (a reference for the elastic loads).
    None = "none",
}

impl CutLawKind {
    /// The law called `name` in a scene file.
    pub fn parse(name: &str) -> Option<CutLawKind> {
        CutLawKind::ALL.iter().copied().find(|l| l.name() == name)
    }

    /// `"a" or "b"` for hints.
    pub fn names_for_hint() -> String {
        let names: Vec<String> = CutLawKind::ALL.iter().map(|l| format!("\"{}\"", l.name())).collect();
        names.join(" or ")
    }
}

/// `[cutting]`, validated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cutting {
    /// Element size of the plaque mesh where the device can reach, µm.
    pub mesh_um: f64,
    /// How material separates.
    pub cut_law: CutLawKind,
    /// The tissue solver.
    pub solver: TissueSolverKind,
    /// The explicit solver's Mach number of the tool's expected fastest speed against the
    /// plaque's slowest mass-scaled shear wave speed: its substeps follow from it (unused by the
    /// quasi-static solver).
    pub max_tool_mach: f64,
}

/// Which solver steps the tissue (`[cutting] solver`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TissueSolverKind {
    /// Mass-scaled explicit dynamics ([`crate::plaque::PlaqueSolid`]): the reference.
    Explicit,
    /// Each step an equilibrium ([`crate::plaque::QuasiStaticSolid`], feature `quasi-static`).
    QuasiStatic,
}

impl TissueSolverKind {
    /// The name the scene file uses.
    pub fn name(self) -> &'static str {
        match self {
            TissueSolverKind::Explicit => "explicit",
            TissueSolverKind::QuasiStatic => "quasi-static",
        }
    }

    /// The kind a scene names.
    pub fn parse(name: &str) -> Option<Self> {
        [TissueSolverKind::Explicit, TissueSolverKind::QuasiStatic].into_iter().find(|k| k.name() == name)
    }
}

impl Cutting {
    /// The same with another mesh size (the `--mesh-um` override), checked as the file's.
    ///
    /// # Errors
    /// A one-line reason when `mesh_um` is outside the admissible range.
    pub fn with_mesh_um(self, mesh_um: f64) -> Result<Cutting, String> {
        if mesh_um.is_finite() && (super::check_tissue::MIN_MESH_UM..=super::check_tissue::MAX_MESH_UM).contains(&mesh_um) {
            Ok(Cutting { mesh_um, ..self })
        } else {
            Err(format!("the plaque element size must lie in [{}, {}] µm", super::check_tissue::MIN_MESH_UM, super::check_tissue::MAX_MESH_UM))
        }
    }
}

/// The healthy wall layer (media) under the plaque.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallLayer {
    /// Thickness of the deformable layer, µm.
    pub media_thickness_um: f64,
    /// Its material.
    pub material: Material,
    /// Whether bare wall the device can reach is tissue (`[wall] bare`).
    pub bare: BareWall,
}

/// What the healthy wall is where no deposit lies and the device can reach it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BareWall {
    /// The media, deformable, in the tissue solver: pressure, stretch and cuts are measured.
    Tissue,
    /// A rigid Rapier collider: contact forces only, as for wall the device cannot reach.
    Rigid,
}

impl BareWall {
    /// Parses the scene file's name.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "tissue" => Some(Self::Tissue),
            "rigid" => Some(Self::Rigid),
            _ => None,
        }
    }
}

/// Coulomb friction of the device (silicon) against the tissues. Contacts use the pair's value
/// as it is: no combine rule mixes it with another coefficient (the device's Rapier colliders
/// carry friction 0 and the tissue colliders combine with `Max`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Friction {
    /// Device against plaque; `None`: each deposit's material value.
    pub device_plaque: Option<f64>,
    /// Device against the healthy wall.
    pub device_wall: f64,
}

/// The catheter's apposition: the device head is pressed toward the plaque (the seed's +x) by a
/// spring whose far end (the catheter shaft) may advance after each stroke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeedProgram {
    /// Spring force at the start, mN.
    #[serde(rename = "preload_mN")]
    pub preload_mn: f64,
    /// Spring stiffness, N/m.
    #[serde(rename = "apposition_stiffness_N_per_m")]
    pub stiffness_n_per_m: f64,
    /// Advance of the shaft after each stroke, µm.
    pub advance_per_stroke_um: f64,
    /// Mass of the head, mg.
    pub catheter_mass_mg: f64,
    /// Damping ratio of the head on its spring.
    pub damping_ratio: f64,
    /// Time over which the spring's preload builds up from zero (smoothly, zero rate at both
    /// ends), ms; 0 presses the head on at once.
    #[serde(rename = "preload_ramp_ms")]
    pub preload_ramp_ms: f64,
}

impl FeedProgram {
    /// Advance of the catheter shaft during stroke `stroke` (0-based), µm.
    pub fn shaft_advance_um(&self, stroke: u32) -> f64 {
        f64::from(stroke) * self.advance_per_stroke_um
    }

    /// Fraction of the preload the catheter applies at time `t_us` from the start, in [0, 1]:
    /// 3τ² − 2τ³ with τ = t/ramp, so neither the force nor its rate jumps (a force applied at once
    /// is a drop of the head onto the tissue, which overshoots the preload).
    pub fn preload_fraction(&self, t_us: f64) -> f64 {
        let ramp_us = self.preload_ramp_ms * 1e3;
        if ramp_us <= 0.0 || t_us >= ramp_us {
            return 1.0;
        }
        let tau = (t_us / ramp_us).max(0.0);
        tau * tau * (3.0 - 2.0 * tau)
    }

    /// Natural frequency of the head on its spring, Hz.
    pub fn natural_frequency_hz(&self) -> f64 {
        let k = self.stiffness_n_per_m;
        let m_kg = self.catheter_mass_mg * 1e-6;
        (k / m_kg).sqrt() / std::f64::consts::TAU
    }
}
