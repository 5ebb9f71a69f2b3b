//! The deformable, fracturing plaque: a finite-strain solid for one wall window, cut by rigid tools.
//!
//! Stage 5 of the pipeline (beside [`crate::scene`] and the cutting loop). The plaque deposit and the
//! healthy wall layer (media) under it are one plane-strain continuum on a graded structured mesh;
//! rigid tools whose poses the caller gives each step press on it (projection contact with Coulomb
//! friction) and cut it (a fracture-energy cut law at the cutting edge); the chip is removed as it
//! is cut, with exact removed geometry. The module knows nothing of Rapier or scenes: the caller
//! builds a [`PlaqueSolid`] from a [`LayerWindow`], calls [`PlaqueSolid::step`] once per Rapier
//! step with the tools' start and end poses, and applies the returned [`ToolLoad`]s to its bodies.
//!
//! Units inside: µm, ng, µs, µN (as Rapier), so stress is µN/µm² = MPa and energy µN·µm = 1e-12 J.
//! Materials arrive in MPa, kg/m³, J/m²; reports give nJ and kPa ([`crate::units`]).
//!
//! # Why not Rapier's soft bodies
//! Rapier 0.36.1 soft bodies are accurate elastically against rigid and impulse-jointed bodies, but
//! (1) their contact with multibody links is silently wrong; (2) tearing is a per-cell strain
//! threshold, while a crack band that dissipates G_c needs a failure strain √(2 G_c/(E h)), 200 % to
//! 5000 % for plaque (G_c/E ≈ 5-300 µm, h ≈ 0.25-2 µm) — at this scale a sharp tip (radius 2 µm ≪
//! G_c/E) is in Atkins' sharp-blade regime, where the steady cutting force per unit width is G_c plus
//! friction, set at the edge, not by a strain threshold in the bulk; (3) the energy audit needs the
//! dissipation of friction and damping, which the soft solver does not expose; (4) cost.
//!
//! # Geometry and mesh
//! A wall polyline W(s) with inward normals N(s); a point is x(s, n) = W(s) + n N(s). Plaque on
//! n ∈ [0, t(s)], media on n ∈ [−H_media, 0], bonded (shared nodes) at n = 0. Columns of nodes at
//! s_i, fine (spacing h) on the caller's fine zone and graded (ratio ≤ `growth`) outside, each with
//! the same rows: `n_fine` rows of h below the surface, geometric rows to the interface, geometric
//! media rows to the bottom. The window is clipped to where the plaque is at least
//! t_min = max(2h, n_plaque h/2) thick (no plaque row thinner than h/2); the caller keeps surfaces
//! outside the window rigid. Supports: the bottom pinned (or on rollers), the window ends pinned (or
//! free) — the far field; the window must be large enough that growing it does not move the answer.
//!
//! # Material and dynamics
//! Stable Neo-Hookean in plane strain ([`SnhParams`]), linear triangles with the mean dilatation of
//! each quad's pair (no volumetric locking up to ν = 0.49). Explicit symplectic Euler (velocity
//! Verlet in kick-drift form) with lumped masses: v* = (1 − α dt) v + dt f/m, then contact and edge
//! impulses, then x += dt v*. The damping is explicit so that a node held at rest by a contact feels
//! no drag (an implicit factor 1/(1 + α dt/2) would bias every contact force low by α dt/2).
//!
//! * **Time plan** ([`TimeSpec`]): every triangle must satisfy dt_s ≤ S · 2/ω_e (S = 0.35, margin
//!   for finite-strain stiffening: a cell stretched λ stiffens by ≈ λ², 1/S² = 8; ω_e the exact largest eigenvalue of the triangle's linear
//!   stiffness with its own lumped mass, an upper bound of the mesh's). **Selective mass scaling**
//!   (a departure from the spec's uniform factor, stated here): each quad's density is raised just
//!   enough for the common substep, so the large deep cells keep their real density and the
//!   window's global modes stay fast (a uniform factor would make the whole 400-µm layer as slow as
//!   the finest cell). Rule: `substeps` fixes the substep; else `mass_scale` (the largest cell
//!   factor) fixes it; else the **Mach rule**: the fewest substeps for which every cell in the fine
//!   zone (the tools' reach), scaled just enough to be stable, keeps a shear wave speed of at least
//!   v/`max_mach` (v the expected fastest tool speed): dt_s ≤ 2S c_s M/(v ω_q) for each such cell q
//!   (ω_q its real element frequency). Cells outside the reach (slivers at profile kinks, thin rows
//!   at the window's clipped ends) may be heavier; no tool moves there. Mach is measured against the
//!   shear wave speed (the quasi-static response of a nearly incompressible solid is carried by
//!   shear), and it bounds the inertia the scaling adds: a deformation field carried at speed v has
//!   kinetic over strain energy ρv²/μ = M², so M ≤ 0.1 keeps the inertial forces to about 1 % of
//!   the elastic ones. The diagnostics report the reach's slowest scaled shear wave speed and the
//!   step reports the Mach of the tools' actual speeds against it.
//! * **Damping**: mass-proportional, α = 2 ζ ω₁ with ζ = `damping_ratio` and ω₁ the lowest
//!   quarter-wave mode of any column, (π/2) √(k/(T M)) √(1 + 4T²/L²) (k the series shear modulus,
//!   T the column height, M its scaled mass per unit area, L the window length). Its work
//!   α m v₋·v̄ dt is booked per substep.
//! * **Sleep**: with no tool within reach of the surface, no cut open and the kinetic energy below
//!   1e-9 of the strain energy, a step is skipped.
//!
//! # Contact
//! Surface nodes (the top node of every column) against each tool after the kick: a node whose
//! predicted position is inside the tool at the substep's end pose gets the normal velocity change
//! that puts it on the outline (at most h/10 per substep), then Coulomb friction on the tangential
//! velocity relative to the tool's material point, |J_t| ≤ μ J_n. The tool's work J·v_tool and the
//! friction and inelastic losses J·(v_tool − v̄) are booked after the drift with the node's mean
//! velocity v̄ (leapfrog-consistent). Node-to-surface only: polygon corners sharper than h can slip
//! between surface nodes.
//!
//! # The cut law
//! Atkins' sharp-blade regime (steady cutting force per unit width G_c + friction), implemented so
//! that it holds by the energy balance, independent of the mesh. What the spec asked and what was
//! built differ; the reasons are physical:
//!
//! 1. **Cutting point** E: the outline point of a cutting tool deepest along −N.
//! 2. **Grip (stick phase)**: when the tool presses a surface node within max(1.5 spacings, half the
//!    tool size) of E, its contacts stick (infinite friction over its contact patch) — not a point
//!    tie: a point force G_c t on a soft solid strains the cell at the tie by ≈ G_c/(E h), which
//!    inverts it once G_c/E ≳ h (plaque: G_c/E ≈ 5-300 µm). One crack per window at a time: the
//!    lancet's blade and tip meet at one edge, and a second tool engaging there would charge the
//!    same advance again.
//! 3. **Initiation**: once the tool pushes along E's motion with G_c t (normal plus friction forces of
//!    its contacts: an integral of the load), the crack starts at the material point under E. A
//!    pressed edge below G_c t only indents (push-cut threshold). When the gripped cells reach the
//!    stretch limit first, the material under the edge has failed: the crack starts there if the
//!    tool's drive can push with G_c t ([`Tool::push_limit_un`]). A drive that cannot slips as soon
//!    as the gripped cells reach the material's own failure stretch 1 + ε_f
//!    ([`SolidMaterial::failure_strain`]): the edge slides on and catches the material again, so a
//!    tool that cannot pay G_c t never cuts, and never drags the material far past its failure.
//! 4. **Cutting**: the crack tip X_tip follows the material point at E (found in the deformed mesh
//!    after each drift); the advance costs exactly G_c t |ΔX_tip| (reference length), paid first by
//!    the strain and kinetic energy removed with the chip (Griffith: it is released at the tip), the
//!    rest by the tool as a resistance opposing E's motion whose work equals the energy paid (at most
//!    2 G_c t). The crack runs only as far as it is paid for: when the material point at E is
//!    further than the chip energy and 2 G_c t × E's travel pay for, the tip stops short and lags
//!    the edge (the material between is chip, cut as the tool pays), so no fracture energy is ever
//!    owed (before, the unpaid part was "borrowed" against the chip and showed as a negative
//!    unspent chip energy: −1.7 nJ against 2.2 nJ of fracture on two default strokes). In
//!    steady cutting the tool force along its motion is therefore G_c t + friction exactly. The
//!    resistance acts on the tool only (its reaction is carried by the chip, which leaves): a point
//!    reaction on the substrate would make each removed column carry ≈ 0.09 G_c² t/(E h) per unit
//!    length, a force growing as 1/h. The edge bears on the substrate through a frictionless
//!    unilateral constraint normal to the cut at the tip (a pressed tool is held up by the material).
//! 5. **Chip removal**: the region between the groove (the reference path of X_tip) and the surface,
//!    behind the tip, is removed as it is cut (the chip breaks off at the edge — a thin chip of a
//!    sharp tool, an assumption) with exact geometry on the piecewise-linear surface (a near-vertical
//!    step is kept at the groove's ends); the mesh columns passed are lowered to the groove by the ALE
//!    remap. While cutting, contacts with surface nodes above the groove line (the edge's motion
//!    through the tip) ahead of the last removal are not enforced (the chip).
//! 6. **Release**: when the edge has backed away from the crack tip, along the cut, by more than the
//!    material's spring-back G_c/E* (capped by the tool's size, at least h/4; a ringing edge that
//!    reverses for a few steps by less still loads the crack, so one cut is not split into many), when E has left the material by more than that length, when the tip
//!    is back at the uncut surface moving out, or at [`PlaqueSolid::finish_cut`]; each cut is one
//!    [`DebrisPiece`] (an upper bound on debris size: a real chip may segment). A cut reaching the
//!    minimum plaque thickness t_min is stopped and flagged `cut_into_media`.
//!
//! # Wall pressure
//! What the healthy wall feels is taken from the tissue's quasi-static response, not from the
//! explicit solution's interface stress: the mass scaling makes the whole column stack under the
//! fine zone heavy (cells of width h down to the bottom), so its first mode falls to the order of
//! the stroke rate and the dynamic interface stress rings with a period the solver sets. On one
//! default stroke at h = 1 µm its peak was 4.20 / 3.71 kPa at Mach 0.05 / 0.025, against
//! 1.29 / 1.19 kPa quasi-static (at h = 2 µm, 3.74 / 3.24 / 5.01 kPa at 0.1 / 0.05 / 0.025). The loads are averaged over windows of the real
//! tissue's first-mode period (a faster load is filtered by the tissue's own inertia) and the
//! linear-elastic window is solved directly under them (`src/plaque/quasi_static.rs`); the
//! pressure is the consistent traction of the plaque's bottom row of cells on the interface nodes
//! (exactly the load it passes down; Flamant's half-plane stress within 0.5 % in the unit tests),
//! read everywhere but within one plaque thickness of the window's pinned ends, unless a load acts
//! there.
//!
//! # Energy
//! tool work = Δelastic + Δkinetic + fracture + friction + damping + contact + unspent chip energy.
//! Every term is booked where it happens; the kinetic energy is the leapfrog form ½ m v₋·v₊ (which
//! leapfrog conserves with U(x) for a linear solid); the residual is the integrator's own error,
//! largest at crack initiation (the grip's release excites element-scale modes).

