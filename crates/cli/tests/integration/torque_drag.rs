//! `bitbounce torque-drag`: the JSON and HDF5 outputs, the static state a
//! run takes from the soft-string model, and bad surveys (exit 2 naming the
//! row and column, nothing written).

use super::{bitbounce, config, config_text};
use bitbounce_store::RunReader;

const MODES: [&str; 4] = ["trip_out", "trip_in", "rotating_off_bottom", "rotating_on_bottom"];

fn json_of(args: &[&str], config_name: &str) -> serde_json::Value {
    let assert = bitbounce().args(args).arg(config(config_name)).assert().success();
    serde_json::from_slice(&assert.get_output().stdout).expect("JSON")
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn json_gives_the_hook_load_of_every_mode_in_newtons() {
    let doc = json_of(&["torque-drag", "--json"], "j-well.toml");
    let hook = |m: &str| doc["hook_load"][m].as_f64().unwrap_or_else(|| panic!("hook_load.{m}"));
    // Friction adds tripping out, subtracts tripping in.
    assert!(hook("trip_out") > hook("rotating_off_bottom") && hook("rotating_off_bottom") > hook("trip_in"));
    // Rotating there is no axial drag, so WOB0 comes off the hook load
    // one for one (the axial step of seed eq. 1 does not depend on F then).
    let wob = doc["wob_n"].as_f64().unwrap();
    assert_eq!(wob, 150e3);
    assert!((hook("rotating_off_bottom") - wob - hook("rotating_on_bottom")).abs() < 1e-6);
    // Torque only when rotating. On bottom, WOB0 changes the normal force in
    // the build (less tension: the pipe presses less on the high side); with
    // WOB0 = 0 only the torque on bit (4 kN·m) is added.
    let torque = |doc: &serde_json::Value, m: &str| doc["surface_torque"][m].as_f64().unwrap();
    assert_eq!((torque(&doc, "trip_out"), torque(&doc, "trip_in")), (0.0, 0.0));
    assert!(torque(&doc, "rotating_on_bottom") > 4e3 && torque(&doc, "rotating_off_bottom") > 0.0);
    let light = json_of(&["torque-drag", "--json", "--set", "bit.wob=0 kN"], "j-well.toml");
    let bit_torque = torque(&light, "rotating_on_bottom") - torque(&light, "rotating_off_bottom");
    assert!((bit_torque - 4e3).abs() < 1e-9, "{bit_torque}");
    assert!(light["neutral_point"].is_null());
    // The neutral point is in the collars (their axial weight at 45° is about
    // 1180 N/m · 0.707 · 183 m = 153 kN, just over WOB0).
    assert_eq!(doc["neutral_point"]["section"], "drill collars");
    // Geometry of the plan: TVD = 600 + R sin 45° + 1998 cos 45° with R = 572.958 m.
    let tvd = doc["trajectory"]["tvd_m"].as_f64().unwrap();
    let r = 30.0 / 3f64.to_radians();
    assert!((tvd - (600.0 + (r + 1998.0) * 45f64.to_radians().sin())).abs() < 1e-6, "{tvd}");
}

#[test]
fn hdf5_holds_the_profiles_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("td.h5");
    let assert =
        bitbounce().args(["torque-drag", "--json", "-o"]).arg(&out).arg(config("s-well.toml")).assert().success();
    let doc: serde_json::Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    let file = RunReader::open(&out).unwrap();
    assert_eq!(file.units("/torque_drag/md").unwrap(), "m");
    let md = file.series_f64("/torque_drag/md").unwrap();
    assert_eq!(md[0], 0.0);
    assert!((md[md.len() - 1] - 3048.0).abs() < 1e-9);
    for mode in MODES {
        let force = file.series_f64(&format!("/torque_drag/{mode}/axial_force")).unwrap();
        let torque = file.series_f64(&format!("/torque_drag/{mode}/torque")).unwrap();
        assert_eq!(file.units(&format!("/torque_drag/{mode}/axial_force")).unwrap(), "N");
        assert_eq!(file.units(&format!("/torque_drag/{mode}/torque")).unwrap(), "N*m");
        assert_eq!((force.len(), torque.len()), (md.len(), md.len()));
        assert_eq!(force[0], doc["hook_load"][mode].as_f64().unwrap(), "{mode}");
        assert_eq!(file.attribute_f64(&format!("/torque_drag/{mode}"), "hook_load").unwrap(), force[0]);
    }
    // The S-well circulates: seed eq. 2 over the pipe and the collars.
    let fl = file.attribute_f64("/torque_drag", "fluid_flow_force").unwrap();
    let psi_ft = 6_894.757_293_168_361 / 0.3048;
    let by_hand = std::f64::consts::FRAC_PI_4
        * (0.012 * psi_ft * 2865.12 * (5.5 * 0.0254f64).powi(2) + 0.08 * psi_ft * 182.88 * (6.5 * 0.0254f64).powi(2));
    assert!(relative(fl, by_hand) < 1e-12, "{fl} vs {by_hand}");
    // The stored config carries the survey itself.
    let stored = file.root_attribute("config").unwrap();
    assert!(stored.contains("stations") && stored.contains("s-well-survey.csv"), "{stored}");
}

