//! Parquet outputs read back through the Arrow/Parquet reader hold every column under its CSV name, with the values of the CSV (within its printed digits) and of the JSON's percentiles, nulls where the CSV is empty; a table that cannot be written leaves no file.

use std::path::{Path, PathBuf};
use std::process::Command;

use arrow_array::{Array, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use microlancet::clearance::{self, SweepSpec};
use microlancet::columns::{write_parquet, Column, ColumnsError, Values};
use microlancet::scene::{Scene, DEFAULT_SCENE_TOML};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::scene_support;
use scene_support::edit_scene;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microlancet-parquet-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// All rows of a Parquet file as one record batch.
fn read(bytes: Vec<u8>) -> RecordBatch {
    let reader = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::from(bytes)).expect("a Parquet file").build().expect("a reader");
    let batches: Vec<RecordBatch> = reader.map(|b| b.expect("a batch")).collect();
    arrow_select_concat(&batches)
}

/// The batches' rows in one batch (the reader yields 1024 rows at a time).
fn arrow_select_concat(batches: &[RecordBatch]) -> RecordBatch {
    assert!(!batches.is_empty(), "at least one batch");
    let schema = batches[0].schema();
    let columns: Vec<arrow_array::ArrayRef> = (0..schema.fields().len())
        .map(|i| {
            let parts: Vec<&dyn Array> = batches.iter().map(|b| b.column(i).as_ref()).collect();
            concat_arrays(&parts)
        })
        .collect();
    RecordBatch::try_new(schema, columns).expect("same schema")
}

/// Concatenates arrays of one of the column types the writer produces.
fn concat_arrays(parts: &[&dyn Array]) -> arrow_array::ArrayRef {
    use std::sync::Arc;
    fn any<'a>(a: &&'a dyn Array) -> &'a dyn std::any::Any {
        a.as_any()
    }
    match parts[0].data_type() {
        arrow_schema::DataType::Float64 => {
            Arc::new(parts.iter().flat_map(|a| any(a).downcast_ref::<Float64Array>().expect("f64").iter().collect::<Vec<_>>()).collect::<Float64Array>())
        }
        arrow_schema::DataType::Int64 => Arc::new(parts.iter().flat_map(|a| any(a).downcast_ref::<Int64Array>().expect("i64").iter().collect::<Vec<_>>()).collect::<Int64Array>()),
        arrow_schema::DataType::Boolean => {
            Arc::new(parts.iter().flat_map(|a| any(a).downcast_ref::<BooleanArray>().expect("bool").iter().collect::<Vec<_>>()).collect::<BooleanArray>())
        }
        arrow_schema::DataType::Utf8 => Arc::new(
            parts.iter().flat_map(|a| any(a).downcast_ref::<StringArray>().expect("utf8").iter().map(|v| v.map(str::to_string)).collect::<Vec<_>>()).collect::<StringArray>(),
        ),
        other => panic!("unexpected type {other}"),
    }
}

fn f64s(batch: &RecordBatch, name: &str) -> Vec<Option<f64>> {
    let a = batch.column_by_name(name).unwrap_or_else(|| panic!("column {name}"));
    let a = a.as_any().downcast_ref::<Float64Array>().unwrap_or_else(|| panic!("{name} is Float64"));
    (0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i))).collect()
}

fn texts(batch: &RecordBatch, name: &str) -> Vec<Option<String>> {
    let a = batch.column_by_name(name).unwrap_or_else(|| panic!("column {name}"));
    let a = a.as_any().downcast_ref::<StringArray>().unwrap_or_else(|| panic!("{name} is Utf8"));
    (0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i).to_string())).collect()
}

fn bools(batch: &RecordBatch, name: &str) -> Vec<bool> {
    let a = batch.column_by_name(name).unwrap_or_else(|| panic!("column {name}"));
    let a = a.as_any().downcast_ref::<BooleanArray>().unwrap_or_else(|| panic!("{name} is Boolean"));
    (0..a.len()).map(|i| a.value(i)).collect()
}

fn i64s(batch: &RecordBatch, name: &str) -> Vec<i64> {
    let a = batch.column_by_name(name).unwrap_or_else(|| panic!("column {name}"));
    let a = a.as_any().downcast_ref::<Int64Array>().unwrap_or_else(|| panic!("{name} is Int64"));
    (0..a.len()).map(|i| a.value(i)).collect()
}

#[test]
fn every_kind_of_column_reads_back_unchanged() {
    let columns = vec![
        Column::opt_f64("x_um", [Some(1.5), None, Some(-2.0e-9), Some(188.499_999_593_662_55)]),
        Column::i64("index", [0, 1, 2, i64::MAX]),
        Column::bool("passed", [true, false, false, true]),
        Column::text("status", [Some("ok".to_string()), None, Some("beyond the cap, \"quoted\"".to_string()), Some("µm ✓".to_string())]),
    ];
    let batch = read(write_parquet(&columns).expect("writes"));
    let names: Vec<String> = batch.schema().fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(names, ["x_um", "index", "passed", "status"]);
    for c in &columns {
        let back = match &c.values {
            Values::F64(_) => Values::F64(f64s(&batch, &c.name)),
            Values::I64(_) => Values::I64(i64s(&batch, &c.name)),
            Values::Bool(_) => Values::Bool(bools(&batch, &c.name)),
            Values::Text(_) => Values::Text(texts(&batch, &c.name)),
        };
        assert_eq!(back, c.values, "{}", c.name);
    }
}

