//! `bitbounce sweep CONFIG --vary KEY=SPEC … [--analytic] [--threads N] -o OUT.h5`:
//! runs the cartesian product of the varied values in parallel, each case to
//! its steady state, and writes one HDF5 table (one row per case).

use crate::failure::{Classify, Failure};
use crate::sweep::cases::{check_cases, thread_count};
use crate::sweep::journal::{journal_path, Fingerprint, Journal};
use crate::sweep::onset::{onset_grid, OnsetGrid, GRID_DOC, RATIO_DOC};
use crate::sweep::spec::{case_count, case_indices, case_overrides, parse_vary, Varied};
use crate::sweep::{prepare_case, run_case, CaseResult, SweepBase, SweepSettings, ANALYTIC_QUANTITIES, QUANTITIES};
use anyhow::anyhow;
use bitbounce_model::load_file;
use bitbounce_store::{write_table_file, AttrValue, Column};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What the command line asked for.
pub struct SweepRequest<'a> {
    pub config: &'a Path,
    pub overrides: &'a [String],
    pub vary: &'a [String],
    pub output: PathBuf,
    pub analytic: bool,
    pub threads: Option<usize>,
    pub max_duration: Option<String>,
    pub tolerance: Option<f64>,
    pub quiet: bool,
    /// Continue an interrupted sweep from its journal.
    pub resume: bool,
}

