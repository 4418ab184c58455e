//! Input files: opening them through the store, telling their kind by content
//! (which datasets they hold, not a kind attribute), and naming them in a
//! caption or legend — by the config's `title` when the file was made from the
//! config as written; by the run's actual values (RPM, WOB0, a0, shock sub, the
//! keys `--set` changed) when overrides or a sweep's varied keys may have made
//! that title wrong; or, when names repeat, by the config keys in which the runs
//! differ, or by file name.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bitbounce_store::{RunReader, StoreError};

use crate::ticks::short_number;
use crate::units::{display_unit, LengthScale, UnitSystem};
use crate::PlotError;

/// The kinds of file bitbounce writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A time-domain run (`bitbounce run`): `/time`, `/probes/…`, `/forces/…`.
    Run,
    /// A frequency response (`bitbounce analytic -o`): `/frequency_response/…`.
    FrequencyResponse,
    /// A parameter sweep (`bitbounce sweep`): `/sweep/…` with attribute `varied`.
    Sweep,
    /// Natural modes (`bitbounce modes -o`): `/modes/frequency`, `/modes/critical_rpm`.
    Modes,
    /// Torque & drag profiles (`bitbounce torque-drag -o`): `/torque_drag/md`,
    /// `/torque_drag/<mode>/axial_force`, `/torque_drag/<mode>/torque`.
    TorqueDrag,
}

impl FileKind {
    /// The kind in words, as used in messages.
    pub fn name(self) -> &'static str {
        match self {
            FileKind::Run => "run",
            FileKind::FrequencyResponse => "frequency-response",
            FileKind::Sweep => "sweep",
            FileKind::Modes => "modes",
            FileKind::TorqueDrag => "torque-drag",
        }
    }
}

/// An opened input file and what it is.
pub(crate) struct Source {
    pub reader: RunReader,
    pub kind: FileKind,
    pub datasets: Vec<String>,
}

impl Source {
    /// Opens `path` and tells its kind; a file of no known kind is an error that
    /// lists what it has.
    pub(crate) fn open(path: &Path) -> Result<Self, PlotError> {
        let reader = RunReader::open(path)
            .map_err(|cause| PlotError::Open { path: path.to_path_buf(), cause: Box::new(cause) })?;
        let datasets = reader.dataset_paths().map_err(|source| read_error(path, "the list of datasets", source))?;
        let Some(kind) = detect(&reader, &datasets) else {
            return Err(PlotError::UnknownContent { path: path.to_path_buf(), contents: describe(&datasets) });
        };
        Ok(Source { reader, kind, datasets })
    }

    pub(crate) fn path(&self) -> &Path {
        self.reader.path()
    }

    pub(crate) fn has(&self, dataset: &str) -> bool {
        self.datasets.binary_search_by(|d| d.as_str().cmp(dataset)).is_ok()
    }

    /// The values of `dataset`, which the caller has checked exists.
    pub(crate) fn series(&self, dataset: &str) -> Result<Vec<f64>, PlotError> {
        self.reader.series_f64(dataset).map_err(|source| read_error(self.path(), dataset, source))
    }

    /// The `units` attribute of `dataset`; missing units read as dimensionless.
    pub(crate) fn units(&self, dataset: &str) -> Result<String, PlotError> {
        match self.reader.units(dataset) {
            Ok(units) => Ok(units),
            Err(StoreError::MissingAttribute { .. }) => Ok(String::new()),
            Err(source) => Err(read_error(self.path(), &format!("the units of {dataset}"), source)),
        }
    }

    /// The resolved config stored in the root attribute `config`, parsed.
    pub(crate) fn config(&self) -> Option<toml::Table> {
        self.reader.root_attribute("config").ok()?.parse::<toml::Table>().ok()
    }

    /// The model of the stored config (every value SI), if it loads.
    pub(crate) fn model(&self) -> Option<bitbounce_model::Model> {
        let text = self.reader.root_attribute("config").ok()?;
        bitbounce_model::load_str(&text, &self.file_name(), &[]).ok().map(|loaded| loaded.model)
    }

    /// The keys `--set` changed in the stored config (none if it says nothing).
    pub(crate) fn overridden(&self) -> Vec<String> {
        self.reader.root_attribute("config").map(|text| bitbounce_model::overridden_keys(&text)).unwrap_or_default()
    }

