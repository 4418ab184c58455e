//! Every plot kind rendered to PNG and SVG: the images have the requested
//! size and the SVG carries the axis labels, units and legend the figure promises.

use super::files::{self, amplitude, Varied};
use super::{render_both, what};
use crate::{available, FileKind, PlotOptions, SweepStyle, UnitSystem};

fn rpm_axis() -> Varied<'static> {
    Varied { key: "bit.rpm", units: "rpm", texts: None, values: (0..15).map(|i| 60.0 + 10.0 * f64::from(i)).collect() }
}

#[test]
fn run_forces_in_panels_with_the_bit_off_bottom_shaded() {
    let dir = tempfile::tempdir().unwrap();
    let run = files::run(dir.path(), "bounce.h5", "Seed Table 1 as printed", "40000 lbf/in", true, 4001);
    let (svg, report) = render_both(dir.path(), std::slice::from_ref(&run), "run-forces", &PlotOptions::default());
    assert_eq!((report.kind, report.what.as_str()), (FileKind::Run, "forces"));
    for label in [
        "\nkN\n",
        "WOB, compression positive",
        "hook load at the deadline",
        "time (s)",
        "seed eq. 9",
        "seed eq. 11",
        "bit off bottom",
        "Seed Table 1 as printed",
    ] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    let (kind, whats) = available(&run).unwrap();
    assert_eq!(kind, FileKind::Run);
    assert_eq!(whats[0], "forces");
    assert!(whats.iter().any(|w| w == "acceleration"));
    for name in &whats {
        let options = PlotOptions { size: (640, 480), ..what(name) };
        let (_, report) = render_both(dir.path(), std::slice::from_ref(&run), &format!("run-what-{name}"), &options);
        assert_eq!(&report.what, name);
    }
}

