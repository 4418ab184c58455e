//! Streaming writer for one simulation run.
//!
//! A [`RunWriter`] creates `<final>.partial`, declares one extendable, chunked
//! 1-D dataset per time series (filtered as its [`Storage`] says), buffers `chunk_len` samples per
//! series in preallocated memory and appends each full buffer to its dataset, so
//! memory stays flat however long the run. [`RunWriter::finish`] flushes what is
//! left, records the run status and renames the file to its final name.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use hdf5::{Dataset, Extent, File, Group, H5Type};

use crate::attrs::{components, ensure_group, h5err, invalid, write_attr};
use crate::events::EventTable;
use crate::files::{rename_into_place, unlocked_access, LockedFile};
use crate::profiles::ProfileSet;
use crate::storage::{Compression, Storage};
use crate::{partial_path, AttrValue, StoreError};

/// Storage type of one time series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesType {
    /// 64-bit float samples.
    F64,
    /// 32-bit float samples (`output.precision = "single"`): pushed as f64
    /// and rounded to the nearest f32.
    F32,
    /// Unsigned byte samples, e.g. a contact flag pushed as 0.0 / 1.0.
    U8,
}

/// Declaration of one time series of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesSpec {
    /// Absolute dataset path, e.g. `/forces/wob` or `/probes/top/displacement`.
    pub path: String,
    /// Physical units, stored as the dataset's string attribute `units`.
    pub units: String,
    /// Storage type of the samples.
    pub dtype: SeriesType,
    /// Further scalar attributes of the dataset, e.g. `("depth", AttrValue::F64(254.0))`.
    /// The name `units` is reserved.
    pub attributes: Vec<(String, AttrValue)>,
}

/// How a run ended, written as the root string attribute `status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunStatus {
    /// The run reached its end: `status = "complete"`.
    Complete,
    /// The run was stopped early, e.g. by Ctrl-C: `status = "interrupted"`.
    Interrupted,
}

impl RunStatus {
    /// The value stored in the root `status` attribute.
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Complete => "complete",
            RunStatus::Interrupted => "interrupted",
        }
    }
}

/// Value of the root `status` attribute while a run is being written.
pub const STATUS_RUNNING: &str = "running";

/// Root string attributes written into every file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RootAttributes {
    /// Name of the producing software, e.g. `bitbounce`.
    pub software: String,
    /// Version of the producing software.
    pub version: String,
    /// The resolved configuration, as TOML text.
    pub config: String,
}

/// Preallocated per-series sample buffer.
enum Buffer {
    F64(Vec<f64>),
    F32(Vec<f32>),
    U8(Vec<u8>),
}

impl Buffer {
    fn with_capacity(dtype: SeriesType, len: usize) -> Self {
        match dtype {
            SeriesType::F64 => Buffer::F64(Vec::with_capacity(len)),
            SeriesType::F32 => Buffer::F32(Vec::with_capacity(len)),
            SeriesType::U8 => Buffer::U8(Vec::with_capacity(len)),
        }
    }

    /// The sample at `row`, as f64.
    fn get(&self, row: usize) -> f64 {
        match self {
            Buffer::F64(buf) => buf[row],
            Buffer::F32(buf) => f64::from(buf[row]),
            Buffer::U8(buf) => f64::from(buf[row]),
        }
    }

    fn clear(&mut self) {
        match self {
            Buffer::F64(buf) => buf.clear(),
            Buffer::F32(buf) => buf.clear(),
            Buffer::U8(buf) => buf.clear(),
        }
    }
}

struct Series {
    path: String,
    dataset: Dataset,
    buffer: Buffer,
}

/// Writes one run: a `.partial` HDF5 file that becomes the final file on [`finish`](Self::finish).
///
/// Dropping a writer without calling `finish` closes the file but leaves it as
/// `<final>.partial` with `status = "running"`, and loses the samples still buffered
/// (fewer than `chunk_len` per series) — the same state a crash leaves behind.
/// After an error from [`push`](Self::push) the file may be incomplete; the writer
/// can still be finished (typically as [`RunStatus::Interrupted`]) or dropped.
pub struct RunWriter {
    file: File,
    /// Our descriptor of the `.partial`, locked while it is written.
    lock: LockedFile,
    /// Whether [`Self::finish`] may replace an existing final file.
    replace: bool,
    final_path: PathBuf,
    partial_path: PathBuf,
    series: Vec<Series>,
    chunk_len: usize,
    /// The filter of every extendable dataset.
    compression: Compression,
    buffered: usize,
    flushed: usize,
    /// `/profiles`, when declared.
    profiles: Option<ProfileSet>,
    /// An event table (`/events`), when declared.
    events: Option<EventTable>,
}

