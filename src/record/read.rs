//! Reading recordings back with the Rust decoder of Rerun 0.36.3 (for tests and checks).

use std::collections::BTreeMap;
use std::path::Path;

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

use super::RecordError;

/// Calls `each` with every chunk of the recording stores of an `.rrd` file (blueprint stores
/// skipped).
fn for_each_chunk(path: &Path, mut each: impl FnMut(&Chunk)) -> Result<(), RecordError> {
    let decode = |e: &dyn std::fmt::Display| RecordError::Decode { path: path.to_path_buf(), message: e.to_string() };
    let file = std::fs::File::open(path).map_err(|source| RecordError::Read { path: path.to_path_buf(), source })?;
    for msg in DecoderApp::decode_eager(std::io::BufReader::new(file)).map_err(|e| decode(&e))? {
        if let LogMsg::ArrowMsg(store_id, arrow_msg) = msg.map_err(|e| decode(&e))? {
            if store_id.kind() != rerun::StoreKind::Recording {
                continue;
            }
            each(&Chunk::from_arrow_msg(&arrow_msg).map_err(|e| decode(&e))?);
        }
    }
    Ok(())
}

/// Rows per entity path in the recording store of an `.rrd` file (blueprint stores skipped).
/// Paths are printed with a leading `/`, e.g. `/plots/du_um`. A row is one `log` call (or one
/// row of a `send_columns` batch); a static log counts one row, a `Clear` counts one row.
///
/// # Errors
/// The file cannot be opened or is not a Rerun 0.36 recording.
pub fn entity_row_counts(path: &Path) -> Result<BTreeMap<String, usize>, RecordError> {
    let mut counts = BTreeMap::new();
    for_each_chunk(path, |chunk| *counts.entry(chunk.entity_path().to_string()).or_default() += chunk.num_rows())?;
    Ok(counts)
}

/// The `Scalars` of entity `entity` (with or without the leading `/`) as `(time, value)` pairs
/// on `timeline`, in time order (ties in logging order): time in the timeline's integer unit
/// (nanoseconds for a duration timeline such as `sim_time`, the number itself for a sequence).
///
/// # Errors
/// The file cannot be opened or is not a Rerun 0.36 recording.
pub fn scalar_values(path: &Path, entity: &str, timeline: &str) -> Result<Vec<(i64, f64)>, RecordError> {
    let wanted = format!("/{}", entity.trim_start_matches('/'));
    let component = rerun::Scalars::descriptor_scalars().component;
    let timeline_name = rerun::TimelineName::try_new(timeline).map_err(|e| RecordError::Decode { path: path.to_path_buf(), message: format!("timeline `{timeline}`: {e}") })?;
    let mut rows: Vec<(i64, rerun::log::RowId, f64)> = Vec::new();
    for_each_chunk(path, |chunk| {
        if chunk.entity_path().to_string() != wanted {
            return;
        }
        let indices = chunk.iter_component_indices(timeline_name, component);
        let values = chunk.iter_slices::<f64>(component);
        for ((t, row), batch) in indices.zip(values) {
            rows.extend(batch.iter().map(|&v| (t.as_i64(), row, v)));
        }
    })?;
    rows.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
    Ok(rows.into_iter().map(|(t, _, v)| (t, v)).collect())
}

/// The `f64` values of component `component` (a bare field name, as `AnyValues` logs it, e.g.
/// [`super::paths::PRESSURE_KPA_COMPONENT`]) of entity `entity`, one `Vec` per logged row, in
/// time order on `timeline` (ties in logging order).
///
/// # Errors
/// The file cannot be opened or is not a Rerun 0.36 recording, or the names are not valid.
pub fn component_f64_rows(path: &Path, entity: &str, component: &str, timeline: &str) -> Result<Vec<(i64, Vec<f64>)>, RecordError> {
    let bad = |what: &str, e: &dyn std::fmt::Display| RecordError::Decode { path: path.to_path_buf(), message: format!("{what}: {e}") };
    let wanted = format!("/{}", entity.trim_start_matches('/'));
    let component = rerun::ComponentIdentifier::try_new(component).map_err(|e| bad(component, &e))?;
    let timeline_name = rerun::TimelineName::try_new(timeline).map_err(|e| bad(timeline, &e))?;
    let mut rows: Vec<(i64, rerun::log::RowId, Vec<f64>)> = Vec::new();
    for_each_chunk(path, |chunk| {
        if chunk.entity_path().to_string() != wanted {
            return;
        }
        let indices = chunk.iter_component_indices(timeline_name, component);
        for ((t, row), batch) in indices.zip(chunk.iter_slices::<f64>(component)) {
            rows.push((t.as_i64(), row, batch.to_vec()));
        }
    })?;
    rows.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
    Ok(rows.into_iter().map(|(t, _, v)| (t, v)).collect())
}

/// The labelled points (`Points2D` positions with their labels) of entity `entity`, one `Vec`
/// per logged row, in time order on `timeline`; a row without labels gives empty strings.
///
/// # Errors
/// The file cannot be opened or is not a Rerun 0.36 recording, or the timeline is not valid.
pub fn labelled_points(path: &Path, entity: &str, timeline: &str) -> Result<Vec<(i64, Vec<([f32; 2], String)>)>, RecordError> {
    let wanted = format!("/{}", entity.trim_start_matches('/'));
    let positions = rerun::Points2D::descriptor_positions().component;
    let labels = rerun::Points2D::descriptor_labels().component;
    let timeline_name = rerun::TimelineName::try_new(timeline).map_err(|e| RecordError::Decode { path: path.to_path_buf(), message: format!("timeline `{timeline}`: {e}") })?;
    let mut rows: Vec<(i64, rerun::log::RowId, Vec<([f32; 2], String)>)> = Vec::new();
    for_each_chunk(path, |chunk| {
        if chunk.entity_path().to_string() != wanted {
            return;
        }
        let indices = chunk.iter_component_indices(timeline_name, positions);
        let texts: Vec<Vec<String>> = chunk.iter_slices::<String>(labels).map(|b| b.into_iter().map(|s| s.to_string()).collect()).collect();
        for (i, ((t, row), batch)) in indices.zip(chunk.iter_slices::<[f32; 2]>(positions)).enumerate() {
            let names = texts.get(i).cloned().unwrap_or_default();
            rows.push((t.as_i64(), row, batch.iter().enumerate().map(|(k, p)| (*p, names.get(k).cloned().unwrap_or_default())).collect()));
        }
    })?;
    rows.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
    Ok(rows.into_iter().map(|(t, _, v)| (t, v)).collect())
}
