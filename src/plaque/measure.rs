//! What the solid reports: per-tool loads, removal, debris, wall pressure, energies, diagnostics.

use super::vec2::V2;

/// One node-vs-tool contact over the caller's step.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPoint {
    /// Where the node touched the tool at the end of its last contact substep, vessel frame, µm.
    pub point_um: [f64; 2],
    /// Force on the tool from this node, averaged over the step, µN, vessel frame.
    pub force_un: [f64; 2],
}

/// The solid's load on one tool over the caller's step (average over the substeps).
///
/// Forces are the forces ON the tool (what the caller applies to its rigid body), µN, vessel frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ToolLoad {
    /// The tool's id.
    pub id: u32,
    /// Total force on the tool, µN.
    pub force_un: [f64; 2],
    /// Torque on the tool about its pose origin (at the end pose), µN·µm, counter-clockwise positive.
    pub torque_un_um: f64,
    /// Normal part of the contact forces (along the tool's outline normals), µN.
    pub normal_force_un: [f64; 2],
    /// Sum of the magnitudes of the normal contact forces, µN (the N of Coulomb's μN).
    pub normal_force_magnitude_un: f64,
    /// Tangential (friction) part of the contact forces, µN.
    pub tangential_force_un: [f64; 2],
    /// Force of the cut law's tie at the cutting point, µN.
    pub cutting_force_un: [f64; 2],
    /// The contacts, one per surface node that touched the tool.
    pub contacts: Vec<ContactPoint>,
    /// True when the tool's edge is cutting (a tie is engaged) at the end of the step.
    pub cutting: bool,
    /// Work this tool did on the solid during the step, nJ.
    pub work_nj: f64,
}

/// Peak compressive normal traction on the media at the plaque-media interface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPressure {
    /// Largest compressive normal traction, kPa (0 when the whole interface is in tension).
    pub peak_kpa: f64,
    /// Wall arc length where it occurs, µm.
    pub s_um: f64,
    /// Where it occurs, deformed, vessel frame, µm.
    pub point_um: [f64; 2],
}

/// The pressure on the media at one interface node of the last reading (the samples behind
/// [`WallPressure`]: its peak is the largest of them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPressureSample {
    /// Wall arc length of the node, µm.
    pub s_um: f64,
    /// The node, deformed, vessel frame, µm.
    pub point_um: [f64; 2],
    /// Compressive normal traction there, kPa (0 where the interface is in tension).
    pub kpa: f64,
}

/// The peak of `samples` (the first node of the interface, `fallback`, at 0 kPa when there are
/// none or all are in tension).
pub(crate) fn wall_pressure_peak(samples: &[WallPressureSample], fallback: (f64, [f64; 2])) -> WallPressure {
    let best = samples.iter().filter(|p| p.kpa > 0.0).max_by(|a, b| a.kpa.total_cmp(&b.kpa));
    best.map_or(WallPressure { peak_kpa: 0.0, s_um: fallback.0, point_um: fallback.1 }, |p| WallPressure { peak_kpa: p.kpa, s_um: p.s_um, point_um: p.point_um })
}

/// One piece of removed material: everything one cut removed from engagement to release.
///
/// An upper bound on the size of real debris: a real chip may break into several pieces.
#[derive(Debug, Clone, PartialEq)]
pub struct DebrisPiece {
    /// Tool that cut it.
    pub tool_id: u32,
    /// Removed area in the plane, µm².
    pub area_um2: f64,
    /// Volume = area × out-of-plane thickness, µm³.
    pub volume_um3: f64,
    /// Diameter of the sphere of the same volume, (6 V/π)^(1/3), µm.
    pub equivalent_diameter_um: f64,
    /// Largest depth of this cut below the original surface, µm.
    pub max_depth_um: f64,
    /// Wall arc-length range of the cut, µm.
    pub s_range_um: [f64; 2],
    /// Outline of the removed region in the reference configuration, vessel frame, µm.
    pub outline_um: Vec<[f64; 2]>,
}

impl DebrisPiece {
    /// A piece of `area_um2` cut across `thickness_um`.
    pub(crate) fn new(tool_id: u32, area_um2: f64, thickness_um: f64, max_depth_um: f64, s_range_um: [f64; 2], outline_um: Vec<V2>) -> Self {
        let volume_um3 = area_um2 * thickness_um;
        Self { tool_id, area_um2, volume_um3, equivalent_diameter_um: (6.0 * volume_um3 / std::f64::consts::PI).cbrt(), max_depth_um, s_range_um, outline_um }
    }
}

