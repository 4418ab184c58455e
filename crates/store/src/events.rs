//! An event table (`/events`): one extendable, chunked 1-D f64 dataset per
//! column, all of one length, appended a block of rows at a time as the run
//! produces them, so memory holds one block. The datasets are the series
//! writer's ([`crate::writer`]'s `extendable`); the caller hands over whole
//! chunks (`chunk_len` rows) while running and the rest at the end, so a
//! chunk is never written partly and then rewritten (what checkpoints rely
//! on). A resumed run cuts the columns back to the checkpoint's count.

use std::path::Path;

use hdf5::{Dataset, File};

use crate::attrs::{components, ensure_group, h5err, invalid, write_attr};
use crate::storage::Compression;
use crate::writer::extendable;
use crate::{AttrValue, StoreError};

/// The open columns of an event table.
pub(crate) struct EventTable {
    columns: Vec<(String, Dataset)>,
    written: usize,
}

impl EventTable {
    /// Creates `group/<name>` for each `(name, units)` column, empty.
    pub(crate) fn create(
        file: &File,
        path: &Path,
        group: &str,
        columns: &[(&str, &str)],
        chunk_len: usize,
        compression: Compression,
    ) -> Result<Self, StoreError> {
        let parts = components(path, group)?;
        let parent = ensure_group(path, file, &parts)?;
        let mut opened = Vec::with_capacity(columns.len());
        for (name, units) in columns {
            let object = format!("{}/{name}", group.trim_end_matches('/'));
            let dataset = extendable::<f64>(&parent, name, chunk_len.max(1), compression)
                .map_err(|e| h5err(path, format!("creating dataset {object}"), e))?;
            write_attr(path, &object, &dataset, "units", &AttrValue::Str((*units).into()))?;
            opened.push((object, dataset));
        }
        Ok(EventTable { columns: opened, written: 0 })
    }

    /// Opens the columns of a file being resumed, cut to `count` rows.
    pub(crate) fn reopen(
        file: &File,
        path: &Path,
        group: &str,
        columns: &[(&str, &str)],
        count: usize,
    ) -> Result<Self, StoreError> {
        let mut opened = Vec::with_capacity(columns.len());
        for (name, _) in columns {
            let object = format!("{}/{name}", group.trim_end_matches('/'));
            let dataset = file
                .dataset(&object)
                .map_err(|_| StoreError::MissingObject { path: path.to_path_buf(), object: object.clone() })?;
            let found = dataset.shape().first().copied().unwrap_or(0);
            if found < count {
                return Err(invalid(
                    path,
                    &object,
                    format!("holds {found} events, fewer than the checkpoint's {count}"),
                ));
            }
            dataset.resize((count,)).map_err(|e| h5err(path, format!("cutting {object} to {count}"), e))?;
            opened.push((object, dataset));
        }
        Ok(EventTable { columns: opened, written: count })
    }

    /// Rows written.
    pub(crate) fn len(&self) -> usize {
        self.written
    }

    /// Appends `rows` (row-major, one value per column in declaration order).
    pub(crate) fn push(&mut self, path: &Path, rows: &[f64]) -> Result<(), StoreError> {
        let width = self.columns.len().max(1);
        if rows.len() % width != 0 {
            return Err(StoreError::RowLength { path: path.to_path_buf(), expected: width, got: rows.len() % width });
        }
        let (start, count) = (self.written, rows.len() / width);
        if count == 0 {
            return Ok(());
        }
        let end = start + count;
        let mut column_values: Vec<f64> = Vec::with_capacity(count);
        for (index, (object, dataset)) in self.columns.iter().enumerate() {
            column_values.clear();
            column_values.extend(rows.iter().skip(index).step_by(width));
            let written =
                dataset.resize((end,)).and_then(|()| dataset.write_slice(column_values.as_slice(), start..end));
            if let Err(e) = written {
                // No fill values (the writer's `extendable`): no column keeps rows it was not given.
                for (_, dataset) in &self.columns[..=index] {
                    let _ = dataset.resize((start,));
                }
                return Err(h5err(path, format!("appending events {start}..{end} to {object}"), e));
            }
        }
        self.written = end;
        Ok(())
    }
}
