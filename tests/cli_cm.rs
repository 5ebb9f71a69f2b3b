//! `microlancet analyze --model cm` prints a table, JSON with the documented CM keys beside the PRBM's (its k_FEA the seed's procedure, not eq. (1)), and CSV with units; `verify --model cm` passes and its force-driven Δu is the static equilibrium's; `--k` and recording flags are refused with `--model cm` (exit 2, one line).

use std::process::Command;

use crate::cm_support;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_microlancet"))
}

#[test]
fn analyze_cm_json_carries_the_cm_keys_beside_the_prbm_keys() {
    let out = bin().args(["analyze", "--model", "cm", "--format", "json", "--steps", "5"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"], "cm");
    for key in ["topology", "design", "neutral", "isa", "energy_check", "flexures"] {
        assert!(!v[key].is_null(), "{key}");
    }
    // k_FEA is the seed's 2U/ΣΔθ² on the strain energy (here by input work, cm_support), 17 %
    // above eq. (1)'s 5.65e-7 that a report without the drift's energy would print; the two
    // routes agree to the quadrature's 1e-7 (16 Simpson intervals).
    let (_, model) = cm_support::paper_model();
    let derived = cm_support::mean_k_nm_per_rad(&cm_support::k_fea_by_work(&model));
    let k = v["k_fea_Nm_per_rad"].as_f64().unwrap();
    assert!((k / derived - 1.0).abs() < 1e-5 && (k / 5.65e-7 - 1.0).abs() > 0.15, "report {k:e}, derived {derived:e}");
    assert_eq!(v["first_modes_Hz"].as_array().unwrap().len(), 3);
    assert_eq!(v["prbm_first_modes_Hz"].as_array().unwrap().len(), 1);
    let path = v["path"].as_array().unwrap();
    assert_eq!(path.len(), 5);
    for row in path {
        for key in ["du_um", "tip_um", "rho", "input_force_mN", "U_E_nJ", "U_O_nJ", "U_R_nJ"] {
            assert!(row[key].as_f64().is_some() || row[key].is_array(), "path[].{key}");
        }
        assert_eq!(row["axis_drift_um"].as_array().unwrap().len(), 6);
        assert_eq!(row["stress_MPa"].as_array().unwrap().len(), 6);
        assert!(row["prbm"]["input_force_mN"].as_f64().is_some() && row["prbm"]["rho_k"].as_f64().is_some());
    }
    // The CM's input work on its static path is its strain energy.
    let e = &v["energy_check_cm"];
    assert!((e["input_work_nJ"].as_f64().unwrap() / e["strain_energy_nJ"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    // The PRBM report says which model it is, too.
    let prbm: serde_json::Value = serde_json::from_slice(&bin().args(["analyze", "--format", "json", "--steps", "2"]).output().unwrap().stdout).unwrap();
    assert_eq!(prbm["model"], "prbm");
}

#[test]
fn analyze_cm_table_and_csv_carry_units() {
    let text = String::from_utf8(bin().args(["analyze", "--model", "cm"]).output().unwrap().stdout).unwrap();
    assert!(text.contains("Δu [µm]") && text.contains("σmax [MPa]") && text.contains("k_FEA") && text.contains("Hz"));
    let csv = String::from_utf8(bin().args(["analyze", "--model", "cm", "--format", "csv", "--steps", "3"]).output().unwrap().stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("du_um,") && lines[0].contains("drift_B_x_um") && lines[0].contains("stress_M0_MPa"));
}

#[test]
fn verify_cm_passes() {
    let out = bin().args(["verify", "--model", "cm", "--format", "json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stdout));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["passed"], true);
    assert!(v["max_tip_error_um"].as_f64().unwrap() < 0.01 && v["max_loop_residual_um"].as_f64().unwrap() < 0.01);
    // The README's figures (tip 3.1e-4 µm, every body 2.2e-4 µm, force 0.38 %, closures 6.4e-5 µm),
    // each against the static solve at the measured Δu, held just outside what they measure.
    let num = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    assert!(num("max_tip_error_um") < 3.5e-4, "tip {}", num("max_tip_error_um"));
    assert!(num("max_pose_error_um") < 2.5e-4, "bodies {}", num("max_pose_error_um"));
    assert!(num("max_force_error_rel") < 4.2e-3, "force {}", num("max_force_error_rel"));
    assert!(num("max_loop_residual_um") < 7e-5, "closures {}", num("max_loop_residual_um"));
    // The force-driven run at 1.2 mN settles where the static equilibrium is, found here by
    // bisection on the held slider's multiplier (README: −3.67887 µm in both). Measured Rapier vs
    // bisection 1.1e-6 µm, verify's static solve 1.6e-6 µm (its Newton tolerance); the PRBM's
    // −3.115 µm is 0.56 µm away, verify's own tolerance 0.01 µm.
    let (_, model) = cm_support::paper_model();
    let du = cm_support::du_at_force_um(&model, 1.2);
    let f = &v["force_driven"];
    let (sim, stat) = (f["du_sim_um"].as_f64().unwrap(), f["du_static_um"].as_f64().unwrap());
    println!("Δu(1.2 mN): bisection {du:.6} µm, verify's static {stat:.6} µm, Rapier {sim:.6} µm");
    assert!((stat - du).abs() < 1e-5 && (sim - du).abs() < 1e-5 && (du + 3.67887).abs() < 5e-6, "bisection {du}, static {stat}, Rapier {sim}");
}

#[test]
fn prbm_only_flags_are_refused_with_cm() {
    for args in [vec!["analyze", "--model", "cm", "--k", "6e-7"], vec!["verify", "--model", "cm", "--k", "6e-7"], vec!["analyze", "--model", "cm", "--record", "x.rrd"]] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1);
        assert!(err.contains("--model cm") && err.contains("hint:"), "{err}");
    }
    assert!(!std::path::Path::new("x.rrd").exists());
}
