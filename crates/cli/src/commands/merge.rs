//! `bitbounce merge SHARDS… -o sweep.h5`: puts the shard files of one sweep
//! (`sweep --shard K/N`) back together into the file the same sweep writes
//! on one machine — every dataset bit-identical, the attributes too but for
//! the shards' own. `merge --missing SHARDS…` lists the shards still to run.
//!
//! The shards must share one fingerprint (config, varied values, settings,
//! version) and one shard count, each index once, all present. Columns are
//! not known by name: every dataset a shard holds is one row per case and
//! is concatenated in shard order, except the groups shard 0 names in
//! `shard_whole_sweep` (data of the whole sweep, such as the onset grid),
//! which are copied from shard 0.

use crate::failure::{Classify, Failure};
use crate::sweep::shard::{self, index_ranges, shard_range};
use anyhow::anyhow;
use bitbounce_store::{write_table_file, AttrValue, Column, RootAttributes, RunReader};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Root attributes the table writer sets itself.
const WRITER_ROOT: [&str; 4] = ["software", "version", "config", "status"];

/// One shard file, identified. Not kept open: HDF5 searches its list of
/// open files on every open, so 10⁴ open shards would cost O(N²).
struct ShardFile {
    path: PathBuf,
    index: usize,
    count: usize,
    cases: Range<usize>,
    case_count: usize,
    fingerprint: String,
}

impl ShardFile {
    fn path(&self) -> &Path {
        &self.path
    }

    fn open(&self) -> Result<RunReader, Failure> {
        RunReader::open(&self.path).bad_input_with(format!("shard {}", self.path.display()))
    }
}

pub fn merge(shards: &[PathBuf], output: Option<&Path>, missing: bool) -> Result<(), Failure> {
    if shards.is_empty() {
        return Err(anyhow!("merge needs the shard files (bitbounce merge SHARDS… -o sweep.h5)")).bad_input();
    }
    if let Some(output) = output {
        // Before reading thousands of files: the output is new, not an input.
        if output.exists() {
            return Err(anyhow!(
                "{} exists; merge writes a new file: remove it or choose another -o",
                output.display()
            ))
            .bad_input();
        }
        let dir = output.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return Err(anyhow!("cannot write {}: {} is not a directory", output.display(), dir.display())).bad_input();
        }
    }
    let files: Vec<Option<ShardFile>> = shards.iter().map(|p| open_shard(p, missing)).collect::<Result<_, _>>()?;
    let files: Vec<ShardFile> = files.into_iter().flatten().collect();
    let Some(first) = files.first() else {
        // --missing with no finished shard among the files given.
        return Err(anyhow!("none of the {} files given is a finished shard", shards.len())).bad_input();
    };
    let by_index = check_one_sweep(&files)?;
    let absent: Vec<usize> = (0..first.count).filter(|k| !by_index.contains_key(k)).collect();
    if missing {
        if absent.is_empty() {
            errln!("all {} shards are present", first.count);
        } else {
            errln!("{} of {} shards missing (as sbatch --array takes them):", absent.len(), first.count);
            outln!("{}", index_ranges(&absent));
        }
        return Ok(());
    }
    if !absent.is_empty() {
        return Err(anyhow!(
            "missing shard{} {} of {} (bitbounce merge --missing lists them for sbatch --array)",
            if absent.len() == 1 { "" } else { "s" },
            index_ranges(&absent),
            first.count
        ))
        .bad_input();
    }
    let Some(output) = output else {
        return Err(anyhow!("merge needs -o OUTPUT (or --missing)")).bad_input();
    };
    let ordered: Vec<&ShardFile> = by_index.values().map(|&i| &files[i]).collect();
    let (root, columns, attrs) = merged_table(&ordered)?;
    write_table_file(output, &root, &columns, &attrs)
        .bad_input_with(format!("cannot write the output file {}", output.display()))?;
    outln!("{} shards, {} cases → {}", ordered.len(), first.case_count, output.display());
    Ok(())
}

