//! Figures fit for a report, read back from their SVG text: captions from
//! the run's actual values, heat maps with round numeric ticks and no cell
//! labels unless asked, contact as flights under the WOB, WOB0 and lift-off
//! on frequency responses, the neutral point and casing shoe on torque-drag.

use super::{bitbounce, config};
use std::path::{Path, PathBuf};

/// The text of an SVG figure of `input` with `args`, no-break spaces as spaces.
fn svg_of(input: &Path, args: &[&str], dir: &Path, name: &str) -> String {
    let out = dir.join(name);
    bitbounce().arg("plot").arg(input).args(args).arg("-o").arg(&out).assert().success();
    std::fs::read_to_string(&out).unwrap().replace('\u{a0}', " ")
}

/// The texts of the SVG's `<text>` elements.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_owned()))
        .collect()
}

fn run(dir: &Path, name: &str, config_name: &str, sets: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut cmd = bitbounce();
    cmd.arg("run").arg(config(config_name)).arg("-o").arg(&out).arg("--quiet");
    for set in ["simulation.duration=0.6 s", "simulation.elements=100"].iter().chain(sets) {
        cmd.args(["--set", set]);
    }
    cmd.assert().success();
    out
}

#[test]
fn captions_say_the_values_set_not_the_config_title() {
    let dir = tempfile::tempdir().unwrap();
    // configs/drill-off.toml: title "Drill-off test: block held at 120 RPM".
    let drill_off = run(dir.path(), "drill-off.h5", "drill-off.toml", &["schedule.points.0.rpm=140"]);
    let svg = svg_of(&drill_off, &["--what", "wob"], dir.path(), "drill-off.svg");
    let caption = texts(&svg).join(" | ");
    assert!(!caption.contains("120 RPM"), "{caption}");
    assert!(caption.contains("schedule.points.0.rpm = 140"), "{caption}");

    let seed = run(dir.path(), "seed.h5", "seed-table1.toml", &["bit.rpm=140"]);
    let caption = texts(&svg_of(&seed, &["--what", "wob", "--units", "field"], dir.path(), "seed.svg")).join(" | ");
    // 150 kN = 33.72 klbf; 40000 lbf/in as given.
    assert!(caption.contains("140 RPM, WOB0 33.72 klbf, a0 1 in, shock sub K 40000 lbf/in"), "{caption}");
    assert!(!texts(&svg).iter().any(|t| t.contains("Drill-off test")));
    // Only numerics set (simulation.*): the title stands, the keys set follow it.
    let plain = run(dir.path(), "plain.h5", "seed-table1.toml", &[]);
    let caption = texts(&svg_of(&plain, &["--what", "wob"], dir.path(), "plain.svg")).join(" ");
    let expected = "Seed Table 1 as printed (inches), shock sub K = 40000 lbf/in; set simulation.duration = 0.6 s, \
                    simulation.elements = 100";
    assert!(caption.contains(expected), "{caption}");
}

#[test]
fn contact_is_flights_shaded_under_the_wob() {
    let dir = tempfile::tempdir().unwrap();
    let sets = ["bit.contact=unilateral", "bit.rpm=115", "simulation.duration=1.2 s"];
    let bouncing = run(dir.path(), "bounce.h5", "seed-table1.toml", &sets);
    let svg = svg_of(&bouncing, &["--what", "contact"], dir.path(), "contact.svg");
    let all = texts(&svg);
    assert!(all.iter().any(|t| t == "bit off bottom (flight)"), "{all:?}");
    assert!(all.iter().any(|t| t == "WOB (kN)"), "the WOB trace, not the 0/1 state: {all:?}");
    // A bonded run never leaves the rock: said in the caption, nothing shaded.
    let bonded = run(dir.path(), "bonded.h5", "seed-table1.toml", &[]);
    let all = texts(&svg_of(&bonded, &["--what", "contact"], dir.path(), "bonded.svg"));
    assert!(all.iter().any(|t| t.contains("on bottom throughout (no flight)")), "{all:?}");
    assert!(!all.iter().any(|t| t.contains("flight)") && t.starts_with("bit off")), "{all:?}");
}

#[test]
fn heat_maps_have_round_ticks_and_labels_only_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("map.h5");
    bitbounce()
        .args(["sweep", "--quiet", "--analytic", "-o"])
        .arg(&sweep)
        .arg(config("seed-table1.toml"))
        .args(["--vary", "bit.amplitude=0.1:0.5:0.1 in", "--vary", "bit.rpm=40:140:25"])
        .args(["--set", "simulation.elements=50", "--max-duration", "2 s"])
        .assert()
        .success();
    let plain = texts(&svg_of(&sweep, &["--what", "lift_off_fraction", "--style", "heatmap"], dir.path(), "a.svg"));
    // a0 = 2.54 … 12.7 mm: ticks at whole mm (cells span 1.27 … 13.97); RPM 40 … 140 by 25: ticks by 20.
    for tick in ["2", "4", "6", "8", "10", "12", "40", "60", "80", "100", "120", "140"] {
        assert!(plain.iter().any(|t| t == tick), "tick {tick} in {plain:?}");
    }
    for off_grid in ["2.54", "5.08", "7.62", "65", "90", "115"] {
        assert!(!plain.iter().any(|t| t == off_grid), "{off_grid} in {plain:?}");
    }
    let labelled =
        texts(&svg_of(&sweep, &["--what", "lift_off_fraction", "--style", "heatmap", "--labels"], dir.path(), "b.svg"));
    // --labels adds one value per cell (5 × 5, all wide enough at 1200 × 800).
    assert_eq!(labelled.len() - plain.len(), 25, "{labelled:?}");
}

#[test]
fn frequency_responses_mark_wob0_and_lift_off_and_torque_drag_the_neutral_point_and_shoe() {
    let dir = tempfile::tempdir().unwrap();
    let response = dir.path().join("fr.h5");
    bitbounce()
        .arg("analytic")
        .arg(config("seed-table1.toml"))
        .args(["--rpm", "40:200:5", "-o"])
        .arg(&response)
        .assert()
        .success();
    let all = texts(&svg_of(&response, &["--what", "wob_amplitude"], dir.path(), "fr.svg"));
    assert!(all.iter().any(|t| t == "WOB0 = 150 kN (lift-off above)"), "{all:?}");
    assert!(all.iter().any(|t| t == "linear lift-off: |ΔWOB|·a0 ≥ WOB0"), "{all:?}");

    let td = dir.path().join("td.h5");
    bitbounce().arg("torque-drag").arg(config("s-well.toml")).arg("-o").arg(&td).assert().success();
    let all = texts(&svg_of(&td, &["--units", "field"], dir.path(), "td.svg"));
    // s-well.toml: cased hole to 5000 ft; neutral point in the collars near 9596 ft.
    assert!(all.iter().any(|t| t == "casing shoe 5000 ft"), "{all:?}");
    assert!(all.iter().any(|t| t.starts_with("neutral point (rotating on bottom) 95")), "{all:?}");
}
