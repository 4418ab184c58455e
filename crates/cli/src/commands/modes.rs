//! `bitbounce modes CONFIG [-n N] [--json]`: natural frequencies of the
//! undamped string with the bit held, the critical RPMs `60·f/lobes`, and
//! the same frequencies of the configured mesh beside them.

use crate::failure::{Classify, Failure};
use bitbounce_analytic::{discrete_natural_frequencies, natural_frequencies, EigenSolver, NaturalMode};
use bitbounce_model::{load_file, Model};
use bitbounce_store::{write_table, AttrValue, Column};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Continuum modes and the mesh's modes (same count, same order).
pub fn modes_of(model: &Model, count: usize) -> Result<(Vec<NaturalMode>, Vec<NaturalMode>), Failure> {
    let continuum = natural_frequencies(model, count).bad_input()?;
    let discrete =
        discrete_natural_frequencies(model, model.simulation.elements, count, EigenSolver::Auto).bad_input()?;
    Ok((continuum, discrete))
}

pub fn modes(
    config: &Path,
    overrides: &[String],
    count: usize,
    output: Option<PathBuf>,
    json: bool,
    overwrite: bool,
) -> Result<(), Failure> {
    if let Some(output) = &output {
        crate::output_file::check_output(output, &crate::output_file::config_inputs(config), overwrite)?;
    }
    let loaded = load_file(config, overrides).bad_input()?;
    let model = &loaded.model;
    // The mesh's eigenvalues need its arrays: the same guard as a run's.
    crate::prepare::check_memory(model)?;
    let (continuum, discrete) = modes_of(model, count)?;
    if let Some(output) = output {
        write_modes(&output, &loaded.resolved, model.bit.lobes, &continuum, &discrete, overwrite)?;
    }
    if json {
        let doc = modes_json(model, &continuum, &discrete);
        outln!("{}", serde_json::to_string_pretty(&doc).runtime()?);
    } else {
        outln!("{}: natural modes, bit held, undamped ({} lobes)", model.title, model.bit.lobes);
        print_modes(&continuum, &discrete, model.simulation.elements);
    }
    Ok(())
}

/// What `modes --json` prints (the Python package's `modes()` too).
pub fn modes_json(model: &Model, continuum: &[NaturalMode], discrete: &[NaturalMode]) -> serde_json::Value {
    let list: Vec<_> = continuum
        .iter()
        .zip(discrete)
        .enumerate()
        .map(|(i, (c, d))| {
            json!({
                "mode": i + 1, "frequency_hz": c.frequency, "angular_frequency_rad_s": c.angular_frequency,
                "critical_rpm": c.critical_rpm, "mesh_frequency_hz": d.frequency,
            })
        })
        .collect();
    json!({ "lobes": model.bit.lobes, "elements": model.simulation.elements, "modes": list })
}

/// `/modes/{frequency, critical_rpm, mesh_frequency}`, group attribute `lobes`.
fn write_modes(
    output: &Path,
    config: &str,
    lobes: u32,
    continuum: &[NaturalMode],
    discrete: &[NaturalMode],
    overwrite: bool,
) -> Result<(), Failure> {
    let column = |name: &str, units: &str, values: Vec<f64>| Column {
        path: format!("/modes/{name}"),
        units: units.into(),
        values,
    };
    let columns = [
        column("frequency", "Hz", continuum.iter().map(|m| m.frequency).collect()),
        column("critical_rpm", "rpm", continuum.iter().map(|m| m.critical_rpm).collect()),
        column("mesh_frequency", "Hz", discrete.iter().map(|m| m.frequency).collect()),
    ];
    let group_attrs = [
        ("/modes".to_string(), vec![("lobes".to_string(), AttrValue::U64(u64::from(lobes)))]),
        ("/".to_string(), vec![("kind".to_string(), AttrValue::Str("modes".into()))]),
    ];
    let root = crate::root_attributes(config);
    let writing = crate::interrupt::writing();
    write_table(output, &root, &columns, &group_attrs, overwrite)
        .map_err(|e| crate::output_file::store_failure(e, output))?;
    writing.done();
    Ok(())
}

/// The modes table (also printed by `check`).
pub fn print_modes(continuum: &[NaturalMode], discrete: &[NaturalMode], elements: usize) {
    outln!(
        "  {:>4} {:>12} {:>14} {:>13} {:>16} {:>10}",
        "mode",
        "f Hz",
        "ω rad/s",
        "critical RPM",
        format!("mesh f Hz ({elements})"),
        "mesh err"
    );
    for (i, (c, d)) in continuum.iter().zip(discrete).enumerate() {
        outln!(
            "  {:>4} {:>12.6} {:>14.5} {:>13.3} {:>16.6} {:>10.2e}",
            i + 1,
            c.frequency,
            c.angular_frequency,
            c.critical_rpm,
            d.frequency,
            (d.frequency - c.frequency) / c.frequency
        );
    }
}
