//! Named columns of results, each name carrying its unit as in the CSVs (`min_margin_um`,
//! `hinge_k_Nm_per_rad`), and their Parquet form for analysis tools (pandas, polars, DuckDB
//! read it natively). A table is a list of [`Column`]s of equal length; `write_parquet` (feature `parquet`) turns
//! it into the bytes of a Parquet file, one Arrow column per [`Column`], so any per-row result
//! (a sweep, Monte Carlo draws, a simulation's steps) needs only its list of columns.

#[cfg(feature = "parquet")]
mod parquet;

#[cfg(feature = "parquet")]
pub use self::parquet::write_parquet;

/// The values of one column. Floating values are nullable (`None` where the CSV leaves the field
/// empty); every present value must be finite.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// 64-bit floats (Arrow `Float64`, nullable).
    F64(Vec<Option<f64>>),
    /// 64-bit integers (Arrow `Int64`).
    I64(Vec<i64>),
    /// Booleans (Arrow `Boolean`).
    Bool(Vec<bool>),
    /// Text (Arrow `Utf8`, nullable).
    Text(Vec<Option<String>>),
}

impl Values {
    /// Number of rows.
    pub fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::I64(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::Text(v) => v.len(),
        }
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One named column.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Name with its unit, e.g. `diameter_um`.
    pub name: String,
    /// Values, one per row.
    pub values: Values,
}

impl Column {
    /// A column of floats, every one present.
    pub fn f64(name: &str, values: impl IntoIterator<Item = f64>) -> Column {
        Column { name: name.into(), values: Values::F64(values.into_iter().map(Some).collect()) }
    }

    /// A column of floats with gaps.
    pub fn opt_f64(name: &str, values: impl IntoIterator<Item = Option<f64>>) -> Column {
        Column { name: name.into(), values: Values::F64(values.into_iter().collect()) }
    }

    /// A column of integers.
    pub fn i64(name: &str, values: impl IntoIterator<Item = i64>) -> Column {
        Column { name: name.into(), values: Values::I64(values.into_iter().collect()) }
    }

    /// A column of booleans.
    pub fn bool(name: &str, values: impl IntoIterator<Item = bool>) -> Column {
        Column { name: name.into(), values: Values::Bool(values.into_iter().collect()) }
    }

    /// A column of text with gaps.
    pub fn text(name: &str, values: impl IntoIterator<Item = Option<String>>) -> Column {
        Column { name: name.into(), values: Values::Text(values.into_iter().collect()) }
    }
}

/// A table that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum ColumnsError {
    /// Columns of different lengths.
    #[error("column `{column}` has {rows} rows, the first column `{first}` has {expected}")]
    Length {
        /// Offending column.
        column: String,
        /// Its rows.
        rows: usize,
        /// The first column.
        first: String,
        /// Its rows.
        expected: usize,
    },
    /// Two columns of one name.
    #[error("two columns are named `{column}`")]
    Duplicate {
        /// The name.
        column: String,
    },
    /// A value that is NaN or infinite (none may leave the program).
    #[error("column `{column}`, row {row}: the value {value} is not finite")]
    NotFinite {
        /// Column.
        column: String,
        /// Row, from 0.
        row: usize,
        /// The value.
        value: f64,
    },
    /// The Arrow or Parquet encoder failed.
    #[error("cannot encode Parquet: {0}")]
    Encode(String),
}

/// Checks that the columns form a table: equal lengths, distinct names, finite floats.
///
/// # Errors
/// The first problem found.
pub fn check(columns: &[Column]) -> Result<(), ColumnsError> {
    let Some(first) = columns.first() else {
        return Ok(());
    };
    for (i, c) in columns.iter().enumerate() {
        if c.values.len() != first.values.len() {
            return Err(ColumnsError::Length { column: c.name.clone(), rows: c.values.len(), first: first.name.clone(), expected: first.values.len() });
        }
        if columns[..i].iter().any(|d| d.name == c.name) {
            return Err(ColumnsError::Duplicate { column: c.name.clone() });
        }
        if let Values::F64(v) = &c.values {
            if let Some((row, value)) = v.iter().enumerate().find_map(|(r, x)| x.filter(|x| !x.is_finite()).map(|x| (r, x))) {
                return Err(ColumnsError::NotFinite { column: c.name.clone(), row, value });
            }
        }
    }
    Ok(())
}