/// The solid's energy account, nJ. Cumulative terms count from construction.
///
/// Balance: `tool_work = Δelastic + Δkinetic + fracture + friction + damping + contact +
/// chip_unspent` (the initial elastic and kinetic energies are zero); `residual_nj` is what is left,
/// the explicit integrator's own error.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolidEnergies {
    /// Strain energy stored now, nJ.
    pub elastic_nj: f64,
    /// Kinetic energy now (mass-scaled; the leapfrog form ½ m v₋·v₊ of the half-step velocities), nJ.
    pub kinetic_nj: f64,
    /// Work done by all tools on the solid, nJ.
    pub tool_work_nj: f64,
    /// Fracture energy: G_c × thickness × reference crack length, summed over all cuts, nJ.
    pub fracture_nj: f64,
    /// Coulomb friction dissipation (friction force · slip), nJ.
    pub friction_nj: f64,
    /// Mass-proportional damping dissipation, nJ.
    pub damping_nj: f64,
    /// Dissipation of the inelastic contact and tie projections (beyond friction and fracture), nJ.
    pub contact_nj: f64,
    /// Elastic and kinetic energy removed with the chips, nJ (part of it paid for fracture).
    pub chip_removed_nj: f64,
    /// The part of `chip_removed_nj` not spent on fracture, nJ (a term of the balance).
    pub chip_unspent_nj: f64,
    /// The quasi-static solver's release: the strain energy the tissue loses, with the tools held,
    /// when it re-equilibrates after a chip's removal changed its shape (never negative: the
    /// equilibrium minimises the energy), nJ. It is the dynamic solver's ringing after the same
    /// event, damped out; zero for the explicit solver, which books that as `damping_nj`.
    pub release_nj: f64,
    /// tool_work − (elastic + kinetic + fracture + friction + damping + contact + chip_unspent +
    /// release), nJ.
    pub residual_nj: f64,
    /// |residual| / max(tool work, 1e-30), dimensionless.
    pub residual_rel: f64,
}

/// Everything the solid measured during one caller step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// Simulated time at the end of the step, µs.
    pub time_us: f64,
    /// One load per tool, in the order given.
    pub tools: Vec<ToolLoad>,
    /// Area removed during this step, µm².
    pub removed_area_um2: f64,
    /// Volume removed during this step, µm³.
    pub removed_volume_um3: f64,
    /// Debris pieces closed during this step.
    pub debris: Vec<DebrisPiece>,
    /// Largest depth of cut so far below the original surface, µm.
    pub depth_of_cut_um: f64,
    /// True once a cut reached the media (the remaining plaque fell to the minimum thickness).
    pub cut_into_media: bool,
    /// Peak pressure on the media of the quasi-static tissue under the tools' loads of the last
    /// closed averaging window (the real tissue's first-mode period; `quasi_static` in the module
    /// docs), held until the next window closes; `None` without a media layer.
    pub wall_pressure: Option<WallPressure>,
    /// Energies at the start of the step's last substep (where the strain energy is evaluated for free).
    pub energies: SolidEnergies,
    /// Substeps taken (0 while sleeping).
    pub substeps: usize,
    /// True when the step was skipped (no tool in reach, at rest).
    pub sleeping: bool,
    /// Fastest tool speed over the slowest scaled shear wave speed, dimensionless.
    pub mach: f64,
    /// Largest principal stretch away from the cut tips (where the tie's point load is singular).
    pub max_stretch: f64,
    /// True when `max_stretch` exceeds [`crate::plaque::STRETCH_LIMIT`].
    pub stretch_warning: bool,
    /// Open cuts' grooves (the crack tip's path), deformed, vessel frame, µm.
    pub grooves_um: Vec<Vec<[f64; 2]>>,
}

