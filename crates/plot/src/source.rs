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

/// A caption's subject: `title` when nothing was `overridden` or `varied`
/// (followed by the `simulation.*` keys set, when only those were); else
/// the run's actual values — RPM (unless varied or scheduled), WOB0,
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
    let value_of = |key: &str| flat.get(key).map_or("absent", String::as_str).replace(' ', "\u{a0}");
    if let (Some(title), true) = (title, varied.is_empty()) {
        // Numerics (`simulation.*`: duration, mesh, step) leave the case the title describes.
        if overridden.iter().all(|k| k.starts_with("simulation.")) {
            let set: Vec<String> = overridden.iter().map(|k| format!("{k}\u{a0}=\u{a0}{}", value_of(k))).collect();
            return if set.is_empty() { title.to_owned() } else { format!("{title}; set {}", set.join(", ")) };
        }
    }
    let free = |key: &str| !varied.iter().any(|v| v == key);
    // No-break spaces (U+00A0) keep a number with its unit, and a key with
    // its value, on one line of a wrapped caption.
    let shown = |si: f64, stored: &str, scale: LengthScale| {
        let unit = display_unit(stored, scale, units);
        format!("{}\u{a0}{}", short_number(unit.show(si)), unit.label)
    };
    let bit = &model.bit;
    let mut facts = Vec::new();
    if free("bit.rpm") && model.schedule.is_none() && model.autodriller.is_none() {
        facts.push(format!("{}\u{a0}RPM", short_number(bit.rpm)));
    }
    if free("bit.wob") {
        facts.push(format!("WOB0\u{a0}{}", shown(bit.wob, "N", LengthScale::Geometry)));
    }
    // The RGD law cuts the rock itself: no prescribed surface (a0) to name.
    let rgd = matches!(bit.model, bitbounce_model::BitModel::Rgd(_));
    if rgd {
        facts.push("RGD bit–rock law".into());
    } else if free("bit.amplitude") {
        facts.push(format!("a0\u{a0}{}", shown(bit.amplitude, "m", LengthScale::Vibration)));
    }
    if rgd && model.shock_sub.is_none() {
        // Nothing to say: the RGD string has no shock sub unless it names one.
    } else if free("shock_sub.stiffness") {
        facts.push(match &model.shock_sub {
            Some(sub) => format!("shock sub K {}", shown(sub.stiffness, "N/m", LengthScale::Geometry)),
            None => "no shock sub".into(),
        });
    }
    if free("bit.contact") && bit.contact == bitbounce_model::Contact::Unilateral {
        facts.push("unilateral contact".into());
    }
    for key in overridden.iter().filter(|k| free(k) && !DESCRIBED.contains(&k.as_str())) {
        facts.push(format!("{key}\u{a0}=\u{a0}{}", value_of(key)));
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

#[cfg(test)]
mod caption_tests {
    use super::{describe_run, flatten};
    use crate::units::UnitSystem;

    const CONFIG: &str = r#"title = "Drill-off at 120 RPM"
[string]
youngs_modulus = "200 GPa"
density = "7800 kg/m^3"
[[string.sections]]
length = "1000 m"
area = "40 cm^2"
[rig]
mass = "5000 kg"
stiffness = "1e7 N/m"
[shock_sub]
stiffness = "40000 lbf/in"
[bit]
rpm = 120
amplitude = "1 in"
wob = "150 kN"
[simulation]
duration = "1 s"
"#;

    /// The caption subject of CONFIG with `sets` applied and `varied` keys.
    fn subject(sets: &[&str], varied: &[&str], units: UnitSystem) -> String {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let loaded = bitbounce_model::load_str(CONFIG, "t.toml", &sets).unwrap();
        let table: toml::Table = loaded.resolved.parse().unwrap();
        let overridden = bitbounce_model::overridden_keys(&loaded.resolved);
        let varied: Vec<String> = varied.iter().map(|s| s.to_string()).collect();
        let title = table.get("title").and_then(|t| t.as_str());
        describe_run(title, &overridden, &varied, &loaded.model, &flatten(&table), units).replace('\u{a0}', " ")
    }

    #[test]
    fn the_title_stands_when_nothing_was_changed() {
        assert_eq!(subject(&[], &[], UnitSystem::Si), "Drill-off at 120 RPM");
        let numerics = subject(&["simulation.duration=3 s"], &[], UnitSystem::Si);
        assert_eq!(numerics, "Drill-off at 120 RPM; set simulation.duration = 3 s");
    }

    #[test]
    fn a_set_rpm_run_is_captioned_with_its_own_rpm() {
        let text = subject(&["bit.rpm=140"], &[], UnitSystem::Si);
        assert!(!text.contains("120"), "{text}");
        // 40000 lbf/in = 40000 × 4.4482216 / 0.0254 N/m = 7005.07 kN/m.
        assert_eq!(text, "140 RPM, WOB0 150 kN, a0 25.4 mm, shock sub K 7005 kN/m");
        let field = subject(&["bit.rpm=140", "rig.mass=6000 kg"], &[], UnitSystem::Field);
        // 150 kN / 4448.2216 N per klbf = 33.72 klbf.
        assert_eq!(field, "140 RPM, WOB0 33.72 klbf, a0 1 in, shock sub K 40000 lbf/in, rig.mass = 6000 kg");
        let rigid = subject(&["shock_sub.stiffness=rigid", "bit.contact=unilateral"], &[], UnitSystem::Si);
        assert_eq!(rigid, "120 RPM, WOB0 150 kN, a0 25.4 mm, no shock sub, unilateral contact");
    }

    #[test]
    fn varied_keys_are_left_to_the_axes() {
        let text = subject(&[], &["bit.rpm", "bit.amplitude"], UnitSystem::Si);
        assert_eq!(text, "WOB0 150 kN, shock sub K 7005 kN/m");
    }
}
