//! TEMPORARY STUB of the deformable plaque (the real module is on branch feat/plaque-solid):
//! the API of /work/notes/plaque-solid-spec.md with a solid that never touches anything.
#![allow(missing_docs, dead_code, unused_variables)]

use parry2d_f64::math::Pose;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidMaterial {
    pub youngs_modulus_mpa: f64,
    pub poisson_ratio: f64,
    pub density_kg_per_m3: f64,
    pub fracture_energy_j_per_m2: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LayerWindow {
    pub wall_um: Vec<[f64; 2]>,
    pub inward_normals: Vec<[f64; 2]>,
    pub s_range_um: [f64; 2],
    pub plaque_profile_um: Vec<[f64; 2]>,
    pub plaque: SolidMaterial,
    pub media: SolidMaterial,
    pub media_thickness_um: f64,
    pub fine_zone_s_um: [f64; 2],
    pub fine_depth_um: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshSpec {
    pub h_um: f64,
    pub growth: f64,
    pub max_cells: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeSpec {
    pub dt_us: f64,
    pub substeps: Option<usize>,
    pub max_mach: f64,
    pub mass_scale: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ToolShape {
    Ball { radius_um: f64 },
    Convex { points_um: Vec<[f64; 2]> },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Tool {
    pub id: u32,
    pub shape: ToolShape,
    pub pose_start: Pose,
    pub pose_end: Pose,
    pub friction: f64,
    pub cuts: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactPoint {
    pub point_um: [f64; 2],
    pub force_un: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct ToolLoad {
    pub tool: u32,
    pub force_un: [f64; 2],
    pub torque_un_um: f64,
    pub contacts: Vec<ContactPoint>,
    pub normal_un: f64,
    pub tangential_un: f64,
    pub cutting: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DebrisPiece {
    pub area_um2: f64,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepReport {
    pub loads: Vec<ToolLoad>,
    pub removed_area_um2: f64,
    pub debris: Vec<DebrisPiece>,
    pub depth_of_cut_um: f64,
    pub cutting: bool,
    pub wall_pressure_kpa: f64,
    pub cut_into_media: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolidEnergies {
    pub elastic_nj: f64,
    pub kinetic_nj: f64,
    pub fracture_nj: f64,
    pub friction_nj: f64,
    pub damping_nj: f64,
    pub tool_work_nj: f64,
    pub removed_elastic_nj: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolidDiagnostics {
    pub nodes: usize,
    pub elements: usize,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaqueError {
    #[error("{field}: {problem}")]
    Invalid { field: &'static str, problem: String },
}

pub struct MeshView<'a> {
    pub nodes_um: &'a [[f64; 2]],
    pub triangles: &'a [[u32; 3]],
}

pub struct PlaqueSolid {
    nodes: Vec<[f64; 2]>,
    triangles: Vec<[u32; 3]>,
}

impl PlaqueSolid {
    pub fn new(window: &LayerWindow, mesh: &MeshSpec, time: &TimeSpec, thickness_um: f64) -> Result<Self, PlaqueError> {
        Ok(PlaqueSolid { nodes: Vec::new(), triangles: Vec::new() })
    }
    pub fn step(&mut self, tools: &[Tool]) -> StepReport {
        StepReport::default()
    }
    pub fn finish_cut(&mut self) -> Vec<DebrisPiece> {
        Vec::new()
    }
    pub fn energies(&self) -> SolidEnergies {
        SolidEnergies::default()
    }
    pub fn diagnostics(&self) -> SolidDiagnostics {
        SolidDiagnostics::default()
    }
    pub fn mesh_view(&self) -> MeshView<'_> {
        MeshView { nodes_um: &self.nodes, triangles: &self.triangles }
    }
}