mod contact;
mod cut;
mod elastic;
mod error;
mod material;
mod measure;
mod mesh;
mod quasi_static;
#[cfg(feature = "quasi-static")]
mod quasi_static_solver;
mod remap;
mod solid;
mod solver;
mod surface;
mod tool;
mod vec2;
mod wall;

pub use error::PlaqueError;
pub use material::{cauchy, largest_stretch, SnhParams, SolidMaterial, MAX_POISSON_RATIO};
pub use measure::{ContactPoint, DebrisPiece, MeshView, SolidDiagnostics, SolidEnergies, StepReport, ToolLoad, WallPressure, WallPressureSample};
#[cfg(feature = "quasi-static")]
pub use quasi_static_solver::{QuasiStaticSolid, QuasiStaticSpec, QuasiStaticStats};
pub use solid::PlaqueSolid;
pub use solver::{EquilibriumCounters, TissueSolver};
pub use tool::{Tool, ToolShape};

/// Largest principal stretch (away from cut tips) the model is reported valid for: beyond it the
/// linear triangles are too distorted for a few-percent answer and plaque tissue would fail in
/// tension (failure stretch 1.18-1.25, Teng et al. 2015); reports warn above it.
pub const STRETCH_LIMIT: f64 = 1.5;

/// Which layer a triangle belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    /// The plaque deposit, n ∈ [0, t(s)].
    Plaque,
    /// The healthy wall layer under it, n ∈ [−H_media, 0].
    Media,
}