    /// A sweep's varied keys (none for other files).
    pub(crate) fn varied(&self) -> Vec<String> {
        if self.kind != FileKind::Sweep {
            return Vec::new();
        }
        let text = self.reader.attribute_string("/sweep", "varied").unwrap_or_default();
        text.split(',').map(|k| k.trim().to_owned()).filter(|k| !k.is_empty()).collect()
    }

    /// What the file is of, for a caption or legend: the config's title if
    /// the file was made from the config as written; otherwise (`--set`, a
    /// sweep's varied keys) the run's own values, which the title may
    /// contradict (see [`describe_run`]).
    pub(crate) fn subject(&self, units: UnitSystem) -> String {
        let title = self.title();
        let (overridden, varied) = (self.overridden(), self.varied());
        let flat = self.config().map(|c| flatten(&c)).unwrap_or_default();
        match self.model() {
            Some(model) => describe_run(title.as_deref(), &overridden, &varied, &model, &flat, units),
            None => title.unwrap_or_else(|| self.file_name()),
        }
    }

    /// The config's `title`, if any: from the parsed config, or failing that
    /// from a `title = "…"` line.
    pub(crate) fn title(&self) -> Option<String> {
        if let Some(config) = self.config() {
            return config.get("title")?.as_str().map(str::to_owned);
        }
        let text = self.reader.root_attribute("config").ok()?;
        text.lines().find_map(|line| {
            let value = line.trim().strip_prefix("title")?.trim_start().strip_prefix('=')?.trim();
            Some(value.strip_prefix('"')?.strip_suffix('"')?.to_owned())
        })
    }

    /// The root attribute `status` (`complete`, `interrupted`, `running`), if any.
    pub(crate) fn status(&self) -> Option<String> {
        self.reader.root_attribute("status").ok()
    }

    /// The file's name without directories.
    pub(crate) fn file_name(&self) -> String {
        file_name(self.path())
    }
}

pub(crate) fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}

pub(crate) fn read_error(path: &Path, object: &str, cause: StoreError) -> PlotError {
    PlotError::Read { path: path.to_path_buf(), object: object.to_owned(), cause: Box::new(cause) }
}

fn detect(reader: &RunReader, datasets: &[String]) -> Option<FileKind> {
    let has = |name: &str| datasets.iter().any(|d| d == name);
    let under = |prefix: &str| datasets.iter().any(|d| d.starts_with(prefix));
    if has("/modes/frequency") && has("/modes/critical_rpm") {
        return Some(FileKind::Modes);
    }
    if has("/torque_drag/md") {
        return Some(FileKind::TorqueDrag);
    }
    if has("/frequency_response/rpm") {
        return Some(FileKind::FrequencyResponse);
    }
    if under("/sweep/") && reader.group_attribute_names("/sweep").is_ok_and(|names| names.iter().any(|n| n == "varied"))
    {
        return Some(FileKind::Sweep);
    }
    if has("/time") && (under("/forces/") || under("/probes/")) {
        return Some(FileKind::Run);
    }
    None
}

/// "datasets /a, /b, … (40 in all)", or "no datasets".
pub(crate) fn describe(datasets: &[String]) -> String {
    const SHOWN: usize = 16;
    match datasets.len() {
        0 => "no datasets".into(),
        n if n <= SHOWN => format!("datasets {}", datasets.join(", ")),
        n => format!("datasets {}, … ({n} in all)", datasets[..SHOWN].join(", ")),
    }
}

/// Legend labels for `sources`, one each and distinct where the files allow:
/// each file's [`Source::subject`]; where these repeat, or where `--set`
/// changed a config, the config keys whose values differ
/// (`shock_sub.stiffness = rigid`), up to three; otherwise the file names.
pub(crate) fn legend_labels(sources: &[Source], units: UnitSystem) -> Vec<String> {
    let distinct = |labels: &[String]| {
        let mut sorted = labels.to_vec();
        sorted.sort();
        sorted.dedup();
        sorted.len() == labels.len()
    };
    let subjects: Vec<String> = sources.iter().map(|s| s.subject(units)).collect();
    let overridden = sources.iter().any(|s| !s.overridden().is_empty());
    if sources.len() == 1 || (distinct(&subjects) && !overridden) {
        return subjects;
    }
    let configs: Option<Vec<BTreeMap<String, String>>> =
        sources.iter().map(|s| s.config().map(|c| flatten(&c))).collect();
    if let Some(configs) = configs {
        let differing = differing_keys(&configs);
        if !differing.is_empty() && differing.len() <= 3 {
            let labels: Vec<String> = configs
                .iter()
                .map(|c| {
                    let value = |k: &String| format!("{k} = {}", c.get(k).map_or("absent", String::as_str));
                    differing.iter().map(value).collect::<Vec<_>>().join(", ")
                })
                .collect();
            if distinct(&labels) {
                return labels;
            }
        }
    }
    if distinct(&subjects) {
        return subjects;
    }
    sources.iter().map(Source::file_name).collect()
}

