//! Every command's JSON follows one convention: a key carries its unit spelt as in the files
//! (`_mN`, `_nJ`, `_MPa`, `_kPa`, `_Hz`, …, never the lower-case `_mn`), and no value is `null`
//! or non-finite (an undefined value is an absent key).

use std::process::Command;

use serde_json::Value;

fn json_of(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_microlancet")).args(args).output().expect("runs");
    assert!(out.status.code().is_some_and(|c| c <= 1), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

/// Every key and the path to every null, recursively.
fn walk(v: &Value, path: &str, keys: &mut Vec<String>, nulls: &mut Vec<String>) {
    match v {
        Value::Null => nulls.push(path.to_string()),
        Value::Object(m) => m.iter().for_each(|(k, v)| {
            keys.push(k.clone());
            walk(v, &format!("{path}.{k}"), keys, nulls);
        }),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, v)| walk(v, &format!("{path}[{i}]"), keys, nulls)),
        _ => {}
    }
}

const LOWER_CASE_UNITS: [&str; 9] = ["_mn", "_nj", "_mpa", "_kpa", "_gpa", "_hz", "_n_per_m", "_nm_per_rad", "_j_per_m2"];

#[test]
fn every_command_spells_units_one_way_and_writes_no_null() {
    let runs: [&[&str]; 4] = [
        &["analyze", "--format", "json", "--steps", "5"],
        &["analyze", "--model", "cm", "--format", "json", "--steps", "3"],
        &["clearance", "--format", "json"],
        &["clearance", "--monte-carlo", "8", "--seed", "3", "--format", "json"],
    ];
    for args in runs {
        let (mut keys, mut nulls) = (Vec::new(), Vec::new());
        walk(&json_of(args), "", &mut keys, &mut nulls);
        let lower: Vec<&String> = keys.iter().filter(|k| LOWER_CASE_UNITS.iter().any(|u| k.ends_with(u))).collect();
        assert!(lower.is_empty(), "{args:?}: keys with a lower-case unit {lower:?}");
        assert!(nulls.is_empty(), "{args:?}: nulls at {nulls:?}");
        // The convention is applied, not avoided: forces and energies are there, spelt so.
        assert!(keys.iter().any(|k| k.ends_with("_mN") || k.ends_with("_um")), "{args:?}: no unit keys at all");
    }
}
