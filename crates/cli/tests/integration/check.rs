//! `bitbounce check` reports the derived quantities and warns about the
//! static inconsistency of seed Table 1 as printed.

use super::{bitbounce, config};

#[test]
fn check_on_the_inch_reading_warns_about_negative_hook_load() {
    let assert = bitbounce().arg("check").arg(config("seed-table1.toml")).assert().success();
    let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    assert!(stdout.contains("warning: static WOB 150.0 kN exceeds the buoyed string weight 73.9 kN"), "{stdout}");
    assert!(stdout.contains("hook load HL0 -76.14 kN"), "{stdout}");
    assert!(stdout.contains("dt = "), "{stdout}");
}

#[test]
fn check_on_the_feet_reading_has_no_warning() {
    let assert = bitbounce().arg("check").arg(config("seed-table1-feet.toml")).assert().success();
    let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    assert!(!stdout.contains("warning"), "{stdout}");
}

#[test]
fn check_json_is_machine_readable() {
    let assert = bitbounce().args(["check", "--json"]).arg(config("seed-table1-feet.toml")).assert().success();
    let json: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    let hook_load = json["static"]["hook_load_n"].as_f64().unwrap();
    assert!((hook_load - 736_332.0).abs() < 1.0, "{hook_load}");
    let a = json["sections"][0]["wave_speed_m_s"].as_f64().unwrap();
    // a = √(E/ρ) = √(3e7 psi / 7801.43 kg/m³) = √(2.0684e11 / 7801.43) = 5149.1 m/s.
    assert!((a - 5149.1).abs() < 0.1, "{a}");
    assert_eq!(json["sections"][1]["elements"].as_u64(), Some(60));
}