/// Opens a shard and reads who it is. With `lenient` (for `--missing`), a
/// file not yet complete (a shard still running, or killed) counts as absent.
fn open_shard(path: &Path, lenient: bool) -> Result<Option<ShardFile>, Failure> {
    let name = path.display();
    let reader = RunReader::open(path).bad_input_with(format!("shard {name}"))?;
    let status = reader.root_attribute("status").unwrap_or_default();
    if status != "complete" {
        if lenient {
            return Ok(None);
        }
        return Err(anyhow!("shard {name} is not complete (status {status:?}); run that shard again")).bad_input();
    }
    let number = |attr: &str| -> Result<usize, Failure> {
        match reader.attribute("/sweep", attr) {
            Ok(AttrValue::U64(v)) => Ok(v as usize),
            Ok(other) => Err(anyhow!("shard {name}: /sweep attribute {attr} is {other:?}, not a count")).bad_input(),
            Err(_) => Err(anyhow!(
                "{name} is not a shard of a bitbounce sweep (no /sweep attribute {attr}; shards are written by \
                 bitbounce sweep --shard K/N)"
            ))
            .bad_input(),
        }
    };
    let index = number(shard::SHARD_INDEX)?;
    let count = number(shard::SHARD_COUNT)?;
    let cases = number(shard::CASE_START)?..number(shard::CASE_END)?;
    let case_count = number(shard::CASE_COUNT)?;
    let fingerprint = reader
        .attribute_string("/sweep", shard::FINGERPRINT)
        .bad_input_with(format!("shard {name}: no sweep fingerprint"))?;
    Ok(Some(ShardFile { path: path.to_path_buf(), index, count, cases, case_count, fingerprint }))
}

/// One fingerprint, one shard count, each index once, each the cases its
/// index owns; the position in `files` of each index.
fn check_one_sweep(files: &[ShardFile]) -> Result<BTreeMap<usize, usize>, Failure> {
    let first = &files[0];
    let mut by_index = BTreeMap::new();
    for (i, f) in files.iter().enumerate() {
        let name = f.path().display();
        if f.fingerprint != first.fingerprint {
            return Err(anyhow!(
                "shard {name} belongs to another sweep than {} (fingerprint {} ≠ {}: config, varied values, \
                 settings or version differ)",
                first.path().display(),
                f.fingerprint,
                first.fingerprint
            ))
            .bad_input();
        }
        if f.count != first.count {
            return Err(anyhow!(
                "shard {name} is one of {} shards, {} one of {}: the same sweep split two ways",
                f.count,
                first.path().display(),
                first.count
            ))
            .bad_input();
        }
        let expected = shard_range(f.index, f.count, f.case_count);
        if f.index >= f.count || f.cases != expected || f.case_count != first.case_count {
            return Err(anyhow!(
                "shard {name}: shard {} of {} holds cases {:?} of {}, expected {expected:?} of {}",
                f.index,
                f.count,
                f.cases,
                f.case_count,
                first.case_count
            ))
            .bad_input();
        }
        if let Some(&other) = by_index.get(&f.index) {
            let other: &ShardFile = &files[other];
            return Err(anyhow!("shard {} given twice: {} and {name}", f.index, other.path().display())).bad_input();
        }
        by_index.insert(f.index, i);
    }
    Ok(by_index)
}

type GroupAttrs = Vec<(String, Vec<(String, AttrValue)>)>;