pub fn sweep(request: SweepRequest<'_>) -> Result<(), Failure> {
    if request.vary.is_empty() {
        return Err(anyhow!("sweep needs at least one --vary KEY=SPEC")).bad_input();
    }
    let varied: Vec<Varied> = request.vary.iter().map(|v| parse_vary(v)).collect::<Result<_, _>>()?;
    check_distinct_keys(&varied)?;
    let count = case_count(&varied)?;
    // Refuse an unwritable output before hours of computing.
    check_writable(&request.output)?;
    let journal_path = journal_path(&request.output);
    if request.resume && !journal_path.exists() {
        return Err(anyhow!(
            "--resume: there is no journal {} of an interrupted sweep to resume",
            journal_path.display()
        ))
        .bad_input();
    }
    if !request.resume && journal_path.exists() {
        return Err(anyhow!(
            "{} is the journal of an interrupted sweep into {}: add --resume (with the same arguments) to run only its remaining cases, or remove it",
            journal_path.display(),
            request.output.display()
        ))
        .bad_input();
    }
    if request.threads == Some(0) {
        return Err(anyhow!("--threads 0: at least one thread is needed")).bad_input();
    }
    let base = load_file(request.config, request.overrides).bad_input()?;
    let max_duration = match &request.max_duration {
        None => base.model.simulation.duration,
        Some(text) => {
            let key = format!("--max-duration {text:?}");
            let q = bitbounce_model::units::parse_quantity(text).bad_input_with(&key)?;
            if q.dimension != bitbounce_model::units::Dimension::TIME || !(q.value > 0.0 && q.value.is_finite()) {
                return Err(anyhow!("{key}: expected a positive time, e.g. \"120 s\"")).bad_input();
            }
            q.value
        }
    };
    let tolerance = request.tolerance.unwrap_or(base.model.simulation.steady_tolerance);
    if !(tolerance > 0.0 && tolerance.is_finite()) {
        return Err(anyhow!("--tolerance {tolerance}: must be a positive number")).bad_input();
    }
    let settings = SweepSettings { max_duration, tolerance, analytic: request.analytic };
    let sweep_base = SweepBase::read(request.config, request.overrides)?;
    crate::interrupt::poll();

    // Every case checked before any runs, one at a time (nothing kept but
    // what the table needs): bad input fails first.
    let checked = check_cases(&sweep_base, &varied, &settings, count, request.threads)?;
    let threads = thread_count(request.threads, count, checked.case_memory);
    if let Some(note) = &threads.note {
        errln!("note: {note}");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.count)
        .build()
        .map_err(|e| anyhow!("cannot start {} threads: {e}", threads.count))
        .runtime()?;

    let fingerprint = fingerprint(&base.resolved, &request, &settings);
    let mut results: Vec<Option<CaseResult>> = vec![None; count];
    let journal = if request.resume {
        let (journal, rows) =
            Journal::resume(&journal_path, &fingerprint, count).map_err(|e| anyhow!("--resume: {e}")).bad_input()?;
        for (index, row) in rows {
            results[index] = Some(row);
        }
        journal
    } else {
        Journal::create(&journal_path, &fingerprint, count)
            .bad_input_with(format!("cannot create the sweep journal {}", journal_path.display()))?
    };
    let resumed = results.iter().filter(|r| r.is_some()).count();
    let journal = Mutex::new(journal);
    let journal_error: Mutex<Option<std::io::Error>> = Mutex::new(None);

    let bar = progress_bar(count as u64, request.quiet);
    bar.inc(resumed as u64);
    let interrupt = crate::interrupt::flag();
    pool.install(|| {
        results.par_iter_mut().enumerate().filter(|(_, slot)| slot.is_none()).for_each(|(index, slot)| {
            if crate::interrupt::raised() {
                return;
            }
            // Checked above: preparing again cannot fail but for memory.
            let row = match prepare_case(&sweep_base, &case_overrides(&varied, index), &settings) {
                Ok(prepared) => run_case(&prepared, &settings, interrupt),
                Err(failure) => Some(failed_case(&settings, failure.message())),
            };
            if let Some(row) = row {
                let mut journal = journal.lock().unwrap_or_else(|p| p.into_inner());
                if let Err(error) = journal.record(index, &row) {
                    journal_error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(error);
                }
                *slot = Some(row);
                bar.inc(1);
            }
        });
    });
    bar.finish_and_clear();
    let journal = journal.into_inner().unwrap_or_else(|p| p.into_inner());
    if let Some(error) = journal_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(anyhow!("cannot record finished cases in {}: {error}", journal.path().display())).runtime();
    }
    let finished = results.iter().filter(|r| r.is_some()).count();
    if finished < count {
        return Err(anyhow!(
            "{}: {finished} of {count} cases finished ({resumed} from before); they are kept in {} and `bitbounce sweep` with the same arguments and --resume runs the other {}",
            crate::interrupt::MESSAGE,
            journal.path().display(),
            count - finished
        ))
        .runtime();
    }
    let results: Vec<CaseResult> = results.into_iter().flatten().collect();

    // The linear lift-off onset, for unilateral sweeps or on request.
    let onset = (request.analytic || checked.unilateral).then(|| {
        let origin = request.config.display().to_string();
        let grid = pool.install(|| onset_grid(&sweep_base.text, &origin, &sweep_base.dir, request.overrides, &varied));
        Onset { ratios: checked.onset_ratios, grid }
    });

    write_sweep(&request.output, &base.resolved, &varied, &results, onset.as_ref())?;
    journal.remove().runtime()?;
    if !request.quiet {
        print_table(&varied, &results, onset.as_ref());
        outln!("{count} cases → {}", request.output.display());
    }
    let failures: Vec<String> = results
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            r.failure.as_ref().map(|f| format!("case {i} ({}): {f}", case_overrides(&varied, i).join(" ")))
        })
        .collect();
    if !failures.is_empty() {
        return Err(anyhow!("{} of {count} cases failed (NaN in the table):\n{}", failures.len(), failures.join("\n")))
            .runtime();
    }
    Ok(())
}

/// A case that could not be prepared when its turn came (memory): its row
/// is NaN with the reason.
fn failed_case(settings: &SweepSettings, why: String) -> CaseResult {
    CaseResult {
        time_domain: [f64::NAN; QUANTITIES.len()],
        analytic: settings.analytic.then_some([f64::NAN; ANALYTIC_QUANTITIES.len()]),
        failure: Some(why),
    }
}

