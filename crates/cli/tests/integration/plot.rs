//! `bitbounce plot`: figures of the files the other commands write, and
//! exit 2 with what a file has when it is not a bitbounce file or lacks what
//! was asked.

use super::{bitbounce, config};
use std::path::{Path, PathBuf};

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    assert_eq!(&bytes[12..16], b"IHDR");
    let word = |at: usize| u32::from_be_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
    (word(16), word(20))
}

/// A short, coarse run of seed Table 1 (`extra` overrides added).
fn short_run(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut cmd = bitbounce();
    cmd.arg("run").arg(config("seed-table1.toml")).arg("-o").arg(&out).arg("--quiet");
    for set in ["simulation.duration=0.5 s", "simulation.elements=100"].iter().chain(extra) {
        cmd.args(["--set", set]);
    }
    cmd.assert().success();
    out
}

fn stderr_of(assert: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&assert.get_output().stderr).into_owned()
}

#[test]
fn a_run_plots_to_png_and_svg_and_runs_overlay() {
    let dir = tempfile::tempdir().unwrap();
    let run = short_run(dir.path(), "k40000.h5", &[]);
    // Default output: the input's name with .png, default size.
    bitbounce().arg("plot").arg(&run).assert().success();
    assert_eq!(png_size(&dir.path().join("k40000.png")), (1200, 800));

    let svg = dir.path().join("wob.svg");
    bitbounce()
        .arg("plot")
        .arg(&run)
        .args([
            "--what", "wob", "--from", "0.1", "--to", "0.4", "--units", "field", "--width", "640", "--height", "480",
        ])
        .arg("-o")
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("width=\"640\"") && text.contains("height=\"480\""));
    assert!(text.contains("WOB (klbf)") && text.contains("time (s)"), "axis labels with field units");

    let rigid = short_run(dir.path(), "rigid.h5", &["shock_sub.stiffness=rigid"]);
    let both = dir.path().join("both.png");
    let assert = bitbounce()
        .arg("plot")
        .arg(&run)
        .arg(&rigid)
        .args(["--what", "acceleration", "-o"])
        .arg(&both)
        .assert()
        .success();
    assert!(String::from_utf8_lossy(&assert.get_output().stdout).contains("2 run file(s)"));
    assert_eq!(png_size(&both), (1200, 800));
}

#[test]
fn frequency_response_and_modes_files_plot() {
    let dir = tempfile::tempdir().unwrap();
    let response = dir.path().join("fr.h5");
    bitbounce()
        .args(["analytic", "--rpm", "60:200:5", "-o"])
        .arg(&response)
        .arg(config("seed-table1.toml"))
        .assert()
        .success();
    let fig = dir.path().join("fr.svg");
    bitbounce().arg("plot").arg(&response).args(["--what", "wob_amplitude", "-o"]).arg(&fig).assert().success();
    assert!(std::fs::read_to_string(&fig).unwrap().contains("WOB amplitude (kN)"));

    let modes = dir.path().join("modes.h5");
    bitbounce().args(["modes", "-n", "4", "-o"]).arg(&modes).arg(config("seed-table1.toml")).assert().success();
    let chart = dir.path().join("campbell.png");
    bitbounce().arg("plot").arg(&modes).args(["--rpm-max", "600", "-o"]).arg(&chart).assert().success();
    assert_eq!(png_size(&chart), (1200, 800));
    let listed = bitbounce().arg("plot").arg("--list").arg(&modes).assert().success();
    assert!(String::from_utf8_lossy(&listed.get_output().stdout).contains("modes file; --what campbell"));
}

