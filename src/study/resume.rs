//! Resuming: the rows an earlier run of the same study already wrote to the output, and
//! writing the table so that an interrupted run leaves a complete, readable file (written
//! under `<name>.tmp`, then renamed).

use std::collections::HashSet;
use std::path::Path;

use super::file::Study;
use super::output::{read_parquet_table, rows_to_csv, Table};
use super::seed::hex;
use super::StudyError;

/// The table already in `out`, if the file exists.
///
/// # Errors
/// [`StudyError::Read`] when it cannot be read; [`StudyError::Mismatch`] when it holds rows of
/// another study.
pub fn existing_rows(study: &Study, out: &Path) -> Result<Option<Table>, StudyError> {
    if !out.exists() {
        return Ok(None);
    }
    let table = read_parquet_table(out)?;
    if table.is_empty() {
        return Ok(None);
    }
    let want = hex(study.hash);
    match table.study_hash() {
        Some(h) if h == want => Ok(Some(table)),
        other => Err(StudyError::Mismatch(format!(
            "{}: holds rows of another study (study_hash {}, this study {want}); hint: choose another --out, or delete the file to start over",
            out.display(),
            other.unwrap_or_else(|| "mixed".into())
        ))),
    }
}

/// `cases` without those in `done`.
pub fn remaining(cases: &[u64], done: Option<&Table>) -> Vec<u64> {
    let done: HashSet<u64> = done.map(|t| t.cases().into_iter().collect()).unwrap_or_default();
    cases.iter().copied().filter(|c| !done.contains(c)).collect()
}

/// Writes `bytes` to `path` through `<path>.tmp` and a rename.
///
/// # Errors
/// [`StudyError::Io`].
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| StudyError::Io { path: dir.to_path_buf(), source })?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|source| StudyError::Io { path: tmp.clone(), source })?;
    std::fs::rename(&tmp, path).map_err(|source| StudyError::Io { path: path.to_path_buf(), source })
}

/// Writes the table as Parquet to `parquet` and, if given, as CSV to `csv`.
///
/// # Errors
/// The table cannot be encoded or a file cannot be written.
pub fn save(table: &Table, parquet: &Path, csv: Option<&Path>) -> Result<(), StudyError> {
    write_atomically(parquet, &crate::columns::write_parquet(&table.columns)?)?;
    if let Some(csv) = csv {
        write_atomically(csv, rows_to_csv(table).as_bytes())?;
    }
    Ok(())
}
