//! Bad input: files that are not bitbounce files, files without what was
//! asked, options that do not fit. Each is a typed error the command line
//! turns into exit 2, and its message says what the file has.

use std::path::PathBuf;

use bitbounce_store::{write_table_file, Column};

use super::files::{self, root, Varied};
use super::what;
use crate::{plot, PlotError, PlotOptions, SweepStyle};

fn message(result: Result<crate::PlotReport, PlotError>) -> (PlotError, String) {
    let error = result.expect_err("bad input must fail");
    assert!(error.is_bad_input(), "{error}");
    let text = error.to_string();
    (error, text)
}

#[test]
fn a_file_that_is_not_hdf5_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let text = dir.path().join("notes.h5");
    std::fs::write(&text, "not an HDF5 file").unwrap();
    let (error, message) = message(plot(&[text], &dir.path().join("f.png"), &PlotOptions::default()));
    assert!(matches!(error, PlotError::Open { .. }), "{message}");
    assert!(message.contains("notes.h5"), "{message}");
    let (_, message) =
        self::message(plot(&[dir.path().join("absent.h5")], &dir.path().join("f.png"), &PlotOptions::default()));
    assert!(message.contains("absent.h5"), "{message}");
}

#[test]
fn a_run_without_a_parsable_config_is_named_by_its_title_line_or_file() {
    let dir = tempfile::tempdir().unwrap();
    let columns = vec![
        Column { path: "/time".into(), units: "s".into(), values: vec![0.0, 1.0, 2.0] },
        Column { path: "/forces/wob".into(), units: "N".into(), values: vec![1e5, 2e5, 1e5] },
    ];
    let a = write_table_file(&dir.path().join("a.h5"), &root("title = \"old run\"\n[broken"), &columns, &[]).unwrap();
    let b = write_table_file(&dir.path().join("b.h5"), &root(""), &columns, &[]).unwrap();
    let svg = dir.path().join("f.svg");
    plot(&[a, b], &svg, &what("wob")).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("old run") && text.contains("b.h5"), "legend by title line and by file name");
    // A run without the asked series says which dataset is missing.
    let c = write_table_file(&dir.path().join("c.h5"), &root(""), &columns, &[]).unwrap();
    let (_, message) = message(plot(&[c], &svg, &PlotOptions::default()));
    assert!(message.contains("/forces/hook_load") && message.contains("--what wob"), "{message}");
}

#[test]
fn an_hdf5_file_of_no_known_kind_lists_its_datasets() {
    let dir = tempfile::tempdir().unwrap();
    let columns = vec![Column { path: "/other/thing".into(), units: "m".into(), values: vec![1.0, 2.0] }];
    let path = write_table_file(&dir.path().join("other.h5"), &root(""), &columns, &[]).unwrap();
    let (error, message) = message(plot(&[path], &dir.path().join("f.png"), &PlotOptions::default()));
    assert!(matches!(error, PlotError::UnknownContent { .. }));
    assert!(message.contains("/other/thing") && message.contains("not a bitbounce"), "{message}");
}

#[test]
fn a_run_asked_for_a_sweep_quantity_says_what_it_can_plot() {
    let dir = tempfile::tempdir().unwrap();
    let run = files::run(dir.path(), "run.h5", "t", "rigid", false, 101);
    let (_, message) = message(plot(std::slice::from_ref(&run), &dir.path().join("f.png"), &what("amplitude_top")));
    assert!(message.contains("run file") && message.contains("amplitude_top"), "{message}");
    assert!(message.contains("forces") && message.contains("acceleration"), "{message}");
    // A window outside the run names the time it covers.
    let late = PlotOptions { from: Some(5.0), to: Some(6.0), ..PlotOptions::default() };
    let (_, message) = self::message(plot(std::slice::from_ref(&run), &dir.path().join("f.png"), &late));
    assert!(message.contains("covers 0 … 2 s"), "{message}");
    let backwards = PlotOptions { from: Some(1.0), to: Some(0.5), ..PlotOptions::default() };
    message_of(plot(std::slice::from_ref(&run), &dir.path().join("f.png"), &backwards));
    let tiny = PlotOptions { size: (10, 10), ..PlotOptions::default() };
    message_of(plot(std::slice::from_ref(&run), &dir.path().join("f.png"), &tiny));
    // Unknown image format, and a directory that does not exist.
    let (error, _) =
        self::message(plot(std::slice::from_ref(&run), &dir.path().join("f.jpg"), &PlotOptions::default()));
    assert!(matches!(error, PlotError::Format { .. }));
    let (error, _) = self::message(plot(&[run], &dir.path().join("no/such/dir/f.png"), &PlotOptions::default()));
    assert!(matches!(error, PlotError::Write { .. }));
}

