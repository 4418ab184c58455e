//! Reading `[well]`, the survey (CSV and inline), friction intervals,
//! pressure gradients and section diameters; every bad input names its
//! row and column or key.

use super::*;
use crate::{load_str, load_str_in, Model};
use std::f64::consts::PI;

/// A 3000 ft string (2800 ft pipe, 200 ft collars) with `extra` appended.
fn config(extra: &str) -> String {
    format!(
        r#"
[string]
youngs_modulus = "3e7 psi"
density = "7850 kg/m^3"
[[string.sections]]
length = "2800 ft"
area = "5.87 in^2"
outer_diameter = "5.5 in"
tool_joint_od = "7 in"
[[string.sections]]
length = "200 ft"
area = "29.6 in^2"
outer_diameter = "6.5 in"
[rig]
mass = "7000 kg"
stiffness = "1e7 N/m"
[bit]
rpm = 100
amplitude = "1 mm"
wob = "100 kN"
[simulation]
duration = "1 s"
{extra}
"#
    )
}

fn load(extra: &str) -> Result<Model, ConfigError> {
    load_str(&config(extra), "test", &[]).map(|l| l.model)
}

fn error(extra: &str) -> String {
    load(extra).expect_err("should be refused").to_string()
}

const INLINE: &str = "[well]\nfriction = 0.3\n[well.survey]\ncolumns = [\"md_ft\", \"inc_deg\", \"azi_deg\"]\n";

#[test]
fn csv_header_names_the_units() {
    let survey = read_survey_csv("s.csv", "# comment\nazi_deg, md_ft ,inc_rad\n\n0,0,0\n90,1000,0.5\n").unwrap();
    assert_eq!(survey.columns, ["md_ft".to_string(), "inc_rad".into(), "azi_deg".into()]);
    assert_eq!(survey.rows[1], [1000.0, 0.5, 90.0]);
    let s = survey.stations[1];
    assert_eq!(s.md, 304.8);
    assert_eq!(s.inclination, 0.5);
    assert!((s.azimuth - PI / 2.0).abs() < 1e-15);
    let metres = read_survey_csv("m.csv", "md_m,inc_deg,azi_deg\n0,0,0\n12.5,90,360\n").unwrap();
    assert_eq!(metres.stations[1].md, 12.5);
    assert_eq!(metres.stations[1].inclination, PI / 2.0);
}

#[test]
fn bad_surveys_name_the_row_and_column() {
    let cases: &[(&str, &[&str])] = &[
        (
            "md_ft,inc_deg,azi_deg\n0,0,0\n1000,10,0\n900,12,0\n",
            &["s.csv row 3 (line 4)", "`md_ft`", "not deeper", "monotonic"],
        ),
        ("md_ft,inc_deg,azi_deg\n0,0,0\n1000,190,0\n", &["row 2 (line 3)", "`inc_deg`", "190", "outside 0–180°"]),
        ("md_ft,inc_deg,azi_deg\n0,0,0\n1000,-1,0\n", &["row 2", "`inc_deg`", "outside 0–180°"]),
        ("md_ft,inc_deg,azi_deg\n0,0,0\n1000,10,400\n", &["row 2", "`azi_deg`", "outside 0–360°"]),
        ("md_ft,inc_deg,azi_deg\n0,0,0\n", &["at least two stations, found 1"]),
        ("md_ft,inc_deg,azi_deg\n", &["at least two stations, found 0"]),
        (
            "md_furlong,inc_deg,azi_deg\n0,0,0\n1,0,0\n",
            &["header column 1 `md_furlong`", "unknown length unit `furlong`"],
        ),
        ("md_ft,inc_grad,azi_deg\n0,0,0\n1,0,0\n", &["header column 2 `inc_grad`", "unknown angle unit `grad`"]),
        ("md,inc_deg,azi_deg\n0,0,0\n", &["header column 1 `md`", "names no unit"]),
        ("md_ft,inc_deg,tvd_ft\n0,0,0\n", &["header column 3 `tvd_ft`", "not a survey column"]),
        ("md_ft,inc_deg\n0,0\n", &["no azi_<unit> column"]),
        ("md_ft,md_m,inc_deg,azi_deg\n", &["header column 2 `md_m`", "a second md column"]),
        ("md_ft,inc_deg,azi_deg\n0,0,0\n1000,x,0\n", &["row 2 (line 3)", "`inc_deg`", "\"x\" is not a finite number"]),
        ("md_ft,inc_deg,azi_deg\n0,0,0\n1000,0\n", &["row 2 (line 3)", "2 values, the header has 3"]),
        ("", &["empty file"]),
    ];
    for (text, needles) in cases {
        let message = read_survey_csv("s.csv", text).expect_err(text).to_string();
        for needle in *needles {
            assert!(message.contains(needle), "{text:?}: no {needle:?} in {message}");
        }
        assert!(message.starts_with("`well.survey`"), "{message}");
    }
}

