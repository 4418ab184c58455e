//! `--units si|field` and `BITBOUNCE_UNITS` on the commands that print
//! quantities: values against hand conversions of the SI output, JSON keys
//! carrying their unit, bad values exiting 2 naming their source.

use super::{bitbounce, config};

const LBF: f64 = 0.453_592_37 * 9.806_65;

fn check_json(units: &[&str], env: Option<&str>) -> serde_json::Value {
    let mut command = bitbounce();
    command.arg("check").arg(config("seed-table1-feet.toml")).arg("--json").args(units);
    command.env_remove("BITBOUNCE_UNITS");
    if let Some(value) = env {
        command.env("BITBOUNCE_UNITS", value);
    }
    let output = command.assert().success();
    serde_json::from_slice(&output.get_output().stdout).expect("JSON")
}

/// Field JSON is the SI JSON converted by the exact definitions (lbf =
/// 0.45359237 kg × 9.80665 m/s², ft = 0.3048 m, in = 0.0254 m): 1e-12.
#[test]
fn check_json_in_field_units_is_the_si_json_converted() {
    let si = check_json(&[], None);
    let field = check_json(&["--units", "field"], None);
    assert_eq!((si["units"].as_str(), field["units"].as_str()), (Some("si"), Some("field")));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"));
    assert!(close(f(&field["static"]["wob_klbf"]), f(&si["static"]["wob_n"]) / (1e3 * LBF)));
    assert!(close(f(&field["static"]["hook_load_klbf"]), f(&si["static"]["hook_load_n"]) / (1e3 * LBF)));
    assert!(close(f(&field["string_length_ft"]), f(&si["string_length_m"]) / 0.3048));
    let (s, t) = (&si["sections"][0], &field["sections"][0]);
    assert!(close(f(&t["length_ft"]), 9400.0), "{t}");
    assert!(close(f(&t["area_in2"]), f(&s["area_m2"]) / 0.0254f64.powi(2)));
    assert!(close(f(&t["mass_per_length_lb_ft"]), f(&s["mass_per_length_kg_m"]) * 0.3048 / 0.453_592_37));
    assert!(close(f(&t["buoyed_weight_klbf"]), f(&s["buoyed_weight_n"]) / (1e3 * LBF)));
    assert!(t.get("length_m").is_none() && s.get("length_ft").is_none());
    // The environment gives the default; the flag wins over it.
    assert_eq!(check_json(&[], Some("field"))["units"], "field");
    assert_eq!(check_json(&["--units", "si"], Some("field"))["units"], "si");
}

#[test]
fn check_text_follows_the_units_and_prints_weights_in_both() {
    let run = |units: &str| {
        let output = bitbounce()
            .env_remove("BITBOUNCE_UNITS")
            .arg("check")
            .arg(config("seed-table1-feet.toml"))
            .args(["--units", units])
            .assert()
            .success();
        String::from_utf8_lossy(&output.get_output().stdout).to_string()
    };
    let field = run("field");
    assert!(field.contains("string: 10000.00 ft in 2 sections"), "{field}");
    assert!(field.contains("length (ft)") && field.contains("klbf"), "{field}");
    let si = run("si");
    assert!(si.contains("string: 3048.00 m in 2 sections") && si.contains("kN"), "{si}");
    for text in [&field, &si] {
        assert!(
            text.contains("weights (SI and field)") && text.contains("lb/ft)") && text.contains("kg/m ("),
            "{text}"
        );
    }
}

#[test]
fn a_bad_unit_system_exits_2_naming_its_source() {
    for command in ["check", "modes", "run"] {
        let output = bitbounce()
            .env_remove("BITBOUNCE_UNITS")
            .arg(command)
            .arg(config("seed-table1-feet.toml"))
            .args(["--units", "imperial"])
            .assert()
            .code(2);
        let stderr = String::from_utf8_lossy(&output.get_output().stderr).to_string();
        assert!(stderr.contains("--units") && stderr.contains("si or field"), "{command}: {stderr}");
    }
    let output =
        bitbounce().env("BITBOUNCE_UNITS", "metric").arg("check").arg(config("seed-table1-feet.toml")).assert().code(2);
    let stderr = String::from_utf8_lossy(&output.get_output().stderr).to_string();
    assert!(stderr.contains("BITBOUNCE_UNITS") && stderr.contains("metric"), "{stderr}");
}

/// analytic's field JSON: amplitudes in in, forces in klbf, the
/// acceleration in ft/s² and g, each the SI value by the exact factor.
#[test]
fn analytic_json_keys_carry_field_units() {
    let points = |units: &str| {
        let output = bitbounce()
            .env_remove("BITBOUNCE_UNITS")
            .arg("analytic")
            .arg(config("seed-table1-feet.toml"))
            .args(["--rpm", "120", "--json", "--units", units])
            .assert()
            .success();
        serde_json::from_slice::<serde_json::Value>(&output.get_output().stdout).unwrap()[0].clone()
    };
    let (si, field) = (points("si"), points("field"));
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(f(&field["amplitude_top_in"]), f(&si["amplitude_top"]) / 0.0254));
    assert!(close(f(&field["wob_amplitude_klbf"]), f(&si["wob_amplitude"]) / (1e3 * LBF)));
    assert!(close(f(&field["acceleration_top_ft_s2"]), f(&si["acceleration_top"]) / 0.3048));
    assert!(close(f(&field["acceleration_top_g"]), f(&si["acceleration_top"]) / 9.806_65));
    assert_eq!(field["rpm"], si["rpm"]);
}