#[test]
fn a_table_that_is_not_one_is_refused() {
    let nan = write_parquet(&[Column::f64("a_um", [1.0, f64::NAN])]);
    assert!(matches!(nan, Err(ColumnsError::NotFinite { row: 1, .. })), "{nan:?}");
    let ragged = write_parquet(&[Column::f64("a_um", [1.0]), Column::bool("b", [true, false])]);
    assert!(matches!(ragged, Err(ColumnsError::Length { rows: 2, expected: 1, .. })), "{ragged:?}");
    let twice = write_parquet(&[Column::f64("a_um", [1.0]), Column::f64("a_um", [2.0])]);
    assert!(matches!(twice, Err(ColumnsError::Duplicate { .. })), "{twice:?}");
}

/// The CSV fields of a line (the sweep's CSV quotes text and has no commas inside quotes but
/// for the status, which replaces `"` by `'`).
fn csv_fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (mut field, mut quoted) = (String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut field)),
            c => field.push(c),
        }
    }
    out.push(field);
    out
}

#[test]
fn the_sweep_table_holds_the_csv_at_full_precision() {
    let scene = Scene::default_scene();
    let mut spec = SweepSpec::around(&scene);
    // A small grid: two diameters, two offsets, three amplitudes (one beyond the cap, a row
    // with a status and empty fields).
    spec.diameters_um = vec![spec.diameters_um[0], spec.diameters_um[3]];
    spec.offsets_x_um = vec![spec.offsets_x_um[1], spec.offsets_x_um[2]];
    spec.amplitudes_um = vec![spec.amplitudes_um[0], spec.amplitudes_um[7], spec.amplitudes_um[7] + 5.0];
    spec.samples = 41;
    let report = clearance::sweep(&scene, &spec).expect("sweep");
    let batch = read(write_parquet(&report.columns()).expect("writes"));
    let csv = report.to_csv();
    let mut lines = csv.lines();
    let header = csv_fields(lines.next().expect("header"));
    let names: Vec<String> = batch.schema().fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(names, header, "the Parquet columns are the CSV's, in its order");
    let rows: Vec<Vec<String>> = lines.map(csv_fields).collect();
    assert_eq!(rows.len(), 12);
    assert_eq!(batch.num_rows(), 12);
    // Numbers: the CSV prints 3 or 4 decimals; the Parquet value rounds to the CSV's text.
    for (col, name) in header.iter().enumerate() {
        let field = |r: usize| rows[r][col].clone();
        match batch.schema().field_with_name(name).expect("field").data_type() {
            arrow_schema::DataType::Float64 => {
                for (r, v) in f64s(&batch, name).into_iter().enumerate() {
                    match v {
                        None => assert_eq!(field(r), "", "{name} row {r}: null where the CSV is empty"),
                        Some(v) => {
                            let printed: f64 = field(r).parse().unwrap_or_else(|_| panic!("{name} row {r}: {:?}", field(r)));
                            let decimals = field(r).split('.').nth(1).map_or(0, str::len) as i32;
                            assert!((v - printed).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12, "{name} row {r}: {v} vs {printed}");
                        }
                    }
                }
            }
            arrow_schema::DataType::Boolean => {
                for (r, v) in bools(&batch, name).into_iter().enumerate() {
                    assert_eq!(v.to_string(), field(r), "{name} row {r}");
                }
            }
            arrow_schema::DataType::Utf8 => {
                for (r, v) in texts(&batch, name).into_iter().enumerate() {
                    assert_eq!(v.unwrap_or_default().replace('"', "'"), field(r), "{name} row {r}");
                }
            }
            other => panic!("{name}: unexpected type {other}"),
        }
    }
    // The row beyond the cap has a status and no margin.
    let status = texts(&batch, "status");
    let margins = f64s(&batch, "min_margin_um");
    assert!(status.iter().zip(&margins).any(|(s, m)| s.as_deref() != Some("ok") && m.is_none()), "{status:?}");
}

/// The p-th percentile by linear interpolation between order statistics, as numpy's default.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    let pos = p * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos.fract());
    if i + 1 < sorted.len() {
        sorted[i] * (1.0 - f) + sorted[i + 1] * f
    } else {
        sorted[i]
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_microlancet"))
}