/// Numbers that describe the discretisation and the time plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidDiagnostics {
    /// Nodes.
    pub nodes: usize,
    /// Triangles.
    pub triangles: usize,
    /// Node columns.
    pub columns: usize,
    /// Nodes per column.
    pub rows: usize,
    /// Estimated memory of the solid, bytes.
    pub memory_bytes: usize,
    /// Fine resolution h, µm.
    pub h_um: f64,
    /// Thinnest plaque a column keeps (mesh rule; a cut stops there), µm.
    pub min_plaque_um: f64,
    /// Wall arc-length range actually meshed (after clipping), µm.
    pub window_s_um: [f64; 2],
    /// Largest density factor of any cell (selective mass scaling: each cell is raised just enough
    /// for the substep), ≥ 1.
    pub mass_scale: f64,
    /// Total scaled mass over total real mass.
    pub mean_mass_scale: f64,
    /// Slowest scaled shear wave speed of the cells in the fine zone (the tools' reach), µm/µs (= m/s).
    pub shear_wave_speed_um_per_us: f64,
    /// Fastest scaled dilatational wave speed, µm/µs.
    pub dilatational_wave_speed_um_per_us: f64,
    /// Caller's expected fastest tool speed over the scaled shear speed.
    pub design_mach: f64,
    /// Substeps per caller step.
    pub substeps: usize,
    /// Substep, µs.
    pub substep_us: f64,
    /// Stability limit 2/ω_max of the substep, µs.
    pub critical_substep_us: f64,
    /// Estimated lowest mode of the window, rad/µs.
    pub lowest_mode_rad_per_us: f64,
    /// Mass-proportional damping coefficient α, 1/µs.
    pub damping_per_us: f64,
    /// Largest principal stretch at the last measurement (away from cut tips).
    pub max_stretch: f64,
    /// Whether the last step slept.
    pub sleeping: bool,
}

/// The deformed mesh for drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshView<'a> {
    /// Deformed node positions, vessel frame, µm.
    pub nodes_um: &'a [[f64; 2]],
    /// Reference node positions, vessel frame, µm (after an ALE remap, the remapped reference:
    /// a node keeps its displacement, so F from these and `nodes_um` is the solver's).
    pub reference_um: &'a [[f64; 2]],
    /// Triangles (node indices, counter-clockwise in the reference).
    pub triangles: &'a [[u32; 3]],
    /// Layer of each triangle.
    pub layers: &'a [super::Layer],
    /// The current (deformed) surface, the top node of each column, vessel frame, µm.
    pub surface_um: Vec<[f64; 2]>,
    /// Open cuts' grooves, deformed, vessel frame, µm.
    pub grooves_um: Vec<Vec<[f64; 2]>>,
    /// Outlines of every removed piece so far (reference configuration), vessel frame, µm.
    pub removed_um: &'a [Vec<[f64; 2]>],
    /// The pressure on the media at each interface node the last reading read, in wall order
    /// (the nodes behind [`StepReport::wall_pressure`], whose peak is their largest); empty
    /// without a media layer or before the first reading.
    pub wall_pressure: Vec<WallPressureSample>,
}

impl MeshView<'_> {
    /// The largest principal stretch of each triangle, from the reference and deformed nodes by
    /// the solver's own measure ([`super::largest_stretch`] of F = D_s D_m⁻¹); 1 for a triangle
    /// of no reference area.
    pub fn triangle_stretches(&self) -> Vec<f64> {
        self.triangles
            .iter()
            .map(|t| {
                // D_m⁻¹ of the reference triangle is the reference's own deformation gradient,
                // inverted.
                let Some(dm_inv) = super::vec2::inv2(super::elastic::deformation_gradient(*t, [1.0, 0.0, 0.0, 1.0], self.reference_um)) else { return 1.0 };
                super::largest_stretch(super::elastic::deformation_gradient(*t, dm_inv, self.nodes_um))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_homogeneous_stretch_reads_as_its_largest_principal_value_in_every_triangle() {
        // x = R(30°) diag(1.2, 0.9) X on a unit square of two triangles: λ₁ = 1.2 exactly
        // (the rotation leaves the principal stretches alone).
        let reference = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let deformed: Vec<[f64; 2]> = reference.iter().map(|p| [c * 1.2 * p[0] - s * 0.9 * p[1], s * 1.2 * p[0] + c * 0.9 * p[1]]).collect();
        let triangles = [[0, 1, 2], [0, 2, 3]];
        let view = MeshView {
            nodes_um: &deformed,
            reference_um: &reference,
            triangles: &triangles,
            layers: &[],
            surface_um: vec![],
            grooves_um: vec![],
            removed_um: &[],
            wall_pressure: vec![],
        };
        for l in view.triangle_stretches() {
            assert!((l - 1.2).abs() < 1e-12, "{l}");
        }
    }
}