#[test]
fn the_survey_must_span_the_string() {
    let deeper = error(&format!("{INLINE}stations = [[0, 0, 0], [3100, 10, 0]]"));
    assert!(deeper.contains("30.48 m deeper than the string (914.40 m)"), "{deeper}");
    assert!(deeper.contains("`well.survey.stations.1` (row 2), column `md_ft`"), "{deeper}");
    assert!(deeper.contains("MD 944.88 m (3100 ft)"), "{deeper}");
    let shallower = error(&format!("{INLINE}stations = [[0, 0, 0], [2900, 10, 0]]"));
    assert!(shallower.contains("30.48 m shallower than the string"), "{shallower}");
    let late = error(&format!("{INLINE}stations = [[100, 0, 0], [3000, 10, 0]]"));
    assert!(late.contains("starts at MD 30.48 m (100 ft)") && late.contains("tie-in"), "{late}");
    // Within the 1 cm tolerance is fine.
    assert!(load(&format!("{INLINE}stations = [[0, 0, 0], [3000.03, 10, 0]]")).is_ok());
}

#[test]
fn inline_survey_errors_name_the_row() {
    let message = error(&format!("{INLINE}stations = [[0, 0, 0], [1000, 0, 0], [1000, 1, 0], [3000, 2, 0]]"));
    assert!(message.contains("`well.survey.stations.2` (row 3), column `md_ft`"), "{message}");
    let message = error(&format!("{INLINE}stations = [[0, 0, 0], [3000, 181, 0]]"));
    assert!(message.contains("`well.survey.stations.1` (row 2), column `inc_deg`"), "{message}");
    let message = error(&format!("{INLINE}stations = [[0, 0, 0], [3000, \"a\", 0]]"));
    assert!(message.contains("column `inc_deg`") && message.contains("not a finite number"), "{message}");
    let message = error(&format!("{INLINE}stations = [[0, 0], [3000, 1, 0]]"));
    assert!(message.contains("expected a list of 3 numbers"), "{message}");
    let message = error("[well]\nfriction = 0.3\n[well.survey]\ncolumns = [\"md_ft\", \"inc_deg\", \"azi_deg\"]\nstations = [[0, 0, 0], [3000, 1, 0]]\nstation = 1\n");
    assert!(message.contains("unknown key `well.survey.station`"), "{message}");
}

#[test]
fn friction_is_one_value_or_intervals() {
    let stations = "stations = [[0, 0, 0], [3000, 20, 0]]\n";
    let m = load(&format!("{INLINE}{stations}")).unwrap();
    assert_eq!(m.well.friction, Friction::uniform(0.3));
    let intervals = "[well]\n[[well.friction]]\nname = \"cased\"\nto = \"1000 ft\"\ncoefficient = 0.2\n\
                     [[well.friction]]\nname = \"open hole\"\ncoefficient = 0.35\n\
                     [well.survey]\ncolumns = [\"md_ft\", \"inc_deg\", \"azi_deg\"]\n";
    let m = load(&format!("{intervals}{stations}")).unwrap();
    let f = &m.well.friction;
    assert_eq!((f.at(0.0), f.at(304.8), f.at(304.9), f.at(900.0)), (0.2, 0.2, 0.35, 0.35));
    assert_eq!(f.boundaries().collect::<Vec<_>>(), vec![304.8]);
    assert_eq!(f.intervals[1].name, "open hole");

    let negative = error(&format!(
        "[well]\nfriction = -0.1\n[well.survey]\ncolumns = [\"md_ft\", \"inc_deg\", \"azi_deg\"]\n{stations}"
    ));
    assert!(
        negative.contains("`well.friction`") && negative.contains("must not be negative (found -0.1)"),
        "{negative}"
    );
    let negative = error(&format!("{}{stations}", intervals.replace("0.35", "-0.35")));
    assert!(negative.contains("`well.friction.1.coefficient`") && negative.contains("negative"), "{negative}");
    let short = error(&format!(
        "{}{stations}",
        intervals.replace("name = \"open hole\"\n", "name = \"open hole\"\nto = \"2000 ft\"\n")
    ));
    assert!(short.contains("`well.friction.1.to`") && short.contains("304.80 m above the bit"), "{short}");
    let unordered = error(&format!(
        "{}{stations}",
        intervals.replace("name = \"open hole\"\n", "name = \"open hole\"\nto = \"500 ft\"\n")
    ));
    assert!(unordered.contains("must be deeper than the interval above"), "{unordered}");
    let missing = error(&format!("[well]\n[well.survey]\ncolumns = [\"md_ft\", \"inc_deg\", \"azi_deg\"]\n{stations}"));
    assert!(missing.contains("missing key `well.friction`"), "{missing}");
}

