//! `bitbounce run` writes the whole HDF5 layout of docs/contract.md.

use super::{bitbounce, config};
use bitbounce_store::RunReader;

#[test]
fn run_writes_every_dataset_of_the_layout_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seed.h5");
    let assert = bitbounce()
        .args(["run", "--quiet", "-o"])
        .arg(&out)
        .arg(config("seed-table1.toml"))
        .args(["--set", "simulation.duration=0.5 s", "--set", "simulation.elements=200", "--set", "bit.ramp=0 s"])
        .assert()
        .success();
    assert!(assert.get_output().stdout.is_empty(), "--quiet prints nothing");
    assert!(!dir.path().join("seed.h5.partial").exists());
    let file = RunReader::open(&out).unwrap();
    assert_eq!(file.root_attribute("status").unwrap(), "complete");
    assert_eq!(file.root_attribute("software").unwrap(), "bitbounce");
    assert_eq!(file.root_attribute("version").unwrap(), env!("CARGO_PKG_VERSION"));
    let config = file.root_attribute("config").unwrap();
    assert!(config.contains("duration = \"0.5 s\""), "resolved config holds the override: {config}");

    let mut expected = vec![
        ("/time", "s"),
        ("/forces/wob", "N"),
        ("/forces/hook_load", "N"),
        ("/forces/hook_load_scenario1", "N"),
        ("/forces/hook_load_scenario2", "N"),
        ("/bit/contact", "1"),
        ("/mesh/x", "m"),
    ];
    let probe_paths: Vec<(String, &str)> = ["top", "collar_bottom", "bit"]
        .iter()
        .flat_map(|p| {
            [("displacement", "m"), ("velocity", "m/s"), ("acceleration", "m/s^2")]
                .map(|(q, u)| (format!("/probes/{p}/{q}"), u))
        })
        .collect();
    expected.extend(probe_paths.iter().map(|(p, u)| (p.as_str(), *u)));
    let present = file.dataset_paths().unwrap();
    for (path, units) in &expected {
        assert!(present.iter().any(|p| p == path), "{path} missing from {present:?}");
        assert_eq!(file.units(path).unwrap(), *units, "{path}");
    }
    let time = file.series_f64("/time").unwrap();
    assert!(time.len() > 400 && time.len() < 600, "{} samples for 0.5 s at ~1 ms", time.len());
    assert_eq!(file.series_f64("/mesh/x").unwrap().len(), 201);
    assert_eq!(file.attribute_f64("/probes/collar_bottom/displacement", "depth").unwrap(), 254.0);
    // Bonded: the bit probe is the rock surface a0 sin(ωt), a0 = 1 in.
    let omega = 3.0 * 126.0 * std::f64::consts::TAU / 60.0;
    let bit = file.series_f64("/probes/bit/displacement").unwrap();
    for (t, s) in time.iter().zip(&bit) {
        assert!((s - 0.0254 * (omega * t).sin()).abs() < 1e-12);
    }
    // WOB = WOB0 − N(L): its mean over the run is near WOB0 = 150 kN.
    let wob_mean = file.attribute_f64("/summary", "wob_mean").unwrap();
    assert!((wob_mean - 150e3).abs() < 0.2 * 150e3, "{wob_mean}");
    assert_eq!(file.attribute_f64("/summary", "static_wob").unwrap(), 150e3);
}

#[test]
fn run_prints_a_summary_with_the_lift_off_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.h5");
    let assert = bitbounce()
        .args(["run", "-o"])
        .arg(&out)
        .arg(config("seed-table1-no-shock-sub.toml"))
        .args(["--set", "simulation.duration=1 s", "--set", "simulation.elements=200"])
        .assert()
        .success();
    let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    for needle in ["WOB", "hook load (deadline)", "peak acceleration", "lift-off"] {
        assert!(stdout.contains(needle), "{needle} missing in:\n{stdout}");
    }
    // Without a shock sub at resonance the linear WOB goes tensile (±100 % and more).
    assert!(stdout.contains("linear model invalid: the bit would lift off"), "{stdout}");
}
