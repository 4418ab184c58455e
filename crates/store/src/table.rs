//! Whole-table files written in one go (frequency sweeps, mode tables and the like).

use std::path::{Path, PathBuf};

use crate::{AttrValue, RootAttributes, RunStatus, RunWriter, StoreError};

/// One column of a table file: a 1-D f64 dataset with its units.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Absolute dataset path, e.g. `/sweep/frequency`.
    pub path: String,
    /// Physical units, stored as the dataset's string attribute `units`.
    pub units: String,
    /// The values.
    pub values: Vec<f64>,
}

/// Writes a whole table file at once and returns its final path.
///
/// The file gets the root attributes (`software`, `version`, `config`, and
/// `status = "complete"` like a finished run), then each column as a 1-D f64 dataset
/// with a `units` attribute, then each `(group path, attributes)` entry of
/// `group_attrs` as attributes on that group (created if missing). It is written to
/// `<final_path>.partial` and renamed at the end; on failure the `.partial` file is removed.
pub fn write_table_file(
    final_path: &Path,
    root: &RootAttributes,
    columns: &[Column],
    group_attrs: &[(String, Vec<(String, AttrValue)>)],
) -> Result<PathBuf, StoreError> {
    write_table(final_path, root, columns, group_attrs, true)
}

/// [`write_table_file`] that replaces an existing `final_path` only when
/// `replace` (otherwise [`StoreError::Exists`], the `.partial` removed).
pub fn write_table(
    final_path: &Path,
    root: &RootAttributes,
    columns: &[Column],
    group_attrs: &[(String, Vec<(String, AttrValue)>)],
    replace: bool,
) -> Result<PathBuf, StoreError> {
    let mut writer = RunWriter::create(final_path, root, &[], 1)?.replacing(replace);
    let filled = (|| {
        for column in columns {
            writer.write_array(&column.path, &column.units, &column.values)?;
        }
        for (group, attrs) in group_attrs {
            writer.write_group_attributes(group, attrs)?;
        }
        Ok(())
    })();
    match filled {
        Ok(()) => {
            let partial = writer.partial_path().to_path_buf();
            let finished = writer.finish(RunStatus::Complete);
            if finished.is_err() {
                // Ours, and not a file anyone can use: a full disk leaves nothing half written.
                let _ = std::fs::remove_file(partial);
            }
            finished
        }
        Err(e) => {
            writer.abandon();
            Err(e)
        }
    }
}
