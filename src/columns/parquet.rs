//! The Parquet writer: one Arrow record batch, uncompressed (the crate is built without codecs;
//! a sweep or a few thousand draws are kilobytes).

use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;

use super::{check, Column, ColumnsError, Values};

fn array(values: &Values) -> (DataType, bool, ArrayRef) {
    match values {
        Values::F64(v) => (DataType::Float64, true, Arc::new(Float64Array::from(v.clone()))),
        Values::I64(v) => (DataType::Int64, false, Arc::new(Int64Array::from(v.clone()))),
        Values::Bool(v) => (DataType::Boolean, false, Arc::new(BooleanArray::from(v.clone()))),
        Values::Text(v) => (DataType::Utf8, true, Arc::new(StringArray::from(v.clone()))),
    }
}

/// The bytes of a Parquet file holding `columns` as one row group, column names as given.
///
/// # Errors
/// Columns of different lengths, a repeated name, a value that is not finite, or the encoder
/// fails.
pub fn write_parquet(columns: &[Column]) -> Result<Vec<u8>, ColumnsError> {
    check(columns)?;
    let encode = |e: &dyn std::fmt::Display| ColumnsError::Encode(e.to_string());
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = columns
        .iter()
        .map(|c| {
            let (ty, nullable, a) = array(&c.values);
            (Field::new(c.name.clone(), ty, nullable), a)
        })
        .unzip();
    let schema = Arc::new(Schema::new(fields));
    let batch = if arrays.is_empty() { RecordBatch::new_empty(schema.clone()) } else { RecordBatch::try_new(schema.clone(), arrays).map_err(|e| encode(&e))? };
    let mut bytes = Vec::new();
    let mut writer = ArrowWriter::try_new(&mut bytes, schema, None).map_err(|e| encode(&e))?;
    writer.write(&batch).map_err(|e| encode(&e))?;
    writer.close().map_err(|e| encode(&e))?;
    Ok(bytes)
}
