//! A sweep file's bounce quantities and the settings that shaped it.

use super::{bitbounce, config};
use bitbounce_store::{AttrValue, RunReader};

/// Seed Table 1 as printed, unilateral, on its resonance: it bounces.
const SETS: [&str; 2] = ["--set=bit.contact=unilateral", "--set=bit.rpm=101.94"];

/// The new quantities of a bouncing sweep equal the `/summary` of a `run`
/// of the same case (the same steps: a unilateral case runs its whole
/// `--max-duration`), exactly; the file records `--max-duration`,
/// `--tolerance`, the threads and each `--vary` as typed, the range's values
/// without float noise, and its config the duration the cases ran.
#[test]
fn sweep_quantities_and_settings_are_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.h5");
    bitbounce()
        .args(["sweep", "--quiet", "--threads", "2", "--tolerance", "0.002", "--max-duration", "3 s"])
        .args(["--vary", "bit.amplitude=0.1:0.3:0.1 in", "-o"])
        .arg(&sweep)
        .arg(config("seed-table1.toml"))
        .args(SETS)
        .assert()
        .success();
    let file = RunReader::open(&sweep).unwrap();
    let values = file.attribute_string("/sweep/parameters/bit.amplitude", "values").unwrap();
    assert_eq!(values, "0.1 in,0.2 in,0.3 in");
    assert_eq!(file.attribute_f64("/sweep", "max_duration").unwrap(), 3.0);
    assert_eq!(file.attribute_string("/sweep", "max_duration_given").unwrap(), "3 s");
    assert_eq!(file.attribute_f64("/sweep", "tolerance").unwrap(), 0.002);
    assert!(matches!(file.attribute("/sweep", "threads").unwrap(), AttrValue::U64(2)));
    assert_eq!(file.attribute_string("/sweep", "vary_given").unwrap(), "bit.amplitude=0.1:0.3:0.1 in");
    let stored: toml::Table = file.root_attribute("config").unwrap().parse().unwrap();
    assert_eq!(stored["simulation"]["duration"].as_str(), Some("3 s"), "{stored:?}");

    let read = |name: &str, units: &str| {
        let path = format!("/sweep/{name}");
        assert_eq!(file.units(&path).unwrap(), units, "{path}");
        file.series_f64(&path).unwrap()
    };
    let (peak, min) = (read("peak_wob", "N"), read("min_wob", "N"));
    let (impact, bounces) = (read("peak_contact_force", "N"), read("bounces_per_second", "1/s"));
    let (flight, hook) = (read("mean_flight_time", "s"), read("peak_hook_load", "N"));
    let accel = read("peak_bit_acceleration", "m/s^2");
    assert!(bounces[2] > 0.0 && flight[2] > 0.0 && impact[2] > 0.0, "{bounces:?} {flight:?} {impact:?}");

    // The 0.3 in case as a run of its own.
    let run = dir.path().join("run.h5");
    bitbounce()
        .args(["run", "--quiet", "--set", "bit.amplitude=0.3 in", "--set", "simulation.duration=3 s", "-o"])
        .arg(&run)
        .arg(config("seed-table1.toml"))
        .args(SETS)
        .assert()
        .success();
    let single = RunReader::open(&run).unwrap();
    let summary = |name: &str| single.attribute_f64("/summary", name).unwrap();
    assert_eq!(peak[2], summary("wob_max"));
    assert_eq!(min[2], summary("wob_min"));
    assert_eq!(hook[2], summary("hook_load_max"));
    assert_eq!(accel[2], summary("peak_acceleration_bit"));
    assert_eq!(bounces[2], summary("bounces_per_second"));
    // The events table: the largest landing force, the steady part's mean flight.
    let impacts = single.series_f64("/events/peak_impact_force").unwrap();
    assert_eq!(impact[2], impacts.iter().copied().filter(|f| f.is_finite()).fold(f64::NAN, f64::max));
    let (lift, durations) =
        (single.series_f64("/events/lift_off_time").unwrap(), single.series_f64("/events/flight_duration").unwrap());
    let from = summary("steady_part_from");
    let steady: Vec<f64> =
        lift.iter().zip(&durations).filter(|(t, d)| **t >= from && d.is_finite()).map(|(_, d)| *d).collect();
    let mean = steady.iter().sum::<f64>() / steady.len() as f64;
    assert!((flight[2] - mean).abs() <= 1e-12 * mean, "{} vs {mean}", flight[2]);
}
