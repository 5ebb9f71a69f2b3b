//! Reading recordings back with the Rust decoder of Rerun 0.36.3 (for tests and checks).

use std::collections::BTreeMap;
use std::path::Path;

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

use super::RecordError;

/// Rows per entity path in the recording store of an `.rrd` file (blueprint stores skipped).
/// Paths are printed with a leading `/`, e.g. `/plots/du_um`. A row is one `log` call (or one
/// row of a `send_columns` batch); a static log counts one row, a `Clear` counts one row.
///
/// # Errors
/// The file cannot be opened or is not a Rerun 0.36 recording.
pub fn entity_row_counts(path: &Path) -> Result<BTreeMap<String, usize>, RecordError> {
    let decode = |e: &dyn std::fmt::Display| RecordError::Decode { path: path.to_path_buf(), message: e.to_string() };
    let file = std::fs::File::open(path).map_err(|source| RecordError::Read { path: path.to_path_buf(), source })?;
    let mut counts = BTreeMap::new();
    for msg in DecoderApp::decode_eager(std::io::BufReader::new(file)).map_err(|e| decode(&e))? {
        if let LogMsg::ArrowMsg(store_id, arrow_msg) = msg.map_err(|e| decode(&e))? {
            if store_id.kind() != rerun::StoreKind::Recording {
                continue;
            }
            let chunk = Chunk::from_arrow_msg(&arrow_msg).map_err(|e| decode(&e))?;
            *counts.entry(chunk.entity_path().to_string()).or_default() += chunk.num_rows();
        }
    }
    Ok(counts)
}