impl RunWriter {
    /// Creates `<final_path>.partial` and declares the run's datasets.
    ///
    /// Writes the root string attributes `software`, `version`, `config` and
    /// `status = "running"` (so a crashed file says so), then creates one extendable,
    /// chunked (`chunk_len` samples per chunk, at least 1) 1-D dataset per series,
    /// filtered as [`Storage::RUN`] (unfiltered; [`Self::create_with`] chooses),
    /// creating groups as needed, each with a string attribute `units` plus the
    /// spec's attributes.
    ///
    /// The `.partial` is created exclusively and never through a link: if it exists
    /// (another run's, live or crashed) this fails with [`StoreError::Exists`] and
    /// leaves it alone. Fails with [`StoreError::Io`] naming
    /// the path if the file cannot be created (missing or unwritable directory), and
    /// with [`StoreError::Invalid`] for a bad series path, a duplicate series path or a
    /// duplicate or reserved (`units`) attribute name. On failure no `.partial` file is
    /// left behind.
    pub fn create(
        final_path: &Path,
        root: &RootAttributes,
        series: &[SeriesSpec],
        chunk_len: usize,
    ) -> Result<Self, StoreError> {
        Self::create_with(final_path, root, series, Storage::with_chunk(chunk_len))
    }

    /// [`Self::create`] with the chunk length and filter of `storage`.
    pub fn create_with(
        final_path: &Path,
        root: &RootAttributes,
        series: &[SeriesSpec],
        storage: Storage,
    ) -> Result<Self, StoreError> {
        let (chunk_len, compression) = (storage.chunk_len.max(1), storage.compression);
        let partial = partial_path(final_path);
        validate_specs(&partial, series)?;

        // Exclusively, never through a link: an existing `.partial` is another
        // run's (live or crashed) and is neither truncated nor deleted.
        let lock = LockedFile::create_new(&partial)?;
        let file = match series_creation(series_access(&mut File::with_options())).create(&partial) {
            Ok(file) => file,
            Err(e) => {
                drop(lock);
                let _ = std::fs::remove_file(&partial);
                return Err(h5err(&partial, "creating the HDF5 file".into(), e));
            }
        };
        match init_file(&file, &partial, root, series, storage) {
            Ok(series) => Ok(Self {
                file,
                lock,
                replace: false,
                final_path: final_path.to_path_buf(),
                partial_path: partial,
                series,
                chunk_len,
                compression,
                buffered: 0,
                flushed: 0,
                profiles: None,
                events: None,
            }),
            Err(e) => {
                drop(file);
                drop(lock);
                let _ = std::fs::remove_file(&partial);
                Err(e)
            }
        }
    }