/// The same key varied twice would run every case and fail at the end.
fn check_distinct_keys(varied: &[Varied]) -> Result<(), Failure> {
    for (i, v) in varied.iter().enumerate() {
        if varied[..i].iter().any(|w| w.key == v.key) {
            return Err(anyhow!("--vary {} is given twice; list all its values in one --vary", v.key)).bad_input();
        }
    }
    Ok(())
}

/// What the results depend on: a journal resumes only the same sweep.
fn fingerprint(resolved: &str, request: &SweepRequest<'_>, settings: &SweepSettings) -> Fingerprint {
    let vary = request.vary.join("\n");
    let max_duration = format!("{:016x}", settings.max_duration.to_bits());
    let tolerance = format!("{:016x}", settings.tolerance.to_bits());
    let analytic = settings.analytic.to_string();
    Fingerprint::of(&[
        ("version", env!("CARGO_PKG_VERSION")),
        ("config", resolved),
        ("--vary", &vary),
        ("--max-duration", &max_duration),
        ("--tolerance", &tolerance),
        ("--analytic", &analytic),
    ])
}

fn check_writable(output: &Path) -> Result<(), Failure> {
    if output.is_dir() {
        return Err(anyhow!("cannot write the output file {}: it is a directory", output.display())).bad_input();
    }
    let dir = output.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(anyhow!("cannot write the output file {}: {} is not a directory", output.display(), dir.display()))
            .bad_input();
    }
    Ok(())
}

fn progress_bar(count: u64, quiet: bool) -> ProgressBar {
    let visible = !quiet && std::io::stderr().is_terminal();
    let bar = ProgressBar::with_draw_target(
        Some(count),
        if visible { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() },
    );
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} cases  eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// The linear lift-off onset of a sweep: every case's ratio and, over two
/// parameters, the fine grid.
struct Onset {
    ratios: Vec<f64>,
    grid: Option<OnsetGrid>,
}

type Attrs = Vec<(String, Vec<(String, AttrValue)>)>;

/// `/sweep/analytic/liftoff_onset_ratio` and `/sweep/analytic/onset_grid/…`.
fn onset_columns(onset: &Onset, columns: &mut Vec<Column>, attrs: &mut Attrs) {
    let doc = |text: &str| ("doc".to_string(), AttrValue::Str(text.to_string()));
    let ratio_path = "/sweep/analytic/liftoff_onset_ratio".to_string();
    columns.push(Column { path: ratio_path.clone(), units: "1".into(), values: onset.ratios.clone() });
    attrs.push((ratio_path, vec![doc(RATIO_DOC)]));
    let Some(grid) = &onset.grid else { return };
    let root = "/sweep/analytic/onset_grid";
    let join = |f: fn(&crate::sweep::onset::GridAxis) -> String| grid.axes.iter().map(f).collect::<Vec<_>>().join(",");
    attrs.push((
        root.to_string(),
        vec![
            ("varied".to_string(), AttrValue::Str(join(|a| a.key.clone()))),
            ("shape".to_string(), AttrValue::Str(join(|a| a.values.len().to_string()))),
            ("refinement".to_string(), AttrValue::Str(join(|a| a.refinement.to_string()))),
            ("level".to_string(), AttrValue::F64(1.0)),
            doc(GRID_DOC),
        ],
    ));
    for axis in &grid.axes {
        let values = format!("{root}/parameters/{}", axis.key);
        columns.push(Column { path: values.clone(), units: axis.units.clone(), values: axis.values.clone() });
        attrs.push((values, vec![("key".to_string(), AttrValue::Str(axis.key.clone()))]));
        let cells = format!("{root}/cell_index/{}", axis.key);
        columns.push(Column { path: cells.clone(), units: "1".into(), values: axis.cells.clone() });
        attrs.push((cells, vec![("key".to_string(), AttrValue::Str(axis.key.clone()))]));
    }
    let ratio = format!("{root}/liftoff_onset_ratio");
    columns.push(Column { path: ratio.clone(), units: "1".into(), values: grid.ratio.clone() });
    attrs.push((ratio, vec![doc(RATIO_DOC)]));
}

