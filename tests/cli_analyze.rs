//! `microlancet analyze` prints tables, JSON with the documented keys and CSV, and rejects bad
//! design files with a one-line message naming file, line and key, exit status 2.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_microlancet"))
}

fn write_design(name: &str, edit: impl Fn(String) -> String) -> std::path::PathBuf {
    let text = edit(std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/paper-design.toml")).unwrap());
    let dir = std::env::temp_dir().join(format!("microlancet-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn json_has_the_documented_keys() {
    let out = bin().args(["analyze", "--format", "json", "--du-min", "-20", "--steps", "5", "--isa", "1.2:-3.71"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["p_um"].as_f64().unwrap() > 0.0);
    for key in ["tip_um", "p31_um", "p41_um", "rho_k"] {
        assert!(!v["neutral"][key].is_null(), "neutral.{key}");
    }
    let path = v["path"].as_array().unwrap();
    assert_eq!(path.len(), 5);
    for key in ["du_um", "tip_um", "tip_disp_um", "rho_k", "input_force_mN"] {
        assert!(!path[0][key].is_null(), "path[].{key}");
    }
    assert_eq!(path[4]["du_um"].as_f64().unwrap(), -20.0);
    let isa = v["isa"].as_array().unwrap();
    assert_eq!(isa.len(), 2);
    let hinges: Vec<u64> = isa.iter().map(|r| r["hinges"].as_u64().unwrap()).collect();
    assert_eq!(hinges, vec![5, 6]);
    for key in ["force_mN", "du_um", "k_Nm_per_rad"] {
        assert!(isa[0][key].as_f64().is_some(), "isa[].{key}");
    }
    // Energy balance, printed: ∫F du = U_R.
    let e = &v["energy_check"];
    assert!((e["input_work_nJ"].as_f64().unwrap() - e["elastic_energy_nJ"].as_f64().unwrap()).abs() < 1e-6);
}

#[test]
fn table_and_csv_carry_units() {
    let out = bin().args(["analyze"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Δu [µm]") && text.contains("F_m6 [mN]") && text.contains("N·m/rad"));
    let out = bin().args(["analyze", "--format", "csv", "--steps", "3"]).output().unwrap();
    let csv = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("du_um,tip_x_um,tip_y_um"));
}

fn assert_rejected(path: &std::path::Path, key: &str) {
    let out = bin().args(["analyze", "--design"]).arg(path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty(), "nothing is printed on error");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one-line message: {err}");
    assert!(err.contains(&path.display().to_string()), "names the file: {err}");
    assert!(err.contains(key), "names the key {key}: {err}");
}

#[test]
fn bad_design_files_give_one_line_errors() {
    assert_rejected(&write_design("neg.toml", |t| t.replace("a_um = 256.5", "a_um = -256.5")), "geometry.a_um");
    assert_rejected(&write_design("tri.toml", |t| t.replace("e_um = 247.3", "e_um = 600.0")), "geometry.e_um");
    assert_rejected(&write_design("unknown.toml", |t| t.replace("a_um = 256.5", "a_um = 256.5\nlength_a = 3.0")), "length_a");
    assert_rejected(&write_design("noassemble.toml", |t| t.replace("u0_um = 192.5", "u0_um = 900.0")), "geometry.u0_um");
    assert_rejected(&write_design("nok.toml", |t| t.replace("k_Nm_per_rad = 5.65e-7", "")), "hinges.k_Nm_per_rad");
    // The "-" root of eq. (18) puts the wall-parallel tip behind F (p < 0).
    assert_rejected(&write_design("mode.toml", |t| t.replace("assembly_loop_i = \"+\"", "assembly_loop_i = \"-\"")), "geometry.assembly_loop_ii");
    // The line number of the offending key is given.
    let p = write_design("line.toml", |t| t.replace("d_um = 122.2", "d_um = 0.0"));
    let out = bin().args(["analyze", "--design"]).arg(&p).output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    let line = std::fs::read_to_string(&p).unwrap().lines().position(|l| l.starts_with("d_um")).unwrap() + 1;
    assert!(err.contains(&format!(":{line}:")), "{err}");
}

#[test]
fn bad_options_are_rejected() {
    for args in [vec!["analyze", "--isa", "1.2"], vec!["analyze", "--k", "-1"], vec!["analyze", "--du-min", "-2000"], vec!["analyze", "--isa", "1.2:0"]] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
    }
}