fn message_of(result: Result<crate::PlotReport, PlotError>) -> String {
    message(result).1
}

#[test]
fn kinds_cannot_be_mixed_and_sweeps_name_their_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let run = files::run(dir.path(), "run.h5", "t", "rigid", false, 101);
    let modes = files::modes(dir.path(), "modes.h5");
    let (error, message) = message(plot(&[run, modes.clone()], &dir.path().join("f.png"), &PlotOptions::default()));
    assert!(matches!(error, PlotError::MixedKinds { .. }), "{message}");
    let (_, message) = self::message(plot(&[modes], &dir.path().join("f.png"), &what("wob")));
    assert!(message.contains("campbell"), "{message}");

    let rpm = Varied { key: "bit.rpm", units: "rpm", texts: None, values: vec![60.0, 120.0] };
    let sweep: PathBuf = files::sweep(dir.path(), "s.h5", "s", &[rpm], &[("amplitude_top", "m")], false, &|v| v[0]);
    let out = dir.path().join("f.png");
    let (_, message) = self::message(plot(std::slice::from_ref(&sweep), &out, &what("wob")));
    assert!(message.contains("sweep file") && message.contains("--what amplitude_top"), "{message}");
    let unknown_x = PlotOptions { x: Some("rig.mass".into()), ..PlotOptions::default() };
    let (_, message) = self::message(plot(std::slice::from_ref(&sweep), &out, &unknown_x));
    assert!(message.contains("varied parameters bit.rpm"), "{message}");
    let heat = PlotOptions { style: SweepStyle::HeatMap, ..PlotOptions::default() };
    let (_, message) = self::message(plot(&[sweep], &out, &heat));
    assert!(message.contains("two parameters"), "{message}");
}

#[test]
fn a_torque_drag_file_says_what_it_can_plot_and_draws_one_file() {
    let dir = tempfile::tempdir().unwrap();
    let td = files::torque_drag(dir.path(), "td.h5");
    let out = dir.path().join("f.png");
    let (_, message) = message(plot(std::slice::from_ref(&td), &out, &what("wob")));
    assert!(message.contains("torque-drag file without --what wob"), "{message}");
    assert!(message.contains("--what axial_force, torque"), "{message}");
    let other = files::torque_drag(dir.path(), "other.h5");
    let (_, message) = self::message(plot(&[td, other], &out, &PlotOptions::default()));
    assert!(message.contains("one file"), "{message}");
    assert!(!out.exists(), "nothing written");
}

/// Issue 12 row 11: a series alternating ±9.5e304 m is ±9.5e307 mm on the
/// axis, whose span overflows to infinity; the plot spun forever. Every
/// figure of such a file must finish (here: within a minute on a thread).
#[test]
fn extreme_values_whose_span_overflows_still_plot() {
    let dir = tempfile::tempdir().unwrap();
    let n = 2001;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let swing = |scale: f64| (0..n).map(|i| if i % 2 == 0 { scale } else { -scale }).collect::<Vec<f64>>();
    let mut columns = vec![Column { path: "/time".into(), units: "s".into(), values: time }];
    for probe in ["top", "collar_bottom", "bit"] {
        for (quantity, units) in [("displacement", "m"), ("velocity", "m/s"), ("acceleration", "m/s^2")] {
            columns.push(Column {
                path: format!("/probes/{probe}/{quantity}"),
                units: units.into(),
                values: swing(9.5e304),
            });
        }
    }
    for force in ["wob", "hook_load", "hook_load_scenario1", "hook_load_scenario2"] {
        columns.push(Column { path: format!("/forces/{force}"), units: "N".into(), values: swing(f64::MAX) });
    }
    let run = write_table_file(
        &dir.path().join("extreme.h5"),
        &root("title = \"extreme\"\n[bit]\nrpm = 100\n"),
        &columns,
        &[("/".into(), vec![("kind".into(), bitbounce_store::AttrValue::Str("run".into()))])],
    )
    .unwrap();
    let out = dir.path().to_path_buf();
    let (done, finished) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for name in ["forces", "displacement", "velocity", "acceleration", "wob"] {
            for units in [crate::UnitSystem::Si, crate::UnitSystem::Field] {
                let options = PlotOptions { size: (320, 240), units, ..what(name) };
                let figure = out.join(format!("{name}.png"));
                let result = plot(std::slice::from_ref(&run), &figure, &options);
                assert!(result.is_ok(), "{name}: {:?}", result.err());
            }
        }
        done.send(()).unwrap();
    });
    finished.recv_timeout(std::time::Duration::from_secs(60)).expect("a plot of extreme values never finished");
}
