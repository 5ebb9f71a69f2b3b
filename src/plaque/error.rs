//! Errors of building and stepping the deformable plaque.

/// Everything that can be wrong with the inputs of [`crate::plaque::PlaqueSolid`].
///
/// Each message is one line naming the field (with its unit), the value, the admissible range and
/// how to fix it; the caller prefixes the file and line it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaqueError {
    /// A field outside its admissible range.
    #[error("`{field}` = {value} is outside {range}; hint: {hint}")]
    OutOfRange {
        /// Dotted field name with its unit suffix, e.g. `plaque.poisson_ratio`.
        field: String,
        /// The offending value.
        value: f64,
        /// The admissible range, e.g. `[0, 0.5)`.
        range: &'static str,
        /// How to fix it.
        hint: &'static str,
    },
    /// A structurally invalid input (too few points, mismatched lengths, non-finite numbers).
    #[error("`{field}`: {problem}; hint: {hint}")]
    Invalid {
        /// Field name.
        field: String,
        /// What is wrong.
        problem: String,
        /// How to fix it.
        hint: &'static str,
    },
    /// The window holds no plaque thick enough to mesh.
    #[error(
        "the window s = [{s_a_um:.3}, {s_b_um:.3}] µm has no plaque thicker than the meshable minimum {t_min_um:.3} µm around the fine zone; \
         hint: move `s_range_um`/`fine_zone_s_um` onto the deposit or refine `mesh.h_um`"
    )]
    NoMaterial {
        /// Start of the requested window, µm.
        s_a_um: f64,
        /// End of the requested window, µm.
        s_b_um: f64,
        /// Thinnest plaque the mesh can hold, µm.
        t_min_um: f64,
    },
    /// The mesh would exceed the cell or memory budget.
    #[error(
        "the plaque mesh would need {cells} cells ({memory_mb:.0} MB), above the budget of {budget_cells} cells ({budget_mb:.0} MB); \
         hint: coarsen `mesh.h_um` (now {h_um} µm), shrink the fine zone or raise `mesh.max_cells`"
    )]
    MeshTooLarge {
        /// Quadrilateral cells (two triangles each) the mesh would have.
        cells: usize,
        /// Estimated memory, MB.
        memory_mb: f64,
        /// Allowed cells.
        budget_cells: usize,
        /// Memory the allowed cells would take, MB.
        budget_mb: f64,
        /// Requested resolution, µm.
        h_um: f64,
    },
    /// A non-finite number appeared in the state (the explicit step diverged).
    #[error("non-finite {what} at t = {time_us:.3} µs: the explicit step diverged (largest stretch {max_stretch:.2}, tool Mach {mach:.3}); hint: {hint}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Simulated time, µs.
        time_us: f64,
        /// Largest principal stretch of any cell at the last measured substep.
        max_stretch: f64,
        /// Fastest tool speed of the last step over the reach's slowest scaled shear wave speed.
        mach: f64,
        /// What to change (the likeliest cure, from the stretch and the Mach).
        hint: &'static str,
    },
    /// The quasi-static solver found no equilibrium (a factorisation or a Newton solve failed);
    /// the state is left as it was before the step.
    #[error("no equilibrium at t = {time_us:.3} µs ({event}) in the {material}: {problem}; hint: {hint}")]
    NoEquilibrium {
        /// What was being solved, e.g. `load step 3 of 8`.
        event: String,
        /// Simulated time at the end of the failed step, µs.
        time_us: f64,
        /// The material where it showed (`plaque` or `media`).
        material: &'static str,
        /// What failed.
        problem: String,
        /// What to change.
        hint: &'static str,
    },
}

/// The likeliest cause of a divergence, for the library's own fields (the cutting loop names the
/// scene's): a stretch beyond the validity limit means the material under an edge is distorted
/// beyond what the substep margin covers (a coarser `mesh.h_um` spreads the load over larger cells;
/// a stiffer material stretches less); a Mach above 0.2 means a tool outran the mass-scaled wave
/// speed (lower `time.max_mach`); otherwise more substeps.
pub(crate) fn divergence_hint(max_stretch: f64, mach: f64) -> &'static str {
    if max_stretch > super::STRETCH_LIMIT {
        "a cell was stretched beyond the model's validity: coarsen `mesh.h_um` or check the material's E against its G_c"
    } else if mach > 0.2 {
        "a tool outran the mass-scaled wave speed: lower `time.max_mach` or the tool speed"
    } else {
        "give more `time.substeps` or coarsen `mesh.h_um`"
    }
}

/// `Err(OutOfRange)` unless `lo <= value <= hi` (with `open_hi`, `value < hi`) and finite.
pub(crate) fn check_range(field: &str, value: f64, lo: f64, hi: f64, open_hi: bool, range: &'static str, hint: &'static str) -> Result<(), PlaqueError> {
    let ok = value.is_finite() && value >= lo && if open_hi { value < hi } else { value <= hi };
    if ok {
        Ok(())
    } else {
        Err(PlaqueError::OutOfRange { field: field.to_string(), value, range, hint })
    }
}

/// `Err(OutOfRange)` unless `value > 0` and finite.
pub(crate) fn check_positive(field: &str, value: f64, hint: &'static str) -> Result<(), PlaqueError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PlaqueError::OutOfRange { field: field.to_string(), value, range: "(0, ∞)", hint })
    }
}
