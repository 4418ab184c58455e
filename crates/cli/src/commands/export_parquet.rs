//! The Parquet side of `export`: one row group of REQUIRED DOUBLE columns,
//! PLAIN-encoded and uncompressed (every Parquet reader takes it without a
//! codec; the parquet crate is built without its codecs and arrow arrays).

use crate::commands::export::Table;
use parquet::basic::{Repetition, Type as PhysicalType};
use parquet::data_type::DoubleType;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::sync::Arc;

/// The table as a Parquet file's bytes.
pub fn parquet_bytes(table: &Table) -> Result<Vec<u8>, parquet::errors::ParquetError> {
    let fields = table
        .names
        .iter()
        .map(|name| {
            Type::primitive_type_builder(name, PhysicalType::DOUBLE)
                .with_repetition(Repetition::REQUIRED)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let schema = Arc::new(Type::group_type_builder("bitbounce").with_fields(fields).build()?);
    // Doubles rarely repeat: a dictionary would only cost.
    let properties = Arc::new(WriterProperties::builder().set_dictionary_enabled(false).build());
    let mut bytes = Vec::new();
    let mut writer = SerializedFileWriter::new(&mut bytes, schema, properties)?;
    let mut group = writer.next_row_group()?;
    for column in &table.columns {
        if let Some(mut out) = group.next_column()? {
            out.typed::<DoubleType>().write_batch(column, None, None)?;
            out.close()?;
        }
    }
    group.close()?;
    writer.close()?;
    Ok(bytes)
}