/// The merged file's root attributes, columns and group/dataset attributes.
fn merged_table(shards: &[&ShardFile]) -> Result<(RootAttributes, Vec<Column>, GroupAttrs), Failure> {
    let zero = shards[0];
    let zero_name = zero.path().display().to_string();
    let read = |what: String| move |e: bitbounce_store::StoreError| Failure::BadInput(anyhow!(e).context(what));
    let reader = &zero.open()?;
    let whole: Vec<String> = reader
        .attribute_string("/sweep", shard::WHOLE_SWEEP_GROUPS)
        .map_err(read(format!("shard {zero_name}")))?
        .split(',')
        .filter(|g| !g.is_empty())
        .map(|g| format!("{g}/"))
        .collect();
    let is_whole = |path: &str| whole.iter().any(|g| path.starts_with(g.as_str()));
    let datasets = reader.dataset_paths().map_err(read(format!("shard {zero_name}")))?;
    let per_case: Vec<&String> = datasets.iter().filter(|d| !is_whole(d)).collect();

    let mut columns = Vec::with_capacity(datasets.len());
    let mut attrs: GroupAttrs = Vec::new();
    for path in &datasets {
        let (dtype, shape) = reader.dataset_type(path).map_err(read(format!("shard {zero_name}")))?;
        if dtype != "float64" || shape.len() != 1 {
            return Err(anyhow!(
                "shard {zero_name}: dataset {path} is {dtype} of shape {shape:?}; merge copies 1-D float64 columns"
            ))
            .bad_input();
        }
        let units = reader.units(path).map_err(read(format!("shard {zero_name}")))?;
        let values = reader.series_f64(path).map_err(read(format!("shard {zero_name}")))?;
        columns.push(Column { path: path.clone(), units, values });
        let own = object_attributes(reader, path, &["units"]).map_err(read(format!("shard {zero_name}")))?;
        if !own.is_empty() {
            attrs.push((path.clone(), own));
        }
    }
    // The per-case columns of the other shards, appended in shard order.
    let mut per_case_columns: Vec<&mut Column> = columns.iter_mut().filter(|c| !is_whole(&c.path)).collect();
    for column in &mut per_case_columns {
        if column.values.len() != zero.cases.len() {
            return Err(anyhow!(
                "shard {zero_name}: dataset {} has {} rows, not the shard's {} cases",
                column.path,
                column.values.len(),
                zero.cases.len()
            ))
            .bad_input();
        }
        column.values.reserve(zero.case_count - zero.cases.len());
    }
    for shard in &shards[1..] {
        let name = shard.path().display().to_string();
        let theirs_reader = shard.open()?;
        let theirs = theirs_reader.dataset_paths().map_err(read(format!("shard {name}")))?;
        let theirs: Vec<&String> = theirs.iter().collect();
        if theirs != per_case {
            let extra = theirs.iter().find(|d| !per_case.contains(d));
            let lacking = per_case.iter().find(|d| !theirs.contains(d));
            return Err(anyhow!(
                "shard {name} holds other datasets than shard {zero_name}{}{}",
                extra.map_or(String::new(), |d| format!(": it has {d}")),
                lacking.map_or(String::new(), |d| format!(": it lacks {d}"))
            ))
            .bad_input();
        }
        for column in &mut per_case_columns {
            let values = theirs_reader.series_f64(&column.path).map_err(read(format!("shard {name}")))?;
            if values.len() != shard.cases.len() {
                return Err(anyhow!(
                    "shard {name}: dataset {} has {} rows, not the shard's {} cases",
                    column.path,
                    values.len(),
                    shard.cases.len()
                ))
                .bad_input();
            }
            column.values.extend_from_slice(&values);
        }
    }

    // Group attributes as shard 0 has them, without the shard's own.
    let groups = reader.group_paths().map_err(read(format!("shard {zero_name}")))?;
    for group in &groups {
        let skip: &[&str] = if group == "/sweep" { &shard::SHARD_ONLY } else { &[] };
        let own = object_attributes(reader, group, skip).map_err(read(format!("shard {zero_name}")))?;
        attrs.push((group.clone(), own));
    }
    let root_own = object_attributes(reader, "/", &WRITER_ROOT).map_err(read(format!("shard {zero_name}")))?;
    if !root_own.is_empty() {
        attrs.push(("/".to_string(), root_own));
    }
    let root_text = |name: &str| reader.root_attribute(name).map_err(read(format!("shard {zero_name}")));
    let root = RootAttributes {
        software: root_text("software")?,
        version: root_text("version")?,
        config: root_text("config")?,
    };
    Ok((root, columns, attrs))
}

/// Every attribute of one object but those named in `skip`.
fn object_attributes(
    reader: &RunReader,
    path: &str,
    skip: &[&str],
) -> Result<Vec<(String, AttrValue)>, bitbounce_store::StoreError> {
    let mut out = Vec::new();
    for name in reader.attribute_names(path)? {
        if !skip.contains(&name.as_str()) {
            let value = reader.attribute(path, &name)?;
            out.push((name, value));
        }
    }
    Ok(out)
}