/// A run's static state is the soft-string hook load rotating on bottom.
#[test]
fn runs_take_their_static_hook_load_from_torque_and_drag() {
    let td = json_of(&["torque-drag", "--json"], "j-well.toml");
    let check = json_of(&["check", "--json"], "j-well.toml");
    let soft = td["hook_load"]["rotating_on_bottom"].as_f64().unwrap();
    assert_eq!(check["static"]["hook_load_n"].as_f64().unwrap(), soft);
    // 538 kN, against 736 kN for the same string hanging vertically.
    let vertical = json_of(&["check", "--json"], "seed-table1-feet.toml")["static"]["hook_load_n"].as_f64().unwrap();
    assert!(soft < vertical - 100e3, "{soft} vs {vertical}");

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.h5");
    bitbounce()
        .args(["run", "--quiet", "--set", "simulation.duration=0.05 s", "-o"])
        .arg(&out)
        .arg(config("j-well.toml"))
        .assert()
        .success();
    let file = RunReader::open(&out).unwrap();
    assert_eq!(file.attribute_f64("/summary", "static_hook_load").unwrap(), soft);
}

/// A vertical well (no survey): every mode is seed eq. 4.
#[test]
fn vertical_config_is_seed_eq_4() {
    let doc = json_of(&["torque-drag", "--json"], "seed-table1-feet.toml");
    let on = doc["hook_load"]["rotating_on_bottom"].as_f64().unwrap();
    assert!((on - 736_332.0).abs() < 1.0, "{on}");
    for mode in ["trip_out", "trip_in", "rotating_off_bottom"] {
        assert!(relative(doc["hook_load"][mode].as_f64().unwrap(), on + 150e3) < 1e-12, "{mode}");
    }
}

struct Case {
    name: &'static str,
    /// Replaces the survey file (None: keep the shipped one).
    survey: Option<&'static str>,
    /// (from, to) replacement in the config text.
    config: Option<(&'static str, &'static str)>,
    expect: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        name: "not monotonic in MD",
        survey: Some("md_m,inc_deg,azi_deg\n0,0,0\n1000,10,120\n990,11,120\n3048,45,120\n"),
        config: None,
        expect: &["row 3 (line 4)", "column `md_m`", "not deeper", "monotonic"],
    },
    Case {
        name: "inclination above 180°",
        survey: Some("md_m,inc_deg,azi_deg\n0,0,0\n1000,185,120\n3048,45,120\n"),
        config: None,
        expect: &["row 2 (line 3)", "column `inc_deg`", "outside 0–180°"],
    },
    Case {
        name: "one station",
        survey: Some("md_m,inc_deg,azi_deg\n0,0,0\n"),
        config: None,
        expect: &["survey.csv", "at least two stations, found 1"],
    },
    Case {
        name: "survey deeper than the string",
        survey: Some("md_m,inc_deg,azi_deg\n0,0,0\n3100,45,120\n"),
        config: None,
        expect: &["row 2, column `md_m`", "52.00 m deeper than the string (3048.00 m)"],
    },
    Case {
        name: "survey shallower than the string",
        survey: Some("md_ft,inc_deg,azi_deg\n0,0,0\n9000,45,120\n"),
        config: None,
        expect: &["row 2, column `md_ft`", "304.80 m shallower than the string", "(9000 ft)"],
    },
    Case {
        name: "unknown column units",
        survey: Some("md_fathom,inc_deg,azi_deg\n0,0,0\n3048,45,120\n"),
        config: None,
        expect: &["header column 1 `md_fathom`", "unknown length unit `fathom`"],
    },
    Case {
        name: "unknown angle units",
        survey: Some("md_m,inc_gon,azi_deg\n0,0,0\n3048,45,120\n"),
        config: None,
        expect: &["header column 2 `inc_gon`", "unknown angle unit"],
    },
    Case {
        name: "negative friction",
        survey: None,
        config: Some(("friction = 0.25", "friction = -0.25")),
        expect: &["`well.friction`", "must not be negative"],
    },
    Case {
        name: "missing survey file",
        survey: None,
        config: Some(("survey = \"j-well-survey.csv\"", "survey = \"nowhere.csv\"")),
        expect: &["cannot read the survey file", "nowhere.csv"],
    },
    Case {
        name: "no outer diameter with a survey",
        survey: None,
        config: Some(("outer_diameter = \"6.5 in\"", "")),
        expect: &["missing key `string.sections.1.outer_diameter`"],
    },
    Case {
        name: "unknown well key",
        survey: None,
        config: Some(("friction = 0.25", "fricton = 0.25")),
        expect: &["unknown key `well.fricton`", "did you mean `well.friction`"],
    },
];