#[test]
fn monte_carlo_draws_agree_with_the_reported_distribution() {
    let dir = temp_dir("mc");
    let file = dir.join("draws.parquet");
    let out = bin().args(["clearance", "--monte-carlo", "40", "--seed", "7", "--format", "json", "--parquet"]).arg(&file).output().expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "stderr is not a terminal: no progress bar, nothing extra: {:?}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let mc = &json["monte_carlo"];
    let batch = read(std::fs::read(&file).expect("the file"));
    assert_eq!(i64s(&batch, "draw"), (0..40).collect::<Vec<i64>>());
    let assembled = bools(&batch, "assembled");
    assert_eq!(assembled.iter().filter(|&&a| a).count() as u64, mc["assembled"].as_u64().expect("assembled"));
    for (column, key) in
        [("min_margin_um", "min_margin_um"), ("tip_travel_um", "tip_travel_um"), ("hinge_width_um", "hinge_width_um"), ("hinge_k_Nm_per_rad", "hinge_k_Nm_per_rad")]
    {
        let mut v: Vec<f64> = f64s(&batch, column).into_iter().flatten().collect();
        assert_eq!(v.len(), assembled.iter().filter(|&&a| a).count(), "{column}: a value for each assembled device, null otherwise");
        v.sort_by(f64::total_cmp);
        for (p, name) in [(0.05, "p5"), (0.5, "p50"), (0.95, "p95")] {
            let reported = mc[key][name].as_f64().unwrap_or_else(|| panic!("{key}.{name}"));
            let mine = percentile(&v, p);
            assert!((mine - reported).abs() <= 1e-12 * reported.abs().max(1.0), "{column} {name}: {mine} from the draws vs {reported} reported");
        }
    }
    let required = mc["required_margin_um"].as_f64().expect("required margin");
    let meets = bools(&batch, "meets_margin");
    for (m, ok) in f64s(&batch, "min_margin_um").iter().zip(&meets) {
        assert_eq!(*ok, m.is_some_and(|m| m >= required));
    }
}

fn run_fails(args: &[&str], path: &Path) -> String {
    let out = bin().args(args).arg(path).output().expect("runs");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    err
}

#[test]
fn parquet_without_a_table_or_to_a_bad_place_writes_nothing() {
    let dir = temp_dir("bad");
    let err = run_fails(&["clearance", "--parquet"], &dir.join("x.parquet"));
    assert!(err.contains("--sweep") && err.contains("--monte-carlo"), "{err}");
    // A directory in the way of the file: the run fails before anything is renamed into place.
    let blocked = dir.join("dir.parquet");
    std::fs::create_dir_all(blocked.join("inside")).expect("dir");
    let out = bin().args(["clearance", "--monte-carlo", "5", "--parquet"]).arg(&blocked).output().expect("runs");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(blocked.join("inside").is_dir(), "the directory is left alone");
    let leftovers: Vec<_> = std::fs::read_dir(&dir).expect("dir").map(|e| e.expect("entry").file_name()).collect();
    assert_eq!(leftovers.len(), 1, "no temporary file left: {leftovers:?}");
}

#[test]
fn the_simulation_time_series_reads_back_as_its_csv() {
    // A short stroke of the default scene, through the CLI, with both --csv and --parquet: every
    // Parquet column is the CSV's column of the same name, value for value (the CSV prints f64
    // with Rust's shortest round-trip form, so the text parses back to the same bits).
    let dir = temp_dir("simulate");
    let scene = edit_scene(DEFAULT_SCENE_TOML, &[("strokes =", "strokes = 1".into())]);
    let path = dir.join("short.toml");
    std::fs::write(&path, scene).expect("write scene");
    let (csv, parquet) = (dir.join("steps.csv"), dir.join("steps.parquet"));
    // The columns do not depend on the resolution: 2 µm costs a fifth of the default's 1 µm.
    let out = bin().arg("simulate").arg(&path).args(["--mesh-um", "2", "--no-record", "--csv"]).arg(&csv).arg("--parquet").arg(&parquet).output().expect("runs");
    assert!(out.status.code() == Some(0) || out.status.code() == Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let batch = read(std::fs::read(&parquet).expect("parquet written"));
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let mut lines = text.lines();
    let header = csv_fields(lines.next().expect("header"));
    let rows: Vec<Vec<String>> = lines.map(csv_fields).collect();
    assert_eq!(batch.num_rows(), rows.len());
    assert!(rows.len() >= 2000);
    for (col, name) in header.iter().enumerate() {
        let field = |r: usize| rows[r][col].clone();
        match batch.schema().field_with_name(name).expect("every CSV column is in the Parquet").data_type() {
            arrow_schema::DataType::Float64 => {
                for (r, v) in f64s(&batch, name).into_iter().enumerate() {
                    match v {
                        None => assert_eq!(field(r), "", "{name} row {r}"),
                        Some(v) => assert_eq!(v, field(r).parse::<f64>().expect("number"), "{name} row {r}"),
                    }
                }
            }
            arrow_schema::DataType::Int64 => {
                for (r, v) in i64s(&batch, name).into_iter().enumerate() {
                    assert_eq!(v.to_string(), field(r), "{name} row {r}");
                }
            }
            arrow_schema::DataType::Boolean => {
                for (r, v) in bools(&batch, name).into_iter().enumerate() {
                    assert_eq!(if v { "1" } else { "0" }, field(r), "{name} row {r}");
                }
            }
            other => panic!("{name}: unexpected type {other}"),
        }
    }
}
