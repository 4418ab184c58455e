//! `bitbounce analytic` and `bitbounce modes`: the frequency-domain side.

use super::{bitbounce, config};
use bitbounce_store::RunReader;

#[test]
fn analytic_writes_the_frequency_response_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fr.h5");
    let json_run = bitbounce()
        .args(["analytic", "--rpm", "60:200:10", "--json", "-o"])
        .arg(&out)
        .arg(config("seed-table1.toml"))
        .assert()
        .success();
    let points: serde_json::Value = serde_json::from_slice(&json_run.get_output().stdout).unwrap();
    let points = points.as_array().unwrap();
    assert_eq!(points.len(), 15);
    let file = RunReader::open(&out).unwrap();
    let expected = [
        ("rpm", "rpm"),
        ("frequency", "Hz"),
        ("amplitude_top", "m"),
        ("amplitude_collar_bottom", "m"),
        ("wob_amplitude", "N"),
        ("hook_load_amplitude", "N"),
        ("acceleration_top", "m/s^2"),
    ];
    for (name, units) in expected {
        let path = format!("/frequency_response/{name}");
        assert_eq!(file.units(&path).unwrap(), units, "{path}");
        let values = file.series_f64(&path).unwrap();
        assert_eq!(values.len(), 15);
        // serde_json's default float parsing may be one ulp off.
        for (value, point) in values.iter().zip(points) {
            let printed = point[name].as_f64().unwrap();
            assert!((value - printed).abs() <= 4.0 * f64::EPSILON * printed.abs(), "{path}: {value} vs {printed}");
        }
    }
    // f = lobes · RPM / 60 with 3 lobes.
    assert_eq!(file.series_f64("/frequency_response/frequency").unwrap()[0], 3.0);
}

#[test]
fn bad_rpm_ranges_exit_2_with_the_expected_form() {
    for range in ["200:60:1", "60:200:0", "60:200:-5", "sixty", "1:2"] {
        let assert = bitbounce().args(["analytic", "--rpm", range]).arg(config("seed-table1.toml")).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains("A:B:STEP"), "{range}: {stderr}");
    }
}

/// RPM = 0 is the static limit: finite amplitudes, no division by zero.
#[test]
fn zero_rpm_is_the_static_limit() {
    let assert =
        bitbounce().args(["analytic", "--rpm", "0", "--json"]).arg(config("seed-table1.toml")).assert().success();
    let points: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    // Series springs rig k, string k_s = 1/Σ(l/EA), shock sub K: U(0) = a0·(1/k)/(1/K + 1/k_s + 1/k).
    let (e, a0) = (3e7 * 4.448_221_615_260_5 / 6.4516e-4, 0.0254);
    let flexibility = 238.76 / (e * 5.87 * 6.4516e-4) + 15.24 / (e * 29.6 * 6.4516e-4);
    let (k, big_k) = (6.5e4 * 4.448_221_615_260_5 / 0.0254, 4e4 * 4.448_221_615_260_5 / 0.0254);
    let expected = a0 * (1.0 / k) / (1.0 / big_k + flexibility + 1.0 / k);
    let top = points[0]["amplitude_top"].as_f64().unwrap();
    assert!((top - expected).abs() < 1e-9 * expected, "{top} vs {expected}");
}

#[test]
fn modes_json_lists_critical_speeds() {
    let assert = bitbounce()
        .args(["modes", "-n", "3", "--json"])
        .arg(config("seed-table1-no-shock-sub.toml"))
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    // Seed Table 1 as printed, no shock sub, 3 lobes: first resonance near 122 RPM.
    let critical = modes[0]["critical_rpm"].as_f64().unwrap();
    assert!((critical - 122.06).abs() < 0.01, "{critical}");
    let f = modes[0]["frequency_hz"].as_f64().unwrap();
    assert!((critical - 60.0 * f / 3.0).abs() < 1e-9);
}