    /// Opens the `<final_path>.partial` of an interrupted run to go on
    /// writing it: locks it (another process writing it is
    /// [`StoreError::Busy`]), opens each series, which must exist with at
    /// least `samples` values, and cuts them to `samples` (what came after
    /// the checkpoint is written again). Nothing is removed on failure.
    pub fn reopen(
        final_path: &Path,
        series: &[SeriesSpec],
        chunk_len: usize,
        samples: usize,
    ) -> Result<Self, StoreError> {
        let chunk_len = chunk_len.max(1);
        let partial = partial_path(final_path);
        validate_specs(&partial, series)?;
        let lock = LockedFile::open_existing(&partial)?;
        let file = series_access(&mut File::with_options())
            .open_rw(&partial)
            .map_err(|e| h5err(&partial, "opening the HDF5 file to resume it".into(), e))?;
        let mut opened = Vec::with_capacity(series.len());
        for spec in series {
            let dataset = file
                .dataset(&spec.path)
                .map_err(|_| StoreError::MissingObject { path: partial.clone(), object: spec.path.clone() })?;
            let found = dataset.shape().first().copied().unwrap_or(0);
            if found < samples {
                return Err(invalid(
                    &partial,
                    &spec.path,
                    format!("holds {found} samples, fewer than the checkpoint's {samples}"),
                ));
            }
            dataset
                .resize((samples,))
                .map_err(|e| h5err(&partial, format!("cutting {} to {samples}", spec.path), e))?;
            let buffer = Buffer::with_capacity(spec.dtype, chunk_len);
            opened.push(Series { path: spec.path.clone(), dataset, buffer });
        }
        write_attr(&partial, "/", &file, "status", &AttrValue::Str(STATUS_RUNNING.into()))?;
        Ok(Self {
            file,
            lock,
            replace: false,
            final_path: final_path.to_path_buf(),
            partial_path: partial,
            series: opened,
            chunk_len,
            // Only new datasets take it: those of a resumed file keep theirs.
            compression: Storage::RUN.compression,
            buffered: 0,
            flushed: samples,
            profiles: None,
            events: None,
        })
    }

    /// Declares `/profiles` for `nodes` nodes (a new file), or opens them
    /// cut to `resumed` snapshots (a resumed one): see [`crate::PROFILE_FIELDS`].
    /// The fields are stored as `field_type` (f64 or f32; the time is f64).
    pub fn with_profiles(
        &mut self,
        nodes: usize,
        resumed: Option<usize>,
        field_type: SeriesType,
    ) -> Result<(), StoreError> {
        self.profiles = Some(match resumed {
            None => ProfileSet::create(&self.file, &self.partial_path, nodes, field_type, self.compression)?,
            Some(count) => ProfileSet::reopen(&self.file, &self.partial_path, nodes, count)?,
        });
        Ok(())
    }

    /// Appends one snapshot to `/profiles`, written at once:
    /// `[time, axial_force × nodes, displacement × nodes, velocity × nodes]`.
    pub fn push_profile(&mut self, row: &[f64]) -> Result<(), StoreError> {
        match self.profiles.as_mut() {
            Some(profiles) => profiles.push(&self.partial_path, row),
            None => Err(invalid(&self.partial_path, "/profiles", "no profiles were declared")),
        }
    }

    /// Snapshots in `/profiles` (0 without).
    pub fn profiles(&self) -> usize {
        self.profiles.as_ref().map_or(0, ProfileSet::len)
    }

    /// Declares the event table `group` (e.g. `/events`) with one
    /// extendable f64 dataset per `(name, units)` column, chunks of
    /// `chunk_len` rows (a new file), or opens it cut to `resumed` rows (a
    /// resumed one). Hand it whole chunks while running ([`Self::push_events`]).
    pub fn with_events(
        &mut self,
        group: &str,
        columns: &[(&str, &str)],
        chunk_len: usize,
        resumed: Option<usize>,
    ) -> Result<(), StoreError> {
        self.events = Some(match resumed {
            None => EventTable::create(&self.file, &self.partial_path, group, columns, chunk_len, self.compression)?,
            Some(count) => EventTable::reopen(&self.file, &self.partial_path, group, columns, count)?,
        });
        Ok(())
    }

    /// Appends event rows (row-major, one value per declared column), written at once.
    pub fn push_events(&mut self, rows: &[f64]) -> Result<(), StoreError> {
        match self.events.as_mut() {
            Some(events) => events.push(&self.partial_path, rows),
            None => Err(invalid(&self.partial_path, "/events", "no event table was declared")),
        }
    }

    /// Event rows written (0 without a table).
    pub fn events(&self) -> usize {
        self.events.as_ref().map_or(0, EventTable::len)
    }

    /// Whether [`Self::finish`] may replace an existing final file
    /// (`--overwrite`, or a resumed run's own file); by default it refuses.
    pub fn replacing(mut self, replace: bool) -> Self {
        self.replace = replace;
        self
    }

