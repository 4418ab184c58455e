//! Small files of every kind, in the layouts the commands write, made with
//! the store crate.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use bitbounce_store::{
    write_table_file, AttrValue, Column, RootAttributes, RunStatus, RunWriter, SeriesSpec, SeriesType,
};

pub(crate) fn root(config: &str) -> RootAttributes {
    RootAttributes { software: "bitbounce".into(), version: "0.1.0".into(), config: config.into() }
}

fn config(title: &str, stiffness: &str) -> String {
    format!("title = \"{title}\"\n\n[bit]\nrpm = 126\nlobes = 3\n\n[shock_sub]\nstiffness = \"{stiffness}\"\n")
}

fn spec(path: &str, units: &str, dtype: SeriesType, attributes: Vec<(String, AttrValue)>) -> SeriesSpec {
    SeriesSpec { path: path.into(), units: units.into(), dtype, attributes }
}

/// A run of `samples` samples over 2 s at 6.3 Hz; `bounce` makes the WOB go
/// tensile (and the bit lift off) at the troughs.
pub(crate) fn run(dir: &Path, name: &str, title: &str, stiffness: &str, bounce: bool, samples: usize) -> PathBuf {
    let probes = [("top", 0.0), ("collar_bottom", 254.0), ("bit", 254.0)];
    let mut series = vec![spec("/time", "s", SeriesType::F64, vec![])];
    for (probe, depth) in probes {
        for (quantity, units) in [("displacement", "m"), ("velocity", "m/s"), ("acceleration", "m/s^2")] {
            let depth = vec![("depth".to_owned(), AttrValue::F64(depth))];
            series.push(spec(&format!("/probes/{probe}/{quantity}"), units, SeriesType::F64, depth));
        }
    }
    for force in ["wob", "hook_load", "hook_load_scenario1", "hook_load_scenario2"] {
        series.push(spec(&format!("/forces/{force}"), "N", SeriesType::F64, vec![]));
    }
    series.push(spec("/bit/contact", "1", SeriesType::U8, vec![]));
    let path = dir.join(name);
    let mut writer = RunWriter::create(&path, &root(&config(title, stiffness)), &series, 1024).expect("create run");
    let omega = 2.0 * PI * 6.3;
    let swing = if bounce { 1.3 } else { 0.6 };
    for i in 0..samples {
        let t = 2.0 * i as f64 / (samples - 1) as f64;
        let (s, c) = (omega * t).sin_cos();
        let mut row = vec![t];
        for (k, _) in probes.iter().enumerate() {
            let a = 0.0254 * (1.0 + k as f64) / 3.0;
            row.extend([a * s, a * omega * c, -a * omega * omega * s]);
        }
        let wob = 150e3 * (1.0 + swing * s);
        row.extend([wob.max(0.0), -76e3 + 30e3 * c, -76e3 + 150e3 * swing * s, -76e3 + 160e3 * swing * s]);
        row.push(if wob > 0.0 { 1.0 } else { 0.0 });
        writer.push(&row).expect("push");
    }
    writer.write_array("/mesh/x", "m", &[0.0, 127.0, 254.0]).expect("mesh");
    writer.write_group_attributes("/summary", &[("dt".into(), AttrValue::F64(1e-4))]).expect("summary");
    writer.finish(RunStatus::Complete).expect("finish")
}

/// A frequency response over 60…200 RPM with a resonance near 126 RPM.
pub(crate) fn response(dir: &Path, name: &str, title: &str) -> PathBuf {
    let rpm: Vec<f64> = (0..=140).map(|i| 60.0 + f64::from(i)).collect();
    let resonance = |r: f64| 1.0 / ((1.0 - (r / 126.0).powi(2)).powi(2) + 0.01).sqrt();
    let column = |name: &str, units: &str, f: &dyn Fn(f64) -> f64| Column {
        path: format!("/frequency_response/{name}"),
        units: units.into(),
        values: rpm.iter().map(|&r| f(r)).collect(),
    };
    let columns = vec![
        column("rpm", "rpm", &|r| r),
        column("frequency", "Hz", &|r| 3.0 * r / 60.0),
        column("amplitude_top", "m", &|r| 1e-3 * resonance(r)),
        column("amplitude_collar_bottom", "m", &|r| 2e-3 * resonance(r)),
        column("wob_amplitude", "N", &|r| 20e3 * resonance(r)),
        column("hook_load_amplitude", "N", &|r| 5e3 * resonance(r)),
        column("acceleration_top", "m/s^2", &|r| 0.5 * resonance(r)),
    ];
    write_table_file(&dir.join(name), &root(&config(title, "40000 lbf/in")), &columns, &[]).expect("response file")
}

/// One varied parameter of a sweep: key, units, texts given, values along its axis (SI).
pub(crate) struct Varied<'a> {
    pub key: &'a str,
    pub units: &'a str,
    pub texts: Option<&'a str>,
    pub values: Vec<f64>,
}