#[test]
fn pressure_gradient_is_one_value_or_one_per_section() {
    let m = load("[fluid]\ndensity = \"1.2 sg\"\npressure_gradient = \"0.1 bar/m\"\n").unwrap();
    assert_eq!(m.fluid.pressure_gradients, vec![1e4, 1e4]);
    let m = load("[fluid]\npressure_gradient = [\"10 Pa/m\", \"0.01 psi/ft\"]\n").unwrap();
    assert_eq!(m.fluid.pressure_gradients[0], 10.0);
    assert!((m.fluid.pressure_gradients[1] - 226.205_947_938_594_5).abs() < 1e-9);
    assert_eq!(load("").unwrap().fluid.pressure_gradients, vec![0.0, 0.0]);
    let wrong = error("[fluid]\npressure_gradient = [\"1 psi/ft\"]\n");
    assert!(wrong.contains("has 1 values; give one, or one per section (2)"), "{wrong}");
    let wrong = error("[fluid]\npressure_gradient = [\"1 psi/ft\", \"1 psi\"]\n");
    assert!(wrong.contains("`fluid.pressure_gradient.1`") && wrong.contains("expected a pressure gradient"), "{wrong}");
    let wrong = error("[fluid]\npressure_gradient = \"-1 Pa/m\"\n");
    assert!(wrong.contains("`fluid.pressure_gradient`: must not be negative"), "{wrong}");
}

#[test]
fn diameters_are_checked_and_required_where_needed() {
    let m = load("").unwrap();
    assert_eq!(m.sections[0].contact_radius(), 3.5 * 0.0254);
    assert_eq!(m.sections[1].contact_radius(), 3.25 * 0.0254);
    let bare = config("[fluid]\npressure_gradient = \"1 Pa/m\"\n").replace("outer_diameter = \"6.5 in\"\n", "");
    let message = load_str(&bare, "t", &[]).unwrap_err().to_string();
    assert!(
        message.contains("missing key `string.sections.1.outer_diameter`") && message.contains("seed eq. 2"),
        "{message}"
    );
    let text = config("").replace("\"6.5 in\"", "\"2 in\"");
    let message = load_str(&text, "t", &[]).unwrap_err().to_string();
    assert!(message.contains("string.sections.1.outer_diameter") && message.contains("too small"), "{message}");
    let text = config("").replace("\"7 in\"", "\"5 in\"");
    let message = load_str(&text, "t", &[]).unwrap_err().to_string();
    assert!(message.contains("tool_joint_od") && message.contains("not be smaller"), "{message}");
}

/// The resolved config embeds a CSV survey inline, and reads back to the
/// same model without the file.
#[test]
fn resolved_config_embeds_the_survey() {
    let dir = std::env::temp_dir().join(format!("bitbounce-well-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("w.csv"), "md_ft,inc_deg,azi_deg\n0,0,0\n1500,20.5,33\n3000,40.25,35\n").unwrap();
    let loaded = load_str_in(&config("[well]\nsurvey = \"w.csv\"\nfriction = 0.2\n"), "t", &dir, &[]).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let survey = loaded.model.well.survey.clone().unwrap();
    assert_eq!(survey.rows[2], [3000.0, 40.25, 35.0]);
    assert!(loaded.resolved.contains("w.csv") && loaded.resolved.contains("stations"), "{}", loaded.resolved);
    let again = load_str(&loaded.resolved, "resolved", &[]).unwrap();
    assert_eq!(again.model, loaded.model);
}

/// A scheduled pressure gradient needs every section's outer diameter too
/// (seed eq. 2's d), named like the static one's.
#[test]
fn a_scheduled_pressure_gradient_needs_outer_diameters() {
    let schedule = "[schedule]\npoints = [{ time = \"0 s\", pressure_gradient = \"1 Pa/m\" }]\n";
    let bare = config(schedule).replace("outer_diameter = \"6.5 in\"\n", "");
    let wrong = load_str(&bare, "t", &[]).unwrap_err().to_string();
    assert!(wrong.contains("outer_diameter") && wrong.contains("the schedule sets pressure_gradient"), "{wrong}");
}