#[test]
fn bad_surveys_exit_2_naming_the_row_and_column() {
    let base = config_text("j-well.toml");
    let shipped_survey = std::fs::read_to_string(config("j-well-survey.csv")).unwrap();
    let mut failures = Vec::new();
    for case in CASES {
        let dir = tempfile::tempdir().unwrap();
        let mut text = base.replace("j-well-survey.csv", "survey.csv");
        if let Some((from, to)) = case.config {
            let from = from.replace("j-well-survey.csv", "survey.csv");
            let to = to.replace("j-well-survey.csv", "survey.csv");
            assert!(text.contains(&from), "{}: no {from:?}", case.name);
            text = text.replacen(&from, &to, 1);
        }
        std::fs::write(dir.path().join("cfg.toml"), text).unwrap();
        std::fs::write(dir.path().join("survey.csv"), case.survey.unwrap_or(&shipped_survey)).unwrap();
        let out = dir.path().join("out.h5");
        for command in ["torque-drag", "run"] {
            let output =
                bitbounce().arg(command).arg(dir.path().join("cfg.toml")).arg("-o").arg(&out).output().unwrap();
            let stderr = String::from_utf8_lossy(&output.stderr);
            let mut problems = Vec::new();
            if output.status.code() != Some(2) {
                problems.push(format!("exit {:?}", output.status.code()));
            }
            problems.extend(case.expect.iter().filter(|n| !stderr.contains(**n)).map(|n| format!("no {n:?}")));
            if stderr.contains("panicked") || stderr.lines().filter(|l| l.starts_with("error")).count() != 1 {
                problems.push("not exactly one error line, or a panic".into());
            }
            if out.exists() || dir.path().join("out.h5.partial").exists() {
                problems.push("wrote an output file".into());
            }
            if !problems.is_empty() {
                failures.push(format!("{} ({command}): {} — stderr: {stderr}", case.name, problems.join(", ")));
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// A neutral point in the drill pipe warns (text and JSON) with the length of
/// pipe in compression, from hand arithmetic: seed Table 1 in feet with the
/// collars cut to 200 ft, vertical, no friction on the axial force when
/// rotating, so `NP = L_dp − (WOB0 − w_c L_c) / w_dp` with `w = ρ A g β`.
#[test]
fn a_neutral_point_in_the_drill_pipe_warns_with_the_pipe_in_compression() {
    let short = ["torque-drag", "--set", "string.sections.1.length=200 ft"];
    let assert = bitbounce().args(short).arg(config("seed-table1-feet.toml")).assert().success();
    let stdout = String::from_utf8_lossy(&assert.get_output().stdout).to_string();
    let warning = stdout.lines().find(|l| l.starts_with("warning: the neutral point")).expect(&stdout);

    let (inch, g): (f64, f64) = (0.0254, 9.80665);
    let lbf = 0.453_592_37 * g;
    let rho = 0.730e-3 * lbf / inch.powi(4); // lbf·s²/in⁴ → kg/m³
    let beta = 1.0 - 1500.0 / rho; // 1.5 sg = 1500 kg/m³
    let weight = |area_in2: f64| rho * area_in2 * inch * inch * g * beta; // N/m, buoyed
    let (l_dp, l_c) = (9400.0 * 0.3048, 200.0 * 0.3048);
    let in_compression = (150e3 - weight(29.6) * l_c) / weight(5.87);
    let expected = format!("{:.2} m of drill pipe below it is in compression", in_compression);
    assert!(warning.contains(&expected), "{warning}\nexpected {expected}");
    assert!(warning.contains(&format!("at {:.2} m MD, in the drill pipe", l_dp - in_compression)), "{warning}");

    let mut json = short.to_vec();
    json.push("--json");
    let doc: serde_json::Value = serde_json::from_slice(
        &bitbounce().args(&json).arg(config("seed-table1-feet.toml")).assert().success().get_output().stdout,
    )
    .unwrap();
    let warnings = doc["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].as_str().unwrap().contains(&expected));
}

/// The shipped feet reading has its neutral point in the collars: no warning.
#[test]
fn a_neutral_point_in_the_collars_does_not_warn() {
    let doc = json_of(&["torque-drag", "--json"], "seed-table1-feet.toml");
    assert_eq!(doc["neutral_point"]["section"], "drill collars");
    assert_eq!(doc["warnings"], serde_json::json!([]));
}