    /// Makes the file durable as it stands for a checkpoint: flushes the
    /// HDF5 file (every whole chunk written so far) and `fsync`s it, and
    /// returns the samples in it and the rows still buffered (row-major,
    /// fewer than a chunk), which the checkpoint keeps instead: a chunk is
    /// never written partly and then rewritten, so a crash after this point
    /// cannot damage what the checkpoint relies on.
    pub fn sync(&mut self) -> Result<(usize, Vec<f64>), StoreError> {
        if self.buffered == self.chunk_len {
            self.write_buffers()?;
        }
        self.file.flush().map_err(|e| h5err(&self.partial_path, "flushing the file".into(), e))?;
        self.lock.sync()?;
        let mut rows = Vec::with_capacity(self.buffered * self.series.len());
        for row in 0..self.buffered {
            rows.extend(self.series.iter().map(|series| series.buffer.get(row)));
        }
        Ok((self.flushed, rows))
    }

    /// Removes the object at `path` (a group or dataset) if it exists: a
    /// finished run's summary, events and end state before it is continued.
    pub fn remove_object(&mut self, path: &str) -> Result<(), StoreError> {
        let file = self.partial_path.clone();
        let (parent, name) = self.parent_of(path)?;
        if parent.link_exists(name) {
            parent.unlink(name).map_err(|e| h5err(&file, format!("removing {path}"), e))?;
        }
        Ok(())
    }

    /// Writes a saved state as one 1-D dataset per entry under the group
    /// `path` (replacing the group if it exists): `f64` and `u64` arrays,
    /// exact bits.
    pub fn write_state(&mut self, path: &str, record: &bitbounce_state::StateRecord) -> Result<(), StoreError> {
        self.remove_object(path)?;
        let file = self.partial_path.clone();
        let parts = components(&file, path)?;
        let group = ensure_group(&file, &self.file, &parts)?;
        crate::state::write_record(&file, &group, path, record)
    }

    /// Appends one sample: one value per series, in the order the series were declared.
    ///
    /// `U8` series are stored as the value rounded to the nearest integer and saturated
    /// to `0..=255` (NaN gives 0), so flags pushed as 0.0 / 1.0 are stored as 0 / 1;
    /// `F32` series as the nearest f32 (IEEE round to nearest, ties to even).
    /// Does not allocate: the buffers are preallocated, and a full buffer is appended
    /// to the datasets before the call returns.
    pub fn push(&mut self, row: &[f64]) -> Result<(), StoreError> {
        if row.len() != self.series.len() {
            return Err(StoreError::RowLength {
                path: self.partial_path.clone(),
                expected: self.series.len(),
                got: row.len(),
            });
        }
        if self.buffered == self.chunk_len {
            // A previous flush failed; retry it before buffering more.
            self.write_buffers()?;
        }
        for (series, &value) in self.series.iter_mut().zip(row) {
            match &mut series.buffer {
                Buffer::F64(buf) => buf.push(value),
                Buffer::F32(buf) => buf.push(value as f32),
                // `as` saturates and maps NaN to 0.
                Buffer::U8(buf) => buf.push(value.round() as u8),
            }
        }
        self.buffered += 1;
        if self.buffered == self.chunk_len {
            self.write_buffers()?;
        }
        Ok(())
    }

    /// Appends whole samples at once, row-major (`rows.len()` a multiple of
    /// the row length): the same file as [`Self::push`] of each row, filled
    /// series by series (what the writer thread does with a block).
    pub fn push_rows(&mut self, rows: &[f64]) -> Result<(), StoreError> {
        let width = self.series.len();
        if rows.is_empty() {
            return Ok(());
        }
        if width == 0 || rows.len() % width != 0 {
            return Err(StoreError::RowLength {
                path: self.partial_path.clone(),
                expected: width,
                got: rows.len() % width.max(1),
            });
        }
        let mut rows = rows;
        while !rows.is_empty() {
            if self.buffered == self.chunk_len {
                // A previous flush failed; retry it before buffering more.
                self.write_buffers()?;
            }
            let take = (rows.len() / width).min(self.chunk_len - self.buffered);
            let (now, later) = rows.split_at(take * width);
            for (column, series) in self.series.iter_mut().enumerate() {
                let values = now.iter().skip(column).step_by(width);
                match &mut series.buffer {
                    Buffer::F64(buf) => buf.extend(values),
                    Buffer::F32(buf) => buf.extend(values.map(|&v| v as f32)),
                    // `as` saturates and maps NaN to 0.
                    Buffer::U8(buf) => buf.extend(values.map(|v| v.round() as u8)),
                }
            }
            self.buffered += take;
            if self.buffered == self.chunk_len {
                self.write_buffers()?;
            }
            rows = later;
        }
        Ok(())
    }

