//! The pass over a sweep's cases before any runs (each loaded, checked and
//! prepared, one at a time, keeping only what the table needs) and how many
//! worker threads the sweep gets.

use super::onset::onset_ratio;
use super::spec::{case_overrides, Varied};
use super::{check_loaded_case, load_case, SweepBase, SweepSettings};
use crate::failure::{Classify, Failure};
use crate::prepare::stepper_memory;
use anyhow::anyhow;
use bitbounce_model::Contact;
use rayon::prelude::*;
use std::sync::Mutex;

/// What the first pass over the cases learnt.
pub struct Checked {
    /// The largest case's stepper memory, bytes.
    pub case_memory: u128,
    pub unilateral: bool,
    /// The linear lift-off onset ratio of each case.
    pub onset_ratios: Vec<f64>,
}

/// Loads and prepares every case of `cases` (a shard's, or all) (config, overrides, memory guard, mesh,
/// plan, an implicit case's factorisation) in parallel on the cores, keeping
/// only what the table needs. Cases too large to be prepared side by side
/// are prepared one at a time.
pub fn check_cases(
    base: &SweepBase<'_>,
    varied: &[Varied],
    settings: &SweepSettings,
    cases: std::ops::Range<usize>,
    threads: Option<usize>,
) -> Result<Checked, Failure> {
    let count = cases.len();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let available = crate::prepare::available_memory().unwrap_or(8 << 30);
    static LARGE_CASE: Mutex<()> = Mutex::new(());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(cores).min(cores).min(count).max(1))
        .build()
        .map_err(|e| anyhow!("cannot start threads: {e}"))
        .runtime()?;
    let loaded: Result<Vec<(u128, bool, f64)>, Failure> = pool.install(|| {
        cases
            .into_par_iter()
            .map(|index| {
                if crate::interrupt::raised() {
                    return Err(anyhow!("{}; nothing was written", crate::interrupt::MESSAGE)).runtime();
                }
                let case = case_overrides(varied, index);
                let loaded = load_case(base, &case, settings)?;
                let model = &loaded.model;
                let checked = (stepper_memory(model), model.bit.contact == Contact::Unilateral, onset_ratio(model));
                let _alone = (checked.0 * cores as u128 > u128::from(available))
                    .then(|| LARGE_CASE.lock().unwrap_or_else(|p| p.into_inner()));
                check_loaded_case(loaded, &case)?;
                Ok(checked)
            })
            .collect()
    });
    let loaded = loaded?;
    Ok(Checked {
        case_memory: loaded.iter().map(|c| c.0).max().unwrap_or(0),
        unilateral: loaded.iter().any(|c| c.1),
        onset_ratios: loaded.into_iter().map(|c| c.2).collect(),
    })
}

/// How many worker threads, and why fewer than asked.
pub struct Threads {
    pub count: usize,
    pub note: Option<String>,
}

/// `--threads` (default: one per core) capped to the cases, the cores and
/// the memory for that many cases at once.
pub fn thread_count(requested: Option<usize>, cases: usize, case_memory: u128) -> Threads {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let available = crate::prepare::available_memory().unwrap_or(8 << 30);
    let by_memory =
        u128::from(available).checked_div(case_memory).map_or(usize::MAX, |n| n.clamp(1, usize::MAX as u128) as usize);
    let wanted = requested.unwrap_or(cores);
    let count = wanted.min(cores).min(cases).min(by_memory).max(1);
    // Said only when asked for more than can run (the default is the cores).
    let note = (requested.is_some() && count < wanted).then(|| {
        let mut limits = Vec::new();
        if cases < wanted {
            limits.push(format!("{cases} cases"));
        }
        if cores < wanted {
            limits.push(format!("{cores} cores"));
        }
        if by_memory < wanted.min(cores).min(cases) {
            limits.push(format!(
                "memory for {by_memory} cases at once ({:.1} GiB each, {:.1} GiB available)",
                case_memory as f64 / f64::from(1u32 << 30),
                available as f64 / f64::from(1u32 << 30)
            ));
        }
        format!("{count} worker threads instead of {wanted}: the sweep has {}", limits.join(", "))
    });
    Threads { count, note }
}
