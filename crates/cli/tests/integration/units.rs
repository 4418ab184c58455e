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

/// The number after the first `marker` in `text` (then a space-separated token).
fn number_after(text: &str, marker: &str) -> f64 {
    let rest = &text[text.find(marker).unwrap_or_else(|| panic!("{marker:?} missing in:\n{text}")) + marker.len()..];
    let token: String = rest.trim_start().chars().take_while(|c| c.is_ascii_digit() || "+-.e".contains(*c)).collect();
    token.parse().unwrap_or_else(|_| panic!("no number after {marker:?} in:\n{text}"))
}

/// The numbers of the first line of `text` that starts (after spaces) with `label`.
fn row(text: &str, label: &str) -> Vec<f64> {
    let line = text.lines().find(|l| l.trim_start().starts_with(label)).unwrap_or_else(|| panic!("{label}: {text}"));
    line.trim_start()[label.len()..]
        .split_whitespace()
        .filter_map(|t| t.trim_start_matches('±').trim_end_matches('%').parse().ok())
        .collect()
}

/// A printed field value `field` (d_field decimals) against the printed SI
/// value `si` (d_si decimals) times `factor`: each is rounded to half its
/// last digit, so they agree to 0.5·10^-d_field + factor·0.5·10^-d_si.
fn agrees(field: f64, si: f64, factor: f64, d_field: i32, d_si: i32) -> bool {
    (field - si * factor).abs() <= 0.5 * 10f64.powi(-d_field) + factor * 0.5 * 10f64.powi(-d_si) + 1e-12
}

fn stdout_of(command: &mut assert_cmd::Command) -> String {
    String::from_utf8_lossy(&command.assert().success().get_output().stdout).to_string()
}

/// `run`'s summary in field units is its SI summary by the exact factors
/// (kN → klbf ÷ 4.448…, m/s² → ft/s² ÷ 0.3048, mm → in ÷ 25.4; g and % the
/// same); the run itself is the same deterministic computation either way.
#[test]
fn run_summary_in_field_units_is_the_si_summary_converted() {
    let dir = tempfile::tempdir().unwrap();
    let run = |units: &str| {
        stdout_of(
            bitbounce()
                .env_remove("BITBOUNCE_UNITS")
                .args(["run", "-o"])
                .arg(dir.path().join(format!("{units}.h5")))
                .arg(config("seed-table1-no-shock-sub.toml"))
                .args(["--set", "simulation.duration=1 s", "--set", "simulation.elements=200", "--units", units]),
        )
    };
    let (si, field) = (run("si"), run("field"));
    let kn_to_klbf = 1.0 / LBF;
    for marker in ["buoyed weight", "WOB0", "hook load HL0"] {
        let (f, s) = (number_after(&field, marker), number_after(&si, marker));
        assert!(agrees(f, s, kn_to_klbf, 1, 1), "{marker}: {f} klbf vs {s} kN");
    }
    for label in ["WOB", "hook load (deadline)", "hook load scenario 1"] {
        let (f, s) = (row(&field, label), row(&si, label));
        assert_eq!((f.len(), s.len()), (5, 5), "{label}: {f:?} {s:?}");
        for k in 0..4 {
            assert!(agrees(f[k], s[k], kn_to_klbf, 2, 2), "{label} column {k}: {f:?} vs {s:?}");
        }
        assert_eq!(f[4], s[4], "{label}: % of static is unit-free");
    }
    let (f, s) = (number_after(&field, "peak acceleration: top"), number_after(&si, "peak acceleration: top"));
    assert!(agrees(f, s, 1.0 / 0.3048, 2, 2), "{f} ft/s² vs {s} m/s²");
    let (f, s) = (number_after(&field, "amplitude top"), number_after(&si, "amplitude top"));
    assert!(agrees(f, s, 1.0 / 25.4, 3, 3), "{f} in vs {s} mm");
    let (f, s) = (number_after(&field, "WOB ±"), number_after(&si, "WOB ±"));
    assert!(agrees(f, s, kn_to_klbf, 2, 2), "{f} vs {s}");
    assert!(field.contains("klbf") && field.contains("ft/s²") && field.contains(" in,"), "{field}");
    assert!(!field.contains("kN") && !field.contains(" mm") && !field.contains("m/s²"), "{field}");
}

/// `sweep`'s table in field units: amplitudes in in, forces in klbf, each
/// the SI cell by the exact factor; WOB %, lift-off and settled the same.
#[test]
fn sweep_table_in_field_units_is_the_si_table_converted() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = |units: &str| {
        stdout_of(
            bitbounce()
                .env_remove("BITBOUNCE_UNITS")
                .args(["sweep", "-o"])
                .arg(dir.path().join(format!("{units}.h5")))
                .arg(config("seed-table1.toml"))
                .args(["--vary", "bit.rpm=80,120", "--set", "simulation.elements=100", "--max-duration", "2 s"])
                .args(["--threads", "1", "--units", units]),
        )
    };
    let (si, field) = (sweep("si"), sweep("field"));
    assert!(si.contains("top mm") && si.contains("WOB ±kN") && si.contains("hook ±kN"), "{si}");
    assert!(field.contains("top in") && field.contains("WOB ±klbf") && field.contains("hook ±klbf"), "{field}");
    for rpm in ["80", "120"] {
        let (f, s) = (row(&field, rpm), row(&si, rpm));
        assert!(f.len() >= 6 && f.len() == s.len(), "{f:?} {s:?}");
        // top, collar (mm → in, 4 decimals); WOB ± (kN → klbf, 3); WOB %; hook ± (3); lift-off.
        assert!(agrees(f[0], s[0], 1.0 / 25.4, 4, 4) && agrees(f[1], s[1], 1.0 / 25.4, 4, 4), "{f:?} vs {s:?}");
        assert!(agrees(f[2], s[2], 1.0 / LBF, 3, 3) && agrees(f[4], s[4], 1.0 / LBF, 3, 3), "{f:?} vs {s:?}");
        assert_eq!((f[3], f[5]), (s[3], s[5]), "unit-free columns");
    }
}
