//! Saved run states in HDF5: a [`StateRecord`] as one 1-D dataset per
//! entry (`f64` or `u64`, exact bits) under a group — `/restart` of a
//! finished run file (its end state), or of a checkpoint file
//! `OUT.h5.checkpoint` beside a running one. A checkpoint is written to
//! `OUT.h5.checkpoint.tmp`, `fsync`ed and renamed over the previous one,
//! so at any moment the checkpoint on disk is a whole one.

use std::path::{Path, PathBuf};

use bitbounce_state::{StateArray, StateRecord};
use hdf5::types::TypeDescriptor;
use hdf5::{File, Group};

use crate::attrs::{h5err, read_attr, write_attr};
use crate::files::{refuse_special, rename_into_place, unlocked_access, LockedFile};
use crate::{with_suffix, AttrValue, StoreError};

/// The group a state is stored under, in run files and checkpoints.
pub const STATE_GROUP: &str = "restart";

/// `OUT.h5.checkpoint`, the newest checkpoint of the run writing `OUT.h5`.
pub fn checkpoint_path(final_path: &Path) -> PathBuf {
    with_suffix(final_path, ".checkpoint")
}

/// A saved state and the root attributes stored with it.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    pub path: PathBuf,
    pub attributes: Vec<(String, AttrValue)>,
    pub record: StateRecord,
}

impl Checkpoint {
    pub fn attribute(&self, name: &str) -> Option<&AttrValue> {
        self.attributes.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    pub fn string(&self, name: &str) -> Option<&str> {
        match self.attribute(name) {
            Some(AttrValue::Str(s)) => Some(s),
            _ => None,
        }
    }

    pub fn u64(&self, name: &str) -> Option<u64> {
        match self.attribute(name) {
            Some(AttrValue::U64(v)) => Some(*v),
            _ => None,
        }
    }
}

/// Writes `record` into `group` (named `object` in messages) of `file`.
pub(crate) fn write_record(file: &Path, group: &Group, object: &str, record: &StateRecord) -> Result<(), StoreError> {
    for (name, array) in &record.entries {
        // Entry names are scoped with '/': keep them as one dataset name each.
        let dataset_name = name.replace('/', ".");
        let created = match array {
            StateArray::F64(values) => {
                group.new_dataset_builder().with_data(values.as_slice()).create(dataset_name.as_str())
            }
            StateArray::U64(values) => {
                group.new_dataset_builder().with_data(values.as_slice()).create(dataset_name.as_str())
            }
        };
        let dataset = created.map_err(|e| h5err(file, format!("writing {object}/{dataset_name}"), e))?;
        // Every dataset carries `units`; a saved state's arrays hold whatever their component keeps.
        write_attr(file, object, &dataset, "units", &AttrValue::Str("state".into()))?;
    }
    Ok(())
}

/// Reads the state stored under `/restart` of `path` (a run file or a
/// checkpoint) with the file's root attributes.
pub fn read_state(path: &Path) -> Result<Checkpoint, StoreError> {
    refuse_special(path)?;
    let file =
        unlocked_access(&mut File::with_options()).open(path).map_err(|e| h5err(path, "opening the file".into(), e))?;
    let mut attributes = Vec::new();
    for name in file.attr_names().map_err(|e| h5err(path, "listing the root attributes".into(), e))? {
        if let Ok(value) = read_attr(path, "/", &file, &name) {
            attributes.push((name, value));
        }
    }
    let group = file
        .group(STATE_GROUP)
        .map_err(|_| StoreError::MissingObject { path: path.to_path_buf(), object: format!("/{STATE_GROUP}") })?;
    let mut record = StateRecord::default();
    for name in group.member_names().map_err(|e| h5err(path, format!("listing /{STATE_GROUP}"), e))? {
        let object = format!("/{STATE_GROUP}/{name}");
        let dataset = group.dataset(&name).map_err(|e| h5err(path, format!("opening {object}"), e))?;
        let descriptor = dataset
            .dtype()
            .and_then(|t| t.to_descriptor())
            .map_err(|e| h5err(path, format!("reading the type of {object}"), e))?;
        let array = match descriptor {
            TypeDescriptor::Unsigned(_) => dataset.read_raw::<u64>().map(StateArray::U64),
            _ => dataset.read_raw::<f64>().map(StateArray::F64),
        }
        .map_err(|e| h5err(path, format!("reading {object}"), e))?;
        record.entries.insert(name.replace('.', "/"), array);
    }
    Ok(Checkpoint { path: path.to_path_buf(), attributes, record })
}

/// Writes the checkpoint of the run writing `final_path` atomically: to
/// `OUT.h5.checkpoint.tmp`, `fsync`, rename onto `OUT.h5.checkpoint`,
/// `fsync` of the directory. The caller holds the lock of `OUT.h5.partial`,
/// so a `.tmp` already there is a crashed run's leftover of this same
/// output and is replaced. On failure the previous checkpoint is intact.
pub fn write_checkpoint(
    final_path: &Path,
    attributes: &[(String, AttrValue)],
    record: &StateRecord,
) -> Result<PathBuf, StoreError> {
    let target = checkpoint_path(final_path);
    let tmp = with_suffix(&target, ".tmp");
    refuse_special(&tmp)?;
    if tmp.exists() {
        std::fs::remove_file(&tmp).map_err(|source| StoreError::Io { path: tmp.clone(), action: "remove", source })?;
    }
    let written = (|| {
        let lock = LockedFile::create_new(&tmp)?;
        let file = unlocked_access(&mut File::with_options())
            .create(&tmp)
            .map_err(|e| h5err(&tmp, "creating the checkpoint".into(), e))?;
        for (name, value) in attributes {
            write_attr(&tmp, "/", &file, name, value)?;
        }
        let group = file.create_group(STATE_GROUP).map_err(|e| h5err(&tmp, format!("creating /{STATE_GROUP}"), e))?;
        write_record(&tmp, &group, &format!("/{STATE_GROUP}"), record)?;
        drop(group);
        file.flush().and_then(|()| file.close()).map_err(|e| h5err(&tmp, "closing the checkpoint".into(), e))?;
        lock.sync()?;
        rename_into_place(&tmp, &target, true)
    })();
    if let Err(error) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(error);
    }
    Ok(target)
}
