//! A study's table: one [`Row`] per case, as named [`Column`]s for Parquet and as CSV, and read
//! back from Parquet (to resume and to merge). The columns, in order: `case`, `cases_total`,
//! `study_hash` (16 hex digits), `case_seed` (16 hex digits), one per crossed parameter (named
//! as in `[parameters]`, with its unit), `ok`, `error`, then one per collected output (named
//! with its unit; empty where the case failed before it).

use std::fmt::Write as _;
use std::path::Path;

use super::cases::ParamValue;
use super::file::{Output, Parameter, Study};
use super::seed::hex;
use super::StudyError;
use crate::columns::{Column, Values};

/// One case's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Case index.
    pub case: u64,
    /// The case's seed.
    pub seed: u64,
    /// Crossed parameters and the case's values.
    pub values: Vec<(Parameter, ParamValue)>,
    /// Why the case failed (bad input, a stage that could not be evaluated), one line.
    pub error: Option<String>,
    /// Collected outputs in [`Output::ALL`] order; `None` where not evaluated.
    pub outputs: Vec<(Output, Option<f64>)>,
}

/// A table of rows as columns (what Parquet files hold), with the case column found.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The columns, `case` first.
    pub columns: Vec<Column>,
}

impl Table {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// Whether it has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&Values> {
        self.columns.iter().find(|c| c.name == name).map(|c| &c.values)
    }

    /// The case indices, in row order.
    pub fn cases(&self) -> Vec<u64> {
        match self.column("case") {
            Some(Values::I64(v)) => v.iter().map(|&i| i as u64).collect(),
            _ => Vec::new(),
        }
    }

    /// The study hash every row carries (`None` when empty or mixed).
    pub fn study_hash(&self) -> Option<String> {
        let Some(Values::Text(v)) = self.column("study_hash") else { return None };
        let first = v.first().cloned().flatten()?;
        v.iter().all(|h| h.as_deref() == Some(first.as_str())).then_some(first)
    }

    /// Total cases of the study, as the rows say.
    pub fn cases_total(&self) -> Option<u64> {
        match self.column("cases_total") {
            Some(Values::I64(v)) => v.first().map(|&n| n as u64),
            _ => None,
        }
    }

    /// The rows at `rows`, in that order.
    pub fn take(&self, rows: &[usize]) -> Table {
        let pick = |values: &Values| match values {
            Values::F64(v) => Values::F64(rows.iter().map(|&r| v[r]).collect()),
            Values::I64(v) => Values::I64(rows.iter().map(|&r| v[r]).collect()),
            Values::Bool(v) => Values::Bool(rows.iter().map(|&r| v[r]).collect()),
            Values::Text(v) => Values::Text(rows.iter().map(|&r| v[r].clone()).collect()),
        };
        Table { columns: self.columns.iter().map(|c| Column { name: c.name.clone(), values: pick(&c.values) }).collect() }
    }

    /// The rows of `self` then of `other`, which must have the same columns.
    ///
    /// # Errors
    /// [`StudyError::Mismatch`] when the column names or types differ.
    pub fn concat(&self, other: &Table) -> Result<Table, StudyError> {
        if self.columns.is_empty() {
            return Ok(other.clone());
        }
        let names = |t: &Table| t.columns.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
        if names(self) != names(other) {
            return Err(StudyError::Mismatch(format!("the tables have different columns: [{}] and [{}]", names(self).join(", "), names(other).join(", "))));
        }
        let mut columns = Vec::with_capacity(self.columns.len());
        for (a, b) in self.columns.iter().zip(&other.columns) {
            let values = match (&a.values, &b.values) {
                (Values::F64(x), Values::F64(y)) => Values::F64(x.iter().chain(y).copied().collect()),
                (Values::I64(x), Values::I64(y)) => Values::I64(x.iter().chain(y).copied().collect()),
                (Values::Bool(x), Values::Bool(y)) => Values::Bool(x.iter().chain(y).copied().collect()),
                (Values::Text(x), Values::Text(y)) => Values::Text(x.iter().chain(y).cloned().collect()),
                _ => return Err(StudyError::Mismatch(format!("column `{}` has different types in the two tables", a.name))),
            };
            columns.push(Column { name: a.name.clone(), values });
        }
        Ok(Table { columns })
    }

    /// The rows sorted by case index.
    pub fn sorted_by_case(&self) -> Table {
        let cases = self.cases();
        let mut order: Vec<usize> = (0..cases.len()).collect();
        order.sort_by_key(|&r| cases[r]);
        self.take(&order)
    }
}