/// A sweep over the cartesian product of `varied` (first slowest); each
/// quantity is `f(case values)`; `analytic` adds `/sweep/analytic/…` beside them.
pub(crate) fn sweep(
    dir: &Path,
    name: &str,
    title: &str,
    varied: &[Varied],
    quantities: &[(&str, &str)],
    analytic: bool,
    f: &dyn Fn(&[f64]) -> f64,
) -> PathBuf {
    let shape: Vec<usize> = varied.iter().map(|v| v.values.len()).collect();
    let cases: usize = shape.iter().product();
    let case_values = |case: usize| -> Vec<f64> {
        let mut rest = case;
        let mut out = vec![0.0; varied.len()];
        for i in (0..varied.len()).rev() {
            out[i] = varied[i].values[rest % shape[i]];
            rest /= shape[i];
        }
        out
    };
    let mut columns = Vec::new();
    let mut attrs = vec![(
        "/sweep".to_owned(),
        vec![
            ("varied".to_owned(), AttrValue::Str(varied.iter().map(|v| v.key).collect::<Vec<_>>().join(","))),
            ("shape".to_owned(), AttrValue::Str(shape.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(","))),
        ],
    )];
    for (i, v) in varied.iter().enumerate() {
        let path = format!("/sweep/parameters/{}", v.key);
        columns.push(Column {
            path: path.clone(),
            units: v.units.into(),
            values: (0..cases).map(|c| case_values(c)[i]).collect(),
        });
        let mut a = vec![("key".to_owned(), AttrValue::Str(v.key.into()))];
        if let Some(texts) = v.texts {
            a.push(("values".to_owned(), AttrValue::Str(texts.into())));
        }
        attrs.push((path, a));
    }
    for (q, (quantity, units)) in quantities.iter().enumerate() {
        let scale = 1.0 + q as f64;
        let values: Vec<f64> = (0..cases).map(|c| scale * f(&case_values(c))).collect();
        if analytic {
            let exact = values.iter().map(|v| v * 1.02).collect();
            columns.push(Column {
                path: format!("/sweep/analytic/{quantity}"),
                units: units.to_string(),
                values: exact,
            });
        }
        columns.push(Column { path: format!("/sweep/{quantity}"), units: units.to_string(), values });
    }
    write_table_file(&dir.join(name), &root(&config(title, "40000 lbf/in")), &columns, &attrs).expect("sweep file")
}

/// A resonance-like amplitude (m) of rotary speed with a softening shock sub.
pub(crate) fn amplitude(rpm: f64, stiffness: f64) -> f64 {
    let cut = if stiffness.is_finite() { 0.3 + 0.7 * stiffness / (stiffness + 7e6) } else { 1.0 };
    cut * 0.02 / ((1.0 - (rpm / 126.0).powi(2)).powi(2) + 0.02).sqrt()
}

/// A modes file: five modes of a 3-lobe bit.
pub(crate) fn modes(dir: &Path, name: &str) -> PathBuf {
    let frequency = vec![2.1, 6.3, 10.6, 14.9, 19.4];
    let critical: Vec<f64> = frequency.iter().map(|f| 60.0 * f / 3.0).collect();
    let mesh: Vec<f64> = frequency.iter().map(|f| f * 0.999).collect();
    let columns = vec![
        Column { path: "/modes/frequency".into(), units: "Hz".into(), values: frequency },
        Column { path: "/modes/critical_rpm".into(), units: "rpm".into(), values: critical },
        Column { path: "/modes/mesh_frequency".into(), units: "Hz".into(), values: mesh },
    ];
    let attrs = vec![("/modes".to_owned(), vec![("lobes".to_owned(), AttrValue::U64(3))])];
    write_table_file(&dir.join(name), &root(&config("Seed Table 1 as printed", "40000 lbf/in")), &columns, &attrs)
        .expect("modes file")
}

/// A torque & drag file of a vertical 1000 m string, 250 kN buoyed weight, in
/// the layout `bitbounce torque-drag -o` writes: 150 kN on bit puts the bottom
/// 600 m in compression; only the rotating modes carry torque.
pub(crate) fn torque_drag(dir: &Path, name: &str) -> PathBuf {
    let md: Vec<f64> = (0..=100).map(|i| 10.0 * f64::from(i)).collect();
    let column = |name: &str, units: &str, f: &dyn Fn(f64) -> f64| Column {
        path: format!("/torque_drag/{name}"),
        units: units.into(),
        values: md.iter().map(|&d| f(d)).collect(),
    };
    let weight = |d: f64| 250.0 * (1000.0 - d);
    let mut columns = vec![column("md", "m", &|d| d), column("tvd", "m", &|d| d)];
    for (mode, drag, wob, torque) in [
        ("trip_out", 1.2, 0.0, 0.0),
        ("trip_in", 0.8, 0.0, 0.0),
        ("rotating_off_bottom", 1.0, 0.0, 8e3),
        ("rotating_on_bottom", 1.0, 150e3, 11e3),
    ] {
        columns.push(column(&format!("{mode}/axial_force"), "N", &|d| drag * weight(d) - wob));
        columns.push(column(&format!("{mode}/torque"), "N*m", &|d| torque * (1.0 - 0.5 * d / 1000.0)));
    }
    let attrs = vec![("/torque_drag".to_owned(), vec![("wob".to_owned(), AttrValue::F64(150e3))])];
    write_table_file(&dir.join(name), &root("title = \"Vertical well\"\n"), &columns, &attrs).expect("torque-drag file")
}