/// How the bottom row (n = −H_media) is supported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BottomSupport {
    /// Fixed (the outer wall supports the media).
    #[default]
    Pinned,
    /// Free to slide along the wall, fixed along N (frictionless rollers; verification blocks).
    Rollers,
}

/// How the window's end columns (s = s_a, s_b) are supported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EndSupport {
    /// Fixed (the far field).
    #[default]
    Pinned,
    /// Free (verification blocks).
    Free,
}

/// The wall window to model: wall, plaque profile, materials, fine zone.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerWindow {
    /// Wall polyline, vessel frame, µm, ordered along arc length s (s = 0 at the first point).
    pub wall_um: Vec<[f64; 2]>,
    /// Inward (toward the lumen) unit normal per wall point.
    pub inward_normals: Vec<[f64; 2]>,
    /// Requested window [s_a, s_b], µm of arc length (clipped where the plaque is too thin).
    pub s_range_um: [f64; 2],
    /// Plaque thickness profile, (s, thickness) pairs, µm, s increasing; zero outside.
    pub plaque_profile_um: Vec<[f64; 2]>,
    /// Plaque material.
    pub plaque: SolidMaterial,
    /// Media (healthy wall layer) material.
    pub media: SolidMaterial,
    /// Media thickness H_media, µm (0: no media layer, the bottom support is under the plaque).
    pub media_thickness_um: f64,
    /// s-range the tools can reach, meshed at h, µm.
    pub fine_zone_s_um: [f64; 2],
    /// Depth below the surface meshed at h, µm (e.g. max(10 µm, 5 h)).
    pub fine_depth_um: f64,
    /// Support of the bottom row.
    pub bottom: BottomSupport,
    /// Support of the end columns.
    pub ends: EndSupport,
}

