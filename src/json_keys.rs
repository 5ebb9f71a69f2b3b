//! The one JSON convention of every command: a key carries its unit spelt as in the files and
//! the CLI (`_mN`, `_nJ`, `_MPa`, `_kPa`, `_GPa`, `_Hz`, `_N_per_m`, `_Nm_per_rad`, `_J_per_m2`,
//! `_mmHg`),
//! and an undefined value is an absent key, never `null`.
//!
//! Rust field names are snake case (`force_mn`); this is the single place that spells them for
//! JSON, so no report can drift from the convention.

use serde::Serialize;
use serde_json::{Map, Value};

/// Lower-case unit suffixes as Rust spells them, and as the files do.
const UNIT_SUFFIXES: [(&str, &str); 11] = [
    ("_nm_per_rad", "_Nm_per_rad"),
    ("_mmhg", "_mmHg"),
    ("_j_per_m2", "_J_per_m2"),
    ("_n_per_m", "_N_per_m"),
    ("_mn", "_mN"),
    ("_nj", "_nJ"),
    ("_mpa", "_MPa"),
    ("_kpa", "_kPa"),
    ("_gpa", "_GPa"),
    ("_hz", "_Hz"),
    ("_mb", "_MB"),
];

/// `value` as pretty JSON text under the convention, with a final newline.
pub fn to_text<T: Serialize>(value: &T) -> Result<String, serde_json::Error> {
    let v = conventional(serde_json::to_value(value)?);
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

/// `microlancet simulate`'s JSON: the run's summary with `pulsation` beside it (the wall through
/// the cardiac cycle and each stroke's phase, [`crate::scene::RunPulsation`]), under the
/// convention. The CLI and the Python bindings both call it.
///
/// # Errors
/// A summary that does not serialise (a defect).
pub fn simulate_json(summary: &crate::cutting::SimulationSummary, scene: &crate::scene::Scene) -> Result<String, serde_json::Error> {
    let mut v = serde_json::to_value(summary)?;
    v["pulsation"] = serde_json::to_value(crate::scene::RunPulsation::of(scene.pulsation.as_ref(), scene.stroke.strokes, scene.stroke.frequency_hz))?;
    to_text(&v)
}

/// Renames every object key to its unit spelling and drops `null` entries, recursively.
pub fn conventional(value: Value) -> Value {
    match value {
        Value::Object(map) => Value::Object(map.into_iter().filter(|(_, v)| !v.is_null()).map(|(k, v)| (unit_spelling(&k), conventional(v))).collect::<Map<_, _>>()),
        Value::Array(items) => Value::Array(items.into_iter().map(conventional).collect()),
        other => other,
    }
}

/// `force_mn` → `force_mN`; a key already spelt so, or without a unit suffix, is unchanged.
fn unit_spelling(key: &str) -> String {
    UNIT_SUFFIXES.iter().find_map(|(rust, file)| key.strip_suffix(rust).map(|stem| format!("{stem}{file}"))).unwrap_or_else(|| key.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_take_the_file_spelling_and_nulls_go() {
        let v = serde_json::json!({"force_mn": 1.0, "peak_tip_force_mN": 2.0, "rho_k": 0.3, "gap": null,
            "rows": [{"input_work_nj": 1.0, "hinge_k_nm_per_rad": 2.0, "x": null}], "stress_mpa": 3.0, "k_n_per_m": 4.0});
        let want = serde_json::json!({"force_mN": 1.0, "peak_tip_force_mN": 2.0, "rho_k": 0.3,
            "rows": [{"input_work_nJ": 1.0, "hinge_k_Nm_per_rad": 2.0}], "stress_MPa": 3.0, "k_N_per_m": 4.0});
        assert_eq!(conventional(v), want);
    }

    #[test]
    fn a_word_ending_like_a_unit_is_renamed_only_as_a_suffix() {
        // "_mn" inside a key (column_mnemonic) is not a suffix.
        assert_eq!(unit_spelling("column_mnemonic"), "column_mnemonic");
        assert_eq!(unit_spelling("f14x_mn"), "f14x_mN");
    }
}