    /// Appends the buffered samples to the datasets and flushes the file to disk.
    ///
    /// Not needed for correctness ([`finish`](Self::finish) does it); useful to make the
    /// samples so far durable. Each call with a partly filled buffer creates a short chunk.
    pub fn flush(&mut self) -> Result<(), StoreError> {
        self.write_buffers()?;
        self.file.flush().map_err(|e| h5err(&self.partial_path, "flushing the file".into(), e))
    }

    /// Writes a fixed-size 1-D f64 dataset (e.g. `/mesh/x`, units `m`) with a string
    /// attribute `units`, creating parent groups as needed. Fails if the object exists.
    pub fn write_array(&mut self, path: &str, units: &str, values: &[f64]) -> Result<(), StoreError> {
        let file = self.partial_path.as_path();
        let (parent, name) = self.parent_of(path)?;
        if parent.link_exists(name) {
            return Err(invalid(file, path, "an object with this path already exists"));
        }
        let dataset = parent
            .new_dataset_builder()
            .with_data(values)
            .create(name)
            .map_err(|e| h5err(file, format!("creating dataset {path}"), e))?;
        write_attr(file, path, &dataset, "units", &AttrValue::Str(units.to_owned()))
    }

    /// Sets the given attributes on group `path` (e.g. `/summary`), creating the group
    /// and its parents if missing — or on the dataset `path` if one exists there.
    /// Attributes of the same name are replaced; other attributes and the
    /// group's members are kept.
    pub fn write_group_attributes(&mut self, path: &str, attrs: &[(String, AttrValue)]) -> Result<(), StoreError> {
        let file = self.partial_path.as_path();
        // An existing dataset takes the attributes itself; otherwise a group (created if missing).
        if path != "/" {
            if let Ok(dataset) = self.file.dataset(path) {
                for (name, value) in attrs {
                    write_attr(file, path, &dataset, name, value)?;
                }
                return Ok(());
            }
        }
        let parts = components(file, path)?;
        let group = ensure_group(file, &self.file, &parts)?;
        for (name, value) in attrs {
            write_attr(file, path, &group, name, value)?;
        }
        Ok(())
    }

    /// Number of series, the length of a row.
    pub fn width(&self) -> usize {
        self.series.len()
    }

    /// Number of samples pushed so far (written or still buffered).
    pub fn len(&self) -> usize {
        self.flushed + self.buffered
    }

    /// Whether no sample has been pushed yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Path of the file being written (`<final>.partial`).
    pub fn partial_path(&self) -> &Path {
        &self.partial_path
    }

    /// Flushes the buffers, sets the root attribute `status`, closes the file and
    /// renames `<final>.partial` to the final path, which it returns.
    ///
    /// Used for both outcomes: an interrupted run still yields a readable file,
    /// marked `status = "interrupted"`. On error the `.partial` file is left in place.
    pub fn finish(mut self, status: RunStatus) -> Result<PathBuf, StoreError> {
        self.write_buffers()?;
        write_attr(&self.partial_path, "/", &self.file, "status", &AttrValue::Str(status.as_str().to_owned()))?;
        let RunWriter { file, lock, replace, final_path, partial_path, series, profiles, events, .. } = self;
        drop((series, profiles, events));
        file.flush().and_then(|()| file.close()).map_err(|e| h5err(&partial_path, "closing the file".into(), e))?;
        // Durable before it takes the final name: a closed-looking file is never short.
        lock.sync()?;
        rename_into_place(&partial_path, &final_path, replace)?;
        drop(lock);
        Ok(final_path)
    }

