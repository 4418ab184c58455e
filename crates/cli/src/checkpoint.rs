//! Checkpoints of a run and where a run starts from: when a checkpoint is
//! due (`simulation.checkpoint_interval` or once a minute of wall time),
//! what it holds (the stepper's and the recorder's state, the samples in
//! the file, the resolved config), and the checks that let a run continue
//! from one — the config must be the checkpoint's but for the keys a
//! continuation may change, and a run started from another run's end state
//! must have its string, mesh and scheme.

use crate::prepare::Prepared;
use anyhow::{anyhow, Context};
use bitbounce_model::Checkpoints;
use bitbounce_state::StateRecord;
use bitbounce_store::{AttrValue, Checkpoint, StoreError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Version of the saved state's layout; a checkpoint of another is refused.
pub const STATE_FORMAT: u64 = 1;

/// Wall time between checkpoints when `simulation.checkpoint_interval` is
/// not given: a crash loses at most about this much computing, and a run
/// shorter than it writes none.
pub const AUTO_WALL_INTERVAL: Duration = Duration::from_secs(60);

/// Keys a resumed run may change: how long it runs (a continuation) and how
/// often it saves itself.
pub const RESUMABLE_KEYS: [&str; 2] = ["simulation.duration", "simulation.checkpoint_interval"];

/// Where a simulation starts.
#[derive(Debug, Clone, Copy)]
pub enum Start<'a> {
    /// At rest at static equilibrium, t = 0.
    Rest,
    /// Exactly where a checkpoint (or a finished run's end) stood: stepper,
    /// recorder and file.
    Resume(&'a StateRecord),
    /// From another run's end state: its stepper (string state and clock),
    /// with fresh statistics.
    Initial(&'a StateRecord),
}

/// When a run saves its state, and where.
pub struct Checkpointer {
    output: PathBuf,
    /// Root attributes of every checkpoint (software, config, format).
    attributes: Vec<(String, AttrValue)>,
    /// Simulated interval in steps, or a wall-clock interval.
    every_steps: Option<u64>,
    wall: Option<Duration>,
    last: Instant,
    /// The level and time of the newest checkpoint written.
    pub written: Option<(u64, f64)>,
}

impl Checkpointer {
    /// The checkpoints of `prepared` writing `output`; `None` when
    /// `simulation.checkpoint_interval = "off"`.
    pub fn of(prepared: &Prepared, output: &Path) -> Option<Self> {
        let (every_steps, wall) = match prepared.model().simulation.checkpoints {
            Checkpoints::Off => return None,
            Checkpoints::Auto => (None, Some(AUTO_WALL_INTERVAL)),
            Checkpoints::Every(interval) => (Some(((interval / prepared.plan.dt).round() as u64).max(1)), None),
        };
        let mut attributes = crate::root_attribute_list(&prepared.config.resolved);
        attributes.push(("kind".into(), AttrValue::Str("checkpoint".into())));
        attributes.push(("state_format".into(), AttrValue::U64(STATE_FORMAT)));
        attributes.push(("fingerprint".into(), AttrValue::Str(fingerprint(&prepared.config.resolved))));
        Some(Checkpointer {
            output: output.to_path_buf(),
            attributes,
            every_steps,
            wall,
            last: Instant::now(),
            written: None,
        })
    }

    /// The next level at which a checkpoint is due after `level` by the
    /// simulated interval (`u64::MAX` without one).
    pub fn next_level(&self, level: u64) -> u64 {
        self.every_steps.map_or(u64::MAX, |every| (level / every + 1) * every)
    }

    /// Whether the wall-clock interval has passed since the last one.
    pub fn wall_due(&self) -> bool {
        self.wall.is_some_and(|wall| self.last.elapsed() >= wall)
    }

    /// Writes the checkpoint of `record` at `level` (time `time`, s)
    /// atomically beside the output.
    pub fn save(&mut self, record: &StateRecord, level: u64, time: f64) -> Result<PathBuf, StoreError> {
        let mut attributes = self.attributes.clone();
        attributes.push(("step".into(), AttrValue::U64(level)));
        attributes.push(("time".into(), AttrValue::F64(time)));
        let path = bitbounce_store::write_checkpoint(&self.output, &attributes, record)?;
        self.last = Instant::now();
        self.written = Some((level, time));
        Ok(path)
    }
}

/// The resolved config as dotted keys → TOML values (`string.sections.0.length`).
pub fn flatten_config(resolved: &str) -> anyhow::Result<BTreeMap<String, String>> {
    let table: toml::Table = resolved.parse().context("the stored config is not TOML")?;
    let mut keys = BTreeMap::new();
    fn walk(prefix: &str, value: &toml::Value, keys: &mut BTreeMap<String, String>) {
        let join = |key: &str| if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") };
        match value {
            toml::Value::Table(table) => table.iter().for_each(|(k, v)| walk(&join(k), v, keys)),
            toml::Value::Array(items) if items.iter().any(|v| v.is_table()) => {
                items.iter().enumerate().for_each(|(i, v)| walk(&join(&i.to_string()), v, keys))
            }
            other => {
                keys.insert(prefix.to_string(), other.to_string());
            }
        }
    }
    walk("", &toml::Value::Table(table), &mut keys);
    Ok(keys)
}

/// A short hash of the resolved config (FNV-1a over its sorted keys), to tell configs apart at a glance.
pub fn fingerprint(resolved: &str) -> String {
    let keys = flatten_config(resolved).unwrap_or_default();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for (key, value) in keys.iter().filter(|(k, _)| !RESUMABLE_KEYS.contains(&k.as_str())) {
        for byte in key.bytes().chain([b'=']).chain(value.bytes()).chain([b'\n']) {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{hash:016x}")
}

/// The keys whose values differ between two resolved configs and for which
/// `counts(key)` holds, as "`key` = A in FILE, B here" sentences.
pub fn differences(
    saved: &str,
    here: &str,
    origin: &Path,
    counts: impl Fn(&str) -> bool,
) -> anyhow::Result<Vec<String>> {
    let (saved, here) = (flatten_config(saved)?, flatten_config(here)?);
    let keys: std::collections::BTreeSet<&String> = saved.keys().chain(here.keys()).collect();
    let absent = "(absent)".to_string();
    Ok(keys
        .into_iter()
        .filter(|key| counts(key))
        .filter_map(|key| {
            let (a, b) = (saved.get(key).unwrap_or(&absent), here.get(key).unwrap_or(&absent));
            (a != b).then(|| format!("`{key}` = {a} in {}, {b} here", origin.display()))
        })
        .collect())
}

/// Checks that a saved state can be continued by this config: the same
/// format and every key the same but [`RESUMABLE_KEYS`].
pub fn check_resumable(saved: &Checkpoint, prepared: &Prepared) -> anyhow::Result<()> {
    check_format(saved)?;
    let config = saved.string("config").ok_or_else(|| anyhow!("{} holds no config", saved.path.display()))?;
    let differ = differences(config, &prepared.config.resolved, &saved.path, |key| !RESUMABLE_KEYS.contains(&key))?;
    if !differ.is_empty() {
        return Err(anyhow!(
            "the config differs from the one {} was run with (fingerprint {} there, {} here): {}; only {} may change when resuming",
            saved.path.display(),
            saved.string("fingerprint").map_or_else(|| fingerprint(config), str::to_string),
            fingerprint(&prepared.config.resolved),
            differ.join("; "),
            RESUMABLE_KEYS.join(" and ")
        ));
    }
    Ok(())
}

/// Keys that fix the shape and meaning of a stepper's state: the string
/// (and so the mesh), the element count, the scheme and its step, the
/// bottom (shock sub or not) and the contact (bonded, or a bit body that may
/// drill).
fn shapes_state(key: &str) -> bool {
    key.starts_with("string.")
        || matches!(
            key,
            "simulation.elements" | "simulation.scheme" | "simulation.courant" | "simulation.time_step" | "bit.contact"
        )
}

/// Checks that another run's end state fits this config: same string,
/// mesh, scheme and step, same kind of bottom and contact.
pub fn check_initial_state(saved: &Checkpoint, prepared: &Prepared) -> anyhow::Result<()> {
    check_format(saved)?;
    let config = saved.string("config").ok_or_else(|| anyhow!("{} holds no config", saved.path.display()))?;
    let mut differ = differences(config, &prepared.config.resolved, &saved.path, shapes_state)?;
    let (old, new) = (flatten_config(config)?, flatten_config(&prepared.config.resolved)?);
    let has = |keys: &BTreeMap<String, String>, prefix: &str| keys.keys().any(|k| k.starts_with(prefix));
    for (table, what) in [("shock_sub.", "a shock sub"), ("rop.", "[rop] (a drilling bit)")] {
        if has(&old, table) != has(&new, table) {
            let (a, b) = if has(&old, table) { ("has", "has not") } else { ("has not", "has") };
            differ.push(format!("{} {a} {what}, this config {b}", saved.path.display()));
        }
    }
    if !differ.is_empty() {
        return Err(anyhow!(
            "{}'s end state does not fit this run: {}; an initial state needs the same string, mesh, scheme and step, bottom and contact",
            saved.path.display(),
            differ.join("; ")
        ));
    }
    Ok(())
}

fn check_format(saved: &Checkpoint) -> anyhow::Result<()> {
    match saved.u64("state_format") {
        Some(STATE_FORMAT) => Ok(()),
        Some(other) => Err(anyhow!(
            "{} holds a state of format {other}; this bitbounce reads format {STATE_FORMAT}",
            saved.path.display()
        )),
        None => Err(anyhow!("{} holds no saved state (no attribute state_format)", saved.path.display())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_name_the_key() {
        let a = "[bit]\nrpm = 100\n[[string.sections]]\nlength = \"10 m\"\n";
        let b = "[bit]\nrpm = 110\n[[string.sections]]\nlength = \"10 m\"\n";
        let differ = differences(a, b, Path::new("old.h5"), |_| true).unwrap();
        assert_eq!(differ, vec!["`bit.rpm` = 100 in old.h5, 110 here".to_string()]);
        assert_ne!(fingerprint(a), fingerprint(b));
        let c = "[bit]\nrpm = 100\n[[string.sections]]\nlength = \"11 m\"\n";
        let differ = differences(a, c, Path::new("old.h5"), shapes_state).unwrap();
        assert_eq!(differ.len(), 1, "{differ:?}");
        assert!(differ[0].contains("string.sections.0.length"), "{differ:?}");
    }
}