#[test]
fn runs_overlaid_in_a_window_in_field_units() {
    let dir = tempfile::tempdir().unwrap();
    let with = files::run(dir.path(), "with.h5", "with shock sub", "40000 lbf/in", false, 2001);
    let without = files::run(dir.path(), "without.h5", "without shock sub", "rigid", false, 2001);
    let options = PlotOptions {
        what: Some("wob".into()),
        from: Some(0.5),
        to: Some(1.5),
        units: UnitSystem::Field,
        size: (900, 600),
        ..PlotOptions::default()
    };
    let (svg, _) = render_both(dir.path(), &[with.clone(), without.clone()], "runs-wob", &options);
    for label in ["WOB (klbf)", "with shock sub", "without shock sub", "Weight on bit"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    // Same titles: the legend names the config key in which the runs differ.
    let a = files::run(dir.path(), "a.h5", "same", "40000 lbf/in", false, 101);
    let b = files::run(dir.path(), "b.h5", "same", "rigid", false, 101);
    let (svg, _) = render_both(dir.path(), &[a, b], "runs-same-title", &what("displacement"));
    assert!(svg.contains("shock_sub.stiffness = rigid"), "legend by differing key");
    assert!(svg.contains("displacement at collar bottom") && svg.contains("\nmm\n"));
    let field = PlotOptions { units: UnitSystem::Field, ..what("acceleration") };
    let (svg, _) = render_both(dir.path(), &[with], "run-acceleration", &field);
    assert!(svg.contains("acceleration at top") && svg.contains("\nft/s²\n"));
}

#[test]
fn frequency_response_against_rpm_with_its_peak() {
    let dir = tempfile::tempdir().unwrap();
    let a = files::response(dir.path(), "fr.h5", "with shock sub");
    let (svg, report) = render_both(dir.path(), std::slice::from_ref(&a), "response", &PlotOptions::default());
    assert_eq!((report.kind, report.what.as_str()), (FileKind::FrequencyResponse, "amplitude_top"));
    for label in ["displacement amplitude at top (mm)", "rotary speed (rpm)", "peak", "at 126 rpm"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    let b = files::response(dir.path(), "fr2.h5", "without shock sub");
    let options = PlotOptions { units: UnitSystem::Field, ..what("wob_amplitude") };
    let (svg, _) = render_both(dir.path(), &[a, b], "responses", &options);
    for label in ["WOB amplitude (klbf)", "with shock sub", "without shock sub"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
}

#[test]
fn sweep_against_rpm_markers_and_analytic_lines() {
    let dir = tempfile::tempdir().unwrap();
    let quantities = [("amplitude_top", "m"), ("wob_fluctuation_percent", "%")];
    let f = |v: &[f64]| amplitude(v[0], 7e6);
    let a = files::sweep(dir.path(), "rpm.h5", "with shock sub", &[rpm_axis()], &quantities, true, &f);
    let (svg, report) = render_both(dir.path(), std::slice::from_ref(&a), "sweep-rpm", &PlotOptions::default());
    assert_eq!((report.kind, report.what.as_str()), (FileKind::Sweep, "amplitude_top"));
    for label in ["displacement amplitude at top (mm)", "rotary speed (rpm)", "time domain", "analytic"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    assert!(svg.matches("<circle").count() >= 15, "a marker per case");
    let g = |v: &[f64]| amplitude(v[0], f64::INFINITY);
    let b = files::sweep(dir.path(), "rpm-rigid.h5", "without shock sub", &[rpm_axis()], &quantities, false, &g);
    let (svg, _) = render_both(dir.path(), &[a.clone(), b], "sweeps-rpm", &what("wob_fluctuation_percent"));
    for label in ["WOB fluctuation / static WOB (%)", "with shock sub", "without shock sub"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    let (_, whats) = available(&a).unwrap();
    assert_eq!(whats, ["amplitude_top", "wob_fluctuation_percent"]);
}

#[test]
fn sweep_over_rpm_and_stiffness_as_lines_with_rigid_as_a_level() {
    let dir = tempfile::tempdir().unwrap();
    let lbf_in = 175.126_835_246_476_4;
    let stiffness = Varied {
        key: "shock_sub.stiffness",
        units: "N/m",
        texts: Some("20000 lbf/in,40000 lbf/in,rigid"),
        values: vec![20e3 * lbf_in, 40e3 * lbf_in, f64::INFINITY],
    };
    let f = |v: &[f64]| amplitude(v[0], v[1]);
    let path = files::sweep(
        dir.path(),
        "two.h5",
        "Seed Table 1",
        &[rpm_axis(), stiffness],
        &[("amplitude_top", "m")],
        true,
        &f,
    );
    let field = PlotOptions { units: UnitSystem::Field, ..PlotOptions::default() };
    let (svg, _) = render_both(dir.path(), std::slice::from_ref(&path), "sweep-rpm-stiffness", &field);
    for label in ["shock-sub stiffness K = 20000 lbf/in", "shock-sub stiffness K = rigid", "(in)"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    // Against stiffness instead: rigid cannot sit on the axis, so it is a dashed level per RPM.
    let few_rpm = Varied { key: "bit.rpm", units: "rpm", texts: None, values: vec![100.0, 126.0] };
    let stiffness = Varied {
        key: "shock_sub.stiffness",
        units: "N/m",
        texts: Some("10000 lbf/in,20000 lbf/in,40000 lbf/in,80000 lbf/in,rigid"),
        values: vec![10e3 * lbf_in, 20e3 * lbf_in, 40e3 * lbf_in, 80e3 * lbf_in, f64::INFINITY],
    };
    let path2 =
        files::sweep(dir.path(), "k.h5", "Seed Table 1", &[few_rpm, stiffness], &[("amplitude_top", "m")], false, &f);
    let options =
        PlotOptions { x: Some("shock_sub.stiffness".into()), units: UnitSystem::Field, ..PlotOptions::default() };
    let (svg, _) = render_both(dir.path(), &[path2], "sweep-stiffness", &options);
    for label in ["shock-sub stiffness K (lbf/in)", "rotary speed = 126 rpm", "rigid"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    // The same two-parameter file as a heat map.
    let heat = PlotOptions { style: SweepStyle::HeatMap, ..PlotOptions::default() };
    let (svg, _) = render_both(dir.path(), &[path], "sweep-heatmap-rigid", &heat);
    assert!(svg.contains("rigid") && svg.contains("shock-sub stiffness K (kN/m)"));
}

#[test]
fn sweep_over_two_long_axes_is_a_heat_map_with_a_colour_bar() {
    let dir = tempfile::tempdir().unwrap();
    let depth = Varied {
        key: "string.sections.0.length",
        units: "m",
        texts: None,
        values: (0..10).map(|i| 1000.0 + 300.0 * f64::from(i)).collect(),
    };
    let f = |v: &[f64]| amplitude(v[1] * (2000.0 / v[0]).sqrt(), 7e6);
    let path = files::sweep(
        dir.path(),
        "depth.h5",
        "Seed Table 1 in feet",
        &[depth, rpm_axis()],
        &[("amplitude_top", "m")],
        false,
        &f,
    );
    let (svg, _) = render_both(dir.path(), &[path], "sweep-heatmap", &PlotOptions::default());
    for label in ["section 1 length (m)", "rotary speed (rpm)", "displacement amplitude at top (mm)"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    assert!(svg.matches("<rect").count() >= 150, "a cell per case and the colour bar");
}

#[test]
fn modes_as_a_campbell_chart() {
    let dir = tempfile::tempdir().unwrap();
    let path = files::modes(dir.path(), "modes.h5");
    let (svg, report) = render_both(dir.path(), std::slice::from_ref(&path), "modes", &PlotOptions::default());
    assert_eq!((report.kind, report.what.as_str()), (FileKind::Modes, "campbell"));
    for label in [
        "frequency (Hz)",
        "rotary speed (rpm)",
        "excitation f = 3 × RPM / 60",
        "126 rpm",
        "critical speed",
        "operating speed 126 rpm",
        "mode 1: 2.1 Hz",
    ] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    let options = PlotOptions { rpm_max: Some(250.0), size: (800, 800), ..PlotOptions::default() };
    let (svg, _) = render_both(dir.path(), &[path], "modes-rpm-max", &options);
    assert!(svg.contains("212 rpm") && !svg.contains("298 rpm"), "only crossings below --rpm-max");
}

#[test]
fn torque_drag_against_depth_downward_with_the_zero_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = files::torque_drag(dir.path(), "td.h5");
    let (kind, whats) = available(&path).unwrap();
    assert_eq!((kind, whats), (FileKind::TorqueDrag, vec!["axial_force".to_owned(), "torque".to_owned()]));

    let (svg, report) = render_both(dir.path(), std::slice::from_ref(&path), "td", &PlotOptions::default());
    assert_eq!((report.kind, report.what.as_str()), (FileKind::TorqueDrag, "axial_force"));
    for label in [
        "Torque &amp; drag: axial force — Vertical well",
        "axial force (kN); tension positive",
        "measured depth (m)",
        "trip out",
        "trip in",
        "rotating off bottom",
        "rotating on bottom",
        "\n1000\n",
        "\n-100\n",
    ] {
        assert!(svg.contains(label), "missing {label:?}");
    }
    assert!(!svg.contains("\n-200\n") && !svg.contains("\n-1000\n"), "depth ticks shown positive");

    let options = PlotOptions { units: UnitSystem::Field, size: (800, 1000), ..what("torque") };
    let (svg, report) = render_both(dir.path(), &[path], "td-torque-field", &options);
    assert_eq!(report.what, "torque");
    for label in ["torque (klbf·ft)", "measured depth (ft)", "rotating on bottom", "trip out, trip in: no torque"] {
        assert!(svg.contains(label), "missing {label:?}");
    }
}
