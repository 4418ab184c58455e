//! `bitbounce modes CONFIG [-n N] [--json]`: natural frequencies of the
//! undamped string with the bit held, the critical RPMs `60·f/lobes`, and
//! the same frequencies of the configured mesh beside them.

use crate::failure::{Classify, Failure};
use bitbounce_analytic::{discrete_natural_frequencies, natural_frequencies, EigenSolver, NaturalMode};
use bitbounce_model::{load_file, Model};
use serde_json::json;
use std::path::Path;

/// Continuum modes and the mesh's modes (same count, same order).
pub fn modes_of(model: &Model, count: usize) -> Result<(Vec<NaturalMode>, Vec<NaturalMode>), Failure> {
    let continuum = natural_frequencies(model, count).bad_input()?;
    let discrete =
        discrete_natural_frequencies(model, model.simulation.elements, count, EigenSolver::Auto).bad_input()?;
    Ok((continuum, discrete))
}

pub fn modes(config: &Path, overrides: &[String], count: usize, json: bool) -> Result<(), Failure> {
    let loaded = load_file(config, overrides).bad_input()?;
    let model = &loaded.model;
    let (continuum, discrete) = modes_of(model, count)?;
    if json {
        let list: Vec<_> = continuum
            .iter()
            .zip(&discrete)
            .enumerate()
            .map(|(i, (c, d))| {
                json!({
                    "mode": i + 1, "frequency_hz": c.frequency, "angular_frequency_rad_s": c.angular_frequency,
                    "critical_rpm": c.critical_rpm, "mesh_frequency_hz": d.frequency,
                })
            })
            .collect();
        let doc = json!({ "lobes": model.bit.lobes, "elements": model.simulation.elements, "modes": list });
        println!("{}", serde_json::to_string_pretty(&doc).runtime()?);
    } else {
        println!("{}: natural modes, bit held, undamped ({} lobes)", model.title, model.bit.lobes);
        print_modes(&continuum, &discrete, model.simulation.elements);
    }
    Ok(())
}

/// The modes table (also printed by `check`).
pub fn print_modes(continuum: &[NaturalMode], discrete: &[NaturalMode], elements: usize) {
    println!(
        "  {:>4} {:>12} {:>14} {:>13} {:>16} {:>10}",
        "mode",
        "f Hz",
        "ω rad/s",
        "critical RPM",
        format!("mesh f Hz ({elements})"),
        "mesh err"
    );
    for (i, (c, d)) in continuum.iter().zip(discrete).enumerate() {
        println!(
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