#[test]
fn files_that_are_not_bitbounce_files_or_lack_the_quantity_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let text = dir.path().join("notes.h5");
    std::fs::write(&text, "just text").unwrap();
    let out = dir.path().join("f.png");
    let assert = bitbounce().arg("plot").arg(&text).arg("-o").arg(&out).assert().code(2);
    assert!(stderr_of(&assert).contains("notes.h5"), "{}", stderr_of(&assert));
    assert!(!out.exists(), "nothing written");

    bitbounce().arg("plot").arg(dir.path().join("absent.h5")).arg("-o").arg(&out).assert().code(2);

    let run = short_run(dir.path(), "run.h5", &[]);
    let assert = bitbounce().arg("plot").arg(&run).args(["--what", "amplitude_top", "-o"]).arg(&out).assert().code(2);
    let message = stderr_of(&assert);
    assert!(message.contains("run file") && message.contains("amplitude_top"), "{message}");
    assert!(message.contains("forces") && message.contains("displacement"), "says what it has: {message}");

    let assert = bitbounce().arg("plot").arg(&run).args(["--from", "9", "--to", "10", "-o"]).arg(&out).assert().code(2);
    assert!(stderr_of(&assert).contains("covers"), "{}", stderr_of(&assert));
    let assert = bitbounce().arg("plot").arg(&run).arg("-o").arg(dir.path().join("f.jpg")).assert().code(2);
    assert!(stderr_of(&assert).contains(".png or .svg"));
    bitbounce().arg("plot").arg(&run).args(["--units", "imperial"]).assert().code(2);
}

#[test]
fn a_torque_drag_file_plots_against_depth() {
    let dir = tempfile::tempdir().unwrap();
    let td = dir.path().join("td.h5");
    bitbounce().arg("torque-drag").arg(config("j-well.toml")).arg("-o").arg(&td).assert().success();
    let listed = bitbounce().arg("plot").arg("--list").arg(&td).assert().success();
    assert!(
        String::from_utf8_lossy(&listed.get_output().stdout).contains("torque-drag file; --what axial_force, torque")
    );
    let png = dir.path().join("td.png");
    let plotted = bitbounce().arg("plot").arg(&td).arg("-o").arg(&png).assert().success();
    assert!(String::from_utf8_lossy(&plotted.get_output().stdout).contains("axial_force of 1 torque-drag file(s)"));
    assert_eq!(png_size(&png), (1200, 800));
    let svg = dir.path().join("torque.svg");
    bitbounce().arg("plot").arg(&td).args(["--what", "torque", "--units", "field", "-o"]).arg(&svg).assert().success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("torque (klbf·ft)") && text.contains("measured depth (ft)"), "axis labels in field units");
}

/// A lift-off map from `bitbounce sweep` alone: the heat map of the
/// lift-off fraction with the linear onset contour (from the file's onset
/// grid) and its legend, in PNG and SVG; the ratio and the ROP columns are
/// quantities of their own.
#[test]
fn a_lift_off_map_plots_with_the_linear_onset_contour() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.h5");
    super::sweep::lift_off_map(&map);
    let svg = dir.path().join("map.svg");
    let args = ["--what", "lift_off_fraction", "--style", "heatmap", "-o"];
    bitbounce().arg("plot").arg(&map).args(args).arg(&svg).assert().success();
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in
        ["linear onset |ΔWOB|·a0 = WOB0", "fraction of time off bottom", "rotary speed (rpm)", "static WOB (kN)"]
    {
        assert!(text.contains(label), "missing {label:?}");
    }
    assert!(!text.contains("not in the map"), "the onset crosses this map");
    // The contour (halo and line) and the legend swatch (halo and line).
    assert!(text.matches("<polyline").count() >= 4, "{} polylines", text.matches("<polyline").count());
    let png = dir.path().join("map.png");
    bitbounce()
        .arg("plot")
        .arg(&map)
        .args(args)
        .arg(&png)
        .args(["--width", "900", "--height", "700"])
        .assert()
        .success();
    assert_eq!(png_size(&png), (900, 700));

    let listed = bitbounce().arg("plot").arg("--list").arg(&map).assert().success();
    let listed = String::from_utf8_lossy(&listed.get_output().stdout).into_owned();
    for what in ["liftoff_onset_ratio", "lift_off_fraction", "rop_mean", "rop_reduction_percent"] {
        assert!(listed.contains(what), "{what} in {listed}");
    }
    let ratio = dir.path().join("ratio.svg");
    bitbounce()
        .arg("plot")
        .arg(&map)
        .args(["--what", "liftoff_onset_ratio", "--style", "heatmap", "-o"])
        .arg(&ratio)
        .assert()
        .success();
    assert!(std::fs::read_to_string(&ratio).unwrap().contains("linear onset ratio |ΔWOB|·a0/WOB0"));
}