    /// Closes the file and removes it (used when building a file failed half-way).
    pub(crate) fn abandon(self) {
        let RunWriter { file, lock, partial_path, series, profiles, events, .. } = self;
        drop((series, profiles, events));
        drop(file);
        // Ours (created exclusively), so ours to remove.
        let _ = std::fs::remove_file(partial_path);
        drop(lock);
    }

    /// The parent group of `path` (created if needed) and the last path component.
    fn parent_of<'p>(&self, path: &'p str) -> Result<(Group, &'p str), StoreError> {
        let file = self.partial_path.as_path();
        let parts = components(file, path)?;
        let Some((name, parents)) = parts.split_last() else {
            return Err(invalid(file, path, "a dataset path needs a name after '/'"));
        };
        Ok((ensure_group(file, &self.file, parents)?, name))
    }

    /// Appends the buffered samples of every series to its dataset.
    ///
    /// Buffers are cleared only once every series has been written, so a failed
    /// call can be retried and rewrites the same range.
    fn write_buffers(&mut self) -> Result<(), StoreError> {
        if self.buffered == 0 {
            return Ok(());
        }
        let start = self.flushed;
        let end = start + self.buffered;
        for (done, series) in self.series.iter().enumerate() {
            let ds = &series.dataset;
            let written = ds.resize((end,)).and_then(|()| match &series.buffer {
                Buffer::F64(buf) => ds.write_slice(buf.as_slice(), start..end),
                Buffer::F32(buf) => ds.write_slice(buf.as_slice(), start..end),
                Buffer::U8(buf) => ds.write_slice(buf.as_slice(), start..end),
            });
            if let Err(e) = written {
                // The datasets have no fill value (see `extendable`): none
                // keeps samples it was not given.
                for series in &self.series[..=done] {
                    let _ = series.dataset.resize((start,));
                }
                let action = format!("appending samples {start}..{end} to dataset {}", series.path);
                return Err(h5err(&self.partial_path, action, e));
            }
        }
        for series in &mut self.series {
            series.buffer.clear();
        }
        if self.buffered == self.chunk_len {
            self.lock.start_writeback();
        }
        self.flushed = end;
        self.buffered = 0;
        Ok(())
    }
}

/// The file-access settings of a run file being written: ours to lock, and
/// without HDF5's raw-data chunk cache. We always write whole chunks (a
/// short one only when closing), so the cache saved no I/O; it only put off
/// each chunk's deflate until the cache (1 MiB a dataset, 16 of our chunks)
/// overflowed or the file was flushed, so a checkpoint or a Ctrl-C had ~15
/// chunks of every series left to compress (0.6 s at 1 ms samples).
///
/// And crash-consistent between flushes (a kill -9 mid-run, then
/// `--resume`): HDF5's metadata cache normally writes dirty B-tree nodes and
/// object headers whenever it evicts them, in place and between flushes, so
/// a killed file could hold nodes of a later state that point past the end
/// of the file its last flushed superblock declares ("addr overflow" on the
/// resume's cut). With evictions off, metadata reaches the disk only at a
/// flush (a checkpoint's [`RunWriter::sync`]): after a kill the file's
/// metadata is exactly the last flush's, the chunks written since lie
/// beyond it, unreferenced. The cache then only grows, by a B-tree entry a
/// chunk: +0.2 MB peak memory for a 1200 s run at 1 ms samples.
fn series_access(builder: &mut hdf5::FileBuilder) -> &mut hdf5::FileBuilder {
    use hdf5::plist::file_access::{CacheDecreaseMode, CacheIncreaseMode, FlashIncreaseMode, MetadataCacheConfig};
    let cache = MetadataCacheConfig {
        evictions_enabled: false,
        // HDF5 refuses disabled evictions with automatic resizing on.
        incr_mode: CacheIncreaseMode::Off,
        flash_incr_mode: FlashIncreaseMode::Off,
        decr_mode: CacheDecreaseMode::Off,
        ..MetadataCacheConfig::default()
    };
    unlocked_access(builder).with_fapl(|p| p.chunk_cache(0, 0, 1.0).mdc_config(&cache))
}

