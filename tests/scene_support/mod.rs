//! Scenes edited for a test: the bundled files with some lines replaced.
#![allow(dead_code)] // each test file uses the helpers it needs

/// The scenes' step, s: fewer steps per stroke mean a shorter stroke, not a coarser step (which
/// the lancet refuses outside its verified range).
pub const SCENE_DT_S: f64 = 2.5e-6;

/// `text` with each line that starts with a replacement's key (`"strokes ="`, after indentation)
/// replaced by its new line(s), and without the output keys (`recording`, `summary`, `csv`), so that
/// a test writes nothing it did not ask for.
///
/// # Panics
/// When a key matches no line: the scene changed, and the test would silently run the original.
pub fn edit_scene(text: &str, replacements: &[(&str, String)]) -> String {
    let mut used = vec![false; replacements.len()];
    let mut out = String::new();
    for line in text.lines() {
        let l = line.trim_start();
        if let Some(i) = replacements.iter().position(|(key, _)| l.starts_with(key)) {
            used[i] = true;
            out.push_str(&replacements[i].1);
        } else if !(l.starts_with("recording =") || l.starts_with("summary =") || l.starts_with("csv =")) {
            out.push_str(line);
        } else {
            continue;
        }
        out.push('\n');
    }
    for ((key, _), used) in replacements.iter().zip(used) {
        assert!(used, "no line starts with `{key}` in the scene");
    }
    out
}

/// The replacements that shorten a scene to `strokes` strokes of `steps` steps of [`SCENE_DT_S`]
/// (2000 steps keep the scenes' 200 Hz).
pub fn shortened(strokes: u32, steps: u32) -> Vec<(&'static str, String)> {
    vec![
        ("strokes =", format!("strokes = {strokes}")),
        ("steps_per_stroke =", format!("steps_per_stroke = {steps}")),
        ("frequency_Hz =", format!("frequency_Hz = {}", 1.0 / (f64::from(steps) * SCENE_DT_S))),
    ]
}

/// The replacement that meshes the plaque at 2 µm instead of the default scene's 1 µm: for tests of
/// the plumbing (recordings, the CLI's keys, determinism), whose checks hold at any resolution, at
/// a fifth of the cost. (A shorter stroke alone saves little: the faster tool needs proportionally
/// more plaque substeps.)
pub fn coarse_mesh() -> (&'static str, String) {
    ("mesh_um =", "mesh_um = 2.0".to_string())
}

/// What the tissue ledger leaves, nJ, recomputed from its terms: the tools' work on the tissue as
/// it receives it minus the elastic and kinetic energy, fracture, friction, the solver's damping,
/// the contact projection, the quasi-static release and the chips' unspent energy.
pub fn tissue_unbooked_nj(a: &microlancet::cutting::EnergyAudit) -> f64 {
    a.tool_work_on_tissue_nj
        - (a.tissue_elastic_change_nj
            + a.tissue_kinetic_change_nj
            + a.fracture_nj
            + a.friction_nj
            + a.tissue_damping_nj
            + a.contact_projection_nj
            + a.tissue_release_nj
            + a.removed_elastic_nj)
}
