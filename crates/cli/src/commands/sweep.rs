//! `bitbounce sweep CONFIG --vary KEY=SPEC … [--analytic] [--threads N] -o OUT.h5`:
//! runs the cartesian product of the varied values in parallel, each case to
//! its steady state, and writes one HDF5 table (one row per case).

use crate::failure::{Classify, Failure};
use crate::sweep::onset::{onset_grid, onset_ratio, OnsetGrid, GRID_DOC, RATIO_DOC};
use crate::sweep::spec::{case_count, case_indices, case_overrides, parse_vary, Varied};
use crate::sweep::{load_cases, prepare_cases, run_case, CaseResult, SweepSettings, ANALYTIC_QUANTITIES, QUANTITIES};
use anyhow::anyhow;
use bitbounce_analytic::ResponsePoint;
use bitbounce_model::{load_file, Contact};
use bitbounce_store::{write_table_file, AttrValue, Column};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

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
}

pub fn sweep(request: SweepRequest<'_>) -> Result<(), Failure> {
    if request.vary.is_empty() {
        return Err(anyhow!("sweep needs at least one --vary KEY=SPEC")).bad_input();
    }
    let varied: Vec<Varied> = request.vary.iter().map(|v| parse_vary(v)).collect::<Result<_, _>>()?;
    let count = case_count(&varied)?;
    let base = load_file(request.config, request.overrides).bad_input()?;
    let max_duration = match &request.max_duration {
        None => base.model.simulation.duration,
        Some(text) => {
            let key = format!("--max-duration {text:?}");
            let q = bitbounce_model::units::parse_quantity(text).bad_input_with(&key)?;
            if q.dimension != bitbounce_model::units::Dimension::TIME || q.value <= 0.0 {
                return Err(anyhow!("{key}: expected a positive time, e.g. \"120 s\"")).bad_input();
            }
            q.value
        }
    };
    let tolerance = request.tolerance.unwrap_or(base.model.simulation.steady_tolerance);
    if !(tolerance > 0.0 && tolerance.is_finite()) {
        return Err(anyhow!("--tolerance {tolerance}: must be a positive number")).bad_input();
    }
    let settings = SweepSettings {
        max_duration,
        extend_to_decay: request.max_duration.is_none(),
        tolerance,
        analytic: request.analytic,
    };
    let case_sets: Vec<Vec<String>> = (0..count).map(|i| case_overrides(&varied, i)).collect();
    let prepared = prepare_cases(load_cases(request.config, request.overrides, &case_sets, &settings)?, &settings)?;
    // Refuse an unwritable output before hours of computing.
    check_writable(&request.output)?;

    let bar = progress_bar(count as u64, request.quiet);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(request.threads.unwrap_or(0))
        .build()
        .map_err(|e| anyhow!("cannot start {} threads: {e}", request.threads.unwrap_or(0)))
        .runtime()?;
    let results: Vec<CaseResult> = pool.install(|| {
        prepared
            .par_iter()
            .map(|case| {
                let result = run_case(case, &settings);
                bar.inc(1);
                result
            })
            .collect()
    });
    bar.finish_and_clear();

    // The linear lift-off onset, for unilateral sweeps or on request.
    let unilateral = prepared.iter().any(|p| p.model().bit.contact == Contact::Unilateral);
    let onset = (request.analytic || unilateral).then(|| {
        let ratios: Vec<f64> = prepared.iter().map(|p| onset_ratio(p.model())).collect();
        let text = std::fs::read_to_string(request.config).unwrap_or_default();
        let base_dir = request.config.parent().unwrap_or(Path::new(""));
        let origin = request.config.display().to_string();
        let grid = pool.install(|| onset_grid(&text, &origin, base_dir, request.overrides, &varied));
        Onset { ratios, grid }
    });

    // One varied rotary speed with --analytic: the analytic curve on a fine grid of its own.
    let dense = match varied.as_slice() {
        [v] if request.analytic && v.key == "bit.rpm" => {
            let (si, _) = v.si_values();
            let finite = si.iter().copied().filter(|x| x.is_finite());
            let (min, max) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
            crate::commands::analytic::dense_response(&base.model, min, max)
        }
        _ => None,
    };
    write_sweep(&request.output, &base.resolved, &varied, &results, onset.as_ref(), dense.as_deref())?;
    if !request.quiet {
        print_table(&varied, &results, onset.as_ref());
        println!("{count} cases → {}", request.output.display());
    }
    let failures: Vec<String> = results
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.failure.as_ref().map(|f| format!("case {i} ({}): {f}", case_sets[i].join(" "))))
        .collect();
    if !failures.is_empty() {
        return Err(anyhow!("{} of {count} cases failed (NaN in the table):\n{}", failures.len(), failures.join("\n")))
            .runtime();
    }
    Ok(())
}

fn check_writable(output: &Path) -> Result<(), Failure> {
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

/// One analytic quantity of a [`ResponsePoint`].
type Pick = fn(&ResponsePoint) -> f64;

/// Where a rotary-speed sweep with `--analytic` keeps its dense analytic curve.
pub const DENSE: &str = "/sweep/analytic/dense/";

/// The table: `/sweep/parameters/<key>`, `/sweep/<quantity>`, `/sweep/analytic/<quantity>`.
fn write_sweep(
    output: &Path,
    config: &str,
    varied: &[Varied],
    results: &[CaseResult],
    onset: Option<&Onset>,
    dense: Option<&[ResponsePoint]>,
) -> Result<(), Failure> {
    let mut columns = Vec::new();
    if let Some(points) = dense {
        // `/sweep/analytic/dense/bit.rpm` and the analytic quantities under their sweep names.
        columns.push(Column {
            path: format!("{DENSE}bit.rpm"),
            units: "rpm".into(),
            values: points.iter().map(|p| p.rpm).collect(),
        });
        let pick: [(&str, Pick); 7] = [
            ("amplitude_top", |p| p.amplitude_top),
            ("amplitude_collar_bottom", |p| p.amplitude_collar_bottom),
            ("wob_fluctuation", |p| p.wob_amplitude),
            ("hook_load_fluctuation", |p| p.hook_load_amplitude),
            ("hook_load_scenario1_fluctuation", |p| p.hook_load_scenario1_amplitude),
            ("hook_load_scenario2_fluctuation", |p| p.hook_load_scenario2_amplitude),
            ("acceleration_top", |p| p.acceleration_top),
        ];
        for ((name, value), (check, units)) in pick.iter().zip(ANALYTIC_QUANTITIES) {
            debug_assert_eq!(*name, check);
            columns.push(Column {
                path: format!("{DENSE}{name}"),
                units: units.to_string(),
                values: points.iter().map(value).collect(),
            });
        }
    }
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
    println!(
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
        println!(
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