/// Resolution of the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshSpec {
    /// Fine spacing h, µm (the scene's `mesh_um`).
    pub h_um: f64,
    /// Largest ratio of neighbouring spacings, in (1, 1.4].
    pub growth: f64,
    /// Largest column spacing outside the fine zone, µm.
    pub max_spacing_um: f64,
    /// Budget: most quadrilateral cells (two triangles each); [`MeshSpec::estimated_bytes`] says
    /// what they cost.
    pub max_cells: usize,
}

impl MeshSpec {
    /// Memory per cell (one quad, its two triangles and its share of the nodes), bytes (an upper estimate).
    pub const BYTES_PER_CELL: usize = 320;
    /// Default budget: 1 000 000 cells, about 1.8 GB with 45 nodes per column (the default scene's).
    pub const DEFAULT_MAX_CELLS: usize = 1_000_000;

    /// Memory of the quasi-static wall-pressure solve per node of a mesh with `rows` nodes per
    /// column: K₀'s band and factor, 2 unknowns × (2 rows + 4) entries of 8 bytes, bytes.
    pub const fn static_solve_bytes_per_node(rows: usize) -> usize {
        16 * (2 * rows + 4)
    }

    /// Estimated memory of a mesh of `cells` cells with `rows` nodes per column (about one node per
    /// cell), bytes.
    pub const fn estimated_bytes(cells: usize, rows: usize) -> usize {
        cells * (Self::BYTES_PER_CELL + Self::static_solve_bytes_per_node(rows))
    }

    /// Resolution `h_um` with growth 1.3, spacing capped at 40 h (at most 50 µm), the default budget.
    pub fn new(h_um: f64) -> Self {
        Self { h_um, growth: 1.3, max_spacing_um: (40.0 * h_um).min(50.0).max(h_um), max_cells: Self::DEFAULT_MAX_CELLS }
    }
}

/// The time plan ([module docs](self#material-and-dynamics) give the rule).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeSpec {
    /// The caller's (Rapier) step, µs.
    pub dt_us: f64,
    /// Substeps per caller step; `None` chooses them.
    pub substeps: Option<usize>,
    /// Largest Mach number (tool speed / scaled shear wave speed) the mass scaling may reach.
    pub max_mach: f64,
    /// Explicit density factor; `None` chooses it.
    pub mass_scale: Option<f64>,
    /// Expected fastest tool speed, µm/µs (= m/s), for the Mach rule.
    pub tool_speed_um_per_us: f64,
    /// Damping ratio ζ of the window's lowest mode.
    pub damping_ratio: f64,
}

impl TimeSpec {
    /// Step `dt_us`, Mach 0.1 at `tool_speed_um_per_us`, ζ = 0.3.
    pub fn new(dt_us: f64, tool_speed_um_per_us: f64) -> Self {
        Self { dt_us, substeps: None, max_mach: 0.1, mass_scale: None, tool_speed_um_per_us, damping_ratio: 0.3 }
    }
}