/// Keys [`describe_run`] states in words of its own.
const DESCRIBED: [&str; 5] = ["bit.rpm", "bit.wob", "bit.amplitude", "shock_sub.stiffness", "bit.contact"];

/// A caption's subject: `title` when nothing was `overridden` or `varied`;
/// else the run's actual values — RPM (unless varied or scheduled), WOB0,
/// a0, the shock sub, the contact — in `units`, then every other overridden
/// key with its value from `flat` (the config as dotted keys). Varied keys
/// are left out: they are on an axis or in the legend.
pub(crate) fn describe_run(
    title: Option<&str>,
    overridden: &[String],
    varied: &[String],
    model: &bitbounce_model::Model,
    flat: &BTreeMap<String, String>,
    units: UnitSystem,
) -> String {
    if overridden.is_empty() && varied.is_empty() {
        if let Some(title) = title {
            return title.to_owned();
        }
    }
    let free = |key: &str| !varied.iter().any(|v| v == key);
    let shown = |si: f64, stored: &str, scale: LengthScale| {
        let unit = display_unit(stored, scale, units);
        format!("{} {}", short_number(unit.show(si)), unit.label)
    };
    let bit = &model.bit;
    let mut facts = Vec::new();
    if free("bit.rpm") && model.schedule.is_none() && model.autodriller.is_none() {
        facts.push(format!("{} RPM", short_number(bit.rpm)));
    }
    if free("bit.wob") {
        facts.push(format!("WOB0 {}", shown(bit.wob, "N", LengthScale::Geometry)));
    }
    if free("bit.amplitude") {
        facts.push(format!("a0 {}", shown(bit.amplitude, "m", LengthScale::Vibration)));
    }
    if free("shock_sub.stiffness") {
        facts.push(match &model.shock_sub {
            Some(sub) => format!("shock sub K {}", shown(sub.stiffness, "N/m", LengthScale::Geometry)),
            None => "no shock sub".into(),
        });
    }
    if free("bit.contact") && bit.contact == bitbounce_model::Contact::Unilateral {
        facts.push("unilateral contact".into());
    }
    for key in overridden.iter().filter(|k| free(k) && !DESCRIBED.contains(&k.as_str())) {
        facts.push(format!("{key} = {}", flat.get(key).map_or("absent", String::as_str)));
    }
    facts.join(", ")
}

/// The keys whose values are not the same in every config, in key order.
fn differing_keys(configs: &[BTreeMap<String, String>]) -> Vec<String> {
    let mut keys: Vec<&String> = configs.iter().flat_map(|c| c.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| configs.iter().any(|c| c.get(*k) != configs[0].get(*k)))
        .filter(|k| k.as_str() != "title")
        .cloned()
        .collect()
}

/// A TOML table as dotted keys (`string.sections.0.length`) and printed values.
pub(crate) fn flatten(table: &toml::Table) -> BTreeMap<String, String> {
    fn walk(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, String>) {
        let join = |key: &str| if prefix.is_empty() { key.to_owned() } else { format!("{prefix}.{key}") };
        match value {
            toml::Value::Table(t) => t.iter().for_each(|(k, v)| walk(&join(k), v, out)),
            toml::Value::Array(a) => a.iter().enumerate().for_each(|(i, v)| walk(&join(&i.to_string()), v, out)),
            toml::Value::String(s) => {
                out.insert(prefix.to_owned(), s.clone());
            }
            other => {
                out.insert(prefix.to_owned(), other.to_string());
            }
        }
    }
    let mut out = BTreeMap::new();
    for (key, value) in table {
        walk(key, value, &mut out);
    }
    out
}

/// The default output of `input`: its name with `.png`.
pub fn default_output(input: &Path) -> PathBuf {
    input.with_extension("png")
}