/// The table: `/sweep/parameters/<key>`, `/sweep/<quantity>`, `/sweep/analytic/<quantity>`.
fn write_sweep(
    output: &Path,
    config: &str,
    varied: &[Varied],
    results: &[CaseResult],
    onset: Option<&Onset>,
) -> Result<(), Failure> {
    let mut columns = Vec::new();
    let count = results.len();
    for (k, v) in varied.iter().enumerate() {
        let (si, units) = v.si_values();
        let values = (0..count).map(|i| si[case_indices(varied, i)[k]]).collect();
        columns.push(Column { path: format!("/sweep/parameters/{}", v.key), units, values });
    }
    for (q, (name, units)) in QUANTITIES.iter().enumerate() {
        let values = results.iter().map(|r| r.time_domain[q]).collect();
        columns.push(Column { path: format!("/sweep/{name}"), units: units.to_string(), values });
    }
    if results.first().is_some_and(|r| r.analytic.is_some()) {
        for (q, (name, units)) in ANALYTIC_QUANTITIES.iter().enumerate() {
            let values = results.iter().map(|r| r.analytic.map_or(f64::NAN, |a| a[q])).collect();
            columns.push(Column { path: format!("/sweep/analytic/{name}"), units: units.to_string(), values });
        }
    }
    let mut group_attrs = vec![(
        "/sweep".to_string(),
        vec![
            ("varied".to_string(), AttrValue::Str(varied.iter().map(|v| v.key.as_str()).collect::<Vec<_>>().join(","))),
            (
                "shape".to_string(),
                AttrValue::Str(varied.iter().map(|v| v.values.len().to_string()).collect::<Vec<_>>().join(",")),
            ),
        ],
    )];
    for v in varied {
        group_attrs.push((
            format!("/sweep/parameters/{}", v.key),
            vec![
                ("key".to_string(), AttrValue::Str(v.key.clone())),
                ("values".to_string(), AttrValue::Str(v.values.join(","))),
            ],
        ));
    }
    if let Some(onset) = onset {
        onset_columns(onset, &mut columns, &mut group_attrs);
    }
    group_attrs.push(("/".to_string(), vec![("kind".to_string(), AttrValue::Str("sweep".into()))]));
    let root = crate::root_attributes(config);
    write_table_file(output, &root, &columns, &group_attrs)
        .bad_input_with(format!("cannot write the output file {}", output.display()))?;
    Ok(())
}

fn print_table(varied: &[Varied], results: &[CaseResult], onset: Option<&Onset>) {
    let keys: Vec<&str> = varied.iter().map(|v| v.key.as_str()).collect();
    outln!(
        "{}  {:>12} {:>12} {:>12} {:>10} {:>12} {:>8} {:>8}{}",
        keys.iter().map(|k| format!("{k:>16}")).collect::<Vec<_>>().join(" "),
        "top mm",
        "collar mm",
        "WOB ±kN",
        "WOB %",
        "hook ±kN",
        "lift-off",
        "settled",
        if onset.is_some() { format!(" {:>18}", "linear |ΔF|/WOB0") } else { String::new() }
    );
    for (i, r) in results.iter().enumerate() {
        let picks = case_indices(varied, i);
        let values: Vec<String> = varied.iter().zip(picks).map(|(v, p)| format!("{:>16}", v.values[p])).collect();
        let t = &r.time_domain;
        let ratio = onset.map_or(String::new(), |o| format!(" {:>18.4}", o.ratios[i]));
        outln!(
            "{}  {:>12.4} {:>12.4} {:>12.3} {:>10.1} {:>12.3} {:>8.3} {:>8}{ratio}",
            values.join(" "),
            t[0] * 1e3,
            t[1] * 1e3,
            t[3] / 1e3,
            t[4],
            t[5] / 1e3,
            t[10],
            if t[11] == 1.0 { "yes" } else { "NO" }
        );
    }
}