/// The rows of one study as a table (rows in the given order).
pub fn rows_to_columns(study: &Study, rows: &[Row]) -> Table {
    let mut columns = vec![
        Column::i64("case", rows.iter().map(|r| r.case as i64)),
        Column::i64("cases_total", rows.iter().map(|_| study.case_count() as i64)),
        Column::text("study_hash", rows.iter().map(|_| Some(hex(study.hash)))),
        Column::text("case_seed", rows.iter().map(|r| Some(hex(r.seed)))),
    ];
    for (i, (p, _)) in study.parameters.iter().enumerate() {
        let cell = |r: &Row| r.values.get(i).map(|(_, v)| v.clone());
        columns.push(if p.is_text() {
            Column::text(p.name(), rows.iter().map(|r| cell(r).and_then(|v| if let ParamValue::Text(s) = v { Some(s) } else { None })))
        } else {
            Column::opt_f64(p.name(), rows.iter().map(|r| cell(r).and_then(|v| v.number())))
        });
    }
    columns.push(Column::bool("ok", rows.iter().map(|r| r.error.is_none())));
    columns.push(Column::text("error", rows.iter().map(|r| r.error.clone())));
    for (i, o) in study.outputs.iter().enumerate() {
        columns.push(Column::opt_f64(o.name(), rows.iter().map(|r| r.outputs.get(i).and_then(|(_, v)| *v))));
    }
    Table { columns }
}

/// A table as CSV: a header of the column names, floats in Rust's shortest round-trip form
/// (empty for a null), text quoted when it holds a comma, quote or newline.
pub fn rows_to_csv(table: &Table) -> String {
    let mut out = table.columns.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(",");
    out.push('\n');
    for r in 0..table.len() {
        let cells: Vec<String> = table.columns.iter().map(|c| cell_text(&c.values, r)).collect();
        let _ = writeln!(out, "{}", cells.join(","));
    }
    out
}

fn cell_text(values: &Values, r: usize) -> String {
    match values {
        Values::F64(v) => v[r].map(|x| format!("{x}")).unwrap_or_default(),
        Values::I64(v) => v[r].to_string(),
        Values::Bool(v) => v[r].to_string(),
        Values::Text(v) => match &v[r] {
            Some(s) if s.contains([',', '"', '\n']) => format!("\"{}\"", s.replace('"', "\"\"")),
            Some(s) => s.clone(),
            None => String::new(),
        },
    }
}

/// Reads a study table written by [`crate::columns::write_parquet`] (any number of record
/// batches; Float64, Int64, Boolean and Utf8 columns).
///
/// # Errors
/// [`StudyError::Read`] when the file cannot be opened or decoded, or holds another column type.
pub fn read_parquet_table(path: &Path) -> Result<Table, StudyError> {
    use arrow_array::{Array, BooleanArray, Float64Array, Int64Array, RecordBatchReader as _, StringArray};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let fail = |why: String| StudyError::Read { path: path.to_path_buf(), why };
    let file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file).and_then(|b| b.build()).map_err(|e| fail(e.to_string()))?;
    let schema = reader.schema();
    let mut table = Table { columns: schema.fields().iter().map(|f| Column { name: f.name().clone(), values: empty_like(f.data_type()) }).collect() };
    for batch in reader {
        let batch = batch.map_err(|e| fail(e.to_string()))?;
        for (col, array) in table.columns.iter_mut().zip(batch.columns()) {
            let any = array.as_any();
            let ok = match &mut col.values {
                Values::F64(v) => any.downcast_ref::<Float64Array>().map(|a| v.extend((0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i))))),
                Values::I64(v) => any.downcast_ref::<Int64Array>().map(|a| v.extend(a.values().iter().copied())),
                Values::Bool(v) => any.downcast_ref::<BooleanArray>().map(|a| v.extend((0..a.len()).map(|i| a.value(i)))),
                Values::Text(v) => any.downcast_ref::<StringArray>().map(|a| v.extend((0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i).to_string())))),
            };
            ok.ok_or_else(|| fail(format!("column `{}` has the Arrow type {}, not one a study writes", col.name, array.data_type())))?;
        }
    }
    Ok(table)
}

fn empty_like(ty: &arrow_schema::DataType) -> Values {
    use arrow_schema::DataType;
    match ty {
        DataType::Int64 => Values::I64(Vec::new()),
        DataType::Boolean => Values::Bool(Vec::new()),
        DataType::Utf8 => Values::Text(Vec::new()),
        _ => Values::F64(Vec::new()),
    }
}