/// The file-creation settings of a run file: space freed while writing
/// (chunks cut by a resume, a replaced attribute) is never reused, so
/// nothing written after a flush can land on an object the flushed state
/// still refers to — what a resume after a kill reads.
fn series_creation(builder: &mut hdf5::FileBuilder) -> &mut hdf5::FileBuilder {
    builder.with_fcpl(|p| p.file_space_strategy(hdf5::plist::file_create::FileSpaceStrategy::PageAggregation))
}

/// Refuses bad paths, duplicate series and duplicate or reserved attribute names.
fn validate_specs(file: &Path, series: &[SeriesSpec]) -> Result<(), StoreError> {
    let mut paths = HashSet::new();
    for spec in series {
        if components(file, &spec.path)?.is_empty() {
            return Err(invalid(file, &spec.path, "a series path needs a name after '/'"));
        }
        if !paths.insert(spec.path.as_str()) {
            return Err(invalid(file, &spec.path, "series declared twice"));
        }
        let mut names = HashSet::new();
        for (name, _) in &spec.attributes {
            if name == "units" {
                return Err(invalid(file, &spec.path, "attribute name \"units\" is reserved (use SeriesSpec::units)"));
            }
            if !names.insert(name.as_str()) {
                return Err(invalid(file, &spec.path, format!("attribute {name:?} given twice")));
            }
        }
    }
    Ok(())
}

/// Writes the root attributes and declares every series dataset.
fn init_file(
    file: &File,
    path: &Path,
    root: &RootAttributes,
    specs: &[SeriesSpec],
    storage: Storage,
) -> Result<Vec<Series>, StoreError> {
    let (chunk_len, compression) = (storage.chunk_len.max(1), storage.compression);
    let root_attrs = [("software", &root.software), ("version", &root.version), ("config", &root.config)];
    for (name, value) in root_attrs {
        write_attr(path, "/", file, name, &AttrValue::Str(value.clone()))?;
    }
    write_attr(path, "/", file, "status", &AttrValue::Str(STATUS_RUNNING.into()))?;

    let mut series = Vec::with_capacity(specs.len());
    for spec in specs {
        let parts = components(path, &spec.path)?;
        let Some((name, parents)) = parts.split_last() else {
            return Err(invalid(path, &spec.path, "a series path needs a name after '/'"));
        };
        let group = ensure_group(path, file, parents)?;
        let created = match spec.dtype {
            SeriesType::F64 => extendable::<f64>(&group, name, chunk_len, compression),
            SeriesType::F32 => extendable::<f32>(&group, name, chunk_len, compression),
            SeriesType::U8 => extendable::<u8>(&group, name, chunk_len, compression),
        };
        let dataset = created.map_err(|e| h5err(path, format!("creating dataset {}", spec.path), e))?;
        write_attr(path, &spec.path, &dataset, "units", &AttrValue::Str(spec.units.clone()))?;
        for (attr, value) in &spec.attributes {
            write_attr(path, &spec.path, &dataset, attr, value)?;
        }
        let buffer = Buffer::with_capacity(spec.dtype, chunk_len);
        series.push(Series { path: spec.path.clone(), dataset, buffer });
    }
    // Make the "running" state and the declarations durable before samples arrive.
    file.flush().map_err(|e| h5err(path, "flushing the file".into(), e))?;
    Ok(series)
}

/// Creates an empty, unlimited, chunked 1-D dataset filtered by `compression`.
///
/// Without fill values (`H5D_FILL_TIME_NEVER`; hdf5-rs, like h5py, asks
/// for them at allocation): every sample inside the extent is written
/// right after the extent grows to it (a failed append shrinks it back),
/// so no reader ever sees a fill value, and with one HDF5 1.10 passes each
/// unfiltered chunk through a buffer of its own (allocated, filled, copied
/// into) instead of writing it straight from ours — a third of the writer
/// thread's work at 1 ms samples. The values in the file are the same.
pub(crate) fn extendable<T: H5Type>(
    group: &Group,
    name: &str,
    chunk_len: usize,
    compression: Compression,
) -> hdf5::Result<Dataset> {
    let builder = group
        .new_dataset::<T>()
        .chunk((chunk_len,))
        .shape(Extent::resizable(0))
        .fill_time(hdf5::plist::dataset_create::FillTime::Never);
    builder.set_filters(&compression.filters()).create(name)
}
